//! The Kalman filter measuring θ as well as θ̇: on a simulated 7-joint arm
//! it converges to a constant disturbance through a torque step, at nominal
//! and irregular periods; it leaves a rejected sample as it was and its state
//! round-trips; and a step allocates nothing (a per-thread counting
//! allocator, installed for this test binary alone).

#[path = "common/panda.rs"]
mod panda;
#[path = "common/plant.rs"]
mod plant;
#[path = "common/swing.rs"]
mod swing;

use swing::{constant, start};

use ndo_core::nalgebra::SVector;
use ndo_core::{Arm, DisturbanceModel, KalmanNoise, PositionKalmanObserver, SerialArm};

use ndo_alloc_count::allocations_of;

ndo_alloc_count::install!();

const N: usize = 7;
const SUBSTEPS: usize = 10;

type Filter = PositionKalmanObserver<f64, SerialArm<f64, N>, N>;

fn filter(model: DisturbanceModel, rate: f64) -> Filter {
    let arm = panda::panda::<f64>();
    let reference = arm.reference_configuration();
    let noise = KalmanNoise {
        velocity_noise: SVector::repeat(1e-3),
        disturbance_rate: SVector::repeat(rate),
        model,
    };
    Filter::position_kalman(arm, noise, SVector::repeat(1e-6), reference, 1e-3).unwrap()
}

/// The worst |d − d̂|∞ after `settle` seconds on the simulated arm under the
/// constant disturbance (no measurement noise), over `periods`.
fn worst_error(observer: &mut Filter, periods: &[f64], settle: f64) -> f64 {
    let arm = panda::panda::<f64>();
    let (mut q, mut dq) = (start(), SVector::<f64, N>::zeros());
    let mut t = 0.0;
    let mut worst: f64 = 0.0;
    observer.step(q, dq, SVector::zeros()).unwrap();
    for &h in periods {
        let u = swing::control(&arm, t, &q, &dq, 0.3, 25.0);
        for _ in 0..SUBSTEPS {
            (q, dq) = plant::rk4(&arm, &q, &dq, &u, &constant(), h / SUBSTEPS as f64);
        }
        t += h;
        let estimate = if h == 1e-3 {
            observer.step(q, dq, u)
        } else {
            observer.step_dt(q, dq, u, h)
        }
        .unwrap();
        if t >= settle {
            worst = worst.max((constant() - estimate).amax());
        }
    }
    worst
}

#[test]
fn it_converges_to_a_constant_disturbance_through_a_torque_step() {
    for model in DisturbanceModel::ALL {
        let mut k = filter(model, 50.0);
        let worst = worst_error(&mut k, &[1e-3; 1500], 0.5);
        assert!(
            worst < 1e-3,
            "{model:?}: |d − d̂| up to {worst:.2e} after 0.5 s"
        );
    }
}

#[test]
fn irregular_periods_converge_as_well() {
    // 0.05 to 2.05 times the nominal period, then the nominal one: the
    // covariance returns to the steady state.
    let mut periods: Vec<f64> = (0..1500)
        .map(|k| 1e-3 * (0.05 + 2.0 * (k as f64 * 0.618_034).fract()))
        .collect();
    periods.extend([1e-3; 1000]);
    for model in DisturbanceModel::ALL {
        let mut k = filter(model, 50.0);
        let worst = worst_error(&mut k, &periods, 0.8);
        assert!(worst < 1e-3, "{model:?}: {worst:.2e}");
        assert!(k.state().design().covariance().is_none(), "{model:?}");
    }
}

#[test]
fn a_rejected_sample_leaves_the_filter_as_it_was_and_its_state_round_trips() {
    let mut k = filter(DisturbanceModel::IntegratedRandomWalk, 50.0);
    let q = SVector::<f64, N>::repeat(0.2);
    k.step(q, q, q).unwrap();
    k.step_dt(q * 1.01, q, q, 1.5e-3).unwrap();
    let before = k.state();
    let mut bad = q;
    bad[4] = f64::NAN;
    assert!(k.step(bad, q, q).is_err());
    assert!(k.step(q, q, q * 1e200).is_err());
    assert_eq!(k.state(), before);
    let design = before.design();
    assert!(
        design.covariance().is_some(),
        "the irregular period moved it"
    );
    let parts = k
        .state_from_parts(
            before.estimate(),
            before.last_sample(),
            before.input(),
            (design.position(), design.velocity(), design.jerk()),
            design.covariance().copied(),
        )
        .unwrap();
    assert_eq!(parts, before);
}

#[test]
fn a_step_does_not_allocate() {
    for model in DisturbanceModel::ALL {
        let mut k = filter(model, 20.0);
        let mut sink = 0.0;
        let n = allocations_of(|| {
            for i in 0..20_000 {
                let s = i as f64 * 1e-3;
                let q = SVector::<f64, N>::from_fn(|j, _| 0.3 * (s + j as f64).sin());
                let dq = SVector::<f64, N>::from_fn(|j, _| 0.3 * (s + j as f64).cos());
                let d = if i % 10 == 9 {
                    k.step_dt(q, dq, dq, 1.5e-3)
                } else {
                    k.step(q, dq, dq)
                };
                sink += d.unwrap()[0];
            }
        });
        assert_eq!(n, 0, "{model:?}: {n} allocations in 20 000 steps");
        assert!(sink.is_finite());
    }
}

//! The disturbance Kalman filter: on a simulated 7-joint arm it converges to
//! a constant disturbance, follows a ramp without lag as an integrated random
//! walk, takes torque steps and irregular periods, and leaves a rejected
//! sample as it was; on a one-joint arm whose disturbance is a true random
//! walk, its error variance is the continuous-time Kalman filter's, from the
//! closed form rather than from its own Riccati solution.

#[path = "common/panda.rs"]
mod panda;
#[path = "common/plant.rs"]
mod plant;
#[path = "common/swing.rs"]
mod swing;

use swing::{constant, start};

use ndo_core::nalgebra::{SMatrix, SVector, Vector1, Vector3};
use ndo_core::{
    Arm, Body, DisturbanceModel, IntegratedTrackingKalmanObserver, Joint, JointLimits, KalmanNoise,
    KalmanObserver, SerialArm, TrackingKalmanObserver, Transform,
};

const N: usize = 7;
const SUBSTEPS: usize = 10;

fn noise(model: DisturbanceModel, velocity: f64, rate: f64) -> KalmanNoise<f64, N> {
    KalmanNoise {
        velocity_noise: SVector::repeat(velocity),
        disturbance_rate: SVector::repeat(rate),
        model,
    }
}

/// Runs the filter on the simulated arm (no measurement noise) with the
/// disturbance `d(t)` over `periods`; returns the worst |d − d̂|∞ after
/// `settle` seconds.
fn run(
    observer: &mut KalmanObserver<f64, SerialArm<f64, N>, N>,
    periods: &[f64],
    d: impl Fn(f64) -> SVector<f64, N>,
    extra: f64,
    settle: f64,
) -> f64 {
    let arm = panda::panda::<f64>();
    let mut q = start();
    let mut dq = SVector::<f64, N>::zeros();
    let mut t = 0.0;
    let mut worst: f64 = 0.0;
    observer.step(q, dq, SVector::zeros()).unwrap();
    for &h in periods {
        let u = swing::control(&arm, t, &q, &dq, 0.3, extra);
        for s in 0..SUBSTEPS {
            // The disturbance held over each substep.
            let ds = d(t + (s as f64 + 0.5) * h / SUBSTEPS as f64);
            (q, dq) = plant::rk4(&arm, &q, &dq, &u, &ds, h / SUBSTEPS as f64);
        }
        t += h;
        let estimate = if h == 1e-3 {
            observer.step(q, dq, u)
        } else {
            observer.step_dt(q, dq, u, h)
        }
        .unwrap();
        if t >= settle {
            worst = worst.max((d(t) - estimate).amax());
        }
    }
    worst
}

fn filter(model: DisturbanceModel, rate: f64) -> KalmanObserver<f64, SerialArm<f64, N>, N> {
    let arm = panda::panda::<f64>();
    let reference = arm.reference_configuration();
    KalmanObserver::kalman(arm, noise(model, 1e-3, rate), reference, 1e-3).unwrap()
}

#[test]
fn it_converges_to_a_constant_disturbance_through_a_torque_step() {
    for model in DisturbanceModel::ALL {
        let mut k = filter(model, 50.0);
        // 25 N·m onto joint 1 at t = 0.3 s.
        let worst = run(&mut k, &[1e-3; 1500], |_| constant(), 25.0, 0.5);
        assert!(
            worst < 1e-3,
            "{model:?}: |d − d̂| up to {worst:.2e} after 0.5 s"
        );
    }
}

#[test]
fn the_integrated_random_walk_follows_a_ramp_that_the_random_walk_lags() {
    let ramp = |t: f64| constant() + SVector::<f64, N>::repeat(4.0 * t);
    let mut walk = filter(DisturbanceModel::RandomWalk, 50.0);
    let mut integrated = filter(DisturbanceModel::IntegratedRandomWalk, 500.0);
    let lag = run(&mut walk, &[1e-3; 1500], ramp, 0.0, 1.0);
    let follows = run(&mut integrated, &[1e-3; 1500], ramp, 0.0, 1.0);
    assert!(lag > 1e-3, "the random walk lags a 4 N·m/s ramp: {lag:.2e}");
    assert!(
        follows < lag / 10.0,
        "the integrated random walk lags it too: {follows:.2e} against {lag:.2e}"
    );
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
        let worst = run(&mut k, &periods, |_| constant(), 0.0, 0.8);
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
    let parts = k
        .state_from_parts(
            before.estimate(),
            before.last_sample(),
            before.input(),
            (design.momentum(), design.rate()),
            design.covariance().copied(),
        )
        .unwrap();
    assert_eq!(parts, before);
}

/// A joint turning a flywheel of inertia 0.5 kg·m² about the vertical:
/// P = 0.5 q̇, with no gravity and no Coriolis torque.
fn flywheel() -> SerialArm<f64, 1> {
    let joint = Joint::revolute(Transform::identity(), Vector3::z());
    SerialArm::from_parts(
        [joint],
        [Body::massless()],
        Vector3::new(0.0, 0.0, -9.81),
        Vector1::new(0.5),
        [JointLimits::unlimited()],
    )
    .unwrap()
}

/// Normal deviates from a fixed-seed generator (Box–Muller over a
/// 64-bit LCG): the run is the same every time.
struct Gaussian(u64);

impl Gaussian {
    fn uniform(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    fn next(&mut self) -> f64 {
        let (a, b) = (self.uniform(), self.uniform());
        (-2.0 * a.ln()).sqrt() * (core::f64::consts::TAU * b).cos()
    }
}

#[test]
fn its_error_variance_is_the_continuous_kalman_filters_on_a_true_random_walk() {
    // d is Brownian with intensity σ_w² (simulated in 10 substeps a sample),
    // θ̇ is measured with white noise σ_v. For ω h ≪ 1 the error variance of
    // d̂ is the continuous filter's √2 q^(3/4) r^(1/4) with q = σ_w² and
    // r = (m σ_v)² h (Kalman & Bucy's double integrator), here ω h = 0.036.
    let (m, h, sigma_v, sigma_w) = (0.5, 1e-3, 0.01, 0.2);
    let noise = KalmanNoise {
        velocity_noise: Vector1::new(sigma_v),
        disturbance_rate: Vector1::new(sigma_w),
        model: DisturbanceModel::RandomWalk,
    };
    let mut k = KalmanObserver::kalman(flywheel(), noise, Vector1::zeros(), h).unwrap();
    let mut rng = Gaussian(0x2545_F491_4F6C_DD1D);
    let substeps = 10;
    let dt = h / substeps as f64;
    let (mut p, mut d) = (0.0f64, 0.0f64);
    let mut sum_sq = 0.0;
    let mut count = 0usize;
    let samples = 1_600_000;
    for step in 0..samples {
        let u = (step as f64 * 1e-3).sin();
        for _ in 0..substeps {
            let next_d = d + sigma_w * dt.sqrt() * rng.next();
            p += dt * (u + 0.5 * (d + next_d));
            d = next_d;
        }
        let measured = p / m + sigma_v * rng.next();
        let estimate = k.step(Vector1::zeros(), Vector1::new(measured), Vector1::new(u));
        let e = d - estimate.unwrap()[0];
        if step > 10_000 {
            sum_sq += e * e;
            count += 1;
        }
    }
    let variance = sum_sq / count as f64;
    let r = (m * sigma_v).powi(2) * h;
    let continuous = 2f64.sqrt() * (sigma_w * sigma_w).powf(0.75) * r.powf(0.25);
    let ratio = variance / continuous;
    // The sampled filter's posterior is 1.2 % below the continuous value at
    // this ω h; the estimate of the variance has a spread of about 0.6 %.
    assert!(
        (0.95..1.03).contains(&ratio),
        "variance {variance:.4e}, continuous {continuous:.4e}: ratio {ratio:.4}"
    );
}

#[test]
fn tracking_the_configuration_is_the_steady_filter_where_the_inertia_is_constant() {
    // The flywheel's M does not depend on q: the time-varying filter started
    // at the steady state stays there, so it is the fixed-gain filter.
    let noise = KalmanNoise {
        velocity_noise: Vector1::new(0.01),
        disturbance_rate: Vector1::new(0.5),
        model: DisturbanceModel::RandomWalk,
    };
    let mut steady = KalmanObserver::kalman(flywheel(), noise, Vector1::zeros(), 1e-3).unwrap();
    let mut tracking =
        TrackingKalmanObserver::tracking_kalman(flywheel(), noise, Vector1::zeros(), 1e-3).unwrap();
    let mut worst: f64 = 0.0;
    for k in 0..3000 {
        let t = k as f64 * 1e-3;
        let w = Vector1::new((3.0 * t).sin() + 0.01 * ((k * 7919) % 13) as f64);
        let u = Vector1::new((2.0 * t).cos());
        let a = steady.step(Vector1::zeros(), w, u).unwrap()[0];
        let b = tracking.step(Vector1::zeros(), w, u).unwrap()[0];
        worst = worst.max((a - b).abs());
    }
    assert!(worst < 1e-9, "{worst:.2e}");
}

#[test]
fn tracking_the_configuration_converges_on_the_arm_and_round_trips() {
    let arm = panda::panda::<f64>();
    let reference = arm.reference_configuration();
    let noise = noise(DisturbanceModel::RandomWalk, 1e-3, 50.0);
    let mut k =
        TrackingKalmanObserver::tracking_kalman(arm.clone(), noise, reference, 1e-3).unwrap();
    // The same loop as the steady filter's, through a torque step.
    let mut q = start();
    let mut dq = SVector::<f64, N>::zeros();
    k.step(q, dq, SVector::zeros()).unwrap();
    let mut worst: f64 = 0.0;
    for i in 0..1500 {
        let t = i as f64 * 1e-3;
        let u = swing::control(&arm, t, &q, &dq, 0.3, 25.0);
        for _ in 0..SUBSTEPS {
            (q, dq) = plant::rk4(&arm, &q, &dq, &u, &constant(), 1e-3 / SUBSTEPS as f64);
        }
        let estimate = k.step(q, dq, u).unwrap();
        if t >= 0.5 {
            worst = worst.max((constant() - estimate).amax());
        }
    }
    assert!(worst < 1e-3, "{worst:.2e}");
    let before = k.state();
    let design = before.design();
    let parts = k
        .state_from_parts(
            before.estimate(),
            before.last_sample(),
            before.input(),
            (design.momentum(), ()),
            *design.covariance(),
        )
        .unwrap();
    assert_eq!(parts, before);
    let integrated = KalmanNoise {
        model: DisturbanceModel::IntegratedRandomWalk,
        ..noise
    };
    let e = TrackingKalmanObserver::tracking_kalman(arm.clone(), integrated, reference, 1e-3)
        .unwrap_err();
    assert_eq!(e.argument(), Some("disturbance"));
    let e =
        IntegratedTrackingKalmanObserver::tracking_kalman(arm, noise, reference, 1e-3).unwrap_err();
    assert_eq!(e.argument(), Some("disturbance"));
}

fn integrated_tracking(rate: f64) -> IntegratedTrackingKalmanObserver<f64, SerialArm<f64, N>, N> {
    let arm = panda::panda::<f64>();
    let reference = arm.reference_configuration();
    let noise = noise(DisturbanceModel::IntegratedRandomWalk, 1e-3, rate);
    IntegratedTrackingKalmanObserver::tracking_kalman(arm, noise, reference, 1e-3).unwrap()
}

#[test]
fn tracking_the_integrated_random_walk_is_the_steady_filter_where_the_inertia_is_constant() {
    let noise = KalmanNoise {
        velocity_noise: Vector1::new(0.01),
        disturbance_rate: Vector1::new(5.0),
        model: DisturbanceModel::IntegratedRandomWalk,
    };
    let mut steady = KalmanObserver::kalman(flywheel(), noise, Vector1::zeros(), 1e-3).unwrap();
    let mut tracking = IntegratedTrackingKalmanObserver::tracking_kalman(
        flywheel(),
        noise,
        Vector1::zeros(),
        1e-3,
    )
    .unwrap();
    let mut worst: f64 = 0.0;
    for k in 0..3000 {
        let t = k as f64 * 1e-3;
        let w = Vector1::new((3.0 * t).sin() + 0.01 * ((k * 7919) % 13) as f64);
        let u = Vector1::new((2.0 * t).cos());
        let a = steady.step(Vector1::zeros(), w, u).unwrap()[0];
        let b = tracking.step(Vector1::zeros(), w, u).unwrap()[0];
        worst = worst.max((a - b).abs());
    }
    assert!(worst < 1e-9, "{worst:.2e}");
    let rates = (
        steady.state().design().rate()[0],
        tracking.state().design().rate()[0],
    );
    assert!((rates.0 - rates.1).abs() < 1e-7, "{rates:?}");
}

/// The largest |a − b| over the blocks, relative to the largest |b|.
fn block_gap(a: &[SMatrix<f64, N, N>], b: &[SMatrix<f64, N, N>]) -> f64 {
    let scale = b.iter().map(|m| m.amax()).fold(0.0, f64::max);
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).amax())
        .fold(0.0, f64::max)
        / scale
}

#[test]
fn the_integrated_tracking_filter_converges_to_the_steady_gain_at_a_fixed_configuration() {
    // Held at the reference configuration, where M(q) R M(q) is the fixed
    // filter's R̄, the time-varying filter started far from the steady state
    // (Π scaled by 30, its off-diagonal blocks dropped) must come back to it,
    // and to the fixed filter's gain.
    let mut tracking = integrated_tracking(50.0);
    let arm = tracking.arm().clone();
    let reference = arm.reference_configuration();
    let mut steady = filter(DisturbanceModel::IntegratedRandomWalk, 50.0);
    let start = *tracking.state().design().covariance();
    let mut far = start.map(|b| b * 30.0);
    for i in [1, 2, 4] {
        far[i] = SMatrix::zeros();
    }
    let zero = SVector::<f64, N>::zeros();
    let far_state = tracking
        .state_from_parts(zero, None, None, (zero, zero), far)
        .unwrap();
    tracking.restore(far_state);
    assert!(block_gap(tracking.state().design().covariance(), &start) > 1.0);
    let sample = |k: usize| {
        let t = k as f64 * 1e-3;
        let dq = SVector::<f64, N>::from_fn(|i, _| 0.3 * (2.0 * t + i as f64).sin());
        let u = SVector::<f64, N>::from_fn(|i, _| (3.0 * t + i as f64).cos());
        (dq, u)
    };
    for k in 0..4000 {
        let (dq, u) = sample(k);
        tracking.step(reference, dq, u).unwrap();
        steady.step(reference, dq, u).unwrap();
    }
    let gap = block_gap(tracking.state().design().covariance(), &start);
    assert!(
        gap < 1e-9,
        "the covariance is {gap:.2e} off the steady state"
    );
    // The gain: the response of d̂, P̂ and ḋ̂ to a change of the measured
    // θ̇, which is linear in it, from the same state.
    let (dq, u) = sample(4000);
    let kick = SVector::<f64, N>::from_fn(|i, _| 0.05 * (i as f64 - 3.0));
    let response = |tracked: bool| {
        let step = |dq: SVector<f64, N>| {
            if tracked {
                let mut o = tracking.clone();
                let d = o.step(reference, dq, u).unwrap();
                let f = o.state();
                (d, f.design().momentum(), f.design().rate())
            } else {
                let mut o = steady.clone();
                let d = o.step(reference, dq, u).unwrap();
                let f = o.state();
                (d, f.design().momentum(), f.design().rate())
            }
        };
        let (a, b) = (step(dq), step(dq + kick));
        (b.0 - a.0, b.1 - a.1, b.2 - a.2)
    };
    let (ours, fixed) = (response(true), response(false));
    for (name, x, y) in [
        ("d", ours.0, fixed.0),
        ("P", ours.1, fixed.1),
        ("rate", ours.2, fixed.2),
    ] {
        let gap = (x - y).amax() / y.amax();
        // Measured: 3e-15 to 6e-15.
        assert!(gap < 1e-10, "{name}: the gains differ by {gap:.2e}");
    }
}

#[test]
fn the_integrated_tracking_filter_follows_a_ramp_on_the_arm_through_irregular_periods() {
    let arm = panda::panda::<f64>();
    let ramp = |t: f64| constant() + SVector::<f64, N>::repeat(4.0 * t);
    let mut k = integrated_tracking(500.0);
    let mut q = start();
    let mut dq = SVector::<f64, N>::zeros();
    k.step(q, dq, SVector::zeros()).unwrap();
    let mut t = 0.0;
    let mut worst: f64 = 0.0;
    for i in 0..1500 {
        let h = 1e-3 * (0.3 + 1.4 * (i as f64 * 0.618_034).fract());
        let u = swing::control(&arm, t, &q, &dq, 0.3, 25.0);
        for s in 0..SUBSTEPS {
            let ds = ramp(t + (s as f64 + 0.5) * h / SUBSTEPS as f64);
            (q, dq) = plant::rk4(&arm, &q, &dq, &u, &ds, h / SUBSTEPS as f64);
        }
        t += h;
        let estimate = k.step_dt(q, dq, u, h).unwrap();
        if t >= 1.0 {
            worst = worst.max((ramp(t) - estimate).amax());
        }
    }
    // Measured: 3.0e-5, and ḋ̂ within 3.2e-4 of the ramp's 4 N·m/s.
    assert!(worst < 2e-4, "|d − d̂| up to {worst:.2e} after 1 s");
    let rate = k.state().design().rate();
    assert!((rate - SVector::repeat(4.0)).amax() < 0.01, "ḋ̂ = {rate}");
}

#[test]
fn a_rejected_sample_leaves_the_integrated_tracking_filter_as_it_was_and_it_round_trips() {
    let mut k = integrated_tracking(50.0);
    let q = SVector::<f64, N>::repeat(0.2);
    k.step(q, q, q).unwrap();
    k.step_dt(q * 1.01, q, q, 1.5e-3).unwrap();
    k.step(q * 1.02, q * 0.9, q).unwrap();
    let before = k.state();
    let mut bad = q;
    bad[4] = f64::NAN;
    assert!(k.step(bad, q, q).is_err());
    assert!(k.step(q, q, q * 1e200).is_err());
    assert!(k.step_dt(q, q, q, f64::NAN).is_err());
    assert_eq!(k.state(), before);
    let design = before.design();
    assert!(design.rate().amax() > 0.0);
    let parts = |rate: SVector<f64, N>, covariance: [SMatrix<f64, N, N>; 6]| {
        k.state_from_parts(
            before.estimate(),
            before.last_sample(),
            before.input(),
            (design.momentum(), rate),
            covariance,
        )
    };
    assert_eq!(parts(design.rate(), *design.covariance()).unwrap(), before);
    let mut nan_rate = design.rate();
    nan_rate[2] = f64::NAN;
    let e = parts(nan_rate, *design.covariance()).unwrap_err();
    assert_eq!((e.argument(), e.joint()), (Some("rate"), Some(2)));
    for (block, name) in [(3, "Π_dd"), (5, "Π_rr")] {
        let mut asymmetric = *design.covariance();
        asymmetric[block][(0, 1)] += 1.0;
        let e = parts(design.rate(), asymmetric).unwrap_err();
        assert_eq!(e.argument(), Some("covariance"), "{name}");
    }
    let mut infinite = *design.covariance();
    infinite[4][(2, 3)] = f64::INFINITY;
    assert_eq!(
        parts(design.rate(), infinite).unwrap_err().argument(),
        Some("covariance")
    );
}

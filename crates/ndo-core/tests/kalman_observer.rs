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

use ndo_core::nalgebra::{SVector, Vector1, Vector3};
use ndo_core::{
    Arm, Body, DisturbanceModel, Joint, JointLimits, KalmanNoise, KalmanObserver, SerialArm,
    TrackingKalmanObserver, Transform,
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

fn start() -> SVector<f64, N> {
    SVector::<f64, N>::from_fn(|i, _| 0.4 * (i as f64).sin() - if i == 3 { 1.5 } else { 0.0 })
}

/// A PD controller with gravity compensation tracking a swing of every joint,
/// plus `extra` N·m on joint 1 from t = 0.3 s on.
fn control(
    arm: &SerialArm<f64, N>,
    t: f64,
    q: &SVector<f64, N>,
    dq: &SVector<f64, N>,
    extra: f64,
) -> SVector<f64, N> {
    let reference = SVector::<f64, N>::from_fn(|i, _| {
        0.4 * (3.0 * t + i as f64).sin() - if i == 3 { 1.5 } else { 0.0 }
    });
    let mut u = Arm::gravity(arm, q) + (reference - q) * 80.0 - dq * 12.0;
    if t >= 0.3 {
        u[1] += extra;
    }
    u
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
        let u = control(&arm, t, &q, &dq, extra);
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

fn constant() -> SVector<f64, N> {
    SVector::from([0.8, -0.5, 0.3, 0.6, -0.2, 0.1, 0.05])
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
        let u = control(&arm, t, &q, &dq, 25.0);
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
            design.momentum(),
            *design.covariance(),
        )
        .unwrap();
    assert_eq!(parts, before);
    let integrated = KalmanNoise {
        model: DisturbanceModel::IntegratedRandomWalk,
        ..noise
    };
    let e = TrackingKalmanObserver::tracking_kalman(arm, integrated, reference, 1e-3).unwrap_err();
    assert_eq!(e.argument(), Some("disturbance"));
}

//! The momentum observer on a simulated 7-joint arm: its error decays as
//! e^(−ct) for a constant disturbance at every c·h, a torque step does not
//! spike it, irregular periods are as exact, and a rejected sample leaves it
//! as it was.

#[path = "common/panda.rs"]
mod panda;
#[path = "common/plant.rs"]
mod plant;
#[path = "common/swing.rs"]
mod swing;

use ndo_core::MomentumObserver;
use ndo_core::nalgebra::SVector;

const N: usize = 7;
/// Plant substeps per observer sample.
const SUBSTEPS: usize = 20;

/// One run: the samples' periods (s), the observer's rate c, and the worst
/// |e_k − e^(−c t_k) d|∞ over the run, with e = d − d̂ and d̂ = 0 at the
/// first sample (then e_k = e^(−c t_k) d exactly but for the trapezoid over
/// β). Returns that worst gap and the final estimate.
fn run(c: f64, periods: &[f64], t_step: f64, extra: f64) -> (f64, SVector<f64, N>) {
    run_rates(SVector::repeat(c), periods, t_step, extra)
}

/// As [`run`], with a rate per joint: e_k = e^(−c_i t_k) d_i joint by joint.
fn run_rates(
    rates: SVector<f64, N>,
    periods: &[f64],
    t_step: f64,
    extra: f64,
) -> (f64, SVector<f64, N>) {
    let arm = panda::panda::<f64>();
    let d = swing::constant();
    let mut obs = MomentumObserver::momentum_per_joint(arm.clone(), rates, 1e-3).unwrap();
    let mut q = swing::start();
    let mut dq = SVector::<f64, N>::zeros();
    let mut t = 0.0;
    let mut worst: f64 = 0.0;
    let mut estimate = obs.step(q, dq, SVector::zeros()).unwrap();
    for &h in periods {
        let u = swing::control(&arm, t, &q, &dq, t_step, extra);
        for _ in 0..SUBSTEPS {
            (q, dq) = plant::rk4(&arm, &q, &dq, &u, &d, h / SUBSTEPS as f64);
        }
        t += h;
        estimate = if h == 1e-3 {
            obs.step(q, dq, u)
        } else {
            obs.step_dt(q, dq, u, h)
        }
        .unwrap();
        let expected = d.component_mul(&rates.map(|c| (-c * t).exp()));
        worst = worst.max(((d - estimate) - expected).amax());
    }
    (worst, estimate)
}

#[test]
fn the_error_decays_as_exp_minus_ct_for_a_constant_disturbance() {
    let periods = [1e-3; 1000];
    for c in [5.0, 50.0, 500.0] {
        let (worst, estimate) = run(c, &periods, f64::INFINITY, 0.0);
        // The trapezoid over β errs by O(h²) of β̈ (up to 2.0e-5 N·m here); d is
        // 0.8 N·m at most.
        assert!(worst < 5e-5, "c = {c}: |e − e^(−ct) d| up to {worst:.2e}");
        if c >= 50.0 {
            assert!(
                (estimate - swing::constant()).amax() < 5e-5,
                "c = {c}: {estimate}"
            );
        }
    }
}

#[test]
fn it_is_stable_for_every_c_h() {
    // c·h from 10 to 10⁴: e^(−ch) is 0 to the arithmetic, so d̂ is each
    // period's own disturbance, and nothing grows.
    let periods = [1e-3; 300];
    for c in [1e4, 1e5, 1e7] {
        let (worst, estimate) = run(c, &periods, f64::INFINITY, 0.0);
        assert!(worst < 5e-5, "c = {c}: {worst:.2e}");
        assert!(
            (estimate - swing::constant()).amax() < 5e-5,
            "c = {c}: {estimate}"
        );
    }
}

#[test]
fn a_torque_step_does_not_spike_the_estimate() {
    // 25 N·m onto joint 1 at t = 0.3 s: the held torque is integrated as held.
    let periods = [1e-3; 600];
    let (with_step, _) = run(50.0, &periods, 0.3, 25.0);
    assert!(with_step < 5e-5, "{with_step:.2e}");
}

#[test]
fn irregular_periods_are_as_exact() {
    let periods: Vec<f64> = (0..1000)
        .map(|k| 1e-3 * (0.5 + (k as f64 * 0.618_034).fract()))
        .collect();
    let (worst, _) = run(50.0, &periods, f64::INFINITY, 0.0);
    assert!(worst < 5e-5, "{worst:.2e}");
}

#[test]
fn a_rejected_sample_leaves_the_observer_as_it_was() {
    let arm = panda::panda::<f64>();
    let mut obs = MomentumObserver::momentum(arm, 50.0, 1e-3).unwrap();
    let q = SVector::<f64, N>::repeat(0.2);
    obs.step(q, q, q).unwrap();
    obs.step(q * 1.01, q, q).unwrap();
    let before = obs.state();
    let mut bad = q;
    bad[4] = f64::NAN;
    assert!(obs.step(bad, q, q).is_err());
    assert!(obs.step(q, q, q * 1e200).is_err());
    assert_eq!(obs.state(), before);
    // The state round-trips through its parts.
    let parts = obs
        .state_from_parts(before.estimate(), before.last_sample(), before.input())
        .unwrap();
    assert_eq!(parts, before);
}

#[test]
fn bad_parameters_name_themselves() {
    let arm = panda::panda::<f64>();
    for c in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let e = MomentumObserver::momentum(arm.clone(), c, 1e-3).unwrap_err();
        assert!(format!("{e}").contains('c'), "{e}");
    }
    assert!(MomentumObserver::momentum(arm, 50.0, 0.0).is_err());
}

#[test]
fn each_joint_decays_at_its_own_rate() {
    let rates = SVector::<f64, N>::from([5.0, 50.0, 500.0, 20.0, 100.0, 10.0, 200.0]);
    let (worst, _) = run_rates(rates, &[1e-3; 1000], f64::INFINITY, 0.0);
    assert!(worst < 5e-5, "{worst:.2e}");
    // The same rate on every joint is the scalar observer, bit for bit.
    let arm = panda::panda::<f64>();
    let mut one = MomentumObserver::momentum(arm.clone(), 40.0, 1e-3).unwrap();
    let mut each = MomentumObserver::momentum_per_joint(arm, SVector::repeat(40.0), 1e-3).unwrap();
    for k in 0..50 {
        let q = SVector::<f64, N>::from_fn(|i, _| 0.01 * (k * (i + 1)) as f64);
        let w = SVector::<f64, N>::from_fn(|i, _| 0.3 * ((k + i) as f64).cos());
        assert_eq!(one.step(q, w, q).unwrap(), each.step(q, w, q).unwrap());
    }
    let bad = SVector::<f64, N>::from([5.0, 50.0, -1.0, 20.0, 100.0, 10.0, 200.0]);
    let e = MomentumObserver::momentum_per_joint(panda::panda::<f64>(), bad, 1e-3).unwrap_err();
    assert!(format!("{e}").contains("c[2]"), "{e}");
}

//! Convergence at the certified rate, and which methods are refused where.

mod common;

use common::v;
use ndo_core::nalgebra::{Matrix2, Vector2};
use ndo_core::{Arm, Certificate, Error, Method, TwoLinkArm, TwoLinkObserver};
use ndo_sim::{ClosedLoop, Frictionless, LoadStep, Reference, SimConfig, Waveform};

/// A closed loop on sine references with a constant load torque d and no
/// friction: the setting of the theorem (ḋ = 0).
fn constant_disturbance_run(
    c: f64,
    method: Method,
    d: Vector2<f64>,
) -> (Vec<(f64, f64, f64)>, f64) {
    let arm = TwoLinkArm::<f64>::default();
    let observer = TwoLinkObserver::paper(arm, c, 1e-3, method).unwrap();
    let mut config = SimConfig::paper();
    config.duration = 1.0;
    config.reference = Reference::new([
        Waveform::Sine {
            amplitude: 0.8,
            period: 1.3,
            offset: 0.0,
            phase: 0.0,
        },
        Waveform::Sine {
            amplitude: 1.2,
            period: 0.9,
            offset: 0.3,
            phase: 1.0,
        },
    ])
    .unwrap();
    config.load = Some(LoadStep {
        start: -1.0,
        end: f64::INFINITY,
        torque: d,
    });
    let mut sim = ClosedLoop::new(arm, Frictionless, observer, config).unwrap();
    let mut out = Vec::new();
    let mut w2max: f64 = 0.0;
    sim.run(|r| {
        out.push((r.t, (r.d - r.d_hat).norm(), r.dtheta[1]));
        w2max = w2max.max(r.dtheta[1].abs());
    })
    .unwrap();
    (out, w2max)
}

#[test]
fn error_decays_at_least_at_the_certified_rate() {
    // A small c keeps the decay slow enough to follow over many samples.
    let c = 2.0;
    let d = v(0.3, -0.2);
    let (run, w2max) = constant_disturbance_run(c, Method::Foh, d);
    let arm = TwoLinkArm::<f64>::default();
    let cert = Certificate::new(&arm, c, w2max).unwrap();
    assert!(cert.holds, "c = {c} must exceed {}", cert.c_min);
    // The first step returns d̂0 = 0 at t = 0, so e(0) = d.
    let e0 = run[0].1;
    assert!((e0 - d.norm()).abs() < 1e-12);
    let mut checked = 0;
    for &(t, e, _) in &run {
        let bound = cert.error_bound(e0, t);
        // Past ~1e-9 the discretization floor (G and θ̇ interpolated between
        // samples) dominates; the theorem is about the continuous observer.
        if bound > 1e-9 {
            assert!(e <= bound, "t = {t}: ‖e‖ = {e:e} above bound {bound:e}");
            checked += 1;
        }
    }
    assert!(checked > 500, "only {checked} samples checked");
    // And the decay is real, not just bounded: e falls by orders of magnitude
    // (observed 2e-5 of e0 after 1 s).
    assert!(run.last().unwrap().1 < 1e-3 * e0);
}

#[test]
fn euler_and_rk4_are_refused_at_the_paper_gain_and_1_khz() {
    let arm = TwoLinkArm::<f64>::default();
    for method in [Method::Euler, Method::Rk4] {
        match TwoLinkObserver::paper(arm, 50.0, 1e-3, method) {
            Err(Error::UnstableMethod {
                method: m,
                h,
                h_max,
                lambda_h,
            }) => {
                assert_eq!(m, method);
                assert_eq!(h, 1e-3);
                assert!(h_max < 1e-3 && h_max > 0.0);
                assert!(lambda_h > 2.0, "{lambda_h}");
                let msg = Error::UnstableMethod {
                    method: m,
                    h,
                    h_max,
                    lambda_h,
                }
                .to_string();
                assert!(
                    msg.contains(method.name()) && msg.contains("largest stable h"),
                    "{msg}"
                );
            }
            other => panic!("{method}: expected refusal, got {other:?}"),
        }
    }
}

#[test]
fn unconditionally_stable_methods_accept_any_sample_time() {
    let arm = TwoLinkArm::<f64>::default();
    for method in [Method::Foh, Method::Zoh] {
        for h in [1e-6, 1e-3, 0.1, 10.0] {
            let obs = TwoLinkObserver::paper(arm, 50.0, h, method).unwrap();
            assert_eq!(obs.max_stable_sample_time(), None);
        }
    }
}

#[test]
fn default_method_stays_stable_at_the_paper_gain() {
    // At c = 50 and 1 kHz, λ(L) h ≈ 4–20: every explicit method would blow
    // up. foh converges to a floor set by interpolating G and θ̇ linearly
    // over a sample (observed ≈ 3e-3 of ‖d‖) and stays there.
    let d = v(0.3, -0.2);
    let (run, _) = constant_disturbance_run(50.0, Method::Foh, d);
    let worst = |from: f64, to: f64| {
        run.iter()
            .filter(|r| r.0 > from && r.0 <= to)
            .map(|r| r.1)
            .fold(0.0, f64::max)
    };
    let (early, late) = (worst(0.1, 0.5), worst(0.5, 1.0));
    assert!(
        early < 0.01 * d.norm() && late < 0.01 * d.norm(),
        "{early} {late}"
    );
    assert!(late < 2.0 * early, "error grows: {early} then {late}");
}

/// Independent computation of the explicit methods' stability limits: a
/// 10x finer θ2 sweep over the whole circle, eigenvalues from nalgebra's
/// Schur decomposition, and |R(−hλ)| scanned directly.
fn brute_force_limit(arm: &TwoLinkArm<f64>, c: f64, method: Method) -> f64 {
    let y = Matrix2::new(c, 0.0, c, c);
    let amplification = |z: ndo_core::nalgebra::Complex<f64>| -> f64 {
        let one = ndo_core::nalgebra::Complex::new(1.0, 0.0);
        match method {
            Method::Euler => (one + z).norm(),
            _ => (one + z + z * z / 2.0 + z * z * z / 6.0 + z * z * z * z / 24.0).norm(),
        }
    };
    let mut limit = f64::INFINITY;
    for i in 0..3600 {
        let th = v(0.0, i as f64 * std::f64::consts::TAU / 3600.0);
        let l = y * arm.inertia(&th).try_inverse().unwrap();
        for lambda in l.complex_eigenvalues().iter() {
            // smallest h with |R(−hλ)| > 1: scan on a relative grid of 1e-3,
            // then refine by bisection
            let dh = 1e-3 / lambda.norm();
            let mut h = 0.0;
            while amplification(-*lambda * (h + dh)) <= 1.0 {
                h += dh;
            }
            let (mut lo, mut hi) = (h, h + dh);
            for _ in 0..40 {
                let mid = 0.5 * (lo + hi);
                if amplification(-*lambda * mid) <= 1.0 {
                    lo = mid
                } else {
                    hi = mid
                }
            }
            limit = limit.min(lo);
        }
    }
    limit
}

#[test]
fn stability_limit_matches_an_independent_sweep() {
    let arm = TwoLinkArm::<f64>::default();
    for method in [Method::Euler, Method::Rk4] {
        for c in [1.0, 50.0] {
            let reported = match TwoLinkObserver::paper(arm, c, 1e-9, method) {
                Ok(obs) => obs.max_stable_sample_time().unwrap(),
                Err(e) => panic!("{e}"),
            };
            let brute = brute_force_limit(&arm, c, method);
            let rel = (reported - brute).abs() / brute;
            println!("{method} c = {c}: h_max {reported:e}, sweep {brute:e}");
            // The sweeps differ only in their θ2 grids (1° vs 0.1°).
            assert!(rel < 1e-5, "{method} c = {c}: {reported} vs {brute}");
            // Just below the limit is accepted, just above is refused.
            assert!(TwoLinkObserver::paper(arm, c, reported * 0.999, method).is_ok());
            assert!(TwoLinkObserver::paper(arm, c, reported * 1.001, method).is_err());
        }
    }
}

#[test]
fn euler_just_below_its_limit_converges_and_a_longer_step_is_refused() {
    let arm = TwoLinkArm::<f64>::default();
    let probe = TwoLinkObserver::paper(arm, 50.0, 1e-9, Method::Euler).unwrap();
    let h_max = probe.max_stable_sample_time().unwrap();
    let h = 0.9 * h_max;
    let mut obs = TwoLinkObserver::paper(arm, 50.0, h, Method::Euler).unwrap();
    // Arm at rest with a constant input and d = −u: the true disturbance
    // balances the input, so d̂ must converge to −u.
    let u = v(0.2, -0.1);
    obs.step(v(0.0, 0.0), v(0.0, 0.0), u).unwrap();
    let mut e = 0.0;
    for _ in 0..20_000 {
        e = (obs.step(v(0.0, 0.0), v(0.0, 0.0), u).unwrap() + u).norm();
    }
    assert!(e < 1e-9, "{e}");
    // A per-step h beyond the limit is refused and changes nothing.
    let before = obs.state();
    let err = obs
        .step_dt(v(0.0, 0.0), v(0.0, 0.0), u, 1.1 * h_max)
        .unwrap_err();
    assert!(matches!(err, Error::UnstableMethod { .. }), "{err:?}");
    assert_eq!(obs.state(), before);
}

#[test]
fn an_arm_at_rest_under_a_held_input_is_estimated_exactly() {
    // At rest J θ̈ = 0 and G = 0, so d = −u. Every method must reach it; foh
    // and zoh in a handful of steps at c = 50.
    let arm = TwoLinkArm::<f64>::default();
    for method in [Method::Foh, Method::Zoh] {
        let mut obs = TwoLinkObserver::paper(arm, 50.0, 1e-3, method).unwrap();
        let th = v(0.4, -1.1);
        let u = v(0.05, 0.03);
        let mut d_hat = obs.step(th, v(0.0, 0.0), u).unwrap();
        // The slowest mode of L decays at about c / λmax(J̄) ≈ 380 1/s.
        for _ in 0..200 {
            d_hat = obs.step(th, v(0.0, 0.0), u).unwrap();
        }
        assert!((d_hat + u).amax() < 1e-12, "{method}: {d_hat}");
    }
}

#[test]
fn small_gain_below_the_bound_is_allowed_but_not_certified() {
    let arm = TwoLinkArm::<f64>::default();
    let cert = Certificate::new(&arm, 0.01, 2.0).unwrap();
    assert!(!cert.holds);
    assert_eq!(cert.lyapunov_rate(), 0.0);
    assert!(TwoLinkObserver::paper(arm, 0.01, 1e-3, Method::Foh).is_ok());
    let _ = arm.inertia(&v(0.0, 0.0));
}

//! Faults and bad input at run time: the guard's limits, the fault policies,
//! saturation, the health record and checkpoints.

mod common;

use common::v;
use ndo_core::nalgebra::{Matrix2, Vector2};
use ndo_core::{Arm, Error, FaultPolicy, Guard, Method, TwoLinkArm, TwoLinkObserver};

fn observer(guard: Guard<f64, 2>) -> TwoLinkObserver<f64> {
    TwoLinkObserver::paper(TwoLinkArm::default(), 50.0, 1e-3, Method::Foh)
        .unwrap()
        .with_guard(guard)
        .unwrap()
}

fn warm(obs: &mut TwoLinkObserver<f64>) {
    for k in 0..50 {
        let t = k as f64 * 1e-3;
        obs.step(v(t.sin(), 0.2), v(t.cos(), 0.1), v(0.1, 0.05))
            .unwrap();
    }
}

#[test]
fn absurd_inputs_are_rejected_by_name_and_change_nothing() {
    let mut obs = observer(Guard {
        dtheta_max: Some(v(20.0, 30.0)),
        u_max: Some(v(5.0, f64::INFINITY)),
        dt_ratio_max: Some(3.0),
        ..Guard::default()
    });
    warm(&mut obs);
    let before = obs.state();
    let cases = [
        (
            v(0.1, 0.2),
            v(0.0, 31.0),
            v(0.0, 0.0),
            1e-3,
            "dtheta[1] = 31",
        ),
        (
            v(0.1, 0.2),
            v(-25.0, 0.0),
            v(0.0, 0.0),
            1e-3,
            "dtheta[0] = -25",
        ),
        (v(0.1, 0.2), v(0.0, 0.0), v(6.0, 0.0), 1e-3, "u[0] = 6"),
        (
            v(0.1, 0.2),
            v(0.0, 0.0),
            v(0.0, 0.0),
            5e-3,
            "h = 0.005 s is more than 3",
        ),
        (
            v(0.1, 0.2),
            v(0.0, 0.0),
            v(0.0, 0.0),
            2e-4,
            "h = 0.0002 s is more than 3",
        ),
        (
            v(f64::NAN, 0.2),
            v(0.0, 0.0),
            v(0.0, 0.0),
            1e-3,
            "theta[0] = NaN",
        ),
    ];
    for (i, (th, w, u, h, text)) in cases.iter().enumerate() {
        let err = obs.step_dt(*th, *w, *u, *h).unwrap_err();
        assert!(err.to_string().contains(text), "{err}");
        assert_eq!(obs.state(), before, "case {i} changed the state");
        assert_eq!(obs.health().rejected, i as u64 + 1);
        // (compared as text: a NaN value is not equal to itself)
        assert_eq!(
            format!("{:?}", obs.health().last_fault),
            format!("{:?}", Some(err))
        );
    }
    // A huge input on a joint without a limit is still accepted.
    assert!(obs.step(v(0.1, 0.2), v(0.0, 0.0), v(0.0, 1e3)).is_ok());
    assert_eq!(obs.health().accepted, 51);
}

#[test]
fn hold_policy_skips_a_glitch_and_keeps_the_estimate() {
    // The arm at rest under a held input: d = −u. A NaN from a glitching
    // encoder in the middle must not poison the estimate.
    let mut obs = observer(Guard {
        policy: FaultPolicy::Hold,
        ..Guard::default()
    });
    let u = v(0.05, -0.02);
    let th = v(0.3, 0.4);
    for _ in 0..300 {
        obs.step(th, v(0.0, 0.0), u).unwrap();
    }
    let settled = obs.estimate();
    assert!((settled + u).amax() < 1e-12);
    let held = obs.step(v(f64::NAN, 0.4), v(0.0, 0.0), u).unwrap();
    assert_eq!(held, settled);
    assert_eq!((obs.health().rejected, obs.health().held), (1, 1));
    // The next good sample restarts the hold and returns the same estimate.
    assert_eq!(obs.step(th, v(0.0, 0.0), u).unwrap(), settled);
    for _ in 0..10 {
        let d = obs.step(th, v(0.0, 0.0), u).unwrap();
        assert!((d + u).amax() < 1e-12, "{d}");
    }
    assert!(obs.estimate().iter().all(|x| x.is_finite()));
}

#[test]
fn saturation_clamps_the_estimate_and_is_counted() {
    let mut obs = observer(Guard {
        saturation: Some(v(0.01, 1.0)),
        ..Guard::default()
    });
    let u = v(0.05, -0.02); // the truth, d = −u, is beyond the bound on joint 0
    for _ in 0..300 {
        obs.step(v(0.0, 0.0), v(0.0, 0.0), u).unwrap();
    }
    let d = obs.estimate();
    assert_eq!(d[0], -0.01);
    // Joint 1 settles where the coupled update puts it with joint 0 held at
    // the bound, inside its own bound.
    assert!(d[1].abs() < 1.0 && d[1].is_finite());
    assert!(obs.health().saturated > 250);
    // Off by default: the same run reaches −u.
    let mut free = observer(Guard::default());
    for _ in 0..300 {
        free.step(v(0.0, 0.0), v(0.0, 0.0), u).unwrap();
    }
    assert!((free.estimate()[0] + 0.05).abs() < 1e-12);
}

#[test]
fn health_counts_uncertified_samples_and_the_largest_lambda_h() {
    let arm = TwoLinkArm::<f64>::default();
    let mut obs = observer(Guard {
        certified_dtheta_max: Some(v(f64::INFINITY, 2.0)),
        ..Guard::default()
    });
    let mut worst: f64 = 0.0;
    let mut last = v(0.0, 0.0);
    let y = Matrix2::new(50.0, 0.0, 50.0, 50.0);
    for k in 0..2000 {
        let t = k as f64 * 1e-3;
        let th = v(0.0, 3.0 * t.sin());
        let w = v(0.0, 3.0 * t.cos());
        obs.step(th, w, v(0.0, 0.0)).unwrap();
        if k > 0 {
            // λ(L(θ_mid)) h from nalgebra's own eigenvalues
            let l = y * arm.inertia(&((th + last) * 0.5)).try_inverse().unwrap() * 1e-3;
            let rho = l
                .complex_eigenvalues()
                .iter()
                .map(|z| z.norm())
                .fold(0.0, f64::max);
            worst = worst.max(rho);
        }
        last = th;
    }
    let h = obs.health();
    let expected = (0..2000)
        .filter(|&k| (3.0 * (k as f64 * 1e-3).cos()).abs() > 2.0)
        .count();
    assert_eq!(h.uncertified, expected as u64);
    assert!(
        (h.max_lambda_h - worst).abs() < 1e-12 * worst,
        "{} vs {worst}",
        h.max_lambda_h
    );
    assert!(h.max_lambda_h <= obs.max_error_gain_eigenvalue() * 1e-3 * (1.0 + 1e-12));
}

#[test]
fn guard_parameters_are_validated() {
    let base = TwoLinkObserver::paper(TwoLinkArm::default(), 50.0, 1e-3, Method::Foh).unwrap();
    for guard in [
        Guard {
            dtheta_max: Some(v(1.0, -1.0)),
            ..Guard::default()
        },
        Guard {
            u_max: Some(v(f64::NAN, 1.0)),
            ..Guard::default()
        },
        Guard {
            dt_ratio_max: Some(1.0),
            ..Guard::default()
        },
        Guard {
            saturation: Some(v(0.0, 1.0)),
            ..Guard::default()
        },
    ] {
        let err = base.clone().with_guard(guard).unwrap_err();
        assert!(matches!(err, Error::InvalidParameter { .. }), "{err:?}");
    }
}

#[test]
fn checkpoints_restore_bit_identically() {
    let mut a = observer(Guard::default());
    warm(&mut a);
    let checkpoint = a.state();
    let parts = (checkpoint.estimate(), checkpoint.last_sample());
    let run = |obs: &mut TwoLinkObserver<f64>| -> Vec<Vector2<f64>> {
        (0..500)
            .map(|k| {
                let t = 0.05 + k as f64 * 1e-3;
                obs.step(
                    v((3.0 * t).sin(), t),
                    v(3.0 * (3.0 * t).cos(), 1.0),
                    v(0.2, 0.1),
                )
                .unwrap()
            })
            .collect()
    };
    let first = run(&mut a);
    a.restore(checkpoint);
    assert_eq!(run(&mut a), first);
    let mut b = observer(Guard::default());
    let rebuilt = b
        .state_from_parts(parts.0, parts.1, checkpoint.input())
        .unwrap();
    assert_eq!(rebuilt, checkpoint);
    b.restore(rebuilt);
    assert_eq!(run(&mut b), first);
}

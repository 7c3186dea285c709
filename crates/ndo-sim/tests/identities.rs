//! Identities of the model and the Lyapunov analysis (eqs. 15–24), checked
//! numerically rather than by restating the formulas.

mod common;

use common::v;
use ndo_core::nalgebra::{Matrix2, SVector, Vector2};
use ndo_core::{Arm, LinkParameters, Method, TwoLinkArm, TwoLinkObserver, lyapunov, lyapunov_rate};
use ndo_sim::rk4_step;

fn arms() -> Vec<TwoLinkArm<f64>> {
    let mut links = LinkParameters::DEFAULT;
    links.g = 9.81;
    vec![
        TwoLinkArm::default(),
        TwoLinkArm::from_links(&links).unwrap(),
        TwoLinkArm::new(2.0, 0.3, 0.5, 0.4, 1.5, -0.7).unwrap(),
    ]
}

fn thetas() -> Vec<Vector2<f64>> {
    (0..40)
        .map(|i| {
            let t = i as f64;
            v((0.37 * t).sin() * 3.0, (0.91 * t).cos() * 3.1 + 0.2 * t)
        })
        .collect()
}

#[test]
fn inertia_factors_through_inertia_bar() {
    // (20): J = [[1,1],[0,1]] J̄ [[1,0],[1,1]]
    let t = Matrix2::new(1.0, 1.0, 0.0, 1.0);
    for arm in arms() {
        for th in thetas() {
            let diff = arm.inertia(&th) - t * arm.inertia_bar(&th) * t.transpose();
            assert!(diff.amax() < 1e-15, "{diff}");
        }
    }
}

#[test]
fn error_gain_equals_the_closed_form_of_eq_22() {
    // (19) L = c [[1,0],[1,1]] J⁻¹ against (22) L = c J̄⁻¹ [[1,−1],[0,1]].
    let c = 7.5;
    for arm in arms() {
        let obs = TwoLinkObserver::paper(arm, c, 1e-3, Method::Foh).unwrap();
        for th in thetas() {
            let l19 = obs.error_gain(&th).unwrap();
            let l22 =
                arm.inertia_bar(&th).try_inverse().unwrap() * Matrix2::new(1.0, -1.0, 0.0, 1.0) * c;
            let scale = l22.amax();
            assert!((l19 - l22).amax() < 1e-13 * scale, "{l19} vs {l22}");
        }
    }
}

#[test]
fn bias_is_coriolis_times_velocity_plus_gravity() {
    for arm in arms() {
        for (i, th) in thetas().into_iter().enumerate() {
            let w = v((i as f64 * 0.7).sin() * 4.0, (i as f64 * 1.3).cos() * 5.0);
            let g = arm.bias(&th, &w);
            let split = arm.coriolis(&th, &w) * w + arm.gravity(&th);
            assert!((g - split).amax() < 1e-13, "{g} vs {split}");
        }
    }
}

#[test]
fn inertia_derivative_minus_twice_coriolis_is_skew_symmetric() {
    // J̇ from a central difference of J along θ + s θ̇, not from the formula.
    let eps = 1e-6;
    for arm in arms() {
        for (i, th) in thetas().into_iter().enumerate() {
            let w = v((i as f64).sin() * 3.0, (i as f64 * 0.4).cos() * 2.0);
            let j_dot = (arm.inertia(&(th + w * eps)) - arm.inertia(&(th - w * eps))) / (2.0 * eps);
            let n = j_dot - arm.coriolis(&th, &w) * 2.0;
            let sym = n + n.transpose();
            assert!(sym.amax() < 1e-8 * (1.0 + j_dot.amax()), "{sym}");
        }
    }
}

/// Energy of the unforced, frictionless arm: ½ θ̇ᵀ J θ̇ plus the potential
/// g1 sin θ1 + g2 sin(θ1 + θ2) whose gradient is the gravity torque.
fn energy(arm: &TwoLinkArm<f64>, x: &SVector<f64, 4>) -> f64 {
    let th = v(x[0], x[1]);
    let w = v(x[2], x[3]);
    0.5 * (w.transpose() * arm.inertia(&th) * w)[(0, 0)]
        + arm.g1() * th[0].sin()
        + arm.g2() * (th[0] + th[1]).sin()
}

#[test]
fn forward_dynamics_conserves_energy() {
    // A wrong sign or factor in G would pump energy in or out: this checks
    // the Coriolis and gravity terms against J through physics alone.
    for arm in arms() {
        let f = |_t: f64, x: SVector<f64, 4>| {
            let th = v(x[0], x[1]);
            let w = v(x[2], x[3]);
            let a = arm
                .forward_dynamics(&th, &w, &v(0.0, 0.0), &v(0.0, 0.0))
                .unwrap();
            SVector::<f64, 4>::new(w[0], w[1], a[0], a[1])
        };
        let mut x = SVector::<f64, 4>::new(0.3, -1.0, 2.0, -3.0);
        let e0 = energy(&arm, &x);
        let h = 1e-4;
        for k in 0..20_000 {
            x = rk4_step(f, k as f64 * h, x, h);
        }
        let e1 = energy(&arm, &x);
        let scale = e0
            .abs()
            .max(0.5 * (x.fixed_rows::<2>(2).norm_squared()) * arm.j3());
        assert!((e1 - e0).abs() < 1e-9 * scale, "energy {e0} -> {e1}");
    }
}

#[test]
fn lyapunov_rate_matches_finite_difference_along_a_simulated_trajectory() {
    // Integrate the arm under a smooth torque together with the observer
    // error ė = −L(θ) e (constant d), then compare (24) with a fourth-order
    // central difference of V = eᵀ J̄ e. Its truncation error is about
    // (h λ)⁴ / 30 relative, with λ ≈ 300 1/s the fastest rate here: ~3e-8.
    let c = 3.0;
    for arm in arms() {
        let obs = TwoLinkObserver::paper(arm, c, 1e-3, Method::Foh).unwrap();
        let f = |t: f64, x: SVector<f64, 6>| {
            let th = v(x[0], x[1]);
            let w = v(x[2], x[3]);
            let e = v(x[4], x[5]);
            let torque = v(0.8 * (3.0 * t).sin(), 0.3 * (5.0 * t).cos());
            let a = arm
                .forward_dynamics(&th, &w, &torque, &v(0.0, 0.0))
                .unwrap();
            let de = -obs.error_gain(&th).unwrap() * e;
            SVector::<f64, 6>::new(w[0], w[1], a[0], a[1], de[0], de[1])
        };
        let h = 1e-4;
        let mut xs = vec![SVector::<f64, 6>::new(0.1, 0.5, 1.0, -2.0, 0.4, -0.3)];
        for k in 0..3000 {
            let x = *xs.last().unwrap();
            xs.push(rk4_step(f, k as f64 * h, x, h));
        }
        let vfun = |x: &SVector<f64, 6>| lyapunov(&arm, &v(x[0], x[1]), &v(x[4], x[5]));
        let mut worst: f64 = 0.0;
        for k in (2..xs.len() - 2).step_by(50) {
            let fd = (8.0 * (vfun(&xs[k + 1]) - vfun(&xs[k - 1])) - vfun(&xs[k + 2])
                + vfun(&xs[k - 2]))
                / (12.0 * h);
            let x = &xs[k];
            let exact = lyapunov_rate(&arm, c, &v(x[0], x[1]), &v(x[2], x[3]), &v(x[4], x[5]));
            worst = worst.max(((fd - exact) / exact).abs());
            assert!(exact < 0.0);
        }
        assert!(worst < 1e-6, "worst relative mismatch {worst}");
    }
}

#[test]
fn from_links_matches_a_hand_computed_arm() {
    // m1 = 1, m2 = 2, l1 = 1, lc1 = 0.5, lc2 = 0.25, I1 = 0.1, I2 = 0.2,
    // a1 = 0.01, a2 = 0.02, g = 10, by hand:
    // j1 = 0.25 + 2 (1 + 0.0625) + 0.1 + 0.2 + 0.01 = 2.685
    // j2 = 2 · 0.0625 + 0.2 = 0.325, j3 = 0.345, x = 0.5,
    // g1 = (0.5 + 2) · 10 = 25, g2 = 2 · 0.25 · 10 = 5.
    let arm = TwoLinkArm::from_links(&LinkParameters {
        m1: 1.0,
        m2: 2.0,
        l1: 1.0,
        lc1: 0.5,
        lc2: 0.25,
        i1: 0.1,
        i2: 0.2,
        a1: 0.01,
        a2: 0.02,
        g: 10.0,
    })
    .unwrap();
    let got = [arm.j1(), arm.j2(), arm.j3(), arm.x(), arm.g1(), arm.g2()];
    let want: [f64; 6] = [2.685, 0.325, 0.345, 0.5, 25.0, 5.0];
    for (g, w) in got.into_iter().zip(want) {
        assert!((g - w).abs() < 1e-12, "{got:?}");
    }
}

#[test]
fn default_arm_is_valid_and_matches_its_documentation() {
    let arm = TwoLinkArm::<f64>::default();
    let checked = TwoLinkArm::from_links(&LinkParameters::DEFAULT).unwrap();
    assert_eq!(arm, checked);
    assert!((arm.j1() - 0.1297).abs() < 1e-4);
    assert!((arm.j2() - 0.01667).abs() < 1e-5);
    assert!((arm.j3() - 0.02167).abs() < 1e-5);
    assert!((arm.x() - 0.03).abs() < 1e-12);
    assert_eq!((arm.g1(), arm.g2()), (0.0, 0.0));
}

#[test]
fn spectrum_bounds_match_a_sweep_of_symmetric_eigenvalues() {
    for arm in arms() {
        let (q3, q2) = arm.inertia_bar_spectrum_bounds();
        let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
        for i in 0..=3600 {
            let th = v(0.0, i as f64 * std::f64::consts::TAU / 3600.0);
            let e = arm.inertia_bar(&th).symmetric_eigenvalues();
            lo = lo.min(e.min());
            hi = hi.max(e.max());
        }
        assert!(
            (q2 - hi).abs() < 1e-12 * hi && (q3 - lo).abs() < 1e-9 * hi,
            "{q3} {q2} vs {lo} {hi}"
        );
    }
}

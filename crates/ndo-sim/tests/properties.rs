//! Property tests (proptest) of the model and of the step's robustness.

use ndo_core::nalgebra::Vector2;
use ndo_core::{
    Arm, Error, FaultPolicy, Guard, LinkParameters, Method, TwoLinkArm, TwoLinkObserver,
};
use ndo_sim::{CoulombViscous, Friction, RevisedFriction};
use proptest::prelude::*;

fn links() -> impl Strategy<Value = LinkParameters<f64>> {
    (
        (0.0..5.0f64, 0.01..5.0f64, 0.05..1.5f64),
        (0.0..1.0f64, 0.0..1.0f64),
        (0.0..0.5f64, 0.0..0.5f64, 0.0..0.1f64, 0.0..0.1f64),
        0.0..10.0f64,
    )
        .prop_map(
            |((m1, m2, l1), (f1, f2), (i1, i2, a1, a2), g)| LinkParameters {
                m1,
                m2,
                l1,
                lc1: f1 * l1,
                lc2: f2 * 0.8,
                i1,
                i2,
                a1,
                a2,
                g,
            },
        )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn inertia_is_symmetric_positive_definite(p in links(), th1 in -10.0..10.0f64, th2 in -10.0..10.0f64) {
        // Physical links with any inertia (zero included) give a valid arm
        // unless J is singular, which needs I1 = I2 = a1 = a2 = 0 and lc1 = 0.
        if let Ok(arm) = TwoLinkArm::from_links(&p) {
            let j = arm.inertia(&Vector2::new(th1, th2));
            prop_assert_eq!(j, j.transpose());
            prop_assert!(j.cholesky().is_some(), "J not SPD: {}", j);
            let det = j.determinant();
            prop_assert!(det > 0.0);
        }
    }

    #[test]
    fn validation_is_exact(j1 in -1.0..3.0f64, j2 in -1.0..1.0f64, j3 in -0.5..1.5f64, x in -1.0..1.0f64) {
        // Accepted parameters are SPD at every θ2; refused ones fail at the
        // worst θ2, where |j2 − j3 + x cos θ2| is largest (cos θ2 = ±1).
        let worst_det = |c2: f64| {
            let j = Matrix2::new(j1 + 2.0 * x * c2, j2 + x * c2, j2 + x * c2, j3);
            (j.cholesky().is_some(), j.determinant())
        };
        use ndo_core::nalgebra::Matrix2;
        match TwoLinkArm::new(j1, j2, j3, x, 0.0, 0.0) {
            Ok(arm) => {
                for k in 0..64 {
                    let th2 = k as f64 * 0.1;
                    prop_assert!(arm.inertia(&Vector2::new(0.0, th2)).cholesky().is_some());
                }
            }
            Err(Error::NotPositiveDefinite { margin, .. }) => {
                let (ok_plus, det_plus) = worst_det(1.0);
                let (ok_minus, det_minus) = worst_det(-1.0);
                // Refused within rounding of the boundary, or truly not SPD.
                let scale = (j1.abs() + j2.abs() + j3.abs() + x.abs()).powi(2);
                prop_assert!(!(ok_plus && ok_minus) || det_plus.min(det_minus) < 1e-12 * scale,
                    "refused (margin {}) but SPD at both extremes", margin);
            }
            Err(e) => prop_assert!(false, "unexpected {}", e),
        }
    }

    #[test]
    fn coulomb_viscous_friction_is_dissipative(z in 0.0..1.0f64, k in 0.0..1.0f64, w in -100.0..100.0f64) {
        let f = CoulombViscous::new(Vector2::new(z, z), Vector2::new(k, k)).unwrap();
        let d = f.torque(&Vector2::new(w, -w), &Vector2::zeros());
        prop_assert!(d[0] * w <= 0.0 && d[1] * -w <= 0.0);
    }

    #[test]
    fn revised_friction_is_dissipative_away_from_rest(
        z in 0.0..1.0f64, k in 0.0..1.0f64, l in 1e-4..1e-1f64,
        factor in 1.0..1e3f64, sign in prop::bool::ANY, held in -10.0..10.0f64,
    ) {
        // d θ̇ = −F θ̇ (1 − e) − T_a θ̇ e with e = exp(−(θ̇/l)²), F θ̇ ≥ z|θ̇| ≥ |T_a θ̇|:
        // dissipative whenever e ≤ 1/2, i.e. |θ̇| ≥ l √ln 2.
        let w = factor * l * std::f64::consts::LN_2.sqrt() * if sign { 1.0 } else { -1.0 };
        let f = RevisedFriction::new(Vector2::new(z, z), Vector2::new(k, k), l).unwrap();
        let d = f.torque(&Vector2::new(w, w), &Vector2::new(held, -held));
        prop_assert!(d[0] * w <= 1e-15 && d[1] * w <= 1e-15, "d = {:?} at w = {}", d, w);
    }

    #[test]
    fn revised_friction_holds_the_applied_torque_at_rest(z in 0.0..1.0f64, held in -2.0..2.0f64) {
        let f = RevisedFriction::new(Vector2::new(z, z), Vector2::new(0.1, 0.1), 1e-3).unwrap();
        let d = f.torque(&Vector2::zeros(), &Vector2::new(held, -held));
        prop_assert_eq!(d[0], -held.clamp(-z, z));
        prop_assert_eq!(d[1], held.clamp(-z, z));
    }

    #[test]
    fn a_step_never_panics_and_never_returns_non_finite(
        bits in prop::collection::vec(any::<u64>(), 7),
        method in prop::sample::select(Method::ALL.to_vec()),
    ) {
        let c = if method.is_unconditionally_stable() { 50.0 } else { 0.5 };
        let mut obs = TwoLinkObserver::paper(TwoLinkArm::default(), c, 1e-3, method).unwrap();
        obs.step(Vector2::new(0.1, 0.2), Vector2::new(0.3, -0.4), Vector2::zeros()).unwrap();
        let f = |i: usize| f64::from_bits(bits[i]);
        let before = obs.state();
        let th = Vector2::new(f(0), f(1));
        let w = Vector2::new(f(2), f(3));
        let u = Vector2::new(f(4), f(5));
        let h = f(6);
        match obs.step_dt(th, w, u, h) {
            Ok(d) => prop_assert!(d.iter().all(|x| x.is_finite())),
            Err(_) => prop_assert_eq!(obs.state(), before),
        }
        // The same through the nominal step.
        let before = obs.state();
        match obs.step(th, w, u) {
            Ok(d) => prop_assert!(d.iter().all(|x| x.is_finite())),
            Err(_) => prop_assert_eq!(obs.state(), before),
        }
    }

    #[test]
    fn a_guarded_step_never_panics_and_holds_or_rejects_cleanly(
        bits in prop::collection::vec(any::<u64>(), 7),
        hold in prop::bool::ANY,
        limit in 0.1..100.0f64,
    ) {
        let guard = Guard {
            dtheta_max: Some(Vector2::new(limit, limit)),
            u_max: Some(Vector2::new(limit, f64::INFINITY)),
            dt_ratio_max: Some(4.0),
            certified_dtheta_max: Some(Vector2::new(f64::INFINITY, limit / 2.0)),
            saturation: Some(Vector2::new(limit, limit)),
            policy: if hold { FaultPolicy::Hold } else { FaultPolicy::Reject },
        };
        let mut obs = TwoLinkObserver::paper(TwoLinkArm::default(), 50.0, 1e-3, Method::Foh)
            .unwrap()
            .with_guard(guard)
            .unwrap();
        // A first sample inside every limit, whatever the limit drawn.
        obs.step(Vector2::new(0.1, 0.2), Vector2::zeros(), Vector2::zeros()).unwrap();
        let f = |i: usize| f64::from_bits(bits[i]);
        let before = obs.state();
        let result = obs.step_dt(
            Vector2::new(f(0), f(1)), Vector2::new(f(2), f(3)), Vector2::new(f(4), f(5)), f(6));
        match result {
            Ok(d) => {
                prop_assert!(d.iter().all(|x| x.is_finite() && x.abs() <= limit));
                if obs.health().rejected == 1 {
                    prop_assert!(hold);
                    prop_assert_eq!(d, before.estimate());
                }
            }
            Err(_) => {
                prop_assert!(!hold);
                prop_assert_eq!(obs.state(), before);
            }
        }
    }

    #[test]
    fn finite_moderate_inputs_are_accepted(
        th in prop::array::uniform2(-1e3..1e3f64),
        w in prop::array::uniform2(-1e3..1e3f64),
        u in prop::array::uniform2(-1e3..1e3f64),
    ) {
        let mut obs = TwoLinkObserver::paper(TwoLinkArm::default(), 50.0, 1e-3, Method::Foh).unwrap();
        obs.step(Vector2::zeros(), Vector2::zeros(), Vector2::zeros()).unwrap();
        let d = obs.step(Vector2::from(th), Vector2::from(w), Vector2::from(u));
        prop_assert!(d.is_ok(), "{:?}", d);
    }
}

//! The regressors: the dynamics are linear in the inertial parameters, and
//! the regressor evaluated at some π gives the dynamics of the arm whose
//! parameters are π, computed by the arm's own (independent) recursions.
//! Every state is drawn from a fixed seed.

#[path = "common/panda.rs"]
mod panda;
#[path = "common/random.rs"]
mod random;
use random::{MIXED_KINDS as KINDS, Rng, random_chain, rel, state};

use ndo_core::nalgebra::{SVector, Vector2};
use ndo_core::{Arm, Error, InertialParameters, LinkParameters, Regressor, SerialArm, TwoLinkArm};

/// The worst relative errors of Φ π against the inverse dynamics, Y_p π
/// against M q̇ and Y_β π against g − Cᵀ q̇ of `truth`, with the regressors
/// evaluated on `arm` (which shares truth's joints, not its parameters).
fn worst_errors<const N: usize>(
    arm: &SerialArm<f64, N>,
    truth: &SerialArm<f64, N>,
    seed: u64,
) -> [f64; 3] {
    let pi = truth.parameters();
    let mut rng = Rng(seed);
    let mut worst = [0.0f64; 3];
    for _ in 0..300 {
        let (q, dq, ddq) = state(truth, &mut rng);
        let tau = arm.inverse_dynamics_regressor(&q, &dq, &ddq).apply(&pi);
        let (yp, yb) = arm.momentum_regressor(&q, &dq);
        let p_ref = truth.inertia(&q) * dq;
        let beta_ref = Arm::gravity(truth, &q) - truth.coriolis_transpose_torque(&q, &dq);
        worst[0] = worst[0].max(rel(&tau, &truth.inverse_dynamics(&q, &dq, &ddq)));
        worst[1] = worst[1].max(rel(&yp.apply(&pi), &p_ref));
        worst[2] = worst[2].max(rel(&yb.apply(&pi), &beta_ref));
    }
    worst
}

#[test]
fn the_regressors_at_the_arms_own_parameters_give_its_dynamics() {
    for seed in [1, 2, 3] {
        let arm = random_chain::<f64, 7>(seed, KINDS);
        let worst = worst_errors(&arm, &arm, seed + 100);
        assert!(
            worst.iter().all(|&e| e <= 1e-12),
            "seed {seed}: Φ, Y_p, Y_β errors {worst:?}"
        );
    }
    let panda = panda::panda::<f64>();
    let worst = worst_errors(&panda, &panda, 7);
    assert!(worst.iter().all(|&e| e <= 1e-12), "panda: {worst:?}");
}

/// The regressor does not depend on the arm's own parameters: evaluated on
/// one arm at another's parameters (same joints), it gives the other's
/// dynamics. So the linearity itself is tested, not one π.
#[test]
fn the_regressors_at_other_parameters_give_that_arms_dynamics() {
    let arm = random_chain::<f64, 7>(4, KINDS);
    for seed in [5, 6] {
        let donor = random_chain::<f64, 7>(seed, KINDS);
        let other = arm.with_parameters(&donor.parameters()).unwrap();
        assert_ne!(other.parameters(), arm.parameters());
        let worst = worst_errors(&arm, &other, seed + 200);
        assert!(
            worst.iter().all(|&e| e <= 1e-12),
            "parameters of seed {seed}: Φ, Y_p, Y_β errors {worst:?}"
        );
    }
}

/// A regressor column is the quantity's derivative along that parameter,
/// and the flat numbering reads the same matrix: checked column by column
/// against a unit change of one parameter.
#[test]
fn every_flat_column_is_the_response_to_its_parameter() {
    let arm = random_chain::<f64, 7>(8, KINDS);
    let mut rng = Rng(9);
    let (q, dq, ddq) = state(&arm, &mut rng);
    let phi = arm.inverse_dynamics_regressor(&q, &dq, &ddq);
    let columns = InertialParameters::<f64, 7>::LEN;
    assert_eq!(columns, 77);
    for k in 0..columns {
        let mut unit = [0.0; 77];
        unit[k] = 1.0;
        let e = InertialParameters::from_slice(&unit).unwrap();
        assert_eq!(e.get(k), Some(1.0));
        let column = phi.apply(&e);
        for i in 0..7 {
            assert_eq!(phi.get(i, k), Some(column[i]), "row {i}, column {k}");
        }
    }
    assert_eq!(phi.get(7, 0), None);
    assert_eq!(phi.get(0, 77), None);
    assert_eq!(arm.parameters().get(77), None);
    // Joint i's torque does not depend on the bodies before it.
    let before: Regressor<f64, 7> = phi;
    assert!(before.bodies[2].row(3).iter().all(|&x| x == 0.0));
    assert!(before.bodies[2].row(2).iter().any(|&x| x != 0.0));
}

#[test]
fn an_arm_rebuilt_from_its_parameters_is_the_same_arm() {
    let arms = [
        random_chain::<f64, 7>(10, KINDS),
        panda::panda::<f64>(),
        random_chain::<f64, 7>(11, KINDS).with_tip(*panda::panda::<f64>().tip()),
    ];
    for arm in &arms {
        let copy = arm.with_parameters(&arm.parameters()).unwrap();
        assert_eq!(copy.joints(), arm.joints());
        assert_eq!(copy.limits(), arm.limits());
        assert_eq!(copy.gravity(), arm.gravity());
        assert_eq!(copy.tip(), arm.tip());
        assert_eq!(copy.armature(), arm.armature());
        for (a, b) in copy.bodies().iter().zip(arm.bodies()) {
            assert!((a.mass - b.mass).abs() <= 1e-15 * b.mass);
            assert!((a.com - b.com).amax() <= 1e-14);
            assert!((a.inertia - b.inertia).amax() <= 1e-14 * b.inertia.amax());
        }
        let mut rng = Rng(12);
        for _ in 0..50 {
            let (q, dq, ddq) = state(arm, &mut rng);
            let (a, b) = (
                copy.inverse_dynamics(&q, &dq, &ddq),
                arm.inverse_dynamics(&q, &dq, &ddq),
            );
            assert!(rel(&a, &b) <= 1e-13);
        }
    }
}

#[test]
fn bad_parameters_are_refused_by_body_and_name() {
    let arm = random_chain::<f64, 7>(13, KINDS);
    let refused = |change: &dyn Fn(&mut InertialParameters<f64, 7>)| {
        let mut pi = arm.parameters();
        change(&mut pi);
        match arm.with_parameters(&pi) {
            Err(Error::InvalidParameter {
                name, index, value, ..
            }) => (name, index, value),
            other => panic!("not refused: {other:?}"),
        }
    };
    let (name, index, value) = refused(&|p| p.bodies[3][2] = f64::NAN);
    assert_eq!((name, index), ("parameters", Some(3)));
    assert!(value.is_nan());
    assert_eq!(refused(&|p| p.bodies[2][0] = -1.0), ("mass", Some(2), -1.0));
    assert_eq!(
        refused(&|p| {
            p.bodies[4] = SVector::zeros();
            p.bodies[4][3] = 0.5;
        }),
        ("first_moment", Some(4), 0.5)
    );
    let (name, index, _) = refused(&|p| {
        p.bodies[5] = SVector::zeros();
        p.bodies[5][9] = 0.1;
    });
    assert_eq!((name, index), ("inertia", Some(5)));
    // Ī smaller than the centre of mass's own share leaves I_c indefinite.
    let (name, index, _) = refused(&|p| {
        let m = p.bodies[1][0];
        p.bodies[1][1] = m * 0.5;
        p.bodies[1][4] = 1e-6;
    });
    assert_eq!((name, index), ("inertia", Some(1)));
    let (name, index, value) = refused(&|p| p.armature[6] = -0.1);
    assert_eq!((name, index, value), ("armature", Some(6), -0.1));
    assert!(matches!(
        InertialParameters::<f64, 7>::from_slice(&[0.0; 76]),
        Err(Error::InvalidParameter {
            name: "parameters",
            value: 76.0,
            ..
        })
    ));
}

/// The regressors of the paper's arm at random parameters (from random
/// links, with gravity) against the arm's own M, G, g and Cᵀ θ̇.
#[test]
fn two_link_regressors_match_the_arms_methods() {
    let mut rng = Rng(14);
    for _ in 0..20 {
        let links = LinkParameters {
            m1: rng.uniform(0.5, 3.0),
            m2: rng.uniform(0.5, 3.0),
            l1: rng.uniform(0.2, 0.6),
            lc1: rng.uniform(0.05, 0.3),
            lc2: rng.uniform(0.05, 0.3),
            i1: rng.uniform(0.001, 0.05),
            i2: rng.uniform(0.001, 0.05),
            a1: rng.uniform(0.0, 0.01),
            a2: rng.uniform(0.0, 0.01),
            g: 9.81,
        };
        let truth = TwoLinkArm::from_links(&links).unwrap();
        let pi = truth.parameters();
        assert_eq!(TwoLinkArm::with_parameters(&pi).unwrap(), truth);
        // Any arm's regressor serves: it has no parameters of its own.
        let arm = TwoLinkArm::<f64>::default();
        for _ in 0..20 {
            let theta: Vector2<f64> = rng.vector(-3.0, 3.0);
            let (w, a): (Vector2<f64>, Vector2<f64>) =
                (rng.vector(-3.0, 3.0), rng.vector(-9.0, 9.0));
            let tau = truth.inertia(&theta) * a + truth.bias(&theta, &w);
            assert!(rel(&(arm.inverse_dynamics_regressor(&theta, &w, &a) * pi), &tau) <= 1e-13);
            let u = Vector2::new(0.3, -0.2);
            let acc = truth.forward_dynamics(&theta, &w, &(tau + u), &Vector2::zeros());
            let back = arm.inverse_dynamics_regressor(&theta, &w, &acc.unwrap()) * pi;
            assert!(rel(&back, &(tau + u)) <= 1e-12);
            let (yp, yb) = arm.momentum_regressor(&theta, &w);
            let beta =
                TwoLinkArm::gravity(&truth, &theta) - truth.coriolis_transpose_torque(&theta, &w);
            assert!(rel(&(yp * pi), &(truth.inertia(&theta) * w)) <= 1e-13);
            assert!(rel(&(yb * pi), &beta) <= 1e-13);
            let (p, b) = truth.momentum_and_drift(&theta, &w);
            assert!(rel(&(yp * pi), &p) <= 1e-13 && rel(&(yb * pi), &b) <= 1e-13);
        }
    }
    assert!(matches!(
        TwoLinkArm::with_parameters(&SVector::from([1.0, 0.0, -1.0, 0.0, 0.0, 0.0])),
        Err(Error::NotPositiveDefinite { .. })
    ));
}

//! The geometric Jacobian and the wrench: J q̇ is the point's velocity by
//! finite differences of the forward kinematics, Jᵀ F is the torque of the
//! wrench computed by the Newton–Euler regressor (a point mass and a couple
//! under a chosen gravity), and the wrench of Jᵀ F is F. Every state is
//! drawn from a fixed seed.

#[path = "common/panda.rs"]
mod panda;
#[path = "common/random.rs"]
mod random;
use random::{MIXED_KINDS as KINDS, Rng, fd4, random_chain, rel, state};

use ndo_core::nalgebra::{Matrix3, SVector, Vector3, Vector6};
use ndo_core::{
    Axes, BODY_PARAMETERS, Body, Damping, Error, InertialParameters, Joint, JointKind, SerialArm,
    Transform,
};

/// [v; ω] of `point` on `body` moving with q̇ at q, by differentiating
/// `body_pose` along q + t q̇: v = ṗ, and ω from [ω]× = Ṙ Rᵀ.
fn twist_by_differences<const N: usize>(
    arm: &SerialArm<f64, N>,
    q: &SVector<f64, N>,
    dq: &SVector<f64, N>,
    body: usize,
    point: &Vector3<f64>,
) -> Vector6<f64> {
    let pose = |t: f64| arm.body_pose(&(q + dq * t), body).unwrap();
    let v = fd4(|t| pose(t).transform_point(point), 1e-3);
    let dr = fd4(|t| *pose(t).rotation(), 1e-3);
    let w = dr * pose(0.0).rotation().transpose();
    let omega = Vector3::new(
        w[(2, 1)] - w[(1, 2)],
        w[(0, 2)] - w[(2, 0)],
        w[(1, 0)] - w[(0, 1)],
    ) * 0.5;
    Vector6::new(v[0], v[1], v[2], omega[0], omega[1], omega[2])
}

/// diag(Rᵀ, Rᵀ) x: a twist or wrench in world axes turned into the body's.
fn in_body_axes(r: &Matrix3<f64>, x: &Vector6<f64>) -> Vector6<f64> {
    let a = r.tr_mul(&x.fixed_rows::<3>(0));
    let b = r.tr_mul(&x.fixed_rows::<3>(3));
    Vector6::new(a[0], a[1], a[2], b[0], b[1], b[2])
}

#[test]
fn j_times_dq_is_the_velocity_of_the_point() {
    for seed in [1, 2] {
        let arm = random_chain::<f64, 7>(seed, KINDS);
        let mut rng = Rng(seed + 10);
        let mut worst = [0.0f64; 2];
        for _ in 0..40 {
            let (q, dq, _) = state(&arm, &mut rng);
            for body in 0..7 {
                let point = rng.vector::<3>(-0.3, 0.3);
                let truth = twist_by_differences(&arm, &q, &dq, body, &point);
                let world = arm.jacobian(&q, body, &point, Axes::World).unwrap();
                let local = arm.jacobian(&q, body, &point, Axes::Body).unwrap();
                let r = *arm.body_pose(&q, body).unwrap().rotation();
                worst[0] = worst[0].max(rel(&(world * dq), &truth));
                worst[1] = worst[1].max(rel(&(local * dq), &in_body_axes(&r, &truth)));
                // The joints after the body do not move it.
                assert!(world.columns(body + 1, 6 - body).iter().all(|&x| x == 0.0));
            }
        }
        assert!(worst.iter().all(|&e| e < 1e-9), "seed {seed}: {worst:?}");
    }
}

/// The inverse-dynamics torque at (q, 0, 0) of the parameters `body_pi` on
/// `body` alone, on the arm's joints under `gravity`: the regressor, so the
/// mass and first moment need not make a physical body.
fn static_torque<const N: usize>(
    arm: &SerialArm<f64, N>,
    gravity: Vector3<f64>,
    q: &SVector<f64, N>,
    body: usize,
    body_pi: SVector<f64, BODY_PARAMETERS>,
) -> SVector<f64, N> {
    let under = SerialArm::new(*arm.joints(), *arm.bodies(), gravity).unwrap();
    let mut pi = InertialParameters {
        bodies: [SVector::zeros(); N],
        armature: SVector::zeros(),
    };
    pi.bodies[body] = body_pi;
    let zero = SVector::zeros();
    under.inverse_dynamics_regressor(q, &zero, &zero).apply(&pi)
}

#[test]
fn jt_f_is_the_torque_of_the_wrench_by_newton_euler() {
    // A force f at the point: a unit mass there under gravity −f, whose
    // holding torque is Jᵀ [f; 0]. A moment m about it: a massless first
    // moment r = R h (a +1 mass at p + r and a −1 mass at p) under gravity
    // −φ, φ = (m × r)/|r|² with r ⊥ m, whose holding torque is Jᵀ [0; r × φ]
    // = Jᵀ [0; m]. Only m and m c enter at rest.
    let arm = random_chain::<f64, 7>(3, KINDS);
    let mut rng = Rng(33);
    let mut worst = 0.0f64;
    for _ in 0..40 {
        let (q, _, _) = state(&arm, &mut rng);
        for body in 0..7 {
            let point = rng.vector::<3>(-0.3, 0.3);
            let (f, m) = (rng.vector::<3>(-10.0, 10.0), rng.vector::<3>(-3.0, 3.0));
            let rotation = *arm.body_pose(&q, body).unwrap().rotation();
            let mut pi_force = SVector::<f64, BODY_PARAMETERS>::zeros();
            pi_force[0] = 1.0;
            pi_force.fixed_rows_mut::<3>(1).copy_from(&point);
            let r = m.cross(&rng.vector::<3>(-1.0, 1.0));
            let phi = m.cross(&r) / r.norm_squared();
            let mut pi_couple = SVector::<f64, BODY_PARAMETERS>::zeros();
            pi_couple
                .fixed_rows_mut::<3>(1)
                .copy_from(&rotation.tr_mul(&r));
            let truth = static_torque(&arm, -f, &q, body, pi_force)
                + static_torque(&arm, -phi, &q, body, pi_couple);
            let j = arm.jacobian(&q, body, &point, Axes::World).unwrap();
            let wrench = Vector6::new(f[0], f[1], f[2], m[0], m[1], m[2]);
            worst = worst.max(rel(&(j.transpose() * wrench), &truth));
        }
    }
    assert!(worst < 1e-12, "{worst:.2e}");
}

/// The worst relative error of `wrench(Jᵀ F)` against F at random states,
/// undamped, on `body` at a random point, in both axes.
fn recovery_error<const N: usize>(arm: &SerialArm<f64, N>, body: usize, seed: u64) -> f64 {
    let mut rng = Rng(seed);
    let mut worst = 0.0f64;
    for _ in 0..200 {
        let (q, _, _) = state(arm, &mut rng);
        let point = rng.vector::<3>(-0.2, 0.2);
        let f: Vector6<f64> = rng.vector(-20.0, 20.0);
        for axes in [Axes::World, Axes::Body] {
            let j = arm.jacobian(&q, body, &point, axes).unwrap();
            let got = arm
                .wrench(
                    &q,
                    &(j.transpose() * f),
                    body,
                    &point,
                    axes,
                    Damping::Fixed(0.0),
                )
                .unwrap();
            worst = worst.max(rel(&got, &f));
        }
    }
    worst
}

#[test]
fn the_wrench_of_jt_f_is_f_for_six_and_seven_joints() {
    let seven = recovery_error(&panda::panda::<f64>(), 6, 5);
    let six = recovery_error(&random_chain::<f64, 6>(4, [JointKind::Revolute; 6]), 5, 6);
    let mixed = recovery_error(&random_chain::<f64, 7>(7, KINDS), 6, 7);
    // Random states come near singularities now and then: the error grows
    // as the condition number squared (κ² ε) for the 6 × 6 normal equations.
    assert!(
        seven < 1e-8 && six < 1e-8 && mixed < 1e-8,
        "{seven:.2e} {six:.2e} {mixed:.2e}"
    );
}

#[test]
fn a_short_chain_gets_the_least_norm_wrench_that_explains_its_torques() {
    let arm = random_chain::<f64, 7>(8, KINDS);
    let mut rng = Rng(88);
    for _ in 0..50 {
        let (q, _, _) = state(&arm, &mut rng);
        let tau: SVector<f64, 7> = rng.vector(-5.0, 5.0);
        let j = arm.jacobian(&q, 2, &Vector3::zeros(), Axes::World).unwrap();
        let f = arm
            .wrench(
                &q,
                &tau,
                2,
                &Vector3::zeros(),
                Axes::World,
                Damping::Fixed(0.0),
            )
            .unwrap();
        // Joints 0..=2 are explained exactly; those after the body, ignored.
        let explained = j.transpose() * f;
        assert!(
            rel(
                &explained.fixed_rows::<3>(0).into_owned(),
                &tau.fixed_rows::<3>(0).into_owned()
            ) < 1e-10
        );
        assert!(explained.fixed_rows::<4>(3).iter().all(|&x| x == 0.0));
        // The least norm: F lies in J's column space, F = J x.
        let x = (j.transpose() * j)
            .fixed_view::<3, 3>(0, 0)
            .try_inverse()
            .unwrap()
            * (j.transpose() * f).fixed_rows::<3>(0);
        assert!(rel(&(j.fixed_columns::<3>(0) * x), &f) < 1e-10);
    }
}

/// Six revolute joints on one vertical line, axes z, y, y, z, y, z: at
/// q_4 = 0 the axes of joints 3 and 5 coincide (a wrist singularity).
fn wrist_arm() -> SerialArm<f64, 6> {
    let axes = [
        Vector3::z(),
        Vector3::y(),
        Vector3::y(),
        Vector3::z(),
        Vector3::y(),
        Vector3::z(),
    ];
    let heights = [0.0, 0.3, 0.4, 0.35, 0.1, 0.1];
    let joints = core::array::from_fn(|i| {
        let origin = Transform::from_xyz_rpy(Vector3::new(0.0, 0.0, heights[i]), Vector3::zeros());
        Joint::revolute(origin.unwrap(), axes[i])
    });
    let bodies = core::array::from_fn(|_| {
        Body::new(
            1.0,
            Vector3::new(0.02, 0.01, 0.05),
            Matrix3::identity() * 0.01,
        )
    });
    SerialArm::new(joints, bodies, Vector3::new(0.0, 0.0, -9.81)).unwrap()
}

#[test]
fn at_a_singularity_the_damped_wrench_stays_bounded() {
    let arm = wrist_arm();
    let q = SVector::<f64, 6>::from([0.3, -0.4, 0.9, 0.2, 0.0, -0.5]);
    let point = Vector3::new(0.0, 0.0, 0.1);
    let tau = SVector::<f64, 6>::from([1.0, -2.0, 0.5, 3.0, -1.0, 2.0]);
    let undamped = arm.wrench(&q, &tau, 5, &point, Axes::World, Damping::Fixed(0.0));
    assert!(matches!(
        undamped,
        Err(Error::InvalidParameter {
            name: "damping",
            ..
        })
    ));
    // ‖(J Jᵀ + λ² I)⁻¹ J‖ = max σ/(σ² + λ²) ≤ 1/(2λ).
    for (damping, lambda) in [
        (Damping::Fixed(1e-3), 1e-3),
        (
            Damping::Adaptive {
                max: 1e-2,
                threshold: 0.05,
            },
            1e-2,
        ),
    ] {
        let f = arm
            .wrench(&q, &tau, 5, &point, Axes::World, damping)
            .unwrap();
        assert!(f.iter().all(|x| x.is_finite()));
        assert!(
            f.norm() <= tau.norm() / (2.0 * lambda * 0.99),
            "{damping:?}: {}",
            f.norm()
        );
    }
    // Away from it, with σ_min above the threshold, the adaptive damping is
    // none: the exact least-squares wrench, bit for bit.
    let away = SVector::<f64, 6>::from([0.3, -0.4, 0.9, 0.2, 0.8, -0.5]);
    let j = arm.jacobian(&away, 5, &point, Axes::World).unwrap();
    let sigma_min = j.svd(false, false).singular_values.min();
    assert!(sigma_min > 1e-3, "{sigma_min}");
    let adaptive = Damping::Adaptive {
        max: 1e-2,
        threshold: 0.9 * sigma_min,
    };
    let exact = arm.wrench(&away, &tau, 5, &point, Axes::World, Damping::Fixed(0.0));
    let damped = arm.wrench(&away, &tau, 5, &point, Axes::World, adaptive);
    assert_eq!(exact.unwrap(), damped.unwrap());
    // Just below it, a little damping, which only shrinks F (each singular
    // direction's gain σ/(σ² + λ²) is below 1/σ).
    let adaptive = Damping::Adaptive {
        max: 1e-2,
        threshold: 1.1 * sigma_min,
    };
    let damped = arm
        .wrench(&away, &tau, 5, &point, Axes::World, adaptive)
        .unwrap();
    let exact = exact.unwrap();
    assert!(damped.norm() < exact.norm(), "{damped} {exact}");
}

#[test]
fn bad_arguments_are_refused_by_name() {
    let arm = panda::panda::<f64>();
    let (q, tau, p) = (SVector::zeros(), SVector::repeat(1.0), Vector3::zeros());
    let named = |e: Error, name: &str, value: f64| match e {
        Error::InvalidParameter {
            name: n, value: v, ..
        } => n == name && (v == value || v.is_nan()),
        _ => false,
    };
    let body = arm.jacobian(&q, 7, &p, Axes::World).unwrap_err();
    assert!(named(body, "body", 7.0), "{body:?}");
    let point = arm
        .jacobian(&q, 1, &Vector3::new(0.0, f64::NAN, 0.0), Axes::Body)
        .unwrap_err();
    assert!(named(point, "point", f64::NAN), "{point:?}");
    let far = arm
        .wrench(&q, &tau, 9, &p, Axes::World, Damping::Fixed(0.1))
        .unwrap_err();
    assert!(named(far, "body", 9.0), "{far:?}");
    let negative = arm
        .wrench(&q, &tau, 6, &p, Axes::World, Damping::Fixed(-1.0))
        .unwrap_err();
    assert!(named(negative, "damping", -1.0), "{negative:?}");
    let threshold = Damping::Adaptive {
        max: 0.1,
        threshold: 0.0,
    };
    let zero = arm
        .wrench(&q, &tau, 6, &p, Axes::World, threshold)
        .unwrap_err();
    assert!(named(zero, "threshold", 0.0), "{zero:?}");
    // A non-finite q is an error, not a panic, when the solve needs it.
    let nan = SVector::repeat(f64::NAN);
    assert!(
        arm.wrench(&nan, &tau, 6, &p, Axes::World, Damping::Fixed(0.0))
            .is_err()
    );
}

//! The serial-chain arm: against the paper's closed-form two-link arm, the
//! identities its dynamics must satisfy (M q̈ + bias = inverse dynamics,
//! Ṁ = C + Cᵀ, Cᵀ q̇ = ∂T/∂q, g = ∂V/∂q, conservation of energy), its
//! Denavit–Hartenberg tables, its validation and its use by an observer.
//! Every state is drawn from a fixed seed.

#[path = "common/panda.rs"]
mod panda;
#[path = "common/random.rs"]
mod random;
use random::{Rng, fd4, rel, rotation, state};
#[path = "common/plant.rs"]
mod plant;
use plant::rk4;

use std::sync::OnceLock;

use ndo_core::nalgebra::{Matrix3, Matrix4, SMatrix, SVector, Vector2, Vector3};
use ndo_core::{
    Arm, Body, ChenObserver, DhConvention, DhRow, Error, Gain, Joint, JointKind, JointLimits,
    LinkParameters, Method, Scalar, SerialArm, Transform, TwoLinkArm,
};
use proptest::prelude::*;

// ---------------------------------------------------------------- helpers

/// Numbers in short scientific notation.
fn sci(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x:.2e}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The kinetic energy ½ q̇ᵀ M(q) q̇.
fn kinetic<const N: usize>(
    arm: &SerialArm<f64, N>,
    q: &SVector<f64, N>,
    dq: &SVector<f64, N>,
) -> f64 {
    0.5 * dq.dot(&(arm.inertia(q) * dq))
}

/// The potential energy V = −Σ m_i gᵀ p_com,i, from the forward kinematics.
fn potential<const N: usize>(arm: &SerialArm<f64, N>, q: &SVector<f64, N>) -> f64 {
    let poses = arm.body_poses(q);
    let mut v = 0.0;
    for (pose, body) in poses.iter().zip(arm.bodies()) {
        v -= body.mass * arm.gravity().dot(&pose.transform_point(&body.com));
    }
    v
}

// ------------------------------------------------------------- the arms

const KINDS: [JointKind; 6] = [
    JointKind::Revolute,
    JointKind::Prismatic,
    JointKind::Revolute,
    JointKind::Revolute,
    JointKind::Prismatic,
    JointKind::Revolute,
];

/// The 6-joint random chain of the identity tests.
fn random_chain<T: Scalar>(seed: u64) -> SerialArm<T, 6> {
    random::random_chain(seed, KINDS)
}

// ----------------------------------------------- 1. the two-link arm

#[test]
fn planar_two_link_chain_matches_the_closed_form_arm() {
    let p = LinkParameters {
        g: 9.81,
        ..LinkParameters::DEFAULT
    };
    let reference = TwoLinkArm::from_links(&p).unwrap();
    // θ1 from the horizontal x axis, both joints about z, gravity along −y:
    // the closed form's potential g (m1 lc1 sin θ1 + …). Thin rods along x.
    let rod = |i: f64| Matrix3::from_diagonal(&Vector3::new(0.0, i, i));
    let joints = [
        Joint::revolute(Transform::identity(), Vector3::z()),
        Joint::revolute(
            Transform::from_xyz_rpy(Vector3::new(p.l1, 0.0, 0.0), Vector3::zeros()).unwrap(),
            Vector3::z(),
        ),
    ];
    let bodies = [
        Body::new(p.m1, Vector3::new(p.lc1, 0.0, 0.0), rod(p.i1)),
        Body::new(p.m2, Vector3::new(p.lc2, 0.0, 0.0), rod(p.i2)),
    ];
    let arm = SerialArm::new(joints, bodies, Vector3::new(0.0, -p.g, 0.0))
        .unwrap()
        .with_armature(Vector2::new(p.a1, p.a2))
        .unwrap();
    let mut rng = Rng(1);
    let mut worst = [0.0f64; 5];
    for _ in 0..1000 {
        let q = rng.vector::<2>(-std::f64::consts::PI, std::f64::consts::PI);
        let dq = rng.vector::<2>(-5.0, 5.0);
        let errors = [
            rel(&arm.inertia(&q), &reference.inertia(&q)),
            rel(&arm.bias(&q, &dq), &Arm::bias(&reference, &q, &dq)),
            rel(&Arm::gravity(&arm, &q), &Arm::gravity(&reference, &q)),
            rel(
                &arm.coriolis_torque(&q, &dq),
                &reference.coriolis_torque(&q, &dq),
            ),
            rel(
                &arm.coriolis_transpose_torque(&q, &dq),
                &reference.coriolis_transpose_torque(&q, &dq),
            ),
        ];
        for (w, e) in worst.iter_mut().zip(errors) {
            *w = w.max(e);
        }
    }
    eprintln!(
        "two-link worst relative errors [M, bias, g, Cq̇, Cᵀq̇]: {}",
        sci(&worst)
    );
    for (name, w) in ["M", "bias", "g", "C q̇", "Cᵀ q̇"].iter().zip(worst) {
        assert!(w < 1e-12, "{name}: {w:e}");
    }
}

// ----------------------------------------------- 2. the identities

/// Checks M, inverse dynamics, Ṁ = C + Cᵀ, Cᵀ q̇ = ∂T/∂q and g = ∂V/∂q at 200
/// states; returns the worst errors.
fn check_identities<const N: usize>(arm: &SerialArm<f64, N>, seed: u64) -> [f64; 4] {
    let mut rng = Rng(seed);
    let mut worst = [0.0f64; 4];
    for _ in 0..200 {
        let (q, dq, ddq) = state(arm, &mut rng);
        let m = arm.inertia(&q);
        assert_eq!(m, m.transpose(), "M is symmetric");
        assert!(m.cholesky().is_some(), "M is positive definite at {q}");
        let (m2, inv) = arm.inertia_and_inverse(&q).unwrap();
        assert_eq!(m, m2);
        assert!(rel(&(m * inv), &SMatrix::identity()) < 1e-9);

        let id = arm.inverse_dynamics(&q, &dq, &ddq);
        let rnea_vs_crba = rel(&id, &(m * ddq + arm.bias(&q, &dq)));

        let e = 1e-3;
        let m_dot_dq = fd4(|t| arm.inertia(&(q + dq * t)), e) * dq;
        let c = arm.coriolis_torque(&q, &dq);
        let ct = arm.coriolis_transpose_torque(&q, &dq);
        let skew = rel(&(c + ct), &m_dot_dq);

        let dt_dq = SVector::<f64, N>::from_fn(|i, _| {
            fd4(
                |t| {
                    let mut qt = q;
                    qt[i] += t;
                    SMatrix::<f64, 1, 1>::new(kinetic(arm, &qt, &dq))
                },
                e,
            )[0]
        });
        let lagrange = rel(&ct, &dt_dq);

        let dv_dq = SVector::<f64, N>::from_fn(|i, _| {
            fd4(
                |t| {
                    let mut qt = q;
                    qt[i] += t;
                    SMatrix::<f64, 1, 1>::new(potential(arm, &qt))
                },
                e,
            )[0]
        });
        let potential_gradient = rel(&Arm::gravity(arm, &q), &dv_dq);
        // The bias is the sum of its parts.
        assert!(rel(&arm.bias(&q, &dq), &(c + Arm::gravity(arm, &q))) < 1e-13);

        for (w, x) in worst
            .iter_mut()
            .zip([rnea_vs_crba, skew, lagrange, potential_gradient])
        {
            *w = w.max(x);
        }
    }
    worst
}

fn assert_identities<const N: usize>(name: &str, arm: &SerialArm<f64, N>, seed: u64) {
    let worst = check_identities(arm, seed);
    eprintln!(
        "{name}: worst relative errors [ID vs M q̈ + bias, Ṁq̇ vs (C + Cᵀ)q̇, Cᵀq̇ vs ∂T/∂q, \
         g vs ∂V/∂q]: {}",
        sci(&worst)
    );
    assert!(worst[0] < 1e-12, "{name}: inverse dynamics {:e}", worst[0]);
    assert!(worst[1] < 1e-7, "{name}: Ṁ = C + Cᵀ {:e}", worst[1]);
    assert!(worst[2] < 1e-7, "{name}: Cᵀ q̇ = ∂T/∂q {:e}", worst[2]);
    assert!(worst[3] < 1e-7, "{name}: g = ∂V/∂q {:e}", worst[3]);
}

#[test]
fn panda_like_chain_satisfies_the_identities() {
    assert_identities("panda", &panda::panda::<f64>(), 2);
}

#[test]
fn random_mixed_chain_satisfies_the_identities() {
    for seed in [3, 4, 5] {
        assert_identities("random", &random_chain::<f64>(seed), seed + 100);
    }
}

/// Integrates the unforced arm for 1 s by RK4 at h = 1e-4 and returns the
/// largest energy drift over the largest kinetic energy seen.
fn energy_drift<const N: usize>(
    arm: &SerialArm<f64, N>,
    q0: SVector<f64, N>,
    dq0: SVector<f64, N>,
) -> f64 {
    let (mut q, mut dq) = (q0, dq0);
    let zero = SVector::zeros();
    let energy =
        |q: &SVector<f64, N>, dq: &SVector<f64, N>| kinetic(arm, q, dq) + potential(arm, q);
    let e0 = energy(&q, &dq);
    let (mut drift, mut t_max) = (0.0f64, kinetic(arm, &q, &dq));
    for k in 1..=10_000 {
        (q, dq) = rk4(arm, &q, &dq, &zero, &zero, 1e-4);
        if k % 10 == 0 {
            drift = drift.max((energy(&q, &dq) - e0).abs());
            t_max = t_max.max(kinetic(arm, &q, &dq));
        }
    }
    eprintln!(
        "  (max T = {t_max:.3} J, |q(1 s) − q(0)| = {:.3})",
        (q - q0).amax()
    );
    drift / t_max
}

#[test]
fn forward_dynamics_conserves_energy() {
    let panda = panda::panda::<f64>();
    let q0 = SVector::from([0.3, -0.4, 0.5, -1.8, 0.6, 1.6, -0.7]);
    let dq0 = SVector::from([0.5, -0.6, 0.8, 0.7, -1.0, 1.2, 1.5]);
    let drift = energy_drift(&panda, q0, dq0);
    eprintln!("panda: energy drift over 1 s / max T = {drift:.2e}");
    assert!(drift < 1e-8, "panda: {drift:e}");

    let chain = random_chain::<f64>(3);
    let q0 = SVector::from([0.3, 0.1, -0.5, 1.0, -0.2, 2.0]);
    let dq0 = SVector::from([0.5, -0.3, 0.8, -0.7, 0.2, 1.0]);
    let drift = energy_drift(&chain, q0, dq0);
    eprintln!("random chain: energy drift over 1 s / max T = {drift:.2e}");
    assert!(drift < 1e-8, "random chain: {drift:e}");
}

/// The worst relative difference of f32 from f64 over 200 states.
fn precision_gap<const N: usize>(
    a64: &SerialArm<f64, N>,
    a32: &SerialArm<f32, N>,
    seed: u64,
) -> [f64; 5] {
    let mut rng = Rng(seed);
    let mut worst = [0.0f64; 5];
    let up = |v: SMatrix<f32, N, 1>| v.map(f64::from);
    for _ in 0..200 {
        let (q, dq, _) = state(a64, &mut rng);
        let (q32, dq32) = (q.map(|x| x as f32), dq.map(|x| x as f32));
        // Compare at the f32 state, so that only the arithmetic differs.
        let (q, dq) = (up(q32), up(dq32));
        let gaps = [
            rel(&a32.inertia(&q32).map(f64::from), &a64.inertia(&q)),
            rel(&up(a32.bias(&q32, &dq32)), &a64.bias(&q, &dq)),
            rel(&up(Arm::gravity(a32, &q32)), &Arm::gravity(a64, &q)),
            rel(
                &up(a32.coriolis_torque(&q32, &dq32)),
                &a64.coriolis_torque(&q, &dq),
            ),
            rel(
                &up(a32.coriolis_transpose_torque(&q32, &dq32)),
                &a64.coriolis_transpose_torque(&q, &dq),
            ),
        ];
        for (w, g) in worst.iter_mut().zip(gaps) {
            *w = w.max(g);
        }
    }
    worst
}

#[test]
fn f32_agrees_with_f64() {
    let gaps = precision_gap(&panda::panda::<f64>(), &panda::panda::<f32>(), 6);
    eprintln!("panda f32 vs f64 [M, bias, g, Cq̇, Cᵀq̇]: {}", sci(&gaps));
    assert!(gaps.iter().all(|&g| g < 1e-4), "{gaps:?}");
    let gaps = precision_gap(&random_chain::<f64>(3), &random_chain::<f32>(3), 7);
    eprintln!(
        "random chain f32 vs f64 [M, bias, g, Cq̇, Cᵀq̇]: {}",
        sci(&gaps)
    );
    assert!(gaps.iter().all(|&g| g < 1e-4), "{gaps:?}");
}

#[test]
fn inertia_bounds_enclose_the_sampled_spectra() {
    // Sampled, not rigorous: but at fresh random states within the limits
    // the spectrum must lie well inside the widened bounds.
    let arm = panda::panda::<f64>();
    let b = arm.inertia_bounds();
    assert!(0.0 < b.lower && b.lower < b.upper);
    let mut rng = Rng(8);
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for _ in 0..2000 {
        let (q, _, _) = state(&arm, &mut rng);
        let e = arm.inertia(&q).symmetric_eigenvalues();
        lo = lo.min(e.min());
        hi = hi.max(e.max());
    }
    eprintln!(
        "panda: sampled extremes [{:.5}, {:.5}] (bounds [{:.5}, {:.5}]), 2000 random states \
         [{lo:.5}, {hi:.5}]",
        b.lower / 0.8,
        b.upper / 1.25,
        b.lower,
        b.upper
    );
    assert!(b.lower <= lo && hi <= b.upper);
}

// ----------------------------------------------- 3. Denavit–Hartenberg

fn rz(t: f64) -> Matrix4<f64> {
    let (s, c) = t.sin_cos();
    Matrix4::new(
        c, -s, 0.0, 0.0, s, c, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
    )
}
fn rx(t: f64) -> Matrix4<f64> {
    let (s, c) = t.sin_cos();
    Matrix4::new(
        1.0, 0.0, 0.0, 0.0, 0.0, c, -s, 0.0, 0.0, s, c, 0.0, 0.0, 0.0, 0.0, 1.0,
    )
}
fn tz(d: f64) -> Matrix4<f64> {
    Matrix4::new_translation(&Vector3::new(0.0, 0.0, d))
}
fn tx(a: f64) -> Matrix4<f64> {
    Matrix4::new_translation(&Vector3::new(a, 0.0, 0.0))
}

/// The textbook product up to and including row i, as homogeneous matrices.
fn textbook<const N: usize>(
    rows: &[DhRow<f64>; N],
    convention: DhConvention,
    q: &SVector<f64, N>,
) -> [Matrix4<f64>; N] {
    let mut t = Matrix4::identity();
    core::array::from_fn(|i| {
        let r = &rows[i];
        let (theta, d) = match r.kind {
            JointKind::Revolute => (r.theta + q[i], r.d),
            JointKind::Prismatic => (r.theta, r.d + q[i]),
        };
        let link = match convention {
            DhConvention::Standard => rz(theta) * tz(d) * tx(r.a) * rx(r.alpha),
            DhConvention::Modified => rx(r.alpha) * tx(r.a) * rz(theta) * tz(d),
        };
        t *= link;
        t
    })
}

fn random_table(rng: &mut Rng) -> [DhRow<f64>; 6] {
    let pi = std::f64::consts::PI;
    core::array::from_fn(|i| DhRow {
        a: rng.uniform(-0.4, 0.4),
        alpha: rng.uniform(-pi, pi),
        d: rng.uniform(-0.4, 0.4),
        theta: rng.uniform(-pi, pi),
        kind: KINDS[i],
    })
}

fn dh_bodies(rng: &mut Rng) -> [Body<f64>; 6] {
    core::array::from_fn(|_| {
        let m = rng.uniform(0.5, 3.0);
        let [a, b, c]: [f64; 3] = rng.vector::<3>(0.05, 0.3).into();
        let r = rotation(rng.vector::<3>(-3.0, 3.0));
        let diag = Vector3::new(b * b + c * c, a * a + c * c, a * a + b * b) * (m / 12.0);
        Body::new(
            m,
            rng.vector(-0.1, 0.1),
            r * Matrix3::from_diagonal(&diag) * r.transpose(),
        )
    })
}

#[test]
fn dh_tables_match_the_textbook_products() {
    let mut rng = Rng(9);
    let mut worst = 0.0f64;
    for _ in 0..20 {
        let rows = random_table(&mut rng);
        let bodies = dh_bodies(&mut rng);
        for convention in [DhConvention::Standard, DhConvention::Modified] {
            let arm = SerialArm::from_dh(rows, convention, bodies, Vector3::new(0.0, 0.0, -9.81))
                .unwrap();
            for _ in 0..20 {
                let q = rng.vector::<6>(-3.0, 3.0);
                let expected = textbook(&rows, convention, &q);
                for (i, t) in expected.iter().enumerate() {
                    // Row i's own transform, and the body frame's relation to DH frame i.
                    let offset = match convention {
                        DhConvention::Modified => Matrix4::identity(),
                        DhConvention::Standard => tx(rows[i].a) * rx(rows[i].alpha),
                    };
                    let got = arm.body_pose(&q, i).unwrap().to_homogeneous() * offset;
                    worst = worst.max((got - t).amax());
                    let row = rows[i].transform(q[i], convention).to_homogeneous();
                    let before = if i == 0 {
                        Matrix4::identity()
                    } else {
                        expected[i - 1]
                    };
                    worst = worst.max((before * row - t).amax());
                }
                let tip = arm.tip_pose(&q).to_homogeneous();
                worst = worst.max((tip - expected[5]).amax());
            }
        }
    }
    eprintln!("DH: worst forward-kinematics error {worst:.2e}");
    assert!(worst < 1e-12, "{worst:e}");
}

/// The kinetic and potential energy from the textbook frames alone, with
/// each body's inertial parameters in DH frame i (velocities by central
/// differences of the poses).
fn textbook_energies<const N: usize>(
    rows: &[DhRow<f64>; N],
    convention: DhConvention,
    bodies: &[Body<f64>; N],
    gravity: &Vector3<f64>,
    q: &SVector<f64, N>,
    dq: &SVector<f64, N>,
) -> (f64, f64) {
    let e = 1e-5;
    let now = textbook(rows, convention, q);
    let ahead = textbook(rows, convention, &(q + dq * e));
    let behind = textbook(rows, convention, &(q - dq * e));
    let (mut t, mut v) = (0.0, 0.0);
    for i in 0..N {
        let b = &bodies[i];
        let r = now[i].fixed_view::<3, 3>(0, 0).into_owned();
        let p = |m: &Matrix4<f64>| m.fixed_view::<3, 3>(0, 0) * b.com + m.fixed_view::<3, 1>(0, 3);
        let com_velocity = (p(&ahead[i]) - p(&behind[i])) / (2.0 * e);
        let r_dot =
            (ahead[i].fixed_view::<3, 3>(0, 0) - behind[i].fixed_view::<3, 3>(0, 0)) / (2.0 * e);
        let w = r_dot * r.transpose(); // [ω]×
        let omega = Vector3::new(w[(2, 1)], w[(0, 2)], w[(1, 0)]);
        let inertia = r * b.inertia * r.transpose();
        t += 0.5 * b.mass * com_velocity.norm_squared() + 0.5 * omega.dot(&(inertia * omega));
        v -= b.mass * gravity.dot(&p(&now[i]));
    }
    (t, v)
}

#[test]
fn dh_bodies_sit_in_the_frames_that_move_with_their_joints() {
    // Both conventions: the energies computed from the textbook frames, with
    // the inertials in DH frame i, are the arm's ½ q̇ᵀ M q̇ and its V.
    let mut rng = Rng(10);
    let gravity = Vector3::new(0.3, -0.2, -9.81);
    let mut worst = 0.0f64;
    for _ in 0..10 {
        let rows = random_table(&mut rng);
        let bodies = dh_bodies(&mut rng);
        for convention in [DhConvention::Standard, DhConvention::Modified] {
            let arm = SerialArm::from_dh(rows, convention, bodies, gravity).unwrap();
            for _ in 0..10 {
                let q = rng.vector::<6>(-3.0, 3.0);
                let dq = rng.vector::<6>(-2.0, 2.0);
                let (t, v) = textbook_energies(&rows, convention, &bodies, &gravity, &q, &dq);
                let t_arm = kinetic(&arm, &q, &dq);
                worst = worst.max((t - t_arm).abs() / t_arm);
                worst = worst.max((v - potential(&arm, &q)).abs() / v.abs().max(1.0));
            }
        }
    }
    eprintln!("DH: worst relative energy difference {worst:.2e}");
    assert!(worst < 1e-8, "{worst:e}");
}

#[test]
fn panda_flange_at_zero() {
    // The published kinematics put the flange at (0.088, 0, 0.926) m at q = 0.
    let p = panda::panda::<f64>().tip_pose(&SVector::zeros());
    let expected = Vector3::new(0.088, 0.0, 0.926);
    assert!(
        (p.translation() - expected).amax() < 1e-12,
        "{}",
        p.translation()
    );
}

// ----------------------------------------------- 4. validation

/// Asserts that `result` is an `InvalidParameter` naming `name` (and the
/// joint, if given) with a value that satisfies `value`.
#[track_caller]
fn refused<A: core::fmt::Debug>(
    result: Result<A, Error>,
    name: &str,
    joint: Option<usize>,
    value: impl Fn(f64) -> bool,
) {
    let e = result.expect_err("must be refused");
    assert!(matches!(e, Error::InvalidParameter { .. }), "{e:?}");
    assert_eq!(e.argument(), Some(name), "{e}");
    assert_eq!(e.joint(), joint, "{e}");
    assert!(value(e.value().unwrap()), "{e}");
    let text = e.to_string();
    let expected = match joint {
        Some(i) => format!("{name}[{i}] = "),
        None => format!("{name} = "),
    };
    assert!(text.starts_with(&expected), "{text}");
}

fn two_joints() -> [Joint<f64>; 2] {
    [
        Joint::revolute(Transform::identity(), Vector3::z()),
        Joint::revolute(
            Transform::from_xyz_rpy(Vector3::new(0.3, 0.0, 0.0), Vector3::zeros()).unwrap(),
            Vector3::z(),
        ),
    ]
}

fn two_bodies() -> [Body<f64>; 2] {
    let i = Matrix3::from_diagonal(&Vector3::new(0.01, 0.02, 0.025));
    [
        Body::new(1.0, Vector3::new(0.15, 0.0, 0.0), i),
        Body::new(0.5, Vector3::new(0.1, 0.0, 0.0), i),
    ]
}

const G: Vector3<f64> = Vector3::new(0.0, 0.0, -9.81);

#[test]
fn every_bad_parameter_is_refused_by_name() {
    let build = |j: [Joint<f64>; 2], b: [Body<f64>; 2]| SerialArm::new(j, b, G);
    assert!(build(two_joints(), two_bodies()).is_ok());

    // Origins: a pose computed from a non-finite q is not a valid origin.
    let arm = build(two_joints(), two_bodies()).unwrap();
    let mut j = two_joints();
    j[1].origin = arm.body_pose(&Vector2::new(f64::NAN, 0.0), 0).unwrap();
    refused(build(j, two_bodies()), "origin", Some(1), f64::is_nan);

    // Axes.
    let mut j = two_joints();
    j[1].axis = Vector3::zeros();
    refused(build(j, two_bodies()), "axis", Some(1), |v| v == 0.0);
    let mut j = two_joints();
    j[0].axis = Vector3::new(0.0, f64::NAN, 1.0);
    refused(build(j, two_bodies()), "axis", Some(0), f64::is_nan);
    // A huge or tiny axis is normalized without overflow.
    let mut j = two_joints();
    j[0].axis = Vector3::new(0.0, 0.0, 1e300);
    j[1].axis = Vector3::new(0.0, 0.0, 1e-310);
    let arm = build(j, two_bodies()).unwrap();
    assert_eq!(arm.joints()[0].axis, Vector3::z());
    assert_eq!(arm.joints()[1].axis, Vector3::z());

    // Masses, centres of mass and inertias.
    let with_body = |i: usize, f: &dyn Fn(&mut Body<f64>)| {
        let mut b = two_bodies();
        f(&mut b[i]);
        build(two_joints(), b)
    };
    refused(with_body(1, &|b| b.mass = -1.0), "mass", Some(1), |v| {
        v == -1.0
    });
    refused(
        with_body(0, &|b| b.mass = f64::INFINITY),
        "mass",
        Some(0),
        |v| v == f64::INFINITY,
    );
    refused(
        with_body(0, &|b| b.mass = f64::NAN),
        "mass",
        Some(0),
        f64::is_nan,
    );
    refused(
        with_body(1, &|b| b.com.y = f64::NAN),
        "com",
        Some(1),
        f64::is_nan,
    );
    refused(
        with_body(0, &|b| b.inertia[(1, 2)] = f64::INFINITY),
        "inertia",
        Some(0),
        |v| v.is_infinite(),
    );
    refused(
        with_body(1, &|b| b.inertia[(0, 1)] = 0.001),
        "inertia",
        Some(1),
        |v| v == 0.001,
    );
    refused(
        with_body(0, &|b| {
            b.inertia = Matrix3::from_diagonal(&Vector3::new(-0.01, 0.02, 0.025))
        }),
        "inertia",
        Some(0),
        |v| (v + 0.01).abs() < 1e-15,
    );
    refused(
        with_body(1, &|b| {
            b.inertia = Matrix3::from_diagonal(&Vector3::new(0.01, 0.01, 0.05))
        }),
        "inertia",
        Some(1),
        |v| (v + 0.03).abs() < 1e-15,
    );
    refused(with_body(1, &|b| b.mass = 0.0), "inertia", Some(1), |v| {
        v == 0.025
    });
    // Massless bodies and point masses are fine (body 1 still gives joint 0
    // inertia; a massless last body would leave joint 1 moving nothing).
    assert!(with_body(0, &|b| *b = Body::massless()).is_ok());
    assert!(with_body(1, &|b| b.inertia = Matrix3::zeros()).is_ok());
    // A thin rod sits on the triangle inequality's edge.
    assert!(
        with_body(1, &|b| b.inertia =
            Matrix3::from_diagonal(&Vector3::new(0.0, 0.02, 0.02)))
        .is_ok()
    );

    // Gravity, armature, limits.
    refused(
        SerialArm::new(two_joints(), two_bodies(), Vector3::new(0.0, f64::NAN, 0.0)),
        "gravity",
        None,
        f64::is_nan,
    );
    let arm = build(two_joints(), two_bodies()).unwrap();
    refused(
        arm.clone().with_armature(Vector2::new(0.0, -0.1)),
        "armature",
        Some(1),
        |v| v == -0.1,
    );
    refused(
        arm.clone().with_armature(Vector2::new(f64::NAN, 0.0)),
        "armature",
        Some(0),
        f64::is_nan,
    );
    let limits = |l: JointLimits<f64>| [JointLimits::unlimited(), l];
    refused(
        arm.clone()
            .with_limits(limits(JointLimits::position(1.0, 1.0))),
        "upper",
        Some(1),
        |v| v == 1.0,
    );
    refused(
        arm.clone()
            .with_limits(limits(JointLimits::position(1.0, -1.0))),
        "upper",
        Some(1),
        |v| v == -1.0,
    );
    refused(
        arm.clone()
            .with_limits(limits(JointLimits::position(f64::NAN, 1.0))),
        "lower",
        Some(1),
        f64::is_nan,
    );
    refused(
        arm.clone()
            .with_limits(limits(JointLimits::position(f64::INFINITY, f64::INFINITY))),
        "lower",
        Some(1),
        |v| v == f64::INFINITY,
    );
    refused(
        arm.clone()
            .with_limits(limits(JointLimits::new(-1.0, 1.0, 0.0, 1.0))),
        "velocity",
        Some(1),
        |v| v == 0.0,
    );
    refused(
        arm.clone()
            .with_limits(limits(JointLimits::new(-1.0, 1.0, 1.0, -2.0))),
        "effort",
        Some(1),
        |v| v == -2.0,
    );
    refused(
        arm.clone()
            .with_limits(limits(JointLimits::new(-1.0, 1.0, f64::NAN, 1.0))),
        "velocity",
        Some(1),
        f64::is_nan,
    );
    assert!(
        arm.clone()
            .with_limits(limits(JointLimits::new(
                -1.0,
                f64::INFINITY,
                f64::INFINITY,
                f64::INFINITY
            )))
            .is_ok()
    );

    // Transforms.
    refused(
        Transform::new(Matrix3::identity() * 1.01, Vector3::zeros()),
        "rotation",
        None,
        |v| v > 0.02,
    );
    refused(
        Transform::new(-Matrix3::<f64>::identity(), Vector3::zeros()),
        "rotation",
        None,
        |v| v == -1.0,
    );
    refused(
        Transform::new(Matrix3::identity(), Vector3::new(0.0, f64::NAN, 0.0)),
        "translation",
        None,
        f64::is_nan,
    );
    refused(
        Transform::from_xyz_rpy(Vector3::zeros(), Vector3::new(f64::INFINITY, 0.0, 0.0)),
        "rpy",
        None,
        |v| v.is_infinite(),
    );
    refused(
        Transform::from_xyz_rpy(Vector3::new(f64::NAN, 0.0, 0.0), Vector3::zeros()),
        "xyz",
        None,
        f64::is_nan,
    );
    // A rotation typed with six digits (cos 30° ≈ 0.866025) is accepted and
    // made exactly rigid.
    let (c, s) = (0.866025, 0.5);
    let t = Transform::new(
        Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0),
        Vector3::zeros(),
    )
    .unwrap();
    assert!((t.rotation().transpose() * t.rotation() - Matrix3::identity()).amax() < 1e-15);

    // Denavit–Hartenberg rows.
    let mut rows = panda::rows::<f64>();
    rows[3].alpha = f64::NAN;
    refused(
        SerialArm::from_dh(rows, DhConvention::Modified, panda::bodies(), G),
        "alpha",
        Some(3),
        f64::is_nan,
    );
    let mut bodies = panda::bodies::<f64>();
    bodies[5].mass = -3.0;
    refused(
        SerialArm::from_dh(panda::rows(), DhConvention::Standard, bodies, G),
        "mass",
        Some(5),
        |v| v == -3.0,
    );

    // No joints at all.
    refused(SerialArm::<f64, 0>::new([], [], G), "joints", None, |v| {
        v == 0.0
    });
}

#[test]
fn a_chain_with_a_singular_inertia_is_refused() {
    // Every body massless: M = 0.
    refused(
        SerialArm::new(two_joints(), [Body::massless(); 2], G),
        "joint",
        Some(0),
        |v| v <= 0.0,
    );
    // The only mass is a point on joint 0's axis: joint 0 moves nothing.
    let on_axis = [
        Body::massless(),
        Body::new(1.0, Vector3::new(-0.3, 0.0, 0.2), Matrix3::zeros()),
    ];
    refused(
        SerialArm::new(two_joints(), on_axis, G),
        "joint",
        Some(0),
        |v| v <= 0.0,
    );
    // Two coincident revolute joints: column 1 of M equals column 0.
    let coincident = [
        Joint::revolute(Transform::identity(), Vector3::z()),
        Joint::revolute(Transform::identity(), Vector3::z() * 3.0),
    ];
    let bodies = [Body::massless(), two_bodies()[1]];
    refused(
        SerialArm::new(coincident, bodies, G),
        "joint",
        Some(1),
        |v| v.abs() < 1e-15,
    );
    // Armature makes both chains regular.
    let unlimited = [JointLimits::unlimited(); 2];
    assert!(
        SerialArm::from_parts(two_joints(), on_axis, G, Vector2::new(0.01, 0.0), unlimited).is_ok()
    );
    assert!(
        SerialArm::from_parts(coincident, bodies, G, Vector2::new(0.0, 0.01), unlimited).is_ok()
    );
    // A mass too large for the arithmetic.
    let mut heavy = two_bodies();
    heavy[0].mass = 1e300;
    heavy[0].com.x = 1e5;
    let e = SerialArm::new(two_joints(), heavy, G).unwrap_err();
    assert!(matches!(e, Error::NotPositiveDefinite { .. }), "{e}");
}

/// One arm for the property tests, built once.
fn shared_panda() -> &'static SerialArm<f64, 7> {
    static ARM: OnceLock<SerialArm<f64, 7>> = OnceLock::new();
    ARM.get_or_init(panda::panda)
}

/// Calls every method; none may panic.
fn exercise<T: Scalar, const N: usize>(
    arm: &SerialArm<T, N>,
    q: &SVector<T, N>,
    dq: &SVector<T, N>,
    ddq: &SVector<T, N>,
) {
    let _ = arm.inertia(q);
    let _ = arm.inertia_and_inverse(q);
    let _ = arm.bias(q, dq);
    let _ = Arm::gravity(arm, q);
    let _ = arm.coriolis_torque(q, dq);
    let _ = arm.coriolis_transpose_torque(q, dq);
    let _ = arm.inverse_dynamics(q, dq, ddq);
    let _ = arm.forward_dynamics(q, dq, ddq, dq);
    let _ = arm.tip_pose(q);
    let _ = arm.body_poses(q);
    for i in 0..N + 2 {
        let _ = arm.body_pose(q, i);
    }
}

#[test]
fn special_values_do_not_panic() {
    let arm = shared_panda();
    let arm32 = panda::panda::<f32>();
    for x in [
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::MAX,
        -f64::MAX,
        1e-310,
        0.0,
        -0.0,
        1e200,
    ] {
        let v = SVector::repeat(x);
        exercise(arm, &v, &v, &v);
        exercise(arm, &SVector::zeros(), &v, &v);
        let v32 = v.map(|x| x as f32);
        exercise(&arm32, &v32, &v32, &v32);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_bit_patterns_do_not_panic(
        q in proptest::array::uniform7(any::<u64>()),
        dq in proptest::array::uniform7(any::<u64>()),
        ddq in proptest::array::uniform7(any::<u64>()),
    ) {
        let bits = |a: [u64; 7]| SVector::from(a.map(f64::from_bits));
        exercise(shared_panda(), &bits(q), &bits(dq), &bits(ddq));
    }
}

// ----------------------------------------------- 6. an observer on the chain

#[test]
fn chen_observer_converges_on_the_panda_like_chain() {
    let arm = panda::panda::<f64>();
    let c = 100.0;
    let mut obs = ChenObserver::new(
        arm.clone(),
        Gain::new(SMatrix::<f64, 7, 7>::identity() * c).unwrap(),
        1e-3,
        Method::Foh,
    )
    .unwrap();
    // The slowest mode of ė = −c M⁻¹ e decays at c / λmax(M).
    let slowest = arm.inertia_bounds().upper / c;
    let d = SVector::from([2.0, -1.5, 1.0, -0.8, 0.3, -0.2, 0.1]);
    let q_ref = |t: f64| {
        SVector::from_fn(|i, _| {
            let mid = 0.5 * (arm.limits()[i].lower + arm.limits()[i].upper);
            mid + 0.3 * (1.3 * t + i as f64).sin()
        })
    };
    let (mut q, mut dq) = (q_ref(0.0), SVector::zeros());
    let mut u_previous = SVector::zeros();
    let steps = 1000;
    let mut worst_late = 0.0f64;
    for k in 0..steps {
        let t = k as f64 * 1e-3;
        let d_hat = obs.step(q, dq, u_previous).unwrap();
        if t > 10.0 * slowest {
            worst_late = worst_late.max((d_hat - d).amax());
        }
        // Gravity compensation and a PD law toward a moving reference.
        let u = Arm::gravity(&arm, &q) + (q_ref(t) - q) * 50.0 - dq * 10.0;
        for _ in 0..10 {
            (q, dq) = rk4(&arm, &q, &dq, &u, &d, 1e-4);
        }
        u_previous = u;
    }
    eprintln!(
        "observer: slowest time constant {slowest:.3} s; worst |d̂ − d| after 10 of them = {worst_late:.2e} \
         (|d| = {:.1})",
        d.amax()
    );
    assert!(10.0 * slowest < 0.5);
    assert!(worst_late < 1e-2 * d.amax(), "{worst_late:e}");
}

// ------------------------------------- the norm that plans the exact step

/// The sampled bound on ‖M(q)⁻¹‖₁ that plans the exact step's exponential
/// holds at 2000 other configurations within the limits, and is tighter
/// than the eigenvalue bound √N / λmin it replaces.
#[test]
fn the_inverse_inertia_norm_bound_holds_away_from_its_sample() {
    let arm = panda::panda::<f64>();
    let bound = arm.inverse_inertia_norm_bound();
    let mut rng = Rng(11);
    let mut largest: f64 = 0.0;
    for _ in 0..2000 {
        let (q, _, _) = state(&arm, &mut rng);
        let inv = arm.inertia(&q).try_inverse().unwrap();
        let norm1 = (0..7)
            .map(|j| inv.column(j).iter().map(|x| x.abs()).sum::<f64>())
            .fold(0.0, f64::max);
        largest = largest.max(norm1);
    }
    assert!(largest <= bound, "‖M⁻¹‖₁ = {largest} > bound {bound}");
    // Within the 1.25 margin of the largest seen: not vacuous.
    assert!(bound <= 1.3 * largest, "bound {bound} far above {largest}");
    let eigen = 7f64.sqrt() / arm.inertia_bounds().lower;
    assert!(bound < eigen, "bound {bound} ≥ √N/λmin = {eigen}");
}

// ----------------------------------- the momentum observer's model terms

/// The one-pass P = M q̇ and β = g − Cᵀ q̇ agree with M from CRBA, g and
/// Cᵀ q̇ from their own recursions, on the Panda-like arm and on random
/// chains with prismatic joints.
#[test]
fn momentum_and_drift_in_one_pass_match_their_parts() {
    fn check<const N: usize>(name: &str, arm: &SerialArm<f64, N>, seed: u64) {
        let mut rng = Rng(seed);
        let (mut worst_p, mut worst_b) = (0.0f64, 0.0f64);
        for _ in 0..300 {
            let (q, dq, _) = state(arm, &mut rng);
            let (p, beta) = arm.momentum_and_drift(&q, &dq);
            let p_ref = arm.inertia(&q) * dq;
            let beta_ref = Arm::gravity(arm, &q) - arm.coriolis_transpose_torque(&q, &dq);
            worst_p = worst_p.max(rel(&p, &p_ref));
            worst_b = worst_b.max(rel(&beta, &beta_ref));
        }
        assert!(
            worst_p <= 1e-13 && worst_b <= 1e-13,
            "{name}: P {worst_p:.1e}, β {worst_b:.1e}"
        );
    }
    check("panda", &panda::panda::<f64>(), 21);
    for seed in [3, 4, 5] {
        check("random", &random_chain::<f64>(seed), seed + 30);
    }
}

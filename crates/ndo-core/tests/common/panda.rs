//! A 7-joint arm shaped like a Franka Emika Panda, shared by the serial-chain
//! tests and benchmark.
//!
//! The kinematics are the Panda's published modified (Craig) DH parameters,
//! and the joint limits its published ones. The inertial parameters (masses
//! of a few kg, centres of mass a few cm off the joint frames, box-like
//! inertias) and the armature are illustrative only: plausible for an arm
//! of this size, not the Panda's.

use ndo_core::nalgebra::{Matrix3, SVector, Vector3};
use ndo_core::{Body, DhConvention, DhRow, JointLimits, Scalar, SerialArm, Transform};

/// Modified DH: a_{i−1}, d_i, α_{i−1} per joint (θ offsets 0).
const A: [f64; 7] = [0.0, 0.0, 0.0, 0.0825, -0.0825, 0.0, 0.088];
const D: [f64; 7] = [0.333, 0.0, 0.316, 0.0, 0.384, 0.0, 0.0];
const HALF_PI: f64 = core::f64::consts::FRAC_PI_2;
const ALPHA: [f64; 7] = [0.0, -HALF_PI, HALF_PI, HALF_PI, -HALF_PI, HALF_PI, HALF_PI];

/// Illustrative inertials: mass (kg), centre of mass in DH frame i (m), and
/// the box (m) whose uniform density gives the inertia about the centre.
const MASS: [f64; 7] = [3.5, 3.0, 3.0, 2.5, 2.5, 1.5, 0.7];
const COM: [[f64; 3]; 7] = [
    [0.0, -0.03, -0.08],
    [0.0, -0.07, 0.03],
    [0.04, 0.03, -0.06],
    [-0.04, 0.08, 0.03],
    [0.0, 0.04, -0.11],
    [0.05, -0.01, 0.0],
    [0.0, 0.0, 0.08],
];
const BOX: [[f64; 3]; 7] = [
    [0.14, 0.16, 0.30],
    [0.14, 0.26, 0.14],
    [0.13, 0.13, 0.26],
    [0.13, 0.24, 0.13],
    [0.12, 0.14, 0.30],
    [0.16, 0.10, 0.10],
    [0.10, 0.10, 0.06],
];
/// Reflected rotor inertia, kg·m² (illustrative).
const ARMATURE: [f64; 7] = [0.08, 0.08, 0.06, 0.06, 0.03, 0.03, 0.02];
/// The Panda's position limits (rad), speed limits (rad/s), efforts (N·m).
const LOWER: [f64; 7] = [
    -2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973,
];
const UPPER: [f64; 7] = [2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973];
const SPEED: [f64; 7] = [2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61];
const EFFORT: [f64; 7] = [87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0];
/// The flange: 0.107 m along z of DH frame 7.
const FLANGE: f64 = 0.107;

/// The DH table.
pub fn rows<T: Scalar>() -> [DhRow<T>; 7] {
    core::array::from_fn(|i| DhRow::revolute(T::of(A[i]), T::of(ALPHA[i]), T::of(D[i]), T::zero()))
}

/// The bodies, in DH frame i.
pub fn bodies<T: Scalar>() -> [Body<T>; 7] {
    core::array::from_fn(|i| {
        let m = MASS[i];
        let [a, b, c] = BOX[i];
        let k = m / 12.0;
        let inertia = Matrix3::from_diagonal(&Vector3::new(
            k * (b * b + c * c),
            k * (a * a + c * c),
            k * (a * a + b * b),
        ));
        Body::new(
            T::of(m),
            Vector3::from(COM[i]).map(T::of),
            inertia.map(T::of),
        )
    })
}

/// The Panda-like arm: gravity (0, 0, −9.81), armature, the Panda's limits
/// and its flange as the tip.
pub fn panda<T: Scalar>() -> SerialArm<T, 7> {
    let limits = core::array::from_fn(|i| {
        JointLimits::new(
            T::of(LOWER[i]),
            T::of(UPPER[i]),
            T::of(SPEED[i]),
            T::of(EFFORT[i]),
        )
    });
    let flange = Transform::from_xyz_rpy(
        Vector3::new(T::zero(), T::zero(), T::of(FLANGE)),
        Vector3::zeros(),
    )
    .unwrap();
    SerialArm::from_dh(
        rows(),
        DhConvention::Modified,
        bodies(),
        Vector3::new(0.0, 0.0, -9.81).map(T::of),
    )
    .unwrap()
    .with_armature(SVector::from(ARMATURE).map(T::of))
    .unwrap()
    .with_limits(limits)
    .unwrap()
    .with_tip(flange)
}

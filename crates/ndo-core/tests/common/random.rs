//! Random chains and states from a fixed seed, and the relative error the
//! serial-chain tests measure with.
#![allow(dead_code)]

use ndo_core::nalgebra::{Matrix3, SMatrix, SVector, Vector3};
use ndo_core::{Body, Joint, JointKind, JointLimits, Scalar, SerialArm, Transform};

/// SplitMix64: a small, fixed-seed generator, so every run sees the same
/// states.
pub struct Rng(pub u64);

impl Rng {
    pub fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((self.next() >> 11) as f64 / (1u64 << 53) as f64)
    }
    pub fn vector<const D: usize>(&mut self, lo: f64, hi: f64) -> SVector<f64, D> {
        SVector::from_fn(|_, _| self.uniform(lo, hi))
    }
}
pub const PRISMATIC_TRAVEL: f64 = 0.4;

/// A rotation from roll, pitch and yaw.
pub fn rotation(rpy: Vector3<f64>) -> Matrix3<f64> {
    *Transform::from_xyz_rpy(Vector3::zeros(), rpy)
        .unwrap()
        .rotation()
}

/// A random chain with the joints `kinds`, arbitrary (unnormalized) axes,
/// origins and inertias, armature on some joints and gravity off the axes.
pub fn random_chain<T: Scalar, const N: usize>(
    seed: u64,
    kinds: [JointKind; N],
) -> SerialArm<T, N> {
    let mut rng = Rng(seed);
    let pi = std::f64::consts::PI;
    let joints: [Joint<T>; N] = core::array::from_fn(|i| {
        let xyz = rng.vector::<3>(-0.3, 0.3);
        let rpy = rng.vector::<3>(-pi, pi);
        let axis = rng.vector::<3>(-1.0, 1.0) * 2.0;
        let origin = Transform::new(rotation(rpy).map(T::of), xyz.map(T::of)).unwrap();
        Joint {
            kind: kinds[i],
            origin,
            axis: axis.map(T::of),
        }
    });
    let bodies: [Body<T>; N] = core::array::from_fn(|_| {
        let m = rng.uniform(0.5, 3.0);
        let com = rng.vector::<3>(-0.1, 0.1);
        let [a, b, c]: [f64; 3] = rng.vector::<3>(0.05, 0.3).into();
        let r = rotation(rng.vector::<3>(-pi, pi));
        let diag = Vector3::new(b * b + c * c, a * a + c * c, a * a + b * b) * (m / 12.0);
        let inertia = r * Matrix3::from_diagonal(&diag) * r.transpose();
        Body::new(T::of(m), com.map(T::of), inertia.map(T::of))
    });
    let limits = core::array::from_fn(|i| match kinds[i] {
        JointKind::Prismatic => {
            JointLimits::position(T::of(-PRISMATIC_TRAVEL), T::of(PRISMATIC_TRAVEL))
        }
        JointKind::Revolute => JointLimits::unlimited(),
    });
    let armature = SVector::from_fn(|i, _| T::of([0.02, 0.0, 0.01, 0.0, 0.0, 0.03][i % 6]));
    SerialArm::from_parts(
        joints,
        bodies,
        Vector3::new(0.5, -1.0, -9.81).map(T::of),
        armature,
        limits,
    )
    .unwrap()
}

/// A state within the arm's ranges: revolute joints over [−π, π] (or their
/// limits), prismatic ones within their limits.
pub fn state<const N: usize>(
    arm: &SerialArm<f64, N>,
    rng: &mut Rng,
) -> (SVector<f64, N>, SVector<f64, N>, SVector<f64, N>) {
    let q = SVector::from_fn(|i, _| {
        let l = &arm.limits()[i];
        let (lo, hi) = if l.lower.is_finite() && l.upper.is_finite() {
            (l.lower, l.upper)
        } else {
            (-std::f64::consts::PI, std::f64::consts::PI)
        };
        rng.uniform(lo, hi)
    });
    (q, rng.vector(-2.0, 2.0), rng.vector(-5.0, 5.0))
}

/// |a − b| over the larger of |a| and |b|, entrywise maxima.
pub fn rel<const R: usize, const C: usize>(a: &SMatrix<f64, R, C>, b: &SMatrix<f64, R, C>) -> f64 {
    let scale = a.amax().max(b.amax());
    if scale == 0.0 {
        0.0
    } else {
        (a - b).amax() / scale
    }
}

/// The fourth-order central difference of f at 0 with step e.
pub fn fd4<const R: usize, const C: usize>(
    f: impl Fn(f64) -> SMatrix<f64, R, C>,
    e: f64,
) -> SMatrix<f64, R, C> {
    (f(-2.0 * e) - f(-e) * 8.0 + f(e) * 8.0 - f(2.0 * e)) / (12.0 * e)
}

/// Five revolute and two prismatic joints.
pub const MIXED_KINDS: [JointKind; 7] = [
    JointKind::Revolute,
    JointKind::Prismatic,
    JointKind::Revolute,
    JointKind::Revolute,
    JointKind::Prismatic,
    JointKind::Revolute,
    JointKind::Revolute,
];

//! The few spatial-algebra operations the chain algorithms need, on pairs of
//! 3-D vectors (R. Featherstone, *Rigid Body Dynamics Algorithms*, Springer
//! 2008, ch. 2; "RBDA" below).
//!
//! Every spatial vector here is expressed in coordinates with the base's
//! orientation and an origin at some reference point P (the joint point of
//! the body at hand): a fixed frame that coincides with the base frame moved
//! to P. Changing P is a pure translation, so the Plücker transforms between
//! neighbouring bodies (RBDA Table 2.2, `xlt`) reduce to cross products, and
//! no rotation of 6-vectors is ever needed.

use core::ops::{Add, Mul};

use nalgebra::{Matrix3, Vector3};

use crate::Scalar;

/// A spatial motion vector (ω, v): an angular velocity ω and the velocity v
/// of the body-fixed point at the reference point P (or their accelerations,
/// or a joint's motion subspace).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Motion<T: Scalar> {
    pub(super) angular: Vector3<T>,
    pub(super) linear: Vector3<T>,
}

/// A spatial force vector (n, f): a moment n about the reference point P and
/// a force f (or a momentum).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Force<T: Scalar> {
    pub(super) angular: Vector3<T>,
    pub(super) linear: Vector3<T>,
}

impl<T: Scalar> Motion<T> {
    #[inline(always)]
    pub(super) fn zero() -> Self {
        Self {
            angular: Vector3::zeros(),
            linear: Vector3::zeros(),
        }
    }

    /// The same motion about the reference point P + r: v' = v + ω × r.
    #[inline(always)]
    pub(super) fn shift(&self, r: &Vector3<T>) -> Self {
        Self {
            angular: self.angular,
            linear: self.linear + self.angular.cross(r),
        }
    }

    /// The same motion in the axes of a frame whose orientation in the
    /// current axes is R: (Rᵀ ω, Rᵀ v), about the same point.
    #[inline(always)]
    pub(super) fn in_axes(&self, r: &Matrix3<T>) -> Self {
        Self {
            angular: r.tr_mul(&self.angular),
            linear: r.tr_mul(&self.linear),
        }
    }

    /// The spatial cross product for forces, m ×* f = (ω × n + v × f, ω × f)
    /// (RBDA eq. 2.32): the rate of a force or momentum f carried along by
    /// the motion m.
    #[inline(always)]
    pub(super) fn cross_force(&self, f: &Force<T>) -> Force<T> {
        Force {
            angular: self.angular.cross(&f.angular) + self.linear.cross(&f.linear),
            linear: self.angular.cross(&f.linear),
        }
    }

    /// The scalar product m · f = ω · n + v · f (a power), the same about
    /// every reference point.
    #[inline(always)]
    pub(super) fn dot(&self, f: &Force<T>) -> T {
        self.angular.dot(&f.angular) + self.linear.dot(&f.linear)
    }
}

impl<T: Scalar> Force<T> {
    #[inline(always)]
    pub(super) fn zero() -> Self {
        Self {
            angular: Vector3::zeros(),
            linear: Vector3::zeros(),
        }
    }

    /// The same force about the reference point P + r: n' = n − r × f.
    #[inline(always)]
    pub(super) fn shift(&self, r: &Vector3<T>) -> Self {
        Self {
            angular: self.angular - r.cross(&self.linear),
            linear: self.linear,
        }
    }
}

impl<T: Scalar> Add for Motion<T> {
    type Output = Self;
    #[inline(always)]
    fn add(self, m: Self) -> Self {
        Self {
            angular: self.angular + m.angular,
            linear: self.linear + m.linear,
        }
    }
}

impl<T: Scalar> Mul<T> for Motion<T> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, s: T) -> Self {
        Self {
            angular: self.angular * s,
            linear: self.linear * s,
        }
    }
}

impl<T: Scalar> Add for Force<T> {
    type Output = Self;
    #[inline(always)]
    fn add(self, f: Self) -> Self {
        Self {
            angular: self.angular + f.angular,
            linear: self.linear + f.linear,
        }
    }
}

//! Joints: how a body moves relative to its parent.

use nalgebra::{Matrix3, Vector3};

use super::Transform;
use crate::Scalar;
use crate::error::{Error, require_all_finite};

/// What a joint lets its body do.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum JointKind {
    /// Rotation by q (rad) about the axis, right-handed.
    Revolute,
    /// Translation by q (m) along the axis.
    Prismatic,
}

/// A joint as URDF describes it: the joint frame's pose in the parent body's
/// frame at q = 0 (`origin`), the joint's `axis` in the joint frame, and its
/// kind. Body i's frame is the joint frame moved by q:
///
/// ```text
/// revolute:   ᵖT_i(q) = origin · Rot(axis, q)
/// prismatic:  ᵖT_i(q) = origin · Trans(axis q)
/// ```
///
/// so the axis has the same coordinates in the joint frame and in the body
/// frame, and a revolute axis passes through the body frame's origin.
///
/// The axis need not be a unit vector; the arm normalizes it. A joint is
/// checked when the arm is built, so that the error can name it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Joint<T: Scalar> {
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// The joint frame in the parent body's frame (the base's for joint 0).
    pub origin: Transform<T>,
    /// The axis in the joint frame: finite and non-zero.
    pub axis: Vector3<T>,
}

impl<T: Scalar> Joint<T> {
    /// A revolute joint.
    pub fn revolute(origin: Transform<T>, axis: Vector3<T>) -> Self {
        Self {
            kind: JointKind::Revolute,
            origin,
            axis,
        }
    }

    /// A prismatic joint.
    pub fn prismatic(origin: Transform<T>, axis: Vector3<T>) -> Self {
        Self {
            kind: JointKind::Prismatic,
            origin,
            axis,
        }
    }

    /// The joint with its axis normalized.
    ///
    /// The axis is first divided by its largest entry, so that neither a huge
    /// nor a subnormal axis overflows or underflows on the way.
    pub(super) fn validated(&self, index: usize) -> Result<Self, Error> {
        // A transform built by its constructors is finite; one computed from
        // non-finite joint positions (a pose) need not be.
        let origin = &self.origin;
        let entries = origin.rotation().iter().chain(origin.translation().iter());
        require_all_finite("origin", Some(index), entries.copied())?;
        require_all_finite("axis", Some(index), self.axis.iter().copied())?;
        let scale = self.axis.iter().fold(T::zero(), |m, x| m.max(x.abs()));
        if !(scale > T::zero()) {
            return Err(Error::InvalidParameter {
                name: "axis",
                index: Some(index),
                value: 0.0,
                requirement: "must be a non-zero vector (value: its length)",
            });
        }
        let scaled = self.axis / scale;
        Ok(Self {
            axis: scaled / scaled.norm(),
            ..*self
        })
    }
}

/// A validated joint's constants, computed once so that a call does one
/// sin/cos per revolute joint and no other trigonometry.
///
/// With R_o, t_o the origin and a the unit axis, Rodrigues' formula
/// Rot(a, q) = I + sin q [a]× + (1 − cos q) [a]×² gives
///
/// ```text
/// ᵖR_i(q) = R_o + sin q (R_o [a]×) + (1 − cos q) (R_o [a]×²),   ᵖt_i = t_o     (revolute)
/// ᵖR_i    = R_o,                     ᵖt_i(q) = t_o + (R_o a) q                (prismatic)
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct JointMotion<T: Scalar> {
    pub(super) kind: JointKind,
    rotation: Matrix3<T>,
    sine_term: Matrix3<T>,
    versine_term: Matrix3<T>,
    translation: Vector3<T>,
    /// R_o a: the axis in the parent body's frame, the same for every q.
    pub(super) axis_in_parent: Vector3<T>,
}

impl<T: Scalar> JointMotion<T> {
    /// The constants of a validated joint.
    pub(super) fn new(joint: &Joint<T>) -> Self {
        let r = *joint.origin.rotation();
        let a = joint.axis;
        let k = a.cross_matrix();
        Self {
            kind: joint.kind,
            rotation: r,
            sine_term: r * k,
            versine_term: r * (k * k),
            translation: *joint.origin.translation(),
            axis_in_parent: r * a,
        }
    }

    /// Body i's frame in its parent's frame at joint position q: (ᵖR_i, ᵖt_i).
    #[inline(always)]
    pub(super) fn at(&self, q: T) -> (Matrix3<T>, Vector3<T>) {
        match self.kind {
            JointKind::Revolute => {
                let (s, c) = q.sin_cos_angle();
                (
                    self.rotation + self.sine_term * s + self.versine_term * (T::one() - c),
                    self.translation,
                )
            }
            JointKind::Prismatic => (self.rotation, self.translation + self.axis_in_parent * q),
        }
    }
}

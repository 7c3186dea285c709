//! Rigid transforms: the pose of one frame in another.

use core::ops::Mul;

use nalgebra::{Matrix3, Matrix4, Vector3};

use crate::Scalar;
use crate::error::{Error, require_all_finite};

/// A rigid transform: the pose of a frame B in a frame A, as the rotation R
/// (B's axes in A's coordinates) and the translation p (B's origin in A's
/// coordinates). A point with coordinates x in B has coordinates
///
/// ```text
/// x_A = R x_B + p
/// ```
///
/// in A, and poses compose from the left: (A ← B)·(B ← C) = (A ← C), with
/// R = R_AB R_BC and p = p_AB + R_AB p_BC. A URDF joint's `origin` is the pose
/// of the joint frame in its parent link's frame.
///
/// A transform built by [`Transform::new`] or [`Transform::from_xyz_rpy`] is
/// rigid (R orthonormal with det R = +1, everything finite); one computed from
/// non-finite joint positions is not.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transform<T: Scalar> {
    rotation: Matrix3<T>,
    translation: Vector3<T>,
}

impl<T: Scalar> Default for Transform<T> {
    fn default() -> Self {
        Self::identity()
    }
}

impl<T: Scalar> Transform<T> {
    /// The identity: frame B coincides with frame A.
    pub fn identity() -> Self {
        Self {
            rotation: Matrix3::identity(),
            translation: Vector3::zeros(),
        }
    }

    /// A transform from its rotation and translation.
    ///
    /// `rotation` must be a proper rotation to within 1e-6 (100 ε in `f32`):
    /// |RᵀR − I| ≤ that tolerance entrywise and det R > 0. It is then
    /// replaced by its nearest rotation (the orthogonal polar factor, by
    /// Newton's iteration R ← (R + R⁻ᵀ)/2), so that a matrix typed with six
    /// digits is accepted and the dynamics see an exactly rigid transform.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `"rotation"` or `"translation"` for
    /// a non-finite entry (the value), naming `"rotation"` for a matrix that
    /// is not orthonormal (the value is the largest entry of |RᵀR − I|) or is
    /// a reflection (the value is det R).
    pub fn new(rotation: Matrix3<T>, translation: Vector3<T>) -> Result<Self, Error> {
        require_all_finite("rotation", None, rotation.iter().copied())?;
        require_all_finite("translation", None, translation.iter().copied())?;
        let tolerance = T::of(1e-6).max(T::of(100.0) * T::default_epsilon());
        let deviation = (rotation.transpose() * rotation - Matrix3::identity()).amax();
        if !(deviation <= tolerance) {
            return Err(Error::InvalidParameter {
                name: "rotation",
                index: None,
                value: deviation.to_f64(),
                requirement: "must be orthonormal to within 1e-6 (value: the largest entry of |RᵀR − I|)",
            });
        }
        let det = rotation.determinant();
        if !(det > T::zero()) {
            return Err(Error::InvalidParameter {
                name: "rotation",
                index: None,
                value: det.to_f64(),
                requirement: "must be a proper rotation, det R = +1 (value: det R)",
            });
        }
        Ok(Self {
            rotation: nearest_rotation(rotation),
            translation,
        })
    }

    /// URDF's `<origin xyz rpy>`: the translation `xyz` and the rotation
    /// R = Rz(yaw)·Ry(pitch)·Rx(roll) with `rpy` = (roll, pitch, yaw), in m
    /// and rad (roll about the fixed x axis first, then pitch about the fixed
    /// y axis, then yaw about the fixed z axis).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `"xyz"` or `"rpy"` for a non-finite
    /// entry.
    pub fn from_xyz_rpy(xyz: Vector3<T>, rpy: Vector3<T>) -> Result<Self, Error> {
        require_all_finite("xyz", None, xyz.iter().copied())?;
        require_all_finite("rpy", None, rpy.iter().copied())?;
        let (sr, cr) = rpy[0].sin_cos();
        let (sp, cp) = rpy[1].sin_cos();
        let (sy, cy) = rpy[2].sin_cos();
        // The product Rz(y) Ry(p) Rx(r), written out.
        let rotation = Matrix3::new(
            cy * cp,
            cy * sp * sr - sy * cr,
            cy * sp * cr + sy * sr,
            sy * cp,
            sy * sp * sr + cy * cr,
            sy * sp * cr - cy * sr,
            -sp,
            cp * sr,
            cp * cr,
        );
        Ok(Self::from_parts(rotation, xyz))
    }

    /// A transform from parts known to be rigid (or computed from inputs,
    /// which may not be finite).
    #[inline(always)]
    pub(super) fn from_parts(rotation: Matrix3<T>, translation: Vector3<T>) -> Self {
        Self {
            rotation,
            translation,
        }
    }

    /// A rotation by `angle` about the x axis.
    pub(super) fn rot_x(angle: T) -> Self {
        let (s, c) = angle.sin_cos();
        let (o, l) = (T::zero(), T::one());
        Self::from_parts(Matrix3::new(l, o, o, o, c, -s, o, s, c), Vector3::zeros())
    }

    /// A rotation by `angle` about the z axis.
    pub(super) fn rot_z(angle: T) -> Self {
        let (s, c) = angle.sin_cos();
        let (o, l) = (T::zero(), T::one());
        Self::from_parts(Matrix3::new(c, -s, o, s, c, o, o, o, l), Vector3::zeros())
    }

    /// A translation by `t`.
    pub(super) fn shift(t: Vector3<T>) -> Self {
        Self::from_parts(Matrix3::identity(), t)
    }

    /// The rotation R: frame B's axes in frame A's coordinates.
    pub fn rotation(&self) -> &Matrix3<T> {
        &self.rotation
    }

    /// The translation p: frame B's origin in frame A's coordinates.
    pub fn translation(&self) -> &Vector3<T> {
        &self.translation
    }

    /// The inverse pose, of A in B: (Rᵀ, −Rᵀ p).
    pub fn inverse(&self) -> Self {
        let rt = self.rotation.transpose();
        Self::from_parts(rt, -(rt * self.translation))
    }

    /// A point's coordinates in A from its coordinates in B: R x + p.
    pub fn transform_point(&self, x: &Vector3<T>) -> Vector3<T> {
        self.rotation * x + self.translation
    }

    /// A free vector's coordinates in A from its coordinates in B: R x.
    pub fn transform_vector(&self, x: &Vector3<T>) -> Vector3<T> {
        self.rotation * x
    }

    /// The 4×4 homogeneous matrix `[[R, p], [0, 1]]`.
    pub fn to_homogeneous(&self) -> Matrix4<T> {
        let mut m = Matrix4::identity();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rotation);
        m.fixed_view_mut::<3, 1>(0, 3).copy_from(&self.translation);
        m
    }
}

impl<T: Scalar> Mul for Transform<T> {
    type Output = Self;

    /// (A ← B)·(B ← C) = (A ← C).
    #[inline]
    fn mul(self, rhs: Self) -> Self {
        Self::from_parts(
            self.rotation * rhs.rotation,
            self.translation + self.rotation * rhs.translation,
        )
    }
}

impl<T: Scalar> Mul<&Transform<T>> for &Transform<T> {
    type Output = Transform<T>;

    /// (A ← B)·(B ← C) = (A ← C).
    #[inline]
    fn mul(self, rhs: &Transform<T>) -> Transform<T> {
        *self * *rhs
    }
}

/// The orthogonal polar factor of a nearly orthonormal matrix with det > 0,
/// by Newton's iteration R ← (R + R⁻ᵀ)/2 (quadratic: three steps take an
/// error of 1e-6 below the rounding). R⁻ᵀ is the cofactor matrix over the
/// determinant, whose columns are cross products of R's columns.
fn nearest_rotation<T: Scalar>(mut r: Matrix3<T>) -> Matrix3<T> {
    let half = T::of(0.5);
    for _ in 0..3 {
        let (c0, c1, c2) = (r.column(0), r.column(1), r.column(2));
        let k0 = c1.cross(&c2);
        let k1 = c2.cross(&c0);
        let k2 = c0.cross(&c1);
        let det = c0.dot(&k0);
        let inv_t = Matrix3::from_columns(&[k0, k1, k2]) / det;
        r = (r + inv_t) * half;
    }
    r
}

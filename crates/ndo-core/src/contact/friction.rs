//! The identified friction law, per joint, for subtracting from d̂.

use nalgebra::SVector;

use crate::Scalar;
use crate::error::{Error, require_each, require_finite, require_non_negative};

/// F_i(θ̇_i) = coulomb_i · sign(θ̇_i) + viscous_i · θ̇_i + offset_i, the torque
/// friction takes from joint i (N·m): the law `ndo.friction_model` identifies
/// from logs. It acts on the arm as d = −F, so a positive coulomb opposes a
/// positive velocity; sign(0) = 0, as in the paper's eq. (30).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointFriction<T: Scalar, const N: usize> {
    coulomb: SVector<T, N>,
    viscous: SVector<T, N>,
    offset: SVector<T, N>,
}

impl<T: Scalar, const N: usize> JointFriction<T, N> {
    /// The law with these coefficients: Coulomb levels (N·m, ≥ 0), viscous
    /// coefficients (N·m·s/rad, ≥ 0) and constant offsets (N·m, any sign; the
    /// part of gravity or a cable the model misses).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `coulomb`, `viscous` or `offset` and
    /// the joint: coulomb and viscous must be finite and ≥ 0 (a negative one
    /// would feed energy in), offset finite.
    pub fn new(
        coulomb: SVector<T, N>,
        viscous: SVector<T, N>,
        offset: SVector<T, N>,
    ) -> Result<Self, Error> {
        require_each("coulomb", &coulomb, require_non_negative)?;
        require_each("viscous", &viscous, require_non_negative)?;
        require_each("offset", &offset, require_finite)?;
        Ok(Self {
            coulomb,
            viscous,
            offset,
        })
    }

    /// No friction: F = 0.
    pub fn zero() -> Self {
        Self {
            coulomb: SVector::zeros(),
            viscous: SVector::zeros(),
            offset: SVector::zeros(),
        }
    }

    /// F(θ̇), N·m, joint by joint.
    #[inline]
    pub fn torque(&self, dtheta: &SVector<T, N>) -> SVector<T, N> {
        SVector::from_fn(|i, _| {
            let w = dtheta[i];
            // Not `signum`: it gives ±1 at ±0, and a joint at rest has no
            // Coulomb friction to subtract.
            let sign = if w > T::zero() {
                T::one()
            } else if w < T::zero() {
                -T::one()
            } else {
                T::zero()
            };
            self.coulomb[i] * sign + self.viscous[i] * w + self.offset[i]
        })
    }

    /// The Coulomb levels, N·m.
    pub fn coulomb(&self) -> &SVector<T, N> {
        &self.coulomb
    }

    /// The viscous coefficients, N·m·s/rad.
    pub fn viscous(&self) -> &SVector<T, N> {
        &self.viscous
    }

    /// The constant offsets, N·m.
    pub fn offset(&self) -> &SVector<T, N> {
        &self.offset
    }
}

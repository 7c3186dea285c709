//! Computed-torque control with optional disturbance feed-forward (Fig. 7).

use ndo_core::nalgebra::SVector;

use crate::reference::ReferenceSample;
use ndo_core::Arm;
use ndo_core::Error;
use ndo_core::Scalar;

/// Computed-torque control, with the NDO's estimate fed forward as in Fig. 7:
///
/// ```text
/// T = J(θ) (θ̈r + Kd (θ̇r − θ̇) + Kp (θr − θ)) + G(θ, θ̇) − d̂
/// ```
///
/// With d̂ = d the closed loop is the linear ë + Kd ė + Kp e = 0 per joint;
/// without feed-forward (d̂ = 0) friction is left for the PD terms to fight,
/// which leaves a steady-state error at rest.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ComputedTorque<T: Scalar, const N: usize> {
    kp: SVector<T, N>,
    kd: SVector<T, N>,
}

impl<T: Scalar, const N: usize> ComputedTorque<T, N> {
    /// Per-joint gains Kp (1/s²) and Kd (1/s).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the joint for a negative or
    /// non-finite gain.
    pub fn new(kp: SVector<T, N>, kd: SVector<T, N>) -> Result<Self, Error> {
        Error::require_each("kp", &kp, Error::require_non_negative)?;
        Error::require_each("kd", &kd, Error::require_non_negative)?;
        Ok(Self { kp, kd })
    }

    /// Gains that put every joint's error dynamics at natural frequency
    /// `omega` (rad/s) and damping ratio `zeta`: Kp = ω², Kd = 2ζω.
    ///
    /// # Errors
    /// As [`Self::new`].
    pub fn from_bandwidth(omega: T, zeta: T) -> Result<Self, Error> {
        let gains = Self::from_bandwidth_unchecked(omega, zeta);
        Self::new(gains.kp, gains.kd)
    }

    /// [`Self::from_bandwidth`] for constants known to be valid.
    pub(crate) fn from_bandwidth_unchecked(omega: T, zeta: T) -> Self {
        Self {
            kp: SVector::repeat(omega * omega),
            kd: SVector::repeat(T::of(2.0) * zeta * omega),
        }
    }

    /// Kp, 1/s².
    pub fn kp(&self) -> SVector<T, N> {
        self.kp
    }

    /// Kd, 1/s.
    pub fn kd(&self) -> SVector<T, N> {
        self.kd
    }

    /// The input T for state (θ, θ̇), reference `r` and feed-forward `d_hat`
    /// (pass zeros for none).
    #[inline]
    pub fn torque<A: Arm<T, N>>(
        &self,
        arm: &A,
        theta: &SVector<T, N>,
        dtheta: &SVector<T, N>,
        r: &ReferenceSample<T, N>,
        d_hat: &SVector<T, N>,
    ) -> SVector<T, N> {
        let accel = r.ddtheta
            + self.kd.component_mul(&(r.dtheta - dtheta))
            + self.kp.component_mul(&(r.theta - theta));
        arm.inertia(theta) * accel + arm.bias(theta, dtheta) - d_hat
    }
}

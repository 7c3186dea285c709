//! The basic observer (3), which needs measured acceleration. It is kept as a
//! reference: with a perfect θ̈ it is what the NDO reproduces without one.

use nalgebra::SVector;

use crate::Scalar;
use crate::error::{Error, check_ceiling, check_input, check_sample_time};
use crate::model::Arm;
use crate::numerics::matrix_exp::expm;
use crate::observer::Gain;

/// The basic disturbance observer
///
/// ```text
/// d̂̇ = −L d̂ + L (J(θ) θ̈ + G(θ, θ̇) − T)                        (3)
/// ```
///
/// with L(θ) = Y J(θ)⁻¹ as in the NDO, so that ė = −L e as well. One step
/// solves (3) exactly over the period with L and the model torque
/// m = J θ̈ + G − T frozen at the new sample:
/// d̂_k = m_k + exp(−L_k h)(d̂_{k−1} − m_k). The step contract is the NDO's,
/// with the acceleration sample added: `step(θ_k, θ̇_k, θ̈_k, u_{k−1})`.
#[derive(Debug, Clone)]
pub struct BasicObserver<T: Scalar, A: Arm<T, N>, const N: usize> {
    arm: A,
    gain: Gain<T, N>,
    h: T,
    estimate: SVector<T, N>,
    started: bool,
}

impl<T: Scalar, A: Arm<T, N>, const N: usize> BasicObserver<T, A, N> {
    /// A basic observer for `arm` with gain `gain` at sample time `h` (s),
    /// starting from d̂ = 0.
    ///
    /// # Errors
    /// [`Error::InvalidSampleTime`] for `h` not finite and > 0.
    pub fn new(arm: A, gain: Gain<T, N>, h: T) -> Result<Self, Error> {
        let h = check_sample_time(h)?;
        Ok(Self {
            arm,
            gain,
            h,
            estimate: SVector::zeros(),
            started: false,
        })
    }

    /// One step; the first only records that the observer has started and
    /// returns the initial estimate.
    ///
    /// # Errors
    /// [`Error::NonFiniteInput`] naming the argument, or
    /// [`Error::Overflow`]; the observer is then unchanged.
    pub fn step(
        &mut self,
        theta: SVector<T, N>,
        dtheta: SVector<T, N>,
        ddtheta: SVector<T, N>,
        u: SVector<T, N>,
    ) -> Result<SVector<T, N>, Error> {
        check_input("theta", &theta)?;
        check_input("dtheta", &dtheta)?;
        check_input("ddtheta", &ddtheta)?;
        check_input("u", &u)?;
        if !self.started {
            self.started = true;
            return Ok(self.estimate);
        }
        let (j, j_inv) = self
            .arm
            .inertia_and_inverse(&theta)
            .ok_or(Error::SingularInertia)?;
        let model = j * ddtheta + self.arm.bias(&theta, &dtheta) - u;
        let phi = expm(&(self.gain.matrix() * j_inv * -self.h));
        let next = model + phi * (self.estimate - model);
        check_ceiling("estimate", &next)?;
        self.estimate = next;
        Ok(next)
    }

    /// The current estimate d̂.
    pub fn estimate(&self) -> SVector<T, N> {
        self.estimate
    }
}

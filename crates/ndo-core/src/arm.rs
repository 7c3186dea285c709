//! The arm model the observer is written against.

use nalgebra::{SMatrix, SVector};

use crate::Scalar;

/// Rigid-arm dynamics `J(θ) θ̈ + G(θ, θ̇) = T + d` (eq. 1) with `N` joints.
///
/// The observer, the controller and the simulator only ever see an arm through
/// this trait, so an n-link arm (or one built from a URDF) plugs in by
/// implementing it. Implementations must keep `J(θ)` symmetric positive
/// definite for every θ; constructors are the place to check that.
pub trait Arm<T: Scalar, const N: usize> {
    /// Inertia matrix J(θ) (eq. 15 for the two-link arm).
    fn inertia(&self, theta: &SVector<T, N>) -> SMatrix<T, N, N>;

    /// Everything in the model that is not inertial: Coriolis, centripetal and
    /// gravity torques G(θ, θ̇) (eq. 1).
    fn bias(&self, theta: &SVector<T, N>, dtheta: &SVector<T, N>) -> SVector<T, N>;

    /// J(θ) and J(θ)⁻¹ together. The default factors J by Cholesky; arms with
    /// a closed form override it to share the trigonometry.
    fn inertia_and_inverse(
        &self,
        theta: &SVector<T, N>,
    ) -> Option<(SMatrix<T, N, N>, SMatrix<T, N, N>)> {
        let j = self.inertia(theta);
        let inv = j.cholesky()?.inverse();
        Some((j, inv))
    }

    /// Forward dynamics θ̈ = J(θ)⁻¹ (T + d − G(θ, θ̇)), from eq. (1).
    fn forward_dynamics(
        &self,
        theta: &SVector<T, N>,
        dtheta: &SVector<T, N>,
        torque: &SVector<T, N>,
        disturbance: &SVector<T, N>,
    ) -> Option<SVector<T, N>> {
        let (_, inv) = self.inertia_and_inverse(theta)?;
        Some(inv * (torque + disturbance - self.bias(theta, dtheta)))
    }

    /// Visits a set of configurations that covers the range of J(θ).
    ///
    /// The observer evaluates the spectrum of L(θ) = Y J(θ)⁻¹ at each one to
    /// decide, once at construction, whether an explicit method is stable.
    fn visit_configurations(&self, visit: &mut dyn FnMut(&SVector<T, N>));
}

//! The two-link arm's dynamics as linear functions of its parameters
//! π = (j1, j2, j3, x, g1, g2) of eq. (15) (docs/theory.md §15).

use nalgebra::{SMatrix, SVector, Vector2};

use super::TwoLinkArm;
use crate::Scalar;
use crate::error::Error;

impl<T: Scalar> TwoLinkArm<T> {
    /// The names of the parameters, in the order of [`Self::parameters`].
    pub const PARAMETER_NAMES: [&'static str; 6] = ["j1", "j2", "j3", "x", "g1", "g2"];

    /// π = (j1, j2, j3, x, g1, g2), the parameters eq. (15) is linear in.
    pub fn parameters(&self) -> SVector<T, 6> {
        SVector::from([
            self.j1(),
            self.j2(),
            self.j3(),
            self.x(),
            self.g1(),
            self.g2(),
        ])
    }

    /// The arm of the parameters π = (j1, j2, j3, x, g1, g2).
    ///
    /// # Errors
    /// As [`TwoLinkArm::new`].
    pub fn with_parameters(parameters: &SVector<T, 6>) -> Result<Self, Error> {
        let p = parameters;
        Self::new(p[0], p[1], p[2], p[3], p[4], p[5])
    }

    /// Φ(θ, θ̇, θ̈), the 2 × 6 matrix with J(θ) θ̈ + G(θ, θ̇) = Φ π: eq. (15)
    /// with each parameter's coefficient in its column (c_k = cos θ_k,
    /// s_2 = sin θ2, c_12 = cos(θ1 + θ2)):
    ///
    /// ```text
    /// Φ = [ θ̈1  θ̈2  0    c_2 (2 θ̈1 + θ̈2) − s_2 (2 θ̇1 + θ̇2) θ̇2   c_1  c_12 ]
    ///     [ 0    θ̈1  θ̈2  c_2 θ̈1 + s_2 θ̇1²                       0    c_12 ]
    /// ```
    pub fn inverse_dynamics_regressor(
        &self,
        theta: &Vector2<T>,
        dtheta: &Vector2<T>,
        ddtheta: &Vector2<T>,
    ) -> SMatrix<T, 2, 6> {
        let (s2, c2) = theta[1].sin_cos_angle();
        let (w1, w2) = (dtheta[0], dtheta[1]);
        let (a1, a2) = (ddtheta[0], ddtheta[1]);
        let c1 = theta[0].cos();
        let c12 = (theta[0] + theta[1]).cos();
        let zero = T::zero();
        let x1 = c2 * (a1 + a1 + a2) - s2 * (w1 + w1 + w2) * w2;
        let x2 = c2 * a1 + s2 * w1 * w1;
        SMatrix::from_row_slice(&[
            a1, a2, zero, x1, c1, c12, //
            zero, a1, a2, x2, zero, c12,
        ])
    }

    /// (Y_p, Y_β), the 2 × 6 matrices with P = J(θ) θ̇ = Y_p π and
    /// β = g(θ) − Cᵀ(θ, θ̇) θ̇ = Y_β π, the momentum observer's P and β
    /// (Cᵀ θ̇ = (0, −x s_2 θ̇1 (θ̇1 + θ̇2)) for the C of
    /// [`TwoLinkArm::coriolis`]):
    ///
    /// ```text
    /// Y_p = [ θ̇1  θ̇2  0    c_2 (2 θ̇1 + θ̇2)  0  0 ]     Y_β = [ 0  0  0  0                     c_1  c_12 ]
    ///       [ 0    θ̇1  θ̇2  c_2 θ̇1           0  0 ]           [ 0  0  0  s_2 θ̇1 (θ̇1 + θ̇2)  0    c_12 ]
    /// ```
    pub fn momentum_regressor(
        &self,
        theta: &Vector2<T>,
        dtheta: &Vector2<T>,
    ) -> (SMatrix<T, 2, 6>, SMatrix<T, 2, 6>) {
        let (s2, c2) = theta[1].sin_cos_angle();
        let (w1, w2) = (dtheta[0], dtheta[1]);
        let c1 = theta[0].cos();
        let c12 = (theta[0] + theta[1]).cos();
        let zero = T::zero();
        let momentum = SMatrix::from_row_slice(&[
            w1,
            w2,
            zero,
            c2 * (w1 + w1 + w2),
            zero,
            zero, //
            zero,
            w1,
            w2,
            c2 * w1,
            zero,
            zero,
        ]);
        let drift = SMatrix::from_row_slice(&[
            zero,
            zero,
            zero,
            zero,
            c1,
            c12, //
            zero,
            zero,
            zero,
            s2 * w1 * (w1 + w2),
            zero,
            c12,
        ]);
        (momentum, drift)
    }
}

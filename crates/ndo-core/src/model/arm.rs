//! The arm model every observer is written against.

use nalgebra::{SMatrix, SVector};

use crate::Scalar;

/// Bounds on the eigenvalues of the inertia matrix M(q) over an arm's whole
/// configuration range: `lower` ≤ λmin(M(q)) and λmax(M(q)) ≤ `upper` for
/// every q. Stability limits and certificates follow from them without
/// sweeping the configurations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InertiaBounds<T> {
    /// A lower bound on the smallest eigenvalue, > 0.
    pub lower: T,
    /// An upper bound on the largest eigenvalue.
    pub upper: T,
}

/// Rigid-arm dynamics with N joints (docs/theory.md §1):
///
/// ```text
/// M(q) q̈ + C(q, q̇) q̇ + g(q) = τ + d                        (1), with J = M, G = C q̇ + g
/// ```
///
/// C is built from the Christoffel symbols, so that Ṁ = C + Cᵀ (Ṁ − 2C is
/// skew-symmetric). The observers, the controllers and the simulator only
/// ever see an arm through this trait: the two-link arm of the paper, a
/// serial chain from a URDF, or a user's own model. Implementations must keep
/// M(q) symmetric positive definite for every q; constructors are the place
/// to check that.
pub trait Arm<T: Scalar, const N: usize> {
    /// The inertia matrix M(q) (the paper's J(θ), eq. 15 for two links).
    fn inertia(&self, q: &SVector<T, N>) -> SMatrix<T, N, N>;

    /// The gravity torques g(q).
    fn gravity(&self, q: &SVector<T, N>) -> SVector<T, N>;

    /// The Coriolis and centripetal torques C(q, q̇) q̇.
    fn coriolis_torque(&self, q: &SVector<T, N>, dq: &SVector<T, N>) -> SVector<T, N>;

    /// Cᵀ(q, q̇) q̇ = Ṁ(q, q̇) q̇ − C(q, q̇) q̇: the velocity term of the rate of
    /// the generalized momentum, Ṗ = τ + d + Cᵀ q̇ − g, which the momentum
    /// observer needs.
    fn coriolis_transpose_torque(&self, q: &SVector<T, N>, dq: &SVector<T, N>) -> SVector<T, N>;

    /// The generalized momentum P = M(q) q̇ and its drift β = g(q) − Cᵀ(q, q̇) q̇,
    /// so that Ṗ = τ + d − β (docs/theory.md §11): all the momentum observer
    /// needs of the model. Arms override it to get both in one pass without
    /// forming M.
    #[inline]
    fn momentum_and_drift(
        &self,
        q: &SVector<T, N>,
        dq: &SVector<T, N>,
    ) -> (SVector<T, N>, SVector<T, N>) {
        (
            self.inertia(q) * dq,
            self.gravity(q) - self.coriolis_transpose_torque(q, dq),
        )
    }

    /// Everything in the model that is not inertial: C(q, q̇) q̇ + g(q), the
    /// paper's G(θ, θ̇) (eq. 1). Arms override it to share work between the
    /// two terms.
    #[inline]
    fn bias(&self, q: &SVector<T, N>, dq: &SVector<T, N>) -> SVector<T, N> {
        self.coriolis_torque(q, dq) + self.gravity(q)
    }

    /// M(q) and M(q)⁻¹ together. The default factors M by Cholesky; arms with
    /// a closed form override it to share the trigonometry. `None` if M(q)
    /// cannot be inverted (only possible for an arm that skips validation).
    fn inertia_and_inverse(
        &self,
        q: &SVector<T, N>,
    ) -> Option<(SMatrix<T, N, N>, SMatrix<T, N, N>)> {
        let m = self.inertia(q);
        let inv = m.cholesky()?.inverse();
        Some((m, inv))
    }

    /// Forward dynamics q̈ = M(q)⁻¹ (τ + d − C q̇ − g), from eq. (1).
    fn forward_dynamics(
        &self,
        q: &SVector<T, N>,
        dq: &SVector<T, N>,
        torque: &SVector<T, N>,
        disturbance: &SVector<T, N>,
    ) -> Option<SVector<T, N>> {
        let (_, inv) = self.inertia_and_inverse(q)?;
        Some(inv * (torque + disturbance - self.bias(q, dq)))
    }

    /// Ṁ(q, q̇) = Σᵢ ∂M/∂qᵢ q̇ᵢ, the rate of the inertia along the motion, for
    /// certificates (V̇ = −eᵀ (W + Wᵀ − Wᵀ Ṁ W) e, docs/theory.md §10).
    ///
    /// The default needs nothing but [`Arm::coriolis_torque`]: with C built
    /// from the Christoffel symbols, C(q, v) x is a symmetric bilinear form
    /// B(v, x) with B(v, v) = C(q, v) v, so by polarization
    ///
    /// ```text
    /// C(q, v) x = (c(q, v + x) − c(q, v − x)) / 4,   c(q, v) = C(q, v) v
    /// Ṁ = C + Cᵀ
    /// ```
    ///
    /// exactly up to rounding, at 2N evaluations of C q̇.
    fn inertia_rate(&self, q: &SVector<T, N>, dq: &SVector<T, N>) -> SMatrix<T, N, N> {
        let quarter = T::of(0.25);
        let mut c = SMatrix::<T, N, N>::zeros();
        for k in 0..N {
            let mut e = SVector::<T, N>::zeros();
            e[k] = T::one();
            let column =
                (self.coriolis_torque(q, &(dq + e)) - self.coriolis_torque(q, &(dq - e))) * quarter;
            c.set_column(k, &column);
        }
        c + c.transpose()
    }

    /// Bounds on the eigenvalues of M(q) over the arm's configuration range.
    fn inertia_bounds(&self) -> InertiaBounds<T>;

    /// A bound on ‖M(q)⁻¹‖₁ (the largest column sum of magnitudes) over the
    /// configuration range. It plans the exact step's N×N exponential once
    /// (docs/theory.md §5); a step whose matrix exceeds the plan falls back
    /// to a slower form of the same accuracy, so a bound that fails costs
    /// time, never accuracy. The default, √N / `lower`, holds wherever
    /// [`Arm::inertia_bounds`] does.
    fn inverse_inertia_norm_bound(&self) -> T {
        T::of(N as f64).sqrt() / self.inertia_bounds().lower
    }

    /// A configuration to stand for the whole range where one must, e.g. the
    /// Kalman filter's measurement noise M R M: the arm's zero, moved into
    /// its position limits. The default is q = 0.
    fn reference_configuration(&self) -> SVector<T, N> {
        SVector::zeros()
    }

    /// Visits configurations that cover the whole range of M(q) exactly, for
    /// arms whose inertia depends on so few coordinates that they can be
    /// swept (the planar two-link arm: θ2 from 0 to π), and returns `true`;
    /// then stability limits are computed from the exact spectra at these
    /// configurations instead of from [`Arm::inertia_bounds`]. The default
    /// visits nothing and returns `false`.
    fn sweep_inertia_range(&self, visit: &mut dyn FnMut(&SVector<T, N>)) -> bool {
        let _ = visit;
        false
    }
}

//! The steady-state Kalman filter's Riccati equation, by the
//! structure-preserving doubling algorithm.

use nalgebra::{Matrix3, SMatrix};

use crate::Scalar;

/// The most doubling steps: each one doubles the horizon the solution
/// covers, so 64 reach 2⁶⁴ samples; the problems here converge in 4–25.
const MAX_DOUBLINGS: usize = 64;

/// The stabilizing solution X (the prior covariance of the steady-state
/// filter) of the filter's discrete algebraic Riccati equation for the
/// system x⁺ = A x + w, cov w = Q, with the first state measured under
/// noise of variance r > 0:
///
/// ```text
/// X = A X Aᵀ − A X e₁ (e₁ᵀ X e₁ + r)⁻¹ e₁ᵀ X Aᵀ + Q
/// ```
///
/// By doubling (Chu, Fan, Lin and Wang, 2004), on the dual of the control
/// equation: with A₀ = Aᵀ, G₀ = e₁ e₁ᵀ / r and H₀ = Q,
///
/// ```text
/// W = I + G_k H_k,   A_{k+1} = A_k W⁻¹ A_k,
/// G_{k+1} = G_k + A_k W⁻¹ G_k A_kᵀ,   H_{k+1} = H_k + A_kᵀ H_k W⁻¹ A_k,
/// ```
///
/// and H_k → X quadratically. Unlike the plain recursion, whose convergence
/// slows as (1 − ω h)² per sample for a filter of bandwidth ω, it needs
/// about log₂(1/(ω h)) steps. `None` if it does not converge (r so small or
/// so large that f64 cannot hold the solution) or W is singular.
pub(crate) fn filter_riccati<T: Scalar>(
    a: &Matrix3<T>,
    q: &Matrix3<T>,
    r: T,
) -> Option<Matrix3<T>> {
    let mut g = Matrix3::zeros();
    g[(0, 0)] = T::one() / r;
    measured_riccati(a, q, &g)
}

/// The same for any number of states D and measurements: the solution of
///
/// ```text
/// X = A X Aᵀ − A X Hᵀ (H X Hᵀ + R)⁻¹ H X Aᵀ + Q
/// ```
///
/// given G = Hᵀ R⁻¹ H (for measured states with independent noises, the
/// diagonal of 1/rᵢ on them and 0 elsewhere). The doubling starts from
/// A₀ = Aᵀ, G₀ = G, H₀ = Q.
pub(crate) fn measured_riccati<T: Scalar, const D: usize>(
    a: &SMatrix<T, D, D>,
    q: &SMatrix<T, D, D>,
    g: &SMatrix<T, D, D>,
) -> Option<SMatrix<T, D, D>> {
    let mut ak = a.transpose();
    let mut g = *g;
    let mut h = *q;
    for _ in 0..MAX_DOUBLINGS {
        let w = (SMatrix::<T, D, D>::identity() + g * h).try_inverse()?;
        let next_a = ak * w * ak;
        let next_g = g + ak * w * g * ak.transpose();
        let next_h = h + ak.transpose() * h * w * ak;
        let change = (next_h - h).abs().max();
        let scale = next_h.abs().max();
        ak = next_a;
        g = next_g;
        // Symmetric in exact arithmetic; kept so in floating point.
        h = (next_h + next_h.transpose()) * T::of(0.5);
        if !scale.is_finite() {
            return None;
        }
        if change <= T::default_epsilon() * scale {
            return Some(h);
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    /// X is a fixed point of one step of the Riccati recursion.
    fn residual(a: &Matrix3<f64>, q: &Matrix3<f64>, r: f64, x: &Matrix3<f64>) -> f64 {
        let k = x.column(0) / (x[(0, 0)] + r);
        let posterior = x - k * x.row(0);
        let next = a * posterior * a.transpose() + q;
        (next - x).abs().max() / x.abs().max()
    }

    #[test]
    fn solves_the_integrated_random_walk_over_twenty_decades() {
        let a = Matrix3::new(1.0, 1.0, 0.5, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0);
        let q = Matrix3::new(
            1.0 / 20.0,
            1.0 / 8.0,
            1.0 / 6.0,
            1.0 / 8.0,
            1.0 / 3.0,
            0.5,
            1.0 / 6.0,
            0.5,
            1.0,
        );
        for r in [1e-12, 1e-3, 1.0, 1e9, 1e20] {
            let x = filter_riccati(&a, &q, r).expect("converges");
            assert!(residual(&a, &q, r, &x) < 1e-13, "r = {r}");
        }
    }
}

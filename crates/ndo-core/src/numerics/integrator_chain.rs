//! The exact discretization of a chain of m integrators driven by white
//! noise on the last (Van Loan's block exponential in closed form, as F is
//! nilpotent), in coordinates normalized by the nominal period h: state r
//! scaled by h^r and the noise by h^(2m−1), so that only ρ = period / h is
//! left. The Kalman filters' random walks are such chains.

use nalgebra::SMatrix;

use crate::Scalar;

fn factorial<T: Scalar>(k: usize) -> T {
    (1..=k).fold(T::one(), |f, i| f * T::of(i as f64))
}

/// Φ over a period ρ h: Φ_rc = ρ^(c−r) / (c−r)! on the first `m` states,
/// the identity on the rest of the D×D matrix (unused states stay apart).
pub(crate) fn chain_transition<T: Scalar, const D: usize>(m: usize, rho: T) -> SMatrix<T, D, D> {
    SMatrix::from_fn(|r, c| {
        if r == c {
            T::one()
        } else if c > r && c < m {
            rho.powi((c - r) as i32) / factorial(c - r)
        } else {
            T::zero()
        }
    })
}

/// Van Loan's Q over a period ρ h for a unit intensity:
/// Q_ij = ρ^(2m−1−i−j) / ((2m−1−i−j) (m−1−i)! (m−1−j)!) on the first `m`
/// states, zero on the rest.
pub(crate) fn chain_process_noise<T: Scalar, const D: usize>(m: usize, rho: T) -> SMatrix<T, D, D> {
    SMatrix::from_fn(|i, j| {
        if i < m && j < m {
            let p = 2 * m - 1 - i - j;
            rho.powi(p as i32)
                / (T::of(p as f64) * factorial::<T>(m - 1 - i) * factorial::<T>(m - 1 - j))
        } else {
            T::zero()
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix4;

    /// The closed forms against Van Loan's integral by quadrature:
    /// Q = ∫₀^ρ Φ(s) e_m e_mᵀ Φ(s)ᵀ ds, for chains of 2 to 4 states.
    #[test]
    fn the_process_noise_is_the_integral_of_the_chain() {
        for m in 2..=4 {
            let rho = 0.7;
            let mut integral = Matrix4::<f64>::zeros();
            let steps = 20_000;
            for s in 0..steps {
                let t = (s as f64 + 0.5) * rho / steps as f64;
                let column = chain_transition::<f64, 4>(m, t).column(m - 1).clone_owned();
                integral += column * column.transpose() * (rho / steps as f64);
            }
            let closed: Matrix4<f64> = chain_process_noise(m, rho);
            assert!(
                (integral - closed).abs().max() < 1e-9,
                "m = {m}: {integral} against {closed}"
            );
        }
    }
}

//! Cholesky factorization that reports where it fails.

use nalgebra::{SMatrix, SVector};

use crate::Scalar;

/// Factors a symmetric matrix A = L Lᵀ (by columns, reading A's lower
/// triangle) and returns L, or the first column k whose pivot
/// d_k = a_kk − Σ_{j<k} l_kj² is not above `relative_tolerance` · a_kk,
/// with that pivot: column k of A is then (numerically) a combination of the
/// columns before it, or A is not positive definite. A non-finite pivot
/// fails too.
pub(crate) fn cholesky_or_failing_pivot<T: Scalar, const N: usize>(
    a: &SMatrix<T, N, N>,
    relative_tolerance: T,
) -> Result<SMatrix<T, N, N>, (usize, T)> {
    let mut l = SMatrix::<T, N, N>::zeros();
    for k in 0..N {
        let mut d = a[(k, k)];
        for j in 0..k {
            d -= l[(k, j)] * l[(k, j)];
        }
        if !(d.is_finite() && d > relative_tolerance * a[(k, k)] && d > T::zero()) {
            return Err((k, d));
        }
        let lkk = d.sqrt();
        l[(k, k)] = lkk;
        // One division per column, not per entry.
        let inverse_lkk = T::one() / lkk;
        for i in (k + 1)..N {
            let mut s = a[(i, k)];
            for j in 0..k {
                s -= l[(i, j)] * l[(k, j)];
            }
            l[(i, k)] = s * inverse_lkk;
        }
    }
    Ok(l)
}

/// A⁻¹ = L⁻ᵀ L⁻¹ from the Cholesky factor L of A, exploiting the
/// triangles: W = L⁻¹ by forward substitution, then (A⁻¹)_ij =
/// Σ_{k ≥ max(i, j)} W_ki W_kj, about N³/2 multiplications in all.
pub(crate) fn inverse_from_cholesky<T: Scalar, const N: usize>(
    l: &SMatrix<T, N, N>,
) -> SMatrix<T, N, N> {
    let mut w = SMatrix::<T, N, N>::zeros();
    for j in 0..N {
        w[(j, j)] = T::one() / l[(j, j)];
    }
    for j in 0..N {
        for i in (j + 1)..N {
            let mut s = T::zero();
            for k in j..i {
                s += l[(i, k)] * w[(k, j)];
            }
            w[(i, j)] = -s * w[(i, i)];
        }
    }
    let mut inv = SMatrix::<T, N, N>::zeros();
    for i in 0..N {
        for j in 0..=i {
            let mut s = T::zero();
            for k in i..N {
                s += w[(k, i)] * w[(k, j)];
            }
            inv[(i, j)] = s;
            inv[(j, i)] = s;
        }
    }
    inv
}

/// x = A⁻¹ b from the Cholesky factor L of A = L Lᵀ: L y = b forward, then
/// Lᵀ x = y backward, N² multiplications.
pub(crate) fn solve_with_cholesky<T: Scalar, const N: usize>(
    l: &SMatrix<T, N, N>,
    b: &SVector<T, N>,
) -> SVector<T, N> {
    let mut x = *b;
    for i in 0..N {
        let mut s = x[i];
        for k in 0..i {
            s -= l[(i, k)] * x[k];
        }
        x[i] = s / l[(i, i)];
    }
    for i in (0..N).rev() {
        let mut s = x[i];
        for k in (i + 1)..N {
            s -= l[(k, i)] * x[k];
        }
        x[i] = s / l[(i, i)];
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix3;

    #[test]
    fn factors_and_locates_a_dependent_column() {
        let a = Matrix3::new(4.0, 2.0, 0.0, 2.0, 5.0, 1.0, 0.0, 1.0, 3.0);
        let l = cholesky_or_failing_pivot(&a, 1e-12).unwrap();
        assert!((l * l.transpose() - a).amax() < 1e-14);
        let inv = inverse_from_cholesky(&l);
        assert!((inv * a - Matrix3::identity()).amax() < 1e-14);
        // Column 1 equal to column 0: the pivot of column 1 vanishes.
        let b = Matrix3::new(1.0, 1.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 2.0);
        assert_eq!(cholesky_or_failing_pivot(&b, 1e-12).unwrap_err(), (1, 0.0));
    }
}

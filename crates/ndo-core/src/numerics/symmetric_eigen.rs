//! Eigenvalues of small symmetric matrices, without allocation.

use nalgebra::{SMatrix, SVector};

use crate::Scalar;

/// The eigenvalues of a symmetric N×N matrix (in no particular order).
pub(crate) fn symmetric_eigenvalues<T: Scalar, const N: usize>(
    m: &SMatrix<T, N, N>,
) -> SVector<T, N> {
    jacobi(m, None)
}

/// The eigenvalues λ and orthonormal eigenvectors V of a symmetric N×N
/// matrix, m = V diag(λ) Vᵀ (column i of V belongs to λ_i).
pub(crate) fn symmetric_eigen<T: Scalar, const N: usize>(
    m: &SMatrix<T, N, N>,
) -> (SVector<T, N>, SMatrix<T, N, N>) {
    let mut v = SMatrix::identity();
    let values = jacobi(m, Some(&mut v));
    (values, v)
}

/// Cyclic Jacobi rotations, accumulated into `vectors` if given. Each sweep
/// annihilates every off-diagonal entry once; convergence is quadratic, and
/// the sweeps stop once the off-diagonal part is below the rounding of the
/// diagonal (at most 32 sweeps).
fn jacobi<T: Scalar, const N: usize>(
    m: &SMatrix<T, N, N>,
    mut vectors: Option<&mut SMatrix<T, N, N>>,
) -> SVector<T, N> {
    let mut a = (m + m.transpose()) * T::of(0.5);
    for _ in 0..32 {
        let mut off = T::zero();
        let mut diag = T::zero();
        for i in 0..N {
            diag += a[(i, i)] * a[(i, i)];
            for j in (i + 1)..N {
                off += a[(i, j)] * a[(i, j)];
            }
        }
        if !(off > T::default_epsilon() * T::default_epsilon() * diag) {
            break;
        }
        for p in 0..N {
            for q in (p + 1)..N {
                let apq = a[(p, q)];
                if apq == T::zero() {
                    continue;
                }
                // The rotation that zeroes a_pq (Golub & Van Loan, 8.5.2).
                let tau = (a[(q, q)] - a[(p, p)]) / (apq + apq);
                let t = tau.signum() / (tau.abs() + (T::one() + tau * tau).sqrt());
                let t = if tau == T::zero() { T::one() } else { t };
                let c = T::one() / (T::one() + t * t).sqrt();
                let s = t * c;
                rotate_columns(&mut a, p, q, c, s);
                for k in 0..N {
                    let apk = a[(p, k)];
                    let aqk = a[(q, k)];
                    a[(p, k)] = c * apk - s * aqk;
                    a[(q, k)] = s * apk + c * aqk;
                }
                if let Some(v) = vectors.as_deref_mut() {
                    rotate_columns(v, p, q, c, s);
                }
            }
        }
    }
    SVector::from_fn(|i, _| a[(i, i)])
}

/// Columns p and q of `a` times the rotation [[c, s], [−s, c]].
fn rotate_columns<T: Scalar, const N: usize>(
    a: &mut SMatrix<T, N, N>,
    p: usize,
    q: usize,
    c: T,
    s: T,
) {
    for k in 0..N {
        let akp = a[(k, p)];
        let akq = a[(k, q)];
        a[(k, p)] = c * akp - s * akq;
        a[(k, q)] = s * akp + c * akq;
    }
}

/// The smallest and largest eigenvalue of a symmetric matrix.
pub(crate) fn symmetric_extremes<T: Scalar, const N: usize>(m: &SMatrix<T, N, N>) -> (T, T) {
    let eig = symmetric_eigenvalues(m);
    let mut lo = eig[0];
    let mut hi = eig[0];
    for &v in eig.iter() {
        if v < lo {
            lo = v;
        }
        if v > hi {
            hi = v;
        }
    }
    (lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix3;

    #[test]
    fn matches_a_known_spectrum() {
        // Q diag(1, 2, 5) Qᵀ for a rotation Q.
        let q = nalgebra::Rotation3::from_euler_angles(0.3, -1.1, 2.0).into_inner();
        let m = q * Matrix3::from_diagonal(&nalgebra::Vector3::new(1.0, 2.0, 5.0)) * q.transpose();
        let (lo, hi): (f64, f64) = symmetric_extremes(&m);
        assert!(
            (lo - 1.0).abs() < 1e-13 && (hi - 5.0).abs() < 1e-13,
            "{lo} {hi}"
        );
        let mut e: [f64; 3] = symmetric_eigenvalues(&m).into();
        e.sort_by(f64::total_cmp);
        assert!((e[1] - 2.0).abs() < 1e-13);
    }

    #[test]
    fn its_vectors_rebuild_the_matrix() {
        let q = nalgebra::Rotation3::from_euler_angles(-0.7, 0.4, 1.3).into_inner();
        let m = q * Matrix3::from_diagonal(&nalgebra::Vector3::new(1e-6, 3.0, 3.0)) * q.transpose();
        let (values, v): (nalgebra::Vector3<f64>, Matrix3<f64>) = symmetric_eigen(&m);
        let rebuilt = v * Matrix3::from_diagonal(&values) * v.transpose();
        assert!(
            (rebuilt - m).abs().max() < 1e-14,
            "{}",
            (rebuilt - m).abs().max()
        );
        assert!((v.transpose() * v - Matrix3::identity()).abs().max() < 1e-14);
    }
}

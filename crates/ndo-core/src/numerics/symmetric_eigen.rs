//! Eigenvalues of small symmetric matrices, without allocation.

use nalgebra::{SMatrix, SVector};

use crate::Scalar;

/// The eigenvalues of a symmetric N×N matrix (in no particular order), by
/// cyclic Jacobi rotations. Each sweep annihilates every off-diagonal entry
/// once; convergence is quadratic, and the sweeps stop once the off-diagonal
/// part is below the rounding of the diagonal (at most 32 sweeps).
pub(crate) fn symmetric_eigenvalues<T: Scalar, const N: usize>(
    m: &SMatrix<T, N, N>,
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
                for k in 0..N {
                    let akp = a[(k, p)];
                    let akq = a[(k, q)];
                    a[(k, p)] = c * akp - s * akq;
                    a[(k, q)] = s * akp + c * akq;
                }
                for k in 0..N {
                    let apk = a[(p, k)];
                    let aqk = a[(q, k)];
                    a[(p, k)] = c * apk - s * aqk;
                    a[(q, k)] = s * apk + c * aqk;
                }
            }
        }
    }
    SVector::from_fn(|i, _| a[(i, i)])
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
}

//! Closed-form exponential and spectrum of small matrices, without allocation.

use nalgebra::{Complex, Matrix2, SMatrix, SVector};

use crate::Scalar;
use crate::numerics::exp_times_vector::{ExpPlan, exp_minus_identity_times};
use crate::numerics::pade::expm_pade;

/// s = tr(A)/2 and δ² = s² − det A of a 2×2 matrix, whose eigenvalues are
/// s ± δ: the two numbers every 2×2 closed form here starts from. δ² is
/// computed as ((a₀₀ − a₁₁)/2)² + a₀₁ a₁₀, which equals s² − det A without
/// cancelling two large squares when the eigenvalues nearly coincide.
#[inline(always)]
fn half_trace_and_discriminant<T: Scalar>(a: &Matrix2<T>) -> (T, T) {
    let half = T::of(0.5);
    let s = (a[(0, 0)] + a[(1, 1)]) * half;
    let d = (a[(0, 0)] - a[(1, 1)]) * half;
    (s, d * d + a[(0, 1)] * a[(1, 0)])
}

/// exp(A) for a 2×2 matrix, in closed form (docs/theory.md §5).
///
/// With s = tr(A)/2 and δ² = s² − det A (the eigenvalues are s ± δ),
///
/// ```text
/// exp(A) = e^s (cosh δ · I + sinh(δ)/δ · (A − s I))     δ² > 0
/// exp(A) = e^s (cos ω · I + sin(ω)/ω · (A − s I))       δ² = −ω² < 0
/// ```
///
/// The real branch is evaluated through e^{s±δ} so that it cannot overflow
/// when exp(A) itself is bounded (the observer only ever exponentiates
/// matrices with eigenvalues in the left half-plane), and through `exp_m1`
/// near δ = 0 so that sinh(δ)/δ keeps full precision.
#[inline]
pub(crate) fn exp2<T: Scalar>(a: &Matrix2<T>) -> Matrix2<T> {
    let (p, q) = exp2_coefficients(a);
    Matrix2::new(
        p + q * a[(0, 0)],
        q * a[(0, 1)],
        q * a[(1, 0)],
        p + q * a[(1, 1)],
    )
}

/// exp(A) = p I + q A for a 2×2 matrix (Cayley–Hamilton), with (p, q) as in
/// [`exp2`]. Applying it to a vector as p v + q (A v) costs two fewer
/// matrix products than forming exp(A).
#[inline]
pub(crate) fn exp2_coefficients<T: Scalar>(a: &Matrix2<T>) -> (T, T) {
    let half = T::of(0.5);
    let (s, delta2) = half_trace_and_discriminant(a);
    // exp(A) = p' I + q (A − s I)
    let (p, q) = if delta2 > T::zero() {
        let delta = delta2.sqrt();
        if delta > half {
            let hi = (s + delta).exp();
            let lo = (s - delta).exp();
            ((hi + lo) * half, (hi - lo) / (delta + delta))
        } else {
            let lo = (s - delta).exp();
            let m1 = (delta + delta).exp_m1();
            (lo * (T::one() + m1 * half), lo * m1 / (delta + delta))
        }
    } else if delta2 < T::zero() {
        let omega = (-delta2).sqrt();
        let es = s.exp();
        (es * omega.cos(), es * omega.sin() / omega)
    } else {
        let es = s.exp();
        (es, es)
    };
    (p - q * s, q)
}

/// exp(A) − I = (p − 1) I + q A for a 2×2 matrix, with p − 1 computed
/// without subtracting 1 from p, so that it keeps its relative precision
/// when A is small (docs/theory.md §5).
///
/// With s = tr(A)/2, δ² = s² − det A and exp(A) = p' I + q (A − s I):
///
/// ```text
/// p' − 1 = expm1(s) cosh δ + 2 sinh²(δ/2)     δ² > 0, δ small
/// p' − 1 = expm1(s) cos ω − 2 sin²(ω/2)       δ² = −ω² < 0
/// p − 1  = (p' − 1) − q s
/// ```
///
/// The real branch with δ > 1/2 is evaluated through e^{s±δ} so that it
/// cannot overflow when exp(A) itself is bounded (the observer only ever
/// exponentiates matrices with eigenvalues in the left half-plane); there A
/// is not small and p − 1 needs no special care.
#[inline]
pub(crate) fn exp2_increment_coefficients<T: Scalar>(a: &Matrix2<T>) -> (T, T) {
    let half = T::of(0.5);
    let two = T::of(2.0);
    let (s, delta2) = half_trace_and_discriminant(a);
    // exp(A) = p' I + q (A − s I); p1 = p' − 1.
    let (p1, q) = if delta2 > T::zero() {
        let delta = delta2.sqrt();
        if delta > half {
            let hi = (s + delta).exp();
            let lo = (s - delta).exp();
            ((hi + lo) * half - T::one(), (hi - lo) / (delta + delta))
        } else {
            // With σ = sinh(δ/2): cosh δ = 1 + 2σ², sinh δ = 2σ √(1 + σ²).
            let sh = (delta * half).sinh();
            let sh2 = sh * sh;
            let em1 = s.exp_m1();
            let sinhc = if delta > T::zero() {
                two * sh * (T::one() + sh2).sqrt() / delta
            } else {
                T::one()
            };
            (
                em1 * (T::one() + two * sh2) + two * sh2,
                (em1 + T::one()) * sinhc,
            )
        }
    } else if delta2 < T::zero() {
        // With (σ, γ) = (sin, cos)(ω/2): cos ω = 1 − 2σ², sin ω = 2σγ.
        let omega = (-delta2).sqrt();
        let (sn, cs) = (omega * half).sin_cos();
        let sn2 = sn * sn;
        let em1 = s.exp_m1();
        (
            em1 * (T::one() - two * sn2) - two * sn2,
            (em1 + T::one()) * two * sn * cs / omega,
        )
    } else {
        let em1 = s.exp_m1();
        (em1, em1 + T::one())
    };
    (p1 - q * s, q)
}

/// (exp(A) − I) v, without forming exp(A) and subtracting I: through
/// [`exp2_increment_coefficients`] for N = 2, otherwise by `plan`
/// (`exp_times_vector.rs`).
#[inline]
pub(crate) fn expm_increment_times<T: Scalar, const N: usize>(
    a: &SMatrix<T, N, N>,
    v: &SVector<T, N>,
    plan: ExpPlan<T>,
) -> SVector<T, N> {
    if N == 2 {
        let (p1, q) = exp2_increment_coefficients(&a.fixed_view::<2, 2>(0, 0).into_owned());
        v * p1 + (a * v) * q
    } else {
        exp_minus_identity_times(a, v, plan)
    }
}

/// exp(A) for an N×N matrix: the closed form for N = 2, otherwise scaling
/// and squaring around the [13/13] Padé approximant (N. J. Higham, SIAM J.
/// Matrix Anal. Appl. 26(4), 2005). Only matrix products and one inverse, so
/// no allocation. NaN entries if A is not finite.
///
/// ```
/// use ndo_core::nalgebra::Matrix3;
/// let e = ndo_core::expm(&Matrix3::from_diagonal_element(-1.0));
/// assert!((e[(1, 1)] - (-1.0f64).exp()).abs() < 1e-15);
/// ```
#[inline]
pub fn expm<T: Scalar, const N: usize>(a: &SMatrix<T, N, N>) -> SMatrix<T, N, N> {
    if N == 2 {
        let e = exp2(&a.fixed_view::<2, 2>(0, 0).into_owned());
        let mut out = SMatrix::<T, N, N>::zeros();
        out.fixed_view_mut::<2, 2>(0, 0).copy_from(&e);
        out
    } else {
        expm_pade(a, 0)
    }
}

/// |z| for a complex number.
#[inline]
pub(crate) fn modulus<T: Scalar>(z: Complex<T>) -> T {
    z.re.hypot(z.im)
}

/// The eigenvalues of a 2×2 real matrix, s ± δ with s = tr/2 and
/// δ² = s² − det (a complex pair when δ² < 0).
pub(crate) fn eigenvalues2<T: Scalar>(a: &Matrix2<T>) -> [Complex<T>; 2] {
    let (s, delta2) = half_trace_and_discriminant(a);
    if delta2 >= T::zero() {
        let delta = delta2.sqrt();
        [
            Complex::new(s + delta, T::zero()),
            Complex::new(s - delta, T::zero()),
        ]
    } else {
        let omega = (-delta2).sqrt();
        [Complex::new(s, omega), Complex::new(s, -omega)]
    }
}

/// The spectral radius of an N×N matrix by Gelfand's formula,
/// ρ(M) = lim ‖M^(2^k)‖^(2^−k), squaring 48 times with renormalisation so
/// nothing overflows. Used only at construction, for N > 2.
pub(crate) fn spectral_radius<T: Scalar, const N: usize>(m: &SMatrix<T, N, N>) -> T {
    let mut a = *m;
    let mut log_rho = T::zero();
    let mut weight = T::one();
    for _ in 0..48 {
        let n = a.norm();
        if !(n > T::zero()) || !n.is_finite() {
            return if n == T::zero() {
                T::zero()
            } else {
                T::of(f64::NAN)
            };
        }
        log_rho += weight * n.ln();
        a /= n;
        a = a * a;
        weight *= T::of(0.5);
    }
    let n = a.norm();
    if n > T::zero() {
        log_rho += weight * n.ln();
    }
    log_rho.exp()
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix2, Matrix3};

    /// exp(A) by its Taylor series with scaling and squaring, in f64 throughout
    /// (a reference independent of both closed forms).
    fn exp_series<const N: usize>(
        a: &nalgebra::SMatrix<f64, N, N>,
    ) -> nalgebra::SMatrix<f64, N, N> {
        let mut s = 0;
        let mut x = *a;
        while x.norm() > 0.01 {
            x /= 2.0;
            s += 1;
        }
        let mut term = nalgebra::SMatrix::<f64, N, N>::identity();
        let mut sum = term;
        for k in 1..30 {
            term = term * x / k as f64;
            sum += term;
        }
        for _ in 0..s {
            sum = sum * sum;
        }
        sum
    }

    fn sample_matrices() -> Vec<Matrix2<f64>> {
        vec![
            Matrix2::new(-1.0, 0.5, 0.2, -3.0),      // real, distinct
            Matrix2::new(-1.0, 2.0, -2.0, -1.0),     // complex pair
            Matrix2::new(-2.0, 1.0, 0.0, -2.0),      // Jordan block, δ = 0
            Matrix2::new(-2.0, 1e-9, -1e-9, -2.0),   // nearly repeated, complex
            Matrix2::new(-2.0, 1e-9, 1e-9, -2.0),    // nearly repeated, real
            Matrix2::new(-40.0, 30.0, 5.0, -20.0),   // stiff, like −L h at c = 50
            Matrix2::new(-900.0, 100.0, 50.0, -1.0), // eigenvalues far apart
            Matrix2::new(0.3, -0.2, 0.1, 0.4),       // growing
            Matrix2::zeros(),
        ]
    }

    #[test]
    fn closed_form_exponential_matches_the_series() {
        for a in sample_matrices() {
            let e = exp2(&a);
            let r = exp_series(&a);
            // The reference squares s = log2(‖A‖/0.01) times, each squaring
            // doubling its relative rounding error: allow 8·2^s·ε of it.
            let s = (a.norm() / 0.01).log2().max(0.0).ceil();
            let tol = 8.0 * s.exp2() * f64::EPSILON;
            let scale = r.amax().max(1e-300);
            assert!((e - r).amax() <= tol * scale + 1e-300, "{a}: {e} vs {r}");
        }
    }

    #[test]
    fn closed_form_exponential_never_overflows_when_the_result_is_bounded() {
        // Eigenvalues −1 and −2000: e^{2δ} alone would overflow.
        let a = Matrix2::<f64>::new(-2000.0, 0.0, 3.0, -1.0);
        let e = exp2(&a);
        assert!(e.iter().all(|v| v.is_finite()), "{e}");
        assert!((e[(1, 1)] - (-1.0f64).exp()).abs() < 1e-15);
    }

    #[test]
    fn general_exponential_matches_the_series_in_three_dimensions() {
        let a = Matrix3::new(-3.0, 1.0, 0.2, 0.5, -2.0, 0.7, -0.1, 0.4, -5.0);
        for scale in [1e-3, 1.0, 30.0] {
            let m = a * scale;
            let e = expm(&m);
            let r = exp_series(&m);
            assert!((e - r).amax() <= 1e-12 * r.amax().max(1e-300), "{e} vs {r}");
        }
        // and the 2×2 path of expm is the closed form
        let b = sample_matrices()[1];
        assert_eq!(expm(&b), exp2(&b));
    }

    #[test]
    fn eigenvalues_and_spectral_radius_match_nalgebra() {
        for a in sample_matrices() {
            let mine = eigenvalues2(&a);
            let rho_ref = a
                .complex_eigenvalues()
                .iter()
                .map(|z| z.norm())
                .fold(0.0, f64::max);
            let rho_mine = mine[0].norm().max(mine[1].norm());
            assert!(
                (rho_mine - rho_ref).abs() <= 1e-9 * rho_ref.max(1e-12),
                "{a}"
            );
            let rho_gelfand = spectral_radius(&a);
            assert!(
                (rho_gelfand - rho_ref).abs() <= 1e-6 * rho_ref.max(1e-12),
                "{a}: {rho_gelfand} vs {rho_ref}"
            );
        }
    }
}

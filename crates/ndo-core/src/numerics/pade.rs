//! exp(A) and exp(A) − I of an N×N matrix by scaling and squaring around the
//! [13/13] Padé approximant (N. J. Higham, "The scaling and squaring method
//! for the matrix exponential revisited", SIAM J. Matrix Anal. Appl. 26(4),
//! 2005), with fixed-size types: no allocation, and a cost that depends only
//! on the number of squarings (docs/theory.md §5).

use nalgebra::SMatrix;

use crate::Scalar;

/// The largest ‖X‖₁ at which the [13/13] approximant's backward error is
/// below f64's unit roundoff (Higham 2005, Table 2.3).
const THETA_13: f64 = 5.371_920_351_148_152;

/// The coefficients of the [13/13] approximant, scaled so that b₁₃ = 1:
/// b_j = (26 − j)! / (j! (13 − j)!).
const B: [f64; 14] = [
    64_764_752_532_480_000.0,
    32_382_376_266_240_000.0,
    7_771_770_303_897_600.0,
    1_187_353_796_428_800.0,
    129_060_195_264_000.0,
    10_559_470_521_600.0,
    670_442_572_800.0,
    33_522_128_640.0,
    1_323_241_920.0,
    40_840_800.0,
    960_960.0,
    16_380.0,
    182.0,
    1.0,
];

/// ‖A‖₁, the largest column sum of |a_ij|; NaN if an entry is NaN.
pub(crate) fn norm1<T: Scalar, const N: usize>(a: &SMatrix<T, N, N>) -> T {
    let mut worst = T::zero();
    for j in 0..N {
        let mut sum = T::zero();
        for i in 0..N {
            sum += a[(i, j)].abs();
        }
        if !(sum <= worst) {
            worst = sum;
        }
    }
    worst
}

/// The fewest squarings s with ‖A‖₁ / 2^s ≤ θ₁₃ (at most 1100, where any
/// finite f64 norm is scaled below it); `None` if the norm is not finite.
pub(crate) fn squarings_for<T: Scalar>(norm1: T) -> Option<u32> {
    if !norm1.is_finite() {
        return None;
    }
    let theta = T::of(THETA_13);
    let mut x = norm1;
    let mut s = 0;
    while x > theta && s < 1100 {
        x *= T::of(0.5);
        s += 1;
    }
    Some(s)
}

/// U and V of the approximant exp(X) ≈ (V − U)⁻¹ (V + U): U odd and V even
/// in X, each built from X², X⁴ and X⁶ (six matrix products in all); the caller then inverts V − U, which is well
/// conditioned for ‖X‖₁ ≤ θ₁₃.
fn odd_and_even<T: Scalar, const N: usize>(
    x: &SMatrix<T, N, N>,
) -> (SMatrix<T, N, N>, SMatrix<T, N, N>) {
    let b = |j: usize| T::of(B[j]);
    let eye = SMatrix::<T, N, N>::identity();
    let x2 = x * x;
    let x4 = x2 * x2;
    let x6 = x4 * x2;
    let u_high = x6 * (x6 * b(13) + x4 * b(11) + x2 * b(9));
    let u = x * (u_high + x6 * b(7) + x4 * b(5) + x2 * b(3) + eye * b(1));
    let v_high = x6 * (x6 * b(12) + x4 * b(10) + x2 * b(8));
    let v = v_high + x6 * b(6) + x4 * b(4) + x2 * b(2) + eye * b(0);
    (u, v)
}

/// A scaled by 2^−s for s = max(`min_squarings`, the squarings its norm
/// needs), with s; `None` if A is not finite.
fn scaled<T: Scalar, const N: usize>(
    a: &SMatrix<T, N, N>,
    min_squarings: u32,
) -> Option<(SMatrix<T, N, N>, u32)> {
    let s = squarings_for(norm1(a))?.max(min_squarings);
    // 2^−s by exact halvings of a scalar (s ≤ 1024 for any finite norm, so
    // it stays representable), then one scaling of the matrix.
    let mut scale = T::one();
    for _ in 0..s {
        scale *= T::of(0.5);
    }
    Some((a * scale, s))
}

/// The scaled approximant's parts: (V − U)⁻¹, U, V and the squarings s;
/// `None` if A is not finite or V − U is singular.
#[allow(clippy::type_complexity)]
fn approximant<T: Scalar, const N: usize>(
    a: &SMatrix<T, N, N>,
    min_squarings: u32,
) -> Option<(SMatrix<T, N, N>, SMatrix<T, N, N>, SMatrix<T, N, N>, u32)> {
    let (x, s) = scaled(a, min_squarings)?;
    let (u, v) = odd_and_even(&x);
    let inv = (v - u).try_inverse()?;
    Some((inv, u, v, s))
}

/// exp(A): scaling and squaring around the [13/13] Padé approximant, with
/// at least `min_squarings` squarings (a caller that knows a bound on ‖A‖
/// fixes the cost with it). NaN if A is not finite or V − U is singular.
pub(crate) fn expm_pade<T: Scalar, const N: usize>(
    a: &SMatrix<T, N, N>,
    min_squarings: u32,
) -> SMatrix<T, N, N> {
    let Some((inv, u, v, s)) = approximant(a, min_squarings) else {
        return SMatrix::repeat(T::of(f64::NAN));
    };
    let mut e = inv * (v + u);
    for _ in 0..s {
        e = e * e;
    }
    e
}

/// exp(A) − I, accurate to its own relative precision when A is small: the
/// approximant's exp(X) − I = (V − U)⁻¹ (V + U) − I = 2 (V − U)⁻¹ U needs no
/// subtraction, and each squaring is exp(2X) − I = E (E + 2I). At least
/// `min_squarings` squarings; NaN if A is not finite or V − U is singular.
pub(crate) fn expm_minus_identity_pade<T: Scalar, const N: usize>(
    a: &SMatrix<T, N, N>,
    min_squarings: u32,
) -> SMatrix<T, N, N> {
    let Some((inv, u, _, s)) = approximant(a, min_squarings) else {
        return SMatrix::repeat(T::of(f64::NAN));
    };
    let two = T::of(2.0);
    let mut e = inv * (u * two);
    for _ in 0..s {
        e = e * e + e * two;
    }
    e
}

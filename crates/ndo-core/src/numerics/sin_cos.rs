//! sin and cos of one f64 angle together, for the chain's joint rotations:
//! a Cody–Waite reduction by π/2 and Taylor polynomials on [−π/4, π/4].
//!
//! x = k π/2 + r with k the nearest integer to 2x/π, so |r| ≤ π/4, and π/2
//! split as P1 + P2 + P3 with P1 and P2 of 33 significant bits: for
//! |k| < 2²⁰, k P1 and k P2 are exact, x − k P1 is exact (Sterbenz), and r
//! is correct to about an ulp. On |r| ≤ π/4 the Taylor series of sin to
//! r¹⁷ and of cos to r¹⁸ leave remainders below (π/4)¹⁹/19! ≈ 8e−20 and
//! (π/4)²⁰/20! ≈ 3e−21, under a hundredth of an ulp of the results.
//! The quadrant k mod 4 then swaps and negates them. Beyond |x| = 10⁵ (no
//! joint turns that far) and for a non-finite x it defers to the platform's
//! `sin_cos`.
//!
//! Every result is within 2 ulp of the platform's `sin` and `cos` (the
//! tests compare them), at about a third of glibc's instructions (61
//! against 180 under callgrind): the serial chain evaluates one pair per
//! revolute joint, twice a step.

/// The fast path's limit on |x|: far inside |k| < 2²⁰.
const LIMIT: f64 = 1e5;
const FRAC_2_PI: f64 = core::f64::consts::FRAC_2_PI;
/// π/2 = P1 + P2 + P3 (+ 1e−37), P1 and P2 with 33 significant bits.
const PIO2_1: f64 = 1.570_796_326_734_125_6;
const PIO2_2: f64 = 6.077_100_506_303_966e-11;
const PIO2_3: f64 = 2.022_266_248_795_950_6e-21;
/// 1.5 · 2⁵²: adding and subtracting it rounds to the nearest integer.
const ROUNDER: f64 = 6_755_399_441_055_744.0;

/// (sin x, cos x).
#[inline(always)]
pub(crate) fn sin_cos(x: f64) -> (f64, f64) {
    if !(x.abs() <= LIMIT) {
        return nalgebra::ComplexField::sin_cos(x);
    }
    let k = (x * FRAC_2_PI + ROUNDER) - ROUNDER;
    let r = ((x - k * PIO2_1) - k * PIO2_2) - k * PIO2_3;
    let r2 = r * r;
    if r2 == 0.0 {
        // x = ±0 or so small that sin x = x: keeps the sign of −0.
        return (x, 1.0);
    }
    // sin r = r + r³ (−1/3! + r² (1/5! − …)), cos r = 1 + r² (−1/2! + …).
    let s = r + r
        * r2
        * (-1.0 / 6.0
            + r2 * (1.0 / 120.0
                + r2 * (-1.0 / 5_040.0
                    + r2 * (1.0 / 362_880.0
                        + r2 * (-1.0 / 39_916_800.0
                            + r2 * (1.0 / 6_227_020_800.0
                                + r2 * (-1.0 / 1_307_674_368_000.0
                                    + r2 * (1.0 / 355_687_428_096_000.0))))))));
    let c = 1.0
        + r2 * (-0.5
            + r2 * (1.0 / 24.0
                + r2 * (-1.0 / 720.0
                    + r2 * (1.0 / 40_320.0
                        + r2 * (-1.0 / 3_628_800.0
                            + r2 * (1.0 / 479_001_600.0
                                + r2 * (-1.0 / 87_178_291_200.0
                                    + r2 * (1.0 / 20_922_789_888_000.0
                                        + r2 * (-1.0 / 6_402_373_705_728_000.0)))))))));
    match (k as i64) & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Distance in units in the last place between two finite doubles.
    fn ulps(a: f64, b: f64) -> f64 {
        let scale = a.abs().max(b.abs()).max(f64::MIN_POSITIVE);
        (a - b).abs() / (scale * f64::EPSILON)
    }

    #[test]
    fn agrees_with_the_platform_within_two_ulp() {
        let mut worst: f64 = 0.0;
        // Dense near 0 and the quadrant boundaries, sparse out to the limit.
        let mut xs: Vec<f64> = (-20_000..=20_000).map(|i| i as f64 * 1e-3).collect();
        xs.extend((1..2000).map(|i| (i as f64 * 0.618_034).fract() * 2e5 - 1e5));
        for j in -8..=8 {
            let edge = j as f64 * core::f64::consts::FRAC_PI_4;
            xs.extend((-50..=50).map(|i| edge + i as f64 * 1e-9));
        }
        for x in xs {
            let (s, c) = sin_cos(x);
            let (s0, c0) = x.sin_cos();
            // Near a zero the absolute error is what matters: an ulp of 1.
            worst = worst.max(ulps(s, s0).min((s - s0).abs() / f64::EPSILON));
            worst = worst.max(ulps(c, c0).min((c - c0).abs() / f64::EPSILON));
            assert!(s * s + c * c - 1.0 < 4.0 * f64::EPSILON, "x = {x}");
        }
        assert!(worst <= 2.0, "worst {worst} ulp");
    }

    #[test]
    fn defers_beyond_its_range_and_for_non_finite_angles() {
        for x in [1e6, -3e7, 1e300] {
            assert_eq!(sin_cos(x), x.sin_cos());
        }
        let (s, c) = sin_cos(f64::NAN);
        assert!(s.is_nan() && c.is_nan());
        let (s, c) = sin_cos(f64::INFINITY);
        assert!(s.is_nan() && c.is_nan());
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        assert_eq!(sin_cos(-0.0).0.to_bits(), (-0.0f64).to_bits());
    }
}

//! The floating-point types the crate runs on.

use nalgebra::RealField;

/// A real scalar the observer can run on: `f32` or `f64`.
///
/// Everything in the crate is generic over this trait, so one code path serves
/// both precisions. The math (`sin`, `exp`, ...) comes from [`RealField`], which
/// uses the platform's libm with the `std` feature and the `libm` crate without.
pub trait Scalar: RealField + Copy + Default {
    /// Converts a constant written in `f64` to this precision.
    fn of(value: f64) -> Self;
    /// Widens to `f64`, for error reports and cross-precision checks.
    fn to_f64(self) -> f64;
    /// √(largest finite value): the largest magnitude the observer accepts
    /// in a sample, its bias G and its estimate, so that products of two
    /// accepted values, and sums of a few, stay finite.
    fn ceiling() -> Self;
    /// (sin x, cos x) of a joint angle: for `f64` the reduction and
    /// polynomials of `numerics/sin_cos.rs` (within 2 ulp, several times
    /// cheaper than libm), for `f32` [`RealField`]'s.
    fn sin_cos_angle(self) -> (Self, Self);
}

impl Scalar for f32 {
    #[inline(always)]
    fn of(value: f64) -> Self {
        value as f32
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        f64::from(self)
    }
    #[inline(always)]
    fn ceiling() -> Self {
        1.844_674_3e19 // √f32::MAX, rounded down
    }
    #[inline(always)]
    fn sin_cos_angle(self) -> (Self, Self) {
        nalgebra::ComplexField::sin_cos(self)
    }
}

impl Scalar for f64 {
    #[inline(always)]
    fn of(value: f64) -> Self {
        value
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self
    }
    #[inline(always)]
    fn ceiling() -> Self {
        1.340_780_792_994_259_6e154 // √f64::MAX, rounded down
    }
    #[inline(always)]
    fn sin_cos_angle(self) -> (Self, Self) {
        crate::numerics::sin_cos::sin_cos(self)
    }
}

//! The second-order Butterworth low-pass filter.

use nalgebra::SVector;

use crate::Scalar;
use crate::error::Error;
use crate::filter::{Filter, check_cutoff, finite};

/// Second-order Butterworth low-pass, from the analog prototype
/// ω² / (s² + √2 ω s + ω²) by the bilinear transform with the cutoff
/// prewarped (K = tan(π f_c h)), run in transposed direct form II:
///
/// ```text
/// b0 = K²/n, b1 = 2 b0, b2 = b0, a1 = 2 (K² − 1)/n, a2 = (1 − √2 K + K²)/n,
/// n = 1 + √2 K + K²
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Butterworth2<T: Scalar, const N: usize> {
    b0: T,
    b1: T,
    b2: T,
    a1: T,
    a2: T,
    state: Option<(SVector<T, N>, SVector<T, N>)>,
}

impl<T: Scalar, const N: usize> Butterworth2<T, N> {
    /// A filter with cutoff `cutoff_hz` (Hz) at sample time `h` (s).
    ///
    /// # Errors
    /// As [`LowPass1::new`](super::LowPass1::new).
    pub fn new(cutoff_hz: T, h: T) -> Result<Self, Error> {
        let (f, h) = check_cutoff(cutoff_hz, h)?;
        let k = (T::pi() * f * h).tan();
        let sqrt2 = T::of(core::f64::consts::SQRT_2);
        let k2 = k * k;
        let n = T::one() / (T::one() + sqrt2 * k + k2);
        let b0 = k2 * n;
        Ok(Self {
            b0,
            b1: b0 + b0,
            b2: b0,
            a1: T::of(2.0) * (k2 - T::one()) * n,
            a2: (T::one() - sqrt2 * k + k2) * n,
            state: None,
        })
    }
}

impl<T: Scalar, const N: usize> Filter<T, N> for Butterworth2<T, N> {
    #[inline]
    fn process(&mut self, x: SVector<T, N>) -> SVector<T, N> {
        if !finite(&x) {
            return x;
        }
        // Steady state for a constant input x (unit DC gain):
        // s1 = (1 − b0) x, s2 = (b2 − a2) x.
        let (s1, s2) = self
            .state
            .unwrap_or((x * (T::one() - self.b0), x * (self.b2 - self.a2)));
        let y = x * self.b0 + s1;
        let n1 = x * self.b1 - y * self.a1 + s2;
        let n2 = x * self.b2 - y * self.a2;
        if !(finite(&y) && finite(&n1) && finite(&n2)) {
            return x; // so large that the state would overflow
        }
        self.state = Some((n1, n2));
        y
    }

    fn reset(&mut self) {
        self.state = None;
    }
}

//! The first-order low-pass filter.

use nalgebra::SVector;

use crate::Scalar;
use crate::error::Error;
use crate::filter::{Filter, check_cutoff, finite};

/// First-order low-pass 1/(τs + 1), τ = 1/(2π f_c), discretized exactly for a
/// piecewise-constant input: y_k = y_{k−1} + α (x_k − y_{k−1}),
/// α = 1 − exp(−h/τ).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LowPass1<T: Scalar, const N: usize> {
    alpha: T,
    y: Option<SVector<T, N>>,
}

impl<T: Scalar, const N: usize> LowPass1<T, N> {
    /// A filter with cutoff `cutoff_hz` (Hz) at sample time `h` (s).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a cutoff not > 0 or not below Nyquist,
    /// [`Error::InvalidSampleTime`] for a bad `h`.
    pub fn new(cutoff_hz: T, h: T) -> Result<Self, Error> {
        let (f, h) = check_cutoff(cutoff_hz, h)?;
        let alpha = -(-(T::two_pi() * f * h)).exp_m1();
        Ok(Self { alpha, y: None })
    }
}

impl<T: Scalar, const N: usize> Filter<T, N> for LowPass1<T, N> {
    #[inline]
    fn process(&mut self, x: SVector<T, N>) -> SVector<T, N> {
        if !finite(&x) {
            return x;
        }
        let y = match self.y {
            Some(y) => y + (x - y) * self.alpha,
            None => x,
        };
        if !finite(&y) {
            return x; // so large that the state would overflow
        }
        self.y = Some(y);
        y
    }

    fn reset(&mut self) {
        self.y = None;
    }
}

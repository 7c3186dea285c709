//! Velocity from sampled positions.

use nalgebra::SVector;

use crate::Scalar;
use crate::error::{Error, check_sample_time};
use crate::filter::{Filter, finite};

/// Velocity from sampled positions: the backward difference (θ_k − θ_{k−1})/h
/// through a low-pass filter `F`. The difference alone delays by h/2 and
/// amplifies noise by 1/h; the filter trades more delay for less noise.
/// The first sample has no predecessor and gives velocity 0. A non-finite
/// position is rejected: the state is unchanged and the output is NaN on
/// every joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FilteredDifference<T: Scalar, F, const N: usize> {
    inv_h: T,
    filter: F,
    last: Option<SVector<T, N>>,
}

impl<T: Scalar, F: Filter<T, N>, const N: usize> FilteredDifference<T, F, N> {
    /// A differentiator at sample time `h` (s) followed by `filter`, which
    /// must be designed for the same `h`.
    ///
    /// # Errors
    /// [`Error::InvalidSampleTime`] for `h` not finite and > 0.
    pub fn new(h: T, filter: F) -> Result<Self, Error> {
        let h = check_sample_time(h)?;
        Ok(Self {
            inv_h: T::one() / h,
            filter,
            last: None,
        })
    }
}

impl<T: Scalar, F: Filter<T, N>, const N: usize> Filter<T, N> for FilteredDifference<T, F, N> {
    /// Takes a position sample, returns the velocity estimate.
    #[inline]
    fn process(&mut self, theta: SVector<T, N>) -> SVector<T, N> {
        if !finite(&theta) {
            return SVector::repeat(T::of(f64::NAN));
        }
        let raw = match self.last {
            Some(prev) => (theta - prev) * self.inv_h,
            None => SVector::zeros(),
        };
        if !finite(&raw) {
            return raw;
        }
        self.last = Some(theta);
        self.filter.process(raw)
    }

    fn reset(&mut self) {
        self.last = None;
        self.filter.reset();
    }
}

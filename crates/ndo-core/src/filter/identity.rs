//! The filter that does nothing.

use nalgebra::SVector;

use crate::Scalar;
use crate::filter::Filter;

/// Passes samples through unchanged.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Identity;

impl<T: Scalar, const N: usize> Filter<T, N> for Identity {
    #[inline]
    fn process(&mut self, x: SVector<T, N>) -> SVector<T, N> {
        x
    }
    fn reset(&mut self) {}
}

//! Rows of a log, for batches.

use nalgebra::SVector;

use crate::Scalar;
use crate::error::Error;

/// One row of a log for [`Observer::run_log`](crate::Observer::run_log).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LogRow<T: Scalar, const N: usize> {
    /// θ_k, rad.
    pub theta: SVector<T, N>,
    /// θ̇_k, rad/s.
    pub dtheta: SVector<T, N>,
    /// The input applied from t_k on.
    pub u: SVector<T, N>,
    /// t_k − t_{k−1}, s, or `None` for the nominal sample time.
    pub dt: Option<T>,
}

/// A log row that the observer rejected.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RowError {
    /// Index of the row.
    pub row: usize,
    /// Why it was rejected.
    pub error: Error,
}

impl core::fmt::Display for RowError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "row {}: {}", self.row, self.error)
    }
}

impl core::error::Error for RowError {}

//! `ndo.Health`: what an observer has seen.

use ndo_core::Health;
use pyo3::prelude::*;

use crate::convert::py_repr;

/// What an observer has seen since it was built or since reset_health().
/// Counters saturate at 2**64 − 1.
#[pyclass(name = "Health", module = "ndo._ndo", frozen, get_all)]
#[derive(Clone)]
pub struct PyHealth {
    /// Samples accepted.
    accepted: u64,
    /// Samples rejected (raised or held).
    rejected: u64,
    /// Rejected samples that were held (on_fault="hold").
    held: u64,
    /// Accepted samples beyond the certified speeds.
    uncertified: u64,
    /// Accepted samples whose estimate was clamped.
    saturated: u64,
    /// The largest λ(L(θ))·dt over the accepted updates.
    max_lambda_h: f64,
    /// The last rejection's message, or None.
    last_fault: Option<String>,
}

impl From<Health<f64>> for PyHealth {
    fn from(h: Health<f64>) -> Self {
        Self {
            accepted: h.accepted,
            rejected: h.rejected,
            held: h.held,
            uncertified: h.uncertified,
            saturated: h.saturated,
            max_lambda_h: h.max_lambda_h,
            last_fault: h.last_fault.map(|e| e.to_string()),
        }
    }
}

#[pymethods]
impl PyHealth {
    fn __repr__(&self, py: Python<'_>) -> String {
        format!(
            "Health(accepted={}, rejected={}, held={}, uncertified={}, saturated={}, \
             max_lambda_h={}, last_fault={})",
            self.accepted,
            self.rejected,
            self.held,
            self.uncertified,
            self.saturated,
            py_repr(py, self.max_lambda_h),
            py_repr(py, self.last_fault.as_deref())
        )
    }
}

//! `ndo.VelocityFilter`.

use ndo_core::nalgebra::Vector2;
use ndo_core::{Filter, LowPass, LowPassSpec};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2};
use pyo3::prelude::*;

use crate::convert::{readonly2, rows2, vec2};
use crate::errors::{parameter, to_py};

/// Parses a filter kind and cutoff into the core's specification.
pub fn spec(kind: &str, cutoff_hz: f64) -> PyResult<LowPassSpec<f64>> {
    match kind {
        "none" => Ok(LowPassSpec::None),
        "lowpass" | "first-order" => Ok(LowPassSpec::FirstOrder(cutoff_hz)),
        "butterworth" => Ok(LowPassSpec::Butterworth(cutoff_hz)),
        other => Err(parameter(format!(
            "filter kind = {other:?} is invalid: expected \"none\", \"lowpass\" or \"butterworth\""
        ))),
    }
}

/// A per-joint low-pass filter for measured velocities, run sample by sample.
#[pyclass(name = "VelocityFilter", module = "ndo._ndo")]
#[derive(Clone)]
pub struct PyVelocityFilter {
    inner: LowPass<f64, 2>,
    kind: String,
    cutoff_hz: f64,
    dt: f64,
}

#[pymethods]
impl PyVelocityFilter {
    #[new]
    #[pyo3(signature = (kind, cutoff_hz, dt))]
    fn new(kind: &str, cutoff_hz: f64, dt: f64) -> PyResult<Self> {
        let inner = LowPass::new(spec(kind, cutoff_hz)?, dt).map_err(to_py)?;
        Ok(Self {
            inner,
            kind: kind.to_owned(),
            cutoff_hz,
            dt,
        })
    }

    /// Filters one sample; returns a tuple.
    fn process(&mut self, x: &Bound<'_, PyAny>) -> PyResult<(f64, f64)> {
        let y = self.inner.process(vec2(x, "x")?);
        Ok((y[0], y[1]))
    }

    /// Filters a time-first (N, 2) array, continuing from the current state.
    fn run<'py>(
        &mut self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let x = readonly2(x, "x")?;
        let n = rows2(&x, "x")?;
        let view = x.as_array();
        let filter = &mut self.inner;
        let out = py.detach(|| {
            let mut out = Array2::<f64>::zeros((n, 2));
            for k in 0..n {
                let y = filter.process(Vector2::new(view[(k, 0)], view[(k, 1)]));
                out[(k, 0)] = y[0];
                out[(k, 1)] = y[1];
            }
            out
        });
        Ok(out.into_pyarray(py))
    }

    /// Forgets the past; the next sample restarts the filter at steady state.
    fn reset(&mut self) {
        self.inner.reset();
    }

    fn __repr__(&self) -> String {
        format!(
            "VelocityFilter({:?}, cutoff_hz={:?}, dt={:?})",
            self.kind, self.cutoff_hz, self.dt
        )
    }
}

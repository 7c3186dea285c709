//! `ndo.VelocityFilter`.

use ndo_core::nalgebra::Vector2;
use ndo_core::{Filter, LowPass, LowPassSpec};
use numpy::{PyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;

use crate::convert::{py_repr, reserve_rows, rows, rows_array, vector};
use crate::errors::{NdoResult, in_use, parameter};

/// Parses a filter kind and cutoff into the core's specification.
pub fn spec(kind: &str, cutoff_hz: f64) -> PyResult<LowPassSpec<f64>> {
    LowPassSpec::from_kind(kind, cutoff_hz).ok_or_else(|| {
        let kinds: Vec<String> = LowPassSpec::<f64>::KINDS
            .iter()
            .map(|k| format!("{k:?}"))
            .collect();
        parameter(
            "kind",
            format!(
                "filter kind = {kind:?} is invalid: expected one of {}",
                kinds.join(", ")
            ),
        )
    })
}

/// A per-joint low-pass filter for measured velocities, run sample by sample,
/// as the paper puts in front of the NDO and the controller (Section IV-C).
///
/// VelocityFilter(kind, cutoff_hz, dt)
///
/// kind: "lowpass" (first order, exact for a held input), "butterworth"
/// (second order, bilinear with the cutoff prewarped) or "none".
/// cutoff_hz: the cutoff, Hz, below the Nyquist frequency 1/(2 dt).
/// dt: the sample time, s.
///
/// The filter starts at steady state on its first sample, so it adds no
/// start-up transient. A sample with a non-finite entry is rejected: it is
/// returned unchanged and does not enter the state, so the observer behind
/// the filter sees the glitch and applies its own fault policy, and one
/// glitch does not poison the samples after it.
#[pyclass(name = "VelocityFilter", module = "ndo._ndo")]
#[derive(Clone)]
pub struct PyVelocityFilter {
    inner: LowPass<f64, 2>,
    kind: String,
    cutoff_hz: f64,
    dt: f64,
}

fn write<'py>(slf: &Bound<'py, PyVelocityFilter>) -> PyResult<PyRefMut<'py, PyVelocityFilter>> {
    slf.try_borrow_mut().map_err(|_| in_use("VelocityFilter"))
}

#[pymethods]
impl PyVelocityFilter {
    #[new]
    #[pyo3(signature = (kind, cutoff_hz, dt))]
    fn new(kind: &str, cutoff_hz: f64, dt: f64) -> NdoResult<Self> {
        let inner = LowPass::new(spec(kind, cutoff_hz)?, dt)?;
        Ok(Self {
            inner,
            kind: kind.to_owned(),
            cutoff_hz,
            dt,
        })
    }

    /// process(x) -> (y1, y2)
    ///
    /// Filters one sample (a pair, rad/s); returns the filtered pair.
    fn process(slf: &Bound<'_, Self>, x: &Bound<'_, PyAny>) -> PyResult<(f64, f64)> {
        let x = vector(x, "x")?;
        let y = write(slf)?.inner.process(x);
        Ok((y[0], y[1]))
    }

    /// run(x) -> numpy.ndarray
    ///
    /// Filters a time-first (T, 2) array, continuing from the current state;
    /// releases the GIL. A result too large for memory raises MemoryError.
    fn run<'py>(
        slf: &Bound<'py, Self>,
        x: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let py = slf.py();
        let x = rows::<2>(x, "x")?;
        let n = x.shape()[0];
        let view = x.as_array();
        let mut out = reserve_rows::<2>(n, "VelocityFilter.run")?;
        let mut this = write(slf)?;
        let filter = &mut this.inner;
        py.detach(|| {
            for k in 0..n {
                let y = filter.process(Vector2::new(view[(k, 0)], view[(k, 1)]));
                out.extend_from_slice(y.as_slice());
            }
        });
        drop(this);
        rows_array::<2>(py, out)
    }

    /// Forgets the past; the next sample restarts the filter at steady state.
    fn reset(slf: &Bound<'_, Self>) -> PyResult<()> {
        write(slf)?.inner.reset();
        Ok(())
    }

    fn __repr__(slf: &Bound<'_, Self>) -> PyResult<String> {
        let py = slf.py();
        let this = slf.try_borrow().map_err(|_| in_use("VelocityFilter"))?;
        Ok(format!(
            "VelocityFilter({}, cutoff_hz={}, dt={})",
            py_repr(py, this.kind.as_str()),
            py_repr(py, this.cutoff_hz),
            py_repr(py, this.dt)
        ))
    }
}

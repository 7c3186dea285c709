//! `ndo.estimate_error`, `ndo.steady_state_error`: ndo-core's metrics on
//! numpy columns.

use ndo_core::nalgebra::Vector2;
use ndo_sim as metrics;
use numpy::{PyArray1, PyUntypedArrayMethods};
use pyo3::prelude::*;

use crate::convert::{array1, column, rows};
use crate::errors::input;

/// A (2,) float64 array.
type Vector<'py> = Bound<'py, PyArray1<f64>>;

/// RMS and peak of `d − d_hat` over the rows with `t ≥ t0`.
#[pyfunction]
#[pyo3(signature = (t, d, d_hat, t0=0.0))]
pub fn estimate_error<'py>(
    py: Python<'py>,
    t: &Bound<'py, PyAny>,
    d: &Bound<'py, PyAny>,
    d_hat: &Bound<'py, PyAny>,
    t0: f64,
) -> PyResult<(Vector<'py>, Vector<'py>)> {
    let d = rows::<2>(d, "d")?;
    let d_hat = rows::<2>(d_hat, "d_hat")?;
    let n = d.shape()[0];
    if d_hat.shape()[0] != n {
        return Err(input(
            "d_hat",
            format!("d and d_hat must have the same number of rows ({n})"),
        ));
    }
    let t = column(t, "t", n)?;
    let (t, d, e) = (t.as_array(), d.as_array(), d_hat.as_array());
    let s = metrics::estimate_error(
        n,
        t0,
        |k| t[k],
        |k| Vector2::new(d[(k, 0)], d[(k, 1)]),
        |k| Vector2::new(e[(k, 0)], e[(k, 1)]),
    );
    Ok((array1(py, &s.rms), array1(py, &s.peak)))
}

/// Steady-state position error per joint: RMS of `theta_ref − theta` over
/// the final quarter of every finished interval of constant reference.
#[pyfunction]
pub fn steady_state_error<'py>(
    py: Python<'py>,
    theta_ref: &Bound<'py, PyAny>,
    theta: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let r = rows::<2>(theta_ref, "theta_ref")?;
    let a = rows::<2>(theta, "theta")?;
    let n = r.shape()[0];
    if a.shape()[0] != n {
        return Err(input(
            "theta",
            format!("theta_ref and theta must have the same number of rows ({n})"),
        ));
    }
    let (r, a) = (r.as_array(), a.as_array());
    let s = metrics::steady_state_error(
        n,
        |k| Vector2::new(r[(k, 0)], r[(k, 1)]),
        |k| Vector2::new(a[(k, 0)], a[(k, 1)]),
    );
    Ok(array1(py, &s))
}

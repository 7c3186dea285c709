//! `ndo._ndo._expm`: the core's matrix exponential, for the tests that check
//! it against SciPy (not part of the public API).

use ndo_core::nalgebra::SMatrix;
use numpy::{PyArray2, PyReadonlyArray2};
use pyo3::prelude::*;

use crate::convert::matrix;
use crate::errors::input;

fn exp_of<'py, const N: usize>(
    py: Python<'py>,
    a: &numpy::ndarray::ArrayView2<'_, f64>,
) -> Bound<'py, PyArray2<f64>> {
    let m = SMatrix::<f64, N, N>::from_fn(|i, j| a[(i, j)]);
    matrix(py, &ndo_core::expm(&m))
}

/// _expm(a) -> exp(a) for a square (n, n) float64 array, 1 ≤ n ≤ 7.
#[pyfunction]
pub fn _expm<'py>(
    py: Python<'py>,
    a: PyReadonlyArray2<'py, f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let view = a.as_array();
    let (rows, cols) = view.dim();
    if rows != cols {
        return Err(input(
            "a",
            format!("a must be square, got shape ({rows}, {cols})"),
        ));
    }
    Ok(match rows {
        1 => exp_of::<1>(py, &view),
        2 => exp_of::<2>(py, &view),
        3 => exp_of::<3>(py, &view),
        4 => exp_of::<4>(py, &view),
        5 => exp_of::<5>(py, &view),
        6 => exp_of::<6>(py, &view),
        7 => exp_of::<7>(py, &view),
        n => return Err(input("a", format!("a must be 1×1 to 7×7, got {n}×{n}"))),
    })
}

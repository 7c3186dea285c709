//! Conversions between Python values and the core's fixed-size vectors.

use ndo_core::nalgebra::{Matrix2, Vector2};
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use crate::errors::input;

/// A length-2 float vector from a tuple (fast path), a 1-D float64 array, or
/// any sequence of two numbers. `name` is the argument, for the error.
#[inline]
pub fn vec2(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vector2<f64>> {
    if let Ok(t) = obj.cast_exact::<PyTuple>() {
        if t.len() == 2 {
            if let (Ok(a), Ok(b)) = (
                t.get_borrowed_item(0)?.extract::<f64>(),
                t.get_borrowed_item(1)?.extract::<f64>(),
            ) {
                return Ok(Vector2::new(a, b));
            }
        }
    } else if let Ok(arr) = obj.cast::<PyArray1<f64>>() {
        // get_owned copies each value out without registering a borrow, so
        // the numpy path allocates nothing either.
        let len = arr.len();
        if let (2, Some(a), Some(b)) = (len, arr.get_owned([0]), arr.get_owned([1])) {
            return Ok(Vector2::new(a, b));
        }
        return Err(input(format!(
            "{name} must have length 2, got an array of length {len}"
        )));
    }
    match obj.extract::<[f64; 2]>() {
        Ok([a, b]) => Ok(Vector2::new(a, b)),
        Err(_) => Err(input(format!(
            "{name} must be a length-2 sequence of floats, got {}",
            describe(obj)
        ))),
    }
}

/// A short description of a bad value for an error message: its repr, cut.
fn describe(obj: &Bound<'_, PyAny>) -> String {
    let text = obj
        .repr()
        .map(|r| r.to_string())
        .unwrap_or_else(|_| "<unprintable>".to_owned());
    let type_name = obj
        .get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_default();
    let short: String = text.chars().take(60).collect();
    if short.len() < text.len() {
        format!("{type_name} {short}...")
    } else {
        format!("{type_name} {short}")
    }
}

/// Optional length-2 vector: `None` gives `default`.
pub fn vec2_or(
    obj: Option<&Bound<'_, PyAny>>,
    name: &str,
    default: Vector2<f64>,
) -> PyResult<Vector2<f64>> {
    match obj {
        None => Ok(default),
        Some(o) if o.is_none() => Ok(default),
        Some(o) => vec2(o, name),
    }
}

/// A (2,) float64 array.
pub fn array1<'py>(py: Python<'py>, v: &Vector2<f64>) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v.as_slice())
}

/// A (2, 2) float64 array, row-major as printed.
pub fn array2x2<'py>(py: Python<'py>, m: &Matrix2<f64>) -> Bound<'py, PyArray2<f64>> {
    let rows = [[m[(0, 0)], m[(0, 1)]], [m[(1, 0)], m[(1, 1)]]];
    match PyArray2::from_vec2(py, &[rows[0].to_vec(), rows[1].to_vec()]) {
        Ok(a) => a,
        // from_vec2 only fails on ragged rows, which these are not.
        Err(_) => PyArray2::zeros(py, [2, 2], false),
    }
}

/// A time-first (N, 2) float64 array argument: `(name, view)` after the
/// shape is checked. Any float64 array of that shape works, strided or not.
pub fn rows2(arr: &PyReadonlyArray2<'_, f64>, name: &str) -> PyResult<usize> {
    let shape = arr.shape();
    if shape[1] != 2 {
        return Err(input(format!(
            "{name} must be a time-first (N, 2) array, got shape ({}, {})",
            shape[0], shape[1]
        )));
    }
    Ok(shape[0])
}

/// Extracts a 2-D float64 array from any array-like, with a named error.
pub fn readonly2<'py>(obj: &Bound<'py, PyAny>, name: &str) -> PyResult<PyReadonlyArray2<'py, f64>> {
    if let Ok(a) = obj.extract::<PyReadonlyArray2<'py, f64>>() {
        return Ok(a);
    }
    // Lists and other dtypes: let numpy convert, then check again.
    let py = obj.py();
    let np = py.import("numpy")?;
    let converted = np.call_method1("asarray", (obj, "float64")).map_err(|_| {
        input(format!(
            "{name} must be a (N, 2) float array, got {}",
            describe(obj)
        ))
    })?;
    if converted.getattr("ndim")?.extract::<usize>()? != 2 {
        let shape = converted.getattr("shape")?.repr()?.to_string();
        return Err(input(format!(
            "{name} must be a time-first (N, 2) array, got shape {shape}"
        )));
    }
    converted
        .extract::<PyReadonlyArray2<'py, f64>>()
        .map_err(|_| input(format!("{name} must be a (N, 2) float array")))
}

/// What `__reduce__` returns: the class and the arguments that rebuild the
/// value.
pub type Reduced<'py, A> = PyResult<(Bound<'py, PyAny>, A)>;

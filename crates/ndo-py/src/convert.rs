//! Conversions between Python values and the core's fixed-size vectors.
//!
//! Accepted: real numbers (floats, ints, numpy reals) in tuples, lists, other
//! sequences and numpy arrays of any real dtype and byte order. Refused with
//! an `InputError` naming the argument: complex numbers, text (str, bytes),
//! masked arrays (their mask would be dropped), object, bool and datetime
//! arrays. An exception raised by a value's own `__float__` propagates
//! unchanged.

use ndo_core::nalgebra::{SMatrix, SVector};
use numpy::ndarray::Array2;
use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2,
    PyUntypedArray, PyUntypedArrayMethods,
};
use pyo3::BoundObject;
use pyo3::exceptions::PyMemoryError;
use pyo3::prelude::*;
use pyo3::type_object::PyTypeInfo;
use pyo3::types::{PyBytes, PyComplex, PyFloat, PyList, PyString, PyTuple};

use crate::errors::{input, input_at};

/// A short description of a bad value for an error message: its type and
/// its repr, cut.
pub fn describe(obj: &Bound<'_, PyAny>) -> String {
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

/// One real number: `name[index]` in errors.
#[inline]
pub fn real(item: &Bound<'_, PyAny>, name: &str, index: usize) -> PyResult<f64> {
    // float and its subclasses (numpy.float64): no Python call, no allocation.
    if let Ok(f) = item.cast::<PyFloat>() {
        return Ok(f.value());
    }
    if item.is_instance_of::<PyString>() || item.is_instance_of::<PyBytes>() {
        return Err(input_at(
            name,
            index,
            format!("{name}[{index}] = {} is text, not a number", describe(item)),
        ));
    }
    let ty = item.get_type();
    if item.is_instance_of::<PyComplex>() || ty.hasattr("__complex__")? {
        return Err(input_at(
            name,
            index,
            format!(
                "{name}[{index}] = {} is complex: expected a real number",
                describe(item)
            ),
        ));
    }
    match item.extract::<f64>() {
        Ok(v) => Ok(v),
        // The value's own conversion raised: that exception is the answer.
        Err(err) if ty.hasattr("__float__")? || ty.hasattr("__index__")? => Err(err),
        Err(_) => Err(input_at(
            name,
            index,
            format!(
                "{name}[{index}] must be a real number, got {}",
                describe(item)
            ),
        )),
    }
}

/// Whether `obj` is a plain numpy array (not a subclass such as a masked
/// array).
#[inline]
fn is_plain_ndarray(obj: &Bound<'_, PyAny>) -> bool {
    obj.get_type().is(PyUntypedArray::type_object(obj.py()))
}

/// A length-N vector from a tuple or list (fast paths, no Rust allocation),
/// a numpy array of a real dtype, or any other sequence of N real numbers.
#[inline]
pub fn vector<const N: usize>(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<SVector<f64, N>> {
    let mut out = SVector::<f64, N>::zeros();
    if let Ok(t) = obj.cast_exact::<PyTuple>() {
        if t.len() != N {
            return Err(length_error::<N>(name, "a tuple", t.len()));
        }
        for i in 0..N {
            out[i] = real(&t.get_borrowed_item(i)?.to_owned(), name, i)?;
        }
        return Ok(out);
    }
    if let Ok(l) = obj.cast_exact::<PyList>() {
        if l.len() != N {
            return Err(length_error::<N>(name, "a list", l.len()));
        }
        for i in 0..N {
            out[i] = real(&l.get_item(i)?, name, i)?;
        }
        return Ok(out);
    }
    if is_plain_ndarray(obj)
        && let Ok(arr) = obj.cast::<PyArray1<f64>>()
    {
        // get_owned copies each value out without registering a borrow,
        // so the numpy path allocates nothing either.
        if arr.len() != N {
            return Err(length_error::<N>(name, "an array", arr.len()));
        }
        for i in 0..N {
            out[i] = arr.get_owned([i]).unwrap_or(f64::NAN);
        }
        return Ok(out);
    }
    if obj.is_instance_of::<PyString>() || obj.is_instance_of::<PyBytes>() {
        return Err(input(
            name,
            format!(
                "{name} must be a length-{N} sequence of real numbers, got text {}",
                describe(obj)
            ),
        ));
    }
    if obj.is_instance_of::<PyUntypedArray>() {
        let arr = real_array(obj, name)?;
        let arr: PyReadonlyArray1<'_, f64> = arr
            .extract()
            .map_err(|_| input(name, format!("{name} must be a 1-D array of length {N}")))?;
        if arr.len() != N {
            return Err(length_error::<N>(name, "an array", arr.len()));
        }
        let view = arr.as_array();
        for i in 0..N {
            out[i] = view[i];
        }
        return Ok(out);
    }
    let Ok(iter) = obj.try_iter() else {
        return Err(input(
            name,
            format!(
                "{name} must be a length-{N} sequence of real numbers, got {}",
                describe(obj)
            ),
        ));
    };
    let mut count = 0usize;
    for item in iter {
        let item = item?;
        if count < N {
            out[count] = real(&item, name, count)?;
        }
        count += 1;
    }
    if count != N {
        return Err(length_error::<N>(name, "a sequence", count));
    }
    Ok(out)
}

fn length_error<const N: usize>(name: &str, what: &str, len: usize) -> PyErr {
    input(
        name,
        format!("{name} must have length {N} (one value per joint), got {what} of length {len}"),
    )
}

/// Optional vector: `None` gives `default`.
pub fn vector_or<const N: usize>(
    obj: Option<&Bound<'_, PyAny>>,
    name: &str,
    default: SVector<f64, N>,
) -> PyResult<SVector<f64, N>> {
    match obj {
        None => Ok(default),
        Some(o) if o.is_none() => Ok(default),
        Some(o) => vector(o, name),
    }
}

/// Optional vector: `None` stays `None`.
pub fn optional_vector<const N: usize>(
    obj: Option<&Bound<'_, PyAny>>,
    name: &str,
) -> PyResult<Option<SVector<f64, N>>> {
    match obj.filter(|o| !o.is_none()) {
        None => Ok(None),
        Some(o) => vector(o, name).map(Some),
    }
}

/// Refuses a vector with a non-finite entry, naming it.
pub fn finite<const N: usize>(v: SVector<f64, N>, name: &str) -> PyResult<SVector<f64, N>> {
    for (i, x) in v.iter().enumerate() {
        if !x.is_finite() {
            return Err(input_at(
                name,
                i,
                format!("{name}[{i}] = {} is not finite", ndo_core::Num(*x)),
            ));
        }
    }
    Ok(v)
}

/// A finite length-N vector.
pub fn finite_vector<const N: usize>(
    obj: &Bound<'_, PyAny>,
    name: &str,
) -> PyResult<SVector<f64, N>> {
    finite(vector(obj, name)?, name)
}

/// Refuses a result with a non-finite entry: finite inputs so large that the
/// model's arithmetic overflows (the observer refuses them the same way).
pub fn finite_result<const R: usize, const C: usize>(
    m: SMatrix<f64, R, C>,
    what: &str,
) -> PyResult<SMatrix<f64, R, C>> {
    if m.iter().all(|v| v.is_finite()) {
        Ok(m)
    } else {
        Err(input(
            what,
            format!("the inputs are too large: {what} overflows"),
        ))
    }
}

/// A (N,) float64 array.
pub fn array1<'py, const N: usize>(
    py: Python<'py>,
    v: &SVector<f64, N>,
) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v.as_slice())
}

/// A tuple of N floats, as `step` returns d̂. Two joints take PyO3's
/// fixed-size tuple path, which skips the length checks of the iterator one.
pub fn float_tuple<'py, const N: usize>(
    py: Python<'py>,
    v: &SVector<f64, N>,
) -> PyResult<Bound<'py, PyTuple>> {
    match *v.as_slice() {
        [a, b] => (a, b).into_pyobject(py),
        ref all => PyTuple::new(py, all),
    }
}

/// A (N, N) float64 array, row-major as printed.
pub fn matrix<'py, const N: usize>(
    py: Python<'py>,
    m: &SMatrix<f64, N, N>,
) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((N, N), |(i, j)| m[(i, j)]).into_pyarray(py)
}

/// Converts any real array-like to a native float64 numpy array, refusing
/// what would be silently coerced.
fn real_array<'py>(obj: &Bound<'py, PyAny>, name: &str) -> PyResult<Bound<'py, PyAny>> {
    let py = obj.py();
    let np = py.import("numpy")?;
    if obj.is_instance(&np.getattr("ma")?.getattr("MaskedArray")?)? {
        return Err(input(
            name,
            format!(
                "{name} is a masked array: its mask would be lost; fill it first \
                 (x.filled(numpy.nan) makes masked entries rejected as non-finite)"
            ),
        ));
    }
    let arr = np.call_method1("asarray", (obj,)).map_err(|_| {
        input(
            name,
            format!(
                "{name} must be a time-first array of real numbers, got {}",
                describe(obj)
            ),
        )
    })?;
    let kind: String = arr.getattr("dtype")?.getattr("kind")?.extract()?;
    let refused = match kind.as_str() {
        "f" | "i" | "u" => None,
        "c" => Some("complex: expected real numbers"),
        "U" | "S" => Some("text (str or bytes): expected numbers"),
        "b" => Some("boolean: expected real numbers"),
        "O" => Some("an object array: convert it with numpy.asarray(x, dtype=float) first"),
        "M" | "m" => Some("of dates or time spans: convert it to seconds first"),
        _ => Some("not an array of real numbers"),
    };
    if let Some(why) = refused {
        let dtype = arr.getattr("dtype")?.str()?.to_string();
        return Err(input(name, format!("{name} (dtype {dtype}) is {why}")));
    }
    // Native float64, whatever the width and byte order were.
    arr.call_method1("astype", ("=f8",))
}

/// A time-first (T, N) float64 array argument, of any real dtype, byte
/// order and layout; a plain float64 array is used in place.
pub fn rows<'py, const N: usize>(
    obj: &Bound<'py, PyAny>,
    name: &str,
) -> PyResult<PyReadonlyArray2<'py, f64>> {
    let arr = if is_plain_ndarray(obj) {
        match obj.extract::<PyReadonlyArray2<'py, f64>>() {
            Ok(a) => a,
            Err(_) => converted(obj, name, "time-first 2-D")?,
        }
    } else {
        converted(obj, name, "time-first 2-D")?
    };
    let shape = arr.shape();
    if shape[1] != N {
        return Err(input(
            name,
            format!(
                "{name} must be a time-first (T, {N}) array, one column per joint, \
                 got shape ({}, {})",
                shape[0], shape[1]
            ),
        ));
    }
    Ok(arr)
}

/// A 1-D float64 array argument of length `len`, of any real dtype and byte
/// order (a list works too).
pub fn column<'py>(
    obj: &Bound<'py, PyAny>,
    name: &str,
    len: usize,
) -> PyResult<PyReadonlyArray1<'py, f64>> {
    let arr = if is_plain_ndarray(obj) {
        match obj.extract::<PyReadonlyArray1<'py, f64>>() {
            Ok(a) => a,
            Err(_) => converted(obj, name, "1-D")?,
        }
    } else {
        converted(obj, name, "1-D")?
    };
    if arr.len() != len {
        return Err(input(
            name,
            format!("{name} has {} entries but theta has {len} rows", arr.len()),
        ));
    }
    Ok(arr)
}

/// `obj` as a native float64 array of `ndim` dimensions (`what` names them
/// in the error), refusing what would be silently coerced.
fn converted<'py, D: numpy::ndarray::Dimension>(
    obj: &Bound<'py, PyAny>,
    name: &str,
    what: &str,
) -> PyResult<numpy::PyReadonlyArray<'py, f64, D>> {
    let arr = real_array(obj, name)?;
    let ndim: usize = arr.getattr("ndim")?.extract()?;
    let wanted = D::NDIM.unwrap_or(ndim);
    if ndim != wanted {
        let shape = arr.getattr("shape")?.repr()?.to_string();
        return Err(input(
            name,
            format!("{name} must be a {what} array, got shape {shape}"),
        ));
    }
    arr.extract()
        .map_err(|_| input(name, format!("{name} must be a {what} float array")))
}

/// A real array argument of shape (n, *trailing), row-major, with n taken
/// from the data or checked against `n`. Every entry must be finite unless
/// `infinite_ok` (limits, where ±inf means none); NaN is always refused.
pub fn table(
    obj: &Bound<'_, PyAny>,
    name: &str,
    n: Option<usize>,
    trailing: &[usize],
    infinite_ok: bool,
) -> PyResult<(usize, Vec<f64>)> {
    let arr = converted::<numpy::ndarray::IxDyn>(obj, name, "real")?;
    let view = arr.as_array();
    let shape = view.shape();
    let expected = |rows: String| {
        let dims: Vec<String> = core::iter::once(rows)
            .chain(trailing.iter().map(|d| d.to_string()))
            .collect();
        format!("({})", dims.join(", "))
    };
    let rows = shape.first().copied().unwrap_or(0);
    if shape.len() != 1 + trailing.len() || shape[1..] != *trailing || n.is_some_and(|n| n != rows)
    {
        let want = expected(n.map_or_else(|| "n".to_owned(), |n| n.to_string()));
        return Err(input(
            name,
            format!("{name} must have shape {want}, one row per joint, got {shape:?}"),
        ));
    }
    let width: usize = trailing.iter().product();
    let values: Vec<f64> = view.iter().copied().collect();
    for (k, v) in values.iter().enumerate() {
        if v.is_nan() || (!infinite_ok && v.is_infinite()) {
            let (joint, entry) = (k / width.max(1), k % width.max(1));
            let at = if trailing.is_empty() {
                format!("{name}[{joint}]")
            } else {
                format!("{name}[{joint}][{entry}]")
            };
            return Err(input_at(
                name,
                joint,
                format!("{at} = {} is not finite", ndo_core::Num(*v)),
            ));
        }
    }
    Ok((rows, values))
}

/// Room for `rows` rows of `N` values, or MemoryError if it cannot be had:
/// a result too large to allocate must not abort the interpreter.
pub fn reserve_rows<const N: usize>(rows: usize, what: &str) -> PyResult<Vec<f64>> {
    let too_large = || {
        PyMemoryError::new_err(format!(
            "{what}: {rows} rows of {N} values do not fit in memory"
        ))
    };
    let len = rows.checked_mul(N).ok_or_else(too_large)?;
    let mut v = Vec::new();
    v.try_reserve_exact(len).map_err(|_| too_large())?;
    Ok(v)
}

/// A (rows, N) array from values pushed row by row into [`reserve_rows`]'s
/// vector.
pub fn rows_array<'py, const N: usize>(
    py: Python<'py>,
    values: Vec<f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let rows = values.len() / N;
    let arr = Array2::from_shape_vec((rows, N), values)
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
    Ok(arr.into_pyarray(py))
}

/// Python's repr of a value, for `__repr__`s that show Python values.
pub fn py_repr<'py, V: IntoPyObject<'py>>(py: Python<'py>, value: V) -> String {
    match value.into_pyobject(py) {
        Ok(o) => o
            .into_bound()
            .into_any()
            .repr()
            .map(|r| r.to_string())
            .unwrap_or_else(|_| "?".to_owned()),
        Err(_) => "?".to_owned(),
    }
}

/// What `__reduce__` returns: the class and the arguments that rebuild the
/// value.
pub type Reduced<'py, A> = PyResult<(Bound<'py, PyAny>, A)>;

//! The regressors of `ndo.Arm`: the core's matrices, linear in the arm's
//! parameters, as numpy arrays, for one state or a time-first batch.

use ndo_core::nalgebra::{SMatrix, SVector};
use ndo_core::{BODY_PARAMETER_NAMES, Error, InertialParameters, Regressor, SerialArm, TwoLinkArm};
use numpy::ndarray::{ArrayD, IxDyn};
use numpy::{IntoPyArray, PyUntypedArrayMethods};
use pyo3::exceptions::PyMemoryError;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyString};

use crate::convert::{describe, finite_vector, rows};
use crate::errors::{BindingError, NdoResult, input};

/// What the binding needs of an arm whose dynamics are linear in its
/// parameters: the core's results, flattened row-major.
pub trait Linear<const N: usize>: Sized {
    /// The number of parameters P.
    const PARAMETERS: usize;

    /// P, for a value of the type.
    fn parameter_count(&self) -> usize {
        Self::PARAMETERS
    }

    /// The arm's own parameters, (P,).
    fn parameter_values(&self) -> Vec<f64>;

    /// Their names, as Python shows them.
    fn parameter_names(&self) -> Vec<String>;

    /// Φ(q, q̇, q̈), N × P, appended row by row to `out`.
    fn regressor_into(&self, states: &[SVector<f64, N>; 3], out: &mut [Vec<f64>; 1]);

    /// Y_p(q, q̇) and Y_β(q, q̇), each N × P, appended row by row.
    fn momentum_regressor_into(&self, states: &[SVector<f64, N>; 2], out: &mut [Vec<f64>; 2]);

    /// The same arm with the parameters `values` (P of them).
    fn with_values(&self, values: &[f64]) -> Result<Self, Error>;
}

fn push_serial<const N: usize>(r: &Regressor<f64, N>, out: &mut Vec<f64>) {
    for i in 0..N {
        out.extend((0..InertialParameters::<f64, N>::LEN).map(|k| r.get(i, k).unwrap_or(0.0)));
    }
}

fn push_matrix<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>, out: &mut Vec<f64>) {
    for i in 0..R {
        out.extend(m.row(i).iter().copied());
    }
}

impl<const N: usize> Linear<N> for SerialArm<f64, N> {
    const PARAMETERS: usize = InertialParameters::<f64, N>::LEN;

    fn parameter_values(&self) -> Vec<f64> {
        let p = self.parameters();
        (0..Self::PARAMETERS)
            .map(|k| p.get(k).unwrap_or(0.0))
            .collect()
    }

    fn parameter_names(&self) -> Vec<String> {
        let bodies = (1..=N).flat_map(|j| BODY_PARAMETER_NAMES.map(|name| format!("{name}_{j}")));
        bodies
            .chain((1..=N).map(|i| format!("armature_{i}")))
            .collect()
    }

    fn regressor_into(&self, [q, dq, ddq]: &[SVector<f64, N>; 3], [out]: &mut [Vec<f64>; 1]) {
        push_serial(&self.inverse_dynamics_regressor(q, dq, ddq), out);
    }

    fn momentum_regressor_into(
        &self,
        [q, dq]: &[SVector<f64, N>; 2],
        [momentum, drift]: &mut [Vec<f64>; 2],
    ) {
        let (p, beta) = self.momentum_regressor(q, dq);
        push_serial(&p, momentum);
        push_serial(&beta, drift);
    }

    fn with_values(&self, values: &[f64]) -> Result<Self, Error> {
        self.with_parameters(&InertialParameters::from_slice(values)?)
    }
}

impl Linear<2> for TwoLinkArm<f64> {
    const PARAMETERS: usize = 6;

    fn parameter_values(&self) -> Vec<f64> {
        self.parameters().as_slice().to_vec()
    }

    fn parameter_names(&self) -> Vec<String> {
        Self::PARAMETER_NAMES.map(str::to_owned).to_vec()
    }

    fn regressor_into(&self, [q, dq, ddq]: &[SVector<f64, 2>; 3], [out]: &mut [Vec<f64>; 1]) {
        push_matrix(&self.inverse_dynamics_regressor(q, dq, ddq), out);
    }

    fn momentum_regressor_into(
        &self,
        [q, dq]: &[SVector<f64, 2>; 2],
        [momentum, drift]: &mut [Vec<f64>; 2],
    ) {
        let (p, beta) = self.momentum_regressor(q, dq);
        push_matrix(&p, momentum);
        push_matrix(&beta, drift);
    }

    fn with_values(&self, values: &[f64]) -> Result<Self, Error> {
        TwoLinkArm::with_parameters(&SVector::from_column_slice(values))
    }
}

/// The `parameters` argument of `with_parameters`: P real numbers. Their
/// values (finite, physically consistent) are the core's to check.
pub fn parameter_argument(obj: &Bound<'_, PyAny>, count: usize) -> PyResult<Vec<f64>> {
    let wrong = || {
        input(
            "parameters",
            format!(
                "parameters must be a 1-D sequence of {count} real numbers, got {}",
                describe(obj)
            ),
        )
    };
    if obj.is_instance_of::<PyString>() || obj.is_instance_of::<PyBytes>() {
        return Err(wrong());
    }
    let values: Vec<f64> = obj.extract().map_err(|_| wrong())?;
    if values.len() != count {
        return Err(input(
            "parameters",
            format!(
                "parameters must have {count} entries (as arm.parameters), got {}",
                values.len()
            ),
        ));
    }
    Ok(values)
}

/// Whether a state argument is a time-first (T, N) batch rather than one
/// (N,) state; anything numpy cannot give a shape is taken as one state, so
/// that its conversion names the problem.
fn is_batch(obj: &Bound<'_, PyAny>) -> PyResult<bool> {
    let ndim = obj.py().import("numpy")?.getattr("ndim")?.call1((obj,));
    Ok(ndim
        .and_then(|n| n.extract::<usize>())
        .is_ok_and(|n| n == 2))
}

/// `evaluate`'s results: O arrays of one state's shape, e.g. (N, P), or
/// (T, N, P) for a batch.
pub type Arrays<'py, const O: usize> = [Bound<'py, PyAny>; O];

/// `f` on the states `inputs` (K arguments, each (N,) or each (T, N)), its
/// O outputs, each of `shape` per state (pushed row-major), as arrays. A
/// batch runs without the GIL; a non-finite input is refused naming the
/// argument, joint and row, an error of `f` naming its row, and a
/// non-finite result (inputs too large) naming the argument and `what` the
/// result is.
pub fn evaluate<'py, const N: usize, const K: usize, const O: usize>(
    py: Python<'py>,
    inputs: [(&Bound<'py, PyAny>, &'static str); K],
    (what, shape): (&str, &[usize]),
    f: impl Fn(&[SVector<f64, N>; K], &mut [Vec<f64>; O]) -> Result<(), Error> + Sync,
) -> NdoResult<Arrays<'py, O>> {
    let overflow = || {
        input(
            inputs[0].1,
            format!("the inputs are too large: the {what} overflows"),
        )
    };
    let width: usize = shape.iter().product();
    if !is_batch(inputs[0].0)? {
        let mut states = [SVector::zeros(); K];
        for (state, (obj, name)) in states.iter_mut().zip(inputs) {
            *state = finite_vector::<N>(obj, name)?;
        }
        let mut out: [Vec<f64>; O] = core::array::from_fn(|_| Vec::with_capacity(width));
        f(&states, &mut out)?;
        if out.iter().flatten().any(|v| !v.is_finite()) {
            return Err(overflow().into());
        }
        return Ok(into_arrays(py, out, shape)?);
    }
    let arrays = inputs.map(|(obj, name)| rows::<N>(obj, name));
    let mut batch = Vec::with_capacity(K);
    for a in arrays {
        batch.push(a?);
    }
    let t = batch[0].shape()[0];
    for (a, (_, name)) in batch.iter().zip(inputs) {
        let m = a.shape()[0];
        if m != t {
            let first = inputs[0].1;
            return Err(input(name, format!("{name} has {m} rows but {first} has {t}")).into());
        }
    }
    let len = t.checked_mul(width).ok_or_else(|| too_large(t, width))?;
    let mut out: [Vec<f64>; O] = core::array::from_fn(|_| Vec::new());
    for v in &mut out {
        v.try_reserve_exact(len).map_err(|_| too_large(t, width))?;
    }
    let views: Vec<_> = batch.iter().map(|a| a.as_array()).collect();
    let names = inputs.map(|(_, name)| name);
    py.detach(|| -> Result<(), BindingError> {
        for k in 0..t {
            let mut states = [SVector::zeros(); K];
            for (s, (view, &name)) in states.iter_mut().zip(views.iter().zip(&names)) {
                for i in 0..N {
                    let value = view[(k, i)];
                    if !value.is_finite() {
                        let error = Error::NonFiniteInput {
                            name,
                            index: i,
                            value,
                        };
                        return Err(BindingError::Core {
                            error,
                            row: Some(k),
                        });
                    }
                    s[i] = value;
                }
            }
            f(&states, &mut out).map_err(|error| BindingError::Core {
                error,
                row: Some(k),
            })?;
        }
        Ok(())
    })?;
    if out.iter().flatten().any(|v| !v.is_finite()) {
        return Err(overflow().into());
    }
    let batch_shape: Vec<usize> = core::iter::once(t).chain(shape.iter().copied()).collect();
    Ok(into_arrays(py, out, &batch_shape)?)
}

/// The outputs as arrays of `shape`, row-major as they were pushed.
fn into_arrays<'py, const O: usize>(
    py: Python<'py>,
    out: [Vec<f64>; O],
    shape: &[usize],
) -> PyResult<Arrays<'py, O>> {
    let runtime = |e: String| pyo3::exceptions::PyRuntimeError::new_err(e);
    let mut arrays = Vec::with_capacity(O);
    for values in out {
        let a = ArrayD::from_shape_vec(IxDyn(shape), values).map_err(|e| runtime(e.to_string()))?;
        arrays.push(a.into_pyarray(py).into_any());
    }
    arrays
        .try_into()
        .map_err(|_| runtime("the outputs were miscounted".to_owned()))
}

fn too_large(rows: usize, per_row: usize) -> PyErr {
    PyMemoryError::new_err(format!(
        "{rows} rows of {per_row} values do not fit in memory"
    ))
}

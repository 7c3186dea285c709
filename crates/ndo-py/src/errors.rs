//! The exception hierarchy and the one conversion from core errors to it.
//!
//! Every exception ndo raises for a core error carries the error's fields as
//! attributes, so callers never parse messages: `argument` (the argument or
//! parameter, as the API names it), `joint` (0-based), `value`, `limit` and
//! `row` (the row of a batch), each `None` where it does not apply.

use ndo_core::{Error, RowError};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyType;

pyo3::create_exception!(
    ndo._ndo,
    NdoError,
    PyValueError,
    "Base class of every error ndo raises for a bad value (a ValueError).\n\n\
     Attributes, each None where it does not apply: argument (the argument or \
     parameter the error is about, as the API names it, e.g. 'theta', 'c', \
     'dt'), joint (0-based joint index), value (the offending value), limit \
     (the limit it crossed) and row (the row of a batch)."
);
pyo3::create_exception!(
    ndo._ndo,
    ParameterError,
    NdoError,
    "A constructor or function parameter is invalid (the message names it and its value)."
);
pyo3::create_exception!(
    ndo._ndo,
    UrdfError,
    ParameterError,
    "A URDF model, or the chain asked of it, is unusable: the message names the element, its \
     line and the problem (argument is 'urdf', or 'base' / 'tip' for a bad link choice)."
);
pyo3::create_exception!(
    ndo._ndo,
    UnstableMethodError,
    ParameterError,
    "The discretization cannot keep the observer stable at this gain and sample time; \
     limit is the largest stable sample time."
);
pyo3::create_exception!(
    ndo._ndo,
    InputError,
    NdoError,
    "A sample or array is unusable: wrong shape, wrong type, not finite or too large. \
     The observer is unchanged."
);
pyo3::create_exception!(
    ndo._ndo,
    SimulationError,
    NdoError,
    "A simulation failed: the plant state stopped being finite."
);
pyo3::create_exception!(
    ndo._ndo,
    ConcurrentUseError,
    NdoError,
    "The object is in use by another call: an Observer or VelocityFilter running a batch \
     (which releases the GIL) on one thread was called from another. An object is not \
     shared between threads while it runs; give each thread its own, or serialize the calls \
     with a lock. The object is unchanged."
);

/// The attribute names every NdoError has (None by default).
pub const ATTRIBUTES: [&str; 5] = ["argument", "joint", "value", "limit", "row"];

/// Sets the class-level defaults of the attributes on the base class.
pub fn install_defaults(py: Python<'_>) -> PyResult<()> {
    let base = py.get_type::<NdoError>();
    for name in ATTRIBUTES {
        base.setattr(name, py.None())?;
    }
    Ok(())
}

/// An error on its way to Python: a core error (with the batch row, if any)
/// or an exception already raised.
#[derive(Debug)]
pub enum BindingError {
    /// An error of ndo-core.
    Core {
        /// The error.
        error: Error,
        /// The row of the batch it happened in.
        row: Option<usize>,
    },
    /// A Python exception, propagated unchanged.
    Py(PyErr),
}

/// What the binding's functions return.
pub type NdoResult<T> = Result<T, BindingError>;

impl From<Error> for BindingError {
    fn from(error: Error) -> Self {
        BindingError::Core { error, row: None }
    }
}

impl From<RowError> for BindingError {
    fn from(e: RowError) -> Self {
        BindingError::Core {
            error: e.error,
            row: Some(e.row),
        }
    }
}

impl From<ndo_sim::SimError> for BindingError {
    fn from(e: ndo_sim::SimError) -> Self {
        match e {
            ndo_sim::SimError::Invalid(error) => BindingError::Core { error, row: None },
            diverged => BindingError::Py(SimulationError::new_err(diverged.to_string())),
        }
    }
}

impl From<ndo_urdf::UrdfError> for BindingError {
    fn from(e: ndo_urdf::UrdfError) -> Self {
        use ndo_urdf::UrdfError as U;
        let argument = match &e {
            U::NoSuchLink { role, .. } => *role,
            U::TipNotBelowBase { .. } | U::Branch { .. } => "tip",
            U::Io { .. } => "path",
            _ => "urdf",
        };
        if let U::Io { .. } = e {
            return BindingError::Py(pyo3::exceptions::PyOSError::new_err(e.to_string()));
        }
        BindingError::Py(own(UrdfError::new_err(e.to_string()), argument, None))
    }
}

impl From<PyErr> for BindingError {
    fn from(e: PyErr) -> Self {
        BindingError::Py(e)
    }
}

impl From<BindingError> for PyErr {
    fn from(e: BindingError) -> Self {
        match e {
            BindingError::Py(err) => err,
            BindingError::Core { error, row } => {
                Python::attach(|py| core_exception(py, error, row))
            }
        }
    }
}

/// The exception class of a core error.
fn class_of<'py>(py: Python<'py>, error: &Error) -> Bound<'py, PyType> {
    match error {
        Error::UnstableMethod { .. } => py.get_type::<UnstableMethodError>(),
        Error::NonFiniteInput { .. }
        | Error::Overflow { .. }
        | Error::InvalidSampleTime { .. }
        | Error::OutOfRange { .. }
        | Error::SampleTimeOutOfRange { .. }
        | Error::TimeNotIncreasing { .. }
        | Error::UnknownInput => py.get_type::<InputError>(),
        _ => py.get_type::<ParameterError>(),
    }
}

/// Builds the exception for a core error, its fields as attributes.
fn core_exception(py: Python<'_>, error: Error, row: Option<usize>) -> PyErr {
    let message = match row {
        Some(r) => format!("row {r}: {error}"),
        None => error.to_string(),
    };
    let err = PyErr::from_type(class_of(py, &error), message);
    let argument = error.argument().map(python_name);
    let fields = (argument, error.joint(), error.value(), error.limit(), row);
    if let Err(e) = set_fields(py, &err, fields) {
        return e;
    }
    err
}

/// The core names the sample time `h`; Python's arguments call it `dt`.
fn python_name(core: &'static str) -> &'static str {
    match core {
        "h" => "dt",
        other => other,
    }
}

type Fields<'a> = (
    Option<&'a str>,
    Option<usize>,
    Option<f64>,
    Option<f64>,
    Option<usize>,
);

fn set_fields(py: Python<'_>, err: &PyErr, fields: Fields<'_>) -> PyResult<()> {
    let value = err.value(py);
    let (argument, joint, v, limit, row) = fields;
    value.setattr("argument", argument)?;
    value.setattr("joint", joint)?;
    value.setattr("value", v)?;
    value.setattr("limit", limit)?;
    value.setattr("row", row)?;
    Ok(())
}

/// An input error with a message of our own (shapes and types), naming the
/// argument in its attributes.
pub fn input(argument: &str, msg: String) -> PyErr {
    own(InputError::new_err(msg), argument, None)
}

/// An input error about one joint of an argument.
pub fn input_at(argument: &str, joint: usize, msg: String) -> PyErr {
    own(InputError::new_err(msg), argument, Some(joint))
}

/// A parameter error with a message of our own.
pub fn parameter(argument: &str, msg: String) -> PyErr {
    own(ParameterError::new_err(msg), argument, None)
}

/// The error for an object that another call is using.
pub fn in_use(what: &str) -> PyErr {
    ConcurrentUseError::new_err(format!(
        "this {what} is in use by another call (a run() on another thread, which releases \
         the GIL): give each thread its own {what}, or serialize the calls with a lock"
    ))
}

fn own(err: PyErr, argument: &str, joint: Option<usize>) -> PyErr {
    Python::attach(
        |py| match set_fields(py, &err, (Some(argument), joint, None, None, None)) {
            Ok(()) => err,
            Err(e) => e,
        },
    )
}

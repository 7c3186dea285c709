//! The exception hierarchy and the one mapping from core errors to it.

use ndo_core::Error;
use pyo3::PyErr;
use pyo3::exceptions::PyValueError;

pyo3::create_exception!(
    ndo._ndo,
    NdoError,
    PyValueError,
    "Base class of every error ndo raises for a bad value. A ValueError."
);
pyo3::create_exception!(
    ndo._ndo,
    ParameterError,
    NdoError,
    "A constructor or function parameter is invalid (the message names it and its value)."
);
pyo3::create_exception!(
    ndo._ndo,
    UnstableMethodError,
    ParameterError,
    "The discretization cannot keep the observer stable at this gain and sample time."
);
pyo3::create_exception!(
    ndo._ndo,
    InputError,
    NdoError,
    "A sample or array is unusable: wrong shape, wrong type, or not finite. The observer is unchanged."
);
pyo3::create_exception!(
    ndo._ndo,
    SimulationError,
    NdoError,
    "A simulation failed: the plant state stopped being finite."
);

/// Maps a core error to its Python exception, keeping the core's message
/// (which names the argument and the value).
pub fn to_py(err: Error) -> PyErr {
    let msg = err.to_string();
    match err {
        Error::UnstableMethod { .. } => UnstableMethodError::new_err(msg),
        Error::NonFiniteInput { .. }
        | Error::NonFiniteEstimate
        | Error::InvalidSampleTime { .. }
        | Error::OutOfRange { .. }
        | Error::SampleTimeOutOfRange { .. } => InputError::new_err(msg),
        Error::SimulationDiverged { .. } => SimulationError::new_err(msg),
        _ => ParameterError::new_err(msg),
    }
}

/// An input error with a message of our own (shapes and types).
pub fn input(msg: String) -> PyErr {
    InputError::new_err(msg)
}

/// A parameter error with a message of our own.
pub fn parameter(msg: String) -> PyErr {
    ParameterError::new_err(msg)
}

//! `ndo.TwoLinkArm`, and arm arguments.

use ndo_core::{LinkParameters, TwoLinkArm};
use numpy::PyArray2;
use pyo3::prelude::*;
use pyo3::types::PyType;

use crate::base_arm::PyArm;
use crate::convert::{Reduced, finite_result, finite_vector, matrix, py_repr};
use crate::dispatch::AnyArm;
use crate::errors::NdoResult;
use crate::regressor::{Linear, parameter_argument};

/// A two-link planar arm with inertia parameters j1, j2, j3, x and gravity
/// coefficients g1, g2 (eq. 15). J(θ) is positive definite for every θ.
#[pyclass(name = "TwoLinkArm", module = "ndo._ndo", extends = PyArm, frozen, eq)]
#[derive(Clone, Copy, PartialEq)]
pub struct PyTwoLinkArm {
    pub inner: TwoLinkArm<f64>,
    /// The parameters, as read-only attributes.
    #[pyo3(get)]
    j1: f64,
    #[pyo3(get)]
    j2: f64,
    #[pyo3(get)]
    j3: f64,
    #[pyo3(get)]
    x: f64,
    #[pyo3(get)]
    g1: f64,
    #[pyo3(get)]
    g2: f64,
}

impl From<TwoLinkArm<f64>> for PyTwoLinkArm {
    fn from(inner: TwoLinkArm<f64>) -> Self {
        Self {
            inner,
            j1: inner.j1(),
            j2: inner.j2(),
            j3: inner.j3(),
            x: inner.x(),
            g1: inner.g1(),
            g2: inner.g2(),
        }
    }
}

#[pymethods]
impl PyTwoLinkArm {
    #[new]
    #[pyo3(signature = (j1, j2, j3, x, g1=0.0, g2=0.0))]
    fn new(
        j1: f64,
        j2: f64,
        j3: f64,
        x: f64,
        g1: f64,
        g2: f64,
    ) -> NdoResult<PyClassInitializer<Self>> {
        Ok(Self::initializer(TwoLinkArm::new(j1, j2, j3, x, g1, g2)?))
    }

    /// An arm from physical link parameters (SI units).
    #[classmethod]
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (*, m1, m2, l1, lc1, lc2, i1, i2, a1=0.0, a2=0.0, g=0.0))]
    fn from_links<'py>(
        cls: &Bound<'py, PyType>,
        m1: f64,
        m2: f64,
        l1: f64,
        lc1: f64,
        lc2: f64,
        i1: f64,
        i2: f64,
        a1: f64,
        a2: f64,
        g: f64,
    ) -> NdoResult<Bound<'py, Self>> {
        let p = LinkParameters {
            m1,
            m2,
            l1,
            lc1,
            lc2,
            i1,
            i2,
            a1,
            a2,
            g,
        };
        Ok(Self::create(cls.py(), TwoLinkArm::from_links(&p)?)?)
    }

    /// The default arm: a small laboratory arm.
    #[classmethod]
    fn default<'py>(cls: &Bound<'py, PyType>) -> PyResult<Bound<'py, Self>> {
        Self::create(cls.py(), TwoLinkArm::default())
    }

    /// J̄(θ) of eq. (21), shape (2, 2).
    fn inertia_bar<'py>(
        &self,
        py: Python<'py>,
        theta: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let th = finite_vector(theta, "theta")?;
        Ok(matrix(
            py,
            &finite_result(self.inner.inertia_bar(&th), "inertia_bar")?,
        ))
    }

    /// The Coriolis matrix C(θ, θ̇), shape (2, 2).
    fn coriolis<'py>(
        &self,
        py: Python<'py>,
        theta: &Bound<'py, PyAny>,
        dtheta: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let th = finite_vector(theta, "theta")?;
        let w = finite_vector(dtheta, "dtheta")?;
        Ok(matrix(
            py,
            &finite_result(self.inner.coriolis(&th, &w), "C(theta, dtheta)")?,
        ))
    }

    /// The arm of the parameters (j1, j2, j3, x, g1, g2), as `parameters`
    /// gives them; ParameterError unless J(θ) is positive definite.
    fn with_parameters<'py>(
        slf: &Bound<'py, Self>,
        parameters: &Bound<'py, PyAny>,
    ) -> NdoResult<Bound<'py, Self>> {
        let values = parameter_argument(parameters, <TwoLinkArm<f64> as Linear<2>>::PARAMETERS)?;
        Ok(Self::create(
            slf.py(),
            slf.get().inner.with_values(&values)?,
        )?)
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        self.repr(py)
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> Reduced<'py, (f64, f64, f64, f64, f64, f64)> {
        let a = &slf.get().inner;
        Ok((
            slf.get_type().into_any(),
            (a.j1(), a.j2(), a.j3(), a.x(), a.g1(), a.g2()),
        ))
    }
}

impl PyTwoLinkArm {
    /// The object for `inner`, with its `Arm` base.
    pub fn initializer(inner: TwoLinkArm<f64>) -> PyClassInitializer<Self> {
        PyClassInitializer::from(PyArm::of(AnyArm::TwoLink(inner))).add_subclass(Self::from(inner))
    }

    fn create(py: Python<'_>, inner: TwoLinkArm<f64>) -> PyResult<Bound<'_, Self>> {
        Bound::new(py, Self::initializer(inner))
    }

    /// `TwoLinkArm(j1=..., ...)`, exact enough to rebuild the arm.
    pub fn repr(&self, py: Python<'_>) -> String {
        let a = &self.inner;
        format!(
            "TwoLinkArm(j1={}, j2={}, j3={}, x={}, g1={}, g2={})",
            py_repr(py, a.j1()),
            py_repr(py, a.j2()),
            py_repr(py, a.j3()),
            py_repr(py, a.x()),
            py_repr(py, a.g1()),
            py_repr(py, a.g2())
        )
    }
}

/// An `arm` argument as the core's arm.
pub fn arm_argument(obj: &Bound<'_, PyAny>) -> PyResult<AnyArm> {
    if let Ok(a) = obj.cast::<PyArm>() {
        return Ok(a.get().arm.clone());
    }
    Err(pyo3::exceptions::PyTypeError::new_err(format!(
        "arm must be a TwoLinkArm or a SerialArm, got {}",
        crate::convert::describe(obj)
    )))
}

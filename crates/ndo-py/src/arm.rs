//! `ndo.TwoLinkArm`.

use ndo_core::nalgebra::Vector2;
use ndo_core::{Arm, LinkParameters, TwoLinkArm};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyType;

use crate::convert::{
    Reduced, array1, finite, finite_result, finite_vector, matrix, py_repr, vector_or,
};
use crate::dispatch::AnyArm;
use crate::errors::{NdoResult, input};

/// A two-link planar arm with inertia parameters j1, j2, j3, x and gravity
/// coefficients g1, g2 (eq. 15). J(θ) is positive definite for every θ.
#[pyclass(name = "TwoLinkArm", module = "ndo._ndo", frozen, eq)]
#[derive(Clone, Copy, PartialEq)]
pub struct PyTwoLinkArm {
    pub inner: TwoLinkArm<f64>,
}

#[pymethods]
impl PyTwoLinkArm {
    #[new]
    #[pyo3(signature = (j1, j2, j3, x, g1=0.0, g2=0.0))]
    fn new(j1: f64, j2: f64, j3: f64, x: f64, g1: f64, g2: f64) -> NdoResult<Self> {
        Ok(Self {
            inner: TwoLinkArm::new(j1, j2, j3, x, g1, g2)?,
        })
    }

    /// An arm from physical link parameters (SI units).
    #[classmethod]
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (*, m1, m2, l1, lc1, lc2, i1, i2, a1=0.0, a2=0.0, g=0.0))]
    fn from_links(
        _cls: &Bound<'_, PyType>,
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
    ) -> NdoResult<Self> {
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
        Ok(Self {
            inner: TwoLinkArm::from_links(&p)?,
        })
    }

    /// The default arm: a small laboratory arm.
    #[classmethod]
    fn default(_cls: &Bound<'_, PyType>) -> Self {
        Self {
            inner: TwoLinkArm::default(),
        }
    }

    #[getter]
    fn j1(&self) -> f64 {
        self.inner.j1()
    }
    #[getter]
    fn j2(&self) -> f64 {
        self.inner.j2()
    }
    #[getter]
    fn j3(&self) -> f64 {
        self.inner.j3()
    }
    #[getter]
    fn x(&self) -> f64 {
        self.inner.x()
    }
    #[getter]
    fn g1(&self) -> f64 {
        self.inner.g1()
    }
    #[getter]
    fn g2(&self) -> f64 {
        self.inner.g2()
    }

    /// J(θ), shape (2, 2).
    fn inertia<'py>(
        &self,
        py: Python<'py>,
        theta: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let th = finite_vector(theta, "theta")?;
        Ok(matrix(
            py,
            &finite_result(self.inner.inertia(&th), "J(theta)")?,
        ))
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

    /// G(θ, θ̇), shape (2,).
    fn bias<'py>(
        &self,
        py: Python<'py>,
        theta: &Bound<'py, PyAny>,
        dtheta: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let th = finite_vector(theta, "theta")?;
        let w = finite_vector(dtheta, "dtheta")?;
        Ok(array1(
            py,
            &finite_result(self.inner.bias(&th, &w), "G(theta, dtheta)")?,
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

    /// θ̈ = J(θ)⁻¹ (u + d − G(θ, θ̇)), shape (2,).
    #[pyo3(signature = (theta, dtheta, u, d=None))]
    fn forward_dynamics<'py>(
        &self,
        py: Python<'py>,
        theta: &Bound<'py, PyAny>,
        dtheta: &Bound<'py, PyAny>,
        u: &Bound<'py, PyAny>,
        d: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let th = finite_vector(theta, "theta")?;
        let w = finite_vector(dtheta, "dtheta")?;
        let u = finite_vector(u, "u")?;
        let d = finite(vector_or(d, "d", Vector2::zeros())?, "d")?;
        let acc = self
            .inner
            .forward_dynamics(&th, &w, &u, &d)
            .ok_or_else(|| input("theta", "J(theta) is singular".to_owned()))?;
        Ok(array1(py, &finite_result(acc, "the acceleration")?))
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
    if let Ok(a) = obj.cast::<PyTwoLinkArm>() {
        return Ok(AnyArm::TwoLink(a.get().inner));
    }
    Err(pyo3::exceptions::PyTypeError::new_err(format!(
        "arm must be a TwoLinkArm, got {}",
        crate::convert::describe(obj)
    )))
}

/// The Python object for an arm.
pub fn arm_object<'py>(py: Python<'py>, arm: AnyArm) -> PyResult<Bound<'py, PyAny>> {
    match arm {
        AnyArm::TwoLink(inner) => Ok(Bound::new(py, PyTwoLinkArm { inner })?.into_any()),
    }
}

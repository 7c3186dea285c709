//! `ndo.CoulombViscous` and `ndo.RevisedFriction`.

use ndo_core::nalgebra::Vector2;
use ndo_sim::{CoulombViscous, Friction, FrictionModel, RevisedFriction};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyType;

use crate::convert::{Reduced, array1, finite, finite_vector, py_repr, vector, vector_or};
use crate::errors::NdoResult;

/// Coulomb plus viscous friction per joint, F = z sign(θ̇) + k θ̇ (eq. 30).
/// Calling it returns the disturbance d = −F.
#[pyclass(name = "CoulombViscous", module = "ndo._ndo", frozen, eq)]
#[derive(Clone, Copy, PartialEq)]
pub struct PyCoulombViscous {
    pub inner: CoulombViscous<f64, 2>,
}

#[pymethods]
impl PyCoulombViscous {
    #[new]
    #[pyo3(signature = (z, k))]
    fn new(z: &Bound<'_, PyAny>, k: &Bound<'_, PyAny>) -> NdoResult<Self> {
        let inner = CoulombViscous::new(vector(z, "z")?, vector(k, "k")?)?;
        Ok(Self { inner })
    }

    /// The paper's friction (31)–(32).
    #[classmethod]
    fn paper(_cls: &Bound<'_, PyType>) -> Self {
        Self {
            inner: CoulombViscous::paper(),
        }
    }

    #[getter]
    fn z(&self) -> (f64, f64) {
        let z = self.inner.coulomb();
        (z[0], z[1])
    }

    #[getter]
    fn k(&self) -> (f64, f64) {
        let k = self.inner.viscous();
        (k[0], k[1])
    }

    /// The friction disturbance d at velocity `dtheta`, shape (2,).
    fn __call__<'py>(
        &self,
        py: Python<'py>,
        dtheta: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let w = finite_vector(dtheta, "dtheta")?;
        Ok(array1(py, &self.inner.torque(&w, &Vector2::zeros())))
    }

    fn __repr__(&self) -> String {
        Python::attach(|py| {
            format!(
                "CoulombViscous(z={}, k={})",
                py_repr(py, self.z()),
                py_repr(py, self.k())
            )
        })
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> Reduced<'py, ((f64, f64), (f64, f64))> {
        let s = slf.get();
        Ok((slf.get_type().into_any(), (s.z(), s.k())))
    }
}

/// The paper's revised friction (eqs. 33–34): Coulomb plus viscous away from
/// rest, and stiction within about `l` rad/s of rest. Calling it with the
/// velocity and the torque friction must hold at rest returns d = −F_a.
#[pyclass(name = "RevisedFriction", module = "ndo._ndo", frozen, eq)]
#[derive(Clone, Copy, PartialEq)]
pub struct PyRevisedFriction {
    pub inner: RevisedFriction<f64, 2>,
}

#[pymethods]
impl PyRevisedFriction {
    #[new]
    #[pyo3(signature = (z, k, l))]
    fn new(z: &Bound<'_, PyAny>, k: &Bound<'_, PyAny>, l: f64) -> NdoResult<Self> {
        let inner = RevisedFriction::new(vector(z, "z")?, vector(k, "k")?, l)?;
        Ok(Self { inner })
    }

    /// The paper's simulation friction: (31)–(32) with l = 0.001 rad/s.
    #[classmethod]
    fn paper(_cls: &Bound<'_, PyType>) -> Self {
        Self {
            inner: RevisedFriction::paper(),
        }
    }

    #[getter]
    fn z(&self) -> (f64, f64) {
        let z = self.inner.base().coulomb();
        (z[0], z[1])
    }

    #[getter]
    fn k(&self) -> (f64, f64) {
        let k = self.inner.base().viscous();
        (k[0], k[1])
    }

    #[getter]
    fn l(&self) -> f64 {
        self.inner.rest_width()
    }

    /// The friction disturbance d at velocity `dtheta` with `held` the
    /// torque friction must hold at rest (applied torque minus G), shape (2,).
    #[pyo3(signature = (dtheta, held=None))]
    fn __call__<'py>(
        &self,
        py: Python<'py>,
        dtheta: &Bound<'py, PyAny>,
        held: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let w = finite_vector(dtheta, "dtheta")?;
        let t = finite(vector_or(held, "held", Vector2::zeros())?, "held")?;
        Ok(array1(py, &self.inner.torque(&w, &t)))
    }

    fn __repr__(&self) -> String {
        Python::attach(|py| {
            format!(
                "RevisedFriction(z={}, k={}, l={})",
                py_repr(py, self.z()),
                py_repr(py, self.k()),
                py_repr(py, self.l())
            )
        })
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> Reduced<'py, RevisedArgs> {
        let s = slf.get();
        Ok((slf.get_type().into_any(), (s.z(), s.k(), s.l())))
    }
}

/// The arguments that rebuild a `RevisedFriction`: z, k, l.
type RevisedArgs = ((f64, f64), (f64, f64), f64);

/// A friction argument: either class; `None` means the paper's revised
/// friction (a frictionless plant is `CoulombViscous(z=(0, 0), k=(0, 0))`).
pub fn friction_model(obj: Option<&Bound<'_, PyAny>>) -> PyResult<FrictionModel<f64, 2>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(FrictionModel::Revised(RevisedFriction::paper()));
    };
    if let Ok(f) = obj.cast::<PyRevisedFriction>() {
        return Ok(FrictionModel::Revised(f.get().inner));
    }
    if let Ok(f) = obj.cast::<PyCoulombViscous>() {
        return Ok(FrictionModel::CoulombViscous(f.get().inner));
    }
    Err(pyo3::exceptions::PyTypeError::new_err(
        "friction must be a RevisedFriction, a CoulombViscous or None",
    ))
}

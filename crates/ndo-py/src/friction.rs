//! `ndo.CoulombViscous` and `ndo.RevisedFriction`, for any joint count.

use ndo_core::nalgebra::SVector;
use ndo_sim::{CoulombViscous, Friction, FrictionModel, RevisedFriction};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyTuple, PyType};

use crate::convert::{Reduced, array1, finite, finite_vector, py_repr, table, vector_or};
use crate::dispatch::{MAX_JOINTS, with_joints};
use crate::errors::{NdoResult, parameter};

/// Per-joint Coulomb levels z and viscous coefficients k, as given.
#[derive(Debug, Clone, PartialEq)]
struct Coefficients {
    z: Vec<f64>,
    k: Vec<f64>,
}

impl Coefficients {
    /// z and k, one value per joint each, of equal length.
    fn new(z: &Bound<'_, PyAny>, k: &Bound<'_, PyAny>) -> NdoResult<Self> {
        let (n, z) = table(z, "z", None, &[], false)?;
        let (_, k) = table(k, "k", Some(n), &[], false)?;
        let c = Self { z, k };
        // Checked by the core for the joint count it has.
        with_joints!(n, N => c.base::<N>().map(|_| c), Err(parameter(
            "z",
            format!("friction has 1 to {MAX_JOINTS} joints here, got {n}"),
        ).into()))
    }

    fn of<const N: usize>(base: &CoulombViscous<f64, N>) -> Self {
        Self {
            z: base.coulomb().iter().copied().collect(),
            k: base.viscous().iter().copied().collect(),
        }
    }

    fn dof(&self) -> usize {
        self.z.len()
    }

    /// The core's model for N joints.
    fn base<const N: usize>(&self) -> NdoResult<CoulombViscous<f64, N>> {
        if self.z.len() != N {
            return Err(parameter(
                "friction",
                format!(
                    "the friction has {} joints but the arm has {N}",
                    self.z.len()
                ),
            )
            .into());
        }
        Ok(CoulombViscous::new(
            SVector::from_column_slice(&self.z),
            SVector::from_column_slice(&self.k),
        )?)
    }

    fn z<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        PyTuple::new(py, &self.z)
    }

    fn k<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        PyTuple::new(py, &self.k)
    }
}

/// Coulomb plus viscous friction per joint, F = z sign(θ̇) + k θ̇ (eq. 30),
/// for as many joints as z has entries. Calling it returns the disturbance
/// d = −F.
#[pyclass(name = "CoulombViscous", module = "ndo._ndo", frozen, eq)]
#[derive(Clone, PartialEq)]
pub struct PyCoulombViscous {
    coefficients: Coefficients,
}

#[pymethods]
impl PyCoulombViscous {
    #[new]
    #[pyo3(signature = (z, k))]
    fn new(z: &Bound<'_, PyAny>, k: &Bound<'_, PyAny>) -> NdoResult<Self> {
        Ok(Self {
            coefficients: Coefficients::new(z, k)?,
        })
    }

    /// The paper's friction (31)–(32).
    #[classmethod]
    fn paper(_cls: &Bound<'_, PyType>) -> Self {
        Self {
            coefficients: Coefficients::of(&CoulombViscous::<f64, 2>::paper()),
        }
    }

    /// Coulomb levels per joint.
    #[getter]
    fn z<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        self.coefficients.z(py)
    }

    /// Viscous coefficients per joint.
    #[getter]
    fn k<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        self.coefficients.k(py)
    }

    /// The friction disturbance d at velocity `dtheta`, shape (n,).
    fn __call__<'py>(
        &self,
        py: Python<'py>,
        dtheta: &Bound<'py, PyAny>,
    ) -> NdoResult<Bound<'py, PyArray1<f64>>> {
        with_joints!(self.coefficients.dof(), N => {
            let w = finite_vector::<N>(dtheta, "dtheta")?;
            let f = self.coefficients.base::<N>()?;
            Ok(array1(py, &f.torque(&w, &SVector::zeros())))
        }, Err(parameter("z", "no such joint count".to_owned()).into()))
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        Ok(format!(
            "CoulombViscous(z={}, k={})",
            py_repr(py, self.z(py)?),
            py_repr(py, self.k(py)?)
        ))
    }

    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> Reduced<'py, (Bound<'py, PyTuple>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let s = slf.get();
        Ok((slf.get_type().into_any(), (s.z(py)?, s.k(py)?)))
    }
}

/// The paper's revised friction (eqs. 33–34): Coulomb plus viscous away from
/// rest, and stiction within about `l` rad/s of rest, for as many joints as
/// z has entries. Calling it with the velocity and the torque friction must
/// hold at rest returns d = −F_a.
#[pyclass(name = "RevisedFriction", module = "ndo._ndo", frozen, eq)]
#[derive(Clone, PartialEq)]
pub struct PyRevisedFriction {
    coefficients: Coefficients,
    l: f64,
}

impl PyRevisedFriction {
    fn model<const N: usize>(&self) -> NdoResult<RevisedFriction<f64, N>> {
        Ok(RevisedFriction::from_base(
            self.coefficients.base::<N>()?,
            self.l,
        )?)
    }
}

#[pymethods]
impl PyRevisedFriction {
    #[new]
    #[pyo3(signature = (z, k, l))]
    fn new(z: &Bound<'_, PyAny>, k: &Bound<'_, PyAny>, l: f64) -> NdoResult<Self> {
        let f = Self {
            coefficients: Coefficients::new(z, k)?,
            l,
        };
        // l is checked by the core's constructor.
        with_joints!(f.coefficients.dof(), N => f.model::<N>().map(|_| f), Ok(f))
    }

    /// The paper's simulation friction: (31)–(32) with l = 0.001 rad/s.
    #[classmethod]
    fn paper(_cls: &Bound<'_, PyType>) -> Self {
        let paper = RevisedFriction::<f64, 2>::paper();
        Self {
            coefficients: Coefficients::of(paper.base()),
            l: paper.rest_width(),
        }
    }

    /// Coulomb levels per joint.
    #[getter]
    fn z<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        self.coefficients.z(py)
    }

    /// Viscous coefficients per joint.
    #[getter]
    fn k<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        self.coefficients.k(py)
    }

    /// The stiction width l, rad/s.
    #[getter]
    fn l(&self) -> f64 {
        self.l
    }

    /// The friction disturbance d at velocity `dtheta` with `held` the
    /// torque friction must hold at rest (applied torque minus G), shape (n,).
    #[pyo3(signature = (dtheta, held=None))]
    fn __call__<'py>(
        &self,
        py: Python<'py>,
        dtheta: &Bound<'py, PyAny>,
        held: Option<&Bound<'py, PyAny>>,
    ) -> NdoResult<Bound<'py, PyArray1<f64>>> {
        with_joints!(self.coefficients.dof(), N => {
            let w = finite_vector::<N>(dtheta, "dtheta")?;
            let t = finite(vector_or(held, "held", SVector::<f64, N>::zeros())?, "held")?;
            Ok(array1(py, &self.model::<N>()?.torque(&w, &t)))
        }, Err(parameter("z", "no such joint count".to_owned()).into()))
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        Ok(format!(
            "RevisedFriction(z={}, k={}, l={})",
            py_repr(py, self.z(py)?),
            py_repr(py, self.k(py)?),
            py_repr(py, self.l)
        ))
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> Reduced<'py, RevisedArgs<'py>> {
        let py = slf.py();
        let s = slf.get();
        Ok((slf.get_type().into_any(), (s.z(py)?, s.k(py)?, s.l)))
    }
}

/// The arguments that rebuild a `RevisedFriction`: z, k, l.
type RevisedArgs<'py> = (Bound<'py, PyTuple>, Bound<'py, PyTuple>, f64);

/// A friction argument for an N-joint plant: either class with N joints;
/// `None` means the paper's revised friction on a two-joint plant and none
/// on any other.
pub fn friction_model<const N: usize>(
    obj: Option<&Bound<'_, PyAny>>,
) -> NdoResult<FrictionModel<f64, N>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(if N == 2 {
            let p = RevisedFriction::<f64, 2>::paper();
            let base = CoulombViscous::new(
                SVector::from_column_slice(p.base().coulomb().as_slice()),
                SVector::from_column_slice(p.base().viscous().as_slice()),
            )?;
            FrictionModel::Revised(RevisedFriction::from_base(base, p.rest_width())?)
        } else {
            FrictionModel::None
        });
    };
    if let Ok(f) = obj.cast::<PyRevisedFriction>() {
        return Ok(FrictionModel::Revised(f.get().model::<N>()?));
    }
    if let Ok(f) = obj.cast::<PyCoulombViscous>() {
        return Ok(FrictionModel::CoulombViscous(
            f.get().coefficients.base::<N>()?,
        ));
    }
    Err(pyo3::exceptions::PyTypeError::new_err(
        "friction must be a RevisedFriction, a CoulombViscous or None",
    )
    .into())
}

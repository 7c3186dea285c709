//! `ndo.Arm`: the base class of every arm, with the [`Arm`](ndo_core::Arm)
//! interface written once over [`AnyArm`].

use ndo_core::Arm;
use ndo_core::nalgebra::SVector;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;

use crate::convert::{array1, finite, finite_result, finite_vector, matrix, vector_or};
use crate::dispatch::AnyArm;
use crate::dispatch::with_arm;
use crate::errors::{NdoResult, input};
use crate::regressor::{Linear, evaluate};

/// The base class of ndo's arms (TwoLinkArm, SerialArm): the rigid-arm
/// dynamics M(q) q̈ + C(q, q̇) q̇ + g(q) = τ + d of n joints
/// (docs/theory.md §1). It has no constructor of its own.
#[pyclass(name = "Arm", module = "ndo._ndo", frozen, subclass)]
pub struct PyArm {
    pub arm: AnyArm,
}

impl PyArm {
    /// The base part of an arm object.
    pub fn of(arm: AnyArm) -> Self {
        Self { arm }
    }
}

#[pymethods]
impl PyArm {
    /// The number of joints n.
    #[getter]
    fn dof(&self) -> usize {
        self.arm.dof()
    }

    /// Bounds (lower, upper) on the eigenvalues of M(q) over the arm's range
    /// of configurations (exact for the two-link arm; sampled and widened
    /// over the position limits for a serial chain, docs/theory.md §9).
    #[getter]
    fn inertia_bounds(&self) -> (f64, f64) {
        with_arm!(&self.arm, a, N => {
            let b = a.inertia_bounds();
            (b.lower, b.upper)
        })
    }

    /// M(q), shape (n, n).
    fn inertia<'py>(
        &self,
        py: Python<'py>,
        theta: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        with_arm!(&self.arm, a, N => {
            let q = finite_vector::<N>(theta, "theta")?;
            Ok(matrix(py, &finite_result(a.inertia(&q), "M(theta)")?))
        })
    }

    /// Ṁ(q, q̇) = Σᵢ ∂M/∂qᵢ q̇ᵢ, the rate of the inertia along the motion,
    /// shape (n, n) (= C + Cᵀ for the Christoffel C).
    fn inertia_rate<'py>(
        &self,
        py: Python<'py>,
        theta: &Bound<'py, PyAny>,
        dtheta: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        with_arm!(&self.arm, a, N => {
            let q = finite_vector::<N>(theta, "theta")?;
            let w = finite_vector::<N>(dtheta, "dtheta")?;
            Ok(matrix(py, &finite_result(a.inertia_rate(&q, &w), "Mdot(theta, dtheta)")?))
        })
    }

    /// g(q), the gravity torques, shape (n,).
    fn gravity_torque<'py>(
        &self,
        py: Python<'py>,
        theta: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        with_arm!(&self.arm, a, N => {
            let q = finite_vector::<N>(theta, "theta")?;
            Ok(array1(py, &finite_result(Arm::gravity(a, &q), "g(theta)")?))
        })
    }

    /// C(q, q̇) q̇, shape (n,).
    fn coriolis_torque<'py>(
        &self,
        py: Python<'py>,
        theta: &Bound<'py, PyAny>,
        dtheta: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.velocity_product(py, theta, dtheta, Product::Coriolis)
    }

    /// Cᵀ(q, q̇) q̇ (the momentum observer's term), shape (n,).
    fn coriolis_transpose_torque<'py>(
        &self,
        py: Python<'py>,
        theta: &Bound<'py, PyAny>,
        dtheta: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.velocity_product(py, theta, dtheta, Product::CoriolisTranspose)
    }

    /// G(q, q̇) = C(q, q̇) q̇ + g(q), shape (n,).
    fn bias<'py>(
        &self,
        py: Python<'py>,
        theta: &Bound<'py, PyAny>,
        dtheta: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.velocity_product(py, theta, dtheta, Product::Bias)
    }

    /// The parameters π the dynamics are linear in, shape (P,): for a
    /// TwoLinkArm (j1, j2, j3, x, g1, g2); for a SerialArm ten per body
    /// (m, m c_x, m c_y, m c_z, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz, about
    /// the body frame's origin in its axes), then the armature per joint
    /// (docs/theory.md §15).
    #[getter]
    fn parameters<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        with_arm!(&self.arm, a, N => PyArray1::from_vec(py, Linear::<N>::parameter_values(a)))
    }

    /// The names of the parameters, in their order: "j1" … "g2", or
    /// "m_1", "mcx_1", … "izz_n", "armature_1", … "armature_n" (joints
    /// numbered from 1).
    #[getter]
    fn parameter_names(&self) -> Vec<String> {
        with_arm!(&self.arm, a, N => Linear::<N>::parameter_names(a))
    }

    /// Φ with M(q) q̈ + C(q, q̇) q̇ + g(q) = Φ(q, q̇, q̈) π (π = `parameters`):
    /// shape (n, P) for (n,) states, (T, n, P) for time-first (T, n) ones,
    /// computed without the GIL.
    fn regressor<'py>(
        &self,
        py: Python<'py>,
        theta: &Bound<'py, PyAny>,
        dtheta: &Bound<'py, PyAny>,
        ddtheta: &Bound<'py, PyAny>,
    ) -> NdoResult<Bound<'py, PyAny>> {
        with_arm!(&self.arm, a, N => {
            let inputs = [(theta, "theta"), (dtheta, "dtheta"), (ddtheta, "ddtheta")];
            let shape = [N, Linear::<N>::parameter_count(a)];
            let [phi] = evaluate::<N, 3, 1>(py, inputs, ("regressor", &shape), |s, out| {
                Linear::<N>::regressor_into(a, s, out);
                Ok(())
            })?;
            Ok(phi)
        })
    }

    /// (Y_p, Y_beta) with M(q) q̇ = Y_p π and g(q) − Cᵀ(q, q̇) q̇ = Y_beta π,
    /// the momentum observer's P and β: each (n, P) for (n,) states,
    /// (T, n, P) for time-first (T, n) ones.
    fn momentum_regressor<'py>(
        &self,
        py: Python<'py>,
        theta: &Bound<'py, PyAny>,
        dtheta: &Bound<'py, PyAny>,
    ) -> NdoResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        with_arm!(&self.arm, a, N => {
            let inputs = [(theta, "theta"), (dtheta, "dtheta")];
            let shape = [N, Linear::<N>::parameter_count(a)];
            let [p, beta] = evaluate::<N, 2, 2>(py, inputs, ("regressor", &shape), |s, out| {
                Linear::<N>::momentum_regressor_into(a, s, out);
                Ok(())
            })?;
            Ok((p, beta))
        })
    }

    /// q̈ = M(q)⁻¹ (u + d − G(q, q̇)), shape (n,); d defaults to zeros.
    #[pyo3(signature = (theta, dtheta, u, d=None))]
    fn forward_dynamics<'py>(
        &self,
        py: Python<'py>,
        theta: &Bound<'py, PyAny>,
        dtheta: &Bound<'py, PyAny>,
        u: &Bound<'py, PyAny>,
        d: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        with_arm!(&self.arm, a, N => {
            let q = finite_vector::<N>(theta, "theta")?;
            let w = finite_vector::<N>(dtheta, "dtheta")?;
            let u = finite_vector::<N>(u, "u")?;
            let d = finite(vector_or(d, "d", SVector::<f64, N>::zeros())?, "d")?;
            let acc = a
                .forward_dynamics(&q, &w, &u, &d)
                .ok_or_else(|| input("theta", "M(theta) is singular".to_owned()))?;
            Ok(array1(py, &finite_result(acc, "the acceleration")?))
        })
    }
}

/// Which velocity product of the Coriolis matrix.
#[derive(Clone, Copy)]
pub enum Product {
    /// C(q, q̇) q̇.
    Coriolis,
    /// Cᵀ(q, q̇) q̇.
    CoriolisTranspose,
    /// G = C(q, q̇) q̇ + g(q).
    Bias,
}

impl PyArm {
    /// C q̇, Cᵀ q̇ or G, shape (n,).
    fn velocity_product<'py>(
        &self,
        py: Python<'py>,
        theta: &Bound<'py, PyAny>,
        dtheta: &Bound<'py, PyAny>,
        which: Product,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        with_arm!(&self.arm, a, N => {
            let q = finite_vector::<N>(theta, "theta")?;
            let w = finite_vector::<N>(dtheta, "dtheta")?;
            let (v, what) = match which {
                Product::Coriolis => (a.coriolis_torque(&q, &w), "C(theta, dtheta) dtheta"),
                Product::CoriolisTranspose => {
                    (a.coriolis_transpose_torque(&q, &w), "C(theta, dtheta)^T dtheta")
                }
                Product::Bias => (a.bias(&q, &w), "G(theta, dtheta)"),
            };
            Ok(array1(py, &finite_result(v, what)?))
        })
    }
}

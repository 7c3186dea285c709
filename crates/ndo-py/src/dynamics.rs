//! The [`Arm`](ndo_core::Arm) interface for Python, written once over
//! [`AnyArm`]: every arm class delegates its dynamics methods here.

use ndo_core::Arm;
use ndo_core::nalgebra::SVector;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;

use crate::convert::{array1, finite, finite_result, finite_vector, matrix, vector_or};
use crate::dispatch::AnyArm;
use crate::dispatch::with_arm;
use crate::errors::input;

/// M(q), shape (N, N).
pub fn inertia<'py>(
    arm: &AnyArm,
    py: Python<'py>,
    theta: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    with_arm!(arm, a, N => {
        let q = finite_vector::<N>(theta, "theta")?;
        Ok(matrix(py, &finite_result(a.inertia(&q), "M(theta)")?))
    })
}

/// g(q), shape (N,).
pub fn gravity_torque<'py>(
    arm: &AnyArm,
    py: Python<'py>,
    theta: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    with_arm!(arm, a, N => {
        let q = finite_vector::<N>(theta, "theta")?;
        Ok(array1(py, &finite_result(Arm::gravity(a, &q), "g(theta)")?))
    })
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

/// C q̇, Cᵀ q̇ or G, shape (N,).
pub fn velocity_product<'py>(
    arm: &AnyArm,
    py: Python<'py>,
    theta: &Bound<'py, PyAny>,
    dtheta: &Bound<'py, PyAny>,
    which: Product,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    with_arm!(arm, a, N => {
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

/// q̈ = M(q)⁻¹ (τ + d − C q̇ − g), shape (N,).
pub fn forward_dynamics<'py>(
    arm: &AnyArm,
    py: Python<'py>,
    theta: &Bound<'py, PyAny>,
    dtheta: &Bound<'py, PyAny>,
    u: &Bound<'py, PyAny>,
    d: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    with_arm!(arm, a, N => {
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

/// Bounds (lower, upper) on M(q)'s eigenvalues over the arm's range.
pub fn inertia_bounds(arm: &AnyArm) -> (f64, f64) {
    with_arm!(arm, a, N => {
        let b = a.inertia_bounds();
        (b.lower, b.upper)
    })
}

//! `ndo.Certificate` and the free functions that answer stability
//! questions without building an observer.

use ndo_core::{Certificate, Gain, stability_limit as core_stability_limit};
use pyo3::prelude::*;

use crate::arm::arm_argument;
use crate::convert::py_repr;
use crate::dispatch::AnyArm;
use crate::dispatch::with_arm;
use crate::errors::{NdoResult, parameter};
use crate::observer::method;

/// What the paper's Lyapunov analysis guarantees (eqs. 17, 23–29) for the
/// observer with Y = c [[1, 0], [1, 1]] on a two-link arm while
/// |θ̇2| ≤ dtheta2_max, for a constant disturbance: V = eᵀ J̄(θ) e decays at
/// least at rate q1/q2 when c > |x| θ̇2m (17), and
/// ‖e(t)‖ ≤ √(q2/q3) ‖e(0)‖ exp(−q1 t / (2 q2)).
#[pyclass(name = "Certificate", module = "ndo._ndo", frozen)]
#[derive(Clone, Copy)]
pub struct PyCertificate {
    inner: Certificate<f64>,
    /// The gain examined.
    #[pyo3(get)]
    c: f64,
    /// The velocity bound θ̇2m, rad/s.
    #[pyo3(get)]
    dtheta2_max: f64,
    /// |x| θ̇2m: c must exceed it (17).
    #[pyo3(get)]
    c_min: f64,
    /// q1 = c − |x| θ̇2m (27).
    #[pyo3(get)]
    q1: f64,
    /// q2 = max λmax(J̄).
    #[pyo3(get)]
    q2: f64,
    /// q3 = min λmin(J̄).
    #[pyo3(get)]
    q3: f64,
    /// Guaranteed decay rate of V, q1/q2 (29), 1/s; 0 if not certified.
    #[pyo3(get)]
    rate: f64,
    /// Guaranteed decay rate of ‖e‖, q1/(2 q2), 1/s; 0 if not certified.
    #[pyo3(get)]
    error_rate: f64,
    /// √(q2/q3), the transient factor of the ‖e‖ bound.
    #[pyo3(get)]
    error_overshoot: f64,
    /// Whether c > |x| θ̇2m.
    #[pyo3(get)]
    holds: bool,
}

impl From<Certificate<f64>> for PyCertificate {
    fn from(c: Certificate<f64>) -> Self {
        Self {
            inner: c,
            c: c.c,
            dtheta2_max: c.dtheta2_max,
            c_min: c.c_min,
            q1: c.q1,
            q2: c.q2,
            q3: c.q3,
            rate: c.lyapunov_rate(),
            error_rate: c.error_rate(),
            error_overshoot: c.error_overshoot(),
            holds: c.holds,
        }
    }
}

#[pymethods]
impl PyCertificate {
    /// error_bound(e0, t) -> float
    ///
    /// The bound on ‖e(t)‖ at t seconds after a start at ‖e(0)‖ = e0; inf
    /// if not certified.
    fn error_bound(&self, e0: f64, t: f64) -> f64 {
        self.inner.error_bound(e0, t)
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        format!(
            "Certificate(c={}, dtheta2_max={}, c_min={}, q1={}, q2={}, q3={}, rate={}, holds={})",
            py_repr(py, self.c),
            py_repr(py, self.dtheta2_max),
            py_repr(py, self.c_min),
            py_repr(py, self.q1),
            py_repr(py, self.q2),
            py_repr(py, self.q3),
            py_repr(py, self.rate),
            py_repr(py, self.holds)
        )
    }
}

/// certificate(arm, c, dtheta2_max) -> Certificate
///
/// The paper's guarantee (eqs. 17, 23–29) for the gain c on a two-link arm
/// while |θ̇2| ≤ dtheta2_max (rad/s).
#[pyfunction]
pub fn certificate(arm: &Bound<'_, PyAny>, c: f64, dtheta2_max: f64) -> NdoResult<PyCertificate> {
    match arm_argument(arm)? {
        AnyArm::TwoLink(a) => Ok(Certificate::new(&a, c, dtheta2_max)?.into()),
        #[allow(unreachable_patterns)]
        _ => Err(parameter(
            "arm",
            "the paper's certificate (eqs. 17, 23–29) is for two-link arms".to_owned(),
        )
        .into()),
    }
}

/// stability_limit(arm, c, method="foh") -> (max_stable_dt, max_eigenvalue)
///
/// What the gain c does to the arm's error dynamics ė = −L e, L = Y J⁻¹ (Y
/// the paper's c [[1, 0], [1, 1]] for a two-link arm, c·I for others): the
/// largest sample time at which `method` keeps every mode decaying (None for
/// foh and zoh, stable at every dt), and the largest |λ(L)| over the arm's
/// configurations, 1/s.
#[pyfunction]
#[pyo3(signature = (arm, c, method="foh"))]
pub fn stability_limit(
    arm: &Bound<'_, PyAny>,
    c: f64,
    method: &str,
) -> NdoResult<(Option<f64>, f64)> {
    let m = self::method(method)?;
    let arm = arm_argument(arm)?;
    let two_link = matches!(arm, AnyArm::TwoLink(_));
    with_arm!(arm, a, N => {
        let gain = if two_link {
            Gain::<f64, N>::paper(c)?
        } else {
            Gain::<f64, N>::scaled_identity(c)?
        };
        let limit = core_stability_limit(&a, &gain, m)?;
        Ok((limit.max_sample_time, limit.max_eigenvalue))
    })
}

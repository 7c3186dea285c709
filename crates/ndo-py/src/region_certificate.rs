//! `ndo.RegionCertificate`, `ndo.region_certificate` and
//! `ndo.gain_for_rate`: the n-joint certificate of a serial arm.

use ndo_core::nalgebra::{SMatrix, SVector};
use ndo_core::{Bounded, Gain, RegionCertificate, SerialArm};
use pyo3::prelude::*;

use crate::arm::arm_argument;
use crate::convert::{finite_vector, py_repr};
use crate::dispatch::with_serial;
use crate::errors::{NdoResult, parameter};

/// What Chen's observer with gain Y is guaranteed to do on a serial arm while
/// the joints stay within their position limits and |θ̇_i| ≤ dtheta_max[i]
/// (docs/theory.md §10). With W = Y⁻¹ and V = eᵀ Wᵀ M W e, V̇ = −eᵀ Q e with
/// Q = W + Wᵀ − Wᵀ Ṁ W, so V decays where Q ≻ 0.
///
/// Every quantity comes twice: `*_bound` holds at every state of the region
/// (from the chain's geometry, loose), `*_sampled` is the worst the sample of
/// configurations saw at every vertex of the velocity box (tight, not a
/// proof). The truth lies between them.
#[pyclass(name = "RegionCertificate", module = "ndo._ndo", frozen)]
#[derive(Clone)]
pub struct PyRegionCertificate {
    /// The velocity box, rad/s, one per joint.
    #[pyo3(get)]
    dtheta_max: Vec<f64>,
    /// sup λmax(M): a rigorous bound.
    #[pyo3(get)]
    inertia_max_bound: f64,
    /// sup λmax(M) over the sample.
    #[pyo3(get)]
    inertia_max_sampled: f64,
    /// sup |λ(Ṁ)| over the region: a rigorous bound.
    #[pyo3(get)]
    inertia_rate_max_bound: f64,
    /// sup |λ(Ṁ)| over the sample.
    #[pyo3(get)]
    inertia_rate_max_sampled: f64,
    /// inf λmin(Q): a rigorous lower bound (the certificate holds if > 0).
    #[pyo3(get)]
    margin_bound: f64,
    /// inf λmin(Q) over the sample.
    #[pyo3(get)]
    margin_sampled: f64,
    /// Guaranteed decay rate of V, 1/s (negative if not certified).
    #[pyo3(get)]
    rate_bound: f64,
    /// The decay rate of V over the sample, 1/s.
    #[pyo3(get)]
    rate_sampled: f64,
    /// Whether V is proven to decay everywhere in the region.
    #[pyo3(get)]
    holds: bool,
    /// Whether V decays at every sampled state (necessary, not sufficient).
    #[pyo3(get)]
    holds_sampled: bool,
}

impl PyRegionCertificate {
    fn new(c: &RegionCertificate<f64>, dtheta_max: Vec<f64>) -> Self {
        Self {
            dtheta_max,
            inertia_max_bound: c.inertia_max.bound,
            inertia_max_sampled: c.inertia_max.sampled,
            inertia_rate_max_bound: c.inertia_rate_max.bound,
            inertia_rate_max_sampled: c.inertia_rate_max.sampled,
            margin_bound: c.margin.bound,
            margin_sampled: c.margin.sampled,
            rate_bound: c.rate.bound,
            rate_sampled: c.rate.sampled,
            holds: c.holds(),
            holds_sampled: c.holds_sampled(),
        }
    }
}

#[pymethods]
impl PyRegionCertificate {
    fn __repr__(&self, py: Python<'_>) -> String {
        format!(
            "RegionCertificate(holds={}, holds_sampled={}, rate_bound={}, rate_sampled={})",
            if self.holds { "True" } else { "False" },
            if self.holds_sampled { "True" } else { "False" },
            py_repr(py, self.rate_bound),
            py_repr(py, self.rate_sampled)
        )
    }
}

/// The velocity box: as given, else the arm's velocity limits.
fn velocity_box<const N: usize>(
    arm: &SerialArm<f64, N>,
    dtheta_max: Option<&Bound<'_, PyAny>>,
) -> PyResult<SVector<f64, N>> {
    match dtheta_max.filter(|o| !o.is_none()) {
        Some(v) => finite_vector::<N>(v, "dtheta_max"),
        None => {
            let v = SVector::<f64, N>::from_fn(|i, _| arm.limits()[i].velocity);
            if let Some(i) = v.iter().position(|x| !x.is_finite()) {
                return Err(parameter(
                    "dtheta_max",
                    format!(
                        "dtheta_max is needed: the arm has no velocity limit for joint {i} \
                         (give one speed per joint, rad/s)"
                    ),
                ));
            }
            Ok(v)
        }
    }
}

fn not_serial<T>() -> NdoResult<T> {
    Err(parameter(
        "arm",
        "the region certificate is for a SerialArm; a TwoLinkArm has the paper's \
         (ndo.certificate)"
            .to_owned(),
    )
    .into())
}

/// region_certificate(arm, dtheta_max=None, *, c=None, gain=None) -> RegionCertificate
///
/// The certificate of Chen's observer on a SerialArm over its position limits
/// × |θ̇_i| ≤ dtheta_max[i] (default: the arm's velocity limits, e.g. the
/// URDF's), for Y = c·I or the (n, n) matrix `gain` (give one of them).
#[pyfunction]
#[pyo3(signature = (arm, dtheta_max=None, *, c=None, gain=None))]
pub fn region_certificate(
    arm: &Bound<'_, PyAny>,
    dtheta_max: Option<&Bound<'_, PyAny>>,
    c: Option<f64>,
    gain: Option<&Bound<'_, PyAny>>,
) -> NdoResult<PyRegionCertificate> {
    let any = arm_argument(arm)?;
    with_serial!(&any, a, N => {
        let v = velocity_box(a, dtheta_max)?;
        let y: Gain<f64, N> = match (c, gain.filter(|g| !g.is_none())) {
            (Some(c), None) => Gain::scaled_identity(c)?,
            (None, Some(g)) => {
                let (_, flat) = crate::convert::table(g, "gain", Some(N), &[N], false)?;
                Gain::new(SMatrix::from_row_slice(&flat))?
            }
            _ => return Err(parameter("c", "give exactly one of c and gain".to_owned()).into()),
        };
        let cert = a.region_certificate(&y, &v)?;
        Ok(PyRegionCertificate::new(&cert, v.iter().copied().collect()))
    }, not_serial())
}

/// gain_for_rate(arm, rate, dtheta_max=None) -> (c_bound, c_sampled)
///
/// The c of Y = c·I that gives V the decay rate `rate` (1/s, ≥ 0; 0 for the
/// smallest c that makes V decay at all) over the region:
/// c = (rate · sup λmax(M) + sup λmax(Ṁ)) / 2, from the rigorous bounds
/// (c_bound) and from the sampled extremes (c_sampled).
#[pyfunction]
#[pyo3(signature = (arm, rate, dtheta_max=None))]
pub fn gain_for_rate(
    arm: &Bound<'_, PyAny>,
    rate: f64,
    dtheta_max: Option<&Bound<'_, PyAny>>,
) -> NdoResult<(f64, f64)> {
    let any = arm_argument(arm)?;
    with_serial!(&any, a, N => {
        let v = velocity_box(a, dtheta_max)?;
        let Bounded { bound, sampled } = a.scalar_gain_for_rate(rate, &v)?;
        Ok((bound, sampled))
    }, not_serial())
}

//! `ndo.Observer`: Chen's observer, the momentum observer or the Kalman
//! filter on any arm, one class for every design and joint count.

use std::sync::{Mutex, MutexGuard, TryLockError};

use ndo_core::nalgebra::{Matrix3, Matrix4};
use ndo_core::nalgebra::{SMatrix, SVector};
use ndo_core::{
    ChenObserver, DEFAULT_SAMPLE_TIME, DisturbanceModel, FaultPolicy, Gain, Guard, Health,
    IntegratedTrackingKalmanObserver, KalmanNoise, KalmanObserver, LogRow, Method,
    MomentumObserver, PAPER_GAIN, PositionKalmanObserver, TrackedCovariance, TrackingKalman,
    TrackingKalmanObserver,
};
use numpy::{PyArray1, PyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use crate::arm::arm_argument;
use crate::convert::{
    array1, column, float_tuple, matrix, optional_vector, py_repr, reserve_rows, rows, rows_array,
    vector,
};
use crate::dispatch::AnyObserver;
use crate::dispatch::{with_arm, with_design, with_observer};
use crate::errors::{NdoResult, in_use, input, parameter};
use crate::health::PyHealth;

/// Parses a method name, naming the argument on failure.
pub fn method(name: &str) -> PyResult<Method> {
    name.parse::<Method>().map_err(|_| {
        let names: Vec<String> = Method::ALL
            .iter()
            .map(|m| format!("{:?}", m.name()))
            .collect();
        parameter(
            "method",
            format!(
                "method = {name:?} is invalid: expected one of {}",
                names.join(", ")
            ),
        )
    })
}

/// Parses a fault policy name, naming the argument on failure.
pub fn policy(name: &str) -> PyResult<FaultPolicy> {
    FaultPolicy::from_name(name).ok_or_else(|| {
        let names: Vec<String> = FaultPolicy::ALL
            .iter()
            .map(|p| format!("{:?}", p.name()))
            .collect();
        parameter(
            "on_fault",
            format!(
                "on_fault = {name:?} is invalid: expected {}",
                names.join(" or ")
            ),
        )
    })
}

/// The observers `Observer(observer=...)` accepts.
const OBSERVERS: [&str; 3] = ["chen", "momentum", "kalman"];

/// Checks an observer name, naming the argument on failure.
fn observer_kind(name: &str) -> PyResult<&'static str> {
    OBSERVERS
        .iter()
        .copied()
        .find(|k| *k == name)
        .ok_or_else(|| {
            let names: Vec<String> = OBSERVERS.iter().map(|k| format!("{k:?}")).collect();
            parameter(
                "observer",
                format!(
                    "observer = {name:?} is invalid: expected one of {}",
                    names.join(", ")
                ),
            )
        })
}

/// Refuses an argument that only Chen's observer takes.
fn chen_only(name: &'static str, why: &str) -> PyErr {
    parameter(
        name,
        format!("{name} applies to Chen's observer, not the momentum observer: {why}"),
    )
}

/// Refuses an argument that the Kalman filter does not take.
fn not_kalman(name: &'static str, why: &str) -> PyErr {
    parameter(
        name,
        format!("{name} does not apply to the Kalman filter: {why}"),
    )
}

/// Refuses an argument that only the Kalman filter takes.
fn kalman_only(name: &'static str, observer: &str) -> PyErr {
    parameter(
        name,
        format!(
            "{name} applies to the Kalman filter (observer=\"kalman\"), not observer={observer:?}"
        ),
    )
}

/// Parses a disturbance model name, naming the argument on failure.
fn disturbance_model(name: &str) -> PyResult<DisturbanceModel> {
    DisturbanceModel::from_name(name).ok_or_else(|| {
        let names: Vec<String> = DisturbanceModel::ALL
            .iter()
            .map(|m| format!("{:?}", m.name()))
            .collect();
        parameter(
            "disturbance",
            format!(
                "disturbance = {name:?} is invalid: expected {}",
                names.join(" or ")
            ),
        )
    })
}

/// The gain as given: the scalar c (Y = the arm's default shape times c) or
/// the whole matrix Y.
#[derive(Debug, Clone)]
pub enum GainSpec {
    /// c, with the arm's default Y: the paper's c `[[1, 0], [1, 1]]` for the
    /// two-link arm, c·I for any other.
    Scale(f64),
    /// One c per joint: Y = diag(c) for Chen's observer, a rate per joint for
    /// the momentum observer.
    PerJoint(Vec<f64>),
    /// Y itself, row-major.
    Matrix(Vec<f64>),
    /// No gain: the Kalman filter's gains come from its noise.
    FromNoise,
}

/// c as given: one number, or one per joint of `arm` (checked against
/// its joint count).
fn gain_scale(c: &Bound<'_, PyAny>, arm: &crate::dispatch::AnyArm) -> PyResult<GainSpec> {
    if let Ok(x) = c.extract::<f64>() {
        return Ok(GainSpec::Scale(x));
    }
    Ok(GainSpec::PerJoint(with_arm!(arm, _a, N => {
        vector::<N>(c, "c")?.as_slice().to_vec()
    })))
}

/// The gain matrix Y for an N-joint arm.
fn gain_of<const N: usize>(spec: &GainSpec, two_link: bool) -> NdoResult<Gain<f64, N>> {
    Ok(match spec {
        GainSpec::Scale(c) if two_link => Gain::paper(*c)?,
        GainSpec::Scale(c) => Gain::scaled_identity(*c)?,
        GainSpec::PerJoint(c) => Gain::diagonal(SVector::from_column_slice(c))?,
        GainSpec::Matrix(y) => Gain::new(SMatrix::from_row_slice(y))?,
        GainSpec::FromNoise => {
            return Err(parameter("c", "Chen's observer needs a gain c or Y".to_owned()).into());
        }
    })
}

/// The nonlinear disturbance observer of Chen et al. (2000), or the momentum
/// observer, on any arm.
///
/// Observer(arm, c=None, dt=None, method=None, d0=None, *, observer="chen",
///          gain=None, dtheta_max=None, u_max=None, dt_ratio_max=None,
///          certified_dtheta2_max=None, saturation=None, on_fault="raise")
///
/// It estimates the disturbance d in M(q) q̈ + C(q, q̇) q̇ + g(q) = τ + d (the
/// paper's J(θ) θ̈ + G(θ, θ̇) = T + d) from joint angles θ (rad), velocities θ̇
/// (rad/s) and inputs T (the arm's input units, usually N·m). d is what acts
/// on the arm: friction opposes motion, so it is negative when θ̇ > 0. With
/// the gain Y, p = Y θ̇ and L(θ) = Y J(θ)⁻¹ (eqs. 10, 19), so that the error
/// e = d − d̂ obeys ė = ḋ − L e (14).
///
/// observer="momentum" takes p = c M(q) θ̇ instead (De Luca's generalized-
/// momentum residual): then L = c·I on every arm, every error decays as
/// e^(−ct) at any velocity and any c > 0, and the update (exact for a
/// disturbance held over each period) is stable at every c·dt. It takes
/// neither method, gain nor certified_dtheta2_max (docs/theory.md §11).
///
/// Arguments:
///   arm: the model: a TwoLinkArm (eq. 15) or a SerialArm of n joints.
///   c: the gain, 1/s-like (> 0; default 50, the paper's simulation). For
///      the two-link arm Y = c [[1, 0], [1, 1]] (eq. 16); for other arms
///      Y = c·I. The paper's real arm, with a noisy tachometer, ran at c = 1.
///      One value per joint gives Y = diag(c) (the momentum observer: joint
///      i's error decays at its own rate c_i).
///   dt: the nominal sample time, s (> 0; default 0.001).
///   method: Chen's discretization. "foh" (default): exact with a first-order
///      hold, stable for every dt. "zoh": exact with everything held, stable
///      but biased by about (dt/2) Y θ̈. "rk4" and "euler": explicit, refused
///      with UnstableMethodError where they would diverge.
///   d0: the initial estimate, one value per joint (default zeros).
///   gain: Y itself, an (N, N) array, instead of c (Y + Yᵀ must be positive
///      definite).
///   dtheta_max, u_max: physical limits per joint (inf for none): a sample
///      beyond them is rejected like a NaN.
///   dt_ratio_max: a step_dt or run period more than this factor away from
///      dt is rejected.
///   certified_dtheta2_max: (two-link arm) |θ̇2| beyond it is accepted but
///      counted as uncertified (the bound (17) no longer guarantees decay).
///   saturation: clamp each estimate to ±saturation[i] (the state too).
///   on_fault: "raise" (default) raises InputError for a rejected sample and
///      leaves the observer exactly as it was; "hold" returns the held
///      estimate instead, counts the fault in health, and restarts the hold
///      at the next good sample.
///
/// Step contract: d̂_k = step(θ_k, θ̇_k, u_{k−1}), with u the input applied
/// during the period that just ended; the first step only records the
/// sample. Per-joint arguments are tuples (fastest), lists or 1-D arrays of
/// real numbers; complex numbers, text and masked arrays are refused.
///
/// Observers pickle and copy: a restored one continues bit-identically. An
/// Observer is not shared between threads while it runs: a call from another
/// thread during run() raises ConcurrentUseError and changes nothing.
#[pyclass(name = "Observer", module = "ndo._ndo", frozen)]
pub struct PyObserver {
    inner: Mutex<AnyObserver>,
    dof: usize,
    gain: GainSpec,
    /// The arm object it was given: returned by `.arm` and pickled.
    arm: Py<PyAny>,
}

/// The health record's counters, as pickled: accepted, rejected, held,
/// uncertified, saturated, max λh.
type HealthState = (u64, u64, u64, u64, u64, f64);
/// The Kalman filter's own state, as pickled: P̂, ḋ̂, and the covariance
/// (9 values a joint, row-major per joint) when off the steady state.
type KalmanPickle = (Vec<f64>, Vec<f64>, Option<Vec<f64>>);
/// The observer's state, as pickled: estimate, last (θ, θ̇) if any, health,
/// the input applied since the last sample if known, and the Kalman
/// filter's own state (None for the other observers).
type ObserverPickle = (
    Vec<f64>,
    Option<(Vec<f64>, Vec<f64>)>,
    HealthState,
    Option<Vec<f64>>,
    Option<KalmanPickle>,
);

impl PyObserver {
    /// The observer, or ConcurrentUseError if another call holds it.
    pub fn lock(&self) -> PyResult<MutexGuard<'_, AnyObserver>> {
        match self.inner.try_lock() {
            Ok(guard) => Ok(guard),
            // A panic cannot happen inside (the core never panics); a poisoned
            // lock would still hold a consistent value.
            Err(TryLockError::Poisoned(p)) => Ok(p.into_inner()),
            Err(TryLockError::WouldBlock) => Err(in_use("Observer")),
        }
    }

    /// A copy of the Rust observer.
    pub fn snapshot(&self) -> PyResult<AnyObserver> {
        Ok(self.lock()?.clone())
    }

    fn from_inner(inner: AnyObserver, gain: GainSpec, arm: Py<PyAny>) -> Self {
        let dof = inner.dof();
        Self {
            inner: Mutex::new(inner),
            dof,
            gain,
            arm,
        }
    }
}

#[pymethods]
impl PyObserver {
    #[new]
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (
        arm, c=None, dt=None, method=None, d0=None, *, observer="chen", gain=None,
        dtheta_max=None, u_max=None, dt_ratio_max=None, certified_dtheta2_max=None,
        saturation=None, on_fault="raise", velocity_noise=None, disturbance_rate=None,
        disturbance=None, reference=None, per_configuration=false, position_noise=None
    ))]
    fn new(
        arm: &Bound<'_, PyAny>,
        c: Option<&Bound<'_, PyAny>>,
        dt: Option<f64>,
        method: Option<&str>,
        d0: Option<&Bound<'_, PyAny>>,
        observer: &str,
        gain: Option<&Bound<'_, PyAny>>,
        dtheta_max: Option<&Bound<'_, PyAny>>,
        u_max: Option<&Bound<'_, PyAny>>,
        dt_ratio_max: Option<f64>,
        certified_dtheta2_max: Option<f64>,
        saturation: Option<&Bound<'_, PyAny>>,
        on_fault: &str,
        velocity_noise: Option<&Bound<'_, PyAny>>,
        disturbance_rate: Option<&Bound<'_, PyAny>>,
        disturbance: Option<&str>,
        reference: Option<&Bound<'_, PyAny>>,
        per_configuration: bool,
        position_noise: Option<&Bound<'_, PyAny>>,
    ) -> NdoResult<Self> {
        let kind = observer_kind(observer)?;
        let velocity_noise = velocity_noise.filter(|v| !v.is_none());
        let position_noise = position_noise.filter(|v| !v.is_none());
        let disturbance_rate = disturbance_rate.filter(|v| !v.is_none());
        let reference = reference.filter(|v| !v.is_none());
        if kind != "kalman" {
            let given = [
                ("velocity_noise", velocity_noise.is_some()),
                ("disturbance_rate", disturbance_rate.is_some()),
                ("disturbance", disturbance.is_some()),
                ("reference", reference.is_some()),
                ("per_configuration", per_configuration),
                ("position_noise", position_noise.is_some()),
            ];
            if let Some((name, _)) = given.iter().find(|(_, g)| *g) {
                return Err(kalman_only(name, kind).into());
            }
        }
        let policy = policy(on_fault)?;
        let dt = dt.unwrap_or(DEFAULT_SAMPLE_TIME);
        let arm_object = arm.clone().unbind();
        let arm = arm_argument(arm)?;
        let c = match c.filter(|c| !c.is_none()) {
            Some(c) => Some(gain_scale(c, &arm)?),
            None => None,
        };
        let common = ObserverSettings {
            dt,
            d0,
            dtheta_max,
            u_max,
            dt_ratio_max,
            saturation,
            policy,
        };
        if kind == "kalman" {
            let refused = [
                (
                    "c",
                    c.is_some(),
                    "its gains come from velocity_noise and disturbance_rate",
                ),
                (
                    "gain",
                    gain.filter(|g| !g.is_none()).is_some(),
                    "its gains come from the noise",
                ),
                (
                    "method",
                    method.is_some(),
                    "its one discretization is exact for every dt",
                ),
                (
                    "certified_dtheta2_max",
                    certified_dtheta2_max.is_some(),
                    "it is stable at every velocity and every dt",
                ),
            ];
            if let Some((name, _, why)) = refused.iter().find(|(_, g, _)| *g) {
                return Err(not_kalman(name, why).into());
            }
            if per_configuration && position_noise.is_some() {
                return Err(parameter(
                    "per_configuration",
                    "per_configuration=True is the filter on the momentum, measuring dtheta \
                     only; with position_noise the filter measures theta too, on the \
                     velocity dynamics, with its gain at the reference configuration"
                        .to_owned(),
                )
                .into());
            }
            let settings = KalmanSettings {
                velocity_noise: velocity_noise.ok_or_else(|| {
                    parameter(
                        "velocity_noise",
                        "the Kalman filter needs velocity_noise, the RMS noise on dtheta in rad/s \
                         (ndo.noise_level measures it from a log)"
                            .to_owned(),
                    )
                })?,
                disturbance_rate: disturbance_rate.ok_or_else(|| {
                    parameter(
                        "disturbance_rate",
                        "the Kalman filter needs disturbance_rate, how fast d may change \
                         (N·m/√s for the random walk)"
                            .to_owned(),
                    )
                })?,
                model: disturbance_model(disturbance.unwrap_or("random_walk"))?,
                reference,
                per_configuration,
                position_noise,
            };
            let inner = AnyObserver::kalman(arm, &settings, &common)?;
            return Ok(Self::from_inner(inner, GainSpec::FromNoise, arm_object));
        }
        if kind == "momentum" {
            let gain = gain.filter(|g| !g.is_none());
            if gain.is_some() {
                return Err(chen_only("gain", "its p is c M(q) θ̇, so pass c").into());
            }
            if let Some(m) = method {
                return Err(chen_only(
                    "method",
                    &format!("method = {m:?}, but its one update is exact for every dt"),
                )
                .into());
            }
            if certified_dtheta2_max.is_some() {
                return Err(chen_only(
                    "certified_dtheta2_max",
                    "its error decays as e^(−ct) at every velocity",
                )
                .into());
            }
            let c = c.unwrap_or(GainSpec::Scale(PAPER_GAIN));
            let inner = AnyObserver::momentum(arm, &c, &common)?;
            return Ok(Self::from_inner(inner, c, arm_object));
        }
        let m = self::method(method.unwrap_or("foh"))?;
        let spec = match (c, gain.filter(|g| !g.is_none())) {
            (Some(_), Some(_)) => {
                return Err(parameter(
                    "gain",
                    "pass either c or gain, not both: gain is the whole matrix Y".to_owned(),
                )
                .into());
            }
            (None, Some(y)) => GainSpec::Matrix(with_arm!(&arm, _a, N => {
                let y = rows::<N>(y, "gain")?;
                let a = y.as_array();
                if a.shape()[0] != N {
                    return Err(input(
                        "gain",
                        format!("gain must be a ({N}, {N}) matrix, got {} rows", a.shape()[0]),
                    )
                    .into());
                }
                a.iter().copied().collect::<Vec<f64>>()
            })),
            (c, None) => c.unwrap_or(GainSpec::Scale(PAPER_GAIN)),
        };
        let settings = ChenSettings {
            gain: &spec,
            method: m,
            certified_dtheta2_max,
            common,
        };
        let inner = AnyObserver::chen(arm, &settings)?;
        Ok(Self::from_inner(inner, spec, arm_object))
    }

    /// Observer.auto(arm, dt, noise=None, *, log=None, **guard) -> Observer
    ///
    /// The observer and gains ndo picks (ndo.auto, docs/observers.md). With
    /// log = (theta, dtheta, u) (or with periods as a fourth part) it
    /// measures the velocity noise and tunes every observer on the log;
    /// without one, the Kalman filter told the velocity noise `noise`. The
    /// guard arguments (dtheta_max, u_max, on_fault, ...) pass through.
    #[staticmethod]
    #[pyo3(signature = (arm, dt, noise=None, *, log=None, **guard))]
    fn auto<'py>(
        py: Python<'py>,
        arm: &Bound<'py, PyAny>,
        dt: f64,
        noise: Option<&Bound<'py, PyAny>>,
        log: Option<&Bound<'py, PyAny>>,
        guard: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let kwargs = match guard {
            Some(g) => g.copy()?,
            None => PyDict::new(py),
        };
        kwargs.set_item("log", log)?;
        py.import("ndo.auto")?
            .getattr("observer")?
            .call((arm, dt, noise), Some(&kwargs))
    }

    /// What the observer has seen so far (a Health record).
    #[getter]
    fn health(&self) -> PyResult<PyHealth> {
        Ok(PyHealth::from(
            with_observer!(&*self.lock()?, o, N => o.health()),
        ))
    }

    /// Starts a new health record.
    fn reset_health(&self) -> PyResult<()> {
        with_observer!(&mut *self.lock()?, o, N => o.reset_health());
        Ok(())
    }

    /// How the guard treats a rejected sample: "raise" or "hold".
    #[getter]
    fn on_fault(&self) -> PyResult<&'static str> {
        Ok(with_observer!(&*self.lock()?, o, N => o.guard().policy.name()))
    }

    /// The number of joints.
    #[getter]
    fn dof(&self) -> usize {
        self.dof
    }

    fn __copy__(&self, py: Python<'_>) -> PyResult<Self> {
        Ok(Self::from_inner(
            self.snapshot()?,
            self.gain.clone(),
            self.arm.clone_ref(py),
        ))
    }

    fn __deepcopy__(&self, py: Python<'_>, _memo: &Bound<'_, PyAny>) -> PyResult<Self> {
        self.__copy__(py)
    }

    /// Pickles as (constructor, its arguments, the state).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let this = slf.get();
        let inner = this.snapshot()?;
        let kwargs = PyDict::new(py);
        kwargs.set_item("observer", inner.kind())?;
        let method = with_design!(&inner, Chen, o, N => Some(o.method().name()), None);
        let (args, pickled): (Bound<'py, PyTuple>, ObserverPickle) = with_observer!(&inner, o, N => {
            let g = o.guard();
            let list = |v: Option<SVector<f64, N>>| v.map(|v| v.as_slice().to_vec());
            kwargs.set_item("dtheta_max", list(g.dtheta_max))?;
            kwargs.set_item("u_max", list(g.u_max))?;
            kwargs.set_item("dt_ratio_max", g.dt_ratio_max)?;
            if let Some(v) = g.certified_dtheta_max {
                kwargs.set_item("certified_dtheta2_max", v[N - 1])?;
            }
            kwargs.set_item("saturation", list(g.saturation))?;
            kwargs.set_item("on_fault", g.policy.name())?;
            let c = match &this.gain {
                GainSpec::Scale(c) => c.into_pyobject(py)?.into_any(),
                GainSpec::PerJoint(c) => c.clone().into_pyobject(py)?.into_any(),
                GainSpec::Matrix(y) => {
                    let rows: Vec<Vec<f64>> = y.chunks(N).map(<[f64]>::to_vec).collect();
                    kwargs.set_item("gain", rows)?;
                    py.None().into_bound(py)
                }
                GainSpec::FromNoise => py.None().into_bound(py),
            };
            let args = PyTuple::new(
                py,
                [
                    this.arm.bind(py).clone(),
                    c,
                    o.sample_time().into_pyobject(py)?.into_any(),
                    method.into_pyobject(py)?.into_any(),
                    o.initial_estimate().as_slice().to_vec().into_pyobject(py)?.into_any(),
                ],
            )?;
            let state = o.state();
            let h = o.health();
            let pickled: ObserverPickle = (
                state.estimate().as_slice().to_vec(),
                state
                    .last_sample()
                    .map(|(th, w)| (th.as_slice().to_vec(), w.as_slice().to_vec())),
                (
                    h.accepted,
                    h.rejected,
                    h.held,
                    h.uncertified,
                    h.saturated,
                    h.max_lambda_h,
                ),
                state.input().map(|u| u.as_slice().to_vec()),
                None,
            );
            (args, pickled)
        });
        if let Some(k) = inner.kalman_view() {
            kwargs.set_item("velocity_noise", k.velocity_noise)?;
            kwargs.set_item("disturbance_rate", k.disturbance_rate)?;
            kwargs.set_item("disturbance", k.model.name())?;
            kwargs.set_item("reference", k.reference)?;
            kwargs.set_item("per_configuration", k.per_configuration)?;
            kwargs.set_item("position_noise", k.position_noise)?;
        }
        let filter = with_observer!(&inner, o, N => o.filter_parts());
        let (e, last, h, u, _) = pickled;
        let pickled: ObserverPickle = (e, last, h, u, filter);
        let rebuild = py.import("ndo._ndo")?.getattr("_rebuild")?;
        PyTuple::new(
            py,
            [
                rebuild.into_any(),
                (slf.get_type(), args, kwargs).into_pyobject(py)?.into_any(),
                pickled.into_pyobject(py)?.into_any(),
            ],
        )
    }

    /// Restores a pickled state after checking every part of it: the
    /// estimate, the last sample and the input must be finite and within the
    /// observer's range, and the counters consistent. Nothing changes if a
    /// part is refused.
    fn __setstate__(&self, state: &Bound<'_, PyTuple>) -> NdoResult<()> {
        // A pickle from before the Kalman filter has four parts.
        let (e, last, h, carried, filter): ObserverPickle = if state.len() == 4 {
            let (e, last, h, carried) = state.extract()?;
            (e, last, h, carried, None)
        } else {
            state.extract()?
        };
        let health = Health {
            accepted: h.0,
            rejected: h.1,
            held: h.2,
            uncertified: h.3,
            saturated: h.4,
            max_lambda_h: h.5,
            last_fault: None,
        };
        health.validate()?;
        let mut guard = self.lock()?;
        with_observer!(&mut *guard, o, N => {
            let v = |name: &str, x: &[f64]| -> PyResult<SVector<f64, N>> {
                if x.len() != N {
                    return Err(input(
                        name,
                        format!("{name} has {} values; the observer has {N} joints", x.len()),
                    ));
                }
                Ok(SVector::from_column_slice(x))
            };
            let estimate = v("estimate", &e)?;
            let last = match &last {
                Some((th, w)) => Some((v("theta", th)?, v("dtheta", w)?)),
                None => None,
            };
            let carried = match &carried {
                Some(u) => Some(v("input", u)?),
                None => None,
            };
            let parts = StateParts {
                estimate,
                last,
                input: carried,
                filter: filter.clone(),
            };
            let restored = o.state_from(parts)?;
            o.set_health(health)?;
            o.restore(restored);
        });
        Ok(())
    }

    /// step(theta, dtheta, u) -> tuple of N floats
    ///
    /// One step at the nominal sample time: d̂_k = step(θ_k, θ̇_k, u_{k−1}).
    /// theta (rad) and dtheta (rad/s) are sampled at t_k; u is the input
    /// that acted during the period that just ended, [t_{k−1}, t_k). Returns
    /// the estimate d̂_k as a tuple, usable at once to compute u_k (the
    /// feed-forward of Fig. 7: u_k = control − d̂_k). The first step only
    /// records the sample and returns the initial estimate.
    ///
    /// A rejected sample (non-finite, beyond a guard limit, or too large)
    /// raises InputError naming the argument, joint and value, and leaves the
    /// observer unchanged; with on_fault="hold" it returns the held estimate.
    fn step<'py>(
        &self,
        py: Python<'py>,
        theta: &Bound<'py, PyAny>,
        dtheta: &Bound<'py, PyAny>,
        u: &Bound<'py, PyAny>,
    ) -> NdoResult<Bound<'py, PyTuple>> {
        self.step_with(py, theta, dtheta, u, None)
    }

    /// step_dt(theta, dtheta, u, dt) -> tuple of N floats
    ///
    /// One step over a period of dt seconds (irregular sampling), otherwise
    /// as step(). dt must be finite and > 0 (and within dt_ratio_max of the
    /// nominal dt, if set).
    fn step_dt<'py>(
        &self,
        py: Python<'py>,
        theta: &Bound<'py, PyAny>,
        dtheta: &Bound<'py, PyAny>,
        u: &Bound<'py, PyAny>,
        dt: f64,
    ) -> NdoResult<Bound<'py, PyTuple>> {
        self.step_with(py, theta, dtheta, u, Some(dt))
    }

    /// The current estimate d̂, shape (N,), N·m (the input's units).
    #[getter]
    fn estimate<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(with_observer!(&*self.lock()?, o, N => array1(py, &o.estimate())))
    }

    /// reset(d0=None)
    ///
    /// Forgets the past: the next step starts over from d0, or from the
    /// initial estimate given at construction. The health record is kept.
    #[pyo3(signature = (d0=None))]
    fn reset(&self, d0: Option<&Bound<'_, PyAny>>) -> NdoResult<()> {
        let d0 = d0.filter(|o| !o.is_none());
        with_observer!(&mut *self.lock()?, o, N => match d0 {
            None => o.reset(),
            Some(d) => o.reset_to(vector::<N>(d, "d0")?)?,
        });
        Ok(())
    }

    /// run(theta, dtheta, u, dt=None, u0=None) -> numpy.ndarray
    ///
    /// Runs the observer over a time-first log and returns d̂ as a (T, N)
    /// array, one row per input row.
    ///
    /// theta (rad), dtheta (rad/s) and u are (T, N) arrays (or anything that
    /// converts: lists, float32, either byte order). Row k holds θ_k and θ̇_k
    /// sampled at t_k and the input u_k applied from t_k to t_{k+1}, so row k
    /// of the result is step(theta[k], dtheta[k], u[k−1]): the result is
    /// bit-identical to that loop of step() calls.
    ///
    /// dt: optional (T,) periods, s: dt[k] = t_k − t_{k−1}, the period since
    /// the previous sample; dt[0] is the period since the observer's last
    /// sample (the last row of the previous chunk) and is not used when the
    /// observer has none (fresh, reset, or after a held row). Without dt every
    /// row uses the nominal dt.
    /// u0: the input applied before row 0. By default the observer uses the
    /// input it carries from its previous run() (that run's last u), so a log
    /// processed in chunks equals the log processed whole, bit for bit; a
    /// fresh observer needs none. After a step() (which is given the input
    /// before its sample, not after) u0 is required: InputError otherwise.
    ///
    /// Continues from the current state (reset() for a fresh start) and
    /// releases the GIL while it runs. A rejected row raises InputError with
    /// .row set, and the observer is restored to where it was before the
    /// call; with on_fault="hold" bad rows are held instead. A result too
    /// large for memory raises MemoryError.
    #[pyo3(signature = (theta, dtheta, u, dt=None, u0=None))]
    fn run<'py>(
        &self,
        py: Python<'py>,
        theta: &Bound<'py, PyAny>,
        dtheta: &Bound<'py, PyAny>,
        u: &Bound<'py, PyAny>,
        dt: Option<&Bound<'py, PyAny>>,
        u0: Option<&Bound<'py, PyAny>>,
    ) -> NdoResult<Bound<'py, PyArray2<f64>>> {
        let mut guard = self.lock()?;
        with_observer!(&mut *guard, o, N => {
            let u_before = optional_vector::<N>(u0, "u0")?;
            let theta = rows::<N>(theta, "theta")?;
            let dtheta = rows::<N>(dtheta, "dtheta")?;
            let u = rows::<N>(u, "u")?;
            let n = theta.shape()[0];
            for (arr, name) in [(&dtheta, "dtheta"), (&u, "u")] {
                let m = arr.shape()[0];
                if m != n {
                    return Err(input(name, format!("{name} has {m} rows but theta has {n}")).into());
                }
            }
            let dt = match dt.filter(|o| !o.is_none()) {
                None => None,
                Some(obj) => Some(column(obj, "dt", n)?),
            };
            let mut out = reserve_rows::<N>(n, "Observer.run")?;
            let (th, w, uu) = (theta.as_array(), dtheta.as_array(), u.as_array());
            let dts = dt.as_ref().map(|a| a.as_array());
            let row = |k: usize| LogRow {
                theta: SVector::<f64, N>::from_fn(|i, _| th[(k, i)]),
                dtheta: SVector::<f64, N>::from_fn(|i, _| w[(k, i)]),
                u: SVector::<f64, N>::from_fn(|i, _| uu[(k, i)]),
                dt: dts.as_ref().map(|d| d[k]),
            };
            py.detach(|| o.run_log(n, u_before, row, |_, d| out.extend_from_slice(d.as_slice())))?;
            Ok(rows_array::<N>(py, out)?)
        })
    }

    /// certificate(dtheta2_max) -> Certificate
    ///
    /// The paper's guarantee (eqs. 17, 23–29) for this observer's gain while
    /// |θ̇2| ≤ dtheta2_max (rad/s); as ndo.certificate(arm, c, dtheta2_max).
    fn certificate(&self, dtheta2_max: f64) -> NdoResult<crate::certificate::PyCertificate> {
        let inner = self.snapshot()?;
        if inner.kind() != "chen" {
            return Err(chen_only(
                "certificate",
                "its error decays as e^(−ct) at every velocity, with nothing to certify",
            )
            .into());
        }
        match (inner.arm(), &self.gain) {
            (crate::dispatch::AnyArm::TwoLink(a), GainSpec::Scale(c)) => {
                Ok(ndo_core::Certificate::new(&a, *c, dtheta2_max)?.into())
            }
            #[allow(unreachable_patterns)]
            _ => Err(parameter(
                "gain",
                "the paper's certificate is for a two-link arm with the paper's gain shape"
                    .to_owned(),
            )
            .into()),
        }
    }

    /// The gain c: one number, a tuple of one per joint, or None when the
    /// observer was given a whole matrix Y, and for the Kalman filter.
    #[getter]
    fn c<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Ok(match &self.gain {
            GainSpec::Scale(c) => c.into_pyobject(py)?.into_any(),
            GainSpec::PerJoint(c) => PyTuple::new(py, c)?.into_any(),
            GainSpec::Matrix(_) | GainSpec::FromNoise => py.None().into_bound(py),
        })
    }

    /// The gain matrix Y, shape (N, N) (Chen's observer only: the momentum
    /// observer's p = c M(q) θ̇ has no constant Y).
    #[getter]
    fn gain<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let inner = self.lock()?;
        if inner.kind() == "kalman" {
            return Err(not_kalman(
                "gain",
                "its gains come from velocity_noise and disturbance_rate",
            ));
        }
        with_design!(&*inner, Chen, o, N => Ok(matrix(py, o.gain().matrix())), Err(chen_only(
            "gain",
            "its p is c M(q) θ̇, so L = c·I (see .c)",
        )))
    }

    /// The Kalman filter's velocity noise σ_v per joint, rad/s (None for
    /// the other observers).
    #[getter]
    fn velocity_noise<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyTuple>>> {
        match self.lock()?.kalman_view() {
            Some(k) => Ok(Some(PyTuple::new(py, k.velocity_noise)?)),
            None => Ok(None),
        }
    }

    /// The Kalman filter's disturbance rate σ_w per joint (N·m/√s for the
    /// random walk, N·m/s/√s for the integrated one; None for the other
    /// observers).
    #[getter]
    fn disturbance_rate<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyTuple>>> {
        match self.lock()?.kalman_view() {
            Some(k) => Ok(Some(PyTuple::new(py, k.disturbance_rate)?)),
            None => Ok(None),
        }
    }

    /// The Kalman filter's model of d: "random_walk" or
    /// "integrated_random_walk" (None for the other observers).
    #[getter]
    fn disturbance(&self) -> PyResult<Option<&'static str>> {
        Ok(self.lock()?.kalman_view().map(|k| k.model.name()))
    }

    /// The configuration at which the Kalman filter takes its measurement
    /// noise M R M (its starting covariance, with per_configuration), rad
    /// (None for the other observers).
    #[getter]
    fn reference<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyTuple>>> {
        match self.lock()?.kalman_view() {
            Some(k) => Ok(Some(PyTuple::new(py, k.reference)?)),
            None => Ok(None),
        }
    }

    /// Whether the Kalman filter takes its measurement noise at every
    /// sample's configuration (None for the other observers).
    #[getter]
    fn per_configuration(&self) -> PyResult<Option<bool>> {
        Ok(self.lock()?.kalman_view().map(|k| k.per_configuration))
    }

    /// The Kalman filter's joint-angle noise σ_q per joint, rad, when it
    /// measures θ as well as θ̇ (None otherwise).
    #[getter]
    fn position_noise<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyTuple>>> {
        match self.lock()?.kalman_view().and_then(|k| k.position_noise) {
            Some(q) => Ok(Some(PyTuple::new(py, q)?)),
            None => Ok(None),
        }
    }

    /// Which observer this is: "chen", "momentum" or "kalman".
    #[getter]
    fn observer(&self) -> PyResult<&'static str> {
        Ok(self.lock()?.kind())
    }

    /// The nominal sample time, s.
    #[getter]
    fn dt(&self) -> PyResult<f64> {
        Ok(with_observer!(&*self.lock()?, o, N => o.sample_time()))
    }

    /// The discretization: "foh", "zoh", "rk4" or "euler" for Chen's
    /// observer, "exact" for the momentum observer (its only form).
    #[getter]
    fn method(&self) -> PyResult<&'static str> {
        Ok(self.lock()?.method_name())
    }

    /// The arm model.
    #[getter]
    fn arm<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        self.arm.bind(py).clone()
    }

    /// The method's largest stable sample time at this gain, s; None for foh
    /// and zoh and for the momentum observer, which are stable for every dt.
    #[getter]
    fn max_stable_dt(&self) -> PyResult<Option<f64>> {
        Ok(with_design!(&*self.lock()?, Chen, o, N => o.max_stable_sample_time(), None))
    }

    /// Largest |λ(L(θ))| over the arm's configurations, 1/s: the observer's
    /// fastest mode. λ·dt says how hard the sample time pushes the
    /// discretization (about 4 at the paper's c = 50 and 1 kHz).
    #[getter]
    fn max_error_gain_eigenvalue(&self) -> PyResult<f64> {
        Ok(with_observer!(&*self.lock()?, o, N => o.max_error_gain_eigenvalue()))
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let inner = self.snapshot()?;
        let arm = self.arm.bind(py).repr()?.to_string();
        let gain = match &self.gain {
            GainSpec::Scale(c) => format!("c={}", py_repr(py, *c)),
            GainSpec::PerJoint(c) => {
                let each: Vec<String> = c.iter().map(|x| py_repr(py, *x)).collect();
                format!("c=({})", each.join(", "))
            }
            GainSpec::Matrix(_) => "gain=...".to_owned(),
            GainSpec::FromNoise => String::new(),
        };
        let dt = with_observer!(&inner, o, N => py_repr(py, o.sample_time()));
        if let Some(k) = inner.kalman_view() {
            let tuple = |v: &[f64]| {
                let each: Vec<String> = v.iter().map(|x| py_repr(py, *x)).collect();
                format!("({})", each.join(", "))
            };
            let tracking = match (&k.position_noise, k.per_configuration) {
                (Some(q), _) => format!(", position_noise={}", tuple(q)),
                (None, true) => ", per_configuration=True".to_owned(),
                (None, false) => String::new(),
            };
            return Ok(format!(
                "Observer(arm={arm}, dt={dt}, observer='kalman', velocity_noise={}, \
                 disturbance_rate={}, disturbance={}{tracking})",
                tuple(&k.velocity_noise),
                tuple(&k.disturbance_rate),
                py_repr(py, k.model.name()),
            ));
        }
        Ok(with_design!(
            &inner,
            Chen,
            o,
            N => format!(
                "Observer(arm={arm}, {gain}, dt={dt}, method={})",
                py_repr(py, o.method().name())
            ),
            format!("Observer(arm={arm}, {gain}, dt={dt}, observer='momentum')")
        ))
    }
}

impl PyObserver {
    /// The scalar c, if the observer has one.
    pub fn scalar_c(&self) -> Option<f64> {
        match self.gain {
            GainSpec::Scale(c) => Some(c),
            _ => None,
        }
    }

    fn step_with<'py>(
        &self,
        py: Python<'py>,
        theta: &Bound<'py, PyAny>,
        dtheta: &Bound<'py, PyAny>,
        u: &Bound<'py, PyAny>,
        dt: Option<f64>,
    ) -> NdoResult<Bound<'py, PyTuple>> {
        // The conversions run under the lock: a value's __float__ that calls
        // back into this observer, or another thread meanwhile, gets
        // ConcurrentUseError instead of a half-made step.
        with_observer!(&mut *self.lock()?, o, N => {
            let th = vector::<N>(theta, "theta")?;
            let w = vector::<N>(dtheta, "dtheta")?;
            let u = vector::<N>(u, "u")?;
            let d = match dt {
                None => o.step(th, w, u)?,
                Some(h) => o.step_dt(th, w, u, h)?,
            };
            Ok(float_tuple(py, &d)?)
        })
    }
}

/// What every observer takes besides its gain: the sample time, the
/// initial estimate and the guard.
pub struct ObserverSettings<'a, 'py> {
    pub dt: f64,
    pub d0: Option<&'a Bound<'py, PyAny>>,
    pub dtheta_max: Option<&'a Bound<'py, PyAny>>,
    pub u_max: Option<&'a Bound<'py, PyAny>>,
    pub dt_ratio_max: Option<f64>,
    pub saturation: Option<&'a Bound<'py, PyAny>>,
    pub policy: FaultPolicy,
}

impl ObserverSettings<'_, '_> {
    /// No initial estimate, no guard limits, faults raised.
    pub fn plain(dt: f64) -> Self {
        Self {
            dt,
            d0: None,
            dtheta_max: None,
            u_max: None,
            dt_ratio_max: None,
            saturation: None,
            policy: FaultPolicy::default(),
        }
    }

    /// The guard, with Chen's two-link certificate bound if given.
    fn guard<const N: usize>(
        &self,
        certified_dtheta2_max: Option<f64>,
    ) -> NdoResult<Guard<f64, N>> {
        Ok(Guard {
            dtheta_max: optional_vector::<N>(self.dtheta_max, "dtheta_max")?,
            u_max: optional_vector::<N>(self.u_max, "u_max")?,
            dt_ratio_max: self.dt_ratio_max,
            certified_dtheta_max: certified_dtheta2_max.map(|w| {
                let mut v = SVector::<f64, N>::repeat(f64::INFINITY);
                v[N - 1] = w;
                v
            }),
            saturation: optional_vector::<N>(self.saturation, "saturation")?,
            policy: self.policy,
        })
    }

    fn initial_estimate<const N: usize>(&self) -> NdoResult<SVector<f64, N>> {
        Ok(optional_vector::<N>(self.d0, "d0")?.unwrap_or_else(SVector::zeros))
    }

    /// The momentum observer on `arm` at rate `c` (one, or one per joint).
    pub fn momentum<A: ndo_core::Arm<f64, N>, const N: usize>(
        &self,
        arm: A,
        c: &GainSpec,
    ) -> NdoResult<MomentumObserver<f64, A, N>> {
        let guard = self.guard::<N>(None)?;
        let observer = match c {
            GainSpec::Scale(c) => MomentumObserver::momentum(arm, *c, self.dt)?,
            GainSpec::PerJoint(c) => {
                MomentumObserver::momentum_per_joint(arm, SVector::from_column_slice(c), self.dt)?
            }
            GainSpec::Matrix(_) => {
                return Err(chen_only("gain", "its p is c M(q) θ̇, so pass c").into());
            }
            GainSpec::FromNoise => {
                return Err(
                    parameter("c", "the momentum observer needs a rate c".to_owned()).into(),
                );
            }
        };
        Ok(observer
            .with_initial_estimate(self.initial_estimate::<N>()?)?
            .with_guard(guard)?)
    }
}

/// What the Kalman filter takes: its noise, its model of d, and the
/// configuration at which the measurement noise is taken (the arm's
/// reference configuration by default).
pub struct KalmanSettings<'a, 'py> {
    pub velocity_noise: &'a Bound<'py, PyAny>,
    pub disturbance_rate: &'a Bound<'py, PyAny>,
    pub model: DisturbanceModel,
    pub reference: Option<&'a Bound<'py, PyAny>>,
    /// The measurement noise at every sample's configuration (the
    /// time-varying filter) instead of at the reference.
    pub per_configuration: bool,
    /// σ_q, rad: the filter then measures θ as well as θ̇.
    pub position_noise: Option<&'a Bound<'py, PyAny>>,
}

/// A value or one per joint, as an N-vector, or InputError naming `name`.
fn per_joint<const N: usize>(v: &Bound<'_, PyAny>, name: &str) -> PyResult<SVector<f64, N>> {
    match v.extract::<f64>() {
        Ok(x) => Ok(SVector::repeat(x)),
        Err(_) => vector::<N>(v, name),
    }
}

impl KalmanSettings<'_, '_> {
    /// The noise and the reference configuration for an N-joint `arm`.
    fn parts<A: ndo_core::Arm<f64, N>, const N: usize>(
        &self,
        arm: &A,
    ) -> NdoResult<(KalmanNoise<f64, N>, SVector<f64, N>)> {
        let noise = KalmanNoise {
            velocity_noise: per_joint::<N>(self.velocity_noise, "velocity_noise")?,
            disturbance_rate: per_joint::<N>(self.disturbance_rate, "disturbance_rate")?,
            model: self.model,
        };
        let reference = match self.reference {
            Some(q) => vector::<N>(q, "reference")?,
            None => arm.reference_configuration(),
        };
        Ok((noise, reference))
    }
}

impl ObserverSettings<'_, '_> {
    /// The Kalman filter on `arm` with `kalman` (its fixed-gain form).
    pub fn kalman<A: ndo_core::Arm<f64, N>, const N: usize>(
        &self,
        arm: A,
        kalman: &KalmanSettings<'_, '_>,
    ) -> NdoResult<KalmanObserver<f64, A, N>> {
        let guard = self.guard::<N>(None)?;
        let (noise, reference) = kalman.parts(&arm)?;
        Ok(KalmanObserver::kalman(arm, noise, reference, self.dt)?
            .with_initial_estimate(self.initial_estimate::<N>()?)?
            .with_guard(guard)?)
    }

    /// The Kalman filter per configuration on `arm` with `kalman`, its
    /// covariance `C` that of `kalman`'s model.
    pub fn tracking_kalman<A, C, const N: usize>(
        &self,
        arm: A,
        kalman: &KalmanSettings<'_, '_>,
    ) -> NdoResult<ndo_core::Observer<f64, TrackingKalman<f64, A, N, C>, N>>
    where
        A: ndo_core::Arm<f64, N>,
        C: TrackedCovariance<f64, N>,
    {
        let guard = self.guard::<N>(None)?;
        let (noise, reference) = kalman.parts(&arm)?;
        Ok(
            ndo_core::Observer::tracking_kalman(arm, noise, reference, self.dt)?
                .with_initial_estimate(self.initial_estimate::<N>()?)?
                .with_guard(guard)?,
        )
    }

    /// The Kalman filter measuring θ too on `arm` with `kalman`.
    pub fn position_kalman<A: ndo_core::Arm<f64, N>, const N: usize>(
        &self,
        arm: A,
        kalman: &KalmanSettings<'_, '_>,
        position_noise: &Bound<'_, PyAny>,
    ) -> NdoResult<PositionKalmanObserver<f64, A, N>> {
        let guard = self.guard::<N>(None)?;
        let (noise, reference) = kalman.parts(&arm)?;
        let position_noise = per_joint::<N>(position_noise, "position_noise")?;
        Ok(
            PositionKalmanObserver::position_kalman(
                arm,
                noise,
                position_noise,
                reference,
                self.dt,
            )?
            .with_initial_estimate(self.initial_estimate::<N>()?)?
            .with_guard(guard)?,
        )
    }
}

/// What Chen's observer takes: its gain and method, the two-link
/// certificate's velocity bound, and the rest.
pub struct ChenSettings<'a, 'py> {
    pub gain: &'a GainSpec,
    pub method: Method,
    pub certified_dtheta2_max: Option<f64>,
    pub common: ObserverSettings<'a, 'py>,
}

impl<'a> ChenSettings<'a, '_> {
    /// The observer with `gain`, `dt` and `method` and nothing else: no
    /// initial estimate, no guard limits, faults raised.
    pub fn plain(gain: &'a GainSpec, dt: f64, method: Method) -> Self {
        Self {
            gain,
            method,
            certified_dtheta2_max: None,
            common: ObserverSettings::plain(dt),
        }
    }

    /// Chen's observer on `arm` with these settings; `two_link` selects the
    /// paper's gain shape for a scalar c.
    pub fn build<A: ndo_core::Arm<f64, N>, const N: usize>(
        &self,
        arm: A,
        two_link: bool,
    ) -> NdoResult<ChenObserver<f64, A, N>> {
        let guard = self.common.guard::<N>(self.certified_dtheta2_max)?;
        if !two_link && self.certified_dtheta2_max.is_some() {
            return Err(parameter(
                "certified_dtheta2_max",
                "certified_dtheta2_max is the paper's bound (17) on the two-link arm's |dtheta2|; \
                 other arms have no such certificate"
                    .to_owned(),
            )
            .into());
        }
        let y = gain_of::<N>(self.gain, two_link)?;
        Ok(ChenObserver::new(arm, y, self.common.dt, self.method)?
            .with_initial_estimate(self.common.initial_estimate::<N>()?)?
            .with_guard(guard)?)
    }
}

/// A pickled state's parts: what every observer carries, and the Kalman
/// filter's own state as pickled (its design parses it).
struct StateParts<const N: usize> {
    estimate: SVector<f64, N>,
    last: Option<(SVector<f64, N>, SVector<f64, N>)>,
    input: Option<SVector<f64, N>>,
    filter: Option<KalmanPickle>,
}

/// `values` as an N-vector, or InputError naming `name`.
fn part<const N: usize>(name: &str, values: &[f64]) -> NdoResult<SVector<f64, N>> {
    if values.len() != N {
        return Err(input(
            name,
            format!(
                "{name} has {} values; the observer has {N} joints",
                values.len()
            ),
        )
        .into());
    }
    Ok(SVector::from_column_slice(values))
}

/// `values` as `count` row-major square blocks of size `side`, or
/// InputError naming the covariance.
fn blocks(values: &[f64], count: usize, side: usize) -> NdoResult<Vec<Vec<f64>>> {
    if values.len() != count * side * side {
        return Err(input(
            "covariance",
            format!(
                "covariance has {} values; the filter has {}",
                values.len(),
                count * side * side
            ),
        )
        .into());
    }
    Ok(values.chunks(side * side).map(<[f64]>::to_vec).collect())
}

/// What the binding reads and rebuilds of each design: its own pickled
/// state, its Kalman settings, and its state from pickled parts.
trait DesignParts<const N: usize>: Sized {
    type State;
    /// The filter's own state as pickled (None for the observers without).
    fn filter_parts(&self) -> Option<KalmanPickle> {
        None
    }
    /// The Kalman filter's settings as Python sees them, if it is one.
    fn kalman_view(&self) -> Option<KalmanView> {
        None
    }
    fn state_from(&self, parts: StateParts<N>) -> NdoResult<Self::State>;
}

/// Row-major per joint: the covariance blocks as pickled.
fn flat_blocks<const R: usize>(blocks: &[SMatrix<f64, R, R>]) -> Vec<f64> {
    blocks
        .iter()
        .flat_map(|m| m.transpose().as_slice().to_vec())
        .collect()
}

/// Refuses Kalman parts for a design that has none.
fn no_filter<const N: usize>(parts: &StateParts<N>) -> NdoResult<()> {
    match parts.filter {
        None => Ok(()),
        Some(_) => Err(input(
            "state",
            "the pickled state holds a Kalman filter's state, but this observer is not one"
                .to_owned(),
        )
        .into()),
    }
}

/// The Kalman filter's pickled state, or InputError if there is none.
fn filter_of<const N: usize>(parts: &StateParts<N>) -> NdoResult<&KalmanPickle> {
    parts.filter.as_ref().ok_or_else(|| {
        input(
            "state",
            "the pickled state lacks the Kalman filter's own state".to_owned(),
        )
        .into()
    })
}

impl<A: ndo_core::Arm<f64, N>, const N: usize> DesignParts<N> for ChenObserver<f64, A, N> {
    type State = ndo_core::ObserverState<ndo_core::ChenState<f64, N>, f64, N>;
    fn state_from(&self, parts: StateParts<N>) -> NdoResult<Self::State> {
        no_filter(&parts)?;
        Ok(self.state_from_parts(parts.estimate, parts.last, parts.input)?)
    }
}

impl<A: ndo_core::Arm<f64, N>, const N: usize> DesignParts<N> for MomentumObserver<f64, A, N> {
    type State = ndo_core::ObserverState<ndo_core::MomentumState<f64, N>, f64, N>;
    fn state_from(&self, parts: StateParts<N>) -> NdoResult<Self::State> {
        no_filter(&parts)?;
        Ok(self.state_from_parts(parts.estimate, parts.last, parts.input)?)
    }
}

impl<A: ndo_core::Arm<f64, N>, const N: usize> DesignParts<N> for KalmanObserver<f64, A, N> {
    type State = ndo_core::ObserverState<ndo_core::KalmanState<f64, N>, f64, N>;
    fn filter_parts(&self) -> Option<KalmanPickle> {
        let state = self.state();
        let f = state.design();
        Some((
            f.momentum().as_slice().to_vec(),
            f.rate().as_slice().to_vec(),
            f.covariance().map(|c| flat_blocks(c)),
        ))
    }
    fn kalman_view(&self) -> Option<KalmanView> {
        let k = self.design();
        Some(view_of::<N>(
            k.noise(),
            k.reference().as_slice(),
            false,
            None,
        ))
    }
    fn state_from(&self, parts: StateParts<N>) -> NdoResult<Self::State> {
        let (momentum, rate, covariance) = filter_of(&parts)?;
        let covariance = match covariance {
            None => None,
            Some(c) => {
                let b = blocks(c, N, 3)?;
                Some(core::array::from_fn(|i| Matrix3::from_row_slice(&b[i])))
            }
        };
        Ok(self.state_from_parts(
            parts.estimate,
            parts.last,
            parts.input,
            (part::<N>("momentum", momentum)?, part::<N>("rate", rate)?),
            covariance,
        )?)
    }
}

/// A Kalman filter per configuration's pickled state, parsed: P̂, the rate
/// as pickled, and the `B` covariance blocks.
type TrackingParts<'a, const N: usize, const B: usize> =
    (SVector<f64, N>, &'a [f64], [SMatrix<f64, N, N>; B]);

/// The pickled state of a Kalman filter per configuration, parsed.
fn tracking_parts<const N: usize, const B: usize>(
    parts: &StateParts<N>,
) -> NdoResult<TrackingParts<'_, N, B>> {
    let (momentum, rate, covariance) = filter_of(parts)?;
    let Some(c) = covariance else {
        return Err(input(
            "covariance",
            "the filter per configuration needs its covariance".to_owned(),
        )
        .into());
    };
    let b = blocks(c, B, N)?;
    let covariance = core::array::from_fn(|i| SMatrix::from_row_slice(&b[i]));
    Ok((part::<N>("momentum", momentum)?, rate, covariance))
}

impl<A: ndo_core::Arm<f64, N>, const N: usize> DesignParts<N>
    for TrackingKalmanObserver<f64, A, N>
{
    type State = ndo_core::ObserverState<ndo_core::TrackingKalmanState<f64, N>, f64, N>;
    fn filter_parts(&self) -> Option<KalmanPickle> {
        let state = self.state();
        let f = state.design();
        Some((
            f.momentum().as_slice().to_vec(),
            Vec::new(),
            Some(flat_blocks(f.covariance())),
        ))
    }
    fn kalman_view(&self) -> Option<KalmanView> {
        let k = self.design();
        Some(view_of::<N>(
            k.noise(),
            k.reference().as_slice(),
            true,
            None,
        ))
    }
    fn state_from(&self, parts: StateParts<N>) -> NdoResult<Self::State> {
        let (momentum, _, covariance) = tracking_parts::<N, 3>(&parts)?;
        Ok(self.state_from_parts(
            parts.estimate,
            parts.last,
            parts.input,
            (momentum, ()),
            covariance,
        )?)
    }
}

impl<A: ndo_core::Arm<f64, N>, const N: usize> DesignParts<N>
    for IntegratedTrackingKalmanObserver<f64, A, N>
{
    type State = ndo_core::ObserverState<ndo_core::IntegratedTrackingKalmanState<f64, N>, f64, N>;
    fn filter_parts(&self) -> Option<KalmanPickle> {
        let state = self.state();
        let f = state.design();
        Some((
            f.momentum().as_slice().to_vec(),
            f.rate().as_slice().to_vec(),
            Some(flat_blocks(f.covariance())),
        ))
    }
    fn kalman_view(&self) -> Option<KalmanView> {
        let k = self.design();
        Some(view_of::<N>(
            k.noise(),
            k.reference().as_slice(),
            true,
            None,
        ))
    }
    fn state_from(&self, parts: StateParts<N>) -> NdoResult<Self::State> {
        let (momentum, rate, covariance) = tracking_parts::<N, 6>(&parts)?;
        Ok(self.state_from_parts(
            parts.estimate,
            parts.last,
            parts.input,
            (momentum, part::<N>("rate", rate)?),
            covariance,
        )?)
    }
}

/// The filter measuring θ pickles [θ̂, θ̇̂] (2N values) where the others put
/// P̂, its jerk where they put ḋ̂, and 16 covariance values a joint.
impl<A: ndo_core::Arm<f64, N>, const N: usize> DesignParts<N>
    for PositionKalmanObserver<f64, A, N>
{
    type State = ndo_core::ObserverState<ndo_core::PositionKalmanState<f64, N>, f64, N>;
    fn filter_parts(&self) -> Option<KalmanPickle> {
        let state = self.state();
        let f = state.design();
        let mut both = f.position().as_slice().to_vec();
        both.extend_from_slice(f.velocity().as_slice());
        Some((
            both,
            f.jerk().as_slice().to_vec(),
            f.covariance().map(|c| flat_blocks(c)),
        ))
    }
    fn kalman_view(&self) -> Option<KalmanView> {
        let k = self.design();
        Some(view_of::<N>(
            k.noise(),
            k.reference().as_slice(),
            false,
            Some(k.position_noise().as_slice()),
        ))
    }
    fn state_from(&self, parts: StateParts<N>) -> NdoResult<Self::State> {
        let (both, jerk, covariance) = filter_of(&parts)?;
        if both.len() != 2 * N {
            return Err(input(
                "position",
                format!(
                    "the pickled theta_hat and dtheta_hat have {} values; the filter has {}",
                    both.len(),
                    2 * N
                ),
            )
            .into());
        }
        let covariance = match covariance {
            None => None,
            Some(c) => {
                let b = blocks(c, N, 4)?;
                Some(core::array::from_fn(|i| Matrix4::from_row_slice(&b[i])))
            }
        };
        Ok(self.state_from_parts(
            parts.estimate,
            parts.last,
            parts.input,
            (
                part::<N>("position", &both[..N])?,
                part::<N>("velocity", &both[N..])?,
                part::<N>("jerk", jerk)?,
            ),
            covariance,
        )?)
    }
}

/// What Python sees of either Kalman filter's settings.
pub struct KalmanView {
    pub velocity_noise: Vec<f64>,
    pub disturbance_rate: Vec<f64>,
    pub model: DisturbanceModel,
    pub reference: Vec<f64>,
    pub per_configuration: bool,
    /// σ_q, rad, for the filter that measures θ too.
    pub position_noise: Option<Vec<f64>>,
}

impl AnyObserver {
    /// The Kalman filter's settings, if it is one.
    pub fn kalman_view(&self) -> Option<KalmanView> {
        with_observer!(self, o, N => o.kalman_view())
    }
}

/// The settings of a Kalman filter on N joints as Python sees them.
fn view_of<const N: usize>(
    noise: &KalmanNoise<f64, N>,
    reference: &[f64],
    per_configuration: bool,
    position_noise: Option<&[f64]>,
) -> KalmanView {
    KalmanView {
        velocity_noise: noise.velocity_noise.as_slice().to_vec(),
        disturbance_rate: noise.disturbance_rate.as_slice().to_vec(),
        model: noise.model,
        reference: reference.to_vec(),
        per_configuration,
        position_noise: position_noise.map(<[f64]>::to_vec),
    }
}

/// Unpickling: calls a class (or class method) with its arguments and
/// keywords.
#[pyfunction]
pub fn _rebuild<'py>(
    cls: &Bound<'py, PyAny>,
    args: &Bound<'py, PyTuple>,
    kwargs: &Bound<'py, PyDict>,
) -> PyResult<Bound<'py, PyAny>> {
    cls.call(args, Some(kwargs))
}

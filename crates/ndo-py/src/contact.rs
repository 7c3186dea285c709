//! `ndo.ContactMonitor` and `ndo.ContactEvent`: the core's contact monitor
//! around a copy of any `ndo.Observer`.
//!
//! The core's monitor is generic in the observer and N; Python has one
//! class. The monitor of whichever observer an `Observer` holds is built
//! once, through `with_observer!`, and kept behind the object-safe
//! [`Monitor`] trait, whose one generic implementation converts the
//! arguments for its N: one dynamic call per step, no model logic here.

use std::sync::{Mutex, MutexGuard, TryLockError};

use ndo_core::nalgebra::SVector;
use ndo_core::{
    ContactDetector, ContactEvent, ContactMonitor, DisturbanceObserver, Error, JointFriction,
};
use numpy::{PyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyList, PyTuple};

use crate::convert::{
    column, float_tuple, optional_vector, reserve_rows, rows, rows_array, vector,
};
use crate::dispatch::with_observer;
use crate::errors::{BindingError, NdoResult, in_use, input, parameter};
use crate::observer::PyObserver;

/// One finished (or ongoing) contact, joints 1-based as the CLI prints them.
#[pyclass(name = "ContactEvent", module = "ndo._ndo", frozen, get_all)]
#[derive(Debug, Clone, PartialEq)]
pub struct PyContactEvent {
    /// The first sample over `on` of the run that confirmed the event, s.
    start: f64,
    /// The sample at which the event was confirmed (start + min_on or just
    /// after), s.
    detected: f64,
    /// The first sample of the quiet run that ended it, s (for an ongoing
    /// event, the latest sample).
    end: f64,
    /// The largest |τ_ext| over the event, N·m.
    peak: f64,
    /// The joint of the peak, 1-based.
    peak_joint: usize,
    /// The joints that went over `on`, 1-based, ascending.
    joints: Vec<usize>,
    /// The highest joint over `on`, 1-based: the contact is on that joint's
    /// link or beyond.
    distal_joint: usize,
}

impl From<ContactEvent<f64>> for PyContactEvent {
    fn from(e: ContactEvent<f64>) -> Self {
        Self {
            start: e.start,
            detected: e.detected,
            end: e.end,
            peak: e.peak,
            peak_joint: e.peak_joint + 1,
            joints: (0..64).filter(|&i| e.involves(i)).map(|i| i + 1).collect(),
            distal_joint: e.distal_joint + 1,
        }
    }
}

#[pymethods]
impl PyContactEvent {
    /// end − start, s.
    #[getter]
    fn duration(&self) -> f64 {
        self.end - self.start
    }

    /// detected − start, s: the detection delay.
    #[getter]
    fn delay(&self) -> f64 {
        self.detected - self.start
    }

    fn __eq__(&self, other: &Self) -> bool {
        self == other
    }

    fn __repr__(&self) -> String {
        format!(
            "ContactEvent(start={}, detected={}, end={}, peak={}, peak_joint={}, joints={:?}, \
             distal_joint={})",
            self.start,
            self.detected,
            self.end,
            self.peak,
            self.peak_joint,
            self.joints,
            self.distal_joint
        )
    }
}

/// One step's result, as Python gets it.
type StepResult<'py> = (Bound<'py, PyTuple>, bool, Option<PyContactEvent>);
/// A run's result.
type RunResult<'py> = (Bound<'py, PyArray2<f64>>, Vec<PyContactEvent>);

/// The monitor of any observer, for any N.
trait Monitor: Send {
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        theta: &Bound<'py, PyAny>,
        dtheta: &Bound<'py, PyAny>,
        u: &Bound<'py, PyAny>,
    ) -> NdoResult<StepResult<'py>>;
    #[allow(clippy::too_many_arguments)]
    fn run<'py>(
        &mut self,
        py: Python<'py>,
        t: &Bound<'py, PyAny>,
        theta: &Bound<'py, PyAny>,
        dtheta: &Bound<'py, PyAny>,
        u: &Bound<'py, PyAny>,
        u0: Option<&Bound<'py, PyAny>>,
    ) -> NdoResult<RunResult<'py>>;
    fn events(&self) -> Vec<PyContactEvent>;
    fn ongoing(&self) -> Option<PyContactEvent>;
    fn in_contact(&self) -> bool;
    fn on_off(&self) -> (Vec<f64>, Vec<f64>, f64, f64);
    fn reset(&mut self);
}

/// A core monitor with the events it has reported and the input applied
/// after its last sample when a run told it (as `Observer.run` carries it).
#[derive(Clone)]
struct Held<O, const N: usize> {
    monitor: ContactMonitor<O, f64, N>,
    events: Vec<ContactEvent<f64>>,
    input: Option<SVector<f64, N>>,
}

impl<O, const N: usize> Monitor for Held<O, N>
where
    O: DisturbanceObserver<f64, N> + Clone + Send,
{
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        theta: &Bound<'py, PyAny>,
        dtheta: &Bound<'py, PyAny>,
        u: &Bound<'py, PyAny>,
    ) -> NdoResult<StepResult<'py>> {
        let th = vector::<N>(theta, "theta")?;
        let w = vector::<N>(dtheta, "dtheta")?;
        let u = vector::<N>(u, "u")?;
        let s = self.monitor.step(t, th, w, u)?;
        self.input = None;
        self.events.extend(s.event);
        Ok((
            float_tuple(py, &s.tau_ext)?,
            s.in_contact,
            s.event.map(Into::into),
        ))
    }

    fn run<'py>(
        &mut self,
        py: Python<'py>,
        t: &Bound<'py, PyAny>,
        theta: &Bound<'py, PyAny>,
        dtheta: &Bound<'py, PyAny>,
        u: &Bound<'py, PyAny>,
        u0: Option<&Bound<'py, PyAny>>,
    ) -> NdoResult<RunResult<'py>> {
        let u_given = optional_vector::<N>(u0, "u0")?;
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
        let t = column(t, "t", n)?;
        // As Observer.run: the input before row 0 is u0, or the one carried
        // from the previous run, or none needed by a fresh monitor.
        let fresh = self.monitor.detector().last_time().is_none();
        let u_before = match (u_given, self.input) {
            (Some(u), _) | (None, Some(u)) => u,
            (None, None) if fresh || n == 0 => SVector::zeros(),
            (None, None) => return Err(Error::UnknownInput.into()),
        };
        let mut out = reserve_rows::<N>(n, "ContactMonitor.run")?;
        let (tt, th, w, uu) = (
            t.as_array(),
            theta.as_array(),
            dtheta.as_array(),
            u.as_array(),
        );
        let checkpoint = self.clone();
        let first_event = self.events.len();
        let result = py.detach(|| {
            let mut u_prev = u_before;
            for k in 0..n {
                let theta = SVector::<f64, N>::from_fn(|i, _| th[(k, i)]);
                let dtheta = SVector::<f64, N>::from_fn(|i, _| w[(k, i)]);
                match self.monitor.step(tt[k], theta, dtheta, u_prev) {
                    Ok(s) => {
                        out.extend_from_slice(s.tau_ext.as_slice());
                        self.events.extend(s.event);
                    }
                    Err(error) => return Err((k, error)),
                }
                u_prev = SVector::<f64, N>::from_fn(|i, _| uu[(k, i)]);
                self.input = Some(u_prev);
            }
            Ok(())
        });
        if let Err((row, error)) = result {
            *self = checkpoint;
            return Err(BindingError::Core {
                error,
                row: Some(row),
            });
        }
        let events = self.events[first_event..]
            .iter()
            .map(|&e| e.into())
            .collect();
        Ok((rows_array::<N>(py, out)?, events))
    }

    fn events(&self) -> Vec<PyContactEvent> {
        self.events.iter().map(|&e| e.into()).collect()
    }

    fn ongoing(&self) -> Option<PyContactEvent> {
        self.monitor.ongoing().map(Into::into)
    }

    fn in_contact(&self) -> bool {
        self.monitor.in_contact()
    }

    fn on_off(&self) -> (Vec<f64>, Vec<f64>, f64, f64) {
        let d = self.monitor.detector();
        (
            d.on().as_slice().to_vec(),
            d.off().as_slice().to_vec(),
            d.min_on(),
            d.min_off(),
        )
    }

    fn reset(&mut self) {
        self.monitor.reset();
        self.events.clear();
        self.input = None;
    }
}

/// A per-joint level: one number for every joint, or one per joint.
fn level<const N: usize>(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<SVector<f64, N>> {
    match obj.extract::<f64>() {
        Ok(x) => Ok(SVector::repeat(x)),
        Err(_) => vector::<N>(obj, name),
    }
}

/// The friction law from (coulomb, viscous, offset), or from an object with
/// those attributes (as `ndo.friction_model.JointFriction`).
fn friction<const N: usize>(obj: &Bound<'_, PyAny>) -> NdoResult<JointFriction<f64, N>> {
    const TERMS: [&str; 3] = ["coulomb", "viscous", "offset"];
    let parts: Vec<Bound<'_, PyAny>> = if obj.hasattr("coulomb")? {
        TERMS
            .iter()
            .map(|name| obj.getattr(*name))
            .collect::<PyResult<_>>()?
    } else {
        let items: Vec<Bound<'_, PyAny>> = obj
            .try_iter()
            .and_then(|it| it.collect::<PyResult<_>>())
            .map_err(|_| {
                parameter(
                    "friction",
                    "friction must be None, (coulomb, viscous, offset) or an object with \
                     those attributes"
                        .to_owned(),
                )
            })?;
        if items.len() != 3 {
            return Err(parameter(
                "friction",
                format!(
                    "friction must be (coulomb, viscous, offset), got {} items",
                    items.len()
                ),
            )
            .into());
        }
        items
    };
    let v = |k: usize| level::<N>(&parts[k], TERMS[k]);
    Ok(JointFriction::new(v(0)?, v(1)?, v(2)?)?)
}

/// Contact monitoring on an observer's residual.
///
/// ContactMonitor(observer, on, off=None, *, min_on=0.0, min_off=0.0, friction=None)
///
/// Runs its own copy of `observer` (the Observer given is not advanced),
/// forms the external torque τ_ext = d̂ + F(θ̇) (d = −F: the friction model is
/// subtracted; without one τ_ext = d̂) and detects contacts on it joint by
/// joint, after Haddadin, De Luca and Albu-Schäffer (IEEE T-RO 2017):
/// an event starts when some joint's |τ_ext| stays over `on` for `min_on`
/// seconds and ends when every joint has stayed below `off` for `min_off`
/// seconds. Its start is the first sample over `on` (not the confirmation,
/// which comes min_on later: the detection delay), its end the first quiet
/// sample.
///
/// Arguments:
///   observer: an ndo.Observer (any design and arm).
///   on: the contact level, N·m, one number or one per joint (> 0).
///   off: the release level, 0 < off ≤ on (default on / 2).
///   min_on, min_off: the minimum durations, s (≥ 0). With samples every
///      dt, min_on = (m − 0.5)·dt confirms at the (m + 1)-th sample over on.
///   friction: None, (coulomb, viscous, offset) with one number or one per
///      joint each, or an object with those attributes (such as
///      ndo.friction_model.JointFriction): F(q̇) = coulomb·sign(q̇) +
///      viscous·q̇ + offset.
///
/// A rejected sample raises InputError naming the argument and leaves the
/// monitor unchanged (but for its observer's health record).
#[pyclass(name = "ContactMonitor", module = "ndo._ndo", frozen)]
pub struct PyContactMonitor {
    inner: Mutex<Box<dyn Monitor>>,
    dof: usize,
}

impl PyContactMonitor {
    fn lock(&self) -> PyResult<MutexGuard<'_, Box<dyn Monitor>>> {
        match self.inner.try_lock() {
            Ok(guard) => Ok(guard),
            Err(TryLockError::Poisoned(p)) => Ok(p.into_inner()),
            Err(TryLockError::WouldBlock) => Err(in_use("ContactMonitor")),
        }
    }
}

#[pymethods]
impl PyContactMonitor {
    #[new]
    #[pyo3(signature = (observer, on, off=None, *, min_on=0.0, min_off=0.0, friction=None))]
    fn new(
        observer: PyRef<'_, PyObserver>,
        on: &Bound<'_, PyAny>,
        off: Option<&Bound<'_, PyAny>>,
        min_on: f64,
        min_off: f64,
        friction: Option<&Bound<'_, PyAny>>,
    ) -> NdoResult<Self> {
        let inner = observer.snapshot()?;
        let dof = inner.dof();
        let off = off.filter(|o| !o.is_none());
        let friction_arg = friction.filter(|o| !o.is_none());
        let monitor: Box<dyn Monitor> = with_observer!(inner, o, N => {
            let on = level::<N>(on, "on")?;
            let off = match off {
                Some(x) => level::<N>(x, "off")?,
                None => on / 2.0,
            };
            let detector = ContactDetector::new(on, off, min_on, min_off)?;
            let friction = match friction_arg {
                Some(f) => Some(self::friction::<N>(f)?),
                None => None,
            };
            Box::new(Held {
                monitor: ContactMonitor::new(o, friction, detector),
                events: Vec::new(),
                input: None,
            })
        });
        Ok(Self {
            inner: Mutex::new(monitor),
            dof,
        })
    }

    /// step(t, theta, dtheta, u) -> (tau_ext, in_contact, event)
    ///
    /// One sample at time t (s, not before the previous one): the observer's
    /// step(theta, dtheta, u) (u the input of the period just ended), then
    /// the detector on τ_ext. Returns τ_ext as a tuple, whether a contact is
    /// in progress, and the ContactEvent that ended at this sample or None.
    fn step<'py>(
        &self,
        py: Python<'py>,
        t: f64,
        theta: &Bound<'py, PyAny>,
        dtheta: &Bound<'py, PyAny>,
        u: &Bound<'py, PyAny>,
    ) -> NdoResult<StepResult<'py>> {
        self.lock()?.step(py, t, theta, dtheta, u)
    }

    /// run(t, theta, dtheta, u, u0=None) -> (tau_ext, events)
    ///
    /// Runs over a time-first log: t is (T,), theta, dtheta and u are (T, N),
    /// row k holding the input applied from t_k on (as Observer.run), so row
    /// k is step(t[k], theta[k], dtheta[k], u[k−1]). Returns τ_ext as a
    /// (T, N) array and the events that ended during the run. Releases the
    /// GIL; a rejected row raises InputError with .row set and leaves the
    /// monitor as it was before the call.
    #[pyo3(signature = (t, theta, dtheta, u, u0=None))]
    fn run<'py>(
        &self,
        py: Python<'py>,
        t: &Bound<'py, PyAny>,
        theta: &Bound<'py, PyAny>,
        dtheta: &Bound<'py, PyAny>,
        u: &Bound<'py, PyAny>,
        u0: Option<&Bound<'py, PyAny>>,
    ) -> NdoResult<RunResult<'py>> {
        self.lock()?.run(py, t, theta, dtheta, u, u0)
    }

    /// Every event reported since construction or reset(), oldest first.
    #[getter]
    fn events<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        PyList::new(py, self.lock()?.events())
    }

    /// The event in progress (its end the latest sample), or None.
    #[getter]
    fn ongoing(&self) -> PyResult<Option<PyContactEvent>> {
        Ok(self.lock()?.ongoing())
    }

    /// Whether a contact is in progress.
    #[getter]
    fn in_contact(&self) -> PyResult<bool> {
        Ok(self.lock()?.in_contact())
    }

    /// The contact levels, N·m, per joint.
    #[getter]
    fn on<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        PyTuple::new(py, self.lock()?.on_off().0)
    }

    /// The release levels, N·m, per joint.
    #[getter]
    fn off<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        PyTuple::new(py, self.lock()?.on_off().1)
    }

    /// The minimum duration over `on` before an event starts, s.
    #[getter]
    fn min_on(&self) -> PyResult<f64> {
        Ok(self.lock()?.on_off().2)
    }

    /// The minimum duration below `off` before an event ends, s.
    #[getter]
    fn min_off(&self) -> PyResult<f64> {
        Ok(self.lock()?.on_off().3)
    }

    /// The number of joints.
    #[getter]
    fn dof(&self) -> usize {
        self.dof
    }

    /// reset()
    ///
    /// Forgets the past: the observer starts over, an event in progress is
    /// dropped and the event list is emptied.
    fn reset(&self) -> PyResult<()> {
        self.lock()?.reset();
        Ok(())
    }

    fn __repr__(&self) -> PyResult<String> {
        let (on, off, min_on, min_off) = self.lock()?.on_off();
        Ok(format!(
            "ContactMonitor(on={on:?}, off={off:?}, min_on={min_on}, min_off={min_off})"
        ))
    }
}

//! `ndo.simulate`, its reference waveforms, load and result.

use ndo_core::nalgebra::Vector2;
use ndo_core::{LowPassSpec, TwoLinkObserver};
use ndo_sim::{
    ArmState, ClosedLoop, ComputedTorque, LoadStep, Reference, SimConfig, SimRecord, Waveform,
};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;

use crate::arm::PyTwoLinkArm;
use crate::convert::{py_repr, reserve_rows, rows_array, vector, vector_or};
use crate::errors::{NdoResult, parameter};
use crate::friction::friction_model;
use crate::observer::{PyObserver, method};

/// A square-wave reference for one joint: offset ± amplitude, high for the
/// first half of each period.
#[pyclass(name = "Square", module = "ndo._ndo", frozen)]
#[derive(Clone, Copy)]
pub struct PySquare {
    wave: Waveform<f64>,
}

#[pymethods]
impl PySquare {
    #[new]
    #[pyo3(signature = (amplitude, period, offset=0.0))]
    fn new(amplitude: f64, period: f64, offset: f64) -> NdoResult<Self> {
        let wave = Waveform::Square {
            amplitude,
            period,
            offset,
        };
        wave.validate()?;
        Ok(Self { wave })
    }

    fn __repr__(&self) -> String {
        match self.wave {
            Waveform::Square {
                amplitude,
                period,
                offset,
            } => Python::attach(|py| {
                format!(
                    "Square(amplitude={}, period={}, offset={})",
                    py_repr(py, amplitude),
                    py_repr(py, period),
                    py_repr(py, offset)
                )
            }),
            _ => String::new(),
        }
    }
}

/// A sine reference for one joint: offset + amplitude sin(2π t / period + phase).
#[pyclass(name = "Sine", module = "ndo._ndo", frozen)]
#[derive(Clone, Copy)]
pub struct PySine {
    wave: Waveform<f64>,
}

#[pymethods]
impl PySine {
    #[new]
    #[pyo3(signature = (amplitude, period, offset=0.0, phase=0.0))]
    fn new(amplitude: f64, period: f64, offset: f64, phase: f64) -> NdoResult<Self> {
        let wave = Waveform::Sine {
            amplitude,
            period,
            offset,
            phase,
        };
        wave.validate()?;
        Ok(Self { wave })
    }

    fn __repr__(&self) -> String {
        match self.wave {
            Waveform::Sine {
                amplitude,
                period,
                offset,
                phase,
            } => Python::attach(|py| {
                format!(
                    "Sine(amplitude={}, period={}, offset={}, phase={})",
                    py_repr(py, amplitude),
                    py_repr(py, period),
                    py_repr(py, offset),
                    py_repr(py, phase)
                )
            }),
            _ => String::new(),
        }
    }
}

/// An external load torque (part of d) on [start, end), standing in for a
/// contact or payload.
#[pyclass(name = "LoadStep", module = "ndo._ndo", frozen)]
#[derive(Clone, Copy)]
pub struct PyLoadStep {
    inner: LoadStep<f64, 2>,
}

#[pymethods]
impl PyLoadStep {
    #[new]
    #[pyo3(signature = (torque, start=0.0, end=f64::INFINITY))]
    fn new(torque: &Bound<'_, PyAny>, start: f64, end: f64) -> PyResult<Self> {
        let torque: Vector2<f64> = vector(torque, "torque")?;
        if let Some(i) = torque.iter().position(|v| !v.is_finite()) {
            return Err(parameter(
                "torque",
                format!(
                    "torque[{i}] = {} is invalid: must be finite",
                    ndo_core::Num(torque[i])
                ),
            ));
        }
        if start.is_nan() || end.is_nan() {
            return Err(parameter(
                "start",
                format!(
                    "start = {}, end = {}: must not be NaN",
                    ndo_core::Num(start),
                    ndo_core::Num(end)
                ),
            ));
        }
        Ok(Self {
            inner: LoadStep { start, end, torque },
        })
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        let l = &self.inner;
        format!(
            "LoadStep(torque={}, start={}, end={})",
            py_repr(py, (l.torque[0], l.torque[1])),
            py_repr(py, l.start),
            py_repr(py, l.end)
        )
    }
}

fn waveform(obj: &Bound<'_, PyAny>, index: usize) -> NdoResult<Waveform<f64>> {
    if let Ok(s) = obj.cast::<PySquare>() {
        return Ok(s.get().wave);
    }
    if let Ok(s) = obj.cast::<PySine>() {
        return Ok(s.get().wave);
    }
    if let Ok(v) = obj.extract::<f64>() {
        let w = Waveform::Constant { value: v };
        w.validate()?;
        return Ok(w);
    }
    Err(pyo3::exceptions::PyTypeError::new_err(format!(
        "reference[{index}] must be a Square, a Sine or a float"
    ))
    .into())
}

/// The recorded closed loop: time-first arrays, one row per sample, and the
/// settings that made it.
#[pyclass(name = "SimResult", module = "ndo._ndo", frozen, get_all)]
pub struct PySimResult {
    /// Sample times t_k, s, shape (T,).
    t: Py<PyArray1<f64>>,
    /// True positions, rad, (T, 2).
    theta: Py<PyArray2<f64>>,
    /// True velocities, rad/s, (T, 2).
    dtheta: Py<PyArray2<f64>>,
    /// Velocities as the controller and NDO saw them (noisy, filtered), (T, 2).
    dtheta_measured: Py<PyArray2<f64>>,
    /// Reference positions, rad, (T, 2).
    theta_ref: Py<PyArray2<f64>>,
    /// Input applied from t_k on, (T, 2).
    u: Py<PyArray2<f64>>,
    /// True disturbance (friction plus load) just before t_k, (T, 2).
    d: Py<PyArray2<f64>>,
    /// The estimate d̂_k, (T, 2).
    d_hat: Py<PyArray2<f64>>,
    /// The observer's gain c.
    c: f64,
    /// The sample time, s.
    dt: f64,
    /// The observer's discretization.
    method: &'static str,
    /// Whether the estimate was fed forward (Fig. 7).
    compensation: bool,
    /// The tachometer noise's standard deviation per joint, rad/s.
    velocity_noise: (f64, f64),
    /// The velocity filter as (kind, cutoff in Hz), or None.
    velocity_filter: Option<(String, f64)>,
}

/// The longest run `simulate` records (about 2.4 GB of results): a longer
/// one is refused instead of exhausting memory.
const MAX_RECORDED_SAMPLES: usize = 20_000_000;

/// The recorded columns, filled sample by sample into reserved memory.
struct Columns {
    t: Vec<f64>,
    vectors: [Vec<f64>; 7],
}

impl Columns {
    fn reserve(samples: usize) -> PyResult<Self> {
        let mut t = Vec::new();
        t.try_reserve_exact(samples).map_err(|_| {
            pyo3::exceptions::PyMemoryError::new_err(format!(
                "simulate: {samples} samples do not fit in memory"
            ))
        })?;
        let mut vectors: [Vec<f64>; 7] = Default::default();
        for v in &mut vectors {
            *v = reserve_rows::<2>(samples, "simulate")?;
        }
        Ok(Self { t, vectors })
    }

    fn push(&mut self, r: &SimRecord<f64, 2>) {
        self.t.push(r.t);
        let fields = [
            r.theta,
            r.dtheta,
            r.dtheta_measured,
            r.theta_ref,
            r.u,
            r.d,
            r.d_hat,
        ];
        for (column, v) in self.vectors.iter_mut().zip(fields.iter()) {
            column.extend_from_slice(v.as_slice());
        }
    }
}

/// simulate(arm=None, *, friction=None, reference=None, kp=None, kd=None,
///          observer=None, c=None, method=None, compensation=False, dt=None,
///          plant_dt=1e-4, duration=8.0, load=None, velocity_noise=None,
///          seed=0, velocity_filter=None, theta0=None, dtheta0=None)
///
/// Runs the paper's closed loop (Section IV) in ndo-core and returns a
/// SimResult of time-first arrays.
///
/// The plant is arm (default: TwoLinkArm.default()) with friction (default:
/// RevisedFriction.paper(); CoulombViscous((0, 0), (0, 0)) for none) and an
/// optional LoadStep, integrated by RK4 every plant_dt seconds (which must
/// divide dt). Computed-torque control T = J(θ)(θ̈r + Kd ė + Kp e) + G − d̂
/// runs on the observer's arm model, with the input held between samples;
/// d̂ is fed forward only if compensation is True (Fig. 7). reference is
/// one waveform per joint (Square, Sine or a constant float; default square
/// waves of ±0.5 rad every 4 s and ±0.3 rad every 3 s); kp (1/s²) and kd
/// (1/s) default to 100 and 20 (10 rad/s, critically damped). The observer
/// is either given (then c, method and dt must be None) or built from c
/// (default 50), method ("foh") and dt (1e-3 s). velocity_noise is the
/// tachometer noise's standard deviation per joint (rad/s, seeded by seed);
/// velocity_filter is ("lowpass" or "butterworth", cutoff in Hz), in front
/// of both controller and observer. theta0 and dtheta0 set the initial
/// state (rad, rad/s). duration is in s; the run has round(duration/dt)
/// samples at t_k = k dt. The sign convention is the observer's: d is what
/// acts on the arm (friction is negative when θ̇ > 0).
///
/// Releases the GIL while it runs. Raises ParameterError for a bad setting,
/// SimulationError if the plant diverges, MemoryError if the result does not
/// fit in memory.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
#[pyo3(signature = (
    arm=None, *, friction=None, reference=None, kp=None, kd=None, observer=None, c=None,
    method=None, compensation=false, dt=None, plant_dt=1e-4, duration=8.0, load=None,
    velocity_noise=None, seed=0, velocity_filter=None, theta0=None, dtheta0=None
))]
pub fn simulate(
    py: Python<'_>,
    arm: Option<&Bound<'_, PyTwoLinkArm>>,
    friction: Option<&Bound<'_, PyAny>>,
    reference: Option<&Bound<'_, PyAny>>,
    kp: Option<&Bound<'_, PyAny>>,
    kd: Option<&Bound<'_, PyAny>>,
    observer: Option<&Bound<'_, PyObserver>>,
    c: Option<f64>,
    method: Option<&str>,
    compensation: bool,
    dt: Option<f64>,
    plant_dt: f64,
    duration: f64,
    load: Option<&Bound<'_, PyLoadStep>>,
    velocity_noise: Option<&Bound<'_, PyAny>>,
    seed: u64,
    velocity_filter: Option<(String, f64)>,
    theta0: Option<&Bound<'_, PyAny>>,
    dtheta0: Option<&Bound<'_, PyAny>>,
) -> NdoResult<PySimResult> {
    let plant = arm.map(|a| a.get().inner).unwrap_or_default();
    let (observer, gain): (TwoLinkObserver<f64>, f64) = match observer {
        Some(o) => {
            if c.is_some() || method.is_some() || dt.is_some() {
                return Err(parameter(
                    "observer",
                    "pass either observer or c/method/dt, not both: the observer carries its own"
                        .to_owned(),
                )
                .into());
            }
            let o = o.get();
            #[allow(irrefutable_let_patterns)] // until more arms than the two-link one
            let crate::dispatch::AnyObserver::TwoLink(inner) = o.snapshot()? else {
                return Err(parameter("observer", "simulate runs two-link arms".to_owned()).into());
            };
            (inner, o.c().unwrap_or(f64::NAN))
        }
        None => {
            let c = c.unwrap_or(50.0);
            let observer = TwoLinkObserver::paper(
                plant,
                c,
                dt.unwrap_or(1e-3),
                self::method(method.unwrap_or("foh"))?,
            )?;
            (observer, c)
        }
    };
    let mut config = SimConfig::<f64, 2>::paper();
    config.plant_step = plant_dt;
    config.duration = duration;
    config.compensation = compensation;
    if let Some(r) = reference.filter(|r| !r.is_none()) {
        let waves: Vec<Bound<'_, PyAny>> =
            r.try_iter()?.collect::<PyResult<_>>().map_err(|_| {
                parameter(
                    "reference",
                    "reference must be a pair of waveforms".to_owned(),
                )
            })?;
        if waves.len() != 2 {
            return Err(parameter(
                "reference",
                format!("reference must hold 2 waveforms, got {}", waves.len()),
            )
            .into());
        }
        config.reference = Reference::new([waveform(&waves[0], 0)?, waveform(&waves[1], 1)?])?;
    }
    let default_gains = config.controller;
    config.controller = ComputedTorque::new(
        vector_or(kp, "kp", default_gains.kp())?,
        vector_or(kd, "kd", default_gains.kd())?,
    )?;
    config.load = load.map(|l| l.get().inner);
    config.velocity_noise = vector_or(velocity_noise, "velocity_noise", Vector2::zeros())?;
    config.noise_seed = seed;
    config.velocity_filter = match &velocity_filter {
        None => LowPassSpec::None,
        Some((kind, cutoff)) => crate::filter::spec(kind, *cutoff)?,
    };
    config.initial = ArmState {
        theta: vector_or(theta0, "theta0", Vector2::zeros())?,
        dtheta: vector_or(dtheta0, "dtheta0", Vector2::zeros())?,
    };
    let friction = friction_model(friction)?;
    let sample_time = observer.sample_time();
    let method_name = observer.method().name();
    let noise = (config.velocity_noise[0], config.velocity_noise[1]);
    let mut sim = ClosedLoop::new(plant, friction, observer, config)?;
    if sim.sample_count() > MAX_RECORDED_SAMPLES {
        return Err(parameter(
            "duration",
            format!(
                "duration = {} s gives {} samples; at most {MAX_RECORDED_SAMPLES} can be recorded",
                ndo_core::Num(duration),
                sim.sample_count()
            ),
        )
        .into());
    }
    let mut columns = Columns::reserve(sim.sample_count())?;
    py.detach(|| sim.run(|r| columns.push(r)))?;
    let [theta, dtheta, dtheta_measured, theta_ref, u, d, d_hat] = columns.vectors;
    Ok(PySimResult {
        t: PyArray1::from_vec(py, columns.t).unbind(),
        theta: rows_array::<2>(py, theta)?.unbind(),
        dtheta: rows_array::<2>(py, dtheta)?.unbind(),
        dtheta_measured: rows_array::<2>(py, dtheta_measured)?.unbind(),
        theta_ref: rows_array::<2>(py, theta_ref)?.unbind(),
        u: rows_array::<2>(py, u)?.unbind(),
        d: rows_array::<2>(py, d)?.unbind(),
        d_hat: rows_array::<2>(py, d_hat)?.unbind(),
        c: gain,
        dt: sample_time,
        method: method_name,
        compensation,
        velocity_noise: noise,
        velocity_filter,
    })
}

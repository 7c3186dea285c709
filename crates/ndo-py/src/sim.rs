//! `ndo.simulate`, its reference waveforms, load and result.

use ndo_core::nalgebra::Vector2;
use ndo_core::{
    ArmState, ClosedLoop, ComputedTorque, LoadStep, LowPassSpec, Reference, SimConfig, SimRecord,
    TwoLinkObserver, Waveform,
};
use numpy::ndarray::{Array1, Array2};
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;

use crate::arm::PyTwoLinkArm;
use crate::convert::{vec2, vec2_or};
use crate::errors::{parameter, to_py};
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
    fn new(amplitude: f64, period: f64, offset: f64) -> PyResult<Self> {
        let wave = Waveform::Square {
            amplitude,
            period,
            offset,
        };
        wave.validate().map_err(to_py)?;
        Ok(Self { wave })
    }

    fn __repr__(&self) -> String {
        match self.wave {
            Waveform::Square {
                amplitude,
                period,
                offset,
            } => {
                format!("Square(amplitude={amplitude:?}, period={period:?}, offset={offset:?})")
            }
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
    fn new(amplitude: f64, period: f64, offset: f64, phase: f64) -> PyResult<Self> {
        let wave = Waveform::Sine {
            amplitude,
            period,
            offset,
            phase,
        };
        wave.validate().map_err(to_py)?;
        Ok(Self { wave })
    }

    fn __repr__(&self) -> String {
        match self.wave {
            Waveform::Sine {
                amplitude,
                period,
                offset,
                phase,
            } => format!(
                "Sine(amplitude={amplitude:?}, period={period:?}, offset={offset:?}, phase={phase:?})"
            ),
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
        let torque = vec2(torque, "torque")?;
        if !torque.iter().all(|v| v.is_finite()) {
            return Err(parameter(format!("torque = {torque:?} must be finite")));
        }
        if start.is_nan() || end.is_nan() {
            return Err(parameter(format!(
                "start = {start}, end = {end}: must not be NaN"
            )));
        }
        Ok(Self {
            inner: LoadStep { start, end, torque },
        })
    }

    fn __repr__(&self) -> String {
        let l = &self.inner;
        format!(
            "LoadStep(torque=({:?}, {:?}), start={:?}, end={:?})",
            l.torque[0], l.torque[1], l.start, l.end
        )
    }
}

fn waveform(obj: &Bound<'_, PyAny>, index: usize) -> PyResult<Waveform<f64>> {
    if let Ok(s) = obj.cast::<PySquare>() {
        return Ok(s.get().wave);
    }
    if let Ok(s) = obj.cast::<PySine>() {
        return Ok(s.get().wave);
    }
    if let Ok(v) = obj.extract::<f64>() {
        let w = Waveform::Constant { value: v };
        w.validate().map_err(to_py)?;
        return Ok(w);
    }
    Err(pyo3::exceptions::PyTypeError::new_err(format!(
        "reference[{index}] must be a Square, a Sine or a float"
    )))
}

/// The recorded closed loop: time-first arrays, one row per sample.
#[pyclass(name = "SimResult", module = "ndo._ndo", frozen, get_all)]
pub struct PySimResult {
    /// Sample times t_k, shape (N,).
    t: Py<PyArray1<f64>>,
    /// True positions, (N, 2).
    theta: Py<PyArray2<f64>>,
    /// True velocities, (N, 2).
    dtheta: Py<PyArray2<f64>>,
    /// Velocities as the controller and NDO saw them, (N, 2).
    dtheta_measured: Py<PyArray2<f64>>,
    /// Reference positions, (N, 2).
    theta_ref: Py<PyArray2<f64>>,
    /// Input applied from t_k on, (N, 2).
    u: Py<PyArray2<f64>>,
    /// True disturbance just before t_k, (N, 2).
    d: Py<PyArray2<f64>>,
    /// The estimate d̂_k, (N, 2).
    d_hat: Py<PyArray2<f64>>,
}

/// The longest run `simulate` records (about 2.4 GB of results): a longer
/// one is refused instead of exhausting memory.
const MAX_RECORDED_SAMPLES: usize = 20_000_000;

/// Copies one vector field of every record into an (N, 2) array.
fn column(
    records: &[SimRecord<f64, 2>],
    field: fn(&SimRecord<f64, 2>) -> Vector2<f64>,
) -> Array2<f64> {
    let mut out = Array2::zeros((records.len(), 2));
    for (k, r) in records.iter().enumerate() {
        let v = field(r);
        out[(k, 0)] = v[0];
        out[(k, 1)] = v[1];
    }
    out
}

/// Runs ndo-core's closed loop; see the stub for every argument.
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
) -> PyResult<PySimResult> {
    let plant = arm.map(|a| a.get().inner).unwrap_or_default();
    let observer: TwoLinkObserver<f64> = match observer {
        Some(o) => {
            if c.is_some() || method.is_some() || dt.is_some() {
                return Err(parameter(
                    "pass either observer or c/method/dt, not both: the observer carries its own"
                        .to_owned(),
                ));
            }
            o.borrow().inner.clone()
        }
        None => TwoLinkObserver::paper(
            plant,
            c.unwrap_or(50.0),
            dt.unwrap_or(1e-3),
            self::method(method.unwrap_or("foh"))?,
        )
        .map_err(to_py)?,
    };
    let mut config = SimConfig::<f64, 2>::paper();
    config.plant_step = plant_dt;
    config.duration = duration;
    config.compensation = compensation;
    if let Some(r) = reference.filter(|r| !r.is_none()) {
        let waves: Vec<Bound<'_, PyAny>> = r
            .try_iter()?
            .collect::<PyResult<_>>()
            .map_err(|_| parameter("reference must be a pair of waveforms".to_owned()))?;
        if waves.len() != 2 {
            return Err(parameter(format!(
                "reference must hold 2 waveforms, got {}",
                waves.len()
            )));
        }
        config.reference =
            Reference::new([waveform(&waves[0], 0)?, waveform(&waves[1], 1)?]).map_err(to_py)?;
    }
    let default_gains = config.controller;
    config.controller = ComputedTorque::new(
        vec2_or(kp, "kp", default_gains.kp())?,
        vec2_or(kd, "kd", default_gains.kd())?,
    )
    .map_err(to_py)?;
    config.load = load.map(|l| l.get().inner);
    config.velocity_noise = vec2_or(velocity_noise, "velocity_noise", Vector2::zeros())?;
    config.noise_seed = seed;
    config.velocity_filter = match velocity_filter {
        None => LowPassSpec::None,
        Some((kind, cutoff)) => crate::filter::spec(&kind, cutoff)?,
    };
    config.initial = ArmState {
        theta: vec2_or(theta0, "theta0", Vector2::zeros())?,
        dtheta: vec2_or(dtheta0, "dtheta0", Vector2::zeros())?,
    };
    let friction = friction_model(friction)?;
    let mut sim = ClosedLoop::new(plant, friction, observer, config).map_err(to_py)?;
    if sim.sample_count() > MAX_RECORDED_SAMPLES {
        return Err(parameter(format!(
            "duration = {duration:e} s gives {} samples; at most {MAX_RECORDED_SAMPLES} can be recorded",
            sim.sample_count()
        )));
    }
    let records = py
        .detach(|| {
            let mut out = Vec::with_capacity(sim.sample_count());
            sim.run(|r| out.push(*r)).map(|()| out)
        })
        .map_err(to_py)?;
    let t: Array1<f64> = records.iter().map(|r| r.t).collect();
    Ok(PySimResult {
        t: t.into_pyarray(py).unbind(),
        theta: column(&records, |r| r.theta).into_pyarray(py).unbind(),
        dtheta: column(&records, |r| r.dtheta).into_pyarray(py).unbind(),
        dtheta_measured: column(&records, |r| r.dtheta_measured)
            .into_pyarray(py)
            .unbind(),
        theta_ref: column(&records, |r| r.theta_ref).into_pyarray(py).unbind(),
        u: column(&records, |r| r.u).into_pyarray(py).unbind(),
        d: column(&records, |r| r.d).into_pyarray(py).unbind(),
        d_hat: column(&records, |r| r.d_hat).into_pyarray(py).unbind(),
    })
}

//! `ndo.simulate`, its reference waveforms, load and result.

use ndo_core::nalgebra::{SMatrix, SVector};
use ndo_core::{
    Arm, DEFAULT_SAMPLE_TIME, Design, InertiaBounds, LowPassSpec, Observer, PAPER_GAIN, TwoLinkArm,
};
use ndo_sim::{
    ArmState, ClosedLoop, ComputedTorque, FourierSeries, LoadStep, MAX_HARMONICS, Reference,
    SimConfig, SimRecord, Waveform,
};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use crate::arm::arm_argument;
use crate::convert::{py_repr, reserve_rows, rows_array, table, vector_or};
use crate::dispatch::{AnyArm, AnyObserver, with_arm, with_observer, with_same_arm};
use crate::errors::{NdoResult, parameter};
use crate::friction::friction_model;
use crate::observer::{ChenSettings, GainSpec, PyObserver, method};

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

/// A finite Fourier series reference for one joint, the excitation
/// trajectories of identification (ndo.excitation.FourierTrajectory's
/// convention, one joint of it):
/// q(t) = centre + Σ_l a[l−1]/(l ω) sin(l ω t) − b[l−1]/(l ω) cos(l ω t),
/// ω = 2π / period, with a and b harmonic l's contributions to q̇ (rad/s).
#[pyclass(name = "Fourier", module = "ndo._ndo", frozen, eq)]
#[derive(Clone, Copy, PartialEq)]
pub struct PyFourier {
    series: FourierSeries<f64>,
}

/// A coefficient sequence of `Fourier`: finite floats, at most
/// MAX_HARMONICS of them. Checked here rather than by
/// `FourierSeries::new` so that the error names the harmonic in its
/// message only: the core's index would land in the error's `joint`.
fn coefficients(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<f64>> {
    let values: Vec<f64> = obj.extract().map_err(|_| {
        parameter(
            name,
            format!("{name} must be a sequence of floats, one per harmonic"),
        )
    })?;
    if values.is_empty() || values.len() > MAX_HARMONICS {
        return Err(parameter(
            name,
            format!(
                "{name} has {} harmonics: Fourier takes 1 to {MAX_HARMONICS}",
                values.len()
            ),
        ));
    }
    if let Some((l, v)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(parameter(
            name,
            format!("{name}[{l}] = {} must be finite", ndo_core::Num(*v)),
        ));
    }
    Ok(values)
}

#[pymethods]
impl PyFourier {
    #[new]
    fn new(
        period: f64,
        centre: f64,
        a: &Bound<'_, PyAny>,
        b: &Bound<'_, PyAny>,
    ) -> NdoResult<Self> {
        let (a, b) = (coefficients(a, "a")?, coefficients(b, "b")?);
        if a.len() != b.len() {
            return Err(parameter(
                "b",
                format!(
                    "a has {} harmonics and b {}: one of each per harmonic",
                    a.len(),
                    b.len()
                ),
            )
            .into());
        }
        Ok(Self {
            series: FourierSeries::new(period, centre, &a, &b)?,
        })
    }

    /// The period, s.
    #[getter]
    fn period(&self) -> f64 {
        self.series.period()
    }

    /// The centre q0, rad.
    #[getter]
    fn centre(&self) -> f64 {
        self.series.centre()
    }

    /// a_1 … a_L, rad/s.
    #[getter]
    fn a<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        PyTuple::new(py, self.series.a())
    }

    /// b_1 … b_L, rad/s.
    #[getter]
    fn b<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        PyTuple::new(py, self.series.b())
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        Ok(format!(
            "Fourier(period={}, centre={}, a={}, b={})",
            py_repr(py, self.period()),
            py_repr(py, self.centre()),
            py_repr(py, self.a(py)?),
            py_repr(py, self.b(py)?)
        ))
    }
}

/// An external load torque (part of d) on [start, end), one value per
/// joint, standing in for a contact or payload.
#[pyclass(name = "LoadStep", module = "ndo._ndo", frozen)]
#[derive(Clone)]
pub struct PyLoadStep {
    torque: Vec<f64>,
    start: f64,
    end: f64,
}

impl PyLoadStep {
    /// The core's load for an N-joint plant.
    fn load<const N: usize>(&self) -> NdoResult<LoadStep<f64, N>> {
        if self.torque.len() != N {
            return Err(parameter(
                "load",
                format!(
                    "the load has {} torques but the arm has {N} joints",
                    self.torque.len()
                ),
            )
            .into());
        }
        Ok(LoadStep {
            start: self.start,
            end: self.end,
            torque: SVector::from_column_slice(&self.torque),
        })
    }
}

#[pymethods]
impl PyLoadStep {
    #[new]
    #[pyo3(signature = (torque, start=0.0, end=f64::INFINITY))]
    fn new(torque: &Bound<'_, PyAny>, start: f64, end: f64) -> PyResult<Self> {
        let (_, torque) = table(torque, "torque", None, &[], false)?;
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
        Ok(Self { torque, start, end })
    }

    /// The torque per joint, N·m.
    #[getter]
    fn torque<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        PyTuple::new(py, &self.torque)
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        Ok(format!(
            "LoadStep(torque={}, start={}, end={})",
            py_repr(py, self.torque(py)?),
            py_repr(py, self.start),
            py_repr(py, self.end)
        ))
    }
}

fn waveform(obj: &Bound<'_, PyAny>, index: usize) -> NdoResult<Waveform<f64>> {
    if let Ok(s) = obj.cast::<PySquare>() {
        return Ok(s.get().wave);
    }
    if let Ok(s) = obj.cast::<PySine>() {
        return Ok(s.get().wave);
    }
    if let Ok(f) = obj.cast::<PyFourier>() {
        return Ok(Waveform::Fourier(f.get().series));
    }
    if let Ok(v) = obj.extract::<f64>() {
        let w = Waveform::Constant { value: v };
        w.validate()?;
        return Ok(w);
    }
    Err(pyo3::exceptions::PyTypeError::new_err(format!(
        "reference[{index}] must be a Square, a Sine, a Fourier or a float"
    ))
    .into())
}

/// The recorded closed loop: time-first arrays, one row per sample, and the
/// settings that made it.
#[pyclass(name = "SimResult", module = "ndo._ndo", frozen, get_all)]
pub struct PySimResult {
    /// Sample times t_k, s, shape (T,).
    t: Py<PyArray1<f64>>,
    /// True positions, rad, (T, n).
    theta: Py<PyArray2<f64>>,
    /// True velocities, rad/s, (T, n).
    dtheta: Py<PyArray2<f64>>,
    /// Velocities as the controller and NDO saw them (noisy, filtered), (T, n).
    dtheta_measured: Py<PyArray2<f64>>,
    /// Reference positions, rad, (T, n).
    theta_ref: Py<PyArray2<f64>>,
    /// Input applied from t_k on, (T, n).
    u: Py<PyArray2<f64>>,
    /// True disturbance (friction plus load) just before t_k, (T, n).
    d: Py<PyArray2<f64>>,
    /// The estimate d̂_k, (T, n).
    d_hat: Py<PyArray2<f64>>,
    /// The observer's gain c (NaN for an observer given a whole matrix Y).
    c: f64,
    /// The sample time, s.
    dt: f64,
    /// The observer's discretization.
    method: &'static str,
    /// Whether the estimate was fed forward (Fig. 7).
    compensation: bool,
    /// The tachometer noise's standard deviation per joint, rad/s.
    velocity_noise: Py<PyTuple>,
    /// The velocity filter as (kind, cutoff in Hz), or None.
    velocity_filter: Option<(String, f64)>,
}

/// The longest run `simulate` records (about 2.4 GB of results on two
/// joints): a longer one is refused instead of exhausting memory.
const MAX_RECORDED_SAMPLES: usize = 20_000_000;

/// The recorded columns, filled sample by sample into reserved memory.
struct Columns<const N: usize> {
    t: Vec<f64>,
    vectors: [Vec<f64>; 7],
}

impl<const N: usize> Columns<N> {
    fn reserve(samples: usize) -> PyResult<Self> {
        let mut t = Vec::new();
        t.try_reserve_exact(samples).map_err(|_| {
            pyo3::exceptions::PyMemoryError::new_err(format!(
                "simulate: {samples} samples do not fit in memory"
            ))
        })?;
        let mut vectors: [Vec<f64>; 7] = Default::default();
        for v in &mut vectors {
            *v = reserve_rows::<N>(samples, "simulate")?;
        }
        Ok(Self { t, vectors })
    }

    fn push(&mut self, r: &SimRecord<f64, N>) {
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

/// The default references: the paper's square waves on a two-joint arm
/// (±0.5 rad every 4 s, ±0.3 rad every 3 s), and on other arms the same two
/// alternating over the joints.
fn default_reference<const N: usize>() -> NdoResult<Reference<f64, N>> {
    let square = |i: usize| Waveform::Square {
        amplitude: if i.is_multiple_of(2) { 0.5 } else { 0.3 },
        period: if i.is_multiple_of(2) { 4.0 } else { 3.0 },
        offset: 0.0,
    };
    Ok(Reference::new(core::array::from_fn(square))?)
}

/// simulate(arm=None, *, friction=None, reference=None, kp=None, kd=None,
///          observer=None, c=None, method=None, compensation=False, dt=None,
///          plant_dt=1e-4, duration=8.0, load=None, velocity_noise=None,
///          seed=0, velocity_filter=None, theta0=None, dtheta0=None)
///
/// Runs the paper's closed loop (Section IV) on any arm in ndo-sim and
/// returns a SimResult of time-first (T, n) arrays.
///
/// The plant is arm (a TwoLinkArm or SerialArm; default:
/// TwoLinkArm.default()) with friction (default: RevisedFriction.paper() on
/// a two-joint arm, none on others; CoulombViscous(zeros, zeros) for none)
/// and an optional LoadStep, integrated by RK4 every plant_dt seconds
/// (which must divide dt). Computed-torque control T = M(θ)(θ̈r + Kd ė +
/// Kp e) + G − d̂ runs on the observer's arm model, with the input held
/// between samples; d̂ is fed forward only if compensation is True (Fig. 7).
/// reference is one waveform per joint (Square, Sine, Fourier or a constant float;
/// default square waves of ±0.5 rad every 4 s and ±0.3 rad every 3 s,
/// alternating over the joints); kp (1/s²) and kd (1/s) default to 100 and
/// 20 (10 rad/s, critically damped). The observer is either given (then c,
/// method and dt must be None, and its arm has the plant's joint count) or
/// built on the plant's arm from c (default 50), method ("foh") and dt (1e-3
/// s). velocity_noise is the tachometer noise's standard deviation per
/// joint (rad/s, seeded by seed); velocity_filter is ("lowpass" or
/// "butterworth", cutoff in Hz), in front of both controller and observer.
/// theta0 and dtheta0 set the initial state (rad, rad/s). duration is in s;
/// the run has round(duration/dt) samples at t_k = k dt. The sign
/// convention is the observer's: d is what acts on the arm (friction is
/// negative when θ̇ > 0).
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
    arm: Option<&Bound<'_, PyAny>>,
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
    let plant = match arm.filter(|a| !a.is_none()) {
        None => AnyArm::TwoLink(TwoLinkArm::default()),
        Some(a) => arm_argument(a)?,
    };
    let (observer, gain) = match observer {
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
            (o.snapshot()?, o.scalar_c().unwrap_or(f64::NAN))
        }
        None => {
            let c = c.unwrap_or(PAPER_GAIN);
            let spec = GainSpec::Scale(c);
            let settings = ChenSettings::plain(
                &spec,
                dt.unwrap_or(DEFAULT_SAMPLE_TIME),
                self::method(method.unwrap_or("foh"))?,
            );
            (AnyObserver::chen(plant.clone(), &settings)?, c)
        }
    };
    let args = Settings {
        friction,
        reference,
        kp,
        kd,
        compensation,
        plant_dt,
        duration,
        load,
        velocity_noise,
        seed,
        velocity_filter,
        theta0,
        dtheta0,
        gain,
    };
    if observer.dof() != plant.dof() {
        return Err(parameter(
            "observer",
            format!(
                "the observer's arm has {} joints but the plant has {}",
                observer.dof(),
                plant.dof()
            ),
        )
        .into());
    }
    // The same arm for plant and model runs on the concrete arm type, as
    // fast as the core; a plant of another type goes through [`Plant`].
    let method_name = observer.method_name();
    with_same_arm!(plant, observer, p, o => args.run(py, p, o, method_name), |(p, o): (AnyArm, AnyObserver)| {
        with_observer!(o, o, N => args.run(py, Plant::<N>(p), o, method_name))
    })
}

/// The plant as an `Arm<f64, N>` whatever arm it is, for an observer of N
/// joints (simulate checks that the counts agree). Every method, provided
/// ones included, is the arm's own, so results are the arm's to the bit.
#[derive(Debug, Clone)]
struct Plant<const N: usize>(AnyArm);

/// `v` with its values in a vector of the other length's type (equal
/// lengths; zeros otherwise, which simulate rules out).
fn recast<const A: usize, const B: usize>(v: &SVector<f64, A>) -> SVector<f64, B> {
    if A == B {
        SVector::from_column_slice(v.as_slice())
    } else {
        SVector::zeros()
    }
}

fn recast_matrix<const A: usize, const B: usize>(m: &SMatrix<f64, A, A>) -> SMatrix<f64, B, B> {
    if A == B {
        SMatrix::from_column_slice(m.as_slice())
    } else {
        SMatrix::zeros()
    }
}

impl<const N: usize> Arm<f64, N> for Plant<N> {
    fn inertia(&self, q: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        with_arm!(&self.0, a, M => recast_matrix(&a.inertia(&recast::<N, M>(q))))
    }

    fn gravity(&self, q: &SVector<f64, N>) -> SVector<f64, N> {
        with_arm!(&self.0, a, M => recast(&Arm::gravity(a, &recast::<N, M>(q))))
    }

    fn coriolis_torque(&self, q: &SVector<f64, N>, dq: &SVector<f64, N>) -> SVector<f64, N> {
        with_arm!(&self.0, a, M => recast(&a.coriolis_torque(&recast::<N, M>(q), &recast::<N, M>(dq))))
    }

    fn coriolis_transpose_torque(
        &self,
        q: &SVector<f64, N>,
        dq: &SVector<f64, N>,
    ) -> SVector<f64, N> {
        with_arm!(&self.0, a, M => recast(
            &a.coriolis_transpose_torque(&recast::<N, M>(q), &recast::<N, M>(dq))
        ))
    }

    fn bias(&self, q: &SVector<f64, N>, dq: &SVector<f64, N>) -> SVector<f64, N> {
        with_arm!(&self.0, a, M => recast(&a.bias(&recast::<N, M>(q), &recast::<N, M>(dq))))
    }

    fn inertia_and_inverse(
        &self,
        q: &SVector<f64, N>,
    ) -> Option<(SMatrix<f64, N, N>, SMatrix<f64, N, N>)> {
        with_arm!(&self.0, a, M => a
            .inertia_and_inverse(&recast::<N, M>(q))
            .map(|(m, inv)| (recast_matrix(&m), recast_matrix(&inv))))
    }

    fn forward_dynamics(
        &self,
        q: &SVector<f64, N>,
        dq: &SVector<f64, N>,
        tau: &SVector<f64, N>,
        d: &SVector<f64, N>,
    ) -> Option<SVector<f64, N>> {
        with_arm!(&self.0, a, M => a
            .forward_dynamics(
                &recast::<N, M>(q),
                &recast::<N, M>(dq),
                &recast::<N, M>(tau),
                &recast::<N, M>(d),
            )
            .map(|acc| recast(&acc)))
    }

    fn inertia_bounds(&self) -> InertiaBounds<f64> {
        with_arm!(&self.0, a, M => a.inertia_bounds())
    }
}

/// simulate's arguments once the plant and the observer are known.
struct Settings<'a, 'py> {
    friction: Option<&'a Bound<'py, PyAny>>,
    reference: Option<&'a Bound<'py, PyAny>>,
    kp: Option<&'a Bound<'py, PyAny>>,
    kd: Option<&'a Bound<'py, PyAny>>,
    compensation: bool,
    plant_dt: f64,
    duration: f64,
    load: Option<&'a Bound<'py, PyLoadStep>>,
    velocity_noise: Option<&'a Bound<'py, PyAny>>,
    seed: u64,
    velocity_filter: Option<(String, f64)>,
    theta0: Option<&'a Bound<'py, PyAny>>,
    dtheta0: Option<&'a Bound<'py, PyAny>>,
    gain: f64,
}

impl Settings<'_, '_> {
    fn run<P, D, const N: usize>(
        self,
        py: Python<'_>,
        plant: P,
        observer: Observer<f64, D, N>,
        method_name: &'static str,
    ) -> NdoResult<PySimResult>
    where
        P: Arm<f64, N> + Send,
        D: Design<f64, N> + Send,
        D::State: Send,
    {
        let reference = match self.reference.filter(|r| !r.is_none()) {
            None => default_reference::<N>()?,
            Some(r) => {
                let waves: Vec<Bound<'_, PyAny>> =
                    r.try_iter()?.collect::<PyResult<_>>().map_err(|_| {
                        parameter(
                            "reference",
                            "reference must be a sequence of waveforms, one per joint".to_owned(),
                        )
                    })?;
                if waves.len() != N {
                    return Err(parameter(
                        "reference",
                        format!("reference must hold {N} waveforms, got {}", waves.len()),
                    )
                    .into());
                }
                let mut joints = [Waveform::Constant { value: 0.0 }; N];
                for (i, w) in waves.iter().enumerate() {
                    joints[i] = waveform(w, i)?;
                }
                Reference::new(joints)?
            }
        };
        let default_gains = ComputedTorque::<f64, N>::from_bandwidth(10.0, 1.0)?;
        let config = SimConfig {
            plant_step: self.plant_dt,
            duration: self.duration,
            reference,
            controller: ComputedTorque::new(
                vector_or(self.kp, "kp", default_gains.kp())?,
                vector_or(self.kd, "kd", default_gains.kd())?,
            )?,
            compensation: self.compensation,
            load: match self.load {
                None => None,
                Some(l) => Some(l.get().load::<N>()?),
            },
            velocity_noise: vector_or(self.velocity_noise, "velocity_noise", SVector::zeros())?,
            noise_seed: self.seed,
            velocity_filter: match &self.velocity_filter {
                None => LowPassSpec::None,
                Some((kind, cutoff)) => crate::filter::spec(kind, *cutoff)?,
            },
            initial: ArmState {
                theta: vector_or(self.theta0, "theta0", SVector::zeros())?,
                dtheta: vector_or(self.dtheta0, "dtheta0", SVector::zeros())?,
            },
        };
        let friction = friction_model::<N>(self.friction)?;
        let sample_time = observer.sample_time();
        let noise = PyTuple::new(py, config.velocity_noise.iter())?.unbind();
        let mut sim = ClosedLoop::new(plant, friction, observer, config)?;
        if sim.sample_count() > MAX_RECORDED_SAMPLES {
            return Err(parameter(
                "duration",
                format!(
                    "duration = {} s gives {} samples; at most {MAX_RECORDED_SAMPLES} can be recorded",
                    ndo_core::Num(self.duration),
                    sim.sample_count()
                ),
            )
            .into());
        }
        let mut columns = Columns::<N>::reserve(sim.sample_count())?;
        py.detach(|| sim.run(|r| columns.push(r)))?;
        let [theta, dtheta, dtheta_measured, theta_ref, u, d, d_hat] = columns.vectors;
        Ok(PySimResult {
            t: PyArray1::from_vec(py, columns.t).unbind(),
            theta: rows_array::<N>(py, theta)?.unbind(),
            dtheta: rows_array::<N>(py, dtheta)?.unbind(),
            dtheta_measured: rows_array::<N>(py, dtheta_measured)?.unbind(),
            theta_ref: rows_array::<N>(py, theta_ref)?.unbind(),
            u: rows_array::<N>(py, u)?.unbind(),
            d: rows_array::<N>(py, d)?.unbind(),
            d_hat: rows_array::<N>(py, d_hat)?.unbind(),
            c: self.gain,
            dt: sample_time,
            method: method_name,
            compensation: self.compensation,
            velocity_noise: noise,
            velocity_filter: self.velocity_filter,
        })
    }
}

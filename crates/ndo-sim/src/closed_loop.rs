//! The closed loop of the paper's Section IV: a simulated arm with friction,
//! a computed-torque controller and the NDO, sampled and held.

use core::ops::{Add, Mul};

use ndo_core::nalgebra::SVector;

use ndo_core::Arm;
use ndo_core::Scalar;
use ndo_core::{DisturbanceObserver, Error, Filter, LowPass, LowPassSpec};

use crate::SimError;
use crate::control::ComputedTorque;
use crate::friction::Friction;
use crate::integrate::rk4_step;
use crate::noise::GaussianNoise;
use crate::reference::Reference;

/// The most RK4 plant steps per sample a run may take; a smaller plant step
/// is refused rather than left to run for ever.
const MAX_SUBSTEPS: f64 = 1e6;

/// The plant's continuous state (θ, θ̇), with the vector-space operators
/// [`rk4_step`] needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmState<T: Scalar, const N: usize> {
    /// Joint positions, rad.
    pub theta: SVector<T, N>,
    /// Joint velocities, rad/s.
    pub dtheta: SVector<T, N>,
}

impl<T: Scalar, const N: usize> ArmState<T, N> {
    /// At rest at `theta`.
    pub fn at_rest(theta: SVector<T, N>) -> Self {
        Self {
            theta,
            dtheta: SVector::zeros(),
        }
    }

    fn is_finite(&self) -> bool {
        self.theta
            .iter()
            .chain(self.dtheta.iter())
            .all(|v| v.is_finite())
    }
}

impl<T: Scalar, const N: usize> Add for ArmState<T, N> {
    type Output = Self;
    #[inline(always)]
    fn add(self, rhs: Self) -> Self {
        Self {
            theta: self.theta + rhs.theta,
            dtheta: self.dtheta + rhs.dtheta,
        }
    }
}

impl<T: Scalar, const N: usize> Mul<T> for ArmState<T, N> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, k: T) -> Self {
        Self {
            theta: self.theta * k,
            dtheta: self.dtheta * k,
        }
    }
}

/// An external load torque switched on at `start` and off at `end` (s),
/// standing in for a contact or a payload.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadStep<T: Scalar, const N: usize> {
    /// Switch-on time, s.
    pub start: T,
    /// Switch-off time, s (infinite for a load that stays).
    pub end: T,
    /// The torque on each joint, N·m, in the disturbance convention (it is
    /// part of d).
    pub torque: SVector<T, N>,
}

impl<T: Scalar, const N: usize> LoadStep<T, N> {
    /// The load torque at time `t`.
    #[inline]
    pub fn at(&self, t: T) -> SVector<T, N> {
        if t >= self.start && t < self.end {
            self.torque
        } else {
            SVector::zeros()
        }
    }
}

/// Everything about a closed-loop run except the arm, the friction and the
/// observer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimConfig<T: Scalar, const N: usize> {
    /// RK4 step of the plant, s; must divide the observer's sample time.
    pub plant_step: T,
    /// Length of the run, s. The run has round(duration / h) samples, at
    /// t_k = k h.
    pub duration: T,
    /// Position references.
    pub reference: Reference<T, N>,
    /// Controller gains.
    pub controller: ComputedTorque<T, N>,
    /// Feed the estimate forward (Fig. 7) or not.
    pub compensation: bool,
    /// Optional external load.
    pub load: Option<LoadStep<T, N>>,
    /// Standard deviation of the tachometer noise on each joint, rad/s.
    pub velocity_noise: SVector<T, N>,
    /// Seed of the noise.
    pub noise_seed: u64,
    /// Low-pass filter on the measured velocity, in front of both the
    /// controller and the NDO.
    pub velocity_filter: LowPassSpec<T>,
    /// The plant's state at t = 0.
    pub initial: ArmState<T, N>,
}

/// What happened at one sample t_k.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimRecord<T: Scalar, const N: usize> {
    /// Sample index k.
    pub k: usize,
    /// t_k, s.
    pub t: T,
    /// True positions, rad.
    pub theta: SVector<T, N>,
    /// True velocities, rad/s.
    pub dtheta: SVector<T, N>,
    /// Velocities as the controller and NDO saw them (noisy, filtered).
    pub dtheta_measured: SVector<T, N>,
    /// Reference positions, rad.
    pub theta_ref: SVector<T, N>,
    /// The input computed at t_k and applied over [t_k, t_{k+1}).
    pub u: SVector<T, N>,
    /// The true disturbance (friction plus load) just before t_k, i.e. under
    /// the input u_{k−1} that the estimate d̂_k is based on.
    pub d: SVector<T, N>,
    /// The estimate d̂_k.
    pub d_hat: SVector<T, N>,
}

/// A closed-loop simulation: `plant` with `friction`, driven by computed-
/// torque control on the observer's arm model, with any disturbance observer
/// at its own sample time and the input held between samples.
#[derive(Debug, Clone)]
pub struct ClosedLoop<T: Scalar, P, O, F, const N: usize>
where
    P: Arm<T, N>,
    O: DisturbanceObserver<T, N>,
    F: Friction<T, N>,
{
    plant: P,
    friction: F,
    observer: O,
    config: SimConfig<T, N>,
    substeps: usize,
    samples: usize,
}

impl<T: Scalar, P, O, F, const N: usize> ClosedLoop<T, P, O, F, N>
where
    P: Arm<T, N>,
    O: DisturbanceObserver<T, N>,
    F: Friction<T, N>,
{
    /// A closed loop. The sample time is the observer's; the controller uses
    /// the observer's arm model, which may differ from `plant`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] if `plant_step` or `duration` is not
    /// finite and > 0, the plant step does not divide the sample time, the
    /// noise is negative, or the initial state or load is not finite; and as
    /// [`LowPass::new`] for the velocity filter.
    pub fn new(plant: P, friction: F, observer: O, config: SimConfig<T, N>) -> Result<Self, Error> {
        let h = observer.sample_time();
        let hp = Error::require_positive("plant_step", config.plant_step)?;
        let duration = Error::require_positive("duration", config.duration)?;
        let ratio = h / hp;
        let substeps = ratio.round();
        if !(substeps >= T::one()
            && substeps.to_f64() <= MAX_SUBSTEPS
            && (ratio - substeps).abs() <= T::of(1e-6) * ratio)
        {
            return Err(Error::InvalidParameter {
                name: "plant_step",
                index: None,
                value: hp.to_f64(),
                requirement: "must divide the sample time into a whole number of steps (at most 1e6)",
            });
        }
        let samples = (duration / h).round();
        if !(samples >= T::one() && samples.to_f64() < 1e12) {
            return Err(Error::InvalidParameter {
                name: "duration",
                index: None,
                value: duration.to_f64(),
                requirement: "must span at least one and at most 1e12 samples",
            });
        }
        for (i, s) in config.velocity_noise.iter().enumerate() {
            if Error::require_non_negative("velocity_noise", *s).is_err() {
                return Err(Error::InvalidParameter {
                    name: "velocity_noise",
                    index: Some(i),
                    value: s.to_f64(),
                    requirement: "must be finite and >= 0",
                });
            }
        }
        if !config.initial.is_finite() {
            return Err(Error::InvalidParameter {
                name: "initial",
                index: None,
                value: f64::NAN,
                requirement: "the initial state must be finite",
            });
        }
        if let Some(load) = &config.load
            && (load.start.to_f64().is_nan()
                || load.end.to_f64().is_nan()
                || !load.torque.iter().all(|v| v.is_finite()))
        {
            return Err(Error::InvalidParameter {
                name: "load",
                index: None,
                value: f64::NAN,
                requirement: "the load's times must not be NaN and its torque must be finite",
            });
        }
        LowPass::<T, N>::new(config.velocity_filter, h)?;
        Ok(Self {
            plant,
            friction,
            observer,
            config,
            substeps: substeps.to_f64() as usize,
            samples: samples.to_f64() as usize,
        })
    }

    /// The number of samples a run produces.
    pub fn sample_count(&self) -> usize {
        self.samples
    }

    /// The observer (its state after the last run).
    pub fn observer(&self) -> &O {
        &self.observer
    }

    /// The configuration.
    pub fn config(&self) -> &SimConfig<T, N> {
        &self.config
    }

    /// The load at `t`, zero without one.
    #[inline]
    fn load_at(&self, t: T) -> SVector<T, N> {
        match &self.config.load {
            Some(load) => load.at(t),
            None => SVector::zeros(),
        }
    }

    /// Friction plus load acting on the plant in state `x` under input `u`,
    /// and the bias G(θ, θ̇) it was computed with.
    #[inline]
    fn disturbance(
        &self,
        t: T,
        x: &ArmState<T, N>,
        u: &SVector<T, N>,
    ) -> (SVector<T, N>, SVector<T, N>) {
        let bias = self.plant.bias(&x.theta, &x.dtheta);
        let load = self.load_at(t);
        // At rest, friction holds whatever the other torques apply.
        let held = u + load - bias;
        (self.friction.torque(&x.dtheta, &held) + load, bias)
    }

    /// One RK4 step of the plant (arm, friction and load) from `x` at time `t`
    /// over `h`, with the input `u` held: what [`Self::run`] does between
    /// samples, for callers that drive the plant themselves.
    #[inline]
    pub fn plant_step(&self, t: T, x: ArmState<T, N>, u: &SVector<T, N>, h: T) -> ArmState<T, N> {
        rk4_step(|ts, xs| self.derivative(ts, &xs, u), t, x, h)
    }

    /// ẋ = (θ̇, J⁻¹ (u + d − G)) for the plant.
    #[inline]
    fn derivative(&self, t: T, x: &ArmState<T, N>, u: &SVector<T, N>) -> ArmState<T, N> {
        let (d, bias) = self.disturbance(t, x, u);
        let accel = match self.plant.inertia_and_inverse(&x.theta) {
            Some((_, j_inv)) => j_inv * (u + d - bias),
            None => SVector::repeat(T::of(f64::NAN)),
        };
        ArmState {
            theta: x.dtheta,
            dtheta: accel,
        }
    }

    /// Runs the loop from t = 0, handing each sample to `record` in order.
    /// Nothing is allocated; a run always starts from the configured initial
    /// state and the observer's initial estimate, so runs are repeatable.
    ///
    /// # Errors
    /// [`SimError::Diverged`] if the plant state stops being finite, or
    /// [`SimError::Invalid`] with the observer's error if it rejects a sample.
    pub fn run<R: FnMut(&SimRecord<T, N>)>(&mut self, mut record: R) -> Result<(), SimError> {
        let h = self.observer.sample_time();
        let hp = h / T::of(self.substeps as f64);
        let mut filter = LowPass::<T, N>::new(self.config.velocity_filter, h)?;
        let mut noise = GaussianNoise::new(self.config.noise_seed);
        let noisy = self.config.velocity_noise.iter().any(|s| *s > T::zero());
        self.observer.reset();
        let mut x = self.config.initial;
        let mut u_prev = SVector::<T, N>::zeros();
        for k in 0..self.samples {
            let t = h * T::of(k as f64);
            if !x.is_finite() {
                return Err(SimError::Diverged { t: t.to_f64() });
            }
            let mut measured = x.dtheta;
            if noisy {
                for (v, s) in measured.iter_mut().zip(self.config.velocity_noise.iter()) {
                    *v += *s * noise.standard_normal::<T>();
                }
            }
            let dtheta_m = filter.process(measured);
            let (d, _) = self.disturbance(t, &x, &u_prev);
            let d_hat = self.observer.step(x.theta, dtheta_m, u_prev)?;
            let r = self.config.reference.sample(t);
            let feed_forward = if self.config.compensation {
                d_hat
            } else {
                SVector::zeros()
            };
            let u = self.config.controller.torque(
                self.observer.arm(),
                &x.theta,
                &dtheta_m,
                &r,
                &feed_forward,
            );
            record(&SimRecord {
                k,
                t,
                theta: x.theta,
                dtheta: x.dtheta,
                dtheta_measured: dtheta_m,
                theta_ref: r.theta,
                u,
                d,
                d_hat,
            });
            if k + 1 < self.samples {
                for j in 0..self.substeps {
                    x = self.plant_step(t + hp * T::of(j as f64), x, &u, hp);
                }
            }
            u_prev = u;
        }
        Ok(())
    }
}

//! The disturbance Kalman filter: the disturbance as a random walk (or an
//! integrated random walk) on the generalized-momentum dynamics, filtered
//! with a steady-state gain computed once.

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

use crate::Scalar;
use crate::error::{
    Error, check_ceiling, check_input, check_sample_time, require_each, require_positive,
};
use crate::model::Arm;
use crate::numerics::integrator_chain::{chain_process_noise, chain_transition};
use crate::numerics::riccati::filter_riccati;
use crate::numerics::symmetric_eigen::symmetric_eigen;
use crate::observer::design::held_sample_state;
use crate::observer::{Design, Observer, ObserverState, Sample, Update};

/// How the filter models the disturbance between samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DisturbanceModel {
    /// ḋ = w: d wanders, with no trend. The filter's d̂ then lags a ramp.
    #[default]
    RandomWalk,
    /// d̈ = w: d has a rate ḋ that wanders. It follows ramps without lag,
    /// at the price of more noise for the same bandwidth.
    IntegratedRandomWalk,
}

impl DisturbanceModel {
    /// Both models.
    pub const ALL: [Self; 2] = [Self::RandomWalk, Self::IntegratedRandomWalk];

    /// The model's name in the API: `"random_walk"` or
    /// `"integrated_random_walk"`.
    pub fn name(self) -> &'static str {
        match self {
            Self::RandomWalk => "random_walk",
            Self::IntegratedRandomWalk => "integrated_random_walk",
        }
    }

    /// The model with this name.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.name() == name)
    }

    /// The number of filter states per joint: P and d, and ḋ for the
    /// integrated random walk.
    fn order(self) -> i32 {
        match self {
            Self::RandomWalk => 2,
            Self::IntegratedRandomWalk => 3,
        }
    }
}

/// The noise the filter weighs, in physical units, per joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KalmanNoise<T: Scalar, const N: usize> {
    /// σ_v: the white noise on each measured θ̇, RMS per sample, rad/s
    /// (`ndo.noise_level` measures it from a log).
    pub velocity_noise: SVector<T, N>,
    /// σ_w: how fast the disturbance may change. For the random walk, d
    /// wanders by σ_w √t (N·m after t seconds: σ_w in N·m/√s); for the
    /// integrated random walk its rate ḋ does (σ_w in N·m/s/√s). σ_w² is
    /// the intensity of the white noise w.
    pub disturbance_rate: SVector<T, N>,
    /// The model of d.
    pub model: DisturbanceModel,
}

/// What the filter keeps of a sample: θ and θ̇ (for checkpoints) and the
/// momentum drift β = g − Cᵀ q̇, which the next period's prediction takes by
/// the trapezoid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KalmanSample<T: Scalar, const N: usize> {
    pub(crate) theta: SVector<T, N>,
    pub(crate) dtheta: SVector<T, N>,
    pub(crate) drift: SVector<T, N>,
}

impl<T: Scalar, const N: usize> KalmanSample<T, N> {
    /// The sample (θ, θ̇) on `arm`, and its momentum P = M(q) θ̇.
    ///
    /// # Errors
    /// [`Error::Overflow`] for a P or β beyond the arithmetic's range.
    #[inline(always)]
    pub(crate) fn of<A: Arm<T, N>>(
        arm: &A,
        theta: SVector<T, N>,
        dtheta: SVector<T, N>,
    ) -> Result<(Self, SVector<T, N>), Error> {
        let (momentum, drift) = arm.momentum_and_drift(&theta, &dtheta);
        check_ceiling("P", &momentum)?;
        check_ceiling("beta", &drift)?;
        Ok((
            Self {
                theta,
                dtheta,
                drift,
            },
            momentum,
        ))
    }

    /// A checkpoint's last sample, checked as a step would check it.
    ///
    /// # Errors
    /// [`Error::NonFiniteInput`] or [`Error::Overflow`] for a value a step
    /// would have rejected.
    pub(crate) fn restored<A: Arm<T, N>>(
        arm: &A,
        last: Option<(SVector<T, N>, SVector<T, N>)>,
    ) -> Result<Option<Self>, Error> {
        let Some((theta, dtheta)) = last else {
            return Ok(None);
        };
        check_input("theta", &theta)?;
        check_input("dtheta", &dtheta)?;
        Ok(Some(Self::of(arm, theta, dtheta)?.0))
    }
}

/// Refuses a checkpoint's covariance block `index` unless it is finite and,
/// for a diagonal block, symmetric with a non-negative diagonal.
pub(crate) fn check_covariance<T: Scalar, const R: usize>(
    index: usize,
    block: &SMatrix<T, R, R>,
    diagonal: bool,
) -> Result<(), Error> {
    let finite = block.iter().all(|x| x.is_finite());
    let symmetric = (block - block.transpose()).abs().max() <= T::of(1e-12) * block.abs().max();
    let non_negative = (0..R).all(|i| block[(i, i)] >= T::zero());
    if finite && (!diagonal || (symmetric && non_negative)) {
        Ok(())
    } else {
        Err(Error::InvalidParameter {
            name: "covariance",
            index: Some(index),
            value: block[(0, 0)].to_f64(),
            requirement: "must be the blocks of a finite symmetric covariance",
        })
    }
}

/// What the filter carries between samples: its estimates of d, of the
/// momentum P and of the rate ḋ (zero for the random walk), the previous
/// sample, and the covariance when a period other than the nominal one has
/// moved it off the steady state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KalmanState<T: Scalar, const N: usize> {
    estimate: SVector<T, N>,
    momentum: SVector<T, N>,
    rate: SVector<T, N>,
    last: Option<KalmanSample<T, N>>,
    covariance: Option<[Matrix3<T>; N]>,
}

impl<T: Scalar, const N: usize> KalmanState<T, N> {
    /// The filtered momentum P̂ = M(q) q̇ at the last sample, N·m·s (the
    /// measured one until a period has been filtered).
    pub fn momentum(&self) -> SVector<T, N> {
        self.momentum
    }

    /// The estimated rate of the disturbance, ḋ̂, N·m/s (zero for the
    /// random walk).
    pub fn rate(&self) -> SVector<T, N> {
        self.rate
    }

    /// The posterior covariance of each channel (in the filter's normalized
    /// coordinates) while it differs from the steady state; `None` at the
    /// steady state, where the fixed gain applies.
    pub fn covariance(&self) -> Option<&[Matrix3<T>; N]> {
        self.covariance.as_ref()
    }
}

held_sample_state!(KalmanState);

/// The disturbance Kalman filter (docs/theory.md §13).
///
/// # Model
///
/// On the generalized momentum P = M(q) q̇, whose rate is
/// Ṗ = τ + d − β with β = g − Cᵀ q̇ (the momentum observer's identity),
///
/// ```text
/// Ṗ = d + (τ − β),   ḋ = w              (random walk)
/// Ṗ = d + (τ − β),   ḋ = r,   ṙ = w     (integrated random walk)
/// ```
///
/// with w white of intensity diag(σ_w²), measured through
/// z = M(q) θ̇_measured = P + M v, v the velocity noise of covariance
/// diag(σ_v²).
///
/// # Discretization
///
/// Exact for u held over the period: Van Loan's block exponential of
/// [[−F, G Wc Gᵀ], [0, Fᵀ]] h gives Φ = e^(F h) and the process noise
/// Q = ∫₀ʰ e^(F s) G Wc Gᵀ e^(Fᵀ s) ds. F is nilpotent here, so both series
/// end and are written in closed form: for the random walk
/// Φ = [[1, h], [0, 1]], Q = σ_w² [[h³/3, h²/2], [h²/2, h]]; for the
/// integrated random walk Φ = [[1, h, h²/2], [0, 1, h], [0, 0, 1]] and
/// Q = σ_w² [[h⁵/20, h⁴/8, h³/6], [h⁴/8, h³/3, h²/2], [h³/6, h²/2, h]]. The
/// known input enters the momentum as h u − (h/2)(β_k + β_{k−1}), β by the
/// trapezoid as in the momentum observer.
///
/// # Steady-state gain
///
/// The measurement noise M R M depends on the configuration; it is taken at
/// a reference configuration q_ref, R̄ = M(q_ref) diag(σ_v²) M(q_ref), so
/// that the gain is fixed (docs/theory.md §13 measures what a gain per
/// configuration would add). A congruence T = Vᵀ diag(σ_w)⁻¹, with
/// V Λ Vᵀ = diag(σ_w)⁻¹ R̄ diag(σ_w)⁻¹, makes the process noise the identity
/// and the measurement noise Λ, so the 2N- or 3N-state filter splits into N
/// filters of one measured state, each solved once by
/// the doubling algorithm (`numerics/riccati.rs`) on the period-normalized
/// system. A step is then
///
/// ```text
/// x⁻ = Φ x̂ + (h u − (h/2)(β_k + β_{k−1})) e₁,   ν = P_k − P⁻,
/// x̂ = x⁻ + T⁻¹ (K ∘ T ν)           (K per channel and state)
/// ```
///
/// three N×N products more than the momentum observer.
///
/// A period other than the nominal one moves the covariance off the steady
/// state: that step, and the steps after it until the covariance is back
/// within 10⁻⁹ of the steady one, are full Kalman steps that carry it
/// (about 60 flops a joint more). The filter is then the exact time-varying
/// Kalman filter of its model over any sequence of periods, and so stable
/// for every one: eᵀ Π⁻¹ e never grows. (A fixed gain re-used at a period
/// much shorter than the nominal one is not: repeated periods of h/100 make
/// the integrated random walk's error grow.)
#[derive(Debug, Clone)]
pub struct Kalman<T: Scalar, A: Arm<T, N>, const N: usize> {
    arm: A,
    noise: KalmanNoise<T, N>,
    reference: SVector<T, N>,
    h: T,
    to_channels: SMatrix<T, N, N>,
    from_channels: SMatrix<T, N, N>,
    /// The measurement noise of each channel over the period-normalized
    /// process noise, λ_i / h^(2m−1).
    noise_ratio: SVector<T, N>,
    /// The steady-state posterior covariance of each channel, in the
    /// period-normalized coordinates (P, h d, h² ḋ) over h^(2m−1).
    posterior: [Matrix3<T>; N],
    nominal: KalmanGains<T, N>,
    fastest: T,
}

/// The gain of each channel for one period, in physical units: on P, on d
/// (1/s) and on ḋ (1/s²).
#[derive(Debug, Clone, Copy)]
struct KalmanGains<T: Scalar, const N: usize> {
    momentum: SVector<T, N>,
    disturbance: SVector<T, N>,
    rate: SVector<T, N>,
}

/// Φ over a period ρ h in the coordinates normalized by h (the random
/// walk's unused third state stays apart).
fn transition<T: Scalar>(model: DisturbanceModel, rho: T) -> Matrix3<T> {
    chain_transition(model.order() as usize, rho)
}

/// Van Loan's Q over a period ρ h for a unit intensity, in the coordinates
/// normalized by h and over h^(2m−1): for the random walk
/// [[ρ³/3, ρ²/2], [ρ²/2, ρ]], for the integrated random walk
/// [[ρ⁵/20, ρ⁴/8, ρ³/6], [ρ⁴/8, ρ³/3, ρ²/2], [ρ³/6, ρ²/2, ρ]].
fn process_noise<T: Scalar>(model: DisturbanceModel, rho: T) -> Matrix3<T> {
    chain_process_noise(model.order() as usize, rho)
}

/// The gain (normalized) of one update whose prior covariance is `prior`,
/// and the posterior covariance it leaves.
fn update_gain<T: Scalar>(prior: &Matrix3<T>, ratio: T) -> (Vector3<T>, Matrix3<T>) {
    let k = prior.column(0) / (prior[(0, 0)] + ratio);
    let posterior = prior - k * prior.row(0);
    (k, (posterior + posterior.transpose()) * T::of(0.5))
}

impl<T: Scalar, A: Arm<T, N>, const N: usize> Kalman<T, A, N> {
    /// The filter for `arm` with `noise` at nominal sample time `h` (s),
    /// its measurement noise taken at the configuration `reference`
    /// ([`Arm::reference_configuration`] is a sensible one).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `"velocity_noise"` or
    /// `"disturbance_rate"` and the joint for a value not finite and > 0,
    /// or `"velocity_noise"` when the ratio of the noises is beyond what f64
    /// can solve for; `"reference"` for a non-finite configuration;
    /// [`Error::InvalidSampleTime`] for `h` not finite and > 0.
    pub fn new(
        arm: A,
        noise: KalmanNoise<T, N>,
        reference: SVector<T, N>,
        h: T,
    ) -> Result<Self, Error> {
        require_each("velocity_noise", &noise.velocity_noise, require_positive)?;
        require_each(
            "disturbance_rate",
            &noise.disturbance_rate,
            require_positive,
        )?;
        check_input("reference", &reference)?;
        let h = check_sample_time(h)?;
        let model = noise.model;
        let inertia = arm.inertia(&reference);
        let measured = inertia
            * SMatrix::<T, N, N>::from_diagonal(
                &noise.velocity_noise.component_mul(&noise.velocity_noise),
            )
            * inertia;
        let scale = noise.disturbance_rate.map(|s| T::one() / s);
        let whitened = SMatrix::<T, N, N>::from_diagonal(&scale)
            * measured
            * SMatrix::<T, N, N>::from_diagonal(&scale);
        let (lambda, v) = symmetric_eigen(&whitened);
        let to_channels = v.transpose() * SMatrix::<T, N, N>::from_diagonal(&scale);
        let from_channels = SMatrix::<T, N, N>::from_diagonal(&noise.disturbance_rate) * v;
        let normalizer = h.powi(2 * model.order() - 1);
        let a = transition(model, T::one());
        let q = process_noise(model, T::one());
        let mut noise_ratio = SVector::zeros();
        let mut posterior = [Matrix3::zeros(); N];
        let mut nominal = KalmanGains {
            momentum: SVector::zeros(),
            disturbance: SVector::zeros(),
            rate: SVector::zeros(),
        };
        let mut fastest = T::zero();
        for i in 0..N {
            let ratio = lambda[i] / normalizer;
            let unsolvable = Error::InvalidParameter {
                name: "velocity_noise",
                index: Some(i),
                value: noise.velocity_noise[i].to_f64(),
                requirement: "with this disturbance_rate and dt, the filter's Riccati \
                              equation has no solution in floating point",
            };
            if !(ratio > T::zero() && ratio.is_finite()) {
                return Err(unsolvable);
            }
            let prior = filter_riccati(&a, &q, ratio).ok_or(unsolvable)?;
            let (k, post) = update_gain(&prior, ratio);
            noise_ratio[i] = ratio;
            posterior[i] = post;
            nominal.momentum[i] = k[0];
            nominal.disturbance[i] = k[1] / h;
            nominal.rate[i] = k[2] / (h * h);
            // det((I − K e₁ᵀ) Φ) = 1 − K_P bounds the slowest contraction of
            // the error from below, so −ln(1 − K_P)/h bounds its fastest rate.
            fastest = fastest.max(-(-k[0]).ln_1p() / h);
        }
        Ok(Self {
            arm,
            noise,
            reference,
            h,
            to_channels,
            from_channels,
            noise_ratio,
            posterior,
            nominal,
            fastest,
        })
    }

    /// The noise it was built for.
    pub fn noise(&self) -> &KalmanNoise<T, N> {
        &self.noise
    }

    /// The configuration at which the measurement noise was taken.
    pub fn reference(&self) -> &SVector<T, N> {
        &self.reference
    }

    /// The steady-state gains at the nominal period, per channel of the
    /// decoupled filter: on the momentum (dimensionless), on d (1/s) and on
    /// ḋ (1/s²).
    pub fn steady_gains(&self) -> (SVector<T, N>, SVector<T, N>, SVector<T, N>) {
        let g = &self.nominal;
        (g.momentum, g.disturbance, g.rate)
    }

    /// Block (i, j) of the steady-state posterior covariance in physical
    /// coordinates, over the states (P, d, ḋ) numbered 0, 1, 2: each
    /// channel's normalized covariance scaled back by h^(2m − 1 − i − j)
    /// and taken through T⁻¹, T⁻¹ diag(·) T⁻ᵀ.
    fn steady_block(&self, i: usize, j: usize) -> SMatrix<T, N, N> {
        let power = 2 * self.noise.model.order() as usize - 1 - i - j;
        // A product of h's, not powi: the random walk's blocks stay the
        // bit-identical h·h·h, h·h and h they have always been.
        let scale = (0..power).fold(T::one(), |s, _| s * self.h);
        let diagonal = SVector::<T, N>::from_fn(|c, _| self.posterior[c][(i, j)] * scale);
        self.from_channels * SMatrix::from_diagonal(&diagonal) * self.from_channels.transpose()
    }

    /// The steady-state posterior covariance of the random-walk filter in
    /// physical coordinates, as the blocks [Π_PP, Π_Pd, Π_dd] of the 2N×2N
    /// matrix over (P, d).
    pub(crate) fn steady_blocks(&self) -> [SMatrix<T, N, N>; 3] {
        [(0, 0), (0, 1), (1, 1)].map(|(i, j)| self.steady_block(i, j))
    }

    /// The steady-state posterior covariance of the integrated-random-walk
    /// filter in physical coordinates, as the upper blocks
    /// [Π_PP, Π_Pd, Π_Pr, Π_dd, Π_dr, Π_rr] of the 3N×3N matrix over
    /// (P, d, r = ḋ).
    pub(crate) fn integrated_steady_blocks(&self) -> [SMatrix<T, N, N>; 6] {
        [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)].map(|(i, j)| self.steady_block(i, j))
    }

    /// The gains of one exact Kalman step over a period `h` from the
    /// posterior covariance `from`, and the covariance it leaves: `None` once
    /// that is back at the steady state.
    fn gains_for(
        &self,
        h: T,
        from: &[Matrix3<T>; N],
    ) -> (KalmanGains<T, N>, Option<[Matrix3<T>; N]>) {
        let rho = h / self.h;
        let a = transition(self.noise.model, rho);
        let q = process_noise(self.noise.model, rho);
        let mut g = self.nominal;
        let mut posterior = *from;
        let mut settled = true;
        for i in 0..N {
            let prior = a * from[i] * a.transpose() + q;
            let (k, post) = update_gain(&prior, self.noise_ratio[i]);
            g.momentum[i] = k[0];
            g.disturbance[i] = k[1] / self.h;
            g.rate[i] = k[2] / (self.h * self.h);
            let steady = &self.posterior[i];
            settled &= (post - steady).abs().max() <= T::of(1e-9) * steady.abs().max();
            posterior[i] = post;
        }
        (g, if settled { None } else { Some(posterior) })
    }

    /// The state after a first sample: P̂ is the measured momentum.
    fn first(&self, state: &KalmanState<T, N>, momentum: SVector<T, N>) -> KalmanState<T, N> {
        KalmanState {
            momentum,
            last: None,
            ..*state
        }
    }
}

impl<T: Scalar, A: Arm<T, N>, const N: usize> Design<T, N> for Kalman<T, A, N> {
    type Arm = A;
    type State = KalmanState<T, N>;

    fn arm(&self) -> &A {
        &self.arm
    }

    #[inline]
    fn sample_time(&self) -> T {
        self.h
    }

    fn fresh(&self, estimate: SVector<T, N>) -> KalmanState<T, N> {
        KalmanState {
            estimate,
            momentum: SVector::zeros(),
            rate: SVector::zeros(),
            last: None,
            covariance: None,
        }
    }

    /// Every period gets an exact Kalman step, so every period is taken.
    #[inline]
    fn check_period(&self, _h: T) -> Result<(), Error> {
        Ok(())
    }

    #[inline(always)]
    fn update(
        &self,
        state: &KalmanState<T, N>,
        sample: &Sample<T, N>,
        h: T,
    ) -> Result<Update<KalmanState<T, N>, T>, Error> {
        let (now, momentum) = KalmanSample::of(&self.arm, sample.theta, sample.dtheta)?;
        let drift = now.drift;
        let mut next = match state.last {
            None => self.first(state, momentum),
            Some(last) => {
                let other;
                let (gains, covariance) = match (&state.covariance, h == self.h) {
                    (None, true) => (&self.nominal, None),
                    (from, _) => {
                        let (g, c) = self.gains_for(h, from.as_ref().unwrap_or(&self.posterior));
                        other = g;
                        (&other, c)
                    }
                };
                let known = sample.u * h - (drift + last.drift) * (h * T::of(0.5));
                let predicted_momentum =
                    state.momentum + state.estimate * h + state.rate * (h * h * T::of(0.5)) + known;
                let predicted_estimate = state.estimate + state.rate * h;
                let innovation = self.to_channels * (momentum - predicted_momentum);
                let filtered_rate = if self.noise.model == DisturbanceModel::RandomWalk {
                    state.rate
                } else {
                    state.rate + self.from_channels * innovation.component_mul(&gains.rate)
                };
                let next = KalmanState {
                    momentum: predicted_momentum
                        + self.from_channels * innovation.component_mul(&gains.momentum),
                    estimate: predicted_estimate
                        + self.from_channels * innovation.component_mul(&gains.disturbance),
                    rate: filtered_rate,
                    last: None,
                    covariance,
                };
                check_ceiling("P_hat", &next.momentum)?;
                check_ceiling("rate", &next.rate)?;
                next
            }
        };
        next.last = Some(now);
        Ok(Update {
            state: next,
            lambda_h: self.fastest * h,
        })
    }

    fn max_error_eigenvalue(&self) -> T {
        self.fastest
    }
}

/// The disturbance Kalman filter under the guard.
pub type KalmanObserver<T, A, const N: usize> = Observer<T, Kalman<T, A, N>, N>;

impl<T: Scalar, A: Arm<T, N>, const N: usize> Observer<T, Kalman<T, A, N>, N> {
    /// The Kalman filter for `arm` with `noise` at nominal sample time `h`
    /// (s), starting from d̂ = 0; see [`Kalman::new`].
    ///
    /// # Errors
    /// As [`Kalman::new`].
    pub fn kalman(
        arm: A,
        noise: KalmanNoise<T, N>,
        reference: SVector<T, N>,
        h: T,
    ) -> Result<Self, Error> {
        Ok(Self::from_design(Kalman::new(arm, noise, reference, h)?))
    }

    /// A state from its parts (for serialization): the estimate, the last
    /// sample and the carried input as [`ObserverState`] gives them, and the
    /// filter's own P̂ and ḋ̂ ([`KalmanState::momentum`],
    /// [`KalmanState::rate`]) and its covariance
    /// ([`KalmanState::covariance`]); β at the last sample is recomputed.
    ///
    /// # Errors
    /// [`Error::NonFiniteInput`] or [`Error::Overflow`] for a value a step
    /// would have rejected.
    pub fn state_from_parts(
        &self,
        estimate: SVector<T, N>,
        last: Option<(SVector<T, N>, SVector<T, N>)>,
        input: Option<SVector<T, N>>,
        filter: (SVector<T, N>, SVector<T, N>),
        covariance: Option<[Matrix3<T>; N]>,
    ) -> Result<ObserverState<KalmanState<T, N>, T, N>, Error> {
        check_input("estimate", &estimate)?;
        let (momentum, rate) = filter;
        check_input("momentum", &momentum)?;
        check_input("rate", &rate)?;
        if let Some(c) = &covariance {
            for (i, p) in c.iter().enumerate() {
                check_covariance(i, p, true)?;
            }
        }
        let last = KalmanSample::restored(self.arm(), last)?;
        if let Some(u) = &input {
            check_input("input", u)?;
        }
        Ok(ObserverState::new(
            KalmanState {
                estimate,
                momentum,
                rate,
                last,
                covariance,
            },
            input,
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::TwoLinkArm;

    fn filter(model: DisturbanceModel) -> Kalman<f64, TwoLinkArm<f64>, 2> {
        let noise = KalmanNoise {
            velocity_noise: SVector::from([0.01, 0.02]),
            disturbance_rate: SVector::from([5.0, 2.0]),
            model,
        };
        Kalman::new(TwoLinkArm::default(), noise, SVector::zeros(), 1e-3).unwrap()
    }

    #[test]
    fn a_nominal_period_from_the_steady_posterior_gives_the_steady_gain() {
        for model in DisturbanceModel::ALL {
            let k = filter(model);
            let (again, covariance) = k.gains_for(1e-3, &k.posterior);
            assert!(
                covariance.is_none(),
                "{model:?}: it stays at the steady state"
            );
            for i in 0..2 {
                let rel = |a: f64, b: f64| (a - b).abs() / b.abs().max(1e-300);
                assert!(rel(again.momentum[i], k.nominal.momentum[i]) < 1e-12);
                assert!(rel(again.disturbance[i], k.nominal.disturbance[i]) < 1e-12);
                assert!(rel(again.rate[i], k.nominal.rate[i]) < 1e-9 || model.order() == 2);
            }
        }
    }

    /// The Kalman filter's Lyapunov function V = eᵀ Π⁻¹ e of the error of
    /// its own model (no noise), over a sequence of periods from h/1000 to
    /// 1000 h drawn at random: it must never grow. (With a fixed gain at the
    /// short periods it does.)
    #[test]
    fn the_error_never_grows_over_any_periods() {
        for model in DisturbanceModel::ALL {
            let k = filter(model);
            let m = model.order() as usize;
            for i in 0..2 {
                let mut covariance = k.posterior;
                let mut e = Vector3::new(1.0, -2.0, if m == 3 { 0.5 } else { 0.0 });
                let lyapunov = |p: &Matrix3<f64>, e: &Vector3<f64>| {
                    let p = p.view((0, 0), (m, m)).clone_owned();
                    let e = e.rows(0, m).clone_owned();
                    (e.transpose() * p.try_inverse().unwrap() * e)[(0, 0)]
                };
                let mut v = lyapunov(&covariance[i], &e);
                let mut log_decay = 0.0;
                let mut seed: u64 = 0x9E37_79B9_7F4A_7C15;
                for _ in 0..20_000 {
                    seed = seed
                        .wrapping_mul(6364136223846793005)
                        .wrapping_add(1442695040888963407);
                    let uniform = (seed >> 11) as f64 / (1u64 << 53) as f64;
                    let rho = 10f64.powf(6.0 * uniform - 3.0);
                    let (g, c) = k.gains_for(rho * 1e-3, &covariance);
                    covariance = c.unwrap_or(k.posterior);
                    let gain =
                        Vector3::new(g.momentum[i], g.disturbance[i] * 1e-3, g.rate[i] * 1e-6);
                    e = (Matrix3::identity() - gain * Vector3::x().transpose())
                        * transition(model, rho)
                        * e;
                    let next = lyapunov(&covariance[i], &e);
                    assert!(
                        next <= v * (1.0 + 1e-9),
                        "{model:?} channel {i}: {v} -> {next}"
                    );
                    // Rescaled (V is quadratic in e) to stay clear of underflow.
                    log_decay += (next / v).ln();
                    e /= next.sqrt();
                    v = 1.0;
                }
                assert!(
                    log_decay < -1e6f64.ln(),
                    "{model:?} channel {i}: {log_decay}"
                );
            }
        }
    }

    #[test]
    fn refuses_noise_that_is_not_positive_by_name_and_joint() {
        let mut noise = KalmanNoise {
            velocity_noise: SVector::from([0.01, 0.0]),
            disturbance_rate: SVector::from([1.0, 1.0]),
            model: DisturbanceModel::RandomWalk,
        };
        let e = Kalman::new(TwoLinkArm::default(), noise, SVector::zeros(), 1e-3).unwrap_err();
        assert_eq!((e.argument(), e.joint()), (Some("velocity_noise"), Some(1)));
        noise.velocity_noise[1] = 0.01;
        noise.disturbance_rate[0] = f64::NAN;
        let e = Kalman::new(TwoLinkArm::default(), noise, SVector::zeros(), 1e-3).unwrap_err();
        assert_eq!(
            (e.argument(), e.joint()),
            (Some("disturbance_rate"), Some(0))
        );
    }
}

//! The disturbance Kalman filter with its measurement noise taken at every
//! sample's configuration: the time-varying filter, carrying its covariance.

use core::fmt::Debug;

use nalgebra::{SMatrix, SVector};

use crate::Scalar;
use crate::error::{Error, check_ceiling, check_input};
use crate::model::Arm;
use crate::numerics::cholesky::{cholesky_or_failing_pivot, inverse_from_cholesky};
use crate::observer::design::held_sample_state;
use crate::observer::kalman::{KalmanSample, check_covariance};
use crate::observer::{
    Design, DisturbanceModel, Kalman, KalmanNoise, Observer, ObserverState, Sample, Update,
};

mod sealed {
    /// Keeps [`super::TrackedCovariance`] to the two layouts below.
    pub trait Sealed {}
    impl<T, const N: usize> Sealed for [nalgebra::SMatrix<T, N, N>; 3] {}
    impl<T, const N: usize> Sealed for [nalgebra::SMatrix<T, N, N>; 6] {}
}

/// The covariance a filter per configuration carries, which fixes its model
/// of d: a type, so that each model's state holds exactly its own blocks
/// and the random walk's step is the same code whether or not the
/// integrated random walk exists.
///
/// - `[SMatrix<T, N, N>; 3]`, the random walk: [Π_PP, Π_Pd, Π_dd] over
///   (P, d);
/// - `[SMatrix<T, N, N>; 6]`, the integrated random walk:
///   [Π_PP, Π_Pd, Π_Pr, Π_dd, Π_dr, Π_rr] over (P, d, r = ḋ).
///
/// The blocks are the upper triangle of the symmetric 2N×2N or 3N×3N
/// matrix, by block rows; the lower triangle is their transpose. Sealed:
/// these are the only two.
pub trait TrackedCovariance<T: Scalar, const N: usize>:
    sealed::Sealed + Copy + PartialEq + Debug
{
    /// The model of d this is the covariance of.
    const MODEL: DisturbanceModel;
    /// What the state holds of ḋ̂: nothing for the random walk, the
    /// N-vector for the integrated random walk.
    type Rate: Copy + PartialEq + Debug;

    /// [`Kalman`]'s steady-state posterior covariance.
    #[doc(hidden)]
    fn steady<A: Arm<T, N>>(steady: &Kalman<T, A, N>) -> Self;

    /// What the state holds of the rate `rate` (nothing for the random
    /// walk).
    #[doc(hidden)]
    fn rate_of(rate: SVector<T, N>) -> Self::Rate;

    /// The rate estimate ḋ̂ it holds (zero for the random walk).
    #[doc(hidden)]
    fn rate_vector(rate: &Self::Rate) -> SVector<T, N>;

    /// Refuses a checkpoint's blocks unless they are finite and the
    /// diagonal ones symmetric with a non-negative diagonal.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `"covariance"` and the block.
    #[doc(hidden)]
    fn check(&self) -> Result<(), Error>;

    /// [`Design::update`] of the filter `design` for this model: one exact
    /// Kalman step from `state` over a period `h` (see [`TrackingKalman`]).
    /// Each model writes its whole step, so that the random walk's is the
    /// one it was before the integrated random walk existed, to the
    /// instruction.
    ///
    /// # Errors
    /// As [`Design::update`]: [`Error::SingularInertia`] for an innovation
    /// covariance that is not positive definite or a covariance that is not
    /// finite; [`Error::Overflow`] for a P, β, P̂ (or ḋ̂) beyond the
    /// arithmetic's range.
    #[doc(hidden)]
    fn update<A: Arm<T, N>>(
        design: &TrackingKalman<T, A, N, Self>,
        state: &TrackingKalmanState<T, N, Self>,
        sample: &Sample<T, N>,
        h: T,
    ) -> Result<Update<TrackingKalmanState<T, N, Self>, T>, Error>;
}

/// The symmetric part of a diagonal block, which rounding leaves slightly
/// asymmetric after an update.
#[inline(always)]
fn symmetric<T: Scalar, const N: usize>(m: SMatrix<T, N, N>) -> SMatrix<T, N, N> {
    (m + m.transpose()) * T::of(0.5)
}

/// The state after a first sample: P̂ is the measured momentum `momentum`
/// and nothing else moves.
#[inline(always)]
fn first<T: Scalar, const N: usize, C: TrackedCovariance<T, N>>(
    state: &TrackingKalmanState<T, N, C>,
    momentum: SVector<T, N>,
    now: KalmanSample<T, N>,
) -> TrackingKalmanState<T, N, C> {
    TrackingKalmanState {
        momentum,
        last: Some(now),
        ..*state
    }
}

/// M diag(σ_v²) M at θ, the diagonal applied as a column scaling.
#[inline(always)]
fn measurement_noise<T: Scalar, A: Arm<T, N>, const N: usize>(
    arm: &A,
    theta: &SVector<T, N>,
    velocity_variance: &SVector<T, N>,
) -> SMatrix<T, N, N> {
    let inertia = arm.inertia(theta);
    let mut scaled = inertia;
    for (mut column, &v) in scaled.column_iter_mut().zip(velocity_variance.iter()) {
        column *= v;
    }
    scaled * inertia
}

/// Checks each block, `diagonal[b]` telling whether block b is one of Π's
/// diagonal blocks (the off-diagonal ones are neither symmetric nor signed).
fn check_blocks<T: Scalar, const N: usize>(
    blocks: &[SMatrix<T, N, N>],
    diagonal: &[bool],
) -> Result<(), Error> {
    for (b, (block, &d)) in blocks.iter().zip(diagonal).enumerate() {
        check_covariance(b, block, d)?;
    }
    Ok(())
}

impl<T: Scalar, const N: usize> TrackedCovariance<T, N> for [SMatrix<T, N, N>; 3] {
    const MODEL: DisturbanceModel = DisturbanceModel::RandomWalk;
    type Rate = ();

    fn steady<A: Arm<T, N>>(steady: &Kalman<T, A, N>) -> Self {
        steady.steady_blocks()
    }

    #[inline]
    fn rate_of(_rate: SVector<T, N>) {}

    #[inline]
    fn rate_vector(_rate: &()) -> SVector<T, N> {
        SVector::zeros()
    }

    fn check(&self) -> Result<(), Error> {
        check_blocks(self, &[true, false, true])
    }

    #[inline(always)]
    fn update<A: Arm<T, N>>(
        design: &TrackingKalman<T, A, N, Self>,
        state: &TrackingKalmanState<T, N, Self>,
        sample: &Sample<T, N>,
        h: T,
    ) -> Result<Update<TrackingKalmanState<T, N, Self>, T>, Error> {
        let arm = design.steady.arm();
        let (now, momentum) = KalmanSample::of(arm, sample.theta, sample.dtheta)?;
        let drift = now.drift;
        let lambda_h = design.steady.max_error_eigenvalue() * h;
        let Some(last) = state.last else {
            return Ok(Update {
                state: first(state, momentum, now),
                lambda_h,
            });
        };
        let w = &design.intensity;
        let [pp, pd, dd] = &state.covariance;
        let prior_pp = pp + (pd + pd.transpose()) * h + dd * (h * h) + w * (h * h * h / T::of(3.0));
        let prior_pd = pd + dd * h + w * (h * h * T::of(0.5));
        let prior_dd = dd + w * h;
        let measurement = measurement_noise(arm, &sample.theta, &design.velocity_variance);
        let innovation_covariance = prior_pp + measurement;
        let factor = cholesky_or_failing_pivot(&innovation_covariance, T::zero())
            .map_err(|_| Error::SingularInertia)?;
        let inverse = inverse_from_cholesky(&factor);
        let gain_p = prior_pp * inverse;
        let gain_d = prior_pd.transpose() * inverse;
        let known = sample.u * h - (drift + last.drift) * (h * T::of(0.5));
        let predicted = state.momentum + state.estimate * h + known;
        let innovation = momentum - predicted;
        let next_momentum = predicted + gain_p * innovation;
        let next_estimate = state.estimate + gain_d * innovation;
        check_ceiling("P_hat", &next_momentum)?;
        let covariance = [
            symmetric(prior_pp - gain_p * prior_pp),
            prior_pd - gain_p * prior_pd,
            symmetric(prior_dd - gain_d * prior_pd),
        ];
        // A covariance that overflowed is refused, not carried into every
        // later step.
        for block in &covariance {
            if !block.iter().all(|x| x.is_finite()) {
                return Err(Error::SingularInertia);
            }
        }
        Ok(Update {
            state: TrackingKalmanState {
                estimate: next_estimate,
                momentum: next_momentum,
                rate: (),
                covariance,
                last: Some(now),
            },
            lambda_h,
        })
    }
}

impl<T: Scalar, const N: usize> TrackedCovariance<T, N> for [SMatrix<T, N, N>; 6] {
    const MODEL: DisturbanceModel = DisturbanceModel::IntegratedRandomWalk;
    type Rate = SVector<T, N>;

    fn steady<A: Arm<T, N>>(steady: &Kalman<T, A, N>) -> Self {
        steady.integrated_steady_blocks()
    }

    #[inline]
    fn rate_of(rate: SVector<T, N>) -> SVector<T, N> {
        rate
    }

    #[inline]
    fn rate_vector(rate: &SVector<T, N>) -> SVector<T, N> {
        *rate
    }

    fn check(&self) -> Result<(), Error> {
        check_blocks(self, &[true, false, false, true, false, true])
    }

    #[inline(always)]
    fn update<A: Arm<T, N>>(
        design: &TrackingKalman<T, A, N, Self>,
        state: &TrackingKalmanState<T, N, Self>,
        sample: &Sample<T, N>,
        h: T,
    ) -> Result<Update<TrackingKalmanState<T, N, Self>, T>, Error> {
        let arm = design.steady.arm();
        let (now, measured) = KalmanSample::of(arm, sample.theta, sample.dtheta)?;
        let lambda_h = design.steady.max_error_eigenvalue() * h;
        let Some(last) = state.last else {
            return Ok(Update {
                state: first(state, measured, now),
                lambda_h,
            });
        };
        let w = &design.intensity;
        let (momentum, estimate, rate) = (state.momentum, state.estimate, state.rate);
        let [pp, pd, pr, dd, dr, rr] = &state.covariance;
        let h2 = h * h;
        let h3 = h2 * h;
        let h4 = h2 * h2;
        let half = T::of(0.5);
        // Φ Π Φᵀ expanded: each diagonal block a sum of exactly symmetric
        // terms, so that S needs no symmetrizing.
        let prior_pp = pp
            + (pd + pd.transpose()) * h
            + (pr + pr.transpose()) * (h2 * half)
            + dd * h2
            + (dr + dr.transpose()) * (h3 * half)
            + rr * (h4 * T::of(0.25))
            + w * (h4 * h / T::of(20.0));
        let prior_pd = pd
            + pr * h
            + dd * h
            + dr * h2
            + dr.transpose() * (h2 * half)
            + rr * (h3 * half)
            + w * (h4 / T::of(8.0));
        let prior_pr = pr + dr * h + rr * (h2 * half) + w * (h3 / T::of(6.0));
        let prior_dd = dd + (dr + dr.transpose()) * h + rr * h2 + w * (h3 / T::of(3.0));
        let prior_dr = dr + rr * h + w * (h2 * half);
        let prior_rr = rr + w * h;
        let measurement = measurement_noise(arm, &sample.theta, &design.velocity_variance);
        let innovation_covariance = prior_pp + measurement;
        let factor = cholesky_or_failing_pivot(&innovation_covariance, T::zero())
            .map_err(|_| Error::SingularInertia)?;
        let inverse = inverse_from_cholesky(&factor);
        let gain_p = prior_pp * inverse;
        let gain_d = prior_pd.transpose() * inverse;
        let gain_r = prior_pr.transpose() * inverse;
        let known = sample.u * h - (now.drift + last.drift) * (h * half);
        let predicted = momentum + estimate * h + rate * (h2 * half) + known;
        let innovation = measured - predicted;
        let next_momentum = predicted + gain_p * innovation;
        let next_estimate = estimate + rate * h + gain_d * innovation;
        let next_rate = rate + gain_r * innovation;
        check_ceiling("P_hat", &next_momentum)?;
        check_ceiling("rate", &next_rate)?;
        let covariance = [
            symmetric(prior_pp - gain_p * prior_pp),
            prior_pd - gain_p * prior_pd,
            prior_pr - gain_p * prior_pr,
            symmetric(prior_dd - gain_d * prior_pd),
            prior_dr - gain_d * prior_pr,
            symmetric(prior_rr - gain_r * prior_pr),
        ];
        // As for the random walk.
        for block in &covariance {
            if !block.iter().all(|x| x.is_finite()) {
                return Err(Error::SingularInertia);
            }
        }
        Ok(Update {
            state: TrackingKalmanState {
                estimate: next_estimate,
                momentum: next_momentum,
                rate: next_rate,
                covariance,
                last: Some(now),
            },
            lambda_h,
        })
    }
}

/// What the tracking filter carries between samples: d̂, P̂, ḋ̂ for the
/// integrated random walk, the posterior covariance (its blocks, see
/// [`TrackedCovariance`]), and the previous sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackingKalmanState<
    T: Scalar,
    const N: usize,
    C: TrackedCovariance<T, N> = [SMatrix<T, N, N>; 3],
> {
    estimate: SVector<T, N>,
    momentum: SVector<T, N>,
    rate: C::Rate,
    covariance: C,
    last: Option<KalmanSample<T, N>>,
}

impl<T: Scalar, const N: usize, C: TrackedCovariance<T, N>> TrackingKalmanState<T, N, C> {
    /// The filtered momentum P̂, N·m·s.
    pub fn momentum(&self) -> SVector<T, N> {
        self.momentum
    }

    /// The estimated rate of the disturbance ḋ̂, N·m/s (zero for the
    /// random walk).
    pub fn rate(&self) -> SVector<T, N> {
        C::rate_vector(&self.rate)
    }

    /// The posterior covariance: [Π_PP, Π_Pd, Π_dd] over (P, d) for the
    /// random walk, [Π_PP, Π_Pd, Π_Pr, Π_dd, Π_dr, Π_rr] over (P, d, ḋ) for
    /// the integrated random walk.
    pub fn covariance(&self) -> &C {
        &self.covariance
    }
}

held_sample_state!(TrackingKalmanState, C: TrackedCovariance<T, N>);

/// The state of [`IntegratedTrackingKalman`].
pub type IntegratedTrackingKalmanState<T, const N: usize> =
    TrackingKalmanState<T, N, [SMatrix<T, N, N>; 6]>;

/// The disturbance Kalman filter with its measurement noise
/// M(q_k) diag(σ_v²) M(q_k) taken at every sample (docs/theory.md §13).
/// [`Kalman`] takes it at one reference configuration and keeps a fixed
/// gain; on the Panda this filter is 10–49 % more accurate on five of seven
/// joints, for an N×N Cholesky factor and about 6 N³ flops more a step.
///
/// The same models and exact discretization as [`Kalman`], without the
/// channels. `C` is the model: `[SMatrix<T, N, N>; 3]` (the default) for
/// the random walk, `[SMatrix<T, N, N>; 6]` ([`IntegratedTrackingKalman`])
/// for the integrated random walk.
///
/// # Random walk
///
/// Over (P, d), with Q = diag(σ_w²) ⊗ [[h³/3, h²/2], [h²/2, h]],
///
/// ```text
/// Π⁻_PP = Π_PP + h (Π_Pd + Π_Pdᵀ) + h² Π_dd + (h³/3) W,
/// Π⁻_Pd = Π_Pd + h Π_dd + (h²/2) W,   Π⁻_dd = Π_dd + h W,
/// S = Π⁻_PP + M R M,   K_P = Π⁻_PP S⁻¹,   K_d = Π⁻_Pdᵀ S⁻¹,
/// P̂ = P⁻ + K_P ν,   d̂ = d̂ + K_d ν,   ν = M(q_k) θ̇_k − P⁻,
/// Π_PP = Π⁻_PP − K_P Π⁻_PP,   Π_Pd = Π⁻_Pd − K_P Π⁻_Pd,   Π_dd = Π⁻_dd − K_d Π⁻_Pd.
/// ```
///
/// # Integrated random walk
///
/// Over (P, d, r = ḋ), Φ = [[I, h I, (h²/2) I], [0, I, h I], [0, 0, I]] and
/// Q = W ⊗ [[h⁵/20, h⁴/8, h³/6], [h⁴/8, h³/3, h²/2], [h³/6, h²/2, h]] (Van
/// Loan's, in closed form since F is nilpotent); Π⁻ = Φ Π Φᵀ + Q by blocks,
///
/// ```text
/// Π⁻_PP = Π_PP + h (Π_Pd + Π_Pdᵀ) + (h²/2)(Π_Pr + Π_Prᵀ) + h² Π_dd
///         + (h³/2)(Π_dr + Π_drᵀ) + (h⁴/4) Π_rr + (h⁵/20) W,
/// Π⁻_Pd = Π_Pd + h (Π_Pr + Π_dd) + h² Π_dr + (h²/2) Π_drᵀ + (h³/2) Π_rr + (h⁴/8) W,
/// Π⁻_Pr = Π_Pr + h Π_dr + (h²/2) Π_rr + (h³/6) W,
/// Π⁻_dd = Π_dd + h (Π_dr + Π_drᵀ) + h² Π_rr + (h³/3) W,
/// Π⁻_dr = Π_dr + h Π_rr + (h²/2) W,   Π⁻_rr = Π_rr + h W,
/// ```
///
/// and the same update with one gain more, K_r = Π⁻_Prᵀ S⁻¹:
///
/// ```text
/// P⁻ = P̂ + h d̂ + (h²/2) r̂ + h u − (h/2)(β_k + β_{k−1}),   ν = M(q_k) θ̇_k − P⁻,
/// P̂ = P⁻ + K_P ν,   d̂ = d̂ + h r̂ + K_d ν,   r̂ = r̂ + K_r ν,
/// Π_ij = Π⁻_ij − K_i Π⁻_Pj   (i ≤ j over P, d, r; Π⁻_dP = Π⁻_Pdᵀ …).
/// ```
///
/// The covariance starts at [`Kalman`]'s steady state for the reference
/// configuration. Every period, nominal or not, is an exact Kalman step.
#[derive(Debug, Clone)]
pub struct TrackingKalman<
    T: Scalar,
    A: Arm<T, N>,
    const N: usize,
    C: TrackedCovariance<T, N> = [SMatrix<T, N, N>; 3],
> {
    steady: Kalman<T, A, N>,
    velocity_variance: SVector<T, N>,
    /// W = diag(σ_w²), the intensity of the disturbance's white noise.
    intensity: SMatrix<T, N, N>,
    start: C,
}

/// The tracking filter for the integrated random walk.
pub type IntegratedTrackingKalman<T, A, const N: usize> =
    TrackingKalman<T, A, N, [SMatrix<T, N, N>; 6]>;

impl<T: Scalar, A: Arm<T, N>, const N: usize, C: TrackedCovariance<T, N>>
    TrackingKalman<T, A, N, C>
{
    /// The tracking filter for `arm` with `noise` (its model must be `C`'s)
    /// at nominal sample time `h`, starting from the steady state at
    /// `reference`.
    ///
    /// # Errors
    /// As [`Kalman::new`]; [`Error::InvalidParameter`] naming
    /// `"disturbance"` for a model other than `C`'s.
    pub fn new(
        arm: A,
        noise: KalmanNoise<T, N>,
        reference: SVector<T, N>,
        h: T,
    ) -> Result<Self, Error> {
        if noise.model != C::MODEL {
            return Err(Error::InvalidParameter {
                name: "disturbance",
                index: None,
                value: f64::NAN,
                requirement: "must be the filter's own model: TrackingKalman tracks the random \
                              walk, IntegratedTrackingKalman the integrated random walk",
            });
        }
        let steady = Kalman::new(arm, noise, reference, h)?;
        Ok(Self {
            velocity_variance: noise.velocity_noise.component_mul(&noise.velocity_noise),
            intensity: SMatrix::from_diagonal(
                &noise
                    .disturbance_rate
                    .component_mul(&noise.disturbance_rate),
            ),
            start: C::steady(&steady),
            steady,
        })
    }

    /// The noise it was built for.
    pub fn noise(&self) -> &KalmanNoise<T, N> {
        self.steady.noise()
    }

    /// The configuration of the starting steady state.
    pub fn reference(&self) -> &SVector<T, N> {
        self.steady.reference()
    }
}

impl<T: Scalar, A: Arm<T, N>, const N: usize, C: TrackedCovariance<T, N>> Design<T, N>
    for TrackingKalman<T, A, N, C>
{
    type Arm = A;
    type State = TrackingKalmanState<T, N, C>;

    fn arm(&self) -> &A {
        self.steady.arm()
    }

    #[inline]
    fn sample_time(&self) -> T {
        self.steady.sample_time()
    }

    fn fresh(&self, estimate: SVector<T, N>) -> TrackingKalmanState<T, N, C> {
        TrackingKalmanState {
            estimate,
            momentum: SVector::zeros(),
            rate: C::rate_of(SVector::zeros()),
            covariance: self.start,
            last: None,
        }
    }

    /// Every period gets an exact Kalman step.
    #[inline]
    fn check_period(&self, _h: T) -> Result<(), Error> {
        Ok(())
    }

    fn update(
        &self,
        state: &TrackingKalmanState<T, N, C>,
        sample: &Sample<T, N>,
        h: T,
    ) -> Result<Update<TrackingKalmanState<T, N, C>, T>, Error> {
        C::update(self, state, sample, h)
    }

    /// The steady filter's bound at the reference configuration.
    fn max_error_eigenvalue(&self) -> T {
        self.steady.max_error_eigenvalue()
    }
}

/// The tracking Kalman filter under the guard.
pub type TrackingKalmanObserver<T, A, const N: usize> = Observer<T, TrackingKalman<T, A, N>, N>;

/// The tracking Kalman filter of the integrated random walk under the guard.
pub type IntegratedTrackingKalmanObserver<T, A, const N: usize> =
    Observer<T, IntegratedTrackingKalman<T, A, N>, N>;

impl<T: Scalar, A: Arm<T, N>, const N: usize, C: TrackedCovariance<T, N>>
    Observer<T, TrackingKalman<T, A, N, C>, N>
{
    /// The tracking Kalman filter; see [`TrackingKalman::new`].
    ///
    /// # Errors
    /// As [`TrackingKalman::new`].
    pub fn tracking_kalman(
        arm: A,
        noise: KalmanNoise<T, N>,
        reference: SVector<T, N>,
        h: T,
    ) -> Result<Self, Error> {
        Ok(Self::from_design(TrackingKalman::new(
            arm, noise, reference, h,
        )?))
    }

    /// A state from its parts (for serialization): as [`ObserverState`]
    /// gives them, with the filter's P̂ and what it holds of ḋ̂ (`()` for
    /// the random walk, [`TrackingKalmanState::rate`] for the integrated
    /// one) and its covariance blocks ([`TrackingKalmanState::covariance`]);
    /// β at the last sample is recomputed.
    ///
    /// # Errors
    /// [`Error::NonFiniteInput`] or [`Error::Overflow`] for a value a step
    /// would have rejected; [`Error::InvalidParameter`] naming
    /// `"covariance"` for blocks that are not a covariance.
    pub fn state_from_parts(
        &self,
        estimate: SVector<T, N>,
        last: Option<(SVector<T, N>, SVector<T, N>)>,
        input: Option<SVector<T, N>>,
        filter: (SVector<T, N>, C::Rate),
        covariance: C,
    ) -> Result<ObserverState<TrackingKalmanState<T, N, C>, T, N>, Error> {
        let (momentum, rate) = filter;
        check_input("estimate", &estimate)?;
        check_input("momentum", &momentum)?;
        let rate_vector = C::rate_vector(&rate);
        check_input("rate", &rate_vector)?;
        covariance.check()?;
        let last = KalmanSample::restored(self.arm(), last)?;
        if let Some(u) = &input {
            check_input("input", u)?;
        }
        Ok(ObserverState::new(
            TrackingKalmanState {
                estimate,
                momentum,
                rate,
                covariance,
                last,
            },
            input,
        ))
    }
}

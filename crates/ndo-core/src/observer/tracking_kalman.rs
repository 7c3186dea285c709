//! The disturbance Kalman filter with its measurement noise taken at every
//! sample's configuration: the time-varying filter, carrying its covariance.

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

/// What the tracking filter carries between samples: d̂, P̂, the posterior
/// covariance over (P, d) as its blocks Π_PP, Π_Pd and Π_dd, and the
/// previous sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackingKalmanState<T: Scalar, const N: usize> {
    estimate: SVector<T, N>,
    momentum: SVector<T, N>,
    covariance: [SMatrix<T, N, N>; 3],
    last: Option<KalmanSample<T, N>>,
}

impl<T: Scalar, const N: usize> TrackingKalmanState<T, N> {
    /// The filtered momentum P̂, N·m·s.
    pub fn momentum(&self) -> SVector<T, N> {
        self.momentum
    }

    /// The posterior covariance over (P, d): [Π_PP, Π_Pd, Π_dd].
    pub fn covariance(&self) -> &[SMatrix<T, N, N>; 3] {
        &self.covariance
    }
}

held_sample_state!(TrackingKalmanState);

/// The disturbance Kalman filter with a random-walk disturbance, its
/// measurement noise M(q_k) diag(σ_v²) M(q_k) taken at every sample
/// (docs/theory.md §13). [`Kalman`] takes it at one reference configuration
/// and keeps a fixed gain; on the Panda this filter is 10–49 % more accurate
/// on five of seven joints, for an N×N Cholesky factor and about 6 N³
/// flops more a step.
///
/// The same model and exact discretization as [`Kalman`], without the
/// channels: over (P, d), with Q = diag(σ_w²) ⊗ [[h³/3, h²/2], [h²/2, h]],
///
/// ```text
/// Π⁻_PP = Π_PP + h (Π_Pd + Π_Pdᵀ) + h² Π_dd + (h³/3) W,
/// Π⁻_Pd = Π_Pd + h Π_dd + (h²/2) W,   Π⁻_dd = Π_dd + h W,
/// S = Π⁻_PP + M R M,   K_P = Π⁻_PP S⁻¹,   K_d = Π⁻_Pdᵀ S⁻¹,
/// P̂ = P⁻ + K_P ν,   d̂ = d̂ + K_d ν,   ν = M(q_k) θ̇_k − P⁻,
/// Π_PP = Π⁻_PP − K_P Π⁻_PP,   Π_Pd = Π⁻_Pd − K_P Π⁻_Pd,   Π_dd = Π⁻_dd − K_d Π⁻_Pd.
/// ```
///
/// The covariance starts at [`Kalman`]'s steady state for the reference
/// configuration. Every period, nominal or not, is an exact Kalman step.
#[derive(Debug, Clone)]
pub struct TrackingKalman<T: Scalar, A: Arm<T, N>, const N: usize> {
    steady: Kalman<T, A, N>,
    velocity_variance: SVector<T, N>,
    /// W = diag(σ_w²), the intensity of the disturbance's white noise.
    intensity: SMatrix<T, N, N>,
    start: [SMatrix<T, N, N>; 3],
}

impl<T: Scalar, A: Arm<T, N>, const N: usize> TrackingKalman<T, A, N> {
    /// The tracking filter for `arm` with `noise` (its model must be the
    /// random walk) at nominal sample time `h`, starting from the steady
    /// state at `reference`.
    ///
    /// # Errors
    /// As [`Kalman::new`]; [`Error::InvalidParameter`] naming `"disturbance"`
    /// for the integrated random walk, which it does not track.
    pub fn new(
        arm: A,
        noise: KalmanNoise<T, N>,
        reference: SVector<T, N>,
        h: T,
    ) -> Result<Self, Error> {
        if noise.model != DisturbanceModel::RandomWalk {
            return Err(Error::InvalidParameter {
                name: "disturbance",
                index: None,
                value: f64::NAN,
                requirement: "the filter per configuration models d as a random walk only",
            });
        }
        let steady = Kalman::new(arm, noise, reference, h)?;
        let start = steady.steady_blocks();
        Ok(Self {
            velocity_variance: noise.velocity_noise.component_mul(&noise.velocity_noise),
            intensity: SMatrix::from_diagonal(
                &noise
                    .disturbance_rate
                    .component_mul(&noise.disturbance_rate),
            ),
            start,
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

impl<T: Scalar, A: Arm<T, N>, const N: usize> Design<T, N> for TrackingKalman<T, A, N> {
    type Arm = A;
    type State = TrackingKalmanState<T, N>;

    fn arm(&self) -> &A {
        self.steady.arm()
    }

    #[inline]
    fn sample_time(&self) -> T {
        self.steady.sample_time()
    }

    fn fresh(&self, estimate: SVector<T, N>) -> TrackingKalmanState<T, N> {
        TrackingKalmanState {
            estimate,
            momentum: SVector::zeros(),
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
        state: &TrackingKalmanState<T, N>,
        sample: &Sample<T, N>,
        h: T,
    ) -> Result<Update<TrackingKalmanState<T, N>, T>, Error> {
        let arm = self.steady.arm();
        let (now, momentum) = KalmanSample::of(arm, sample.theta, sample.dtheta)?;
        let drift = now.drift;
        let lambda_h = self.steady.max_error_eigenvalue() * h;
        let Some(last) = state.last else {
            let next = TrackingKalmanState {
                momentum,
                last: Some(now),
                ..*state
            };
            return Ok(Update {
                state: next,
                lambda_h,
            });
        };
        let w = &self.intensity;
        let [pp, pd, dd] = &state.covariance;
        let prior_pp = pp + (pd + pd.transpose()) * h + dd * (h * h) + w * (h * h * h / T::of(3.0));
        let prior_pd = pd + dd * h + w * (h * h * T::of(0.5));
        let prior_dd = dd + w * h;
        let inertia = arm.inertia(&sample.theta);
        // M diag(σ_v²) M, the diagonal applied as a column scaling.
        let mut scaled = inertia;
        for (mut column, &v) in scaled.column_iter_mut().zip(self.velocity_variance.iter()) {
            column *= v;
        }
        let measurement = scaled * inertia;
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
        let symmetric = |m: SMatrix<T, N, N>| (m + m.transpose()) * T::of(0.5);
        let covariance = [
            symmetric(prior_pp - gain_p * prior_pp),
            prior_pd - gain_p * prior_pd,
            symmetric(prior_dd - gain_d * prior_pd),
        ];
        for block in &covariance {
            if !block.iter().all(|x| x.is_finite()) {
                return Err(Error::SingularInertia);
            }
        }
        Ok(Update {
            state: TrackingKalmanState {
                estimate: next_estimate,
                momentum: next_momentum,
                covariance,
                last: Some(now),
            },
            lambda_h,
        })
    }

    /// The steady filter's bound at the reference configuration.
    fn max_error_eigenvalue(&self) -> T {
        self.steady.max_error_eigenvalue()
    }
}

/// The tracking Kalman filter under the guard.
pub type TrackingKalmanObserver<T, A, const N: usize> = Observer<T, TrackingKalman<T, A, N>, N>;

impl<T: Scalar, A: Arm<T, N>, const N: usize> Observer<T, TrackingKalman<T, A, N>, N> {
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

    /// A state from its parts (for serialization): as
    /// [`ObserverState`] gives them, with the filter's P̂ and covariance
    /// blocks [Π_PP, Π_Pd, Π_dd]; β at the last sample is recomputed.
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
        momentum: SVector<T, N>,
        covariance: [SMatrix<T, N, N>; 3],
    ) -> Result<ObserverState<TrackingKalmanState<T, N>, T, N>, Error> {
        check_input("estimate", &estimate)?;
        check_input("momentum", &momentum)?;
        for (b, block) in covariance.iter().enumerate() {
            // Π_Pd is the off-diagonal block: neither symmetric nor signed.
            check_covariance(b, block, b != 1)?;
        }
        let last = KalmanSample::restored(self.arm(), last)?;
        if let Some(u) = &input {
            check_input("input", u)?;
        }
        Ok(ObserverState::new(
            TrackingKalmanState {
                estimate,
                momentum,
                covariance,
                last,
            },
            input,
        ))
    }
}

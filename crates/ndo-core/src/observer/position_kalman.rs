//! The disturbance Kalman filter that measures the joint angles θ as well as
//! the velocities θ̇: on the velocity dynamics, with the disturbance taken as
//! an acceleration, one filter per joint, with a steady-state gain computed
//! once.

use nalgebra::{Matrix2, Matrix4, SMatrix, SVector, Vector2};

use crate::Scalar;
use crate::error::{
    Error, check_ceiling, check_input, check_sample_time, require_each, require_positive,
};
use crate::model::Arm;
use crate::numerics::integrator_chain::{chain_process_noise, chain_transition};
use crate::numerics::riccati::measured_riccati;
use crate::observer::design::held_sample_state;
use crate::observer::kalman::check_covariance;
use crate::observer::{
    Design, DisturbanceModel, KalmanNoise, Observer, ObserverState, Sample, Update,
};

/// What the filter keeps of a sample: θ and θ̇, M(q)⁻¹ and the bias
/// n = C(q, q̇) q̇ + g(q), from which the next period's known acceleration
/// is taken.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PositionSample<T: Scalar, const N: usize> {
    theta: SVector<T, N>,
    dtheta: SVector<T, N>,
    inverse: SMatrix<T, N, N>,
    bias: SVector<T, N>,
}

impl<T: Scalar, const N: usize> PositionSample<T, N> {
    /// The sample (θ, θ̇) on `arm`, and M(q).
    ///
    /// # Errors
    /// [`Error::SingularInertia`] if M(q) cannot be factored;
    /// [`Error::Overflow`] for a bias beyond the arithmetic's range.
    #[inline(always)]
    fn of<A: Arm<T, N>>(
        arm: &A,
        theta: SVector<T, N>,
        dtheta: SVector<T, N>,
    ) -> Result<(Self, SMatrix<T, N, N>), Error> {
        let (inertia, inverse) = arm
            .inertia_and_inverse(&theta)
            .ok_or(Error::SingularInertia)?;
        let bias = arm.bias(&theta, &dtheta);
        check_ceiling("G", &bias)?;
        Ok((
            Self {
                theta,
                dtheta,
                inverse,
                bias,
            },
            inertia,
        ))
    }

    /// The known acceleration M(q)⁻¹ (u − n) at this sample under input u.
    #[inline(always)]
    fn known(&self, u: &SVector<T, N>) -> SVector<T, N> {
        self.inverse * (u - self.bias)
    }
}

/// What the filter carries between samples: d̂, its estimates of θ, θ̇ and
/// (for the integrated random walk) of the disturbance acceleration's rate,
/// the previous sample, and the covariance while a period other than the
/// nominal one has moved it off the steady state.
///
/// The disturbance acceleration â = M(q)⁻¹ d̂ is not stored: it is taken
/// from d̂ at the previous sample, so that an estimate the guard saturates
/// is the one the filter goes on from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PositionKalmanState<T: Scalar, const N: usize> {
    estimate: SVector<T, N>,
    position: SVector<T, N>,
    velocity: SVector<T, N>,
    jerk: SVector<T, N>,
    last: Option<PositionSample<T, N>>,
    covariance: Option<[Matrix4<T>; N]>,
}

impl<T: Scalar, const N: usize> PositionKalmanState<T, N> {
    /// The filtered joint angles θ̂, rad.
    pub fn position(&self) -> SVector<T, N> {
        self.position
    }

    /// The filtered joint velocities θ̇̂, rad/s.
    pub fn velocity(&self) -> SVector<T, N> {
        self.velocity
    }

    /// The estimated rate of the disturbance acceleration, rad/s³ (zero for
    /// the random walk).
    pub fn jerk(&self) -> SVector<T, N> {
        self.jerk
    }

    /// Each joint's posterior covariance (normalized coordinates) while it
    /// differs from the steady state; `None` at the steady state.
    pub fn covariance(&self) -> Option<&[Matrix4<T>; N]> {
        self.covariance.as_ref()
    }
}

held_sample_state!(PositionKalmanState);

/// The disturbance Kalman filter measuring θ and θ̇ (docs/theory.md §14).
///
/// # Model
///
/// On the velocity dynamics q̈ = M(q)⁻¹ (τ + d − n(q, q̇)), n = C q̇ + g,
/// each joint is a chain of integrators driven by the acceleration
/// c = M(q)⁻¹ (u + d − n) of the held input and the disturbance:
///
/// ```text
/// q̇ = v,   v̇ = c,   ḋ = w                  (random walk)
/// q̇ = v,   v̇ = c,   ḋ = r,   ṙ = w         (integrated random walk)
/// ```
///
/// measured through z = (θ, θ̇) with independent white noises σ_q (rad) and
/// σ_v (rad/s). The filter's state per joint is (q, v, a, j) with
/// a = (M(q)⁻¹ d)_i, the disturbance's acceleration, and j its rate. For the
/// gain, the disturbance rate σ_w (N·m/√s, or N·m/s/√s) is taken to the
/// acceleration at the reference configuration,
/// σ_a,i² = (M⁻¹ diag(σ_w²) M⁻¹)_ii at q_ref, and the joints' accelerations
/// are treated as independent: that splits the filter into N filters of 3
/// (or 4) states. The estimate is d̂ = M(q_k) â.
///
/// # Discretization
///
/// The covariance is propagated exactly for the chain (Van Loan, in closed
/// form as F is nilpotent): over a period h, Φ_rc = h^(c−r)/(c−r)! and, for
/// a chain of m states with the noise on the last,
/// Q_ij = σ_a² h^(2m−1−i−j) / ((2m−1−i−j) (m−1−i)! (m−1−j)!). The mean
/// holds d̂ over the period like u, and takes c linear between its values
/// at the two samples, c_{k−1} = M(q_{k−1})⁻¹ (u + d̂ − n_{k−1}) and
/// c_k = M(q_k)⁻¹ (u + d̂ − n_k), with n at the measured θ̇:
///
/// ```text
/// v⁻ = v + (h/2)(c_{k−1} + c_k) + (h²/2) j,
/// q⁻ = q + h v + h² (c_{k−1}/3 + c_k/6) + (h³/6) j,   a⁻ = M(q_k)⁻¹ d̂ + h j.
/// ```
///
/// A constant d is then a constant of the model at any motion: on a swinging
/// 7-joint arm the estimate of one is within 5e-5 N·m (the acceleration
/// M⁻¹ d held instead would lag the configuration by a bandwidth-dependent
/// 1.5e-3 N·m; `tests/position_kalman_observer.rs`).
///
/// # Steady-state gain
///
/// Each joint's Riccati equation, with both states measured, is solved once
/// by doubling (`numerics/riccati.rs`) in the period-normalized coordinates
/// (q, h v, h² a, h³ j). A step is then
///
/// ```text
/// ν = (θ_k − q⁻, θ̇_k − v⁻),   x̂ = x⁻ + K ν,   d̂ = M(q_k) â
/// ```
///
/// per joint, with M(q_k), its inverse and n(q_k, θ̇_k) from the model: the
/// cost of Chen's step, not of the momentum observer's. A period other
/// than the nominal one is an exact Kalman step carrying the covariance, as
/// in [`Kalman`](crate::Kalman), until it is back within 10⁻⁹ of the steady
/// state.
#[derive(Debug, Clone)]
pub struct PositionKalman<T: Scalar, A: Arm<T, N>, const N: usize> {
    arm: A,
    noise: KalmanNoise<T, N>,
    position_noise: SVector<T, N>,
    reference: SVector<T, N>,
    h: T,
    /// Each joint's measurement noises over its period-normalized process
    /// noise σ_a² h^(2m−1): G = diag(1/r_q, 1/r_v, 0, 0) is their inverse.
    ratios: [Vector2<T>; N],
    /// Each joint's steady posterior covariance, normalized coordinates.
    posterior: [Matrix4<T>; N],
    nominal: [PositionGain<T>; N],
    fastest: T,
}

/// Every joint's gains for one period, and the covariances they leave
/// (`None` at the steady state).
type PeriodGains<T, const N: usize> = ([PositionGain<T>; N], Option<[Matrix4<T>; N]>);

/// One joint's gain for one period in physical units: rows q, v, a, j;
/// columns the innovations of θ and θ̇.
type PositionGain<T> = SMatrix<T, 4, 2>;

/// The number of states per joint: q, v and a, and j for the integrated
/// random walk.
fn chain(model: DisturbanceModel) -> usize {
    match model {
        DisturbanceModel::RandomWalk => 3,
        DisturbanceModel::IntegratedRandomWalk => 4,
    }
}

/// Φ over a period ρ h, normalized coordinates (the unused fourth state of
/// the random walk stays apart, unmoved).
fn transition<T: Scalar>(model: DisturbanceModel, rho: T) -> Matrix4<T> {
    chain_transition(chain(model), rho)
}

/// Van Loan's Q over a period ρ h for a unit intensity, normalized
/// coordinates, over h^(2m−1).
fn process_noise<T: Scalar>(model: DisturbanceModel, rho: T) -> Matrix4<T> {
    chain_process_noise(chain(model), rho)
}

/// The normalized gain of one update from the prior covariance `prior`
/// with measurement noises `ratios`, and the posterior it leaves.
fn update_gain<T: Scalar>(
    prior: &Matrix4<T>,
    ratios: &Vector2<T>,
) -> Option<(SMatrix<T, 4, 2>, Matrix4<T>)> {
    let measured = prior.fixed_view::<4, 2>(0, 0).clone_owned();
    let innovation = measured.fixed_view::<2, 2>(0, 0) + Matrix2::from_diagonal(ratios);
    let k = measured * innovation.try_inverse()?;
    let posterior = prior - k * measured.transpose();
    Some((k, (posterior + posterior.transpose()) * T::of(0.5)))
}

impl<T: Scalar, A: Arm<T, N>, const N: usize> PositionKalman<T, A, N> {
    /// The filter for `arm` with `noise` and the joint-angle noise
    /// `position_noise` (σ_q, rad RMS per sample) at nominal sample time `h`
    /// (s), its disturbance rate taken to accelerations at `reference`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `"velocity_noise"`,
    /// `"position_noise"` or `"disturbance_rate"` and the joint for a value
    /// not finite and > 0, or `"position_noise"` when the noises are beyond
    /// what the arithmetic can solve for; `"reference"` for a non-finite
    /// configuration; [`Error::SingularInertia`] if M cannot be inverted
    /// there; [`Error::InvalidSampleTime`] for `h` not finite and > 0.
    pub fn new(
        arm: A,
        noise: KalmanNoise<T, N>,
        position_noise: SVector<T, N>,
        reference: SVector<T, N>,
        h: T,
    ) -> Result<Self, Error> {
        require_each("velocity_noise", &noise.velocity_noise, require_positive)?;
        require_each("position_noise", &position_noise, require_positive)?;
        require_each(
            "disturbance_rate",
            &noise.disturbance_rate,
            require_positive,
        )?;
        check_input("reference", &reference)?;
        let h = check_sample_time(h)?;
        let model = noise.model;
        let (_, inverse) = arm
            .inertia_and_inverse(&reference)
            .ok_or(Error::SingularInertia)?;
        let intensity = SMatrix::<T, N, N>::from_diagonal(
            &noise
                .disturbance_rate
                .component_mul(&noise.disturbance_rate),
        );
        let acceleration = inverse * intensity * inverse;
        let m = chain(model);
        let normalizer = h.powi(2 * m as i32 - 1);
        let a = transition(model, T::one());
        let q = process_noise(model, T::one());
        let mut ratios = [Vector2::zeros(); N];
        let mut posterior = [Matrix4::zeros(); N];
        let mut nominal = [PositionGain::zeros(); N];
        let mut fastest = T::zero();
        for i in 0..N {
            let unsolvable = Error::InvalidParameter {
                name: "position_noise",
                index: Some(i),
                value: position_noise[i].to_f64(),
                requirement: "with this velocity_noise, disturbance_rate and dt, the \
                              filter's Riccati equation has no solution in floating point",
            };
            let scale = acceleration[(i, i)] * normalizer;
            let sigma_v = noise.velocity_noise[i] * h;
            let ratio = Vector2::new(
                position_noise[i] * position_noise[i] / scale,
                sigma_v * sigma_v / scale,
            );
            if !ratio.iter().all(|r| *r > T::zero() && r.is_finite()) {
                return Err(unsolvable);
            }
            let mut g = Matrix4::zeros();
            g[(0, 0)] = T::one() / ratio[0];
            g[(1, 1)] = T::one() / ratio[1];
            let prior = measured_riccati(&a, &q, &g).ok_or(unsolvable)?;
            let (k, post) = update_gain(&prior, &ratio).ok_or(unsolvable)?;
            ratios[i] = ratio;
            posterior[i] = post;
            nominal[i] = physical(&k, h);
            // The error moves by (I − K H) Φ, det Φ = 1: no eigenvalue is
            // smaller in magnitude than the determinant of (I − K H)'s
            // measured block, which so bounds the fastest rate.
            let kept = Matrix2::identity() - k.fixed_view::<2, 2>(0, 0);
            fastest = fastest.max(-kept.determinant().abs().ln() / h);
        }
        Ok(Self {
            arm,
            noise,
            position_noise,
            reference,
            h,
            ratios,
            posterior,
            nominal,
            fastest,
        })
    }

    /// The velocity noise, disturbance rate and model it was built for.
    pub fn noise(&self) -> &KalmanNoise<T, N> {
        &self.noise
    }

    /// σ_q, the joint-angle noise it was built for, rad.
    pub fn position_noise(&self) -> &SVector<T, N> {
        &self.position_noise
    }

    /// The configuration at which the disturbance rate was taken to
    /// accelerations.
    pub fn reference(&self) -> &SVector<T, N> {
        &self.reference
    }

    /// Each joint's steady-state gain at the nominal period in physical
    /// units: rows q, v, a, j (zero for the random walk); columns the
    /// innovations of θ (rad) and θ̇ (rad/s).
    pub fn steady_gains(&self) -> &[SMatrix<T, 4, 2>; N] {
        &self.nominal
    }

    /// The gains of one exact Kalman step over a period `h` from the
    /// posterior covariances `from`, and the covariances it leaves: `None`
    /// once they are back at the steady state.
    fn gains_for(&self, h: T, from: &[Matrix4<T>; N]) -> Result<PeriodGains<T, N>, Error> {
        let rho = h / self.h;
        let a = transition(self.noise.model, rho);
        let q = process_noise(self.noise.model, rho);
        let mut gains = self.nominal;
        let mut posterior = *from;
        let mut settled = true;
        for i in 0..N {
            let prior = a * from[i] * a.transpose() + q;
            let (k, post) = update_gain(&prior, &self.ratios[i])
                .ok_or(Error::InvalidSampleTime { h: h.to_f64() })?;
            gains[i] = physical(&k, self.h);
            let steady = &self.posterior[i];
            settled &= (post - steady).abs().max() <= T::of(1e-9) * steady.abs().max();
            posterior[i] = post;
        }
        Ok((gains, if settled { None } else { Some(posterior) }))
    }
}

/// A normalized gain in physical units: state r is scaled by h^r, the
/// velocity measurement by h.
fn physical<T: Scalar>(k: &SMatrix<T, 4, 2>, h: T) -> PositionGain<T> {
    SMatrix::from_fn(|r, c| k[(r, c)] * h.powi(c as i32 - r as i32))
}

impl<T: Scalar, A: Arm<T, N>, const N: usize> Design<T, N> for PositionKalman<T, A, N> {
    type Arm = A;
    type State = PositionKalmanState<T, N>;

    fn arm(&self) -> &A {
        &self.arm
    }

    #[inline]
    fn sample_time(&self) -> T {
        self.h
    }

    fn fresh(&self, estimate: SVector<T, N>) -> PositionKalmanState<T, N> {
        PositionKalmanState {
            estimate,
            position: SVector::zeros(),
            velocity: SVector::zeros(),
            jerk: SVector::zeros(),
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
        state: &PositionKalmanState<T, N>,
        sample: &Sample<T, N>,
        h: T,
    ) -> Result<Update<PositionKalmanState<T, N>, T>, Error> {
        let (now, inertia) = PositionSample::of(&self.arm, sample.theta, sample.dtheta)?;
        let mut next = match state.last {
            None => PositionKalmanState {
                position: sample.theta,
                velocity: sample.dtheta,
                ..*state
            },
            Some(last) => {
                let other;
                let (gains, covariance) = match (&state.covariance, h == self.h) {
                    (None, true) => (&self.nominal, None),
                    (from, _) => {
                        let (g, c) = self.gains_for(h, from.as_ref().unwrap_or(&self.posterior))?;
                        other = g;
                        (&other, c)
                    }
                };
                // d̂ is held over the period like u, so that its acceleration
                // M(q)⁻¹ d̂ follows the configuration as b does.
                let held = sample.u + state.estimate;
                let (c0, c1) = (last.known(&held), now.known(&held));
                let half_h2 = h * h * T::of(0.5);
                let sixth_h3 = half_h2 * h / T::of(3.0);
                let predicted_position = state.position
                    + state.velocity * h
                    + state.jerk * sixth_h3
                    + (c0 * T::of(2.0) + c1) * (h * h / T::of(6.0));
                let predicted_velocity =
                    state.velocity + state.jerk * half_h2 + (c0 + c1) * (h * T::of(0.5));
                let predicted_acceleration = now.inverse * state.estimate + state.jerk * h;
                let mut next = PositionKalmanState {
                    last: None,
                    covariance,
                    ..*state
                };
                let mut filtered_acceleration = SVector::<T, N>::zeros();
                for i in 0..N {
                    let k = &gains[i];
                    let nu_q = sample.theta[i] - predicted_position[i];
                    let nu_v = sample.dtheta[i] - predicted_velocity[i];
                    let correct = |r: usize| k[(r, 0)] * nu_q + k[(r, 1)] * nu_v;
                    next.position[i] = predicted_position[i] + correct(0);
                    next.velocity[i] = predicted_velocity[i] + correct(1);
                    filtered_acceleration[i] = predicted_acceleration[i] + correct(2);
                    next.jerk[i] = state.jerk[i] + correct(3);
                }
                next.estimate = inertia * filtered_acceleration;
                check_ceiling("estimate", &next.estimate)?;
                check_ceiling("jerk", &next.jerk)?;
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

/// The θ-measuring Kalman filter under the guard.
pub type PositionKalmanObserver<T, A, const N: usize> = Observer<T, PositionKalman<T, A, N>, N>;

impl<T: Scalar, A: Arm<T, N>, const N: usize> Observer<T, PositionKalman<T, A, N>, N> {
    /// The θ-measuring Kalman filter, starting from d̂ = 0; see
    /// [`PositionKalman::new`].
    ///
    /// # Errors
    /// As [`PositionKalman::new`].
    pub fn position_kalman(
        arm: A,
        noise: KalmanNoise<T, N>,
        position_noise: SVector<T, N>,
        reference: SVector<T, N>,
        h: T,
    ) -> Result<Self, Error> {
        Ok(Self::from_design(PositionKalman::new(
            arm,
            noise,
            position_noise,
            reference,
            h,
        )?))
    }

    /// A state from its parts (for serialization): the estimate, the last
    /// sample and the carried input as [`ObserverState`] gives them, the
    /// filter's θ̂, θ̇̂ and jerk ([`PositionKalmanState::position`],
    /// [`PositionKalmanState::velocity`], [`PositionKalmanState::jerk`]) and
    /// its covariance; M⁻¹ and n at the last sample are recomputed.
    ///
    /// # Errors
    /// [`Error::NonFiniteInput`] or [`Error::Overflow`] for a value a step
    /// would have rejected; [`Error::InvalidParameter`] naming
    /// `"covariance"` for a block that is not a covariance.
    pub fn state_from_parts(
        &self,
        estimate: SVector<T, N>,
        last: Option<(SVector<T, N>, SVector<T, N>)>,
        input: Option<SVector<T, N>>,
        filter: (SVector<T, N>, SVector<T, N>, SVector<T, N>),
        covariance: Option<[Matrix4<T>; N]>,
    ) -> Result<ObserverState<PositionKalmanState<T, N>, T, N>, Error> {
        check_input("estimate", &estimate)?;
        let (position, velocity, jerk) = filter;
        check_input("position", &position)?;
        check_input("velocity", &velocity)?;
        check_input("jerk", &jerk)?;
        if let Some(c) = &covariance {
            for (i, p) in c.iter().enumerate() {
                check_covariance(i, p, true)?;
            }
        }
        let last = match last {
            None => None,
            Some((theta, dtheta)) => {
                check_input("theta", &theta)?;
                check_input("dtheta", &dtheta)?;
                Some(PositionSample::of(self.arm(), theta, dtheta)?.0)
            }
        };
        if let Some(u) = &input {
            check_input("input", u)?;
        }
        Ok(ObserverState::new(
            PositionKalmanState {
                estimate,
                position,
                velocity,
                jerk,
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

    fn filter(model: DisturbanceModel) -> PositionKalman<f64, TwoLinkArm<f64>, 2> {
        let noise = KalmanNoise {
            velocity_noise: SVector::from([0.01, 0.02]),
            disturbance_rate: SVector::from([5.0, 2.0]),
            model,
        };
        PositionKalman::new(
            TwoLinkArm::default(),
            noise,
            SVector::from([1e-5, 2e-5]),
            SVector::zeros(),
            1e-3,
        )
        .unwrap()
    }

    #[test]
    fn a_nominal_period_from_the_steady_posterior_gives_the_steady_gain() {
        for model in DisturbanceModel::ALL {
            let k = filter(model);
            let (again, covariance) = k.gains_for(1e-3, &k.posterior).unwrap();
            assert!(covariance.is_none(), "{model:?}: stays at the steady state");
            for (again, steady) in again.iter().zip(&k.nominal) {
                assert!((again - steady).abs().max() <= 1e-9 * steady.abs().max());
            }
        }
    }

    /// V = eᵀ Π⁻¹ e of the filter's own error never grows, over periods
    /// from h/1000 to 1000 h drawn at random.
    #[test]
    fn the_error_never_grows_over_any_periods() {
        for model in DisturbanceModel::ALL {
            let k = filter(model);
            let m = chain(model);
            let lyapunov = |p: &Matrix4<f64>, e: &nalgebra::Vector4<f64>| {
                let p = p.view((0, 0), (m, m)).clone_owned();
                let e = e.rows(0, m).clone_owned();
                (e.transpose() * p.try_inverse().unwrap() * e)[(0, 0)]
            };
            for i in 0..2 {
                let mut covariance = k.posterior;
                let mut e = nalgebra::Vector4::new(1.0, -2.0, 0.5, if m == 4 { 0.3 } else { 0.0 });
                let mut v = lyapunov(&covariance[i], &e);
                let mut seed: u64 = 0x2545_F491_4F6C_DD1D;
                for _ in 0..5_000 {
                    seed = seed
                        .wrapping_mul(6364136223846793005)
                        .wrapping_add(1442695040888963407);
                    let uniform = (seed >> 11) as f64 / (1u64 << 53) as f64;
                    let rho = 10f64.powf(6.0 * uniform - 3.0);
                    let (_, c) = k.gains_for(rho * 1e-3, &covariance).unwrap();
                    let prior =
                        transition(model, rho) * covariance[i] * transition(model, rho).transpose()
                            + process_noise(model, rho);
                    let (gain, _) = update_gain(&prior, &k.ratios[i]).unwrap();
                    covariance = c.unwrap_or(k.posterior);
                    let mut measure = SMatrix::<f64, 2, 4>::zeros();
                    measure[(0, 0)] = 1.0;
                    measure[(1, 1)] = 1.0;
                    e = (Matrix4::identity() - gain * measure) * transition(model, rho) * e;
                    let next = lyapunov(&covariance[i], &e);
                    assert!(
                        next <= v * (1.0 + 1e-9),
                        "{model:?} joint {i}: {v} -> {next}"
                    );
                    e /= next.sqrt();
                    v = 1.0;
                }
            }
        }
    }

    #[test]
    fn refuses_noise_that_is_not_positive_by_name_and_joint() {
        let noise = KalmanNoise {
            velocity_noise: SVector::from([0.01, 0.01]),
            disturbance_rate: SVector::from([1.0, 1.0]),
            model: DisturbanceModel::RandomWalk,
        };
        let e = PositionKalman::new(
            TwoLinkArm::default(),
            noise,
            SVector::from([1e-5, -1.0]),
            SVector::zeros(),
            1e-3,
        )
        .unwrap_err();
        assert_eq!((e.argument(), e.joint()), (Some("position_noise"), Some(1)));
    }
}

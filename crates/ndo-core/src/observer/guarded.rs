//! Any design run under the guard: input checks, the fault policy, the health
//! record, checkpoints and batches, written once for every observer.

use nalgebra::SVector;

use crate::Scalar;
use crate::error::{Error, check_ceiling, check_input, check_sample_time};
use crate::observer::{
    Design, DesignState, DisturbanceObserver, FaultPolicy, Guard, Health, LogRow, RowError, Sample,
};

/// Everything an observer remembers between steps: the design's state and the
/// input applied since the last sample, when a batch told it. A plain `Copy`
/// value, so a controller can checkpoint it and roll back with
/// [`Observer::restore`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObserverState<S, T: Scalar, const N: usize> {
    design: S,
    /// The input applied from the last sample on, when a batch told us (row k
    /// of a log holds the u applied from t_k): a later batch then continues
    /// without being told again.
    input: Option<SVector<T, N>>,
}

impl<S: DesignState<T, N>, T: Scalar, const N: usize> ObserverState<S, T, N> {
    /// A state from the design's state and the carried input.
    pub fn new(design: S, input: Option<SVector<T, N>>) -> Self {
        Self { design, input }
    }

    /// The disturbance estimate d̂ held in this state.
    pub fn estimate(&self) -> SVector<T, N> {
        self.design.estimate()
    }

    /// The design's part of the state.
    pub fn design(&self) -> &S {
        &self.design
    }

    /// The last sample (θ, θ̇) seen, if any step has been taken since the
    /// observer started or was reset.
    pub fn last_sample(&self) -> Option<(SVector<T, N>, SVector<T, N>)> {
        self.design.last_sample()
    }

    /// The input applied from the last sample on, if known: set by
    /// [`Observer::run_log`] (the last row's u), unknown after a single
    /// [`Observer::step`], which is given the input *before* its sample.
    pub fn input(&self) -> Option<SVector<T, N>> {
        self.input
    }
}

/// A disturbance observer: a [`Design`] run under a [`Guard`], with a
/// [`Health`] record, checkpoints and batches.
///
/// # Step contract
///
/// `d̂_k = step(θ_k, θ̇_k, u_{k−1})`: θ_k and θ̇_k are sampled at t_k, and u is
/// the input that acted during the period just ended, [t_{k−1}, t_k). The
/// returned estimate may be used at once to compute u_k, as the feed-forward
/// of Fig. 7 needs. The first step only records the sample and returns the
/// initial estimate (its u is ignored: no period has ended yet).
///
/// # Real time and faults
///
/// A step allocates nothing, takes no lock and never panics. A sample is
/// checked before it touches the state: a non-finite value, one beyond the
/// guard's limits, or one so large that it, its bias G(θ, θ̇) or the estimate
/// it leads to passes ±[`Scalar::ceiling`] is rejected, so an accepted state
/// can always take the next ordinary sample. On error the observer is
/// unchanged but for its health record; under [`FaultPolicy::Hold`] a
/// rejected sample returns the held estimate instead.
#[derive(Debug, Clone)]
pub struct Observer<T: Scalar, D: Design<T, N>, const N: usize> {
    design: D,
    initial: SVector<T, N>,
    state: ObserverState<D::State, T, N>,
    guard: Guard<T, N>,
    health: Health<T>,
}

impl<T: Scalar, D: Design<T, N>, const N: usize> Observer<T, D, N> {
    /// An observer running `design`, starting from the estimate d̂ = 0, with
    /// no guard limits.
    pub fn from_design(design: D) -> Self {
        let zero = SVector::zeros();
        let fresh = design.fresh(zero);
        Self {
            design,
            initial: zero,
            state: ObserverState::new(fresh, None),
            guard: Guard::default(),
            health: Health::default(),
        }
    }

    /// Sets the initial estimate d̂_0 that the first step (and [`Self::reset`])
    /// starts from.
    ///
    /// # Errors
    /// [`Error::NonFiniteInput`] naming `d0` if an entry is not finite,
    /// [`Error::Overflow`] if it is beyond ±[`Scalar::ceiling`].
    pub fn with_initial_estimate(mut self, d0: SVector<T, N>) -> Result<Self, Error> {
        check_input("d0", &d0)?;
        self.initial = d0;
        self.state = ObserverState::new(self.design.fresh(d0), None);
        Ok(self)
    }

    /// Sets the plausibility limits, saturation and fault policy.
    ///
    /// # Errors
    /// As [`Guard::validate`].
    pub fn with_guard(mut self, guard: Guard<T, N>) -> Result<Self, Error> {
        guard.validate()?;
        self.guard = guard;
        Ok(self)
    }

    /// The design: the observer's configuration.
    pub fn design(&self) -> &D {
        &self.design
    }

    /// The guard in force.
    pub fn guard(&self) -> &Guard<T, N> {
        &self.guard
    }

    /// What the observer has seen: accepted, rejected, held, uncertified and
    /// saturated samples, and the largest λ·h.
    pub fn health(&self) -> Health<T> {
        self.health
    }

    /// Starts a new health record.
    pub fn reset_health(&mut self) {
        self.health = Health::default();
    }

    /// Replaces the health record (for restoring a checkpoint).
    ///
    /// # Errors
    /// As [`Health::validate`]; the record is then unchanged.
    pub fn set_health(&mut self, health: Health<T>) -> Result<(), Error> {
        health.validate()?;
        self.health = health;
        Ok(())
    }

    /// One step at the nominal sample time: d̂_k = step(θ_k, θ̇_k, u_{k−1}).
    ///
    /// # Errors
    /// [`Error::NonFiniteInput`] naming the argument and joint if an input is
    /// not finite, [`Error::OutOfRange`] if it is beyond a limit of the
    /// [`Guard`], [`Error::Overflow`] if an input, the bias G(θ, θ̇) or the
    /// new estimate is beyond ±[`Scalar::ceiling`]. On error the observer
    /// is unchanged (only its [`Health`] counts the fault). Under
    /// [`FaultPolicy::Hold`] a rejected sample returns the held estimate
    /// instead of an error.
    #[inline]
    pub fn step(
        &mut self,
        theta: SVector<T, N>,
        dtheta: SVector<T, N>,
        u: SVector<T, N>,
    ) -> Result<SVector<T, N>, Error> {
        self.step_dt(theta, dtheta, u, self.design.sample_time())
    }

    /// One step over a period of length `h` (s), for irregular sampling.
    ///
    /// # Errors
    /// As [`Self::step`], plus [`Error::InvalidSampleTime`] for `h` not finite
    /// and > 0, [`Error::SampleTimeOutOfRange`] if `h` is further from the
    /// nominal one than the guard allows, and the design's own refusals
    /// (for Chen's observer, [`Error::UnstableMethod`] past an explicit
    /// method's stability limit).
    #[inline]
    pub fn step_dt(
        &mut self,
        theta: SVector<T, N>,
        dtheta: SVector<T, N>,
        u: SVector<T, N>,
        h: T,
    ) -> Result<SVector<T, N>, Error> {
        match self.evaluate(theta, dtheta, u, h) {
            Ok((next, lambda_h, uncertified, saturated)) => {
                self.health
                    .record_accepted(lambda_h, uncertified, saturated);
                self.state = ObserverState::new(next, None);
                Ok(next.estimate())
            }
            Err(error) => {
                self.health.record_rejected(error, self.guard.policy);
                match self.guard.policy {
                    FaultPolicy::Reject => Err(error),
                    FaultPolicy::Hold => {
                        self.state = ObserverState::new(self.state.design.forget_sample(), None);
                        Ok(self.state.estimate())
                    }
                }
            }
        }
    }

    /// The state a step would lead to, without taking it (and without
    /// touching the health record).
    ///
    /// # Errors
    /// As [`Self::step_dt`] under [`FaultPolicy::Reject`].
    pub fn peek(
        &self,
        theta: SVector<T, N>,
        dtheta: SVector<T, N>,
        u: SVector<T, N>,
        h: T,
    ) -> Result<ObserverState<D::State, T, N>, Error> {
        self.evaluate(theta, dtheta, u, h)
            .map(|(next, ..)| ObserverState::new(next, None))
    }

    /// Validates a sample against the guard and computes the next design
    /// state, with λ·h and whether it was uncertified and saturated.
    #[inline(always)]
    fn evaluate(
        &self,
        theta: SVector<T, N>,
        dtheta: SVector<T, N>,
        u: SVector<T, N>,
        h: T,
    ) -> Result<(D::State, T, bool, bool), Error> {
        check_input("theta", &theta)?;
        check_input("dtheta", &dtheta)?;
        check_input("u", &u)?;
        if let Some(limit) = &self.guard.dtheta_max {
            check_limit("dtheta", &dtheta, limit)?;
        }
        if let Some(limit) = &self.guard.u_max {
            check_limit("u", &u, limit)?;
        }
        // The nominal period passed every check at construction.
        let nominal = self.design.sample_time();
        if h != nominal {
            let h = check_sample_time(h)?;
            if let Some(ratio) = self.guard.dt_ratio_max
                && !(h <= nominal * ratio && h * ratio >= nominal)
            {
                return Err(Error::SampleTimeOutOfRange {
                    h: h.to_f64(),
                    nominal: nominal.to_f64(),
                    ratio: ratio.to_f64(),
                });
            }
            self.design.check_period(h)?;
        }
        let sample = Sample { theta, dtheta, u };
        let update = self.design.update(&self.state.design, &sample, h)?;
        let mut next = update.state;
        let mut estimate = next.estimate();
        check_ceiling("estimate", &estimate)?;
        let mut saturated = false;
        // Index loops over 0..N: nalgebra's zipped iterators were left as an
        // out-of-line loop called from the step.
        if let Some(bound) = &self.guard.saturation {
            for i in 0..N {
                if estimate[i].abs() > bound[i] {
                    estimate[i] = estimate[i].clamp(-bound[i], bound[i]);
                    saturated = true;
                }
            }
            if saturated {
                next = next.with_estimate(estimate);
            }
        }
        let uncertified = match &self.guard.certified_dtheta_max {
            Some(limit) => (0..N).any(|i| dtheta[i].abs() > limit[i]),
            None => false,
        };
        Ok((next, update.lambda_h, uncertified, saturated))
    }

    /// Runs the observer over a log of `len` rows, in order, handing each
    /// estimate to `emit(k, d̂_k)`.
    ///
    /// Row k holds θ_k and θ̇_k sampled at t_k and the input u_k applied from
    /// t_k on, so d̂_k is `step(θ_k, θ̇_k, u_{k−1})`: the result is identical,
    /// bit for bit, to that loop of steps. `u_before` is the input that acted
    /// before the first row; `None` takes the one the observer carries from
    /// its previous batch (the last row's u), so a log read in chunks needs
    /// nothing but the chunks. A row's `dt` is t_k − t_{k−1}, the period since
    /// the previous sample (for row 0, the observer's last sample), and
    /// selects the per-step h; `None` uses the nominal one. The `dt` of a row
    /// with no previous sample (the first row of a fresh observer, or the
    /// row after a held one) is not used. The observer continues from its
    /// current state; call [`Self::reset`] first for a fresh start.
    ///
    /// # Errors
    /// The first rejected row and why; [`Error::UnknownInput`] at row 0 if
    /// `u_before` is `None` and the observer's last sample came from
    /// [`Self::step`], which does not know the input after it. The observer
    /// is then restored to where it was before the call, so a failed batch
    /// changes nothing.
    pub fn run_log(
        &mut self,
        len: usize,
        u_before: Option<SVector<T, N>>,
        mut row: impl FnMut(usize) -> LogRow<T, N>,
        mut emit: impl FnMut(usize, SVector<T, N>),
    ) -> Result<(), RowError> {
        let has_sample = self.state.design.has_sample();
        let mut u_prev = match (u_before, self.state.input) {
            (Some(u), _) | (None, Some(u)) => u,
            // The first step ignores its input.
            (None, None) if !has_sample => SVector::zeros(),
            (None, None) if len > 0 => {
                return Err(RowError {
                    row: 0,
                    error: Error::UnknownInput,
                });
            }
            (None, None) => return Ok(()),
        };
        let checkpoint = (self.state, self.health);
        let nominal = self.design.sample_time();
        for k in 0..len {
            let r = row(k);
            let h = match r.dt {
                Some(dt) if self.state.design.has_sample() => dt,
                _ => nominal,
            };
            match self.step_dt(r.theta, r.dtheta, u_prev, h) {
                Ok(d) => emit(k, d),
                Err(error) => {
                    (self.state, self.health) = checkpoint;
                    return Err(RowError { row: k, error });
                }
            }
            u_prev = r.u;
            self.state.input = Some(r.u);
        }
        Ok(())
    }

    /// The current estimate d̂.
    #[inline]
    pub fn estimate(&self) -> SVector<T, N> {
        self.state.estimate()
    }

    /// Forgets the past: the next step starts over from the initial estimate.
    /// The health record is kept (see [`Self::reset_health`]).
    pub fn reset(&mut self) {
        self.state = ObserverState::new(self.design.fresh(self.initial), None);
    }

    /// Starts over from the estimate `d0` (the configured initial estimate is
    /// kept for later resets).
    ///
    /// # Errors
    /// [`Error::NonFiniteInput`] or [`Error::Overflow`] naming `d0`; the
    /// observer is then unchanged.
    pub fn reset_to(&mut self, d0: SVector<T, N>) -> Result<(), Error> {
        check_input("d0", &d0)?;
        self.state = ObserverState::new(self.design.fresh(d0), None);
        Ok(())
    }

    /// A copy of the state, for checkpointing.
    pub fn state(&self) -> ObserverState<D::State, T, N> {
        self.state
    }

    /// Rolls back to a state taken from this observer (or one with the same
    /// design) by [`Self::state`].
    pub fn restore(&mut self, state: ObserverState<D::State, T, N>) {
        self.state = state;
    }

    /// The arm model.
    pub fn arm(&self) -> &D::Arm {
        self.design.arm()
    }

    /// The nominal sample time h, s.
    pub fn sample_time(&self) -> T {
        self.design.sample_time()
    }

    /// The initial estimate d̂_0.
    pub fn initial_estimate(&self) -> SVector<T, N> {
        self.initial
    }

    /// The largest |λ| of the error dynamics over the arm's configurations,
    /// 1/s: the observer's fastest mode. λmax·h says how hard a sample time
    /// pushes the discretization.
    pub fn max_error_gain_eigenvalue(&self) -> T {
        self.design.max_error_eigenvalue()
    }
}

impl<T: Scalar, D: Design<T, N>, const N: usize> DisturbanceObserver<T, N> for Observer<T, D, N> {
    type Arm = D::Arm;
    type State = ObserverState<D::State, T, N>;

    #[inline]
    fn step(
        &mut self,
        theta: SVector<T, N>,
        dtheta: SVector<T, N>,
        u: SVector<T, N>,
    ) -> Result<SVector<T, N>, Error> {
        Observer::step(self, theta, dtheta, u)
    }

    #[inline]
    fn step_dt(
        &mut self,
        theta: SVector<T, N>,
        dtheta: SVector<T, N>,
        u: SVector<T, N>,
        h: T,
    ) -> Result<SVector<T, N>, Error> {
        Observer::step_dt(self, theta, dtheta, u, h)
    }

    fn estimate(&self) -> SVector<T, N> {
        Observer::estimate(self)
    }

    fn state(&self) -> Self::State {
        Observer::state(self)
    }

    fn restore(&mut self, state: Self::State) {
        Observer::restore(self, state);
    }

    fn reset(&mut self) {
        Observer::reset(self);
    }

    fn health(&self) -> Health<T> {
        Observer::health(self)
    }

    fn sample_time(&self) -> T {
        Observer::sample_time(self)
    }

    fn arm(&self) -> &Self::Arm {
        Observer::arm(self)
    }

    fn run_log(
        &mut self,
        len: usize,
        u_before: Option<SVector<T, N>>,
        row: impl FnMut(usize) -> LogRow<T, N>,
        emit: impl FnMut(usize, SVector<T, N>),
    ) -> Result<(), RowError> {
        Observer::run_log(self, len, u_before, row, emit)
    }
}

/// Rejects a vector with an entry beyond ±limit, naming it.
#[inline]
fn check_limit<T: Scalar, const N: usize>(
    name: &'static str,
    v: &SVector<T, N>,
    limit: &SVector<T, N>,
) -> Result<(), Error> {
    for index in 0..N {
        if v[index].abs() > limit[index] {
            return Err(Error::OutOfRange {
                name,
                index,
                value: v[index].to_f64(),
                limit: limit[index].to_f64(),
            });
        }
    }
    Ok(())
}

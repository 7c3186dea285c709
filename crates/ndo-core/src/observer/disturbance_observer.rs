//! The interface every disturbance observer offers.

use nalgebra::SVector;

use crate::Scalar;
use crate::error::Error;
use crate::model::Arm;
use crate::observer::{Health, LogRow, RowError};

/// A disturbance observer for an arm with N joints: it estimates d in
/// M(q) q̈ + C(q, q̇) q̇ + g(q) = τ + d from samples of q, q̇ and the input.
///
/// Every observer of the crate implements it through
/// [`Observer`](crate::Observer), and so can a user's own; the closed-loop
/// simulator, batches over logs and (later) contact monitoring take any
/// implementation.
///
/// The step contract is `d̂_k = step(θ_k, θ̇_k, u_{k−1})` with u the input
/// that acted during the period that just ended; a rejected sample leaves the
/// observer as it was (but for its health record).
pub trait DisturbanceObserver<T: Scalar, const N: usize> {
    /// The arm model it estimates with.
    type Arm: Arm<T, N>;
    /// Everything it remembers between steps, for checkpoints.
    type State: Copy;

    /// One step at the nominal sample time.
    ///
    /// # Errors
    /// The reason the sample was rejected.
    fn step(
        &mut self,
        theta: SVector<T, N>,
        dtheta: SVector<T, N>,
        u: SVector<T, N>,
    ) -> Result<SVector<T, N>, Error>;

    /// One step over a period of `h` seconds.
    ///
    /// # Errors
    /// The reason the sample or the period was rejected.
    fn step_dt(
        &mut self,
        theta: SVector<T, N>,
        dtheta: SVector<T, N>,
        u: SVector<T, N>,
        h: T,
    ) -> Result<SVector<T, N>, Error>;

    /// The current estimate d̂.
    fn estimate(&self) -> SVector<T, N>;

    /// A copy of the state.
    fn state(&self) -> Self::State;

    /// Rolls back to a state taken by [`DisturbanceObserver::state`].
    fn restore(&mut self, state: Self::State);

    /// Forgets the past; the next step starts over.
    fn reset(&mut self);

    /// What the observer has seen.
    fn health(&self) -> Health<T>;

    /// The nominal sample time, s.
    fn sample_time(&self) -> T;

    /// The arm model.
    fn arm(&self) -> &Self::Arm;

    /// Runs over a log, row k holding the input applied from t_k on; see
    /// [`Observer::run_log`](crate::Observer::run_log).
    ///
    /// # Errors
    /// The first rejected row; the observer is then as it was before.
    fn run_log(
        &mut self,
        len: usize,
        u_before: Option<SVector<T, N>>,
        row: impl FnMut(usize) -> LogRow<T, N>,
        emit: impl FnMut(usize, SVector<T, N>),
    ) -> Result<(), RowError>;
}

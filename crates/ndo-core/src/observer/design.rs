//! What is particular to one kind of observer.

use core::fmt::Debug;

use nalgebra::SVector;

use crate::Scalar;
use crate::error::Error;
use crate::model::Arm;

/// The state a design carries between samples: a plain `Copy` value, so that
/// an observer can be checkpointed, restored and serialized.
pub trait DesignState<T: Scalar, const N: usize>: Copy + PartialEq + Debug {
    /// The disturbance estimate d̂ it holds.
    fn estimate(&self) -> SVector<T, N>;

    /// The same state with the estimate replaced (to saturate it).
    fn with_estimate(self, estimate: SVector<T, N>) -> Self;

    /// Whether a previous sample is held: a step then integrates a period;
    /// without one it only records the sample.
    fn has_sample(&self) -> bool;

    /// The same estimate with the previous sample forgotten: the next step
    /// starts over from it (what a held, rejected sample leads to).
    fn forget_sample(self) -> Self;

    /// The previous sample (θ, θ̇), if one is held: with the estimate and
    /// the held input, all a checkpoint needs (the design recomputes the
    /// model terms it keeps of it).
    fn last_sample(&self) -> Option<(SVector<T, N>, SVector<T, N>)>;
}

/// Implements [`DesignState`] for a design's state struct `$state<T, N>` with
/// the fields `estimate: SVector<T, N>` and `last: Option<…>`, whose held
/// sample has the fields `theta` and `dtheta`: every design's state so far.
/// `held_sample_state!($state, P: Bound)` does it for `$state<T, N, P>`, a
/// state with one type parameter more.
macro_rules! held_sample_state {
    ($state:ident) => {
        $crate::observer::design::held_sample_state!(@impl $state; [] []);
    };
    ($state:ident, $param:ident: $($bound:tt)+) => {
        $crate::observer::design::held_sample_state!(
            @impl $state; [$param: $($bound)+] [$param]
        );
    };
    (@impl $state:ident; [$($generics:tt)*] [$($args:tt)*]) => {
        impl<T: $crate::Scalar, const N: usize, $($generics)*> $crate::observer::DesignState<T, N>
            for $state<T, N, $($args)*>
        {
            #[inline]
            fn estimate(&self) -> nalgebra::SVector<T, N> {
                self.estimate
            }

            #[inline]
            fn with_estimate(self, estimate: nalgebra::SVector<T, N>) -> Self {
                Self { estimate, ..self }
            }

            #[inline]
            fn has_sample(&self) -> bool {
                self.last.is_some()
            }

            #[inline]
            fn forget_sample(self) -> Self {
                Self { last: None, ..self }
            }

            fn last_sample(&self) -> Option<(nalgebra::SVector<T, N>, nalgebra::SVector<T, N>)> {
                self.last.map(|s| (s.theta, s.dtheta))
            }
        }
    };
}
pub(crate) use held_sample_state;

/// One sample as a design sees it: θ_k and θ̇_k at t_k, and the input that
/// acted during the period that just ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample<T: Scalar, const N: usize> {
    /// θ_k, rad.
    pub theta: SVector<T, N>,
    /// θ̇_k, rad/s.
    pub dtheta: SVector<T, N>,
    /// u_{k−1}.
    pub u: SVector<T, N>,
}

/// A design's step: the next state and λ·h for the health record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Update<S, T> {
    /// The state after the sample.
    pub state: S,
    /// How hard the period pushed the discretization: the largest |λ|·h of
    /// the error dynamics over the period.
    pub lambda_h: T,
}

/// What one kind of disturbance observer does, apart from everything every
/// observer shares (input checks, the guard, the health record and batches,
/// which [`Observer`](crate::Observer) adds around any design).
///
/// A design is the observer's configuration, fixed at construction and
/// never changed by a step, with a pure update from one [`DesignState`] to
/// the next: `update(&self, state, sample) -> next`, so that a rejected
/// sample leaves the state exactly as it was.
pub trait Design<T: Scalar, const N: usize> {
    /// The arm model.
    type Arm: Arm<T, N>;
    /// What the design carries between samples.
    type State: DesignState<T, N>;

    /// The arm model.
    fn arm(&self) -> &Self::Arm;

    /// The nominal sample time h, s. Construction has checked every
    /// requirement on it, so a step at exactly this h skips
    /// [`Design::check_period`].
    fn sample_time(&self) -> T;

    /// A state holding the estimate `estimate` and no previous sample.
    fn fresh(&self, estimate: SVector<T, N>) -> Self::State;

    /// Checks a period other than the nominal one (its own limits, e.g. an
    /// explicit method's stability limit). The period is already known to be
    /// finite, > 0 and with a finite reciprocal.
    ///
    /// # Errors
    /// The reason the period is refused.
    fn check_period(&self, h: T) -> Result<(), Error>;

    /// The state after `sample`, over a period of `h` seconds since the
    /// state's previous sample (unused when it has none). The sample's values
    /// are already checked finite and within ±[`Scalar::ceiling`].
    ///
    /// # Errors
    /// A sample the design cannot take (e.g. one whose bias G(θ, θ̇)
    /// overflows); the state is then unchanged.
    fn update(
        &self,
        state: &Self::State,
        sample: &Sample<T, N>,
        h: T,
    ) -> Result<Update<Self::State, T>, Error>;

    /// The largest |λ| of the error dynamics over the arm's configurations,
    /// 1/s: the observer's fastest mode.
    fn max_error_eigenvalue(&self) -> T;
}

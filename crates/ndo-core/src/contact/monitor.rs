//! An observer, a friction model and a contact detector, stepped together.

use nalgebra::SVector;

use crate::Scalar;
use crate::contact::{ContactDetector, ContactEvent, JointFriction};
use crate::error::{Error, check_ceiling, check_input};
use crate::observer::DisturbanceObserver;

/// What one monitor step found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MonitorStep<T: Scalar, const N: usize> {
    /// The external torque τ_ext = d̂ + F(θ̇), N·m (the input's units).
    pub tau_ext: SVector<T, N>,
    /// Whether an event is in progress after this sample.
    pub in_contact: bool,
    /// The event that ended at this sample, if one did.
    pub event: Option<ContactEvent<T>>,
}

/// Contact monitoring on any disturbance observer: the observer's estimate,
/// less the friction it holds, through a [`ContactDetector`].
///
/// The observer estimates the lumped d in M q̈ + C q̇ + g = τ + d. With the
/// friction model F (acting as −F) and an external torque τ_ext,
/// d = τ_ext − F(θ̇), so
///
/// ```text
/// τ_ext = d̂ + F(θ̇)          (without a friction model, τ_ext = d̂)
/// ```
///
/// the residual of Haddadin, De Luca and Albu-Schäffer (IEEE T-RO 33(6),
/// 2017, §IV-B), which for the momentum observer is De Luca's
/// generalized-momentum residual: a first-order filter of τ_ext at rate c,
/// so a torque step is seen through 1 − e^(−c t) (docs/theory.md §16).
///
/// # Rejected samples
///
/// Everything is checked before anything changes: the time (finite, not
/// before the previous sample), then, with a friction model, θ̇ and F(θ̇)
/// (within ±[`Scalar::ceiling`], since τ_ext cannot be formed without them,
/// whatever the observer's fault policy), then the observer's own checks. A
/// rejected sample returns the error and leaves the monitor as it was, the
/// observer's health record aside (it counts the faults the observer itself
/// rejected, as for a plain step). Once the observer has accepted a sample
/// nothing can fail: d̂ and F are within ±ceiling, so τ_ext is finite.
/// Under the observer's [`FaultPolicy::Hold`](crate::FaultPolicy::Hold) a
/// sample it holds is monitored with the held estimate.
#[derive(Debug, Clone)]
pub struct ContactMonitor<O, T: Scalar, const N: usize> {
    observer: O,
    friction: Option<JointFriction<T, N>>,
    detector: ContactDetector<T, N>,
}

impl<O: DisturbanceObserver<T, N>, T: Scalar, const N: usize> ContactMonitor<O, T, N> {
    /// A monitor running `observer`, subtracting `friction` (if any) and
    /// detecting with `detector`. Each part was validated when built.
    pub fn new(
        observer: O,
        friction: Option<JointFriction<T, N>>,
        detector: ContactDetector<T, N>,
    ) -> Self {
        Self {
            observer,
            friction,
            detector,
        }
    }

    /// One sample at time `t` (s): θ_k, θ̇_k and the input u_{k−1}, as
    /// [`DisturbanceObserver::step`] (at the observer's nominal period; `t`
    /// times the detector's durations).
    ///
    /// # Errors
    /// [`Error::NonFiniteInput`] or [`Error::TimeNotIncreasing`] for `t`;
    /// with a friction model, [`Error::NonFiniteInput`] or
    /// [`Error::Overflow`] for `dtheta`, and [`Error::Overflow`] naming
    /// `friction` if F(θ̇) is beyond ±[`Scalar::ceiling`]; then whatever
    /// the observer rejects. The monitor is then unchanged (see the type's
    /// documentation).
    #[inline]
    pub fn step(
        &mut self,
        t: T,
        theta: SVector<T, N>,
        dtheta: SVector<T, N>,
        u: SVector<T, N>,
    ) -> Result<MonitorStep<T, N>, Error> {
        self.detector.check_time(t)?;
        let friction = match &self.friction {
            Some(f) => {
                check_input("dtheta", &dtheta)?;
                let torque = f.torque(&dtheta);
                check_ceiling("friction", &torque)?;
                Some(torque)
            }
            None => None,
        };
        let d_hat = self.observer.step(theta, dtheta, u)?;
        // |d̂| and |F| are within the ceiling (√max), so the sum is finite
        // and the detector, given a checked time, cannot refuse it.
        let tau_ext = match friction {
            Some(f) => d_hat + f,
            None => d_hat,
        };
        let status = self.detector.advance(t, &tau_ext);
        Ok(MonitorStep {
            tau_ext,
            in_contact: status.in_contact,
            event: status.event,
        })
    }

    /// The observer.
    pub fn observer(&self) -> &O {
        &self.observer
    }

    /// The friction model subtracted, if any.
    pub fn friction(&self) -> Option<&JointFriction<T, N>> {
        self.friction.as_ref()
    }

    /// The detector.
    pub fn detector(&self) -> &ContactDetector<T, N> {
        &self.detector
    }

    /// Whether an event is in progress.
    pub fn in_contact(&self) -> bool {
        self.detector.in_contact()
    }

    /// The event in progress, if any (see [`ContactDetector::ongoing`]).
    pub fn ongoing(&self) -> Option<ContactEvent<T>> {
        self.detector.ongoing()
    }

    /// Forgets the past: the observer starts over
    /// ([`DisturbanceObserver::reset`]) and the detector too.
    pub fn reset(&mut self) {
        self.observer.reset();
        self.detector.reset();
    }

    /// The parts, for a caller that wants the observer back.
    pub fn into_parts(self) -> (O, Option<JointFriction<T, N>>, ContactDetector<T, N>) {
        (self.observer, self.friction, self.detector)
    }
}

//! A contact, as the detector reports it.

use crate::Scalar;

/// One contact event: when it started and ended, how hard it was and which
/// joints felt it.
///
/// Times are the `t` given to [`ContactDetector::step`](crate::ContactDetector::step),
/// in seconds. For an event still in progress
/// ([`ContactDetector::ongoing`](crate::ContactDetector::ongoing)) `end` is
/// the latest sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactEvent<T: Scalar> {
    /// The first sample over `on` of the run that confirmed the event: the
    /// joint's |τ_ext| went over its `on` level here and stayed over it for
    /// `min_on`. Not the confirmation time: see [`Self::detected`].
    pub start: T,
    /// The sample at which the event was confirmed, ≥ start + min_on (the
    /// first sample at least `min_on` after `start`). `detected − start` is
    /// the detection delay the minimum duration costs.
    pub detected: T,
    /// The first sample of the quiet run that ended the event: from here on
    /// every joint stayed below its `off` level for `min_off`. The end is
    /// reported `min_off` later (or more, at the next sample).
    pub end: T,
    /// The largest |τ_ext,i| over the event's samples (from `start` to the
    /// latest sample), N·m (the input's units).
    pub peak: T,
    /// The joint (0-based) of the peak.
    pub peak_joint: usize,
    /// Bit i set if joint i's |τ_ext,i| went over its `on` level during the
    /// event.
    pub joints: u64,
    /// The highest-index joint over `on` (0-based): the contact is on that
    /// joint's body or beyond, since a contact force on body k produces no
    /// residual at the joints after k: τ_ext = J_kᵀ F, and the Jacobian of a
    /// point on body k has zero columns for the joints beyond it (De Luca and
    /// Mattone 2005).
    pub distal_joint: usize,
}

impl<T: Scalar> ContactEvent<T> {
    /// end − start, s.
    pub fn duration(&self) -> T {
        self.end - self.start
    }

    /// detected − start, s: how long after its start the event was known.
    pub fn delay(&self) -> T {
        self.detected - self.start
    }

    /// Whether joint `i` (0-based) went over its `on` level.
    pub fn involves(&self, i: usize) -> bool {
        i < 64 && self.joints & (1 << i) != 0
    }
}

//! Hysteresis and minimum durations on the external-torque residual.

use nalgebra::SVector;

use crate::Scalar;
use crate::contact::ContactEvent;
use crate::error::{Error, require_each, require_non_negative, require_positive};

/// What one detector step found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DetectorStep<T: Scalar> {
    /// Whether an event is in progress after this sample: true from the
    /// sample that confirmed it up to, not including, the one that ended it.
    pub in_contact: bool,
    /// The event that ended at this sample, if one did.
    pub event: Option<ContactEvent<T>>,
}

/// A joint's uninterrupted run over its `on` level, before an event is
/// confirmed: what the event would be if this run confirmed it.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Run<T> {
    since: T,
    peak: T,
    peak_joint: usize,
    joints: u64,
}

/// An event in progress.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Ongoing<T> {
    start: T,
    detected: T,
    peak: T,
    peak_joint: usize,
    joints: u64,
    /// The first sample of the current run with every joint below `off`.
    quiet_since: Option<T>,
    latest: T,
}

/// What one sample shows, computed once for every joint.
struct Sample<T> {
    peak: T,
    peak_joint: usize,
    /// Joints with |τ_i| > on_i.
    over: u64,
    /// Every joint has |τ_i| < off_i.
    quiet: bool,
}

/// A contact detector on the external torque τ_ext, joint by joint, after
/// Haddadin, De Luca and Albu-Schäffer (IEEE T-RO 33(6), 2017, §IV): a
/// residual threshold, made robust to noise by hysteresis and minimum
/// durations.
///
/// With per-joint levels 0 < off_i ≤ on_i:
///
/// ```text
/// start:  some joint i has |τ_ext,i| > on_i at every sample of [t_s, t]
///         with t − t_s ≥ min_on                 → event confirmed at t, start = t_s
/// end:    every joint has |τ_ext,j| < off_j at every sample of [t_e, t]
///         with t − t_e ≥ min_off                → event ends at t,   end = t_e
/// ```
///
/// `start` is the first sample over `on` of the run that confirmed the event
/// (of the joint whose run began first, when several confirm at once), not
/// the confirmation time: the detection delay `detected − start` is
/// `min_on` rounded up to the next sample, plus nothing else (the observer's
/// own lag, about 1/c for a momentum observer at rate c, comes before the
/// residual crosses `on`). A burst shorter than `min_on` is no event; a
/// residual chattering between `off` and `on`, or dipping below `off` for
/// less than `min_off`, does not split one. With samples t_k = k·h, an
/// event is confirmed at the first sample with t − t_s ≥ min_on; since the
/// differences of rounded times fall either side of an exact multiple m·h,
/// give min_on = (m − ½)·h for "over `on` at m + 1 consecutive samples,
/// detected m·h after the start" (and likewise for `min_off`).
///
/// A step allocates nothing, never panics and logs nothing. A rejected
/// sample (non-finite, or a time before the previous one) leaves the
/// detector exactly as it was.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactDetector<T: Scalar, const N: usize> {
    on: SVector<T, N>,
    off: SVector<T, N>,
    min_on: T,
    min_off: T,
    last_t: Option<T>,
    /// Per joint, its run over `on` while no event is in progress.
    pending: [Option<Run<T>>; N],
    contact: Option<Ongoing<T>>,
}

impl<T: Scalar, const N: usize> ContactDetector<T, N> {
    /// A detector with per-joint levels `on` and `off` (N·m, the input's
    /// units) and the minimum durations `min_on` and `min_off` (s).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the parameter (and joint): `on` and
    /// `off` must be finite and > 0 with off_i ≤ on_i (a hysteresis band, or
    /// none at off = on), `min_on` and `min_off` finite and ≥ 0.
    pub fn new(
        on: SVector<T, N>,
        off: SVector<T, N>,
        min_on: T,
        min_off: T,
    ) -> Result<Self, Error> {
        // The joints of an event are a u64 bitmask.
        const { assert!(N <= 64, "a contact detector has at most 64 joints") };
        require_each("on", &on, require_positive)?;
        require_each("off", &off, require_positive)?;
        for i in 0..N {
            if !(off[i] <= on[i]) {
                return Err(Error::InvalidParameter {
                    name: "off",
                    index: Some(i),
                    value: off[i].to_f64(),
                    requirement: "must be <= on",
                });
            }
        }
        require_non_negative("min_on", min_on)?;
        require_non_negative("min_off", min_off)?;
        Ok(Self {
            on,
            off,
            min_on,
            min_off,
            last_t: None,
            pending: [None; N],
            contact: None,
        })
    }

    /// The levels over which a joint counts as in contact, N·m.
    pub fn on(&self) -> &SVector<T, N> {
        &self.on
    }

    /// The levels below which a joint counts as free, N·m.
    pub fn off(&self) -> &SVector<T, N> {
        &self.off
    }

    /// How long a joint must stay over `on` before an event starts, s.
    pub fn min_on(&self) -> T {
        self.min_on
    }

    /// How long every joint must stay below `off` before an event ends, s.
    pub fn min_off(&self) -> T {
        self.min_off
    }

    /// Whether an event is in progress.
    pub fn in_contact(&self) -> bool {
        self.contact.is_some()
    }

    /// The event in progress, if any, as it stands: `end` is the latest
    /// sample's time.
    pub fn ongoing(&self) -> Option<ContactEvent<T>> {
        self.contact.map(|c| event(&c, c.latest))
    }

    /// The time of the latest accepted sample, if any.
    pub fn last_time(&self) -> Option<T> {
        self.last_t
    }

    /// Forgets the past, including an event in progress (it is not
    /// reported).
    pub fn reset(&mut self) {
        self.last_t = None;
        self.pending = [None; N];
        self.contact = None;
    }

    /// One sample: the residual `tau_ext` at time `t` (s).
    ///
    /// # Errors
    /// [`Error::NonFiniteInput`] naming `t` or `tau_ext` and the joint,
    /// [`Error::TimeNotIncreasing`] if `t` is before the previous sample. The
    /// detector is then exactly as it was.
    #[inline]
    pub fn step(&mut self, t: T, tau_ext: SVector<T, N>) -> Result<DetectorStep<T>, Error> {
        self.check_time(t)?;
        for index in 0..N {
            if !tau_ext[index].is_finite() {
                return Err(Error::NonFiniteInput {
                    name: "tau_ext",
                    index,
                    value: tau_ext[index].to_f64(),
                });
            }
        }
        Ok(self.advance(t, &tau_ext))
    }

    /// Checks a sample time without taking it: finite and not before the
    /// previous sample.
    ///
    /// # Errors
    /// As [`Self::step`] for `t`.
    #[inline]
    pub fn check_time(&self, t: T) -> Result<(), Error> {
        if !t.is_finite() {
            return Err(Error::NonFiniteInput {
                name: "t",
                index: 0,
                value: t.to_f64(),
            });
        }
        match self.last_t {
            Some(previous) if t < previous => Err(Error::TimeNotIncreasing {
                t: t.to_f64(),
                previous: previous.to_f64(),
            }),
            _ => Ok(()),
        }
    }

    /// The step on a sample already checked: `t` passed [`Self::check_time`]
    /// and every entry of `tau` is finite.
    #[inline]
    pub(crate) fn advance(&mut self, t: T, tau: &SVector<T, N>) -> DetectorStep<T> {
        self.last_t = Some(t);
        let s = self.sample(tau);
        let Some(mut c) = self.contact else {
            return DetectorStep {
                in_contact: self.watch(t, &s),
                event: None,
            };
        };
        if s.peak > c.peak {
            c.peak = s.peak;
            c.peak_joint = s.peak_joint;
        }
        c.joints |= s.over;
        c.latest = t;
        c.quiet_since = if s.quiet {
            c.quiet_since.or(Some(t))
        } else {
            None
        };
        match c.quiet_since {
            Some(quiet) if t - quiet >= self.min_off => {
                self.contact = None;
                DetectorStep {
                    in_contact: false,
                    event: Some(event(&c, quiet)),
                }
            }
            _ => {
                self.contact = Some(c);
                DetectorStep {
                    in_contact: true,
                    event: None,
                }
            }
        }
    }

    /// The peak, the joints over `on` and whether all are below `off`.
    #[inline(always)]
    fn sample(&self, tau: &SVector<T, N>) -> Sample<T> {
        let mut s = Sample {
            peak: T::zero(),
            peak_joint: 0,
            over: 0,
            quiet: true,
        };
        for i in 0..N {
            let a = tau[i].abs();
            if a > s.peak {
                s.peak = a;
                s.peak_joint = i;
            }
            if a > self.on[i] {
                s.over |= 1 << i;
            }
            if !(a < self.off[i]) {
                s.quiet = false;
            }
        }
        s
    }

    /// No event in progress: extends or drops each joint's run over `on`,
    /// and confirms an event when a run has lasted `min_on`. Returns whether
    /// it did.
    #[inline(always)]
    fn watch(&mut self, t: T, s: &Sample<T>) -> bool {
        if s.over == 0 {
            // The common case, free motion: nothing pending, nothing to scan.
            self.pending = [None; N];
            return false;
        }
        let mut confirmed: Option<Run<T>> = None;
        for i in 0..N {
            if s.over & (1 << i) == 0 {
                self.pending[i] = None;
                continue;
            }
            // Every run absorbs the whole sample: if it confirms, the event
            // holds everything seen since its start.
            let mut run = self.pending[i].unwrap_or(Run {
                since: t,
                peak: s.peak,
                peak_joint: s.peak_joint,
                joints: 0,
            });
            if s.peak > run.peak {
                run.peak = s.peak;
                run.peak_joint = s.peak_joint;
            }
            run.joints |= s.over;
            self.pending[i] = Some(run);
            if t - run.since >= self.min_on && confirmed.is_none_or(|c| run.since < c.since) {
                confirmed = Some(run);
            }
        }
        let Some(run) = confirmed else {
            return false;
        };
        self.pending = [None; N];
        self.contact = Some(Ongoing {
            start: run.since,
            detected: t,
            peak: run.peak,
            peak_joint: run.peak_joint,
            joints: run.joints,
            quiet_since: None,
            latest: t,
        });
        true
    }
}

/// The event of `c`, ending at `end`.
fn event<T: Scalar>(c: &Ongoing<T>, end: T) -> ContactEvent<T> {
    ContactEvent {
        start: c.start,
        detected: c.detected,
        end,
        peak: c.peak,
        peak_joint: c.peak_joint,
        joints: c.joints,
        // Never 0 in an event: the confirming joint is in it.
        distal_joint: 63usize.saturating_sub(c.joints.leading_zeros() as usize),
    }
}

//! What an observer checks in each sample and what it does with a bad one
//! (for loops where a sensor can glitch).

use nalgebra::SVector;

use crate::Scalar;
use crate::error::{Error, require_each};

/// What [`Observer::step`](crate::Observer::step) does with a sample it
/// rejects (non-finite, beyond a configured limit, or an absurd sample time).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum FaultPolicy {
    /// Return the error; the observer is exactly as it was before.
    #[default]
    Reject,
    /// Skip the sample: return the current estimate, held, and count the
    /// fault. The hold is not continued across the gap: the next good sample
    /// restarts the first-order hold (it returns the held estimate and the
    /// update resumes from the sample after it), so a glitch never enters
    /// the estimate.
    Hold,
}

impl FaultPolicy {
    /// Every policy, default first.
    pub const ALL: [FaultPolicy; 2] = [FaultPolicy::Reject, FaultPolicy::Hold];

    /// The policy's name as the bindings and files spell it: `"raise"`
    /// (return the error) or `"hold"`.
    pub const fn name(self) -> &'static str {
        match self {
            FaultPolicy::Reject => "raise",
            FaultPolicy::Hold => "hold",
        }
    }

    /// The policy named `name` (as [`Self::name`] spells it).
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|p| p.name() == name)
    }
}

/// Plausibility limits and options checked in every step. All off by
/// default.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Guard<T: Scalar, const N: usize> {
    /// Physical speed limit per joint, rad/s: a sample with |θ̇_i| above it is
    /// rejected as absurd.
    pub dtheta_max: Option<SVector<T, N>>,
    /// Input limit per joint: a sample whose |u_i| is above it is rejected.
    pub u_max: Option<SVector<T, N>>,
    /// How far a per-step sample time may stray from the nominal h: h must
    /// lie in [h_nominal / r, h_nominal · r] for r = `dt_ratio_max` (> 1).
    pub dt_ratio_max: Option<T>,
    /// The speeds the stability certificate was made for, per joint (for the
    /// paper's two-link result, (∞, θ̇2m)): samples beyond them are accepted
    /// but counted as uncertified, since (17) no longer guarantees decay.
    pub certified_dtheta_max: Option<SVector<T, N>>,
    /// Clamp each joint's estimate to ±bound (the state is clamped too, so
    /// nothing winds up beyond it), as users compensating with d̂ ask for.
    pub saturation: Option<SVector<T, N>>,
    /// What to do with a rejected sample.
    pub policy: FaultPolicy,
}

impl<T: Scalar, const N: usize> Default for Guard<T, N> {
    fn default() -> Self {
        Self {
            dtheta_max: None,
            u_max: None,
            dt_ratio_max: None,
            certified_dtheta_max: None,
            saturation: None,
            policy: FaultPolicy::Reject,
        }
    }
}

impl<T: Scalar, const N: usize> Guard<T, N> {
    /// Checks the limits: every bound must be > 0 (∞ allowed) and the ratio
    /// > 1.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the field and joint.
    pub fn validate(&self) -> Result<(), Error> {
        let positive = |name, v: &Option<SVector<T, N>>| match v {
            Some(v) => require_each(name, v, positive_or_infinite),
            None => Ok(()),
        };
        positive("dtheta_max", &self.dtheta_max)?;
        positive("u_max", &self.u_max)?;
        positive("certified_dtheta_max", &self.certified_dtheta_max)?;
        positive("saturation", &self.saturation)?;
        if let Some(r) = self.dt_ratio_max
            && !(r > T::one() && r.is_finite())
        {
            return Err(Error::InvalidParameter {
                name: "dt_ratio_max",
                index: None,
                value: r.to_f64(),
                requirement: "must be finite and > 1",
            });
        }
        Ok(())
    }
}

/// A limit must be > 0; +∞ means "no limit on this joint".
fn positive_or_infinite<T: Scalar>(name: &'static str, v: T) -> Result<T, Error> {
    if v > T::zero() {
        Ok(v)
    } else {
        Err(Error::InvalidParameter {
            name,
            index: None,
            value: v.to_f64(),
            requirement: "must be > 0 (or inf for no limit)",
        })
    }
}

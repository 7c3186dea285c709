//! The record of what an observer has seen.

use crate::Scalar;
use crate::error::Error;
use crate::observer::FaultPolicy;

/// What an observer has seen since it was built (or since
/// [`Observer::reset_health`](crate::Observer::reset_health)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Health<T> {
    /// Samples accepted.
    pub accepted: u64,
    /// Samples rejected (whatever the policy).
    pub rejected: u64,
    /// Of the rejected, those held under [`FaultPolicy::Hold`].
    pub held: u64,
    /// Accepted samples outside the certified speeds.
    pub uncertified: u64,
    /// Accepted samples whose estimate was clamped by the saturation.
    pub saturated: u64,
    /// The largest λ(L(θ))·h over the accepted updates: how hard the sample
    /// time pushes the discretization (explicit methods diverge past about 2).
    pub max_lambda_h: T,
    /// The last rejection.
    pub last_fault: Option<Error>,
}

impl<T: Scalar> Health<T> {
    /// Counts an accepted sample. Counters saturate at `u64::MAX` instead of
    /// wrapping.
    #[inline]
    pub(crate) fn record_accepted(&mut self, lambda_h: T, uncertified: bool, saturated: bool) {
        self.accepted = self.accepted.saturating_add(1);
        self.uncertified = self.uncertified.saturating_add(u64::from(uncertified));
        self.saturated = self.saturated.saturating_add(u64::from(saturated));
        if lambda_h > self.max_lambda_h {
            self.max_lambda_h = lambda_h;
        }
    }

    /// Counts a rejected sample and keeps the error.
    #[inline]
    pub(crate) fn record_rejected(&mut self, error: Error, policy: FaultPolicy) {
        self.rejected = self.rejected.saturating_add(1);
        if policy == FaultPolicy::Hold {
            self.held = self.held.saturating_add(1);
        }
        self.last_fault = Some(error);
    }

    /// Checks that a record is one an observer could have kept: held ≤
    /// rejected, uncertified and saturated ≤ accepted, and max λ·h finite and
    /// ≥ 0.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the field.
    pub fn validate(&self) -> Result<(), Error> {
        let count = |name, value: u64, at_most: u64, requirement| {
            if value <= at_most {
                Ok(())
            } else {
                Err(Error::InvalidParameter {
                    name,
                    index: None,
                    value: value as f64,
                    requirement,
                })
            }
        };
        count("held", self.held, self.rejected, "must be <= rejected")?;
        count(
            "uncertified",
            self.uncertified,
            self.accepted,
            "must be <= accepted",
        )?;
        count(
            "saturated",
            self.saturated,
            self.accepted,
            "must be <= accepted",
        )?;
        if !(self.max_lambda_h >= T::zero() && self.max_lambda_h.is_finite()) {
            return Err(Error::InvalidParameter {
                name: "max_lambda_h",
                index: None,
                value: self.max_lambda_h.to_f64(),
                requirement: "must be finite and >= 0",
            });
        }
        Ok(())
    }
}

impl<T: Scalar> Default for Health<T> {
    fn default() -> Self {
        Self {
            accepted: 0,
            rejected: 0,
            held: 0,
            uncertified: 0,
            saturated: 0,
            max_lambda_h: T::zero(),
            last_fault: None,
        }
    }
}

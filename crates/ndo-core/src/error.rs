//! The one error type of the crate.

use core::fmt;

use crate::method::Method;

/// What went wrong, naming the argument or parameter and its value.
///
/// Values are widened to `f64` so that the error is the same type for `f32`
/// and `f64` observers and stays `Copy`. Constructors return it for invalid
/// parameters; [`Observer::step`](crate::Observer::step) returns it for a
/// rejected sample, and then leaves the observer exactly as it was.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Error {
    /// A parameter is out of its domain (not finite, or not positive where it
    /// must be).
    InvalidParameter {
        /// The parameter's name, as in the API.
        name: &'static str,
        /// The joint index, for per-joint parameters.
        index: Option<usize>,
        /// Its value.
        value: f64,
        /// What it must satisfy, e.g. `"must be > 0"`.
        requirement: &'static str,
    },
    /// The inertia parameters give a J(θ) that is not positive definite for
    /// every θ (DESIGN.md §1): `condition` failed with the stated margin.
    NotPositiveDefinite {
        /// The condition that failed, as a formula.
        condition: &'static str,
        /// The value of the left side minus the right side (≤ 0 here).
        margin: f64,
    },
    /// The observer gain Y is unusable: singular, or `Y + Yᵀ` is not positive
    /// definite, so the frozen-L error dynamics need not decay.
    InvalidGain {
        /// Which property failed.
        reason: &'static str,
    },
    /// The method cannot keep the observer stable at this gain and sample time.
    UnstableMethod {
        /// The refused method.
        method: Method,
        /// The sample time asked for, in s.
        h: f64,
        /// The largest stable sample time for this method and gain, in s.
        h_max: f64,
        /// The largest λ(L)·h over the arm's configurations at the asked h.
        lambda_h: f64,
    },
    /// A step was given a non-finite value.
    NonFiniteInput {
        /// The argument: `"theta"`, `"dtheta"`, `"u"`, `"h"` ...
        name: &'static str,
        /// The joint index within the argument (0 for scalars).
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// A step input is finite but beyond its configured plausibility limit.
    OutOfRange {
        /// The argument: `"dtheta"` or `"u"`.
        name: &'static str,
        /// The joint index.
        index: usize,
        /// The offending value.
        value: f64,
        /// The configured limit on its magnitude.
        limit: f64,
    },
    /// A per-step sample time far from the nominal one.
    SampleTimeOutOfRange {
        /// The sample time given, s.
        h: f64,
        /// The nominal sample time, s.
        nominal: f64,
        /// The configured ratio limit.
        ratio: f64,
    },
    /// A step's sample time is not positive.
    InvalidSampleTime {
        /// The sample time given, in s.
        h: f64,
    },
    /// The step's inputs are finite but so large that the new estimate is not;
    /// the sample is rejected instead of poisoning the state.
    NonFiniteEstimate,
    /// The arm's inertia matrix could not be inverted at the given
    /// configuration (only possible for arms that skip validation).
    SingularInertia,
    /// A simulation's plant state left the finite numbers.
    SimulationDiverged {
        /// Time at which it happened, in s.
        t: f64,
    },
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Error::InvalidParameter {
                name,
                index: None,
                value,
                requirement,
            } => write!(f, "{name} = {value:e} is invalid: {requirement}"),
            Error::InvalidParameter {
                name,
                index: Some(i),
                value,
                requirement,
            } => write!(f, "{name}[{i}] = {value:e} is invalid: {requirement}"),
            Error::NotPositiveDefinite { condition, margin } => write!(
                f,
                "inertia J(θ) is not positive definite for every θ: \
                 {condition} fails (left minus right = {margin:e})"
            ),
            Error::InvalidGain { reason } => write!(f, "observer gain Y is invalid: {reason}"),
            Error::UnstableMethod {
                method,
                h,
                h_max,
                lambda_h,
            } => write!(
                f,
                "method {method} is unstable at h = {h:e} s (max λ(L)·h = {lambda_h:.3}); \
                 the largest stable h for this gain is {h_max:.4e} s, or use method foh"
            ),
            Error::NonFiniteInput { name, index, value } => {
                write!(f, "{name}[{index}] = {value} is not finite")
            }
            Error::OutOfRange {
                name,
                index,
                value,
                limit,
            } => write!(
                f,
                "{name}[{index}] = {value} is beyond the configured limit ±{limit}: sample rejected"
            ),
            Error::SampleTimeOutOfRange { h, nominal, ratio } => write!(
                f,
                "h = {h:e} s is more than {ratio} times away from the nominal {nominal:e} s: \
                 sample rejected"
            ),
            Error::InvalidSampleTime { h } => {
                write!(
                    f,
                    "h = {h:e} is invalid: the sample time must be finite and > 0"
                )
            }
            Error::NonFiniteEstimate => f.write_str(
                "the sample is finite but too large: the estimate would overflow; \
                 sample rejected, state unchanged",
            ),
            Error::SingularInertia => f.write_str("inertia matrix J(θ) is singular"),
            Error::SimulationDiverged { t } => {
                write!(
                    f,
                    "the simulated plant state became non-finite at t = {t} s"
                )
            }
        }
    }
}

impl core::error::Error for Error {}

/// `value` if `ok`, else an [`Error::InvalidParameter`] naming it.
fn require<T: crate::Scalar>(
    name: &'static str,
    value: T,
    ok: bool,
    requirement: &'static str,
) -> Result<T, Error> {
    if ok {
        Ok(value)
    } else {
        Err(Error::InvalidParameter {
            name,
            index: None,
            value: value.to_f64(),
            requirement,
        })
    }
}

/// Checks that a parameter is finite and strictly positive.
pub(crate) fn require_positive<T: crate::Scalar>(name: &'static str, value: T) -> Result<T, Error> {
    let ok = value.is_finite() && value > T::zero();
    require(name, value, ok, "must be finite and > 0")
}

/// Checks that a parameter is finite and not negative.
pub(crate) fn require_non_negative<T: crate::Scalar>(
    name: &'static str,
    value: T,
) -> Result<T, Error> {
    let ok = value.is_finite() && value >= T::zero();
    require(name, value, ok, "must be finite and >= 0")
}

/// Checks that a parameter is finite.
pub(crate) fn require_finite<T: crate::Scalar>(name: &'static str, value: T) -> Result<T, Error> {
    require(name, value, value.is_finite(), "must be finite")
}

/// Checks every entry of a step input for finiteness.
#[inline]
pub(crate) fn check_finite_input<T: crate::Scalar, const N: usize>(
    name: &'static str,
    v: &nalgebra::SVector<T, N>,
) -> Result<(), Error> {
    for (index, x) in v.iter().enumerate() {
        if !x.is_finite() {
            return Err(Error::NonFiniteInput {
                name,
                index,
                value: x.to_f64(),
            });
        }
    }
    Ok(())
}

/// Applies a scalar check to every joint of a per-joint parameter, naming the
/// joint on failure.
pub(crate) fn require_each<T: crate::Scalar, const N: usize>(
    name: &'static str,
    v: &nalgebra::SVector<T, N>,
    check: fn(&'static str, T) -> Result<T, Error>,
) -> Result<(), Error> {
    for (i, x) in v.iter().enumerate() {
        if let Err(Error::InvalidParameter {
            value, requirement, ..
        }) = check(name, *x)
        {
            return Err(Error::InvalidParameter {
                name,
                index: Some(i),
                value,
                requirement,
            });
        }
    }
    Ok(())
}

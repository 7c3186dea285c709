//! The one error type of the crate.

use core::fmt;

use crate::observer::Method;

/// Formats a number as a person writes it: `0`, `0.001`, `50`, `2.5e-9`,
/// `1e300`, `inf`, `NaN`: plain decimal from 1e-4 up to 1e15 and the
/// shortest exponent form outside, both the shortest text that reads back
/// as the same `f64`. Never `0e0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Num(pub f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = self.0;
        let a = v.abs();
        if v == 0.0 || !v.is_finite() || (1e-4..1e15).contains(&a) {
            write!(f, "{v}")
        } else {
            write!(f, "{v:e}")
        }
    }
}

/// What went wrong, naming the argument or parameter and its value.
///
/// Values are widened to `f64` so that the error is the same type for `f32`
/// and `f64` observers and stays `Copy`. Constructors return it for invalid
/// parameters; [`Observer::step`](crate::Observer::step) returns it for a
/// rejected sample, and then leaves the observer exactly as it was. The
/// accessors ([`Error::argument`], [`Error::joint`], [`Error::value`],
/// [`Error::limit`]) give the fields without matching on the variant.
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
    /// every θ (docs/theory.md §1): `condition` failed with the stated margin.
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
        /// The argument: `"theta"`, `"dtheta"`, `"u"`, `"d0"` ...
        name: &'static str,
        /// The joint index within the argument.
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
    /// A value is finite but too large for the observer's arithmetic: an
    /// input, the bias G(θ, θ̇) it gives, or the estimate it would lead to
    /// is beyond √(largest finite number), past which a later ordinary
    /// sample could overflow. The sample is rejected so that the observer can
    /// never be left in a state from which it cannot step.
    Overflow {
        /// What overflowed: `"theta"`, `"dtheta"`, `"u"`, `"G"` (the bias
        /// G(θ, θ̇)) or `"estimate"`.
        name: &'static str,
        /// The joint index.
        index: usize,
        /// The offending value (possibly infinite).
        value: f64,
        /// The largest magnitude the observer accepts.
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
    /// A sample time that is not finite and > 0, or whose reciprocal is not
    /// finite.
    InvalidSampleTime {
        /// The sample time given, in s.
        h: f64,
    },
    /// A sample's time stamp is before the previous sample's.
    TimeNotIncreasing {
        /// The time given, s.
        t: f64,
        /// The previous sample's time, s.
        previous: f64,
    },
    /// A batch continues an observer whose input since its last sample is
    /// unknown (its last sample came from a single step, which is given the
    /// input *before* its sample, not after): the batch needs that input.
    UnknownInput,
    /// The arm's inertia matrix could not be inverted at the given
    /// configuration (only possible for arms that skip validation).
    SingularInertia,
}

impl Error {
    /// The argument or parameter the error is about, as the API names it
    /// (`"theta"`, `"c"`, `"h"`, `"u0"` ...), if there is one.
    pub fn argument(&self) -> Option<&'static str> {
        match *self {
            Error::InvalidParameter { name, .. }
            | Error::NonFiniteInput { name, .. }
            | Error::OutOfRange { name, .. }
            | Error::Overflow { name, .. } => Some(name),
            Error::UnstableMethod { .. } => Some("method"),
            Error::InvalidGain { .. } => Some("gain"),
            Error::SampleTimeOutOfRange { .. } | Error::InvalidSampleTime { .. } => Some("h"),
            Error::UnknownInput => Some("u0"),
            Error::TimeNotIncreasing { .. } => Some("t"),
            Error::NotPositiveDefinite { .. } | Error::SingularInertia => None,
        }
    }

    /// The joint index (0-based) the error is about, if any.
    pub fn joint(&self) -> Option<usize> {
        match *self {
            Error::InvalidParameter { index, .. } => index,
            Error::NonFiniteInput { index, .. }
            | Error::OutOfRange { index, .. }
            | Error::Overflow { index, .. } => Some(index),
            _ => None,
        }
    }

    /// The offending value, if the error has one (for sample-time errors,
    /// the sample time in s).
    pub fn value(&self) -> Option<f64> {
        match *self {
            Error::InvalidParameter { value, .. }
            | Error::NonFiniteInput { value, .. }
            | Error::OutOfRange { value, .. }
            | Error::Overflow { value, .. } => Some(value),
            Error::UnstableMethod { h, .. }
            | Error::SampleTimeOutOfRange { h, .. }
            | Error::InvalidSampleTime { h } => Some(h),
            Error::TimeNotIncreasing { t, .. } => Some(t),
            _ => None,
        }
    }

    /// The limit the value crossed, if the error has one: a configured
    /// limit, the overflow ceiling, the largest stable sample time, or the
    /// nearer end of the allowed sample-time range.
    pub fn limit(&self) -> Option<f64> {
        match *self {
            Error::OutOfRange { limit, .. } | Error::Overflow { limit, .. } => Some(limit),
            Error::UnstableMethod { h_max, .. } => Some(h_max),
            Error::TimeNotIncreasing { previous, .. } => Some(previous),
            Error::SampleTimeOutOfRange { h, nominal, ratio } => Some(if h > nominal {
                nominal * ratio
            } else {
                nominal / ratio
            }),
            _ => None,
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Error::InvalidParameter {
                name,
                index: None,
                value,
                requirement,
            } => write!(f, "{name} = {} is invalid: {requirement}", Num(value)),
            Error::InvalidParameter {
                name,
                index: Some(i),
                value,
                requirement,
            } => write!(f, "{name}[{i}] = {} is invalid: {requirement}", Num(value)),
            Error::NotPositiveDefinite { condition, margin } => write!(
                f,
                "inertia J(θ) is not positive definite for every θ: \
                 {condition} fails (left minus right = {})",
                Num(margin)
            ),
            Error::InvalidGain { reason } => write!(f, "observer gain Y is invalid: {reason}"),
            Error::UnstableMethod {
                method,
                h,
                h_max,
                lambda_h,
            } => write!(
                f,
                "method {method} is unstable at h = {} s (max λ(L)·h = {lambda_h:.3}); \
                 the largest stable h for this gain is {h_max:.4e} s, or use method foh",
                Num(h)
            ),
            Error::NonFiniteInput { name, index, value } => {
                write!(f, "{name}[{index}] = {} is not finite", Num(value))
            }
            Error::OutOfRange {
                name,
                index,
                value,
                limit,
            } => write!(
                f,
                "{name}[{index}] = {} is beyond the configured limit ±{}: sample rejected",
                Num(value),
                Num(limit)
            ),
            Error::Overflow {
                name: "G",
                index,
                value,
                limit,
            } => write!(
                f,
                "the sample gives G(θ, θ̇)[{index}] = {}, beyond ±{}: the sample is too large \
                 for the observer's arithmetic; sample rejected, state unchanged",
                Num(value),
                Num(limit)
            ),
            Error::Overflow {
                name: "estimate",
                index,
                value,
                limit,
            } => write!(
                f,
                "the sample would make the estimate d̂[{index}] = {}, beyond ±{}: the sample \
                 is too large; sample rejected, state unchanged",
                Num(value),
                Num(limit)
            ),
            Error::Overflow {
                name,
                index,
                value,
                limit,
            } => write!(
                f,
                "{name}[{index}] = {} is beyond ±{}, too large for the observer's arithmetic: \
                 sample rejected",
                Num(value),
                Num(limit)
            ),
            Error::SampleTimeOutOfRange { h, nominal, ratio } => write!(
                f,
                "h = {} s is more than {} times away from the nominal {} s: sample rejected",
                Num(h),
                Num(ratio),
                Num(nominal)
            ),
            Error::InvalidSampleTime { h } => write!(
                f,
                "h = {} s is invalid: the sample time must be finite and > 0, with 1/h finite",
                Num(h)
            ),
            Error::TimeNotIncreasing { t, previous } => write!(
                f,
                "t = {} s is before the previous sample's t = {} s: sample rejected",
                Num(t),
                Num(previous)
            ),
            Error::UnknownInput => f.write_str(
                "u0 is needed: the observer's last sample came from a single step, which does \
                 not know the input applied after it; pass the input applied before the first \
                 row",
            ),
            Error::SingularInertia => f.write_str("inertia matrix J(θ) is singular"),
        }
    }
}

impl core::error::Error for Error {}

impl Error {
    /// `value` if it is finite and > 0, else an [`Error::InvalidParameter`]
    /// naming it: the check every constructor applies to such a parameter.
    ///
    /// # Errors
    /// As described.
    pub fn require_positive<T: crate::Scalar>(name: &'static str, value: T) -> Result<T, Error> {
        require_positive(name, value)
    }

    /// `value` if it is finite and ≥ 0, else an [`Error::InvalidParameter`].
    ///
    /// # Errors
    /// As described.
    pub fn require_non_negative<T: crate::Scalar>(
        name: &'static str,
        value: T,
    ) -> Result<T, Error> {
        require_non_negative(name, value)
    }

    /// `value` if it is finite, else an [`Error::InvalidParameter`].
    ///
    /// # Errors
    /// As described.
    pub fn require_finite<T: crate::Scalar>(name: &'static str, value: T) -> Result<T, Error> {
        require_finite(name, value)
    }

    /// Checks every joint of a per-joint parameter with `check`, naming the
    /// joint on failure.
    ///
    /// # Errors
    /// The first joint that fails, as [`Error::InvalidParameter`].
    pub fn require_each<T: crate::Scalar, const N: usize>(
        name: &'static str,
        v: &nalgebra::SVector<T, N>,
        check: fn(&'static str, T) -> Result<T, Error>,
    ) -> Result<(), Error> {
        require_each(name, v, check)
    }
}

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

/// Checks that every value of a parameter (a vector's or matrix's entries,
/// or a table row's fields) is finite: the first that is not is an
/// [`Error::InvalidParameter`] naming the parameter, `index` (the joint or
/// body it belongs to, if any) and the value, "must be finite".
pub(crate) fn require_all_finite<T: crate::Scalar>(
    name: &'static str,
    index: Option<usize>,
    values: impl IntoIterator<Item = T>,
) -> Result<(), Error> {
    match values.into_iter().find(|x| !x.is_finite()) {
        None => Ok(()),
        Some(x) => Err(Error::InvalidParameter {
            name,
            index,
            value: x.to_f64(),
            requirement: "must be finite",
        }),
    }
}

/// Checks that a sample time is finite, > 0 and has a finite reciprocal (a
/// subnormal h would make 1/h infinite).
#[inline]
pub(crate) fn check_sample_time<T: crate::Scalar>(h: T) -> Result<T, Error> {
    if h.is_finite() && h > T::zero() && (T::one() / h).is_finite() {
        Ok(h)
    } else {
        Err(Error::InvalidSampleTime { h: h.to_f64() })
    }
}

/// Hands the first entry x of `v` with |x| > [`Scalar::ceiling`](crate::Scalar::ceiling)
/// or x not finite, with its index, to `fail`: the one pass that
/// [`check_ceiling`] and [`check_input`] share. The test is written
/// !(|x| ≤ ceiling) so that NaN fails it too.
#[inline(always)]
fn scan_ceiling<T: crate::Scalar, const N: usize>(
    v: &nalgebra::SVector<T, N>,
    fail: impl FnOnce(usize, f64, f64) -> Error,
) -> Result<(), Error> {
    let ceiling = T::ceiling();
    for index in 0..N {
        if !(v[index].abs() <= ceiling) {
            return Err(fail(index, v[index].to_f64(), ceiling.to_f64()));
        }
    }
    Ok(())
}

/// Rejects a vector with an entry beyond ±[`Scalar::ceiling`](crate::Scalar::ceiling)
/// (or not finite), naming it: for values computed from a sample, such as
/// G(θ, θ̇) and the estimate.
#[inline]
pub(crate) fn check_ceiling<T: crate::Scalar, const N: usize>(
    name: &'static str,
    v: &nalgebra::SVector<T, N>,
) -> Result<(), Error> {
    scan_ceiling(v, |index, value, limit| overflow(name, index, value, limit))
}

// The error constructors are kept out of line: inlined, LLVM merged the
// failure exits of every check in a step and prepared their operands on the
// accepted path (measured with callgrind: 19 more instructions per step).
#[cold]
#[inline(never)]
fn overflow(name: &'static str, index: usize, value: f64, limit: f64) -> Error {
    Error::Overflow {
        name,
        index,
        value,
        limit,
    }
}

/// Checks every entry of an input in one pass: a non-finite entry is
/// [`Error::NonFiniteInput`], a finite one beyond
/// ±[`Scalar::ceiling`](crate::Scalar::ceiling) is [`Error::Overflow`].
#[inline]
pub(crate) fn check_input<T: crate::Scalar, const N: usize>(
    name: &'static str,
    v: &nalgebra::SVector<T, N>,
) -> Result<(), Error> {
    scan_ceiling(v, |index, value, limit| {
        input_error(name, index, value, limit)
    })
}

#[cold]
#[inline(never)]
fn input_error(name: &'static str, index: usize, value: f64, limit: f64) -> Error {
    if value.is_finite() {
        Error::Overflow {
            name,
            index,
            value,
            limit,
        }
    } else {
        Error::NonFiniteInput { name, index, value }
    }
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

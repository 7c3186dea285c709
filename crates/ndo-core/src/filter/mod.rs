//! Velocity filters. The paper low-pass filters the tachometer velocity
//! before it reaches the NDO and the controller (Section IV-C).
//!
//! Every filter runs one sample at a time (`process`), holds its state
//! explicitly, allocates nothing, and starts at steady state on its first
//! input so that it adds no start-up transient.
//!
//! A sample with a non-finite entry (or one so large that the state would
//! overflow) is rejected: the filter's state is left
//! exactly as it was and the sample is passed through unchanged, so that
//! whatever reads the output (the observer) sees the glitch and applies its
//! own fault policy, and one glitch cannot poison the samples after it
//! (docs/theory.md §7).

use nalgebra::SVector;

use crate::Scalar;
use crate::error::{Error, check_sample_time, require_positive};

/// A per-joint filter that runs one sample at a time.
pub trait Filter<T: Scalar, const N: usize> {
    /// Filters one sample. A sample with a non-finite entry is returned
    /// unchanged and does not enter the state.
    fn process(&mut self, x: SVector<T, N>) -> SVector<T, N>;
    /// Forgets the past; the next input restarts the filter at steady state.
    fn reset(&mut self);
}

/// Whether every entry is finite: a sample that is not is passed through.
#[inline(always)]
pub(crate) fn finite<T: Scalar, const N: usize>(x: &SVector<T, N>) -> bool {
    x.iter().all(|v| v.is_finite())
}

/// Checks a cutoff against the sample time; returns (cutoff, h).
pub(crate) fn check_cutoff<T: Scalar>(cutoff_hz: T, h: T) -> Result<(T, T), Error> {
    let f = require_positive("cutoff_hz", cutoff_hz)?;
    let h = check_sample_time(h)?;
    if !(f * h < T::of(0.5)) {
        return Err(Error::InvalidParameter {
            name: "cutoff_hz",
            index: None,
            value: f.to_f64(),
            requirement: "must be below the Nyquist frequency 1/(2h)",
        });
    }
    Ok((f, h))
}

mod butterworth;
mod difference;
mod first_order;
mod identity;
mod low_pass;

pub use butterworth::Butterworth2;
pub use difference::FilteredDifference;
pub use first_order::LowPass1;
pub use identity::Identity;
pub use low_pass::{LowPass, LowPassSpec};

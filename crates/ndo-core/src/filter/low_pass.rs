//! A low-pass filter chosen at run time.

use nalgebra::SVector;

use crate::Scalar;
use crate::error::Error;
use crate::filter::{Butterworth2, Filter, LowPass1};

/// A low-pass filter chosen at run time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LowPass<T: Scalar, const N: usize> {
    /// No filtering.
    None,
    /// [`LowPass1`].
    FirstOrder(LowPass1<T, N>),
    /// [`Butterworth2`].
    Butterworth(Butterworth2<T, N>),
}

/// Which low-pass filter to build, and its cutoff.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum LowPassSpec<T> {
    /// No filtering.
    #[default]
    None,
    /// First-order low-pass with this cutoff, Hz.
    FirstOrder(T),
    /// Second-order Butterworth with this cutoff, Hz.
    Butterworth(T),
}

impl<T: Scalar> LowPassSpec<T> {
    /// The filter kinds as the API spells them: `"none"`, `"lowpass"`
    /// (first order) and `"butterworth"` (second order).
    pub const KINDS: [&'static str; 3] = ["none", "lowpass", "butterworth"];

    /// The filter of kind `kind` (one of [`Self::KINDS`]; `"first-order"` is
    /// accepted for `"lowpass"`) with cutoff `cutoff_hz` (ignored for
    /// `"none"`); `None` for an unknown kind.
    pub fn from_kind(kind: &str, cutoff_hz: T) -> Option<Self> {
        match kind {
            "none" => Some(LowPassSpec::None),
            "lowpass" | "first-order" => Some(LowPassSpec::FirstOrder(cutoff_hz)),
            "butterworth" => Some(LowPassSpec::Butterworth(cutoff_hz)),
            _ => None,
        }
    }

    /// The kind's name, as in [`Self::KINDS`].
    pub fn kind(&self) -> &'static str {
        match self {
            LowPassSpec::None => "none",
            LowPassSpec::FirstOrder(_) => "lowpass",
            LowPassSpec::Butterworth(_) => "butterworth",
        }
    }
}

impl<T: Scalar, const N: usize> LowPass<T, N> {
    /// Builds the filter `spec` for sample time `h`.
    ///
    /// # Errors
    /// As [`LowPass1::new`].
    pub fn new(spec: LowPassSpec<T>, h: T) -> Result<Self, Error> {
        Ok(match spec {
            LowPassSpec::None => LowPass::None,
            LowPassSpec::FirstOrder(f) => LowPass::FirstOrder(LowPass1::new(f, h)?),
            LowPassSpec::Butterworth(f) => LowPass::Butterworth(Butterworth2::new(f, h)?),
        })
    }
}

impl<T: Scalar, const N: usize> Filter<T, N> for LowPass<T, N> {
    #[inline]
    fn process(&mut self, x: SVector<T, N>) -> SVector<T, N> {
        match self {
            LowPass::None => x,
            LowPass::FirstOrder(f) => f.process(x),
            LowPass::Butterworth(f) => f.process(x),
        }
    }

    fn reset(&mut self) {
        match self {
            LowPass::None => {}
            LowPass::FirstOrder(f) => f.reset(),
            LowPass::Butterworth(f) => f.reset(),
        }
    }
}

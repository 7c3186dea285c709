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
fn finite<T: Scalar, const N: usize>(x: &SVector<T, N>) -> bool {
    x.iter().all(|v| v.is_finite())
}

/// Checks a cutoff against the sample time; returns (cutoff, h).
fn check_cutoff<T: Scalar>(cutoff_hz: T, h: T) -> Result<(T, T), Error> {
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

/// First-order low-pass 1/(τs + 1), τ = 1/(2π f_c), discretized exactly for a
/// piecewise-constant input: y_k = y_{k−1} + α (x_k − y_{k−1}),
/// α = 1 − exp(−h/τ).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LowPass1<T: Scalar, const N: usize> {
    alpha: T,
    y: Option<SVector<T, N>>,
}

impl<T: Scalar, const N: usize> LowPass1<T, N> {
    /// A filter with cutoff `cutoff_hz` (Hz) at sample time `h` (s).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a cutoff not > 0 or not below Nyquist,
    /// [`Error::InvalidSampleTime`] for a bad `h`.
    pub fn new(cutoff_hz: T, h: T) -> Result<Self, Error> {
        let (f, h) = check_cutoff(cutoff_hz, h)?;
        let alpha = -(-(T::two_pi() * f * h)).exp_m1();
        Ok(Self { alpha, y: None })
    }
}

impl<T: Scalar, const N: usize> Filter<T, N> for LowPass1<T, N> {
    #[inline]
    fn process(&mut self, x: SVector<T, N>) -> SVector<T, N> {
        if !finite(&x) {
            return x;
        }
        let y = match self.y {
            Some(y) => y + (x - y) * self.alpha,
            None => x,
        };
        if !finite(&y) {
            return x; // so large that the state would overflow
        }
        self.y = Some(y);
        y
    }

    fn reset(&mut self) {
        self.y = None;
    }
}

/// Second-order Butterworth low-pass, from the analog prototype
/// ω² / (s² + √2 ω s + ω²) by the bilinear transform with the cutoff
/// prewarped (K = tan(π f_c h)), run in transposed direct form II:
///
/// ```text
/// b0 = K²/n, b1 = 2 b0, b2 = b0, a1 = 2 (K² − 1)/n, a2 = (1 − √2 K + K²)/n,
/// n = 1 + √2 K + K²
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Butterworth2<T: Scalar, const N: usize> {
    b0: T,
    b1: T,
    b2: T,
    a1: T,
    a2: T,
    state: Option<(SVector<T, N>, SVector<T, N>)>,
}

impl<T: Scalar, const N: usize> Butterworth2<T, N> {
    /// A filter with cutoff `cutoff_hz` (Hz) at sample time `h` (s).
    ///
    /// # Errors
    /// As [`LowPass1::new`].
    pub fn new(cutoff_hz: T, h: T) -> Result<Self, Error> {
        let (f, h) = check_cutoff(cutoff_hz, h)?;
        let k = (T::pi() * f * h).tan();
        let sqrt2 = T::of(core::f64::consts::SQRT_2);
        let k2 = k * k;
        let n = T::one() / (T::one() + sqrt2 * k + k2);
        let b0 = k2 * n;
        Ok(Self {
            b0,
            b1: b0 + b0,
            b2: b0,
            a1: T::of(2.0) * (k2 - T::one()) * n,
            a2: (T::one() - sqrt2 * k + k2) * n,
            state: None,
        })
    }
}

impl<T: Scalar, const N: usize> Filter<T, N> for Butterworth2<T, N> {
    #[inline]
    fn process(&mut self, x: SVector<T, N>) -> SVector<T, N> {
        if !finite(&x) {
            return x;
        }
        // Steady state for a constant input x (unit DC gain):
        // s1 = (1 − b0) x, s2 = (b2 − a2) x.
        let (s1, s2) = self
            .state
            .unwrap_or((x * (T::one() - self.b0), x * (self.b2 - self.a2)));
        let y = x * self.b0 + s1;
        let n1 = x * self.b1 - y * self.a1 + s2;
        let n2 = x * self.b2 - y * self.a2;
        if !(finite(&y) && finite(&n1) && finite(&n2)) {
            return x; // so large that the state would overflow
        }
        self.state = Some((n1, n2));
        y
    }

    fn reset(&mut self) {
        self.state = None;
    }
}

/// Passes samples through unchanged.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Identity;

impl<T: Scalar, const N: usize> Filter<T, N> for Identity {
    #[inline]
    fn process(&mut self, x: SVector<T, N>) -> SVector<T, N> {
        x
    }
    fn reset(&mut self) {}
}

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

/// Velocity from sampled positions: the backward difference (θ_k − θ_{k−1})/h
/// through a low-pass filter `F`. The difference alone delays by h/2 and
/// amplifies noise by 1/h; the filter trades more delay for less noise.
/// The first sample has no predecessor and gives velocity 0. A non-finite
/// position is rejected: the state is unchanged and the output is NaN on
/// every joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FilteredDifference<T: Scalar, F, const N: usize> {
    inv_h: T,
    filter: F,
    last: Option<SVector<T, N>>,
}

impl<T: Scalar, F: Filter<T, N>, const N: usize> FilteredDifference<T, F, N> {
    /// A differentiator at sample time `h` (s) followed by `filter`, which
    /// must be designed for the same `h`.
    ///
    /// # Errors
    /// [`Error::InvalidSampleTime`] for `h` not finite and > 0.
    pub fn new(h: T, filter: F) -> Result<Self, Error> {
        let h = check_sample_time(h)?;
        Ok(Self {
            inv_h: T::one() / h,
            filter,
            last: None,
        })
    }
}

impl<T: Scalar, F: Filter<T, N>, const N: usize> Filter<T, N> for FilteredDifference<T, F, N> {
    /// Takes a position sample, returns the velocity estimate.
    #[inline]
    fn process(&mut self, theta: SVector<T, N>) -> SVector<T, N> {
        if !finite(&theta) {
            return SVector::repeat(T::of(f64::NAN));
        }
        let raw = match self.last {
            Some(prev) => (theta - prev) * self.inv_h,
            None => SVector::zeros(),
        };
        if !finite(&raw) {
            return raw;
        }
        self.last = Some(theta);
        self.filter.process(raw)
    }

    fn reset(&mut self) {
        self.last = None;
        self.filter.reset();
    }
}

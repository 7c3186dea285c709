//! Reference trajectories for the closed loop.

use ndo_core::nalgebra::SVector;

use crate::fourier::FourierSeries;
use ndo_core::Error;
use ndo_core::Scalar;

/// One joint's reference waveform.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Waveform<T> {
    /// A constant position.
    Constant {
        /// Position, rad.
        value: T,
    },
    /// `offset + amplitude` for the first half of each period and
    /// `offset − amplitude` for the second (the paper's square-wave command).
    Square {
        /// Half the peak-to-peak swing, rad.
        amplitude: T,
        /// Period, s.
        period: T,
        /// Centre, rad.
        offset: T,
    },
    /// `offset + amplitude sin(2π t / period + phase)`.
    Sine {
        /// Amplitude, rad.
        amplitude: T,
        /// Period, s.
        period: T,
        /// Centre, rad.
        offset: T,
        /// Phase at t = 0, rad.
        phase: T,
    },
    /// A finite Fourier series, the excitation trajectories of
    /// identification:
    /// `q0 + Σ_l a_l/(l ω) sin(l ω t) − b_l/(l ω) cos(l ω t)`, ω = 2π / period
    /// (see [`FourierSeries`]). Its parameters are checked when the series
    /// is built, so it is valid by construction.
    Fourier(FourierSeries<T>),
}

impl<T: Scalar> Waveform<T> {
    /// Checks the parameters.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a non-finite value or a period not > 0.
    pub fn validate(&self) -> Result<(), Error> {
        match *self {
            Waveform::Constant { value } => {
                Error::require_finite("value", value)?;
            }
            Waveform::Square {
                amplitude,
                period,
                offset,
            } => {
                Error::require_finite("amplitude", amplitude)?;
                Error::require_positive("period", period)?;
                Error::require_finite("offset", offset)?;
            }
            Waveform::Sine {
                amplitude,
                period,
                offset,
                phase,
            } => {
                Error::require_finite("amplitude", amplitude)?;
                Error::require_positive("period", period)?;
                Error::require_finite("offset", offset)?;
                Error::require_finite("phase", phase)?;
            }
            // FourierSeries::new has checked it and its fields are private.
            Waveform::Fourier(_) => {}
        }
        Ok(())
    }

    /// Position, velocity and acceleration at time `t` (the square wave's
    /// derivatives are zero: its jumps are steps for the PD terms).
    pub fn sample(&self, t: T) -> (T, T, T) {
        let zero = T::zero();
        match *self {
            Waveform::Constant { value } => (value, zero, zero),
            Waveform::Square {
                amplitude,
                period,
                offset,
            } => {
                let cycles = t / period;
                let phase = cycles - cycles.floor();
                let level = if phase < T::of(0.5) {
                    amplitude
                } else {
                    -amplitude
                };
                (offset + level, zero, zero)
            }
            Waveform::Sine {
                amplitude,
                period,
                offset,
                phase,
            } => {
                let omega = T::two_pi() / period;
                let (s, c) = (omega * t + phase).sin_cos();
                (
                    offset + amplitude * s,
                    amplitude * omega * c,
                    -amplitude * omega * omega * s,
                )
            }
            // Analytic derivatives, like Sine's: the controller feeds θ̇r
            // and θ̈r forward, so a differentiated reference would show up
            // as tracking error.
            Waveform::Fourier(series) => series.sample(t),
        }
    }
}

/// A reference position, velocity and acceleration for every joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferenceSample<T: Scalar, const N: usize> {
    /// θr, rad.
    pub theta: SVector<T, N>,
    /// θ̇r, rad/s.
    pub dtheta: SVector<T, N>,
    /// θ̈r, rad/s².
    pub ddtheta: SVector<T, N>,
}

/// A reference made of one waveform per joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reference<T, const N: usize> {
    joints: [Waveform<T>; N],
}

impl<T: Scalar, const N: usize> Reference<T, N> {
    /// One waveform per joint.
    ///
    /// # Errors
    /// As [`Waveform::validate`].
    pub fn new(joints: [Waveform<T>; N]) -> Result<Self, Error> {
        for w in &joints {
            w.validate()?;
        }
        Ok(Self { joints })
    }

    /// The waveforms.
    pub fn joints(&self) -> &[Waveform<T>; N] {
        &self.joints
    }

    /// The reference at time `t`.
    pub fn sample(&self, t: T) -> ReferenceSample<T, N> {
        let mut out = ReferenceSample {
            theta: SVector::zeros(),
            dtheta: SVector::zeros(),
            ddtheta: SVector::zeros(),
        };
        for (i, w) in self.joints.iter().enumerate() {
            let (p, v, a) = w.sample(t);
            out.theta[i] = p;
            out.dtheta[i] = v;
            out.ddtheta[i] = a;
        }
        out
    }
}

impl<T: Scalar> Reference<T, 2> {
    /// The default scenario's square waves: link 1 ±0.5 rad with a 4 s
    /// period, link 2 ±0.3 rad with a 3 s period (different periods so the
    /// links' reversals do not line up).
    pub fn paper_square_waves() -> Self {
        Self {
            joints: [
                Waveform::Square {
                    amplitude: T::of(0.5),
                    period: T::of(4.0),
                    offset: T::zero(),
                },
                Waveform::Square {
                    amplitude: T::of(0.3),
                    period: T::of(3.0),
                    offset: T::zero(),
                },
            ],
        }
    }
}

//! The simulator's errors.

use core::fmt;

use ndo_core::{Error, Num};

/// Why a simulation could not be built or run.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum SimError {
    /// A parameter of the simulation, the arm or the observer is invalid, or
    /// the observer rejected a sample.
    Invalid(Error),
    /// The plant's state left the finite numbers.
    Diverged {
        /// Time at which it happened, s.
        t: f64,
    },
}

impl From<Error> for SimError {
    fn from(e: Error) -> Self {
        SimError::Invalid(e)
    }
}

impl fmt::Display for SimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SimError::Invalid(e) => e.fmt(f),
            SimError::Diverged { t } => write!(
                f,
                "the simulated plant state became non-finite at t = {} s",
                Num(*t)
            ),
        }
    }
}

impl core::error::Error for SimError {}

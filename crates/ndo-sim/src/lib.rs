//! # ndo-sim
//!
//! The test bench of ndo: everything needed to simulate the paper's Section
//! IV around any disturbance observer, and nothing the observer itself needs.
//! `no_std`, no allocation, `f32` or `f64`, like ndo-core.
//!
//! - the plant's friction ([`Friction`]: eqs. 30, 33, 34, the paper's values
//!   31–32);
//! - reference trajectories ([`Reference`], [`Waveform`]), the excitation
//!   trajectories of identification among them ([`FourierSeries`]);
//! - computed-torque control with feed-forward ([`ComputedTorque`], Fig. 7);
//! - seeded sensor noise ([`GaussianNoise`]);
//! - the closed loop over any [`DisturbanceObserver`](ndo_core::DisturbanceObserver)
//!   ([`ClosedLoop`]), integrated by [`rk4_step`];
//! - the metrics the paper's figures are judged by ([`estimate_error`],
//!   [`steady_state_error`]);
//! - the paper's own setup ([`paper_closed_loop`], [`paper_closed_loop_with`],
//!   [`PaperClosedLoop`], [`SimConfig::paper`]).

#![cfg_attr(not(feature = "std"), no_std)]
#![forbid(unsafe_code)]

mod closed_loop;
mod control;
mod error;
mod fourier;
mod friction;
mod integrate;
mod metrics;
mod noise;
mod paper;
mod reference;

pub use closed_loop::{ArmState, ClosedLoop, LoadStep, SimConfig, SimRecord};
pub use control::ComputedTorque;
pub use error::SimError;
pub use fourier::{FourierSeries, MAX_HARMONICS};
pub use friction::{
    CoulombViscous, Friction, FrictionModel, Frictionless, PAPER_COULOMB, PAPER_REST_WIDTH,
    PAPER_VISCOUS, RevisedFriction,
};
pub use integrate::rk4_step;
pub use metrics::{ErrorSummary, estimate_error, peak_abs, steady_state_error};
pub use noise::GaussianNoise;
pub use paper::{PaperClosedLoop, paper_closed_loop, paper_closed_loop_with};
pub use reference::{Reference, ReferenceSample, Waveform};

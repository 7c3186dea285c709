//! Shared helpers for the integration tests: recorded runs and error metrics.
#![allow(dead_code, clippy::needless_range_loop)]

use ndo_core::Method;
use ndo_core::nalgebra::Vector2;
use ndo_sim::{SimError, SimRecord, estimate_error, paper_closed_loop, peak_abs};

/// Runs the paper's closed loop (default arm, square waves, revised friction
/// (31)–(32) with l = 0.001, c = 50 at 1 kHz) with `method` and records it.
pub fn paper_run(method: Method, compensation: bool) -> Result<Vec<SimRecord<f64, 2>>, SimError> {
    let mut sim = paper_closed_loop(50.0, method, compensation)?;
    let mut out = Vec::with_capacity(sim.sample_count());
    sim.run(|r| out.push(*r))?;
    Ok(out)
}

/// Per-link RMS and peak of d − d̂ after `t0`, and the peak |d| over the run.
pub struct EstimateError {
    pub rms: [f64; 2],
    pub peak_error: [f64; 2],
    pub peak_friction: [f64; 2],
}

impl EstimateError {
    pub fn of(records: &[SimRecord<f64, 2>], t0: f64) -> Self {
        let e = estimate_error(
            records.len(),
            t0,
            |k| records[k].t,
            |k| records[k].d,
            |k| records[k].d_hat,
        );
        let peak = peak_abs(records.len(), |k| records[k].d);
        Self {
            rms: e.rms.into(),
            peak_error: e.peak.into(),
            peak_friction: peak.into(),
        }
    }

    /// RMS error relative to the peak friction, per link.
    pub fn relative_rms(&self) -> [f64; 2] {
        [
            self.rms[0] / self.peak_friction[0],
            self.rms[1] / self.peak_friction[1],
        ]
    }
}

/// Steady-state position error per link ([`ndo_sim::steady_state_error`]).
pub fn steady_state_error(records: &[SimRecord<f64, 2>]) -> [f64; 2] {
    ndo_sim::steady_state_error(
        records.len(),
        |k| records[k].theta_ref,
        |k| records[k].theta,
    )
    .into()
}

pub fn v(a: f64, b: f64) -> Vector2<f64> {
    Vector2::new(a, b)
}

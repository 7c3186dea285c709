//! The 7-joint observer tests' run: a start inside the Panda's limits, a
//! constant disturbance, and a PD controller with gravity compensation
//! tracking a swing of every joint.

// Each test binary uses its own part of this module.
#![allow(dead_code)]

use ndo_core::nalgebra::SVector;
use ndo_core::{Arm, SerialArm};

const N: usize = 7;

/// Where the swing starts: inside the limits (the elbow bent).
pub fn start() -> SVector<f64, N> {
    SVector::<f64, N>::from_fn(|i, _| 0.4 * (i as f64).sin() - if i == 3 { 1.5 } else { 0.0 })
}

/// The constant disturbance of the runs, N·m.
pub fn constant() -> SVector<f64, N> {
    SVector::from([0.8, -0.5, 0.3, 0.6, -0.2, 0.1, 0.05])
}

/// The PD controller tracking the swing, plus `extra` N·m on joint 1 from
/// `t_step` s on, held over each period.
pub fn control(
    arm: &SerialArm<f64, N>,
    t: f64,
    q: &SVector<f64, N>,
    dq: &SVector<f64, N>,
    t_step: f64,
    extra: f64,
) -> SVector<f64, N> {
    let reference = SVector::<f64, N>::from_fn(|i, _| {
        0.4 * (3.0 * t + i as f64).sin() - if i == 3 { 1.5 } else { 0.0 }
    });
    let mut u = Arm::gravity(arm, q) + (reference - q) * 80.0 - dq * 12.0;
    if t >= t_step {
        u[1] += extra;
    }
    u
}

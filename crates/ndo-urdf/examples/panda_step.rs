//! Steps Chen's observer (Y = c·I, c = 50, h = 1 ms, armature 0.1) or the
//! momentum observer (c = 50) on the Panda of example-robot-data through a
//! smooth motion, for profilers: its instruction count per step
//! (`valgrind --tool=callgrind`) is a figure a shared machine cannot disturb.
//!
//! One period of the motion (1000 samples) is computed before the first
//! step and then cycled through, so that the difference between two runs'
//! counts divided by the difference of their STEPS is the step's cost
//! alone. `pass` runs the momentum observer's model terms M(q) q̇ and
//! g(q) − Cᵀ(q, q̇) q̇ alone.
//!
//! `cargo run --profile bench -p ndo-urdf --example panda_step -- URDF STEPS [foh|zoh|rk4|euler|momentum|pass]`

use std::hint::black_box;

use ndo_core::nalgebra::{SVector, Vector3};
use ndo_core::{Arm, ChenObserver, Gain, Method, MomentumObserver, SerialArm};

const N: usize = 7;
const H: f64 = 1e-3;
const SAMPLES: usize = 1000;

type Sample = (SVector<f64, N>, SVector<f64, N>, SVector<f64, N>);

/// M(q) q̇ and g(q) − Cᵀ(q, q̇) q̇ alone, out of line so that a profile
/// shows the pass by itself.
#[inline(never)]
fn momentum_pass(
    arm: &SerialArm<f64, N>,
    q: &SVector<f64, N>,
    dq: &SVector<f64, N>,
) -> SVector<f64, N> {
    let (p, beta) = arm.momentum_and_drift(black_box(q), black_box(dq));
    p + beta
}

fn main() {
    let mut args = std::env::args().skip(1);
    let (Some(path), Some(steps)) = (args.next(), args.next()) else {
        eprintln!("usage: panda_step URDF STEPS [foh|zoh|rk4|euler|momentum|pass]");
        std::process::exit(2);
    };
    let steps: usize = steps.parse().expect("STEPS is a count");
    let which = args.next().unwrap_or_else(|| "foh".to_owned());
    let chain = ndo_urdf::from_file(&path, None, Some("panda_hand")).expect("the Panda's URDF");
    let arm: SerialArm<f64, N> = chain
        .to_arm(Vector3::new(0.0, 0.0, -9.81), SVector::from([0.1; N]))
        .expect("the Panda's arm");
    let data: Vec<Sample> = (0..SAMPLES)
        .map(|k| {
            let t = k as f64 * H;
            (
                SVector::from_fn(|i, _| 0.3 * (6.0 * t + i as f64).sin()),
                SVector::from_fn(|i, _| 1.8 * (6.0 * t + i as f64).cos()),
                SVector::from_fn(|i, _| 2.0 * (6.0 * t + 0.5 * i as f64).sin()),
            )
        })
        .collect();
    let mut sum = 0.0;
    if which == "pass" {
        for k in 0..steps {
            let (theta, dtheta, _) = data[k % SAMPLES];
            sum += momentum_pass(&arm, &theta, &dtheta)[0];
        }
    } else if which == "momentum" {
        let mut obs = MomentumObserver::momentum(arm, 50.0, H).expect("the observer");
        for k in 0..steps {
            let (theta, dtheta, u) = data[k % SAMPLES];
            sum += black_box(obs.step(theta, dtheta, u)).expect("a valid sample")[0];
        }
    } else {
        let method = Method::ALL
            .into_iter()
            .find(|x| x.name() == which)
            .expect("METHOD is foh, zoh, rk4, euler or momentum");
        let gain = Gain::scaled_identity(50.0).expect("c > 0");
        let mut obs = ChenObserver::new(arm, gain, H, method).expect("the observer");
        for k in 0..steps {
            let (theta, dtheta, u) = data[k % SAMPLES];
            sum += black_box(obs.step(theta, dtheta, u)).expect("a valid sample")[0];
        }
    }
    println!("{sum}");
}

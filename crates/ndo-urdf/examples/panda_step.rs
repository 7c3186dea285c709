//! Steps Chen's observer (Y = c·I, c = 50, h = 1 ms, armature 0.1) on the
//! Panda of example-robot-data through a smooth motion, for profilers: its
//! instruction count per step (`valgrind --tool=callgrind`) is a figure a
//! shared machine cannot disturb.
//!
//! `cargo run --profile bench -p ndo-urdf --example panda_step -- URDF STEPS [METHOD]`

use ndo_core::nalgebra::{SVector, Vector3};
use ndo_core::{ChenObserver, Gain, Method, SerialArm};

const N: usize = 7;
const H: f64 = 1e-3;

fn main() {
    let mut args = std::env::args().skip(1);
    let (Some(path), Some(steps)) = (args.next(), args.next()) else {
        eprintln!("usage: panda_step URDF STEPS [foh|zoh|rk4|euler]");
        std::process::exit(2);
    };
    let steps: usize = steps.parse().expect("STEPS is a count");
    let method = args
        .next()
        .map(|m| {
            Method::ALL
                .into_iter()
                .find(|x| x.name() == m)
                .expect("METHOD is foh, zoh, rk4 or euler")
        })
        .unwrap_or(Method::Foh);
    let chain = ndo_urdf::from_file(&path, None, Some("panda_hand")).expect("the Panda's URDF");
    let arm: SerialArm<f64, N> = chain
        .to_arm(Vector3::new(0.0, 0.0, -9.81), SVector::from([0.1; N]))
        .expect("the Panda's arm");
    let gain = Gain::scaled_identity(50.0).expect("c > 0");
    let mut obs = ChenObserver::new(arm, gain, H, method).expect("the observer");
    let mut sum = 0.0;
    for k in 0..steps {
        let t = k as f64 * H;
        let theta = SVector::<f64, N>::from_fn(|i, _| 0.3 * (6.0 * t + i as f64).sin());
        let dtheta = SVector::<f64, N>::from_fn(|i, _| 1.8 * (6.0 * t + i as f64).cos());
        let u = SVector::<f64, N>::from_fn(|i, _| 2.0 * (6.0 * t + 0.5 * i as f64).sin());
        sum += obs.step(theta, dtheta, u).expect("a valid sample")[0];
    }
    println!("{sum}");
}

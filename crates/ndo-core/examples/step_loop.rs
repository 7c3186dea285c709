//! Runs 1e7 observer steps of one method on a recorded motion, for profiling
//! with perf or callgrind: `cargo run --release --example step_loop -- euler`.

use std::hint::black_box;

use ndo_core::nalgebra::Vector2;
use ndo_core::{Method, TwoLinkArm, TwoLinkObserver};

fn main() {
    let method: Method = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "foh".into())
        .parse()
        .expect("method: foh, zoh, rk4 or euler");
    let steps: usize = std::env::args()
        .nth(2)
        .map_or(10_000_000, |s| s.parse().expect("steps"));
    let gain = if method.is_unconditionally_stable() {
        50.0
    } else {
        0.5
    };
    let mut obs =
        TwoLinkObserver::paper(TwoLinkArm::default(), gain, 1e-3, method).expect("observer");
    let data: Vec<_> = (0..1000)
        .map(|k| {
            let t = k as f64 * 1e-3;
            (
                Vector2::new((2.0 * t).sin(), 0.5 + (3.0 * t).cos()),
                Vector2::new(2.0 * (2.0 * t).cos(), -3.0 * (3.0 * t).sin()),
                Vector2::new(0.3 * (5.0 * t).sin(), 0.1),
            )
        })
        .collect();
    let mut acc = 0.0;
    for k in 0..steps {
        let (th, w, u) = data[k % data.len()];
        acc += obs
            .step(black_box(th), black_box(w), black_box(u))
            .map_or(0.0, |d| d[0]);
    }
    println!("{acc}");
}

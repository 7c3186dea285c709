//! Runs 1e7 observer steps of one method on a recorded motion, for profiling
//! with perf or callgrind: `cargo run --release --example step_loop -- euler`.

use std::hint::black_box;

use ndo_core::{Method, TwoLinkArm, TwoLinkObserver};

#[path = "support/motion.rs"]
mod motion;

fn main() {
    let method: Method = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "foh".into())
        .parse()
        .expect("method: foh, zoh, rk4 or euler");
    let steps: usize = std::env::args()
        .nth(2)
        .map_or(10_000_000, |s| s.parse().expect("steps"));
    let gain = motion::gain_for(method);
    let mut obs =
        TwoLinkObserver::paper(TwoLinkArm::default(), gain, 1e-3, method).expect("observer");
    let data = motion::samples::<f64>();
    let mut acc = 0.0;
    for k in 0..steps {
        let (th, w, u) = data[k % data.len()];
        acc += obs
            .step(black_box(th), black_box(w), black_box(u))
            .map_or(0.0, |d| d[0]);
    }
    println!("{acc}");
}

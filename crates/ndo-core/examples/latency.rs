//! Latency of single observer steps and heap allocations per step.
//!
//! `cargo run --release --example latency -- [steps] [method]` prints one
//! JSON object: percentiles of 1e6 individually timed steps (ns), the cost
//! of the timer itself (timing an empty region), and the allocations made
//! during the steps on this thread, counted by a global allocator.

use std::hint::black_box;
use std::time::Instant;

use ndo_core::{Method, TwoLinkArm, TwoLinkObserver};

#[path = "support/motion.rs"]
mod motion;

ndo_alloc_count::install!();

fn percentile(sorted: &[u64], p: f64) -> u64 {
    let i = ((sorted.len() as f64 - 1.0) * p).round() as usize;
    sorted[i]
}

fn main() {
    let steps: usize = std::env::args()
        .nth(1)
        .map_or(1_000_000, |s| s.parse().expect("steps"));
    let method: Method = std::env::args()
        .nth(2)
        .unwrap_or_else(|| "foh".into())
        .parse()
        .expect("method");
    let gain = motion::gain_for(method);
    let mut obs =
        TwoLinkObserver::paper(TwoLinkArm::default(), gain, 1e-3, method).expect("observer");
    let data = motion::samples::<f64>();
    let mut times = vec![0u64; steps];
    let mut overhead = vec![0u64; steps.min(100_000)];
    // Warm up caches and the branch predictor.
    for k in 0..10_000 {
        let (th, w, u) = data[k % data.len()];
        black_box(obs.step(th, w, u).ok());
    }
    for slot in overhead.iter_mut() {
        let t0 = Instant::now();
        let t1 = Instant::now();
        *slot = (t1 - t0).as_nanos() as u64;
    }
    let before = ndo_alloc_count::allocations();
    for (k, slot) in times.iter_mut().enumerate() {
        let (th, w, u) = data[k % data.len()];
        let t0 = Instant::now();
        let d = obs.step(black_box(th), black_box(w), black_box(u));
        let t1 = Instant::now();
        black_box(d.ok());
        *slot = (t1 - t0).as_nanos() as u64;
    }
    let allocations = ndo_alloc_count::allocations() - before;
    times.sort_unstable();
    overhead.sort_unstable();
    println!(
        "{{\"method\": \"{}\", \"steps\": {steps}, \"p50_ns\": {}, \"p99_ns\": {}, \"p999_ns\": {}, \
         \"max_ns\": {}, \"timer_p50_ns\": {}, \"allocations\": {allocations}}}",
        method.name(),
        percentile(&times, 0.5),
        percentile(&times, 0.99),
        percentile(&times, 0.999),
        times[times.len() - 1],
        percentile(&overhead, 0.5),
    );
}

//! Criterion benchmarks of the bench: one plant step, one sample of the
//! closed loop, and a whole 10 s closed loop.
//!
//! `cargo bench -p ndo-sim` (the numbers land in target/criterion).

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use ndo_core::Method;
use ndo_core::nalgebra::Vector2;
use ndo_sim::{ArmState, PaperClosedLoop, SimConfig, paper_closed_loop_with};

#[path = "../../ndo-core/benches/support/criterion_config.rs"]
mod criterion_config;

/// The paper's closed loop (c = 50, foh) for `duration` s, 10 plant steps
/// per sample.
fn closed_loop(duration: f64) -> PaperClosedLoop {
    let mut config = SimConfig::paper();
    config.duration = duration;
    config.plant_step = 1e-4;
    paper_closed_loop_with(50.0, Method::Foh, config).unwrap()
}

fn bench_closed_loop(c: &mut Criterion) {
    // One RK4 plant step with the revised friction, at rest near stiction
    // and in motion (the friction's exp term differs).
    let plant = closed_loop(1.0);
    for (name, w) in [("plant_step_moving", 1.5), ("plant_step_near_rest", 1e-4)] {
        let x = ArmState {
            theta: Vector2::new(0.2, -0.3),
            dtheta: Vector2::new(w, -w),
        };
        let u = Vector2::new(0.3, -0.1);
        c.bench_function(name, |b| {
            b.iter(|| plant.plant_step(black_box(0.0), black_box(x), black_box(&u), 1e-4))
        });
    }
    // One sample of the loop: 10 RK4 plant steps with friction, one
    // controller and one observer step. Per plant step = this / 10.
    let mut one = closed_loop(1e-3 * 2.0);
    c.bench_function("closed_loop_one_sample_10_plant_steps", |b| {
        b.iter(|| {
            one.run(|r| {
                black_box(r);
            })
        })
    });
    let mut group = c.benchmark_group("closed_loop_10s");
    group
        .sample_size(20)
        .measurement_time(Duration::from_secs(4));
    let mut sim = closed_loop(10.0);
    group.bench_function("1e5_plant_steps_1e4_samples", |b| {
        b.iter(|| {
            let mut last = 0.0;
            sim.run(|r| last = r.d_hat[0]).unwrap();
            black_box(last)
        })
    });
    group.finish();
}

criterion_group! {
    name = benches;
    config = criterion_config::config();
    targets = bench_closed_loop
}
criterion_main!(benches);

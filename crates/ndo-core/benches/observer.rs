//! Criterion benchmarks of the core: the observer step for each method in
//! f64 and f32, the certificate, one plant step, and a whole closed loop.
//!
//! `cargo bench -p ndo-core` (the numbers land in target/criterion).

use std::hint::black_box;
use std::time::Duration;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use ndo_core::nalgebra::Vector2;
use ndo_core::{
    ArmState, Certificate, ClosedLoop, Method, RevisedFriction, Scalar, SimConfig, TwoLinkArm,
    TwoLinkObserver,
};

#[path = "../examples/support/motion.rs"]
#[allow(dead_code)]
mod motion;

/// A recorded motion (1000 samples of a sine trajectory) to feed the steps,
/// so that every step sees a new sample as in a real loop.
fn samples<T: Scalar>() -> Vec<(Vector2<T>, Vector2<T>, Vector2<T>)> {
    (0..1000)
        .map(|k| {
            let t = k as f64 * 1e-3;
            let th = Vector2::new((2.0 * t).sin(), 0.5 + (3.0 * t).cos());
            let w = Vector2::new(2.0 * (2.0 * t).cos(), -3.0 * (3.0 * t).sin());
            let u = Vector2::new(0.3 * (5.0 * t).sin(), 0.1);
            (th.map(T::of), w.map(T::of), u.map(T::of))
        })
        .collect()
}

fn bench_step<T: Scalar>(c: &mut Criterion, precision: &str) {
    let data = samples::<T>();
    let mut group = c.benchmark_group(format!("observer_step_{precision}"));
    for method in Method::ALL {
        let gain = motion::gain_for(method);
        let mut obs =
            TwoLinkObserver::<T>::paper(TwoLinkArm::default(), T::of(gain), T::of(1e-3), method)
                .unwrap();
        let mut k = 0usize;
        group.bench_function(BenchmarkId::from_parameter(method.name()), |b| {
            b.iter(|| {
                let (th, w, u) = data[k % data.len()];
                k += 1;
                black_box(obs.step(black_box(th), black_box(w), black_box(u)))
            })
        });
    }
    group.finish();
}

fn bench_steps(c: &mut Criterion) {
    bench_step::<f64>(c, "f64");
    bench_step::<f32>(c, "f32");
}

fn bench_certificate(c: &mut Criterion) {
    let arm = TwoLinkArm::<f64>::default();
    c.bench_function("certificate", |b| {
        b.iter(|| Certificate::new(black_box(&arm), black_box(50.0), black_box(2.0)))
    });
}

fn closed_loop(
    duration: f64,
) -> ClosedLoop<f64, TwoLinkArm<f64>, TwoLinkArm<f64>, RevisedFriction<f64, 2>, 2> {
    let arm = TwoLinkArm::<f64>::default();
    let observer = TwoLinkObserver::paper(arm, 50.0, 1e-3, Method::Foh).unwrap();
    let mut config = SimConfig::paper();
    config.duration = duration;
    config.plant_step = 1e-4;
    ClosedLoop::new(arm, RevisedFriction::paper(), observer, config).unwrap()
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

fn config() -> Criterion {
    Criterion::default()
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2))
        .without_plots()
}

criterion_group! {
    name = benches;
    config = config();
    targets = bench_steps, bench_certificate, bench_closed_loop
}
criterion_main!(benches);

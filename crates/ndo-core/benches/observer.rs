//! Criterion benchmarks of the core: the observer step for each method in
//! f64 and f32, and the certificate.
//!
//! `cargo bench -p ndo-core` (the numbers land in target/criterion).

use std::hint::black_box;
use std::time::Duration;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use ndo_core::nalgebra::Vector2;
use ndo_core::{Certificate, Method, Scalar, TwoLinkArm, TwoLinkObserver};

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

fn config() -> Criterion {
    Criterion::default()
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2))
        .without_plots()
}

criterion_group! {
    name = benches;
    config = config();
    targets = bench_steps, bench_certificate
}
criterion_main!(benches);

//! Criterion benchmarks of the core: the observer step for each method in
//! f64 and f32, and the certificate.
//!
//! `cargo bench -p ndo-core` (the numbers land in target/criterion).

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use ndo_core::{Certificate, Method, Scalar, TwoLinkArm, TwoLinkObserver};

#[path = "support/criterion_config.rs"]
mod criterion_config;
#[path = "../examples/support/motion.rs"]
mod motion;

fn bench_step<T: Scalar>(c: &mut Criterion, precision: &str) {
    // Every step sees a new sample, as in a real loop.
    let data = motion::samples::<T>();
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

criterion_group! {
    name = benches;
    config = criterion_config::config();
    targets = bench_steps, bench_certificate
}
criterion_main!(benches);

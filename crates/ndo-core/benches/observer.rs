//! Criterion benchmarks of the core: the observer step for each method in
//! f64 and f32, the contact monitor's step beside its observer's, and the
//! certificate.
//!
//! `cargo bench -p ndo-core` (the numbers land in target/criterion).

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use ndo_core::nalgebra::SVector;
use ndo_core::{
    Certificate, ContactDetector, ContactMonitor, JointFriction, Method, MomentumObserver, Scalar,
    TwoLinkArm, TwoLinkObserver,
};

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

/// `contact_monitor/observer_{precision}`: the momentum observer's step;
/// `contact_monitor/monitor_{precision}`: the same observer inside a
/// monitor with a friction model (the friction, τ_ext and the detector are
/// the difference). The residual crosses `on` now and then, so the detector
/// runs both its free and its contact paths.
fn bench_contact_monitor<T: Scalar>(c: &mut Criterion, precision: &str) {
    let data = motion::samples::<T>();
    let observer = || MomentumObserver::momentum(TwoLinkArm::default(), T::of(50.0), T::of(1e-3));
    let mut group = c.benchmark_group("contact_monitor");
    let mut obs = observer().unwrap();
    let mut k = 0usize;
    group.bench_function(format!("observer_{precision}"), |b| {
        b.iter(|| {
            let (th, w, u) = data[k % data.len()];
            k += 1;
            black_box(obs.step(black_box(th), black_box(w), black_box(u)))
        })
    });
    let friction = JointFriction::new(
        SVector::repeat(T::of(0.2)),
        SVector::repeat(T::of(0.1)),
        SVector::zeros(),
    )
    .unwrap();
    let detector = ContactDetector::new(
        SVector::repeat(T::of(0.5)),
        SVector::repeat(T::of(0.3)),
        T::of(4.5e-3),
        T::of(19.5e-3),
    )
    .unwrap();
    let mut monitor = ContactMonitor::new(observer().unwrap(), Some(friction), detector);
    let mut k = 0usize;
    group.bench_function(format!("monitor_{precision}"), |b| {
        b.iter(|| {
            let (th, w, u) = data[k % data.len()];
            k += 1;
            let t = T::of(k as f64 * 1e-3);
            black_box(monitor.step(black_box(t), black_box(th), black_box(w), black_box(u)))
        })
    });
    group.finish();
}

fn bench_monitors(c: &mut Criterion) {
    bench_contact_monitor::<f64>(c, "f64");
    bench_contact_monitor::<f32>(c, "f32");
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
    targets = bench_steps, bench_monitors, bench_certificate
}
criterion_main!(benches);

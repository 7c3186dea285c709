//! Criterion benchmarks of the serial-chain arm on a 7-joint arm shaped like
//! a Franka Emika Panda (its published modified DH kinematics; the
//! inertials in crates/ndo-core/tests/common/panda.rs are illustrative, not the Panda's):
//! M(q) by CRBA, the bias C q̇ + g by RNEA, Cᵀ q̇ by the momentum recursion,
//! and M with its inverse by Cholesky, in f64 and f32.
//!
//! `cargo bench -p ndo-core --bench serial_arm` (the numbers land in
//! target/criterion).

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use ndo_core::nalgebra::SVector;
use ndo_core::{Arm, Scalar};

#[path = "support/criterion_config.rs"]
mod criterion_config;
#[path = "../tests/common/panda.rs"]
mod panda;

/// 1000 states along a smooth motion, so that every call sees a new one.
fn states<T: Scalar>() -> Vec<(SVector<T, 7>, SVector<T, 7>)> {
    (0..1000)
        .map(|k| {
            let t = k as f64 * 1e-3;
            (
                SVector::from_fn(|i, _| T::of(0.8 * (t + i as f64).sin() - 0.5)),
                SVector::from_fn(|i, _| T::of((2.0 * t + i as f64).cos())),
            )
        })
        .collect()
}

fn bench_precision<T: Scalar>(c: &mut Criterion, precision: &str) {
    let arm = panda::panda::<T>();
    let data = states::<T>();
    let mut group = c.benchmark_group(format!("serial_arm_panda_{precision}"));
    let mut k = 0usize;
    let mut next = move || {
        k = (k + 1) % 1000;
        k
    };
    group.bench_function("inertia", |b| {
        b.iter(|| {
            let (q, _) = &data[next()];
            black_box(arm.inertia(black_box(q)))
        })
    });
    group.bench_function("bias", |b| {
        b.iter(|| {
            let (q, dq) = &data[next()];
            black_box(arm.bias(black_box(q), black_box(dq)))
        })
    });
    group.bench_function("coriolis_transpose_torque", |b| {
        b.iter(|| {
            let (q, dq) = &data[next()];
            black_box(arm.coriolis_transpose_torque(black_box(q), black_box(dq)))
        })
    });
    group.bench_function("inertia_and_inverse", |b| {
        b.iter(|| {
            let (q, _) = &data[next()];
            black_box(arm.inertia_and_inverse(black_box(q)))
        })
    });
    group.finish();
}

fn bench_serial_arm(c: &mut Criterion) {
    bench_precision::<f64>(c, "f64");
    bench_precision::<f32>(c, "f32");
}

criterion_group! {
    name = benches;
    config = criterion_config::config();
    targets = bench_serial_arm
}
criterion_main!(benches);

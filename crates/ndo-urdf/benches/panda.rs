//! Criterion benchmarks of ndo on the real Franka Emika Panda: the arm read
//! from example-robot-data's `panda_description/urdf/panda.urdf` by this
//! crate (chain `panda_link0` → `panda_hand`, the fingers locked, armature
//! 0.1 on every joint, gravity −9.81 z), in f64:
//!
//! - `inertia`: M(q) by CRBA;
//! - `bias`: C(q, q̇) q̇ + g(q) by RNEA;
//! - `inertia_and_inverse`: M(q) and M(q)⁻¹ (Cholesky), as the step needs it;
//! - `expm`: [`ndo_core::expm`] of the 7×7 matrix the exact step exponentiates,
//!   −h c M(q)⁻¹ (h = 1 ms, c = 50);
//! - `observer_step/{foh,zoh,rk4,euler}`: one whole [`Observer::step`] of
//!   Chen's observer with Y = c·I at h = 1 ms, c = 50 (rk4 and euler are
//!   stable there too: the armature keeps λ(M⁻¹) ≤ 10, so λ(L) h ≤ 0.5). The
//!   exact step (foh) evaluates the bias at the new sample, M and M⁻¹ at the
//!   mid-sample and (e^{−L h} − I) v by a planned Taylor series;
//! - `momentum_and_drift`: M(q) q̇ and g(q) − Cᵀ(q, q̇) q̇ in one pass, all the
//!   momentum observer needs of the model;
//! - `observer_step/momentum`: one whole step of the momentum observer at
//!   c = 50, h = 1 ms;
//! - `observer_step/kalman_{random_walk,integrated_random_walk}`: one whole
//!   step of the disturbance Kalman filter at its nominal h = 1 ms (so the
//!   steady-state gain), σ_v = 0.01 rad/s on every joint, σ_w = 0.3 for the
//!   random walk and 1.0 for the integrated random walk, the measurement
//!   noise taken at the arm's reference configuration;
//! - `observer_step/kalman_position_{random_walk,integrated_random_walk}`:
//!   the same filter measuring θ too (σ_q = 1e-6 rad), on the velocity
//!   dynamics: M(q), its inverse and the bias at every sample;
//! - `observer_step/kalman_per_configuration`: one whole step of the Kalman
//!   filter per configuration (random walk, σ_w = 0.3): M(q) and an N×N
//!   Cholesky factor at every sample, with the covariance carried;
//! - `observer_step/kalman_per_configuration_integrated`: the same for the
//!   integrated random walk (σ_w = 1.0), its covariance six N×N blocks.
//!
//! Every call sees a new state of a smooth, 1 s periodic motion (1000
//! samples at 1 kHz within the joint limits), as in a real loop.
//!
//! `cargo bench -p ndo-urdf --bench panda` (the numbers land in
//! target/criterion under `panda_f64/`). The URDF is `$NDO_PANDA_URDF`, else
//! the one the repository's `.venv` holds (`pip install example-robot-data`);
//! without either the benchmark says so and exits successfully.

use std::hint::black_box;
use std::path::{Path, PathBuf};

use criterion::{BenchmarkId, Criterion, criterion_group};
use ndo_core::nalgebra::{SMatrix, SVector, Vector3};
use ndo_core::{
    Arm, ChenObserver, DisturbanceModel, Gain, IntegratedTrackingKalmanObserver, KalmanNoise,
    KalmanObserver, Method, MomentumObserver, PositionKalmanObserver, SerialArm,
    TrackingKalmanObserver,
};

#[path = "../../ndo-core/benches/support/criterion_config.rs"]
mod criterion_config;

/// Joints of the Panda's arm.
const N: usize = 7;
/// Sample time, s.
const H: f64 = 1e-3;
/// The gain, Y = c·I.
const C: f64 = 50.0;
/// Samples of the motion (one period of it).
const SAMPLES: usize = 1000;
/// The Kalman filter's velocity noise σ_v, rad/s RMS per sample.
const VELOCITY_NOISE: f64 = 0.01;
/// σ_q of the filter measuring θ, rad: a fine encoder.
const POSITION_NOISE: f64 = 1e-6;

/// The Kalman filter's σ_w for `model`: N·m/√s for the random walk, N·m/s/√s
/// for the integrated random walk.
fn disturbance_rate(model: DisturbanceModel) -> f64 {
    match model {
        DisturbanceModel::RandomWalk => 0.3,
        DisturbanceModel::IntegratedRandomWalk => 1.0,
    }
}

/// Where the URDF is: `$NDO_PANDA_URDF`, else example-robot-data in the
/// repository's `.venv`, if either exists.
fn panda_urdf() -> Option<PathBuf> {
    if let Some(path) = std::env::var_os("NDO_PANDA_URDF") {
        return Some(PathBuf::from(path)).filter(|p| p.is_file());
    }
    let lib = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../.venv/lib");
    let mut pythons: Vec<PathBuf> = std::fs::read_dir(&lib)
        .ok()?
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with("python3"))
        .map(|e| e.path())
        .collect();
    pythons.sort();
    pythons
        .into_iter()
        .map(|p| {
            p.join("site-packages/cmeel.prefix/share/example-robot-data/robots")
                .join("panda_description/urdf/panda.urdf")
        })
        .find(|p| p.is_file())
}

/// The arm and its joints' (lower, upper) position limits.
fn panda(path: &Path) -> (SerialArm<f64, N>, [(f64, f64); N]) {
    let chain = ndo_urdf::from_file(path, None, Some("panda_hand")).expect("the Panda's URDF");
    let limits =
        core::array::from_fn(|i| (chain.joints[i].limits.lower, chain.joints[i].limits.upper));
    let arm = chain
        .to_arm::<N>(Vector3::new(0.0, 0.0, -9.81), SVector::from([0.1; N]))
        .expect("the Panda's arm");
    (arm, limits)
}

/// One sample: θ, θ̇ and the input u applied before it.
type Sample = (SVector<f64, N>, SVector<f64, N>, SVector<f64, N>);

/// One period of a smooth motion sampled at 1 kHz: joint i swings about the
/// middle of its range by 30 % of the half-range at 1 or 2 Hz (so the last
/// sample runs on into the first), with a smooth input of a few N·m.
fn motion(limits: &[(f64, f64); N]) -> Vec<Sample> {
    (0..SAMPLES)
        .map(|k| {
            let t = k as f64 * H;
            let w = |i: usize| core::f64::consts::TAU * (1 + i % 2) as f64;
            // The middle of joint i's range and 30 % of its half-range.
            let swing = |i: usize| {
                let (lo, hi) = limits[i];
                (0.5 * (lo + hi), 0.3 * 0.5 * (hi - lo))
            };
            let theta = SVector::from_fn(|i, _| {
                let (m, a) = swing(i);
                m + a * (w(i) * t + i as f64).sin()
            });
            let dtheta = SVector::from_fn(|i, _| swing(i).1 * w(i) * (w(i) * t + i as f64).cos());
            let u =
                SVector::from_fn(|i, _| 2.0 * (core::f64::consts::TAU * t + 0.5 * i as f64).sin());
            (theta, dtheta, u)
        })
        .collect()
}

fn bench_panda(c: &mut Criterion) {
    let Some(path) = panda_urdf() else {
        return;
    };
    let (arm, limits) = panda(&path);
    let data = motion(&limits);
    // The matrices the exact step exponentiates, one per state.
    let neg_lh: Vec<SMatrix<f64, N, N>> = data
        .iter()
        .map(|(q, _, _)| {
            let (_, m_inv) = arm.inertia_and_inverse(q).expect("M(q) is invertible");
            m_inv * (-H * C)
        })
        .collect();
    let mut group = c.benchmark_group("panda_f64");
    let mut k = 0usize;
    let mut next = move || {
        k = (k + 1) % SAMPLES;
        k
    };
    group.bench_function("inertia", |b| {
        b.iter(|| {
            let (q, _, _) = &data[next()];
            black_box(arm.inertia(black_box(q)))
        })
    });
    group.bench_function("bias", |b| {
        b.iter(|| {
            let (q, dq, _) = &data[next()];
            black_box(arm.bias(black_box(q), black_box(dq)))
        })
    });
    group.bench_function("inertia_and_inverse", |b| {
        b.iter(|| {
            let (q, _, _) = &data[next()];
            black_box(arm.inertia_and_inverse(black_box(q)))
        })
    });
    group.bench_function("momentum_and_drift", |b| {
        b.iter(|| {
            let (q, dq, _) = &data[next()];
            black_box(arm.momentum_and_drift(black_box(q), black_box(dq)))
        })
    });
    group.bench_function("expm", |b| {
        b.iter(|| black_box(ndo_core::expm(black_box(&neg_lh[next()]))))
    });
    for method in Method::ALL {
        let gain = Gain::scaled_identity(C).expect("c > 0");
        let mut obs = ChenObserver::<f64, SerialArm<f64, N>, N>::new(arm.clone(), gain, H, method)
            .unwrap_or_else(|e| panic!("{} at c = {C}: {e}", method.name()));
        // Consecutive samples, as the observer sees them in a loop.
        let mut k = 0usize;
        group.bench_function(BenchmarkId::new("observer_step", method.name()), |b| {
            b.iter(|| {
                let (th, w, u) = data[k];
                k = (k + 1) % SAMPLES;
                black_box(obs.step(black_box(th), black_box(w), black_box(u)))
            })
        });
        assert_eq!(
            obs.health().rejected,
            0,
            "{}: a sample was rejected",
            method.name()
        );
    }
    let mut obs = MomentumObserver::momentum(arm.clone(), C, H).expect("c > 0, h > 0");
    let mut k = 0usize;
    group.bench_function(BenchmarkId::new("observer_step", "momentum"), |b| {
        b.iter(|| {
            let (th, w, u) = data[k];
            k = (k + 1) % SAMPLES;
            black_box(obs.step(black_box(th), black_box(w), black_box(u)))
        })
    });
    assert_eq!(obs.health().rejected, 0, "momentum: a sample was rejected");
    for model in DisturbanceModel::ALL {
        let noise = KalmanNoise {
            velocity_noise: SVector::repeat(VELOCITY_NOISE),
            disturbance_rate: SVector::repeat(disturbance_rate(model)),
            model,
        };
        let reference = arm.reference_configuration();
        let mut obs = KalmanObserver::kalman(arm.clone(), noise, reference, H)
            .unwrap_or_else(|e| panic!("kalman {}: {e}", model.name()));
        let name = format!("kalman_{}", model.name());
        let mut k = 0usize;
        group.bench_function(BenchmarkId::new("observer_step", &name), |b| {
            b.iter(|| {
                let (th, w, u) = data[k];
                k = (k + 1) % SAMPLES;
                black_box(obs.step(black_box(th), black_box(w), black_box(u)))
            })
        });
        assert_eq!(obs.health().rejected, 0, "{name}: a sample was rejected");
        // Every period was the nominal one, so every step took the fixed
        // gain, not the slower exact Kalman step that carries a covariance.
        assert!(
            obs.state().design().covariance().is_none(),
            "{name}: the covariance left the steady state"
        );
        let mut obs = PositionKalmanObserver::position_kalman(
            arm.clone(),
            noise,
            SVector::repeat(POSITION_NOISE),
            reference,
            H,
        )
        .unwrap_or_else(|e| panic!("kalman measuring θ, {}: {e}", model.name()));
        let name = format!("kalman_position_{}", model.name());
        let mut k = 0usize;
        group.bench_function(BenchmarkId::new("observer_step", &name), |b| {
            b.iter(|| {
                let (th, w, u) = data[k];
                k = (k + 1) % SAMPLES;
                black_box(obs.step(black_box(th), black_box(w), black_box(u)))
            })
        });
        assert_eq!(obs.health().rejected, 0, "{name}: a sample was rejected");
        assert!(
            obs.state().design().covariance().is_none(),
            "{name}: the covariance left the steady state"
        );
    }
    let noise = KalmanNoise {
        velocity_noise: SVector::repeat(VELOCITY_NOISE),
        disturbance_rate: SVector::repeat(disturbance_rate(DisturbanceModel::RandomWalk)),
        model: DisturbanceModel::RandomWalk,
    };
    let reference = arm.reference_configuration();
    let mut obs = TrackingKalmanObserver::tracking_kalman(arm.clone(), noise, reference, H)
        .unwrap_or_else(|e| panic!("kalman per configuration: {e}"));
    let mut k = 0usize;
    group.bench_function(
        BenchmarkId::new("observer_step", "kalman_per_configuration"),
        |b| {
            b.iter(|| {
                let (th, w, u) = data[k];
                k = (k + 1) % SAMPLES;
                black_box(obs.step(black_box(th), black_box(w), black_box(u)))
            })
        },
    );
    assert_eq!(
        obs.health().rejected,
        0,
        "kalman per configuration: a sample was rejected"
    );
    let model = DisturbanceModel::IntegratedRandomWalk;
    let noise = KalmanNoise {
        velocity_noise: SVector::repeat(VELOCITY_NOISE),
        disturbance_rate: SVector::repeat(disturbance_rate(model)),
        model,
    };
    let mut obs =
        IntegratedTrackingKalmanObserver::tracking_kalman(arm.clone(), noise, reference, H)
            .unwrap_or_else(|e| panic!("integrated kalman per configuration: {e}"));
    let mut k = 0usize;
    group.bench_function(
        BenchmarkId::new("observer_step", "kalman_per_configuration_integrated"),
        |b| {
            b.iter(|| {
                let (th, w, u) = data[k];
                k = (k + 1) % SAMPLES;
                black_box(obs.step(black_box(th), black_box(w), black_box(u)))
            })
        },
    );
    assert_eq!(
        obs.health().rejected,
        0,
        "integrated kalman per configuration: a sample was rejected"
    );
    group.finish();
}

criterion_group! {
    name = benches;
    config = criterion_config::config();
    targets = bench_panda
}

fn main() {
    match panda_urdf() {
        Some(path) => eprintln!("panda: {}", path.display()),
        None => {
            eprintln!(
                "panda: no Panda URDF found, nothing benchmarked: set NDO_PANDA_URDF to \
                 example-robot-data's panda_description/urdf/panda.urdf, or install \
                 example-robot-data into the repository's .venv"
            );
            return;
        }
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
}

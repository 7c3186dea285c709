//! The serial chain allocates nothing: every method, 1e5 calls each, counted
//! by a per-thread counting allocator installed for this test binary alone.

#[path = "common/panda.rs"]
mod panda;

use ndo_core::nalgebra::{SMatrix, SVector, Vector3};
use ndo_core::{
    Arm, Axes, ChenObserver, Damping, Design, DisturbanceModel, Gain,
    IntegratedTrackingKalmanObserver, KalmanNoise, KalmanObserver, MomentumObserver, Observer,
    Scalar, SerialArm, TrackingKalmanObserver,
};

use ndo_alloc_count::allocations_of;

ndo_alloc_count::install!();

/// 1e5 calls per method in an optimized build; an unoptimized one (plain
/// `cargo test`) runs nalgebra some 100 times slower, and allocation does not
/// depend on the count, so it makes fewer.
const CALLS: usize = if cfg!(debug_assertions) {
    2_000
} else {
    100_000
};

/// A state that changes with k.
fn state<T: Scalar>(k: usize) -> (SVector<T, 7>, SVector<T, 7>) {
    let t = k as f64 * 1e-3;
    (
        SVector::from_fn(|i, _| T::of((t + i as f64).sin() - 1.0)),
        SVector::from_fn(|i, _| T::of((2.0 * t + i as f64).cos())),
    )
}

/// A method under test, on (q, q̇), reduced to one number.
type Method<'a, T> = &'a dyn Fn(&SVector<T, 7>, &SVector<T, 7>) -> T;

fn check_every_method<T: Scalar>(arm: &SerialArm<T, 7>, precision: &str) {
    let mut sink = T::zero();
    let parameters = arm.parameters();
    let methods: [(&str, Method<T>); 18] = [
        ("inertia", &|q, _| arm.inertia(q)[(0, 0)]),
        ("inertia_and_inverse", &|q, _| {
            arm.inertia_and_inverse(q)
                .map_or(T::zero(), |(_, inv)| inv[(6, 6)])
        }),
        ("bias", &|q, dq| arm.bias(q, dq)[0]),
        ("gravity", &|q, _| Arm::gravity(arm, q)[1]),
        ("coriolis_torque", &|q, dq| arm.coriolis_torque(q, dq)[2]),
        ("coriolis_transpose_torque", &|q, dq| {
            arm.coriolis_transpose_torque(q, dq)[3]
        }),
        ("inverse_dynamics", &|q, dq| {
            arm.inverse_dynamics(q, dq, dq)[4]
        }),
        ("forward_dynamics", &|q, dq| {
            arm.forward_dynamics(q, dq, dq, q)
                .map_or(T::zero(), |a| a[5])
        }),
        ("body_pose", &|q, _| {
            arm.body_pose(q, 3)
                .map_or(T::zero(), |p| p.translation()[0])
        }),
        ("tip_pose", &|q, _| arm.tip_pose(q).translation()[2]),
        ("inertia_bounds", &|_, _| arm.inertia_bounds().lower),
        ("momentum_and_drift", &|q, dq| {
            let (p, beta) = arm.momentum_and_drift(q, dq);
            p[1] + beta[6]
        }),
        ("inverse_dynamics_regressor", &|q, dq| {
            arm.inverse_dynamics_regressor(q, dq, dq).apply(&parameters)[2]
        }),
        ("momentum_regressor", &|q, dq| {
            let (p, beta) = arm.momentum_regressor(q, dq);
            p.bodies[6][(3, 4)] + beta.apply(&parameters)[0]
        }),
        ("parameters", &|_, _| arm.parameters().bodies[2][7]),
        ("jacobian", &|q, _| {
            let point = Vector3::new(T::of(0.1), T::zero(), T::of(0.05));
            arm.jacobian(q, 5, &point, Axes::Body)
                .map_or(T::zero(), |j| j[(1, 3)])
        }),
        ("wrench", &|q, dq| {
            let damping = Damping::Fixed(T::of(1e-3));
            arm.wrench(q, dq, 6, &Vector3::zeros(), Axes::World, damping)
                .map_or(T::zero(), |f| f[4])
        }),
        ("wrench (adaptive)", &|q, dq| {
            let damping = Damping::Adaptive {
                max: T::of(0.01),
                threshold: T::of(0.05),
            };
            arm.wrench(q, dq, 6, &Vector3::zeros(), Axes::World, damping)
                .map_or(T::zero(), |f| f[0])
        }),
    ];
    for (name, method) in methods {
        let n = allocations_of(|| {
            for k in 0..CALLS {
                let (q, dq) = state::<T>(k);
                sink += method(&q, &dq);
            }
            // Nor do non-finite inputs.
            let nan = SVector::repeat(T::zero() / T::zero());
            std::hint::black_box(method(&nan, &nan));
        });
        assert_eq!(n, 0, "{precision} {name}: {n} allocations in {CALLS} calls");
    }
    assert!(sink.is_finite());
}

#[test]
fn serial_arm_methods_do_not_allocate() {
    // The counter sees allocations at all.
    assert!(allocations_of(|| drop(std::hint::black_box(vec![1u8]))) > 0);
    check_every_method(&panda::panda::<f64>(), "f64");
    check_every_method(&panda::panda::<f32>(), "f32");
}

#[test]
fn an_observer_on_the_chain_does_not_allocate() {
    let arm = panda::panda::<f64>();
    let gain = Gain::new(SMatrix::<f64, 7, 7>::identity() * 100.0).unwrap();
    let mut obs = ChenObserver::new(arm, gain, 1e-3, ndo_core::Method::Foh).unwrap();
    let mut sink = 0.0;
    let n = allocations_of(|| {
        for k in 0..CALLS {
            let (q, dq) = state::<f64>(k);
            sink += obs.step(q, dq, dq).unwrap()[0];
        }
    });
    assert_eq!(n, 0, "{n} allocations in {CALLS} observer steps");
    assert!(sink.is_finite());
}

#[test]
fn a_momentum_observer_on_the_chain_does_not_allocate() {
    let arm = panda::panda::<f64>();
    let mut obs = MomentumObserver::momentum(arm, 100.0, 1e-3).unwrap();
    let (n, sink) = steps_with_irregular_periods(&mut obs);
    assert_eq!(n, 0, "{n} allocations in {CALLS} momentum-observer steps");
    assert!(sink.is_finite());
}

#[test]
fn a_kalman_filter_on_the_chain_does_not_allocate() {
    let arm = panda::panda::<f64>();
    let reference = arm.reference_configuration();
    let noise = KalmanNoise {
        velocity_noise: SVector::repeat(0.01),
        disturbance_rate: SVector::repeat(20.0),
        model: DisturbanceModel::IntegratedRandomWalk,
    };
    let mut obs = KalmanObserver::kalman(arm, noise, reference, 1e-3).unwrap();
    let (n, sink) = steps_with_irregular_periods(&mut obs);
    assert_eq!(n, 0, "{n} allocations in {CALLS} Kalman-filter steps");
    assert!(sink.is_finite());
}

/// CALLS steps of `obs` through the sampled states, an irregular period every
/// tenth: the allocations they made and the sum of the estimates' first joint.
fn steps_with_irregular_periods<D: Design<f64, 7>>(obs: &mut Observer<f64, D, 7>) -> (u64, f64) {
    let mut sink = 0.0;
    let n = allocations_of(|| {
        for k in 0..CALLS {
            let (q, dq) = state::<f64>(k);
            let d = if k % 10 == 9 {
                obs.step_dt(q, dq, dq, 1.5e-3)
            } else {
                obs.step(q, dq, dq)
            };
            sink += d.unwrap()[0];
        }
    });
    (n, sink)
}

#[test]
fn a_tracking_kalman_filter_on_the_chain_does_not_allocate() {
    let arm = panda::panda::<f64>();
    let reference = arm.reference_configuration();
    let noise = KalmanNoise {
        velocity_noise: SVector::repeat(0.01),
        disturbance_rate: SVector::repeat(1.0),
        model: DisturbanceModel::RandomWalk,
    };
    let mut obs = TrackingKalmanObserver::tracking_kalman(arm, noise, reference, 1e-3).unwrap();
    let (n, sink) = steps_with_irregular_periods(&mut obs);
    assert_eq!(
        n, 0,
        "{n} allocations in {CALLS} tracking Kalman-filter steps"
    );
    assert!(sink.is_finite());
}

#[test]
fn an_integrated_tracking_kalman_filter_on_the_chain_does_not_allocate() {
    let arm = panda::panda::<f64>();
    let reference = arm.reference_configuration();
    let noise = KalmanNoise {
        velocity_noise: SVector::repeat(0.01),
        disturbance_rate: SVector::repeat(20.0),
        model: DisturbanceModel::IntegratedRandomWalk,
    };
    let mut obs =
        IntegratedTrackingKalmanObserver::tracking_kalman(arm, noise, reference, 1e-3).unwrap();
    let (n, sink) = steps_with_irregular_periods(&mut obs);
    assert_eq!(
        n, 0,
        "{n} allocations in {CALLS} integrated tracking Kalman-filter steps"
    );
    assert!(sink.is_finite());
    // A rejected sample, and its error value, allocate nothing either.
    let (q, dq) = state::<f64>(0);
    let mut bad = q;
    bad[3] = f64::NAN;
    let n = allocations_of(|| {
        let refused = obs.step(bad, dq, dq).is_err() && obs.step(q, dq, dq * 1e200).is_err();
        assert!(refused);
    });
    assert_eq!(n, 0, "{n} allocations in two rejected steps");
}

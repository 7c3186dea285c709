//! Links ndo-core and ndo-sim into a `#![no_std]` static library: see
//! Cargo.toml.
//!
//! Each exported function runs, in its own precision, every piece the
//! real-time claims cover, so that the library must contain (and, for the
//! bare-metal link in scripts/check-no-std, resolve) all of their code:
//!
//! - the paper's observer d̂_k = step(θ_k, θ̇_k, u_{k−1}) on the two-link arm
//!   with each discretization, at the nominal period and at an irregular one;
//! - a serial chain's M(q) (CRBA), G(q, q̇) = C q̇ + g (RNEA) and Chen's
//!   observer on it (a 3-joint arm takes the Padé exponential, not the 2×2
//!   closed form, and the Gelfand spectral radius with marching and
//!   bisection for rk4's stability limit);
//! - the velocity filters (first order and Butterworth), the certificate of
//!   eqs. 23–29, and the simulator's closed loop with friction and RK4.
//!
//! A result is a number built from all of them, NaN if any refused.

#![no_std]

use ndo_core::nalgebra::{Matrix3, SVector, Vector2, Vector3};
use ndo_core::{
    Arm, Body, Certificate, ChenObserver, Filter, Gain, Joint, LowPass, LowPassSpec, Method,
    Scalar, SerialArm, Transform, TwoLinkArm, TwoLinkObserver,
};
use ndo_sim::{ClosedLoop, RevisedFriction, SimConfig};

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    loop {}
}

/// The paper's observer with every method: c = 50 for the exact ones, 0.5
/// for rk4 and euler, which are unstable at 1 kHz with c = 50.
fn two_link_observers<T: Scalar>() -> Option<T> {
    let arm = TwoLinkArm::<T>::default();
    let mut sum = T::zero();
    for method in Method::ALL {
        let c = if method.is_unconditionally_stable() {
            50.0
        } else {
            0.5
        };
        let mut obs = TwoLinkObserver::paper(arm, T::of(c), T::of(1e-3), method).ok()?;
        let theta = Vector2::new(T::of(0.1), T::of(-0.2));
        let dtheta = Vector2::new(T::of(0.5), T::of(0.3));
        let u = Vector2::new(T::of(0.2), T::of(-0.1));
        obs.step(theta, dtheta, u).ok()?;
        let d = obs.step(theta + dtheta * T::of(1e-3), dtheta, u).ok()?;
        let d = d + obs.step_dt(theta, dtheta, u, T::of(1.1e-3)).ok()?;
        sum += d[0] + d[1];
    }
    Some(sum)
}

/// A 3-joint arm (z, y, y axes, 0.3 m links of 1 kg) and Chen's observer on
/// it with Y = c I, foh and rk4.
fn serial_arm<T: Scalar>() -> Option<T> {
    let link =
        |z: f64| Transform::from_xyz_rpy(Vector3::new(0.0, 0.0, z).map(T::of), Vector3::zeros());
    let joints = [
        Joint::revolute(link(0.0).ok()?, Vector3::z()),
        Joint::revolute(link(0.3).ok()?, Vector3::y()),
        Joint::revolute(link(0.3).ok()?, Vector3::y()),
    ];
    let body = Body::new(
        T::one(),
        Vector3::new(0.0, 0.0, 0.15).map(T::of),
        Matrix3::from_diagonal(&Vector3::new(8e-3, 8e-3, 1e-3).map(T::of)),
    );
    let gravity = Vector3::new(0.0, 0.0, -9.81).map(T::of);
    let arm = SerialArm::new(joints, [body; 3], gravity).ok()?;
    let q = SVector::<T, 3>::new(T::of(0.1), T::of(0.4), T::of(-0.3));
    let dq = SVector::<T, 3>::new(T::of(0.2), T::of(-0.1), T::of(0.3));
    let mut sum = arm.inertia(&q).trace() + arm.bias(&q, &dq).sum();
    for (method, c) in [(Method::Foh, 50.0), (Method::Rk4, 5.0)] {
        let gain = Gain::scaled_identity(T::of(c)).ok()?;
        let mut obs = ChenObserver::new(arm.clone(), gain, T::of(1e-3), method).ok()?;
        obs.step(q, dq, dq).ok()?;
        sum += obs.step(q + dq * T::of(1e-3), dq, dq).ok()?.sum();
    }
    Some(sum)
}

/// Both low-pass filters on a step of the velocity.
fn filters<T: Scalar>() -> Option<T> {
    let mut sum = T::zero();
    for spec in [
        LowPassSpec::FirstOrder(T::of(20.0)),
        LowPassSpec::Butterworth(T::of(20.0)),
    ] {
        let mut f = LowPass::<T, 2>::new(spec, T::of(1e-3)).ok()?;
        for _ in 0..10 {
            sum += f.process(Vector2::new(T::one(), -T::one()))[0];
        }
    }
    Some(sum)
}

/// The paper's closed loop (c = 50, foh) for `duration` s; the last friction
/// estimate of link 1.
fn closed_loop<T: Scalar>(duration: T) -> Option<T> {
    let arm = TwoLinkArm::<T>::default();
    let observer = TwoLinkObserver::paper(arm, T::of(50.0), T::of(1e-3), Method::Foh).ok()?;
    let mut config = SimConfig::paper();
    config.duration = duration;
    let mut sim = ClosedLoop::new(arm, RevisedFriction::paper(), observer, config).ok()?;
    let mut last = T::zero();
    sim.run(|r| last = r.d_hat[0]).ok()?;
    Some(last)
}

/// Everything above, and the certificate on the paper's arm.
fn check<T: Scalar>(duration: T) -> Option<T> {
    let certificate = Certificate::new(&TwoLinkArm::<T>::default(), T::of(50.0), T::of(2.0));
    if !certificate.ok()?.holds {
        return None;
    }
    Some(two_link_observers::<T>()? + serial_arm::<T>()? + filters::<T>()? + closed_loop(duration)?)
}

/// [`check`] in f64.
#[unsafe(no_mangle)]
pub extern "C" fn ndo_nostd_check_f64(duration: f64) -> f64 {
    check(duration).unwrap_or(f64::NAN)
}

/// [`check`] in f32.
#[unsafe(no_mangle)]
pub extern "C" fn ndo_nostd_check_f32(duration: f32) -> f32 {
    check(duration).unwrap_or(f32::NAN)
}

//! The closed-form updates of each method against a direct numerical
//! integration of the ODE they are defined to solve, with the crate's RK4.

mod common;

use common::v;
use ndo_core::nalgebra::Vector2;
use ndo_core::{Arm, Method, TwoLinkArm, TwoLinkObserver};
use ndo_sim::rk4_step;

struct Period {
    th0: Vector2<f64>,
    w0: Vector2<f64>,
    th1: Vector2<f64>,
    w1: Vector2<f64>,
    u: Vector2<f64>,
    d0: Vector2<f64>,
    h: f64,
}

fn periods() -> Vec<Period> {
    (0..20)
        .map(|i| {
            let s = i as f64;
            Period {
                th0: v((0.3 * s).sin(), 1.0 + (0.7 * s).cos()),
                w0: v(2.0 * (1.1 * s).sin(), -1.5 * (0.5 * s).cos()),
                th1: v((0.3 * s).sin() + 0.002, 1.0 + (0.7 * s).cos() - 0.003),
                w1: v(2.0 * (1.1 * s).sin() + 0.4, -1.5 * (0.5 * s).cos() - 0.2),
                u: v(0.3 * (2.0 * s).cos(), -0.2),
                d0: v(0.01 * s, -0.02),
                h: 1e-3 * (1.0 + 0.1 * s),
            }
        })
        .collect()
}

/// z at the end of the period by integrating ż = L_mid (w(τ) − z) with
/// w linear from G0 − u − Y θ̇0 to G1 − u − Y θ̇1, using `steps` substeps of
/// either RK4 or forward Euler.
fn integrate_z(arm: &TwoLinkArm<f64>, c: f64, p: &Period, rk4: bool, steps: usize) -> Vector2<f64> {
    let y = ndo_core::nalgebra::Matrix2::new(c, 0.0, c, c);
    let l = y * arm.inertia(&((p.th0 + p.th1) * 0.5)).try_inverse().unwrap();
    let w_at = |tau: f64| {
        let w0 = arm.bias(&p.th0, &p.w0) - p.u - y * p.w0;
        let w1 = arm.bias(&p.th1, &p.w1) - p.u - y * p.w1;
        w0 + (w1 - w0) * (tau / p.h)
    };
    let f = |tau: f64, z: Vector2<f64>| l * (w_at(tau) - z);
    let mut z = p.d0 - y * p.w0;
    let dt = p.h / steps as f64;
    for k in 0..steps {
        let t = k as f64 * dt;
        z = if rk4 {
            rk4_step(f, t, z, dt)
        } else {
            z + f(t, z) * dt
        };
    }
    z
}

fn observer_step(arm: TwoLinkArm<f64>, c: f64, method: Method, p: &Period) -> Vector2<f64> {
    let mut obs = TwoLinkObserver::paper(arm, c, p.h, method)
        .unwrap()
        .with_initial_estimate(p.d0)
        .unwrap();
    obs.step(p.th0, p.w0, v(9.9, 9.9)).unwrap(); // first step ignores u
    obs.step(p.th1, p.w1, p.u).unwrap();
    obs.auxiliary()
}

#[test]
fn rk4_and_euler_are_exactly_one_step_of_their_integrator() {
    // c small enough that both explicit methods are stable at these h.
    let arm = TwoLinkArm::<f64>::default();
    let c = 0.5;
    for p in periods() {
        for (method, rk4) in [(Method::Rk4, true), (Method::Euler, false)] {
            let closed = observer_step(arm, c, method, &p);
            let direct = integrate_z(&arm, c, &p, rk4, 1);
            let scale = direct.amax().max(1.0);
            assert!(
                (closed - direct).amax() < 1e-12 * scale,
                "{method}: {closed} vs {direct}"
            );
        }
    }
}

#[test]
fn foh_is_the_exact_solution_of_the_interpolated_ode() {
    // At the paper's gain the ODE is stiff (λ h up to ~20), so the reference
    // is RK4 with 4000 substeps (λ dt ≤ 0.005, error ~1e-13).
    let arm = TwoLinkArm::<f64>::default();
    for c in [0.5, 50.0] {
        for p in periods() {
            let closed = observer_step(arm, c, Method::Foh, &p);
            let direct = integrate_z(&arm, c, &p, true, 4000);
            let scale = direct.amax().max(1.0);
            assert!(
                (closed - direct).amax() < 1e-10 * scale,
                "c = {c}: {closed} vs {direct}"
            );
        }
    }
}

#[test]
fn zoh_is_the_exact_solution_of_the_held_ode() {
    // zoh holds G, p, u and L at sample k−1: ż = L0 (w0 − z).
    let arm = TwoLinkArm::<f64>::default();
    let c = 50.0;
    let y = ndo_core::nalgebra::Matrix2::new(c, 0.0, c, c);
    for p in periods() {
        let l0 = y * arm.inertia(&p.th0).try_inverse().unwrap();
        let w0 = arm.bias(&p.th0, &p.w0) - p.u - y * p.w0;
        let f = |_t: f64, z: Vector2<f64>| l0 * (w0 - z);
        let mut z = p.d0 - y * p.w0;
        let n = 4000;
        for k in 0..n {
            z = rk4_step(f, k as f64 * p.h / n as f64, z, p.h / n as f64);
        }
        let closed = observer_step(arm, c, Method::Zoh, &p);
        let direct = z;
        assert!(
            (closed - direct).amax() < 1e-10 * direct.amax().max(1.0),
            "{closed} vs {direct}"
        );
    }
}

#[test]
fn methods_agree_as_the_sample_time_shrinks() {
    // On a smooth recorded motion all methods approach the same estimate
    // as h → 0; foh and euler are first-order consistent, zoh is not
    // biased in the limit either.
    let arm = TwoLinkArm::<f64>::default();
    let c = 5.0;
    let motion = |t: f64| {
        (
            v(0.5 * t.sin(), 0.8 * (2.0 * t).cos()),
            v(0.5 * t.cos(), -1.6 * (2.0 * t).sin()),
        )
    };
    let run = |method: Method, h: f64| {
        let mut obs = TwoLinkObserver::paper(arm, c, h, method).unwrap();
        let n = (0.5 / h).round() as usize;
        let mut d = v(0.0, 0.0);
        for k in 0..=n {
            let (th, w) = motion(k as f64 * h);
            d = obs.step(th, w, v(0.1, 0.05)).unwrap();
        }
        d
    };
    for h in [1e-4, 1e-5] {
        let foh = run(Method::Foh, h);
        for method in [Method::Zoh, Method::Rk4, Method::Euler] {
            let other = run(method, h);
            let gap = (other - foh).amax();
            assert!(
                gap < 2e3 * h * foh.amax().max(1e-3),
                "{method} at h = {h}: gap {gap}"
            );
        }
    }
}

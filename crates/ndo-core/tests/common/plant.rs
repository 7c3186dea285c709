//! The plant the observer tests simulate: one classical Runge–Kutta step of
//! an arm's forward dynamics under a held torque and disturbance.

use ndo_core::Arm;
use ndo_core::nalgebra::SVector;

/// One classical Runge–Kutta step of q̈ = M⁻¹ (τ + d − C q̇ − g).
pub fn rk4<A: Arm<f64, N>, const N: usize>(
    arm: &A,
    q: &SVector<f64, N>,
    dq: &SVector<f64, N>,
    tau: &SVector<f64, N>,
    d: &SVector<f64, N>,
    h: f64,
) -> (SVector<f64, N>, SVector<f64, N>) {
    let acc = |q: &SVector<f64, N>, dq: &SVector<f64, N>| {
        arm.forward_dynamics(q, dq, tau, d)
            .expect("M is invertible")
    };
    let a1 = acc(q, dq);
    let (q2, v2) = (q + dq * (h / 2.0), dq + a1 * (h / 2.0));
    let a2 = acc(&q2, &v2);
    let (q3, v3) = (q + v2 * (h / 2.0), dq + a2 * (h / 2.0));
    let a3 = acc(&q3, &v3);
    let (q4, v4) = (q + v3 * h, dq + a3 * h);
    let a4 = acc(&q4, &v4);
    (
        q + (dq + v2 * 2.0 + v3 * 2.0 + v4) * (h / 6.0),
        dq + (a1 + a2 * 2.0 + a3 * 2.0 + a4) * (h / 6.0),
    )
}

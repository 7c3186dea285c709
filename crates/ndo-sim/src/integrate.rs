//! Fixed-step integration.

use core::ops::{Add, Mul};

use ndo_core::Scalar;

/// One step of the classic fourth-order Runge–Kutta method for ẋ = f(t, x):
///
/// ```text
/// k1 = f(t, x)            k2 = f(t + h/2, x + h/2 k1)
/// k3 = f(t + h/2, x + h/2 k2)   k4 = f(t + h, x + h k3)
/// x(t + h) ≈ x + h/6 (k1 + 2 k2 + 2 k3 + k4)
/// ```
///
/// Generic over any `Copy` state with vector-space operators (nalgebra's
/// fixed-size vectors, [`crate::ArmState`], plain `f64`), so it never
/// allocates.
#[inline]
pub fn rk4_step<T, S, F>(mut f: F, t: T, x: S, h: T) -> S
where
    T: Scalar,
    S: Copy + Add<Output = S> + Mul<T, Output = S>,
    F: FnMut(T, S) -> S,
{
    let half = h * T::of(0.5);
    let k1 = f(t, x);
    let k2 = f(t + half, x + k1 * half);
    let k3 = f(t + half, x + k2 * half);
    let k4 = f(t + h, x + k3 * h);
    x + (k1 + (k2 + k3) * T::of(2.0) + k4) * (h / T::of(6.0))
}

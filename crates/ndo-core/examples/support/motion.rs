//! The recorded motion the profiling examples and the observer benchmark
//! feed the observer: 1000 samples of a smooth two-joint trajectory at
//! 1 kHz, so each step sees a new sample as in a real loop.

use ndo_core::Scalar;
use ndo_core::nalgebra::Vector2;

/// (θ, θ̇, u) per sample, in f64 and then rounded to `T`:
/// θ = (sin 2t, 0.5 + cos 3t), θ̇ its derivative, u = (0.3 sin 5t, 0.1).
pub fn samples<T: Scalar>() -> Vec<(Vector2<T>, Vector2<T>, Vector2<T>)> {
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

/// The gain the profiling runs use: the paper's c = 50 for the methods that
/// are stable at any h, and c = 0.5 for the explicit ones, which diverge at
/// 1 kHz with c = 50.
pub fn gain_for(method: ndo_core::Method) -> f64 {
    if method.is_unconditionally_stable() {
        50.0
    } else {
        0.5
    }
}

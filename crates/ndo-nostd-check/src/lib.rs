//! Links ndo-core into a `#![no_std]` static library: see Cargo.toml.

#![no_std]

use ndo_core::nalgebra::Vector2;
use ndo_core::{
    Certificate, ClosedLoop, Method, RevisedFriction, SimConfig, TwoLinkArm, TwoLinkObserver,
};

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    loop {}
}

/// Runs a short closed loop and returns the last friction estimate of link 1,
/// so that the observer, the plant, the integrator and the math all link.
#[unsafe(no_mangle)]
pub extern "C" fn ndo_nostd_check(duration: f64) -> f64 {
    let arm = TwoLinkArm::<f64>::default();
    let Ok(observer) = TwoLinkObserver::paper(arm, 50.0, 1e-3, Method::Foh) else {
        return f64::NAN;
    };
    let mut config = SimConfig::paper();
    config.duration = duration;
    let Ok(mut sim) = ClosedLoop::new(arm, RevisedFriction::paper(), observer, config) else {
        return f64::NAN;
    };
    let mut last = 0.0;
    if sim.run(|r| last = r.d_hat[0]).is_err() {
        return f64::NAN;
    }
    let f32_arm = TwoLinkArm::<f32>::default();
    let Ok(mut f32_obs) = TwoLinkObserver::paper(f32_arm, 50.0f32, 1e-3, Method::Zoh) else {
        return f64::NAN;
    };
    let _ = f32_obs.step(Vector2::zeros(), Vector2::zeros(), Vector2::zeros());
    match Certificate::new(&arm, 50.0, 2.0) {
        Ok(c) if c.holds => last,
        _ => f64::NAN,
    }
}

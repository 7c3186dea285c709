//! f32 and f64 observers on the same recorded run.
#![allow(clippy::needless_range_loop)]

mod common;

use common::paper_run;
use ndo_core::nalgebra::Vector2;
use ndo_core::{Method, TwoLinkArm, TwoLinkObserver};

/// Worst |d̂32 − d̂64| relative to the peak |d̂64| per link, with the f64
/// observer fed either the f64 samples or the same samples rounded to f32.
fn deviation(rounded_inputs: bool) -> [f64; 2] {
    let run = paper_run(Method::Foh, false).unwrap();
    let round = |x: Vector2<f64>| {
        if rounded_inputs {
            x.cast::<f32>().cast::<f64>()
        } else {
            x
        }
    };
    let mut o64 =
        TwoLinkObserver::paper(TwoLinkArm::<f64>::default(), 50.0, 1e-3, Method::Foh).unwrap();
    let mut o32 =
        TwoLinkObserver::paper(TwoLinkArm::<f32>::default(), 50.0, 1e-3, Method::Foh).unwrap();
    let mut u_prev = Vector2::<f64>::zeros();
    let mut worst = [0.0f64; 2];
    let mut peak = [0.0f64; 2];
    for r in &run {
        let d64 = o64
            .step(round(r.theta), round(r.dtheta_measured), round(u_prev))
            .unwrap();
        let d32 = o32
            .step(
                r.theta.cast::<f32>(),
                r.dtheta_measured.cast::<f32>(),
                u_prev.cast::<f32>(),
            )
            .unwrap();
        for i in 0..2 {
            worst[i] = worst[i].max((f64::from(d32[i]) - d64[i]).abs());
            peak[i] = peak[i].max(d64[i].abs());
        }
        u_prev = r.u;
    }
    [worst[0] / peak[0], worst[1] / peak[1]]
}

#[test]
fn f32_agrees_with_f64_to_1e_4_relative_on_the_same_samples() {
    // Both observers see identical (f32-representable) samples: what is
    // left is the f32 arithmetic of the step.
    let rel = deviation(true);
    println!("same samples: worst deviation relative to peak |d̂|: {rel:?}");
    for (link, r) in rel.iter().enumerate() {
        assert!(*r < 1e-4, "link {}: {r:e}", link + 1);
    }
}

#[test]
fn rounding_the_samples_to_f32_costs_about_as_much_as_the_arithmetic() {
    // Rounding θ̇ ≈ 3 rad/s to f32 moves it by ~1e-7; the observer divides
    // sample-to-sample differences by h = 1e-3, so J Δθ̇ / h moves by ~2e-5
    // N·m, about 2e-4 of the peak friction. That is the input's resolution,
    // not the step's.
    let rel = deviation(false);
    println!("f64 samples: worst deviation relative to peak |d̂|: {rel:?}");
    for (link, r) in rel.iter().enumerate() {
        assert!(*r < 5e-4, "link {}: {r:e}", link + 1);
    }
}

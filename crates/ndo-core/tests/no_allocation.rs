//! The real-time claim: a step allocates nothing. A counting global
//! allocator wraps the system one for this whole test binary; it counts per
//! thread, so the test harness's own threads do not disturb the count.

use ndo_core::nalgebra::Vector2;
use ndo_core::{Method, TwoLinkArm, TwoLinkObserver};

use ndo_alloc_count::allocations_of;

ndo_alloc_count::install!();

#[test]
fn steps_do_not_allocate() {
    let arm = TwoLinkArm::<f64>::default();
    let c = 0.5; // small enough for rk4 and euler at 1 kHz
    for method in Method::ALL {
        let mut obs = TwoLinkObserver::paper(arm, c, 1e-3, method).unwrap();
        let mut sink = 0.0;
        let n = allocations_of(|| {
            for k in 0..100_000 {
                let t = k as f64 * 1e-3;
                let th = Vector2::new(t.sin(), (2.0 * t).cos());
                let w = Vector2::new(t.cos(), -2.0 * (2.0 * t).sin());
                sink += obs.step(th, w, Vector2::new(0.1, -0.1)).unwrap()[0];
            }
            // Rejected samples and their error values must not allocate either.
            let bad = obs.step(
                Vector2::new(f64::NAN, 0.0),
                Vector2::zeros(),
                Vector2::zeros(),
            );
            sink += bad.is_err() as u8 as f64;
        });
        assert_eq!(n, 0, "{method}: {n} allocations in 1e5 steps");
        assert!(sink.is_finite());
    }

    // f32 as well.
    let mut obs32 =
        TwoLinkObserver::paper(TwoLinkArm::<f32>::default(), 50.0, 1e-3, Method::Foh).unwrap();
    let n = allocations_of(|| {
        for k in 0..100_000 {
            let t = k as f32 * 1e-3;
            let _ = obs32.step(
                Vector2::new(t.sin(), t.cos()),
                Vector2::new(t.cos(), -t.sin()),
                Vector2::zeros(),
            );
        }
    });
    assert_eq!(n, 0, "f32: {n} allocations");
}

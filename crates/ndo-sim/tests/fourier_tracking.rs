//! The closed loop follows a Fourier-series reference (an excitation
//! trajectory) with its analytic velocity and acceleration fed forward.

use ndo_core::nalgebra::Vector2;
use ndo_core::{Method, TwoLinkArm, TwoLinkObserver};
use ndo_sim::{ArmState, ClosedLoop, FourierSeries, Frictionless, Reference, SimConfig, Waveform};

/// Two joints of three harmonics each, starting at rest (Σ a_l = 0 and
/// Σ l b_l = 0, the conditions `ndo excite` designs under), period 2 s.
fn excitation() -> [FourierSeries<f64>; 2] {
    [
        FourierSeries::new(2.0, 0.2, &[0.6, -0.9, 0.3], &[0.3, 0.0, -0.1]).unwrap(),
        FourierSeries::new(2.0, -0.1, &[-0.4, 0.1, 0.3], &[-0.2, 0.4, -0.2]).unwrap(),
    ]
}

/// The largest |θr − θ| and |θr − series(t)| over a 4 s run from the
/// reference's own start state, with an exact model and no friction, so the
/// computed-torque loop has nothing to correct but the input's hold.
/// (The gains are the paper's default, Kp = 100, Kd = 20.)
fn run() -> (f64, f64) {
    let series = excitation();
    let arm = TwoLinkArm::<f64>::default();
    let observer = TwoLinkObserver::paper(arm, 50.0, 1e-3, Method::Foh).unwrap();
    let mut config = SimConfig::paper();
    config.duration = 4.0;
    config.reference = Reference::new(series.map(Waveform::Fourier)).unwrap();
    let (q1, dq1, _) = series[0].sample(0.0);
    let (q2, dq2, _) = series[1].sample(0.0);
    config.initial = ArmState {
        theta: Vector2::new(q1, q2),
        dtheta: Vector2::new(dq1, dq2),
    };
    let mut sim = ClosedLoop::new(arm, Frictionless, observer, config).unwrap();
    let (mut tracking, mut recorded) = (0.0_f64, 0.0_f64);
    sim.run(|r| {
        tracking = tracking.max((r.theta_ref - r.theta).amax());
        for (i, s) in series.iter().enumerate() {
            recorded = recorded.max((r.theta_ref[i] - s.sample(r.t).0).abs());
        }
    })
    .unwrap();
    (tracking, recorded)
}

#[test]
fn the_loop_tracks_the_series_it_records() {
    let (tracking, recorded) = run();
    assert_eq!(recorded, 0.0, "θr is the series itself");
    // Measured 2.2e-4 rad: what is left is the input's hold over each 1 ms
    // sample (a jerk of ~100 rad/s³ times h/2, over Kp = 100). With θ̇r and
    // θ̈r set to zero, as a square wave's, it was 0.28 rad (|θ̈r| reaches
    // 10 rad/s² here), so the bound fails a missing or wrong derivative.
    assert!(tracking < 1e-3, "tracking error {tracking:e} rad");
}

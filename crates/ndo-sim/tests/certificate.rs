//! The certificate's design inverse and the basic observer (3).

mod common;

use common::v;
use ndo_core::nalgebra::SVector;
use ndo_core::{
    Arm, BasicObserver, Certificate, Gain, Method, TwoLinkArm, TwoLinkObserver, design_gain,
    lyapunov_rate,
};
use ndo_sim::rk4_step;

#[test]
fn designed_gain_achieves_the_requested_rate() {
    let arm = TwoLinkArm::<f64>::default();
    for (w, rate) in [(0.0, 1.0), (2.0, 10.0), (30.0, 0.5), (5.0, 400.0)] {
        let c = design_gain(&arm, w, rate).unwrap();
        let cert = Certificate::new(&arm, c, w).unwrap();
        assert!(cert.holds);
        assert!(
            (cert.lyapunov_rate() - rate).abs() < 1e-12 * rate,
            "{w} {rate}"
        );
        assert!((cert.error_rate() - rate / 2.0).abs() < 1e-12 * rate);
    }
    assert!(design_gain(&arm, 1.0, 0.0).is_err());
    assert!(design_gain(&arm, -1.0, 1.0).is_err());
}

#[test]
fn certificate_numbers_are_those_of_eqs_27_to_29() {
    let arm = TwoLinkArm::<f64>::default();
    let cert = Certificate::new(&arm, 50.0, 2.0).unwrap();
    assert!((cert.c_min - 0.06).abs() < 1e-15); // x θ̇2m = 0.03 · 2
    assert!((cert.q1 - (50.0 - 0.06)).abs() < 1e-12);
    // V̇ ≤ −q1 ‖e‖² (28) at the worst state: sin θ2 θ̇2 = −θ̇2m.
    let e = v(1.0, 1.0) / 2f64.sqrt();
    let worst = lyapunov_rate(
        &arm,
        50.0,
        &v(0.0, -std::f64::consts::FRAC_PI_2),
        &v(0.0, 2.0),
        &e,
    );
    assert!((worst + cert.q1).abs() < 1e-10, "{worst} vs {}", -cert.q1);
}

#[test]
fn basic_observer_with_measured_acceleration_estimates_the_disturbance() {
    // Plant under a sine torque and a constant d; θ̈ at each sample from the
    // plant itself, as an ideal accelerometer would give it.
    let arm = TwoLinkArm::<f64>::default();
    let d = v(0.07, -0.03);
    let h = 1e-3;
    let mut basic = BasicObserver::new(arm, Gain::paper(50.0).unwrap(), h).unwrap();
    let mut ndo = TwoLinkObserver::paper(arm, 50.0, h, Method::Foh).unwrap();
    let torque = |t: f64| v(0.2 * (4.0 * t).sin(), 0.1 * (7.0 * t).cos());
    let mut x = SVector::<f64, 4>::new(0.0, 0.5, 0.0, 0.0);
    let mut u_prev = v(0.0, 0.0);
    let (mut worst_basic, mut worst_ndo) = (0.0f64, 0.0f64);
    for k in 0..2000 {
        let t = k as f64 * h;
        let th = v(x[0], x[1]);
        let w = v(x[2], x[3]);
        // The acceleration at t_k under the input that acted just before.
        let acc = arm.forward_dynamics(&th, &w, &u_prev, &d).unwrap();
        let db = basic.step(th, w, acc, u_prev).unwrap();
        let dn = ndo.step(th, w, u_prev).unwrap();
        if t > 0.1 {
            worst_basic = worst_basic.max((db - d).amax());
            worst_ndo = worst_ndo.max((dn - d).amax());
        }
        let u = torque(t);
        for j in 0..10 {
            let f = |_t: f64, s: SVector<f64, 4>| {
                let a = arm
                    .forward_dynamics(&v(s[0], s[1]), &v(s[2], s[3]), &u, &d)
                    .unwrap();
                SVector::<f64, 4>::new(s[2], s[3], a[0], a[1])
            };
            x = rk4_step(f, t + j as f64 * h / 10.0, x, h / 10.0);
        }
        u_prev = u;
    }
    println!("worst error after 0.1 s: basic {worst_basic:e}, NDO {worst_ndo:e}");
    assert!(worst_basic < 1e-9, "{worst_basic}");
    // The NDO gets there without the accelerometer, to its interpolation floor.
    assert!(worst_ndo < 1e-2 * d.amax(), "{worst_ndo}");
}

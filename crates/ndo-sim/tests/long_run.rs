//! Long closed-loop runs: no drift, no NaN.

mod common;

use common::v;
use ndo_core::Method;
use ndo_sim::{LoadStep, SimConfig, paper_closed_loop_with};

/// The closed loop with friction and a periodic load (a contact every 6 s)
/// for `seconds`; returns the RMS estimate error over the first and the last
/// 12 s period (references repeat every 12 s) and the largest |θ| and |d̂|.
fn long_run(seconds: f64) -> ([f64; 2], [f64; 2], f64) {
    let mut config = SimConfig::paper();
    config.duration = seconds;
    config.compensation = true;
    config.load = Some(LoadStep {
        start: 2.0,
        end: f64::INFINITY,
        torque: v(0.05, -0.02),
    });
    let mut sim = paper_closed_loop_with(50.0, Method::Foh, config).unwrap();
    let n = sim.sample_count();
    let (mut early, mut late) = ([0.0; 2], [0.0; 2]);
    let (mut n_early, mut n_late) = (0usize, 0usize);
    let mut worst: f64 = 0.0;
    let late_from = n - 12_000;
    sim.run(|r| {
        assert!(
            r.d_hat.iter().chain(r.theta.iter()).all(|x| x.is_finite()),
            "NaN at {}",
            r.t
        );
        worst = worst.max(r.theta.amax()).max(r.d_hat.amax());
        let e = r.d - r.d_hat;
        if (12_000..24_000).contains(&r.k) {
            n_early += 1;
            for i in 0..2 {
                early[i] += e[i] * e[i];
            }
        } else if r.k >= late_from {
            n_late += 1;
            for i in 0..2 {
                late[i] += e[i] * e[i];
            }
        }
    })
    .unwrap();
    let rms = |s: [f64; 2], n: usize| [(s[0] / n as f64).sqrt(), (s[1] / n as f64).sqrt()];
    (rms(early, n_early), rms(late, n_late), worst)
}

fn assert_no_drift(seconds: f64) {
    let (early, late, worst) = long_run(seconds);
    println!("{seconds} s: RMS error early {early:?}, late {late:?}, max |θ|, |d̂| {worst}");
    for i in 0..2 {
        // The same bound as after the first period: the loop is periodic, so
        // anything beyond rounding would be drift.
        assert!(
            late[i] <= early[i] * 1.01,
            "link {}: {} then {}",
            i + 1,
            early[i],
            late[i]
        );
    }
    assert!(worst < 1.0);
}

#[test]
fn a_million_steps_do_not_drift() {
    assert_no_drift(1000.0); // 1e6 samples, 1e7 RK4 plant steps
}

#[test]
#[ignore = "slow: 1e7 samples (about 3 h at 1 kHz); run with --ignored"]
fn ten_million_steps_do_not_drift() {
    assert_no_drift(10_000.0);
}

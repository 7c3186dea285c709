//! The bench's numerical building blocks: RK4, noise, metrics.

use ndo_core::nalgebra::Vector1;
use ndo_sim::{GaussianNoise, rk4_step, steady_state_error};

#[test]
fn rk4_is_fourth_order() {
    // ẋ = −x + sin t from x(0) = 1 over [0, 1]; exact solution known.
    let exact = |t: f64| 1.5 * (-t).exp() + 0.5 * (t.sin() - t.cos());
    let error = |n: usize| {
        let h = 1.0 / n as f64;
        let mut x = Vector1::new(1.0);
        for k in 0..n {
            x = rk4_step(
                |t, x: Vector1<f64>| Vector1::new(-x[0] + t.sin()),
                k as f64 * h,
                x,
                h,
            );
        }
        (x[0] - exact(1.0)).abs()
    };
    let (e1, e2) = (error(10), error(20));
    let order = (e1 / e2).log2();
    assert!((order - 4.0).abs() < 0.15, "observed order {order}");
}

#[test]
fn noise_is_standard_normal_and_repeatable() {
    let mut g = GaussianNoise::new(7);
    let n = 200_000;
    let xs: Vec<f64> = (0..n).map(|_| g.standard_normal::<f64>()).collect();
    let mean = xs.iter().sum::<f64>() / n as f64;
    let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
    assert!(
        mean.abs() < 0.01 && (var - 1.0).abs() < 0.01,
        "{mean} {var}"
    );
    let within = xs.iter().filter(|x| x.abs() < 1.0).count() as f64 / n as f64;
    assert!((within - 0.6827).abs() < 0.005, "{within}");
    let mut again = GaussianNoise::new(7);
    assert!(
        xs.iter()
            .take(100)
            .all(|x| *x == again.standard_normal::<f64>())
    );
}

#[test]
fn steady_state_error_reads_the_final_quarter_of_each_finished_hold() {
    // Reference: 8 samples at 1, 8 at −1, then 3 at 1 (unfinished).
    let reference: Vec<f64> = [vec![1.0; 8], vec![-1.0; 8], vec![1.0; 3]].concat();
    // Error 0.5 early in each hold, 0.1 in its final quarter, 9 in the last.
    let actual: Vec<f64> = (0..reference.len())
        .map(|k| {
            let pos = k % 8;
            let e = if k >= 16 {
                9.0
            } else if pos >= 6 {
                0.1
            } else {
                0.5
            };
            reference[k] - e
        })
        .collect();
    let r = |k: usize| Vector1::new(reference[k]);
    let a = |k: usize| Vector1::new(actual[k]);
    let ss = steady_state_error(reference.len(), r, a);
    assert!((ss[0] - 0.1).abs() < 1e-15, "{ss}");
    // A record with no finished hold has no steady state.
    assert!(steady_state_error(3, |_| Vector1::new(1.0f64), |_| Vector1::new(0.0))[0].is_nan());
}

//! The numerical building blocks: matrix exponential, RK4, filters, noise.

use ndo_core::matrix_exp::{eigenvalues2, exp2, expm, spectral_radius};
use ndo_core::nalgebra::{Matrix2, Matrix3, SVector, Vector1, Vector2};
use ndo_core::{
    Butterworth2, Filter, FilteredDifference, GaussianNoise, LowPass1, Method, rk4_step,
};

/// exp(A) by its Taylor series with scaling and squaring, in f64 throughout
/// (a reference independent of both closed forms).
fn exp_series<const N: usize>(
    a: &ndo_core::nalgebra::SMatrix<f64, N, N>,
) -> ndo_core::nalgebra::SMatrix<f64, N, N> {
    let mut s = 0;
    let mut x = *a;
    while x.norm() > 0.01 {
        x /= 2.0;
        s += 1;
    }
    let mut term = ndo_core::nalgebra::SMatrix::<f64, N, N>::identity();
    let mut sum = term;
    for k in 1..30 {
        term = term * x / k as f64;
        sum += term;
    }
    for _ in 0..s {
        sum = sum * sum;
    }
    sum
}

fn sample_matrices() -> Vec<Matrix2<f64>> {
    vec![
        Matrix2::new(-1.0, 0.5, 0.2, -3.0),      // real, distinct
        Matrix2::new(-1.0, 2.0, -2.0, -1.0),     // complex pair
        Matrix2::new(-2.0, 1.0, 0.0, -2.0),      // Jordan block, δ = 0
        Matrix2::new(-2.0, 1e-9, -1e-9, -2.0),   // nearly repeated, complex
        Matrix2::new(-2.0, 1e-9, 1e-9, -2.0),    // nearly repeated, real
        Matrix2::new(-40.0, 30.0, 5.0, -20.0),   // stiff, like −L h at c = 50
        Matrix2::new(-900.0, 100.0, 50.0, -1.0), // eigenvalues far apart
        Matrix2::new(0.3, -0.2, 0.1, 0.4),       // growing
        Matrix2::zeros(),
    ]
}

#[test]
fn closed_form_exponential_matches_the_series() {
    for a in sample_matrices() {
        let e = exp2(&a);
        let r = exp_series(&a);
        // The reference squares s = log2(‖A‖/0.01) times, each squaring
        // doubling its relative rounding error: allow 8·2^s·ε of it.
        let s = (a.norm() / 0.01).log2().max(0.0).ceil();
        let tol = 8.0 * s.exp2() * f64::EPSILON;
        let scale = r.amax().max(1e-300);
        assert!((e - r).amax() <= tol * scale + 1e-300, "{a}: {e} vs {r}");
    }
}

#[test]
fn closed_form_exponential_never_overflows_when_the_result_is_bounded() {
    // Eigenvalues −1 and −2000: e^{2δ} alone would overflow.
    let a = Matrix2::<f64>::new(-2000.0, 0.0, 3.0, -1.0);
    let e = exp2(&a);
    assert!(e.iter().all(|v| v.is_finite()), "{e}");
    assert!((e[(1, 1)] - (-1.0f64).exp()).abs() < 1e-15);
}

#[test]
fn general_exponential_matches_the_series_in_three_dimensions() {
    let a = Matrix3::new(-3.0, 1.0, 0.2, 0.5, -2.0, 0.7, -0.1, 0.4, -5.0);
    for scale in [1e-3, 1.0, 30.0] {
        let m = a * scale;
        let e = expm(&m);
        let r = exp_series(&m);
        assert!((e - r).amax() <= 1e-12 * r.amax().max(1e-300), "{e} vs {r}");
    }
    // and the 2×2 path of expm is the closed form
    let b = sample_matrices()[1];
    assert_eq!(expm(&b), exp2(&b));
}

#[test]
fn eigenvalues_and_spectral_radius_match_nalgebra() {
    for a in sample_matrices() {
        let mine = eigenvalues2(&a);
        let rho_ref = a
            .complex_eigenvalues()
            .iter()
            .map(|z| z.norm())
            .fold(0.0, f64::max);
        let rho_mine = mine[0].norm().max(mine[1].norm());
        assert!(
            (rho_mine - rho_ref).abs() <= 1e-9 * rho_ref.max(1e-12),
            "{a}"
        );
        let rho_gelfand = spectral_radius(&a);
        assert!(
            (rho_gelfand - rho_ref).abs() <= 1e-6 * rho_ref.max(1e-12),
            "{a}: {rho_gelfand} vs {rho_ref}"
        );
    }
}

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

/// Steady-state gain of `filter` for a sine at `freq` (Hz) sampled at `h`.
fn measured_gain<F: Filter<f64, 1>>(mut filter: F, freq: f64, h: f64) -> f64 {
    let n = (20.0 / (freq * h)).round() as usize; // 20 periods
    let mut peak: f64 = 0.0;
    for k in 0..n {
        let y = filter.process(Vector1::new(
            (std::f64::consts::TAU * freq * k as f64 * h).sin(),
        ));
        if k > n / 2 {
            peak = peak.max(y[0].abs());
        }
    }
    peak
}

#[test]
fn filters_have_their_designed_cutoff() {
    let h = 1e-3;
    let fc = 20.0;
    // Butterworth: exactly 1/√2 at the (prewarped) cutoff, −40 dB/decade.
    let bw = measured_gain(Butterworth2::<f64, 1>::new(fc, h).unwrap(), fc, h);
    assert!((bw - std::f64::consts::FRAC_1_SQRT_2).abs() < 2e-3, "{bw}");
    let bw10 = measured_gain(Butterworth2::<f64, 1>::new(fc, h).unwrap(), 10.0 * fc, h);
    assert!(bw10 < 0.02, "{bw10}");
    // First order: the ZOH-exact discretization is −3 dB at fc up to O(fc h).
    let lp = measured_gain(LowPass1::<f64, 1>::new(fc, h).unwrap(), fc, h);
    assert!((lp - std::f64::consts::FRAC_1_SQRT_2).abs() < 0.03, "{lp}");
    // DC passes unchanged from the first sample on.
    let mut f = Butterworth2::<f64, 2>::new(fc, h).unwrap();
    for _ in 0..5 {
        assert!((f.process(Vector2::new(1.5, -2.0)) - Vector2::new(1.5, -2.0)).amax() < 1e-12);
    }
    assert!(Butterworth2::<f64, 1>::new(600.0, h).is_err());
    assert!(LowPass1::<f64, 1>::new(-1.0, h).is_err());
}

#[test]
fn filtered_difference_recovers_the_slope_of_a_ramp() {
    let h = 1e-3;
    let mut d = FilteredDifference::new(h, LowPass1::<f64, 2>::new(50.0, h).unwrap()).unwrap();
    let mut v = SVector::<f64, 2>::zeros();
    for k in 0..2000 {
        let t = k as f64 * h;
        v = d.process(Vector2::new(3.0 * t, -0.5 * t));
    }
    assert!((v - Vector2::new(3.0, -0.5)).amax() < 1e-9, "{v}");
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
fn method_names_round_trip() {
    for m in Method::ALL {
        assert_eq!(m.name().parse::<Method>(), Ok(m));
        assert_eq!(m.to_string(), m.name());
    }
    assert!("FOH".parse::<Method>().is_err());
    assert_eq!(Method::default(), Method::Foh);
}

#[test]
fn steady_state_error_reads_the_final_quarter_of_each_finished_hold() {
    use ndo_core::metrics::steady_state_error;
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

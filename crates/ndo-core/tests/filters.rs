//! Velocity filters and method names.

use ndo_core::nalgebra::{SVector, Vector1, Vector2};
use ndo_core::{Butterworth2, Filter, FilteredDifference, LowPass1, Method};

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
fn method_names_round_trip() {
    for m in Method::ALL {
        assert_eq!(m.name().parse::<Method>(), Ok(m));
        assert_eq!(m.to_string(), m.name());
    }
    assert!("FOH".parse::<Method>().is_err());
    assert_eq!(Method::default(), Method::Foh);
}

//! The region certificate of a serial arm on the Panda-like test arm: Ṁ
//! against central differences of M, the rigorous bounds against states the
//! sample does not contain, and the gain design against the certificate.

use ndo_core::nalgebra::{SMatrix, SVector};
use ndo_core::{Arm, Gain};

#[path = "common/panda.rs"]
mod panda;

/// A deterministic stream of numbers in [−1, 1] (no sample point of the
/// certificate's Halton sequence).
fn wobble(k: usize, i: usize) -> f64 {
    ((k as f64 * 0.754_877_666 + i as f64 * 0.569_840_291) % 1.0) * 2.0 - 1.0
}

#[test]
fn inertia_rate_is_the_derivative_of_the_inertia_along_the_motion() {
    let arm = panda::panda::<f64>();
    for k in 0..50 {
        let q = SVector::<f64, 7>::from_fn(|i, _| 1.5 * wobble(k, i));
        let v = SVector::<f64, 7>::from_fn(|i, _| 2.0 * wobble(k + 100, i));
        let eps = 1e-6;
        let numeric = (arm.inertia(&(q + v * eps)) - arm.inertia(&(q - v * eps))) / (2.0 * eps);
        let exact = arm.inertia_rate(&q, &v);
        assert!(
            (exact - numeric).amax() <= 1e-7 * exact.amax(),
            "{exact} vs {numeric}"
        );
        assert!((exact - exact.transpose()).amax() <= 1e-12 * exact.amax());
    }
}

#[test]
fn the_rigorous_bounds_hold_off_the_sample_and_cover_it() {
    let arm = panda::panda::<f64>();
    let box_ = SVector::<f64, 7>::from_fn(|i, _| arm.limits()[i].velocity);
    let gain = Gain::<f64, 7>::scaled_identity(50.0).unwrap();
    let cert = arm.region_certificate(&gain, &box_).unwrap();
    let mut rate_max: f64 = 0.0;
    let mut inertia_max: f64 = 0.0;
    for k in 0..2000 {
        let q = SVector::<f64, 7>::from_fn(|i, _| {
            let l = &arm.limits()[i];
            let (lo, hi) = (l.lower.max(-3.2), l.upper.min(3.2));
            lo + (hi - lo) * (wobble(k, i) + 1.0) / 2.0
        });
        let v = SVector::<f64, 7>::from_fn(|i, _| box_[i] * wobble(k + 7, i).signum());
        let mdot = arm.inertia_rate(&q, &v);
        let eig = mdot.symmetric_eigenvalues();
        rate_max = rate_max.max(eig.amax());
        inertia_max = inertia_max.max(arm.inertia(&q).symmetric_eigenvalues().max());
    }
    assert!(rate_max <= cert.inertia_rate_max.bound);
    assert!(inertia_max <= cert.inertia_max.bound);
    assert!(cert.inertia_rate_max.sampled <= cert.inertia_rate_max.bound);
    assert!(cert.inertia_max.sampled <= cert.inertia_max.bound);
    assert!(
        rate_max <= 1.1 * cert.inertia_rate_max.sampled,
        "{rate_max} vs {cert:?}"
    );
    assert!(cert.margin.bound <= cert.margin.sampled);
    assert!(cert.rate.bound <= cert.rate.sampled);
}

#[test]
fn the_designed_gain_meets_its_rate() {
    let arm = panda::panda::<f64>();
    let box_ = SVector::<f64, 7>::repeat(1.5);
    let c = arm.scalar_gain_for_rate(4.0, &box_).unwrap();
    let proven = arm
        .region_certificate(&Gain::scaled_identity(c.bound).unwrap(), &box_)
        .unwrap();
    assert!(proven.holds());
    assert!((proven.rate.bound - 4.0).abs() <= 1e-9 * 4.0);
    let seen = arm
        .region_certificate(&Gain::scaled_identity(c.sampled).unwrap(), &box_)
        .unwrap();
    assert!(seen.holds_sampled());
    assert!((seen.rate.sampled - 4.0).abs() <= 1e-9 * 4.0);
    // A matrix gain gives the same certificate as the scalar one.
    let matrix = Gain::new(SMatrix::<f64, 7, 7>::identity() * c.sampled).unwrap();
    let same = arm.region_certificate(&matrix, &box_).unwrap();
    assert_eq!(same.margin.sampled, seen.margin.sampled);
    assert!(arm.scalar_gain_for_rate(-1.0, &box_).is_err());
    assert!(
        arm.region_certificate(&matrix, &SVector::repeat(f64::NAN))
            .is_err()
    );
}

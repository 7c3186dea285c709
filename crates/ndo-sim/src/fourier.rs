//! A finite Fourier series reference: the excitation trajectories that
//! identification runs on (Swevers et al. 1997; docs/identification.md §6).

use ndo_core::Error;
use ndo_core::Scalar;

/// The most harmonics a [`FourierSeries`] holds. The coefficients live in
/// fixed arrays of this length so that a [`Waveform`](crate::Waveform) stays
/// `Copy` and sampling it allocates nothing; 8 covers `ndo excite`'s designs
/// (5 harmonics by default).
pub const MAX_HARMONICS: usize = 8;

/// The requirement reported for too many harmonics; it must name the value
/// of [`MAX_HARMONICS`] (a test checks that it does).
const HARMONICS_REQUIREMENT: &str = "must be at most MAX_HARMONICS = 8";

/// One joint's periodic reference, a finite Fourier series of L harmonics of
/// ω = 2π / period about a centre q0:
///
/// ```text
/// q(t)  = q0 + Σ_{l=1..L} a_l / (l ω) sin(l ω t) − b_l / (l ω) cos(l ω t)
/// q̇(t) =      Σ_{l=1..L} a_l cos(l ω t) + b_l sin(l ω t)
/// q̈(t) =      Σ_{l=1..L} l ω (−a_l sin(l ω t) + b_l cos(l ω t))
/// ```
///
/// The coefficients a_l, b_l (rad/s) are harmonic l's contributions to the
/// velocity, as in Python's `ndo.excitation.FourierTrajectory`, so a design
/// written by `ndo excite --coefficients` is followed as it was designed.
///
/// The fields are private so that the invariants [`Self::new`] checks hold:
/// every value finite, period > 0, and the unused tail of the arrays zero
/// (which makes the derived equality compare series, not leftovers).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FourierSeries<T> {
    period: T,
    centre: T,
    harmonics: usize,
    a: [T; MAX_HARMONICS],
    b: [T; MAX_HARMONICS],
}

impl<T: Scalar> FourierSeries<T> {
    /// The series of `a.len()` harmonics with period `period` (s) about
    /// `centre` (rad); `a[l − 1]`, `b[l − 1]` are harmonic l's coefficients.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the parameter: `period` not finite
    /// and > 0, `centre` not finite, `a[l]` or `b[l]` not finite, `b` of
    /// another length than `a`, or `harmonics` (a's length) above
    /// [`MAX_HARMONICS`].
    pub fn new(period: T, centre: T, a: &[T], b: &[T]) -> Result<Self, Error> {
        Error::require_positive("period", period)?;
        Error::require_finite("centre", centre)?;
        if a.len() > MAX_HARMONICS {
            return Err(Error::InvalidParameter {
                name: "harmonics",
                index: None,
                value: a.len() as f64,
                requirement: HARMONICS_REQUIREMENT,
            });
        }
        if b.len() != a.len() {
            return Err(Error::InvalidParameter {
                name: "b",
                index: None,
                value: b.len() as f64,
                requirement: "must have as many harmonics as a",
            });
        }
        let mut series = Self {
            period,
            centre,
            harmonics: a.len(),
            a: [T::zero(); MAX_HARMONICS],
            b: [T::zero(); MAX_HARMONICS],
        };
        for (name, given, stored) in [("a", a, &mut series.a), ("b", b, &mut series.b)] {
            for (l, (&v, slot)) in given.iter().zip(stored.iter_mut()).enumerate() {
                if !v.is_finite() {
                    return Err(Error::InvalidParameter {
                        name,
                        index: Some(l),
                        value: v.to_f64(),
                        requirement: "must be finite",
                    });
                }
                *slot = v;
            }
        }
        Ok(series)
    }

    /// The period, s.
    pub fn period(&self) -> T {
        self.period
    }

    /// The centre q0, rad.
    pub fn centre(&self) -> T {
        self.centre
    }

    /// The number of harmonics L.
    pub fn harmonics(&self) -> usize {
        self.harmonics
    }

    /// a_1 … a_L, rad/s.
    pub fn a(&self) -> &[T] {
        &self.a[..self.harmonics]
    }

    /// b_1 … b_L, rad/s.
    pub fn b(&self) -> &[T] {
        &self.b[..self.harmonics]
    }

    /// (q, q̇, q̈) at time `t`, the equations of the type's doc.
    ///
    /// Each harmonic's angle is formed as (l ω) t, the same products as
    /// `FourierTrajectory.at`, so the two agree to rounding in the sums.
    pub fn sample(&self, t: T) -> (T, T, T) {
        let omega = T::two_pi() / self.period;
        let (mut q, mut dq, mut ddq) = (self.centre, T::zero(), T::zero());
        for l in 0..self.harmonics {
            let w = omega * T::of((l + 1) as f64);
            let (s, c) = (w * t).sin_cos();
            let (a, b) = (self.a[l], self.b[l]);
            q += (a * s - b * c) / w;
            dq += a * c + b * s;
            ddq += w * (b * c - a * s);
        }
        (q, dq, ddq)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn series() -> FourierSeries<f64> {
        FourierSeries::new(2.5, 0.3, &[0.4, -0.2, 0.1, 0.05], &[-0.1, 0.3, -0.25, 0.02]).unwrap()
    }

    /// The same series written as a sum of shifted sines: harmonic l is
    /// r_l sin(l ω t − φ_l)/(l ω) with r_l = √(a² + b²), φ_l = atan2(b, a).
    fn as_sum_of_sines(s: &FourierSeries<f64>, t: f64) -> f64 {
        let omega = 2.0 * core::f64::consts::PI / s.period();
        let mut q = s.centre();
        for (l, (a, b)) in s.a().iter().zip(s.b()).enumerate() {
            let w = omega * (l + 1) as f64;
            q += a.hypot(*b) * (w * t - b.atan2(*a)).sin() / w;
        }
        q
    }

    #[test]
    fn position_is_the_sum_of_its_harmonics() {
        let s = series();
        for k in 0..500 {
            let t = 0.0137 * k as f64;
            let (q, _, _) = s.sample(t);
            assert!((q - as_sum_of_sines(&s, t)).abs() < 1e-14, "t = {t}");
        }
    }

    #[test]
    fn velocity_and_acceleration_are_the_derivatives() {
        // Central differences: error h²/6 |q'''| ≈ 1e-11 at h = 1e-5,
        // rounding ε |q| / h ≈ 1e-11; 1e-8 leaves room and still fails a
        // wrong sign or a missing factor l ω.
        let s = series();
        let h = 1e-5;
        for k in 0..200 {
            let t = 0.031 * k as f64;
            let (_, dq, ddq) = s.sample(t);
            let (qp, dqp, _) = s.sample(t + h);
            let (qm, dqm, _) = s.sample(t - h);
            assert!((dq - (qp - qm) / (2.0 * h)).abs() < 1e-8, "t = {t}");
            assert!((ddq - (dqp - dqm) / (2.0 * h)).abs() < 1e-8, "t = {t}");
        }
    }

    #[test]
    fn it_is_periodic() {
        let s = series();
        let (q0, dq0, ddq0) = s.sample(0.4);
        let (q1, dq1, ddq1) = s.sample(0.4 + 3.0 * s.period());
        assert!((q0 - q1).abs() < 1e-13);
        assert!((dq0 - dq1).abs() < 1e-13);
        assert!((ddq0 - ddq1).abs() < 1e-12);
    }

    #[test]
    fn one_harmonic_is_a_sine() {
        // a = A ω, b = 0: q = q0 + A sin(ω t), the Sine waveform's form.
        let (amplitude, period) = (0.7, 3.0);
        let omega = 2.0 * core::f64::consts::PI / period;
        let s = FourierSeries::new(period, 0.1, &[amplitude * omega], &[0.0]).unwrap();
        for k in 0..100 {
            let t = 0.05 * k as f64;
            let (q, dq, ddq) = s.sample(t);
            let (sn, cs) = (omega * t).sin_cos();
            assert!((q - (0.1 + amplitude * sn)).abs() < 1e-15);
            assert!((dq - amplitude * omega * cs).abs() < 1e-14);
            assert!((ddq + amplitude * omega * omega * sn).abs() < 1e-13);
        }
    }

    #[test]
    fn no_harmonics_is_the_centre() {
        let s = FourierSeries::<f64>::new(1.0, -0.4, &[], &[]).unwrap();
        assert_eq!(s.sample(0.3), (-0.4, 0.0, 0.0));
    }

    #[test]
    fn bad_parameters_are_named() {
        let name = |r: Result<FourierSeries<f64>, Error>| r.unwrap_err().argument();
        let ok = [0.1, 0.2];
        assert_eq!(name(FourierSeries::new(0.0, 0.0, &ok, &ok)), Some("period"));
        assert_eq!(
            name(FourierSeries::new(f64::NAN, 0.0, &ok, &ok)),
            Some("period")
        );
        assert_eq!(
            name(FourierSeries::new(1.0, f64::INFINITY, &ok, &ok)),
            Some("centre")
        );
        assert_eq!(
            name(FourierSeries::new(1.0, 0.0, &[0.1, f64::NAN], &ok)),
            Some("a")
        );
        assert_eq!(
            name(FourierSeries::new(1.0, 0.0, &ok, &[f64::INFINITY, 0.0])),
            Some("b")
        );
        assert_eq!(name(FourierSeries::new(1.0, 0.0, &ok, &[0.1])), Some("b"));
        let nine = [0.0; MAX_HARMONICS + 1];
        assert_eq!(
            name(FourierSeries::new(1.0, 0.0, &nine, &nine)),
            Some("harmonics")
        );
        assert!(FourierSeries::new(1.0, 0.0, &nine[1..], &nine[1..]).is_ok());
        let err = FourierSeries::new(1.0, 0.0, &[0.1, f64::NAN], &ok).unwrap_err();
        assert_eq!(err.joint(), Some(1)); // the harmonic's index, as in "a[1] = NaN"
    }

    #[test]
    fn the_harmonics_requirement_names_the_maximum() {
        // Change both together: the message is a &'static str literal.
        assert_eq!(MAX_HARMONICS, 8);
        assert!(HARMONICS_REQUIREMENT.ends_with("= 8"));
    }

    #[test]
    fn equal_series_compare_equal() {
        assert_eq!(series(), series());
        let other = FourierSeries::new(2.5, 0.3, &[0.4, -0.2, 0.1], &[-0.1, 0.3, -0.25]).unwrap();
        assert_ne!(series(), other);
    }
}

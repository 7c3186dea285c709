//! How fast the error dynamics ė = −L(q) e, L = Y M(q)⁻¹, can be, and the
//! largest sample time each method keeps them stable at: free functions, so
//! no observer is built just to ask.

use nalgebra::Complex;

use crate::Scalar;
use crate::error::Error;
use crate::model::Arm;
use crate::numerics::matrix_exp::spectral_radius;
use crate::numerics::symmetric_eigen::symmetric_extremes;
use crate::observer::{Gain, Method};

/// What a gain does to an arm's error dynamics, over its configurations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StabilityLimit<T> {
    /// The largest sample time at which the method keeps every mode of
    /// ė = −L e decaying; `None` for the methods stable at every h.
    pub max_sample_time: Option<T>,
    /// The largest |λ(L(q))|, 1/s (for an arm that cannot be swept, an upper
    /// bound from [`Arm::inertia_bounds`]).
    pub max_eigenvalue: T,
}

/// The stability limit of `method` with gain `gain` on `arm`.
///
/// For an arm that offers an exact sweep of its inertia's range
/// ([`Arm::sweep_inertia_range`]) the exact spectra of L at the swept
/// configurations decide. Otherwise the inertia bounds do: every eigenvalue
/// λ of L = Y M⁻¹ is (wᴴ Y w)/(wᴴ M w) for some w, so it lies in the numerical
/// range of Y divided by some μ ∈ [λmin(M), λmax(M)], which is inside the
/// rectangle Re λ ∈ [λmin(H)/μmax, λmax(H)/μmin], |Im λ| ≤ ‖S‖/μmin with
/// H = (Y + Yᵀ)/2 and S = (Y − Yᵀ)/2. For a symmetric Y that is an interval
/// of the real axis and the limit is exact for the worst arm the bounds
/// allow; otherwise the rectangle's corners and 64 points along each edge
/// are checked.
///
/// # Errors
/// [`Error::SingularInertia`] if the arm's inertia cannot be inverted at a
/// swept configuration; [`Error::InvalidParameter`] naming `"gain"` if the
/// eigenvalues are beyond the range of the arithmetic.
pub fn stability_limit<T: Scalar, A: Arm<T, N>, const N: usize>(
    arm: &A,
    gain: &Gain<T, N>,
    method: Method,
) -> Result<StabilityLimit<T>, Error> {
    let mut h_max: Option<T> = None;
    let mut lambda_max = T::zero();
    let mut singular = false;
    let swept = arm.sweep_inertia_range(&mut |theta| {
        let Some((_, j_inv)) = arm.inertia_and_inverse(theta) else {
            singular = true;
            return;
        };
        let l = gain.matrix() * j_inv;
        let rho = spectral_radius(&l);
        if !(rho <= lambda_max) {
            lambda_max = rho;
        }
        if let Some(limit) = method.stable_step_limit_for(&l) {
            h_max = Some(match h_max {
                Some(h) if h <= limit => h,
                _ => limit,
            });
        }
    });
    if singular {
        return Err(Error::SingularInertia);
    }
    let limit = if swept {
        StabilityLimit {
            max_sample_time: h_max,
            max_eigenvalue: lambda_max,
        }
    } else {
        from_bounds(arm, gain, method)
    };
    if !limit.max_eigenvalue.is_finite() {
        // |λ(L)| beyond the range of the arithmetic.
        return Err(gain.too_large());
    }
    Ok(limit)
}

/// The limit from the inertia bounds alone; see [`stability_limit`].
fn from_bounds<T: Scalar, A: Arm<T, N>, const N: usize>(
    arm: &A,
    gain: &Gain<T, N>,
    method: Method,
) -> StabilityLimit<T> {
    let bounds = arm.inertia_bounds();
    let y = gain.matrix();
    let half = T::of(0.5);
    let h = (y + y.transpose()) * half;
    let s = (y - y.transpose()) * half;
    let (h_min, h_max) = symmetric_extremes(&h);
    // ‖S‖₂² is the largest eigenvalue of SᵀS.
    let (_, s2) = symmetric_extremes(&(s.transpose() * s));
    let skew = s2.max(T::zero()).sqrt();
    let re_lo = h_min / bounds.upper;
    let re_hi = h_max / bounds.lower;
    let im = skew / bounds.lower;
    let max_eigenvalue = re_hi.hypot(im);
    if method.is_unconditionally_stable() {
        return StabilityLimit {
            max_sample_time: None,
            max_eigenvalue,
        };
    }
    let mut worst: Option<T> = None;
    let mut consider = |lambda: Complex<T>| {
        if let Some(limit) = method.stable_step_limit(lambda) {
            worst = Some(match worst {
                Some(w) if w <= limit => w,
                _ => limit,
            });
        }
    };
    if im == T::zero() {
        // A real interval: the mode at its far end is the first to grow.
        consider(Complex::new(re_hi, T::zero()));
    } else {
        const EDGE: usize = 64;
        for k in 0..=EDGE {
            let f = T::of(k as f64 / EDGE as f64);
            let re = re_lo + (re_hi - re_lo) * f;
            let i = -im + (im + im) * f;
            for z in [
                Complex::new(re, im),
                Complex::new(re, -im),
                Complex::new(re_lo, i),
                Complex::new(re_hi, i),
            ] {
                consider(z);
            }
        }
    }
    StabilityLimit {
        max_sample_time: worst,
        max_eigenvalue,
    }
}

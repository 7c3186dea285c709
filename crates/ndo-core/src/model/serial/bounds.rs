//! Sampled bounds on the spectrum of M(q), and the check that M(q) is
//! positive definite, at construction.

use nalgebra::SVector;

use super::{JointKind, JointLimits, SerialArm};
use crate::Scalar;
use crate::error::Error;
use crate::model::{Arm, InertiaBounds};
use crate::numerics::cholesky::{cholesky_or_failing_pivot, inverse_from_cholesky};
use crate::numerics::halton::{nth_prime, radical_inverse};
use crate::numerics::pade::norm1;
use crate::numerics::symmetric_eigen::symmetric_extremes;

/// How many points of the Halton sequence are sampled.
const HALTON_POINTS: u64 = 512;
/// The box's 2ᴺ corners are sampled too up to this many joints.
const CORNERS_UP_TO: usize = 8;
/// The safety factors applied to the sampled extremes.
const LOWER_FACTOR: f64 = 0.8;
const UPPER_FACTOR: f64 = 1.25;

/// Bounds on λmin and λmax of M(q) over the joints' position limits,
/// estimated from a fixed, deterministic sample of configurations and
/// widened by safety factors:
///
/// ```text
/// lower = 0.8 · min λmin(M(q)),   upper = 1.25 · max λmax(M(q)),   q in the sample
/// ```
///
/// **Sampled, not rigorous**: M is smooth in q and the sample is dense, so
/// the true extremes are normally well inside the factors, but nothing
/// proves it. The sample is the box of the limits (below), its centre (q
/// clamped to 0), its 2ᴺ corners when N ≤ 8, and the first 512 points of
/// the Halton sequence over it (bases 2, 3, 5, …, one prime per joint).
///
/// Each joint's sampled range is its limits, except that a revolute joint
/// whose limits are infinite or more than 2π apart is sampled over [−π, π]
/// (M is 2π-periodic in it), and a prismatic joint with an infinite limit
/// is sampled at the single value 0 clamped into its limits (M grows
/// without bound along an unlimited prismatic joint in general, so no
/// bound covers its travel).
///
/// Every sampled M(q), and M(0), must pass a Cholesky factorization in
/// which each joint's pivot exceeds 64 N ε times its diagonal entry;
/// the first that does not names its joint.
///
/// The same sample gives the bound on ‖M(q)⁻¹‖₁ of
/// [`Arm::inverse_inertia_norm_bound`]: 1.25 times the largest sampled.
pub(super) fn sampled_inertia_bounds<T: Scalar, const N: usize>(
    arm: &SerialArm<T, N>,
) -> Result<(InertiaBounds<T>, T), Error> {
    let tolerance = T::of(64.0 * N as f64) * T::default_epsilon();
    let mut lowest = T::one() / T::zero();
    let mut highest = T::zero();
    let mut inverse_norm = T::zero();
    let mut visit = |q: &SVector<T, N>, counts: bool| -> Result<(), Error> {
        let m = arm.inertia(q);
        if let Some(bad) = m.iter().find(|x| !x.is_finite()) {
            return Err(Error::NotPositiveDefinite {
                condition: "M(q) is finite at every sampled configuration (the parameters are \
                            too large for the arithmetic)",
                margin: bad.to_f64(),
            });
        }
        let l = match cholesky_or_failing_pivot(&m, tolerance) {
            Ok(l) => l,
            Err((joint, pivot)) => {
                return Err(Error::InvalidParameter {
                    name: "joint",
                    index: Some(joint),
                    value: pivot.to_f64(),
                    requirement: "must move some mass or inertia that the joints before it do not, \
                              or have armature: M(q) is singular (value: its Cholesky pivot)",
                });
            }
        };
        if counts {
            let (lo, hi) = symmetric_extremes(&m);
            lowest = lowest.min(lo);
            highest = highest.max(hi);
            inverse_norm = inverse_norm.max(norm1(&inverse_from_cholesky(&l)));
        }
        Ok(())
    };
    visit(&SVector::zeros(), false)?;
    for_each_sampled_configuration(arm, |q| visit(q, true))?;
    if !(lowest > T::zero() && highest.is_finite()) {
        // Cholesky passed, so only a matrix within rounding of singular
        // gets here.
        return Err(Error::NotPositiveDefinite {
            condition: "λmin(M(q)) > 0 at every sampled configuration",
            margin: lowest.to_f64(),
        });
    }
    let bounds = InertiaBounds {
        lower: lowest * T::of(LOWER_FACTOR),
        upper: highest * T::of(UPPER_FACTOR),
    };
    Ok((bounds, inverse_norm * T::of(UPPER_FACTOR)))
}

/// Visits the sample of configurations described at
/// [`sampled_inertia_bounds`]: the centre of the box (q clamped to 0), its
/// 2ᴺ corners when N ≤ 8, and the first 512 Halton points over it. The
/// region certificate samples the same configurations.
pub(crate) fn for_each_sampled_configuration<T: Scalar, const N: usize>(
    arm: &SerialArm<T, N>,
    mut visit: impl FnMut(&SVector<T, N>) -> Result<(), Error>,
) -> Result<(), Error> {
    let ranges: [(T, T); N] =
        core::array::from_fn(|i| sample_range(arm.joints()[i].kind, &arm.limits()[i]));
    visit(&SVector::from_fn(|i, _| {
        clamp_zero(ranges[i].0, ranges[i].1)
    }))?;
    if N <= CORNERS_UP_TO {
        for mask in 0..(1usize << N) {
            let q = SVector::from_fn(|i, _| {
                let (start, end) = ranges[i];
                if (mask >> i) & 1 == 1 { end } else { start }
            });
            visit(&q)?;
        }
    }
    let bases: [u64; N] = core::array::from_fn(nth_prime);
    for k in 1..=HALTON_POINTS {
        let q = SVector::from_fn(|i, _| {
            let (start, end) = ranges[i];
            start + (end - start) * T::of(radical_inverse(k, bases[i]))
        });
        visit(&q)?;
    }
    Ok(())
}

/// The interval a joint is sampled over; see [`sampled_inertia_bounds`].
fn sample_range<T: Scalar>(kind: JointKind, limits: &JointLimits<T>) -> (T, T) {
    let (lo, hi) = (limits.lower, limits.upper);
    let finite = lo.is_finite() && hi.is_finite();
    match kind {
        JointKind::Revolute => {
            if finite && hi - lo <= T::two_pi() {
                (lo, hi)
            } else {
                (-T::pi(), T::pi())
            }
        }
        JointKind::Prismatic => {
            if finite {
                (lo, hi)
            } else {
                let z = clamp_zero(lo, hi);
                (z, z)
            }
        }
    }
}

/// 0 clamped into [lo, hi].
fn clamp_zero<T: Scalar>(lo: T, hi: T) -> T {
    T::zero().max(lo).min(hi)
}

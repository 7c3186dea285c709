//! (exp(A) − I) v for an N×N matrix A and a vector v without forming exp(A):
//! the step of the exact discretizations needs nothing more (docs/theory.md
//! §5). Where a bound on ‖A‖₁ is known in advance the work is planned once,
//! so that every step costs the same.

use nalgebra::{SMatrix, SVector};

use crate::Scalar;
use crate::numerics::pade::{expm_minus_identity_pade, norm1, squarings_for};

/// Matrix–vector products above which the Padé form (six matrix products
/// and an inverse, about 8N matrix–vector products' worth) is cheaper.
fn pade_cost(n: usize) -> u32 {
    8 * n as u32
}

/// The longest Taylor series and the most substeps a plan may use.
const MAX_DEGREE: u32 = 40;
const MAX_SUBSTEPS: u32 = 16;

/// 1/k for k = 0…MAX_DEGREE (k = 0 unused), so that a step divides by nothing.
const RECIPROCALS: [f64; MAX_DEGREE as usize + 1] = {
    let mut r = [0.0; MAX_DEGREE as usize + 1];
    let mut k = 1;
    while k <= MAX_DEGREE as usize {
        r[k] = 1.0 / k as f64;
        k += 1;
    }
    r
};

/// How (exp(A) − I) v is computed for every A with ‖A‖₁ ≤ `norm`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum ExpPlan<T> {
    /// exp(A) by Padé [13/13] with at least this many squarings, then
    /// applied to v.
    Pade { squarings: u32 },
    /// exp(A/s) applied s times, each by its Taylor series to degree m,
    /// accurate to the unit roundoff for ‖A‖₁ ≤ `norm`.
    Taylor { substeps: u32, degree: u32, norm: T },
}

impl<T: Scalar> ExpPlan<T> {
    /// The cheapest plan accurate to the unit roundoff for every ‖A‖₁ ≤
    /// `norm`: the substeps s and degree m with the fewest products s·m
    /// such that the series' remainder x^(m+1)/(m+1)! · e^x, x = norm/s, is
    /// below ε; Padé when that costs more than the Padé form (or `norm` is
    /// not finite).
    pub(crate) fn for_norm<const N: usize>(norm: T) -> Self {
        if !norm.is_finite() {
            return ExpPlan::Pade { squarings: 0 };
        }
        let eps = T::default_epsilon();
        let mut best: Option<(u32, u32, u32)> = None;
        for s in 1..=MAX_SUBSTEPS {
            let x = norm / T::of(f64::from(s));
            let growth = x.exp();
            let mut term = T::one(); // x^k / k!
            for m in 1..=MAX_DEGREE {
                term = term * x / T::of(f64::from(m));
                // The remainder after degree m is below x^(m+1)/(m+1)! · e^x.
                let remainder = term * x / T::of(f64::from(m + 1)) * growth;
                if remainder <= eps {
                    let cost = s * m;
                    if best.is_none_or(|(c, ..)| cost < c) {
                        best = Some((cost, s, m));
                    }
                    break;
                }
            }
        }
        match best {
            Some((cost, substeps, degree)) if cost < pade_cost(N) => ExpPlan::Taylor {
                substeps,
                degree,
                norm,
            },
            _ => ExpPlan::Pade {
                squarings: squarings_for(norm).unwrap_or(0),
            },
        }
    }
}

/// (exp(A) − I) v by `plan`. A Taylor plan checks ‖A‖₁ against the norm it
/// was made for and falls back to Padé for a matrix beyond it, so a loose
/// bound can cost time but never accuracy.
#[inline]
pub(crate) fn exp_minus_identity_times<T: Scalar, const N: usize>(
    a: &SMatrix<T, N, N>,
    v: &SVector<T, N>,
    plan: ExpPlan<T>,
) -> SVector<T, N> {
    match plan {
        ExpPlan::Pade { squarings } => expm_minus_identity_pade(a, squarings) * v,
        ExpPlan::Taylor {
            substeps,
            degree,
            norm,
        } => {
            if !(norm1(a) <= norm) {
                return expm_minus_identity_pade(a, 0) * v;
            }
            taylor_increment(a, v, substeps, degree)
        }
    }
}

/// Σ_j (exp(A/s) − I) y_j with y_{j+1} = y_j + (exp(A/s) − I) y_j and
/// y_0 = v: the increment after s substeps, each summed without subtracting
/// v, by Horner's rule on the series (exp(X) − I) y = X (y + X/2 (y + X/3
/// (… (y + X/m y)))).
fn taylor_increment<T: Scalar, const N: usize>(
    a: &SMatrix<T, N, N>,
    v: &SVector<T, N>,
    substeps: u32,
    degree: u32,
) -> SVector<T, N> {
    let x = a * (T::one() / T::of(f64::from(substeps)));
    let mut y = *v;
    let mut total = SVector::<T, N>::zeros();
    for _ in 0..substeps {
        let mut w = y;
        for &inverse in RECIPROCALS.iter().take(degree as usize + 1).skip(2).rev() {
            w = y + (x * w) * T::of(inverse);
        }
        let increment = x * w;
        total += increment;
        y += increment;
    }
    total
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numerics::pade::expm_pade;
    use nalgebra::{SMatrix, SVector};

    /// A deterministic matrix with entries in [−1, 1].
    fn matrix<const N: usize>(seed: usize) -> SMatrix<f64, N, N> {
        SMatrix::from_fn(|i, j| {
            ((seed * 31 + i * 7 + j * 13) as f64 * 0.618_034).fract() * 2.0 - 1.0
        })
    }

    #[test]
    fn a_taylor_plan_matches_the_pade_exponential_up_to_its_norm() {
        for norm in [1e-3, 0.1, 1.0, 1.6, 4.0] {
            let plan = ExpPlan::<f64>::for_norm::<7>(norm);
            for seed in 0..20 {
                let m = matrix::<7>(seed);
                let a = m * (norm / norm1(&m));
                let v = SVector::<f64, 7>::from_fn(|i, _| 1.0 - i as f64 * 0.3);
                let ours = exp_minus_identity_times(&a, &v, plan);
                // exp(A) − I by Padé in its precise form: the reference for small A too.
                let reference = expm_minus_identity_pade(&a, 0) * v;
                let error = (ours - reference).amax() / reference.amax();
                assert!(error <= 1e-14, "‖A‖₁ = {norm}: {error:e}");
            }
        }
    }

    #[test]
    fn the_plan_is_the_cheapest_and_falls_back_to_pade() {
        match ExpPlan::<f64>::for_norm::<7>(1.6) {
            ExpPlan::Taylor {
                substeps, degree, ..
            } => assert!(substeps == 1 && degree <= 24, "{substeps} {degree}"),
            other => panic!("{other:?}"),
        }
        assert!(matches!(
            ExpPlan::<f64>::for_norm::<7>(50.0),
            ExpPlan::Pade { .. }
        ));
        assert!(matches!(
            ExpPlan::<f64>::for_norm::<7>(f64::INFINITY),
            ExpPlan::Pade { squarings: 0 }
        ));
        // A matrix beyond the planned norm is still exact (through Padé).
        let plan = ExpPlan::<f64>::for_norm::<3>(0.1);
        let a = matrix::<3>(3) * 3.0;
        let v = SVector::<f64, 3>::repeat(1.0);
        let reference = (expm_pade(&a, 0) - SMatrix::identity()) * v;
        assert!(
            (exp_minus_identity_times(&a, &v, plan) - reference).amax() < 1e-13 * reference.amax()
        );
    }
}

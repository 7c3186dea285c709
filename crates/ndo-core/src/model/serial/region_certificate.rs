//! The stability certificate of Chen's observer on a serial arm over a region
//! of states: the joint limits × a velocity box (docs/theory.md §10).

use nalgebra::{SMatrix, SVector};

use super::SerialArm;
use super::bounds::for_each_sampled_configuration;
use crate::Scalar;
use crate::error::{Error, require_each, require_non_negative};
use crate::model::Arm;
use crate::numerics::symmetric_eigen::symmetric_extremes;
use crate::observer::Gain;

/// A quantity over the region twice: a rigorous bound, and the worst value
/// over a deterministic sample. For a supremum the bound is ≥ the truth ≥
/// the sampled value; for an infimum (a rate, a margin) the bound is ≤ the
/// truth ≤ the sampled value. The truth lies between the two.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounded<T> {
    /// Guaranteed: holds at every state of the region.
    pub bound: T,
    /// The worst value the sample saw (the configurations of
    /// [`Arm::inertia_bounds`], each at every vertex of the velocity box).
    pub sampled: T,
}

/// The certificate of Chen's observer with gain Y on a serial arm while the
/// joints stay within their position limits and |q̇_i| ≤ q̇max_i.
///
/// With W = Y⁻¹ and V = eᵀ Wᵀ M W e, the error e = d − d̂ obeys (for a
/// constant disturbance)
///
/// ```text
/// V̇ = −eᵀ Q e,   Q(q, q̇) = W + Wᵀ − Wᵀ Ṁ(q, q̇) W
/// ```
///
/// so V decays wherever Q ≻ 0, at the rate V̇ ≤ −(λmin(Q) / λmax(Wᵀ M W)) V.
/// Ṁ is linear in q̇, so for each q the smallest λmin(Q) over the velocity
/// box is at one of its 2ᴺ vertices. Over q there is no such shortcut: the
/// rigorous side uses the geometric bounds of [`SerialArm::inertia_bound`]
/// and [`SerialArm::inertia_rate_bound`], the sampled side the
/// configurations [`Arm::inertia_bounds`] samples.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RegionCertificate<T> {
    /// sup λmax(M(q)) over the limits.
    pub inertia_max: Bounded<T>,
    /// sup |λ(Ṁ(q, q̇))| over the region.
    pub inertia_rate_max: Bounded<T>,
    /// inf λmin(Q(q, q̇)) over the region: the certificate holds where it
    /// is > 0.
    pub margin: Bounded<T>,
    /// The guaranteed decay rate of V, 1/s: inf λmin(Q) / sup λmax(Wᵀ M W)
    /// (negative when the margin is).
    pub rate: Bounded<T>,
}

impl<T: Scalar> RegionCertificate<T> {
    /// Whether V is proven to decay at every state of the region.
    pub fn holds(&self) -> bool {
        self.margin.bound > T::zero()
    }

    /// Whether V decays at every sampled state (necessary, not sufficient).
    pub fn holds_sampled(&self) -> bool {
        self.margin.sampled > T::zero()
    }
}

impl<T: Scalar, const N: usize> SerialArm<T, N> {
    /// The certificate of Chen's observer with `gain` over the position
    /// limits × |q̇_i| ≤ `dq_max[i]`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `"dtheta_max"` and the joint for a
    /// speed that is negative or not finite.
    pub fn region_certificate(
        &self,
        gain: &Gain<T, N>,
        dq_max: &SVector<T, N>,
    ) -> Result<RegionCertificate<T>, Error> {
        let sampled = self.sample_region(Some(gain), dq_max)?;
        let w = *gain.inverse();
        let (sym_low, _) = symmetric_extremes(&(w + w.transpose()));
        let w_norm2 = symmetric_extremes(&(w.transpose() * w)).1;
        let inertia = self.inertia_bound();
        let rate_bound = self.inertia_rate_bound(dq_max);
        // xᵀ Wᵀ Ṁ W x ≤ sup|λ(Ṁ)| |W x|² ≤ sup|λ(Ṁ)| ‖W‖² |x|².
        let margin = sym_low - rate_bound * w_norm2;
        Ok(RegionCertificate {
            inertia_max: Bounded {
                bound: inertia,
                sampled: sampled.inertia_max,
            },
            inertia_rate_max: Bounded {
                bound: rate_bound,
                sampled: sampled.inertia_rate_max,
            },
            margin: Bounded {
                bound: margin,
                sampled: sampled.margin,
            },
            rate: Bounded {
                bound: margin / (w_norm2 * inertia),
                sampled: sampled.margin / sampled.weighted_inertia_max,
            },
        })
    }

    /// The gain c of Y = c·I that gives V the decay rate `rate` (1/s) over
    /// the region: with Y = c I, Q = (2c I − Ṁ)/c² and V = eᵀ M e / c², so
    /// the rate is (2c − sup λmax(Ṁ)) / sup λmax(M) and
    ///
    /// ```text
    /// c = (rate · sup λmax(M) + sup λmax(Ṁ)) / 2
    /// ```
    ///
    /// `bound` is the c the rigorous bounds ask for, `sampled` the one the
    /// sampled extremes ask for (the c that is needed lies between them).
    /// `rate` = 0 gives the smallest c for which V decays at all.
    ///
    /// # Errors
    /// As [`Self::region_certificate`], and [`Error::InvalidParameter`]
    /// naming `"rate"` for a rate that is negative or not finite.
    pub fn scalar_gain_for_rate(
        &self,
        rate: T,
        dq_max: &SVector<T, N>,
    ) -> Result<Bounded<T>, Error> {
        require_non_negative("rate", rate)?;
        let sampled = self.sample_region(None, dq_max)?;
        let half = T::of(0.5);
        Ok(Bounded {
            bound: (rate * self.inertia_bound() + self.inertia_rate_bound(dq_max)) * half,
            sampled: (rate * sampled.inertia_max + sampled.inertia_rate_max) * half,
        })
    }

    /// The sampled side of the certificate; without a gain, only the
    /// extremes of M and Ṁ (the margin stays +∞).
    fn sample_region(
        &self,
        gain: Option<&Gain<T, N>>,
        dq_max: &SVector<T, N>,
    ) -> Result<Sampled<T>, Error> {
        require_each("dtheta_max", dq_max, require_non_negative)?;
        // W = Y⁻¹ and W + Wᵀ, once.
        let weights = gain.map(|g| (*g.inverse(), g.inverse() + g.inverse().transpose()));
        let mut out = Sampled {
            inertia_max: T::zero(),
            weighted_inertia_max: T::zero(),
            inertia_rate_max: T::zero(),
            margin: T::one() / T::zero(),
        };
        for_each_sampled_configuration(self, |q| {
            let m = self.inertia(q);
            out.inertia_max = out.inertia_max.max(symmetric_extremes(&m).1);
            if let Some((w, _)) = &weights {
                out.weighted_inertia_max = out
                    .weighted_inertia_max
                    .max(symmetric_extremes(&(w.transpose() * m * w)).1);
            }
            // ∂M/∂q_i q̇max_i, so that Ṁ at a vertex is a signed sum of them.
            let parts: [SMatrix<T, N, N>; N] = core::array::from_fn(|i| {
                let mut e = SVector::<T, N>::zeros();
                e[i] = dq_max[i];
                self.inertia_rate(q, &e)
            });
            // Vertices s and −s give Ṁ and −Ṁ: half of them, both signs.
            for mask in 0..(1usize << N.saturating_sub(1)) {
                let mut mdot = parts[0];
                for (i, part) in parts.iter().enumerate().skip(1) {
                    if (mask >> (i - 1)) & 1 == 1 {
                        mdot -= part;
                    } else {
                        mdot += part;
                    }
                }
                let (lo, hi) = symmetric_extremes(&mdot);
                out.inertia_rate_max = out.inertia_rate_max.max(hi.max(-lo));
                if let Some((w, sym)) = &weights {
                    for signed in [mdot, -mdot] {
                        let q_matrix = sym - w.transpose() * signed * w;
                        out.margin = out.margin.min(symmetric_extremes(&q_matrix).0);
                    }
                }
            }
            Ok(())
        })?;
        Ok(out)
    }
}

/// The extremes the sample saw.
struct Sampled<T> {
    inertia_max: T,
    weighted_inertia_max: T,
    /// max |λ(Ṁ)| over the vertices, which (both signs being vertices) is
    /// also max λmax(Ṁ).
    inertia_rate_max: T,
    margin: T,
}

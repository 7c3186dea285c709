//! The momentum observer: the member of Chen's family with p = c M(q) q̇,
//! De Luca's generalized-momentum residual, discretized exactly for a
//! disturbance held over each sample.

use nalgebra::SVector;

use crate::Scalar;
use crate::error::{
    Error, check_ceiling, check_input, check_sample_time, require_each, require_positive,
};
use crate::model::Arm;
use crate::observer::design::held_sample_state;
use crate::observer::{Design, Observer, ObserverState, Sample, Update};

/// What the momentum observer keeps of a sample: the generalized momentum
/// P = M(q) q̇ and its drift β = g(q) − Cᵀ(q, q̇) q̇ (so Ṗ = τ + d − β).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MomentumSample<T: Scalar, const N: usize> {
    theta: SVector<T, N>,
    dtheta: SVector<T, N>,
    momentum: SVector<T, N>,
    drift: SVector<T, N>,
}

/// What the momentum observer carries between samples: the estimate d̂ and
/// the previous sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MomentumState<T: Scalar, const N: usize> {
    estimate: SVector<T, N>,
    last: Option<MomentumSample<T, N>>,
}

held_sample_state!(MomentumState);

/// The momentum observer (docs/theory.md §11). With p(q, q̇) = c M(q) q̇ in
/// Chen's construction (9)–(13), L = ∂p/∂q̇ · M⁻¹ = c I for every arm, and
///
/// ```text
/// ż = −c (z + p) + c (g − Cᵀ q̇ − τ),   d̂ = z + p,   so   ė = ḋ − c e
/// ```
///
/// (using Ṁ = C + Cᵀ): every error decays as e^(−ct) for a constant d, at
/// any c > 0 and any velocity, with no condition on the arm. This d̂ is
/// De Luca's generalized-momentum residual.
///
/// # Discretization
///
/// Integrating Ṗ = τ + d − β over a period h in which u and d are held and
/// β is taken by the trapezoid (its only approximation, O(h³) a sample):
///
/// ```text
/// D_k = (P_k − P_{k−1}) − h u_{k−1} + (h/2)(β_k + β_{k−1})      (= h d)
/// d̂_k = e^(−c h) d̂_{k−1} + (1 − e^(−c h)) D_k / h
/// ```
///
/// which is the exact solution of d̂̇ = c (d − d̂) over the period. It is
/// stable for every c·h (e^(−ch) < 1), needs no matrix exponential, and
/// uses the torque as held, so a torque step does not spike the estimate.
/// e^(−ch) and (1 − e^(−ch))/h for the nominal h are computed once.
///
/// The rate may differ per joint, c = (c_1 … c_N): p = diag(c) M(q) q̇ gives
/// L = diag(c) and ė_i = ḋ_i − c_i e_i, each joint at its own rate (the
/// update above, joint by joint). A heavy joint and a light one then need
/// not share one compromise between lag and noise (docs/observers.md).
#[derive(Debug, Clone)]
pub struct Momentum<T: Scalar, A: Arm<T, N>, const N: usize> {
    arm: A,
    rates: SVector<T, N>,
    fastest: T,
    h: T,
    nominal: MomentumPeriod<T, N>,
}

/// The constants of one period h, per joint: e^(−c h), (1 − e^(−c h))/h,
/// and h/2.
#[derive(Debug, Clone, Copy)]
struct MomentumPeriod<T: Scalar, const N: usize> {
    decay: SVector<T, N>,
    weight: SVector<T, N>,
    half_h: T,
}

impl<T: Scalar, const N: usize> MomentumPeriod<T, N> {
    fn new(rates: &SVector<T, N>, h: T) -> Self {
        let x = rates * -h;
        Self {
            decay: x.map(|x| x.exp()),
            // 1 − e^(−ch) without cancellation for small c·h.
            weight: x.map(|x| -x.exp_m1() / h),
            half_h: h * T::of(0.5),
        }
    }
}

impl<T: Scalar, A: Arm<T, N>, const N: usize> Momentum<T, A, N> {
    /// The momentum observer for `arm` with rate `c` (1/s) at nominal
    /// sample time `h` (s).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `"c"` for c not finite and > 0;
    /// [`Error::InvalidSampleTime`] for `h` not finite and > 0.
    pub fn new(arm: A, c: T, h: T) -> Result<Self, Error> {
        let c = require_positive("c", c)?;
        Self::per_joint(arm, SVector::repeat(c), h)
    }

    /// The momentum observer with rate `rates[i]` (1/s) on joint i.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `"c"` and the joint for a rate not
    /// finite and > 0; [`Error::InvalidSampleTime`] for `h` not finite and
    /// > 0.
    pub fn per_joint(arm: A, rates: SVector<T, N>, h: T) -> Result<Self, Error> {
        require_each("c", &rates, require_positive)?;
        let h = check_sample_time(h)?;
        let fastest = rates.iter().fold(T::zero(), |m, &c| m.max(c));
        Ok(Self {
            arm,
            rates,
            fastest,
            h,
            nominal: MomentumPeriod::new(&rates, h),
        })
    }

    /// The rates c_i, 1/s: joint i's error decays as e^(−c_i t).
    pub fn rates(&self) -> &SVector<T, N> {
        &self.rates
    }
}

impl<T: Scalar, A: Arm<T, N>, const N: usize> Design<T, N> for Momentum<T, A, N> {
    type Arm = A;
    type State = MomentumState<T, N>;

    fn arm(&self) -> &A {
        &self.arm
    }

    #[inline]
    fn sample_time(&self) -> T {
        self.h
    }

    fn fresh(&self, estimate: SVector<T, N>) -> MomentumState<T, N> {
        MomentumState {
            estimate,
            last: None,
        }
    }

    /// Every period is stable.
    #[inline]
    fn check_period(&self, _h: T) -> Result<(), Error> {
        Ok(())
    }

    #[inline(always)]
    fn update(
        &self,
        state: &MomentumState<T, N>,
        sample: &Sample<T, N>,
        h: T,
    ) -> Result<Update<MomentumState<T, N>, T>, Error> {
        let (momentum, drift) = self.arm.momentum_and_drift(&sample.theta, &sample.dtheta);
        check_ceiling("P", &momentum)?;
        check_ceiling("beta", &drift)?;
        let now = MomentumSample {
            theta: sample.theta,
            dtheta: sample.dtheta,
            momentum,
            drift,
        };
        let estimate = match state.last {
            None => state.estimate,
            Some(last) => {
                let other;
                let period = if h == self.h {
                    &self.nominal
                } else {
                    other = MomentumPeriod::new(&self.rates, h);
                    &other
                };
                let brought_in = (now.momentum - last.momentum) - sample.u * h
                    + (now.drift + last.drift) * period.half_h;
                state.estimate.component_mul(&period.decay)
                    + brought_in.component_mul(&period.weight)
            }
        };
        Ok(Update {
            state: MomentumState {
                estimate,
                last: Some(now),
            },
            lambda_h: self.fastest * h,
        })
    }

    fn max_error_eigenvalue(&self) -> T {
        self.fastest
    }
}

/// The momentum observer under the guard.
pub type MomentumObserver<T, A, const N: usize> = Observer<T, Momentum<T, A, N>, N>;

impl<T: Scalar, A: Arm<T, N>, const N: usize> Observer<T, Momentum<T, A, N>, N> {
    /// The momentum observer for `arm` at rate `c` (1/s) and nominal sample
    /// time `h` (s), starting from d̂ = 0; see [`Momentum::new`].
    ///
    /// # Errors
    /// As [`Momentum::new`].
    pub fn momentum(arm: A, c: T, h: T) -> Result<Self, Error> {
        Ok(Self::from_design(Momentum::new(arm, c, h)?))
    }

    /// The momentum observer with a rate per joint; see
    /// [`Momentum::per_joint`].
    ///
    /// # Errors
    /// As [`Momentum::per_joint`].
    pub fn momentum_per_joint(arm: A, rates: SVector<T, N>, h: T) -> Result<Self, Error> {
        Ok(Self::from_design(Momentum::per_joint(arm, rates, h)?))
    }

    /// A state from its parts, as [`ObserverState::estimate`],
    /// [`ObserverState::last_sample`] and [`ObserverState::input`] give
    /// them (for serialization); P and β at the last sample are recomputed.
    ///
    /// # Errors
    /// [`Error::NonFiniteInput`] or [`Error::Overflow`] for a value a step
    /// would have rejected.
    pub fn state_from_parts(
        &self,
        estimate: SVector<T, N>,
        last: Option<(SVector<T, N>, SVector<T, N>)>,
        input: Option<SVector<T, N>>,
    ) -> Result<ObserverState<MomentumState<T, N>, T, N>, Error> {
        check_input("estimate", &estimate)?;
        let last = match last {
            None => None,
            Some((theta, dtheta)) => {
                check_input("theta", &theta)?;
                check_input("dtheta", &dtheta)?;
                let (momentum, drift) = self.arm().momentum_and_drift(&theta, &dtheta);
                check_ceiling("P", &momentum)?;
                check_ceiling("beta", &drift)?;
                Some(MomentumSample {
                    theta,
                    dtheta,
                    momentum,
                    drift,
                })
            }
        };
        if let Some(u) = &input {
            check_input("input", u)?;
        }
        Ok(ObserverState::new(MomentumState { estimate, last }, input))
    }
}

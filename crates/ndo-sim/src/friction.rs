//! Joint friction models for the simulated plant (eqs. 30, 33, 34).
//!
//! Sign convention (docs/theory.md §1): every function here returns the
//! *disturbance* d that friction puts on the arm, which opposes motion, so
//! d < 0 when θ̇ > 0. The observer never sees these models; they only make
//! the plant that the observer must estimate.

use ndo_core::nalgebra::SVector;

use ndo_core::Error;
use ndo_core::Scalar;

/// Coulomb levels z of the paper's arm, N·m: link 1 (31), link 2 (32).
pub const PAPER_COULOMB: [f64; 2] = [0.0541, 0.0176];
/// Viscous coefficients k of the paper's arm, N·m·s/rad: link 1 (31), link 2 (32).
pub const PAPER_VISCOUS: [f64; 2] = [0.00676, 0.0088];
/// Width l of the revised model's rest region used in the paper's Fig. 2, rad/s.
pub const PAPER_REST_WIDTH: f64 = 0.001;

/// A friction model: the disturbance torque at joint velocity θ̇.
pub trait Friction<T: Scalar, const N: usize> {
    /// Friction disturbance d at velocity `dtheta`. `held` is the torque that
    /// friction must hold if the joint is at rest (the applied torque minus
    /// G for that joint); models without stiction ignore it.
    fn torque(&self, dtheta: &SVector<T, N>, held: &SVector<T, N>) -> SVector<T, N>;
}

/// sign(v) with sign(0) = 0, as (30) needs (`signum` gives ±1 at ±0).
#[inline(always)]
fn sign<T: Scalar>(v: T) -> T {
    if v > T::zero() {
        T::one()
    } else if v < T::zero() {
        -T::one()
    } else {
        T::zero()
    }
}

/// Coulomb plus viscous friction, F(θ̇) = z sign(θ̇) + k θ̇ (eq. 30), per joint;
/// the disturbance is d = −F.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoulombViscous<T: Scalar, const N: usize> {
    coulomb: SVector<T, N>,
    viscous: SVector<T, N>,
}

impl<T: Scalar, const N: usize> CoulombViscous<T, N> {
    /// Per-joint Coulomb levels `z` (N·m) and viscous coefficients `k`
    /// (N·m·s/rad).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the joint if a value is negative or
    /// not finite.
    pub fn new(z: SVector<T, N>, k: SVector<T, N>) -> Result<Self, Error> {
        Error::require_each("z", &z, Error::require_non_negative)?;
        Error::require_each("k", &k, Error::require_non_negative)?;
        Ok(Self {
            coulomb: z,
            viscous: k,
        })
    }

    /// Coulomb levels z, N·m.
    pub fn coulomb(&self) -> SVector<T, N> {
        self.coulomb
    }

    /// Viscous coefficients k, N·m·s/rad.
    pub fn viscous(&self) -> SVector<T, N> {
        self.viscous
    }

    /// The magnitude law F(θ̇) = z sign(θ̇) + k θ̇ (eq. 30), with sign(0) = 0.
    pub fn magnitude(&self, dtheta: &SVector<T, N>) -> SVector<T, N> {
        SVector::from_fn(|i, _| self.coulomb[i] * sign(dtheta[i]) + self.viscous[i] * dtheta[i])
    }
}

impl<T: Scalar> CoulombViscous<T, 2> {
    /// The paper's friction (31)–(32).
    pub fn paper() -> Self {
        Self {
            coulomb: SVector::from([T::of(PAPER_COULOMB[0]), T::of(PAPER_COULOMB[1])]),
            viscous: SVector::from([T::of(PAPER_VISCOUS[0]), T::of(PAPER_VISCOUS[1])]),
        }
    }
}

impl<T: Scalar, const N: usize> Friction<T, N> for CoulombViscous<T, N> {
    fn torque(&self, dtheta: &SVector<T, N>, _held: &SVector<T, N>) -> SVector<T, N> {
        -self.magnitude(dtheta)
    }
}

/// The paper's revised friction model (eqs. 33–34), per joint:
///
/// ```text
/// F_a = F + (T_a − F) exp(−(θ̇/l)²),   T_a = clip(τ, −z, z)
/// ```
///
/// with F from (30) and τ the torque friction must hold at rest. Within about
/// l of rest, friction cancels τ up to the Coulomb level (stiction); beyond a
/// few l it is (30). The disturbance is d = −F_a, and it is continuous in θ̇,
/// which is what lets a fixed-step RK4 integrate it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RevisedFriction<T: Scalar, const N: usize> {
    base: CoulombViscous<T, N>,
    rest_width: T,
    inv_rest_width: T,
}

impl<T: Scalar, const N: usize> RevisedFriction<T, N> {
    /// Per-joint `z` and `k` as [`CoulombViscous::new`], and the rest width
    /// `l` (rad/s).
    ///
    /// # Errors
    /// As [`CoulombViscous::new`], or [`Error::InvalidParameter`] for `l` not
    /// finite and > 0.
    pub fn new(z: SVector<T, N>, k: SVector<T, N>, l: T) -> Result<Self, Error> {
        let base = CoulombViscous::new(z, k)?;
        Self::from_base(base, l)
    }

    /// Adds the rest region of width `l` to a Coulomb–viscous model.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for `l` not finite and > 0.
    pub fn from_base(base: CoulombViscous<T, N>, l: T) -> Result<Self, Error> {
        let l = Error::require_positive("l", l)?;
        Ok(Self {
            base,
            rest_width: l,
            inv_rest_width: T::one() / l,
        })
    }

    /// The Coulomb–viscous part (30).
    pub fn base(&self) -> &CoulombViscous<T, N> {
        &self.base
    }

    /// The rest width l, rad/s.
    pub fn rest_width(&self) -> T {
        self.rest_width
    }

    /// The magnitude F_a (eq. 33) at velocity θ̇ with held torque τ.
    pub fn magnitude(&self, dtheta: &SVector<T, N>, held: &SVector<T, N>) -> SVector<T, N> {
        let f = self.base.magnitude(dtheta);
        SVector::from_fn(|i, _| {
            let z = self.base.coulomb[i];
            let t_a = held[i].clamp(-z, z); // (34)
            let r = dtheta[i] * self.inv_rest_width;
            f[i] + (t_a - f[i]) * (-(r * r)).exp()
        })
    }
}

impl<T: Scalar> RevisedFriction<T, 2> {
    /// The paper's simulation friction: (31)–(32) with l = 0.001 rad/s.
    pub fn paper() -> Self {
        Self {
            base: CoulombViscous::paper(),
            rest_width: T::of(PAPER_REST_WIDTH),
            inv_rest_width: T::one() / T::of(PAPER_REST_WIDTH),
        }
    }
}

impl<T: Scalar, const N: usize> Friction<T, N> for RevisedFriction<T, N> {
    fn torque(&self, dtheta: &SVector<T, N>, held: &SVector<T, N>) -> SVector<T, N> {
        -self.magnitude(dtheta, held)
    }
}

/// No friction at all.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Frictionless;

impl<T: Scalar, const N: usize> Friction<T, N> for Frictionless {
    fn torque(&self, _dtheta: &SVector<T, N>, _held: &SVector<T, N>) -> SVector<T, N> {
        SVector::zeros()
    }
}

/// Any of the crate's friction models, chosen at run time (for bindings and
/// configuration files).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FrictionModel<T: Scalar, const N: usize> {
    /// No friction.
    None,
    /// Coulomb plus viscous (30).
    CoulombViscous(CoulombViscous<T, N>),
    /// The revised model (33)–(34).
    Revised(RevisedFriction<T, N>),
}

impl<T: Scalar, const N: usize> Friction<T, N> for FrictionModel<T, N> {
    fn torque(&self, dtheta: &SVector<T, N>, held: &SVector<T, N>) -> SVector<T, N> {
        match self {
            FrictionModel::None => SVector::zeros(),
            FrictionModel::CoulombViscous(f) => f.torque(dtheta, held),
            FrictionModel::Revised(f) => f.torque(dtheta, held),
        }
    }
}

//! Joint limits, as URDF's `<limit>` gives them.

use crate::Scalar;
use crate::error::Error;

/// A joint's limits: position `lower` ≤ q ≤ `upper` (rad or m; ±∞ for none),
/// |q̇| ≤ `velocity` and |τ| ≤ `effort` (∞ for none).
///
/// The position limits decide the configurations over which the arm's
/// inertia bounds are sampled ([`SerialArm`](crate::SerialArm)). The velocity
/// and effort limits are kept for the user (to set an observer's plausibility
/// limits, for instance); the dynamics do not enforce them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits<T: Scalar> {
    /// Lowest position, rad or m; −∞ for none.
    pub lower: T,
    /// Highest position, rad or m; +∞ for none. `lower < upper`.
    pub upper: T,
    /// Largest speed, rad/s or m/s, > 0; ∞ for none.
    pub velocity: T,
    /// Largest torque or force, N·m or N, > 0; ∞ for none.
    pub effort: T,
}

impl<T: Scalar> Default for JointLimits<T> {
    fn default() -> Self {
        Self::unlimited()
    }
}

impl<T: Scalar> JointLimits<T> {
    /// No limits at all.
    pub fn unlimited() -> Self {
        let inf = T::one() / T::zero();
        Self {
            lower: -inf,
            upper: inf,
            velocity: inf,
            effort: inf,
        }
    }

    /// All four limits.
    pub fn new(lower: T, upper: T, velocity: T, effort: T) -> Self {
        Self {
            lower,
            upper,
            velocity,
            effort,
        }
    }

    /// Position limits only; speed and effort unlimited.
    pub fn position(lower: T, upper: T) -> Self {
        Self {
            lower,
            upper,
            ..Self::unlimited()
        }
    }

    /// The limits if they are consistent, else an error naming the joint.
    pub(super) fn validated(&self, index: usize) -> Result<Self, Error> {
        let fail = |name, value: T, requirement| Error::InvalidParameter {
            name,
            index: Some(index),
            value: value.to_f64(),
            requirement,
        };
        if !(self.lower < T::one() / T::zero()) {
            return Err(fail("lower", self.lower, "must be < +inf and not NaN"));
        }
        if !(self.lower < self.upper) {
            return Err(fail("upper", self.upper, "must be > lower"));
        }
        if !(self.velocity > T::zero()) {
            return Err(fail(
                "velocity",
                self.velocity,
                "must be > 0 (inf for none)",
            ));
        }
        if !(self.effort > T::zero()) {
            return Err(fail("effort", self.effort, "must be > 0 (inf for none)"));
        }
        Ok(*self)
    }
}

//! The paper's stability and convergence certificate (eqs. 17, 23–29).

use nalgebra::{Matrix2, Vector2};

use crate::Scalar;
use crate::error::{Error, require_non_negative, require_positive};
use crate::two_link::TwoLinkArm;

/// What the Lyapunov analysis guarantees for the paper's observer
/// (Y = c `[[1, 0], [1, 1]]`) on a two-link arm whose second joint never exceeds
/// |θ̇2| ≤ θ̇2m, for a constant disturbance.
///
/// With V = eᵀ J̄(θ) e (23),
///
/// ```text
/// V̇ = −eᵀ M e,  M = [ 2c                   −c + x θ̇2 sin θ2 ]        (24)
///                   [ −c + x θ̇2 sin θ2     2c               ]
/// λmin(M) ≥ q1 = c − |x| θ̇2m                                        (27)
/// V(t) ≤ V(t0) exp(−(q1/q2)(t − t0)),  q2 = max_θ λmax(J̄(θ))         (29)
/// ‖e(t)‖ ≤ √(q2/q3) ‖e(t0)‖ exp(−q1 (t − t0) / (2 q2)),  q3 = min_θ λmin(J̄(θ))
/// ```
///
/// The guarantee holds iff c > |x| θ̇2m (17). It is sufficient, not
/// necessary: a smaller c is allowed, only not certified.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Certificate<T> {
    /// The gain c examined.
    pub c: T,
    /// The velocity bound θ̇2m it is certified for, rad/s.
    pub dtheta2_max: T,
    /// The least c that (17) admits, |x| θ̇2m (the bound is strict).
    pub c_min: T,
    /// q1 = c − |x| θ̇2m (27); negative when the bound fails.
    pub q1: T,
    /// q2, the largest eigenvalue of J̄(θ) over θ.
    pub q2: T,
    /// q3, the smallest eigenvalue of J̄(θ) over θ.
    pub q3: T,
    /// Whether c > |x| θ̇2m, i.e. the guarantee holds.
    pub holds: bool,
}

impl<T: Scalar> Certificate<T> {
    /// The certificate of gain `c` on `arm` for |θ̇2| ≤ `dtheta2_max`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for `c` not finite and > 0, or
    /// `dtheta2_max` negative or not finite.
    pub fn new(arm: &TwoLinkArm<T>, c: T, dtheta2_max: T) -> Result<Self, Error> {
        let c = require_positive("c", c)?;
        let w = require_non_negative("dtheta2_max", dtheta2_max)?;
        let c_min = arm.x().abs() * w;
        let (q3, q2) = arm.inertia_bar_spectrum_bounds();
        let q1 = c - c_min;
        Ok(Self {
            c,
            dtheta2_max: w,
            c_min,
            q1,
            q2,
            q3,
            holds: q1 > T::zero(),
        })
    }

    /// Guaranteed exponential decay rate of V, q1/q2 (29), 1/s; 0 when the
    /// guarantee does not hold.
    pub fn lyapunov_rate(&self) -> T {
        if self.holds {
            self.q1 / self.q2
        } else {
            T::zero()
        }
    }

    /// Guaranteed exponential decay rate of ‖e‖, q1/(2 q2), 1/s; 0 when the
    /// guarantee does not hold.
    pub fn error_rate(&self) -> T {
        self.lyapunov_rate() * T::of(0.5)
    }

    /// The transient factor √(q2/q3) in the bound on ‖e(t)‖.
    pub fn error_overshoot(&self) -> T {
        (self.q2 / self.q3).sqrt()
    }

    /// The bound on ‖e(t)‖ at time `t` after a start with ‖e(t0)‖ = `e0`;
    /// infinite when the guarantee does not hold.
    pub fn error_bound(&self, e0: T, t: T) -> T {
        if self.holds {
            self.error_overshoot() * e0 * (-self.error_rate() * t).exp()
        } else {
            T::one() / T::zero()
        }
    }
}

/// The gain c that guarantees V decays at least at `rate` (1/s) while
/// |θ̇2| ≤ `dtheta2_max`: (29) inverted, c = |x| θ̇2m + rate · q2.
/// (‖e‖ then decays at rate/2.)
///
/// # Errors
/// [`Error::InvalidParameter`] for `rate` not finite and > 0, or
/// `dtheta2_max` negative or not finite.
pub fn design_gain<T: Scalar>(arm: &TwoLinkArm<T>, dtheta2_max: T, rate: T) -> Result<T, Error> {
    let w = require_non_negative("dtheta2_max", dtheta2_max)?;
    let rate = require_positive("rate", rate)?;
    let (_, q2) = arm.inertia_bar_spectrum_bounds();
    let c = arm.x().abs() * w + rate * q2;
    require_positive("c", c)
}

/// The Lyapunov function V(e, θ) = eᵀ J̄(θ) e (23).
pub fn lyapunov<T: Scalar>(arm: &TwoLinkArm<T>, theta: &Vector2<T>, e: &Vector2<T>) -> T {
    (e.transpose() * arm.inertia_bar(theta) * e)[(0, 0)]
}

/// The matrix M(θ, θ̇) of (24), with V̇ = −eᵀ M e.
pub fn lyapunov_rate_matrix<T: Scalar>(
    arm: &TwoLinkArm<T>,
    c: T,
    theta: &Vector2<T>,
    dtheta: &Vector2<T>,
) -> Matrix2<T> {
    let two_c = c + c;
    let off = -c + arm.x() * dtheta[1] * theta[1].sin();
    Matrix2::new(two_c, off, off, two_c)
}

/// V̇(e, θ, θ̇) along the observer with Y = c `[[1, 0], [1, 1]]` and a constant
/// disturbance: −eᵀ M(θ, θ̇) e (24).
pub fn lyapunov_rate<T: Scalar>(
    arm: &TwoLinkArm<T>,
    c: T,
    theta: &Vector2<T>,
    dtheta: &Vector2<T>,
    e: &Vector2<T>,
) -> T {
    -(e.transpose() * lyapunov_rate_matrix(arm, c, theta, dtheta) * e)[(0, 0)]
}

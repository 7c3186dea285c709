//! The geometric Jacobian of a point fixed to any body, and the wrench at
//! that point whose static image is a given set of external joint torques
//! (docs/theory.md §17).
//!
//! Conventions, chosen once for both: a twist is [v; ω] (the point's linear
//! velocity first, then the body's angular velocity) and a wrench is
//! [f; m] (the force first, then the moment *about the point*), the order
//! of Siciliano et al. and of Pinocchio's `computeFrameJacobian`, so that
//! τ = Jᵀ F pairs v with f and ω with m.

use nalgebra::{SMatrix, SVector, Vector3};

use super::SerialArm;
use super::chain::Frame;
use super::joint::JointKind;
use crate::Scalar;
use crate::error::{Error, require_all_finite, require_non_negative, require_positive};
use crate::numerics::cholesky::{cholesky_or_failing_pivot, solve_with_cholesky};
use crate::numerics::symmetric_eigen::symmetric_extremes;

/// The axes a Jacobian's rows, or a wrench's components, are expressed in.
/// The point is the same either way; only the coordinates differ, by the
/// body's orientation R: J_body = diag(Rᵀ, Rᵀ) J_world.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Axes {
    /// The base frame's axes (Pinocchio's `LOCAL_WORLD_ALIGNED`).
    World,
    /// The body's own axes, turning with it (Pinocchio's `LOCAL`).
    Body,
}

/// The damping λ of [`SerialArm::wrench`]'s least-squares solve
/// F = (J Jᵀ + λ² I)⁻¹ J τ (Y. Nakamura and H. Hanafusa, "Inverse kinematic
/// solutions with singularity robustness for robot manipulator control",
/// ASME J. Dyn. Sys. Meas. Control 108, 1986).
///
/// λ has the units of J's singular values, which mix those of its columns:
/// metres for a revolute joint's linear rows, 1 for its angular rows and for
/// a prismatic joint's linear rows. For an arm of revolute joints of about
/// a metre, λ = 1e-3 changes F by about (λ/σ_min)² relative where σ_min ≫ λ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Damping<T: Scalar> {
    /// A constant λ ≥ 0; λ = 0 is the exact least-squares (or minimum-norm)
    /// solution, refused where J loses rank.
    Fixed(T),
    /// λ² = λ_max² (1 − (σ_min/ε)²) where J's smallest singular value
    /// σ_min is below the threshold ε > 0, and 0 above it: exact away from
    /// singularities, damped as much as `max` at one (the variable damping
    /// of Nakamura and Hanafusa, in the form of S. Chiaverini, "Singularity-
    /// robust task-priority redundancy resolution", IEEE Trans. Robot. Autom.
    /// 13(3), 1997). σ_min costs one symmetric eigenvalue problem per call.
    Adaptive {
        /// λ_max ≥ 0, the damping at a singularity.
        max: T,
        /// ε > 0, the σ_min below which damping starts.
        threshold: T,
    },
}

impl<T: Scalar, const N: usize> SerialArm<T, N> {
    /// The 6 × N geometric Jacobian of the point `point` fixed to body
    /// `body` (0-based; the point in that body's frame, m): rows 0..3 map q̇
    /// to the point's linear velocity v, rows 3..6 to the body's angular
    /// velocity ω, [v; ω] = J(q) q̇, in the base's or the body's axes
    /// ([`Axes`]). Column i is joint i's contribution (B. Siciliano et al.,
    /// *Robotics: Modelling, Planning and Control*, Springer 2009, eq. 3.30):
    ///
    /// ```text
    /// revolute:   J_i = [a_i × (p − p_i); a_i]      prismatic:   J_i = [a_i; 0]
    /// ```
    ///
    /// with a_i joint i's unit axis, p_i its point (body i's origin) and p
    /// the point, all in base coordinates; the columns of the joints after
    /// `body` are zero, as they do not move it. Allocates nothing.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `"body"` if body ≥ N (the value is
    /// the index), or `"point"` if the point is not finite.
    pub fn jacobian(
        &self,
        q: &SVector<T, N>,
        body: usize,
        point: &Vector3<T>,
        axes: Axes,
    ) -> Result<SMatrix<T, 6, N>, Error> {
        check_body::<N>(body)?;
        require_all_finite("point", None, point.iter().copied())?;
        Ok(self.jacobian_at(&self.frames(q), body, point, axes))
    }

    /// The external wrench F = [f; m] on the point `point` of body `body`
    /// (as [`SerialArm::jacobian`]) that explains the external joint torques
    /// `tau_ext` by statics (Siciliano et al. 2009, eq. 3.111), τ = Jᵀ F: f
    /// the force (N) at the point, m the moment (N·m) about the point, in
    /// the base's or the body's axes ([`Axes`]), by damped least squares
    ///
    /// ```text
    /// F = (J Jᵀ + λ² I₆)⁻¹ J τ = J (Jᵀ J + λ² I)⁻¹ τ
    /// ```
    ///
    /// Only joints 0 … body enter: a wrench on `body` cannot move the joints
    /// after it, so their torques are ignored. With k = body + 1 such joints,
    /// λ = 0 gives the exact F where J has rank min(k, 6): the one F for
    /// k = 6, the least-squares fit of the k > 6 equations, and for k < 6 the
    /// F of least |f|² + |m|² (a norm that mixes units: which wrench a short
    /// chain sees is not determined by its torques alone). The k × k form is
    /// solved for k ≤ 6, the 6 × 6 one for k > 6, each by Cholesky.
    ///
    /// # Errors
    /// As [`SerialArm::jacobian`]; [`Error::InvalidParameter`] naming
    /// `"damping"` for a λ or λ_max not finite and ≥ 0, or `"threshold"` for
    /// an ε not finite and > 0; and naming `"damping"` (the value is λ) if
    /// the system is not positive definite: λ = 0 where J loses rank (to
    /// rounding), or a q that is not finite.
    pub fn wrench(
        &self,
        q: &SVector<T, N>,
        tau_ext: &SVector<T, N>,
        body: usize,
        point: &Vector3<T>,
        axes: Axes,
        damping: Damping<T>,
    ) -> Result<SVector<T, 6>, Error> {
        match damping {
            Damping::Fixed(lambda) => {
                require_non_negative("damping", lambda)?;
            }
            Damping::Adaptive { max, threshold } => {
                require_non_negative("damping", max)?;
                require_positive("threshold", threshold)?;
            }
        }
        let j = self.jacobian(q, body, point, axes)?;
        let moving = body + 1;
        if moving <= 6 {
            minimum_norm_wrench(&j, tau_ext, moving, damping)
        } else {
            least_squares_wrench(&j, tau_ext, damping)
        }
    }

    /// [`SerialArm::jacobian`] from the frames of q, for a valid body.
    pub(super) fn jacobian_at(
        &self,
        frames: &[Frame<T>; N],
        body: usize,
        point: &Vector3<T>,
        axes: Axes,
    ) -> SMatrix<T, 6, N> {
        let own = &frames[body];
        let p = own.position + own.rotation * point;
        let mut j = SMatrix::<T, 6, N>::zeros();
        for (i, frame) in frames.iter().enumerate().take(body + 1) {
            let (linear, angular) = match self.motions[i].kind {
                JointKind::Revolute => (frame.axis.cross(&(p - frame.position)), frame.axis),
                JointKind::Prismatic => (frame.axis, Vector3::zeros()),
            };
            let (linear, angular) = match axes {
                Axes::World => (linear, angular),
                Axes::Body => (own.rotation.tr_mul(&linear), own.rotation.tr_mul(&angular)),
            };
            j.fixed_view_mut::<3, 1>(0, i).copy_from(&linear);
            j.fixed_view_mut::<3, 1>(3, i).copy_from(&angular);
        }
        j
    }
}

/// Refuses a body index past the chain.
fn check_body<const N: usize>(body: usize) -> Result<(), Error> {
    if body < N {
        Ok(())
    } else {
        Err(Error::InvalidParameter {
            name: "body",
            index: None,
            value: body as f64,
            requirement: "must be one of the arm's bodies, 0 <= body < N (value: the index)",
        })
    }
}

/// F = J (Jᵀ J + λ² I)⁻¹ τ over the first `moving` ≤ 6 joints. The Gram
/// matrix is N × N; the rows and columns of the joints after them (zero in
/// J) are replaced by its trace on the diagonal, with τ = 0 there, so that
/// they solve to 0 and, the trace being at least its largest eigenvalue, do
/// not change σ_min.
fn minimum_norm_wrench<T: Scalar, const N: usize>(
    j: &SMatrix<T, 6, N>,
    tau: &SVector<T, N>,
    moving: usize,
    damping: Damping<T>,
) -> Result<SVector<T, 6>, Error> {
    let mut gram = j.tr_mul(j);
    let mut rhs = *tau;
    let trace = (0..moving).fold(T::zero(), |s, i| s + gram[(i, i)]);
    for i in moving..N {
        gram[(i, i)] = trace;
        rhs[i] = T::zero();
    }
    let x = damped_solve(gram, &rhs, damping)?;
    Ok(j * x)
}

/// F = (J Jᵀ + λ² I₆)⁻¹ J τ, for more than six moving joints.
fn least_squares_wrench<T: Scalar, const N: usize>(
    j: &SMatrix<T, 6, N>,
    tau: &SVector<T, N>,
    damping: Damping<T>,
) -> Result<SVector<T, 6>, Error> {
    damped_solve(j * j.transpose(), &(j * tau), damping)
}

/// (G + λ² I)⁻¹ b for the Gram matrix G = Aᵀ A of the Jacobian (either
/// way round), whose smallest eigenvalue is σ_min².
fn damped_solve<T: Scalar, const M: usize>(
    gram: SMatrix<T, M, M>,
    b: &SVector<T, M>,
    damping: Damping<T>,
) -> Result<SVector<T, M>, Error> {
    let lambda_squared = match damping {
        Damping::Fixed(lambda) => lambda * lambda,
        Damping::Adaptive { max, threshold } => {
            let sigma_squared = symmetric_extremes(&gram).0.max(T::zero());
            let ratio = sigma_squared / (threshold * threshold);
            if ratio < T::one() {
                max * max * (T::one() - ratio)
            } else {
                T::zero()
            }
        }
    };
    // Undamped, a pivot at rounding level is a lost rank, not a solution:
    // J's condition number beyond about 1/√(16 ε) gives F of rounding only.
    let tolerance = if lambda_squared > T::zero() {
        T::zero()
    } else {
        T::default_epsilon() * T::of(16.0)
    };
    let damped = gram + SMatrix::<T, M, M>::identity() * lambda_squared;
    let l = cholesky_or_failing_pivot(&damped, tolerance).map_err(|_| Error::InvalidParameter {
        name: "damping",
        index: None,
        value: lambda_squared.sqrt().to_f64(),
        requirement: "J J^T + damping^2 I must be positive definite: the Jacobian loses rank at \
                      this q (or q is not finite); give a damping > 0",
    })?;
    Ok(solve_with_cholesky(&l, b))
}

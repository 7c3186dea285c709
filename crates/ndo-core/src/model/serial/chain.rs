//! The serial chain: construction, accessors, forward kinematics and the
//! [`Arm`] implementation. The algorithms themselves are in `rnea.rs`,
//! `crba.rs` and `momentum.rs`.

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

use super::aligned::AlignedChain;
use super::body::SpatialInertia;
use super::bounds::sampled_inertia_bounds;
use super::joint::JointMotion;
use super::spatial::{Force, Motion};
use super::{Body, Joint, JointKind, JointLimits, Transform};
use crate::Scalar;
use crate::error::{Error, require_all_finite, require_each, require_non_negative};
use crate::model::{Arm, InertiaBounds};
use crate::numerics::cholesky::{cholesky_or_failing_pivot, inverse_from_cholesky};

/// A serial-chain arm of N joints with URDF's frames (docs/theory.md §9).
///
/// Joint i (0-based) connects body i to its parent, body i − 1 (the base for
/// i = 0); each is revolute about, or prismatic along, any axis
/// ([`Joint`]). Body i's frame is joint i's frame moved by q_i, and its
/// inertial parameters ([`Body`]) are given in that frame. Gravity is a
/// vector in the base frame, e.g. (0, 0, −9.81) m/s². The dynamics are
///
/// ```text
/// M(q) q̈ + C(q, q̇) q̇ + g(q) = τ + d
/// ```
///
/// with M from the composite-rigid-body algorithm plus the armature on its
/// diagonal, C q̇ and g from the recursive Newton–Euler algorithm, and Cᵀ q̇
/// from an O(N) recursion for ∂T/∂q (R. Featherstone, *Rigid Body Dynamics
/// Algorithms*, Springer 2008, Tables 5.1 and 6.2). Every call works on the
/// stack, allocates nothing and does one sin/cos per revolute joint.
///
/// The composite-rigid-body algorithm and the Cᵀ q̇ recursion express the
/// spatial quantities in the base's orientation about each body's own joint
/// point, so that moment arms are link lengths, never distances from the
/// base. The Newton–Euler algorithm and the momentum observer's one pass
/// for M q̇ and g − Cᵀ q̇ work in each body's own frame turned to put its
/// joint's axis on z (`aligned.rs`, fixed at construction), where the
/// inertias are constant and a joint's transform is two plane rotations.
///
/// Construction checks every parameter and that M(q) is positive definite
/// at q = 0 and at every configuration sampled for the inertia bounds
/// ([`Arm::inertia_bounds`]: sampled, not rigorous). Construction costs a
/// few milliseconds (about 650 evaluations of M for 7 joints); the builder
/// methods that change the dynamics repeat it.
///
/// ```
/// use ndo_core::nalgebra::{Matrix3, Vector2, Vector3};
/// use ndo_core::{Arm, Body, Joint, SerialArm, Transform};
///
/// // Two thin rods in the x–y plane, both joints about z, gravity along −y.
/// let rod = |m: f64, l: f64| {
///     let i = m * l * l / 12.0;
///     Body::new(m, Vector3::new(l / 2.0, 0.0, 0.0), Matrix3::from_diagonal(&Vector3::new(0.0, i, i)))
/// };
/// let elbow = Transform::from_xyz_rpy(Vector3::new(0.3, 0.0, 0.0), Vector3::zeros())?;
/// let arm = SerialArm::new(
///     [Joint::revolute(Transform::identity(), Vector3::z()), Joint::revolute(elbow, Vector3::z())],
///     [rod(1.2, 0.3), rod(0.8, 0.25)],
///     Vector3::new(0.0, -9.81, 0.0),
/// )?
/// .with_armature(Vector2::new(0.005, 0.005))?;
///
/// let q = Vector2::new(0.3, -0.5);
/// let at_rest = arm.inverse_dynamics(&q, &Vector2::zeros(), &Vector2::zeros());
/// assert!((at_rest - Arm::gravity(&arm, &q)).norm() < 1e-12);
/// assert!(arm.inertia(&q).cholesky().is_some());
/// # Ok::<(), ndo_core::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct SerialArm<T: Scalar, const N: usize> {
    joints: [Joint<T>; N],
    bodies: [Body<T>; N],
    gravity: Vector3<T>,
    armature: SVector<T, N>,
    limits: [JointLimits<T>; N],
    tip: Transform<T>,
    pub(super) motions: [JointMotion<T>; N],
    /// Each body's inertia about its frame's origin, in its frame's axes.
    pub(super) inertias: [SpatialInertia<T>; N],
    /// The same chain in joint-aligned frames, for the momentum pass.
    pub(super) aligned: AlignedChain<T, N>,
    bounds: InertiaBounds<T>,
    /// ‖M(q)⁻¹‖₁ bounded from the same sample as `bounds`.
    inverse_norm: T,
}

/// Body i's frame in the base at some q: its orientation R_i, its origin p_i
/// (joint i's point) and joint i's unit axis, all in base coordinates.
#[derive(Debug, Clone, Copy)]
pub(super) struct Frame<T: Scalar> {
    pub(super) rotation: Matrix3<T>,
    pub(super) position: Vector3<T>,
    pub(super) axis: Vector3<T>,
}

impl<T: Scalar, const N: usize> SerialArm<T, N> {
    /// A chain from its joints, bodies and gravity (in the base frame, m/s²),
    /// without armature, unlimited, with the tip at the last body's frame.
    ///
    /// # Errors
    /// As [`SerialArm::from_parts`].
    pub fn new(
        joints: [Joint<T>; N],
        bodies: [Body<T>; N],
        gravity: Vector3<T>,
    ) -> Result<Self, Error> {
        Self::from_parts(
            joints,
            bodies,
            gravity,
            SVector::zeros(),
            [JointLimits::unlimited(); N],
        )
    }

    /// A chain with every parameter at once: needed when only the armature
    /// makes M(q) positive definite (a joint that moves no mass of its own).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the joint or body (`index`) and the
    /// value for: N = 0 (`"joints"`); a non-finite or zero `"axis"`; a
    /// negative or non-finite `"mass"`, a non-finite `"com"`, an `"inertia"`
    /// that is not finite, not symmetric, not positive semi-definite, that
    /// violates the triangle inequality or that is not zero for a massless
    /// body; a non-finite `"gravity"`; a negative or non-finite
    /// `"armature"`; limits with `"upper"` ≤ `"lower"`, or a `"velocity"` or
    /// `"effort"` limit that is not > 0; and, naming `"joint"`, a joint whose
    /// column of M(q) is (numerically) dependent on the ones before it, so
    /// that M is singular: it moves no mass or inertia that they do not move,
    /// and has no armature (the value is its Cholesky pivot).
    /// [`Error::NotPositiveDefinite`] if M(q) is not finite at a sampled
    /// configuration (parameters too large for the arithmetic).
    pub fn from_parts(
        joints: [Joint<T>; N],
        bodies: [Body<T>; N],
        gravity: Vector3<T>,
        armature: SVector<T, N>,
        limits: [JointLimits<T>; N],
    ) -> Result<Self, Error> {
        if N == 0 {
            return Err(Error::InvalidParameter {
                name: "joints",
                index: None,
                value: 0.0,
                requirement: "a chain needs at least one joint (value: their number)",
            });
        }
        let mut joints = joints;
        for i in 0..N {
            joints[i] = joints[i].validated(i)?;
            limits[i].validated(i)?;
        }
        require_all_finite("gravity", None, gravity.iter().copied())?;
        Self::with_validated_joints(joints, bodies, gravity, armature, limits)
    }

    /// [`SerialArm::from_parts`] for joints, limits and gravity already
    /// validated (an arm's own): they are kept bit for bit, as validating a
    /// unit axis again could change it by a rounding error.
    pub(super) fn with_validated_joints(
        joints: [Joint<T>; N],
        bodies: [Body<T>; N],
        gravity: Vector3<T>,
        armature: SVector<T, N>,
        limits: [JointLimits<T>; N],
    ) -> Result<Self, Error> {
        let mut bodies = bodies;
        for (i, body) in bodies.iter_mut().enumerate() {
            *body = body.validated(i)?;
        }
        require_each("armature", &armature, require_non_negative)?;
        let motions = joints.map(|j| JointMotion::new(&j));
        let inertias = bodies.map(|b| SpatialInertia::of_body(&b));
        let aligned = AlignedChain::new(
            &frames_of(&motions, &SVector::zeros()),
            &joints.map(|j| j.kind),
            &inertias,
            &gravity,
        );
        let mut arm = Self {
            motions,
            inertias,
            aligned,
            joints,
            bodies,
            gravity,
            armature,
            limits,
            tip: Transform::identity(),
            bounds: InertiaBounds {
                lower: T::one(),
                upper: T::one(),
            },
            inverse_norm: T::one(),
        };
        (arm.bounds, arm.inverse_norm) = sampled_inertia_bounds(&arm)?;
        Ok(arm)
    }

    /// The same chain with armature (reflected rotor inertia, kg·m² or kg,
    /// ≥ 0) per joint, added to M's diagonal.
    ///
    /// # Errors
    /// As [`SerialArm::from_parts`].
    pub fn with_armature(self, armature: SVector<T, N>) -> Result<Self, Error> {
        let tip = self.tip;
        Self::from_parts(
            self.joints,
            self.bodies,
            self.gravity,
            armature,
            self.limits,
        )
        .map(|arm| arm.with_tip(tip))
    }

    /// The same chain with joint limits; the inertia bounds are sampled anew
    /// over the new position limits.
    ///
    /// # Errors
    /// As [`SerialArm::from_parts`].
    pub fn with_limits(self, limits: [JointLimits<T>; N]) -> Result<Self, Error> {
        let tip = self.tip;
        Self::from_parts(
            self.joints,
            self.bodies,
            self.gravity,
            self.armature,
            limits,
        )
        .map(|arm| arm.with_tip(tip))
    }

    /// The same chain with a tool frame: `tip` is its pose in the last
    /// body's frame ([`SerialArm::tip_pose`]). It does not change the
    /// dynamics (a tool's mass belongs to the last body).
    pub fn with_tip(self, tip: Transform<T>) -> Self {
        Self { tip, ..self }
    }

    /// The joints, with unit axes.
    pub fn joints(&self) -> &[Joint<T>; N] {
        &self.joints
    }

    /// The bodies, with exactly symmetric inertias.
    pub fn bodies(&self) -> &[Body<T>; N] {
        &self.bodies
    }

    /// Gravity in the base frame, m/s².
    ///
    /// This accessor shadows the [`Arm`] method of the same name in method
    /// syntax: the gravity torques g(q) are `Arm::gravity(&arm, &q)`.
    pub fn gravity(&self) -> &Vector3<T> {
        &self.gravity
    }

    /// The armature per joint.
    pub fn armature(&self) -> &SVector<T, N> {
        &self.armature
    }

    /// The joint limits.
    pub fn limits(&self) -> &[JointLimits<T>; N] {
        &self.limits
    }

    /// The tool frame's pose in the last body's frame.
    pub fn tip(&self) -> &Transform<T> {
        &self.tip
    }

    /// Body i's frame in the base at every joint i ([`frames_of`]).
    #[inline(always)]
    pub(super) fn frames(&self, q: &SVector<T, N>) -> [Frame<T>; N] {
        frames_of(&self.motions, q)
    }

    /// Joint i's motion subspace S_i about its own point p_i, in base axes:
    /// (axis, 0) for a revolute joint (whose axis passes through p_i), (0, axis)
    /// for a prismatic one.
    #[inline(always)]
    pub(super) fn subspace(&self, i: usize, axis: &Vector3<T>) -> Motion<T> {
        match self.motions[i].kind {
            JointKind::Revolute => Motion {
                angular: *axis,
                linear: Vector3::zeros(),
            },
            JointKind::Prismatic => Motion {
                angular: Vector3::zeros(),
                linear: *axis,
            },
        }
    }

    /// v + S_i q̇_i, adding only S_i's non-zero half.
    #[inline(always)]
    pub(super) fn plus_joint_velocity(
        &self,
        i: usize,
        v: &Motion<T>,
        axis: &Vector3<T>,
        rate: T,
    ) -> Motion<T> {
        match self.motions[i].kind {
            JointKind::Revolute => Motion {
                angular: v.angular + axis * rate,
                linear: v.linear,
            },
            JointKind::Prismatic => Motion {
                angular: v.angular,
                linear: v.linear + axis * rate,
            },
        }
    }

    /// v × S_i: (ω × a, v × a) for a revolute joint, (0, ω × a) for a
    /// prismatic one, without the products with S_i's zero half.
    #[inline(always)]
    pub(super) fn cross_joint(&self, i: usize, v: &Motion<T>, axis: &Vector3<T>) -> Motion<T> {
        match self.motions[i].kind {
            JointKind::Revolute => Motion {
                angular: v.angular.cross(axis),
                linear: v.linear.cross(axis),
            },
            JointKind::Prismatic => Motion {
                angular: Vector3::zeros(),
                linear: v.angular.cross(axis),
            },
        }
    }

    /// S_i · f: the force's component along joint i.
    #[inline(always)]
    pub(super) fn project(&self, i: usize, axis: &Vector3<T>, f: &Force<T>) -> T {
        match self.motions[i].kind {
            JointKind::Revolute => axis.dot(&f.angular),
            JointKind::Prismatic => axis.dot(&f.linear),
        }
    }

    /// Body i's frame in the base frame at configuration q (forward
    /// kinematics); `None` if i ≥ N.
    pub fn body_pose(&self, q: &SVector<T, N>, i: usize) -> Option<Transform<T>> {
        if i >= N {
            return None;
        }
        let f = self.frames(q)[i];
        Some(Transform::from_parts(f.rotation, f.position))
    }

    /// Every body's frame in the base frame at configuration q.
    pub fn body_poses(&self, q: &SVector<T, N>) -> [Transform<T>; N] {
        self.frames(q)
            .map(|f| Transform::from_parts(f.rotation, f.position))
    }

    /// The tool frame in the base frame at configuration q: the last body's
    /// pose times [`SerialArm::tip`].
    pub fn tip_pose(&self, q: &SVector<T, N>) -> Transform<T> {
        let f = self.frames(q)[N - 1];
        Transform::from_parts(f.rotation, f.position) * self.tip
    }
}

/// Body i's frame in the base at every joint i, as [`Frame`]s:
///
/// ```text
/// R_i = R_{i−1} ᵖR_i(q_i),   p_i = p_{i−1} + R_{i−1} ᵖt_i(q_i),   axis_i = R_{i−1} (R_o a)_i
/// ```
#[inline(always)]
fn frames_of<T: Scalar, const N: usize>(
    motions: &[JointMotion<T>; N],
    q: &SVector<T, N>,
) -> [Frame<T>; N] {
    let mut rotation = Matrix3::identity();
    let mut position = Vector3::zeros();
    let mut frames = [Frame {
        rotation,
        position,
        axis: Vector3::zeros(),
    }; N];
    for (i, frame) in frames.iter_mut().enumerate() {
        let motion = &motions[i];
        let (r, t) = motion.at(q[i]);
        let axis = rotation * motion.axis_in_parent;
        position += rotation * t;
        rotation *= r;
        *frame = Frame {
            rotation,
            position,
            axis,
        };
    }
    frames
}

impl<T: Scalar, const N: usize> Arm<T, N> for SerialArm<T, N> {
    /// M(q) by the composite-rigid-body algorithm, plus the armature.
    #[inline]
    fn inertia(&self, q: &SVector<T, N>) -> SMatrix<T, N, N> {
        self.composite_rigid_body(q)
    }

    /// g(q): the Newton–Euler algorithm with q̇ = q̈ = 0.
    #[inline]
    fn gravity(&self, q: &SVector<T, N>) -> SVector<T, N> {
        self.gravity_torque(q)
    }

    /// C(q, q̇) q̇: the Newton–Euler algorithm with q̈ = 0 and no gravity.
    #[inline]
    fn coriolis_torque(&self, q: &SVector<T, N>, dq: &SVector<T, N>) -> SVector<T, N> {
        self.newton_euler(q, dq, None, &Vector3::zeros())
    }

    /// Cᵀ(q, q̇) q̇ = ∂T/∂q, by the O(N) recursion of `momentum.rs`.
    #[inline]
    fn coriolis_transpose_torque(&self, q: &SVector<T, N>, dq: &SVector<T, N>) -> SVector<T, N> {
        self.kinetic_energy_gradient(q, dq)
    }

    /// M(q) q̇ and g(q) − Cᵀ(q, q̇) q̇ in one pass of `momentum.rs`.
    #[inline]
    fn momentum_and_drift(
        &self,
        q: &SVector<T, N>,
        dq: &SVector<T, N>,
    ) -> (SVector<T, N>, SVector<T, N>) {
        self.momentum_and_drift_pass(q, dq)
    }

    /// C(q, q̇) q̇ + g(q) in one Newton–Euler pass, with the base
    /// accelerating at −g.
    #[inline]
    fn bias(&self, q: &SVector<T, N>, dq: &SVector<T, N>) -> SVector<T, N> {
        self.newton_euler(q, dq, None, &-self.gravity)
    }

    /// M(q) and its inverse by Cholesky, M⁻¹ = L⁻ᵀ L⁻¹; `None` if a pivot
    /// is not finite and > 0 (only for a non-finite q, or an M out of the
    /// arithmetic's range).
    #[inline]
    fn inertia_and_inverse(
        &self,
        q: &SVector<T, N>,
    ) -> Option<(SMatrix<T, N, N>, SMatrix<T, N, N>)> {
        let m = self.composite_rigid_body(q);
        let l = cholesky_or_failing_pivot(&m, T::zero()).ok()?;
        Some((m, inverse_from_cholesky(&l)))
    }

    /// Sampled over the position limits at construction, then widened
    /// (×0.8 below, ×1.25 above): an estimate, not a guarantee; see
    /// docs/theory.md §9.
    fn inertia_bounds(&self) -> InertiaBounds<T> {
        self.bounds
    }

    /// q = 0, with each joint outside its limits moved to the nearer one.
    fn reference_configuration(&self) -> SVector<T, N> {
        SVector::from_fn(|i, _| {
            let l = &self.limits()[i];
            T::zero().max(l.lower).min(l.upper)
        })
    }

    /// 1.25 times the largest ‖M(q)⁻¹‖₁ over the configurations sampled for
    /// [`Arm::inertia_bounds`]: sampled, not rigorous.
    fn inverse_inertia_norm_bound(&self) -> T {
        self.inverse_norm
    }
}

//! The chain's dynamics as linear functions of its inertial parameters
//! (docs/theory.md §15): τ = Φ(q, q̇, q̈) π, M q̇ = Y_p(q, q̇) π and
//! g − Cᵀ q̇ = Y_β(q, q̇) π.

use nalgebra::{SMatrix, SVector, Vector3};

use super::body::SpatialInertia;
use super::chain::Frame;
use super::spatial::{Force, Motion};
use super::{Body, SerialArm};
use crate::Scalar;
use crate::error::Error;

/// How many inertial parameters a body has.
pub const BODY_PARAMETERS: usize = 10;

/// Short names of a body's parameters, in their order ([`InertialParameters`]):
/// `mcx` is m c_x, `ixy` is I_xy about the frame's origin.
pub const BODY_PARAMETER_NAMES: [&str; BODY_PARAMETERS] = [
    "m", "mcx", "mcy", "mcz", "ixx", "ixy", "iyy", "ixz", "iyz", "izz",
];

/// The parameters the dynamics of a [`SerialArm`] are linear in: ten per
/// body, then the armature of each joint, P = 11 N in all.
///
/// Body j's ten are about its frame's origin, in its frame's axes (body j's
/// frame is joint j's frame moved by q_j, the frame [`Body`] is given in):
///
/// ```text
/// π_j = [m, m c_x, m c_y, m c_z, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz],   I = I_c + m (|c|² 1 − c cᵀ)
/// ```
///
/// with I the rotational inertia about the frame's origin (Pinocchio's
/// "dynamic parameters" order). In the flat numbering of [`Self::get`] and
/// [`Regressor::get`], body j is columns 10 j … 10 j + 9 and joint i's
/// armature column 10 N + i.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InertialParameters<T: Scalar, const N: usize> {
    /// π_j per body.
    pub bodies: [SVector<T, BODY_PARAMETERS>; N],
    /// The armature per joint.
    pub armature: SVector<T, N>,
}

impl<T: Scalar, const N: usize> InertialParameters<T, N> {
    /// The number of parameters, 11 N.
    pub const LEN: usize = (BODY_PARAMETERS + 1) * N;

    /// Parameter k of the flat numbering; `None` if k ≥ 11 N.
    pub fn get(&self, k: usize) -> Option<T> {
        match split(k, N)? {
            Column::Body(j, p) => Some(self.bodies[j][p]),
            Column::Armature(i) => Some(self.armature[i]),
        }
    }

    /// The parameters from their flat numbering, as [`Self::get`] gives them.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `"parameters"` if `values` does not
    /// have 11 N entries (the value is its length).
    pub fn from_slice(values: &[T]) -> Result<Self, Error> {
        if values.len() != Self::LEN {
            return Err(Error::InvalidParameter {
                name: "parameters",
                index: None,
                value: values.len() as f64,
                requirement: "must have 11 entries per joint: 10 per body, then the armature \
                              (value: its length)",
            });
        }
        Ok(Self {
            bodies: core::array::from_fn(|j| {
                SVector::from_fn(|p, _| values[BODY_PARAMETERS * j + p])
            }),
            armature: SVector::from_fn(|i, _| values[BODY_PARAMETERS * N + i]),
        })
    }
}

/// A regressor: the N × 11 N matrix of a joint-space quantity linear in the
/// [`InertialParameters`], as one N × 10 block per body and the armature
/// block, which is diagonal (joint i's armature acts on joint i alone) and
/// kept as its diagonal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Regressor<T: Scalar, const N: usize> {
    /// Body j's columns.
    pub bodies: [SMatrix<T, N, BODY_PARAMETERS>; N],
    /// The armature block's diagonal.
    pub armature: SVector<T, N>,
}

impl<T: Scalar, const N: usize> Regressor<T, N> {
    fn zero() -> Self {
        Self {
            bodies: [SMatrix::zeros(); N],
            armature: SVector::zeros(),
        }
    }

    /// Row i, column k of the N × 11 N matrix (the flat numbering of
    /// [`InertialParameters::get`]); `None` outside it.
    pub fn get(&self, i: usize, k: usize) -> Option<T> {
        if i >= N {
            return None;
        }
        match split(k, N)? {
            Column::Body(j, p) => Some(self.bodies[j][(i, p)]),
            Column::Armature(a) if a == i => Some(self.armature[i]),
            Column::Armature(_) => Some(T::zero()),
        }
    }

    /// The quantity at the parameters π: Σ_j Φ_j π_j + diag(armature) π_a.
    pub fn apply(&self, parameters: &InertialParameters<T, N>) -> SVector<T, N> {
        let mut out = self.armature.component_mul(&parameters.armature);
        for (block, pi) in self.bodies.iter().zip(&parameters.bodies) {
            out += block * pi;
        }
        out
    }
}

/// Where a flat column k falls.
enum Column {
    /// Body j's parameter p.
    Body(usize, usize),
    /// Joint i's armature.
    Armature(usize),
}

fn split(k: usize, n: usize) -> Option<Column> {
    let body_columns = BODY_PARAMETERS * n;
    if k < body_columns {
        Some(Column::Body(k / BODY_PARAMETERS, k % BODY_PARAMETERS))
    } else if k < body_columns + n {
        Some(Column::Armature(k - body_columns))
    } else {
        None
    }
}

/// I m for each of the ten basis inertias (`SpatialInertia::basis`): by
/// linearity, I m = Σ_k π_k (basis(k) m) for the inertia of parameters π.
fn basis_products<T: Scalar>(m: &Motion<T>) -> [Force<T>; BODY_PARAMETERS] {
    core::array::from_fn(|k| SpatialInertia::basis(k).apply(m))
}

impl<T: Scalar, const N: usize> SerialArm<T, N> {
    /// The arm's own parameters π (ten per body about its frame's origin,
    /// then the armature), so that [`Self::inverse_dynamics_regressor`] times
    /// π is [`Self::inverse_dynamics`], and the momentum regressors give
    /// M q̇ and g − Cᵀ q̇.
    pub fn parameters(&self) -> InertialParameters<T, N> {
        InertialParameters {
            bodies: self.inertias.map(|inertia| inertia.parameters()),
            armature: *self.armature(),
        }
    }

    /// The same joints, gravity, limits and tip with the bodies and armature
    /// of π: body j has m = π_j0, c = (m c)/m and I_c = I − m (|c|² 1 − c cᵀ);
    /// a massless body must have a zero first moment and inertia.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the body (`index`) and the value for
    /// a non-finite entry (`"parameters"`), a massless body with a non-zero
    /// first moment (`"first_moment"`); then as [`SerialArm::from_parts`]: each
    /// body must be physically consistent (`"mass"`, `"inertia"`), the
    /// armature ≥ 0, and M(q) positive definite at the sampled
    /// configurations.
    pub fn with_parameters(&self, parameters: &InertialParameters<T, N>) -> Result<Self, Error> {
        let mut bodies = [Body::massless(); N];
        for (j, body) in bodies.iter_mut().enumerate() {
            *body = Body::from_parameters(&parameters.bodies[j], j)?;
        }
        let tip = *self.tip();
        Self::with_validated_joints(
            *self.joints(),
            bodies,
            *self.gravity(),
            parameters.armature,
            *self.limits(),
        )
        .map(|arm| arm.with_tip(tip))
    }

    /// Φ(q, q̇, q̈), the N × 11 N matrix with
    ///
    /// ```text
    /// τ = M(q) q̈ + C(q, q̇) q̇ + g(q) = Φ(q, q̇, q̈) π
    /// ```
    ///
    /// (docs/theory.md §15). Newton–Euler for body j, f_j = I_j a_j +
    /// v_j ×* I_j v_j, is linear in I_j, so with the ten basis inertias E_k
    /// (π_j = e_k) and everything about p_j in body j's axes,
    ///
    /// ```text
    /// Φ[i, 10j + k] = S_i · (E_k a_j + v_j ×* E_k v_j)   for i ≤ j,   0 for i > j
    /// ```
    ///
    /// (τ_i = S_i · Σ_{j≥i} f_j, the bodies beyond joint i being the ones it
    /// carries), with S_i moved to p_j and into body j's axes, a_j the
    /// acceleration with the base accelerating at −g, and the armature
    /// columns diag(q̈).
    pub fn inverse_dynamics_regressor(
        &self,
        q: &SVector<T, N>,
        dq: &SVector<T, N>,
        ddq: &SVector<T, N>,
    ) -> Regressor<T, N> {
        let frames = self.frames(q);
        let (velocities, accelerations) = self.body_motions(&frames, dq, ddq);
        let mut out = Regressor::zero();
        for j in 0..N {
            let rotation = &frames[j].rotation;
            let v = velocities[j].in_axes(rotation);
            let a = accelerations[j].in_axes(rotation);
            let momenta = basis_products(&v);
            let accelerated = basis_products(&a);
            let forces: [Force<T>; BODY_PARAMETERS] =
                core::array::from_fn(|k| accelerated[k] + v.cross_force(&momenta[k]));
            for i in 0..=j {
                let s = self.subspace_seen_by(&frames, i, j);
                for (k, f) in forces.iter().enumerate() {
                    out.bodies[j][(i, k)] = s.dot(f);
                }
            }
        }
        out.armature = *ddq;
        out
    }

    /// (Y_p, Y_β), the N × 11 N matrices with
    ///
    /// ```text
    /// P = M(q) q̇ = Y_p(q, q̇) π,     β = g(q) − Cᵀ(q, q̇) q̇ = Y_β(q, q̇) π
    /// ```
    ///
    /// (docs/theory.md §15), what the momentum observer's pass computes
    /// (`momentum.rs`): P_i = S_i · H_i and (Cᵀ q̇)_i = (v_i × S_i) · H_i with
    /// H_i = Σ_{j≥i} I_j v_j, and g_i = S_i · Σ_{j≥i} I_j (0, −g). Each body's
    /// momentum and weight are linear in its inertia, so with the basis
    /// inertias E_k and everything about p_j in body j's axes,
    ///
    /// ```text
    /// Y_p[i, 10j + k] = S_i · E_k v_j,    Y_β[i, 10j + k] = S_i · E_k (0, −g) − (v_i × S_i) · E_k v_j
    /// ```
    ///
    /// for i ≤ j (0 for i > j), with S_i and v_i × S_i moved from p_i to p_j
    /// and into body j's axes; the armature columns are diag(q̇) in Y_p and
    /// zero in Y_β (the armature's energy ½ a_i q̇_i² does not depend on q).
    pub fn momentum_regressor(
        &self,
        q: &SVector<T, N>,
        dq: &SVector<T, N>,
    ) -> (Regressor<T, N>, Regressor<T, N>) {
        let frames = self.frames(q);
        let (velocities, _) = self.body_motions(&frames, dq, &SVector::zeros());
        let rates: [Motion<T>; N] =
            core::array::from_fn(|i| self.cross_joint(i, &velocities[i], &frames[i].axis));
        let mut momentum = Regressor::zero();
        let mut drift = Regressor::zero();
        for j in 0..N {
            let rotation = &frames[j].rotation;
            let v = velocities[j].in_axes(rotation);
            let weight = Motion {
                angular: Vector3::zeros(),
                linear: -self.gravity(),
            }
            .in_axes(rotation);
            let momenta = basis_products(&v);
            let weights = basis_products(&weight);
            for (i, rate) in rates.iter().enumerate().take(j + 1) {
                let s = self.subspace_seen_by(&frames, i, j);
                let rate = self.seen_by(&frames, rate, i, j);
                for k in 0..BODY_PARAMETERS {
                    momentum.bodies[j][(i, k)] = s.dot(&momenta[k]);
                    drift.bodies[j][(i, k)] = s.dot(&weights[k]) - rate.dot(&momenta[k]);
                }
            }
        }
        momentum.armature = *dq;
        (momentum, drift)
    }

    /// Every body's spatial velocity v_j and acceleration a_j about its own
    /// origin p_j in base axes, with the base at rest accelerating at −g
    /// (so that a_j carries gravity, as in RBDA Table 5.1):
    ///
    /// ```text
    /// v_j = v_{j−1} + S_j q̇_j,    a_j = a_{j−1} + S_j q̈_j + (v_j × S_j) q̇_j
    /// ```
    ///
    /// each of v_{j−1}, a_{j−1} first moved from p_{j−1} to p_j.
    fn body_motions(
        &self,
        frames: &[Frame<T>; N],
        dq: &SVector<T, N>,
        ddq: &SVector<T, N>,
    ) -> ([Motion<T>; N], [Motion<T>; N]) {
        let mut velocities = [Motion::zero(); N];
        let mut accelerations = [Motion::zero(); N];
        let mut v = Motion::zero();
        let mut a = Motion {
            angular: Vector3::zeros(),
            linear: -self.gravity(),
        };
        let mut previous = frames[0].position;
        for (j, frame) in frames.iter().enumerate() {
            let r = frame.position - previous;
            previous = frame.position;
            v = self.plus_joint_velocity(j, &v.shift(&r), &frame.axis, dq[j]);
            a = self.plus_joint_velocity(j, &a.shift(&r), &frame.axis, ddq[j])
                + self.cross_joint(j, &v, &frame.axis) * dq[j];
            velocities[j] = v;
            accelerations[j] = a;
        }
        (velocities, accelerations)
    }

    /// A motion about joint i's point p_i in base axes, as body j sees it:
    /// moved to p_j and in body j's axes, where the basis products are.
    fn seen_by(&self, frames: &[Frame<T>; N], m: &Motion<T>, i: usize, j: usize) -> Motion<T> {
        m.shift(&(frames[j].position - frames[i].position))
            .in_axes(&frames[j].rotation)
    }

    /// Joint i's motion subspace S_i as body j sees it ([`Self::seen_by`]).
    fn subspace_seen_by(&self, frames: &[Frame<T>; N], i: usize, j: usize) -> Motion<T> {
        self.seen_by(frames, &self.subspace(i, &frames[i].axis), i, j)
    }
}

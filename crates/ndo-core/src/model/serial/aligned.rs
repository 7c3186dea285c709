//! The chain in joint-aligned frames: every body's frame chosen once, at
//! construction, so that the per-call kinematics are two plane rotations
//! per body.
//!
//! Body i's aligned frame B_i has its origin at body i's frame origin (on
//! joint i's axis) and its z axis along joint i's axis; its x axis is free,
//! and is turned about z so that the rotation from the parent's frame has
//! the modified Denavit–Hartenberg form (J. J. Craig, *Introduction to
//! Robotics*, §3.4; the translation p_i stays a general vector):
//!
//! ```text
//! revolute:   ⁱ⁻¹E_i(q) = Rx(α_i) Rz(θ_i + q_i),   ⁱ⁻¹p_i = p_i
//! prismatic:  ⁱ⁻¹E_i    = Rx(α_i) Rz(θ_i),         ⁱ⁻¹p_i(q) = p_i + q_i Rx(α_i) e_z
//! ```
//!
//! with E the rotation (B_i's axes in B_{i−1}'s coordinates) and p B_i's
//! origin in B_{i−1}'s coordinates. Moving a 3-vector between neighbours
//! then costs 8 products instead of a 3×3 product's 9 plus the joint
//! rotation, and every body's inertia is constant in its own frame, so that
//! none is rotated per call. Joint-space quantities (M q̇, Cᵀ q̇, g) do not
//! depend on the bodies' frames, only on the joint axes and the inertias,
//! so the results are the chain's. B_0 is reached from the base by a fixed
//! rotation W_0 and Rz(q_0); as the base does not move, only gravity (or
//! the base's acceleration) sees W_0, and gravity is stored as W_0ᵀ g.
//!
//! The fixed rotation between consecutive frames chosen any way with z on
//! the axes, R, is split as R = Rz(a) Rx(b) Rz(c) (z-x-z Euler angles):
//! Rz(c) becomes θ_i, and Rz(a) turns B_{i−1} about its own z axis, which
//! adds a to θ_{i−1}. a and b come from R's third column and c from
//! what remains, Rx(b)ᵀ Rz(a)ᵀ R, so that even for (nearly) parallel axes,
//! where a and c are ill-determined apart, the product is R to rounding.

use nalgebra::{Matrix3, Vector3};

use super::body::SpatialInertia;
use super::chain::Frame;
use super::joint::JointKind;
use crate::Scalar;

/// One body and its joint in aligned frames.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct AlignedLink<T: Scalar> {
    pub(super) kind: JointKind,
    /// θ_i, added to a revolute joint's q_i before its sine and cosine.
    offset: T,
    /// (cos θ_i, sin θ_i), for a prismatic joint, whose rotation is fixed.
    fixed: (T, T),
    /// cos α_i and sin α_i (1 and 0 for joint 0, reached by Rz alone).
    cos_alpha: T,
    sin_alpha: T,
    /// p_i, B_i's origin in B_{i−1} at q_i = 0.
    pub(super) position: [T; 3],
    /// M_i p_i, with M_i = Σ_{j≥i} m_j the mass joint i carries.
    pub(super) carried_shift: [T; 3],
    /// M_i.
    pub(super) carried_mass: T,
    /// The body's mass m_i.
    mass: T,
    /// The body's first moment h_i = m_i c_i about B_i's origin, in B_i.
    pub(super) first_moment: [T; 3],
    /// The body's rotational inertia about B_i's origin, in B_i.
    rotational: [[T; 3]; 3],
}

/// The chain's constants in aligned frames.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct AlignedChain<T: Scalar, const N: usize> {
    pub(super) links: [AlignedLink<T>; N],
    /// W_0ᵀ g: gravity in B_0 at q_0 = 0.
    pub(super) gravity: [T; 3],
    /// W_0: B_0's axes in the base at q_0 = 0.
    base: Matrix3<T>,
    /// Whether every joint is revolute.
    pub(super) revolute_only: bool,
}

/// a × b.
#[inline(always)]
pub(super) fn cross<T: Scalar>(a: &[T; 3], b: &[T; 3]) -> [T; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// a + b.
#[inline(always)]
pub(super) fn add<T: Scalar>(a: &[T; 3], b: &[T; 3]) -> [T; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// Rz(φ)ᵀ x, with (c, s) = (cos φ, sin φ).
#[inline(always)]
pub(super) fn rz_t<T: Scalar>(c: T, s: T, x: &[T; 3]) -> [T; 3] {
    [c * x[0] + s * x[1], c * x[1] - s * x[0], x[2]]
}

impl<T: Scalar> AlignedLink<T> {
    /// The joint's kind, or revolute if the caller knows every joint is
    /// (`REVOLUTE`): a pass generic over it has a copy for chains of
    /// revolute joints with no test of the kind (callgrind: 240 fewer
    /// instructions per momentum pass on the Panda, of 2 900).
    #[inline(always)]
    pub(super) fn kind<const REVOLUTE: bool>(&self) -> JointKind {
        if REVOLUTE {
            JointKind::Revolute
        } else {
            self.kind
        }
    }

    /// (cos, sin) of joint i's z rotation at q_i: θ_i + q_i for a revolute
    /// joint (one sin/cos), the constant θ_i for a prismatic one.
    #[inline(always)]
    pub(super) fn turn<const REVOLUTE: bool>(&self, q: T) -> (T, T) {
        match self.kind::<REVOLUTE>() {
            JointKind::Revolute => {
                let (s, c) = (q + self.offset).sin_cos_angle();
                (c, s)
            }
            JointKind::Prismatic => self.fixed,
        }
    }

    /// A free vector's coordinates in B_i from those in B_{i−1}:
    /// Eᵀ x = Rz(θ + q)ᵀ Rx(α)ᵀ x, with (c, s) from [`Self::turn`].
    #[inline(always)]
    pub(super) fn child_coords(&self, c: T, s: T, x: &[T; 3]) -> [T; 3] {
        let (ca, sa) = (self.cos_alpha, self.sin_alpha);
        let y = [x[0], ca * x[1] + sa * x[2], ca * x[2] - sa * x[1]];
        rz_t(c, s, &y)
    }

    /// A free vector's coordinates in B_{i−1} from those in B_i:
    /// E x = Rx(α) Rz(θ + q) x.
    #[inline(always)]
    pub(super) fn parent_coords(&self, c: T, s: T, x: &[T; 3]) -> [T; 3] {
        let (ca, sa) = (self.cos_alpha, self.sin_alpha);
        let y = [c * x[0] - s * x[1], s * x[0] + c * x[1], x[2]];
        [y[0], ca * y[1] - sa * y[2], sa * y[1] + ca * y[2]]
    }

    /// A motion (ω, v) about B_{i−1}'s origin in B_{i−1}, as about B_i's
    /// origin in B_i at joint position q (before joint i's own motion):
    ///
    /// ```text
    /// (Eᵀ ω, Eᵀ (v + ω × p(q))),   Eᵀ (ω × q Rx(α) e_z) = (Eᵀ ω) × q e_z (prismatic)
    /// ```
    #[inline(always)]
    pub(super) fn motion_in_child<const REVOLUTE: bool>(
        &self,
        (c, s): (T, T),
        q: T,
        w: &[T; 3],
        v: &[T; 3],
    ) -> ([T; 3], [T; 3]) {
        let moved = add(v, &cross(w, &self.position));
        let w = self.child_coords(c, s, w);
        let v = self.child_coords(c, s, &moved);
        match self.kind::<REVOLUTE>() {
            JointKind::Revolute => (w, v),
            JointKind::Prismatic => (w, [v[0] + q * w[1], v[1] - q * w[0], v[2]]),
        }
    }

    /// A force (n, f) about B_i's origin in B_i, as about B_{i−1}'s origin
    /// in B_{i−1} at joint position q:
    ///
    /// ```text
    /// (E n + p(q) × E f, E f),   q Rx(α) e_z × E f = E (q e_z × f) (prismatic)
    /// ```
    #[inline(always)]
    pub(super) fn force_in_parent<const REVOLUTE: bool>(
        &self,
        (c, s): (T, T),
        q: T,
        n: &[T; 3],
        f: &[T; 3],
    ) -> ([T; 3], [T; 3]) {
        let n = match self.kind::<REVOLUTE>() {
            JointKind::Revolute => *n,
            JointKind::Prismatic => [n[0] - q * f[1], n[1] + q * f[0], n[2]],
        };
        let f = self.parent_coords(c, s, f);
        let n = add(&self.parent_coords(c, s, &n), &cross(&self.position, &f));
        (n, f)
    }

    /// The body's momentum about B_i's origin for the motion (ω, v) there:
    /// (Ī ω + h × v, m v − h × ω).
    #[inline(always)]
    pub(super) fn momentum(&self, w: &[T; 3], v: &[T; 3]) -> ([T; 3], [T; 3]) {
        let (r, h, m) = (&self.rotational, &self.first_moment, self.mass);
        let hv = cross(h, v);
        let hw = cross(h, w);
        let n = [
            r[0][0] * w[0] + r[0][1] * w[1] + r[0][2] * w[2] + hv[0],
            r[1][0] * w[0] + r[1][1] * w[1] + r[1][2] * w[2] + hv[1],
            r[2][0] * w[0] + r[2][1] * w[1] + r[2][2] * w[2] + hv[2],
        ];
        let f = [m * v[0] - hw[0], m * v[1] - hw[1], m * v[2] - hw[2]];
        (n, f)
    }
}

impl<T: Scalar, const N: usize> AlignedChain<T, N> {
    /// The aligned constants from the chain at q = 0: each body's frame
    /// (`frames`, with the unit axes in the base), joint kinds, inertias
    /// about the body frames' origins in their axes, and gravity in the
    /// base.
    pub(super) fn new(
        frames: &[Frame<T>; N],
        kinds: &[JointKind; N],
        inertias: &[SpatialInertia<T>; N],
        gravity: &Vector3<T>,
    ) -> Self {
        let (zero, one) = (T::zero(), T::one());
        // W_i: B_i's axes in the base at q = 0, built joint by joint.
        let mut w = [Matrix3::identity(); N];
        let mut offset = [zero; N];
        let mut alpha = [zero; N];
        for i in 0..N {
            let start = frame_about(&frames[i].axis);
            if i == 0 {
                w[0] = start;
                continue;
            }
            let r = w[i - 1].tr_mul(&start);
            let a = r[(0, 2)].atan2(-r[(1, 2)]);
            let b = r[(0, 2)].hypot(r[(1, 2)]).atan2(r[(2, 2)]);
            let rest = rot_x(b).tr_mul(&rot_z(a).tr_mul(&r));
            let c = rest[(1, 0)].atan2(rest[(0, 0)]);
            w[i - 1] *= rot_z(a);
            if i > 1 {
                offset[i - 1] += a;
            }
            offset[i] = c;
            alpha[i] = b;
            w[i] = w[i - 1] * rot_x(b) * rot_z(c);
        }
        let mut carried = zero;
        let mut links = [AlignedLink {
            kind: JointKind::Revolute,
            offset: zero,
            fixed: (one, zero),
            cos_alpha: one,
            sin_alpha: zero,
            position: [zero; 3],
            carried_shift: [zero; 3],
            carried_mass: zero,
            mass: zero,
            first_moment: [zero; 3],
            rotational: [[zero; 3]; 3],
        }; N];
        for i in (0..N).rev() {
            // Body coordinates x become Qᵀ x in B_i, Q = R_i(0)ᵀ W_i.
            let q = frames[i].rotation.tr_mul(&w[i]);
            let body = inertias[i].rotated(&q.transpose());
            carried += body.mass();
            let position = if i == 0 {
                Vector3::zeros()
            } else {
                w[i - 1].tr_mul(&(frames[i].position - frames[i - 1].position))
            };
            let rot = body.rotational();
            let (s, c) = offset[i].sin_cos();
            let (sa, ca) = alpha[i].sin_cos();
            links[i] = AlignedLink {
                kind: kinds[i],
                offset: offset[i],
                fixed: (c, s),
                cos_alpha: ca,
                sin_alpha: sa,
                position: position.into(),
                carried_shift: (position * carried).into(),
                carried_mass: carried,
                mass: body.mass(),
                first_moment: (*body.first_moment()).into(),
                rotational: core::array::from_fn(|r| core::array::from_fn(|k| rot[(r, k)])),
            };
        }
        Self {
            links,
            gravity: w[0].tr_mul(gravity).into(),
            base: w[0],
            revolute_only: kinds.iter().all(|k| *k == JointKind::Revolute),
        }
    }

    /// A base-frame vector in B_0 at q_0 = 0: W_0ᵀ x.
    #[inline(always)]
    pub(super) fn in_first_frame(&self, x: &Vector3<T>) -> [T; 3] {
        self.base.tr_mul(x).into()
    }
}

/// Some rotation whose third column is the unit vector z: x from the base
/// axis least aligned with z, made orthogonal to it.
fn frame_about<T: Scalar>(z: &Vector3<T>) -> Matrix3<T> {
    let (ax, ay, az) = (z[0].abs(), z[1].abs(), z[2].abs());
    let e = if ax <= ay && ax <= az {
        Vector3::x()
    } else if ay <= az {
        Vector3::y()
    } else {
        Vector3::z()
    };
    let x = (e - z * z.dot(&e)).normalize();
    Matrix3::from_columns(&[x, z.cross(&x), *z])
}

fn rot_x<T: Scalar>(angle: T) -> Matrix3<T> {
    let (s, c) = angle.sin_cos();
    let (o, l) = (T::zero(), T::one());
    Matrix3::new(l, o, o, o, c, -s, o, s, c)
}

fn rot_z<T: Scalar>(angle: T) -> Matrix3<T> {
    let (s, c) = angle.sin_cos();
    let (o, l) = (T::zero(), T::one());
    Matrix3::new(c, -s, o, s, c, o, o, o, l)
}

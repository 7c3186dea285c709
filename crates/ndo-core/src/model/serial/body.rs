//! Rigid bodies: mass, centre of mass and rotational inertia.

use core::ops::Add;

use nalgebra::{Matrix3, SVector, Vector3};

use super::Transform;
use super::spatial::{Force, Motion};
use crate::Scalar;
use crate::error::{Error, require_all_finite};
use crate::numerics::symmetric_eigen::symmetric_eigenvalues;

/// A rigid body's inertial parameters in its own frame (body i's frame is
/// joint i's frame moved by q_i): mass m ≥ 0 (kg), centre of mass c (m) and
/// the rotational inertia I_c about the centre of mass (kg·m²), as URDF's
/// `<inertial>` gives them once its origin is applied
/// ([`Body::from_inertial`]).
///
/// I_c must be symmetric and physically consistent: its principal moments
/// J1 ≤ J2 ≤ J3 are ≥ 0 and satisfy the triangle inequality J1 + J2 ≥ J3
/// (J3 = ∫(x² + y²) dm ≤ ∫(y² + z²) dm + ∫(x² + z²) dm = J1 + J2). A massless
/// body (m = 0) must have I_c = 0; a point mass (I_c = 0) is allowed. A body
/// is checked when the arm is built, so that the error can name it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Body<T: Scalar> {
    /// Mass, kg.
    pub mass: T,
    /// Centre of mass in the body's frame, m.
    pub com: Vector3<T>,
    /// Rotational inertia about the centre of mass, in the body frame's axes,
    /// kg·m².
    pub inertia: Matrix3<T>,
}

impl<T: Scalar> Body<T> {
    /// A body from its mass, centre of mass and inertia about the centre of
    /// mass (in the body frame's axes).
    pub fn new(mass: T, com: Vector3<T>, inertia: Matrix3<T>) -> Self {
        Self { mass, com, inertia }
    }

    /// A body with no mass and no inertia (a link that only carries a frame).
    pub fn massless() -> Self {
        Self::new(T::zero(), Vector3::zeros(), Matrix3::zeros())
    }

    /// URDF's `<inertial>`: `origin` is the inertial frame's pose in the body
    /// frame (its origin the centre of mass), `inertia` the inertia about the
    /// centre of mass in the inertial frame's axes (ixx, ixy, ... of the
    /// file). The body frame then sees c = p and I_c = R I Rᵀ.
    pub fn from_inertial(mass: T, origin: &Transform<T>, inertia: Matrix3<T>) -> Self {
        let r = origin.rotation();
        Self::new(mass, *origin.translation(), r * inertia * r.transpose())
    }

    /// The body whose inertial parameters about its frame's origin are π
    /// (docs/theory.md §15): m = π_0, c = h/m with h = (π_1, π_2, π_3), and
    /// I_c = Ī − m (|c|² 1 − c cᵀ) = Ī − (|h|² 1 − h hᵀ)/m (the parallel-axis
    /// theorem undone). A massless body must have h = 0 and Ī = 0. Not
    /// validated beyond that: the arm's constructor checks the body.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `"parameters"` for a non-finite
    /// entry, `"first_moment"` for a massless body with h ≠ 0 (the value is
    /// its largest |h_k|).
    pub(super) fn from_parameters(pi: &SVector<T, 10>, index: usize) -> Result<Self, Error> {
        require_all_finite("parameters", Some(index), pi.iter().copied())?;
        let m = pi[0];
        let h = Vector3::new(pi[1], pi[2], pi[3]);
        let about_origin = Matrix3::new(
            pi[4], pi[5], pi[7], //
            pi[5], pi[6], pi[8], //
            pi[7], pi[8], pi[9],
        );
        if m == T::zero() {
            if h.amax() > T::zero() {
                return Err(Error::InvalidParameter {
                    name: "first_moment",
                    index: Some(index),
                    value: h.amax().to_f64(),
                    requirement: "must be zero for a massless body (value: its largest |m c_k|)",
                });
            }
            // Body::validated refuses a non-zero inertia here, by name.
            return Ok(Self::new(m, Vector3::zeros(), about_origin));
        }
        let steiner = (Matrix3::identity() * h.norm_squared() - h * h.transpose()) / m;
        Ok(Self::new(m, h / m, about_origin - steiner))
    }

    /// The body if it is consistent, with its inertia made exactly symmetric;
    /// else an error naming the body.
    pub(super) fn validated(&self, index: usize) -> Result<Self, Error> {
        let fail = |name, value: T, requirement| Error::InvalidParameter {
            name,
            index: Some(index),
            value: value.to_f64(),
            requirement,
        };
        if !(self.mass.is_finite() && self.mass >= T::zero()) {
            return Err(fail("mass", self.mass, "must be finite and >= 0"));
        }
        require_all_finite("com", Some(index), self.com.iter().copied())?;
        require_all_finite("inertia", Some(index), self.inertia.iter().copied())?;
        let i = &self.inertia;
        let scale = i.amax();
        // A few rounding errors of the largest entry: a tensor rotated in
        // floating point is accepted, a mistyped one is not.
        let tolerance = T::of(64.0) * T::default_epsilon() * scale;
        let asymmetry = (i - i.transpose()).amax();
        if !(asymmetry <= tolerance) {
            return Err(fail(
                "inertia",
                asymmetry,
                "must be symmetric (value: the largest |I_jk − I_kj|)",
            ));
        }
        let inertia = (i + i.transpose()) * T::of(0.5);
        if self.mass == T::zero() && scale > T::zero() {
            return Err(fail(
                "inertia",
                scale,
                "must be zero for a massless body (value: its largest entry)",
            ));
        }
        let e = symmetric_eigenvalues(&inertia);
        let (mut j1, mut j2, mut j3) = (e[0], e[1], e[2]);
        // Sort the three principal moments: J1 ≤ J2 ≤ J3.
        if j1 > j2 {
            core::mem::swap(&mut j1, &mut j2);
        }
        if j2 > j3 {
            core::mem::swap(&mut j2, &mut j3);
        }
        if j1 > j2 {
            core::mem::swap(&mut j1, &mut j2);
        }
        if !(j1 >= -tolerance) {
            return Err(fail(
                "inertia",
                j1,
                "must be positive semi-definite (value: its smallest principal moment)",
            ));
        }
        if !(j1 + j2 - j3 >= -tolerance) {
            return Err(fail(
                "inertia",
                j1 + j2 - j3,
                "principal moments must satisfy the triangle inequality J1 + J2 >= J3 \
                 (value: J1 + J2 − J3)",
            ));
        }
        Ok(Self { inertia, ..*self })
    }
}

/// A spatial rigid-body inertia about a reference point P (RBDA ch. 2), as
/// the mass m, the first moment h = m (c − P) and the rotational inertia Ī
/// about P:
///
/// ```text
/// I = [ Ī      [h]× ]        Ī = I_c + m [c − P]×ᵀ [c − P]×
///     [ [h]×ᵀ  m 1  ]
/// ```
///
/// Inertias about the same point add; a composite body is the sum of its
/// parts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct SpatialInertia<T: Scalar> {
    mass: T,
    first_moment: Vector3<T>,
    rotational: Matrix3<T>,
}

impl<T: Scalar> SpatialInertia<T> {
    #[inline(always)]
    pub(super) fn zero() -> Self {
        Self {
            mass: T::zero(),
            first_moment: Vector3::zeros(),
            rotational: Matrix3::zeros(),
        }
    }

    /// A validated body's inertia about its frame's origin, in its frame's
    /// axes: h = m c, Ī = I_c + m (|c|² 1 − c cᵀ).
    pub(super) fn of_body(body: &Body<T>) -> Self {
        let (m, c) = (body.mass, body.com);
        Self {
            mass: m,
            first_moment: c * m,
            rotational: body.inertia
                + (Matrix3::identity() * c.norm_squared() - c * c.transpose()) * m,
        }
    }

    /// The same inertia with its axes rotated by R (the body's orientation
    /// in the base): h' = R h, Ī' = R Ī Rᵀ.
    #[inline(always)]
    pub(super) fn rotated(&self, r: &nalgebra::Matrix3<T>) -> Self {
        Self {
            mass: self.mass,
            first_moment: r * self.first_moment,
            rotational: r * self.rotational * r.transpose(),
        }
    }

    /// The ten inertial parameters (docs/theory.md §15), in the order
    /// [m, h_x, h_y, h_z, Ī_xx, Ī_xy, Ī_yy, Ī_xz, Ī_yz, Ī_zz].
    pub(super) fn parameters(&self) -> SVector<T, 10> {
        let (h, r) = (&self.first_moment, &self.rotational);
        SVector::from([
            self.mass,
            h[0],
            h[1],
            h[2],
            r[(0, 0)],
            r[(0, 1)],
            r[(1, 1)],
            r[(0, 2)],
            r[(1, 2)],
            r[(2, 2)],
        ])
    }

    /// The inertia whose parameters ([`Self::parameters`]) are the unit
    /// vector e_k: I = Σ_k π_k basis(k), so that any product I m is
    /// Σ_k π_k (basis(k) m), the linearity the regressors are built on.
    /// An off-diagonal parameter sets both of its symmetric entries.
    pub(super) fn basis(k: usize) -> Self {
        let mut unit = Self::zero();
        let mut set = |r: usize, c: usize| {
            unit.rotational[(r, c)] = T::one();
            unit.rotational[(c, r)] = T::one();
        };
        match k {
            0 => unit.mass = T::one(),
            1..=3 => unit.first_moment[k - 1] = T::one(),
            4 => set(0, 0),
            5 => set(0, 1),
            6 => set(1, 1),
            7 => set(0, 2),
            8 => set(1, 2),
            _ => set(2, 2),
        }
        unit
    }

    /// The mass.
    #[inline(always)]
    pub(super) fn mass(&self) -> T {
        self.mass
    }

    /// The first moment h = m (c − P).
    #[inline(always)]
    pub(super) fn first_moment(&self) -> &Vector3<T> {
        &self.first_moment
    }

    /// The rotational inertia Ī about P.
    pub(super) fn rotational(&self) -> &Matrix3<T> {
        &self.rotational
    }

    /// The same inertia about the reference point P + r. With h the first
    /// moment about P and h' = h − m r the one about P + r,
    /// Ī' = Σ m_k [x_k − r]×ᵀ[x_k − r]× = Ī + (m |r|² − 2 h·r) 1 + h rᵀ + r h'ᵀ.
    #[inline(always)]
    pub(super) fn shift(&self, r: &Vector3<T>) -> Self {
        let h = self.first_moment;
        let h_new = h - r * self.mass;
        let diagonal = self.mass * r.norm_squared() - (h.dot(r) + h.dot(r));
        Self {
            mass: self.mass,
            first_moment: h_new,
            rotational: self.rotational
                + Matrix3::identity() * diagonal
                + h * r.transpose()
                + r * h_new.transpose(),
        }
    }

    /// (R I Rᵀ) m without forming R I Rᵀ: m taken into this inertia's axes,
    /// I applied there, the result taken back (four 3×3 products instead of
    /// the rotated inertia's six).
    #[inline(always)]
    pub(super) fn apply_rotated(&self, r: &nalgebra::Matrix3<T>, m: &Motion<T>) -> Force<T> {
        let local = self.apply(&Motion {
            angular: r.tr_mul(&m.angular),
            linear: r.tr_mul(&m.linear),
        });
        Force {
            angular: r * local.angular,
            linear: r * local.linear,
        }
    }

    /// I m for a motion m = (ω, v) about the same point: the momentum
    /// (Ī ω + h × v, m v − h × ω).
    #[inline(always)]
    pub(super) fn apply(&self, m: &Motion<T>) -> Force<T> {
        let h = &self.first_moment;
        Force {
            angular: self.rotational * m.angular + h.cross(&m.linear),
            linear: m.linear * self.mass - h.cross(&m.angular),
        }
    }
}

impl<T: Scalar> Add for SpatialInertia<T> {
    type Output = Self;
    #[inline(always)]
    fn add(self, other: Self) -> Self {
        Self {
            mass: self.mass + other.mass,
            first_moment: self.first_moment + other.first_moment,
            rotational: self.rotational + other.rotational,
        }
    }
}

//! Denavit–Hartenberg tables, mapped onto the joint/origin/axis model.

use nalgebra::{SVector, Vector3};

use super::{Body, Joint, JointKind, JointLimits, SerialArm, Transform};
use crate::Scalar;
use crate::error::{Error, require_all_finite};

/// Which Denavit–Hartenberg convention a table follows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum DhConvention {
    /// The standard (distal) convention of Denavit and Hartenberg, Spong and
    /// Corke: frame i sits on joint i+1's axis at the far end of link i, and
    ///
    /// ```text
    /// ⁱ⁻¹T_i = Rz(θ_i) · Tz(d_i) · Tx(a_i) · Rx(α_i)
    /// ```
    ///
    /// so joint i turns about z_{i−1}.
    Standard,
    /// The modified (proximal) convention of Craig: frame i sits on joint
    /// i's own axis, and
    ///
    /// ```text
    /// ⁱ⁻¹T_i = Rx(α_{i−1}) · Tx(a_{i−1}) · Rz(θ_i) · Tz(d_i)
    /// ```
    ///
    /// so joint i turns about z_i. Row i of the table holds a_{i−1}, α_{i−1},
    /// d_i, θ_i, as Craig prints it.
    Modified,
}

/// One row of a Denavit–Hartenberg table: the link length `a` (m), twist
/// `alpha` (rad), offset `d` (m) and angle `theta` (rad), and the joint's
/// kind. A revolute joint's q adds to θ (so `theta` is its offset at q = 0),
/// a prismatic joint's to d.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DhRow<T: Scalar> {
    /// Link length a, m.
    pub a: T,
    /// Link twist α, rad.
    pub alpha: T,
    /// Link offset d, m (its value at q = 0 for a prismatic joint).
    pub d: T,
    /// Joint angle θ, rad (its value at q = 0 for a revolute joint).
    pub theta: T,
    /// Revolute (q adds to θ) or prismatic (q adds to d).
    pub kind: JointKind,
}

impl<T: Scalar> DhRow<T> {
    /// A revolute joint's row; `theta` is the angle at q = 0.
    pub fn revolute(a: T, alpha: T, d: T, theta: T) -> Self {
        Self {
            a,
            alpha,
            d,
            theta,
            kind: JointKind::Revolute,
        }
    }

    /// A prismatic joint's row; `d` is the offset at q = 0.
    pub fn prismatic(a: T, alpha: T, d: T, theta: T) -> Self {
        Self {
            a,
            alpha,
            d,
            theta,
            kind: JointKind::Prismatic,
        }
    }

    /// The textbook transform ⁱ⁻¹T_i of this row at joint position q, in
    /// `convention` (see [`DhConvention`]).
    pub fn transform(&self, q: T, convention: DhConvention) -> Transform<T> {
        let (theta, d) = self.at(q);
        let rz_tz = Transform::rot_z(theta) * Transform::shift(Vector3::z() * d);
        let tx_rx = Transform::shift(Vector3::x() * self.a) * Transform::rot_x(self.alpha);
        match convention {
            DhConvention::Standard => rz_tz * tx_rx,
            // Tx(a) and Rx(α) commute.
            DhConvention::Modified => tx_rx * rz_tz,
        }
    }

    /// (θ, d) at joint position q.
    fn at(&self, q: T) -> (T, T) {
        match self.kind {
            JointKind::Revolute => (self.theta + q, self.d),
            JointKind::Prismatic => (self.theta, self.d + q),
        }
    }

    fn validated(&self, index: usize) -> Result<Self, Error> {
        for (name, value) in [
            ("a", self.a),
            ("alpha", self.alpha),
            ("d", self.d),
            ("theta", self.theta),
        ] {
            require_all_finite(name, Some(index), [value])?;
        }
        Ok(*self)
    }
}

impl<T: Scalar, const N: usize> SerialArm<T, N> {
    /// A chain from a Denavit–Hartenberg table, one row per joint, with the
    /// bodies' inertial parameters in **DH frame i**, the frame attached to
    /// link i (the frame that moves with joint i): in the modified
    /// convention the frame on joint i's axis, in the standard one the frame
    /// on joint i+1's axis at the link's far end. Gravity is in the base
    /// frame, DH frame 0 for the standard convention.
    ///
    /// Both map onto [`Joint`]s with their axis along the joint frame's z,
    /// so that one Newton–Euler and one composite-rigid-body algorithm serve
    /// both (Tz(d) and Rz(θ) commute, so the motion Rz(q) or Tz(q) can be
    /// moved to the end of Rz(θ) Tz(d)):
    ///
    /// - **Modified**: joint i's origin is Rx(α_{i−1}) Tx(a_{i−1}) Rz(θ_i)
    ///   Tz(d_i); body i's frame is DH frame i; the tip is at DH frame N.
    /// - **Standard**: ⁱ⁻¹T_i = Rz(θ_i) Tz(d_i) · Tx(a_i) Rx(α_i), and only the
    ///   first factor moves with joint i. So joint i's origin is
    ///   Tx(a_{i−1}) Rx(α_{i−1}) Rz(θ_i) Tz(d_i) (just Rz(θ_0) Tz(d_0) for
    ///   i = 0); body i's frame B_i is DH frame i moved back by the row's
    ///   Tx(a_i) Rx(α_i), i.e. DH frame i = B_i · Tx(a_i) Rx(α_i), and each
    ///   body's centre of mass and inertia are carried from DH frame i into
    ///   B_i (c ↦ Rx(α_i) c + a_i x̂, I ↦ Rx(α_i) I Rx(α_i)ᵀ). The tip is set
    ///   to Tx(a_{N−1}) Rx(α_{N−1}), so [`SerialArm::tip_pose`] is DH frame N;
    ///   to add a tool on it, pass `arm.tip() * tool` to
    ///   [`SerialArm::with_tip`].
    ///
    /// [`SerialArm::body_pose`] gives B_i: DH frame i itself in the modified
    /// convention, DH frame i · (Tx(a_i) Rx(α_i))⁻¹ in the standard one.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `"a"`, `"alpha"`, `"d"` or
    /// `"theta"` and the joint for a non-finite entry; otherwise as
    /// [`SerialArm::new`] (a body's error names it as given).
    pub fn from_dh(
        rows: [DhRow<T>; N],
        convention: DhConvention,
        bodies: [Body<T>; N],
        gravity: Vector3<T>,
    ) -> Result<Self, Error> {
        for (i, row) in rows.iter().enumerate() {
            row.validated(i)?;
        }
        let mut bodies = bodies;
        for (i, body) in bodies.iter_mut().enumerate() {
            // Checked as given, so that an error reports the user's values.
            *body = body.validated(i)?;
        }
        let z = Vector3::z();
        let rz_tz =
            |row: &DhRow<T>| Transform::rot_z(row.theta) * Transform::shift(Vector3::z() * row.d);
        let tx_rx =
            |row: &DhRow<T>| Transform::shift(Vector3::x() * row.a) * Transform::rot_x(row.alpha);
        let joints: [Joint<T>; N] = core::array::from_fn(|i| {
            let row = &rows[i];
            let origin = match convention {
                DhConvention::Modified => tx_rx(row) * rz_tz(row),
                DhConvention::Standard if i == 0 => rz_tz(row),
                DhConvention::Standard => tx_rx(&rows[i - 1]) * rz_tz(row),
            };
            Joint {
                kind: row.kind,
                origin,
                axis: z,
            }
        });
        let tip = match convention {
            DhConvention::Modified => Transform::identity(),
            DhConvention::Standard => {
                for (body, row) in bodies.iter_mut().zip(rows.iter()) {
                    let offset = tx_rx(row);
                    let r = offset.rotation();
                    *body = Body::new(
                        body.mass,
                        offset.transform_point(&body.com),
                        r * body.inertia * r.transpose(),
                    );
                }
                rows.last().map_or_else(Transform::identity, tx_rx)
            }
        };
        Ok(Self::from_parts(
            joints,
            bodies,
            gravity,
            SVector::zeros(),
            [JointLimits::unlimited(); N],
        )?
        .with_tip(tip))
    }
}

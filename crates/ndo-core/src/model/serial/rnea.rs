//! The recursive Newton–Euler algorithm (RBDA §5.3, Table 5.1).

use nalgebra::{SVector, Vector3};

use super::SerialArm;
use super::spatial::{Force, Motion};
use crate::Scalar;

impl<T: Scalar, const N: usize> SerialArm<T, N> {
    /// Inverse dynamics: the joint torques (N·m, or N for a prismatic joint)
    /// that give the accelerations q̈ at (q, q̇),
    ///
    /// ```text
    /// τ = M(q) q̈ + C(q, q̇) q̇ + g(q)
    /// ```
    ///
    /// by the recursive Newton–Euler algorithm (RBDA Table 5.1) with the base
    /// accelerating at −g, in O(N), without forming M. The armature adds
    /// its torque diag(armature) q̈.
    pub fn inverse_dynamics(
        &self,
        q: &SVector<T, N>,
        dq: &SVector<T, N>,
        ddq: &SVector<T, N>,
    ) -> SVector<T, N> {
        self.newton_euler(q, dq, Some(ddq), &-self.gravity())
    }

    /// RBDA Table 5.1, with every spatial vector of body i about its joint
    /// point p_i in base axes (`spatial.rs`). Forward, from the base (at rest
    /// at p = 0, accelerating at (0, `base_acceleration`)):
    ///
    /// ```text
    /// v_i = v_{i−1} + S_i q̇_i                                 (shifted to p_i: v' = v + ω × (p_i − p_{i−1}))
    /// a_i = a_{i−1} + S_i q̈_i + v_i × S_i q̇_i
    /// f_i = I_i a_i + v_i ×* I_i v_i                          (Newton–Euler for body i)
    /// ```
    ///
    /// and backward, from the tip:
    ///
    /// ```text
    /// F_i = f_i + F_{i+1}                                     (shifted to p_i: n' = n + (p_{i+1} − p_i) × f)
    /// τ_i = S_i · F_i (+ armature_i q̈_i)
    /// ```
    ///
    /// `base_acceleration` = −g gives the gravity torques with the rest
    /// (a uniformly accelerating base is equivalent to gravity); 0 gives
    /// none. `ddq = None` is q̈ = 0.
    #[inline(always)]
    pub(super) fn newton_euler(
        &self,
        q: &SVector<T, N>,
        dq: &SVector<T, N>,
        ddq: Option<&SVector<T, N>>,
        base_acceleration: &Vector3<T>,
    ) -> SVector<T, N> {
        let frames = self.frames(q);
        let mut forces = [Force::zero(); N];
        let mut v = Motion::zero();
        let mut a = Motion {
            angular: Vector3::zeros(),
            linear: *base_acceleration,
        };
        let mut previous = Vector3::zeros();
        for (i, frame) in frames.iter().enumerate() {
            let r = frame.position - previous;
            previous = frame.position;
            v = self.plus_joint_velocity(i, &v.shift(&r), &frame.axis, dq[i]);
            // v × S_i q̇_i, with v already including joint i (S_i × S_i = 0).
            a = a.shift(&r) + self.cross_joint(i, &v, &frame.axis) * dq[i];
            if let Some(ddq) = ddq {
                a = self.plus_joint_velocity(i, &a, &frame.axis, ddq[i]);
            }
            forces[i] = self.inertias[i].newton_euler_rotated(&frame.rotation, &a, &v);
        }
        self.project_backward(&frames, &forces, ddq)
    }

    /// g(q): the Newton–Euler algorithm with q̇ = q̈ = 0, where every body
    /// accelerates with the base at −g, so f_i = I_i (0, −g) = (−h_i × g,
    /// −m_i g) with h_i body i's first moment about p_i, and no inertia
    /// needs rotating.
    #[inline(always)]
    pub(super) fn gravity_torque(&self, q: &SVector<T, N>) -> SVector<T, N> {
        let frames = self.frames(q);
        let g = self.gravity();
        let mut forces = [Force::zero(); N];
        for (i, frame) in frames.iter().enumerate() {
            let body = &self.inertias[i];
            let h = frame.rotation * body.first_moment();
            forces[i] = Force {
                angular: g.cross(&h),
                linear: g * -body.mass(),
            };
        }
        self.project_backward(&frames, &forces, None)
    }

    /// The backward pass: accumulates the bodies' forces from the tip to the
    /// base, each about its joint point, and projects them on the joints.
    #[inline(always)]
    fn project_backward(
        &self,
        frames: &[super::chain::Frame<T>; N],
        forces: &[Force<T>; N],
        ddq: Option<&SVector<T, N>>,
    ) -> SVector<T, N> {
        let mut tau = SVector::zeros();
        let mut total = Force::zero();
        let mut next = frames[N - 1].position;
        for i in (0..N).rev() {
            let frame = &frames[i];
            total = total.shift(&(frame.position - next)) + forces[i];
            next = frame.position;
            tau[i] = self.project(i, &frame.axis, &total);
            if let Some(ddq) = ddq {
                tau[i] += self.armature()[i] * ddq[i];
            }
        }
        tau
    }
}

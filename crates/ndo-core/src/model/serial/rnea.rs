//! The recursive Newton–Euler algorithm (RBDA §5.3, Table 5.1).

use nalgebra::{SVector, Vector3};

use super::SerialArm;
use super::aligned::{add, cross, rz_t};
use super::joint::JointKind;
use super::spatial::Force;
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

    /// RBDA Table 5.1 in the joint-aligned frames of `aligned.rs` (body i's
    /// spatial vectors about its origin p_i in its own axes, where
    /// S_i = e_z and the inertia I_i is constant). Forward, from the base (at
    /// rest, accelerating at (0, `base_acceleration`)), with X_i the motion
    /// transform from body i−1's frame to body i's (`motion_in_child`):
    ///
    /// ```text
    /// v_i = X_i v_{i−1} + S_i q̇_i
    /// a_i = X_i a_{i−1} + S_i q̈_i + v_i × S_i q̇_i
    /// f_i = I_i a_i + v_i ×* I_i v_i                          (Newton–Euler for body i)
    /// ```
    ///
    /// and backward, from the tip (`force_in_parent`):
    ///
    /// ```text
    /// F_i = f_i + X_{i+1}ᵀ F_{i+1}
    /// τ_i = S_i · F_i (+ armature_i q̈_i)
    /// ```
    ///
    /// `base_acceleration` = −g gives the gravity torques with the rest
    /// (a uniformly accelerating base is equivalent to gravity); 0 gives
    /// none. `ddq = None` is q̈ = 0. The base's acceleration is the same at
    /// every point (it does not turn), so it enters B_0 by rotation alone.
    #[inline(always)]
    pub(super) fn newton_euler(
        &self,
        q: &SVector<T, N>,
        dq: &SVector<T, N>,
        ddq: Option<&SVector<T, N>>,
        base_acceleration: &Vector3<T>,
    ) -> SVector<T, N> {
        if self.aligned.revolute_only {
            self.newton_euler_of::<true>(q, dq, ddq, base_acceleration)
        } else {
            self.newton_euler_of::<false>(q, dq, ddq, base_acceleration)
        }
    }

    /// [`Self::newton_euler`], every joint taken as revolute if `REVOLUTE`.
    #[inline(always)]
    fn newton_euler_of<const REVOLUTE: bool>(
        &self,
        q: &SVector<T, N>,
        dq: &SVector<T, N>,
        ddq: Option<&SVector<T, N>>,
        base_acceleration: &Vector3<T>,
    ) -> SVector<T, N> {
        let links = &self.aligned.links;
        let zero = [T::zero(); 3];
        let (mut w, mut v) = (zero, zero);
        let (mut dw, mut dv) = (zero, self.aligned.in_first_frame(base_acceleration));
        let mut forward = [(zero, zero, (T::zero(), T::zero())); N];
        for (i, (body, link)) in forward.iter_mut().zip(links).enumerate() {
            let turn = link.turn::<REVOLUTE>(q[i]);
            if i == 0 {
                dv = rz_t(turn.0, turn.1, &dv);
            } else {
                (w, v) = link.motion_in_child::<REVOLUTE>(turn, q[i], &w, &v);
                (dw, dv) = link.motion_in_child::<REVOLUTE>(turn, q[i], &dw, &dv);
            }
            let (rate, accel) = (dq[i], ddq.map_or(T::zero(), |a| a[i]));
            // v_i × S_i q̇_i: (ω × e_z, v × e_z) q̇ for a revolute joint,
            // (0, ω × e_z) q̇ for a prismatic one, with ω × e_z = (ω_y, −ω_x, 0).
            match link.kind::<REVOLUTE>() {
                JointKind::Revolute => {
                    w[2] += rate;
                    dw = [dw[0] + rate * w[1], dw[1] - rate * w[0], dw[2] + accel];
                    dv = [dv[0] + rate * v[1], dv[1] - rate * v[0], dv[2]];
                }
                JointKind::Prismatic => {
                    v[2] += rate;
                    dv = [dv[0] + rate * w[1], dv[1] - rate * w[0], dv[2] + accel];
                }
            }
            // v ×* (n, f) = (ω × n + v × f, ω × f) for the momentum (n, f).
            let (hn, hf) = link.momentum(&w, &v);
            let (an, af) = link.momentum(&dw, &dv);
            let n = add(&add(&an, &cross(&w, &hn)), &cross(&v, &hf));
            let f = add(&af, &cross(&w, &hf));
            *body = (n, f, turn);
        }
        let mut tau = SVector::zeros();
        let Some(&(mut n, mut f, _)) = forward.last() else {
            return tau;
        };
        for i in (0..N).rev() {
            let (link, turn) = (&links[i], forward[i].2);
            tau[i] = match link.kind::<REVOLUTE>() {
                JointKind::Revolute => n[2],
                JointKind::Prismatic => f[2],
            };
            if let Some(ddq) = ddq {
                tau[i] += self.armature()[i] * ddq[i];
            }
            if i == 0 {
                break;
            }
            let (n_up, f_up) = link.force_in_parent::<REVOLUTE>(turn, q[i], &n, &f);
            let parent = &forward[i - 1];
            n = add(&parent.0, &n_up);
            f = add(&parent.1, &f_up);
        }
        tau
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

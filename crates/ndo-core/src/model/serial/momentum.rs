//! Cᵀ(q, q̇) q̇ = ∂T/∂q by an O(N) recursion on the subtree momenta.

use nalgebra::SVector;

use super::SerialArm;
use super::aligned::{add, rz_t};
use super::joint::JointKind;
use super::spatial::{Force, Motion};
use crate::Scalar;

impl<T: Scalar, const N: usize> SerialArm<T, N> {
    /// Cᵀ(q, q̇) q̇, with C from the Christoffel symbols, as the gradient of
    /// the kinetic energy T = ½ q̇ᵀ M(q) q̇:
    ///
    /// ```text
    /// Cᵀ q̇ = ∂T/∂q
    /// ```
    ///
    /// (Lagrange: d/dt(M q̇) = Ṁ q̇ + M q̈ = τ + d + ∂T/∂q − g, and
    /// Ṁ = C + Cᵀ turns M q̈ + C q̇ + g = τ + d into the same with Cᵀ q̇.)
    ///
    /// **Derivation.** In fixed (spatial) coordinates, T = ½ Σ_j v_j · I_j v_j
    /// plus the armature's ½ Σ a_i q̇_i², which does not depend on q.
    /// Changing q_i moves bodies j ≥ i rigidly along the screw S_i, which
    /// turns everything fixed to them, S_k (k ≥ i) included:
    ///
    /// ```text
    /// ∂S_k/∂q_i = S_i × S_k,   ∂v_j/∂q_i = S_i × (v_j − v_i),   ∂I_j/∂q_i = S_i ×* I_j − I_j S_i×
    /// ```
    ///
    /// (v_j − v_{i−1} = Σ_{i≤k≤j} S_k q̇_k and S_i × S_i = 0). With
    /// m · (s ×* f) = −(s × m) · f, the inertia term gives −(S_i × v_j) · I_j v_j,
    /// which cancels the v_j part of the velocity term, leaving
    ///
    /// ```text
    /// ∂T/∂q_i = Σ_{j≥i} (I_j v_j) · (v_i × S_i) = (v_i × S_i) · H_i,    H_i = Σ_{j≥i} I_j v_j
    /// ```
    ///
    /// where v_i × S_i = Ṡ_i and H_i is the momentum of the subtree at joint
    /// i. So one forward pass (v_i, the body momenta I_i v_i) and one backward
    /// pass (H_i = I_i v_i + H_{i+1}, shifted to p_i like a force) give all N
    /// components, without forming M or C.
    #[inline(always)]
    pub(super) fn kinetic_energy_gradient(
        &self,
        q: &SVector<T, N>,
        dq: &SVector<T, N>,
    ) -> SVector<T, N> {
        let frames = self.frames(q);
        let mut momenta = [Force::zero(); N];
        let mut rates = [Motion::zero(); N];
        let mut v = Motion::zero();
        let mut previous = frames[0].position;
        for (i, frame) in frames.iter().enumerate() {
            let shifted = v.shift(&(frame.position - previous));
            v = self.plus_joint_velocity(i, &shifted, &frame.axis, dq[i]);
            previous = frame.position;
            rates[i] = self.cross_joint(i, &v, &frame.axis);
            momenta[i] = self.inertias[i].apply_rotated(&frame.rotation, &v);
        }
        let mut out = SVector::zeros();
        let mut subtree = Force::zero();
        let mut next = frames[N - 1].position;
        for i in (0..N).rev() {
            let p = frames[i].position;
            subtree = subtree.shift(&(p - next)) + momenta[i];
            next = p;
            out[i] = rates[i].dot(&subtree);
        }
        out
    }

    /// P = M(q) q̇ and β = g(q) − Cᵀ(q, q̇) q̇ in one forward and one backward
    /// pass, without forming M: with H_i the subtree momentum above and C_i
    /// the subtree's first moment Σ_{j≥i} m_j (c_j − p_i) (both about p_i),
    ///
    /// ```text
    /// P_i = S_i · H_i + armature_i q̇_i,   (Cᵀ q̇)_i = (v_i × S_i) · H_i,
    /// g_i = a_i · (g × C_i) (revolute),   g_i = −M_i a_i · g (prismatic)
    /// ```
    ///
    /// (P_i = ∂T/∂q̇_i, and a unit q̇_i moves bodies i … N−1 along S_i; the
    /// subtree's weight is (C_i × g, M_i g) about p_i). Everything is in
    /// the joint-aligned frames of `aligned.rs`, where S_i = e_z (angular
    /// for a revolute joint, linear for a prismatic one) and the inertias
    /// are constant: forward, with E_i, p_i(q) from body i−1's frame to
    /// body i's,
    ///
    /// ```text
    /// ω_i = E_iᵀ ω_{i−1} (+ q̇_i e_z),   v_i = E_iᵀ (v_{i−1} + ω_{i−1} × p_i(q)) (+ q̇_i e_z),
    /// g in B_i = E_iᵀ (g in B_{i−1}),   I_i v_i = (Ī_i ω_i + h_i × v_i, m_i v_i − h_i × ω_i)
    /// ```
    ///
    /// and backward, H_{i−1} = I_{i−1} v_{i−1} + (E_i n + p_i × E_i f, E_i f)
    /// for H_i = (n, f), C_{i−1} = h_{i−1} + E_i C_i + M_i p_i(q).
    #[inline(always)]
    pub(super) fn momentum_and_drift_pass(
        &self,
        q: &SVector<T, N>,
        dq: &SVector<T, N>,
    ) -> (SVector<T, N>, SVector<T, N>) {
        if self.aligned.revolute_only {
            self.momentum_and_drift_of::<true>(q, dq)
        } else {
            self.momentum_and_drift_of::<false>(q, dq)
        }
    }

    /// [`Self::momentum_and_drift_pass`], every joint taken as revolute if
    /// `REVOLUTE`.
    #[inline(always)]
    fn momentum_and_drift_of<const REVOLUTE: bool>(
        &self,
        q: &SVector<T, N>,
        dq: &SVector<T, N>,
    ) -> (SVector<T, N>, SVector<T, N>) {
        let links = &self.aligned.links;
        let zero = [T::zero(); 3];
        let (mut w, mut v, mut g) = (zero, zero, self.aligned.gravity);
        // Filled in place by a loop: `array::from_fn` built the array in a
        // temporary and copied it out (callgrind: a memcpy per call).
        let mut forward = [Body {
            turn: (T::zero(), T::zero()),
            w: zero,
            v: zero,
            g: zero,
            n: zero,
            f: zero,
        }; N];
        for (i, (body, link)) in forward.iter_mut().zip(links).enumerate() {
            let turn = link.turn::<REVOLUTE>(q[i]);
            if i == 0 {
                // The base is at rest, and B_0 is reached from it by Rz(q_0)
                // after the fixed rotation already applied to g.
                g = rz_t(turn.0, turn.1, &g);
            } else {
                (w, v) = link.motion_in_child::<REVOLUTE>(turn, q[i], &w, &v);
                g = link.child_coords(turn.0, turn.1, &g);
            }
            match link.kind::<REVOLUTE>() {
                JointKind::Revolute => w[2] += dq[i],
                JointKind::Prismatic => v[2] += dq[i],
            }
            let (n, f) = link.momentum(&w, &v);
            *body = Body {
                turn,
                w,
                v,
                g,
                n,
                f,
            };
        }
        let mut momentum = SVector::zeros();
        let mut drift = SVector::zeros();
        let (Some(last), Some(last_link)) = (forward.last(), links.last()) else {
            return (momentum, drift);
        };
        let (mut n, mut f) = (last.n, last.f);
        let mut moment = last_link.first_moment;
        for i in (0..N).rev() {
            let (body, link) = (&forward[i], &links[i]);
            let (w, v, g) = (&body.w, &body.v, &body.g);
            let (along, weight, rate) = match link.kind::<REVOLUTE>() {
                JointKind::Revolute => (
                    n[2],
                    g[0] * moment[1] - g[1] * moment[0],
                    (w[1] * n[0] - w[0] * n[1]) + (v[1] * f[0] - v[0] * f[1]),
                ),
                JointKind::Prismatic => {
                    (f[2], -(link.carried_mass * g[2]), w[1] * f[0] - w[0] * f[1])
                }
            };
            momentum[i] = along + self.armature()[i] * dq[i];
            drift[i] = weight - rate;
            if i == 0 {
                break;
            }
            let parent = &forward[i - 1];
            if link.kind::<REVOLUTE>() == JointKind::Prismatic {
                // E (C + q M e_z): the slide carries the subtree's mass.
                moment[2] += q[i] * link.carried_mass;
            }
            let (n_up, f_up) = link.force_in_parent::<REVOLUTE>(body.turn, q[i], &n, &f);
            let m_up = link.parent_coords(body.turn.0, body.turn.1, &moment);
            n = add(&parent.n, &n_up);
            f = add(&parent.f, &f_up);
            moment = add(&add(&links[i - 1].first_moment, &m_up), &link.carried_shift);
        }
        (momentum, drift)
    }
}

/// What the momentum pass keeps of body i for the way back, in B_i: the
/// joint's (cos, sin), ω_i, v_i, gravity, and the body's momentum (n, f).
#[derive(Clone, Copy)]
struct Body<T: Scalar> {
    turn: (T, T),
    w: [T; 3],
    v: [T; 3],
    g: [T; 3],
    n: [T; 3],
    f: [T; 3],
}

//! Cᵀ(q, q̇) q̇ = ∂T/∂q by an O(N) recursion on the subtree momenta.

use nalgebra::SVector;

use super::SerialArm;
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
    /// pass, without forming M: with H_i the subtree momentum above and G_i
    /// the subtree's weight wrench (both about p_i, accumulated like forces),
    ///
    /// ```text
    /// P_i = S_i · H_i + armature_i q̇_i,   (Cᵀ q̇)_i = (v_i × S_i) · H_i,   g_i = S_i · G_i
    /// ```
    ///
    /// (P_i = ∂T/∂q̇_i, and a unit q̇_i moves bodies i … N−1 along S_i).
    #[inline(always)]
    pub(super) fn momentum_and_drift_pass(
        &self,
        q: &SVector<T, N>,
        dq: &SVector<T, N>,
    ) -> (SVector<T, N>, SVector<T, N>) {
        let frames = self.frames(q);
        let g = *self.gravity();
        let mut momenta = [Force::zero(); N];
        let mut weights = [Force::zero(); N];
        let mut rates = [Motion::zero(); N];
        let mut v = Motion::zero();
        let mut previous = frames[0].position;
        for (i, frame) in frames.iter().enumerate() {
            let shifted = v.shift(&(frame.position - previous));
            v = self.plus_joint_velocity(i, &shifted, &frame.axis, dq[i]);
            previous = frame.position;
            rates[i] = self.cross_joint(i, &v, &frame.axis);
            let body = &self.inertias[i];
            momenta[i] = body.apply_rotated(&frame.rotation, &v);
            weights[i] = Force {
                angular: g.cross(&(frame.rotation * body.first_moment())),
                linear: g * -body.mass(),
            };
        }
        let mut momentum = SVector::zeros();
        let mut drift = SVector::zeros();
        let mut subtree = Force::zero();
        let mut weight = Force::zero();
        let mut next = frames[N - 1].position;
        for i in (0..N).rev() {
            let frame = &frames[i];
            let r = frame.position - next;
            next = frame.position;
            subtree = subtree.shift(&r) + momenta[i];
            weight = weight.shift(&r) + weights[i];
            momentum[i] = self.project(i, &frame.axis, &subtree) + self.armature()[i] * dq[i];
            drift[i] = self.project(i, &frame.axis, &weight) - rates[i].dot(&subtree);
        }
        (momentum, drift)
    }
}

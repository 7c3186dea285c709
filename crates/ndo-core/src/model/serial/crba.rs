//! The composite-rigid-body algorithm (RBDA §6.2, Table 6.2).

use nalgebra::{SMatrix, SVector};

use super::SerialArm;
use super::body::SpatialInertia;
use crate::Scalar;

impl<T: Scalar, const N: usize> SerialArm<T, N> {
    /// M(q) by RBDA Table 6.2 for a chain, with every spatial quantity about
    /// a joint point in base axes (`spatial.rs`). Backward from the tip, the
    /// composite inertia of bodies i … N−1 about p_i and the column it gives:
    ///
    /// ```text
    /// I^c_i = I_i + I^c_{i+1}        (I^c_{i+1} shifted from p_{i+1} to p_i)
    /// F = I^c_i S_i,    M_ii = S_i · F + armature_i
    /// for k = i−1 … 0:  F shifted to p_k,  M_ki = M_ik = S_k · F
    /// ```
    ///
    /// (M_ki = S_kᵀ I^c_i S_i: a unit motion of joint i moves bodies i … N−1
    /// rigidly, and S_k measures the force their momentum exerts on joint k.)
    /// Shifting F from p_{k+1} to p_k costs one cross product, so M costs
    /// N(N+1)/2 of them beyond the kinematics.
    #[inline(always)]
    pub(super) fn composite_rigid_body(&self, q: &SVector<T, N>) -> SMatrix<T, N, N> {
        let frames = self.frames(q);
        let mut m = SMatrix::zeros();
        let mut composite = SpatialInertia::zero();
        let mut next = frames[N - 1].position;
        for i in (0..N).rev() {
            let frame = &frames[i];
            composite = composite.shift(&(frame.position - next))
                + self.inertias[i].rotated(&frame.rotation);
            next = frame.position;
            let mut force = composite.apply(&self.subspace(i, &frame.axis));
            m[(i, i)] = self.project(i, &frame.axis, &force) + self.armature()[i];
            for k in (0..i).rev() {
                force = force.shift(&(frames[k].position - frames[k + 1].position));
                let mki = self.project(k, &frames[k].axis, &force);
                m[(k, i)] = mki;
                m[(i, k)] = mki;
            }
        }
        m
    }
}

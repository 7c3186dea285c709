//! Rigorous, configuration-free bounds on λmax(M(q)) and |xᵀ Ṁ(q, q̇) x| of
//! a serial chain, from its geometry alone (docs/theory.md §10).
//!
//! With body b's Jacobians J_v (its centre of mass) and J_ω,
//!
//! ```text
//! xᵀ M x  = Σ_b m_b |J_v x|² + (J_ω x)ᵀ I_b (J_ω x) + Σ_i a_i x_i²
//! xᵀ Ṁ x  = Σ_b 2 m_b (J_v x)·(J̇_v x) + 2 (J_ω x)ᵀ I_b (J̇_ω x) + (J_ω x)ᵀ İ_b (J_ω x)
//! ```
//!
//! and every column norm is bounded without knowing q: rotations keep
//! lengths, so the distance from joint j's axis point to body b's centre of
//! mass is at most L_jb = Σ_{k=j+1..b} (|t_k| + travel_k) + |c_b| (t_k joint
//! k's origin offset, travel_k a prismatic joint's largest |q_k|). With
//! Ω_{<j} = Σ_{revolute i<j} |q̇_i| (how fast joint j's axis can turn) the
//! column bounds are, for joint j ≤ b,
//!
//! ```text
//! revolute j:  |J_v e_j| ≤ L_jb,   |J_ω e_j| ≤ 1,   |J̇_ω e_j| ≤ Ω_{<j},
//!              |J̇_v e_j| ≤ 2 Ω_{<j} L_jb + Σ_{i=j..b} (revolute: |q̇_i| L_ib, prismatic: |q̇_i|)
//! prismatic j: |J_v e_j| ≤ 1,      J_ω e_j = 0,      |J̇_v e_j| ≤ Ω_{<j}
//! ```
//!
//! so that |xᵀ Ṁ x| ≤ |x|ᵀ P |x| and xᵀ M x ≤ |x|ᵀ P_M |x| for matrices P,
//! P_M with non-negative entries, whose largest eigenvalue then bounds the
//! quadratic form over unit x (Perron–Frobenius). The bounds are loose (they
//! assume every link points the worst way at once) but hold for every q and
//! every q̇ in the box: they are what a guarantee can rest on, beside the
//! sampled values that show how much of the bound is real.

use nalgebra::{SMatrix, SVector};

use super::{JointKind, SerialArm};
use crate::Scalar;
use crate::numerics::symmetric_eigen::symmetric_extremes;

impl<T: Scalar, const N: usize> SerialArm<T, N> {
    /// The largest |q| a prismatic joint can reach (∞ if its limits are),
    /// zero for a revolute joint.
    fn travel(&self, k: usize) -> T {
        match self.joints()[k].kind {
            JointKind::Revolute => T::zero(),
            JointKind::Prismatic => {
                let l = &self.limits()[k];
                l.lower.abs().max(l.upper.abs())
            }
        }
    }

    /// L_jb: a bound on the distance from joint j's point to body b's centre
    /// of mass, for j ≤ b.
    fn reach(&self, j: usize, b: usize) -> T {
        let mut sum = self.bodies()[b].com.norm();
        for k in j + 1..=b {
            sum += self.joints()[k].origin.translation().norm() + self.travel(k);
        }
        sum
    }

    fn is_revolute(&self, i: usize) -> bool {
        self.joints()[i].kind == JointKind::Revolute
    }

    /// ‖I_c‖ of body b: the largest principal moment.
    fn largest_moment(&self, b: usize) -> T {
        symmetric_extremes(&self.bodies()[b].inertia)
            .1
            .max(T::zero())
    }

    /// A bound on λmax(M(q)) that holds for every q within the limits (∞ if
    /// a prismatic joint is unlimited): λmax(P_M) of the module's
    /// documentation, armature included.
    pub fn inertia_bound(&self) -> T {
        let mut p = SMatrix::<T, N, N>::from_diagonal(self.armature());
        for b in 0..N {
            let (a, g) = self.column_bounds(b);
            p += a * a.transpose() * self.bodies()[b].mass
                + g * g.transpose() * self.largest_moment(b);
        }
        largest_eigenvalue(&p)
    }

    /// A bound on |xᵀ Ṁ(q, q̇) x| / |x|² (so on every |λ(Ṁ)|) that holds for
    /// every q within the limits and every |q̇_i| ≤ `dq_max[i]`: λmax(P) of
    /// the module's documentation. ∞ if a prismatic joint is unlimited or a
    /// speed is infinite.
    pub fn inertia_rate_bound(&self, dq_max: &SVector<T, N>) -> T {
        let v = dq_max.abs();
        let mut p = SMatrix::<T, N, N>::zeros();
        for b in 0..N {
            let (a, g) = self.column_bounds(b);
            let mut a_dot = SVector::<T, N>::zeros();
            let mut g_dot = SVector::<T, N>::zeros();
            for j in 0..=b {
                let turning = self.axis_turn_rate(j, &v);
                if self.is_revolute(j) {
                    let mut r_dot = turning * self.reach(j, b);
                    for i in j..=b {
                        r_dot += if self.is_revolute(i) {
                            v[i] * self.reach(i, b)
                        } else {
                            v[i]
                        };
                    }
                    a_dot[j] = turning * self.reach(j, b) + r_dot;
                    g_dot[j] = turning;
                } else {
                    a_dot[j] = turning;
                }
            }
            let spin = self.axis_turn_rate(b + 1, &v);
            let moment = self.largest_moment(b);
            let mass = self.bodies()[b].mass;
            p += (a * a_dot.transpose() + a_dot * a.transpose()) * mass
                + (g * g_dot.transpose() + g_dot * g.transpose()) * moment
                + g * g.transpose() * (T::of(2.0) * spin * moment);
        }
        largest_eigenvalue(&p)
    }

    /// Ω_{<j}: the sum of the revolute speeds before joint j.
    fn axis_turn_rate(&self, j: usize, v: &SVector<T, N>) -> T {
        (0..j.min(N))
            .filter(|&i| self.is_revolute(i))
            .fold(T::zero(), |acc, i| acc + v[i])
    }

    /// Body b's column bounds of J_v and J_ω (zero beyond joint b).
    fn column_bounds(&self, b: usize) -> (SVector<T, N>, SVector<T, N>) {
        let mut a = SVector::<T, N>::zeros();
        let mut g = SVector::<T, N>::zeros();
        for j in 0..=b {
            if self.is_revolute(j) {
                a[j] = self.reach(j, b);
                g[j] = T::one();
            } else {
                a[j] = T::one();
            }
        }
        (a, g)
    }
}

/// λmax of a symmetric matrix with non-negative entries; ∞ if an entry is
/// not finite.
fn largest_eigenvalue<T: Scalar, const N: usize>(p: &SMatrix<T, N, N>) -> T {
    if !p.iter().all(|x| x.is_finite()) {
        return T::one() / T::zero();
    }
    symmetric_extremes(p).1
}

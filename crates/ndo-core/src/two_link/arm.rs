//! The two-link planar arm of the paper.

use nalgebra::{Matrix2, SMatrix, SVector, Vector2};

use crate::Scalar;
use crate::error::{Error, require_finite, require_non_negative, require_positive};
use crate::model::{Arm, InertiaBounds};

/// How many θ2 values in [0, π] the stability sweep visits. J depends on θ
/// only through cos θ2, so this covers its whole range (1° spacing).
const CONFIGURATION_SAMPLES: usize = 181;

/// Physical parameters of a two-link arm, in SI units.
///
/// θ1 is measured from the horizontal, θ2 relative to link 1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkParameters<T> {
    /// Mass of link 1, kg.
    pub m1: T,
    /// Mass of link 2 (with any tip load), kg.
    pub m2: T,
    /// Length of link 1 (joint 1 to joint 2), m.
    pub l1: T,
    /// Distance from joint 1 to the centre of mass of link 1, m.
    pub lc1: T,
    /// Distance from joint 2 to the centre of mass of link 2, m.
    pub lc2: T,
    /// Inertia of link 1 about its centre of mass, kg·m².
    pub i1: T,
    /// Inertia of link 2 about its centre of mass, kg·m².
    pub i2: T,
    /// Rotor inertia of motor 1 reflected to joint 1 (gear ratio squared
    /// times rotor inertia), kg·m².
    pub a1: T,
    /// Rotor inertia of motor 2 reflected to joint 2, kg·m².
    pub a2: T,
    /// Gravitational acceleration, m/s²; 0 for an arm moving in a horizontal
    /// plane.
    pub g: T,
}

impl LinkParameters<f64> {
    /// The default arm's links: a small laboratory arm, see
    /// `TwoLinkArm::default()`.
    pub const DEFAULT: Self = Self {
        m1: 1.2,
        m2: 0.8,
        l1: 0.30,
        lc1: 0.15,
        lc2: 0.125,
        // Uniform rods: I = m L² / 12 with L1 = 0.30 m and L2 = 0.25 m.
        i1: 1.2 * 0.30 * 0.30 / 12.0,
        i2: 0.8 * 0.25 * 0.25 / 12.0,
        // A 2e-6 kg·m² rotor behind a 50:1 gearbox.
        a1: 2.0e-6 * 50.0 * 50.0,
        a2: 2.0e-6 * 50.0 * 50.0,
        g: 0.0,
    };
}

/// Two-link arm with inertia parameters j1, j2, j3, x and gravity
/// coefficients g1, g2.
///
/// ```text
/// J(θ) = [ j1 + 2x cos θ2   j2 + x cos θ2 ]                     (15)
///        [ j2 + x cos θ2    j3            ]
/// G(θ, θ̇) = [ −x sin θ2 (2 θ̇1 θ̇2 + θ̇2²) + g1 cos θ1 + g2 cos(θ1 + θ2) ]
///           [  x sin θ2 θ̇1²                + g2 cos(θ1 + θ2) ]
/// ```
///
/// Construction guarantees that J(θ) is positive definite for every θ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwoLinkArm<T> {
    j1: T,
    j2: T,
    j3: T,
    x: T,
    g1: T,
    g2: T,
}

impl<T: Scalar> TwoLinkArm<T> {
    /// An arm from its inertia parameters (eq. 15) and gravity coefficients.
    ///
    /// J(θ) = `[[1,1],[0,1]]` J̄(θ) `[[1,0],[1,1]]` (eq. 20) is congruent to J̄(θ)
    /// (eq. 21), whose diagonal is constant and whose off-diagonal entry
    /// b(θ2) = j2 − j3 + x cos θ2 has |b| ≤ |j2 − j3| + |x|. So J(θ) is
    /// positive definite for every θ iff j3 > 0, j1 − 2 j2 + j3 > 0 and
    /// (j1 − 2 j2 + j3) j3 > (|j2 − j3| + |x|)².
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a non-finite value,
    /// [`Error::NotPositiveDefinite`] when a condition above fails (with a
    /// margin of a few rounding errors, so a numerically singular J is refused).
    pub fn new(j1: T, j2: T, j3: T, x: T, g1: T, g2: T) -> Result<Self, Error> {
        require_finite("j1", j1)?;
        require_finite("j2", j2)?;
        require_finite("j3", j3)?;
        require_finite("x", x)?;
        require_finite("g1", g1)?;
        require_finite("g2", g2)?;
        if j3 <= T::zero() {
            return Err(Error::NotPositiveDefinite {
                condition: "j3 > 0",
                margin: j3.to_f64(),
            });
        }
        let a = j1 - (j2 + j2) + j3;
        if a <= T::zero() {
            return Err(Error::NotPositiveDefinite {
                condition: "j1 - 2 j2 + j3 > 0",
                margin: a.to_f64(),
            });
        }
        let b_max = (j2 - j3).abs() + x.abs();
        let product = a * j3;
        let margin = product - b_max * b_max;
        // Below this the determinant is lost in rounding and J⁻¹ is noise.
        let resolution = T::of(64.0) * T::default_epsilon() * product;
        if !(margin > resolution) {
            return Err(Error::NotPositiveDefinite {
                condition: "(j1 - 2 j2 + j3) j3 > (|j2 - j3| + |x|)^2",
                margin: margin.to_f64(),
            });
        }
        Ok(Self {
            j1,
            j2,
            j3,
            x,
            g1,
            g2,
        })
    }

    /// An arm from its physical links.
    ///
    /// With θ1 from the horizontal and θ2 relative to link 1, the centre of
    /// mass of link 2 moves with speed² = l1² θ̇1² + lc2² (θ̇1 + θ̇2)² +
    /// 2 l1 lc2 cos θ2 θ̇1 (θ̇1 + θ̇2). Adding the links' rotations
    /// (I1 θ̇1², I2 (θ̇1 + θ̇2)²) and the rotors (a1 θ̇1², a2 θ̇2²), the kinetic
    /// energy is ½ θ̇ᵀ J(θ) θ̇ with J as in (15) and
    ///
    /// ```text
    /// j1 = m1 lc1² + m2 (l1² + lc2²) + I1 + I2 + a1
    /// j2 = m2 lc2² + I2
    /// j3 = m2 lc2² + I2 + a2
    /// x  = m2 l1 lc2
    /// ```
    ///
    /// The potential energy g (m1 lc1 + m2 l1) sin θ1 + g m2 lc2 sin(θ1 + θ2)
    /// gives the gravity torques g1 cos θ1 + g2 cos(θ1 + θ2) and g2 cos(θ1 + θ2)
    /// with g1 = (m1 lc1 + m2 l1) g and g2 = m2 lc2 g. The Coriolis terms in G
    /// follow from Lagrange's equations with ∂J11/∂θ2 = −2x sin θ2 and
    /// ∂J12/∂θ2 = −x sin θ2. (Each rotor is taken to spin with its own joint
    /// only; the gyroscopic coupling of rotor 2 with link 1 is neglected.)
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a negative or non-finite mass, length or
    /// inertia, a non-positive m2 or l1, or a non-finite g; then as [`Self::new`].
    pub fn from_links(p: &LinkParameters<T>) -> Result<Self, Error> {
        require_non_negative("m1", p.m1)?;
        require_positive("m2", p.m2)?;
        require_positive("l1", p.l1)?;
        require_non_negative("lc1", p.lc1)?;
        require_non_negative("lc2", p.lc2)?;
        require_non_negative("i1", p.i1)?;
        require_non_negative("i2", p.i2)?;
        require_non_negative("a1", p.a1)?;
        require_non_negative("a2", p.a2)?;
        require_finite("g", p.g)?;
        let arm = Self::from_links_unchecked(p);
        Self::new(arm.j1, arm.j2, arm.j3, arm.x, arm.g1, arm.g2)
    }

    /// The formulas of [`Self::from_links`], without validation.
    fn from_links_unchecked(p: &LinkParameters<T>) -> Self {
        let link2 = p.m2 * p.lc2 * p.lc2 + p.i2;
        Self {
            j1: p.m1 * p.lc1 * p.lc1 + p.m2 * (p.l1 * p.l1 + p.lc2 * p.lc2) + p.i1 + p.i2 + p.a1,
            j2: link2,
            j3: link2 + p.a2,
            x: p.m2 * p.l1 * p.lc2,
            g1: (p.m1 * p.lc1 + p.m2 * p.l1) * p.g,
            g2: p.m2 * p.lc2 * p.g,
        }
    }

    /// Inertia parameter j1, kg·m².
    pub fn j1(&self) -> T {
        self.j1
    }
    /// Inertia parameter j2, kg·m².
    pub fn j2(&self) -> T {
        self.j2
    }
    /// Inertia parameter j3, kg·m².
    pub fn j3(&self) -> T {
        self.j3
    }
    /// Coupling parameter x (the paper's X), kg·m².
    pub fn x(&self) -> T {
        self.x
    }
    /// Gravity coefficient of joint 1, N·m.
    pub fn g1(&self) -> T {
        self.g1
    }
    /// Gravity coefficient of the second link, N·m.
    pub fn g2(&self) -> T {
        self.g2
    }

    /// J(θ) from cos θ2.
    #[inline(always)]
    fn inertia_from_cos(&self, c2: T) -> Matrix2<T> {
        let xc = self.x * c2;
        let j12 = self.j2 + xc;
        Matrix2::new(self.j1 + xc + xc, j12, j12, self.j3)
    }

    /// The transformed inertia J̄(θ) (eq. 21), with J = `[[1,1],[0,1]]` J̄ `[[1,0],[1,1]]`
    /// (eq. 20).
    pub fn inertia_bar(&self, theta: &Vector2<T>) -> Matrix2<T> {
        let b = self.j2 - self.j3 + self.x * theta[1].cos();
        Matrix2::new(self.j1 - (self.j2 + self.j2) + self.j3, b, b, self.j3)
    }

    /// Coriolis matrix C(θ, θ̇), with C(θ, θ̇) θ̇ the velocity part of G and
    /// J̇ − 2C skew-symmetric:
    ///
    /// ```text
    /// C = [ −x sin θ2 θ̇2    −x sin θ2 (θ̇1 + θ̇2) ]
    ///     [  x sin θ2 θ̇1     0                  ]
    /// ```
    pub fn coriolis(&self, theta: &Vector2<T>, dtheta: &Vector2<T>) -> Matrix2<T> {
        let hs = self.x * theta[1].sin();
        Matrix2::new(
            -hs * dtheta[1],
            -hs * (dtheta[0] + dtheta[1]),
            hs * dtheta[0],
            T::zero(),
        )
    }

    /// Gravity torques, the θ̇-free part of G(θ, θ̇).
    pub fn gravity(&self, theta: &Vector2<T>) -> Vector2<T> {
        let g12 = self.g2 * (theta[0] + theta[1]).cos();
        Vector2::new(self.g1 * theta[0].cos() + g12, g12)
    }

    /// Bounds of the spectrum of J̄(θ) over all θ: (min λmin, max λmax), the
    /// q3 and q2 of the convergence-rate certificate (eq. 29).
    ///
    /// J̄ has constant diagonal (a, j3) and off-diagonal b(θ2) with
    /// |b| ≤ |j2 − j3| + |x|; its eigenvalues (a + j3)/2 ± √(((a − j3)/2)² + b²)
    /// spread furthest at the largest |b|.
    pub fn inertia_bar_spectrum_bounds(&self) -> (T, T) {
        let two = T::of(2.0);
        let a = self.j1 - (self.j2 + self.j2) + self.j3;
        let b_max = (self.j2 - self.j3).abs() + self.x.abs();
        let mean = (a + self.j3) / two;
        let half_gap = (a - self.j3) / two;
        let radius = (half_gap * half_gap + b_max * b_max).sqrt();
        // λmin written as det / λmax to avoid cancellation when it is small.
        let lambda_max = mean + radius;
        let lambda_min = (a * self.j3 - b_max * b_max) / lambda_max;
        (lambda_min, lambda_max)
    }
}

impl<T: Scalar> Default for TwoLinkArm<T> {
    /// A small laboratory arm (the paper gives no inertial parameters), from
    /// [`LinkParameters::DEFAULT`]: link 1 a 0.30 m, 1.2 kg aluminium link;
    /// link 2 a 0.25 m, 0.8 kg link with its centre of mass at mid-length;
    /// each joint driven by a small DC motor (rotor 2e-6 kg·m²) through a
    /// 50:1 gearbox, which adds 0.005 kg·m² at each joint; moving in a
    /// horizontal plane like the paper's friction experiment, so g1 = g2 = 0.
    /// This gives j1 ≈ 0.1297, j2 ≈ 0.01667, j3 ≈ 0.02167 and x = 0.03 kg·m²:
    /// the paper's friction torques (≈ 0.05 N·m) are then a few percent of
    /// the torques that move the arm, as on a real arm of this size.
    fn default() -> Self {
        // Valid by the test `default_arm_is_valid`; no check needed at run time.
        Self::from_links_unchecked(&LinkParameters::DEFAULT.cast())
    }
}

impl LinkParameters<f64> {
    /// The same links in another precision.
    pub fn cast<T: Scalar>(&self) -> LinkParameters<T> {
        LinkParameters {
            m1: T::of(self.m1),
            m2: T::of(self.m2),
            l1: T::of(self.l1),
            lc1: T::of(self.lc1),
            lc2: T::of(self.lc2),
            i1: T::of(self.i1),
            i2: T::of(self.i2),
            a1: T::of(self.a1),
            a2: T::of(self.a2),
            g: T::of(self.g),
        }
    }
}

impl<T: Scalar> TwoLinkArm<T> {
    /// C(θ, θ̇) θ̇, the velocity part of G.
    #[inline(always)]
    fn coriolis_vector(&self, theta: &Vector2<T>, dtheta: &Vector2<T>) -> Vector2<T> {
        let hs = self.x * theta[1].sin();
        let (w1, w2) = (dtheta[0], dtheta[1]);
        Vector2::new(-hs * (T::of(2.0) * w1 + w2) * w2, hs * w1 * w1)
    }

    /// The eigenvalues (λmin, λmax) of a symmetric 2×2 matrix; λmin as
    /// det/λmax, which keeps its precision when it is small.
    fn symmetric_eigenvalues(m: &Matrix2<T>) -> (T, T) {
        let half = T::of(0.5);
        let mean = (m[(0, 0)] + m[(1, 1)]) * half;
        let gap = (m[(0, 0)] - m[(1, 1)]) * half;
        let radius = (gap * gap + m[(0, 1)] * m[(0, 1)]).sqrt();
        let max = mean + radius;
        let det = m[(0, 0)] * m[(1, 1)] - m[(0, 1)] * m[(0, 1)];
        (det / max, max)
    }
}

impl<T: Scalar> Arm<T, 2> for TwoLinkArm<T> {
    #[inline]
    fn inertia(&self, theta: &SVector<T, 2>) -> SMatrix<T, 2, 2> {
        self.inertia_from_cos(theta[1].cos())
    }

    #[inline]
    fn gravity(&self, theta: &SVector<T, 2>) -> SVector<T, 2> {
        TwoLinkArm::gravity(self, theta)
    }

    #[inline]
    fn coriolis_torque(&self, theta: &SVector<T, 2>, dtheta: &SVector<T, 2>) -> SVector<T, 2> {
        self.coriolis_vector(theta, dtheta)
    }

    /// Cᵀ θ̇ = (0, −x sin θ2 θ̇1 (θ̇1 + θ̇2)), with C as in [`TwoLinkArm::coriolis`].
    #[inline]
    fn coriolis_transpose_torque(
        &self,
        theta: &SVector<T, 2>,
        dtheta: &SVector<T, 2>,
    ) -> SVector<T, 2> {
        let hs = self.x * theta[1].sin();
        Vector2::new(T::zero(), -hs * dtheta[0] * (dtheta[0] + dtheta[1]))
    }

    #[inline]
    fn bias(&self, theta: &SVector<T, 2>, dtheta: &SVector<T, 2>) -> SVector<T, 2> {
        let coriolis = self.coriolis_vector(theta, dtheta);
        if self.g1 == T::zero() && self.g2 == T::zero() {
            // A horizontal arm skips two cosines; the result is the same.
            coriolis
        } else {
            coriolis + TwoLinkArm::gravity(self, theta)
        }
    }

    /// Closed-form 2×2 inverse; the determinant is bounded away from zero by
    /// construction, so this never fails for a validated arm. Always inlined:
    /// it is on every step's path, and out of line it costs the step ~5 %.
    #[inline(always)]
    fn inertia_and_inverse(&self, theta: &SVector<T, 2>) -> Option<(Matrix2<T>, Matrix2<T>)> {
        let j = self.inertia_from_cos(theta[1].cos());
        let det = j[(0, 0)] * j[(1, 1)] - j[(0, 1)] * j[(1, 0)];
        if !(det > T::zero()) {
            return None;
        }
        let r = T::one() / det;
        let inv = Matrix2::new(j[(1, 1)] * r, -j[(0, 1)] * r, -j[(1, 0)] * r, j[(0, 0)] * r);
        Some((j, inv))
    }

    /// Exact: J is affine in cos θ2, so λmax(J) (convex) and λmin(J)
    /// (concave) reach their extremes at cos θ2 = ±1.
    fn inertia_bounds(&self) -> InertiaBounds<T> {
        let (lo1, hi1) = Self::symmetric_eigenvalues(&self.inertia_from_cos(T::one()));
        let (lo2, hi2) = Self::symmetric_eigenvalues(&self.inertia_from_cos(-T::one()));
        InertiaBounds {
            lower: if lo1 < lo2 { lo1 } else { lo2 },
            upper: if hi1 > hi2 { hi1 } else { hi2 },
        }
    }

    /// J depends on θ only through cos θ2: θ2 from 0 to π covers its range.
    fn sweep_inertia_range(&self, visit: &mut dyn FnMut(&SVector<T, 2>)) -> bool {
        let step = T::pi() / T::of((CONFIGURATION_SAMPLES - 1) as f64);
        for i in 0..CONFIGURATION_SAMPLES {
            visit(&Vector2::new(T::zero(), step * T::of(i as f64)));
        }
        true
    }
}

//! How the continuous observer (12) is carried over one sample period.

use core::fmt;
use core::str::FromStr;

use nalgebra::{Complex, SMatrix, SVector};

use crate::Scalar;
use crate::numerics::bisect::{last_stable, march};
use crate::numerics::exp_times_vector::ExpPlan;
use crate::numerics::matrix_exp::{
    eigenvalues2, expm, expm_increment_times, modulus, spectral_radius,
};

/// Discretization of ż = L (w − z), w = G(θ, θ̇) − T − p(θ̇), over one sample
/// period [t_{k−1}, t_k] of length h (docs/theory.md §5).
///
/// All but [`Method::Zoh`] solve the same ODE: T held at u_{k−1}, G and p
/// linear between the two samples (slope σ), L frozen at the mid-sample θ.
/// Its exact solution is
///
/// ```text
/// z_k = w1 − L⁻¹σ + Φ (z_{k−1} − w0 + L⁻¹σ),   Φ = exp(−L h)
/// ```
///
/// and RK4 and forward Euler on this linear ODE give exactly the same
/// formula with Φ replaced by their stability polynomial R(−L h) (both
/// integrate the linear particular solution without error).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Method {
    /// Exact solution with a first-order hold on G and p: stable for every h
    /// and free of the first-order bias. The default.
    #[default]
    Foh,
    /// Exact solution with G, p, T and L all held at sample k−1: stable for
    /// every h, but biased by about (h/2) Y θ̈.
    Zoh,
    /// Classic fourth-order Runge–Kutta: Φ ≈ Σ_{i≤4} (−Lh)^i / i!.
    /// Diverges once some h λ(L) leaves RK4's stability region (≈ 2.785 on
    /// the real axis).
    Rk4,
    /// Forward Euler: Φ ≈ I − L h. Diverges once |1 − h λ(L)| ≥ 1.
    Euler,
}

impl Method {
    /// Every method, default first.
    pub const ALL: [Method; 4] = [Method::Foh, Method::Zoh, Method::Rk4, Method::Euler];

    /// The method's name as the API spells it: `"foh"`, `"zoh"`, `"rk4"`, `"euler"`.
    pub const fn name(self) -> &'static str {
        match self {
            Method::Foh => "foh",
            Method::Zoh => "zoh",
            Method::Rk4 => "rk4",
            Method::Euler => "euler",
        }
    }

    /// Whether the method is stable for every sample time (given a gain with
    /// Y + Yᵀ positive definite).
    pub const fn is_unconditionally_stable(self) -> bool {
        matches!(self, Method::Foh | Method::Zoh)
    }

    /// The one-period propagator Φ for the matrix A = −L h.
    #[inline]
    pub(crate) fn propagator<T: Scalar, const N: usize>(
        self,
        a: &SMatrix<T, N, N>,
    ) -> SMatrix<T, N, N> {
        let eye = SMatrix::<T, N, N>::identity();
        match self {
            Method::Foh | Method::Zoh => expm(a),
            Method::Euler => eye + a,
            Method::Rk4 => {
                // Horner: I + A (I + A/2 (I + A/3 (I + A/4)))
                let a4 = a * T::of(0.25);
                let a3 = a * T::of(1.0 / 3.0);
                let a2 = a * T::of(0.5);
                eye + a * (eye + a2 * (eye + a3 * (eye + a4)))
            }
        }
    }

    /// (Φ − I) v for A = −L h, without forming Φ and without subtracting I
    /// from it, so that it keeps its precision as h → 0: the step's hot path
    /// (docs/theory.md §5). `plan` is how the exact methods apply the N×N
    /// exponential (N ≠ 2), fixed by the caller from a bound on ‖A‖₁ so that
    /// every step costs the same.
    #[inline]
    pub(crate) fn increment<T: Scalar, const N: usize>(
        self,
        a: &SMatrix<T, N, N>,
        v: &SVector<T, N>,
        plan: ExpPlan<T>,
    ) -> SVector<T, N> {
        match self {
            Method::Foh | Method::Zoh => expm_increment_times(a, v, plan),
            Method::Euler => a * v,
            Method::Rk4 => {
                // R(A) − I = A (I + A/2 (I + A/3 (I + A/4)))
                let w = v + a * v * T::of(0.25);
                let w = v + a * w * T::of(1.0 / 3.0);
                let w = v + a * w * T::of(0.5);
                a * w
            }
        }
    }

    /// |R(z)| for an eigenvalue z = −h λ of −L h: the factor by which the
    /// method scales that mode per step.
    pub(crate) fn amplification<T: Scalar>(self, z: Complex<T>) -> T {
        let one = Complex::new(T::one(), T::zero());
        match self {
            Method::Foh | Method::Zoh => z.re.exp(),
            Method::Euler => modulus(one + z),
            Method::Rk4 => {
                let r = one
                    + z * (one
                        + z * T::of(0.5) * (one + z * T::of(1.0 / 3.0) * (one + z * T::of(0.25))));
                modulus(r)
            }
        }
    }

    /// The largest h for which the mode λ (Re λ > 0) does not grow: the
    /// smallest h > 0 with |R(−h λ)| = 1. `None` when every h is stable.
    pub(crate) fn stable_step_limit<T: Scalar>(self, lambda: Complex<T>) -> Option<T> {
        let modulus = modulus(lambda);
        if !(lambda.re > T::zero()) || !modulus.is_finite() {
            // A non-decaying mode is unstable at any h.
            return Some(T::zero());
        }
        match self {
            Method::Foh | Method::Zoh => None,
            // |1 − hλ|² = 1 − 2h Re λ + h² |λ|²
            Method::Euler => Some((lambda.re + lambda.re) / (modulus * modulus)),
            Method::Rk4 => {
                // Along the ray z = −r λ/|λ|, march until the mode grows, then
                // bisect. RK4's region reaches |z| ≈ 2.83 at most.
                let dir = -lambda / modulus;
                let grows = |r: T| self.amplification(dir * r) > T::one();
                let (lo, hi) = march(T::of(0.05), T::of(4.0), grows).ok()?;
                Some(last_stable(lo, hi, 60, grows) / modulus)
            }
        }
    }
}

impl Method {
    /// The largest h for which every mode of ż = −L z decays under this
    /// method, for one frozen L; `None` when every h is stable.
    ///
    /// For N ≤ 2 the eigenvalues are exact; for larger arms the limit is
    /// found by marching and bisecting h on ρ(R(−hL)) < 1.
    pub(crate) fn stable_step_limit_for<T: Scalar, const N: usize>(
        self,
        l: &SMatrix<T, N, N>,
    ) -> Option<T> {
        if N == 2 {
            let [a, b] = eigenvalues2(&l.fixed_view::<2, 2>(0, 0).into_owned());
            return match (self.stable_step_limit(a), self.stable_step_limit(b)) {
                (Some(x), Some(y)) => Some(if x <= y { x } else { y }),
                (x, None) | (None, x) => x,
            };
        }
        if N == 1 {
            return self.stable_step_limit(Complex::new(l[(0, 0)], T::zero()));
        }
        let rho = spectral_radius(l);
        if !(rho > T::zero()) || !rho.is_finite() {
            return Some(T::zero());
        }
        if self.is_unconditionally_stable() {
            return None;
        }
        let grows = |h: T| spectral_radius(&self.propagator(&(l * -h))) >= T::one();
        match march(T::of(0.05) / rho, T::of(4.0) / rho, grows) {
            Ok((lo, hi)) => Some(last_stable(lo, hi, 50, grows)),
            Err(lo) => Some(lo),
        }
    }
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A method name that is not one of `foh`, `zoh`, `rk4`, `euler`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct UnknownMethod;

impl fmt::Display for UnknownMethod {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("unknown method: expected one of foh, zoh, rk4, euler")
    }
}

impl core::error::Error for UnknownMethod {}

impl FromStr for Method {
    type Err = UnknownMethod;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Method::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or(UnknownMethod)
    }
}

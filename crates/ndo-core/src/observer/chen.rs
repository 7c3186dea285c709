//! Chen's nonlinear disturbance observer (eqs. 9–19), discretized exactly.

use nalgebra::{SMatrix, SVector};

use crate::Scalar;
use crate::error::{Error, check_ceiling, check_input, check_sample_time};
use crate::model::Arm;
use crate::numerics::exp_times_vector::ExpPlan;
use crate::numerics::pade::norm1;
use crate::observer::design::held_sample_state;
use crate::observer::{
    Design, Gain, Method, Observer, ObserverState, Sample, Update, stability_limit,
};

/// A sample as Chen's observer keeps it for the hold over the next period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChenSample<T: Scalar, const N: usize> {
    theta: SVector<T, N>,
    dtheta: SVector<T, N>,
    /// G(θ, θ̇) at this sample, kept so each step evaluates G once.
    bias: SVector<T, N>,
}

/// What Chen's observer carries between samples: the estimate d̂ (not z:
/// docs/theory.md §3) and the previous sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChenState<T: Scalar, const N: usize> {
    estimate: SVector<T, N>,
    last: Option<ChenSample<T, N>>,
}

held_sample_state!(ChenState);

/// The nonlinear disturbance observer of Chen et al. (2000), for any arm and
/// any admissible gain Y (docs/theory.md §3):
///
/// ```text
/// p(θ̇) = Y θ̇,   L(θ) = Y J(θ)⁻¹                       (10), (16), (19)
/// ż = −L z + L (G(θ, θ̇) − T − p(θ̇))                    (12)
/// d̂ = z + p(θ̇)                                          (13, typo corrected)
/// ```
///
/// so that e = d − d̂ obeys ė = ḋ − L e (14).
///
/// # Discretization
///
/// The state is kept as d̂ rather than z: substituting z = d̂ − p into the
/// exact update of [`Method`] cancels p, so no large, nearly equal terms are
/// subtracted (which matters in `f32`). With b = d̂_{k−1} − (G_{k−1} − u),
/// a = J_mid (Y⁻¹ ΔG − Δθ̇) / h and Φ = R(−L h) the method's propagator
/// (docs/theory.md §5),
///
/// ```text
/// d̂_k = (G_k − u) + b + (Φ − I)(b + a)              foh, rk4, euler
/// d̂_k = (G_{k−1} − u) + Y Δθ̇ + b + (Φ − I) b        zoh
/// ```
///
/// Φ − I is applied without forming Φ or subtracting I, so the update keeps
/// its precision as h → 0, where it tends to the exact limit
/// d̂_k = d̂_{k−1} + Y Δθ̇ (z is continuous and p jumps). The acceleration the
/// basic observer (3) needs enters only as the difference Δθ̇ = θ̇_k − θ̇_{k−1}.
/// Everything that depends only on the parameters (Y⁻¹, −hY, 1/h, the
/// stability limit) is computed at construction.
#[derive(Debug, Clone)]
pub struct Chen<T: Scalar, A: Arm<T, N>, const N: usize> {
    arm: A,
    gain: Gain<T, N>,
    method: Method,
    h: T,
    h_max: Option<T>,
    /// Largest |λ(L(θ))| over the arm's configurations, 1/s.
    lambda_max: T,
    /// What the step needs of the nominal h, computed once.
    nominal: Period<T, N>,
}

/// What a step needs that depends only on its period h: 1/h, −h and −h Y (so a
/// step divides by nothing but det J), and how the N×N exponential is
/// applied (N ≠ 2), planned from a bound on ‖L‖₁ so that every step of that
/// h costs the same. A shorter period reuses the nominal plan (its ‖L h‖₁ is
/// smaller); a longer one scales by the matrix's own norm.
#[derive(Debug, Clone, Copy)]
struct Period<T: Scalar, const N: usize> {
    inv_h: T,
    neg_h: T,
    neg_h_y: SMatrix<T, N, N>,
    plan: ExpPlan<T>,
}

impl<T: Scalar, A: Arm<T, N>, const N: usize> Chen<T, A, N> {
    /// Chen's observer for `arm` with gain `gain`, nominal sample time `h`
    /// (s) and discretization `method`.
    ///
    /// A design that is built can step ordinary samples: construction steps
    /// two (at rest, then every joint at 1 rad/s and every input at 1 one
    /// period later) and refuses parameters under which that would fail.
    ///
    /// # Errors
    /// [`Error::InvalidSampleTime`] for `h` not finite and > 0 or with 1/h
    /// not finite; [`Error::UnstableMethod`] if `method` is not stable at
    /// this `h` for some configuration of the arm (the error names the
    /// largest stable h); [`Error::InvalidParameter`] naming `"gain"` if the
    /// gain is so large at this `h` that an ordinary sample would overflow.
    pub fn new(arm: A, gain: Gain<T, N>, h: T, method: Method) -> Result<Self, Error> {
        let h = check_sample_time(h)?;
        let neg_h_y = gain.matrix() * -h;
        if !neg_h_y.iter().all(|v| v.is_finite()) {
            return Err(gain.too_large());
        }
        let limit = stability_limit(&arm, &gain, method)?;
        if let Some(h_max) = limit.max_sample_time
            && !(h < h_max)
        {
            return Err(Error::UnstableMethod {
                method,
                h: h.to_f64(),
                h_max: h_max.to_f64(),
                lambda_h: (limit.max_eigenvalue * h).to_f64(),
            });
        }
        // ‖Y M⁻¹‖₁ ≤ ‖Y‖₁ ‖M⁻¹‖₁.
        let l_norm_bound = norm1(gain.matrix()) * arm.inverse_inertia_norm_bound();
        let design = Self {
            arm,
            gain,
            method,
            h,
            h_max: limit.max_sample_time,
            lambda_max: limit.max_eigenvalue,
            nominal: Period {
                inv_h: T::one() / h,
                neg_h: -h,
                neg_h_y,
                plan: plan_at::<T, N>(l_norm_bound, h),
            },
        };
        design.probe()?;
        Ok(design)
    }

    /// Steps two ordinary samples from a fresh state without keeping them.
    fn probe(&self) -> Result<(), Error> {
        let zero = SVector::zeros();
        let one = SVector::repeat(T::one());
        let at_rest = Sample {
            theta: zero,
            dtheta: zero,
            u: zero,
        };
        let first = self.update(&self.fresh(zero), &at_rest, self.h)?;
        let moving = Sample {
            theta: one * (self.h * T::of(0.5)),
            dtheta: one,
            u: one,
        };
        let second = self
            .update(&first.state, &moving, self.h)
            .and_then(|next| check_ceiling("estimate", &next.state.estimate));
        match second {
            Ok(()) => Ok(()),
            Err(Error::Overflow { .. }) => Err(self.gain.too_large()),
            Err(other) => Err(other),
        }
    }

    /// The gain Y.
    pub fn gain(&self) -> &Gain<T, N> {
        &self.gain
    }

    /// The discretization.
    pub fn method(&self) -> Method {
        self.method
    }

    /// The largest stable sample time of this method at this gain, over the
    /// arm's configurations; `None` for the unconditionally stable methods.
    pub fn max_stable_sample_time(&self) -> Option<T> {
        self.h_max
    }

    /// The observer error gain L(θ) = Y J(θ)⁻¹ (19) at configuration θ.
    ///
    /// # Errors
    /// [`Error::SingularInertia`] if J(θ) cannot be inverted.
    pub fn error_gain(&self, theta: &SVector<T, N>) -> Result<SMatrix<T, N, N>, Error> {
        let (_, j_inv) = self
            .arm
            .inertia_and_inverse(theta)
            .ok_or(Error::SingularInertia)?;
        Ok(self.gain.matrix() * j_inv)
    }

    /// The discrete update over one period; see the type's documentation.
    #[inline(always)]
    fn integrate(
        &self,
        previous: &SVector<T, N>,
        last: &ChenSample<T, N>,
        now: &ChenSample<T, N>,
        u: &SVector<T, N>,
        period: &Period<T, N>,
    ) -> Result<(SVector<T, N>, T), Error> {
        let (inv_h, neg_h, neg_h_y, plan) =
            (period.inv_h, period.neg_h, &period.neg_h_y, period.plan);
        let y = self.gain.matrix();
        let held = last.bias - u; // w0 + p0 = G_{k−1} − T
        let jump = now.dtheta - last.dtheta;
        let b = previous - held;
        // With Y = c·I every product with Y is a scaling (the same numbers).
        let scale = self.gain.scale();
        if self.method == Method::Zoh {
            let (_, j_inv) = self
                .arm
                .inertia_and_inverse(&last.theta)
                .ok_or(Error::SingularInertia)?;
            let (m, y_jump) = match scale {
                Some(c) => (j_inv * (c * neg_h), jump * c),
                None => (neg_h_y * j_inv, y * jump),
            }; // −L h, Y Δθ̇
            let d = held + y_jump + b + self.method.increment(&m, &b, plan);
            return Ok((d, self.spectral_radius_of(&m, inv_h)));
        }
        let mid = (last.theta + now.theta) * T::of(0.5);
        let (j, j_inv) = self
            .arm
            .inertia_and_inverse(&mid)
            .ok_or(Error::SingularInertia)?;
        // a = L⁻¹σ, with L⁻¹ = J Y⁻¹ and σ = (w1 − w0)/h; m = −L h.
        let (a, m) = match scale {
            Some(c) => (
                j * (((now.bias - last.bias) * (T::one() / c) - jump) * inv_h),
                j_inv * (c * neg_h),
            ),
            None => (
                j * ((self.gain.inverse() * (now.bias - last.bias) - jump) * inv_h),
                neg_h_y * j_inv,
            ),
        };
        let d = (now.bias - u) + b + self.method.increment(&m, &(b + a), plan);
        Ok((d, self.spectral_radius_of(&m, inv_h)))
    }

    /// λ(L)·h for the health record: the spectral radius of −L h in closed
    /// form for two joints, the configuration-wide bound otherwise.
    #[inline(always)]
    fn spectral_radius_of(&self, m: &SMatrix<T, N, N>, inv_h: T) -> T {
        if N == 2 {
            let half = T::of(0.5);
            let s = (m[(0, 0)] + m[(1, 1)]) * half;
            let d = (m[(0, 0)] - m[(1, 1)]) * half;
            let delta2 = d * d + m[(0, 1)] * m[(1, 0)];
            if delta2 >= T::zero() {
                s.abs() + delta2.sqrt()
            } else {
                (s * s - delta2).sqrt()
            }
        } else {
            self.lambda_max / inv_h
        }
    }
}

impl<T: Scalar, A: Arm<T, N>, const N: usize> Design<T, N> for Chen<T, A, N> {
    type Arm = A;
    type State = ChenState<T, N>;

    fn arm(&self) -> &A {
        &self.arm
    }

    #[inline]
    fn sample_time(&self) -> T {
        self.h
    }

    fn fresh(&self, estimate: SVector<T, N>) -> ChenState<T, N> {
        ChenState {
            estimate,
            last: None,
        }
    }

    #[inline]
    fn check_period(&self, h: T) -> Result<(), Error> {
        if let Some(limit) = self.h_max
            && !(h < limit)
        {
            return Err(Error::UnstableMethod {
                method: self.method,
                h: h.to_f64(),
                h_max: limit.to_f64(),
                lambda_h: (self.lambda_max * h).to_f64(),
            });
        }
        Ok(())
    }

    #[inline(always)]
    fn update(
        &self,
        state: &ChenState<T, N>,
        sample: &Sample<T, N>,
        h: T,
    ) -> Result<Update<ChenState<T, N>, T>, Error> {
        let bias = self.arm.bias(&sample.theta, &sample.dtheta);
        check_ceiling("G", &bias)?;
        let now = ChenSample {
            theta: sample.theta,
            dtheta: sample.dtheta,
            bias,
        };
        let (estimate, lambda_h) = match state.last {
            None => (state.estimate, T::zero()),
            Some(last) => {
                let other;
                let period = if h == self.h {
                    &self.nominal
                } else {
                    other = Period {
                        inv_h: T::one() / h,
                        neg_h: -h,
                        neg_h_y: self.gain.matrix() * -h,
                        plan: if h < self.h {
                            self.nominal.plan
                        } else {
                            ExpPlan::Pade { squarings: 0 }
                        },
                    };
                    &other
                };
                self.integrate(&state.estimate, &last, &now, &sample.u, period)?
            }
        };
        Ok(Update {
            state: ChenState {
                estimate,
                last: Some(now),
            },
            lambda_h,
        })
    }

    fn max_error_eigenvalue(&self) -> T {
        self.lambda_max
    }
}

/// How the N×N exponential of −L h is applied for ‖L‖₁ ≤ `l_norm` (unused
/// by the 2×2 closed form).
fn plan_at<T: Scalar, const N: usize>(l_norm: T, h: T) -> ExpPlan<T> {
    if N == 2 {
        return ExpPlan::Pade { squarings: 0 };
    }
    ExpPlan::for_norm::<N>(l_norm * h)
}

/// The gain the paper simulates with, c = 50 (Section IV-B): the default of
/// the bindings and the command line. Lower it for noisy velocities (the
/// paper's own arm used c = 1).
pub const PAPER_GAIN: f64 = 50.0;

/// The sample time the bindings and the command line default to, s (1 kHz;
/// the paper names none).
pub const DEFAULT_SAMPLE_TIME: f64 = 1e-3;

/// Chen's observer under the guard.
pub type ChenObserver<T, A, const N: usize> = Observer<T, Chen<T, A, N>, N>;

impl<T: Scalar, A: Arm<T, N>, const N: usize> Observer<T, Chen<T, A, N>, N> {
    /// Chen's observer for `arm` with gain `gain`, nominal sample time `h`
    /// (s) and discretization `method`, starting from d̂ = 0; see
    /// [`Chen::new`].
    ///
    /// # Errors
    /// As [`Chen::new`].
    pub fn new(arm: A, gain: Gain<T, N>, h: T, method: Method) -> Result<Self, Error> {
        Ok(Self::from_design(Chen::new(arm, gain, h, method)?))
    }

    /// The gain Y.
    pub fn gain(&self) -> &Gain<T, N> {
        self.design().gain()
    }

    /// The discretization.
    pub fn method(&self) -> Method {
        self.design().method()
    }

    /// The largest stable sample time of this method at this gain, over the
    /// arm's configurations; `None` for the unconditionally stable methods.
    pub fn max_stable_sample_time(&self) -> Option<T> {
        self.design().max_stable_sample_time()
    }

    /// The observer error gain L(θ) = Y J(θ)⁻¹ (19) at configuration θ.
    ///
    /// # Errors
    /// [`Error::SingularInertia`] if J(θ) cannot be inverted.
    pub fn error_gain(&self, theta: &SVector<T, N>) -> Result<SMatrix<T, N, N>, Error> {
        self.design().error_gain(theta)
    }

    /// The auxiliary variable z = d̂ − p(θ̇) of (9), at the last sample (before
    /// the first step, p is taken as 0).
    pub fn auxiliary(&self) -> SVector<T, N> {
        let state = self.state();
        match state.design().last {
            Some(s) => state.estimate() - self.gain().matrix() * s.dtheta,
            None => state.estimate(),
        }
    }

    /// A state from its parts, as [`ObserverState::estimate`],
    /// [`ObserverState::last_sample`] and [`ObserverState::input`] give them
    /// (for serialization). G at the last sample is recomputed, so the
    /// restored observer continues exactly as the original.
    ///
    /// # Errors
    /// [`Error::NonFiniteInput`] or [`Error::Overflow`] for a value a step
    /// would have rejected (naming `"estimate"`, `"theta"`, `"dtheta"`, `"G"`
    /// or `"input"`).
    pub fn state_from_parts(
        &self,
        estimate: SVector<T, N>,
        last: Option<(SVector<T, N>, SVector<T, N>)>,
        input: Option<SVector<T, N>>,
    ) -> Result<ObserverState<ChenState<T, N>, T, N>, Error> {
        check_input("estimate", &estimate)?;
        let last = match last {
            None => None,
            Some((theta, dtheta)) => {
                check_input("theta", &theta)?;
                check_input("dtheta", &dtheta)?;
                let bias = self.arm().bias(&theta, &dtheta);
                check_ceiling("G", &bias)?;
                Some(ChenSample {
                    theta,
                    dtheta,
                    bias,
                })
            }
        };
        if let Some(u) = &input {
            check_input("input", u)?;
        }
        Ok(ObserverState::new(ChenState { estimate, last }, input))
    }
}

impl<T: Scalar, A: Arm<T, 2>> Observer<T, Chen<T, A, 2>, 2> {
    /// The paper's observer: Y = c `[[1, 0], [1, 1]]` (eq. 16), so that
    /// L(θ) = c J̄(θ)⁻¹ `[[1, −1], [0, 1]]` (eq. 22).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for `c` not finite and > 0; otherwise as
    /// [`Chen::new`].
    pub fn paper(arm: A, c: T, h: T, method: Method) -> Result<Self, Error> {
        Self::new(arm, Gain::paper(c)?, h, method)
    }
}

"""Per-joint gains, and a rule that picks them from the log alone: research for an ``auto`` mode.

What it measures
----------------
The logs, noise levels, seeds and metric are those of benches/compare_observers.py (imported,
not copied): MuJoCo computed-torque logs of the planar two-link arm, the Panda and the UR5 with
the true disturbance d; white velocity noise of RMS 0, 0.01 and 0.05 rad/s on the θ̇ the
observer sees; per joint RMS(d − d̂)/RMS(d) over t ≥ 0.5 s. For every log and noise level:

1. every scalar choice, on GRID = 1, 2, 5, …, 2000: Chen's observer with the paper's Y (the
   two-link arm only) and with Y = c·I, and the momentum observer with L = c·I;
2. two per-joint oracles, which use the truth:
   * momentum, rate c_i on joint i: joint i's error obeys ė_i = ḋ_i − c_i e_i whatever the other
     rates (docs/theory.md §11), so the per-joint minimum over GRID of the scalar runs is the
     exact oracle; the assembled vector is run again as a check;
   * Chen, Y = diag(c): ė = ḋ − Y M⁻¹ e couples the joints, so a coordinate search on GRID:
     start from the scalar c with the smallest Σ_i (metric_i)², then set each joint's c_i in
     turn to the value minimizing that sum with the others held, two sweeps;
3. truth-free rules (given only the arm, θ, θ̇, u and dt), evaluated against the truth:
   closed forms and a lag-curve rule for each family, the family the rule would pick, and a
   per-joint mix of both families.

"best any" is, per joint, the smallest error of all the scalar runs and both oracles; every
ratio below is to it. The target for an ``auto`` mode is a ratio ≤ 1.1 on every joint.

Derivations
-----------
**Momentum observer, noise.** ndo's update is d̂_k = a d̂_{k−1} + (1 − a) D_k/h with
a = e^(−c h) and D_k = P_k − P_{k−1} − h u_{k−1} + (h/2)(β_k + β_{k−1}), P = M(q) q̇. A measured
ω = q̇ + n adds M(n_k − n_{k−1}) to D_k (β's dependence on q̇ neglected), so
d̂ = F_c d + F_c ν with ν_k = M Δn_k / h: the error is a lag part (1 − F_c) d plus a noise part
F_c ν, uncorrelated, and MSE_i(c) = lag_i(c)² + N_i(c)². With white n of σ_j per joint,
ν_i has the variance of σ_P,i Δn/h, σ_P,i² = mean_k Σ_j M_ij(q_k)² σ_j², and the impulse
response of (1 − z⁻¹)/(1 − a z⁻¹), i.e. 1, a − 1, a(a − 1), …, has energy
1 + (1 − a)²/(1 − a²) = 2/(1 + a). So

    N_i(c) = σ_P,i (1 − a)/h · √(2/(1 + a))  →  c σ_P,i (c h ≪ 1),  √2 σ_P,i / h (c h ≫ 1).

The noise part grows like c σ_P, not like σ_P √(c/h) (which is not a torque: σ_P is N·m,
√(c/h) is 1/s); the first table below checks both against the measured noise part.

**Momentum, closed form.** With lag_i ≈ |ḋ_i|/c_i, J = ḋ²/c² + c² σ_P² is least at
c = √(|ḋ| / σ_P) (J* = 2 |ḋ| σ_P). The brief's σ_P √(c/h) would give c = (2 h ḋ² / σ_P²)^(1/3);
both are evaluated. ḋ is not a property of these d alone: they are mostly jumps (dry friction
reversing, the load step), and a step of A adds A²/(2c) to ∫ e² (lag² ∝ 1/c, not 1/c²).
If ḋ is measured on d̂ passed through two first-order lags of rate c_s, the step adds A² c_s/4
to ∫ ḋ², and the model's ∫ ḋ²/c² = A² c_s/(4c²) equals the true A²/(2c) when c_s = 2c; for
content slow against c any c_s ≫ its bandwidth gives ḋ. So R_i = RMS(ḋ_i) is taken from the
momentum observer at rate c_s = 2 c_i smoothed once more by the same lag, first differences
over h, minus the noise's share σ_P,i²/h⁴ · (1/π)∫₀^π |1 − e^(−iω)|⁴ |H_s(ω)|⁴ dω
(H_s(ω) = (1 − a_s)/(1 − a_s e^(−iω))), and c is iterated to the fixed point (from c = 20,
ITERATIONS times).

**Chen with Y = diag(c), noise.** d̂ = z + Y ω: the noise enters at once as Y n and the state
z then removes its slow part, d̂_n = s (s + L)⁻¹ Y n with L = Y M⁻¹. Joint by joint (the rate of
joint i alone, λ_i = c_i (M⁻¹)_ii), foh's update gives
δd̂_k = e^(−λh) δd̂_{k−1} + φ₁ c_i Δn_k with φ₁ = (1 − e^(−λh))/(λh), hence
N_i = c_i σ_i φ₁ √(2/(1 + e^(−λh))) → c_i σ_i: no M, only joint i's own velocity noise.

**Chen, lag and closed form.** For slow ḋ, (14) gives e ≈ L⁻¹ ḋ = M Y⁻¹ ḋ, e_i = Σ_j M_ij ḋ_j/c_j:
the lag carries M and the other joints' ḋ (the momentum observer has lag ḋ_i/c_i and noise
c_i (M n)_i: M sits on the other side). With the ḋ_j uncorrelated and the metric's weights
1/D_i² (D_i = RMS d_i), Σ_i J_i/D_i² = Σ_j (ḋ_j²/c_j²) Σ_i M_ij²/D_i² + Σ_j c_j² σ_j²/D_j²,
least at

    c_j = ( ḋ_j² D_j² Σ_i (M_ij²/D_i²) / σ_j² )^(1/4)

(M_ij² averaged over the log). Decoupled (M diagonal) this is c_j = √(M_jj |ḋ_j| / σ_j), rate
λ_j = √(|ḋ_j| / (M_jj σ_j)) and J* = 2 |ḋ_j| M_jj σ_j against the momentum observer's
2 |ḋ_j| σ_P,j ≥ 2 |ḋ_j| M_jj σ_j: Chen's observer wins where M's off-diagonal terms carry much
of the noise, and loses where its coupled lag costs more. ḋ_j is measured as for the momentum
closed form with c_s = 2 λ_j, iterated.

**Lag-curve rules (no model of d).** Instead of |ḋ|/c, the lag curve is measured on a pilot:
the same family at κ times the current gains (κ = KAPPA), p = F_0 d + F_0 ν. Filtering the
pilot with the candidate's own lag gives
E[((1 − F_c) p)²] = ((1 − F_c) F_0 d)² + E[((1 − F_c) F_0 ν)²]; the second term is known and
is subtracted. The first is the lag of a pilot-smoothed d. For a step, with first-order lags of
rates c (candidate) and c0 (pilot), it is A² c0 / (2c (c + c0)) instead of A²/(2c), so it is
multiplied by (c + c0)/c0: exact for steps, and for content slow against c0 an overestimate by
at most 1 + 1/κ.

* Momentum: the pilot's noise share is σ_P,i²/h² · (1/π)∫₀^π |1 − e^(−iω)|² |H_c0|² |1 − H_c|² dω.
  c_i = argmin over RULE_GRID of lag_i(c)² + N_i(c)², per joint (exact: the joints decouple),
  iterated ITERATIONS times from c = 20 with the pilot at κ c.
* Chen: the lag filter F_Y is the real observer's. d̂ is affine in u, and replacing u by u − v
  adds exactly F_Y v to d̂, along the log's own θ and with the time-varying L(θ). So
  F_Y p = run(θ, ω, u − p⁺) − run(θ, ω, u), with p⁺_k = p_{k+1} (the input of row k acts over
  the period that ends at row k + 1). The pilot's noise share and the noise part are measured
  the same way, on two draws of white noise of the estimated σ (the rule's own seed): F_Y of the
  pilot's response to one draw, and the observer's response to the other. The ratio
  (c + c0)/c0 is the ratio of the joint's rates, since λ_i = c_i (M⁻¹)_ii for both.
  The search is a coordinate search on the estimated Σ_i J_i/D̂_i², with D̂_i² = mean p_i² less
  the pilot's noise variance, from the momentum rule's last pilot. It starts from the better of
  two points: the momentum rule's rates converted to c_i = c_mom,i/(M⁻¹)_ii, and the best equal
  c. There are OUTER pilots, each followed by one sweep; the later sweeps try only values
  within a factor WINDOW of the current one. The candidates form a log grid of ratio √2 from
  the floor to C_MAX. The floor is C_MIN, or, for joints with (M⁻¹)_ii > 1, the c_i that gives
  joint i the rate C_MIN: c_i = C_MIN/(M⁻¹)_ii. Chen's c is not a rate: it has the units of M
  times a rate. On a light joint c_i = 1 already means a rate of (M⁻¹)_ii, 94/s on the
  two-link arm's second joint, so a floor of 1 keeps the Chen rule from the slow rates that
  joint needs under noise. "rule chen, c ≥ 1" is the same rule with the brief's floor of 1.
* Which family: both rules' choices are scored again on one pilot, the Chen rule's last. The
  momentum observer's lag ratio there is (c + c0 (M⁻¹)_ii)/(c0 (M⁻¹)_ii). The two estimates then
  share the pilot's errors, which largely cancel in the comparison. Compared on their own
  pilots, the estimates are each off by up to about 15 %, and that picked the wrong family
  on the UR5 at 0.01 rad/s. ``auto`` takes the family with the smaller estimated
  Σ_i J_i/D̂_i². ``auto-mix`` takes, per joint, the family with the smaller estimated J_i, with
  both observers run side by side.

**Noise level.** σ comes from ndo.noise_level on the log's velocities. Where it reports white
noise, σ is used as measured. Where it reports an upper bound or rough noise, the rule uses
min(σ₃, σ₄), the tighter of its two estimates. An overestimated σ errs toward lower gains (more
lag), never toward amplifying noise that is there. The noisy logs read white. The noise-free
ones read σ₃ ≈ 3e-9 to 3e-8 rad/s with σ₄ about a hundred times smaller: an upper bound (motion
left in the differences). Either value is far too small to matter: the noise part it implies
at C_MAX is at most a few 1e-4 N·m, against lag errors of 1e-3 to 2e-2 N·m. So the momentum
rules reach C_MAX by themselves. The Chen rule's lag estimate cannot resolve gains beyond its
pilot, itself capped at C_MAX, and stops lower on some joints. Had
σ been exactly 0 on every joint (a quantized or clean log), the rules would take c_i = C_MAX at
once: there is nothing to trade the lag against. C_MAX = 2000 is the grid's end; there c h = 2,
and the momentum observer is within e^(−2) of the one-period estimate D_k/h. Every rule clamps
c_i to [C_MIN, C_MAX] = [1, 2000], apart from the Chen floor above.

How to run
----------
From the repository root, with ndo and MuJoCo installed (the test extras; NumPy only, no SciPy):

    python benches/auto_gain_study.py

It prints the markdown report, writes it to /tmp/auto_gain_study.md and the raw numbers to
/tmp/auto_gain_study.json. Deterministic; NumPy's BLAS on one thread (compare_observers sets
it); about 3.5 minutes on one core, nearly all of it the Chen rule's searches on the Panda and
the UR5.
"""

from __future__ import annotations

import json
import math
import os
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass, field

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import compare_observers as co  # noqa: E402  (sets the BLAS threads and the tests' path)
import mujoco  # noqa: E402
import numpy as np  # noqa: E402

import ndo  # noqa: E402

DT = co.DT
GRID = (1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0, 500.0, 1000.0, 2000.0)
C_MIN, C_MAX = 1.0, 2000.0
RULE_GRID = np.geomspace(C_MIN, C_MAX, 45)  # the momentum rule's candidates (ratio 1.19)
CHEN_RATIO = math.sqrt(2.0)  # the Chen rule's candidates: a log grid of this ratio
START = 20.0  # the rules' first c
KAPPA = 4.0  # the lag-curve rules' pilot rate, in multiples of the current c
ITERATIONS = 3  # pilots for the momentum rules
OUTER = 2  # pilots (each followed by one coordinate sweep) for the Chen lag-curve rule
WINDOW = 8.0  # the Chen rule's later sweeps try c_i within this factor of the current one
SWEEPS = 2  # the Chen oracle's coordinate sweeps
RULE_SEED = 77  # the rule's own noise draws (Chen's noise part and pilot correction)
FREQUENCIES = 4096  # midpoints over (0, π) for the noise integrals
NOISE_CHECK_GAINS = (1.0, 10.0, 100.0, 1000.0)
NOISE_CHECK_LEVEL = 2  # 0.05 rad/s
TARGET = 1.0 + co.NEAR

MD_PATH = "/tmp/auto_gain_study.md"
JSON_PATH = "/tmp/auto_gain_study.json"

OMEGA = (np.arange(FREQUENCIES) + 0.5) * math.pi / FREQUENCIES
Z1 = np.exp(-1j * OMEGA)  # e^(−iω)
DIFF2 = np.abs(1.0 - Z1) ** 2  # |1 − e^(−iω)|²


# ----------------------------------------------------------------------------- observers


def observer(arm, family: str, c) -> ndo.Observer:
    """Chen's observer with Y = diag(c) (or c·I for a scalar on a SerialArm), or the momentum
    observer with rates c."""
    c = float(c) if np.ndim(c) == 0 else tuple(float(x) for x in c)
    if family == "momentum":
        return ndo.Observer(arm, c=c, dt=DT, observer="momentum")
    if family == "chen":
        if isinstance(c, float):
            c = (c,) * arm.dof
        return ndo.Observer(arm, c=c, dt=DT)
    raise ValueError(family)


def run(arm, family: str, c, theta, dtheta, u) -> np.ndarray:
    return observer(arm, family, c).run(theta, dtheta, u)


def advanced(x: np.ndarray) -> np.ndarray:
    """x⁺_k = x_{k+1} (last row repeated): the input row that acts over the period ending at k."""
    return np.concatenate([x[1:], x[-1:]], axis=0)


def lag_filter(arm, family: str, c, theta, dtheta, u, x, base=None) -> np.ndarray:
    """F x: the observer's own lag applied to a signal x (T, N) along the log, exactly, from
    d̂ being affine in u: run(u − x⁺) − run(u)."""
    if base is None:
        base = run(arm, family, c, theta, dtheta, u)
    return run(arm, family, c, theta, dtheta, u - advanced(x)) - base


def lowpass_response(c) -> np.ndarray:
    """H_c(e^(−iω)) = (1 − a)/(1 − a e^(−iω)), a = e^(−c h): the momentum observer's lag."""
    a = np.exp(-np.asarray(c, dtype=float) * DT)
    return (1.0 - a)[..., None] / (1.0 - a[..., None] * Z1)


def momentum_noise(c, sigma_p2) -> np.ndarray:
    """N_i(c)²: the momentum observer's noise part, mean square per joint (the derivation)."""
    a = np.exp(-np.asarray(c, dtype=float) * DT)
    return (1.0 - a) ** 2 / DT**2 * 2.0 / (1.0 + a) * sigma_p2


def chen_noise(c, sigma, minv_diag) -> np.ndarray:
    """N_i(c)² of Chen's observer with Y = diag(c), joint by joint (rate λ_i = c_i (M⁻¹)_ii)."""
    c = np.asarray(c, dtype=float)
    x = c * minv_diag * DT
    a = np.exp(-x)
    phi1 = -np.expm1(-x) / x
    return (c * sigma * phi1) ** 2 * 2.0 / (1.0 + a)


def mean_square(x: np.ndarray, after: np.ndarray) -> np.ndarray:
    return np.mean(x[after] ** 2, axis=0)


# ----------------------------------------------------------------------------- the rule


@dataclass
class Context:
    """What the rule knows: the arm, the log's θ, θ̇, u, and what it derives from them."""

    arm: object
    theta: np.ndarray
    dtheta: np.ndarray
    u: np.ndarray
    after: np.ndarray  # the metric's window (t ≥ T_SETTLE), known to the rule
    sigma: np.ndarray = field(init=False)
    sigma_p2: np.ndarray = field(init=False)
    m2: np.ndarray = field(init=False)  # mean of M_ij²
    minv_diag: np.ndarray = field(init=False)  # mean of (M⁻¹)_ii
    noise_info: dict = field(init=False)

    def __post_init__(self) -> None:
        level = ndo.noise_level(self.dtheta)
        bound = ~level.white & (level.sigma > 0)
        self.sigma = np.where(bound, np.minimum(level.sigma, level.sigma_check), level.sigma)
        ms = np.array([np.asarray(self.arm.inertia(q)) for q in self.theta[::10]])
        self.m2 = np.mean(ms**2, axis=0)
        self.minv_diag = np.mean([np.diag(np.linalg.inv(m)) for m in ms], axis=0)
        self.sigma_p2 = self.m2 @ self.sigma**2
        self.noise_info = {
            "sigma3": level.sigma.tolist(),
            "sigma4": level.sigma_check.tolist(),
            "white": level.white.tolist(),
            "sigma_used": self.sigma.tolist(),
            "sigma_p": np.sqrt(self.sigma_p2).tolist(),
        }

    @property
    def joints(self) -> int:
        return self.theta.shape[1]

    @property
    def noiseless(self) -> bool:
        return bool(np.all(self.sigma == 0.0))

    def run(self, family: str, c, dtheta=None) -> np.ndarray:
        w = self.dtheta if dtheta is None else dtheta
        return run(self.arm, family, c, self.theta, w, self.u)

    def pilot(self, c0) -> tuple[np.ndarray, np.ndarray]:
        """The momentum observer at rates c0, and its noise variance per joint."""
        p = self.run("momentum", c0)
        var = np.mean(np.abs(lowpass_response(c0)) ** 2 * DIFF2, axis=-1) / DT**2 * self.sigma_p2
        return p, var

    def scale(self, p: np.ndarray, pilot_var: np.ndarray) -> np.ndarray:
        """D̂_i²: the mean square of d_i, estimated from a pilot (floored at 1 % of its own)."""
        ms = mean_square(p, self.after)
        return np.maximum(ms - pilot_var, 0.01 * ms)


def clamp(c) -> np.ndarray:
    return np.clip(np.asarray(c, dtype=float), C_MIN, C_MAX)


def slope_rms(ctx: Context, c_s: np.ndarray) -> np.ndarray:
    """R_i = RMS(ḋ_i): the momentum observer at rates c_s smoothed once more by the same lag,
    differenced, less the noise's share (see the derivation)."""
    p = ctx.run("momentum", c_s)
    s = lag_filter(ctx.arm, "momentum", c_s, ctx.theta, ctx.dtheta, ctx.u, p)
    slope = np.diff(s, axis=0, prepend=s[:1]) / DT
    h4 = np.abs(lowpass_response(c_s)) ** 4
    noise = np.mean(h4 * DIFF2**2, axis=-1) / DT**4 * ctx.sigma_p2
    return np.sqrt(np.maximum(mean_square(slope, ctx.after) - noise, 1e-30))


def closed_form_momentum(ctx: Context, model: str) -> dict:
    """c = √(R/σ_P) ("measured" noise model) or (2 h R²/σ_P²)^(1/3) ("brief")."""
    n = ctx.joints
    if ctx.noiseless:
        return {"c": [C_MAX] * n, "iterates": []}
    c = np.full(n, START)
    iterates = []
    for _ in range(ITERATIONS):
        r = slope_rms(ctx, clamp(2.0 * c))
        sp = np.sqrt(ctx.sigma_p2)
        with np.errstate(divide="ignore"):
            if model == "measured":
                c = clamp(np.sqrt(r / sp))
            else:
                c = clamp((2.0 * DT * r**2 / ctx.sigma_p2) ** (1.0 / 3.0))
        iterates.append(c.tolist())
    return {"c": c.tolist(), "iterates": iterates}


def closed_form_chen(ctx: Context, start: np.ndarray) -> dict:
    """c_j = (ḋ_j² D_j² Σ_i M_ij²/D_i² / σ_j²)^(1/4), ḋ_j measured at c_s = 2 λ_j."""
    n = ctx.joints
    if ctx.noiseless:
        return {"c": [C_MAX] * n, "iterates": []}
    lam = np.asarray(start, dtype=float)
    iterates = []
    c = lam / ctx.minv_diag
    for _ in range(ITERATIONS):
        c_s = clamp(2.0 * lam)
        r = slope_rms(ctx, c_s)
        d2 = ctx.scale(*ctx.pilot(c_s))
        weight = (ctx.m2 / d2[:, None]).sum(axis=0)  # Σ_i M_ij²/D_i²
        with np.errstate(divide="ignore"):
            c = clamp((r**2 * d2 * weight / ctx.sigma**2) ** 0.25)
        lam = c * ctx.minv_diag
        iterates.append(c.tolist())
    return {"c": c.tolist(), "iterates": iterates}


def lag_curve_momentum(ctx: Context) -> dict:
    """The momentum lag-curve rule: per joint argmin of lag(c)² + N(c)² on RULE_GRID."""
    n = ctx.joints
    if ctx.noiseless:
        c0 = np.full(n, C_MAX)
        p, var = ctx.pilot(c0)
        lag2 = mean_square(p - lag_filter(ctx.arm, "momentum", c0, *ctx_log(ctx), p), ctx.after)
        d2 = ctx.scale(p, var)
        return {"c": c0.tolist(), "c0": c0.tolist(), "J": lag2.tolist(), "d2": d2.tolist()}
    c = np.full(n, START)
    iterates = []
    for _ in range(ITERATIONS):
        c0 = clamp(KAPPA * c)
        p, var = ctx.pilot(c0)
        h0 = lowpass_response(c0)  # (n, F)
        cost = np.empty((len(RULE_GRID), n))
        for g, cg in enumerate(RULE_GRID):
            f = lag_filter(ctx.arm, "momentum", cg, *ctx_log(ctx), p)
            raw = mean_square(p - f, ctx.after)
            share = np.abs(h0 * (1.0 - lowpass_response(cg))) ** 2 * DIFF2
            corr = np.mean(share, axis=-1) / DT**2 * ctx.sigma_p2
            lag2 = np.maximum(raw - corr, 0.0) * (cg + c0) / c0
            cost[g] = lag2 + momentum_noise(cg, ctx.sigma_p2)
        best = np.argmin(cost, axis=0)
        c = RULE_GRID[best]
        j_est = cost[best, np.arange(n)]
        iterates.append(c.tolist())
    d2 = ctx.scale(p, var)
    return {
        "c": c.tolist(),
        "c0": c0.tolist(),
        "J": j_est.tolist(),
        "d2": d2.tolist(),
        "iterates": iterates,
    }


def ctx_log(ctx: Context) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return ctx.theta, ctx.dtheta, ctx.u


class ChenEstimator:
    """Estimated J_i of Chen's observer with Y = diag(c) on the log, from a pilot of the same
    family at Y = diag(c0)."""

    def __init__(self, ctx: Context, c0: np.ndarray, d2: np.ndarray) -> None:
        self.ctx = ctx
        self.c0 = c0
        self.d2 = d2
        self.p = ctx.run("chen", c0)
        rng = np.random.default_rng([RULE_SEED, ctx.joints])
        draw_pilot = rng.normal(0.0, 1.0, ctx.dtheta.shape) * ctx.sigma
        self.draw = rng.normal(0.0, 1.0, ctx.dtheta.shape) * ctx.sigma
        self.pilot_noise = ctx.run("chen", c0, ctx.dtheta + draw_pilot) - self.p
        self.cache: dict[tuple[float, ...], np.ndarray] = {}

    def cost(self, c: np.ndarray) -> np.ndarray:
        key = tuple(float(x) for x in c)
        if key not in self.cache:
            ctx = self.ctx
            base = ctx.run("chen", c)
            f_p = lag_filter(ctx.arm, "chen", c, *ctx_log(ctx), self.p, base)
            f_n = lag_filter(ctx.arm, "chen", c, *ctx_log(ctx), self.pilot_noise, base)
            raw = mean_square(self.p - f_p, ctx.after)
            corr = mean_square(self.pilot_noise - f_n, ctx.after)
            lag2 = np.maximum(raw - corr, 0.0) * (np.asarray(c) + self.c0) / self.c0
            noise2 = mean_square(ctx.run("chen", c, ctx.dtheta + self.draw) - base, ctx.after)
            self.cache[key] = lag2 + noise2
        return self.cache[key]

    def objective(self, c: np.ndarray) -> float:
        return float(np.sum(self.cost(c) / self.d2))

    def momentum_cost(self, c: np.ndarray, sigma_p2: np.ndarray) -> np.ndarray:
        """The momentum observer's J_i at rates c, measured on this (Chen) pilot: its lag rate
        per joint is c0_i (M⁻¹)_ii. Both families on one pilot share the pilot's errors."""
        ctx = self.ctx
        base = ctx.run("momentum", c)
        f_p = lag_filter(ctx.arm, "momentum", c, *ctx_log(ctx), self.p, base)
        f_n = lag_filter(ctx.arm, "momentum", c, *ctx_log(ctx), self.pilot_noise, base)
        raw = mean_square(self.p - f_p, ctx.after)
        corr = mean_square(self.pilot_noise - f_n, ctx.after)
        rate0 = self.c0 * ctx.minv_diag
        lag2 = np.maximum(raw - corr, 0.0) * (np.asarray(c) + rate0) / rate0
        return lag2 + momentum_noise(c, sigma_p2)


def chen_floor(ctx: Context, rate_floor: bool) -> np.ndarray:
    """The Chen rule's smallest c_i: C_MIN, or (rate_floor) the c_i at which joint i's own rate
    c_i (M⁻¹)_ii is C_MIN where that is lower (light joints)."""
    if not rate_floor:
        return np.full(ctx.joints, C_MIN)
    return C_MIN * np.minimum(1.0, 1.0 / ctx.minv_diag)


def log_grid(low: float) -> np.ndarray:
    """Candidates from low to C_MAX at CHEN_RATIO."""
    count = math.ceil(math.log(C_MAX / low) / math.log(CHEN_RATIO)) + 1
    return np.geomspace(low, C_MAX, count)


def lag_curve_chen(ctx: Context, momentum: dict, rate_floor: bool = True) -> dict:
    """The Chen lag-curve rule: coordinate search on the estimated Σ_i J_i/D̂_i², the pilot at
    κ times the current gains, from the better of the momentum rule's rates and the best
    scalar."""
    n = ctx.joints
    d2 = np.asarray(momentum["d2"])
    if ctx.noiseless:
        c = np.full(n, C_MAX)
        est = ChenEstimator(ctx, c, d2)
        return {"c": c.tolist(), "J": est.cost(c).tolist(), "iterates": [], "estimator": est}
    low = chen_floor(ctx, rate_floor)
    grids = [log_grid(x) for x in low]
    scalars = log_grid(float(low.min()))

    def snap(c: np.ndarray) -> np.ndarray:
        pairs = zip(grids, c, strict=True)
        return np.array([g[np.argmin(np.abs(np.log(g) - math.log(x)))] for g, x in pairs])

    c = snap(np.clip(np.asarray(momentum["c"]) / ctx.minv_diag, low, C_MAX))
    iterates = []
    for outer in range(OUTER):
        est = ChenEstimator(ctx, np.clip(KAPPA * c, low, C_MAX), d2)
        if outer == 0:
            best = min((est.objective(snap(np.maximum(x, low))), x) for x in scalars)
            if best[0] < est.objective(c):
                c = snap(np.maximum(best[1], low))
        for j in range(n):
            trials = []
            near = np.abs(np.log(grids[j] / c[j])) <= math.log(WINDOW) if outer else slice(None)
            for cg in grids[j][near]:
                trial = c.copy()
                trial[j] = cg
                trials.append((est.objective(trial), cg))
            c[j] = min(trials)[1]
        iterates.append(c.tolist())
    return {"c": c.tolist(), "J": est.cost(c).tolist(), "iterates": iterates, "estimator": est}


def auto_gains(arm, theta, dtheta, u, after) -> dict:
    """The truth-free rules: everything here sees only the arm, θ, θ̇, u and the window."""
    ctx = Context(arm, theta, dtheta, u, after)
    momentum = lag_curve_momentum(ctx)
    chen = lag_curve_chen(ctx, momentum)
    chen_c_min = lag_curve_chen(ctx, momentum, rate_floor=False)
    # The two families compared on one pilot (the Chen rule's last), on one scale (D̂² from
    # the momentum rule's last pilot).
    est = chen.pop("estimator")
    chen_c_min.pop("estimator")
    d2 = np.asarray(momentum["d2"])
    j_c = est.cost(np.asarray(chen["c"]))
    j_m = est.momentum_cost(np.asarray(momentum["c"]), ctx.sigma_p2)
    pick = "momentum" if np.sum(j_m / d2) <= np.sum(j_c / d2) else "chen"
    start = np.asarray(momentum["c"]) if not ctx.noiseless else np.full(ctx.joints, START)
    return {
        "noise": ctx.noise_info,
        "closed-form momentum (brief's noise model)": closed_form_momentum(ctx, "brief"),
        "closed-form momentum": closed_form_momentum(ctx, "measured"),
        "closed-form chen": closed_form_chen(ctx, start),
        "momentum": momentum,
        "chen": chen,
        "chen, c ≥ 1": chen_c_min,
        "pick": pick,
        "estimated_relative": {
            "momentum": np.sqrt(j_m / d2).tolist(),
            "chen": np.sqrt(j_c / d2).tolist(),
        },
        "mix": ["momentum" if a <= b else "chen" for a, b in zip(j_m, j_c, strict=True)],
    }


# ----------------------------------------------------------------------------- oracles


def scalar_rows(log: co.Log, dtheta: np.ndarray) -> list[dict]:
    """Every compare_observers observer at every c on GRID."""
    rows = []
    for name, make in co.observers(log).items():
        for c in GRID:
            row = next(r for r in co.score(log, make, c, dtheta) if r["filter"] == "plain")
            rows.append({"observer": name, "c": c, "status": row["status"], "error": row["error"]})
    return rows


def usable(row: dict) -> bool:
    return row["status"] == "ok" and row["error"] is not None


def evaluate_vector(log: co.Log, family: str, c: Sequence[float], dtheta) -> np.ndarray:
    d_hat = run(log.arm, family, c, log.theta, dtheta, log.u)
    if not np.all(np.isfinite(d_hat)):
        return np.full(log.joints, math.inf)
    return co.relative_rms(log, d_hat)


def oracle_momentum(log: co.Log, rows: list[dict], dtheta) -> dict:
    ok = [r for r in rows if r["observer"] == "momentum" and usable(r)]
    err = np.array([r["error"] for r in ok])
    c = [ok[i]["c"] for i in np.argmin(err, axis=0)]
    assembled = evaluate_vector(log, "momentum", c, dtheta)
    deviation = float(np.max(np.abs(assembled / err.min(axis=0) - 1.0)))
    return {"c": c, "error": assembled.tolist(), "check_vs_scalar_runs": deviation}


def oracle_chen(log: co.Log, rows: list[dict], dtheta) -> dict:
    """Coordinate search on Σ_i (metric_i)², from the best scalar c, SWEEPS sweeps."""
    n = log.joints
    cache: dict[tuple[float, ...], np.ndarray] = {}

    def err(c: np.ndarray) -> np.ndarray:
        key = tuple(float(x) for x in c)
        if key not in cache:
            cache[key] = evaluate_vector(log, "chen", c, dtheta)
        return cache[key]

    def objective(c: np.ndarray) -> float:
        return float(np.sum(err(c) ** 2))

    scalar = [r for r in rows if r["observer"] == "chen-cI" and usable(r)]
    start = min(scalar, key=lambda r: float(np.sum(np.square(r["error"]))))["c"]
    c = np.full(n, start)
    for _ in range(SWEEPS):
        for j in range(n):
            trials = []
            for cg in GRID:
                trial = c.copy()
                trial[j] = cg
                trials.append((objective(trial), cg))
            c[j] = min(trials)[1]
    return {"c": c.tolist(), "start": start, "error": err(c).tolist(), "runs": len(cache)}


# ----------------------------------------------------------------------------- one case


def study_case(log: co.Log, log_index: int, level: int) -> dict:
    dtheta = co.noisy_velocities(log, log_index, level)
    after = log.t >= co.T_SETTLE
    t0 = time.perf_counter()
    rows = scalar_rows(log, dtheta)
    o_mom = oracle_momentum(log, rows, dtheta)
    o_chen = oracle_chen(log, rows, dtheta)
    t1 = time.perf_counter()
    auto = auto_gains(log.arm, log.theta, dtheta, log.u, after)
    t2 = time.perf_counter()

    ok = [r for r in rows if usable(r)]
    candidates = [np.asarray(r["error"]) for r in ok] + [
        np.asarray(o_mom["error"]),
        np.asarray(o_chen["error"]),
    ]
    best_any = np.min(np.array(candidates), axis=0)
    for r in rows:
        r["worst_ratio"] = float(np.max(np.asarray(r["error"]) / best_any)) if usable(r) else None
    scalar_best = min(ok, key=lambda r: r["worst_ratio"])
    sources = []
    for j in range(log.joints):
        if o_chen["error"][j] == best_any[j]:
            sources.append(f"oracle chen c={o_chen['c'][j]:g}")
        elif o_mom["error"][j] == best_any[j]:
            sources.append(f"oracle momentum c={o_mom['c'][j]:g}")
        else:
            r = min(ok, key=lambda r: r["error"][j])
            sources.append(f"{r['observer']} c={r['c']:g}")

    rules: dict[str, dict] = {}
    for name, family in (
        ("closed-form momentum (brief's noise model)", "momentum"),
        ("closed-form momentum", "momentum"),
        ("closed-form chen", "chen"),
        ("rule momentum", "momentum"),
        ("rule chen", "chen"),
        ("rule chen, c ≥ 1", "chen"),
    ):
        key = name.removeprefix("rule ")
        c = auto[key]["c"]
        rules[name] = {"family": family, "c": c, "error": evaluate_vector(log, family, c, dtheta)}
    pick = auto["pick"]
    rules[f"auto (picks {pick})"] = {**rules[f"rule {pick}"], "picked": pick}
    mix = np.array(
        [rules[f"rule {fam}"]["error"][j] for j, fam in enumerate(auto["mix"])], dtype=float
    )
    rules["auto-mix (per joint)"] = {"family": "mix", "c": auto["mix"], "error": mix}
    for r in rules.values():
        r["ratio"] = (np.asarray(r["error"]) / best_any).tolist()
        r["worst_ratio"] = float(np.max(r["ratio"]))
        r["error"] = np.asarray(r["error"]).tolist()

    def worst(e) -> float:
        return float(np.max(np.asarray(e) / best_any))

    om, oc = np.asarray(o_mom["error"]), np.asarray(o_chen["error"])

    return {
        "noise": co.NOISE[level],
        "rows": rows,
        "best_any": best_any.tolist(),
        "best_any_source": sources,
        "scalar_best": {k: scalar_best[k] for k in ("observer", "c", "error", "worst_ratio")},
        "oracle_momentum": {**o_mom, "worst_ratio": worst(o_mom["error"])},
        "oracle_chen": {**o_chen, "worst_ratio": worst(o_chen["error"])},
        "oracle_mix": {
            "family": ["chen" if a < b else "momentum" for a, b in zip(oc, om, strict=True)],
            "error": np.minimum(oc, om).tolist(),
            "worst_ratio": worst(np.minimum(oc, om)),
        },
        "auto": auto,
        "rules": rules,
        "seconds": {"grid_and_oracles": t1 - t0, "rules": t2 - t1},
    }


def noise_check(log: co.Log, log_index: int) -> list[dict]:
    """Measured noise part RMS(d̂(noisy θ̇) − d̂(clean θ̇)) against the models, at 0.05 rad/s."""
    dtheta = co.noisy_velocities(log, log_index, NOISE_CHECK_LEVEL)
    ctx = Context(log.arm, log.theta, dtheta, log.u, log.t >= co.T_SETTLE)
    sigma = co.NOISE[NOISE_CHECK_LEVEL]
    sigma_p2 = ctx.m2 @ np.full(log.joints, sigma**2)
    rows = []
    for c in NOISE_CHECK_GAINS:
        out = {"c": c}
        for family in ("momentum", "chen"):
            clean = run(log.arm, family, c, log.theta, log.dtheta, log.u)
            noisy = run(log.arm, family, c, log.theta, dtheta, log.u)
            measured = np.sqrt(mean_square(noisy - clean, ctx.after))
            if family == "momentum":
                model = np.sqrt(momentum_noise(c, sigma_p2))
                brief = np.sqrt(sigma_p2 * c / DT)
                out["brief_over_measured"] = (brief / measured).tolist()
            else:
                model = np.sqrt(chen_noise(np.full(log.joints, c), sigma, ctx.minv_diag))
            out[f"{family}_measured_over_model"] = (measured / model).tolist()
        rows.append(out)
    return rows


# ----------------------------------------------------------------------------- report


def fmt(x: float | None) -> str:
    return co.fmt(x)


def gains(c: Sequence) -> str:
    return "(" + ", ".join(f"{x:.3g}" if not isinstance(x, str) else x[0] for x in c) + ")"


def span(values: Sequence[float]) -> str:
    return f"{min(values):.3g}–{max(values):.3g}"


def case_tables(log: co.Log, case: dict) -> list[str]:
    n = log.joints
    heads = " | ".join(f"j{j + 1}" for j in range(n))
    best = case["best_any"]
    lines = [
        f"### {log.name}, velocity noise {case['noise']:g} rad/s",
        "",
        "Error per joint (ratio to best any in parentheses):",
        "",
        f"| choice | c per joint | {heads} | worst/best any |",
        "|---|---|" + "---:|" * n + "---:|",
    ]

    def row(name: str, c, error) -> str:
        cells = [f"{fmt(e)} ({e / b:.2f})" for e, b in zip(error, best, strict=True)]
        worst = max(e / b for e, b in zip(error, best, strict=True))
        mark = "**" if worst <= TARGET else ""
        return f"| {name} | {c} | " + " | ".join(cells) + f" | {mark}{worst:.3g}{mark} |"

    sb = case["scalar_best"]
    lines.append(row(f"best scalar: {sb['observer']}", f"{sb['c']:g}", sb["error"]))
    om, oc = case["oracle_momentum"], case["oracle_chen"]
    lines.append(row("oracle momentum", gains(om["c"]), om["error"]))
    lines.append(row("oracle chen diag(c)", gains(oc["c"]), oc["error"]))
    for name, r in case["rules"].items():
        c = gains(r["c"]) if r["family"] != "mix" else gains(r["c"]) + " m/c"
        lines.append(row(name, c, r["error"]))
    lines.append("| best any | — | " + " | ".join(fmt(b) for b in best) + " | 1 |")
    lines += [
        "",
        "Best any per joint from: "
        + "; ".join(f"j{j + 1} {s}" for j, s in enumerate(case["best_any_source"]))
        + ".",
        "",
    ]
    noise = case["auto"]["noise"]
    est = case["auto"]["estimated_relative"]
    lines += [
        f"Rule inputs: σ used {gains(noise['sigma_used'])} rad/s "
        f"(white: {gains(['y' if w else 'n' for w in noise['white']])}), "
        f"σ_P {gains(noise['sigma_p'])} N·m. Rule's own estimate of the relative error: "
        f"momentum {gains(est['momentum'])}, chen {gains(est['chen'])}. "
        f"Chen oracle: from c = {oc['start']:g}, {oc['runs']} runs. Momentum oracle assembled "
        f"vs scalar runs: max relative deviation {om['check_vs_scalar_runs']:.1e}.",
        "",
    ]
    return lines


def markdown(logs: list[co.Log], results: dict) -> str:
    lines = [
        "# Per-joint gains and a truth-free gain rule (benches/auto_gain_study.py)",
        "",
        f"Logs, noise, seeds and metric of benches/compare_observers.py: per joint "
        f"RMS(d − d̂)/RMS(d) over t ≥ {co.T_SETTLE} s. Gains on {', '.join(f'{g:g}' for g in GRID)}"
        " for the scalar choices and the oracles; the rules choose on a finer log grid in "
        f"[{C_MIN:g}, {C_MAX:g}]. **Bold**: worst/best any ≤ {TARGET:g}. 'best any' is the "
        "per-joint minimum over all scalar choices and both oracles. In the auto-mix row, "
        "m/c tells which family each joint takes. The rules see no truth.",
        "",
        "## Noise model check (velocity noise 0.05 rad/s)",
        "",
        "Measured noise part RMS(d̂(noisy θ̇) − d̂(clean θ̇)) per joint over the models of the "
        "docstring (range over the joints), and the brief's σ_P √(c/h) over the measured.",
        "",
        "| log | c | momentum: measured / σ_P (1−a)/h √(2/(1+a)) | brief σ_P √(c/h) / measured "
        "| chen: measured / scalar model |",
        "|---|---:|---:|---:|---:|",
    ]
    for log in logs:
        for r in results[log.name]["noise_check"]:
            lines.append(
                f"| {log.name} | {r['c']:g} | {span(r['momentum_measured_over_model'])} | "
                f"{span(r['brief_over_measured'])} | {span(r['chen_measured_over_model'])} |"
            )
    lines.append("")
    for log in logs:
        res = results[log.name]
        lines += [f"## {log.name}", "", log.description + ".", ""]
        for case in res["cases"]:
            lines += case_tables(log, case)
    lines += summary(logs, results)
    return "\n".join(lines)


SHORT = {
    "closed-form momentum (brief's noise model)": "cf-mom brief",
    "closed-form momentum": "cf-mom",
    "closed-form chen": "cf-chen",
    "rule momentum": "rule mom",
    "rule chen": "rule chen",
    "rule chen, c ≥ 1": "chen c≥1",
    "auto-mix (per joint)": "auto-mix",
}


def summary_values(case: dict) -> dict[str, float]:
    """Worst ratio per choice, under the summary's short names."""
    values = {
        "scalar": case["scalar_best"]["worst_ratio"],
        "oracle mom": case["oracle_momentum"]["worst_ratio"],
        "oracle chen": case["oracle_chen"]["worst_ratio"],
        "oracle mix": case["oracle_mix"]["worst_ratio"],
    }
    for name, r in case["rules"].items():
        values[SHORT.get(name, "auto")] = r["worst_ratio"]
    return values


def summary(logs: list[co.Log], results: dict) -> list[str]:
    cases = [(log, case) for log in logs for case in results[log.name]["cases"]]
    heads = list(summary_values(cases[0][1]))
    lines = [
        "## Summary",
        "",
        "Worst ratio over the joints to the best any (≤ 1.1 is the target; bold meets it). "
        "scalar: the best single (observer, c); oracle mix: per joint the better of the two "
        "oracles (two observers side by side); auto: the family the rule picks.",
        "",
        "| log | noise | " + " | ".join(heads) + " | auto picks |",
        "|---|---:|" + "---:|" * len(heads) + "---|",
    ]
    for log, case in cases:
        values = summary_values(case).values()
        cells = [f"**{v:.3g}**" if v <= TARGET else f"{v:.3g}" for v in values]
        lines.append(
            f"| {log.name} | {case['noise']:g} | "
            + " | ".join(cells)
            + f" | {case['auto']['pick']} |"
        )
    lines += [
        "",
        "Scorecard: in how many of the cases each choice is within 10 % of the best any on every "
        "joint, and its worst ratio over the noisy and over the noise-free cases.",
        "",
        "| choice | cases ≤ 1.1 | worst, noisy logs | worst, noise-free logs |",
        "|---|---:|---:|---:|",
    ]
    for head in heads:
        noisy = [summary_values(c)[head] for _, c in cases if c["noise"] > 0]
        clean = [summary_values(c)[head] for _, c in cases if c["noise"] == 0]
        hits = sum(v <= TARGET for v in noisy + clean)
        lines.append(f"| {head} | {hits} of {len(cases)} | {max(noisy):.3g} | {max(clean):.3g} |")
    lines.append("")
    return lines


def main() -> None:
    start = time.perf_counter()
    logs = [co.two_link_log(), co.urdf_log("panda"), co.urdf_log("ur5")]
    seconds_logs = time.perf_counter() - start
    results: dict = {}
    for i, log in enumerate(logs):
        results[log.name] = {
            "description": log.description,
            "joints": log.joints,
            "noise_check": noise_check(log, i),
            "cases": [study_case(log, i, k) for k in range(len(co.NOISE))],
        }
        print(f"{log.name} done at {time.perf_counter() - start:.0f} s", file=sys.stderr)
    seconds = time.perf_counter() - start
    report = markdown(logs, results)
    report += (
        f"\n(MuJoCo {mujoco.__version__}; logs {seconds_logs:.1f} s, everything {seconds:.0f} s.)\n"
    )
    results["settings"] = {
        "dt": DT,
        "grid": list(GRID),
        "rule_grid": RULE_GRID.tolist(),
        "chen_ratio": CHEN_RATIO,
        "c_min": C_MIN,
        "c_max": C_MAX,
        "start": START,
        "kappa": KAPPA,
        "iterations": ITERATIONS,
        "outer": OUTER,
        "window": WINDOW,
        "sweeps": SWEEPS,
        "rule_seed": RULE_SEED,
        "noise": list(co.NOISE),
        "noise_seed": co.NOISE_SEED,
        "t_settle": co.T_SETTLE,
        "mujoco": mujoco.__version__,
        "seconds": seconds,
    }
    print(report)
    with open(MD_PATH, "w", encoding="utf-8") as f:
        f.write(report)
    with open(JSON_PATH, "w", encoding="utf-8") as f:
        json.dump(results, f, indent=1)
    print(f"wrote {MD_PATH} and {JSON_PATH} in {seconds:.1f} s", file=sys.stderr)


if __name__ == "__main__":
    main()

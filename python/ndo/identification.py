"""Identify an arm's base parameters and joint friction from a log (docs/identification.md).

The momentum-integral form (§4)
-------------------------------
With P = M(q) q̇ the generalized momentum and β = g(q) − Cᵀ(q, q̇) q̇, the
dynamics M q̈ + C q̇ + g = u + d are Ṗ = u + d − β (docs/theory.md §11), and
on a free-motion log d = −F(q̇), friction alone. Weighted by a window w(t)
that vanishes at both ends of [t_a, t_b] and integrated by parts,

    −∫ ẇ P dt + ∫ w (β + F) dt = ∫ w u dt,

exactly. P, β and F are linear in the parameters (the arm's
``momentum_regressor`` and ``ndo.friction_model``), so each window gives one
linear equation per joint, from θ and θ̇ alone: no q̈. The Hann window
sin²(π (t − t_a)/T) integrates P's velocity noise over the window instead of
taking it at two instants; w ≡ 1 (``shape="boxcar"``) is the plain
P(t_b) − P(t_a) + ∫ (β + F) dt = ∫ u dt. u is held over each period, so its
integral is exact up to the trapezoid of w; the rest use the trapezoid over
the samples, an O(h²) error. A joint's equation of a window in which it
sticks (moves slower than ``slow_velocity``) is left out: static friction is
not F(q̇).

The fit (§4)
------------
Only base parameters are fitted (``ndo.base_parameters``). A base parameter
whose column the log leaves (nearly) a combination of the others is not
excited by this log: it is held at the prior model's value and reported.
The rest are fitted by weighted least squares (Gautier's): ordinary least
squares first, then each joint's equations weighted by the inverse of that
joint's residual standard deviation, which also gives the standard errors.
The condition number is that of the weighted regressor with its columns
scaled to unit norm (independent of the parameters' units).

Physical consistency (§4)
-------------------------
The base parameters fix only combinations; the full parameters are chosen
closest to the prior (``BaseParameters.full``), and if that leaves a body of
a serial arm inconsistent, the split is chosen again with every body
consistent (``ndo.consistent_parameters``): the dynamics are the same either
way. The identified arm is then built and checked like any arm (bodies, and
M(q) positive definite at the configurations sampled over the joint limits;
for the two-link arm, J(θ) positive definite for every θ). If no consistent
arm has the identified base parameters, the identification is refused
(``IdentificationError``) rather than projected: changing base parameters
would change the dynamics the log showed.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

import ndo
from ndo import friction_model
from ndo.base_parameters import ZERO_COLUMN, BaseParameters
from ndo.consistent_parameters import consistent_full
from ndo.friction_model import JointFriction
from ndo.noise import noise_level

#: Default window of the momentum integral, s.
DEFAULT_WINDOW = 0.2
#: A base parameter is not excited by the log when its scaled column's
#: distance from the span of the others is below this (1/√VIF).
EXCITATION_TOLERANCE = 1e-4
#: Random states for the base parameters (per joint of the arm).
STATES_PER_JOINT = 60
#: A negative Coulomb or viscous term within this many standard errors of 0 is set to 0.
NEGATIVE_FRICTION_SIGMAS = 4.0
#: ...or that explains less than this share of the log.
NEGATIVE_FRICTION_SHARE = 1e-3
#: A joint slower than this fraction of its top speed may be sticking.
STICKING_FRACTION = 0.02
#: Windows whose regressor is built at once (bounds the memory).
WINDOWS_PER_CHUNK = 32
#: The window shapes: a smooth window that vanishes at its ends, or the plain integral.
SHAPES = ("hann", "boxcar")


class IdentificationError(ndo.NdoError):
    """The log cannot give an arm ndo can use (too short, or the identified
    parameters are not physically consistent)."""


@dataclass(frozen=True)
class Identification:
    """What ``identify`` found.

    arm: the identified arm (same class, joints and limits as the prior).
    friction: the identified joint friction (F, with d = −F).
    base: the base parameters (inertial and friction together).
    values: the base parameters' values (B,), the prior's where not excited.
    standard_errors: their standard errors (B,); NaN where not excited.
    excited: (B,) whether the log excites each base parameter.
    condition_number: of the weighted, column-scaled regressor of the excited ones.
    residual: per joint, the RMS residual of the window equations, N·m·s.
    relative_residual: per joint, that over the RMS of ∫ u dt.
    windows: the number of windows (each gives one equation per joint).
    equations: how many of those equations were used (not sticking).
    shape: the windows' shape ("hann" or "boxcar").
    contributions: per base parameter, the RMS of its term in the equations
      over the RMS of their input side: how much of the log it explains (a
      parameter at 1e-4 of it is barely seen, however small its error bar).
    window: their length, s.
    prior_values: the prior model's base parameters (B,).
    """

    arm: ndo.Arm
    friction: JointFriction
    base: BaseParameters
    values: np.ndarray
    standard_errors: np.ndarray
    excited: np.ndarray
    condition_number: float
    residual: np.ndarray
    relative_residual: np.ndarray
    windows: int
    window: float
    prior_values: np.ndarray
    equations: int = 0
    shape: str = "hann"
    contributions: np.ndarray = field(default_factory=lambda: np.zeros(0))
    notes: list[str] = field(default_factory=list)

    @property
    def names(self) -> list[str]:
        """Each base parameter as its combination of the full parameters."""
        return [self.base.describe(b) for b in range(self.base.count)]

    @property
    def not_excited(self) -> list[str]:
        """The base parameters this log does not excite (held at the prior)."""
        return [n for n, e in zip(self.names, self.excited, strict=True) if not e]

    def report(self) -> str:
        """The identification as text: fit, conditioning and every base parameter."""
        n = self.arm.dof
        lines = [
            f"identified {type(self.arm).__name__} ({n} joints) from {self.windows} windows "
            f"of {self.window:g} s (momentum-integral form, {self.shape} windows), "
            f"{self.equations} of their "
            f"{self.windows * n} joint equations used (the others' joint sticks or stands still)",
            f"condition number (weighted, columns scaled): {self.condition_number:.4g}",
            "fit residual per joint (RMS of the window equations, and relative to ∫u dt): "
            + ", ".join(
                f"{i + 1}: {r:.3g} N·m·s ({100 * rr:.2g} %)"
                for i, (r, rr) in enumerate(zip(self.residual, self.relative_residual, strict=True))
            ),
            f"{self.base.count} base parameters ({int(self.excited.sum())} excited by this log):",
        ]
        width = max(len(name) for name in self.names)
        for name, v, s, e, p, c in zip(
            self.names,
            self.values,
            self.standard_errors,
            self.excited,
            self.prior_values,
            self.contributions,
            strict=True,
        ):
            if e:
                rel = f"{100 * s / abs(v):.2g} %" if v != 0 else "inf"
                lines.append(
                    f"  {name:<{width}}  {v: .6g}  ± {s:.2g}  ({rel}; explains {100 * c:.2g} %)"
                )
            else:
                lines.append(f"  {name:<{width}}  {p: .6g}  not excited: the prior's value")
        missing = self.base.unidentifiable()
        if missing:
            lines.append("not identifiable from any motion: " + ", ".join(missing))
        f = self.friction
        lines.append("friction F(q̇) = coulomb sign(q̇) + viscous q̇ + offset (d = −F):")
        for i in range(n):
            lines.append(
                f"  joint {i + 1}: coulomb {f.coulomb[i]:.4g} N·m, viscous {f.viscous[i]:.4g} "
                f"N·m·s/rad, offset {f.offset[i]:.4g} N·m"
            )
        lines.extend(self.notes)
        return "\n".join(lines)


def joint_space_states(
    arm: ndo.Arm, count: int, seed: int = 0
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Random (q, q̇, q̈), each (count, N): q uniform within the joint limits
    (±π where a joint has none), q̇ and q̈ normal."""
    rng = np.random.default_rng(seed)
    n = arm.dof
    lower, upper = np.full(n, -np.pi), np.full(n, np.pi)
    if isinstance(arm, ndo.SerialArm):
        limits = np.asarray(arm.limits)
        finite = np.isfinite(limits[:, 0]) & np.isfinite(limits[:, 1])
        lower[finite], upper[finite] = limits[finite, 0], limits[finite, 1]
    q = rng.uniform(lower, upper, size=(count, n))
    return q, rng.normal(size=(count, n)), rng.normal(size=(count, n))


def base_parameters(arm: ndo.Arm, seed: int = 0) -> BaseParameters:
    """The base parameters of the arm's inertial parameters with joint friction
    (Coulomb, viscous and offset per joint), from random states."""
    n = arm.dof
    names = [*arm.parameter_names, *friction_model.term_names(n)]

    def regressor(q: np.ndarray, dq: np.ndarray, ddq: np.ndarray) -> np.ndarray:
        return np.concatenate([arm.regressor(q, dq, ddq), friction_model.columns(dq)], axis=2)

    return BaseParameters.of(regressor, names, joint_space_states(arm, STATES_PER_JOINT * n, seed))


def _window_weights(
    t: np.ndarray, starts: np.ndarray, length: int, shape: str
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per window, the coefficients of P, of β + F and of u at its samples
    (each (W, length + 1)), so that Σ_k α_k P_k + γ_k (β + F)_k = Σ_k μ_k u_k
    is the window's equation (module docstring)."""
    idx = starts[:, None] + np.arange(length + 1)
    tau = t[idx] - t[starts][:, None]
    steps = np.diff(t[idx], axis=1)  # (W, length)
    span = tau[:, -1:]
    # Trapezoid weights of the samples.
    c = np.zeros_like(tau)
    c[:, :-1] += steps / 2
    c[:, 1:] += steps / 2
    if shape == "boxcar":
        alpha = np.zeros_like(tau)
        alpha[:, 0], alpha[:, -1] = -1.0, 1.0
        gamma = c
        mu = np.concatenate([steps, np.zeros((len(starts), 1))], axis=1)
    else:
        w = np.sin(np.pi * tau / span) ** 2
        w_rate = (np.pi / span) * np.sin(2 * np.pi * tau / span)
        alpha = -c * w_rate
        gamma = c * w
        mu = np.concatenate(
            [steps * (w[:, :-1] + w[:, 1:]) / 2, np.zeros((len(starts), 1))], axis=1
        )
    return alpha, gamma, mu


def _window_equations(
    arm: ndo.Arm,
    t: np.ndarray,
    theta: np.ndarray,
    dtheta: np.ndarray,
    u: np.ndarray,
    starts: np.ndarray,
    length: int,
    shape: str,
) -> tuple[np.ndarray, np.ndarray]:
    """The equations of the windows of `length` periods from each start: the
    regressor (W, N, P + 3N) and the input side (W, N)."""
    span = slice(starts[0], starts[-1] + length + 1)
    y_p, y_beta = arm.momentum_regressor(theta[span], dtheta[span])
    rest = np.concatenate([y_beta, friction_model.columns(dtheta[span])], axis=2)
    y_p = np.concatenate(
        [y_p, np.zeros((y_p.shape[0], y_p.shape[1], rest.shape[2] - y_p.shape[2]))], axis=2
    )
    alpha, gamma, mu = _window_weights(t, starts, length, shape)
    local = starts[:, None] - starts[0] + np.arange(length + 1)
    rows = np.einsum("wk,wknp->wnp", alpha, y_p[local]) + np.einsum(
        "wk,wknp->wnp", gamma, rest[local]
    )
    return rows, np.einsum("wk,wkn->wn", mu, u[span][local])


def _excited(scaled: np.ndarray, tolerance: float) -> np.ndarray:
    """Which columns of a column-scaled regressor to fit: the least independent
    one (smallest distance from the span of the others) is dropped while it is
    below the tolerance."""
    keep = np.ones(scaled.shape[1], dtype=bool)
    gram = scaled.T @ scaled
    while keep.any():
        idx = np.flatnonzero(keep)
        try:
            diagonal = np.diag(np.linalg.inv(gram[np.ix_(idx, idx)]))
        except np.linalg.LinAlgError:
            diagonal = np.full(idx.size, np.inf)
        # (G⁻¹)_jj = 1 / distance²; a singular G gives huge, infinite or
        # (by rounding) negative entries, all of which mean "dependent".
        with np.errstate(divide="ignore", invalid="ignore"):
            distance = np.where(diagonal > 0, 1.0 / np.sqrt(diagonal), 0.0)
        worst = int(np.argmin(distance))
        if distance[worst] >= tolerance:
            break
        keep[idx[worst]] = False
    return keep


def _check_log(theta: np.ndarray, dtheta: np.ndarray, u: np.ndarray, t: np.ndarray, n: int) -> None:
    for name, a in (("theta", theta), ("dtheta", dtheta), ("u", u)):
        if a.ndim != 2 or a.shape[1] != n:
            raise IdentificationError(f"{name}: shape {a.shape} is not (T, {n})")
        if a.shape[0] != t.shape[0]:
            raise IdentificationError(f"{name}: {a.shape[0]} rows, but t has {t.shape[0]}")
        bad = np.argwhere(~np.isfinite(a))
        if bad.size:
            r, c = bad[0]
            raise IdentificationError(f"{name}[{r}, {c}] = {a[r, c]} is not finite")
    if t.ndim != 1 or not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
        raise IdentificationError("t: must be finite and increase strictly")


def identify(
    arm: ndo.Arm,
    theta: Sequence | np.ndarray,
    dtheta: Sequence | np.ndarray,
    u: Sequence | np.ndarray,
    *,
    t: Sequence | np.ndarray | None = None,
    dt: float | None = None,
    window: float = DEFAULT_WINDOW,
    prior_friction: JointFriction | None = None,
    weighted: bool = True,
    excitation_tolerance: float = EXCITATION_TOLERANCE,
    slow_velocity: float | Sequence[float] | None = None,
    shape: str = "hann",
) -> Identification:
    """Identify the base parameters and joint friction of `arm` from a log.

    arm: the prior model: its kinematics are taken as exact, its inertial
      parameters are kept where the log cannot tell them (not excited, or
      regrouped into others).
    theta, dtheta, u: time-first (T, N) arrays; row k's u acts from t_k to
      t_{k+1}, as everywhere in ndo. The log should be free motion: d is
      friction alone (a contact or a payload the model lacks goes into the
      parameters).
    t: sample times (T,), s; or dt, the sample period of a uniform log.
    window: the momentum integral's window, s.
    prior_friction: kept for friction parameters the log does not excite
      (default: none).
    weighted: Gautier's per-joint weighting (else ordinary least squares).
    slow_velocity: per joint (or one for all), rad/s: a joint's equation of a
      window in which it moves slower than this is left out, since a joint
      that sticks feels static friction, which F(q̇) does not describe
      (default: four times the log's velocity noise, and at least 2 % of the
      joint's top speed).
    """
    n = arm.dof
    theta, dtheta, u = (np.asarray(a, dtype=np.float64) for a in (theta, dtheta, u))
    if t is None:
        if dt is None or not dt > 0:
            raise IdentificationError(f"dt: {dt!r}; give t or a dt > 0")
        t = dt * np.arange(theta.shape[0], dtype=np.float64)
    t = np.asarray(t, dtype=np.float64)
    _check_log(theta, dtheta, u, t, n)
    if not window > 0:
        raise IdentificationError(f"window: {window!r} must be > 0")
    if shape not in SHAPES:
        raise IdentificationError(f"shape: {shape!r} must be one of {SHAPES}")
    h = float(np.median(np.diff(t)))
    length = max(2, round(window / h))
    # Hann windows overlap by half (their weights then sum to one over the
    # log); boxcar windows follow each other.
    stride = length if shape == "boxcar" else max(1, length // 2)
    starts = np.arange(0, t.size - length, stride)
    count = starts.size
    base = base_parameters(arm)
    if count * n < 2 * base.count:
        raise IdentificationError(
            f"the log gives {count} windows of {length} samples, {count * n} equations "
            f"for {base.count} base parameters: it must be at least twice as long"
        )
    rows, rhs = [], []
    for w in range(0, count, WINDOWS_PER_CHUNK):
        chunk = starts[w : w + WINDOWS_PER_CHUNK]
        r, y = _window_equations(arm, t, theta, dtheta, u, chunk, length, shape)
        rows.append(base.columns(r))
        rhs.append(y)
    a = np.concatenate(rows)  # (W, N, B)
    y = np.concatenate(rhs)  # (W, N)
    threshold = _sticking_speed(dtheta, slow_velocity)
    speeds = np.abs(dtheta)
    slowest = np.stack(
        [speeds[s0 : s0 + length + 1].min(axis=0) for s0 in starts]
    )  # (W, N): the slowest |q̇_i| over each window
    used = slowest >= threshold  # (W, N): joint i's equation of window w is kept
    if used.sum() < 2 * base.count:
        raise IdentificationError(
            f"only {int(used.sum())} window equations have every joint moving faster than "
            f"slow_velocity ({', '.join(f'{v:.3g}' for v in threshold)}), for {base.count} "
            "base parameters: the log sticks or stands still too much"
        )
    rows_a, rows_y, joint_of = a[used], y[used], np.nonzero(used)[1]

    prior_full = np.concatenate(
        [
            np.asarray(arm.parameters, dtype=np.float64),
            prior_friction.parameters() if prior_friction is not None else np.zeros(3 * n),
        ]
    )
    prior_values = base.base(prior_full)
    norms = np.linalg.norm(rows_a, axis=0)
    # A column the log leaves at rounding level is not excited; scaled to
    # unit norm, its noise would look independent of everything.
    live = norms > ZERO_COLUMN * norms.max()
    excited = np.zeros(base.count, dtype=bool)
    excited[live] = _excited(rows_a[:, live] / norms[live], excitation_tolerance)
    fixed = ~excited
    target = rows_y - rows_a[:, fixed] @ prior_values[fixed]
    free = rows_a[:, excited]

    weights = np.ones(rows_y.size)
    estimate = _solve(free, target, weights)
    if weighted:
        residual = target - free @ estimate
        sigma = np.array([np.sqrt(np.mean(residual[joint_of == i] ** 2)) for i in range(n)])
        per_joint = np.where(sigma > 0, 1.0 / np.where(sigma > 0, sigma, 1.0), 1.0)
        weights = per_joint[joint_of]
        estimate = _solve(free, target, weights)
    wa = free * weights[:, None]
    wy = target * weights
    residual_w = wy - wa @ estimate
    dof_left = max(wa.shape[0] - wa.shape[1], 1)
    s2 = float(residual_w @ residual_w) / dof_left
    wn = np.linalg.norm(wa, axis=0)
    wn[wn == 0.0] = 1.0
    singular = np.linalg.svd(wa / wn, compute_uv=False)
    condition = float(singular[0] / singular[-1]) if singular[-1] > 0 else np.inf
    covariance = s2 * np.linalg.pinv(wa.T @ wa)

    values = prior_values.copy()
    values[excited] = estimate
    errors = np.full(base.count, np.nan)
    errors[excited] = np.sqrt(np.maximum(np.diag(covariance), 0.0))
    contributions = np.sqrt(np.mean((rows_a * values) ** 2, axis=0)) / max(
        float(np.sqrt(np.mean(rows_y**2))), np.finfo(float).tiny
    )
    residual = rows_y - rows_a @ values
    rms = np.array([np.sqrt(np.mean(residual[joint_of == i] ** 2)) for i in range(n)])
    scale = np.array([np.sqrt(np.mean(rows_y[joint_of == i] ** 2)) for i in range(n)])
    relative = np.where(scale > 0, rms / np.where(scale > 0, scale, 1.0), np.inf)

    scale = _parameter_scales(prior_full, arm)
    full = base.full(values, prior_full, scale)
    p = len(arm.parameter_names)
    notes = []
    try:
        identified = arm.with_parameters(full[:p])
    except ndo.NdoError as first:
        if not isinstance(arm, ndo.SerialArm):
            raise IdentificationError(
                f"the identified parameters do not make a physically consistent arm ({first}); "
                "refused rather than projected. A longer or richer excitation (ndo excite) or "
                "a closer prior usually fixes it"
            ) from first
        # The split of each regrouped combination among its parameters is free: choose
        # one that makes every body consistent, then meet β exactly.
        projected = consistent_full(base, values, prior_full, scale, n)
        full = base.full(values, projected, scale)
        try:
            identified = arm.with_parameters(full[:p])
        except ndo.NdoError as err:
            raise IdentificationError(
                f"no physically consistent bodies have the identified base parameters ({err}); "
                "refused rather than projected onto the consistent set, which would change "
                "the dynamics. A longer or richer excitation (ndo excite) usually fixes it"
            ) from err
        notes.append(
            f"the split of the regrouped parameters was moved from the prior's to make every "
            f"body consistent ({first}); the dynamics are those of the base parameters"
        )
    friction = JointFriction.from_parameters(full[p:], n)
    notes += _nonnegative_friction(friction, base, values, errors, contributions, p)
    return Identification(
        arm=identified,
        friction=friction,
        base=base,
        values=values,
        standard_errors=errors,
        excited=excited,
        condition_number=condition,
        residual=rms,
        relative_residual=relative,
        windows=count,
        window=length * h,
        shape=shape,
        prior_values=prior_values,
        equations=int(used.sum()),
        contributions=contributions,
        notes=notes,
    )


def _nonnegative_friction(
    friction: JointFriction,
    base: BaseParameters,
    values: np.ndarray,
    errors: np.ndarray,
    contributions: np.ndarray,
    first: int,
) -> list[str]:
    """Coulomb and viscous terms must be ≥ 0 (friction opposes motion). One that comes out
    negative but within NEGATIVE_FRICTION_SIGMAS standard errors of 0, or explaining less
    than NEGATIVE_FRICTION_SHARE of the log (the standard errors miss systematic errors, and
    a joint without friction comes out at a tiny value of either sign), is set to 0 (in
    `friction` and in `values`); one beyond both is refused: a torque or velocity sign is
    wrong."""
    notes = []
    names = base.names
    for k, name in enumerate(names[first:]):
        term = name.split("_")[0]
        if term not in ("coulomb", "viscous"):
            continue
        joint = int(name.split("_")[1]) - 1
        series = friction.coulomb if term == "coulomb" else friction.viscous
        if series[joint] >= 0:
            continue
        b = int(np.flatnonzero(base.independent == first + k)[0])
        error = errors[b] if np.isfinite(errors[b]) else 0.0
        significant = contributions[b] >= NEGATIVE_FRICTION_SHARE
        if significant and -series[joint] > NEGATIVE_FRICTION_SIGMAS * error:
            raise IdentificationError(
                f"the identified {term} friction of joint {joint + 1} is "
                f"{series[joint]:.4g} ± {error:.2g}: negative, beyond its error bar (friction "
                "opposes motion). Check the signs of u and of dtheta"
            )
        notes.append(
            f"{name} = {series[joint]:.3g} (± {error:.2g}) is 0 within its error bar: set to 0"
        )
        series[joint] = 0.0
        values[b] = 0.0
    return notes


def _parameter_scales(prior: np.ndarray, arm: ndo.Arm) -> np.ndarray:
    """How much each parameter may move when a regrouped difference is shared
    out (``BaseParameters.full``): its prior's magnitude, or for a parameter
    the prior puts at 0 (a product of inertia, a centred first moment) a
    thousandth of the largest of its body's, so that it moves a little."""
    scale = np.abs(prior)
    if isinstance(arm, ndo.SerialArm):
        n = arm.dof
        bodies = scale[: 10 * n].reshape(n, 10)
        floor = 1e-3 * bodies.max(axis=1, keepdims=True)
        scale[: 10 * n] = np.maximum(bodies, floor).ravel()
    return np.where(scale > 0, scale, 1e-3 * max(float(scale.max()), 1.0))


def _solve(a: np.ndarray, y: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """Least squares of the equations a x = y with each row times its weight,
    the columns scaled to unit norm for the solver."""
    wa = a * weights[:, None]
    wy = y * weights
    norms = np.linalg.norm(wa, axis=0)
    norms[norms == 0.0] = 1.0
    x, *_ = np.linalg.lstsq(wa / norms, wy, rcond=None)
    return x / norms


def _sticking_speed(dtheta: np.ndarray, given: float | Sequence[float] | None) -> np.ndarray:
    """Per joint, the speed below which a joint counts as sticking: given, or
    four times the log's velocity noise and at least 2 % of the joint's
    typical top speed (its 99th percentile of |q̇|)."""
    n = dtheta.shape[1]
    if given is not None:
        v = np.broadcast_to(np.asarray(given, dtype=np.float64), (n,)).copy()
        if not np.all(v >= 0):
            raise IdentificationError(f"slow_velocity: {given!r} must be >= 0")
        return v
    top = np.percentile(np.abs(dtheta), 99, axis=0)
    sigma = noise_level(dtheta).sigma if dtheta.shape[0] >= 16 else np.zeros(n)
    return np.maximum(4.0 * sigma, STICKING_FRACTION * top)

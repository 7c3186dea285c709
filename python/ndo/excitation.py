"""Excitation trajectories for identification (docs/identification.md §6).

The trajectory
--------------
Each joint follows a finite Fourier series with base frequency ω_f = 2π / T_f
(T_f the period) and L harmonics (J. Swevers, C. Ganseman, D. B. Tükel,
J. De Schutter, H. Van Brussel, "Optimal robot excitation and identification",
IEEE Trans. Robotics and Automation 13(5), 1997):

    q_i(t)  = q0_i + Σ_l  a_il / (l ω_f) sin(l ω_f t) − b_il / (l ω_f) cos(l ω_f t)
    q̇_i(t) =        Σ_l  a_il cos(l ω_f t) + b_il sin(l ω_f t)
    q̈_i(t) =        Σ_l  l ω_f (−a_il sin(l ω_f t) + b_il cos(l ω_f t))

It is periodic, so a log of several periods can be averaged period by period
(the noise falls, the motion does not), and band-limited to L ω_f, so that
the excitation does not reach the arm's structural resonances and the
velocities and accelerations are known in closed form, without
differentiating measurements.

Starting at rest: q̇(0) = Σ_l a_il and q̈(0) = ω_f Σ_l l b_il, two linear
conditions per joint. With ``start_at_rest`` (the default) the coefficients
are kept on that subspace, so the motion begins and ends every period at rest
at q(0) = q0 − Σ_l b_il / (l ω_f): move the arm to ``trajectory.at(0)`` at
leisure, then run any whole number of periods. This needs L ≥ 2.

The design
----------
The coefficients minimize the condition number of the base regressor
(inertial parameters and joint friction, regrouped as in
``ndo.identification.base_parameters``, after M. Gautier and W. Khalil,
"Direct calculation of minimum set of inertial parameters of serial robots",
IEEE Trans. Robotics and Automation 6(3), 1990) stacked over samples of one
period. The least-squares estimate's sensitivity to noise and model error is
bounded by that condition number, and the trajectory is periodic, so one
period stands for any number of them. Its columns are first scaled to unit
norm: a parameter in kg·m² and one in N·m give columns whose norms differ by
the units alone, and an unscaled condition number would mostly report that
ratio (and be "improved" by motions that only balance the units).

Constraints are met by construction rather than by penalties. A joint's
coefficients are multiplied by the largest factor for which its position
stays within its limits shrunk by ``margin``, and its speed and acceleration
within (1 − margin) of theirs. Every coefficient vector then maps to a
feasible trajectory, so the search needs no penalty weights, and every joint
uses one of its limits fully, which is also what the signal-to-noise ratio
of the log wants. The peaks are bounds, not samples: for a trigonometric polynomial
p of degree L, Bernstein's inequality |p''| ≤ L² max|p| puts the true maximum
within a factor 1 / (1 − π² L² / (2 M²)) of the largest of M equispaced
samples, so the limits hold at every t, not only on a grid.

The search is derivative-free (the condition number is not smooth where two
singular values cross, and the friction's sign(q̇) is not smooth at all):
random starts, the best of them refined by a (1+1) evolution strategy with
the one-fifth success rule (Rechenberg), which moves on to the next best
start whenever its step has shrunk to nothing. Each joint's coefficient
vector is kept at unit norm, since the feasibility scaling makes its length
irrelevant, so one step size fits every joint. It is seeded and
deterministic.

Limits
------
A SerialArm's ``limits`` give the positions and speeds where finite; the
arguments override them. A joint without position limits (a continuous
joint, the two-link arm) swings ±``DEFAULT_HALF_RANGE`` about 0; without a
speed limit it is held to ``DEFAULT_VELOCITY``; URDF has no acceleration
limits, so every joint is held to ``DEFAULT_ACCELERATION`` unless told
otherwise. These defaults are for revolute joints (rad, rad/s, rad/s²); give
a prismatic joint's explicitly if its limits are missing.

numpy only.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

import ndo
from ndo import friction_model
from ndo.base_parameters import BaseParameters
from ndo.identification import STATES_PER_JOINT, base_parameters, joint_space_states

#: Half the swing of a joint without position limits, rad.
DEFAULT_HALF_RANGE = math.pi / 2
#: The speed limit of a joint without one, rad/s.
DEFAULT_VELOCITY = math.pi
#: The acceleration limit of every joint unless given, rad/s².
DEFAULT_ACCELERATION = 10.0
#: Samples per period of the highest harmonic at which peaks are taken; with
#: the Bernstein factor below they bound the true peak.
PEAK_SAMPLES_PER_HARMONIC = 32
#: Samples of one period at which the regressor is stacked, per harmonic.
SAMPLES_PER_HARMONIC = 20
#: Random starts before the evolution strategy.
DEFAULT_STARTS = 16
#: Steps of the evolution strategy.
DEFAULT_ITERATIONS = 1500
#: The strategy's first step (per coefficient, on unit-norm joint vectors).
INITIAL_STEP = 0.1
#: The step's bounds: below the first the search has stalled and starts
#: again; above the second a step would be a random restart.
STEP_BOUNDS = (1e-3, 1.0)

Regressor = Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]


def _bernstein_factor(harmonics: int, samples: int) -> float:
    """The factor from the largest of `samples` equispaced values of a
    trigonometric polynomial of degree `harmonics` to a bound on its maximum."""
    gap = math.pi * harmonics / samples
    return 1.0 / (1.0 - 0.5 * gap * gap)


@dataclass(frozen=True)
class Peaks:
    """Upper bounds on max_t |q − q0|, |q̇| and |q̈| per joint (N,)."""

    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray


@dataclass(frozen=True, eq=False)
class FourierTrajectory:
    """A periodic joint trajectory: per joint a Fourier series of L harmonics
    of 2π / period about centre (module docstring for the equations).

    period: T_f, s. centre: q0, (N,). a, b: the coefficients (N, L), rad/s:
    a[i, l − 1] and b[i, l − 1] are harmonic l's contributions to q̇_i.
    """

    period: float
    centre: np.ndarray
    a: np.ndarray
    b: np.ndarray

    def __post_init__(self) -> None:
        if not (math.isfinite(self.period) and self.period > 0):
            raise ValueError(f"period = {self.period!r}: must be a finite number > 0")
        centre = np.array(self.centre, dtype=np.float64, ndmin=1)
        a = np.array(self.a, dtype=np.float64, ndmin=2)
        b = np.array(self.b, dtype=np.float64, ndmin=2)
        if centre.ndim != 1 or a.shape != b.shape or a.shape[0] != centre.size:
            raise ValueError(
                f"centre {centre.shape}, a {a.shape} and b {b.shape}: expected (N,), (N, L), (N, L)"
            )
        if a.shape[1] < 1:
            raise ValueError("a, b: at least one harmonic")
        for name, v in (("centre", centre), ("a", a), ("b", b)):
            if not np.all(np.isfinite(v)):
                raise ValueError(f"{name}: every value must be finite")
            v.setflags(write=False)
        object.__setattr__(self, "period", float(self.period))
        object.__setattr__(self, "centre", centre)
        object.__setattr__(self, "a", a)
        object.__setattr__(self, "b", b)

    @property
    def dof(self) -> int:
        return int(self.centre.size)

    @property
    def harmonics(self) -> int:
        return int(self.a.shape[1])

    @property
    def omega(self) -> float:
        """ω_f = 2π / period, rad/s."""
        return 2.0 * math.pi / self.period

    @property
    def coefficients(self) -> np.ndarray:
        """(N, 2L): each joint's a then b, the layout of ``_basis``."""
        return np.hstack([self.a, self.b])

    def at(self, t: float | Sequence[float] | np.ndarray) -> tuple[np.ndarray, ...]:
        """(q, q̇, q̈) at the times t, each (T, N)."""
        t = np.atleast_1d(np.asarray(t, dtype=np.float64))
        p, v, acc = _basis(t, self.omega, self.harmonics)
        x = self.coefficients
        return self.centre + p @ x.T, v @ x.T, acc @ x.T

    def peaks(self) -> Peaks:
        """Bounds on the peaks, valid for every t (not only at the samples)."""
        m = PEAK_SAMPLES_PER_HARMONIC * self.harmonics
        return _peaks(_basis_over_period(self.omega, self.harmonics, m), self.coefficients)

    def samples(self, dt: float, periods: int = 1) -> tuple[np.ndarray, ...]:
        """(t, q, q̇, q̈) every dt from 0 to periods · period inclusive: the
        reference to send, at rest at both ends with ``start_at_rest``."""
        if not (math.isfinite(dt) and dt > 0):
            raise ValueError(f"dt = {dt!r}: must be a finite number > 0")
        t = np.arange(round(periods * self.period / dt) + 1) * dt
        return (t, *self.at(t))

    def references(self) -> list[ndo.Fourier]:
        """One ``ndo.Fourier`` per joint, the same series, for
        ``ndo.simulate(reference=...)``: the simulator then follows this
        trajectory with its analytic q̇ and q̈ fed forward. Start the run at
        ``at(0)`` (``theta0``, ``dtheta0``) so that it is followed from t = 0.
        ``ndo.Fourier`` holds at most 8 harmonics (the simulator's fixed
        arrays); ParameterError for more."""
        return [
            ndo.Fourier(self.period, float(q0), tuple(a), tuple(b))
            for q0, a, b in zip(self.centre, self.a.tolist(), self.b.tolist(), strict=True)
        ]

    def scaled(self, factors: np.ndarray) -> FourierTrajectory:
        """The same motion with joint i's swing about the centre times factors[i]."""
        f = np.asarray(factors, dtype=np.float64)[:, None]
        return FourierTrajectory(self.period, self.centre, f * self.a, f * self.b)

    def to_dict(self) -> dict:
        """Plain numbers and lists (JSON or TOML): period, centre, a, b."""
        return {
            "period": self.period,
            "centre": self.centre.tolist(),
            "a": self.a.tolist(),
            "b": self.b.tolist(),
        }

    @classmethod
    def from_dict(cls, d: dict) -> FourierTrajectory:
        """The inverse of ``to_dict``; ValueError names a missing or bad key."""
        missing = [k for k in ("period", "centre", "a", "b") if k not in d]
        if missing:
            raise ValueError(f"missing key(s) {', '.join(missing)}")
        try:
            return cls(float(d["period"]), d["centre"], d["a"], d["b"])
        except (TypeError, ValueError) as err:
            raise ValueError(str(err)) from None

    def to_toml(self) -> str:
        """An ``[excitation]`` table that ``from_toml`` reads back exactly."""

        def row(values: np.ndarray) -> str:
            return "[" + ", ".join(repr(float(v)) for v in values) + "]"

        def rows(matrix: np.ndarray) -> str:
            return "[\n" + "".join(f"  {row(r)},\n" for r in matrix) + "]"

        return (
            "# q_i(t) = centre_i + sum_l a_il/(l w) sin(l w t) - b_il/(l w) cos(l w t),"
            " w = 2 pi / period\n"
            "[excitation]\n"
            f"period = {self.period!r}\n"
            f"centre = {row(self.centre)}\n"
            f"a = {rows(self.a)}\n"
            f"b = {rows(self.b)}\n"
        )

    @classmethod
    def from_toml(cls, text: str) -> FourierTrajectory:
        """The ``[excitation]`` table of a TOML document."""
        try:
            import tomllib
        except ModuleNotFoundError:  # Python < 3.11
            import tomli as tomllib  # type: ignore[no-redef,import-not-found]

        doc = tomllib.loads(text)
        if "excitation" not in doc:
            raise ValueError("no [excitation] table")
        return cls.from_dict(doc["excitation"])


def _basis(t: np.ndarray, omega: float, harmonics: int) -> tuple[np.ndarray, ...]:
    """The series' position (without the centre), velocity and acceleration as
    linear maps of a joint's coefficients [a_1..a_L, b_1..b_L]: each (T, 2L)."""
    w = omega * np.arange(1, harmonics + 1)
    s, c = np.sin(np.outer(t, w)), np.cos(np.outer(t, w))
    position = np.hstack([s / w, -c / w])
    velocity = np.hstack([c, s])
    acceleration = np.hstack([-s * w, c * w])
    return position, velocity, acceleration


def _basis_over_period(omega: float, harmonics: int, samples: int) -> tuple[np.ndarray, ...]:
    """``_basis`` at `samples` equispaced times of one period, with the factor
    that turns their largest value into a bound (the last element)."""
    t = np.arange(samples) * (2.0 * math.pi / omega) / samples
    return (*_basis(t, omega, harmonics), _bernstein_factor(harmonics, samples))


def _peaks(basis: tuple, x: np.ndarray) -> Peaks:
    p, v, acc, factor = basis
    return Peaks(
        *(factor * np.abs(m @ x.T).max(axis=0) for m in (p, v, acc)),
    )


@dataclass(frozen=True)
class ExcitationLimits:
    """What a design must stay within, per joint (N,): lower and upper
    positions, speed and acceleration (all finite)."""

    lower: np.ndarray
    upper: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray

    @property
    def centre(self) -> np.ndarray:
        return 0.5 * (self.lower + self.upper)

    @property
    def half_range(self) -> np.ndarray:
        return 0.5 * (self.upper - self.lower)

    def usage(self, peaks: Peaks) -> np.ndarray:
        """(N, 3): each peak over its limit (position about the centre)."""
        return np.column_stack(
            [
                peaks.position / self.half_range,
                peaks.velocity / self.velocity,
                peaks.acceleration / self.acceleration,
            ]
        )


def _per_joint(name: str, value, n: int) -> np.ndarray:
    v = np.broadcast_to(np.asarray(value, dtype=np.float64), (n,)).copy()
    if not np.all(np.isfinite(v) & (v > 0)):
        raise ValueError(f"{name} = {v.tolist()}: every value must be a finite number > 0")
    return v


def excitation_limits(
    arm: ndo.Arm,
    position_limits=None,
    velocity_limits=None,
    acceleration_limits=None,
) -> ExcitationLimits:
    """The limits a design keeps to: the arguments where given (position
    (N, 2) or one (lower, upper) for every joint; speed and acceleration one
    value or one per joint), else the arm's finite limits, else the defaults."""
    n = arm.dof
    lower, upper = np.full(n, -DEFAULT_HALF_RANGE), np.full(n, DEFAULT_HALF_RANGE)
    velocity = np.full(n, DEFAULT_VELOCITY)
    if isinstance(arm, ndo.SerialArm):
        limits = np.asarray(arm.limits, dtype=np.float64)
        finite = np.isfinite(limits[:, 0]) & np.isfinite(limits[:, 1])
        lower[finite], upper[finite] = limits[finite, 0], limits[finite, 1]
        speed = np.isfinite(limits[:, 2]) & (limits[:, 2] > 0)
        velocity[speed] = limits[speed, 2]
    if position_limits is not None:
        pos = np.broadcast_to(np.asarray(position_limits, dtype=np.float64), (n, 2))
        if not (np.all(np.isfinite(pos)) and np.all(pos[:, 1] > pos[:, 0])):
            raise ValueError(
                f"position_limits = {pos.tolist()}: need finite lower < upper for every joint"
            )
        lower, upper = pos[:, 0].copy(), pos[:, 1].copy()
    if velocity_limits is not None:
        velocity = _per_joint("velocity_limits", velocity_limits, n)
    acceleration = np.full(n, DEFAULT_ACCELERATION)
    if acceleration_limits is not None:
        acceleration = _per_joint("acceleration_limits", acceleration_limits, n)
    return ExcitationLimits(lower, upper, velocity, acceleration)


def _rest_projector(harmonics: int) -> np.ndarray:
    """The orthogonal projector (2L, 2L) onto coefficients with q̇(0) = 0
    (Σ a_l = 0) and q̈(0) = 0 (Σ l b_l = 0)."""
    conditions = np.zeros((2, 2 * harmonics))
    conditions[0, :harmonics] = 1.0
    conditions[1, harmonics:] = np.arange(1, harmonics + 1)
    q, _ = np.linalg.qr(conditions.T)
    return np.eye(2 * harmonics) - q @ q.T


@dataclass
class _Problem:
    """What the search evaluates: coefficient directions → a feasible
    trajectory → the condition number of its scaled base regressor."""

    regressor: Regressor  # the full regressor, inertial then friction columns
    base: BaseParameters
    limits: ExcitationLimits
    margin: float
    period: float
    harmonics: int
    samples: int
    projector: np.ndarray | None
    evaluations: int = 0
    _sample_basis: tuple = field(init=False, repr=False)
    _peak_basis: tuple = field(init=False, repr=False)

    def __post_init__(self) -> None:
        omega = 2.0 * math.pi / self.period
        self._sample_basis = _basis_over_period(omega, self.harmonics, self.samples)[:3]
        self._peak_basis = _basis_over_period(
            omega, self.harmonics, PEAK_SAMPLES_PER_HARMONIC * self.harmonics
        )

    def direction(self, x: np.ndarray) -> np.ndarray:
        """x on the rest subspace (if asked) with unit-norm rows."""
        if self.projector is not None:
            x = x @ self.projector
        norms = np.linalg.norm(x, axis=1, keepdims=True)
        return x / np.where(norms > 0, norms, 1.0)

    def trajectory(self, x: np.ndarray) -> FourierTrajectory:
        """The feasible trajectory of direction x: each joint scaled to the
        largest swing its limits (less the margin) allow."""
        peaks = _peaks(self._peak_basis, x)
        keep = 1.0 - self.margin
        allowed = [
            (keep * self.limits.half_range, peaks.position),
            (keep * self.limits.velocity, peaks.velocity),
            (keep * self.limits.acceleration, peaks.acceleration),
        ]
        factor = np.full(x.shape[0], np.inf)
        for limit, peak in allowed:
            with np.errstate(divide="ignore"):
                factor = np.minimum(factor, np.where(peak > 0, limit / peak, np.inf))
        # A joint whose direction is zero (only when its rest subspace is)
        # stays at its centre.
        factor[~np.isfinite(factor)] = 0.0
        y = factor[:, None] * x
        return FourierTrajectory(
            self.period, self.limits.centre, y[:, : self.harmonics], y[:, self.harmonics :]
        )

    def condition_number(self, trajectory: FourierTrajectory) -> float:
        self.evaluations += 1
        p, v, acc = self._sample_basis
        x = trajectory.coefficients
        states = (trajectory.centre + p @ x.T, v @ x.T, acc @ x.T)
        return scaled_condition_number(self.base.columns(self.regressor(*states)))


def scaled_condition_number(phi: np.ndarray) -> float:
    """The condition number of a regressor (…, B) stacked over its leading
    axes, with its columns scaled to unit norm (inf if a column is zero).

    From the eigenvalues of the scaled Gram matrix (B × B) rather than the
    singular values of the tall stack: several times faster, and squaring
    loses nothing that matters below a condition number of about 1e7.
    """
    stacked = np.asarray(phi, dtype=np.float64).reshape(-1, phi.shape[-1])
    gram = stacked.T @ stacked
    norms = np.sqrt(np.diag(gram))
    if np.any(norms == 0.0):
        return math.inf
    eigenvalues = np.linalg.eigvalsh(gram / np.outer(norms, norms))
    if eigenvalues[0] <= 0.0:
        return math.inf
    return float(math.sqrt(eigenvalues[-1] / eigenvalues[0]))


@dataclass(frozen=True, eq=False)
class ExcitationDesign:
    """What ``design_excitation`` found.

    trajectory: the optimised, feasible trajectory.
    condition_number: its scaled base regressor's condition number.
    start_condition_number: that of the best random start (the search's start).
    limits: the limits it keeps to; margin: the fraction kept free of them.
    usage: (N, 3) peak over limit per joint: position (about the centre),
      speed, acceleration; the largest of a joint's is 1 − margin.
    base: the base parameters whose regressor was conditioned.
    samples: regressor samples per period; evaluations: trajectories tried.
    """

    trajectory: FourierTrajectory
    condition_number: float
    start_condition_number: float
    limits: ExcitationLimits
    margin: float
    usage: np.ndarray
    base: BaseParameters
    samples: int
    evaluations: int

    def report(self) -> str:
        tr = self.trajectory
        lines = [
            f"excitation: {tr.dof} joints, period {tr.period:g} s, {tr.harmonics} harmonics "
            f"(up to {tr.harmonics / tr.period:.3g} Hz)",
            f"condition number of the base regressor ({self.base.count} base parameters, "
            f"columns scaled to unit norm, {self.samples} samples per period): "
            f"{self.condition_number:.4g} (best random start {self.start_condition_number:.4g}, "
            f"{self.evaluations} trajectories tried)",
            f"limits used (peak / limit; at most {100 * (1 - self.margin):.0f} % by the margin):",
        ]
        for i, (p, v, a) in enumerate(self.usage):
            lines.append(
                f"  joint {i + 1}: position {100 * p:.0f} % of "
                f"[{self.limits.lower[i]:.4g}, {self.limits.upper[i]:.4g}] rad, "
                f"speed {100 * v:.0f} % of {self.limits.velocity[i]:.4g} rad/s, "
                f"acceleration {100 * a:.0f} % of {self.limits.acceleration[i]:.4g} rad/s²"
            )
        q0 = tr.at(0.0)[0][0]
        lines.append(
            "starts at rest at q(0) = (" + ", ".join(f"{v:.4g}" for v in q0) + ") rad"
            if np.allclose(tr.at(0.0)[1], 0.0, atol=1e-12)
            else "starts moving at t = 0: ramp in from rest"
        )
        return "\n".join(lines)


def _problem_base(
    arm: ndo.Arm, regressor: Regressor | None, seed: int
) -> tuple[Regressor, BaseParameters]:
    """The full regressor (the arm's or the given inertial one, then the joint
    friction columns) and its base parameters."""
    inertial = arm.regressor if regressor is None else regressor

    def full(q: np.ndarray, dq: np.ndarray, ddq: np.ndarray) -> np.ndarray:
        return np.concatenate([inertial(q, dq, ddq), friction_model.columns(dq)], axis=2)

    if regressor is None:
        return full, base_parameters(arm, seed)
    n = arm.dof
    states = joint_space_states(arm, STATES_PER_JOINT * n, seed)
    count = np.asarray(regressor(*(s[:1] for s in states))).shape[2]
    given = getattr(arm, "parameter_names", None)
    names = list(given) if given is not None and len(given) == count else []
    names = names or [f"p{k + 1}" for k in range(count)]
    return full, BaseParameters.of(full, [*names, *friction_model.term_names(n)], states)


def _search(
    problem: _Problem, shape: tuple[int, int], starts: int, iterations: int, seed: int
) -> tuple[float, float, FourierTrajectory]:
    """The best trajectory found, its condition number and the best random
    start's: random starts, then a (1+1) evolution strategy from the best,
    moving on to the next best whenever it stalls."""
    rng = np.random.default_rng(seed)

    def cost(x: np.ndarray) -> tuple[float, FourierTrajectory]:
        trajectory = problem.trajectory(x)
        return problem.condition_number(trajectory), trajectory

    tried = [problem.direction(rng.normal(size=shape)) for _ in range(starts)]
    scored = [cost(x) for x in tried]
    order = np.argsort([c for c, _ in scored], kind="stable")
    best, trajectory = scored[order[0]]
    start = best
    x, here = tried[order[0]], best
    step = INITIAL_STEP
    restarts = 0
    for _ in range(iterations):
        y = problem.direction(x + step * rng.normal(size=shape))
        c, candidate = cost(y)
        # The one-fifth rule: the step grows on a success and shrinks on a
        # failure so that it settles where about one step in five succeeds.
        if c < here:
            x, here = y, c
            step = min(step * math.exp(0.8), STEP_BOUNDS[1])
            if c < best:
                best, trajectory = c, candidate
        else:
            step *= math.exp(-0.2)
        if step < STEP_BOUNDS[0]:
            # Stalled, in a local minimum or on a ridge where the two
            # smallest singular values cross: the next best start.
            restarts += 1
            k = order[restarts % starts]
            x, here = tried[k], scored[k][0]
            step = INITIAL_STEP
    return best, start, trajectory


def design_excitation(
    arm: ndo.Arm,
    *,
    period: float = 10.0,
    harmonics: int = 5,
    position_limits=None,
    velocity_limits=None,
    acceleration_limits=None,
    margin: float = 0.1,
    samples: int | None = None,
    seed: int = 0,
    iterations: int = DEFAULT_ITERATIONS,
    starts: int = DEFAULT_STARTS,
    start_at_rest: bool = True,
    regressor: Regressor | None = None,
) -> ExcitationDesign:
    """An excitation trajectory for `arm` that minimizes the condition number
    of its base regressor (inertial parameters and joint friction, columns
    scaled to unit norm) within its limits (module docstring).

    period, harmonics: T_f (s) and L. position_limits, velocity_limits,
      acceleration_limits: override the arm's (``excitation_limits``).
    margin: the fraction of each limit left free (0 ≤ margin < 1).
    samples: regressor samples per period (default 20 per harmonic).
    seed: the random starts' and the search's; the same seed gives the same design.
    iterations, starts: the search's budget (evolution-strategy steps, random starts).
    start_at_rest: q̇ = q̈ = 0 at t = 0 (and every period); needs L ≥ 2.
    regressor: the inertial regressor (q, q̇, q̈) → (T, N, P), for an arm
      without ``arm.regressor`` or another parametrization.
    """
    if not (math.isfinite(period) and period > 0):
        raise ValueError(f"period = {period!r}: must be a finite number > 0")
    fewest = 2 if start_at_rest else 1
    if harmonics < fewest:
        why = " (starting at rest takes two conditions per joint)" if start_at_rest else ""
        raise ValueError(f"harmonics = {harmonics}: must be at least {fewest}{why}")
    if not (0.0 <= margin < 1.0):
        raise ValueError(f"margin = {margin!r}: must be in [0, 1)")
    if iterations < 0 or starts < 1:
        raise ValueError(f"iterations = {iterations}, starts = {starts}: need ≥ 0 and ≥ 1")
    samples = SAMPLES_PER_HARMONIC * harmonics if samples is None else int(samples)
    if samples < 2 * harmonics + 1:
        raise ValueError(f"samples = {samples}: cannot resolve {harmonics} harmonics")
    limits = excitation_limits(arm, position_limits, velocity_limits, acceleration_limits)
    full, base = _problem_base(arm, regressor, seed)
    problem = _Problem(
        full,
        base,
        limits,
        margin,
        period,
        harmonics,
        samples,
        _rest_projector(harmonics) if start_at_rest else None,
    )
    best, start, trajectory = _search(problem, (arm.dof, 2 * harmonics), starts, iterations, seed)
    return ExcitationDesign(
        trajectory=trajectory,
        condition_number=best,
        start_condition_number=start,
        limits=limits,
        margin=margin,
        usage=limits.usage(trajectory.peaks()),
        base=base,
        samples=samples,
        evaluations=problem.evaluations,
    )


def condition_number(
    arm: ndo.Arm,
    trajectory: FourierTrajectory,
    *,
    samples: int | None = None,
    regressor: Regressor | None = None,
    seed: int = 0,
) -> float:
    """The scaled condition number ``design_excitation`` minimizes, of any
    trajectory (to compare a design with another motion)."""
    full, base = _problem_base(arm, regressor, seed)
    samples = SAMPLES_PER_HARMONIC * trajectory.harmonics if samples is None else int(samples)
    t = np.arange(samples) * trajectory.period / samples
    return scaled_condition_number(base.columns(full(*trajectory.at(t))))

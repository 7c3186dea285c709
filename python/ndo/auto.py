"""Choosing an observer and its gains for a log, from the log alone (docs/observers.md).

Two things are measured from the data, nothing from the truth:

- the noise per joint of the velocities σ_v and of the angles σ_q, by :func:`ndo.noise_level`;
- how well each candidate's estimate predicts the disturbance that the next samples bring
  in. Each sample's own disturbance comes from the model in one of two ways:

  * from the velocities, by the momentum identity Ṗ = τ + d − β:
    D_k / h = (P_k − P_{k−1} − h u_{k−1} + (h/2)(β_k + β_{k−1})) / h (the momentum observer at
    c·h → ∞);
  * from the angles, by the inverse dynamics with the acceleration of their second difference:
    M(q_k) (θ_{k+1} − 2 θ_k + θ_{k−1}) / h² + n(q_k, θ̇_k) − (u_{k−1} + u_k) / 2.

  Per joint, the angles' is the reference where they tell the velocity better than the
  velocities do (√2 σ_q / h < σ_v / 2: a clean encoder, noisy velocities), the velocities'
  elsewhere. Its noise after sample k + 1 is independent of
  an estimate d̂_k made from the samples up to k, so the mean square of (mean of the reference
  over j = k+2 … k+W) − d̂_k ranks the candidates, joint by joint, by their error plus a common
  offset. Its only bias is the disturbance's drift over the window, which favours estimates
  that lag less.

Each family (the Kalman filter with a random-walk disturbance, with its fixed gain, with its
measurement noise per configuration, and measuring the angles too; the momentum observer;
Chen's observer with Y = diag(c)) is tuned per joint: a grid of one setting for every joint,
then two rounds that scale each joint's setting by a factor from a finer grid (the joints
interact, so each round is scored as a whole). The filter measuring the angles is tuned so at
each of a few angle noises σ_q from the measured one up, and keeps the best. The family whose
tuned observer scores lowest over the joints (the sum of the logarithms) is the choice.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

import ndo
from ndo.noise import NoiseLevel, noise_level

#: The window W of future samples the score averages over.
WINDOW = 20
#: The first grid: one setting for every joint (σ_w in N·m/√s for the Kalman
#: filter, c in 1/s for the others), quarter decades.
KALMAN_GRID = tuple(10.0 ** (k / 4) for k in range(-8, 13))
GAIN_GRID = tuple(10.0 ** (k / 4) for k in range(0, 13))
#: Each refining round scales a joint's setting by one of these.
FACTORS = tuple(10.0 ** (k / 4) for k in range(-4, 5))
#: Refining rounds after the first grid.
ROUNDS = 2
#: The least velocity noise the Kalman filter is told, rad/s: a log whose
#: differences are exactly zero (simulated, or coarsely quantized) still has
#: the arithmetic's.
NOISE_FLOOR = 1e-6
#: The least angle noise the filter measuring θ is told, rad: as NOISE_FLOOR.
ANGLE_FLOOR = 1e-9
#: The angle noises the filter measuring θ is tuned at, as multiples of the
#: measured one: a log's angles may be cleaner than their third differences say
#: (a simulator's), or the model may match them less well than their noise.
ANGLE_FACTORS = (1.0, 10.0, 100.0, 1e3, 1e4)
#: Its first grid of σ_w: half decades (it runs at each σ_q).
ANGLE_KALMAN_GRID = KALMAN_GRID[::2]
#: The families, in the order they are reported: the Kalman filter with its fixed
#: gain, per configuration and measuring θ too, the momentum observer, and Chen's.
FAMILIES = ("kalman", "kalman_per_configuration", "kalman_position", "momentum", "chen")
#: The families that are Kalman filters (--observer kalman).
KALMAN_FAMILIES = ("kalman", "kalman_per_configuration", "kalman_position")


@dataclass(frozen=True)
class Choice:
    """What :func:`choose` picked, and why.

    family: one of FAMILIES.
    settings: the keyword arguments of ndo.Observer besides arm and dt.
    noise: the velocity noise measured from the log.
    angle_noise: the angle noise measured from the log.
    scores: per family, its tuned observer's score per joint (mean square of the
      prediction error, N·m²), and the settings that gave it.
    """

    family: str
    settings: dict[str, Any]
    noise: NoiseLevel
    scores: dict[str, tuple[np.ndarray, dict[str, Any]]] = field(repr=False)
    angle_noise: NoiseLevel | None = field(default=None, repr=False)

    @property
    def observer(self) -> str:
        """The observer picked: "kalman", "momentum" or "chen"."""
        return str(self.settings["observer"])

    def build(self, arm: ndo.Arm, dt: float, **guard: Any) -> ndo.Observer:
        """The chosen observer, fresh, with any guard arguments."""
        return ndo.Observer(arm, dt=dt, **self.settings, **guard)

    def explain(self) -> str:
        """What was picked and why, in a few lines."""
        sigma = ", ".join(f"{s:.3g}" for s in self.noise.sigma)
        lines = [f"auto: velocity noise {sigma} rad/s (ndo.noise_level)"]
        if self.angle_noise is not None:
            angles = ", ".join(f"{s:.3g}" for s in self.angle_noise.sigma)
            lines.append(f"auto: angle noise {angles} rad (ndo.noise_level of theta)")
        totals = {f: float(np.sum(np.log(s))) for f, (s, _) in self.scores.items()}
        best = min(totals.values())
        for family, (score, settings) in self.scores.items():
            mark = "picked" if family == self.family else "      "
            rms = ", ".join(f"{np.sqrt(x):.3g}" for x in score)
            ratio = float(np.exp((totals[family] - best) / len(score)))
            lines.append(
                f"auto: {mark} {family}: {describe(settings)}; prediction error {rms} N·m "
                f"({ratio:.3g}× the best, geometric mean over joints)"
            )
        return "\n".join(lines)


def describe(settings: dict[str, Any]) -> str:
    """Observer settings as text, without the observer's name and the velocity noise:
    ``disturbance_rate=(0.3, 1.2)``, ``c=50``."""
    parts = []
    for key, value in settings.items():
        if key in ("observer", "velocity_noise") or (key == "position_noise" and value is None):
            continue
        if isinstance(value, tuple):
            value = "(" + ", ".join(f"{v:.3g}" for v in value) + ")"
        elif isinstance(value, float):
            value = f"{value:.3g}"
        parts.append(f"{key}={value}")
    return ", ".join(parts)


def one_period_disturbance(
    arm: ndo.Arm, theta: np.ndarray, dtheta: np.ndarray, u: np.ndarray, dt: float, periods=None
) -> np.ndarray:
    """D_k / h for every row: the disturbance each period brought in, with its noise."""
    # The momentum observer's update at e^(−c h) = 0 is exactly D_k / h.
    raw = ndo.Observer(arm, c=1e3 / dt, dt=dt, observer="momentum")
    return raw.run(theta, dtheta, u, dt=periods)


def angle_disturbance(
    arm: ndo.Arm,
    theta: np.ndarray,
    dtheta: np.ndarray,
    u: np.ndarray,
    dt: float,
    periods=None,
    inertias: np.ndarray | None = None,
) -> np.ndarray:
    """Per row k, the disturbance the angles show: M(q_k) q̈_k + n(q_k, θ̇_k) − ū_k, q̈_k
    from the second difference of θ over the periods around t_k and ū_k the mean of the
    inputs over them (u_{k−1} and u_k); the first and last rows repeat their neighbours.
    inertias: M(q_k) for every row, if already computed."""
    rows = theta.shape[0]
    h = np.full(rows, dt) if periods is None else np.asarray(periods, dtype=float)
    before, after = h[1:-1], h[2:]  # t_k − t_{k−1} and t_{k+1} − t_k
    step = np.diff(theta, axis=0)
    acceleration = 2.0 * (step[1:] / after[:, None] - step[:-1] / before[:, None])
    acceleration /= (before + after)[:, None]
    mean_u = (u[:-2] * before[:, None] + u[1:-1] * after[:, None]) / (before + after)[:, None]
    m = inertias if inertias is not None else inertia_of_rows(arm, theta)
    bias = np.array([np.asarray(arm.bias(theta[k], dtheta[k])) for k in range(1, rows - 1)])
    inner = np.einsum("kij,kj->ki", m[1:-1], acceleration) + bias - mean_u
    return np.vstack([inner[:1], inner, inner[-1:]])


def inertia_of_rows(arm: ndo.Arm, theta: np.ndarray) -> np.ndarray:
    """M(q_k) for every row, shape (T, N, N)."""
    return np.array([np.asarray(arm.inertia(q)) for q in theta])


#: How much quieter than the measured velocity the velocity differenced from
#: the angles must be for the angles to count as the better measurement.
ANGLE_MARGIN = 2.0


def angles_informative(velocity: NoiseLevel, angles: NoiseLevel, periods: Any) -> np.ndarray:
    """Per joint, whether the angles tell the velocity better than the velocities do:
    √2 σ_q / h, the noise of (θ_k − θ_{k−1}) / h, is below σ_v / ANGLE_MARGIN. Where it
    is, the angles' disturbance is the score's reference and the filter measuring θ is a
    candidate; where it is not (a simulator's exact velocities), it adds nothing."""
    h = float(np.median(np.atleast_1d(np.asarray(periods, dtype=float))))
    from_angles = math.sqrt(2.0) * np.asarray(angles.sigma, dtype=float) / h
    return from_angles * ANGLE_MARGIN < np.asarray(velocity.sigma, dtype=float)


def prediction_score(
    raw: np.ndarray, d_hat: np.ndarray, window: int = WINDOW, skip: int = 0
) -> np.ndarray:
    """Per joint, the mean square of (mean of raw[k+2 … k+window]) − d_hat[k] over k ≥ skip."""
    total = np.vstack([np.zeros((1, raw.shape[1])), np.cumsum(raw, axis=0)])
    k = np.arange(skip, raw.shape[0] - window)
    future = (total[k + window + 1] - total[k + 2]) / (window - 1)
    return np.mean((future - d_hat[k]) ** 2, axis=0)


def choose(
    arm: ndo.Arm,
    theta: Any,
    dtheta: Any,
    u: Any,
    dt: float,
    *,
    periods: Any = None,
    noise: NoiseLevel | None = None,
    families: tuple[str, ...] = FAMILIES,
    window: int = WINDOW,
) -> Choice:
    """The observer and gains for this log (time-first (T, N) arrays, u as in Observer.run).

    periods: optional (T,) periods, as Observer.run's dt. noise: the velocity noise, if
    already measured. families: the observers to consider. About 70 runs of each family over
    the log: a second or two for a 5 s log at 1 kHz on a 7-joint arm.
    """
    theta, dtheta, u = (np.asarray(x, dtype=float) for x in (theta, dtheta, u))
    if theta.ndim != 2 or theta.shape[0] < 4 * window:
        raise ndo.InputError(
            f"theta: auto needs a (T, N) log of at least {4 * window} rows, got shape {theta.shape}"
        )
    unknown = [f for f in families if f not in FAMILIES]
    if unknown or not families:
        raise ndo.ParameterError(
            f"families = {families!r} is invalid: expected a non-empty subset of {FAMILIES}"
        )
    noise = noise if noise is not None else noise_level(dtheta)
    angle_noise = noise_level(theta)
    informative = angles_informative(noise, angle_noise, dt if periods is None else periods)
    raw = one_period_disturbance(arm, theta, dtheta, u, dt, periods)
    if np.any(informative):
        by_angles = angle_disturbance(arm, theta, dtheta, u, dt, periods)
        raw = np.where(informative, by_angles, raw)
    else:
        families = tuple(f for f in families if f != "kalman_position") or families
    # The first tenth of the log is the observers' start-up, not their steady error.
    skip = theta.shape[0] // 10

    def score(settings: dict[str, Any]) -> np.ndarray:
        d_hat = ndo.Observer(arm, dt=dt, **settings).run(theta, dtheta, u, dt=periods)
        if not np.all(np.isfinite(d_hat)):
            return np.full(theta.shape[1], np.inf)
        return prediction_score(raw, d_hat, window, skip)

    sigma_v = np.maximum(np.asarray(noise.sigma, dtype=float), NOISE_FLOOR)
    sigma_q = np.maximum(np.asarray(angle_noise.sigma, dtype=float), ANGLE_FLOOR)
    makers = _families(sigma_v)
    scores = {}
    for family in families:
        if family == "kalman_position":
            scores[family] = _tune_angles(sigma_v, sigma_q, score, theta.shape[1])
            continue
        make, grid = makers[family]
        scores[family] = _tune(make, grid, score, theta.shape[1])
    totals = {f: _total(s) for f, (s, _) in scores.items()}
    picked = min(totals, key=totals.__getitem__)
    return Choice(picked, scores[picked][1], noise, scores, angle_noise)


def _total(score: np.ndarray) -> float:
    """A tuned observer's score over the joints: the sum of the logarithms."""
    return float(np.sum(np.log(score)))


def _tune_angles(
    sigma_v: np.ndarray,
    sigma_q: np.ndarray,
    score: Callable[[dict[str, Any]], np.ndarray],
    joints: int,
) -> tuple[np.ndarray, dict[str, Any]]:
    """The filter measuring θ: tuned in σ_w at each angle noise of ANGLE_FACTORS (one
    for every joint), the best of those kept."""
    per_joint = lambda x: tuple(float(v) for v in x)  # noqa: E731

    def make(rate: np.ndarray, position: np.ndarray) -> dict[str, Any]:
        return {
            "observer": "kalman",
            "velocity_noise": per_joint(sigma_v),
            "disturbance_rate": per_joint(rate),
            "position_noise": per_joint(position),
        }

    safe = _safe(score, joints)
    tuned = []
    for factor in ANGLE_FACTORS:
        position = sigma_q * factor
        result = _tune(lambda x, q=position: make(x, q), ANGLE_KALMAN_GRID, score, joints)
        tuned.append((_total(result[0]), position, result[1]))
    _, position, settings = min(tuned, key=lambda t: t[0])
    return safe(settings), settings


def _safe(
    score: Callable[[dict[str, Any]], np.ndarray], joints: int
) -> Callable[[dict[str, Any]], np.ndarray]:
    """The score, with +inf on every joint for settings the observer refuses."""

    def safe(settings: dict[str, Any]) -> np.ndarray:
        try:
            return score(settings)
        except ndo.NdoError:
            return np.full(joints, np.inf)

    return safe


def _refine(
    make: Callable[[np.ndarray], dict[str, Any]],
    setting: np.ndarray,
    factors: tuple[float, ...],
    safe: Callable[[dict[str, Any]], np.ndarray],
) -> np.ndarray:
    """One round: each joint's setting scaled by the factor that scored best for it."""
    table = np.array([safe(make(setting * f)) for f in factors])
    return setting * np.array(factors)[np.argmin(table, axis=0)]


def _families(
    sigma: np.ndarray,
) -> dict[str, tuple[Callable[[np.ndarray], dict[str, Any]], tuple[float, ...]]]:
    """family: (per-joint setting ↦ Observer keyword arguments, first grid)."""
    per_joint = lambda x: tuple(float(v) for v in x)  # noqa: E731
    return {
        "kalman": (
            lambda x: {
                "observer": "kalman",
                "velocity_noise": per_joint(sigma),
                "disturbance_rate": per_joint(x),
            },
            KALMAN_GRID,
        ),
        "kalman_per_configuration": (
            lambda x: {
                "observer": "kalman",
                "velocity_noise": per_joint(sigma),
                "disturbance_rate": per_joint(x),
                "per_configuration": True,
            },
            KALMAN_GRID,
        ),
        "momentum": (lambda x: {"observer": "momentum", "c": per_joint(x)}, GAIN_GRID),
        "chen": (lambda x: {"observer": "chen", "c": per_joint(x)}, GAIN_GRID),
    }


def _tune(
    make: Callable[[np.ndarray], dict[str, Any]],
    grid: tuple[float, ...],
    score: Callable[[dict[str, Any]], np.ndarray],
    joints: int,
) -> tuple[np.ndarray, dict[str, Any]]:
    """Per-joint settings: the best of a common grid, then scaled joint by joint."""
    safe = _safe(score, joints)
    values = np.array(grid)
    table = np.array([safe(make(np.full(joints, g))) for g in values])
    setting = values[np.argmin(table, axis=0)]
    for _ in range(ROUNDS):
        setting = _refine(make, setting, FACTORS, safe)
    settings = make(setting)
    return safe(settings), settings


#: The disturbance rate Observer.auto gives the Kalman filter without a log,
#: N·m/√s: within the range the tuned filters chose on the test logs (0.1–5.6).
DEFAULT_RATE = 1.0


def observer(
    arm: ndo.Arm,
    dt: float,
    noise: Any = None,
    *,
    log: tuple[Any, ...] | None = None,
    **guard: Any,
) -> ndo.Observer:
    """The observer auto picks (Observer.auto). With log = (theta, dtheta, u) or
    (theta, dtheta, u, periods), :func:`choose` tunes every family on it (noise, if given,
    replaces the measured velocity noise). Without a log, the Kalman filter with a
    random-walk disturbance, told the velocity noise `noise` (rad/s, one value, one per
    joint, or a NoiseLevel), and disturbance_rate = DEFAULT_RATE."""
    level = noise if isinstance(noise, NoiseLevel) else None
    if log is not None:
        if len(log) not in (3, 4):
            raise ndo.ParameterError(
                f"log has {len(log)} parts: expected (theta, dtheta, u) or "
                "(theta, dtheta, u, periods)"
            )
        theta, dtheta, u, *rest = log
        if noise is not None and level is None:
            sigma = np.broadcast_to(np.asarray(noise, dtype=float), (np.shape(theta)[1],))
            level = NoiseLevel.given(sigma, len(theta))
        choice = choose(arm, theta, dtheta, u, dt, periods=rest[0] if rest else None, noise=level)
        return choice.build(arm, dt, **guard)
    if noise is None:
        raise ndo.ParameterError(
            "noise: Observer.auto needs the velocity noise (rad/s; ndo.noise_level measures "
            "it) or a log to measure it from"
        )
    sigma = level.sigma if level is not None else noise
    return ndo.Observer(
        arm,
        dt=dt,
        observer="kalman",
        velocity_noise=sigma,
        disturbance_rate=DEFAULT_RATE,
        **guard,
    )

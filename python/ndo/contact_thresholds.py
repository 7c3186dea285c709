"""Detection thresholds from a free-motion log, for a chosen false-alarm rate (docs/contact.md).

The detector starts an event when some joint's |τ_ext| stays above its `on` level for
`min_on` seconds. On a log without contact, the level a joint's residual *holds* for min_on,

    s_i(t) = min over [t − min_on, t] of |τ_ext,i|,

crosses L upwards once per false alarm at threshold L. So the false alarms per hour at L are
the upcrossings of s_i through L per hour of the log, which is counted directly where the log
has some, and extrapolated beyond its largest excursion from the tail of those counts: a
residual's excursions above high levels grow rarer exponentially (for a Gaussian residual as
exp(−L²/2σ²), Rice's formula; for the heavier tails of friction and model error, more slowly),
so log(rate) is fitted by a straight line in L over the top tenth of the counted levels,
where it falls fastest. The target rate is split evenly over
the joints. A threshold is never below 1.05 times the largest level the log held: a
calibration log shows what the free motion does, and a threshold it crossed would alarm on it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: Levels the counts are taken at, per joint.
LEVELS = 200
#: The extrapolation uses the levels with at least this many upcrossings...
MIN_COUNT = 2
#: ...in the upper part of the counted range (this fraction of its levels, and at least
#: TAIL_LEVELS of them): where the tail falls fastest, so that a residual with bounded
#: excursions (friction, lag) is not extrapolated as if its tail were long.
TAIL = 0.1
TAIL_LEVELS = 5
#: A threshold is at least this factor above the largest level the log held.
FLOOR = 1.05
#: The off level of the hysteresis, as a fraction of the on level.
OFF_FRACTION = 0.5


@dataclass(frozen=True)
class Thresholds:
    """Per-joint detection levels and how they were chosen.

    on, off: the hysteresis levels, N·m (off = OFF_FRACTION · on).
    held: the largest level each joint's residual held for min_on on the calibration log.
    rate: the false alarms per hour expected at `on`, per joint (the extrapolation).
    hours: the calibration log's length.
    """

    on: np.ndarray
    off: np.ndarray
    held: np.ndarray
    rate: np.ndarray
    hours: float
    min_on: float

    def describe(self) -> str:
        joints = ", ".join(
            f"{i + 1}: on {on:.3g}, off {off:.3g} N·m (held {held:.3g})"
            for i, (on, off, held) in enumerate(zip(self.on, self.off, self.held, strict=True))
        )
        return (
            f"thresholds from {self.hours * 3600:.4g} s of free motion, min_on "
            f"{self.min_on * 1000:.3g} ms, {self.rate.sum():.3g} false alarms per hour "
            f"expected: {joints}"
        )


def held_level(residual: np.ndarray, samples: int) -> np.ndarray:
    """s(t): the level |residual| held over the last `samples` samples, per joint (T, N);
    the first samples − 1 rows, which have no full window, are 0."""
    magnitude = np.abs(np.asarray(residual, dtype=np.float64))
    out = np.zeros_like(magnitude)
    if samples <= 1:
        return magnitude
    windows = np.lib.stride_tricks.sliding_window_view(magnitude, samples, axis=0)
    out[samples - 1 :] = windows.min(axis=-1)
    return out


def upcrossings(level: np.ndarray, thresholds: np.ndarray) -> np.ndarray:
    """How many times each column of `level` crosses each threshold upwards: (L, N) for
    thresholds (L, N)."""
    above = level[None, :, :] > thresholds[:, None, :]
    return np.count_nonzero(above[:, 1:] & ~above[:, :-1], axis=1) + above[:, 0]


def calibrate(
    residual: np.ndarray, dt: float, false_alarms_per_hour: float, min_on: float
) -> Thresholds:
    """On levels for a free-motion log's residual τ_ext (T, N) sampled every dt seconds,
    so that the detector with this min_on raises about false_alarms_per_hour in all."""
    residual = np.asarray(residual, dtype=np.float64)
    if residual.ndim != 2 or residual.shape[0] < 2:
        raise ValueError(f"residual: shape {residual.shape} is not (T, N) with T >= 2")
    if not np.all(np.isfinite(residual)):
        raise ValueError("residual: not finite")
    if not (false_alarms_per_hour > 0 and np.isfinite(false_alarms_per_hour)):
        raise ValueError(f"false_alarms_per_hour: {false_alarms_per_hour!r} must be > 0")
    if not (dt > 0 and min_on >= 0):
        raise ValueError(f"dt = {dt!r} must be > 0 and min_on = {min_on!r} >= 0")
    n = residual.shape[1]
    hours = residual.shape[0] * dt / 3600.0
    samples = max(1, round(min_on / dt) + 1)
    held = held_level(residual, samples)
    top = held.max(axis=0)
    target = false_alarms_per_hour / n
    on = np.empty(n)
    rate = np.empty(n)
    for i in range(n):
        if top[i] <= 0.0:
            on[i], rate[i] = np.finfo(float).tiny, 0.0
            continue
        levels = np.linspace(0.0, top[i], LEVELS, endpoint=False)[1:]
        counts = upcrossings(held[:, i : i + 1], levels[:, None])[:, 0]
        rates = counts / hours
        usable = np.flatnonzero(counts >= MIN_COUNT)
        floor = FLOOR * top[i]
        if usable.size < TAIL_LEVELS:
            on[i], rate[i] = floor, 1.0 / hours
            continue
        tail = usable[min(int(len(usable) * (1 - TAIL)), len(usable) - TAIL_LEVELS) :]
        slope, intercept = np.polyfit(levels[tail], np.log(rates[tail]), 1)
        if slope >= 0:  # no decay to extrapolate: stay above everything seen
            on[i], rate[i] = floor, 1.0 / hours
            continue
        extrapolated = (np.log(target) - intercept) / slope
        on[i] = max(extrapolated, floor)
        rate[i] = float(np.exp(intercept + slope * on[i]))
    return Thresholds(on, OFF_FRACTION * on, top, rate, hours, min_on)

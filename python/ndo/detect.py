"""`ndo detect`: contacts in a log, from the observer's external-torque residual (docs/contact.md).

τ_ext = d̂ + F(θ̇): the observer's estimate of what acts on the arm, less the friction model's
share (friction acts as d = −F), so that friction does not look like contact. The detector
(``ndo.ContactMonitor``) starts an event when a joint's |τ_ext| stays above its on level for
min_on and ends it when every joint has been below its off level for min_off. The link it
isolates is the body of the last joint over threshold: a contact on body k leaves the joints
after k without residual, so the contact is on that body (or on a part of the chain beyond it
whose residual stayed below the thresholds).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import ndo
from ndo.contact_thresholds import OFF_FRACTION, Thresholds, calibrate
from ndo.errors import FileError, OptionError
from ndo.friction_model import JointFriction
from ndo.logio import LogReader
from ndo.sampling import SampleTime, StepStats

#: Defaults of the detector's durations, s.
MIN_ON = 0.003
MIN_OFF = 0.05
#: The false-alarm rate --calibrate aims at without --false-alarms-per-hour.
FALSE_ALARMS_PER_HOUR = 1.0


@dataclass(frozen=True)
class Log:
    """A whole log's columns."""

    name: str
    t: np.ndarray
    theta: np.ndarray
    dtheta: np.ndarray
    u: np.ndarray
    h: float


def read_log(path: str, n: int) -> Log:
    """Every row of a log in the estimate format, with its nominal period."""
    with LogReader(path, joints=n) as reader:
        chunks = list(reader.chunks())
        name = reader.name
    if not chunks:
        raise FileError(name, None, None, "no rows")
    data = np.vstack([c.data for c in chunks])
    whole = type(chunks[0])(0, data)
    stats = StepStats()
    stats.add(whole.t)
    sample_time = SampleTime.of(stats, name, None)
    return Log(name, whole.t, whole.theta, whole.dtheta, whole.u, sample_time.h)


def friction_for(arm: ndo.Arm, from_file: JointFriction | None, choice: str) -> tuple:
    """The friction model τ_ext leaves out, and what it is: `choice` is "file" (the arm
    file's [friction]), "urdf" (the URDF's <dynamics friction damping>), "none", or "auto"
    (the file's, else the URDF's if it has any, else none)."""
    n = arm.dof
    urdf = None
    if isinstance(arm, ndo.SerialArm):
        coulomb, viscous = np.asarray(arm.friction), np.asarray(arm.damping)
        if np.any(coulomb != 0) or np.any(viscous != 0):
            urdf = JointFriction(coulomb, viscous, np.zeros(n))
    if choice == "auto":
        choice = "file" if from_file is not None else ("urdf" if urdf is not None else "none")
    if choice == "file":
        if from_file is None:
            raise OptionError("--friction file: the arm file has no [friction] table")
        return from_file, "the arm file's [friction]"
    if choice == "urdf":
        if urdf is None:
            raise OptionError("--friction urdf: the URDF gives no <dynamics friction damping>")
        return urdf, "the URDF's <dynamics friction damping>"
    return None, "none: τ_ext is the whole d̂"


def monitor_for(
    observer: ndo.Observer,
    thresholds: Thresholds | None,
    on: np.ndarray | None,
    friction: JointFriction | None,
    min_on: float,
    min_off: float,
) -> ndo.ContactMonitor:
    levels = thresholds.on if thresholds is not None else on
    off = thresholds.off if thresholds is not None else OFF_FRACTION * np.asarray(levels)
    terms = None
    if friction is not None:
        terms = (tuple(friction.coulomb), tuple(friction.viscous), tuple(friction.offset))
    return ndo.ContactMonitor(
        observer,
        on=tuple(float(v) for v in levels),
        off=tuple(float(v) for v in off),
        min_on=min_on,
        min_off=min_off,
        friction=terms,
    )


def residual(observer: ndo.Observer, friction: JointFriction | None, log: Log) -> np.ndarray:
    """τ_ext over a log (the calibration's input): d̂ + F(θ̇)."""
    d_hat = observer.run(log.theta, log.dtheta, log.u, dt=np.diff(log.t, prepend=log.t[0]))
    if friction is None:
        return d_hat
    return d_hat + friction.torque(log.dtheta)


def calibrated(
    make_observer, friction: JointFriction | None, free: Log, rate: float, min_on: float
) -> Thresholds:
    """Thresholds from a free-motion log's residual for `rate` false alarms per hour."""
    try:
        return calibrate(residual(make_observer(free.h), friction, free), free.h, rate, min_on)
    except ValueError as err:
        raise FileError(free.name, None, None, f"cannot calibrate on it: {err}") from None


def link_of(arm: ndo.Arm, joint: int) -> str:
    """The URDF name of the body joint `joint` (1-based) moves, or ``body<joint>``."""
    links = getattr(arm, "body_links", None)
    if links and links[joint - 1]:
        return links[joint - 1][0]
    return f"body{joint}"

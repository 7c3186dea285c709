"""False alarms of `ndo detect`'s thresholds on ten minutes of free motion (docs/contact.md §5).

    python scripts/contact_false_alarms.py          # about three minutes

Calibrates the momentum observer's (c = 200) thresholds on 30 s of the Panda's free motion
(tests/mujoco_urdf.py, random sines of seed 5) for one false alarm per hour, as
tests/test_contact_panda.py does, then counts the events the contact monitor raises on twenty
other 30 s free motions (seeds 20 to 39).
"""

from __future__ import annotations

import os
import sys

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests"))

import numpy as np

import mujoco_urdf as mu
import ndo
from ndo.contact_thresholds import calibrate
from ndo.friction_model import JointFriction

C, DT, MIN_ON, MIN_OFF = 200.0, 1e-3, 0.003, 0.05


def _free(seed: int) -> mu.Run:
    trajectory = mu.Trajectory.random(mu.PANDA.centre, seed=seed, speed=1.0)
    return mu.run_closed_loop(mu.PANDA, trajectory, duration=30.0, friction_time_constant=0.002)


def main() -> None:
    robot = mu.PANDA
    arm = robot.arm()
    friction = JointFriction(np.array(robot.frictionloss), np.array(robot.damping), np.zeros(7))
    terms = (tuple(friction.coulomb), tuple(friction.viscous), tuple(friction.offset))

    def observer() -> ndo.Observer:
        return ndo.Observer(arm, C, DT, observer="momentum")

    calibration = _free(5)
    residual = observer().run(calibration.theta, calibration.dtheta, calibration.u)
    thresholds = calibrate(residual + friction.torque(calibration.dtheta), DT, 1.0, MIN_ON)
    print(thresholds.describe())
    alarms, seconds = 0, 0.0
    for seed in range(20, 40):
        run = _free(seed)
        monitor = ndo.ContactMonitor(
            observer(),
            tuple(thresholds.on),
            tuple(thresholds.off),
            min_on=MIN_ON,
            min_off=MIN_OFF,
            friction=terms,
        )
        _, events = monitor.run(run.t, run.theta, run.dtheta, run.u)
        alarms += len(events) + (monitor.ongoing is not None)
        seconds += run.t[-1] - run.t[0]
    print(f"{alarms} false alarms in {seconds:.0f} s of free motion")


if __name__ == "__main__":
    main()

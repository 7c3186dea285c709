"""Does the Kalman filter need its gain per configuration? ndo's filter takes the measurement
noise M R M at one reference configuration and keeps a fixed steady-state gain. The filter
that takes M(q_k) R M(q_k) at every sample and carries its covariance (the time-varying
Kalman filter, benches/reference_impls.py's PinocchioKalman with per_configuration=True) is
what a gain per configuration would reach at best. Both run on the Panda MuJoCo logs of
benches/compare_observers.py at 0.01 and 0.05 rad/s of velocity noise, starting from the
σ_w that auto picks for the fixed filter and scaled by each of FACTORS; each joint keeps its
best over the factors (against the truth, so each filter at its own best). The report is
RMS(d − d̂)/RMS(d) per joint and the ratio fixed / time-varying.

    python benches/kalman_per_configuration.py
"""

from __future__ import annotations

import os
import sys

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402

FACTORS = (0.25, 0.5, 1.0, 2.0, 4.0)

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import compare_observers as co  # noqa: E402
from reference_impls import PinocchioKalman  # noqa: E402

import mujoco_urdf as mu  # noqa: E402
import ndo  # noqa: E402


def main() -> None:
    from robot_models import pinocchio_model

    log = co.urdf_log("panda")
    robot = mu.ROBOTS["panda"]
    model = pinocchio_model(robot.path, list(log.arm.locked_joints))
    model.armature = np.asarray(robot.armature, dtype=float)
    print(
        "| noise (rad/s) | fixed gain (ndo) | gain per configuration | fixed / per configuration |"
    )
    print("|---|---|---|---|")
    for level in (1, 2):
        dtheta = co.noisy_velocities(log, 1, level)
        choice = ndo.choose_observer(log.arm, log.theta, dtheta, log.u, co.DT, families=("kalman",))
        base = choice.build(log.arm, co.DT)
        fixed, varying = [], []
        for f in FACTORS:
            rate = tuple(f * r for r in base.disturbance_rate)
            obs = ndo.Observer(
                log.arm,
                dt=co.DT,
                observer="kalman",
                velocity_noise=base.velocity_noise,
                disturbance_rate=rate,
            )
            fixed.append(co.relative_rms(log, obs.run(log.theta, dtheta, log.u)))
            ref = PinocchioKalman(
                model, obs.velocity_noise, rate, co.DT, False, obs.reference, per_configuration=True
            )
            d_hat = np.array(
                [
                    ref.step(log.theta[k], dtheta[k], log.u[k - 1] if k else np.zeros(7))
                    for k in range(len(log.t))
                ]
            )
            varying.append(co.relative_rms(log, d_hat))
        fixed, varying = np.min(fixed, axis=0), np.min(varying, axis=0)
        cells = [" ".join(f"{x:.3f}" for x in v) for v in (fixed, varying, fixed / varying)]
        print(f"| {co.NOISE[level]:g} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()

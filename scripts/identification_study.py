"""The figures of docs/identification.md §5: identification on MuJoCo logs, measured.

    python scripts/identification_study.py            # about a minute

For the two-link arm and the Panda, with a prior 5 % off in every parameter, at MuJoCo's
friction constraint time constant of 2 ms and at its default (20 ms), and at 0 and 0.01 rad/s
of velocity noise, it prints: the worst error of the base parameters that explain at least
0.1 % of the log, the d̂ error with the identified model over that with the true model, the
whole error and the model-made part of d̂ with the 5 % model over the identified model's,
and what d̂ leaves with the identified friction subtracted (over the friction removed), next
to what the exact friction law would leave. The logs are the tests' (tests/).
"""

from __future__ import annotations

import os
import sys

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests"))

import numpy as np

import identification_logs as logs
import mujoco_arm
import mujoco_urdf as mu
import ndo
from ndo.excitation import design_excitation

SEEN = 1e-3
C = 50.0


class _Samples:
    def __init__(self, trajectory) -> None:
        self.trajectory = trajectory

    def at(self, t: float):
        q, dq, ddq = self.trajectory.at(np.array([t]))
        return q[0], dq[0], ddq[0]


def _two_link(time_constant):
    def run(references, duration):
        return mujoco_arm.run_closed_loop(
            logs.LINKS,
            damping=logs.DAMPING,
            frictionloss=logs.FRICTIONLOSS,
            references=references,
            duration=duration,
            friction_time_constant=time_constant,
        )

    arm = logs.LINKS.ndo_arm()
    friction = np.column_stack([logs.FRICTIONLOSS, logs.DAMPING, np.zeros(2)]).ravel()
    return arm, friction, run(logs.EXCITATION, 20.0), run(logs.VALIDATION, 10.0)


def _panda(time_constant):
    robot = mu.PANDA
    arm = robot.arm()
    design = design_excitation(arm, period=10.0, harmonics=5, seed=0)
    excitation = mu.run_closed_loop(
        robot, _Samples(design.trajectory), duration=20.0, friction_time_constant=time_constant
    )
    validation = mu.run_closed_loop(
        robot,
        mu.Trajectory.random(robot.centre, seed=11, speed=1.0),
        duration=10.0,
        friction_time_constant=time_constant,
    )
    friction = np.column_stack([robot.frictionloss, robot.damping, np.zeros(7)]).ravel()
    return arm, friction, excitation, validation


def _rms(x: np.ndarray) -> np.ndarray:
    return np.sqrt(np.mean(x[1:] ** 2, axis=0))


def study(name, true_arm, true_friction, excitation, validation, noise) -> None:
    rng = np.random.default_rng(5)
    dtheta = excitation.dtheta + noise * rng.normal(size=excitation.dtheta.shape)
    prior = true_arm.with_parameters(true_arm.parameters * 1.05)
    result = ndo.identify(prior, excitation.theta, dtheta, excitation.u, t=excitation.t)
    truth = result.base.base(np.concatenate([true_arm.parameters, true_friction]))
    seen = (result.contributions >= SEEN) & np.array(
        [not n.startswith("offset") for n in result.names]
    )
    relative = np.abs(result.values - truth) / np.maximum(np.abs(truth), 1e-300)

    v_dtheta = validation.dtheta + noise * rng.normal(size=validation.dtheta.shape)

    def run(arm, u=validation.u):
        return ndo.Observer(arm, c=C, dt=1e-3).run(validation.theta, v_dtheta, u)

    d_true, d_ident, d_off = run(true_arm), run(result.arm), run(prior)
    error = {k: _rms(validation.d - d) for k, d in (("t", d_true), ("i", d_ident), ("o", d_off))}
    friction = result.friction.torque(v_dtheta)
    rest = run(result.arm, validation.u - friction)
    removed = _rms(friction)
    law = _rms(validation.d + friction)

    def span(x):
        return f"{x.min():.3g} – {x.max():.3g}"

    print(f"{name}, velocity noise {noise} rad/s ({result.equations} equations):")
    worst = int(np.argmax(np.where(seen, relative, 0.0)))
    print(
        f"  base parameters seen: {int(seen.sum())} of {result.base.count}, worst error "
        f"{100 * relative[worst]:.3g} % ({result.names[worst][:40]})"
    )
    print(f"  d̂ error identified / true: {span(error['i'] / error['t'])}")
    print(f"  whole error 5 % / identified: {span(error['o'] / error['i'])}")
    print(
        f"  model-made part 5 % / identified: {span(_rms(d_off - d_true) / _rms(d_ident - d_true))}"
    )
    print(
        f"  d̂ left with the friction subtracted / removed: {span(_rms(rest) / removed)} "
        f"(the exact law would leave {span(law / removed)})"
    )


def main() -> None:
    for constant, label in ((logs.FRICTION_TIME_CONSTANT, "2 ms"), (None, "MuJoCo's default")):
        print(f"== friction constraint time constant: {label}")
        for name, make in (("two-link", _two_link), ("Panda", _panda)):
            arm, friction, excitation, validation = make(constant)
            for noise in (0.0, 0.01):
                study(name, arm, friction, excitation, validation, noise)


if __name__ == "__main__":
    main()

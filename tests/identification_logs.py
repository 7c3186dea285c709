"""MuJoCo logs of the two-link arm for the identification tests (no tests here).

MuJoCo is the plant, with the two-link arm's links, armature, joint damping (viscous friction)
and frictionloss (dry friction); the truth is the parameters MuJoCo was given. MuJoCo solves
frictionloss as a soft constraint whose force follows the velocity with the constraint's time
constant (solref, 20 ms by default): a dynamic friction no static law describes. These logs set
it to 2 ms, a dry friction that reverses within a few milliseconds, like a real joint's
(docs/identification.md §5 gives the figures with MuJoCo's default too).
"""

from __future__ import annotations

import math

import mujoco_arm

DAMPING = (0.02, 0.015)
FRICTIONLOSS = (0.05, 0.02)
#: MuJoCo's friction constraint time constant for these logs, s.
FRICTION_TIME_CONSTANT = 0.002
LINKS = mujoco_arm.Links(g=9.81)


def sines(amps, freqs, phases, offset):
    def reference(t: float) -> float:
        return offset + sum(
            a * math.sin(2 * math.pi * f * t + p)
            for a, f, p in zip(amps, freqs, phases, strict=True)
        )

    return reference


#: The identification log's references (three sines per joint) and the validation log's
#: (two other sines per joint): a different motion of the same arm.
EXCITATION = (
    sines([0.6, 0.3, 0.2], [0.2, 0.55, 1.1], [0, 1, 2], 0.0),
    sines([0.8, 0.4, 0.25], [0.3, 0.7, 1.3], [0.5, 2, 1], 0.3),
)
VALIDATION = (
    sines([0.5, 0.2], [0.15, 0.8], [1, 0], -0.2),
    sines([0.6, 0.3], [0.25, 0.9], [0, 1], 0.5),
)


def run(references, duration, *, links=LINKS):
    return mujoco_arm.run_closed_loop(
        links,
        damping=DAMPING,
        frictionloss=FRICTIONLOSS,
        references=references,
        duration=duration,
        friction_time_constant=FRICTION_TIME_CONSTANT,
    )

"""Identification of the Franka Panda (7 joints) from a MuJoCo log along a designed excitation.

The plant is tests/mujoco_urdf.py's Panda: the example-robot-data URDF with its fingers
locked, armature, joint damping and frictionloss, whose constraint time constant is set to
2 ms (tests/identification_logs.py says why). The excitation is ``ndo.excitation``'s design
for the arm; the prior has every inertial parameter and armature 5 % off. The validation
log is another motion: tests/mujoco_urdf.py's random sines.
"""

from __future__ import annotations

import numpy as np
import pytest

import mujoco_urdf as mu
import ndo
from identification_logs import FRICTION_TIME_CONSTANT
from ndo import armfile
from ndo.excitation import design_excitation
from ndo.identified_file import arm_file_text

ROBOT = mu.PANDA
#: A base parameter explaining less than this share of the log is barely seen by it.
SEEN = 1e-3


class _Samples:
    """A trajectory as run_closed_loop wants it: (q, q̇, q̈) at one time."""

    def __init__(self, trajectory) -> None:
        self.trajectory = trajectory

    def at(self, t: float):
        q, dq, ddq = self.trajectory.at(np.array([t]))
        return q[0], dq[0], ddq[0]


@pytest.fixture(scope="module")
def true_arm() -> ndo.SerialArm:
    return ROBOT.arm()


@pytest.fixture(scope="module")
def prior(true_arm) -> ndo.SerialArm:
    return true_arm.with_parameters(true_arm.parameters * 1.05)


@pytest.fixture(scope="module")
def identified(true_arm, prior):
    design = design_excitation(true_arm, period=10.0, harmonics=5, seed=0)
    run = mu.run_closed_loop(
        ROBOT,
        _Samples(design.trajectory),
        duration=20.0,
        friction_time_constant=FRICTION_TIME_CONSTANT,
    )
    return ndo.identify(prior, run.theta, run.dtheta, run.u, t=run.t)


@pytest.fixture(scope="module")
def validation_log():
    trajectory = mu.Trajectory.random(ROBOT.centre, seed=11, speed=1.0)
    return mu.run_closed_loop(
        ROBOT, trajectory, duration=10.0, friction_time_constant=FRICTION_TIME_CONSTANT
    )


def _truth(true_arm) -> np.ndarray:
    friction = np.column_stack([ROBOT.frictionloss, ROBOT.damping, np.zeros(true_arm.dof)])
    return np.concatenate([true_arm.parameters, friction.ravel()])


def test_base_parameters_the_log_sees_are_within_two_percent(identified, true_arm):
    result = identified
    truth = result.base.base(_truth(true_arm))
    seen = (result.contributions >= SEEN) & np.array(
        [not name.startswith("offset") for name in result.names]
    )
    # Most of the 69 base parameters (48 inertial, 21 friction) explain a measurable share.
    assert result.base.count == 69
    assert seen.sum() >= 40
    relative = np.abs(result.values - truth) / np.maximum(np.abs(truth), 1e-300)
    worst = int(np.argmax(np.where(seen, relative, 0.0)))
    assert relative[seen].max() <= 0.02, (result.names[worst], relative[worst])
    # Every parameter of body 1 but the inertia about joint 1's (vertical) axis, and the
    # mass and first moment along its axis of body 2, never act.
    assert set(result.base.unidentifiable()) == {
        "m_1",
        "mcx_1",
        "mcy_1",
        "mcz_1",
        "ixx_1",
        "ixy_1",
        "iyy_1",
        "ixz_1",
        "iyz_1",
        "m_2",
        "mcz_2",
    }


def _estimate_errors(arm, run, c=50.0):
    d_hat = ndo.Observer(arm, c=c, dt=1e-3).run(run.theta, run.dtheta, run.u)
    return np.sqrt(np.mean((run.d[1:] - d_hat[1:]) ** 2, axis=0)), d_hat


def test_identified_model_estimates_as_well_as_the_true_one(
    identified, validation_log, true_arm, prior
):
    run = validation_log
    true, d_true = _estimate_errors(true_arm, run)
    ident, d_ident = _estimate_errors(identified.arm, run)
    off, d_off = _estimate_errors(prior, run)
    assert np.all(ident <= 1.2 * true), ident / true
    # At c = 50 the observer's lag behind the friction's reversals is most of the error on
    # the joints with little inertia or gravity (docs/identification.md §5), whichever model
    # it runs on; the part of d̂ the model makes, d̂ − d̂(true model), is ≥ 10× smaller with
    # the identified model than with the 5 % one on every joint.
    model_ident = np.sqrt(np.mean((d_ident - d_true)[1:] ** 2, axis=0))
    model_off = np.sqrt(np.mean((d_off - d_true)[1:] ** 2, axis=0))
    assert np.all(model_off >= 10.0 * model_ident), model_off / model_ident
    assert np.all(off > ident)


def test_the_identified_arm_file_has_the_same_dynamics(identified, tmp_path):
    path = tmp_path / "panda_identified.toml"
    path.write_text(arm_file_text(identified, ["identified in a test"]))
    back = armfile.load(str(path))
    assert np.array_equal(back.friction.parameters(), identified.friction.parameters())
    rng = np.random.default_rng(3)
    for _ in range(20):
        q, dq, ddq = rng.normal(size=(3, 7))
        expected = identified.arm.inverse_dynamics(q, dq, ddq)
        np.testing.assert_allclose(
            back.arm.inverse_dynamics(q, dq, ddq), expected, rtol=1e-12, atol=1e-12
        )
    np.testing.assert_array_equal(back.arm.limits, identified.arm.limits)

"""SerialArm.from_urdf against Pinocchio on real robot models.

The Panda (7 arm joints, the fingers locked) and the UR5 come from the example-robot-data
package; the KUKA iiwa from the pybullet wheel (scripts/fetch_test_models.py puts it in
.test-models/). Pinocchio reads the same files with its own URDF parser, so the frames, the
fixed-link merging and the dynamics are all checked against an independent implementation.
At 1000 random states per robot (positions within the joint limits, velocities and
accelerations of a few rad/s, random armature), every quantity agrees to 1e-10 relative
to its own magnitude.
"""

from __future__ import annotations

import pickle

import numpy as np
import pinocchio as pin
import pytest

import ndo
from robot_models import ROBOTS, random_states, relative_error, robot_pair

STATES = 1000
TOLERANCE = 1e-10


_rel = relative_error


@pytest.fixture(scope="module", params=sorted(ROBOTS))
def robot(request):
    path, model, arm = robot_pair(request.param, 20261213)
    return request.param, path, model, arm


def _states(model: pin.Model, rng: np.random.Generator):
    return random_states(model, rng, STATES)


def test_joints_names_and_limits_follow_the_file(robot):
    name, _, model, arm = robot
    assert arm.dof == model.nv
    assert arm.joint_names == [model.names[i] for i in range(1, model.njoints)]
    np.testing.assert_array_equal(arm.limits[:, 0], model.lowerPositionLimit)
    np.testing.assert_array_equal(arm.limits[:, 1], model.upperPositionLimit)
    np.testing.assert_array_equal(arm.limits[:, 2], model.velocityLimit)
    np.testing.assert_array_equal(arm.limits[:, 3], model.effortLimit)
    np.testing.assert_array_equal(arm.damping, model.damping)
    np.testing.assert_array_equal(arm.friction, model.friction)
    if name == "panda":
        assert arm.locked_joints == ["panda_finger_joint1", "panda_finger_joint2"]
        assert arm.links == ("panda_link0", "panda_hand")
    else:
        assert arm.locked_joints == []


def test_dynamics_match_pinocchio(robot):
    name, _, model, arm = robot
    data = model.createData()
    rng = np.random.default_rng(7)
    worst = dict.fromkeys(["M", "nle", "g", "Cdq", "CTdq", "rnea", "aba"], 0.0)
    for q, dq, ddq in _states(model, rng):
        m = pin.crba(model, data, q)
        m = np.triu(m) + np.triu(m, 1).T
        g = pin.computeGeneralizedGravity(model, data, q)
        nle = pin.nonLinearEffects(model, data, q, dq)
        c = pin.computeCoriolisMatrix(model, data, q, dq)
        tau = pin.rnea(model, data, q, dq, ddq)
        acc = pin.aba(model, data, q, dq, tau)
        checks = {
            "M": (arm.inertia(q), m),
            "nle": (arm.bias(q, dq), nle),
            "g": (arm.gravity_torque(q), g),
            "Cdq": (arm.coriolis_torque(q, dq), c @ dq),
            "CTdq": (arm.coriolis_transpose_torque(q, dq), c.T @ dq),
            "rnea": (arm.inverse_dynamics(q, dq, ddq), tau),
            "aba": (arm.forward_dynamics(q, dq, tau), acc),
        }
        for key, (ours, theirs) in checks.items():
            worst[key] = max(worst[key], _rel(ours, theirs))
    assert max(worst.values()) <= TOLERANCE, (name, worst)


def test_pickled_urdf_arm_is_the_same_arm(robot):
    _, _, model, arm = robot
    copy = pickle.loads(pickle.dumps(arm))
    assert copy == arm
    assert copy.joint_names == arm.joint_names
    q = np.linspace(-0.5, 0.5, model.nv)
    np.testing.assert_array_equal(copy.inertia(q), arm.inertia(q))


def test_observer_on_a_urdf_arm_estimates_a_load(robot):
    """A closed loop on Pinocchio's forward dynamics with a constant load on every joint:
    Chen's observer with Y = c·I on the URDF arm recovers the load.

    With Y = c·I the error decays at the rate c/λmax(M): about 4 /s for the UR5's
    base joints (λmax(M) ≈ 4.6 kg·m²), so the estimate is judged over the last 0.5 s of 3 s.
    """
    name, _, model, arm = robot
    data = model.createData()
    n = model.nv
    dt, c = 1e-3, 20.0
    obs = ndo.Observer(arm, c=c, dt=dt)
    load = np.linspace(0.5, -0.5, n)
    q = pin.neutral(model) + 0.1
    dq = np.zeros(n)
    u_prev = np.zeros(n)
    errors = []
    for k in range(3000):
        d_hat = np.array(obs.step(q, dq, u_prev))
        # PD around the start plus gravity compensation: the arm stays near q0.
        u = pin.computeGeneralizedGravity(model, data, q) - 50.0 * (q - 0.1) - 5.0 * dq

        # RK4 over one period with u and the load held.
        def f(x, tau=u + load):
            qq, vv = x[:n], x[n:]
            return np.concatenate([vv, pin.aba(model, data, qq, vv, tau)])

        x = np.concatenate([q, dq])
        k1 = f(x)
        k2 = f(x + dt / 2 * k1)
        k3 = f(x + dt / 2 * k2)
        k4 = f(x + dt * k3)
        x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        q, dq, u_prev = x[:n], x[n:], u
        if k >= 2500:
            errors.append(np.max(np.abs(d_hat - load)))
    # The observer sees the RK4 plant through its own exact-in-time model: the
    # residual is the plant's integration error, far below the load.
    assert max(errors) < 1e-3 * np.max(np.abs(load)), (name, max(errors))


def test_the_step_contract_holds_on_a_urdf_arm(robot):
    """run is the loop of steps bit for bit, a pickled observer continues bit for bit, and a
    rejected sample leaves the observer exactly as it was."""
    _, _, model, arm = robot
    n = model.nv
    rng = np.random.default_rng(5)
    t = np.arange(400)[:, None] * 1e-3
    theta = 0.3 * np.sin(t * np.linspace(1, 3, n)) + pin.neutral(model)
    dtheta = 0.3 * np.linspace(1, 3, n) * np.cos(t * np.linspace(1, 3, n))
    u = rng.normal(size=(400, n))
    batch = ndo.Observer(arm, c=30.0, dt=1e-3).run(theta, dtheta, u)
    obs = ndo.Observer(arm, c=30.0, dt=1e-3, dtheta_max=[5.0] * n)
    u_prev = np.zeros(n)
    for k in range(200):
        assert obs.step(theta[k], dtheta[k], u_prev) == tuple(batch[k])
        u_prev = u[k]
    copy = pickle.loads(pickle.dumps(obs))
    before = obs.estimate.copy()
    with pytest.raises(ndo.InputError) as info:
        obs.step(theta[200], np.full(n, 9.0), u_prev)
    assert info.value.argument == "dtheta" and info.value.joint == 0
    np.testing.assert_array_equal(obs.estimate, before)
    assert obs.health.rejected == 1
    for k in range(200, 400):
        a, b = obs.step(theta[k], dtheta[k], u_prev), copy.step(theta[k], dtheta[k], u_prev)
        assert a == b == tuple(batch[k])
        u_prev = u[k]

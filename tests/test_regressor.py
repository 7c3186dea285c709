"""The regressors (arm.regressor, arm.momentum_regressor, arm.parameters,
arm.with_parameters) against Pinocchio on real robot models, and the two-link
arm's against its own closed-form methods.

The dynamics of a rigid arm are linear in its inertial parameters. Pinocchio's
joint-torque regressor and dynamic parameters are an outside truth for Φ and π;
for the momentum regressors the truth is Pinocchio's M(q) q̇ and g − Cᵀ q̇ of a
model whose inertias were changed at random (kept physically consistent), with
the regressor evaluated on the unchanged arm: so linearity itself is tested, not
one arm's own parameters.
"""

from __future__ import annotations

import copy
import pickle

import numpy as np
import pinocchio as pin
import pytest

import ndo
from robot_models import ROBOTS, random_states, relative_error, robot_pair

STATES = 200
TOLERANCE = 1e-10


_rel = relative_error


@pytest.fixture(scope="module", params=sorted(ROBOTS))
def robot(request):
    _, model, arm = robot_pair(request.param, 5)
    return request.param, model, arm


def _states(model: pin.Model, rng: np.random.Generator, count: int = STATES):
    return random_states(model, rng, count)


def _dynamic_parameters(model: pin.Model) -> np.ndarray:
    bodies = range(1, model.njoints)
    return np.concatenate([model.inertias[j].toDynamicParameters() for j in bodies])


def _perturbed(model: pin.Model, rng: np.random.Generator) -> pin.Model:
    """The model with every body's mass, centre of mass and inertia changed at
    random, each body still physically consistent (a uniform box of random
    sides, turned at random), and new armature."""
    changed = model.copy()
    for j in range(1, model.njoints):
        old = model.inertias[j]
        mass = old.mass * rng.uniform(0.5, 1.5) + 0.1
        com = old.lever + rng.uniform(-0.05, 0.05, 3)
        a, b, c = rng.uniform(0.02, 0.3, 3)
        moments = mass / 12.0 * np.array([b * b + c * c, a * a + c * c, a * a + b * b])
        turn = pin.rpy.rpyToMatrix(*rng.uniform(-np.pi, np.pi, 3))
        changed.inertias[j] = pin.Inertia(mass, com, turn @ np.diag(moments) @ turn.T)
    changed.armature = rng.uniform(0.0, 0.3, model.nv)
    return changed


def test_parameters_are_pinocchios_dynamic_parameters(robot):
    name, model, arm = robot
    n = model.nv
    assert arm.parameters.shape == (11 * n,)
    assert _rel(arm.parameters[: 10 * n], _dynamic_parameters(model)) <= 1e-14, name
    np.testing.assert_array_equal(arm.parameters[10 * n :], model.armature)
    names = arm.parameter_names
    assert len(names) == 11 * n
    body = ["m", "mcx", "mcy", "mcz", "ixx", "ixy", "iyy", "ixz", "iyz", "izz"]
    assert names[:20] == [f"{p}_1" for p in body] + [f"{p}_2" for p in body]
    assert names[10 * n :] == [f"armature_{i}" for i in range(1, n + 1)]


def test_the_regressor_is_pinocchios_joint_torque_regressor(robot):
    name, model, arm = robot
    n = model.nv
    data = model.createData()
    worst = 0.0
    for q, dq, ddq in _states(model, np.random.default_rng(11)):
        phi = arm.regressor(q, dq, ddq)
        assert phi.shape == (n, 11 * n)
        truth = pin.computeJointTorqueRegressor(model, data, q, dq, ddq)
        worst = max(worst, _rel(phi[:, : 10 * n], truth))
        np.testing.assert_array_equal(phi[:, 10 * n :], np.diag(ddq))
        # ... and Φ π is the arm's own Newton–Euler, armature included.
        tau = arm.inverse_dynamics(q, dq, ddq)
        assert _rel(phi @ arm.parameters, tau) <= TOLERANCE
    print(f"{name}: worst relative error of Φ against Pinocchio {worst:.1e}")
    assert worst <= TOLERANCE, f"{name}: {worst:.1e}"


def test_the_regressors_give_another_models_dynamics(robot):
    """Evaluated on the file's arm, at the parameters of a perturbed model,
    the regressors give Pinocchio's dynamics of that model; the arm built
    from those parameters gives them too."""
    name, model, arm = robot
    n = model.nv
    rng = np.random.default_rng(12)
    changed = _perturbed(model, rng)
    data = changed.createData()
    pi = np.concatenate([_dynamic_parameters(changed), changed.armature])
    other = arm.with_parameters(pi)
    assert _rel(other.parameters, pi) <= 1e-14
    worst = dict.fromkeys(["tau", "P", "beta", "with_parameters"], 0.0)
    for q, dq, ddq in _states(model, rng):
        m = pin.crba(changed, data, q)
        m = np.triu(m) + np.triu(m, 1).T
        g = pin.computeGeneralizedGravity(changed, data, q)
        c = pin.computeCoriolisMatrix(changed, data, q, dq)
        tau = pin.rnea(changed, data, q, dq, ddq)  # armature included
        y_p, y_beta = arm.momentum_regressor(q, dq)
        assert y_p.shape == y_beta.shape == (n, 11 * n)
        worst["tau"] = max(worst["tau"], _rel(arm.regressor(q, dq, ddq) @ pi, tau))
        worst["P"] = max(worst["P"], _rel(y_p @ pi, m @ dq))
        worst["beta"] = max(worst["beta"], _rel(y_beta @ pi, g - c.T @ dq))
        got = other.inverse_dynamics(q, dq, ddq)
        worst["with_parameters"] = max(worst["with_parameters"], _rel(got, tau))
    print(f"{name}: worst relative errors at perturbed parameters", worst)
    assert all(e <= TOLERANCE for e in worst.values()), f"{name}: {worst}"


def test_a_batch_is_the_states_one_by_one(robot):
    _, model, arm = robot
    rng = np.random.default_rng(13)
    q, dq, ddq = (np.array(x) for x in zip(*_states(model, rng, 25), strict=True))
    phi = arm.regressor(q, dq, ddq)
    y_p, y_beta = arm.momentum_regressor(q, dq)
    assert phi.shape == y_p.shape == y_beta.shape == (25, model.nv, 11 * model.nv)
    for k in range(25):
        np.testing.assert_array_equal(phi[k], arm.regressor(q[k], dq[k], ddq[k]))
        one = arm.momentum_regressor(q[k], dq[k])
        np.testing.assert_array_equal(y_p[k], one[0])
        np.testing.assert_array_equal(y_beta[k], one[1])
    assert arm.regressor(q[:0], dq[:0], ddq[:0]).shape == (0, model.nv, 11 * model.nv)


def test_an_arm_from_new_parameters_keeps_the_rest(robot):
    _, model, arm = robot
    pi = arm.parameters.copy()
    pi[0] *= 1.5
    pi[10 * model.nv] += 0.01
    other = arm.with_parameters(pi)
    assert isinstance(other, ndo.SerialArm)
    assert other.joint_names == arm.joint_names
    assert other.links == arm.links
    assert other.body_links == arm.body_links
    assert other.locked_joints == arm.locked_joints
    assert other.joint_type == arm.joint_type
    for attr in ("damping", "friction", "limits", "gravity"):
        np.testing.assert_array_equal(getattr(other, attr), getattr(arm, attr))
    assert other.mass[0] == pytest.approx(1.5 * arm.mass[0], rel=1e-15)
    np.testing.assert_array_equal(other.mass[1:], arm.mass[1:])
    assert other.armature[0] == arm.armature[0] + 0.01
    q = np.full(model.nv, 0.3)
    np.testing.assert_array_equal(other.body_pose(q, model.nv - 1), arm.body_pose(q, model.nv - 1))
    # A copy is the same arm, and so is a copy of a copy's derivative.
    for copied in (pickle.loads(pickle.dumps(other)), copy.deepcopy(other)):
        assert copied == other
        assert copied.joint_names == other.joint_names
        np.testing.assert_array_equal(copied.parameters, other.parameters)
    again = other.with_parameters(arm.parameters)
    assert pickle.loads(pickle.dumps(again)) == again
    # The arm rebuilt from its own parameters has the same dynamics.
    same = arm.with_parameters(arm.parameters)
    for q, dq, ddq in _states(model, np.random.default_rng(14), 20):
        assert _rel(same.inverse_dynamics(q, dq, ddq), arm.inverse_dynamics(q, dq, ddq)) <= 1e-13


def test_an_arm_from_arrays_keeps_its_joints():
    arm = ndo.SerialArm(
        axis=[[0, 0, 1], [0, 1, 0]],
        xyz=[[0, 0, 0.1], [0.3, 0, 0]],
        rpy=[[0, 0, 0], [0.1, 0, 0]],
        mass=[1.0, 0.8],
        com=[[0.1, 0, 0], [0.1, 0.01, 0]],
        inertia=[[0.01, 0, 0, 0.01, 0, 0.01], [0.01, 0, 0, 0.02, 0, 0.02]],
        joint_type=["revolute", "prismatic"],
        armature=[0.01, 0.02],
        lower=[-1, -0.2],
        upper=[1, 0.2],
    )
    pi = arm.parameters * 1.1
    other = arm.with_parameters(pi)
    np.testing.assert_allclose(other.parameters, pi, rtol=1e-14, atol=0)
    assert other.joint_type == ["revolute", "prismatic"]
    np.testing.assert_array_equal(other.limits, arm.limits)
    assert pickle.loads(pickle.dumps(other)) == other
    dh = ndo.SerialArm.from_dh(
        [0.0, 0.3], [0.0, 0.0], [0.0, 0.0], [0.0, 0.0], [1.0, 0.8],
        inertia=[[0.01, 0, 0, 0.01, 0, 0.01]] * 2, convention="standard",
    )  # fmt: skip
    moved = dh.with_parameters(dh.parameters * 2.0)
    np.testing.assert_allclose(moved.parameters, dh.parameters * 2.0, rtol=1e-14)
    assert pickle.loads(pickle.dumps(moved)) == moved


# ------------------------------------------------------------ the two-link arm


def _random_two_link(rng: np.random.Generator) -> ndo.TwoLinkArm:
    return ndo.TwoLinkArm.from_links(
        m1=rng.uniform(0.5, 3),
        m2=rng.uniform(0.5, 3),
        l1=rng.uniform(0.2, 0.6),
        lc1=rng.uniform(0.05, 0.3),
        lc2=rng.uniform(0.05, 0.3),
        i1=rng.uniform(0.001, 0.05),
        i2=rng.uniform(0.001, 0.05),
        a1=rng.uniform(0, 0.01),
        a2=rng.uniform(0, 0.01),
        g=9.81,
    )


def test_two_link_regressors_match_the_arms_methods():
    rng = np.random.default_rng(15)
    probe = ndo.TwoLinkArm.default()  # the regressor has no parameters of its own
    assert probe.parameter_names == ["j1", "j2", "j3", "x", "g1", "g2"]
    for _ in range(20):
        truth = _random_two_link(rng)
        pi = truth.parameters
        own = [truth.j1, truth.j2, truth.j3, truth.x, truth.g1, truth.g2]
        np.testing.assert_array_equal(pi, own)
        assert probe.with_parameters(pi) == truth
        for _ in range(20):
            theta, dtheta = rng.uniform(-3, 3, 2), rng.uniform(-3, 3, 2)
            ddtheta = rng.uniform(-9, 9, 2)
            tau = truth.inertia(theta) @ ddtheta + truth.bias(theta, dtheta)
            phi = probe.regressor(theta, dtheta, ddtheta)
            assert phi.shape == (2, 6)
            assert _rel(phi @ pi, tau) <= 1e-13
            u = rng.uniform(-1, 1, 2)
            acc = truth.forward_dynamics(theta, dtheta, u)
            assert _rel(probe.regressor(theta, dtheta, acc) @ pi, u) <= 1e-11
            y_p, y_beta = probe.momentum_regressor(theta, dtheta)
            assert _rel(y_p @ pi, truth.inertia(theta) @ dtheta) <= 1e-13
            beta = truth.gravity_torque(theta) - truth.coriolis_transpose_torque(theta, dtheta)
            assert _rel(y_beta @ pi, beta) <= 1e-13
    batch = rng.uniform(-2, 2, (10, 2))
    assert probe.regressor(batch, batch, batch).shape == (10, 2, 6)
    assert [y.shape for y in probe.momentum_regressor(batch, batch)] == [(10, 2, 6)] * 2


# ---------------------------------------------------------------- bad inputs


@pytest.fixture(scope="module")
def panda():
    path_of, tip, _ = ROBOTS["panda"]
    return ndo.SerialArm.from_urdf(path_of(), tip=tip)


def test_bad_states_are_refused_by_name(panda):
    q = np.zeros(7)
    with pytest.raises(ndo.InputError, match="theta") as e:
        panda.regressor(np.zeros(6), q, q)
    assert e.value.argument == "theta"
    with pytest.raises(ndo.InputError, match="ddtheta") as e:
        panda.regressor(q, q, [0.0] * 6 + [np.nan])
    assert (e.value.argument, e.value.joint) == ("ddtheta", 6)
    batch = np.zeros((5, 7))
    bad = batch.copy()
    bad[3, 2] = np.inf
    with pytest.raises(ndo.InputError) as e:
        panda.momentum_regressor(batch, bad)
    assert (e.value.argument, e.value.joint, e.value.row) == ("dtheta", 2, 3)
    with pytest.raises(ndo.InputError, match="rows") as e:
        panda.regressor(batch, batch[:4], batch)
    assert e.value.argument == "dtheta"
    with pytest.raises(ndo.InputError) as e:
        panda.regressor(batch, q, batch)
    assert e.value.argument == "dtheta"
    with pytest.raises(ndo.InputError):
        panda.regressor(np.zeros((5, 6)), np.zeros((5, 6)), np.zeros((5, 6)))
    with pytest.raises(ndo.InputError):
        panda.momentum_regressor("theta", q)
    with pytest.raises(ndo.InputError):
        ndo.TwoLinkArm.default().regressor((0, 0, 0), (0, 0), (0, 0))


def test_bad_parameters_are_refused_by_name(panda):
    pi = panda.parameters
    with pytest.raises(ndo.InputError, match="77") as e:
        panda.with_parameters(pi[:-1])
    assert e.value.argument == "parameters"
    with pytest.raises(ndo.InputError):
        panda.with_parameters("pi")
    with pytest.raises(ndo.InputError):
        panda.with_parameters(pi.reshape(7, 11))
    bad = pi.copy()
    bad[23] = np.nan
    with pytest.raises(ndo.ParameterError) as e:
        panda.with_parameters(bad)
    assert (e.value.argument, e.value.joint) == ("parameters", 2)
    bad = pi.copy()
    bad[30] = -1.0
    with pytest.raises(ndo.ParameterError, match="mass") as e:
        panda.with_parameters(bad)
    assert (e.value.argument, e.value.joint, e.value.value) == ("mass", 3, -1.0)
    bad = pi.copy()
    bad[40:50] = 0.0
    bad[41] = 0.2
    with pytest.raises(ndo.ParameterError) as e:
        panda.with_parameters(bad)
    assert (e.value.argument, e.value.joint, e.value.value) == ("first_moment", 4, 0.2)
    bad = pi.copy()
    bad[54] = 1e-6  # I_xx about the origin below the centre of mass's own share
    bad[51] = bad[50] * 0.5
    with pytest.raises(ndo.ParameterError, match="inertia") as e:
        panda.with_parameters(bad)
    assert e.value.joint == 5
    bad = pi.copy()
    bad[70] = -0.5
    with pytest.raises(ndo.ParameterError) as e:
        panda.with_parameters(bad)
    assert (e.value.argument, e.value.joint) == ("armature", 0)
    with pytest.raises(ndo.ParameterError):
        ndo.TwoLinkArm.default().with_parameters([1.0, 0.0, -1.0, 0.0, 0.0, 0.0])
    with pytest.raises(ndo.InputError):
        ndo.TwoLinkArm.default().with_parameters([1.0] * 5)

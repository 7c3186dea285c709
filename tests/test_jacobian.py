"""SerialArm.jacobian and SerialArm.wrench against Pinocchio on real robot models.

The Panda (fingers locked), the UR5 and the KUKA iiwa, read by both from the same URDF
(tests/robot_models.py). ndo's body i is Pinocchio's joint i + 1, whose frame is the child
link's; Pinocchio's Jacobians are [v; ω] like ndo's, LOCAL_WORLD_ALIGNED being ndo's
frame="world" and LOCAL its frame="body". A link name is checked against Pinocchio's frame
of that link, which may be fixed to its body at an offset and turned.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import ndo
from robot_models import ROBOTS, pinocchio_model, relative_error

STATES = 200
TOLERANCE = 1e-10
WORLD = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
LOCAL = pin.ReferenceFrame.LOCAL


@pytest.fixture(scope="module", params=sorted(ROBOTS))
def robot(request):
    path_of, tip, locked = ROBOTS[request.param]
    path = path_of()
    return request.param, pinocchio_model(path, locked), ndo.SerialArm.from_urdf(path, tip=tip)


def _positions(model: pin.Model, rng: np.random.Generator, count: int = STATES):
    lower = np.maximum(model.lowerPositionLimit, -np.pi)
    upper = np.minimum(model.upperPositionLimit, np.pi)
    return [rng.uniform(lower, upper) for _ in range(count)]


def _skew(p: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -p[2], p[1]], [p[2], 0.0, -p[0]], [-p[1], p[0], 0.0]])


def _shifted(j: np.ndarray, r: np.ndarray) -> np.ndarray:
    """The Jacobian of the point at r from the frame's origin (r in the Jacobian's axes):
    v_p = v + ω × r = v − [r]× ω."""
    out = j.copy()
    out[:3] -= _skew(r) @ j[3:]
    return out


def test_joint_jacobians_match_pinocchio(robot):
    name, model, arm = robot
    data = model.createData()
    rng = np.random.default_rng(20260514)
    worst = 0.0
    for q in _positions(model, rng):
        pin.computeJointJacobians(model, data, q)
        for body in range(arm.dof):
            point = rng.uniform(-0.2, 0.2, 3)
            rotation = data.oMi[body + 1].rotation
            world = _shifted(pin.getJointJacobian(model, data, body + 1, WORLD), rotation @ point)
            local = _shifted(pin.getJointJacobian(model, data, body + 1, LOCAL), point)
            worst = max(
                worst,
                relative_error(arm.jacobian(q, body, point), world),
                relative_error(arm.jacobian(q, body, point, frame="body"), local),
            )
    assert worst <= TOLERANCE, f"{name}: {worst:.2e}"


def test_a_link_name_is_its_pinocchio_frame(robot):
    # Every link of every body, its fixed offset and turn included, with a point in the
    # link's frame.
    name, model, arm = robot
    data = model.createData()
    rng = np.random.default_rng(7)
    links = [link for body in arm.body_links for link in body]
    worst = 0.0
    for q in _positions(model, rng, 50):
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        for link in links:
            frame = model.getFrameId(link)
            point = rng.uniform(-0.2, 0.2, 3)
            rotation = data.oMf[frame].rotation
            world = _shifted(pin.getFrameJacobian(model, data, frame, WORLD), rotation @ point)
            local = _shifted(pin.getFrameJacobian(model, data, frame, LOCAL), point)
            worst = max(
                worst,
                relative_error(arm.jacobian(q, link, point), world),
                relative_error(arm.jacobian(q, link, point, frame="body"), local),
            )
    assert worst <= TOLERANCE, f"{name}: {worst:.2e}"


def test_the_wrench_of_jt_f_is_f(robot):
    # τ = Jᵀ F with Pinocchio's J at the last body; undamped, ndo recovers F wherever J
    # is well conditioned (states with κ(J) > 1e3 are skipped as near-singular).
    name, model, arm = robot
    data = model.createData()
    rng = np.random.default_rng(99)
    body = arm.dof - 1
    worst, used = 0.0, 0
    for q in _positions(model, rng):
        pin.computeJointJacobians(model, data, q)
        point = rng.uniform(-0.1, 0.1, 3)
        rotation = data.oMi[body + 1].rotation
        for frame, axes, r in (("world", WORLD, rotation @ point), ("body", LOCAL, point)):
            j = _shifted(pin.getJointJacobian(model, data, body + 1, axes), r)
            if np.linalg.cond(j) > 1e3:
                continue
            used += 1
            f = np.concatenate([rng.uniform(-50.0, 50.0, 3), rng.uniform(-10.0, 10.0, 3)])
            got = arm.wrench(q, j.T @ f, body, point, frame=frame)
            worst = max(worst, relative_error(got, f))
    assert used >= STATES, f"{name}: only {used} well-conditioned cases"
    assert worst <= 1e-8, f"{name}: {worst:.2e}"


def test_at_the_ur5_wrist_singularity_the_wrench_stays_bounded():
    path_of, tip, _ = ROBOTS["ur5"]
    arm = ndo.SerialArm.from_urdf(path_of(), tip=tip)
    # wrist_2 at 0 lines up the axes of wrist_1 and wrist_3.
    q = np.array([0.3, -1.1, 1.4, -0.6, 0.0, 0.8])
    tau = np.array([2.0, -5.0, 3.0, 1.0, -0.5, 0.7])
    j = arm.jacobian(q, 5)
    assert np.linalg.svd(j, compute_uv=False).min() < 1e-12
    with pytest.raises(ndo.ParameterError) as refused:
        arm.wrench(q, tau, 5)
    assert refused.value.argument == "damping"
    for kwargs, lam in (({"damping": 1e-3}, 1e-3), ({"damping": 1e-2, "threshold": 0.05}, 1e-2)):
        for wrist in (0.0, 1e-9, 1e-6):
            f = arm.wrench(q + np.eye(6)[4] * wrist, tau, 5, **kwargs)
            assert np.all(np.isfinite(f))
            # ‖(J Jᵀ + λ² I)⁻¹ J‖ = max σ / (σ² + λ²) ≤ 1 / (2λ).
            assert np.linalg.norm(f) <= np.linalg.norm(tau) / (2 * lam * 0.99)


def test_body_axes_turn_the_world_wrench(robot):
    _, model, arm = robot
    rng = np.random.default_rng(3)
    for q in _positions(model, rng, 20):
        tau = rng.uniform(-5.0, 5.0, arm.dof)
        r = arm.body_pose(q, arm.dof - 1)[:3, :3]
        world = arm.wrench(q, tau, arm.dof - 1, (0.0, 0.0, 0.1), damping=1e-4)
        body = arm.wrench(q, tau, arm.dof - 1, (0.0, 0.0, 0.1), frame="body", damping=1e-4)
        np.testing.assert_allclose(
            body, np.concatenate([r.T @ world[:3], r.T @ world[3:]]), atol=1e-9
        )


def test_a_batch_is_the_states_one_by_one(robot):
    _, model, arm = robot
    rng = np.random.default_rng(11)
    theta = np.array(_positions(model, rng, 30))
    tau = rng.uniform(-5.0, 5.0, theta.shape)
    body = arm.dof - 2
    jac = arm.jacobian(theta, body, (0.1, 0.0, 0.0), frame="body")
    wrench = arm.wrench(theta, tau, body, (0.1, 0.0, 0.0), damping=1e-3)
    assert jac.shape == (30, 6, arm.dof) and wrench.shape == (30, 6)
    for k in range(30):
        np.testing.assert_array_equal(jac[k], arm.jacobian(theta[k], body, (0.1, 0, 0), "body"))
        np.testing.assert_array_equal(
            wrench[k], arm.wrench(theta[k], tau[k], body, (0.1, 0, 0), damping=1e-3)
        )


@pytest.fixture(scope="module")
def panda():
    path_of, tip, _ = ROBOTS["panda"]
    return ndo.SerialArm.from_urdf(path_of(), tip=tip)


def test_bad_arguments_are_refused_by_name(panda):
    q = np.zeros(7)
    cases = [
        (lambda: panda.jacobian(q, 7), ndo.ParameterError, "body", "0 to 6"),
        (lambda: panda.jacobian(q, -1), ndo.ParameterError, "body", "body = -1"),
        (lambda: panda.jacobian(q, "no_link"), ndo.ParameterError, "body", "panda_hand"),
        (lambda: panda.jacobian(q, 1.5), ndo.InputError, "body", "index or a URDF link"),
        (lambda: panda.jacobian(q, True), ndo.InputError, "body", "index or a URDF link"),
        (lambda: panda.jacobian(q, 2, frame="base"), ndo.ParameterError, "frame", "base"),
        (lambda: panda.jacobian(q, 2, (0.0, 1.0)), ndo.InputError, "point", "point"),
        (lambda: panda.jacobian(q, 2, (0.0, np.nan, 0.0)), ndo.InputError, "point", "nan"),
        (lambda: panda.jacobian(q[:6], 2), ndo.InputError, "theta", "theta"),
        (lambda: panda.wrench(q, np.ones(6), 6), ndo.InputError, "tau_ext", "tau_ext"),
        (lambda: panda.wrench(q, np.ones(7), 6, damping=-1.0), ndo.ParameterError, "damping", "-1"),
        (
            lambda: panda.wrench(q, np.ones(7), 6, damping=0.1, threshold=0.0),
            ndo.ParameterError,
            "threshold",
            "0",
        ),
        (
            lambda: panda.wrench(np.zeros((3, 7)), np.ones((2, 7)), 6),
            ndo.InputError,
            "tau_ext",
            "2 rows",
        ),
    ]
    for call, kind, argument, text in cases:
        with pytest.raises(kind, match=None) as e:
            call()
        assert e.value.argument == argument, (argument, str(e.value))
        assert text.lower() in str(e.value).lower(), (text, str(e.value))


def test_names_need_a_urdf_arm():
    arm = ndo.SerialArm(
        mass=[1.0, 1.0],
        com=[[0.1, 0.0, 0.0]] * 2,
        inertia=[np.eye(3) * 0.01] * 2,
        axis=[[0.0, 0.0, 1.0]] * 2,
        xyz=[[0.0, 0.0, 0.0], [0.3, 0.0, 0.0]],
        rpy=[[0.0, 0.0, 0.0]] * 2,
    )
    with pytest.raises(ndo.ParameterError, match="read from URDF") as e:
        arm.jacobian((0.1, 0.2), "link1")
    assert e.value.argument == "body"
    # Two joints about z: J is rank 3 (v_x, v_y, ω_z) and the wrench the least-norm one.
    j = arm.jacobian((0.1, 0.2), 1)
    f = arm.wrench((0.1, 0.2), (1.0, -0.5), 1)
    np.testing.assert_allclose(j.T @ f, (1.0, -0.5), atol=1e-12)

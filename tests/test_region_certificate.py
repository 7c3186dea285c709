"""The n-joint certificate of Chen's observer (ndo.region_certificate, ndo.gain_for_rate)
on real arms, with Pinocchio as the independent source of Ṁ = C + Cᵀ and M.

What is checked: ndo's Ṁ(q, q̇) equals Pinocchio's C + Cᵀ; the rigorous bounds are never
exceeded at random states of the region (positions within the limits, velocities in the box
and at its vertices); the sampled values lie under the bounds and close to what random
states reach; a gain below the sampled c_min leaves a state where V grows; and along a
trajectory inside the region the error's V decays at least at the guaranteed rate.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import ndo
from robot_models import ROBOTS, UR5, pinocchio_model, robot_data_file


@pytest.fixture(scope="module", params=sorted(ROBOTS))
def robot(request):
    path_of, tip, locked = ROBOTS[request.param]
    path = path_of()
    model = pinocchio_model(path, locked)
    armature = np.full(model.nv, 0.05)
    model.armature = armature
    arm = ndo.SerialArm.from_urdf(path, tip=tip, armature=armature)
    return request.param, model, arm


def _random_states(model, arm, rng, count):
    lower = np.maximum(model.lowerPositionLimit, -np.pi)
    upper = np.minimum(model.upperPositionLimit, np.pi)
    vmax = arm.limits[:, 2]
    for k in range(count):
        q = rng.uniform(lower, upper)
        # Half at the vertices of the velocity box (where Ṁ is extreme), half inside.
        v = vmax * (rng.choice([-1.0, 1.0], arm.dof) if k % 2 else rng.uniform(-1, 1, arm.dof))
        yield q, v


def test_inertia_rate_is_pinocchios_c_plus_c_transpose(robot):
    _, model, arm = robot
    data = model.createData()
    rng = np.random.default_rng(11)
    worst = 0.0
    for q, v in _random_states(model, arm, rng, 1000):
        c = pin.computeCoriolisMatrix(model, data, q, v)
        expected = c + c.T
        worst = max(worst, np.abs(arm.inertia_rate(q, v) - expected).max() / np.abs(expected).max())
    assert worst <= 1e-10, worst


def test_the_bounds_hold_at_random_states_and_the_sample_is_close(robot):
    name, model, arm = robot
    data = model.createData()
    cert = ndo.region_certificate(arm, c=50.0)
    rng = np.random.default_rng(12)
    rate_max, inertia_max = 0.0, 0.0
    for q, v in _random_states(model, arm, rng, 2000):
        c = pin.computeCoriolisMatrix(model, data, q, v)
        rate_max = max(rate_max, float(np.abs(np.linalg.eigvalsh(c + c.T)).max()))
        m = pin.crba(model, data, q)
        m = np.triu(m) + np.triu(m, 1).T
        inertia_max = max(inertia_max, float(np.linalg.eigvalsh(m).max()))
    assert rate_max <= cert.inertia_rate_max_bound, name
    assert inertia_max <= cert.inertia_max_bound, name
    assert cert.inertia_rate_max_sampled <= cert.inertia_rate_max_bound
    assert cert.inertia_max_sampled <= cert.inertia_max_bound
    # The sample is not a proof, but random states should not reach far past it
    # (measured: random / sampled = 0.93, 0.97 and 0.94 for Ṁ, 1.00 for M).
    assert rate_max <= 1.1 * cert.inertia_rate_max_sampled, (rate_max, cert)
    assert inertia_max <= 1.05 * cert.inertia_max_sampled, (inertia_max, cert)
    assert cert.dtheta_max == list(arm.limits[:, 2])


def test_gain_for_rate_inverts_the_certificate(robot):
    _, _, arm = robot
    c_bound, c_sampled = ndo.gain_for_rate(arm, 3.0)
    assert c_sampled < c_bound
    cert = ndo.region_certificate(arm, c=c_bound)
    assert cert.holds and cert.holds_sampled
    assert cert.rate_bound == pytest.approx(3.0, rel=1e-9)
    cert = ndo.region_certificate(arm, c=c_sampled)
    assert cert.holds_sampled and not cert.holds
    assert cert.rate_sampled >= 3.0 * (1 - 1e-9)
    # The same certificate from the matrix Y = c·I.
    same = ndo.region_certificate(arm, gain=np.eye(arm.dof) * c_sampled)
    assert same.margin_sampled == pytest.approx(cert.margin_sampled, rel=1e-12)


def test_below_the_sampled_c_min_some_state_makes_v_grow(robot):
    name, model, arm = robot
    data = model.createData()
    _, c_min = ndo.gain_for_rate(arm, 0.0)
    c = 0.7 * c_min
    cert = ndo.region_certificate(arm, c=c)
    assert not cert.holds_sampled and not cert.holds
    # Pinocchio confirms it: somewhere in the region 2c·I − Ṁ is indefinite.
    rng = np.random.default_rng(13)
    worst = min(
        float(np.linalg.eigvalsh(2 * c * np.eye(arm.dof) - (cc + cc.T)).min())
        for q, v in _random_states(model, arm, rng, 2000)
        for cc in [pin.computeCoriolisMatrix(model, data, q, v)]
    )
    assert worst < 0, name


def test_v_decays_at_the_guaranteed_rate_along_a_trajectory(robot):
    """ė = −c M(q(t))⁻¹ e along q(t) inside the region (a constant disturbance), with c
    certified for a rate of 2 /s: V = eᵀ M e / c² never falls behind e^(−2t)."""
    _, model, arm = robot
    data = model.createData()
    rate = 2.0
    c, _ = ndo.gain_for_rate(arm, rate)
    lower = np.maximum(model.lowerPositionLimit, -np.pi)
    upper = np.minimum(model.upperPositionLimit, np.pi)
    centre, half = (lower + upper) / 2, (upper - lower) / 2
    vmax = arm.limits[:, 2]
    omega = np.linspace(1.0, 2.0, arm.dof)
    amplitude = np.minimum(0.9 * half, 0.9 * vmax / omega)

    def q_of(t):
        return centre + amplitude * np.sin(omega * t)

    def m_of(t):
        m = pin.crba(model, data, q_of(t))
        return np.triu(m) + np.triu(m, 1).T

    def f(t, e):
        return -c * np.linalg.solve(m_of(t), e)

    e = np.ones(arm.dof)
    v0 = e @ m_of(0.0) @ e / c**2
    dt, steps = 2e-4, 2500
    for k in range(steps):
        t = k * dt
        k1 = f(t, e)
        k2 = f(t + dt / 2, e + dt / 2 * k1)
        k3 = f(t + dt / 2, e + dt / 2 * k2)
        k4 = f(t + dt, e + dt * k3)
        e = e + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        t_next = t + dt
        v = e @ m_of(t_next) @ e / c**2
        assert v <= v0 * np.exp(-rate * t_next) * (1 + 1e-9), (t_next, v)


def test_bad_arguments_name_themselves():
    with pytest.raises(ndo.ParameterError, match="SerialArm") as info:
        ndo.region_certificate(ndo.TwoLinkArm.default(), [1.0, 1.0], c=50.0)
    assert info.value.argument == "arm"
    path = robot_data_file(UR5)
    arm = ndo.SerialArm.from_urdf(path)
    with pytest.raises(ndo.ParameterError) as info:
        ndo.region_certificate(arm, [-1.0] * 6, c=50.0)
    assert info.value.argument == "dtheta_max" and info.value.joint == 0
    with pytest.raises(ndo.ParameterError, match="exactly one"):
        ndo.region_certificate(arm, c=50.0, gain=np.eye(6))
    with pytest.raises(ndo.ParameterError) as info:
        ndo.gain_for_rate(arm, -1.0)
    assert info.value.argument == "rate"
    no_limits = ndo.SerialArm(
        axis=[[0, 0, 1]], xyz=[[0, 0, 0]], rpy=[[0, 0, 0]], mass=[1.0], inertia=[[1, 0, 0, 1, 0, 1]]
    )
    with pytest.raises(ndo.ParameterError, match="velocity limit") as info:
        ndo.region_certificate(no_limits, c=1.0)
    assert info.value.argument == "dtheta_max"

"""The momentum observer (docs/theory.md §11) from Python: its Lyapunov
function along the discrete observer (hypothesis), its interface, and the
closed loop."""

import copy
import math
import pickle

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

import ndo
from conftest import physical_arms

FREE = ndo.CoulombViscous((0.0, 0.0), (0.0, 0.0))


def drift_by_differences(arm, theta, dtheta):
    """β = g − Cᵀ θ̇ = G − Ṁ θ̇ (Cᵀ θ̇ = Ṁ θ̇ − C θ̇), with Ṁ θ̇ from central
    differences of M along θ̇: nothing of the observer's own recursion."""
    eps = 1e-6 / max(1.0, float(np.abs(dtheta).max()))
    m_dot = (arm.inertia(theta + eps * dtheta) - arm.inertia(theta - eps * dtheta)) / (2 * eps)
    return arm.bias(theta, dtheta) - m_dot @ dtheta


def free_motion(arm, amp, period, d, duration=0.4):
    """A computed-torque run with a constant load and no compensation, so the
    plant's motion does not depend on any observer."""
    refs = [ndo.Sine(amp[0], period[0]), ndo.Sine(amp[1], period[1], phase=1.0)]
    return ndo.simulate(
        arm,
        friction=FREE,
        reference=refs,
        load=ndo.LoadStep(d, start=-1.0),
        duration=duration,
        c=1.0,
        kp=(100.0, 100.0),
        kd=(20.0, 20.0),
    )


@given(
    arm=physical_arms(),
    amp=st.tuples(st.floats(0.05, 1.0), st.floats(0.05, 1.5)),
    period=st.tuples(st.floats(0.4, 3.0), st.floats(0.4, 3.0)),
    d=st.tuples(st.floats(-0.5, 0.5), st.floats(-0.5, 0.5)),
    c=st.floats(0.5, 5000.0),
)
def test_v_decays_as_exp_minus_2ct_up_to_the_trapezoid_defect(arm, amp, period, d, c):
    """V = ½‖e‖² with e = d − d̂. For a constant d the exact update gives
    e_k = a e_{k−1} − (1 − a) δ_k, a = e^(−ch), with δ_k = D_k/h − d the
    trapezoid's defect, so √(2V_k) ≤ a √(2V_{k−1}) + (1 − a) |δ_k|: V decays
    as e^(−2ct) at every c·h, up to the defect (computed here from M and G
    alone; how small it is, the deterministic tests below and the Rust tests
    measure)."""
    assume(math.hypot(*d) > 1e-3)
    d = np.asarray(d)
    sim = free_motion(arm, amp, period, d)
    h = 1e-3
    obs = ndo.Observer(arm, c, h, observer="momentum")
    e = d - obs.run(sim.theta, sim.dtheta, sim.u)
    assert np.array_equal(e[0], d), "the first sample only records"
    a = math.exp(-c * h)
    momentum = [arm.inertia(th) @ w for th, w in zip(sim.theta, sim.dtheta, strict=True)]
    drift = [drift_by_differences(arm, th, w) for th, w in zip(sim.theta, sim.dtheta, strict=True)]
    for k in range(1, len(e)):
        brought_in = momentum[k] - momentum[k - 1] - h * sim.u[k - 1]
        brought_in = brought_in + 0.5 * h * (drift[k] + drift[k - 1])
        defect = brought_in / h - d
        # The update is that map, to the differences' error (~1e-9 of the
        # momenta over h) and rounding.
        scale = (np.abs(momentum[k]).max() + np.abs(momentum[k - 1]).max()) / h
        gap = np.abs(e[k] - (a * e[k - 1] - (1 - a) * defect)).max()
        assert gap <= (1 - a) * 1e-8 * scale + 1e-12 * (1 + np.abs(d).max()), (k, gap)
        lyapunov = np.linalg.norm(e[k])
        bound = a * np.linalg.norm(e[k - 1]) + (1 - a) * np.linalg.norm(defect)
        assert lyapunov <= bound + (1 - a) * 1e-8 * scale + 1e-12, (k, lyapunov, bound)


def test_the_error_of_a_fast_observer_is_the_defect_alone():
    arm = ndo.TwoLinkArm.default()
    d = np.array([0.4, -0.3])
    sim = free_motion(arm, (0.5, 0.8), (1.0, 1.3), d, duration=1.0)
    # c·h = 1e4: e^(−ch) is 0, so d̂ is each period's own D/h; nothing grows.
    est = ndo.Observer(arm, 1e7, 1e-3, observer="momentum").run(sim.theta, sim.dtheta, sim.u)
    assert np.abs(est[1:] - d).max() < 1e-4
    # A slow one still converges as e^(−ct): after 1 s at c = 10, e^(−10) of d.
    slow = ndo.Observer(arm, 10.0, 1e-3, observer="momentum").run(sim.theta, sim.dtheta, sim.u)
    expected = d * math.exp(-10.0 * 1.0)
    assert np.abs((d - slow[-1]) - expected).max() < 1e-4


def test_run_equals_steps_bit_for_bit_and_a_pickle_continues():
    arm = ndo.TwoLinkArm.default()
    sim = free_motion(arm, (0.5, 0.8), (1.0, 1.3), np.array([0.2, 0.1]))
    obs = ndo.Observer(arm, 80.0, 1e-3, observer="momentum", d0=(0.05, -0.05))
    batch = ndo.Observer(arm, 80.0, 1e-3, observer="momentum", d0=(0.05, -0.05)).run(
        sim.theta, sim.dtheta, sim.u
    )
    u_before = np.zeros(2)
    half = len(sim.t) // 2
    steps = []
    for k in range(half):
        steps.append(obs.step(sim.theta[k], sim.dtheta[k], u_before))
        u_before = sim.u[k]
    restored = pickle.loads(pickle.dumps(obs))
    twin = copy.deepcopy(obs)
    assert restored.observer == twin.observer == "momentum"
    rest = [[], [], []]
    for k in range(half, len(sim.t)):
        for i, o in enumerate((obs, restored, twin)):
            rest[i].append(o.step(sim.theta[k], sim.dtheta[k], u_before))
        u_before = sim.u[k]
    assert np.array_equal(np.array(steps + rest[0]), batch)
    assert rest[0] == rest[1] == rest[2]


def test_its_interface_says_what_it_is():
    arm = ndo.TwoLinkArm.default()
    obs = ndo.Observer(arm, 30.0, 2e-3, observer="momentum")
    assert obs.observer == "momentum"
    assert obs.method == "exact"
    assert obs.c == 30.0
    assert obs.dt == 2e-3
    assert obs.max_stable_dt is None
    assert obs.max_error_gain_eigenvalue == 30.0
    assert "observer='momentum'" in repr(obs)
    assert ndo.Observer(arm).observer == "chen"
    with pytest.raises(ndo.ParameterError, match="gain"):
        _ = obs.gain
    with pytest.raises(ndo.ParameterError, match="certificate"):
        obs.certificate(1.0)


@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"method": "zoh"}, "method"),
        ({"gain": np.eye(2)}, "gain"),
        ({"certified_dtheta2_max": 2.0}, "certified_dtheta2_max"),
        ({"c": 0.0}, "c"),
        ({"c": float("nan")}, "c"),
        ({"dt": -1e-3}, "dt"),
    ],
)
def test_arguments_it_cannot_take_are_refused_by_name(kwargs, name):
    args = {"c": 50.0, **kwargs}
    with pytest.raises(ndo.NdoError) as info:
        ndo.Observer(ndo.TwoLinkArm.default(), observer="momentum", **args)
    assert info.value.argument == name


def test_an_unknown_observer_is_refused_with_the_choices():
    with pytest.raises(
        ndo.ParameterError, match=r'observer = "luenberger".*"chen", "momentum", "kalman"'
    ):
        ndo.Observer(ndo.TwoLinkArm.default(), observer="luenberger")


def test_a_rejected_sample_leaves_it_as_it_was_and_hold_holds():
    arm = ndo.TwoLinkArm.default()
    obs = ndo.Observer(arm, 50.0, observer="momentum")
    obs.step((0.1, 0.2), (0.3, -0.1), (0.0, 0.0))
    obs.step((0.1003, 0.1999), (0.31, -0.1), (1.0, 0.5))
    twin = copy.copy(obs)
    with pytest.raises(ndo.InputError, match="theta"):
        obs.step((float("nan"), 0.2), (0.3, -0.1), (1.0, 0.5))
    assert obs.health.rejected == 1
    # Only the health record saw it: the next sample gives the same bits.
    sample = ((0.1006, 0.1998), (0.32, -0.1), (1.0, 0.5))
    assert obs.step(*sample) == twin.step(*sample)
    held = ndo.Observer(arm, 50.0, observer="momentum", on_fault="hold")
    held.step((0.1, 0.2), (0.3, -0.1), (0.0, 0.0))
    first = held.step((0.1003, 0.1999), (0.31, -0.1), (1.0, 0.5))
    assert held.step((0.1, 0.2), (float("inf"), -0.1), (1.0, 0.5)) == first
    assert held.health.held == 1


def test_it_runs_in_the_closed_loop_and_finds_the_load():
    arm = ndo.TwoLinkArm.default()
    obs = ndo.Observer(arm, 50.0, 1e-3, observer="momentum")
    load = ndo.LoadStep((0.8, -0.4), start=1.0)
    sim = ndo.simulate(arm, friction=FREE, observer=obs, load=load, duration=2.0)
    assert sim.method == "exact"
    late = sim.t > 1.5
    assert np.abs(sim.d_hat[late] - sim.d[late]).max() < 0.01 * 0.8


def test_on_the_panda_it_finds_a_load_within_one_percent():
    """A 7-joint chain: the one-pass model terms of the chain, from Python."""
    from robot_models import PANDA, robot_data_file

    arm = ndo.SerialArm.from_urdf(robot_data_file(PANDA), tip="panda_hand", armature=[0.1] * 7)
    h = 1e-3
    t = np.arange(0, 0.8, h)
    # A smooth motion with its exact velocity, and the input that makes the
    # model's own momentum balance hold with d = load (so the truth is known
    # without a simulator): u = Ṗ + β − d, with Ṗ by the same trapezoid.
    w = 2 * np.pi * np.array([0.5, 0.7, 0.4, 0.6, 0.9, 0.8, 1.1])
    mid = np.array([0.0, 0.2, 0.0, -1.5, 0.0, 1.6, 0.0])
    theta = mid + 0.3 * np.sin(np.outer(t, w))
    dtheta = 0.3 * w * np.cos(np.outer(t, w))
    load = np.array([0.8, -0.8, 0.8, -0.8, 0.8, -0.8, 0.8])
    p = np.array([arm.inertia(q) @ v for q, v in zip(theta, dtheta, strict=True)])
    beta = np.array([drift_by_differences(arm, q, v) for q, v in zip(theta, dtheta, strict=True)])
    u = np.zeros_like(theta)
    # Row k's u acts over [t_k, t_k+1): choose it so D_{k+1} = h·load exactly.
    u[:-1] = (p[1:] - p[:-1] + 0.5 * h * (beta[1:] + beta[:-1])) / h - load
    est = ndo.Observer(arm, 50.0, h, observer="momentum").run(theta, dtheta, u)
    after = t >= 0.3
    err = np.abs(est[after] - load) / np.abs(load)
    # e^(−50·0.3) = 3e-7 of the load is left of the transient; the rest is
    # the differences in β (≈1e-9).
    assert err.max() < 0.01 * 1e-3, err.max()


def test_a_rate_per_joint_decays_each_joint_at_its_own_rate():
    arm = ndo.TwoLinkArm.default()
    d = np.array([0.4, -0.3])
    sim = free_motion(arm, (0.5, 0.8), (1.0, 1.3), d, duration=1.0)
    rates = (8.0, 60.0)
    obs = ndo.Observer(arm, rates, 1e-3, observer="momentum")
    assert obs.c == rates
    e = d - obs.run(sim.theta, sim.dtheta, sim.u)
    t = sim.t - sim.t[0]
    expected = d * np.exp(-np.outer(t, rates))
    assert np.abs(e - expected).max() < 1e-4
    # Each joint is the scalar observer at its rate, bit for bit.
    for i, c in enumerate(rates):
        alone = ndo.Observer(arm, c, 1e-3, observer="momentum").run(sim.theta, sim.dtheta, sim.u)
        assert np.array_equal(d[i] - alone[:, i], e[:, i])
    restored = pickle.loads(pickle.dumps(obs))
    assert restored.c == rates and "c=(8.0, 60.0)" in repr(restored)


def test_chen_with_a_gain_per_joint_is_y_diagonal():
    arm = ndo.TwoLinkArm.default()
    sim = free_motion(arm, (0.5, 0.8), (1.0, 1.3), np.array([0.2, 0.1]))
    per_joint = ndo.Observer(arm, (5.0, 30.0), 1e-3)
    diagonal = ndo.Observer(arm, dt=1e-3, gain=np.diag([5.0, 30.0]))
    a = per_joint.run(sim.theta, sim.dtheta, sim.u)
    b = diagonal.run(sim.theta, sim.dtheta, sim.u)
    assert np.array_equal(a, b)
    np.testing.assert_array_equal(per_joint.gain, np.diag([5.0, 30.0]))


@pytest.mark.parametrize("observer", ["chen", "momentum"])
def test_a_bad_gain_per_joint_is_refused_by_name(observer):
    arm = ndo.TwoLinkArm.default()
    with pytest.raises(ndo.NdoError) as info:
        ndo.Observer(arm, (5.0, -1.0), observer=observer)
    assert info.value.argument == "c" and info.value.joint == 1
    with pytest.raises(ndo.InputError, match="c must have length 2"):
        ndo.Observer(arm, (5.0, 1.0, 2.0), observer=observer)

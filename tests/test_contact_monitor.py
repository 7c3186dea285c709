"""ndo.ContactMonitor: hysteresis and minimum durations on synthetic residuals, a load torque
on the MuJoCo two-link arm detected at its onset, bad inputs named, rejected samples harmless.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import ndo

DT = 1e-3


def free_observer() -> ndo.Observer:
    """A momentum observer on a two-link arm at rest with no input: d̂ follows an injected
    disturbance exactly, so a residual can be written sample by sample through u."""
    return ndo.Observer(ndo.TwoLinkArm.default(), 1e6, DT, observer="momentum")


def synthetic(rows: np.ndarray, **kwargs) -> tuple[ndo.ContactMonitor, list, list[int]]:
    """Feeds the residual `rows` (T, 2) as τ_ext through a monitor.

    The arm is at rest (θ̇ = 0), so the momentum balance gives d = g(θ) − u; at c·dt = 1000
    the momentum observer's d̂_k is exactly the d of the period just ended. The input
    u_{k−1} = g(θ) − τ_k therefore makes d̂_k = τ_k.
    """
    arm = ndo.TwoLinkArm.default()
    theta = (0.3, -0.2)
    g = np.asarray(arm.gravity_torque(theta))
    mon = ndo.ContactMonitor(free_observer(), 1.0, 0.5, **kwargs)
    events, contact = [], []
    mon.step(-DT, theta, (0.0, 0.0), (0.0, 0.0))
    for k, r in enumerate(rows):
        tau, in_contact, event = mon.step(k * DT, theta, (0.0, 0.0), tuple(g - r))
        assert np.allclose(tau, r, atol=1e-6), (k, tau, r)
        if event is not None:
            events.append(event)
        if in_contact:
            contact.append(k)
    return mon, events, contact


def residual(n: int, parts) -> np.ndarray:
    rows = np.tile([0.1, -0.1], (n, 1))
    for joint, sl, value in parts:
        rows[sl, joint] = value
    return rows


DURATIONS = {"min_on": 4.5 * DT, "min_off": 9.5 * DT}


def test_a_burst_shorter_than_min_on_is_no_event():
    rows = residual(100, [(0, slice(20, 25), 3.0), (1, slice(50, 55), -3.0)])
    mon, events, contact = synthetic(rows, **DURATIONS)
    assert events == [] and contact == [] and mon.events == []


def test_chattering_does_not_split_an_event_and_its_fields_are_right():
    rows = residual(
        200, [(0, slice(20, 60), 1.5), (1, slice(30, 40), -2.5), (0, slice(85, 90), 0.8)]
    )
    rows[60:80, 0] = [0.7 if k % 2 == 0 else 1.2 for k in range(60, 80)]
    rows[80:85, 0] = 0.2
    mon, events, contact = synthetic(rows, **DURATIONS)
    assert len(events) == 1
    e = events[0]
    assert e.start == pytest.approx(20 * DT) and e.detected == pytest.approx(25 * DT)
    assert e.delay == pytest.approx(5 * DT)
    assert e.end == pytest.approx(90 * DT)
    assert contact[0] == 25 and contact[-1] == 99
    assert e.peak == pytest.approx(2.5, abs=1e-6) and e.peak_joint == 2
    assert e.joints == [1, 2] and e.distal_joint == 2
    assert mon.events == [e] and not mon.in_contact and mon.ongoing is None


def test_an_ongoing_event_and_reset():
    rows = residual(40, [(0, slice(10, 40), -1.8)])
    mon, events, contact = synthetic(rows, **DURATIONS)
    assert events == [] and contact[0] == 15 and mon.in_contact
    e = mon.ongoing
    assert e.start == pytest.approx(10 * DT) and e.end == pytest.approx(39 * DT)
    assert e.joints == [1] and e.distal_joint == 1 and e.peak_joint == 1
    mon.reset()
    assert mon.ongoing is None and mon.events == [] and not mon.in_contact


def test_run_equals_the_steps():
    arm = ndo.TwoLinkArm.default()
    n = 300
    t = np.arange(n) * DT
    theta = np.column_stack([0.3 + 0.1 * np.sin(3 * t), -0.2 + 0.1 * np.cos(2 * t)])
    dtheta = np.column_stack([0.3 * np.cos(3 * t), -0.2 * np.sin(2 * t)])
    u = np.column_stack([np.where((t > 0.1) & (t < 0.2), 5.0, 0.0), np.zeros(n)])
    friction = ([0.1, 0.05], [0.2, 0.1], [0.0, 0.0])
    kwargs = {"min_on": 2.5 * DT, "min_off": 4.5 * DT, "friction": friction}
    obs = ndo.Observer(arm, 50.0, DT, observer="momentum")
    a = ndo.ContactMonitor(obs, 0.5, **kwargs)
    b = ndo.ContactMonitor(obs, 0.5, **kwargs)
    tau, events = a.run(t, theta, dtheta, u)
    stepped = []
    for k in range(n):
        u_prev = u[k - 1] if k > 0 else np.zeros(2)
        tk, _, ev = b.step(t[k], theta[k], dtheta[k], u_prev)
        assert tuple(tau[k]) == tk
        if ev is not None:
            stepped.append(ev)
    assert events == stepped == a.events == b.events and len(events) >= 1
    assert tau.shape == (n, 2)


def test_friction_as_an_object_with_attributes():
    from ndo.friction_model import JointFriction

    f = JointFriction(np.array([0.1, 0.2]), np.array([0.3, 0.4]), np.array([0.0, 0.01]))
    mon = ndo.ContactMonitor(free_observer(), 1.0, friction=f)
    assert mon.off == (0.5, 0.5) and mon.on == (1.0, 1.0)
    tau0, _, _ = mon.step(0.0, (0.0, 0.0), (1.0, -1.0), (0.0, 0.0))
    np.testing.assert_allclose(tau0, f.torque(np.array([1.0, -1.0])), atol=1e-12)


@pytest.mark.parametrize(
    ("kwargs", "argument", "joint"),
    [
        ({"on": (1.0, 0.0)}, "on", 1),
        ({"on": 1.0, "off": (0.5, 2.0)}, "off", 1),
        ({"on": 1.0, "min_on": -1.0}, "min_on", None),
        ({"on": 1.0, "min_off": math.nan}, "min_off", None),
        ({"on": (1.0, 1.0, 1.0)}, "on", None),
        ({"on": 1.0, "friction": ([0.1, -0.1], 0.0, 0.0)}, "coulomb", 1),
        ({"on": 1.0, "friction": (0.1, 0.2)}, "friction", None),
    ],
)
def test_bad_parameters_name_the_argument(kwargs, argument, joint):
    with pytest.raises(ndo.NdoError) as info:
        ndo.ContactMonitor(free_observer(), **kwargs)
    assert info.value.argument == argument, str(info.value)
    assert info.value.joint == joint, str(info.value)


def test_a_rejected_sample_leaves_the_monitor_unchanged():
    rows = residual(30, [(0, slice(10, 30), 2.0)])
    mon, _, _ = synthetic(rows, **DURATIONS)
    before = (mon.ongoing, mon.events, mon.in_contact)
    theta = (0.3, -0.2)
    bad = [
        ((0.0, theta, (0.0, 0.0), (0.0, 0.0)), "t", 0.0),
        ((math.nan, theta, (0.0, 0.0), (0.0, 0.0)), "t", None),
        ((1.0, theta, (0.0, math.inf), (0.0, 0.0)), "dtheta", math.inf),
        ((1.0, theta, (0.0, 0.0), (math.nan, 0.0)), "u", None),
    ]
    for args, argument, value in bad:
        with pytest.raises(ndo.InputError) as info:
            mon.step(*args)
        assert info.value.argument == argument, str(info.value)
        if value is not None:
            assert info.value.value == value
        assert (mon.ongoing, mon.events, mon.in_contact) == before
    # A bad row in a run changes nothing either, and names the row.
    n = 5
    t = 1.0 + np.arange(n) * DT
    dtheta = np.zeros((n, 2))
    dtheta[3, 1] = math.nan
    with pytest.raises(ndo.InputError) as info:
        mon.run(t, np.tile(theta, (n, 1)), dtheta, np.zeros((n, 2)), u0=(0.0, 0.0))
    assert info.value.row == 3 and info.value.argument == "dtheta"
    assert (mon.ongoing, mon.events, mon.in_contact) == before


def test_a_load_on_the_mujoco_arm_is_detected_at_its_onset():
    pytest.importorskip("mujoco")
    import mujoco_arm as ma

    damping, frictionloss = (0.00676, 0.0088), (0.0541, 0.0176)
    links = ma.Links()
    load = ma.Load((2.0, -1.0), start=1.1, end=2.0)
    run = ma.run_closed_loop(
        links, damping=damping, frictionloss=frictionloss, duration=3.0, dt=DT, load=load
    )
    obs = ndo.Observer(links.ndo_arm(), 50.0, DT, observer="momentum")
    mon = ndo.ContactMonitor(
        obs,
        0.5,
        0.25,
        min_on=4.5 * DT,
        min_off=19.5 * DT,
        friction=(frictionloss, damping, (0.0, 0.0)),
    )
    tau, events = mon.run(run.t, run.theta, run.dtheta, run.u)
    onset = run.t[np.argmax(np.abs(run.load).max(axis=1) > 0)]
    free = run.t < onset
    assert np.abs(tau[free]).max() < 0.25
    assert len(events) == 1, events
    e = events[0]
    # The residual filters the load at c = 50/s: joint 1's 2 N·m crosses 0.5 after
    # ln(4/3)/50 = 5.8 ms, and the event is confirmed 5 samples later.
    assert onset <= e.start <= onset + 8 * DT, (onset, e)
    assert e.delay == pytest.approx(5 * DT, abs=1e-9)
    assert 2.0 <= e.end <= 2.1, e
    assert e.peak == pytest.approx(2.0, rel=0.05) and e.peak_joint == 1
    assert e.joints == [1, 2] and e.distal_joint == 2

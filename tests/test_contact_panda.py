"""Contact detection, isolation and the contact force on MuJoCo logs of the Panda.

The logs are tests/contact_logs.py's: the Panda along random sines with five of its links
(3 to 7) running into fixed spheres, one at a time, and two free-motion logs of other sines:
one to calibrate the thresholds on, one to count false alarms on. MuJoCo gives the truth:
when each contact began, which link it was on, its generalized force and the force itself.
The friction model taken out is MuJoCo's own (frictionloss and damping): the residual left is
the observer's lag and the static friction of sticking joints.
"""

from __future__ import annotations

import contact_logs as cl
import numpy as np
import pytest

import mujoco_urdf as mu
import ndo
from ndo.contact_thresholds import calibrate
from ndo.friction_model import JointFriction

ROBOT = mu.PANDA
HITS = [
    cl.Hit("panda_link3", 1.5),
    cl.Hit("panda_link4", 3.5),
    cl.Hit("panda_link5", 5.5),
    cl.Hit("panda_link6", 7.5),
    # Body 7's centre of mass is on joint 7's axis: hit it off the axis, on the hand.
    cl.Hit("panda_link7", 9.5, point=(0.06, 0.0, 0.1)),
]
MIN_ON, MIN_OFF = 0.003, 0.05
FALSE_ALARMS_PER_HOUR = 1.0
DT = 1e-3


@pytest.fixture(scope="module")
def arm() -> ndo.SerialArm:
    return ROBOT.arm()


@pytest.fixture(scope="module")
def friction() -> JointFriction:
    n = len(ROBOT.frictionloss)
    return JointFriction(np.array(ROBOT.frictionloss), np.array(ROBOT.damping), np.zeros(n))


@pytest.fixture(scope="module")
def logs():
    contact = cl.contact_log(ROBOT, HITS, duration=11.0)

    def free(seed):
        trajectory = mu.Trajectory.random(ROBOT.centre, seed=seed, speed=1.0)
        return mu.run_closed_loop(ROBOT, trajectory, duration=30.0, friction_time_constant=0.002)

    return contact, free(5), free(6)


def _monitor(arm, friction, logs, observer, c):
    """A monitor calibrated on the first free log, and its events on the contact log and on
    the second free log."""
    contact, calibration, validation = logs

    def make():
        return ndo.Observer(arm, c, DT, observer=observer)

    residual = make().run(calibration.theta, calibration.dtheta, calibration.u)
    thresholds = calibrate(
        residual + friction.torque(calibration.dtheta), DT, FALSE_ALARMS_PER_HOUR, MIN_ON
    )
    terms = (tuple(friction.coulomb), tuple(friction.viscous), tuple(friction.offset))

    def monitor():
        return ndo.ContactMonitor(
            make(),
            tuple(thresholds.on),
            tuple(thresholds.off),
            min_on=MIN_ON,
            min_off=MIN_OFF,
            friction=terms,
        )

    run = contact.run
    tau, events = monitor().run(run.t, run.theta, run.dtheta, run.u)
    _, false_alarms = monitor().run(validation.t, validation.theta, validation.dtheta, validation.u)
    return tau, events, false_alarms


def _matched(contact, events):
    """Per true contact, the event that covers its start (or None)."""
    out = []
    for start, end in contact.intervals:
        covering = [e for e in events if start - 0.01 <= e.start <= end]
        out.append(covering[0] if covering else None)
    return out


def test_every_contact_is_detected_within_a_few_milliseconds(arm, friction, logs):
    contact = logs[0]
    assert len(contact.intervals) == len(HITS)
    _, events, false_alarms = _monitor(arm, friction, logs, "momentum", 200.0)
    matched = _matched(contact, events)
    assert all(e is not None for e in matched), matched
    assert len(events) == len(HITS)
    delays = np.array(
        [e.detected - start for e, (start, _) in zip(matched, contact.intervals, strict=True)]
    )
    # Detection = min_on (3 ms) after the first sample over the threshold: the contacts are
    # stiff, so the residual crosses within a sample or two (measured: 3 to 4 ms).
    assert np.all(delays >= MIN_ON) and np.all(delays <= 0.005), delays
    assert false_alarms == [], false_alarms


def test_the_last_joint_over_threshold_names_the_link(arm, friction, logs):
    contact = logs[0]
    _, events, _ = _monitor(arm, friction, logs, "momentum", 200.0)
    links = [links[0] for links in arm.body_links]
    isolated = [links[e.distal_joint - 1] for e in _matched(contact, events)]
    right = [a == b for a, b in zip(isolated, contact.links, strict=True)]
    # Measured: 4 of 5. The hit on link 6 also jolts joint 7, whose residual then carries
    # the friction model's error at its reversal and crosses its threshold (docs/contact.md).
    assert sum(right) >= 4, isolated
    for got, true in zip(isolated, contact.links, strict=True):
        assert 0 <= links.index(got) - links.index(true) <= 1, (got, true)


def test_chens_observer_detects_as_fast_but_isolates_worse(arm, friction, logs):
    # Chen's error dynamics ė = −c M⁻¹... couple the joints through M(q)⁻¹ (docs/contact.md):
    # a contact on an early link shows on later joints for a while. The momentum observer's
    # errors decay joint by joint.
    contact = logs[0]
    _, chen_events, chen_false = _monitor(arm, friction, logs, "chen", 200.0)
    _, momentum_events, _ = _monitor(arm, friction, logs, "momentum", 200.0)
    chen = _matched(contact, chen_events)
    momentum = _matched(contact, momentum_events)
    assert all(e is not None for e in chen) and chen_false == []
    chen_delay = np.median([e.detected for e in chen])
    momentum_delay = np.median([e.detected for e in momentum])
    assert chen_delay <= momentum_delay + DT
    links = [links[0] for links in arm.body_links]
    right = sum(
        links[e.distal_joint - 1] == link for e, link in zip(chen, contact.links, strict=True)
    )
    assert right < len(HITS)


def test_the_contact_force_from_the_residual(arm, friction, logs):
    contact = logs[0]
    run = contact.run
    tau, _, _ = _monitor(arm, friction, logs, "momentum", 200.0)
    start, end = contact.intervals[-1]  # the hit on link 7: all seven joints see it
    body = 6
    exact, estimated = [], []
    for k in range(round(start / DT) + 20, round(end / DT)):
        pose = arm.body_pose(run.theta[k], body)
        point = np.linalg.solve(pose[:3, :3], run.contact_point[k] - pose[:3, 3])
        linear = arm.jacobian(run.theta[k], body, point=tuple(point))[:3]
        true = run.contact_force[k]
        # A point contact: three unknowns from seven joint torques.
        from_truth = np.linalg.lstsq(linear.T, run.contact[k], rcond=None)[0]
        from_residual = np.linalg.lstsq(linear.T, tau[k], rcond=None)[0]
        exact.append(np.linalg.norm(from_truth - true) / np.linalg.norm(true))
        estimated.append(np.linalg.norm(from_residual - true) / np.linalg.norm(true))
    # MuJoCo's own contact torque gives its force back exactly: the Jacobian is right.
    assert max(exact) < 1e-9
    # The residual's lags by 1/c = 5 ms behind the force: small error most of the time.
    assert np.median(estimated) < 0.03, np.median(estimated)


def _write_log(path, run) -> None:
    n = run.theta.shape[1]
    names = ["t", *(f"theta{i + 1}" for i in range(n)), *(f"dtheta{i + 1}" for i in range(n))]
    names += [f"u{i + 1}" for i in range(n)]
    data = np.column_stack([run.t, run.theta, run.dtheta, run.u])
    np.savetxt(path, data, delimiter=",", header=",".join(names), comments="", fmt="%.17g")


def test_ndo_detect_writes_the_events_and_the_residuals(arm, friction, logs, tmp_path, capsys):
    from ndo.cli import main
    from ndo.identified_file import _friction, _serial

    contact, calibration, _ = logs
    _write_log(tmp_path / "contact.csv", contact.run)
    _write_log(tmp_path / "free.csv", calibration)
    # The arm with MuJoCo's friction as its [friction] table.
    arm_file = tmp_path / "panda.toml"
    arm_file.write_text("\n".join([*_serial(arm), "", *_friction(friction)]) + "\n")
    events, residuals = tmp_path / "events.csv", tmp_path / "tau.csv"
    args = ["detect", str(tmp_path / "contact.csv"), "--arm", str(arm_file), "--c", "200"]
    args += ["--calibrate", str(tmp_path / "free.csv"), "--events", str(events)]
    args += ["-o", str(residuals), "--frame", "7"]
    assert main(args) == 0
    err = capsys.readouterr().err
    assert "5 contact(s)" in err and "thresholds from 30 s of free motion" in err
    assert "friction: the arm file's [friction]" in err
    rows = events.read_text().splitlines()
    assert rows[0] == "start,end,peak,joints,link"
    assert len(rows) == 1 + len(HITS)
    starts = [float(r.split(",")[0]) for r in rows[1:]]
    for start, (true, _) in zip(starts, contact.intervals, strict=True):
        assert true - 1e-9 <= start <= true + 0.002
    table = np.genfromtxt(residuals, delimiter=",", names=True)
    assert table.dtype.names == (
        "t",
        *(f"tau{i + 1}" for i in range(7)),
        "fx",
        "fy",
        "fz",
        "mx",
        "my",
        "mz",
    )
    assert table.shape == (contact.run.t.size,)


def test_ndo_detect_needs_thresholds_or_a_calibration_log(logs, tmp_path, capsys):
    from ndo.cli import main

    _write_log(tmp_path / "contact.csv", logs[0].run)
    args = ["detect", str(tmp_path / "contact.csv"), "--urdf", ROBOT.path, "--tip", "panda_hand"]
    assert main([*args, "--events", str(tmp_path / "e.csv")]) == 2
    assert "--calibrate FREE_LOG" in capsys.readouterr().err
    assert not (tmp_path / "e.csv").exists()

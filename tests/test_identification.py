"""Identification of the base parameters and friction from MuJoCo logs (docs/identification.md).

The logs are tests/identification_logs.py's: the two-link arm in MuJoCo with gravity, armature,
joint damping and a dry friction that reverses within milliseconds.
"""

from __future__ import annotations

import numpy as np
import pytest

import mujoco_arm
import ndo
from identification_logs import (
    DAMPING,
    EXCITATION,
    FRICTIONLOSS,
    LINKS,
    VALIDATION,
)
from identification_logs import run as _run
from ndo.identification import IdentificationError, identify


def _true_parameters(arm: ndo.TwoLinkArm) -> np.ndarray:
    """The inertial parameters and friction (coulomb, viscous, offset per joint) MuJoCo has."""
    friction = [FRICTIONLOSS[0], DAMPING[0], 0.0, FRICTIONLOSS[1], DAMPING[1], 0.0]
    return np.concatenate([arm.parameters, friction])


@pytest.fixture(scope="module")
def excitation_log():
    return _run(EXCITATION, 20.0)


@pytest.fixture(scope="module")
def validation_log():
    return _run(VALIDATION, 10.0)


@pytest.fixture(scope="module")
def five_percent_off() -> ndo.TwoLinkArm:
    return LINKS.ndo_arm().with_parameters(LINKS.ndo_arm().parameters * 1.05)


@pytest.fixture(scope="module")
def identified(excitation_log, five_percent_off):
    run = excitation_log
    return identify(five_percent_off, run.theta, run.dtheta, run.u, t=run.t)


def test_base_parameters_within_two_percent(identified):
    truth = identified.base.base(_true_parameters(LINKS.ndo_arm()))
    assert identified.excited.all(), identified.not_excited
    names = identified.names
    relative = np.abs(identified.values - truth) / np.maximum(np.abs(truth), 1e-12)
    for name, value, true, rel in zip(names, identified.values, truth, relative, strict=True):
        if name.startswith("offset"):
            # No offset in the plant: judged against the joint's Coulomb level.
            joint = int(name.split("_")[1]) - 1
            assert abs(value) <= 0.02 * FRICTIONLOSS[joint], (name, value)
        else:
            assert rel <= 0.02, (name, value, true)
    # The standard errors say how well they are known: the truth within a few of them.
    inertial = slice(0, 6)
    gap = np.abs(identified.values[inertial] - truth[inertial])
    assert np.all(identified.standard_errors[inertial] > 0)
    assert np.all(gap <= 0.02 * np.abs(truth[inertial]))


def test_identified_model_estimates_as_well_as_the_true_one(
    identified, validation_log, five_percent_off
):
    run = validation_log

    def error(arm):
        d_hat = ndo.Observer(arm, c=50.0, dt=1e-3).run(run.theta, run.dtheta, run.u)
        return np.sqrt(np.mean((run.d[1:] - d_hat[1:]) ** 2, axis=0))

    true, ident, off = error(LINKS.ndo_arm()), error(identified.arm), error(five_percent_off)
    assert np.all(ident <= 1.2 * true), (ident, true)
    assert np.all(off >= 10.0 * ident), (off, ident)


def test_subtracted_friction_leaves_little(identified, validation_log):
    run = validation_log
    friction = identified.friction.torque(run.dtheta)
    rest = ndo.Observer(identified.arm, c=50.0, dt=1e-3).run(
        run.theta, run.dtheta, run.u - friction
    )
    removed = np.sqrt(np.mean(friction**2, axis=0))
    left = np.sqrt(np.mean(rest[1:] ** 2, axis=0))
    assert np.all(left <= 0.10 * removed), (left, removed)


def test_a_horizontal_arm_identifies_no_gravity():
    # g1 and g2 are parameters of the two-link model, so a horizontal arm identifies them as 0
    # (their columns, cos θ1 and cos(θ1 + θ2), are there whatever the gravity); a 5 % prior
    # does not leak into them.
    links = mujoco_arm.Links(g=0.0)
    run = _run(EXCITATION, 8.0, links=links)
    prior = LINKS.ndo_arm()  # with gravity: g1 = 4.1 N·m
    result = identify(prior, run.theta, run.dtheta, run.u, t=run.t)
    assert abs(result.arm.g1) < 1e-3 * prior.g1 and abs(result.arm.g2) < 1e-3 * prior.g2
    truth = links.ndo_arm()
    for name in ("j1", "j2", "j3", "x"):
        assert getattr(result.arm, name) == pytest.approx(getattr(truth, name), rel=0.02)


def test_a_log_that_does_not_move_a_joint_reports_what_it_cannot_tell():
    # Joint 2 held still by its controller: x and j3 never act through θ̈2 or θ̇2.
    still = (EXCITATION[0], lambda t: 0.3)
    run = _run(still, 8.0)
    prior = LINKS.ndo_arm().with_parameters(LINKS.ndo_arm().parameters * 1.05)
    result = identify(prior, run.theta, run.dtheta, run.u, t=run.t)
    assert not result.excited.all()
    lost = result.not_excited
    assert any(name.startswith("j3") for name in lost), lost
    assert "not excited" in result.report()
    # Held at the prior's values, not fitted to noise.
    for b in np.flatnonzero(~result.excited):
        assert result.values[b] == result.prior_values[b]
        assert np.isnan(result.standard_errors[b])


def test_bad_logs_are_refused_by_name(excitation_log):
    run = excitation_log
    arm = LINKS.ndo_arm()
    theta = run.theta.copy()
    theta[17, 1] = np.nan
    with pytest.raises(IdentificationError, match=r"theta\[17, 1\] = nan"):
        identify(arm, theta, run.dtheta, run.u, t=run.t)
    with pytest.raises(IdentificationError, match=r"u: shape \(\d+, 3\)"):
        identify(arm, run.theta, run.dtheta, np.zeros((run.t.size, 3)), t=run.t)
    with pytest.raises(IdentificationError, match="at least twice as long"):
        identify(arm, run.theta[:50], run.dtheta[:50], run.u[:50], t=run.t[:50])
    with pytest.raises(IdentificationError, match="window"):
        identify(arm, run.theta, run.dtheta, run.u, t=run.t, window=0.0)


def test_inconsistent_parameters_are_refused_not_projected(excitation_log):
    # The torques' sign flipped (a motor wired backwards): the fit gives a negative J, which
    # no arm has; it is refused with the reason.
    run = excitation_log
    with pytest.raises(IdentificationError, match="physically consistent"):
        identify(LINKS.ndo_arm(), run.theta, run.dtheta, -run.u, t=run.t)

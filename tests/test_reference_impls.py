"""The benchmarks' baselines (benches/reference_impls.py) are the same
observer: written from docs/theory.md §5 in the z form, they match ndo-core's d̂-form
step on a closed-loop run."""

import os
import sys

import numpy as np
import pytest

import ndo

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "benches"))
from reference_impls import NumpyObserver, PinocchioChen, PinocchioMomentumExact, PythonObserver


@pytest.mark.parametrize("impl", [NumpyObserver, PythonObserver])
@pytest.mark.parametrize("c", [1.0, 50.0])
def test_reference_implementations_match_ndo(impl, c):
    links = dict(m1=1.0, m2=0.7, l1=0.3, lc1=0.15, lc2=0.12, i1=0.008, i2=0.004, g=9.81)
    arm = ndo.TwoLinkArm.from_links(**links)
    sim = ndo.simulate(arm, duration=1.5)
    ref = impl(arm.j1, arm.j2, arm.j3, arm.x, arm.g1, arm.g2, c, 1e-3)
    obs = ndo.Observer(arm, c, 1e-3)
    u_prev = (0.0, 0.0)
    scale = np.abs(sim.d).max() + np.abs(sim.u).max()
    worst = 0.0
    for k in range(len(sim.t)):
        th, w = tuple(sim.theta[k]), tuple(sim.dtheta_measured[k])
        a = np.array(ref.step(th, w, u_prev))
        b = np.array(obs.step(th, w, u_prev))
        worst = max(worst, np.abs(a - b).max())
        u_prev = tuple(sim.u[k])
    # The z form subtracts p = Y θ̇ (up to c · 4 rad/s) from itself, so it
    # loses about c·|θ̇| ulps that the d̂ form keeps.
    assert worst < 1e-12 * (scale + c * 4.0), worst


def test_the_n_joint_step_matches_pinocchio_and_scipy():
    """The exact (foh) step on the Panda against the same step written with Pinocchio's
    dynamics and scipy.linalg.expm, over 2 s of motion: ndo applies exp(−L h) − I to the
    vector by a planned Taylor series, SciPy forms the matrix exponential."""
    import pinocchio as pin

    from robot_models import PANDA, pinocchio_model, robot_data_file

    locked = ["panda_finger_joint1", "panda_finger_joint2"]
    path = robot_data_file(PANDA)
    model = pinocchio_model(path, locked)
    arm = ndo.SerialArm.from_urdf(path, tip="panda_hand")
    for c in (5.0, 50.0, 300.0):
        obs, ref = ndo.Observer(arm, c=c, dt=1e-3), PinocchioChen(model, c, 1e-3)
        t = np.arange(2000)[:, None] * 1e-3
        w = np.linspace(1.0, 2.5, 7)
        theta = pin.neutral(model) + 0.6 * np.sin(w * t)
        dtheta = 0.6 * w * np.cos(w * t)
        u = 2.0 * np.sin(3.0 * t + np.arange(7))
        ours = obs.run(theta, dtheta, u)
        theirs = np.array(
            [ref.step(theta[k], dtheta[k], u[k - 1] if k else np.zeros(7)) for k in range(2000)]
        )
        gap = np.abs(ours - theirs).max() / np.abs(theirs).max()
        assert gap <= 1e-12, (c, gap)


def test_the_n_joint_step_at_irregular_periods_matches_pinocchio_and_scipy():
    """Periods from 0.5 to 1.5 times the nominal one: a shorter period reuses the nominal
    plan of the exponential, a longer one scales by the matrix's norm; both stay exact."""
    import pinocchio as pin

    from robot_models import PANDA, pinocchio_model, robot_data_file

    path = robot_data_file(PANDA)
    model = pinocchio_model(path, ["panda_finger_joint1", "panda_finger_joint2"])
    arm = ndo.SerialArm.from_urdf(path, tip="panda_hand", armature=[0.1] * 7)
    model.armature = np.full(7, 0.1)
    rng = np.random.default_rng(21)
    dt = 1e-3 * rng.uniform(0.5, 1.5, 1500)
    t = np.cumsum(dt)[:, None]
    w = np.linspace(1.0, 2.5, 7)
    theta = pin.neutral(model) + 0.6 * np.sin(w * t)
    dtheta = 0.6 * w * np.cos(w * t)
    u = 2.0 * np.sin(3.0 * t + np.arange(7))
    ours = ndo.Observer(arm, c=50.0, dt=1e-3).run(theta, dtheta, u, dt=dt)
    ref = PinocchioChen(model, 50.0, 1e-3)
    theirs = []
    for k in range(1500):
        ref.h = dt[k]
        theirs.append(ref.step(theta[k], dtheta[k], u[k - 1] if k else np.zeros(7)))
    theirs = np.array(theirs)
    gap = np.abs(ours - theirs).max() / np.abs(theirs).max()
    assert gap <= 1e-12, gap


def test_the_momentum_observer_matches_pinocchio():
    """ndo's one-pass M q̇ and g − Cᵀ q̇ and its update, against the same observer
    written with Pinocchio's crba, computeCoriolisMatrix and computeGeneralizedGravity,
    on the Panda with armature, at nominal and irregular periods."""
    import pinocchio as pin

    from robot_models import PANDA, pinocchio_model, robot_data_file

    path = robot_data_file(PANDA)
    model = pinocchio_model(path, ["panda_finger_joint1", "panda_finger_joint2"])
    arm = ndo.SerialArm.from_urdf(path, tip="panda_hand", armature=[0.1] * 7)
    model.armature = np.full(7, 0.1)
    rng = np.random.default_rng(5)
    n = 1500
    w = np.linspace(1.0, 2.5, 7)
    for c, dt in (
        (5.0, None),
        (50.0, None),
        (2000.0, None),
        (50.0, rng.uniform(0.5, 1.5, n) * 1e-3),
    ):
        periods = np.full(n, 1e-3) if dt is None else dt
        t = np.cumsum(periods)[:, None]
        theta = pin.neutral(model) + 0.6 * np.sin(w * t)
        dtheta = 0.6 * w * np.cos(w * t)
        u = 2.0 * np.sin(3.0 * t + np.arange(7))
        obs = ndo.Observer(arm, c=c, dt=1e-3, observer="momentum")
        ours = obs.run(theta, dtheta, u, dt=dt)
        ref = PinocchioMomentumExact(model, c, 1e-3)
        theirs = np.array(
            [
                ref.step(theta[k], dtheta[k], u[k - 1] if k else np.zeros(7), periods[k])
                for k in range(n)
            ]
        )
        gap = np.abs(ours - theirs).max() / np.abs(theirs).max()
        assert gap <= 1e-12, (c, dt is not None, gap)

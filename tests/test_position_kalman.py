"""The Kalman filter that measures θ as well as θ̇ (observer="kalman" with
position_noise): it matches the same filter written on the whole coupled system with
Pinocchio and SciPy, it is one class with the other observers (run equals step, pickles
continue bit for bit, bad arguments are refused by name), and where θ is clean and θ̇
noisy it beats the θ̇-only filter at its best disturbance rate on every joint."""

import copy
import os
import pickle
import sys

import numpy as np
import pytest

import ndo

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "benches"))
sys.path.insert(0, os.path.dirname(__file__))

from reference_impls import PinocchioPositionKalman
from test_kalman_observer import panda, reference_run, swing

SIGMA_V = np.linspace(0.005, 0.02, 7)
SIGMA_Q = np.linspace(1e-5, 5e-5, 7)
SIGMA_W = np.linspace(30.0, 5.0, 7)


def position_filter(arm, **kw):
    return ndo.Observer(
        arm,
        dt=1e-3,
        observer="kalman",
        velocity_noise=SIGMA_V,
        disturbance_rate=SIGMA_W,
        position_noise=SIGMA_Q,
        **kw,
    )


@pytest.mark.parametrize("disturbance", ["random_walk", "integrated_random_walk"])
@pytest.mark.parametrize("irregular", [False, True])
def test_it_matches_pinocchio_and_scipy_on_the_coupled_system(disturbance, irregular):
    arm, model = panda()
    n = 400
    rng = np.random.default_rng(11)
    periods = rng.uniform(0.3, 1.7, n) * 1e-3 if irregular else np.full(n, 1e-3)
    theta, dtheta, u = swing(model, periods)
    obs = position_filter(arm, disturbance=disturbance)
    ours = obs.run(theta, dtheta, u, dt=periods if irregular else None)
    ref = PinocchioPositionKalman(
        model,
        SIGMA_V,
        SIGMA_Q,
        SIGMA_W,
        1e-3,
        disturbance != "random_walk",
        obs.reference,
    )
    theirs = reference_run(ref, theta, dtheta, u, periods)
    gap = np.abs(ours - theirs).max() / np.abs(theirs).max()
    # Measured: 4e-13 to 1.4e-11.
    assert gap <= 1e-10, gap


def test_it_is_one_class_with_the_others():
    arm, model = panda()
    theta, dtheta, u = swing(model, np.full(300, 1e-3))
    obs = position_filter(arm, disturbance="integrated_random_walk", d0=[0.1] * 7)
    assert obs.observer == "kalman" and obs.method == "exact" and obs.c is None
    assert obs.position_noise == pytest.approx(tuple(SIGMA_Q))
    assert obs.per_configuration is False
    assert "position_noise=(" in repr(obs)
    whole = obs.run(theta, dtheta, u)
    obs.reset()
    loop = [obs.step(theta[0], dtheta[0], np.zeros(7))]
    for k in range(1, 150):
        loop.append(obs.step(theta[k], dtheta[k], u[k - 1]))
    # An irregular period moves the covariance off its steady state; a pickle then
    # carries it, and the copy continues bit for bit.
    loop.append(obs.step_dt(theta[150], dtheta[150], u[149], 1.4e-3))
    restored = pickle.loads(pickle.dumps(obs))
    twin = copy.deepcopy(obs)
    *common, (both, jerk, covariance) = obs.__reduce__()[2]
    assert len(both) == 14 and len(jerk) == 7 and len(covariance) == 16 * 7
    for bad, name in (
        ((both, jerk, covariance[:-1]), "covariance"),
        ((both[:-1], jerk, covariance), "position"),
        ((both, jerk[:-1], covariance), "jerk"),
        (None, "state"),
    ):
        with pytest.raises(ndo.NdoError) as err:
            copy.copy(obs).__setstate__((*common, bad))
        assert err.value.argument == name
    for k in range(151, 300):
        a = obs.step(theta[k], dtheta[k], u[k - 1])
        assert restored.step(theta[k], dtheta[k], u[k - 1]) == a
        assert twin.step(theta[k], dtheta[k], u[k - 1]) == a
        loop.append(a)
    # run over the regular rows equals the loop of steps, bit for bit.
    assert np.array_equal(whole[:150], np.array(loop[:150]))


def test_bad_arguments_are_refused_by_name():
    arm, _ = panda()
    kw = dict(observer="kalman", velocity_noise=0.01, disturbance_rate=1.0)
    cases = [
        (dict(kw, position_noise=-1e-6), "position_noise"),
        (dict(kw, position_noise=[1e-6] * 6), "position_noise"),
        (dict(kw, position_noise=1e-6, per_configuration=True), "per_configuration"),
        (dict(observer="momentum", c=5.0, position_noise=1e-6), "position_noise"),
    ]
    for arguments, name in cases:
        with pytest.raises(ndo.NdoError) as err:
            ndo.Observer(arm, **arguments)
        assert err.value.argument == name, arguments
    obs = ndo.Observer(arm, **kw, position_noise=1e-6)
    obs.step(np.zeros(7), np.zeros(7), np.zeros(7))
    estimate, last, health, carried, own = obs.__reduce__()[2]
    with pytest.raises(ndo.NdoError):
        obs.step([0.0] * 6 + [float("nan")], np.zeros(7), np.zeros(7))
    # Everything but the health record, which counts the rejection.
    after = obs.__reduce__()[2]
    assert (after[0], after[1], after[3], after[4]) == (estimate, last, carried, own)
    assert after[2][1] == health[1] + 1


def test_with_clean_angles_it_beats_the_velocity_only_filter_on_every_joint():
    """The swing of test_kalman_observer with a smooth wave plus a step as d and white
    velocity noise of 0.05 rad/s, θ exact: the filter measuring θ too, told
    σ_q = 1e-6 rad, at the best of five disturbance rates, against the θ̇-only
    filter at the best of five for each joint (measured: 0.012–0.060 N·m against
    0.054–0.162, 2.7–4.6 times lower; both are limited by u, which is the continuous
    inverse dynamics at the samples, held)."""
    import pinocchio as pin

    arm, model = panda()
    n = 4000
    periods = np.full(n, 1e-3)
    t = np.cumsum(periods)[:, None]
    theta, dtheta, _ = swing(model, periods)
    d = 0.8 * np.sin(1.5 * t + np.arange(7)) + 0.5 * (t > 2.0)
    w = np.linspace(1.0, 2.5, 7)
    ddtheta = -0.6 * w**2 * np.sin(w * t)
    data = model.createData()
    tau = np.array([pin.rnea(model, data, theta[k], dtheta[k], ddtheta[k]) for k in range(n)])
    u = tau - d
    noisy = dtheta + 0.05 * np.random.default_rng(3).standard_normal(dtheta.shape)
    skip = 500

    def best(**kw):
        rms = [
            np.sqrt(
                np.mean(
                    (
                        ndo.Observer(
                            arm, observer="kalman", velocity_noise=0.05, disturbance_rate=r, **kw
                        ).run(theta, noisy, u)[skip:]
                        - d[skip:]
                    )
                    ** 2,
                    axis=0,
                )
            )
            for r in (0.3, 1.0, 3.0, 10.0, 30.0)
        ]
        return np.min(rms, axis=0)

    velocity_only = best()
    both = best(position_noise=1e-6)
    assert np.all(both * 2 < velocity_only), (both, velocity_only)

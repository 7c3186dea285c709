"""The disturbance Kalman filter from Python: it matches the same filter written on
the whole coupled system with Pinocchio and SciPy (solve_discrete_are, expm), it is
one class with the other observers (run equals step, pickles continue bit for bit,
bad arguments are refused by name), and it beats the momentum observer's best gain
on a noisy log."""

import copy
import os
import pickle
import sys

import numpy as np
import pytest

import ndo

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "benches"))
from reference_impls import PinocchioKalman


def panda():
    from robot_models import PANDA, pinocchio_model, robot_data_file

    path = robot_data_file(PANDA)
    model = pinocchio_model(path, ["panda_finger_joint1", "panda_finger_joint2"])
    arm = ndo.SerialArm.from_urdf(path, tip="panda_hand", armature=[0.1] * 7)
    model.armature = np.full(7, 0.1)
    return arm, model


def swing(model, periods):
    import pinocchio as pin

    t = np.cumsum(periods)[:, None]
    w = np.linspace(1.0, 2.5, 7)
    theta = pin.neutral(model) + 0.6 * np.sin(w * t)
    dtheta = 0.6 * w * np.cos(w * t)
    u = 2.0 * np.sin(3.0 * t + np.arange(7))
    return theta, dtheta, u


def reference_run(ref, theta, dtheta, u, periods):
    """The reference filter stepped over the log as Observer.run steps ndo's."""
    rows = range(len(theta))
    return np.array(
        [ref.step(theta[k], dtheta[k], u[k - 1] if k else np.zeros(7), periods[k]) for k in rows]
    )


@pytest.mark.parametrize("disturbance", ["random_walk", "integrated_random_walk"])
@pytest.mark.parametrize("irregular", [False, True])
def test_the_filter_matches_pinocchio_and_scipy_on_the_coupled_system(disturbance, irregular):
    arm, model = panda()
    n = 800
    rng = np.random.default_rng(11)
    periods = rng.uniform(0.3, 1.7, n) * 1e-3 if irregular else np.full(n, 1e-3)
    theta, dtheta, u = swing(model, periods)
    sigma_v = np.linspace(0.005, 0.02, 7)
    sigma_w = np.linspace(30.0, 5.0, 7)
    obs = ndo.Observer(
        arm,
        dt=1e-3,
        observer="kalman",
        velocity_noise=sigma_v,
        disturbance_rate=sigma_w,
        disturbance=disturbance,
    )
    ours = obs.run(theta, dtheta, u, dt=periods if irregular else None)
    ref = PinocchioKalman(
        model, sigma_v, sigma_w, 1e-3, disturbance != "random_walk", obs.reference
    )
    theirs = reference_run(ref, theta, dtheta, u, periods)
    gap = np.abs(ours - theirs).max() / np.abs(theirs).max()
    # Measured: 4e-14 to 1.1e-12 (the integrated random walk's h⁵ = 1e-15 next to
    # 1 costs SciPy's Schur-based Riccati solution some digits).
    assert gap <= 1e-10, gap


def test_it_is_one_class_with_the_others():
    arm, model = panda()
    theta, dtheta, u = swing(model, np.full(400, 1e-3))
    kw = dict(observer="kalman", velocity_noise=0.01, disturbance_rate=20.0)
    obs = ndo.Observer(arm, **kw, disturbance="integrated_random_walk", d0=[0.1] * 7)
    assert obs.observer == "kalman" and obs.method == "exact" and obs.c is None
    assert obs.velocity_noise == (0.01,) * 7 and obs.disturbance_rate == (20.0,) * 7
    assert obs.disturbance == "integrated_random_walk"
    # q = 0, moved into the limits: the Panda's elbow (joint 4) cannot straighten.
    assert obs.reference == pytest.approx((0, 0, 0, -0.0698, 0, 0, 0))
    assert obs.max_stable_dt is None
    assert "observer='kalman'" in repr(obs)
    whole = obs.run(theta, dtheta, u)
    obs.reset()
    loop = [obs.step(theta[0], dtheta[0], np.zeros(7))]
    for k in range(1, 200):
        loop.append(obs.step(theta[k], dtheta[k], u[k - 1]))
    # An irregular period moves the covariance off its steady state; a pickle then
    # carries it, and the copy continues bit for bit.
    loop.append(obs.step_dt(theta[200], dtheta[200], u[199], 1.4e-3))
    restored = pickle.loads(pickle.dumps(obs))
    twin = copy.deepcopy(obs)
    *common, (momentum, rate, covariance) = obs.__reduce__()[2]
    assert covariance is not None and len(covariance) == 9 * 7
    for bad, name in (
        ((momentum, rate, covariance[:-1]), "covariance"),
        ((momentum, rate, [float("nan"), *covariance[1:]]), "covariance"),
        ((momentum[:-1], rate, covariance), "momentum"),
        (None, "state"),
    ):
        with pytest.raises(ndo.NdoError) as err:
            copy.copy(obs).__setstate__((*common, bad))
        assert err.value.argument == name
    for k in range(201, 260):
        a = obs.step(theta[k], dtheta[k], u[k - 1])
        assert restored.step(theta[k], dtheta[k], u[k - 1]) == a
        assert twin.step(theta[k], dtheta[k], u[k - 1]) == a
    assert np.array_equal(np.array(loop[:200]), whole[:200])


def test_bad_arguments_are_refused_by_name():
    arm, _ = panda()
    kw = dict(observer="kalman", velocity_noise=0.01, disturbance_rate=20.0)
    for extra, name in (
        (dict(c=50.0), "c"),
        (dict(method="zoh"), "method"),
        (dict(gain=np.eye(7)), "gain"),
        (dict(disturbance="brownian"), "disturbance"),
        (dict(velocity_noise=[0.01] * 6), "velocity_noise"),
        (dict(velocity_noise=-1.0), "velocity_noise"),
        (dict(disturbance_rate=float("nan")), "disturbance_rate"),
        (dict(reference=[0.0] * 6), "reference"),
    ):
        with pytest.raises(ndo.NdoError) as err:
            ndo.Observer(arm, **{**kw, **extra})
        assert err.value.argument == name, (extra, err.value)
    with pytest.raises(ndo.NdoError) as err:
        ndo.Observer(arm, observer="kalman", disturbance_rate=20.0)
    assert err.value.argument == "velocity_noise"
    with pytest.raises(ndo.NdoError) as err:
        ndo.Observer(arm, c=50.0, velocity_noise=0.01)
    assert err.value.argument == "velocity_noise"
    obs = ndo.Observer(arm, **kw)
    obs.step([0.1] * 7, [0.0] * 7, [0.0] * 7)
    before = copy.deepcopy(obs)
    with pytest.raises(ndo.InputError) as err:
        obs.step([0.1] * 7, [float("nan")] + [0.0] * 6, [0.0] * 7)
    assert err.value.argument == "dtheta"
    assert obs.health.rejected == 1
    good = ([0.11] * 7, [0.2] * 7, [1.0] * 7)
    assert obs.step(*good) == before.step(*good)
    with pytest.raises(ndo.NdoError):
        _ = obs.gain


def test_it_beats_the_momentum_observers_best_gain_on_a_noisy_log():
    """On the swing with white velocity noise of 0.01 rad/s and a disturbance that
    is a smooth wave plus a step, the filter told that noise, at the best of five
    disturbance rates, has a lower RMS error on every joint than the momentum
    observer at the best of eight rates for that joint (measured: 0.035–0.095
    N·m against 0.055–0.22)."""
    arm, model = panda()
    n = 4000
    periods = np.full(n, 1e-3)
    t = np.cumsum(periods)[:, None]
    theta, dtheta, _ = swing(model, periods)
    d = 0.8 * np.sin(1.5 * t + np.arange(7)) + 0.5 * (t > 2.0)
    # The torque that gives this motion with d acting: τ = M q̈ + C q̇ + g − d.
    import pinocchio as pin

    w = np.linspace(1.0, 2.5, 7)
    ddtheta = -0.6 * w**2 * np.sin(w * t)
    tau_mid = np.array(
        [pin.rnea(model, model.createData(), theta[k], dtheta[k], ddtheta[k]) for k in range(n)]
    )
    u = tau_mid - d
    rng = np.random.default_rng(3)
    noisy = dtheta + 0.01 * rng.standard_normal(dtheta.shape)
    skip = 500

    def rms(estimate):
        return np.sqrt(np.mean((estimate[skip:] - d[skip:]) ** 2, axis=0))

    best_momentum = np.min(
        [
            rms(ndo.Observer(arm, c=c, observer="momentum").run(theta, noisy, u))
            for c in (1, 2, 5, 10, 20, 50, 100, 200)
        ],
        axis=0,
    )
    kalman = np.min(
        [
            rms(
                ndo.Observer(
                    arm, observer="kalman", velocity_noise=0.01, disturbance_rate=rate
                ).run(theta, noisy, u)
            )
            for rate in (0.1, 0.3, 1.0, 3.0, 10.0)
        ],
        axis=0,
    )
    assert np.all(kalman < best_momentum), (kalman, best_momentum)


@pytest.mark.parametrize("disturbance", ["random_walk", "integrated_random_walk"])
@pytest.mark.parametrize("irregular", [False, True])
def test_the_filter_per_configuration_matches_the_time_varying_one_on_pinocchio(
    disturbance, irregular
):
    """per_configuration=True against the same time-varying filter on the whole system,
    M(q_k) R M(q_k) at every sample, started from SciPy's steady state at the reference."""
    arm, model = panda()
    n = 800
    rng = np.random.default_rng(12)
    periods = rng.uniform(0.3, 1.7, n) * 1e-3 if irregular else np.full(n, 1e-3)
    theta, dtheta, u = swing(model, periods)
    sigma_v, sigma_w = np.linspace(0.005, 0.02, 7), np.linspace(3.0, 0.5, 7)
    integrated = disturbance == "integrated_random_walk"
    obs = ndo.Observer(
        arm,
        dt=1e-3,
        observer="kalman",
        velocity_noise=sigma_v,
        disturbance_rate=sigma_w,
        disturbance=disturbance,
        per_configuration=True,
    )
    assert obs.per_configuration is True and "per_configuration=True" in repr(obs)
    assert obs.disturbance == disturbance
    ours = obs.run(theta, dtheta, u, dt=periods if irregular else None)
    ref = PinocchioKalman(
        model, sigma_v, sigma_w, 1e-3, integrated, obs.reference, per_configuration=True
    )
    theirs = reference_run(ref, theta, dtheta, u, periods)
    gap = np.abs(ours - theirs).max() / np.abs(theirs).max()
    assert gap <= 1e-10, gap
    # It pickles and copies with its covariance (and, for the integrated random
    # walk, its rate) and continues bit for bit.
    restored = pickle.loads(pickle.dumps(obs))
    twin = copy.deepcopy(obs)
    for k in range(5):
        a = obs.step_dt(theta[k], dtheta[k], u[k], periods[k])
        assert restored.step_dt(theta[k], dtheta[k], u[k], periods[k]) == a
        assert twin.step_dt(theta[k], dtheta[k], u[k], periods[k]) == a
    *common, (momentum, rate, covariance) = obs.__reduce__()[2]
    blocks = 6 if integrated else 3
    assert len(rate) == (7 if integrated else 0) and len(covariance) == blocks * 49
    bad_states = [
        ((momentum, rate, covariance[:-1]), "covariance"),
        ((momentum, rate, [float("nan"), *covariance[1:]]), "covariance"),
        ((momentum[:-1], rate, covariance), "momentum"),
        ((momentum, rate, None), "covariance"),
    ]
    if integrated:
        bad_states += [
            ((momentum, rate[:-1], covariance), "rate"),
            ((momentum, [float("inf"), *rate[1:]], covariance), "rate"),
        ]
    for bad, name in bad_states:
        target = copy.copy(obs)
        before = copy.deepcopy(target)
        with pytest.raises(ndo.NdoError) as err:
            target.__setstate__((*common, bad))
        assert err.value.argument == name, (bad, err.value)
        # A refused state leaves the observer as it was.
        assert target.step(theta[5], dtheta[5], u[5]) == before.step(theta[5], dtheta[5], u[5])


def test_per_configuration_is_refused_where_it_does_not_apply():
    arm, _ = panda()
    with pytest.raises(ndo.NdoError) as err:
        ndo.Observer(arm, c=5.0, observer="momentum", per_configuration=True)
    assert err.value.argument == "per_configuration"

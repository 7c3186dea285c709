"""The NDO against an independent plant: MuJoCo's two-link arm with its own friction.

MuJoCo integrates the arm (see tests/mujoco_arm.py) with joint damping, frictionloss (its
soft-constraint dry friction) and armature, under computed-torque control at 1 kHz with the
input held and MuJoCo stepping at 0.1 ms. The observer sees only the logged θ, θ̇ and u and
ndo's model of the arm; the truth is MuJoCo's qfrc_passive + qfrc_constraint + qfrc_applied.

The true disturbance at sample k is its left limit d(t_k⁻): mj_forward at the state of t_k
with the input u_{k−1} that acted over the period just ended (and that period's load). That is
what d̂_k = step(θ_k, θ̇_k, u_{k−1}) estimates: with u_k the frictionloss force would already
react to an input the observer has not seen yet (in stiction the constraint force balances the
applied torque). The period mean of the force that acted, Run.d_mean, lags d(t_k⁻) by half a
sample and gives nearly the same numbers (slightly smaller errors); the conclusions are checked
against it too.

Error measure: for each link, RMS(d − d̂) / RMS(d) over t ≥ 0.5 s (after the start-up
transient), with c = 50 (the paper's simulation gain), dt = 1 ms. Measured (MuJoCo 4.0.1,
its Euler integrator with explicit damping, 3 s runs; RMS(d) ≈ 0.059, 0.024 N·m without the
load, 0.26, 0.17 N·m with it):

    case                                  foh               zoh
    (a) friction, g = 0 (default arm)     0.0423  0.0199    5.47  25.6
    (a) friction, g = 9.81                0.0422  0.0203    5.48  25.6
    (b) friction + load step at 1.1 s     0.0188  0.0050    1.24  3.66

Relative to d_mean instead of d: foh 0.0409, 0.0194 for (a), g = 0, and 0.0187, 0.0049 for (b).
In absolute terms foh's RMS error is 2.5 and 0.5 mN·m in (a), 4.9 and 0.9 mN·m in (b).

Almost all of foh's error (> 90 %) is in the 30 ms after each reference step, where Coulomb
friction jumps by up to 2z as a joint starts to move and the estimate follows with the
observer's own time constants (1/λ(L), ≈ 0.25 ms to ≈ 3 ms for this arm at c = 50). It is the
continuous-time observer's lag, not the discretization: sampled at 10 kHz the foh error is
about the same (0.048, 0.025), and rk4 (stable there) gives the same error to 1e-5. zoh's
bias (h/2) Y θ̈, 0.025 N·m per rad/s², reaches 2.0 and 3.2 N·m at the reference steps
(θ̈ up to 100 rad/s²), 40 to 180 times the Coulomb friction.
"""

import mujoco
import numpy as np
import pytest

import mujoco_arm as ma
import ndo

C = 50.0  # the paper's gain
DT = 1e-3
T_SETTLE = 0.5  # s; the error is measured from here on
DURATION = 3.0

# The paper's friction values, (31)-(32), as MuJoCo joint damping and frictionloss.
DAMPING = (0.00676, 0.0088)  # N·m·s/rad
FRICTIONLOSS = (0.0541, 0.0176)  # N·m
# A load step on both joints (a contact, a payload); at 1.1 s both joints are moving and keep
# the sign of their velocity across the windows below, so Coulomb friction does not flip there.
LOAD = ma.Load((0.3, -0.2), start=1.1)

# Bounds on RMS(d − d̂)/RMS(d) per link for foh, about twice what is measured (see above). zoh
# exceeds them by two orders of magnitude, so they separate a right discretization from a
# wrong one with a wide gap on both sides.
BOUND_FRICTION = np.array([0.08, 0.04])
BOUND_LOAD = np.array([0.04, 0.012])

CASES = {
    "friction": (ma.Links(), None, BOUND_FRICTION),
    "friction-gravity": (ma.Links(g=9.81), None, BOUND_FRICTION),
    "friction-load": (ma.Links(), LOAD, BOUND_LOAD),
}


@pytest.fixture(scope="module")
def runs() -> dict[str, ma.Run]:
    return {
        name: ma.run_closed_loop(
            links,
            damping=DAMPING,
            frictionloss=FRICTIONLOSS,
            duration=DURATION,
            dt=DT,
            substeps=10,
            load=load,
        )
        for name, (links, load, _) in CASES.items()
    }


def estimate(run: ma.Run, links: ma.Links, method: str) -> np.ndarray:
    """d̂ from the log only, on ndo's model of the same links."""
    return ndo.Observer(links.ndo_arm(), C, DT, method).run(run.theta, run.dtheta, run.u)


def relative_rms_error(run: ma.Run, d_hat: np.ndarray, truth: str = "d") -> np.ndarray:
    d = getattr(run, truth)
    after = run.t >= T_SETTLE
    err = d[after] - d_hat[after]
    return np.sqrt(np.mean(err**2, axis=0)) / np.sqrt(np.mean(d[after] ** 2, axis=0))


@pytest.mark.parametrize("g", [0.0, 9.81])
def test_mjcf_is_ndo_model_and_d_is_complete(g):
    """Apples to apples: MuJoCo's mass matrix (armature included) and bias forces are ndo's J
    and G for the same links, and with d = qfrc_passive + qfrc_constraint + qfrc_applied,
    MuJoCo's own accelerations satisfy J θ̈ + G = T + d, so d misses no force."""
    links = ma.Links(g=g)
    rng = np.random.default_rng(7)
    configurations = np.column_stack(
        [rng.uniform(-np.pi, np.pi, (40, 2)), rng.uniform(-5.0, 5.0, (40, 2))]
    )
    assert ma.model_mismatch(links, links.ndo_arm(), configurations) < 1e-10

    model, data = ma.build(links, damping=DAMPING, frictionloss=FRICTIONLOSS)
    full = np.zeros((2, 2))
    for row in configurations:
        data.qpos[:], data.qvel[:] = row[:2], row[2:] * rng.integers(0, 2)
        data.ctrl[:] = rng.uniform(-1.0, 1.0, 2)
        data.qfrc_applied[:] = rng.uniform(-0.5, 0.5, 2)
        mujoco.mj_forward(model, data)
        mujoco.mj_fullM(model, data, full)
        np.testing.assert_array_equal(data.qfrc_actuator, data.ctrl)  # gear 1: T = ctrl
        d = data.qfrc_passive + data.qfrc_constraint + data.qfrc_applied
        residual = full @ data.qacc + data.qfrc_bias - data.ctrl - d
        assert np.abs(residual).max() < 1e-12


def test_true_disturbance_has_ndo_sign(runs):
    """d acts on the arm: away from rest MuJoCo's friction is −(z sign θ̇ + b θ̇), negative
    for θ̇ > 0 (saturated frictionloss plus damping)."""
    run = runs["friction"]
    for j in range(2):
        moving = np.abs(run.dtheta[:, j]) > 0.05
        assert moving.sum() > 1000
        expected = -(
            FRICTIONLOSS[j] * np.sign(run.dtheta[moving, j]) + DAMPING[j] * run.dtheta[moving, j]
        )
        np.testing.assert_allclose(run.d[moving, j], expected, rtol=0.0, atol=1e-12)


@pytest.mark.parametrize("case", list(CASES))
def test_foh_tracks_mujoco_disturbance(runs, case):
    links, _, bound = CASES[case]
    run = runs[case]
    d_hat = estimate(run, links, "foh")
    assert np.all(relative_rms_error(run, d_hat) < bound)
    # The same conclusion against the period-mean definition of the truth.
    assert np.all(relative_rms_error(run, d_hat, truth="d_mean") < bound)


@pytest.mark.parametrize("case", list(CASES))
def test_zoh_fails_the_same_bound(runs, case):
    """The bound means something: the biased discretization at the same c and dt fails it, on
    each link, by far."""
    links, _, bound = CASES[case]
    run = runs[case]
    err = relative_rms_error(run, estimate(run, links, "zoh"))
    assert np.all(err > 10.0 * bound)


@pytest.mark.parametrize("method", ["euler", "rk4"])
def test_explicit_methods_are_refused_at_these_settings(method):
    with pytest.raises(ndo.UnstableMethodError):
        ndo.Observer(ma.Links().ndo_arm(), C, DT, method)


def test_estimate_reacts_to_the_load_step(runs):
    """The mean of d̂ over 50 ms after the step (from 10 ms on, past the observer's transient)
    minus its mean over the 50 ms before equals the load torque within a few percent, and equals
    the change of the true d more closely still (the remainder is the viscous friction change
    b Δθ̇, which is real)."""
    run = runs["friction-load"]
    d_hat = estimate(run, ma.Links(), "foh")
    load = np.array(LOAD.torque)
    k = int(np.flatnonzero(np.any(run.load != 0.0, axis=1))[0])  # first sample under load
    assert run.t[k] == pytest.approx(LOAD.start + DT)
    before = slice(k - 51, k - 1)  # t in [start − 50 ms, start)
    after = slice(k + 9, k + 59)  # t in [start + 10 ms, start + 60 ms)
    # The premise: no velocity reversal in these windows, so Coulomb friction is constant.
    window = run.dtheta[before.start : after.stop]
    assert np.all(np.abs(np.diff(np.sign(window), axis=0)) == 0)

    step_hat = d_hat[after].mean(axis=0) - d_hat[before].mean(axis=0)
    step_true = run.d[after].mean(axis=0) - run.d[before].mean(axis=0)
    # Measured: (Δd̂ − load)/|load| = (−0.5 %, +1.7 %); (Δd̂ − Δd)/|load| below 0.2 %.
    assert np.all(np.abs(step_hat - load) < 0.04 * np.abs(load))
    assert np.all(np.abs(step_hat - step_true) < 0.01 * np.abs(load))
    # Before the step the estimate is the friction alone, as it should be.
    assert np.all(np.abs(d_hat[before].mean(axis=0) - run.d[before].mean(axis=0)) < 0.005)

"""Arbitrary floats and shapes never crash the interpreter: every public
entry point either works or raises one of the documented exceptions, and an
observer that raised is unchanged."""

import math

import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import ndo

floats = st.floats(allow_nan=True, allow_infinity=True, allow_subnormal=True)
# Anything a caller might pass where a pair is expected.
pairs = st.one_of(
    st.tuples(floats, floats),
    st.lists(floats, max_size=4),
    hnp.arrays(np.float64, st.integers(0, 4), elements=floats),
    hnp.arrays(np.float32, 2, elements=st.floats(width=32)),
    st.just("ab"),
    st.none(),
    st.integers(),
    st.tuples(st.just("x"), floats),
)
DOCUMENTED = (ndo.NdoError, TypeError)


def _finite_pair(p) -> bool:
    try:
        a = np.asarray(p, dtype=float)
    except (TypeError, ValueError):
        return False
    return a.shape == (2,) and bool(np.all(np.isfinite(a)))


@given(theta=pairs, dtheta=pairs, u=pairs)
def test_step_with_arbitrary_input(theta, dtheta, u):
    obs = ndo.Observer(ndo.TwoLinkArm.default(), 50.0, 1e-3)
    obs.step((0.1, 0.2), (0.3, 0.4), (0.0, 0.0))
    before = obs.estimate.copy()
    try:
        d = obs.step(theta, dtheta, u)
    except DOCUMENTED as err:
        assert isinstance(err, ndo.InputError), repr(err)
        assert np.array_equal(obs.estimate, before)
    else:
        assert all(_finite_pair(p) for p in (theta, dtheta, u))
        assert all(math.isfinite(v) for v in d)


@given(
    rows=st.integers(0, 5),
    cols=st.integers(0, 3),
    data=st.data(),
)
def test_run_with_arbitrary_arrays(rows, cols, data):
    obs = ndo.Observer(ndo.TwoLinkArm.default(), 50.0, 1e-3)
    shapes = [
        data.draw(st.sampled_from([(rows, cols), (rows, 2), (rows,), (rows, 2, 1)]))
        for _ in range(3)
    ]
    arrays = [data.draw(hnp.arrays(np.float64, s, elements=floats)) for s in shapes]
    try:
        out = obs.run(*arrays)
    except DOCUMENTED as err:
        assert isinstance(err, ndo.InputError), repr(err)
        assert np.array_equal(obs.estimate, np.zeros(2))
    else:
        assert out.shape == (rows, 2)
        assert np.all(np.isfinite(out))


@given(j=st.tuples(floats, floats, floats, floats), g=st.tuples(floats, floats))
def test_arm_constructor_with_arbitrary_floats(j, g):
    try:
        arm = ndo.TwoLinkArm(*j, *g)
    except ndo.ParameterError as err:
        assert "=" in str(err) or "not positive definite" in str(err)
    else:
        assert np.all(np.linalg.eigvalsh(arm.inertia((0.0, 0.0))) > 0)
        assert np.all(np.linalg.eigvalsh(arm.inertia((0.0, math.pi))) > 0)


@given(c=floats, dt=floats, method=st.sampled_from(["foh", "zoh", "rk4", "euler", "bad", ""]))
def test_observer_constructor_with_arbitrary_floats(c, dt, method):
    try:
        obs = ndo.Observer(ndo.TwoLinkArm.default(), c, dt, method=method)
    except ndo.ParameterError:
        pass
    except ndo.InputError as err:  # a bad dt is a bad sample time
        assert "h =" in str(err)
    else:
        assert c > 0 and math.isfinite(c) and dt > 0 and math.isfinite(dt)
        assert obs.method == method


@given(arm_args=st.tuples(floats, floats, floats), th=pairs, w=pairs, e=pairs, c=floats)
def test_functions_with_arbitrary_input(arm_args, th, w, e, c):
    arm = ndo.TwoLinkArm.default()
    for call in (
        lambda: ndo.lyapunov(arm, th, e),
        lambda: ndo.lyapunov_rate(arm, c, th, w, e),
        lambda: ndo.design_gain(arm, *arm_args[:2]),
        lambda: arm.inertia(th),
        lambda: arm.bias(th, w),
        lambda: arm.forward_dynamics(th, w, e),
        lambda: ndo.RevisedFriction.paper()(w, th),
        lambda: ndo.Observer(arm, 1.0, 1e-3).certificate(arm_args[0]),
    ):
        try:
            call()
        except DOCUMENTED:
            pass


@given(duration=floats, plant_dt=floats, noise=pairs)
def test_simulate_with_arbitrary_parameters(duration, plant_dt, noise):
    try:
        sim = ndo.simulate(
            duration=min(abs(duration), 0.05) if math.isfinite(duration) else duration,
            plant_dt=plant_dt,
            velocity_noise=noise,
        )
    except DOCUMENTED:
        pass
    else:
        assert np.all(np.isfinite(sim.d_hat))

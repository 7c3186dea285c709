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


@given(
    links=st.tuples(*[floats] * 10),
    th=pairs,
    w=pairs,
)
def test_arm_from_links_and_methods_with_arbitrary_input(links, th, w):
    names = ("m1", "m2", "l1", "lc1", "lc2", "i1", "i2", "a1", "a2", "g")
    try:
        arm = ndo.TwoLinkArm.from_links(**dict(zip(names, links, strict=True)))
    except ndo.ParameterError:
        arm = ndo.TwoLinkArm.default()
    for call in (lambda: arm.inertia_bar(th), lambda: arm.coriolis(th, w), lambda: arm.bias(th, w)):
        try:
            out = call()
        except DOCUMENTED:
            continue
        assert np.all(np.isfinite(out)) or not (_finite_pair(th) and _finite_pair(w))


@given(z=pairs, k=pairs, ell=floats, w=pairs, held=pairs)
def test_friction_constructors_and_calls_with_arbitrary_input(z, k, ell, w, held):
    for make in (lambda: ndo.CoulombViscous(z, k), lambda: ndo.RevisedFriction(z, k, ell)):
        try:
            f = make()
        except DOCUMENTED:
            continue
        try:
            d = f(w) if isinstance(f, ndo.CoulombViscous) else f(w, held)
        except DOCUMENTED:
            continue
        assert np.all(np.isfinite(d))


@given(a=floats, p=floats, o=floats, ph=floats, torque=pairs, start=floats, end=floats)
def test_reference_and_load_constructors_with_arbitrary_input(a, p, o, ph, torque, start, end):
    for make in (
        lambda: ndo.Square(a, p, o),
        lambda: ndo.Sine(a, p, o, ph),
        lambda: ndo.LoadStep(torque, start=start, end=end),
    ):
        try:
            make()
        except DOCUMENTED:
            pass


@given(
    theta=pairs,
    dt=floats,
    d0=pairs,
    limits=st.tuples(pairs, pairs, floats, floats, pairs),
    policy=st.sampled_from(["raise", "hold", "other"]),
    e0=floats,
    t=floats,
)
def test_observer_options_and_remaining_methods_with_arbitrary_input(
    theta, dt, d0, limits, policy, e0, t
):
    arm = ndo.TwoLinkArm.default()
    dtheta_max, u_max, ratio, w2, sat = limits
    try:
        obs = ndo.Observer(
            arm,
            50.0,
            1e-3,
            dtheta_max=dtheta_max,
            u_max=u_max,
            dt_ratio_max=ratio,
            certified_dtheta2_max=w2,
            saturation=sat,
            on_fault=policy,
        )
    except DOCUMENTED:
        obs = ndo.Observer(arm, 50.0, 1e-3, on_fault="hold")
    obs.step((0.0, 0.0), (0.0, 0.0), (0.0, 0.0))
    before = obs.estimate.copy()
    try:
        d = obs.step_dt(theta, (0.1, 0.1), (0.0, 0.0), dt)
    except DOCUMENTED as err:
        assert isinstance(err, ndo.InputError), repr(err)
        assert np.array_equal(obs.estimate, before)
    else:
        assert all(math.isfinite(v) for v in d)
    current = obs.estimate.copy()
    try:
        obs.reset(d0)
    except DOCUMENTED:
        assert np.array_equal(obs.estimate, current)  # a refused reset changes nothing
    cert = obs.certificate(1.0)
    bound = cert.error_bound(e0, t)
    assert isinstance(bound, float)
    h = obs.health
    assert h.accepted + h.rejected >= 1

"""The binding under inputs real users and attackers give it: values that
would be silently coerced, results too large for memory, observers shared
between threads, exceptions raised inside conversions, tampered pickles and
logs processed in pieces."""

import math
import pickle
import threading

import numpy as np
import pytest

import ndo

ARM = ndo.TwoLinkArm.default()


def observer(**kw):
    return ndo.Observer(ARM, 50.0, 1e-3, **kw)


def motion(n, seed=0):
    rng = np.random.default_rng(seed)
    t = np.arange(n) * 1e-3
    theta = np.column_stack([np.sin(3 * t), 0.5 * np.cos(2 * t)])
    dtheta = np.column_stack([3 * np.cos(3 * t), -np.sin(2 * t)]) + 1e-3 * rng.standard_normal(
        (n, 2)
    )
    u = np.column_stack([0.2 * np.sin(5 * t), np.full(n, -0.1)])
    return theta, dtheta, u


# ---- values that must not be silently coerced -------------------------------------


class Masked:
    @staticmethod
    def pair():
        return np.ma.array([0.1, 0.2], mask=[False, True])


REFUSED_PAIRS = {
    "complex tuple": (1 + 2j, 0.0),
    "numpy complex": (np.complex128(1 + 2j), 0.0),
    "complex array": np.array([1 + 0j, 2 + 0j]),
    "str": "ab",
    "str tuple": ("0.1", 0.2),
    "bytes tuple": (b"0.1", 0.2),
    "numpy str": (np.str_("0.1"), 0.2),
    "masked": Masked.pair(),
    "str array": np.array(["0.1", "0.2"]),
}


@pytest.mark.parametrize("case", sorted(REFUSED_PAIRS))
def test_step_refuses_what_would_be_coerced_and_names_the_argument(case):
    obs = observer()
    obs.step((0.1, 0.2), (0.3, 0.4), (0.0, 0.0))
    before = obs.estimate.copy()
    with pytest.raises(ndo.InputError) as err:
        obs.step((0.1, 0.2), REFUSED_PAIRS[case], (0.0, 0.0))
    assert err.value.argument == "dtheta"
    assert "dtheta" in str(err.value)
    assert np.array_equal(obs.estimate, before)


REFUSED_ARRAYS = {
    "complex": np.zeros((4, 2), complex),
    "bytes": np.zeros((4, 2), "S4"),
    "str": np.full((4, 2), "1.0"),
    "bool": np.zeros((4, 2), bool),
    "object": np.array([[1.0, None]] * 4, dtype=object),
    "masked": np.ma.array(np.zeros((4, 2)), mask=np.eye(4, 2, dtype=bool)),
    "datetime": np.zeros((4, 2), "datetime64[s]"),
}


@pytest.mark.parametrize("case", sorted(REFUSED_ARRAYS))
def test_run_refuses_what_would_be_coerced(case):
    obs = observer()
    z = np.zeros((4, 2))
    with pytest.raises(ndo.InputError) as err:
        obs.run(z, REFUSED_ARRAYS[case], z)
    assert err.value.argument == "dtheta"
    assert obs.health.accepted == 0


def test_run_accepts_what_theta_accepts_for_every_argument_dt_included():
    theta, dtheta, u = motion(50)
    dt = 1e-3 * (1 + 0.1 * np.sin(np.arange(50)))
    reference = observer().run(theta, dtheta, u, dt=dt)
    variants = {
        "lists": lambda a: a.tolist(),
        "float32": lambda a: a.astype(np.float32).astype(np.float64),
        "big-endian": lambda a: a.astype(">f8"),
        "strided": lambda a: np.repeat(a, 2, axis=0)[::2],
    }
    for name, convert in variants.items():
        if name == "float32":
            # float32 values, converted exactly: compare with the same values in f64.
            t32 = [a.astype(np.float32) for a in (theta, dtheta, u)]
            expect = observer().run(*[a.astype(np.float64) for a in t32], dt=dt.astype(np.float32))
            got = observer().run(*t32, dt=dt.astype(np.float32))
        else:
            expect = reference
            got = observer().run(convert(theta), convert(dtheta), convert(u), dt=convert(dt))
        assert np.array_equal(got, expect), name


# ---- logs in pieces -----------------------------------------------------------------


def test_a_log_run_in_pieces_equals_the_log_run_whole_without_passing_u0():
    theta, dtheta, u = motion(300)
    t = np.cumsum(1e-3 * (1 + 0.2 * np.sin(0.37 * np.arange(300))))
    t[150:] += 0.05  # a pause
    dt = np.diff(t, prepend=t[0])
    whole = observer().run(theta, dtheta, u, dt=dt)
    for size in (1, 7, 150, 151):
        obs = observer()
        parts = [
            obs.run(theta[k : k + size], dtheta[k : k + size], u[k : k + size], dt=dt[k : k + size])
            for k in range(0, 300, size)
        ]
        assert np.array_equal(np.concatenate(parts), whole), size


def test_run_after_step_needs_u0_and_names_it():
    obs = observer()
    obs.step((0.1, 0.2), (0.3, 0.4), (0.0, 0.0))
    with pytest.raises(ndo.InputError) as err:
        obs.run(np.zeros((3, 2)), np.zeros((3, 2)), np.zeros((3, 2)))
    assert err.value.argument == "u0" and err.value.row == 0
    assert obs.run(np.zeros((3, 2)), np.zeros((3, 2)), np.zeros((3, 2)), u0=(0, 0)).shape == (3, 2)


# ---- memory -------------------------------------------------------------------------


def test_a_result_too_large_for_memory_raises_memory_error():
    # A broadcast view costs no memory, but the result would need 16 TB.
    huge = np.broadcast_to(np.zeros(2), (10**12, 2))
    obs = observer()
    with pytest.raises(MemoryError):
        obs.run(huge, huge, huge)
    assert obs.health.accepted == 0
    filt = ndo.VelocityFilter("lowpass", 10.0, 1e-3)
    with pytest.raises(MemoryError):
        filt.run(huge)


def test_simulate_refuses_a_record_too_long_to_keep():
    with pytest.raises(ndo.ParameterError, match="can be recorded") as err:
        ndo.simulate(duration=1e5)
    assert err.value.argument == "duration"


# ---- threads ------------------------------------------------------------------------


def test_an_observer_used_by_another_thread_raises_and_is_unchanged():
    theta, dtheta, u = (np.tile(a, (20, 1)) for a in motion(100_000))
    expected = observer().run(theta, dtheta, u)[-1]
    for _ in range(20):
        obs = observer()
        result: dict[str, np.ndarray] = {}

        def work(o=obs, out=result):
            out["d"] = o.run(theta, dtheta, u)

        worker = threading.Thread(target=work)
        worker.start()
        refused = False
        while worker.is_alive():
            try:
                obs.step((0.0, 0.0), (0.0, 0.0), (0.0, 0.0))
            except ndo.ConcurrentUseError as err:
                refused = True
                assert "another" in str(err)
                break
            else:
                break  # the run had not started or had finished: try again
        worker.join()
        if refused:
            # The refused call changed nothing: the run's result is intact.
            assert np.array_equal(result["d"][-1], expected)
            assert np.array_equal(obs.estimate, expected)
            return
    pytest.fail("never caught the observer while it ran")


# ---- exceptions raised inside conversions --------------------------------------------


class Raises:
    def __init__(self, exc):
        self.exc = exc

    def __float__(self):
        raise self.exc


class Custom(Exception):
    pass


@pytest.mark.parametrize("exc", [KeyboardInterrupt, Custom("boom"), ZeroDivisionError])
def test_an_exception_from_a_values_float_propagates_unchanged(exc):
    obs = observer()
    obs.step((0.1, 0.2), (0.3, 0.4), (0.0, 0.0))
    before = obs.estimate.copy()
    expected = exc if isinstance(exc, type) else type(exc)
    for args in (
        ((Raises(exc), 0.2), (0.3, 0.4), (0, 0)),
        ([0.1, 0.2], [0.3, Raises(exc)], [0, 0]),
    ):
        with pytest.raises(expected):
            obs.step(*args)
    assert np.array_equal(obs.estimate, before)


# ---- pickles --------------------------------------------------------------------------


def _state(obs):
    return obs.__reduce__()[2]


def test_setstate_validates_everything_it_restores():
    obs = observer()
    obs.run(*motion(10))
    good = _state(obs)
    estimate, last, health, u, filter = good
    assert filter is None  # only the Kalman filter has a state of its own
    bad = {
        "nan estimate": ((math.nan, 0.0), last, health, u, None),
        "huge estimate": ((1e300, 0.0), last, health, u, None),
        "inf theta": (estimate, ((math.inf, 0.0), last[1]), health, u, None),
        "overflowing G": (estimate, ((0.1, 0.5), (1e200, 0.0)), health, u, None),
        "nan input": (estimate, last, health, (math.nan, 0.0), None),
        "held > rejected": (estimate, last, (10, 0, 1, 0, 0, 1.0), u, None),
        "uncertified > accepted": (estimate, last, (1, 0, 0, 2, 0, 1.0), u, None),
        "negative lambda h": (estimate, last, (10, 0, 0, 0, 0, -1.0), u, None),
        "nan lambda h": (estimate, last, (10, 0, 0, 0, 0, math.nan), u, None),
        "a Kalman filter's state": (estimate, last, health, u, ([0.0] * 2, [0.0] * 2, None)),
    }
    for name, state in bad.items():
        target = observer()
        before = _state(target)
        with pytest.raises((ndo.NdoError, TypeError)):
            target.__setstate__(state)
        assert _state(target) == before, name
    restored = pickle.loads(pickle.dumps(obs))
    assert _state(restored) == good
    # A pickle from before the Kalman filter (four parts) still loads.
    legacy = observer()
    legacy.__setstate__(good[:4])
    assert _state(legacy) == good


def test_health_counters_saturate():
    obs = observer(on_fault="hold")
    obs.step((0.1, 0.2), (0.3, 0.4), (0.0, 0.0))
    estimate, last, _, u, _ = _state(obs)
    top = 2**64 - 1
    obs.__setstate__((estimate, last, (top - 1, top - 1, top - 1, 0, 0, 1.0), u, None))
    for _ in range(3):
        obs.step((0.1, 0.2), (0.3, 0.4), (0.0, 0.0))
        obs.step((math.nan, 0.2), (0.3, 0.4), (0.0, 0.0))
    h = obs.health
    assert (h.accepted, h.rejected, h.held) == (top, top, top)


# ---- what the user reads ----------------------------------------------------------------


def test_health_repr_shows_python_values():
    obs = observer(on_fault="hold")
    obs.step((0.1, 0.2), (0.3, 0.4), (0.0, 0.0))
    assert repr(obs.health).endswith("last_fault=None)")
    obs.step((math.nan, 0.2), (0.3, 0.4), (0.0, 0.0))
    text = repr(obs.health)
    assert "last_fault='theta[0] = NaN is not finite')" in text, text
    assert "Some(" not in text


def test_errors_carry_their_fields_as_attributes():
    obs = observer(u_max=(1.0, 2.0))
    obs.step((0.1, 0.2), (0.3, 0.4), (0.0, 0.0))
    with pytest.raises(ndo.InputError) as err:
        obs.step((0.1, 0.2), (0.3, 0.4), (0.0, 3.0))
    e = err.value
    assert (e.argument, e.joint, e.value, e.limit, e.row) == ("u", 1, 3.0, 2.0, None)
    with pytest.raises(ndo.UnstableMethodError) as err:
        ndo.Observer(ARM, 50.0, 1e-3, "euler")
    assert err.value.argument == "method" and 0 < err.value.limit < 1e-3
    with pytest.raises(ndo.ParameterError) as err:
        ndo.Observer(ARM, -1.0, 1e-3)
    assert (err.value.argument, err.value.value) == ("c", -1.0)
    with pytest.raises(ndo.InputError) as err:
        ndo.Observer(ARM, 50.0, 1e-320)
    assert err.value.argument == "dt"


def test_messages_write_numbers_as_people_do():
    with pytest.raises(ndo.ParameterError) as err:
        ndo.Observer(ARM, 0.0, 1e-3)
    assert str(err.value).startswith("c = 0 is invalid"), str(err.value)
    with pytest.raises(ndo.ParameterError) as err:
        ndo.CoulombViscous((0.1, -0.5), (0.0, 0.0))
    assert "z[1] = -0.5 is invalid" in str(err.value)
    assert "e0" not in str(err.value) and "e-1" not in str(err.value)


def test_constructors_that_succeed_can_step_an_ordinary_sample():
    for c, dt in ((1e300, 1e10), (1e200, 1e-3)):
        with pytest.raises(ndo.ParameterError) as err:
            ndo.Observer(ARM, c, dt)
        assert err.value.argument == "gain"


@pytest.mark.parametrize(
    ("obj", "words"),
    [
        (ndo.Observer, ["arm", "c", "dt", "method", "on_fault", "rad/s", "θ̇ > 0", "foh"]),
        (ndo.Observer.run, ["(T, N)", "dt[0]", "u0", "bit", "GIL", "row"]),
        (ndo.Observer.step, ["theta", "rad", "u_{k−1}", "InputError"]),
        (ndo.simulate, ["plant_dt", "velocity_noise", "rad/s", "compensation", "GIL"]),
        (ndo.VelocityFilter, ["cutoff_hz", "Hz", "non-finite"]),
    ],
)
def test_runtime_docstrings_carry_arguments_units_and_conventions(obj, words):
    doc = obj.__doc__ or ""
    assert "stub" not in doc
    for word in words:
        assert word in doc, (obj, word)


def test_a_filter_recovers_from_a_nan_sample():
    rng = np.random.default_rng(3)
    x = rng.standard_normal((40, 2))
    glitch = x.copy()
    glitch[17] = (math.nan, 0.3)
    for kind in ("lowpass", "butterworth"):
        clean = ndo.VelocityFilter(kind, 50.0, 1e-3).run(np.delete(x, 17, axis=0))
        out = ndo.VelocityFilter(kind, 50.0, 1e-3).run(glitch)
        # The glitch passes through (so the observer sees and rejects it) and
        # does not enter the state: the rest is the run without that sample.
        assert np.isnan(out[17, 0]) and out[17, 1] == 0.3
        assert np.array_equal(np.delete(out, 17, axis=0), clean), kind

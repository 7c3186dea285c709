"""Excitation trajectories (ndo.excitation) and ndo excite."""

import dataclasses
import time

import numpy as np
import pytest
import scipy.fft

import ndo
from mujoco_arm import Links, run_closed_loop
from ndo import armfile
from ndo.cli import main
from ndo.excitation import (
    FourierTrajectory,
    condition_number,
    design_excitation,
    excitation_limits,
)
from ndo.identification import identify
from two_link_regressor import Shim, parameters

NATIVE = pytest.mark.skipif(
    not hasattr(ndo.SerialArm, "regressor"), reason="the arms' native regressor is not built"
)


@pytest.fixture(scope="module")
def two_link():
    return Shim(ndo.TwoLinkArm.default())


@pytest.fixture(scope="module")
def design(two_link):
    return design_excitation(two_link)


def series(seed=0, n=3, harmonics=4, period=2.5):
    rng = np.random.default_rng(seed)
    return FourierTrajectory(
        period,
        rng.normal(size=n),
        rng.normal(size=(n, harmonics)),
        rng.normal(size=(n, harmonics)),
    )


def test_derivatives_match_central_differences():
    tr = series()
    t = np.linspace(0.0, 3 * tr.period, 257)
    h = 1e-5
    _, dq, ddq = tr.at(t)
    q_plus, dq_plus, _ = tr.at(t + h)
    q_minus, dq_minus, _ = tr.at(t - h)
    scale = np.abs(ddq).max()
    np.testing.assert_allclose((q_plus - q_minus) / (2 * h), dq, atol=1e-7 * scale)
    np.testing.assert_allclose((dq_plus - dq_minus) / (2 * h), ddq, atol=1e-7 * scale)


def test_the_series_has_the_documented_fourier_coefficients():
    # Sampled over one period, scipy's FFT of q̇ recovers a_l (cosine) and
    # b_l (sine), and the mean of q is the centre plus the cosine terms' zero.
    tr = series(seed=1, harmonics=5)
    m = 64
    t = np.arange(m) * tr.period / m
    q, dq, _ = tr.at(t)
    spectrum = scipy.fft.rfft(dq, axis=0) * 2 / m
    np.testing.assert_allclose(spectrum[1:6].real.T, tr.a, atol=1e-12)
    np.testing.assert_allclose(-spectrum[1:6].imag.T, tr.b, atol=1e-12)
    np.testing.assert_allclose(q.mean(axis=0), tr.centre, atol=1e-12)


def test_the_series_is_periodic():
    tr = series(seed=2)
    t = np.linspace(0.0, tr.period, 50)
    for now, later in zip(tr.at(t), tr.at(t + 2 * tr.period), strict=True):
        np.testing.assert_allclose(later, now, atol=1e-10)


def test_peaks_bound_the_dense_maximum_tightly():
    tr = series(seed=3, harmonics=6)
    t = np.linspace(0.0, tr.period, 200_001)
    q, dq, ddq = tr.at(t)
    peaks = tr.peaks()
    for bound, dense in (
        (peaks.position, np.abs(q - tr.centre).max(axis=0)),
        (peaks.velocity, np.abs(dq).max(axis=0)),
        (peaks.acceleration, np.abs(ddq).max(axis=0)),
    ):
        assert np.all(bound >= dense)
        assert np.all(bound <= 1.006 * dense)


def test_serialization_round_trips_exactly(tmp_path):
    tr = series(seed=4)
    again = FourierTrajectory.from_toml(tr.to_toml())
    for other in (FourierTrajectory.from_dict(tr.to_dict()), again):
        assert other.period == tr.period
        for name in ("centre", "a", "b"):
            np.testing.assert_array_equal(getattr(other, name), getattr(tr, name))
    with pytest.raises(ValueError, match=r"missing key.*b"):
        FourierTrajectory.from_dict({"period": 1.0, "centre": [0.0], "a": [[1.0]]})
    with pytest.raises(ValueError, match=r"period = -1\.0"):
        FourierTrajectory.from_dict({"period": -1.0, "centre": [0.0], "a": [[1.0]], "b": [[0.0]]})
    with pytest.raises(ValueError, match=r"centre \(2,\), a \(1, 1\)"):
        FourierTrajectory(1.0, [0.0, 0.0], [[1.0]], [[0.0]])


def test_the_design_starts_and_ends_each_period_at_rest(design):
    tr = design.trajectory
    _, dq, ddq = tr.at([0.0, tr.period, 3 * tr.period])
    np.testing.assert_allclose(dq, 0.0, atol=1e-12)
    np.testing.assert_allclose(ddq, 0.0, atol=1e-12)
    # and moves in between
    assert np.all(tr.peaks().velocity > 0.1)


def test_the_design_keeps_its_limits_on_a_dense_grid(two_link):
    # Tight, different limits per joint, so that each kind binds somewhere.
    position = [(-0.3, 0.9), (-1.2, -0.2)]
    d = design_excitation(
        two_link,
        position_limits=position,
        velocity_limits=[1.5, 0.4],
        acceleration_limits=[0.8, 3.0],
        margin=0.05,
        iterations=300,
    )
    t = np.linspace(0.0, 2 * d.trajectory.period, 400_001)
    q, dq, ddq = d.trajectory.at(t)
    lower, upper = np.array(position).T
    keep = 1 - 0.05
    centre, half = (lower + upper) / 2, (upper - lower) / 2
    assert np.all(np.abs(q - centre) <= keep * half)
    assert np.all(np.abs(dq) <= keep * np.array([1.5, 0.4]))
    assert np.all(np.abs(ddq) <= keep * np.array([0.8, 3.0]))
    # Each joint uses one of its limits to the full (the scaling is the largest).
    np.testing.assert_allclose(d.usage.max(axis=1), keep, rtol=1e-9)
    assert d.usage.max() <= keep * (1 + 1e-12)


def test_the_optimised_condition_number_is_far_below_random_feasible_starts(two_link, design):
    # A random feasible start: one random direction, scaled to the limits, no search.
    randoms = [
        design_excitation(two_link, starts=1, iterations=0, seed=k).condition_number
        for k in range(20)
    ]
    # Measured: the median random start 10.6, the design 4.5 (the best of its
    # 16 starts 6.4).
    assert design.condition_number < 0.6 * np.median(randoms)
    assert design.condition_number < 0.85 * design.start_condition_number
    assert design.condition_number < min(randoms)
    # The reported number is the one of the trajectory returned.
    assert condition_number(two_link, design.trajectory) == pytest.approx(
        design.condition_number, rel=1e-9
    )


def test_the_design_is_reproducible_for_a_seed(two_link, design):
    again = design_excitation(two_link)
    np.testing.assert_array_equal(again.trajectory.coefficients, design.trajectory.coefficients)
    assert again.condition_number == design.condition_number
    other = design_excitation(two_link, seed=1, iterations=50)
    assert not np.array_equal(other.trajectory.coefficients, design.trajectory.coefficients)


def test_the_report_gives_the_condition_number_and_the_limits_used(design):
    text = design.report()
    assert f"{design.condition_number:.4g}" in text
    assert "joint 2: position" in text
    assert "starts at rest" in text


def test_column_scaling_makes_the_condition_number_independent_of_units(two_link, design):
    # Rescaling a parameter (its column) must not change the design's measure.
    def in_grams(q, dq, ddq):
        phi = two_link.regressor(q, dq, ddq).copy()
        phi[:, :, 4] *= 1e3
        return phi

    assert condition_number(two_link, design.trajectory, regressor=in_grams) == pytest.approx(
        design.condition_number, rel=1e-9
    )


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"harmonics": 1}, "harmonics = 1: must be at least 2"),
        ({"period": 0.0}, "period = 0.0"),
        ({"margin": 1.0}, r"margin = 1.0: must be in \[0, 1\)"),
        ({"velocity_limits": [1.0, -1.0]}, "velocity_limits"),
        ({"position_limits": [(1.0, -1.0)]}, "position_limits"),
    ],
)
def test_bad_arguments_name_themselves(two_link, kwargs, message):
    with pytest.raises(ValueError, match=message):
        design_excitation(two_link, iterations=0, **kwargs)


def test_a_single_harmonic_without_rest(two_link):
    d = design_excitation(two_link, harmonics=1, start_at_rest=False, iterations=20)
    assert np.isfinite(d.condition_number)


def test_limits_default_to_the_arms_finite_ones():
    spec = armfile.load("examples/three_joint.toml")
    lim = excitation_limits(spec.arm)
    arm_limits = np.asarray(spec.arm.limits)
    np.testing.assert_array_equal(lim.lower, arm_limits[:, 0])
    np.testing.assert_array_equal(lim.velocity, arm_limits[:, 2])
    np.testing.assert_array_equal(lim.acceleration, 10.0)
    lim = excitation_limits(spec.arm, velocity_limits=2.0, acceleration_limits=[1, 2, 3])
    np.testing.assert_array_equal(lim.velocity, 2.0)
    np.testing.assert_array_equal(lim.acceleration, [1, 2, 3])


def test_mujoco_run_along_the_excitation_identifies_the_two_link_arm():
    links = Links(g=9.81)
    true = links.ndo_arm()
    tr = design_excitation(
        Shim(true), period=4.0, iterations=300, velocity_limits=2.0, acceleration_limits=8.0
    ).trajectory
    references = [lambda t, i=i: float(tr.at(t)[0][0, i]) for i in range(2)]
    run = run_closed_loop(
        links,
        references=references,
        duration=3 * tr.period,
        theta0=tuple(tr.at(0.0)[0][0]),
        damping=(0.05, 0.03),
    )
    prior = Shim(ndo.TwoLinkArm(*(1.3 * parameters(true))))
    found = identify(prior, run.theta, run.dtheta, run.u, dt=1e-3)
    assert found.excited.all()
    # Measured: every inertial parameter within 0.2 %, the viscous friction within 0.2 %.
    np.testing.assert_allclose(found.arm.parameters, parameters(true), rtol=0.01)
    np.testing.assert_allclose(found.friction.viscous, [0.05, 0.03], rtol=0.01)


@NATIVE
def test_a_serial_arm_design_keeps_the_arms_limits_in_time():
    spec = armfile.load("examples/three_joint.toml")
    start = time.perf_counter()
    d = design_excitation(spec.arm)
    elapsed = time.perf_counter() - start
    assert elapsed < 20.0
    t = np.linspace(0.0, d.trajectory.period, 100_001)
    q, dq, _ = d.trajectory.at(t)
    limits = np.asarray(spec.arm.limits)
    assert np.all((q >= limits[:, 0]) & (q <= limits[:, 1]))
    assert np.all(np.abs(dq) <= 0.9 * limits[:, 2])
    assert d.condition_number < d.start_condition_number


# ndo excite


@pytest.fixture
def shim_arm_files(monkeypatch):
    """armfile.load with the two-link arm given the regressor it will have natively."""
    real = armfile.load

    def load(path):
        spec = real(path)
        if isinstance(spec.arm, ndo.TwoLinkArm) and not hasattr(spec.arm, "regressor"):
            spec = dataclasses.replace(spec, arm=Shim(spec.arm))
        return spec

    monkeypatch.setattr(armfile, "load", load)


def test_excite_writes_the_reference_samples_and_reports(tmp_path, capsys, shim_arm_files):
    out, coefficients = tmp_path / "exc.csv", tmp_path / "exc.toml"
    argv = ["excite", "--arm", "examples/arm.toml", "--period", "4", "--harmonics", "3"]
    argv += ["--dt", "0.01", "--iterations", "100", "-o", str(out)]
    assert main([*argv, "--coefficients", str(coefficients)]) == 0
    err = capsys.readouterr().err
    assert "condition number" in err
    assert "joint 2: position" in err
    s = np.genfromtxt(out, delimiter=",", names=True)
    assert list(s.dtype.names) == [
        "t",
        "theta1_ref",
        "theta2_ref",
        "dtheta1_ref",
        "dtheta2_ref",
        "ddtheta1_ref",
        "ddtheta2_ref",
    ]
    assert len(s) == 401
    assert s["t"][-1] == pytest.approx(4.0)
    tr = FourierTrajectory.from_toml(coefficients.read_text())
    assert tr.period == 4.0 and tr.harmonics == 3
    q, dq, ddq = tr.at(s["t"])
    np.testing.assert_allclose(s["theta2_ref"], q[:, 1], atol=1e-12)
    np.testing.assert_allclose(s["dtheta1_ref"], dq[:, 0], atol=1e-12)
    np.testing.assert_allclose(s["ddtheta2_ref"], ddq[:, 1], atol=1e-12)
    # at rest at both ends
    for name in ("dtheta1_ref", "dtheta2_ref", "ddtheta1_ref"):
        assert s[name][0] == pytest.approx(0.0, abs=1e-12)
        assert s[name][-1] == pytest.approx(0.0, abs=1e-12)


def test_excite_is_reproducible_for_a_seed(tmp_path, shim_arm_files):
    paths = [tmp_path / f"{k}.csv" for k in range(3)]
    for path, seed in zip(paths, ("3", "3", "4"), strict=True):
        argv = ["excite", "--arm", "examples/arm.toml", "--iterations", "30", "--seed", seed]
        assert main([*argv, "--dt", "0.05", "-o", str(path)]) == 0
    assert paths[0].read_text() == paths[1].read_text()
    assert paths[0].read_text() != paths[2].read_text()


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--harmonics", "1"], "--harmonics 1: must be at least 2"),
        (["--dt", "0.5"], "--dt 0.5: at most 0.2 s"),
        (["--dtheta-max", "1,2,3"], "--dtheta-max 1 2 3: 3 values"),
        (["--margin", "1"], "--margin 1.0: must be in [0, 1)"),
    ],
)
def test_excite_errors_name_the_option_and_value(tmp_path, capsys, shim_arm_files, extra, message):
    out = tmp_path / "exc.csv"
    argv = ["excite", "--arm", "examples/arm.toml", "--iterations", "0", "-o", str(out), *extra]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("ndo excite: error: ")
    assert message in err
    assert not out.exists()


def test_excite_refuses_a_bad_number_before_the_arm(capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["excite", "--arm", "examples/arm.toml", "--period", "0"])
    assert exit_.value.code == 2
    assert "--period: '0' must be a finite number > 0" in capsys.readouterr().err


@NATIVE
def test_excite_a_serial_arm(tmp_path, capsys):
    out = tmp_path / "exc.csv"
    argv = ["excite", "--arm", "examples/three_joint.toml", "--iterations", "100"]
    assert main([*argv, "--dt", "0.01", "-o", str(out)]) == 0
    s = np.genfromtxt(out, delimiter=",", names=True)
    assert "ddtheta3_ref" in s.dtype.names
    assert "joint 3: position" in capsys.readouterr().err


def test_excite_has_help_with_an_example(capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["excite", "--help"])
    assert exit_.value.code == 0
    out = capsys.readouterr().out
    assert "example" in out and "--ddtheta-max" in out

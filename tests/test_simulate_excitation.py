"""The simulator along an excitation: ndo.Fourier, FourierTrajectory.references()
and ndo simulate --excitation, then ndo identify on the log."""

import re

import numpy as np
import pytest

import ndo
from ndo import armfile
from ndo.cli import main
from ndo.excitation import FourierTrajectory

NATIVE = pytest.mark.skipif(
    not hasattr(ndo.SerialArm, "regressor"), reason="the arms' native regressor is not built"
)


def trajectory(n=2, harmonics=3, period=2.0, seed=1):
    rng = np.random.default_rng(seed)
    return FourierTrajectory(
        period,
        rng.normal(scale=0.2, size=n),
        rng.normal(scale=0.3, size=(n, harmonics)),
        rng.normal(scale=0.3, size=(n, harmonics)),
    )


def columns(path):
    return np.genfromtxt(path, delimiter=",", names=True)


# ndo.Fourier


def test_fourier_keeps_its_coefficients_and_compares_by_value():
    f = ndo.Fourier(2.0, 0.1, [0.3, -0.2], (0.1, 0.05))
    assert (f.period, f.centre, f.a, f.b) == (2.0, 0.1, (0.3, -0.2), (0.1, 0.05))
    assert f == ndo.Fourier(2.0, 0.1, np.array([0.3, -0.2]), [0.1, 0.05])
    assert f != ndo.Fourier(2.0, 0.1, [0.3, -0.2], [0.1, 0.06])
    assert f != ndo.Fourier(2.0, 0.1, [0.3, -0.2, 0.0], [0.1, 0.05, 0.0])
    assert repr(f) == "Fourier(period=2.0, centre=0.1, a=(0.3, -0.2), b=(0.1, 0.05))"
    assert eval(repr(f), {"Fourier": ndo.Fourier}) == f
    with pytest.raises(AttributeError):
        f.period = 3.0  # frozen


@pytest.mark.parametrize(
    ("args", "message"),
    [
        ((0.0, 0.0, [0.1], [0.1]), "period"),
        ((float("inf"), 0.0, [0.1], [0.1]), "period"),
        ((1.0, float("nan"), [0.1], [0.1]), "centre"),
        ((1.0, 0.0, [0.1, float("nan")], [0.1, 0.2]), r"a\[1\] = NaN must be finite"),
        ((1.0, 0.0, [0.1], [float("inf")]), r"b\[0\] = inf must be finite"),
        ((1.0, 0.0, [0.1, 0.2], [0.1]), "a has 2 harmonics and b 1"),
        ((1.0, 0.0, [], []), "a has 0 harmonics: Fourier takes 1 to 8"),
        ((1.0, 0.0, [0.0] * 9, [0.0] * 9), "a has 9 harmonics: Fourier takes 1 to 8"),
        ((1.0, 0.0, "ab", [0.1]), "a must be a sequence of floats"),
    ],
)
def test_fourier_refuses_bad_parameters_by_name(args, message):
    with pytest.raises(ndo.ParameterError, match=message):
        ndo.Fourier(*args)


def test_eight_harmonics_are_accepted():
    assert len(ndo.Fourier(1.0, 0.0, [0.0] * 8, [0.0] * 8).a) == 8


def test_references_are_the_trajectory_joint_by_joint():
    tr = trajectory(n=3, harmonics=4)
    refs = tr.references()
    assert len(refs) == 3
    for i, f in enumerate(refs):
        assert f == ndo.Fourier(tr.period, tr.centre[i], tr.a[i], tr.b[i])
    with pytest.raises(ndo.ParameterError, match="9 harmonics"):
        trajectory(harmonics=9).references()


# ndo.simulate along it


@pytest.mark.parametrize("arm", ["two_link", "three_joint"])
def test_a_simulated_run_follows_the_fourier_reference(arm):
    if arm == "two_link":
        plant = ndo.TwoLinkArm.default()
        tr = trajectory()
    else:
        plant = armfile.load("examples/three_joint.toml").arm
        tr = trajectory(n=3)
    q0, dq0, _ = tr.at(0.0)
    sim = ndo.simulate(
        plant,
        reference=tr.references(),
        theta0=q0[0],
        dtheta0=dq0[0],
        duration=2 * tr.period,
        compensation=True,
    )
    q, _, _ = tr.at(sim.t)
    np.testing.assert_allclose(sim.theta_ref, q, rtol=0, atol=1e-12)
    # The loop follows it: q̇r and q̈r are fed forward, so what is left is the
    # held input and, on the two-link arm, the paper's friction less d̂.
    # Measured 2.7e-4 rad (two-link) and 7.9e-5 rad (three joints, no friction).
    assert np.abs(sim.theta - q).max() < 1e-3


def test_a_fourier_reference_mixes_with_the_other_waveforms():
    f = ndo.Fourier(2.0, 0.0, [0.3, -0.3], [0.0, 0.0])
    sim = ndo.simulate(reference=[f, ndo.Sine(0.2, 1.0)], duration=0.5)
    w = 2 * np.pi / f.period * np.arange(1, len(f.a) + 1)  # l ω
    q = f.centre + (np.asarray(f.a) / w * np.sin(np.outer(sim.t, w))).sum(axis=1)
    np.testing.assert_allclose(sim.theta_ref[:, 0], q, rtol=0, atol=1e-12)
    np.testing.assert_allclose(sim.theta_ref[:, 1], 0.2 * np.sin(2 * np.pi * sim.t), atol=1e-12)


def test_simulate_names_a_bad_waveform():
    with pytest.raises(TypeError, match=r"reference\[1\] must be a Square, a Sine, a Fourier"):
        ndo.simulate(reference=[0.0, "sine"], duration=0.1)


# ndo simulate --excitation, ndo identify on the log


def excite(tmp_path, arm, *extra):
    exc = tmp_path / "exc.toml"
    argv = ["excite", "--arm", arm, "--period", "4", "--harmonics", "3", "--dt", "0.01"]
    argv += ["--iterations", "200", "-o", str(tmp_path / "exc.csv"), "--coefficients", str(exc)]
    assert main([*argv, *extra]) == 0
    return exc


def simulate_excitation(tmp_path, exc, *arm):
    out = tmp_path / "sim.csv"
    argv = ["simulate", *arm, "--excitation", str(exc), "--duration", "12", "-o", str(out)]
    assert main(argv) == 0
    return out


def test_simulate_defaults_to_one_period_of_the_excitation(tmp_path):
    exc = tmp_path / "exc.toml"
    exc.write_text(trajectory(period=1.5).to_toml())
    out = tmp_path / "sim.csv"
    assert main(["simulate", "--excitation", str(exc), "-o", str(out)]) == 0
    s = columns(out)
    assert len(s) == 1500 and s["t"][-1] == pytest.approx(1.499)


@NATIVE
def test_excite_simulate_identify_on_the_two_link_arm(tmp_path, capsys):
    exc = excite(tmp_path, "examples/arm.toml")
    out = simulate_excitation(tmp_path, exc)
    tr = FourierTrajectory.from_toml(exc.read_text())
    s = columns(out)
    q, _, _ = tr.at(s["t"])
    np.testing.assert_allclose(s["theta1_ref"], q[:, 0], rtol=0, atol=1e-12)
    np.testing.assert_allclose(s["theta2_ref"], q[:, 1], rtol=0, atol=1e-12)
    # It starts on the trajectory, at rest, and follows it without
    # compensation (the friction is the PD terms' to fight): measured 0.039 rad.
    assert s["theta1"][0] == pytest.approx(q[0, 0], abs=1e-15)
    assert s["theta2"][0] == pytest.approx(q[0, 1], abs=1e-15)
    assert s["dtheta1"][0] == pytest.approx(0.0, abs=1e-12)
    assert np.abs(s["theta1"] - q[:, 0]).max() < 0.06
    assert np.abs(s["theta2"] - q[:, 1]).max() < 0.06

    identified = tmp_path / "identified.toml"
    capsys.readouterr()
    assert main(["identify", str(out), "--arm", "examples/arm.toml", "-o", str(identified)]) == 0
    spec = armfile.load(str(identified))
    true = ndo.TwoLinkArm.default()
    # The plant is the default arm with the paper's revised friction (eqs.
    # 31-32: Coulomb z and viscous k per link, stiction below 0.001 rad/s),
    # what ndo simulate puts in a two-link plant. Measured (seeds 0 and 1):
    # j1..x within 1.3e-4, Coulomb within 3e-4 and viscous within 5e-4 of
    # the truth, g1, g2 and the offsets below 6e-6.
    found = np.array([spec.arm.j1, spec.arm.j2, spec.arm.j3, spec.arm.x])
    want = np.array([true.j1, true.j2, true.j3, true.x])
    np.testing.assert_allclose(found, want, rtol=1e-3)
    np.testing.assert_allclose([spec.arm.g1, spec.arm.g2], 0.0, atol=1e-4)
    np.testing.assert_allclose(spec.friction.coulomb, [0.0541, 0.0176], rtol=2e-3)
    np.testing.assert_allclose(spec.friction.viscous, [0.00676, 0.0088], rtol=5e-3)
    np.testing.assert_allclose(spec.friction.offset, 0.0, atol=1e-4)


def base_parameters_reported(report):
    """``name value`` of each base parameter line of ndo identify's report."""
    found = {}
    for line in report.splitlines():
        m = re.match(r"^  (\S.*?)\s{2,}(-?[0-9.]+(?:e[+-]?[0-9]+)?)  ± ", line)
        if m:
            found[m.group(1)] = float(m.group(2))
    return found


@NATIVE
def test_excite_simulate_identify_on_a_serial_arm(tmp_path, capsys):
    arm = "examples/three_joint.toml"
    exc = excite(tmp_path, arm)
    out = simulate_excitation(tmp_path, exc, "--arm", arm)
    tr = FourierTrajectory.from_toml(exc.read_text())
    s = columns(out)
    q, _, _ = tr.at(s["t"])
    for i in range(3):
        np.testing.assert_allclose(s[f"theta{i + 1}_ref"], q[:, i], rtol=0, atol=1e-12)
    identified = tmp_path / "identified.toml"
    capsys.readouterr()
    assert main(["identify", str(out), "--arm", arm, "-o", str(identified)]) == 0
    assert identified.exists()
    found = base_parameters_reported(capsys.readouterr().err)
    # examples/three_joint.toml's values, regrouped as the report names them
    # (upper arm 2 kg, com 0.175 m; forearm 1 kg, com 0.15 m, at 0.35 m;
    # armatures 0.015 and 0.005). Measured within 2.3e-4; the plant has no
    # friction, and its identified terms were below 3e-5.
    truth = {
        "mcx_2 + 0.35 m_3": 2.0 * 0.175 + 0.35 * 1.0,
        "mcx_3": 1.0 * 0.15,
        "iyy_2 + 0.1225 m_3 + armature_2": 0.021017 + 2.0 * 0.175**2 + 0.1225 + 0.015,
        "armature_3": 0.005,
    }
    for name, value in truth.items():
        assert found[name] == pytest.approx(value, rel=2e-3), name
    for name, value in found.items():
        if name.startswith(("coulomb_", "viscous_", "offset_")):
            assert abs(value) < 1e-4, name
    # A frictionless plant's Coulomb and viscous terms come out at 0 ± noise; negative ones
    # within their error bars are set to 0, so the file loads.
    spec = armfile.load(str(identified))
    assert np.all(spec.friction.coulomb >= 0) and np.all(spec.friction.viscous >= 0)


# bad inputs


@pytest.fixture
def exc_file(tmp_path):
    exc = tmp_path / "exc.toml"
    exc.write_text(trajectory().to_toml())
    return exc


def simulate_error(capsys, *argv):
    assert main(["simulate", *argv, "-o", "-"]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    return captured.err


@pytest.mark.parametrize("flag", [["--amplitude", "0.2"], ["--period", "3"]])
def test_excitation_excludes_the_square_wave_options(capsys, exc_file, flag):
    err = simulate_error(capsys, "--excitation", str(exc_file), *flag)
    assert f"--excitation {exc_file}: the references are the excitation's; {flag[0]}" in err


def test_excitation_must_have_the_arms_joint_count(capsys, exc_file):
    err = simulate_error(
        capsys, "--arm", "examples/three_joint.toml", "--excitation", str(exc_file)
    )
    assert "the excitation has 2 joints but the arm has 3 joints" in err


def test_an_unreadable_or_malformed_excitation_is_named(capsys, tmp_path):
    missing = tmp_path / "missing.toml"
    err = simulate_error(capsys, "--excitation", str(missing))
    assert f"--excitation {missing}: cannot read it: No such file or directory" in err
    bad = tmp_path / "bad.toml"
    bad.write_text("[excitation]\nperiod = 2.0\n")
    err = simulate_error(capsys, "--excitation", str(bad))
    assert "missing key(s) centre, a, b" in err and "ndo excite --coefficients" in err
    bad.write_text("period = = 2\n")
    assert f"--excitation {bad}: " in simulate_error(capsys, "--excitation", str(bad))
    bad.write_text("[other]\n")
    assert "no [excitation] table" in simulate_error(capsys, "--excitation", str(bad))


def test_more_harmonics_than_the_simulator_holds_are_refused(capsys, tmp_path):
    exc = tmp_path / "exc.toml"
    exc.write_text(trajectory(harmonics=9).to_toml())
    err = simulate_error(capsys, "--excitation", str(exc))
    assert f"--excitation {exc}: a has 9 harmonics: Fourier takes 1 to 8" in err

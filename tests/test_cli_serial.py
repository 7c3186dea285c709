"""The command line end to end on a serial arm: examples/three_joint.toml (three revolute
joints under gravity, [observer] c = 50) with ndo estimate, ndo simulate and ndo certify."""

import math
import pathlib

import numpy as np
import pytest

import ndo
from ndo import armfile, cli
from ndo.cli import main
from ndo.joints import numbered
from ndo.logio import format_rows

EXAMPLE = str(pathlib.Path(__file__).parent.parent / "examples" / "three_joint.toml")
LOAD = (1.5, -2.0, 0.8)  # N·m on joints 1 to 3 from t = 1 s
LOAD_START = 1.0


@pytest.fixture(scope="module")
def spec():
    return armfile.load(EXAMPLE)


def read_csv(path):
    return np.genfromtxt(path, delimiter=",", names=True)


def joints(table, prefix, n=3, suffix=""):
    return np.column_stack([table[name] for name in numbered(prefix, n, suffix)])


def write_simulation_csv(path, sim):
    """The run as ndo simulate writes it: the log ndo estimate reads, then the truth."""
    n = sim.theta.shape[1]
    cols = [sim.t]
    for array in (sim.theta, sim.dtheta_measured, sim.u, sim.d, sim.d_hat, sim.theta_ref):
        cols += list(array.T)
    cols += list(sim.dtheta.T)
    with open(path, "w", encoding="utf-8") as f:
        f.write(",".join(cli.simulation_columns(n)) + "\n")
        f.write(format_rows(cols))


# --- ndo estimate ---------------------------------------------------------------------


def test_estimate_on_a_three_joint_log_finds_the_load(tmp_path, spec, capsys):
    arm = spec.arm
    sim = ndo.simulate(arm, load=ndo.LoadStep(LOAD, start=LOAD_START), duration=3.0, c=spec.c)
    assert np.abs(sim.dtheta).max(axis=0).min() > 1.0, "every joint must move"
    log, out = tmp_path / "log.csv", tmp_path / "d_hat.csv"
    write_simulation_csv(log, sim)
    assert main(["estimate", str(log), "--arm", EXAMPLE, "-o", str(out)]) == 0, (
        capsys.readouterr().err
    )
    assert "c = 50, method foh (" in capsys.readouterr().err  # from the file's [observer]
    est, logged = read_csv(out), read_csv(log)
    assert est.dtype.names == ("t", "d1_hat", "d2_hat", "d3_hat")
    np.testing.assert_array_equal(est["t"], sim.t)
    d_hat = joints(est, "d", suffix="_hat")

    # Bit for bit the observer over the same arrays (the text round-trips every double),
    # at the h the CLI takes from a uniform t: its mean step.
    theta, dtheta, u = joints(logged, "theta"), joints(logged, "dtheta"), joints(logged, "u")
    np.testing.assert_array_equal(theta, sim.theta)
    np.testing.assert_array_equal(dtheta, sim.dtheta_measured)
    np.testing.assert_array_equal(u, sim.u)
    h = (sim.t[-1] - sim.t[0]) / (len(sim.t) - 1)
    expected = ndo.Observer(arm, spec.c, h, spec.method).run(theta, dtheta, u)
    np.testing.assert_array_equal(d_hat, expected)

    # The physics. Without friction (a serial arm's default) d is the load alone. The error
    # e = d − d̂ obeys ė = −c M(q)⁻¹ e between steps of d, so it decays at least at
    # c / max eig M: after 12 · max eig M / c the step's e^-12 is gone (max eig M is
    # 0.47 kg·m², so 0.11 s). What remains is the first-order hold's discretization error at
    # 1 kHz under motion, measured at most 1.9e-3 N·m (joint 3, at the square-wave edge at
    # t = 2 s where the arm moves fastest; 0.24 % of that joint's 0.8 N·m load, 2.8e-4 and
    # 7.8e-4 N·m on joints 1 and 2); it falls as h² (5.0e-4 N·m at 0.5 ms) and is below
    # 1e-6 N·m at rest. A wrong frame, sign or term leaves errors of the size of the
    # gravity torques, ~10 N·m; the bound is 1 % of each joint's load.
    d = np.where(sim.t[:, None] >= LOAD_START, LOAD, 0.0)
    np.testing.assert_array_equal(sim.d[sim.t > LOAD_START], d[sim.t > LOAD_START])
    settle = LOAD_START + h + 12.0 * arm.inertia_bounds[1] / spec.c
    assert settle < 1.2
    late = sim.t >= settle
    error = np.abs(d_hat[late] - d[late]).max(axis=0)
    assert np.all(error < 0.01 * np.abs(LOAD)), error
    # Before the load (from the start, at rest, the estimate starts at d0 = 0).
    before = np.abs(d_hat[sim.t < LOAD_START]).max(axis=0)
    assert np.all(before < 0.01 * np.abs(LOAD)), before


def test_estimate_takes_per_joint_guard_values_for_three_joints(tmp_path, spec, capsys):
    sim = ndo.simulate(spec.arm, duration=0.5)
    log = tmp_path / "log.csv"
    write_simulation_csv(log, sim)
    # u1 peaks near 18 N·m at the start: a limit of 10 on joint 1 rejects that row.
    argv = ["estimate", str(log), "--arm", EXAMPLE, "-o", str(tmp_path / "out.csv")]
    assert main([*argv, "--u-max", "10,inf,inf"]) == 2
    err = capsys.readouterr().err
    assert ":2:8: u1 = " in err and "is beyond u_max = [10, inf, inf]: row rejected" in err
    assert main([*argv, "--u-max", "10,inf"]) == 2
    assert capsys.readouterr().err == (
        "ndo estimate: error: --u-max 10,inf: 2 values given for an arm of 3 joints: give one "
        "(for every joint) or 3, one per joint\n"
    )
    assert not (tmp_path / "out.csv").exists()


def test_a_two_link_log_is_not_a_three_joint_log(tmp_path, capsys):
    log = tmp_path / "log.csv"
    write_simulation_csv(log, ndo.simulate(duration=0.01))
    assert main(["estimate", str(log), "--arm", EXAMPLE]) == 2
    assert capsys.readouterr().err.splitlines()[-1] == (
        f"ndo estimate: error: {log}:1: missing column(s) theta3, dtheta3, u3; for an arm of "
        "3 joints the header must name t, theta1, theta2, theta3, dtheta1, dtheta2, dtheta3, "
        "u1, u2, u3"
    )


# --- ndo simulate ---------------------------------------------------------------------


def simulate(tmp_path, *flags):
    out = tmp_path / "sim.csv"
    status = main(["simulate", "--arm", EXAMPLE, "-o", str(out), *flags])
    return status, out


def test_simulate_writes_a_three_joint_log_equal_to_ndo_simulate(tmp_path, spec, capsys):
    status, out = simulate(tmp_path, "--duration", "2", "--load", "0.5:1.5,-2,0.8")
    assert status == 0, capsys.readouterr().err
    table = read_csv(out)
    assert list(table.dtype.names) == cli.simulation_columns(3)
    # The defaults: the file's c and method, no friction, the square waves of ndo.simulate's
    # default reference (alternating ±0.5 rad every 4 s and ±0.3 rad every 3 s).
    sim = ndo.simulate(spec.arm, duration=2.0, load=ndo.LoadStep(LOAD, start=0.5))
    np.testing.assert_array_equal(table["t"], sim.t)
    for prefix, array in [
        ("theta", sim.theta),
        ("dtheta", sim.dtheta_measured),
        ("u", sim.u),
        ("d", sim.d),
    ]:
        np.testing.assert_array_equal(joints(table, prefix), array, err_msg=prefix)
    np.testing.assert_array_equal(joints(table, "d", suffix="_hat"), sim.d_hat)
    np.testing.assert_array_equal(joints(table, "theta", suffix="_ref"), sim.theta_ref)
    np.testing.assert_array_equal(joints(table, "dtheta", suffix="_true"), sim.dtheta)
    np.testing.assert_array_equal(sim.theta_ref[0], [0.5, 0.3, 0.5])
    assert "RMS d - d̂ after 0.5 s: " in capsys.readouterr().err


def test_simulate_takes_per_joint_reference_noise_and_load(tmp_path, spec, capsys):
    flags = ["--duration", "1", "--amplitude", "0.2", "-0.1", "0.3", "--period", "0.5,1", "2"]
    flags += ["--noise", "0.01,0,0.02", "--seed", "3", "--load", "0.2:0.6:0,1,0", "--c", "20"]
    status, out = simulate(tmp_path, *flags)
    assert status == 0, capsys.readouterr().err
    table = read_csv(out)
    sim = ndo.simulate(
        spec.arm,
        duration=1.0,
        reference=[ndo.Square(0.2, 0.5), ndo.Square(-0.1, 1.0), ndo.Square(0.3, 2.0)],
        velocity_noise=(0.01, 0.0, 0.02),
        seed=3,
        load=ndo.LoadStep((0.0, 1.0, 0.0), start=0.2, end=0.6),
        c=20.0,
    )
    assert sim.c == 20.0 and sim.velocity_noise == (0.01, 0.0, 0.02)
    np.testing.assert_array_equal(joints(table, "dtheta"), sim.dtheta_measured)
    np.testing.assert_array_equal(joints(table, "theta", suffix="_ref"), sim.theta_ref)
    np.testing.assert_array_equal(joints(table, "d"), sim.d)
    # Noise only where asked; the load only on joint 2 and only in [0.2, 0.6).
    noise = joints(table, "dtheta") - joints(table, "dtheta", suffix="_true")
    assert noise[:, 1].tolist() == [0.0] * len(noise) and noise[:, [0, 2]].std(axis=0).min() > 0
    assert set(table["d2"][(table["t"] > 0.21) & (table["t"] < 0.59)]) == {1.0}
    assert not table["d1"].any() and not table["d3"].any()


@pytest.mark.parametrize(
    "flags, message",
    [
        (["--amplitude", "0.1", "0.2"], "--amplitude 0.1 0.2: 2 values given"),
        (["--period", "1,2,3,4"], "--period 1 2 3 4: 4 values given"),
        (["--noise", "0.01", "0.02"], "--noise 0.01 0.02: 2 values given"),
        (["--load", "1:1,2"], "--load 1:1,2: 2 values given"),
    ],
)
def test_a_wrong_count_of_values_names_the_option_the_count_and_n(tmp_path, capsys, flags, message):
    status, out = simulate(tmp_path, *flags)
    assert status == 2
    captured = capsys.readouterr()
    assert captured.err == (
        f"ndo simulate: error: {message} for an arm of 3 joints: give one (for every joint) "
        "or 3, one per joint\n"
    )
    assert captured.out == "" and not out.exists()


@pytest.mark.parametrize("friction", ["revised", "coulomb-viscous"])
def test_the_papers_friction_is_for_two_joints(tmp_path, capsys, friction):
    status, out = simulate(tmp_path, "--friction", friction)
    assert status == 2 and not out.exists()
    assert capsys.readouterr().err == (
        f"ndo simulate: error: --friction {friction}: the paper's friction (eqs. 31-34) has "
        "values for two joints; this arm has 3 joints (without --friction it has none)\n"
    )
    status, out = simulate(tmp_path, "--friction", "none", "--duration", "0.05")
    assert status == 0 and not read_csv(out)["d1"].any()


def test_the_files_observer_settings_are_reported_at_their_key(tmp_path, capsys):
    arm = tmp_path / "arm.toml"
    text = pathlib.Path(EXAMPLE).read_text(encoding="utf-8")
    arm.write_text(text.replace('method = "foh"', 'method = "euler"'), encoding="utf-8")
    line = text.splitlines().index('method = "foh"') + 1
    assert main(["simulate", "--arm", str(arm), "--duration", "0.1", "-o", "-"]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.startswith(
        f'ndo simulate: error: {arm}:{line}:1: [observer] method = "euler": method euler is '
        "unstable at h = 0.001 s"
    )
    # A flag overrides the file.
    assert main(["simulate", "--arm", str(arm), "--duration", "0.1", "--method", "foh"]) == 0


def test_simulate_draws_a_figure_of_three_joints(tmp_path, capsys):
    pytest.importorskip("matplotlib")
    figure = tmp_path / "sim.png"
    status, out = simulate(tmp_path, "--duration", "0.5", "--figure", str(figure))
    assert status == 0, capsys.readouterr().err
    data = figure.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    width, height = int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")
    assert width > 1.5 * height  # a column of four panels per joint, side by side
    assert out.exists()


# --- ndo certify ----------------------------------------------------------------------


def test_certify_prints_the_region_certificate_of_a_serial_arm(capsys, spec):
    assert main(["certify", "--arm", EXAMPLE, "--c", "50"]) == 0
    out = capsys.readouterr().out
    cert = ndo.region_certificate(spec.arm, c=50.0)
    assert "Y = c·I with c = 50" in out
    assert "|dtheta_i| <= 4, 4, 5 rad/s" in out  # the file's velocity limits
    assert f"{cert.rate_bound:.6g}" in out and f"{cert.rate_sampled:.6g}" in out
    assert "the bound holds" in out
    # A gain designed for a rate, over a box given on the command line.
    assert main(["certify", "--arm", EXAMPLE, "--rate", "5", "--dtheta-max", "2"]) == 0
    out = capsys.readouterr().out
    c_bound, _ = ndo.gain_for_rate(spec.arm, 5.0, [2.0, 2.0, 2.0])
    assert f"c = {c_bound:.6g} (rigorous)" in out
    assert main(["certify", "--arm", EXAMPLE, "--c", "50", "--dtheta-max", "1,2"]) == 2
    assert "--dtheta-max" in capsys.readouterr().err


def test_the_example_serial_arm_is_within_its_own_limits_in_the_default_run(spec):
    # The default simulation on the example stays inside the limits its file gives.
    sim = ndo.simulate(spec.arm, duration=8.0)
    lower, upper, velocity, effort = spec.arm.limits.T
    assert np.all(sim.theta >= lower) and np.all(sim.theta <= upper)
    assert np.all(np.abs(sim.dtheta).max(axis=0) < velocity)
    assert np.all(np.abs(sim.u).max(axis=0) < effort)
    assert math.isclose(spec.c, 50.0)

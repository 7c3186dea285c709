"""The command line: ndo paper, estimate, certify, simulate."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import ndo
from ndo.cli import main

ARM_TOML = """\
[arm]
j1 = {j1!r}
j2 = {j2!r}
j3 = {j3!r}
x = {x!r}
"""


@pytest.fixture
def arm_file(tmp_path):
    a = ndo.TwoLinkArm.default()
    path = tmp_path / "arm.toml"
    path.write_text(ARM_TOML.format(j1=a.j1, j2=a.j2, j3=a.j3, x=a.x))
    return str(path)


@pytest.fixture
def sim_log(tmp_path):
    path = tmp_path / "sim.csv"
    assert main(["simulate", "-o", str(path), "--duration", "2"]) == 0
    return str(path)


def read_csv(path):
    return np.genfromtxt(path, delimiter=",", names=True)


def test_every_command_has_help_with_an_example(capsys):
    for command in ("paper", "estimate", "certify", "simulate", "demo"):
        with pytest.raises(SystemExit) as exit_:
            main([command, "--help"])
        assert exit_.value.code == 0
        assert "example" in capsys.readouterr().out


def test_python_dash_m_is_the_same_entry_point():
    out = subprocess.run(
        [sys.executable, "-m", "ndo", "--version"], capture_output=True, text=True, check=True
    )
    assert out.stdout.strip() == f"ndo {ndo.__version__}"


def test_estimate_reproduces_the_simulated_estimate(tmp_path, arm_file, sim_log):
    out = tmp_path / "est.csv"
    assert main(["estimate", sim_log, "--arm", arm_file, "-o", str(out)]) == 0
    sim, est = read_csv(sim_log), read_csv(str(out))
    assert est.dtype.names == ("t", "d1_hat", "d2_hat")
    assert len(est) == len(sim)
    # Same observer (c = 50, foh) on the same samples; t round-trips through
    # text, so h differs by an ulp at most.
    scale = np.abs(sim["d1"]).max()
    assert np.abs(est["d1_hat"] - sim["d1_hat"]).max() < 1e-9 * scale
    assert np.abs(est["d2_hat"] - sim["d2_hat"]).max() < 1e-9 * scale


def test_estimate_to_stdout_and_overrides(capsys, arm_file, sim_log):
    assert main(["estimate", sim_log, "--arm", arm_file, "--c", "5", "--method", "zoh"]) == 0
    captured = capsys.readouterr()
    assert captured.out.startswith("t,d1_hat,d2_hat\n")
    assert "c = 5 (--c)" in captured.err and "zoh" in captured.err
    assert len(captured.out.strip().splitlines()) == 2001


def test_estimate_with_non_uniform_time_uses_the_per_row_step(tmp_path, arm_file, sim_log):
    sim = read_csv(sim_log)
    keep = np.ones(len(sim), bool)
    keep[np.random.default_rng(0).choice(np.arange(10, len(sim)), 300, replace=False)] = False
    thin = sim[keep]
    path = tmp_path / "thin.csv"
    names = ["t", "theta1", "theta2", "dtheta1", "dtheta2", "u1", "u2"]
    np.savetxt(
        path,
        np.column_stack([thin[n] for n in names]),
        delimiter=",",
        header=",".join(names),
        comments="",
        fmt="%.17g",
    )
    out = tmp_path / "est.csv"
    assert main(["estimate", str(path), "--arm", arm_file, "-o", str(out)]) == 0
    est = read_csv(str(out))
    obs = ndo.Observer(ndo.TwoLinkArm.default(), 50.0, 1e-3)
    col = lambda a, b: np.column_stack([thin[a], thin[b]])  # noqa: E731
    expect = obs.run(
        col("theta1", "theta2"),
        col("dtheta1", "dtheta2"),
        col("u1", "u2"),
        dt=np.diff(thin["t"], prepend=thin["t"][0]),
    )
    assert np.array_equal(np.column_stack([est["d1_hat"], est["d2_hat"]]), expect)


def test_estimate_with_links_table_and_filter(tmp_path, sim_log):
    links = tmp_path / "links.toml"
    links.write_text(
        "[links]\nm1 = 1.2\nm2 = 0.8\nl1 = 0.3\nlc1 = 0.15\nlc2 = 0.125\n"
        "i1 = 0.009\ni2 = 0.004166666666666667\na1 = 0.005\na2 = 0.005\n"
        '[observer]\nc = 1.0\nmethod = "foh"\n'
    )
    out = tmp_path / "est.csv"
    assert (
        main(
            ["estimate", sim_log, "--arm", str(links), "--filter", "butterworth:50", "-o", str(out)]
        )
        == 0
    )
    assert len(read_csv(str(out))) == 2000


BAD_LOGS = {
    "empty": ("", r"log\.csv: the file is empty"),
    "header only": (
        "t,theta1,theta2,dtheta1,dtheta2,u1,u2\n",
        r"log\.csv:2: the log has a header but no rows",
    ),
    "missing column": (
        "t,theta1,theta2,dtheta1,dtheta2,u1\n0,0,0,0,0,0\n",
        r"log\.csv:1: missing column\(s\) u2",
    ),
    "short row": (
        "t,theta1,theta2,dtheta1,dtheta2,u1,u2\n0,0,0,0,0,0,0\n0.001,0,0,0,0,0\n",
        r"log\.csv:3: short row: 6 fields, the header has 7",
    ),
    "long row": (
        "t,theta1,theta2,dtheta1,dtheta2,u1,u2\n0,0,0,0,0,0,0,9\n",
        r"log\.csv:2: long row: 8 fields",
    ),
    "text cell": (
        "t,theta1,theta2,dtheta1,dtheta2,u1,u2\n0,0,0,0,0,0,0\n0.001,0,zero,0,0,0,0\n",
        r"log\.csv:3:3: theta2 = 'zero' is not a number",
    ),
    "nan cell": (
        "t,theta1,theta2,dtheta1,dtheta2,u1,u2\n0,0,0,0,0,0,0\n0.001,0,0,nan,0,0,0\n",
        r"log\.csv:3:4: dtheta1 = 'nan' is not finite",
    ),
    "duplicated t": (
        "t,theta1,theta2,dtheta1,dtheta2,u1,u2\n0,0,0,0,0,0,0\n0,0,0,0,0,0,0\n",
        r"log\.csv:3:1: t = 0\.0 duplicates the previous t",
    ),
    "decreasing t": (
        "t,theta1,theta2,dtheta1,dtheta2,u1,u2\n0,0,0,0,0,0,0\n0.002,0,0,0,0,0,0\n0.001,0,0,0,0,0,0\n",
        r"log\.csv:4:1: t = 0\.001 is below the previous t = 0\.002",
    ),
    "empty row inside": (
        "t,theta1,theta2,dtheta1,dtheta2,u1,u2\n0,0,0,0,0,0,0\n\n0.001,0,0,0,0,0,0\n",
        r"log\.csv:3: empty row",
    ),
    "duplicate column": (
        "t,theta1,theta2,dtheta1,dtheta2,u1,u2,t\n",
        r"log\.csv:1:8: column 't' appears twice",
    ),
}


@pytest.mark.parametrize("case", sorted(BAD_LOGS))
def test_bad_logs_exit_2_name_the_position_and_write_nothing(tmp_path, capsys, arm_file, case):
    text, pattern = BAD_LOGS[case]
    log = tmp_path / "log.csv"
    log.write_text(text)
    out = tmp_path / "out.csv"
    assert main(["estimate", str(log), "--arm", arm_file, "-o", str(out)]) == 2
    err = capsys.readouterr().err
    import re

    assert re.search(pattern, err), err
    assert not out.exists()
    assert not any(p.name.startswith(".ndo-") for p in tmp_path.iterdir())


def test_a_bad_row_deep_in_a_long_log_leaves_no_output(tmp_path, capsys, arm_file, sim_log):
    lines = Path(sim_log).read_text().splitlines()
    lines[1500] = lines[1500].replace(",", ",x", 1)
    log = tmp_path / "log.csv"
    log.write_text("\n".join(lines) + "\n")
    out = tmp_path / "out.csv"
    assert main(["estimate", str(log), "--arm", arm_file, "-o", str(out)]) == 2
    assert "log.csv:1501:2: theta1 = 'x" in capsys.readouterr().err
    assert not out.exists()


BAD_ARMS = {
    "not positive definite": (
        "[arm]\nj1 = 0.1\nj2 = 0.05\nj3 = 0.02\nx = 0.5\n",
        r"arm\.toml:1:1: \[arm\]: inertia J\(θ\) is not positive definite",
    ),
    "unknown key": (
        "[arm]\nj1 = 0.1\nj2 = 0.01\nj3 = 0.02\nx = 0.01\nmass = 3\n",
        r"arm\.toml:6:1: \[arm\] has unknown key 'mass'",
    ),
    "missing key": (
        "[arm]\nj1 = 0.1\nj2 = 0.01\nx = 0.01\n",
        r"arm\.toml:1:1: \[arm\] is missing the key 'j3'",
    ),
    "wrong type": (
        '[arm]\nj1 = 0.1\nj2 = "0.01"\nj3 = 0.02\nx = 0.01\n',
        r"arm\.toml:3:1: \[arm\] j2 must be a number, got str",
    ),
    "unknown table": (
        "[arm]\nj1 = 0.1\nj2 = 0.01\nj3 = 0.02\nx = 0.01\n[motor]\nk = 1\n",
        r"arm\.toml:6:1: unknown table or key 'motor'",
    ),
    "bad toml": ("[arm]\nj1 = = 0.1\n", r"arm\.toml:2:6: invalid TOML"),
    "both tables": (
        "[arm]\nj1 = 1\nj2 = 0.1\nj3 = 0.2\nx = 0.1\n[links]\nm1 = 1\n",
        r"arm\.toml:6:1: give exactly one of the tables",
    ),
    "bad link": (
        "[links]\nm1 = 1\nm2 = 0\nl1 = 1\nlc1 = 0.5\nlc2 = 0.5\ni1 = 0.1\ni2 = 0.1\n",
        r"arm\.toml:3:1: \[links\]: m2 = 0 is invalid",
    ),
    "bad method": (
        '[arm]\nj1 = 0.1\nj2 = 0.01\nj3 = 0.02\nx = 0.01\n[observer]\nmethod = "fast"\n',
        r"arm\.toml:7:1: \[observer\] method = 'fast'",
    ),
}


@pytest.mark.parametrize("case", sorted(BAD_ARMS))
def test_bad_arm_files_exit_2_and_name_the_position(tmp_path, capsys, sim_log, case):
    text, pattern = BAD_ARMS[case]
    arm = tmp_path / "arm.toml"
    arm.write_text(text)
    out = tmp_path / "out.csv"
    assert main(["estimate", sim_log, "--arm", str(arm), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    import re

    assert re.search(pattern, err), err
    assert not out.exists()


def test_certify_prints_the_certificate_and_designs_a_gain(capsys, arm_file):
    assert main(["certify", "--arm", arm_file, "--dtheta2-max", "2", "--c", "50"]) == 0
    out = capsys.readouterr().out
    assert "c_min" in out and "= 0.06 " in out and "q1" in out and "holds" in out
    assert main(["certify", "--arm", arm_file, "--dtheta2-max", "2", "--rate", "100"]) == 0
    out = capsys.readouterr().out
    c = ndo.design_gain(ndo.TwoLinkArm.default(), 2.0, 100.0)
    assert f"c = {c:.6g}" in out and "= 100 1/s" in out
    assert main(["certify", "--arm", arm_file, "--dtheta2-max", "2000", "--c", "1"]) == 0
    assert "does NOT hold" in capsys.readouterr().out
    with pytest.raises(SystemExit) as e:
        main(["certify", "--arm", arm_file, "--dtheta2-max", "2", "--c", "1", "--rate", "1"])
    assert e.value.code == 2


def test_simulate_writes_an_estimate_input_with_the_truth(tmp_path):
    out = tmp_path / "s.csv"
    assert main(["simulate", "-o", str(out), "--duration", "1", "--load", "0.5:0.1,0"]) == 0
    s = read_csv(str(out))
    for name in ("t", "theta1", "theta2", "dtheta1", "dtheta2", "u1", "u2", "d1", "d2"):
        assert name in s.dtype.names
    assert len(s) == 1000
    late = s["t"] >= 0.6
    early = (s["t"] > 0.3) & (s["t"] < 0.5)
    # the load adds 0.1 N·m to link 1's disturbance from 0.5 s on
    assert s["d1"][late].mean() - s["d1"][early].mean() == pytest.approx(0.1, abs=0.02)


def test_bad_arguments_exit_2(capsys):
    for argv in (["simulate", "--duration", "-1"], ["estimate"], ["simulate", "--load", "x"]):
        with pytest.raises(SystemExit) as e:
            main(argv)
        assert e.value.code == 2
    assert main(["simulate", "--c", "50", "--method", "euler", "--duration", "1"]) == 2
    assert "largest stable h" in capsys.readouterr().err


def test_paper_writes_metrics_figures_and_the_table(tmp_path, capsys):
    out = tmp_path / "paper"
    assert main(["paper", "--out", str(out)]) == 0
    captured = capsys.readouterr()
    metrics = json.loads((out / "metrics.json").read_text())
    s = metrics["scenarios"]["figs_3_6"]
    assert all(link["rms_error_rel"] < 0.05 for link in s["links"])
    ratio = metrics["compensation_ratio"]["c=50, noise-free"]
    assert min(ratio) > 50
    for name in (
        "fig03_04_velocity_friction.png",
        "fig05_06_friction_estimate.png",
        "fig08_position.png",
        "fig09_friction_estimate.png",
        "fig10_velocity.png",
        "fig11_input.png",
        "discretizations.png",
    ):
        assert (out / name).stat().st_size > 10_000, name
    assert "RMS err" in captured.out and "Steady-state error" in captured.out
    assert "[1/4]" in captured.err  # progress


def test_paper_without_matplotlib_still_writes_the_metrics(tmp_path):
    code = (
        "import sys; sys.modules['matplotlib'] = None\n"
        "from ndo.cli import main\n"
        f"sys.exit(main(['paper', '--out', {str(tmp_path)!r}]))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert "pip install 'ndo[plot]'" in out.stderr
    assert os.path.exists(tmp_path / "metrics.json")
    assert not os.path.exists(tmp_path / "fig08_position.png")

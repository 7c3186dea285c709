"""ndo estimate --observer (the momentum observer from the command line, on the UR5 of
example-robot-data, with the settings' sources and errors as for Chen's), and ndo noise."""

from __future__ import annotations

import numpy as np

import ndo
import robot_models
from ndo.cli import main
from ndo.joints import numbered
from robot_models import robot_data_file

UR5 = robot_data_file(robot_models.UR5)
LOAD = 0.8


def _read(path):
    return np.genfromtxt(path, delimiter=",", names=True)


def _columns(table, prefix, n, suffix=""):
    return np.column_stack([table[name] for name in numbered(prefix, n, suffix)])


def _log(tmp_path, capsys):
    log = tmp_path / "log.csv"
    args = ["simulate", "--urdf", UR5, "--duration", "2", "--friction", "none"]
    assert main([*args, "--load", f"1.0:{LOAD}", "-o", str(log)]) == 0, capsys.readouterr().err
    return log


def test_the_momentum_estimate_is_observer_run_and_finds_the_load(tmp_path, capsys):
    log, out = _log(tmp_path, capsys), tmp_path / "d_hat.csv"
    code = main(["estimate", str(log), "--urdf", UR5, "--observer", "momentum", "-o", str(out)])
    assert code == 0, capsys.readouterr().err
    err = capsys.readouterr().err
    assert "observer momentum" in err and "method" not in err.split("\n")[0], err
    logged = _read(log)
    arm = ndo.SerialArm.from_urdf(UR5)
    obs = ndo.Observer(arm, c=ndo.DEFAULT_C, dt=1e-3, observer="momentum")
    expected = obs.run(*(_columns(logged, name, 6) for name in ("theta", "dtheta", "u")))
    d_hat = _columns(_read(out), "d", 6, "_hat")
    np.testing.assert_array_equal(d_hat, expected)
    settled = logged["t"] >= 1.5
    assert np.max(np.abs(d_hat[settled] - LOAD)) < 1e-2 * LOAD
    # Chen's observer stays the default, with the same numbers as before.
    chen = tmp_path / "chen.csv"
    assert main(["estimate", str(log), "--urdf", UR5, "--c", "50", "-o", str(chen)]) == 0
    plain = ndo.Observer(arm, c=50.0, dt=1e-3)
    expected = plain.run(*(_columns(logged, name, 6) for name in ("theta", "dtheta", "u")))
    np.testing.assert_array_equal(_columns(_read(chen), "d", 6, "_hat"), expected)


def test_a_method_given_to_the_momentum_observer_is_refused_at_its_source(tmp_path, capsys):
    log = _log(tmp_path, capsys)
    args = ["estimate", str(log), "--urdf", UR5, "--observer", "momentum", "--method", "zoh"]
    assert main(args) != 0
    err = capsys.readouterr().err
    assert "--method zoh" in err and "momentum observer" in err, err


ARM = "[arm]\nj1 = 1.0\nj2 = 0.2\nj3 = 0.2\nx = 0.1\n[observer]\n"


def test_the_arm_file_can_choose_the_observer(tmp_path, capsys):
    arm_file = tmp_path / "arm.toml"
    arm_file.write_text(ARM + 'observer = "momentum"\nc = 20.0\n')
    log, out = tmp_path / "log.csv", tmp_path / "d.csv"
    assert main(["simulate", "--duration", "1", "-o", str(log)]) == 0, capsys.readouterr().err
    assert main(["estimate", str(log), "--arm", str(arm_file), "-o", str(out)]) == 0, (
        capsys.readouterr().err
    )
    err = capsys.readouterr().err
    assert "observer momentum" in err, err
    arm_file.write_text(ARM + 'observer = "luenberger"\n')
    assert main(["estimate", str(log), "--arm", str(arm_file)]) != 0
    err = capsys.readouterr().err
    assert "observer" in err and "luenberger" in err and "kalman" in err, err
    # The Kalman filter from the file, tuned on the log (ndo.auto); c is then refused.
    arm_file.write_text(ARM + 'observer = "kalman"\n')
    assert main(["estimate", str(log), "--arm", str(arm_file), "-o", str(out)]) == 0
    assert "auto: picked kalman" in capsys.readouterr().err
    arm_file.write_text(ARM + 'observer = "kalman"\nc = 20.0\n')
    assert main(["estimate", str(log), "--arm", str(arm_file), "-o", str(out)]) != 0
    err = capsys.readouterr().err
    assert "[observer] c" in err and "picks its gains from the log" in err, err
    # ndo simulate runs Chen's observer and says so rather than ignore the key.
    arm_file.write_text(ARM + 'observer = "momentum"\n')
    assert main(["simulate", "--arm", str(arm_file), "--duration", "0.1"]) != 0
    assert "ndo simulate runs Chen's observer" in capsys.readouterr().err


def test_ndo_noise_reports_the_simulated_velocity_noise(tmp_path, capsys):
    log = tmp_path / "noisy.csv"
    args = ["simulate", "--duration", "6", "--noise", "0.01,0.05", "--seed", "3", "-o", str(log)]
    assert main(args) == 0, capsys.readouterr().err
    capsys.readouterr()
    arm_file = tmp_path / "arm.toml"
    arm_file.write_text("[arm]\nj1 = 1.0\nj2 = 0.2\nj3 = 0.2\nx = 0.1\n")
    assert main(["noise", str(log), "--arm", str(arm_file)]) == 0, capsys.readouterr().err
    out = capsys.readouterr().out
    lines = [line for line in out.splitlines() if "joint" in line]
    assert len(lines) == 2 and all("white noise" in line for line in lines), out
    sigmas = [float(line.split("σ = ")[1].split()[0]) for line in lines]
    np.testing.assert_allclose(sigmas, (0.01, 0.05), rtol=0.08)


def test_ndo_noise_refuses_a_short_or_irregular_log(tmp_path, capsys):
    arm_file = tmp_path / "arm.toml"
    arm_file.write_text("[arm]\nj1 = 1.0\nj2 = 0.2\nj3 = 0.2\nx = 0.1\n")
    short = tmp_path / "short.csv"
    short.write_text("t,theta1,theta2,dtheta1,dtheta2,u1,u2\n0,0,0,0,0,0,0\n0.001,0,0,0,0,0,0\n")
    assert main(["noise", str(short), "--arm", str(arm_file)]) != 0
    assert "at least 16" in capsys.readouterr().err
    rows = "".join(f"{t},0,0,{np.sin(t)},0,0,0\n" for t in np.cumsum(np.r_[0, [1e-3, 2e-3] * 20]))
    irregular = tmp_path / "irregular.csv"
    irregular.write_text("t,theta1,theta2,dtheta1,dtheta2,u1,u2\n" + rows)
    assert main(["noise", str(irregular), "--arm", str(arm_file)]) != 0
    assert "uniform sample time" in capsys.readouterr().err

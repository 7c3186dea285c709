"""The command line on URDF models: ndo simulate and ndo estimate with --urdf on the UR5 and
the Panda of example-robot-data, and the errors a user meets on the way."""

from __future__ import annotations

import numpy as np
import pytest

import ndo
import robot_models
from ndo.cli import main
from ndo.joints import numbered
from robot_models import robot_data_file

LOAD = 0.8  # N·m on every joint from t = 1 s


UR5 = robot_data_file(robot_models.UR5)
PANDA = robot_data_file(robot_models.PANDA)


def _read(path):
    return np.genfromtxt(path, delimiter=",", names=True)


def _columns(table, prefix, n, suffix=""):
    return np.column_stack([table[name] for name in numbered(prefix, n, suffix)])


@pytest.mark.parametrize(
    ("path", "extra", "n"),
    [(UR5, [], 6), (PANDA, ["--tip", "panda_hand", "--armature", "0.1"], 7)],
    ids=["ur5", "panda"],
)
def test_simulate_then_estimate_finds_the_load(tmp_path, capsys, path, extra, n):
    log, out = tmp_path / "log.csv", tmp_path / "d_hat.csv"
    sim_args = ["simulate", "--urdf", path, *extra, "--duration", "2", "-o", str(log)]
    sim_args += ["--load", f"1.0:{LOAD}", "--friction", "none"]
    assert main(sim_args) == 0, capsys.readouterr().err
    assert main(["estimate", str(log), "--urdf", path, *extra, "-o", str(out)]) == 0, (
        capsys.readouterr().err
    )
    logged, est = _read(log), _read(out)
    assert est.dtype.names == ("t", *numbered("d", n, "_hat"))
    d_hat = _columns(est, "d", n, "_hat")
    # The estimate is the one the simulation's own observer made, to the CSV's digits.
    np.testing.assert_allclose(d_hat, _columns(logged, "d", n, "_hat"), rtol=0, atol=1e-12)
    # And it finds the load: within 1 % once settled (0.5 s after the step).
    d = _columns(logged, "d", n)
    settled = logged["t"] >= 1.5
    assert np.allclose(d[settled], LOAD)
    assert np.max(np.abs(d_hat[settled] - d[settled])) < 1e-2 * LOAD


def test_estimate_output_is_observer_run(tmp_path, capsys):
    log, out = tmp_path / "log.csv", tmp_path / "d_hat.csv"
    assert main(["simulate", "--urdf", UR5, "--duration", "1", "-o", str(log)]) == 0
    assert main(["estimate", str(log), "--urdf", UR5, "-o", str(out)]) == 0
    capsys.readouterr()
    logged = _read(log)
    obs = ndo.Observer(ndo.SerialArm.from_urdf(UR5), c=ndo.DEFAULT_C, dt=1e-3)
    expected = obs.run(
        _columns(logged, "theta", 6), _columns(logged, "dtheta", 6), _columns(logged, "u", 6)
    )
    np.testing.assert_array_equal(_columns(_read(out), "d", 6, "_hat"), expected)


def test_a_log_with_the_wrong_joint_count_is_an_error(tmp_path, capsys):
    log = tmp_path / "log.csv"
    assert main(["simulate", "--urdf", UR5, "--duration", "0.1", "-o", str(log)]) == 0
    capsys.readouterr()
    code = main(["estimate", str(log), "--urdf", PANDA, "--tip", "panda_hand"])
    assert code != 0
    err = capsys.readouterr().err
    assert "theta7" in err
    # And the other way round: a 7-joint log is not silently read as a 6-joint one.
    panda_log = tmp_path / "panda.csv"
    args = ["simulate", "--urdf", PANDA, "--tip", "panda_hand", "--duration", "0.1"]
    assert main([*args, "-o", str(panda_log)]) == 0
    capsys.readouterr()
    assert main(["estimate", str(panda_log), "--urdf", UR5]) != 0
    err = capsys.readouterr().err
    assert "'theta7' is beyond the arm's 6 joints" in err


def test_urdf_errors_name_the_file_and_element(tmp_path, capsys):
    code = main(["simulate", "--urdf", PANDA, "--duration", "0.1"])
    assert code != 0
    err = capsys.readouterr().err
    assert PANDA in err and "panda_hand" in err and "tip" in err
    assert main(["simulate", "--urdf", UR5, "--tip", "nowhere", "--duration", "0.1"]) != 0
    assert '"nowhere"' in capsys.readouterr().err
    assert main(["simulate", "--urdf", UR5, "--armature", "1,2", "--duration", "0.1"]) != 0
    assert "--armature" in capsys.readouterr().err
    assert main(["simulate", "--tip", "tool0", "--duration", "0.1"]) != 0
    assert "--tip needs --urdf" in capsys.readouterr().err
    missing = tmp_path / "missing.urdf"
    assert main(["simulate", "--urdf", str(missing), "--duration", "0.1"]) != 0
    assert "missing.urdf" in capsys.readouterr().err

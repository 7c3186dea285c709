"""ndo.choose_observer, Observer.auto and ndo estimate --observer auto|kalman: the choice
is made from the log alone, and on the MuJoCo two-link logs it comes within 10 % of the
best error any observer reaches at any gain tried, on every joint, at every noise level."""

from __future__ import annotations

import os
import sys

import numpy as np
import pytest

import ndo
from ndo.cli import main
from ndo.joints import numbered

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "benches"))


@pytest.fixture(scope="module")
def two_link():
    import compare_observers as co

    return co, co.two_link_log()


@pytest.mark.parametrize("level", [0, 1, 2])
def test_auto_is_within_ten_percent_of_the_best_on_the_two_link_logs(two_link, level):
    import auto_choice

    _co, log = two_link
    case = auto_choice.case(log, 0, level)
    # Measured: 0.91/1.07 (no noise), 0.89/0.93 (0.01 rad/s), 0.93/0.94 (0.05 rad/s); on
    # the noisy logs auto picks the filter measuring θ (exact in these logs).
    assert max(case["ratio"]) <= 1.10, (case["ratio"], case["picked"], case["settings"])


def test_choose_reads_the_log_and_builds_what_it_reports(two_link):
    co, log = two_link
    rng = np.random.default_rng(8)
    dtheta = log.dtheta + rng.normal(0.0, 0.01, log.dtheta.shape)
    choice = ndo.choose_observer(log.arm, log.theta, dtheta, log.u, co.DT)
    assert choice.observer in ("kalman", "momentum", "chen")
    assert set(choice.scores) == set(ndo.auto.FAMILIES)
    # θ is exact and θ̇ noisy: the filter measuring θ too wins.
    assert choice.family == "kalman_position" and "angle noise" in choice.explain()
    assert choice.settings["position_noise"] is not None
    assert choice.noise.sigma == pytest.approx([0.01, 0.01], rel=0.1)
    text = choice.explain()
    assert f"picked {choice.family}" in text and "velocity noise" in text
    # Observer.auto with the log is the same observer, estimate for estimate.
    auto = ndo.Observer.auto(log.arm, co.DT, log=(log.theta, dtheta, log.u))
    built = choice.build(log.arm, co.DT)
    assert auto.observer == built.observer
    np.testing.assert_array_equal(
        auto.run(log.theta, dtheta, log.u), built.run(log.theta, dtheta, log.u)
    )
    # Exact velocities: the angles tell nothing more, and the filter measuring them is
    # not a candidate.
    clean = ndo.choose_observer(log.arm, log.theta, log.dtheta, log.u, co.DT)
    assert "kalman_position" not in clean.scores
    # Only the Kalman family, when asked.
    kalman = ndo.choose_observer(log.arm, log.theta, dtheta, log.u, co.DT, families=("kalman",))
    assert kalman.observer == "kalman" and list(kalman.scores) == ["kalman"]


def test_auto_without_a_log_is_the_kalman_filter_told_the_noise():
    arm = ndo.TwoLinkArm.default()
    obs = ndo.Observer.auto(arm, 1e-3, noise=[0.01, 0.02], u_max=[5.0, 5.0])
    assert obs.observer == "kalman" and obs.velocity_noise == (0.01, 0.02)
    assert obs.disturbance_rate == (ndo.auto.DEFAULT_RATE,) * 2
    with pytest.raises(ndo.NdoError, match="noise"):
        ndo.Observer.auto(arm, 1e-3)
    with pytest.raises(ndo.NdoError, match="families"):
        ndo.choose_observer(
            arm,
            np.zeros((200, 2)),
            np.zeros((200, 2)),
            np.zeros((200, 2)),
            1e-3,
            families=("luenberger",),
        )
    with pytest.raises(ndo.InputError, match="theta"):
        ndo.choose_observer(arm, np.zeros((10, 2)), np.zeros((10, 2)), np.zeros((10, 2)), 1e-3)


def _read(path):
    return np.genfromtxt(path, delimiter=",", names=True)


def test_the_command_line_prints_its_choice_and_runs_it(tmp_path, capsys):
    import robot_models

    ur5 = robot_models.robot_data_file(robot_models.UR5)
    log = tmp_path / "log.csv"
    args = ["simulate", "--urdf", ur5, "--duration", "2", "--load", "1.0:0.8", "-o", str(log)]
    assert main(args) == 0, capsys.readouterr().err
    capsys.readouterr()
    out = tmp_path / "d_hat.csv"
    code = main(["estimate", str(log), "--urdf", ur5, "--observer", "auto", "-o", str(out)])
    err = capsys.readouterr().err
    assert code == 0, err
    assert "auto: velocity noise" in err and "picked" in err, err
    logged = _read(log)
    columns = [
        np.column_stack([logged[c] for c in numbered(name, 6)]) for name in ("theta", "dtheta", "u")
    ]
    arm = ndo.SerialArm.from_urdf(ur5)
    choice = ndo.choose_observer(arm, *columns, 1e-3)
    assert f"picked {choice.family}" in err
    expected = choice.build(arm, 1e-3).run(*columns)
    d_hat = np.column_stack([_read(out)[c] for c in numbered("d", 6, "_hat")])
    # The CSV holds 17 significant digits of every estimate.
    np.testing.assert_allclose(d_hat, expected, rtol=1e-15, atol=0)
    # Its gains come from the log: --c is refused at its source.
    bad = ["estimate", str(log), "--urdf", ur5, "--observer", "kalman", "--c", "5"]
    assert main([*bad, "-o", str(out)]) != 0
    err = capsys.readouterr().err
    assert "--c" in err and "picks its gains from the log" in err, err
    # ndo compare: every observer, scored against the log's truth columns.
    table = tmp_path / "table.md"
    figure = tmp_path / "compare.png"
    args = ["compare", str(log), "--urdf", ur5, "--c", "50", "-o", str(table)]
    assert main([*args, "--figure", str(figure)]) == 0, capsys.readouterr().err
    text = table.read_text()
    assert "RMS(d − d̂)" in text and f"auto picked {choice.family}" in text, text
    assert text.count("\n| ") == 7, text  # the header and 4 tuned + 2 at c = 50
    assert figure.stat().st_size > 10_000
    truth = np.column_stack([logged[c] for c in numbered("d", 6)])
    skip = len(truth) // 10
    rms = np.sqrt(np.mean((expected[skip:] - truth[skip:]) ** 2, axis=0))
    picked = next(line for line in text.splitlines() if "picked)" in line)
    assert f"{rms[0]:.4g}" in picked, (picked, rms)

"""The observer's guard and its health record on the command line: settings
from the arm file and from flags (and where each came from), a rejected row
reported at its line and column or held, and the summary after the run."""

import re

import numpy as np
import pytest

import ndo
from ndo import armfile
from ndo.cli import build_parser, main
from ndo.errors import FileError
from ndo.settings import ObserverSettings

NAMES = ("t", "theta1", "theta2", "dtheta1", "dtheta2", "u1", "u2")
ARM = (
    "[arm]\nj1 = 0.12966666666666665\nj2 = 0.016666666666666666\n"
    "j3 = 0.021666666666666667\nx = 0.03\n"
)


def write_log(path, rows=500, spikes=()):
    """A smooth log at 1 kHz; spikes are (row, column, value) to set."""
    t = np.arange(rows) * 1e-3
    data = np.column_stack(
        [t, np.sin(t), np.cos(t), np.cos(t), -np.sin(t), 0.5 * np.sin(3 * t), np.zeros(rows)]
    )
    for row, name, value in spikes:
        data[row, NAMES.index(name)] = value
    with open(path, "w") as f:
        f.write(",".join(NAMES) + "\n")
        np.savetxt(f, data, delimiter=",", fmt="%.17g")
    return str(path)


def arm_with(tmp_path, *observer):
    path = tmp_path / "arm.toml"
    path.write_text(ARM + "[observer]\n" + "".join(line + "\n" for line in observer))
    return str(path)


def estimate(capsys, log, arm, *flags, out=None):
    argv = ["estimate", log, "--arm", arm, *flags]
    if out is not None:
        argv += ["-o", str(out)]
    status = main(argv)
    return status, capsys.readouterr()


def settings_line(err):
    return err.splitlines()[0]


def health_line(err):
    return next(line for line in err.splitlines() if " accepted, " in line)


# --- where the settings come from -------------------------------------------------------


def test_observer_keys_set_the_guard_and_the_summary_names_their_source(tmp_path, capsys):
    arm = arm_with(tmp_path, "c = 5", "u_max = [2, inf]", "dtheta_max = 3", 'on_fault = "hold"')
    status, captured = estimate(capsys, write_log(tmp_path / "log.csv"), arm)
    assert status == 0
    assert settings_line(captured.err) == (
        f"ndo estimate: c = 5 ({arm} [observer]), method foh (default), "
        f"dtheta_max = 3, u_max = [2, inf], on_fault hold ({arm} [observer])"
    )


def test_flags_override_the_file(tmp_path, capsys):
    arm = arm_with(tmp_path, "c = 5", "u_max = 2", "dt_ratio_max = 3", 'on_fault = "hold"')
    log = write_log(tmp_path / "log.csv")
    flags = ["--c", "7", "--u-max", "20,10", "--on-fault", "raise", "--dtheta-max", "inf"]
    status, captured = estimate(capsys, log, arm, *flags)
    assert status == 0
    line = settings_line(captured.err)
    assert line.startswith("ndo estimate: c = 7 (--c), method foh (default), ")
    assert "dtheta_max = inf (--dtheta-max)" in line
    assert "u_max = [20, 10] (--u-max)" in line
    assert f"dt_ratio_max = 3 ({arm} [observer])" in line
    assert line.endswith("on_fault raise (--on-fault)")


def test_without_a_guard_the_summary_says_so(tmp_path, capsys):
    status, captured = estimate(capsys, write_log(tmp_path / "log.csv"), arm_with(tmp_path))
    assert status == 0
    assert settings_line(captured.err).endswith("on_fault raise (default); no guard limits")


@pytest.mark.parametrize(
    "text, value", [("10", (10.0, 10.0)), ("10,5", (10.0, 5.0)), ("inf,2", (np.inf, 2.0))]
)
def test_per_joint_flags_take_one_number_or_two(text, value):
    # How many values a flag needs is the arm's joint count, known once the
    # arm is read: here the two-link arm's.
    args = build_parser().parse_args(["estimate", "log.csv", "--arm", "a.toml", "--u-max", text])
    arm_file = armfile.ArmFile("a.toml", ndo.TwoLinkArm.default())
    assert ObserverSettings.resolve(args, arm_file).u_max.value == value


@pytest.mark.parametrize("text", ["ten", "", "1,,2"])
def test_bad_per_joint_flags_are_usage_errors(text, capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["estimate", "log.csv", "--arm", "a.toml", "--dtheta-max", text])
    assert exit_.value.code == 2
    assert "--dtheta-max" in capsys.readouterr().err


def test_a_per_joint_flag_needs_one_value_or_one_per_joint_of_the_arm(tmp_path, capsys):
    log = write_log(tmp_path / "log.csv")
    status, captured = estimate(capsys, log, arm_with(tmp_path), "--dtheta-max", "1,2,3")
    assert status == 2
    assert captured.err == (
        "ndo estimate: error: --dtheta-max 1,2,3: 3 values given for an arm of 2 joints: "
        "give one (for every joint) or 2, one per joint\n"
    )


BAD_KEYS = {
    "list length": ("u_max = [1, 2, 3]", r"arm\.toml:7:1: \[observer\] u_max must list 2 numbers"),
    "list entry": (
        'dtheta_max = [1, "x"]',
        r"arm\.toml:7:1: \[observer\] dtheta_max must be a number, got str 'x'",
    ),
    "ratio type": ('dt_ratio_max = "3"', r"arm\.toml:7:1: \[observer\] dt_ratio_max must be a"),
    "policy": ('on_fault = "ignore"', r"arm\.toml:7:1: \[observer\] on_fault = 'ignore' must"),
    "unknown": ("saturation = 1", r"arm\.toml:7:1: \[observer\] has unknown key 'saturation'"),
}


@pytest.mark.parametrize("case", sorted(BAD_KEYS))
def test_bad_observer_keys_are_located(tmp_path, capsys, case):
    key, pattern = BAD_KEYS[case]
    status, captured = estimate(capsys, write_log(tmp_path / "log.csv"), arm_with(tmp_path, key))
    assert status == 2 and re.search(pattern, captured.err), captured.err


def test_the_arm_file_gives_each_setting_with_its_position(tmp_path):
    spec = armfile.load(arm_with(tmp_path, "c = 2", "u_max = [1, inf]", "dt_ratio_max = 4"))
    assert spec.c == 2.0 and spec.method is None
    assert spec.observer["u_max"] == armfile.KeyValue((1.0, np.inf), 8, 1)
    assert spec.observer["dt_ratio_max"].value == 4.0


# --- a rejected row -----------------------------------------------------------------------


REJECTED = {
    # flags, spikes, the message's position and text
    "u": (
        ["--u-max", "5"],
        [(100, "u1", 9.0)],
        "log.csv:102:6: u1 = 9 is beyond u_max = 5: row rejected (u_max from --u-max;",
    ),
    "dtheta": (
        ["--dtheta-max", "inf,4"],
        [(250, "dtheta2", -7.5)],
        "log.csv:252:5: dtheta2 = -7.5 is beyond dtheta_max = [inf, 4]: row rejected",
    ),
    "step": (
        ["--dt-ratio-max", "3"],
        [(i, "t", 0.05 + i * 1e-3) for i in range(300, 500)],
        "log.csv:302:1: t steps by 0.051 s here, more than 3 times away from the nominal h = 0.001",
    ),
}


@pytest.mark.parametrize("case", sorted(REJECTED))
def test_a_rejected_row_is_an_error_at_its_line_and_column(tmp_path, capsys, case):
    flags, spikes, message = REJECTED[case]
    log = write_log(tmp_path / "log.csv", spikes=spikes)
    out = tmp_path / "out.csv"
    status, captured = estimate(
        capsys, log, arm_with(tmp_path), *flags, "--chunk-rows", "64", out=out
    )
    assert status == 2
    assert message in captured.err, captured.err
    assert not out.exists()


@pytest.mark.parametrize("case", sorted(REJECTED))
def test_on_fault_hold_completes_and_counts_the_held_rows(tmp_path, capsys, case):
    flags, spikes, _ = REJECTED[case]
    log = write_log(tmp_path / "log.csv", spikes=spikes)
    out = tmp_path / "out.csv"
    status, captured = estimate(
        capsys, log, arm_with(tmp_path), *flags, "--on-fault", "hold", out=out
    )
    assert status == 0, captured.err
    health = health_line(captured.err)
    assert health.startswith("ndo estimate: 500 rows: 499 accepted, 1 rejected, 1 held, ")
    assert "last fault: " in health
    assert len(np.loadtxt(out, delimiter=",", skiprows=1)) == 500


def test_the_health_line_reports_the_counts_and_the_jitter_of_t(tmp_path, capsys):
    status, captured = estimate(capsys, write_log(tmp_path / "log.csv"), arm_with(tmp_path))
    assert status == 0
    assert re.fullmatch(
        r"ndo estimate: 500 rows: 500 accepted, 0 rejected, 0 held, 0 uncertified; "
        r"t steps from 0\.001 to 0\.001 s \(uniform\), nominal h = 0\.001 s; "
        r"max λ\(L\)·h = 2\.\d+",
        health_line(captured.err),
    ), captured.err


def test_quiet_prints_nothing_but_errors(tmp_path, capsys):
    log = write_log(tmp_path / "log.csv", spikes=[(100, "u1", 9.0)])
    arm = arm_with(tmp_path)
    out = tmp_path / "out.csv"
    status, captured = estimate(
        capsys, log, arm, "-q", "--u-max", "5", "--on-fault", "hold", out=out
    )
    assert (status, captured.err, captured.out) == (0, "", "")
    status, captured = estimate(capsys, log, arm, "--quiet", "--u-max", "5", out=out)
    assert status == 2
    assert captured.err.startswith("ndo estimate: error: ") and captured.err.count("\n") == 1


def test_the_command_lines_file_error_is_an_ndo_error():
    err = FileError("log.csv", 3, 2, "theta1 = 'x' is not a number")
    assert isinstance(err, ndo.NdoError) and isinstance(err, ValueError)
    assert (err.path, err.line, err.column) == ("log.csv", 3, 2)
    assert str(err) == "log.csv:3:2: theta1 = 'x' is not a number"

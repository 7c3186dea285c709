"""The command line's per-joint values, log columns and output columns follow
the arm's joint count n, here n = 3, at the level of the functions that read n
(an arm object with dof = 3 is all they need). tests/test_cli_serial.py runs
the commands on a three-joint arm file end to end."""

import argparse
import re
from dataclasses import dataclass

import numpy as np
import pytest

import ndo
from ndo import armfile, cli
from ndo.armfile import ArmFile
from ndo.errors import FileError, OptionError
from ndo.joints import joint_count, numbered, parse_numbers, per_joint
from ndo.logio import LogReader, estimate_columns, required_columns
from ndo.settings import ObserverSettings
from ndo.spool import ColumnSpool


@dataclass(frozen=True)
class ThreeJoints:
    """All the command line asks of an arm before it runs a model: dof."""

    dof: int = 3


def test_the_joint_count_is_the_arms_dof():
    assert joint_count(ThreeJoints()) == 3
    assert joint_count(ndo.TwoLinkArm.default()) == 2
    assert joint_count(ndo.TwoLinkArm.default()) == ndo.Observer(ndo.TwoLinkArm.default()).dof
    with pytest.raises(TypeError, match=r"arm: .* \(dof = None\)"):
        joint_count(object())


@pytest.mark.parametrize(
    "text, values",
    [("10", (10.0,) * 3), ("1,2,3", (1.0, 2.0, 3.0)), ("inf,2,inf", (np.inf, 2.0, np.inf))],
)
def test_a_per_joint_value_is_one_for_every_joint_or_one_per_joint(text, values):
    assert per_joint(parse_numbers(text), 3) == values


@pytest.mark.parametrize("text, count", [("1,2", 2), ("1,2,3,4", 4)])
def test_another_count_is_an_error_naming_the_count_and_n(text, count):
    with pytest.raises(ValueError) as err:
        per_joint(parse_numbers(text), 3)
    assert str(err.value) == (
        f"{count} values given for an arm of 3 joints: give one (for every joint) or 3, "
        "one per joint"
    )


@pytest.mark.parametrize("text, what", [("1,x,3", "'x' is not a number"), ("1,,3", "empty")])
def test_a_per_joint_value_that_is_not_numbers_names_the_text(text, what):
    with pytest.raises(ValueError, match=re.escape(repr(text)) + ".*" + what):
        parse_numbers(text)


def settings_for(n_joints_arm, *flags):
    args = cli.build_parser().parse_args(["estimate", "log.csv", "--arm", "a.toml", *flags])
    return ObserverSettings.resolve(args, ArmFile("a.toml", n_joints_arm))


def test_guard_flags_resolve_for_three_joints():
    settings = settings_for(ThreeJoints(), "--u-max", "20", "--dtheta-max", "1,inf,3")
    assert settings.u_max.value == (20.0, 20.0, 20.0)
    assert settings.dtheta_max.value == (1.0, np.inf, 3.0)
    assert settings.u_max.flag == "--u-max"


@pytest.mark.parametrize("flag", ["--u-max", "--dtheta-max"])
def test_a_guard_flag_with_two_values_for_three_joints_names_the_flag(flag):
    with pytest.raises(OptionError) as err:
        settings_for(ThreeJoints(), flag, "20,10")
    assert str(err.value) == (
        f"{flag} 20,10: 2 values given for an arm of 3 joints: give one (for every joint) or "
        "3, one per joint"
    )


def test_the_arm_files_per_joint_keys_follow_the_arms_joints(tmp_path):
    text = "[observer]\nu_max = [1, 2, 3]\ndtheta_max = [1, 2]\n"
    loc = armfile._Locator(text)
    assert armfile._per_joint("a.toml", loc, "u_max", [1, 2, 3], 3) == (1.0, 2.0, 3.0)
    assert armfile._per_joint("a.toml", loc, "u_max", 4, 3) == (4.0, 4.0, 4.0)
    with pytest.raises(FileError) as err:
        armfile._per_joint("a.toml", loc, "dtheta_max", [1, 2], 3)
    assert str(err.value) == (
        "a.toml:3:1: [observer] dtheta_max must list 3 numbers (one per joint: the arm has "
        "3 joints) or be one number for every joint, got a list of 2"
    )


# --- the log ------------------------------------------------------------------------------


def write_three_joint_log(path, names=None, rows=5):
    names = names or [*required_columns(3), "note"]
    data = np.arange(rows * len(names), dtype=float).reshape(rows, len(names))
    data[:, names.index("t")] = np.arange(rows) * 1e-3
    with open(path, "w") as f:
        f.write(",".join(names) + "\n")
        np.savetxt(f, data, delimiter=",", fmt="%.17g")
    return data


def test_the_required_columns_of_three_joints():
    assert required_columns(3) == (
        "t",
        "theta1",
        "theta2",
        "theta3",
        "dtheta1",
        "dtheta2",
        "dtheta3",
        "u1",
        "u2",
        "u3",
    )
    assert estimate_columns(3) == ("t", "d1_hat", "d2_hat", "d3_hat")
    assert required_columns(2) == ("t", "theta1", "theta2", "dtheta1", "dtheta2", "u1", "u2")


def test_a_three_joint_log_is_read_by_name_whatever_the_column_order(tmp_path):
    path = tmp_path / "log.csv"
    # Columns shuffled, with an extra one, which is ignored.
    names = ["u3", "t", "note", *numbered("dtheta", 3), "u1", *numbered("theta", 3), "u2"]
    data = write_three_joint_log(path, names)
    column = {name: data[:, i] for i, name in enumerate(names)}
    with LogReader(str(path), joints=3) as reader:
        (chunk,) = list(reader.chunks())
    assert chunk.joints == 3
    np.testing.assert_array_equal(chunk.t, column["t"])
    for i in range(3):
        np.testing.assert_array_equal(chunk.theta[:, i], column[f"theta{i + 1}"])
        np.testing.assert_array_equal(chunk.dtheta[:, i], column[f"dtheta{i + 1}"])
        np.testing.assert_array_equal(chunk.u[:, i], column[f"u{i + 1}"])


def test_a_three_joint_log_without_a_joints_column_names_it_and_n(tmp_path):
    path = tmp_path / "log.csv"
    write_three_joint_log(path, [c for c in required_columns(3) if c != "dtheta3"])
    with pytest.raises(FileError) as err:
        LogReader(str(path), joints=3)
    assert str(err.value) == (
        f"{path}:1: missing column(s) dtheta3; for an arm of 3 joints the header must name "
        "t, theta1, theta2, theta3, dtheta1, dtheta2, dtheta3, u1, u2, u3"
    )


def test_a_two_joint_log_is_not_enough_for_three_joints(tmp_path):
    path = tmp_path / "log.csv"
    write_three_joint_log(path, list(required_columns(2)))
    with pytest.raises(FileError, match=r":1: missing column\(s\) theta3, dtheta3, u3; for an"):
        LogReader(str(path), joints=3)


def test_the_spool_keeps_three_joints_columns(tmp_path):
    path = tmp_path / "log.csv"
    write_three_joint_log(path, rows=7)
    with LogReader(str(path), joints=3) as reader, ColumnSpool(3) as spool:
        stored = [chunk.data.copy() for chunk in reader.chunks()]
        for data in stored:
            spool.append(data)
        back = [chunk for chunk in spool.chunks(3)]
        with pytest.raises(ValueError, match=r"data: expected 10 columns, got shape \(2, 7\)"):
            spool.append(np.zeros((2, 7)))
    assert [len(c) for c in back] == [3, 3, 1]
    np.testing.assert_array_equal(np.vstack([c.data for c in back]), np.vstack(stored))
    assert back[0].theta.shape == back[0].dtheta.shape == back[0].u.shape == (3, 3)


# --- ndo simulate's per-joint options -----------------------------------------------------


def test_a_load_takes_one_torque_or_one_per_joint():
    load = cli._load("0.5:2:0.1,0.2,0.3")
    assert (load.start, load.end, load.torque) == (0.5, 2.0, (0.1, 0.2, 0.3))
    assert cli._load("1:0.1").torque == (0.1,)
    with pytest.raises(OptionError) as err:
        cli._load("1:0.1,0.2").step(3)
    assert str(err.value) == (
        "--load 1:0.1,0.2: 2 values given for an arm of 3 joints: give one (for every joint) "
        "or 3, one per joint"
    )
    with pytest.raises(argparse.ArgumentTypeError, match=r"--load '1:2:3:0\.1'"):
        cli._load("1:2:3:0.1")


def test_the_two_link_load_step_is_built_from_one_torque_or_two():
    # (LoadStep has no ==; its repr shows every field.)
    assert repr(cli._load("0.5:0.1").step(2)) == "LoadStep(torque=(0.1, 0.1), start=0.5, end=inf)"
    assert repr(cli._load("0:1:0.1,0").step(2)) == "LoadStep(torque=(0.1, 0.0), start=0.0, end=1.0)"


def test_amplitude_and_period_take_one_value_or_one_per_joint():
    assert cli._per_joint_option("--amplitude", (0.2,), cli.DEFAULT_AMPLITUDE, 3) == (0.2,) * 3
    assert cli._per_joint_option("--period", (1.0, 2.0, 3.0), cli.DEFAULT_PERIOD, 3) == (
        1.0,
        2.0,
        3.0,
    )
    with pytest.raises(OptionError) as err:
        cli._per_joint_option("--period", (1.0, 2.0), cli.DEFAULT_PERIOD, 3)
    assert str(err.value).startswith("--period 1 2: 2 values given for an arm of 3 joints")
    with pytest.raises(OptionError) as err:
        cli._per_joint_option("--amplitude", None, cli.DEFAULT_AMPLITUDE, 3)
    assert str(err.value).startswith("--amplitude 0.5 0.3 (the default): 2 values given")


def test_the_simulation_columns_of_three_joints():
    assert cli.simulation_columns(3) == [
        "t",
        *numbered("theta", 3),
        *numbered("dtheta", 3),
        *numbered("u", 3),
        *numbered("d", 3),
        *numbered("d", 3, "_hat"),
        *numbered("theta", 3, "_ref"),
        *numbered("dtheta", 3, "_true"),
    ]
    assert ",".join(cli.simulation_columns(2)) == (
        "t,theta1,theta2,dtheta1,dtheta2,u1,u2,d1,d2,d1_hat,d2_hat,"
        "theta1_ref,theta2_ref,dtheta1_true,dtheta2_true"
    )


# --- what only the two-link arm has -------------------------------------------------------


def test_certify_refuses_three_joints_clearly(monkeypatch, capsys):
    # A user's own arm class is neither the paper's two-link arm nor a SerialArm, whose
    # geometry the region certificate's bounds come from.
    monkeypatch.setattr(armfile, "load", lambda path: ArmFile(path, ThreeJoints()))
    assert main_certify("three.toml") == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err == (
        "ndo certify: error: three.toml: the certificate is the paper's bound (eqs. 17, 23-29) "
        "for a two-link arm or the region certificate of a SerialArm; this arm has 3 joints\n"
    )


def main_certify(path):
    return cli.main(["certify", "--arm", path, "--dtheta2-max", "1", "--c", "5"])

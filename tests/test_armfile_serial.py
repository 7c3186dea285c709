"""The arm file's [serial] table: a serial chain in URDF's terms, read into an ndo.SerialArm,
and every mistake in it reported at its line, column, joint and key."""

import math
import pathlib

import numpy as np
import pytest

import ndo
from ndo import armfile
from ndo.cli import main
from ndo.errors import FileError

EXAMPLE = pathlib.Path(__file__).parent.parent / "examples" / "three_joint.toml"

# Line numbers matter: the messages below name them.
SERIAL = """\
[serial]
gravity = [0.0, 0.0, -9.81]

[[serial.joint]]
axis = [0, 0, 1]
xyz = [0, 0, 0.1]
mass = 3.0
com = [0, 0, 0.1]
inertia = [0.0127, 0, 0, 0.0127, 0, 0.0054]

[[serial.joint]]
name = "shoulder"
axis = [0, 1, 0]
xyz = [0, 0, 0.2]
mass = 2.0
com = [0.175, 0, 0]
inertia = { ixx = 0.0012, iyy = 0.021017, izz = 0.021017 }
lower = -2.0
upper = 2.0

[[serial.joint]]
type = "prismatic"
axis = [1, 0, 0]
xyz = [0.35, 0, 0]
mass = 1.0
com = [0.15, 0, 0]
inertia = [[0.000417, 0, 0], [0, 0.007708, 0], [0, 0, 0.007708]]
armature = 0.5
"""


def the_arm() -> ndo.SerialArm:
    """SERIAL's arm, built directly."""
    return ndo.SerialArm(
        [[0, 0, 1], [0, 1, 0], [1, 0, 0]],
        [[0, 0, 0.1], [0, 0, 0.2], [0.35, 0, 0]],
        np.zeros((3, 3)),
        [3.0, 2.0, 1.0],
        [[0, 0, 0.1], [0.175, 0, 0], [0.15, 0, 0]],
        [
            [0.0127, 0, 0, 0.0127, 0, 0.0054],
            [0.0012, 0, 0, 0.021017, 0, 0.021017],
            [0.000417, 0, 0, 0.007708, 0, 0.007708],
        ],
        joint_type=["revolute", "revolute", "prismatic"],
        gravity=[0.0, 0.0, -9.81],
        armature=[0.0, 0.0, 0.5],
        lower=[-math.inf, -2.0, -math.inf],
        upper=[math.inf, 2.0, math.inf],
    )


def load(tmp_path, text: str) -> armfile.ArmFile:
    path = tmp_path / "arm.toml"
    path.write_text(text, encoding="utf-8")
    return armfile.load(str(path))


def test_a_serial_table_is_the_serial_arm_it_describes(tmp_path):
    spec = load(tmp_path, SERIAL)
    assert isinstance(spec.arm, ndo.SerialArm)
    assert spec.arm == the_arm()
    assert spec.arm.joint_type == ["revolute", "revolute", "prismatic"]
    np.testing.assert_array_equal(spec.arm.limits[1], [-2.0, 2.0, math.inf, math.inf])
    assert spec.observer == {}


def test_the_three_forms_of_an_inertia_and_the_defaults_are_the_same_arm(tmp_path):
    six = SERIAL.replace(
        "inertia = { ixx = 0.0012, iyy = 0.021017, izz = 0.021017 }",
        "inertia = [0.0012, 0, 0, 0.021017, 0, 0.021017]",
    ).replace(
        "inertia = [[0.000417, 0, 0], [0, 0.007708, 0], [0, 0, 0.007708]]",
        "inertia = { ixx = 0.000417, ixy = 0, ixz = 0.0, iyy = 0.007708, iyz = 0, izz = 0.007708 }",
    )
    # Explicit defaults: gravity, type, rpy, armature, infinite limits.
    explicit = six.replace("[serial]\ngravity = [0.0, 0.0, -9.81]\n", "[serial]\n").replace(
        "[[serial.joint]]\naxis = [0, 0, 1]\n",
        '[[serial.joint]]\ntype = "revolute"\naxis = [0, 0, 1]\nrpy = [0, 0, 0]\n'
        "armature = 0\nlower = -inf\nupper = inf\nvelocity = inf\neffort = inf\n",
    )
    assert load(tmp_path, six).arm == the_arm()
    assert load(tmp_path, explicit).arm == the_arm()


def test_a_continuous_joint_is_a_revolute_joint_without_position_limits(tmp_path):
    text = SERIAL.replace(
        "[[serial.joint]]\naxis = [0, 0, 1]\n",
        '[[serial.joint]]\ntype = "continuous"\naxis = [0, 0, 1]\nvelocity = 3.0\n',
    )
    arm = load(tmp_path, text).arm
    assert arm.joint_type[0] == "revolute"
    np.testing.assert_array_equal(arm.limits[0], [-math.inf, math.inf, 3.0, math.inf])


def test_the_example_is_a_physical_three_joint_arm():
    spec = armfile.load(str(EXAMPLE))
    arm = spec.arm
    assert isinstance(arm, ndo.SerialArm) and arm.dof == 3
    assert (spec.c, spec.method) == (50.0, "foh")
    # Spatial: the first axis is vertical, the others horizontal, under gravity along -z.
    np.testing.assert_array_equal(arm.gravity, [0.0, 0.0, -9.81])
    for inertia in arm.body_inertia:
        moments = np.linalg.eigvalsh(inertia)
        assert moments.min() > 0 and moments[0] + moments[1] >= moments[2]
    q = np.array([0.3, -0.4, 0.8])
    assert np.abs(arm.gravity_torque(q)[1:]).min() > 1.0  # the pitch joints carry weight
    assert arm.gravity_torque(q)[0] == pytest.approx(0.0, abs=1e-12)  # the yaw does not
    lower, upper = arm.inertia_bounds
    assert 0 < lower < upper < 1.0


def test_observer_keys_list_one_number_per_joint_of_a_serial_arm(tmp_path):
    spec = load(tmp_path, SERIAL + "\n[observer]\nc = 20\nu_max = [80, 60, 30]\n")
    assert spec.c == 20.0
    assert spec.observer["u_max"].value == (80.0, 60.0, 30.0)
    with pytest.raises(FileError) as err:
        load(tmp_path, SERIAL + "\n[observer]\ndtheta_max = [1, 2]\n")
    assert err.value.message.startswith("[observer] dtheta_max must list 3 numbers")
    assert (err.value.line, err.value.column) == (31, 1)


# Each case: (the line of SERIAL to replace, its replacement, the error after "arm.toml:").
BAD = {
    "unknown key": (
        "armature = 0.5",
        "armatur = 0.5",
        "28:1: [[serial.joint]] 3: unknown key "
        "'armatur': did you mean 'armature'? (expected name, type, axis, xyz, rpy, "
        "mass, com, inertia, armature, lower, upper, velocity, effort)",
    ),
    "URDF's origin": (
        'name = "shoulder"',
        'name = "shoulder"\norigin = { xyz = [0, 0, 0.2] }',
        "13:1: [[serial.joint]] 2 ('shoulder'): unknown key 'origin': URDF's "
        "<origin xyz rpy> is the joint's keys xyz and rpy (expected name, type, "
        "axis, xyz, rpy, mass, com, inertia, armature, lower, upper, velocity, "
        "effort)",
    ),
    "missing key": ("mass = 1.0", "", "21:1: [[serial.joint]] 3: missing the key 'mass'"),
    "wrong type": (
        "mass = 3.0",
        'mass = "3"',
        "7:1: [[serial.joint]] 1: mass must be a number, got str '3'",
    ),
    "short vector": (
        "axis = [0, 1, 0]",
        "axis = [0, 1]",
        "13:1: [[serial.joint]] 2 ('shoulder'): axis must be a list of 3 numbers "
        "(x, y, z; any length but 0), got a list of 2: [0, 1]",
    ),
    "bad type": (
        'type = "prismatic"',
        'type = "hinge"',
        "22:1: [[serial.joint]] 3: type = 'hinge' is not a joint ndo models: expected "
        "one of 'revolute', 'continuous', 'prismatic'",
    ),
    "fixed joint": (
        'type = "prismatic"',
        'type = "fixed"',
        "22:1: [[serial.joint]] 3: type = 'fixed' is not a joint ndo models: a fixed "
        "joint moves nothing: add its body's mass and inertia to the body before it",
    ),
    "continuous with limits": (
        'name = "shoulder"',
        'name = "shoulder"\ntype = "continuous"',
        "19:1: [[serial.joint]] 2 ('shoulder'): a continuous joint has no "
        'position limits, so no lower: use type = "revolute" for a '
        "joint with lower and upper",
    ),
    "bad inertia form": (
        "inertia = [0.0127, 0, 0, 0.0127, 0, 0.0054]",
        "inertia = [0.0127, 0.0127, 0.0054]",
        "9:1: [[serial.joint]] 1: inertia must be six numbers [ixx, ixy, ixz, "
        "iyy, iyz, izz] (URDF's order), a table { ixx = ..., iyy = ..., izz = "
        "... } or a 3×3 list (kg·m², about the centre of mass), got a list of "
        "3: [0.0127, 0.0127, 0.0054]",
    ),
    "inertia table key": (
        "inertia = { ixx = 0.0012, iyy",
        "inertia = { ixx = 0.0012, Iyy",
        "17:1: [[serial.joint]] 2 ('shoulder'): inertia has unknown key 'Iyy' "
        "(expected ixx, ixy, ixz, iyy, iyz, izz)",
    ),
    "duplicate name": (
        'type = "prismatic"',
        'type = "prismatic"\nname = "shoulder"',
        "23:1: [[serial.joint]] 3: name 'shoulder' is the name of joint 2 too",
    ),
    "unknown [serial] key": (
        "gravity = [0.0, 0.0, -9.81]",
        "mass = 3",
        "2:1: [serial]: unknown key 'mass': a joint's keys go in its "
        "[[serial.joint]] table (expected gravity and [[serial.joint]] "
        "tables)",
    ),
    # Values the binding refuses, at their key in the joint that has them.
    "triangle inequality": (
        "inertia = { ixx = 0.0012, iyy = 0.021017, izz = 0.021017 }",
        "inertia = { ixx = 0.0012, iyy = 0.01, izz = 0.021017 }",
        "17:1: [[serial.joint]] 2 ('shoulder'): inertia is invalid: principal "
        "moments must satisfy the triangle inequality J1 + J2 >= J3 (J1 + J2 "
        "− J3 = -0.009817000000000001)",
    ),
    "asymmetric inertia": (
        "[0, 0.007708, 0], [0, 0, 0.007708]]",
        "[0, 0.007708, 0.001], [0, 0, 0.007708]]",
        "27:1: [[serial.joint]] 3: inertia is invalid: must be symmetric (the "
        "largest |I_jk − I_kj| = 0.001)",
    ),
    "negative mass": (
        "mass = 2.0",
        "mass = -2.0",
        "15:1: [[serial.joint]] 2 ('shoulder'): mass = -2 is invalid: must be finite and >= 0",
    ),
    "zero axis": (
        "axis = [1, 0, 0]",
        "axis = [0, 0, 0]",
        "23:1: [[serial.joint]] 3: axis is invalid: must be a non-zero vector (its length = 0)",
    ),
    "upper below lower": (
        "upper = 2.0",
        "upper = -3.0",
        "19:1: [[serial.joint]] 2 ('shoulder'): upper = -3 is invalid: must be > lower",
    ),
    "zero velocity": (
        "armature = 0.5",
        "armature = 0.5\nvelocity = 0",
        "29:1: [[serial.joint]] 3: velocity = 0 is invalid: must be > 0 (inf for none)",
    ),
    "not finite com": (
        "com = [0.15, 0, 0]",
        "com = [0.15, nan, 0]",
        "26:1: [[serial.joint]] 3: com[1] = NaN is not finite",
    ),
    "not finite gravity": (
        "gravity = [0.0, 0.0, -9.81]",
        "gravity = [0.0, 0.0, -inf]",
        "2:1: [serial]: gravity[2] = -inf is not finite",
    ),
    "massless body with inertia": (
        "mass = 1.0",
        "mass = 0.0",
        "27:1: [[serial.joint]] 3: inertia is invalid: must be zero for a massless body (its "
        "largest entry = 0.007708)",
    ),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_a_bad_serial_table_is_reported_at_its_joint_and_key(tmp_path, case):
    old, new, expected = BAD[case]
    assert SERIAL.count(old) == 1, old
    with pytest.raises(FileError) as err:
        load(tmp_path, SERIAL.replace(old, new))
    assert str(err.value) == f"{tmp_path / 'arm.toml'}:{expected}"


def test_a_joint_that_moves_nothing_new_is_reported_at_its_table(tmp_path):
    # Joint 3 turns about the same axis as joint 1 and its body is massless: M(q) is singular.
    text = SERIAL.replace('type = "prismatic"\naxis = [1, 0, 0]', "axis = [0, 0, 1]").replace(
        "mass = 1.0\ncom = [0.15, 0, 0]\n"
        "inertia = [[0.000417, 0, 0], [0, 0.007708, 0], [0, 0, 0.007708]]\narmature = 0.5\n",
        "mass = 0.0\ninertia = [0, 0, 0, 0, 0, 0]\n",
    )
    with pytest.raises(FileError) as err:
        load(tmp_path, text)
    assert (err.value.line, err.value.column) == (21, 1)
    assert err.value.message.startswith(
        "[[serial.joint]] 3: the joint is invalid: must move some mass or inertia that the "
        "joints before it do not, or have armature: M(q) is singular"
    )


def test_the_joint_count_is_from_one_to_max_joints(tmp_path):
    with pytest.raises(FileError) as err:
        load(tmp_path, "[serial]\ngravity = [0, 0, -9.81]\n")
    assert str(err.value).endswith(
        ":1:1: [serial]: a serial arm needs 1 to 7 joints, one [[serial.joint]] table each, "
        "got none"
    )
    joint = "[[serial.joint]]\naxis = [0, 0, 1]\nmass = 1\ninertia = [1, 0, 0, 1, 0, 1]\n"
    assert load(tmp_path, "[serial]\n" + joint * ndo.MAX_JOINTS).arm.dof == ndo.MAX_JOINTS
    with pytest.raises(FileError) as err:
        load(tmp_path, "[serial]\n" + joint * (ndo.MAX_JOINTS + 2))
    assert (err.value.line, err.value.column) == (2 + 4 * ndo.MAX_JOINTS, 1)
    assert err.value.message == (
        "[[serial.joint]] 8: a serial arm has at most 7 joints (ndo.MAX_JOINTS); this file has 9"
    )


def test_serial_is_exclusive_with_the_two_link_tables(tmp_path):
    with pytest.raises(FileError) as err:
        load(tmp_path, SERIAL + "\n[links]\nm1 = 1\n")
    assert (err.value.line, err.value.column) == (30, 1)
    assert err.value.message == "give exactly one of the tables [arm], [links] and [serial]"


def test_keys_are_found_in_their_own_joint_past_multi_line_arrays(tmp_path):
    # A multi-line 3×3 inertia whose rows start lines with "[": not table headers.
    text = SERIAL.replace(
        "inertia = [[0.000417, 0, 0], [0, 0.007708, 0], [0, 0, 0.007708]]",
        "inertia = [\n  [0.000417, 0, 0],\n  [0, 0.007708, 0]\n]",
    )
    with pytest.raises(FileError) as err:
        load(tmp_path, text)
    assert (err.value.line, err.value.column) == (27, 1)
    text = SERIAL.replace(
        "inertia = [[0.000417, 0, 0], [0, 0.007708, 0], [0, 0, 0.007708]]",
        "inertia = [\n  [0.000417, 0, 0],\n  [0, 0.007708, 0],\n  [0, 0, 0.007708]\n]",
    ).replace("armature = 0.5", "armature = -0.5")
    with pytest.raises(FileError) as err:
        load(tmp_path, text)
    assert (err.value.line, err.value.column) == (32, 1)
    assert err.value.message == (
        "[[serial.joint]] 3: armature = -0.5 is invalid: must be finite and >= 0"
    )


def test_a_bad_serial_table_stops_the_command_with_exit_2(tmp_path, capsys):
    arm = tmp_path / "arm.toml"
    arm.write_text(SERIAL.replace("mass = 2.0", "mass = -2.0"))
    log = tmp_path / "log.csv"
    log.write_text(
        "t,theta1,theta2,theta3,dtheta1,dtheta2,dtheta3,u1,u2,u3\n" + "0,0,0,0,0,0,0,0,0,0\n"
    )
    assert main(["estimate", str(log), "--arm", str(arm)]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err == (
        f"ndo estimate: error: {arm}:15:1: [[serial.joint]] 2 ('shoulder'): mass = -2 is "
        "invalid: must be finite and >= 0\n"
    )

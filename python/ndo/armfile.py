"""ARM.toml: the arm model (and optional observer settings) for the command line.

```toml
[arm]            # inertia parameters of eq. (15), kg·m², and gravity, N·m
j1 = 0.1297
j2 = 0.01667
j3 = 0.02167
x = 0.03
g1 = 0.0         # optional
g2 = 0.0         # optional

# ...or, instead of [arm], the physical links (SI units):
# [links]
# m1 = 1.2  m2 = 0.8  l1 = 0.3  lc1 = 0.15  lc2 = 0.125  i1 = 0.009  i2 = 0.00417
# a1 = 0.005  a2 = 0.005  g = 0.0          (optional)

# ...or, instead of [arm] and [links], a serial chain of 1 to 7 joints
# (ndo.SerialArm) in URDF's terms; examples/three_joint.toml is a whole one:
# [serial]
# gravity = [0.0, 0.0, -9.81]   # optional (this default), m/s², in the base frame
#
# [[serial.joint]]              # joint 1, then one [[serial.joint]] per joint, base to tip
# name = "shoulder_yaw"         # optional, for the messages
# type = "revolute"             # optional: "revolute" (default), "continuous" or "prismatic"
# axis = [0.0, 0.0, 1.0]        # URDF's <axis xyz>, in the joint's frame
# xyz = [0.0, 0.0, 0.1]         # URDF's <origin xyz> (m): the joint's frame in the frame
# rpy = [0.0, 0.0, 0.0]         #   of the body before it, and <origin rpy> (rad); default 0
# mass = 3.0                    # kg, the body the joint moves (URDF's <inertial>)
# com = [0.0, 0.0, 0.1]         # its centre of mass in the joint's frame, m; default 0
# inertia = [0.0127, 0.0, 0.0, 0.0127, 0.0, 0.0054]
#                               # about the centre of mass, kg·m²: ixx, ixy, ixz, iyy, iyz,
#                               # izz (URDF's order), or { ixx = ..., iyy = ..., izz = ... }
#                               # (products default to 0), or a 3×3 list
# armature = 0.02               # optional: reflected rotor inertia, kg·m² (kg if prismatic)
# lower = -2.9                  # optional limits (URDF's <limit>), rad or m; not for a
# upper = 2.9                   #   continuous joint; inf for none
# velocity = 2.0                # rad/s or m/s
# effort = 80.0                 # N·m or N

[friction]       # optional: joint friction F(q̇) = coulomb sign(q̇) + viscous q̇ + offset,
coulomb = [0.05, 0.02]  #   which acts as d = −F; one number for every joint or one per joint.
viscous = [0.02, 0.015] #   ndo identify writes it; ndo estimate --subtract-friction uses it
offset = 0.0            #   (any key left out is 0)

[observer]       # optional; the flags of the same names override it
observer = "chen"       # or "momentum" (p = c M(q) dtheta), "kalman" or "auto" (tuned on the log)
c = 50.0
method = "foh"          # Chen's discretization (the momentum observer takes none)
u_max = [10.0, 5.0]     # the guard, off by default: |u_i| beyond it is rejected
dtheta_max = 20.0       # one number for every joint, or a list of one per joint; inf: no limit
dt_ratio_max = 3.0      # a step more than 3 times away from the nominal h is rejected
on_fault = "raise"      # or "hold": hold the estimate over a rejected row
```

Joints are numbered from 1 in the order of the file, like the log's columns
(joint 2 is theta2, dtheta2, u2 and d2_hat). A serial arm's per-joint
[observer] keys list one number per joint, and a scalar c is Y = c·I.

The file is UTF-8 (a byte-order mark is accepted). Unknown tables or keys,
missing keys and values of the wrong type are errors that name the file,
line and column (and the joint); values the arm or the observer refuses are
reported at their key too.
"""

from __future__ import annotations

import difflib
import math
import re
from dataclasses import dataclass, field
from typing import Any

import numpy as np

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib  # type: ignore[no-redef,import-not-found]

import ndo
from ndo.errors import FileError, OptionError, not_utf8
from ndo.friction_model import JointFriction
from ndo.joints import joint_count, joints_text

ARM_KEYS = {"j1": True, "j2": True, "j3": True, "x": True, "g1": False, "g2": False}
LINK_KEYS = {
    "m1": True,
    "m2": True,
    "l1": True,
    "lc1": True,
    "lc2": True,
    "i1": True,
    "i2": True,
    "a1": False,
    "a2": False,
    "g": False,
}
ARM_TABLES = ("arm", "links", "serial")
OBSERVER_KEYS = {
    "observer": False,
    "c": False,
    "method": False,
    "dtheta_max": False,
    "u_max": False,
    "dt_ratio_max": False,
    "on_fault": False,
}
METHODS = tuple(ndo.METHODS)
FRICTION_KEYS = {"coulomb": False, "viscous": False, "offset": False}
OBSERVERS = ("chen", "momentum", "kalman", "auto")
ON_FAULT = tuple(ndo.FAULT_POLICIES)
PER_JOINT = ("dtheta_max", "u_max")
BOM = "\ufeff"


@dataclass(frozen=True)
class KeyValue:
    """A value of the file with the line and column of its key."""

    value: Any
    line: int | None
    column: int | None


@dataclass(frozen=True)
class ArmFile:
    """What an ARM.toml holds: the arm (a TwoLinkArm from [arm] or [links], a
    SerialArm from [serial]), and the [observer] settings it gives
    (by key: observer, c, method, dtheta_max, u_max, dt_ratio_max, on_fault)."""

    path: str
    arm: ndo.Arm
    observer: dict[str, KeyValue] = field(default_factory=dict)
    #: The line and column of the table that describes the arm.
    arm_at: tuple[int | None, int | None] = (None, None)
    #: The [friction] table's model, if the file has one.
    friction: JointFriction | None = None

    @property
    def c(self) -> float | None:
        return self.observer["c"].value if "c" in self.observer else None

    @property
    def method(self) -> str | None:
        return self.observer["method"].value if "method" in self.observer else None


#: A table header, [name] or [[name]] (an array of tables), alone on its line:
#: not a line of a multi-line array such as ``  [0.0, 1.0, 0.0],``.
_HEADER = re.compile(r"^\s*(\[\[?)\s*([A-Za-z0-9_.\-\s\"']+?)\s*\]\]?\s*(#.*)?$")


def _table_name(text: str) -> str:
    return re.sub(r"\s*\.\s*", ".", text.strip()).replace('"', "").replace("'", "")


class _Locator:
    """Finds the line and column of a table header or key in TOML text. The
    index-th ``[[name]]`` of an array of tables is that array's entry index."""

    def __init__(self, text: str) -> None:
        self.lines = text.splitlines()
        #: (line, column, name, index): index counts [[name]] headers, None for [name].
        self.headers: list[tuple[int, int, str, int | None]] = []
        counts: dict[str, int] = {}
        for i, line in enumerate(self.lines):
            m = _HEADER.match(line)
            if m:
                name = _table_name(m.group(2))
                index = None
                if m.group(1) == "[[":
                    index = counts.get(name, 0)
                    counts[name] = index + 1
                self.headers.append((i + 1, m.start(1) + 1, name, index))

    def table(self, name: str, index: int | None = None) -> tuple[int | None, int | None]:
        """The header of table name (its index-th entry for an array of tables);
        else the first of its sub-tables ([serial] is implied by [[serial.joint]])."""
        for line, column, header, i in self.headers:
            if header == name and (index is None or i == index):
                return line, column
        if index is None:
            for line, column, header, _ in self.headers:
                if header.startswith(name + "."):
                    return line, column
        return None, None

    def key(
        self, table: str | None, key: str, index: int | None = None
    ) -> tuple[int | None, int | None]:
        """``key = ...`` (or ``key.sub = ...``, or a sub-table [table.key]) in
        table (its index-th entry); else where the table is."""
        assign = re.compile(r"^\s*(" + re.escape(key) + r")\s*[=.]")
        headers = {line: (column, name, i) for line, column, name, i in self.headers}
        current: str | None = None
        entry: dict[str, int | None] = {}  # the entry of each array of tables we are in
        for number, line in enumerate(self.lines, start=1):
            if number in headers:
                column, current, i = headers[number]
                if i is not None:
                    entry[current] = i
                if (
                    table is not None
                    and current == f"{table}.{key}"
                    and (index is None or entry.get(table) == index)
                ):
                    return number, column
                continue
            m = assign.match(line)
            if m and current == table and (index is None or entry.get(table) == index):
                return number, m.start(1) + 1
        return self.table(table, index) if table else (None, None)


def _number(path: str, loc: _Locator, table: str, key: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        line, col = loc.key(table, key)
        raise FileError(
            path,
            line,
            col,
            f"[{table}] {key} must be a number, got {type(value).__name__} {value!r}",
        )
    return float(value)


def _per_joint(
    path: str, loc: _Locator, key: str, value: object, n: int, table: str = "observer"
) -> tuple[float, ...]:
    """A per-joint value of an n-joint arm: one number for every joint, or a
    list of n."""
    if isinstance(value, list):
        if len(value) != n:
            line, col = loc.key(table, key)
            raise FileError(
                path,
                line,
                col,
                f"[{table}] {key} must list {n} numbers (one per joint: the arm has "
                f"{joints_text(n)}) or be one number for every joint, got a list of {len(value)}",
            )
        return tuple(_number(path, loc, table, key, v) for v in value)
    return (_number(path, loc, table, key, value),) * n


def _check_keys(
    path: str, loc: _Locator, table: str, values: dict, allowed: dict[str, bool]
) -> None:
    for key in values:
        if key not in allowed:
            line, col = loc.key(table, key)
            expected = ", ".join(allowed)
            raise FileError(
                path, line, col, f"[{table}] has unknown key {key!r} (expected {expected})"
            )
    for key, required in allowed.items():
        if required and key not in values:
            line, col = loc.table(table)
            raise FileError(path, line, col, f"[{table}] is missing the key {key!r}")


def _toml_error(path: str, err: tomllib.TOMLDecodeError) -> FileError:
    """A TOML syntax error at its line and column (attributes of the error from
    Python 3.14 and tomli 2.1 on; older versions only put them in the text)."""
    line, col = getattr(err, "lineno", None), getattr(err, "colno", None)
    message = getattr(err, "msg", None) or str(err)
    if line is None:
        m = re.search(r"\(at line (\d+), column (\d+)\)", message)
        line, col = (int(m.group(1)), int(m.group(2))) if m else (None, None)
    message = re.sub(r"\s*\(at line \d+, column \d+\)", "", message)
    return FileError(path, line, col, f"invalid TOML: {message}")


def _two_link(path: str, loc: _Locator, doc: dict) -> ndo.TwoLinkArm:
    """The [arm] or [links] table's arm."""
    if "arm" in doc:
        table, values = "arm", doc["arm"]
        _check_keys(path, loc, table, values, ARM_KEYS)
        nums = {k: _number(path, loc, table, k, v) for k, v in values.items()}
        build = lambda: ndo.TwoLinkArm(**nums)  # noqa: E731
    else:
        table, values = "links", doc["links"]
        _check_keys(path, loc, table, values, LINK_KEYS)
        nums = {k: _number(path, loc, table, k, v) for k, v in values.items()}
        build = lambda: ndo.TwoLinkArm.from_links(**nums)  # noqa: E731
    try:
        return build()
    except ndo.NdoError as err:
        # Point at the key the error is about, else at the table.
        named = err.argument if err.argument in nums else None
        line, col = loc.key(table, named) if named else loc.table(table)
        raise FileError(path, line, col, f"[{table}]: {err}") from err


# --- [serial]: a serial chain in URDF's terms -------------------------------------------

SERIAL_KEYS = {"gravity": False, "joint": True}
#: A joint's keys, and whether each is required.
JOINT_KEYS = {
    "name": False,
    "type": False,
    "axis": True,
    "xyz": False,
    "rpy": False,
    "mass": True,
    "com": False,
    "inertia": True,
    "armature": False,
    "lower": False,
    "upper": False,
    "velocity": False,
    "effort": False,
}
JOINT_TYPES = ("revolute", "continuous", "prismatic")
INERTIA_KEYS = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
LIMIT_KEYS = ("lower", "upper", "velocity", "effort")
#: What URDF's elements and attributes are called here, for a key that is not a joint's.
URDF_HINTS = {
    "origin": "URDF's <origin xyz rpy> is the joint's keys xyz and rpy",
    "limit": "URDF's <limit> is the joint's keys lower, upper, velocity and effort",
    "limits": "the limits are the joint's keys lower, upper, velocity and effort",
    "inertial": "URDF's <inertial> is the joint's keys mass, com and inertia: the body it moves",
    "dynamics": "joint friction is no parameter of the model: it is part of the disturbance d "
    "that the observer estimates",
    "damping": "joint friction is no parameter of the model: it is part of the disturbance d "
    "that the observer estimates",
    "friction": "joint friction is no parameter of the model: it is part of the disturbance d "
    "that the observer estimates",
    "parent": "the joints form a chain in the order of the file: each moves the body that "
    "carries the next",
    "child": "the joints form a chain in the order of the file: each moves the body that "
    "carries the next",
    **{
        k: "the inertia is one key: inertia = [ixx, ixy, ixz, iyy, iyz, izz] or "
        "inertia = { ixx = ..., iyy = ..., izz = ... }"
        for k in INERTIA_KEYS
    },
}
#: The binding's argument names that are not the file's key names.
_KEY_OF_ARGUMENT = {"joint_type": "type"}


@dataclass(frozen=True)
class _Where:
    """Where values come from: a table (an entry of an array of tables when
    index is given) of the file, and how messages name it."""

    path: str
    loc: _Locator
    table: str
    label: str
    index: int | None = None

    def at(self, key: str | None = None) -> tuple[int | None, int | None]:
        if key is None:
            return self.loc.table(self.table, self.index)
        return self.loc.key(self.table, key, self.index)

    def error(self, key: str | None, message: str) -> FileError:
        line, column = self.at(key)
        return FileError(self.path, line, column, f"{self.label}: {message}")

    def number(self, key: str, value: object) -> float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.error(key, f"{key} must be a number, got {_describe(value)}")
        return float(value)

    def vector(self, key: str, value: object, what: str) -> list[float]:
        if (
            not isinstance(value, list)
            or len(value) != 3
            or any(isinstance(v, bool) or not isinstance(v, int | float) for v in value)
        ):
            raise self.error(
                key, f"{key} must be a list of 3 numbers ({what}), got {_describe(value)}"
            )
        return [float(v) for v in value]


def _describe(value: object) -> str:
    if isinstance(value, list):
        return f"a list of {len(value)}: {value!r}"
    if isinstance(value, dict):
        return f"a table {value!r}"
    return f"{type(value).__name__} {value!r}"


def _unknown_key(where: _Where, key: str, allowed: dict[str, bool]) -> FileError:
    hint = URDF_HINTS.get(key)
    if hint is None:
        close = difflib.get_close_matches(key, allowed, n=1)
        hint = f"did you mean {close[0]!r}?" if close else None
    text = f"unknown key {key!r}" + (f": {hint}" if hint else "")
    return where.error(key, f"{text} (expected {', '.join(allowed)})")


def _inertia(where: _Where, value: object) -> list[list[float]]:
    """A body's inertia about its centre of mass as a 3×3 list: from URDF's six
    numbers, a table of them (products default to 0) or a 3×3 list."""
    six = "inertia must be six numbers [ixx, ixy, ixz, iyy, iyz, izz] (URDF's order), "
    six += "a table { ixx = ..., iyy = ..., izz = ... } or a 3×3 list (kg·m², about the "
    six += f"centre of mass), got {_describe(value)}"

    def numbers(row: object) -> bool:
        return isinstance(row, list) and all(
            not isinstance(v, bool) and isinstance(v, int | float) for v in row
        )

    if isinstance(value, dict):
        for k in value:
            if k not in INERTIA_KEYS:
                raise where.error(
                    "inertia", f"inertia has unknown key {k!r} (expected {', '.join(INERTIA_KEYS)})"
                )
        for k in ("ixx", "iyy", "izz"):
            if k not in value:
                raise where.error("inertia", f"inertia is missing the key {k!r}")
        v = {k: where.number("inertia", value.get(k, 0.0)) for k in INERTIA_KEYS}
        value = [v[k] for k in INERTIA_KEYS]
    if numbers(value) and len(value) == 6:  # type: ignore[arg-type]
        xx, xy, xz, yy, yz, zz = (float(v) for v in value)  # type: ignore[union-attr]
        return [[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]]
    if (
        isinstance(value, list)
        and len(value) == 3
        and all(numbers(r) and len(r) == 3 for r in value)
    ):
        return [[float(v) for v in row] for row in value]
    raise where.error("inertia", six)


def _joint(path: str, loc: _Locator, index: int, values: object, names: dict) -> dict[str, Any]:
    """One [[serial.joint]], checked: every key of JOINT_KEYS with its value
    or default."""
    label = f"[[serial.joint]] {index + 1}"
    where = _Where(path, loc, "serial.joint", label, index)
    if not isinstance(values, dict):
        raise where.error(None, f"a joint must be a table, got {_describe(values)}")
    name = values.get("name")
    if name is not None:
        if not isinstance(name, str):
            raise where.error("name", f"name must be a string, got {_describe(name)}")
        if name in names:
            raise where.error("name", f"name {name!r} is the name of joint {names[name] + 1} too")
        names[name] = index
        where = _Where(path, loc, "serial.joint", f"{label} ({name!r})", index)
    for key in values:
        if key not in JOINT_KEYS:
            raise _unknown_key(where, key, JOINT_KEYS)
    for key, required in JOINT_KEYS.items():
        if required and key not in values:
            raise where.error(None, f"missing the key {key!r}")

    kind = values.get("type", "revolute")
    if kind not in JOINT_TYPES:
        if kind == "fixed":
            why = (
                "a fixed joint moves nothing: add its body's mass and inertia to the body before it"
            )
        elif kind in ("floating", "planar"):
            why = f"a {kind} joint has more than one degree of freedom: it is no joint of a chain"
        else:
            why = f"expected one of {', '.join(repr(t) for t in JOINT_TYPES)}"
        raise where.error("type", f"type = {kind!r} is not a joint ndo models: {why}")
    if kind == "continuous":
        for key in ("lower", "upper"):
            if key in values:
                raise where.error(
                    key,
                    f"a continuous joint has no position limits, so no {key}: "
                    'use type = "revolute" for a joint with lower and upper',
                )
    zero = [0.0, 0.0, 0.0]
    defaults = {"lower": -math.inf, "upper": math.inf, "velocity": math.inf, "effort": math.inf}
    return {
        "joint_type": kind,
        "axis": where.vector("axis", values["axis"], "x, y, z; any length but 0"),
        "xyz": where.vector("xyz", values.get("xyz", zero), "x, y, z in m"),
        "rpy": where.vector("rpy", values.get("rpy", zero), "roll, pitch, yaw in rad"),
        "mass": where.number("mass", values["mass"]),
        "com": where.vector("com", values.get("com", zero), "x, y, z in m"),
        "inertia": _inertia(where, values["inertia"]),
        "armature": where.number("armature", values.get("armature", 0.0)),
        **{k: where.number(k, values.get(k, defaults[k])) for k in LIMIT_KEYS},
        "where": where,
    }


def _serial(path: str, loc: _Locator, values: dict) -> ndo.SerialArm:
    """The [serial] table's arm."""
    where = _Where(path, loc, "serial", "[serial]")
    for key in values:
        if key not in SERIAL_KEYS:
            hint = ": a joint's keys go in its [[serial.joint]] table" if key in JOINT_KEYS else ""
            raise where.error(
                key, f"unknown key {key!r}{hint} (expected gravity and [[serial.joint]] tables)"
            )
    gravity = [0.0, 0.0, -9.81]
    if "gravity" in values:
        gravity = where.vector("gravity", values["gravity"], "x, y, z in m/s², base frame")
    entries = values.get("joint")
    if not isinstance(entries, list) or not entries:
        got = "none" if entries is None else _describe(entries)
        raise where.error(
            "joint" if entries is not None else None,
            f"a serial arm needs 1 to {ndo.MAX_JOINTS} joints, one [[serial.joint]] table "
            f"each, got {got}",
        )
    if len(entries) > ndo.MAX_JOINTS:
        label = f"[[serial.joint]] {ndo.MAX_JOINTS + 1}"
        extra = _Where(path, loc, "serial.joint", label, ndo.MAX_JOINTS)
        raise extra.error(
            None,
            f"a serial arm has at most {ndo.MAX_JOINTS} joints (ndo.MAX_JOINTS); this file "
            f"has {len(entries)}",
        )
    names: dict[str, int] = {}
    joints = [_joint(path, loc, i, entry, names) for i, entry in enumerate(entries)]
    column = lambda key: [j[key] for j in joints]  # noqa: E731
    try:
        return ndo.SerialArm(
            column("axis"),
            column("xyz"),
            column("rpy"),
            column("mass"),
            column("com"),
            column("inertia"),
            joint_type=column("joint_type"),
            gravity=gravity,
            armature=column("armature"),
            lower=column("lower"),
            upper=column("upper"),
            velocity=column("velocity"),
            effort=column("effort"),
        )
    except ndo.NdoError as err:
        raise _serial_error(err, where, joints) from err


def _serial_error(err: ndo.NdoError, serial: _Where, joints: list[dict]) -> FileError:
    """A value the binding refused, at its key: the joint's key the argument
    names (err.joint is the joint), [serial] gravity, or the table."""
    argument, joint, message = err.argument, err.joint, str(err)
    if argument == "gravity":
        return serial.error("gravity", message)
    if argument is None or joint is None or not 0 <= joint < len(joints):
        return serial.error(None, message)
    where: _Where = joints[joint]["where"]
    key = _KEY_OF_ARGUMENT.get(argument, argument)
    # The binding names the joint 0-based ("mass[1] = -1 is invalid: ..."): here
    # the label names it. A value that is not the key's own ("(value: its
    # length)") is said to be what it is.
    index = f"{argument}[{joint}]"
    m = re.match(re.escape(index) + r" = (\S+) is invalid: (.*?)(?: \(value: ([^)]*)\))?$", message)
    if m:
        value, reason, what = m.groups()
        subject = "the joint" if argument == "joint" else key
        if what is None:
            message = f"{subject} = {value} is invalid: {reason}"
        else:
            message = f"{subject} is invalid: {reason} ({what} = {value})"
    elif message.startswith(index):
        message = key + message[len(index) :]
    return where.error(key if key in JOINT_KEYS else None, message)


def load(path: str) -> ArmFile:
    """Reads and validates an ARM.toml."""
    try:
        with open(path, "rb") as f:
            raw = f.read()
    except OSError as err:
        raise FileError(path, None, None, f"cannot read: {err.strerror}") from err
    try:
        text = raw.decode("utf-8").removeprefix(BOM)
    except UnicodeDecodeError as err:
        raise not_utf8(path, raw, err) from err
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise _toml_error(path, err) from err
    loc = _Locator(text)
    for key, value in doc.items():
        if key not in (*ARM_TABLES, "observer", "friction"):
            line, col = loc.table(key) if isinstance(value, dict) else loc.key(None, key)
            raise FileError(
                path,
                line,
                col,
                f"unknown table or key {key!r} (expected one of [arm], [links] and [serial], "
                "and [friction] and [observer])",
            )
        if not isinstance(value, dict):
            line, col = loc.key(None, key)
            raise FileError(path, line, col, f"{key!r} must be a table ([{key}])")
    given = [key for key in doc if key in ARM_TABLES]
    if len(given) != 1:
        # At the second arm table in the file, if there are two or more.
        second = sorted((loc.table(k)[0] or 0, k) for k in given)[1:2]
        line, col = loc.table(second[0][1]) if second else (1, 1)
        raise FileError(
            path, line, col, "give exactly one of the tables [arm], [links] and [serial]"
        )

    arm = _serial(path, loc, doc["serial"]) if "serial" in doc else _two_link(path, loc, doc)

    observer: dict[str, KeyValue] = {}
    for key, value in doc.get("observer", {}).items():
        observer[key] = KeyValue(value, *loc.key("observer", key))
    _check_keys(path, loc, "observer", observer, OBSERVER_KEYS)
    for key, entry in observer.items():
        line, col = entry.line, entry.column
        parsed: Any
        if key in PER_JOINT:
            parsed = _per_joint(path, loc, key, entry.value, joint_count(arm))
        elif key in ("c", "dt_ratio_max"):
            parsed = _number(path, loc, "observer", key, entry.value)
        else:
            choices = {"method": METHODS, "observer": OBSERVERS}.get(key, ON_FAULT)
            parsed = entry.value
            if parsed not in choices:
                raise FileError(
                    path, line, col, f"[observer] {key} = {parsed!r} must be one of {choices}"
                )
        observer[key] = KeyValue(parsed, line, col)
    arm_at = loc.table(given[0])
    friction = _friction(path, loc, doc["friction"], arm) if "friction" in doc else None
    return ArmFile(path=path, arm=arm, observer=observer, arm_at=arm_at, friction=friction)


def _friction(path: str, loc: _Locator, values: dict, arm: ndo.Arm) -> JointFriction:
    """The [friction] table: per-joint Coulomb, viscous and offset terms (0 if left out)."""
    _check_keys(path, loc, "friction", values, FRICTION_KEYS)
    n = joint_count(arm)
    terms = {
        key: np.array(_per_joint(path, loc, key, values[key], n, table="friction"))
        if key in values
        else np.zeros(n)
        for key in FRICTION_KEYS
    }
    for key in ("coulomb", "viscous"):
        bad = np.flatnonzero(~(terms[key] >= 0) | ~np.isfinite(terms[key]))
        if bad.size:
            line, col = loc.key("friction", key)
            i = int(bad[0])
            value = float(terms[key][i])
            raise FileError(
                path,
                line,
                col,
                f"[friction] {key} of joint {i + 1} = {value!r} must be finite and >= 0",
            )
    if not np.all(np.isfinite(terms["offset"])):
        line, col = loc.key("friction", "offset")
        raise FileError(path, line, col, "[friction] offset must be finite")
    return JointFriction(terms["coulomb"], terms["viscous"], terms["offset"])


def from_urdf(
    path: str, base: str | None, tip: str | None, armature: tuple[float, ...] | None
) -> ArmFile:
    """The chain of a URDF file as an ArmFile without [observer] settings.

    One armature value is used for every joint; otherwise there must be one per joint."""
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read()
    except OSError as err:
        raise FileError(path, None, None, f"cannot read: {err.strerror}") from err
    except UnicodeDecodeError as err:
        raise FileError(path, None, None, f"not UTF-8 text: {err.reason}") from err
    try:
        values = armature
        if armature is not None and len(armature) == 1:
            # One value for every joint: the joint count comes from the chain.
            values = armature * ndo.SerialArm.from_urdf_string(text, base, tip).dof
        arm = ndo.SerialArm.from_urdf_string(text, base, tip, armature=values)
    except ndo.NdoError as err:
        if err.argument == "armature":
            raise OptionError(f"--armature: {err}") from None
        line = re.search(r"\(line (\d+)\)", str(err))
        raise FileError(path, int(line.group(1)) if line else None, None, str(err)) from None
    return ArmFile(path=path, arm=arm)

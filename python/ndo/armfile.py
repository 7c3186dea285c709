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

[observer]       # optional; the flags of the same names override it
c = 50.0
method = "foh"
u_max = [10.0, 5.0]     # the guard, off by default: |u_i| beyond it is rejected
dtheta_max = 20.0       # one number for every joint, or a list of one per joint; inf: no limit
dt_ratio_max = 3.0      # a step more than 3 times away from the nominal h is rejected
on_fault = "raise"      # or "hold": hold the estimate over a rejected row
```

The file is UTF-8 (a byte-order mark is accepted). Unknown tables or keys,
missing keys and values of the wrong type are errors that name the file,
line and column; values the observer refuses are reported at their key too.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Any

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib  # type: ignore[no-redef,import-not-found]

import ndo
from ndo.errors import FileError, not_utf8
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
OBSERVER_KEYS = {
    "c": False,
    "method": False,
    "dtheta_max": False,
    "u_max": False,
    "dt_ratio_max": False,
    "on_fault": False,
}
METHODS = tuple(ndo.METHODS)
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
    """What an ARM.toml holds: the arm, and the [observer] settings it gives
    (by key: c, method, dtheta_max, u_max, dt_ratio_max, on_fault)."""

    path: str
    arm: ndo.TwoLinkArm
    observer: dict[str, KeyValue] = field(default_factory=dict)

    @property
    def c(self) -> float | None:
        return self.observer["c"].value if "c" in self.observer else None

    @property
    def method(self) -> str | None:
        return self.observer["method"].value if "method" in self.observer else None


class _Locator:
    """Finds the line and column of a table header or key in TOML text."""

    def __init__(self, text: str) -> None:
        self.lines = text.splitlines()

    def table(self, name: str) -> tuple[int | None, int | None]:
        pattern = re.compile(r"^\s*\[\s*" + re.escape(name) + r"\s*\]")
        for i, line in enumerate(self.lines):
            if pattern.match(line):
                return i + 1, line.index("[") + 1
        return None, None

    def key(self, table: str | None, key: str) -> tuple[int | None, int | None]:
        current: str | None = None
        header = re.compile(r"^\s*\[\s*([^\]]+?)\s*\]")
        assign = re.compile(r"^\s*(" + re.escape(key) + r")\s*=")
        for i, line in enumerate(self.lines):
            m = header.match(line)
            if m:
                current = m.group(1)
                continue
            m = assign.match(line)
            if m and current == table:
                return i + 1, m.start(1) + 1
        return self.table(table) if table else (None, None)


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


def _per_joint(path: str, loc: _Locator, key: str, value: object, n: int) -> tuple[float, ...]:
    """A per-joint limit of an n-joint arm: one number for every joint, or a
    list of n."""
    if isinstance(value, list):
        if len(value) != n:
            line, col = loc.key("observer", key)
            raise FileError(
                path,
                line,
                col,
                f"[observer] {key} must list {n} numbers (one per joint: the arm has "
                f"{joints_text(n)}) or be one number for every joint, got a list of {len(value)}",
            )
        return tuple(_number(path, loc, "observer", key, v) for v in value)
    return (_number(path, loc, "observer", key, value),) * n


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
        if key not in ("arm", "links", "observer"):
            line, col = loc.table(key) if isinstance(value, dict) else loc.key(None, key)
            raise FileError(
                path,
                line,
                col,
                f"unknown table or key {key!r} (expected [arm] or [links], [observer])",
            )
        if not isinstance(value, dict):
            line, col = loc.key(None, key)
            raise FileError(path, line, col, f"{key!r} must be a table ([{key}])")
    if ("arm" in doc) == ("links" in doc):
        line, col = loc.table("links") if "links" in doc else (1, 1)
        raise FileError(path, line, col, "give exactly one of the tables [arm] and [links]")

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
        arm = build()
    except ndo.NdoError as err:
        # Point at the key the error is about, else at the table.
        named = err.argument if err.argument in nums else None
        line, col = loc.key(table, named) if named else loc.table(table)
        raise FileError(path, line, col, f"[{table}]: {err}") from err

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
            choices = METHODS if key == "method" else ON_FAULT
            parsed = entry.value
            if parsed not in choices:
                raise FileError(
                    path, line, col, f"[observer] {key} = {parsed!r} must be one of {choices}"
                )
        observer[key] = KeyValue(parsed, line, col)
    return ArmFile(path=path, arm=arm, observer=observer)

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

[observer]       # optional; --c and --method override it
c = 50.0
method = "foh"
```

Unknown tables or keys, missing keys and values of the wrong type are errors
that name the file, line and column.
"""

from __future__ import annotations

import re
import tomllib
from dataclasses import dataclass

import ndo
from ndo.errors import FileError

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
OBSERVER_KEYS = {"c": False, "method": False}
METHODS = ("foh", "zoh", "rk4", "euler")


@dataclass(frozen=True)
class ArmFile:
    """What an ARM.toml holds."""

    path: str
    arm: ndo.TwoLinkArm
    c: float | None
    method: str | None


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


def load(path: str) -> ArmFile:
    """Reads and validates an ARM.toml."""
    try:
        with open(path, "rb") as f:
            raw = f.read()
    except OSError as err:
        raise FileError(path, None, None, f"cannot read: {err.strerror}") from err
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as err:
        raise FileError(path, None, None, f"not UTF-8 text ({err.reason})") from err
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        m = re.search(r"\(at line (\d+), column (\d+)\)", str(err))
        line, col = (int(m.group(1)), int(m.group(2))) if m else (None, None)
        message = re.sub(r"\s*\(at line \d+, column \d+\)", "", str(err))
        raise FileError(path, line, col, f"invalid TOML: {message}") from err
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
        # Point at the key the message names, else at the table.
        named = next((k for k in nums if re.match(rf"^{k}(\[\d\])? = ", str(err))), None)
        line, col = loc.key(table, named) if named else loc.table(table)
        raise FileError(path, line, col, f"[{table}]: {err}") from err

    c = method = None
    if "observer" in doc:
        obs = doc["observer"]
        _check_keys(path, loc, "observer", obs, OBSERVER_KEYS)
        if "c" in obs:
            c = _number(path, loc, "observer", "c", obs["c"])
            if not c > 0:
                line, col = loc.key("observer", "c")
                raise FileError(path, line, col, f"[observer] c = {c} must be > 0")
        if "method" in obs:
            method = obs["method"]
            if method not in METHODS:
                line, col = loc.key("observer", "method")
                raise FileError(
                    path, line, col, f"[observer] method = {method!r} must be one of {METHODS}"
                )
    return ArmFile(path=path, arm=arm, c=c, method=method)

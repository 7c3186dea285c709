"""The observer's settings on the command line, each with where it came from:
a flag, a key of the arm file's [observer] table, or the default. Flags
override the file. A setting the observer refuses is reported at its source
(``--c 1e300: ...`` or ``arm.toml:7:1: [observer] c = ...``), never at the log.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from typing import Any

import ndo
from ndo.armfile import ArmFile
from ndo.errors import FileError, OptionError
from ndo.human import number
from ndo.joints import joint_count, per_joint

#: The gain used when neither --c nor [observer] c is given: the paper's
#: simulation value. Lower it for noisy velocities (the paper's arm used 1).
DEFAULT_C = ndo.DEFAULT_C
DEFAULT_METHOD = ndo.METHODS[0]
#: The observers the command line runs, the default first. "kalman" and "auto" are
#: tuned on the log itself (ndo.auto): the Kalman filter alone, or every observer.
OBSERVERS = ("chen", "momentum", "kalman", "auto")
#: The observers whose gains come from the log, not from c.
TUNED = ("kalman", "auto")
DEFAULT_ON_FAULT = ndo.FAULT_POLICIES[0]
#: The guard's settings, off unless given.
GUARD = ("dtheta_max", "u_max", "dt_ratio_max")
#: The settings with a value per joint: one for every joint, or one each.
PER_JOINT = ("dtheta_max", "u_max")
#: Each setting's flag.
FLAGS = {
    "observer": "--observer",
    "c": "--c",
    "method": "--method",
    "dtheta_max": "--dtheta-max",
    "u_max": "--u-max",
    "dt_ratio_max": "--dt-ratio-max",
    "on_fault": "--on-fault",
}


def _text(value: Any) -> str:
    """A setting's value as typed on the command line."""
    if isinstance(value, tuple):
        return ",".join(number(v) for v in value)
    if isinstance(value, float):
        return number(value)
    return str(value)


def _toml_text(value: Any) -> str:
    """A setting's value as written in TOML."""
    if isinstance(value, tuple):
        return "[" + ", ".join(number(v) for v in value) + "]"
    if isinstance(value, str):
        return f'"{value}"'
    return number(value)


@dataclass(frozen=True)
class Setting:
    """One setting: its value (None: off) and its source, a flag, a key of an
    arm file (with its line and column) or the default."""

    name: str
    value: Any
    flag: str | None = None
    path: str | None = None
    line: int | None = None
    column: int | None = None
    note: str | None = None  # why the default is what it is

    @property
    def origin(self) -> str:
        if self.flag is not None:
            return self.flag
        if self.path is not None:
            return f"{self.path} [observer]"
        return "default" + (f": {self.note}" if self.note else "")

    def __str__(self) -> str:
        if isinstance(self.value, str):
            return f"{self.name} {self.value}"
        value = self.value
        if isinstance(value, tuple):
            if len(set(value)) == 1:
                return f"{self.name} = {number(value[0])}"  # the same for every joint
            return f"{self.name} = {_toml_text(value)}"
        return f"{self.name} = {_text(value)}"

    def error(self, err: ndo.NdoError) -> ndo.NdoError:
        """The observer's refusal of this setting, reported at its source."""
        message = str(err)
        if self.flag is not None:
            return OptionError(f"{self.flag} {_text(self.value)}: {message}")
        if self.path is not None:
            if not message.startswith((f"{self.name} = ", f"{self.name}[")):
                message = f"{self.name} = {_toml_text(self.value)}: {message}"
            return FileError(self.path, self.line, self.column, f"[observer] {message}")
        return OptionError(f"{self.name} = {_text(self.value)} (the default): {message}")


@dataclass(frozen=True)
class ObserverSettings:
    """The observer, c, method and the guard, resolved from the flags and the
    arm file."""

    observer: Setting
    c: Setting
    method: Setting
    dtheta_max: Setting
    u_max: Setting
    dt_ratio_max: Setting
    on_fault: Setting

    @classmethod
    def resolve(cls, args: argparse.Namespace, arm_file: ArmFile) -> ObserverSettings:
        """The settings for arm_file's arm; a per-joint flag's one value is
        repeated for each of the arm's joints, and a flag with another count
        than one or the arm's joints is an OptionError."""
        n = joint_count(arm_file.arm)
        defaults: dict[str, tuple[Any, str | None]] = {
            "observer": (OBSERVERS[0], None),
            "c": (DEFAULT_C, "the paper's simulation gain"),
            "method": (DEFAULT_METHOD, None),
            "on_fault": (DEFAULT_ON_FAULT, None),
        }
        found = {}
        for name, flag in FLAGS.items():
            given = getattr(args, name, None)
            if given is not None and name in PER_JOINT:
                try:
                    given = per_joint(given, n)
                except ValueError as err:
                    raise OptionError(f"{flag} {_text(given)}: {err}") from None
            if given is not None:
                found[name] = Setting(name, given, flag=flag)
            elif name in arm_file.observer:
                key = arm_file.observer[name]
                found[name] = Setting(
                    name, key.value, path=arm_file.path, line=key.line, column=key.column
                )
            else:
                value, note = defaults.get(name, (None, None))
                found[name] = Setting(name, value, note=note)
        return cls(**found)

    @property
    def is_chen(self) -> bool:
        return self.observer.value == "chen"

    @property
    def is_tuned(self) -> bool:
        """Whether the observer and its gains are picked from the log (ndo.auto)."""
        return self.observer.value in TUNED

    def arguments(self) -> dict[str, Any]:
        """ndo.Observer's keyword arguments besides the arm, c and dt: the
        observer, its method (Chen's; for another observer only if given, so
        that it refuses it at its source) and the guard."""
        kwargs = {"observer": self.observer.value, **self.guard()}
        if self.is_chen or self.method.flag is not None or self.method.path is not None:
            kwargs["method"] = self.method.value
        return kwargs

    def guard(self) -> dict[str, Any]:
        """The observer's keyword arguments for the guard and fault policy."""
        kwargs: dict[str, Any] = {"on_fault": self.on_fault.value}
        for name in GUARD:
            value = getattr(self, name).value
            if value is not None:
                kwargs[name] = value
        return kwargs

    def for_argument(self, argument: str | None) -> Setting | None:
        """The setting an observer error is about (err.argument), if any."""
        if argument == "gain":
            return self.c
        if argument in FLAGS:
            return getattr(self, argument)
        return None

    def check(self, arm: ndo.Arm) -> None:
        """Refuses a bad gain or guard setting before any work is done (the
        method's stability depends on h, so it is checked with the log's)."""
        if self.is_tuned:
            for given in (self.c, self.method):
                if given.flag is not None or given.path is not None:
                    raise given.error(
                        ndo.ParameterError(
                            f"{given.name} = {given.value!r}: observer "
                            f"{self.observer.value!r} picks its gains from the log"
                        )
                    )
            # The guard alone, on an observer that takes any gain.
            kwargs = {**self.guard(), "observer": "momentum"}
        else:
            kwargs = self.arguments()
        try:
            ndo.Observer(arm, self.c.value, ndo.DEFAULT_DT, **kwargs)
        except ndo.NdoError as err:
            setting = self.for_argument(err.argument)
            if setting is None:
                raise
            raise setting.error(err) from err

    def summary(self) -> str:
        """One line: each setting and where it came from, settings of the same
        source together: ``c = 5 (--c), method foh, on_fault raise (default)``."""
        if self.is_tuned:
            settings = [self.observer]
        elif self.is_chen:
            settings = [self.c, self.method]
        else:
            settings = [self.observer, self.c]
        settings += [getattr(self, name) for name in GUARD if getattr(self, name).value is not None]
        settings.append(self.on_fault)
        groups: list[tuple[str, list[str]]] = []
        for setting in settings:
            if groups and groups[-1][0] == setting.origin:
                groups[-1][1].append(str(setting))
            else:
                groups.append((setting.origin, [str(setting)]))
        text = ", ".join(f"{', '.join(items)} ({origin})" for origin, items in groups)
        if all(getattr(self, name).value is None for name in GUARD):
            text += "; no guard limits"
        return text

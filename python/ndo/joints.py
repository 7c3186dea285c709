"""Per-joint values for an arm of any number of joints n.

An arm's joint count is its ``dof``. A per-joint value (a flag such as
``--u-max``, an ``[observer]`` key such as ``u_max``, a load torque, a
reference amplitude) is given either once, for every joint, or once per
joint: exactly n values. Log columns are numbered from 1: ``theta1`` to
``thetan``.
"""

from __future__ import annotations

from collections.abc import Sequence


def joint_count(arm: object) -> int:
    """The number of joints of an arm: its ``dof``."""
    dof = getattr(arm, "dof", None)
    if isinstance(dof, bool) or not isinstance(dof, int) or dof < 1:
        raise TypeError(f"arm: {arm!r} does not say how many joints it has (dof = {dof!r})")
    return dof


def joints_text(n: int) -> str:
    """``1 joint``, ``3 joints``."""
    return f"{n} joint" if n == 1 else f"{n} joints"


def parse_numbers(text: str) -> tuple[float, ...]:
    """``V`` or ``V1,V2,...``: one number or several, comma-separated (inf
    and nan as float() reads them). Raises ValueError naming the bad item."""
    parts = text.split(",")
    values = []
    for part in parts:
        try:
            values.append(float(part))
        except ValueError:
            what = "an empty item" if not part.strip() else f"{part!r} is not a number"
            raise ValueError(
                f"{text!r}: {what}; expected one number for every joint, or one per joint "
                "(V1,V2,...)"
            ) from None
    return tuple(values)


def count_error(values: Sequence[float], n: int) -> str | None:
    """Why values cannot be per-joint values of an n-joint arm, or None."""
    if len(values) in (1, n):
        return None
    return (
        f"{len(values)} values given for an arm of {joints_text(n)}: give one (for every "
        f"joint) or {n}, one per joint"
    )


def per_joint(values: Sequence[float], n: int) -> tuple[float, ...]:
    """values for each of n joints: one value repeated, or n values as they
    are. Raises ValueError (see count_error) otherwise."""
    problem = count_error(values, n)
    if problem is not None:
        raise ValueError(problem)
    return tuple(float(v) for v in values) * (n if len(values) == 1 else 1)


def numbered(prefix: str, n: int, suffix: str = "") -> list[str]:
    """``numbered("theta", 3)`` is ``["theta1", "theta2", "theta3"]``."""
    return [f"{prefix}{i + 1}{suffix}" for i in range(n)]

"""An identified arm as ARM.toml, the file ``ndo estimate --arm`` reads (``ndo.armfile``).

Every number is written with ``repr``, so that reading the file back gives the
identified parameters bit for bit. The two-link arm is written as [arm] (the
parameters of eq. (15)); a serial arm as [serial] with its joints' frames,
limits and armature and each body's identified mass, centre of mass and
inertia; both with the identified [friction].
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

import ndo
from ndo.friction_model import JointFriction
from ndo.identification import Identification


def _number(v: float) -> str:
    v = float(v)
    if math.isinf(v):
        return "inf" if v > 0 else "-inf"
    return repr(v)


def _list(values: Sequence[float] | np.ndarray) -> str:
    return "[" + ", ".join(_number(v) for v in values) + "]"


def _friction(friction: JointFriction) -> list[str]:
    return [
        "[friction]",
        f"coulomb = {_list(friction.coulomb)}",
        f"viscous = {_list(friction.viscous)}",
        f"offset = {_list(friction.offset)}",
    ]


def _two_link(arm: ndo.TwoLinkArm) -> list[str]:
    return ["[arm]"] + [
        f"{name} = {_number(getattr(arm, name))}" for name in ("j1", "j2", "j3", "x", "g1", "g2")
    ]


def _rpy(r: np.ndarray) -> tuple[float, float, float]:
    """URDF's roll, pitch, yaw of a rotation R = Rz(yaw) Ry(pitch) Rx(roll)."""
    pitch = math.asin(max(-1.0, min(1.0, -r[2, 0])))
    if abs(r[2, 0]) < 1.0 - 1e-12:
        roll = math.atan2(r[2, 1], r[2, 2])
        yaw = math.atan2(r[1, 0], r[0, 0])
    else:  # gimbal lock: only roll ± yaw is defined; put it all in yaw
        roll = 0.0
        yaw = math.atan2(-r[0, 1], r[1, 1])
    return roll, pitch, yaw


def _serial(arm: ndo.SerialArm) -> list[str]:
    lines = ["[serial]", f"gravity = {_list(arm.gravity)}"]
    names = arm.joint_names
    origins, axes = np.asarray(arm.joint_origins), np.asarray(arm.joint_axes)
    inertia = np.asarray(arm.body_inertia)
    inertia = (inertia + np.swapaxes(inertia, 1, 2)) / 2.0
    limits = np.asarray(arm.limits)
    for i in range(arm.dof):
        lines += ["", "[[serial.joint]]"]
        if names is not None:
            lines.append(f'name = "{names[i]}"')
        lines.append(f'type = "{arm.joint_type[i]}"')
        lines.append(f"axis = {_list(axes[i])}")
        lines.append(f"xyz = {_list(origins[i, :3, 3])}")
        lines.append(f"rpy = {_list(_rpy(origins[i, :3, :3]))}")
        lines.append(f"mass = {_number(arm.mass[i])}")
        lines.append(f"com = {_list(arm.com[i])}")
        ixx, ixy, ixz, iyy, iyz, izz = (
            inertia[i, 0, 0],
            inertia[i, 0, 1],
            inertia[i, 0, 2],
            inertia[i, 1, 1],
            inertia[i, 1, 2],
            inertia[i, 2, 2],
        )
        lines.append(f"inertia = {_list([ixx, ixy, ixz, iyy, iyz, izz])}")
        lines.append(f"armature = {_number(arm.armature[i])}")
        lower, upper, velocity, effort = limits[i]
        if arm.joint_type[i] != "continuous":
            lines.append(f"lower = {_number(lower)}")
            lines.append(f"upper = {_number(upper)}")
        lines.append(f"velocity = {_number(velocity)}")
        lines.append(f"effort = {_number(effort)}")
    return lines


def arm_file_text(result: Identification, header: Sequence[str] = ()) -> str:
    """The ARM.toml of an identification, with `header` lines as comments."""
    arm = result.arm
    body = _serial(arm) if isinstance(arm, ndo.SerialArm) else _two_link(arm)
    lines = [f"# {line}" for line in header]
    lines += [*body, "", *_friction(result.friction)]
    return "\n".join(lines) + "\n"

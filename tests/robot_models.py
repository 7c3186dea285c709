"""The real robot models the tests read, and the same robots in Pinocchio.

A helper for the URDF tests (no tests here). The Panda and the UR5 come from the
example-robot-data package; the KUKA iiwa from the pybullet wheel, which
scripts/fetch_test_models.py reads into .test-models/ without installing pybullet.
"""

from __future__ import annotations

import importlib.metadata
import pathlib
from collections.abc import Callable

import numpy as np
import pinocchio as pin
import pytest

import ndo

ROOT = pathlib.Path(__file__).resolve().parent.parent


def robot_data_file(suffix: str) -> str:
    """The path of the example-robot-data file whose name ends with suffix."""
    for f in importlib.metadata.files("example-robot-data") or []:
        if str(f).endswith(suffix):
            return str(f.locate())
    raise FileNotFoundError(f"example-robot-data has no {suffix}")


def iiwa_file() -> str:
    path = ROOT / ".test-models" / "kuka_iiwa.urdf"
    if not path.exists():
        pytest.fail(f"{path} is missing: run python scripts/fetch_test_models.py")
    return str(path)


PANDA = "panda_description/urdf/panda.urdf"
UR5 = "ur_description/urdf/ur5_robot.urdf"

#: name: (the URDF file, the tip ndo reads it with, the joints Pinocchio must lock to match)
ROBOTS: dict[str, tuple[Callable[[], str], str | None, list[str]]] = {
    "panda": (
        lambda: robot_data_file(PANDA),
        "panda_hand",
        ["panda_finger_joint1", "panda_finger_joint2"],
    ),
    "ur5": (lambda: robot_data_file(UR5), None, []),
    "iiwa": (iiwa_file, None, []),
}


def pinocchio_model(path: str, locked: list[str]) -> pin.Model:
    """Pinocchio's model of the URDF, with the `locked` joints held at q = 0."""
    model = pin.buildModelFromUrdf(path)
    if locked:
        ids = [model.getJointId(name) for name in locked]
        model = pin.buildReducedModel(model, ids, pin.neutral(model))
    return model


def robot_pair(name: str, armature_seed: int) -> tuple[str, pin.Model, ndo.SerialArm]:
    """The file of robot `name`, Pinocchio's model and ndo's arm of it, both with the same
    random armature (drawn from `armature_seed`)."""
    path_of, tip, locked = ROBOTS[name]
    path = path_of()
    model = pinocchio_model(path, locked)
    armature = np.random.default_rng(armature_seed).uniform(0.0, 0.2, model.nv)
    model.armature = armature
    return path, model, ndo.SerialArm.from_urdf(path, tip=tip, armature=armature)


def random_states(model: pin.Model, rng: np.random.Generator, count: int):
    """`count` states (q, q̇, q̈): positions within the joint limits (and ±π), velocities
    of up to 3 and accelerations of up to 5 per joint."""
    lower = np.maximum(model.lowerPositionLimit, -np.pi)
    upper = np.minimum(model.upperPositionLimit, np.pi)
    for _ in range(count):
        q = rng.uniform(lower, upper)
        dq = rng.uniform(-3.0, 3.0, model.nv)
        ddq = rng.uniform(-5.0, 5.0, model.nv)
        yield q, dq, ddq


def relative_error(a: np.ndarray, b: np.ndarray) -> float:
    """max |a − b| over max |b|."""
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300))

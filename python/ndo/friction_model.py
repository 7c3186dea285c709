"""A per-joint friction model that is linear in its parameters (docs/identification.md §3).

    F_i(q̇_i) = F_c,i sign(q̇_i) + F_v,i q̇_i + F_o,i

the torque friction takes from joint i (Coulomb, viscous and a constant offset,
which also absorbs a torque sensor's or a motor current's bias). It acts on the
arm as d = −F, the project's one sign convention: a positive F_c opposes a
positive velocity. sign(0) = 0, as in the paper's eq. (30).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

#: The friction terms, in the order of a joint's columns.
TERMS = ("coulomb", "viscous", "offset")


def term_names(n: int, terms: Sequence[str] = TERMS) -> list[str]:
    """``coulomb_1, viscous_1, offset_1, coulomb_2, ...``: joint by joint."""
    return [f"{term}_{i + 1}" for i in range(n) for term in terms]


def columns(dtheta: np.ndarray, terms: Sequence[str] = TERMS) -> np.ndarray:
    """The regressor of F(q̇) for time-first velocities (T, N): (T, N, N·len(terms)),
    joint i's terms in columns i·len(terms) + (0, 1, 2), zero on the other joints' rows."""
    dtheta = np.asarray(dtheta, dtype=np.float64)
    t, n = dtheta.shape
    per = {
        "coulomb": np.sign(dtheta),
        "viscous": dtheta,
        "offset": np.ones_like(dtheta),
    }
    out = np.zeros((t, n, n * len(terms)))
    joints = np.arange(n)
    for k, term in enumerate(terms):
        out[:, joints, joints * len(terms) + k] = per[term]
    return out


@dataclass(frozen=True)
class JointFriction:
    """F(q̇) = coulomb sign(q̇) + viscous q̇ + offset, per joint (N·m, N·m·s/rad, N·m)."""

    coulomb: np.ndarray
    viscous: np.ndarray
    offset: np.ndarray

    @classmethod
    def from_parameters(cls, values: np.ndarray, n: int) -> JointFriction:
        """From the parameter vector in the order of ``term_names(n)``."""
        v = np.asarray(values, dtype=np.float64).reshape(n, len(TERMS))
        return cls(v[:, 0].copy(), v[:, 1].copy(), v[:, 2].copy())

    @property
    def dof(self) -> int:
        return int(self.coulomb.size)

    def parameters(self) -> np.ndarray:
        """The parameter vector in the order of ``term_names``."""
        return np.column_stack([self.coulomb, self.viscous, self.offset]).ravel()

    def torque(self, dtheta: np.ndarray) -> np.ndarray:
        """F(q̇) for velocities (N,) or (T, N): what friction takes; d = −F."""
        w = np.asarray(dtheta, dtype=np.float64)
        return self.coulomb * np.sign(w) + self.viscous * w + self.offset

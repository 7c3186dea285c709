"""The two-link arm's regressors written out from eq. (15) in NumPy (no tests here).

An oracle independent of the Rust core: J(θ) θ̈ + G(θ, θ̇) = Φ(θ, θ̇, θ̈) π with
π = (j1, j2, j3, x, g1, g2), and the momentum form P = J θ̇ = Y_P π,
β = G − J̇ θ̇ = Y_β π (the gravity terms, and x sin θ2 θ̇1 (θ̇1 + θ̇2) on joint 2).
``Shim`` gives a TwoLinkArm these as methods, for code written against them.
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np

import ndo


def _angles(q: np.ndarray) -> tuple[np.ndarray, ...]:
    return np.cos(q[:, 1]), np.sin(q[:, 1]), np.cos(q[:, 0]), np.cos(q[:, 0] + q[:, 1])


def regressor(q, dq, ddq) -> np.ndarray:
    """Φ, (T, 2, 6), for (T, 2) states."""
    q, dq, ddq = (np.atleast_2d(np.asarray(a, dtype=float)) for a in (q, dq, ddq))
    c2, s2, c1, c12 = _angles(q)
    (w1, w2), (a1, a2) = dq.T, ddq.T
    phi = np.zeros((q.shape[0], 2, 6))
    phi[:, 0, 0] = a1
    phi[:, 0, 1] = a2
    phi[:, 0, 3] = 2 * c2 * a1 + c2 * a2 - s2 * (2 * w1 * w2 + w2**2)
    phi[:, 0, 4] = c1
    phi[:, 0, 5] = c12
    phi[:, 1, 1] = a1
    phi[:, 1, 2] = a2
    phi[:, 1, 3] = c2 * a1 + s2 * w1**2
    phi[:, 1, 5] = c12
    return phi


def momentum_regressor(q, dq) -> tuple[np.ndarray, np.ndarray]:
    """(Y_P, Y_β), each (T, 2, 6), for (T, 2) states."""
    q, dq = (np.atleast_2d(np.asarray(a, dtype=float)) for a in (q, dq))
    c2, s2, c1, c12 = _angles(q)
    w1, w2 = dq.T
    yp = np.zeros((q.shape[0], 2, 6))
    yb = np.zeros_like(yp)
    yp[:, 0, 0] = w1
    yp[:, 0, 1] = w2
    yp[:, 0, 3] = c2 * (2 * w1 + w2)
    yp[:, 1, 1] = w1
    yp[:, 1, 2] = w2
    yp[:, 1, 3] = c2 * w1
    yb[:, 0, 4] = c1
    yb[:, 0, 5] = c12
    yb[:, 1, 3] = s2 * w1 * (w1 + w2)
    yb[:, 1, 5] = c12
    return yp, yb


def parameters(arm: ndo.TwoLinkArm) -> np.ndarray:
    """π of a TwoLinkArm."""
    return np.array([arm.j1, arm.j2, arm.j3, arm.x, arm.g1, arm.g2])


class Shim:
    """A TwoLinkArm with the regressor methods above."""

    dof = 2
    parameter_names: ClassVar[list[str]] = ["j1", "j2", "j3", "x", "g1", "g2"]

    def __init__(self, arm: ndo.TwoLinkArm) -> None:
        self.inner = arm

    @property
    def parameters(self) -> np.ndarray:
        return parameters(self.inner)

    def regressor(self, q, dq, ddq) -> np.ndarray:
        return regressor(q, dq, ddq)

    def momentum_regressor(self, q, dq) -> tuple[np.ndarray, np.ndarray]:
        return momentum_regressor(q, dq)

    def with_parameters(self, pi) -> Shim:
        return Shim(ndo.TwoLinkArm(*(float(v) for v in pi)))

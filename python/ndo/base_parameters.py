"""The identifiable combinations of an arm's parameters (docs/identification.md §2).

The dynamics are linear in the parameters, τ = Φ(q, q̇, q̈) π, but some columns
of Φ are combinations of others for every motion of the arm: a body's mass and
the first moments of the bodies after it enter only through sums, a joint fixed
to the base turns only about its own axis, and so on. Only the base parameters

    β = π_I + K π_D

can be found from data (M. Gautier, W. Khalil, "Direct calculation of minimum
set of inertial parameters of serial robots", IEEE Trans. Robotics and
Automation 6(3), 1990, and Gautier 1991 for the numerical form used here).
Φ is stacked over random states of the whole joint space, its columns are
scaled to unit norm (so that units do not decide), and a QR decomposition in
the parameters' own order keeps column j when it is not a combination of the
columns kept before it (|R_jj| above a small fraction of the largest). The
kept columns I give Φ π = Φ_I β, with K the least-squares solution of
Φ_D = Φ_I K. Keeping the earlier column of a dependent pair puts the
combination on the body nearer the base, as Khalil's regrouping does, and
makes the choice depend on the model alone, never on the log.

Whether a particular log excites every base parameter is another question,
answered by the identification itself (``ndo.identification``).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

#: |R_jj| / max |R_ii| below which a scaled column counts as a combination of
#: the ones before it. Exact dependences give 1e-13 and below; the weakest
#: genuine column of a 7-joint arm's stacked regressor stays above 1e-6.
DEPENDENCE_TOLERANCE = 1e-9
#: A column whose norm is below this fraction of the largest is rounding
#: noise, not a column.
ZERO_COLUMN = 1e-10
#: Coefficients of K smaller than this (relative to the largest) are rounding.
REGROUPING_ROUNDING = 1e-10

Regressor = Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]


@dataclass(frozen=True)
class BaseParameters:
    """Which parameters are identifiable, and how the others regroup into them.

    names: the full parameter vector's names, in its order (P of them).
    independent: indices of the parameters kept, one per base parameter (B).
    dependent: indices of the others (P − B).
    regrouping: K, (B, P − B): base parameter b is π[independent[b]] +
      Σ_k K[b, k] π[dependent[k]].
    """

    names: tuple[str, ...]
    independent: np.ndarray
    dependent: np.ndarray
    regrouping: np.ndarray

    @classmethod
    def of(
        cls,
        regressor: Regressor,
        names: Sequence[str],
        states: tuple[np.ndarray, np.ndarray, np.ndarray],
        tolerance: float = DEPENDENCE_TOLERANCE,
    ) -> BaseParameters:
        """The base parameters of the regressor stacked over states (q, q̇, q̈),
        each (S, N): random states of the whole joint space, so that the
        result belongs to the model, not to a motion."""
        phi = np.asarray(regressor(*states), dtype=np.float64)
        if phi.ndim != 3 or phi.shape[2] != len(names):
            raise ValueError(
                f"regressor: shape {phi.shape} does not have {len(names)} parameter columns"
            )
        stacked = phi.reshape(-1, phi.shape[2])
        norms = np.linalg.norm(stacked, axis=0)
        # A column that is zero everywhere (gravity on a horizontal arm, a
        # first moment along a joint axis that only rounding errors see) is
        # not identifiable at all; scaled to unit norm, rounding noise would
        # look independent of everything.
        live = norms > ZERO_COLUMN * norms.max()
        scaled = np.zeros_like(stacked)
        scaled[:, live] = stacked[:, live] / norms[live]
        r = np.linalg.qr(scaled, mode="r")
        pivots = np.abs(np.diag(r))
        keep = live & (pivots > tolerance * pivots.max())
        independent = np.flatnonzero(keep)
        dependent = np.flatnonzero(~keep)
        if dependent.size:
            k, *_ = np.linalg.lstsq(stacked[:, independent], stacked[:, dependent], rcond=None)
            k[np.abs(k) < REGROUPING_ROUNDING * max(np.abs(k).max(), 1.0)] = 0.0
        else:
            k = np.zeros((independent.size, 0))
        return cls(tuple(names), independent, dependent, k)

    @property
    def count(self) -> int:
        """B, the number of base parameters."""
        return int(self.independent.size)

    def base(self, pi: np.ndarray) -> np.ndarray:
        """β = π_I + K π_D of a full parameter vector (P,)."""
        pi = np.asarray(pi, dtype=np.float64)
        return pi[self.independent] + self.regrouping @ pi[self.dependent]

    def full(
        self, beta: np.ndarray, prior: np.ndarray, scale: np.ndarray | None = None
    ) -> np.ndarray:
        """A full parameter vector with these base parameters, as close to the
        prior as they allow: the change Δ = π − prior of least Σ (Δ_k / s_k)²
        with β(prior + Δ) = β,

            Δ = S² Aᵀ (A S² Aᵀ)⁻¹ (β − A prior),   A = [1 K] (β = A π),

        so that a regrouped difference is shared among the parameters of its
        combination in proportion to their scales s (default: all 1) rather
        than put on the one kept. With s = |prior| a prior wrong by the same
        factor everywhere is corrected by that factor everywhere. Every such
        vector has the same dynamics; the choice only keeps the bodies as
        physical as the prior's."""
        prior = np.asarray(prior, dtype=np.float64)
        a = np.zeros((self.count, prior.size))
        a[np.arange(self.count), self.independent] = 1.0
        a[:, self.dependent] = self.regrouping
        s2 = np.ones(prior.size) if scale is None else np.asarray(scale, dtype=np.float64) ** 2
        gap = np.asarray(beta, dtype=np.float64) - a @ prior
        weighted = a * s2
        change = weighted.T @ np.linalg.solve(weighted @ a.T, gap)
        return prior + change

    def columns(self, phi: np.ndarray) -> np.ndarray:
        """Φ_I: the base regressor, the columns of Φ (…, P) that are kept."""
        return np.asarray(phi)[..., self.independent]

    def describe(self, b: int, digits: int = 4) -> str:
        """Base parameter b as its combination, e.g. ``izz_1 + armature_1 + 0.09 m_2``."""
        text = self.names[self.independent[b]]
        for k, coefficient in zip(self.dependent, self.regrouping[b], strict=True):
            if coefficient == 0.0:
                continue
            magnitude = abs(coefficient)
            sign = "+" if coefficient > 0 else "−"
            factor = "" if np.isclose(magnitude, 1.0, rtol=1e-9) else f"{magnitude:.{digits}g} "
            text += f" {sign} {factor}{self.names[k]}"
        return text

    def unidentifiable(self) -> list[str]:
        """The parameters that appear in no base parameter: their columns are
        zero for every motion (the combination they would join is empty)."""
        used = np.any(self.regrouping != 0.0, axis=0)
        return [self.names[k] for k, u in zip(self.dependent, used, strict=True) if not u]

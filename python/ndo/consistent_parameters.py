"""Physically consistent full parameters with given base parameters (identification.md §4).

The base parameters fix only combinations of a serial chain's inertial parameters; the rest
(the null space of β = A π) changes nothing in the dynamics and is chosen here so that every
body is a body: its pseudo-inertia

    J = [ Σ    h ]      Σ = ½ tr(Ī) 1 − Ī = ∫ x xᵀ dm,   h = m c,
        [ hᵀ   m ]

is positive semi-definite (P. Wensing, S. Kim, J.-J. Slotine, "Linear matrix inequalities for
physically consistent inertial parameter identification", IEEE RA-L 3(1), 2018), which holds
iff m ≥ 0, Ī ⪰ 0 and its principal moments satisfy the triangle inequality. Each body is
written as J = U Uᵀ with U upper triangular and its diagonal e^(α) (the log-Cholesky
parameters of C. Rucker, P. Wensing, IEEE RA-L 7(2), 2022), each armature as a², so that every
vector of these parameters is consistent. Levenberg–Marquardt then minimises

    Σ_b ((A π − β)_b / σ_b)² · w  +  Σ_k ((π_k − prior_k) / s_k)²

from the prior, with w large: the base parameters are met (then exactly, by the least
correction, which is checked to keep the bodies consistent) and the rest stays as close to
the prior as consistency allows. If the base parameters themselves cannot come from
consistent bodies, no such vector exists, and the caller refuses the identification.
"""

from __future__ import annotations

import numpy as np

from ndo.base_parameters import BaseParameters

#: How closely the base parameters are met before the exact correction: relative to each
#: (and to a thousandth of the largest, for those near 0).
BASE_TOLERANCE = 1e-7
ITERATIONS = 300
#: Each body's pseudo-inertia stays this fraction of its prior's trace inside the set.
MARGIN = 1e-6


def _body_from_cholesky(theta: np.ndarray, margin: float = 0.0) -> np.ndarray:
    """A body's 10 parameters (m, m c, Ixx, Ixy, Iyy, Ixz, Iyz, Izz about its origin) from
    its log-Cholesky parameters: α on the diagonal of U, then the six above it."""
    u = np.zeros((4, 4))
    u[np.diag_indices(4)] = np.exp(np.clip(theta[:4], -60.0, 60.0))
    u[np.triu_indices(4, 1)] = theta[4:]
    j = u @ u.T + margin * np.eye(4)
    sigma, h, m = j[:3, :3], j[:3, 3], j[3, 3]
    rot = np.trace(sigma) * np.eye(3) - sigma
    return np.array([m, *h, rot[0, 0], rot[0, 1], rot[1, 1], rot[0, 2], rot[1, 2], rot[2, 2]])


def _pseudo_inertia(pi: np.ndarray) -> np.ndarray:
    """J of a body's 10 parameters."""
    m, h = pi[0], pi[1:4]
    rot = np.array(
        [[pi[4], pi[5], pi[7]], [pi[5], pi[6], pi[8]], [pi[7], pi[8], pi[9]]], dtype=np.float64
    )
    j = np.zeros((4, 4))
    j[:3, :3], j[:3, 3], j[3, :3], j[3, 3] = 0.5 * np.trace(rot) * np.eye(3) - rot, h, h, m
    return j


def _cholesky_of_body(pi: np.ndarray, floor: float, margin: float = 0.0) -> np.ndarray:
    """The log-Cholesky parameters of a body's 10 parameters, its pseudo-inertia first
    lifted to at least `floor` on its eigenvalues (a point mass or a thin rod has a
    singular J, which has no logarithm)."""
    j = _pseudo_inertia(pi) - margin * np.eye(4)
    w, v = np.linalg.eigh(j)
    j = (v * np.maximum(w, floor)) @ v.T
    # J = U Uᵀ with U upper triangular: the Cholesky factor of J reversed.
    flip = np.eye(4)[::-1]
    lower = np.linalg.cholesky(flip @ j @ flip)
    u = flip @ lower @ flip
    return np.concatenate([np.log(np.diag(u)), u[np.triu_indices(4, 1)]])


def _start(pi: np.ndarray, n: int, margins: np.ndarray) -> np.ndarray:
    """The consistent parameters of the bodies and armatures π (the prior's)."""
    floor = 1e-9 * max(float(np.abs(pi[: 10 * n]).max()), 1.0)
    bodies = [_cholesky_of_body(pi[10 * j : 10 * j + 10], floor, margins[j]) for j in range(n)]
    return np.concatenate([*bodies, np.sqrt(np.maximum(pi[10 * n :], 0.0))])


def _body_jacobian(theta: np.ndarray, margin: float) -> np.ndarray:
    """d(body parameters)/d(log-Cholesky parameters), 10 × 10, by central differences
    (each a 4 × 4 product: cheap and accurate to ~1e-10)."""
    out = np.empty((10, 10))
    for k in range(10):
        h = 1e-6 * max(1.0, abs(theta[k]))
        e = np.zeros(10)
        e[k] = h
        forward = _body_from_cholesky(theta + e, margin)
        out[:, k] = (forward - _body_from_cholesky(theta - e, margin)) / (2 * h)
    return out


def consistent_full(
    base: BaseParameters,
    beta: np.ndarray,
    prior: np.ndarray,
    scale: np.ndarray,
    bodies: int,
) -> np.ndarray:
    """The full parameters (bodies' 10 each, then their armatures, then the rest, which
    must be base parameters of their own, such as friction) with base parameters β and
    every body consistent, closest to the prior in the units of scale.

    Gauss–Newton on the consistent parameterization with the base parameters as linear
    constraints: each step solves the linearised problem

        min ‖S⁻¹ (π + G δ − prior)‖²   subject to   A (π + G δ) = β

    (G = ∂π/∂θ, block diagonal) from its KKT system, and is halved until it reduces the
    constraints' violation or, with them met, the distance."""
    n = bodies
    m = 11 * n
    a = np.zeros((base.count, prior.size))
    a[np.arange(base.count), base.independent] = 1.0
    a[:, base.dependent] = base.regrouping
    rows = np.flatnonzero(np.any(a[:, :m] != 0.0, axis=1))
    if np.any(a[rows, m:] != 0.0) or np.any(a[np.setdiff1d(np.arange(base.count), rows), :m]):
        raise ValueError("the parameters after the armatures must be base parameters of their own")
    c_mat, target = a[np.ix_(rows, np.arange(m))], beta[rows]
    out = base.full(beta, prior)  # the parameters after the armatures: their β
    weight = 1.0 / scale[:m] ** 2
    size = float(np.abs(target).max())

    def params(theta: np.ndarray) -> np.ndarray:
        bodies_ = [_body_from_cholesky(theta[10 * j : 10 * j + 10], margins[j]) for j in range(n)]
        return np.concatenate([*bodies_, theta[10 * n :] ** 2])

    def merit(pi: np.ndarray) -> tuple[float, float]:
        return float(np.abs(c_mat @ pi - target).max()) / size, float(
            ((pi - prior[:m]) ** 2 * weight).sum()
        )

    # Every body keeps J ⪰ margin·1, a millionth of its prior's size, so that the exact
    # correction at the end cannot push one that lands on the boundary out of the set.
    margins = np.array(
        [MARGIN * np.trace(_pseudo_inertia(prior[10 * j : 10 * j + 10])) for j in range(n)]
    )
    theta = _start(prior[:m], n, margins)
    pi = params(theta)
    violation, distance = merit(pi)
    for _ in range(ITERATIONS):
        g = np.zeros((m, m))
        for j in range(n):
            block = slice(10 * j, 10 * j + 10)
            g[block, block] = _body_jacobian(theta[block], margins[j])
        g[10 * n :, 10 * n :] = np.diag(2.0 * theta[10 * n :])
        h = g.T @ (g * weight[:, None])
        h += 1e-10 * np.trace(h) / m * np.eye(m)
        c = c_mat @ g
        kkt = np.block([[h, c.T], [c, np.zeros((c.shape[0], c.shape[0]))]])
        rhs = np.concatenate([-g.T @ ((pi - prior[:m]) * weight), target - c_mat @ pi])
        step = np.linalg.lstsq(kkt, rhs, rcond=None)[0][:m]
        for _ in range(40):
            trial = theta + step
            pi_trial = params(trial)
            v, d = merit(pi_trial)
            if np.all(np.isfinite(pi_trial)) and (
                v < violation * (1 - 1e-4) or (v <= max(violation, BASE_TOLERANCE) and d < distance)
            ):
                break
            step = step / 2
        else:
            break
        moved = violation - v + (distance - d) / max(distance, 1e-300)
        theta, pi, violation, distance = trial, pi_trial, v, d
        if violation <= BASE_TOLERANCE and abs(moved) < 1e-12:
            break
    out[:m] = pi
    return out

"""The core's N×N matrix exponential (Padé [13/13] with scaling and squaring) against
scipy.linalg.expm: within 1e-12 relative on the matrices the observer exponentiates
(−h Y M(q)⁻¹ of real arms), on stable matrices up to ‖A‖₁ = 1000 and on random ones of
‖A‖₁ up to about 20.

Random matrices of larger norm are left out on purpose: a random A with ‖A‖₁ = 300 has
eigenvalues near +√n·40, and exp is then so ill-conditioned that two correct
implementations differ by 1e-12 or more (measured: 1.6e-13 to 6e-12 at 7×7), so the
comparison would say nothing about either. The observer never exponentiates such a matrix:
−L h has its eigenvalues in the left half-plane."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg

import ndo
from ndo import _ndo
from robot_models import PANDA, robot_data_file

TOLERANCE = 1e-12


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.linalg.norm(a - b, 1) / np.linalg.norm(b, 1))


@pytest.mark.parametrize("n", range(1, 8))
def test_random_matrices_over_eight_decades(n):
    rng = np.random.default_rng(100 + n)
    worst = 0.0
    for scale in np.logspace(-4, 0.5, 12):
        for _ in range(20):
            a = rng.normal(size=(n, n)) * scale
            worst = max(worst, _rel(_ndo._expm(a), scipy.linalg.expm(a)))
    assert worst <= TOLERANCE, worst


@pytest.mark.parametrize("n", [3, 5, 7])
def test_stable_matrices_up_to_a_norm_of_1000(n):
    """A = −(S + K) with S symmetric positive definite and K skew: the shape of −L h.

    Up to a scale of 100 exp(A) is at least 1e-10 and the relative error is compared; beyond
    it exp(A) is below 1e-18 (a mode that has long decayed), its relative error says
    nothing, and both implementations are compared by the absolute error instead."""
    rng = np.random.default_rng(200 + n)
    worst, worst_absolute = 0.0, 0.0
    for scale in np.logspace(-3, 3, 13):
        for _ in range(10):
            b = rng.normal(size=(n, n))
            k = rng.normal(size=(n, n))
            a = -scale * (b @ b.T / n + 0.05 * np.eye(n) + 0.3 * (k - k.T))
            expected, ours = scipy.linalg.expm(a), _ndo._expm(a)
            if scale <= 100:
                worst = max(worst, _rel(ours, expected))
            else:
                worst_absolute = max(worst_absolute, float(np.abs(ours - expected).max()))
    assert worst <= TOLERANCE, worst
    assert worst_absolute <= 1e-17, worst_absolute


def test_the_observers_matrices_on_the_panda():
    """A = −h c M(q)⁻¹ at 1 kHz for c from 1 to 500 (λ(L)·h up to about 50)."""
    path = robot_data_file(PANDA)
    arm = ndo.SerialArm.from_urdf(path, tip="panda_hand", armature=[0.1] * 7)
    rng = np.random.default_rng(3)
    lower, upper = arm.limits[:, 0], arm.limits[:, 1]
    worst = 0.0
    for c in (1.0, 20.0, 100.0, 500.0):
        for _ in range(50):
            q = rng.uniform(lower, upper)
            a = -1e-3 * c * np.linalg.inv(arm.inertia(q))
            worst = max(worst, _rel(_ndo._expm(a), scipy.linalg.expm(a)))
    assert worst <= TOLERANCE, worst


def test_bad_shapes_are_input_errors():
    with pytest.raises(ndo.InputError, match="square"):
        _ndo._expm(np.zeros((2, 3)))
    with pytest.raises(ndo.InputError, match="8×8"):
        _ndo._expm(np.zeros((8, 8)))
    assert np.isnan(_ndo._expm(np.full((3, 3), np.nan))).all()

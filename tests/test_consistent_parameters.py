"""Choosing physically consistent bodies for given base parameters (ndo.consistent_parameters)."""

from __future__ import annotations

import numpy as np
import pytest

import ndo
from ndo.consistent_parameters import consistent_full
from ndo.identification import _parameter_scales, base_parameters
from robot_models import ROBOTS


@pytest.fixture(scope="module")
def panda() -> ndo.SerialArm:
    path, tip, _ = ROBOTS["panda"]
    return ndo.SerialArm.from_urdf(path(), tip=tip, armature=[0.25, 0.25, 0.2, 0.2, 0.1, 0.1, 0.05])


def _full(arm: ndo.SerialArm) -> np.ndarray:
    return np.concatenate([arm.parameters, np.zeros(3 * arm.dof)])


def test_a_prior_that_would_break_a_body_is_split_consistently(panda):
    base = base_parameters(panda)
    truth = _full(panda)
    beta = base.base(truth)
    # The prior's armature of joint 1 is twice the truth: meeting izz_1 + iyy_2 + armature_1
    # by moving izz_1 alone would make it negative.
    prior = truth.copy()
    prior[70] *= 2.0
    scale = _parameter_scales(prior, panda)
    naive = prior.copy()
    naive[base.independent] = beta - base.regrouping @ prior[base.dependent]
    with pytest.raises(ndo.ParameterError, match=r"inertia\[0\]"):
        panda.with_parameters(naive[:77])
    chosen = consistent_full(base, beta, prior, scale, panda.dof)
    exact = base.full(beta, chosen, scale)
    arm = panda.with_parameters(exact[:77])  # every body consistent, or this raises
    np.testing.assert_allclose(base.base(exact), beta, rtol=1e-12, atol=1e-12)
    # Same dynamics as the truth: only the unidentifiable split differs.
    rng = np.random.default_rng(0)
    for _ in range(10):
        q, dq, ddq = rng.normal(size=(3, 7))
        np.testing.assert_allclose(
            arm.inverse_dynamics(q, dq, ddq),
            panda.inverse_dynamics(q, dq, ddq),
            rtol=1e-9,
            atol=1e-9,
        )


def test_base_parameters_no_body_can_have_are_not_met(panda):
    base = base_parameters(panda)
    truth = _full(panda)
    beta = base.base(truth)
    # izz_1 + iyy_2 + armature_1 < 0: three quantities that are each ≥ 0 for real bodies.
    b = next(i for i in range(base.count) if base.describe(i).startswith("izz_1"))
    beta[b] = -0.1
    scale = _parameter_scales(truth, panda)
    chosen = consistent_full(base, beta, truth, scale, panda.dof)
    assert base.base(chosen)[b] > 0.0  # the nearest consistent vector misses it
    exact = base.full(beta, chosen, scale)
    with pytest.raises(ndo.ParameterError):
        panda.with_parameters(exact[:77])

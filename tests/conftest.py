"""Shared fixtures and the hypothesis profiles.

The "ci" profile (default) keeps the suite within CI's budget; set
NDO_HYPOTHESIS_PROFILE=thorough for a long search.
"""

import os

import numpy as np
import pytest
from hypothesis import HealthCheck, settings
from hypothesis import strategies as st

import ndo

settings.register_profile(
    "ci",
    max_examples=60,
    deadline=None,
    # The same examples every run, so a CI result is reproducible; the
    # thorough profile searches afresh. No example database either: examples
    # saved by an earlier (thorough or failing) run must not change this one.
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow],
    print_blob=True,
)
settings.register_profile(
    "thorough",
    max_examples=3000,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
    print_blob=True,
)
settings.load_profile(os.environ.get("NDO_HYPOTHESIS_PROFILE", "ci"))


@st.composite
def physical_arms(draw: st.DrawFn, gravity: bool = True) -> ndo.TwoLinkArm:
    """Random valid arms built from physical links (small to large arms)."""
    l1 = draw(st.floats(0.1, 1.2))
    m1 = draw(st.floats(0.2, 8.0))
    m2 = draw(st.floats(0.1, 5.0))
    l2 = draw(st.floats(0.1, 1.0))
    lc1 = draw(st.floats(0.2, 0.8)) * l1
    lc2 = draw(st.floats(0.2, 0.8)) * l2
    return ndo.TwoLinkArm.from_links(
        m1=m1,
        m2=m2,
        l1=l1,
        lc1=lc1,
        lc2=lc2,
        i1=m1 * l1 * l1 / 12.0,
        i2=m2 * l2 * l2 / 12.0,
        a1=draw(st.floats(0.0, 0.02)),
        a2=draw(st.floats(0.0, 0.02)),
        g=draw(st.sampled_from([0.0, 9.81])) if gravity else 0.0,
    )


@pytest.fixture
def arm() -> ndo.TwoLinkArm:
    return ndo.TwoLinkArm.default()


def y_matrix(c: float) -> np.ndarray:
    """The paper's gain Y = c [[1, 0], [1, 1]] (eq. 16)."""
    return c * np.array([[1.0, 0.0], [1.0, 1.0]])

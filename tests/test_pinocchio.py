"""External ground truth for the arm model: Pinocchio's rigid-body algorithms.

The planar two-link arm is built in Pinocchio from physical link parameters, exactly as
``ndo.TwoLinkArm.from_links`` documents them: θ1 from the horizontal, θ2 relative to link 1,
both revolute about z; gravity along −y with magnitude g; link 1's centre of mass at lc1 along
link 1's x axis, joint 2 at l1, link 2's centre of mass at lc2 along link 2's x axis; i1, i2 the
links' inertias about their centres of mass (about z; the out-of-plane moments are drawn at
random to show that they do not matter); a1, a2 the reflected rotor inertias as
``model.armature``.

Pinocchio is the truth everywhere here: ndo's model is only ever the thing under test.

* ``pinocchio.crba`` (upper triangle, symmetrised) against ``arm.inertia(θ)``;
* ``pinocchio.rnea(model, data, q, v, 0)`` against ``arm.bias(θ, θ̇)``;
* ``pinocchio.aba(model, data, q, v, T + d)`` against ``arm.forward_dynamics(θ, θ̇, T, d)``.

Tolerance: 1e-10 relative to the size of the quantity compared, as an absolute bound on every
entry. The size is computed from the physical parameters and Pinocchio's results, never from
ndo's: ``max |M|`` for the inertia; the sum of the magnitudes of the terms that make up G,
``m2 l1 lc2 (|θ̇1| + |θ̇2|)² + g (m1 lc1 + m2 (l1 + lc2))``, for the bias; and
``‖M⁻¹‖ (‖T‖ + ‖d‖ + size of G)`` for θ̈. Double-precision rounding is ~1e-16 of these, so
1e-10 leaves six orders of magnitude for benign rounding and none for a modelling error (a
wrong sign, a missing term or a factor of two is of order 1 in these units).
"""

import math

import numpy as np
import pinocchio
import pytest
from hypothesis import given
from hypothesis import strategies as st

import ndo

RTOL = 1e-10

# LinkParameters::DEFAULT in crates/ndo-core/src/two_link/arm.rs, copied here as literals so that
# the reference does not come from the code under test.
DEFAULT_LINKS = {
    "m1": 1.2,
    "m2": 0.8,
    "l1": 0.30,
    "lc1": 0.15,
    "lc2": 0.125,
    "i1": 1.2 * 0.30**2 / 12.0,
    "i2": 0.8 * 0.25**2 / 12.0,
    "a1": 2e-6 * 50.0**2,
    "a2": 2e-6 * 50.0**2,
    "g": 0.0,
}


def pinocchio_arm(links: dict, out_of_plane: tuple[float, float] = (1.0, 1.0)) -> pinocchio.Model:
    """The planar two-link arm as a Pinocchio model.

    ``out_of_plane`` scales the links' x and y principal moments relative to the in-plane one
    (i1, i2 about z); in a planar motion about z they must not change any joint torque.
    """
    model = pinocchio.Model()
    fx, fy = out_of_plane
    j1 = model.addJoint(0, pinocchio.JointModelRZ(), pinocchio.SE3.Identity(), "joint1")
    model.appendBodyToJoint(
        j1,
        pinocchio.Inertia(
            links["m1"],
            np.array([links["lc1"], 0.0, 0.0]),
            np.diag([fx * links["i1"], fy * links["i1"], links["i1"]]),
        ),
        pinocchio.SE3.Identity(),
    )
    j2 = model.addJoint(
        j1,
        pinocchio.JointModelRZ(),
        pinocchio.SE3(np.eye(3), np.array([links["l1"], 0.0, 0.0])),
        "joint2",
    )
    model.appendBodyToJoint(
        j2,
        pinocchio.Inertia(
            links["m2"],
            np.array([links["lc2"], 0.0, 0.0]),
            np.diag([fx * links["i2"], fy * links["i2"], links["i2"]]),
        ),
        pinocchio.SE3.Identity(),
    )
    model.gravity = pinocchio.Motion(np.array([0.0, -links["g"], 0.0]), np.zeros(3))
    model.armature = np.array([links["a1"], links["a2"]])
    return model


def mass_matrix(model: pinocchio.Model, data: pinocchio.Data, q: np.ndarray) -> np.ndarray:
    """CRBA fills the upper triangle; symmetrise it."""
    upper = np.triu(pinocchio.crba(model, data, q))
    return upper + np.triu(upper, 1).T


def bias_size(links: dict, v: np.ndarray) -> float:
    """Sum of the magnitudes of the terms that make up G (see the module docstring)."""
    coriolis = links["m2"] * links["l1"] * links["lc2"] * (abs(v[0]) + abs(v[1])) ** 2
    gravity = abs(links["g"]) * (
        links["m1"] * links["lc1"] + links["m2"] * (links["l1"] + links["lc2"])
    )
    return coriolis + gravity


def check_against_pinocchio(
    links: dict,
    arm: ndo.TwoLinkArm,
    q: np.ndarray,
    v: np.ndarray,
    tau: np.ndarray,
    d: np.ndarray,
    out_of_plane: tuple[float, float] = (1.0, 1.0),
) -> None:
    model = pinocchio_arm(links, out_of_plane)
    data = model.createData()

    m_pin = mass_matrix(model, data, q)
    np.testing.assert_allclose(
        arm.inertia(q), m_pin, rtol=0.0, atol=RTOL * np.abs(m_pin).max(), err_msg="J(θ)"
    )

    g_size = bias_size(links, v)
    g_pin = pinocchio.rnea(model, data, q, v, np.zeros(2))
    # g_size is 0 only for a resting horizontal arm, where both must be exactly zero.
    np.testing.assert_allclose(
        arm.bias(q, v), g_pin, rtol=0.0, atol=RTOL * g_size, err_msg="G(θ, θ̇)"
    )

    a_size = np.linalg.norm(np.linalg.inv(m_pin), 2) * (
        np.linalg.norm(tau) + np.linalg.norm(d) + g_size
    )
    a_pin = pinocchio.aba(model, data, q, v, tau + d)
    np.testing.assert_allclose(
        arm.forward_dynamics(q, v, tau, d), a_pin, rtol=0.0, atol=RTOL * a_size, err_msg="θ̈"
    )
    a_pin0 = pinocchio.aba(model, data, q, v, tau)
    np.testing.assert_allclose(
        arm.forward_dynamics(q, v, tau), a_pin0, rtol=0.0, atol=RTOL * a_size, err_msg="θ̈, d=0"
    )


def test_armature_is_a_diagonal_rotor_inertia():
    """Pinocchio's armature adds a1 to M11 and a2 to M22 and nothing else, in crba, rnea
    (as armature · q̈) and aba alike, which is what from_links does with a1 and a2."""
    links = dict(DEFAULT_LINKS, g=9.81, a1=0.013, a2=0.004)
    with_rotors = pinocchio_arm(links)
    without = pinocchio_arm(dict(links, a1=0.0, a2=0.0))
    dw, do = with_rotors.createData(), without.createData()
    q, v, a = np.array([0.4, -1.3]), np.array([2.0, -3.0]), np.array([5.0, -7.0])
    diff = mass_matrix(with_rotors, dw, q) - mass_matrix(without, do, q)
    np.testing.assert_allclose(diff, np.diag([0.013, 0.004]), rtol=0.0, atol=1e-15)
    np.testing.assert_allclose(
        pinocchio.rnea(with_rotors, dw, q, v, a) - pinocchio.rnea(without, do, q, v, a),
        [0.013 * 5.0, 0.004 * -7.0],
        rtol=0.0,
        atol=1e-13,
    )
    tau = np.array([0.7, -0.3])
    expected = np.linalg.solve(
        mass_matrix(with_rotors, dw, q), tau - pinocchio.rnea(with_rotors, dw, q, v, np.zeros(2))
    )
    np.testing.assert_allclose(
        pinocchio.aba(with_rotors, dw, q, v, tau), expected, rtol=0.0, atol=1e-11
    )


def test_default_arm_is_the_default_links():
    assert ndo.TwoLinkArm.default() == ndo.TwoLinkArm.from_links(**DEFAULT_LINKS)


@pytest.mark.parametrize("g", [0.0, 9.81])
@pytest.mark.parametrize(
    ("q", "v"),
    [
        ((0.0, 0.0), (0.0, 0.0)),
        ((0.3, -1.1), (1.5, -2.0)),
        ((-2.0, math.pi / 2), (-4.0, 0.5)),
        ((1.0, math.pi), (0.0, 7.0)),
        ((5.0, -0.2), (3.0, 3.0)),
    ],
)
def test_default_arm_matches_pinocchio(g, q, v):
    # The default arm itself (g = 0), and the same links in a vertical plane.
    links = dict(DEFAULT_LINKS, g=g)
    arm = ndo.TwoLinkArm.default() if g == 0.0 else ndo.TwoLinkArm.from_links(**links)
    check_against_pinocchio(
        links,
        arm,
        np.array(q),
        np.array(v),
        tau=np.array([0.8, -0.25]),
        d=np.array([-0.0541, 0.0176]),
    )


@st.composite
def physical_links(draw: st.DrawFn) -> dict:
    """Physical links of small to large arms; gravity on or off.

    i2 > 0 always (link 2 has a length), so J(θ) is never singular; everything else may be at
    the edge of its range (m1 = 0, lc1 = 0, no rotors).
    """
    l1 = draw(st.floats(0.05, 1.5))
    l2 = draw(st.floats(0.05, 1.5))
    m1 = draw(st.floats(0.0, 10.0))
    m2 = draw(st.floats(0.05, 8.0))
    return {
        "m1": m1,
        "m2": m2,
        "l1": l1,
        "lc1": draw(st.floats(0.0, 1.0)) * l1,
        "lc2": draw(st.floats(0.05, 1.0)) * l2,
        "i1": draw(st.floats(0.0, 2.0)) * m1 * l1 * l1 / 12.0,
        "i2": draw(st.floats(0.2, 2.0)) * m2 * l2 * l2 / 12.0,
        "a1": draw(st.floats(0.0, 0.05)),
        "a2": draw(st.floats(0.0, 0.05)),
        "g": draw(st.sampled_from([0.0, 9.81, 1.62])),
    }


angles = st.floats(-10.0, 10.0)
rates = st.floats(-30.0, 30.0)
torques = st.floats(-20.0, 20.0)


@given(
    links=physical_links(),
    q=st.tuples(angles, angles),
    v=st.tuples(rates, rates),
    tau=st.tuples(torques, torques),
    d=st.tuples(torques, torques),
    out_of_plane=st.tuples(st.floats(0.0, 3.0), st.floats(0.0, 3.0)),
)
def test_random_physical_arms_match_pinocchio(links, q, v, tau, d, out_of_plane):
    arm = ndo.TwoLinkArm.from_links(**links)
    check_against_pinocchio(
        links, arm, np.array(q), np.array(v), np.array(tau), np.array(d), out_of_plane
    )

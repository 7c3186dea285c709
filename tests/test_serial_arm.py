"""ndo.SerialArm and the observer on it, against Pinocchio.

Every chain is built twice from the same numbers: once as an ``ndo.SerialArm`` (URDF-style
joints: origin xyz/rpy in the parent's frame, an axis, a body with mass, centre of mass and
inertia about it) and once as a Pinocchio model (``JointModelRevoluteUnaligned`` /
``JointModelPrismaticUnaligned``, the same placements, ``pinocchio.Inertia``, ``armature``).
Pinocchio is the truth: its CRBA, RNEA, ABA and Coriolis matrix are never computed from ndo.

Tolerance: 1e-10 of the size of the quantity compared (max |M| for M; the largest of |g|, |C q̇|
and |Cᵀ q̇| over both for the torques), an absolute bound on every entry. Rounding is ~1e-16 of
these; a wrong frame, sign or missing term is of order 1.

The observer test runs a closed loop in Python with Pinocchio's forward dynamics as the plant
and a known load; ndo's observer, given only the sampled positions, velocities and held inputs,
must find the load.
"""

import pickle

import numpy as np
import pinocchio
import pytest
from hypothesis import given
from hypothesis import strategies as st

import ndo

RTOL = 1e-10


def rpy_matrix(rpy: np.ndarray) -> np.ndarray:
    """URDF's R = Rz(yaw) Ry(pitch) Rx(roll), written out here (not taken from ndo)."""
    r, p, y = rpy
    rx = np.array([[1, 0, 0], [0, np.cos(r), -np.sin(r)], [0, np.sin(r), np.cos(r)]])
    ry = np.array([[np.cos(p), 0, np.sin(p)], [0, 1, 0], [-np.sin(p), 0, np.cos(p)]])
    rz = np.array([[np.cos(y), -np.sin(y), 0], [np.sin(y), np.cos(y), 0], [0, 0, 1]])
    return rz @ ry @ rx


def three_joint_chain() -> dict:
    """A spatial three-joint arm: a base yaw, a shoulder pitch on a tilted frame, and a
    prismatic forearm along a skew axis; non-diagonal inertias and armature."""
    inertia = np.array(
        [
            [[0.030, 0.002, -0.001], [0.002, 0.025, 0.003], [-0.001, 0.003, 0.020]],
            [[0.012, -0.001, 0.000], [-0.001, 0.015, 0.002], [0.000, 0.002, 0.010]],
            [[0.004, 0.000, 0.001], [0.000, 0.005, 0.000], [0.001, 0.000, 0.003]],
        ]
    )
    return {
        "axis": np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [0.3, 0.2, 0.9]]),
        "xyz": np.array([[0.0, 0.0, 0.1], [0.05, 0.0, 0.3], [0.35, 0.02, 0.0]]),
        "rpy": np.array([[0.0, 0.0, 0.0], [0.2, -0.1, 0.3], [-0.4, 0.25, 0.1]]),
        "mass": np.array([3.0, 2.0, 0.8]),
        "com": np.array([[0.0, 0.01, 0.12], [0.15, 0.0, 0.02], [0.1, -0.01, 0.0]]),
        "inertia": inertia,
        "joint_type": ["revolute", "revolute", "prismatic"],
        "armature": np.array([0.02, 0.015, 0.01]),
        "gravity": np.array([0.0, 0.0, -9.81]),
    }


def ndo_arm(chain: dict) -> ndo.SerialArm:
    return ndo.SerialArm(
        chain["axis"],
        chain["xyz"],
        chain["rpy"],
        chain["mass"],
        chain["com"],
        chain["inertia"],
        joint_type=chain["joint_type"],
        gravity=chain["gravity"],
        armature=chain["armature"],
    )


def pinocchio_model(chain: dict) -> pinocchio.Model:
    model = pinocchio.Model()
    parent = 0
    for i, kind in enumerate(chain["joint_type"]):
        axis = chain["axis"][i] / np.linalg.norm(chain["axis"][i])
        joint = (
            pinocchio.JointModelRevoluteUnaligned(axis)
            if kind == "revolute"
            else pinocchio.JointModelPrismaticUnaligned(axis)
        )
        placement = pinocchio.SE3(rpy_matrix(chain["rpy"][i]), chain["xyz"][i])
        parent = model.addJoint(parent, joint, placement, f"joint{i}")
        model.appendBodyToJoint(
            parent,
            pinocchio.Inertia(chain["mass"][i], chain["com"][i], chain["inertia"][i]),
            pinocchio.SE3.Identity(),
        )
    model.gravity = pinocchio.Motion(chain["gravity"], np.zeros(3))
    model.armature = np.array(chain["armature"], dtype=float)
    return model


def mass_matrix(model: pinocchio.Model, data: pinocchio.Data, q: np.ndarray) -> np.ndarray:
    upper = np.triu(pinocchio.crba(model, data, q))
    return upper + np.triu(upper, 1).T


def check_dynamics(chain: dict, q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> None:
    arm = ndo_arm(chain)
    model = pinocchio_model(chain)
    data = model.createData()
    n = arm.dof

    m_pin = mass_matrix(model, data, q)
    np.testing.assert_allclose(arm.inertia(q), m_pin, rtol=0, atol=RTOL * np.abs(m_pin).max())

    g_pin = pinocchio.computeGeneralizedGravity(model, data, q)
    c_pin = pinocchio.rnea(model, data, q, v, np.zeros(n)) - g_pin
    ct_pin = pinocchio.computeCoriolisMatrix(model, data, q, v).T @ v
    # The torques' scale, floored by max |M| · max |q̇|², the size of a velocity term before
    # cancellation: where g, C q̇ and Cᵀ q̇ all vanish (a lone joint turning a body about its
    # own axis), what is left in either library is rounding of that size, ~1e-38 N·m in a
    # draw with products of inertia of 1e-20, which a tolerance of 1e-10 of the vanishing
    # values themselves (1e-48) would call a mismatch.
    size = max(
        np.abs(g_pin).max(),
        np.abs(c_pin).max(),
        np.abs(ct_pin).max(),
        np.abs(m_pin).max() * np.abs(v).max() ** 2,
        1e-300,
    )
    np.testing.assert_allclose(arm.gravity_torque(q), g_pin, rtol=0, atol=RTOL * size)
    np.testing.assert_allclose(arm.coriolis_torque(q, v), c_pin, rtol=0, atol=RTOL * size)
    np.testing.assert_allclose(
        arm.coriolis_transpose_torque(q, v), ct_pin, rtol=0, atol=RTOL * size
    )
    np.testing.assert_allclose(arm.bias(q, v), g_pin + c_pin, rtol=0, atol=RTOL * size)

    a_pin = pinocchio.aba(model, data, q, v, tau)
    a_size = np.linalg.norm(np.linalg.inv(m_pin), 2) * (np.linalg.norm(tau) + 3 * size)
    np.testing.assert_allclose(arm.forward_dynamics(q, v, tau), a_pin, rtol=0, atol=RTOL * a_size)
    tau_pin = pinocchio.rnea(model, data, q, v, a_pin)
    np.testing.assert_allclose(
        arm.inverse_dynamics(q, v, a_pin), tau_pin, rtol=0, atol=RTOL * max(size, 1.0)
    )


joint_values = st.floats(-3.0, 3.0, allow_nan=False)


@given(
    q=st.lists(joint_values, min_size=3, max_size=3),
    v=st.lists(joint_values, min_size=3, max_size=3),
    tau=st.lists(st.floats(-20, 20), min_size=3, max_size=3),
)
def test_three_joint_chain_matches_pinocchio(q, v, tau):
    check_dynamics(three_joint_chain(), np.array(q), np.array(v), np.array(tau))


@st.composite
def chains(draw: st.DrawFn) -> dict:
    """Chains of 1 to MAX_JOINTS joints with random frames, axes and physical bodies."""
    n = draw(st.integers(1, ndo.MAX_JOINTS))
    unit = st.floats(-1.0, 1.0)
    vectors = st.lists(unit, min_size=3, max_size=3)
    axis = np.array(draw(st.lists(vectors, min_size=n, max_size=n)))
    axis[np.linalg.norm(axis, axis=1) < 0.1] = [0.0, 0.0, 1.0]
    xyz = 0.3 * np.array(draw(st.lists(vectors, min_size=n, max_size=n)))
    rpy = 3.0 * np.array(draw(st.lists(vectors, min_size=n, max_size=n)))
    com = 0.2 * np.array(draw(st.lists(vectors, min_size=n, max_size=n)))
    mass = np.array(draw(st.lists(st.floats(0.1, 5.0), min_size=n, max_size=n)))
    inertia = []
    for i in range(n):
        # Principal moments from a box's, which satisfy the triangle inequality; turned.
        a, b, c = draw(st.lists(st.floats(0.02, 0.4), min_size=3, max_size=3))
        moments = mass[i] / 12 * np.array([b * b + c * c, a * a + c * c, a * a + b * b])
        r = rpy_matrix(np.array(draw(vectors)) * 3.0)
        inertia.append(r @ np.diag(moments) @ r.T)
    kinds = draw(st.lists(st.sampled_from(["revolute", "prismatic"]), min_size=n, max_size=n))
    return {
        "axis": axis,
        "xyz": xyz,
        "rpy": rpy,
        "mass": mass,
        "com": com,
        "inertia": np.array(inertia),
        "joint_type": kinds,
        # Armature keeps M positive definite whatever the draw (two parallel prismatic
        # joints move the same mass the same way).
        "armature": np.full(n, 0.01),
        "gravity": np.array(draw(vectors)) * 9.81,
    }


@given(chain=chains(), data=st.data())
def test_random_chains_of_every_length_match_pinocchio(chain, data):
    n = len(chain["mass"])
    q = np.array(data.draw(st.lists(joint_values, min_size=n, max_size=n)))
    v = np.array(data.draw(st.lists(joint_values, min_size=n, max_size=n)))
    tau = np.array(data.draw(st.lists(st.floats(-20, 20), min_size=n, max_size=n)))
    check_dynamics(chain, q, v, tau)


def test_inertia_as_six_urdf_numbers_is_the_tensor():
    chain = three_joint_chain()
    six = np.array(
        [[t[0, 0], t[0, 1], t[0, 2], t[1, 1], t[1, 2], t[2, 2]] for t in chain["inertia"]]
    )
    a = ndo_arm(chain)
    b = ndo_arm({**chain, "inertia": six})
    assert a == b
    np.testing.assert_array_equal(b.body_inertia, chain["inertia"])


def test_dh_table_matches_its_frames_in_pinocchio():
    # Modified DH: row i is Rx(alpha) Tx(a) Rz(theta) Tz(d) from frame i-1 to frame i.
    a = np.array([0.0, 0.3, 0.25])
    alpha = np.array([0.0, np.pi / 2, 0.0])
    d = np.array([0.2, 0.0, 0.05])
    theta = np.array([0.0, 0.1, -0.2])
    chain = three_joint_chain()
    arm = ndo.SerialArm.from_dh(
        a, alpha, d, theta, chain["mass"], chain["com"], chain["inertia"], gravity=chain["gravity"]
    )
    rot_x = [rpy_matrix(np.array([al, 0.0, 0.0])) for al in alpha]
    model = pinocchio.Model()
    parent = 0
    for i in range(3):
        rz = rpy_matrix(np.array([0.0, 0.0, theta[i]]))
        placement = pinocchio.SE3(rot_x[i] @ rz, rot_x[i] @ np.array([0, 0, d[i]]) + [a[i], 0, 0])
        parent = model.addJoint(parent, pinocchio.JointModelRZ(), placement, f"j{i}")
        model.appendBodyToJoint(
            parent,
            pinocchio.Inertia(chain["mass"][i], chain["com"][i], chain["inertia"][i]),
            pinocchio.SE3.Identity(),
        )
    model.gravity = pinocchio.Motion(chain["gravity"], np.zeros(3))
    data = model.createData()
    for q in ([0.0, 0.0, 0.0], [0.4, -1.1, 2.0], [-2.5, 0.7, 0.3]):
        q = np.array(q)
        m_pin = mass_matrix(model, data, q)
        np.testing.assert_allclose(arm.inertia(q), m_pin, rtol=0, atol=RTOL * np.abs(m_pin).max())
        g_pin = pinocchio.computeGeneralizedGravity(model, data, q)
        np.testing.assert_allclose(
            arm.gravity_torque(q), g_pin, rtol=0, atol=RTOL * np.abs(g_pin).max()
        )
        pinocchio.forwardKinematics(model, data, q)
        np.testing.assert_allclose(arm.body_pose(q, 2), data.oMi[3].homogeneous, rtol=0, atol=1e-12)


def closed_loop(chain: dict, load: np.ndarray, duration: float = 1.5):
    """A PD-plus-gravity loop at 1 kHz on Pinocchio's plant (RK4 at 0.1 ms) with `load` from
    t = 0.2 s. Returns the samples (theta_k, dtheta_k, u_{k-1}) and the true d at each."""
    model = pinocchio_model(chain)
    data = model.createData()
    n = model.nv
    h, sub = 1e-3, 10
    hp = h / sub
    q, v = np.zeros(n), np.zeros(n)
    u_prev = np.zeros(n)
    rows = []
    for k in range(round(duration / h)):
        t = k * h
        d = load if t >= 0.2 else np.zeros(n)
        rows.append((q.copy(), v.copy(), u_prev.copy(), d))
        target = 0.4 * np.sin(2 * np.pi * t / np.array([1.0, 1.3, 0.9])[:n])
        u = pinocchio.computeGeneralizedGravity(model, data, q) + 60.0 * (target - q) - 12.0 * v
        # The plant over [t_k, t_{k+1}) with u held and the load as it is from t_k on.
        d_next = load if t >= 0.2 - 1e-12 else np.zeros(n)

        def f(qq, vv, u=u, d_next=d_next):
            return vv, pinocchio.aba(model, data, qq, vv, u + d_next)

        for _ in range(sub):
            k1 = f(q, v)
            k2 = f(q + hp / 2 * k1[0], v + hp / 2 * k1[1])
            k3 = f(q + hp / 2 * k2[0], v + hp / 2 * k2[1])
            k4 = f(q + hp * k3[0], v + hp * k3[1])
            q = q + hp / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
            v = v + hp / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
        u_prev = u
    return rows


@pytest.fixture(scope="module")
def loaded_run():
    chain = three_joint_chain()
    load = np.array([1.5, -0.8, 2.0])
    return chain, load, closed_loop(chain, load)


def test_observer_on_a_three_joint_arm_finds_the_load(loaded_run):
    chain, load, rows = loaded_run
    arm = ndo_arm(chain)
    observer = ndo.Observer(arm, c=40.0, dt=1e-3)
    assert observer.dof == 3
    _, upper = arm.inertia_bounds
    # ė = −c M⁻¹ e decays at least at c / max eig M: wait for e^-12 of the step.
    settle = 0.2 + 1e-3 + 12.0 * upper / 40.0
    assert settle < 1.2
    d_hat = np.array([observer.step(q, v, u) for q, v, u, _ in rows])
    t = np.arange(len(rows)) * 1e-3
    d = np.array([r[3] for r in rows])
    late = t >= settle
    before, error = np.abs(d_hat[t < 0.2]).max(), np.abs(d_hat[late] - d[late]).max()
    # What remains, before the load and after the estimate settles, is the 1 kHz
    # discretization's bias under motion (~1e-4 N·m here), well under 1 % of the load; a model
    # error (a wrong frame or term) leaves errors of the size of g, ~10 N·m.
    assert before < 5e-3 * np.abs(load).max(), before
    assert error < 5e-3 * np.abs(load).max(), error
    theta = np.array([r[0] for r in rows])
    assert np.abs(theta).max(axis=0).min() > 0.1, "every joint must move"


def test_run_equals_steps_and_pickle_continues_on_three_joints(loaded_run):
    chain, _, rows = loaded_run
    arm = ndo_arm(chain)
    theta = np.array([r[0] for r in rows])
    dtheta = np.array([r[1] for r in rows])
    # run() takes the input applied from each row on: the next row's u_{k-1}.
    u = np.array([r[2] for r in rows[1:]] + [np.zeros(3)])
    whole = ndo.Observer(arm, c=40.0).run(theta, dtheta, u)
    stepped = ndo.Observer(arm, c=40.0)
    steps = np.array([stepped.step(q, v, uu) for q, v, uu, _ in rows])
    np.testing.assert_array_equal(whole, steps)

    half = len(rows) // 2
    first = ndo.Observer(arm, c=40.0)
    first.run(theta[:half], dtheta[:half], u[:half])
    second = pickle.loads(pickle.dumps(first))
    assert second.arm == arm
    np.testing.assert_array_equal(second.run(theta[half:], dtheta[half:], u[half:]), whole[half:])


def test_serial_arm_errors_name_the_argument():
    chain = three_joint_chain()
    with pytest.raises(ndo.InputError) as err:
        ndo_arm({**chain, "xyz": chain["xyz"][:2]})
    assert err.value.argument == "xyz"
    bad = chain["inertia"].copy()
    bad[1] = np.diag([0.01, 0.01, 0.05])  # 0.01 + 0.01 < 0.05: no body has it
    with pytest.raises(ndo.ParameterError) as err:
        ndo_arm({**chain, "inertia": bad})
    assert err.value.argument == "inertia" and err.value.joint == 1
    with pytest.raises(ndo.ParameterError) as err:
        ndo_arm({**chain, "joint_type": ["revolute", "hinge", "prismatic"]})
    assert err.value.argument == "joint_type"
    nan = chain["mass"].copy()
    nan[2] = np.nan
    with pytest.raises(ndo.InputError) as err:
        ndo_arm({**chain, "mass": nan})
    assert err.value.argument == "mass" and err.value.joint == 2
    eight = {k: (np.concatenate([v] * 3)[:8] if k != "gravity" else v) for k, v in chain.items()}
    with pytest.raises(ndo.ParameterError) as err:
        ndo_arm(eight)
    assert err.value.argument == "mass"
    arm = ndo_arm(chain)
    with pytest.raises(ndo.InputError) as err:
        arm.inertia([0.0, 0.0])
    assert err.value.argument == "theta"
    with pytest.raises(ndo.ParameterError) as err:
        ndo.Observer(arm, certified_dtheta2_max=1.0)
    assert err.value.argument == "certified_dtheta2_max"
    with pytest.raises(ndo.ParameterError):
        ndo.certificate(arm, 50.0, 1.0)


def test_simulate_runs_a_serial_arm_and_finds_its_load():
    arm = ndo_arm(three_joint_chain())
    load = (0.5, -0.3, 0.8)
    sim = ndo.simulate(arm, duration=2.0, load=ndo.LoadStep(load, start=0.5), c=40.0)
    assert sim.theta.shape == sim.d_hat.shape == (2000, 3)
    assert len(sim.velocity_noise) == 3
    # Without friction (the default on arms other than the paper's) d is the load alone: none
    # before t = 0.5 s, the load after.
    loaded = sim.t > 0.5 + 1e-9
    assert not sim.d[sim.t < 0.5 - 1e-9].any()
    np.testing.assert_array_equal(sim.d[loaded], np.tile(load, (loaded.sum(), 1)))
    settle = 0.5 + 1e-3 + 12.0 * arm.inertia_bounds[1] / 40.0
    late = sim.t >= settle
    assert np.abs(sim.d_hat[late] - sim.d[late]).max() < 5e-3 * max(map(abs, load))
    with pytest.raises(ndo.ParameterError) as err:
        ndo.simulate(arm, friction=ndo.CoulombViscous.paper())
    assert err.value.argument == "friction"
    with pytest.raises(ndo.ParameterError) as err:
        ndo.simulate(arm, load=ndo.LoadStep((1.0, 2.0)))
    assert err.value.argument == "load"
    with pytest.raises(ndo.ParameterError) as err:
        ndo.simulate(arm, observer=ndo.Observer(ndo.TwoLinkArm.default()))
    assert err.value.argument == "observer"

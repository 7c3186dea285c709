"""The n-joint NDO against an independent plant: the Panda and the UR5 in MuJoCo.

MuJoCo reads the same URDF files as ndo.SerialArm.from_urdf (see tests/mujoco_urdf.py for how
the two are made the same robot) and integrates them with joint damping, frictionloss (its
soft-constraint dry friction) and armature, under computed-torque control on ndo's model at
1 kHz, the input held and MuJoCo stepping at 0.2 ms, along sums of sines (every joint up to
0.6 to 1 rad/s, reversing 2 to 5 times in 4 s). The observer sees only the logged θ, θ̇, u and
ndo's model; the truth is MuJoCo's qfrc_passive + qfrc_constraint + qfrc_applied at t_k⁻ (under
u_{k−1}, the input d̂_k = step(θ_k, θ̇_k, u_{k−1}) is given), as in tests/test_mujoco.py.

Model agreement: over 20 random states per robot (positions within the limits, velocities in
±2 rad/s), the largest |MuJoCo − ndo| relative to the quantity's size, for MuJoCo's mass
matrix (mj_fullM, armature included) against ndo's M(q) and for qfrc_bias against
C(q, q̇) q̇ + g(q):

                    fixed links kept as bodies     fused by MuJoCo (fusestatic)
                    M          bias                M          bias
    panda           9.9e-16    1.8e-15             1.1e-15    1.5e-15
    ur5             1.5e-15    3.2e-15             1.2e-15    3.4e-15

That is rounding (MuJoCo stores every inertia diagonalized, with a quaternion for its principal
axes; ndo keeps the matrices), so the bound is 1e-12. MuJoCo's accelerations satisfy ndo's
M q̈ + C q̇ + g = u + d with the d below to 3.5e-15 (Panda) and 5.3e-15 (UR5) relative.

Error measure: per joint RMS(d − d̂)/RMS(d) over t ≥ 0.5 s, Y = c·I with c = 200, foh,
dt = 1 ms, 4 s runs. The slowest error mode decays at c/λmax(M) ≈ 40 /s (λmax(M) ≈ 4.9 kg·m²
for the Panda, 5.0 for the UR5, armature included; ndo's inertia_bounds gives 6.0 and 6.2, a
bound), so 0.5 s is 20 time constants. Measured (MuJoCo 4.0.1, seed 2; RMS(d) from 0.25 to
1.5 N·m without the load, up to 4.4 N·m with it):

    panda  friction   0.047 0.107 0.062 0.080 0.0084 0.014 0.0019
           + load     0.048 0.058 0.063 0.047 0.014  0.013 0.0021
    ur5    friction   0.080 0.121 0.055 0.030 0.017  0.0033
           + load     0.083 0.055 0.029 0.036 0.017  0.0033

Against the period mean d_mean instead of d(t_k⁻) every figure is a little smaller (e.g.
0.044 0.102 0.061 0.076 0.0077 0.013 0.0010 for the Panda with friction). The bounds below are
about twice the worse of the two cases, per joint.

Where the error comes from: the continuous-time observer with a perfect model, integrated on
MuJoCo's own mass matrix and forces at every substep (Run.d_ideal), has the same error to
within 4e-4 of RMS(d): it is the observer's lag (ė = ḋ − L e, L = c M⁻¹) behind a d that
changes with the velocity, largest on the joints with the most inertia (their modes are the
slowest) and where Coulomb friction flips at a reversal (up to half of the squared error of
the shoulder joints lies in the 65 ms after reversals, 4 to 7 % of the time; the rest is the lag
behind the viscous part, which changes with θ̈). ndo's sampled estimate differs from d_ideal
by at most 0.0024 RMS(d) (Panda joint 2), 0.0014 for the UR5; zoh, with its (h/2) Y θ̈ bias,
by 0.032 to 0.93. The error falls by about 40 % as c doubles (c = 100: 0.078 0.163 0.102 0.123
0.014 0.022 0.0028 for the Panda); a plant step of 0.1 ms instead of 0.2 ms changes it by less
than 1e-3.

A wrong model fails the bounds (friction case, c = 200):

    armature omitted   panda  0.50 0.42 0.26 0.36 0.27  0.41 0.31
                       ur5    0.32 0.28 0.14 0.40 0.27  0.26
    masses + 5 %       panda  0.11 1.14 0.28 1.86 0.11  0.29 0.0045
                       ur5    0.16 1.07 0.82 0.056 0.042 0.0064

(the missing rotor inertia shows on every joint, as an error A θ̈; the mass error as 5 % of the
gravity torque, large on the Panda's joints 2 and 4 and the UR5's shoulder and elbow, small on
joints that carry little weight).
"""

import mujoco
import numpy as np
import pytest

import mujoco_urdf as mu
import ndo

C = 200.0
DT = 1e-3
DURATION = 4.0
SUBSTEPS = 5  # MuJoCo at 0.2 ms
T_SETTLE = 0.5  # s; the error is measured from here on
SEED = 2  # the trajectory's periods and phases (both robots: every joint reaches 0.6 rad/s)
SPEED = 1.0  # rad/s, the trajectory's peak velocity per joint

# A payload-like load step at 1.5 s on the joints that carry the arm's weight.
LOADS = {
    "panda": mu.Load((0.0, 3.0, 0.0, -2.0, 0.0, 0.5, 0.0), start=1.5),
    "ur5": mu.Load((0.0, 5.0, -3.0, 0.0, 0.0, 0.0), start=1.5),
}
# Bounds on RMS(d − d̂)/RMS(d) per joint, about twice the worse of the measured cases above.
BOUNDS = {
    "panda": np.array([0.10, 0.22, 0.13, 0.17, 0.03, 0.03, 0.005]),
    "ur5": np.array([0.17, 0.25, 0.11, 0.075, 0.035, 0.007]),
}
# Bound on RMS(d̂ − d_ideal)/RMS(d) per joint: twice the measured worst, 0.0025.
IDEAL_BOUND = 0.005
# Bound on |MuJoCo − ndo| relative, for M and the bias: the measured worst is 3.4e-15.
MODEL_TOLERANCE = 1e-12

ROBOTS = sorted(mu.ROBOTS)
CASES = ["friction", "friction-load"]


def trajectory(name: str) -> mu.Trajectory:
    return mu.Trajectory.random(mu.ROBOTS[name].centre, seed=SEED, speed=SPEED)


@pytest.fixture(scope="module")
def runs() -> dict[tuple[str, str], mu.Run]:
    return {
        (name, case): mu.run_closed_loop(
            mu.ROBOTS[name],
            trajectory(name),
            duration=DURATION,
            dt=DT,
            substeps=SUBSTEPS,
            load=LOADS[name] if case == "friction-load" else None,
            ideal_gain=C,
        )
        for name in ROBOTS
        for case in CASES
    }


def estimate(run: mu.Run, arm: ndo.SerialArm, method: str = "foh") -> np.ndarray:
    """d̂ from the log only, on the given model."""
    return ndo.Observer(arm, c=C, dt=DT, method=method).run(run.theta, run.dtheta, run.u)


def relative_rms(run: mu.Run, error: np.ndarray, truth: str = "d") -> np.ndarray:
    """Per joint RMS(error)/RMS(truth) over t ≥ T_SETTLE."""
    after = run.t >= T_SETTLE
    d = getattr(run, truth)[after]
    return np.sqrt(np.mean(error[after] ** 2, axis=0)) / np.sqrt(np.mean(d**2, axis=0))


@pytest.mark.parametrize("fusestatic", [False, True])
@pytest.mark.parametrize("name", ROBOTS)
def test_mujoco_reads_the_same_robot(name, fusestatic):
    """MuJoCo's mass matrix (armature included) and bias forces are ndo's M and C q̇ + g for
    the same file and chain, whether MuJoCo keeps the fixed links as bodies or fuses them."""
    robot = mu.ROBOTS[name]
    arm = robot.arm()
    model, data = mu.build(robot, fusestatic=fusestatic)
    assert [model.joint(i).name for i in range(model.njnt)] == arm.joint_names
    np.testing.assert_array_equal(model.opt.gravity, arm.gravity)
    np.testing.assert_array_equal(model.dof_armature, arm.armature)
    worst_m, worst_bias = mu.model_mismatch(model, data, arm, mu.random_states(arm, 20, seed=1))
    assert worst_m < MODEL_TOLERANCE
    assert worst_bias < MODEL_TOLERANCE


@pytest.mark.parametrize("name", ROBOTS)
def test_d_is_every_force_ndo_does_not_model(name):
    """With d = qfrc_passive + qfrc_constraint + qfrc_applied, MuJoCo's own accelerations
    satisfy M q̈ + C q̇ + g = u + d (ndo's M and bias), and the motors apply u exactly: d
    misses no force and holds nothing of the control."""
    robot = mu.ROBOTS[name]
    arm = robot.arm()
    model, data = mu.build(robot)
    assert np.all(model.dof_dampingpoly == 0.0)
    rng = np.random.default_rng(11)
    for row in mu.random_states(arm, 20, seed=3):
        q, v = row[: arm.dof], row[arm.dof :] * rng.integers(0, 2)  # half of them at rest
        data.qpos[:], data.qvel[:] = q, v
        data.ctrl[:] = rng.uniform(-20.0, 20.0, arm.dof)
        data.qfrc_applied[:] = rng.uniform(-2.0, 2.0, arm.dof)
        mujoco.mj_forward(model, data)
        np.testing.assert_array_equal(data.qfrc_actuator, data.ctrl)
        d = data.qfrc_passive + data.qfrc_constraint + data.qfrc_applied
        lhs = arm.inertia(q) @ data.qacc + arm.bias(q, v)
        scale = np.abs(lhs).max()
        assert np.abs(lhs - data.ctrl - d).max() < 1e-12 * scale


@pytest.mark.parametrize("name", ROBOTS)
def test_the_loop_moves_every_joint_within_its_limits(runs, name):
    """The premises of the error figures: every joint moves at 0.5 rad/s or more and reverses,
    the reference stays 0.1 rad inside the joint limits, MuJoCo never reaches a limit (no
    constraint other than frictionloss), and the computed torque tracks."""
    robot, run = mu.ROBOTS[name], runs[name, "friction"]
    limits = robot.arm().limits
    lower, upper = trajectory(name).bounds()
    assert np.all(lower > limits[:, 0] + 0.1) and np.all(upper < limits[:, 1] - 0.1)
    assert run.info["constraint_rows"] == 0
    after = run.t >= T_SETTLE
    assert np.all(np.abs(run.dtheta[after]).max(axis=0) > 0.5)
    reversals = np.count_nonzero(np.diff(np.sign(run.dtheta[after]), axis=0), axis=0)
    assert np.all(reversals >= 2)
    assert np.abs(run.theta - run.theta_ref).max() < 0.1


@pytest.mark.parametrize("name", ROBOTS)
def test_true_disturbance_is_the_joint_friction(runs, name):
    """d acts on the arm with ndo's sign: once a joint moves (|θ̇| > 0.05 rad/s) MuJoCo's
    friction is exactly −(f sign θ̇ + b θ̇); nearer rest the frictionloss part is the soft
    constraint's, never above f."""
    robot, run = mu.ROBOTS[name], runs[name, "friction"]
    f, b = np.array(robot.frictionloss), np.array(robot.damping)
    moving = np.abs(run.dtheta) > 0.05
    expected = -(f * np.sign(run.dtheta) + b * run.dtheta)
    np.testing.assert_allclose(run.d[moving], expected[moving], rtol=0.0, atol=1e-12)
    assert np.all(np.abs(run.d + b * run.dtheta) <= f * (1.0 + 1e-12))


@pytest.mark.parametrize("case", CASES)
@pytest.mark.parametrize("name", ROBOTS)
def test_observer_tracks_mujoco_disturbance(runs, name, case):
    run = runs[name, case]
    d_hat = estimate(run, mu.ROBOTS[name].arm())
    assert np.all(relative_rms(run, run.d - d_hat) < BOUNDS[name])
    # The same conclusion against the period-mean definition of the truth.
    assert np.all(relative_rms(run, run.d_mean - d_hat, truth="d_mean") < BOUNDS[name])


@pytest.mark.parametrize("case", CASES)
@pytest.mark.parametrize("name", ROBOTS)
def test_error_is_the_observers_own_lag(runs, name, case):
    """ndo's estimate is the continuous-time observer's, computed on MuJoCo's own mass matrix
    and forces at every substep, to a small fraction of the error against the truth: what
    remains of d − d̂ is the observer design's lag at this gain, not ndo's model or
    discretization. The biased zoh discretization misses the same mark by far."""
    run = runs[name, case]
    arm = mu.ROBOTS[name].arm()
    assert np.all(relative_rms(run, estimate(run, arm) - run.d_ideal) < IDEAL_BOUND)
    zoh = estimate(run, arm, "zoh")
    assert np.all(relative_rms(run, zoh - run.d_ideal) > 5.0 * IDEAL_BOUND)  # measured ≥ 0.032


WRONG_MODELS = {
    "armature-omitted": lambda robot: robot.arm(armature=np.zeros(len(robot.armature))),
    "mass-plus-5-percent": lambda robot: robot.arm(mass_scale=1.05),
}


@pytest.mark.parametrize("wrong", sorted(WRONG_MODELS))
@pytest.mark.parametrize("name", ROBOTS)
def test_wrong_model_fails_the_bound(runs, name, wrong):
    """The bounds mean something: on a deliberately wrong model the same measure exceeds them,
    by a factor of 3 at least on some joint (measured: 7.5 to 62, see the module docstring)."""
    run = runs[name, "friction"]
    d_hat = estimate(run, WRONG_MODELS[wrong](mu.ROBOTS[name]))
    ratio = relative_rms(run, run.d - d_hat)
    assert np.max(ratio / BOUNDS[name]) > 3.0

"""Real robot models (the Franka Panda, the UR5) in MuJoCo, and a computed-torque loop.

A helper for tests/test_mujoco_urdf.py (no tests here); the n-joint counterpart of
tests/mujoco_arm.py, with the same conventions. MuJoCo reads the same URDF file as
``ndo.SerialArm.from_urdf`` with its own parser and is the plant and the source of the true
disturbance; ndo's model is used only where a controller would use it (the computed torque) and
is checked against MuJoCo's mass matrix and bias forces by ``model_mismatch``.

The same robot on both sides
----------------------------
``mujoco_text`` edits the URDF text in memory before MuJoCo compiles it:

* <visual> and <collision> are dropped: no mesh files are needed and, without geoms, nothing
  can collide and no inertia can come from geometry. The compiler is told so anyway
  (``inertiafromgeom="false"``, ``balanceinertia="false"``: the URDF <inertial> elements,
  untouched, are the only source of mass), and ``fusestatic="false"`` keeps every URDF link
  a body of its own, so MuJoCo sums the fixed links' inertias in its composite-body algorithm
  rather than merging them at compile time (either gives the same dynamics; see the tests).
* The joints ndo locks (``arm.locked_joints``: the Panda's fingers, off the chain to
  panda_hand) become fixed joints, which is what ndo does: they are held at q = 0 and their
  links ride on the last body. Their <mimic>, <limit>, <axis> and <dynamics> go too: a fixed
  joint has none of them.

MuJoCo's URDF import brings along more than the inertias, and ``build`` overrides it in the
model spec before compiling (so that everything the compiler derives from the model, such as
the constraint solver's per-joint scaling, sees the final values):

* <dynamics damping friction> become joint damping and frictionloss (the Panda's file has
  damping 0.003). They are replaced by each robot's own (``Robot``), with the armature (rotor
  inertia), which ndo is given as well (``Robot.arm``). Only the linear damping is set;
  MuJoCo's nonlinear damping terms stay zero.
* <limit effort> becomes an actuator force range on the joint (``actfrclimited``), which
  would clip the motor torque silently; it is switched off, so the torque that acts is the
  commanded one exactly. The position limits are kept (a real plant has them); the
  trajectories stay inside them and no limit constraint is ever active (``Run.info``
  counts the constraint rows other than frictionloss: none).

In MuJoCo's terms

    M(q) q̈ + qfrc_bias = qfrc_actuator + qfrc_passive + qfrc_constraint + qfrc_applied

and with M = ndo's M(q) (armature included), qfrc_bias = C(q, q̇) q̇ + g(q) and one motor per
joint (gear 1, unlimited: qfrc_actuator = ctrl = u), ndo's M q̈ + C q̇ + g = u + d gives

    d = qfrc_passive + qfrc_constraint + qfrc_applied

qfrc_passive is the joint damping −b q̇ (no springs, no gravity compensation, no fluid
forces), qfrc_constraint is the frictionloss (MuJoCo's soft dry friction, solved as a
constraint), qfrc_applied carries the load torque. The control torque goes through motors,
not qfrc_applied, so that qfrc_applied holds nothing but disturbance and the logged truth needs
no subtraction. Nothing else acts (no contacts, xfrc_applied = 0, no joint limit reached):
the tests check d = M q̈ + qfrc_bias − u at random states and inputs.

Time
----
The controller runs every dt = 1 ms and holds its torque over the period; MuJoCo steps
``substeps`` times per period. The integrator is MuJoCo's semi-implicit Euler with the implicit
joint damping switched off (``eulerdamp="disable"``): each substep applies exactly the forces
MuJoCo reports for the state at its start, so the logged disturbance is the force that really
acted. (With eulerdamp, or the implicit integrators, the damping that acts is −b q̇ at the end
of the substep, not the −b q̇ at its start that qfrc_passive reports.)

Which truth the observer estimates: the observer's d̂_k = step(θ_k, θ̇_k, u_{k−1}) is built
from the samples at t_k and the input that acted over [t_{k−1}, t_k) (foh: G and p linear
between samples, the input held), and it tracks the instantaneous disturbance at t_k through
its continuous-time error dynamics ė = ḋ − L e. The matching truth is the left limit d(t_k⁻):
mj_forward at the state of t_k with ctrl = u_{k−1} and the load of the period just ended
(``Run.d``). The right limit, with u_k, can differ from it when a joint sticks, because the
frictionloss force then balances the applied torque and so depends on an input the observer
has not seen. The mean over the period's substeps of the force that acted (``Run.d_mean``)
lags d(t_k⁻) by half a sample; it is logged as a second definition of the truth, which the
conclusions must not depend on.

What part of d − d̂ is the observer's and what part is ndo's: ``run_closed_loop`` can also
integrate the continuous-time observer itself, on MuJoCo's mass matrix and forces at every
substep (``Run.d_ideal``). d − d_ideal is the lag that the observer's design has at its gain,
whoever implements it; d̂ − d_ideal is what ndo's model and discretization add to it.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass, field

import mujoco
import numpy as np

import ndo
from mujoco_arm import bias, mass_matrix
from robot_models import robot_data_file


@dataclass(frozen=True)
class Robot:
    """A URDF robot with the joint friction and rotor inertia MuJoCo's plant gets.

    damping is viscous (N·m·s/rad), frictionloss Coulomb (N·m), armature the reflected rotor
    inertia (kg·m²), one per chain joint. centre is the middle of the trajectory (rad).
    """

    name: str
    urdf: str  # suffix of the file in example-robot-data
    tip: str | None
    armature: tuple[float, ...]
    damping: tuple[float, ...]
    frictionloss: tuple[float, ...]
    centre: tuple[float, ...]

    @property
    def path(self) -> str:
        return robot_data_file(self.urdf)

    def text(self) -> str:
        with open(self.path, encoding="utf-8") as f:
            return f.read()

    def arm(
        self, *, armature: Sequence[float] | None = None, mass_scale: float = 1.0
    ) -> ndo.SerialArm:
        """ndo's model of the robot: the same file, chain and armature as the plant.

        armature and mass_scale make a deliberately wrong model: another rotor inertia, or
        every link's mass and inertia scaled (the same shapes, denser material).
        """
        armature = self.armature if armature is None else tuple(armature)
        if mass_scale == 1.0:
            return ndo.SerialArm.from_urdf(self.path, tip=self.tip, armature=armature)
        text = scale_inertials(self.text(), mass_scale)
        return ndo.SerialArm.from_urdf_string(text, tip=self.tip, armature=armature)


# Rotor inertias of the order of the real arms' (0.05 to 0.3 kg·cm² of rotor behind a gear ratio
# of about 100) and friction of 0.2 to 1 N·m, Coulomb and viscous at 1 rad/s alike, against
# control torques of up to 40 N·m (the UR5's shoulder, mostly holding the arm's weight).
PANDA = Robot(
    name="panda",
    urdf="panda_description/urdf/panda.urdf",
    tip="panda_hand",
    armature=(0.25, 0.25, 0.2, 0.2, 0.1, 0.1, 0.05),
    damping=(0.5, 0.5, 0.4, 0.4, 0.2, 0.2, 0.1),
    frictionloss=(0.6, 0.6, 0.5, 0.5, 0.3, 0.3, 0.2),
    centre=(0.0, -0.4, 0.0, -2.0, 0.0, 1.7, 0.8),
)
UR5 = Robot(
    name="ur5",
    urdf="ur_description/urdf/ur5_robot.urdf",
    tip=None,
    armature=(0.3, 0.3, 0.2, 0.1, 0.1, 0.1),
    damping=(1.0, 1.0, 0.6, 0.3, 0.3, 0.3),
    frictionloss=(1.0, 1.0, 0.8, 0.4, 0.4, 0.4),
    centre=(0.0, -1.3, 1.4, -1.7, -1.57, 0.0),
)
ROBOTS = {r.name: r for r in (PANDA, UR5)}


def scale_inertials(text: str, scale: float) -> str:
    """The URDF with every <mass> and <inertia> multiplied by scale."""
    root = ET.fromstring(text)
    for inertial in root.iter("inertial"):
        mass = inertial.find("mass")
        if mass is not None:
            mass.set("value", repr(scale * float(mass.get("value", "0"))))
        inertia = inertial.find("inertia")
        if inertia is not None:
            for key in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"):
                inertia.set(key, repr(scale * float(inertia.get(key, "0"))))
    return ET.tostring(root, encoding="unicode")


def mujoco_text(text: str, locked: Sequence[str], *, fusestatic: bool = False) -> str:
    """The URDF as MuJoCo should read it: no geometry, the locked joints fixed, the compiler
    told to take the inertias from the file as they are (see the module docstring)."""
    root = ET.fromstring(text)
    for parent in root.iter():
        for child in list(parent):
            if child.tag in ("visual", "collision"):
                parent.remove(child)
    for joint in root.findall("joint"):
        if joint.get("name") in locked:
            joint.set("type", "fixed")
            for child in list(joint):
                if child.tag in ("mimic", "limit", "axis", "dynamics"):
                    joint.remove(child)
    extension = ET.SubElement(root, "mujoco")
    ET.SubElement(
        extension,
        "compiler",
        {
            "discardvisual": "true",
            "fusestatic": "true" if fusestatic else "false",
            "inertiafromgeom": "false",
            "balanceinertia": "false",
        },
    )
    return ET.tostring(root, encoding="unicode")


@dataclass(frozen=True)
class Obstacle:
    """A contact for the plant: a sphere fixed to a link (radius, centre in the link's
    frame) and a fixed sphere in the world it can hit (radius, centre in the base frame),
    there from time start to end (s) and parked far away otherwise. Only these two collide:
    the arm's own geometry is gone (``mujoco_text``)."""

    link: str
    radius: float
    point: tuple[float, float, float]
    obstacle: tuple[float, float, float]
    obstacle_radius: float
    start: float = 0.0
    end: float = math.inf


def build(
    robot: Robot,
    *,
    timestep: float = 2e-4,
    fusestatic: bool = False,
    friction_time_constant: float | None = None,
    obstacles: Sequence[Obstacle] = (),
) -> tuple[mujoco.MjModel, mujoco.MjData]:
    """The robot in MuJoCo with one motor per chain joint (gear 1, unlimited), the joint
    damping, frictionloss and armature of ``robot``, and semi-implicit Euler without implicit
    damping at the given timestep. friction_time_constant: the frictionloss constraint's
    time constant (solreffriction), s; MuJoCo's default (0.02 s) if None. obstacles: spheres
    on links and in the world that the arm can hit (contype 1 on the link, conaffinity 1 in
    the world, so that nothing else collides)."""
    arm = robot.arm()
    text = mujoco_text(robot.text(), arm.locked_joints, fusestatic=fusestatic)
    spec = mujoco.MjSpec.from_string(text)
    names = arm.joint_names or []
    if [j.name for j in spec.joints] != names:
        raise AssertionError(f"MuJoCo's joints {[j.name for j in spec.joints]} are not {names}")
    for j, name in enumerate(names):
        joint = spec.joint(name)
        joint.damping = [robot.damping[j], 0.0, 0.0]  # the linear term only
        joint.frictionloss = robot.frictionloss[j]
        joint.armature = robot.armature[j]
        if friction_time_constant is not None:
            joint.solref_friction = [friction_time_constant, 1.0]
        # URDF's effort limit would clip the motor torque silently.
        joint.actfrclimited = mujoco.mjtLimited.mjLIMITED_FALSE
        motor = spec.add_actuator()
        motor.name = f"motor_{name}"
        motor.target = name
        motor.trntype = mujoco.mjtTrn.mjTRN_JOINT
        motor.set_to_motor()
        motor.ctrllimited = mujoco.mjtLimited.mjLIMITED_FALSE
        motor.forcelimited = mujoco.mjtLimited.mjLIMITED_FALSE
    for k, obstacle in enumerate(obstacles):
        touch = spec.body(obstacle.link).add_geom()
        touch.name = f"touch_{k}"
        touch.type = mujoco.mjtGeom.mjGEOM_SPHERE
        touch.size = [obstacle.radius, 0.0, 0.0]
        touch.pos = list(obstacle.point)
        touch.contype, touch.conaffinity = 1, 0
        touch.mass = 0.0
        touch.density = 0.0
        wall = spec.worldbody.add_geom()
        wall.name = f"obstacle_{k}"
        wall.type = mujoco.mjtGeom.mjGEOM_SPHERE
        wall.size = [obstacle.obstacle_radius, 0.0, 0.0]
        wall.pos = list(obstacle.obstacle)
        wall.contype, wall.conaffinity = 0, 1
    spec.option.timestep = timestep
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_EULER
    spec.option.disableflags |= mujoco.mjtDisableBit.mjDSBL_EULERDAMP
    model = spec.compile()
    if model.nv != arm.dof or model.nu != arm.dof:
        raise AssertionError(f"MuJoCo has nv = {model.nv}, nu = {model.nu}; ndo {arm.dof} joints")
    return model, mujoco.MjData(model)


def random_states(arm: ndo.SerialArm, count: int, seed: int, speed: float = 2.0) -> np.ndarray:
    """Rows (q, q̇): positions uniform within the joint limits (clipped to ±π), velocities
    uniform in ±speed."""
    rng = np.random.default_rng(seed)
    lower = np.maximum(arm.limits[:, 0], -np.pi)
    upper = np.minimum(arm.limits[:, 1], np.pi)
    q = rng.uniform(lower, upper, (count, arm.dof))
    v = rng.uniform(-speed, speed, (count, arm.dof))
    return np.hstack([q, v])


def model_mismatch(
    model: mujoco.MjModel, data: mujoco.MjData, arm: ndo.SerialArm, states: np.ndarray
) -> tuple[float, float]:
    """Largest |MuJoCo − ndo| over the rows (q, q̇) of states, for the mass matrix relative
    to max |M| and for the bias relative to max |qfrc_bias| (floored at 1e-12 N·m), each at
    its own state. The mass matrix and bias do not depend on damping or frictionloss."""
    n = arm.dof
    worst_m = worst_b = 0.0
    for row in np.asarray(states, dtype=float):
        q, v = row[:n], row[n:]
        m_mj = mass_matrix(model, data, q)
        worst_m = max(worst_m, np.abs(arm.inertia(q) - m_mj).max() / np.abs(m_mj).max())
        g_mj = bias(model, data, q, v)
        scale = max(np.abs(g_mj).max(), 1e-12)
        worst_b = max(worst_b, np.abs(arm.bias(q, v) - g_mj).max() / scale)
    return worst_m, worst_b


@dataclass(frozen=True)
class Trajectory:
    """A smooth reference per joint: centre + Σ_i a_i sin(ω_i t + φ_i).

    ``Trajectory.random`` draws the periods and phases from a seed and sizes each sine so that
    it contributes speed / terms rad/s of peak velocity: the joints move at up to ``speed``,
    reverse now and then (where dry friction flips) and never hold still for long.
    """

    centre: np.ndarray  # (n,)
    amplitude: np.ndarray  # (n, terms), rad
    omega: np.ndarray  # (n, terms), rad/s
    phase: np.ndarray  # (n, terms), rad

    @classmethod
    def random(
        cls,
        centre: Sequence[float],
        *,
        seed: int,
        speed: float = 1.0,
        terms: int = 2,
        periods: tuple[float, float] = (1.5, 4.0),
    ) -> Trajectory:
        rng = np.random.default_rng(seed)
        n = len(centre)
        omega = 2.0 * np.pi / rng.uniform(periods[0], periods[1], (n, terms))
        phase = rng.uniform(0.0, 2.0 * np.pi, (n, terms))
        amplitude = (speed / terms) / omega
        return cls(np.asarray(centre, dtype=float), amplitude, omega, phase)

    def at(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(θr, θ̇r, θ̈r) at t."""
        arg = self.omega * t + self.phase
        s, c = np.sin(arg), np.cos(arg)
        position = self.centre + (self.amplitude * s).sum(axis=1)
        velocity = (self.amplitude * self.omega * c).sum(axis=1)
        acceleration = -(self.amplitude * self.omega**2 * s).sum(axis=1)
        return position, velocity, acceleration

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Bounds on θr over all time: centre ∓ Σ_i a_i."""
        reach = self.amplitude.sum(axis=1)
        return self.centre - reach, self.centre + reach


@dataclass(frozen=True)
class Load:
    """A constant load torque, part of d (a payload, a contact), through qfrc_applied.

    Held like the input: it acts over [t_k, t_{k+1}) for every sample t_k in [start, end), so
    it first shows in d at the sample after start.
    """

    torque: tuple[float, ...]
    start: float = 0.0
    end: float = math.inf

    def at(self, t: float) -> np.ndarray:
        on = self.start <= t < self.end
        return np.array(self.torque, dtype=float) * (1.0 if on else 0.0)


@dataclass
class Run:
    """A logged closed loop; arrays time-first, one row per sample t_k = k dt.

    theta, dtheta: MuJoCo's state at t_k.
    u: the input applied from t_k on (held over [t_k, t_{k+1})), as Observer.run wants it.
    d: the true disturbance d(t_k⁻) (see the module docstring): qfrc_passive +
       qfrc_constraint + qfrc_applied from mj_forward at the state of t_k with ctrl = u_{k−1}
       (0 for k = 0) and the load of [t_{k−1}, t_k).
    d_mean: the mean over the substeps of [t_{k−1}, t_k) of the same forces as they acted
       (0 for k = 0).
    load: the load torque included in d (row k: the load of [t_{k−1}, t_k)).
    d_ideal: the estimate of the ideal observer at t_k (zeros unless ideal_gain was given;
       see ``run_closed_loop``).
    """

    t: np.ndarray
    theta: np.ndarray
    dtheta: np.ndarray
    theta_ref: np.ndarray
    u: np.ndarray
    d: np.ndarray
    d_mean: np.ndarray
    load: np.ndarray
    d_ideal: np.ndarray
    info: dict = field(default_factory=dict)
    #: The contacts' part of d at t_k (their generalized force, the rest of qfrc_constraint
    #: being frictionloss), and the contact force on the arm in the base frame with the
    #: point it acts at (zeros without contact).
    contact: np.ndarray | None = None
    contact_force: np.ndarray | None = None
    contact_point: np.ndarray | None = None


def run_closed_loop(
    robot: Robot,
    trajectory: Trajectory,
    *,
    arm: ndo.SerialArm | None = None,
    kp: float = 100.0,
    kd: float = 20.0,
    duration: float = 3.0,
    dt: float = 1e-3,
    substeps: int = 5,
    load: Load | None = None,
    ideal_gain: float | None = None,
    friction_time_constant: float | None = None,
    obstacles: Sequence[Obstacle] = (),
) -> Run:
    """Computed-torque control of the MuJoCo robot along the trajectory, sampled every dt
    with the input held; MuJoCo steps at dt / substeps.

    u_k = M(θ_k)(θ̈r + kd (θ̇r − θ̇_k) + kp (θr − θ_k)) + C(θ_k, θ̇_k) θ̇_k + g(θ_k) with ndo's
    model ``arm`` (default: ``robot.arm()``), kp = 100 /s², kd = 20 /s (10 rad/s, critically
    damped). The robot starts on the trajectory (θ = θr(0), θ̇ = θ̇r(0)). No disturbance
    compensation: the observer is run on the log afterwards.

    With ideal_gain = c, ``Run.d_ideal`` is the continuous-time observer with Y = c·I and a
    perfect model, d̂' = c M(θ)⁻¹ (d − d̂) (what the observer's equations reduce to, with
    e = d − d̂ obeying ė = ḋ − L e), from d̂(0) = 0, integrated exactly over every MuJoCo
    substep with that substep's own M and d (both constant over it under Euler):
    d̂ ← d + exp(−c h M⁻¹)(d̂ − d). It uses MuJoCo's mass matrix, not ndo's, and no sampling:
    ndo's sampled estimate minus d_ideal is the error of the discretization alone, and
    d − d_ideal the lag that any implementation of the observer has at this gain.
    """
    arm = robot.arm() if arm is None else arm
    model, data = build(
        robot,
        timestep=dt / substeps,
        friction_time_constant=friction_time_constant,
        obstacles=obstacles,
    )
    n_joints = arm.dof
    n = round(duration / dt) + 1
    t = np.arange(n) * dt
    theta = np.zeros((n, n_joints))
    dtheta = np.zeros((n, n_joints))
    theta_ref = np.zeros((n, n_joints))
    u = np.zeros((n, n_joints))
    d = np.zeros((n, n_joints))
    d_mean = np.zeros((n, n_joints))
    loads = np.zeros((n, n_joints))
    d_ideal = np.zeros((n, n_joints))
    ideal = np.zeros(n_joints)
    full = np.zeros((n_joints, n_joints))
    h = dt / substeps
    constraint_rows = 0  # rows other than frictionloss and contacts (joint limits): none
    contact = np.zeros((n, n_joints))
    contact_force = np.zeros((n, 3))
    contact_point = np.zeros((n, 3))
    walls = [model.geom(f"obstacle_{i}").id for i in range(len(obstacles))]

    mujoco.mj_resetData(model, data)
    position, velocity, _ = trajectory.at(0.0)
    data.qpos[:] = position
    data.qvel[:] = velocity
    data.ctrl[:] = 0.0
    data.qfrc_applied[:] = 0.0
    for k in range(n):
        for wall, obstacle in zip(walls, obstacles, strict=True):
            # Over [t_{k−1}, t_k): there or parked 100 m away.
            present = obstacle.start <= t[k - 1 if k > 0 else 0] < obstacle.end
            model.geom_pos[wall] = obstacle.obstacle if present else (0.0, 0.0, 100.0)
        if k > 0:
            acc = np.zeros(n_joints)
            for _ in range(substeps):
                mujoco.mj_step(model, data)
                # After mj_step the force fields hold the forward pass at the start of the
                # substep: with Euler and no eulerdamp exactly the forces that acted over it.
                acting = data.qfrc_passive + data.qfrc_constraint + data.qfrc_applied
                acc += acting
                if ideal_gain is not None:
                    mujoco.mj_fullM(model, data, full)  # M at the start of the substep
                    lam, vec = np.linalg.eigh(full)
                    decay = (vec * np.exp(-ideal_gain * h / lam)) @ vec.T
                    ideal = acting + decay @ (ideal - acting)
            d_mean[k] = acc / substeps
            d_ideal[k] = ideal
        # The state at t_k under the input and load that acted just before t_k.
        mujoco.mj_forward(model, data)
        theta[k] = data.qpos
        dtheta[k] = data.qvel
        d[k] = data.qfrc_passive + data.qfrc_constraint + data.qfrc_applied
        loads[k] = data.qfrc_applied
        friction_rows = data.efc_type == mujoco.mjtConstraint.mjCNSTR_FRICTION_DOF
        frictionloss = np.zeros(n_joints)
        np.add.at(frictionloss, data.efc_id[friction_rows], data.efc_force[friction_rows])
        contact[k] = data.qfrc_constraint - frictionloss
        contact_force[k], contact_point[k] = _contact_force(model, data)
        constraint_rows += int(np.count_nonzero(~friction_rows & ~_contact_rows(data)))

        # The controller at t_k; u_k acts over [t_k, t_{k+1}).
        th, dth = theta[k], dtheta[k]
        ref, dref, ddref = trajectory.at(t[k])
        theta_ref[k] = ref
        accel = ddref + kd * (dref - dth) + kp * (ref - th)
        u[k] = arm.inertia(th) @ accel + arm.bias(th, dth)
        data.ctrl[:] = u[k]
        data.qfrc_applied[:] = 0.0 if load is None else load.at(t[k])
    info = {"model": model, "constraint_rows": constraint_rows}
    return Run(
        t,
        theta,
        dtheta,
        theta_ref,
        u,
        d,
        d_mean,
        loads,
        d_ideal,
        info,
        contact,
        contact_force,
        contact_point,
    )


def _contact_rows(data: mujoco.MjData) -> np.ndarray:
    """Which constraint rows belong to contacts."""
    contact_types = (
        mujoco.mjtConstraint.mjCNSTR_CONTACT_FRICTIONLESS,
        mujoco.mjtConstraint.mjCNSTR_CONTACT_PYRAMIDAL,
        mujoco.mjtConstraint.mjCNSTR_CONTACT_ELLIPTIC,
    )
    return np.isin(data.efc_type, contact_types)


def _contact_force(model: mujoco.MjModel, data: mujoco.MjData) -> tuple[np.ndarray, np.ndarray]:
    """The total contact force on the arm in the base frame, and where it acts (the
    force-weighted mean of the contact points; zeros without contact)."""
    total, weighted, weight = np.zeros(3), np.zeros(3), 0.0
    wrench = np.zeros(6)
    for i in range(data.ncon):
        con = data.contact[i]
        mujoco.mj_contactForce(model, data, i, wrench)
        # Contact frame rows are (normal, tangent, tangent); the force acts on geom2 along
        # +normal and on geom1 along −normal. The arm's sphere has contype 1 (geom of the
        # link); find which side it is.
        frame = con.frame.reshape(3, 3)
        force = frame.T @ wrench[:3]
        on_arm = -force if model.geom_bodyid[con.geom1] != 0 else force
        total += on_arm
        size = float(np.linalg.norm(on_arm))
        weighted += size * con.pos
        weight += size
    point = weighted / weight if weight > 0 else np.zeros(3)
    return total, point

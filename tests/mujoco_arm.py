"""The planar two-link arm in MuJoCo, and a computed-torque closed loop around it.

A helper for tests/test_mujoco.py (no tests here). MuJoCo is the plant and the source of the
true disturbance; ndo's model is used only where a controller would use it (the computed
torque) and is checked against MuJoCo's mass matrix and bias forces by ``model_mismatch``.

Geometry and conventions are those of ``ndo.TwoLinkArm.from_links``: θ1 from the horizontal
(the world x axis), θ2 relative to link 1, both hinges about z; the arm moves in the x–y plane
and gravity, if any, points along −y. Link i's centre of mass is lc_i along its own x axis,
joint 2 sits at l1 on link 1, i_i is the link's inertia about its centre of mass (given to
MuJoCo as a diagonal inertia (i, i, i); only the z moment matters in planar motion), and the
rotor inertias are MuJoCo joint ``armature``, which adds to the diagonal of the mass matrix
only, exactly as a1, a2 enter J11, J22 in ndo.

In MuJoCo's terms

    M(q) q̈ + qfrc_bias = qfrc_actuator + qfrc_passive + qfrc_constraint + qfrc_applied

and with the mass matrix M = J(θ) (armature included), qfrc_bias = G(θ, θ̇) (Coriolis,
centripetal, gravity) and the motors' qfrc_actuator = ctrl = T (gear 1, no limits), ndo's
J θ̈ + G = T + d gives the disturbance that acts on the arm

    d = qfrc_passive + qfrc_constraint + qfrc_applied

qfrc_passive is the joint damping −b θ̇, qfrc_constraint is MuJoCo's frictionloss (a soft dry
friction, solved as a constraint together with the applied forces), qfrc_applied carries the
load torque (a stand-in for a contact or a payload). With the sign convention of ndo, friction
is negative when θ̇ > 0.

The integrator defaults to MuJoCo's semi-implicit "Euler" with the implicit joint damping
switched off (``eulerdamp="disable"``): then each substep applies exactly the forces MuJoCo
reports for the state at the start of that substep, so the logged disturbance is the force that
really acted, not an approximation of it.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import mujoco
import numpy as np

import ndo

Pair = tuple[float, float]


@dataclass(frozen=True)
class Links:
    """Physical link parameters, SI units, as in ``ndo.TwoLinkArm.from_links``."""

    m1: float = 1.2
    m2: float = 0.8
    l1: float = 0.30
    lc1: float = 0.15
    lc2: float = 0.125
    i1: float = 1.2 * 0.30**2 / 12.0
    i2: float = 0.8 * 0.25**2 / 12.0
    a1: float = 2e-6 * 50.0**2
    a2: float = 2e-6 * 50.0**2
    g: float = 0.0

    def as_kwargs(self) -> dict[str, float]:
        return {
            "m1": self.m1,
            "m2": self.m2,
            "l1": self.l1,
            "lc1": self.lc1,
            "lc2": self.lc2,
            "i1": self.i1,
            "i2": self.i2,
            "a1": self.a1,
            "a2": self.a2,
            "g": self.g,
        }

    def ndo_arm(self) -> ndo.TwoLinkArm:
        """The same links as ndo's model (what the controller and the observer use)."""
        return ndo.TwoLinkArm.from_links(**self.as_kwargs())


def mjcf(
    links: Links,
    *,
    damping: Pair = (0.0, 0.0),
    frictionloss: Pair = (0.0, 0.0),
    armature: Pair | None = None,
    timestep: float = 1e-4,
    integrator: str = "Euler",
    friction_time_constant: float | None = None,
) -> str:
    """The arm as an MJCF string.

    damping is viscous (N·m·s/rad), frictionloss Coulomb (N·m), armature the rotor inertia per
    joint (kg·m², default: the links' a1, a2, so that MuJoCo's mass matrix is ndo's J).
    With integrator "Euler" the joint damping is integrated explicitly (see the module
    docstring). friction_time_constant: the frictionloss constraint's time constant
    (solreffriction), s; MuJoCo's default (0.02 s) if None.
    """
    a = (links.a1, links.a2) if armature is None else armature
    gravity = -links.g if links.g != 0.0 else 0.0
    eulerdamp = ' eulerdamp="disable"' if integrator == "Euler" else ""
    solref = (
        "" if friction_time_constant is None else f' solreffriction="{friction_time_constant!r} 1"'
    )

    def f(v: float) -> str:
        return repr(float(v))

    return f"""<mujoco model="ndo_two_link">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{f(timestep)}" integrator="{integrator}" gravity="0 {f(gravity)} 0">
    <flag contact="disable"{eulerdamp}/>
  </option>
  <worldbody>
    <body name="link1" pos="0 0 0">
      <joint name="joint1" type="hinge" axis="0 0 1" damping="{f(damping[0])}"
             frictionloss="{f(frictionloss[0])}" armature="{f(a[0])}"{solref}/>
      <inertial pos="{f(links.lc1)} 0 0" mass="{f(links.m1)}"
                diaginertia="{f(links.i1)} {f(links.i1)} {f(links.i1)}"/>
      <body name="link2" pos="{f(links.l1)} 0 0">
        <joint name="joint2" type="hinge" axis="0 0 1" damping="{f(damping[1])}"
               frictionloss="{f(frictionloss[1])}" armature="{f(a[1])}"{solref}/>
        <inertial pos="{f(links.lc2)} 0 0" mass="{f(links.m2)}"
                  diaginertia="{f(links.i2)} {f(links.i2)} {f(links.i2)}"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="motor1" joint="joint1" gear="1" ctrllimited="false"/>
    <motor name="motor2" joint="joint2" gear="1" ctrllimited="false"/>
  </actuator>
</mujoco>
"""


def build(links: Links, **kwargs) -> tuple[mujoco.MjModel, mujoco.MjData]:
    """Compile ``mjcf(links, **kwargs)``."""
    model = mujoco.MjModel.from_xml_string(mjcf(links, **kwargs))
    return model, mujoco.MjData(model)


def mass_matrix(model: mujoco.MjModel, data: mujoco.MjData, q: Sequence[float]) -> np.ndarray:
    """MuJoCo's dense mass matrix (armature included) at q, via mj_fullM."""
    data.qpos[:] = q
    data.qvel[:] = 0.0
    mujoco.mj_forward(model, data)
    full = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, full)
    return full


def bias(
    model: mujoco.MjModel, data: mujoco.MjData, q: Sequence[float], v: Sequence[float]
) -> np.ndarray:
    """MuJoCo's qfrc_bias (Coriolis, centripetal and gravity) at q, v."""
    data.qpos[:] = q
    data.qvel[:] = v
    mujoco.mj_forward(model, data)
    return data.qfrc_bias.copy()


def model_mismatch(links: Links, arm: ndo.TwoLinkArm, configurations: np.ndarray) -> float:
    """Largest |MuJoCo − ndo| over the rows (θ1, θ2, θ̇1, θ̇2) of configurations, relative
    to the size of the quantity: max |M| for the mass matrix and max |qfrc_bias| (floored at
    1e-12 N·m) for the bias. Uses a frictionless, undamped copy of the MJCF (the mass matrix
    and bias do not depend on damping, frictionloss or the integrator)."""
    model, data = build(links)
    worst = 0.0
    for row in np.asarray(configurations, dtype=float):
        q, v = row[:2], row[2:]
        m_mj = mass_matrix(model, data, q)
        worst = max(worst, np.abs(arm.inertia(q) - m_mj).max() / np.abs(m_mj).max())
        g_mj = bias(model, data, q, v)
        worst = max(worst, np.abs(arm.bias(q, v) - g_mj).max() / max(np.abs(g_mj).max(), 1e-12))
    return worst


def square(amplitude: float, period: float, offset: float = 0.0) -> Callable[[float], float]:
    """A square wave like ``ndo.Square``: offset + amplitude for the first half of each
    period, offset − amplitude for the second."""

    def wave(t: float) -> float:
        phase = math.fmod(t, period)
        return offset + amplitude if phase < 0.5 * period else offset - amplitude

    return wave


@dataclass(frozen=True)
class Load:
    """An external load torque, part of d (a contact, a payload), through qfrc_applied.

    Held like the input: it acts over [t_k, t_{k+1}) for every sample t_k in [start, end), so
    it first shows in d at the sample after start.
    """

    torque: Pair
    start: float = 0.0
    end: float = math.inf

    def at(self, t: float) -> np.ndarray:
        on = self.start <= t < self.end
        return np.array(self.torque, dtype=float) if on else np.zeros(2)


@dataclass
class Run:
    """A logged closed loop; arrays time-first, one row per sample t_k = k dt.

    theta, dtheta: MuJoCo's state at t_k.
    u: the input applied from t_k on (held over [t_k, t_{k+1})).
    d: the true disturbance at t_k under the input that acted just before t_k (u_{k−1}, 0 for
       k = 0) and the load of [t_{k−1}, t_k): MuJoCo's qfrc_passive + qfrc_constraint +
       qfrc_applied from mj_forward at the state of t_k with ctrl = u_{k−1}. This is the left
       limit d(t_k⁻), the instantaneous value that an estimate built from θ_k, θ̇_k and u_{k−1}
       can know about; d(t_k⁺) (with u_k) differs from it whenever the frictionloss
       constraint is sticking, because the constraint force then depends on the input.
    d_mean: the mean of the disturbance over the substeps of [t_{k−1}, t_k) (the forces that
       actually acted; 0 for k = 0). It lags d by half a sample; kept for comparison.
    load: the load torque included in d (row k: the load of [t_{k−1}, t_k)).
    """

    t: np.ndarray
    theta: np.ndarray
    dtheta: np.ndarray
    theta_ref: np.ndarray
    u: np.ndarray
    d: np.ndarray
    d_mean: np.ndarray
    load: np.ndarray
    info: dict = field(default_factory=dict)


def run_closed_loop(
    links: Links,
    *,
    arm: ndo.TwoLinkArm | None = None,
    damping: Pair = (0.0, 0.0),
    frictionloss: Pair = (0.0, 0.0),
    armature: Pair | None = None,
    references: Sequence[Callable[[float], float]] | None = None,
    kp: Pair = (100.0, 100.0),
    kd: Pair = (20.0, 20.0),
    duration: float = 4.0,
    dt: float = 1e-3,
    substeps: int = 10,
    integrator: str = "Euler",
    load: Load | None = None,
    theta0: Pair = (0.0, 0.0),
    friction_time_constant: float | None = None,
) -> Run:
    """Computed-torque control of the MuJoCo arm, sampled every dt with the input held.

    T_k = J(θ_k)(θ̈r + Kd(θ̇r − θ̇_k) + Kp(θr − θ_k)) + G(θ_k, θ̇_k) with ndo's model ``arm``
    (default: ``links.ndo_arm()``); the references are square waves (θ̇r = θ̈r = 0 between
    the jumps; default ±0.5 rad every 2 s on link 1, ±0.3 rad every 1.5 s on link 2).
    MuJoCo steps at dt / substeps. No disturbance compensation: the observer is run on the
    log afterwards.
    """
    arm = links.ndo_arm() if arm is None else arm
    references = (square(0.5, 2.0), square(0.3, 1.5)) if references is None else tuple(references)
    model, data = build(
        links,
        damping=damping,
        frictionloss=frictionloss,
        armature=armature,
        timestep=dt / substeps,
        integrator=integrator,
        friction_time_constant=friction_time_constant,
    )
    n = round(duration / dt) + 1
    t = np.arange(n) * dt
    theta = np.zeros((n, 2))
    dtheta = np.zeros((n, 2))
    theta_ref = np.zeros((n, 2))
    u = np.zeros((n, 2))
    d = np.zeros((n, 2))
    d_mean = np.zeros((n, 2))
    loads = np.zeros((n, 2))
    kp_, kd_ = np.asarray(kp, dtype=float), np.asarray(kd, dtype=float)

    mujoco.mj_resetData(model, data)
    data.qpos[:] = theta0
    data.qvel[:] = 0.0
    data.ctrl[:] = 0.0
    data.qfrc_applied[:] = 0.0
    for k in range(n):
        if k > 0:
            acc = np.zeros(2)
            for _ in range(substeps):
                mujoco.mj_step(model, data)
                # After mj_step the force fields hold the forward pass at the start of the
                # substep: with "Euler" exactly the forces that acted over it.
                acc += data.qfrc_passive + data.qfrc_constraint + data.qfrc_applied
            d_mean[k] = acc / substeps
        # The state at t_k under the input and load that acted just before t_k.
        mujoco.mj_forward(model, data)
        theta[k] = data.qpos
        dtheta[k] = data.qvel
        d[k] = data.qfrc_passive + data.qfrc_constraint + data.qfrc_applied
        loads[k] = data.qfrc_applied

        # The controller at t_k; u_k acts over [t_k, t_{k+1}).
        th, dth = theta[k], dtheta[k]
        ref = np.array([references[0](t[k]), references[1](t[k])])
        theta_ref[k] = ref
        accel = kp_ * (ref - th) - kd_ * dth
        u[k] = arm.inertia(th) @ accel + arm.bias(th, dth)
        data.ctrl[:] = u[k]
        data.qfrc_applied[:] = 0.0 if load is None else load.at(t[k])
    return Run(t, theta, dtheta, theta_ref, u, d, d_mean, loads, {"model": model})

"""MuJoCo logs of the Panda hitting fixed objects during a fast motion (no tests here).

A helper for the contact tests. The motion is tests/mujoco_urdf.py's computed-torque loop
along random sines; each hit is a sphere on a link and a fixed sphere in the world placed
where that link's sphere will be at the chosen time, a little ahead along its path, so that
the link runs into it then. MuJoCo gives the truth: the contacts' generalized force (their
part of qfrc_constraint), the force on the arm and where it acts. A contact on link k pushes
on joints 1 to k only; the joints after it see nothing.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

import mujoco_urdf as mu

#: Radius of the sphere put on a link, and of the obstacle, m.
TOUCH_RADIUS = 0.04
OBSTACLE_RADIUS = 0.05
#: How far ahead of the link's sphere (along its motion) the obstacle's surface starts, m.
AHEAD = 0.0


@dataclass(frozen=True)
class Hit:
    """A link of the chain that runs into an obstacle at about time t (s); the obstacle is
    put in place `lead` seconds before and taken away `hold` seconds after (as if the
    robot's reaction had stopped the motion), so that every hit is one event."""

    link: str
    t: float
    lead: float = 0.05
    hold: float = 0.15
    #: Where on the link it is hit (its frame), m; default its centre of mass.
    point: tuple[float, float, float] | None = None


def _sphere_path(
    robot: mu.Robot, theta: np.ndarray, link: str, point: tuple[float, float, float]
) -> tuple[np.ndarray, mujoco.MjModel]:
    """The base-frame positions of a point fixed to a link (in its frame) over a log's θ."""
    model, data = mu.build(robot)
    body = model.body(link).id
    out = np.zeros((theta.shape[0], 3))
    for k, q in enumerate(theta):
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        out[k] = data.xpos[body] + data.xmat[body].reshape(3, 3) @ np.asarray(point)
    return out, model


def obstacles_for(
    robot: mu.Robot, free: mu.Run, hits: Sequence[Hit], dt: float = 1e-3
) -> list[mu.Obstacle]:
    """Obstacles that the free run's links would touch at the hits' times: the link's
    sphere sits at its centre of mass (off the joint's axis, so that its own joint feels the
    contact too), and the obstacle on its path just after time t, its surface where the
    link's sphere is at t."""
    arm = robot.arm()
    names = [links[0] for links in arm.body_links]
    out = []
    for hit in hits:
        k = round(hit.t / dt)
        centre_of_mass = hit.point or tuple(float(v) for v in arm.com[names.index(hit.link)])
        path, _ = _sphere_path(robot, free.theta[k : k + 11], hit.link, centre_of_mass)
        direction = path[10] - path[0]
        direction /= np.linalg.norm(direction)
        centre = path[0] + direction * (TOUCH_RADIUS + OBSTACLE_RADIUS + AHEAD)
        out.append(
            mu.Obstacle(
                hit.link,
                TOUCH_RADIUS,
                centre_of_mass,
                tuple(centre),
                OBSTACLE_RADIUS,
                start=hit.t - hit.lead,
                end=hit.t + hit.hold,
            )
        )
    return out


@dataclass
class ContactLog:
    """A contact run, its free twin (the same motion without obstacles) and the truth."""

    run: mu.Run
    free: mu.Run
    hits: list[Hit]
    #: The true contact intervals: (start, end) times of each spell of contact, s.
    intervals: list[tuple[float, float]]
    #: Which links each spell touched (the links of the obstacles in contact).
    links: list[str]


def _intervals(run: mu.Run, hits: Sequence[Hit]) -> tuple[list[tuple[float, float]], list[str]]:
    """Per hit, the first and last sample with contact while its obstacle was there."""
    touching = np.linalg.norm(run.contact_force, axis=1) > 0.0
    intervals, links = [], []
    for hit in hits:
        there = (run.t >= hit.t - hit.lead) & (run.t <= hit.t + hit.hold + 0.01)
        k = np.flatnonzero(touching & there)
        if k.size:
            intervals.append((float(run.t[k[0]]), float(run.t[k[-1]])))
            links.append(hit.link)
    return intervals, links


def contact_log(
    robot: mu.Robot,
    hits: Sequence[Hit],
    *,
    duration: float,
    seed: int = 11,
    speed: float = 1.0,
    friction_time_constant: float | None = 0.002,
) -> ContactLog:
    """The robot along random sines, hitting the obstacles of `hits`."""
    trajectory = mu.Trajectory.random(robot.centre, seed=seed, speed=speed)
    free = mu.run_closed_loop(
        robot, trajectory, duration=duration, friction_time_constant=friction_time_constant
    )
    obstacles = obstacles_for(robot, free, hits)
    run = mu.run_closed_loop(
        robot,
        trajectory,
        duration=duration,
        friction_time_constant=friction_time_constant,
        obstacles=obstacles,
    )
    intervals, links = _intervals(run, hits)
    return ContactLog(run, free, list(hits), intervals, links)

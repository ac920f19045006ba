"""Holding a handle and pulling it open compliantly, learning where it goes.

A `Handle` is what a robot perceives of something to open before it opens
it: the link the handle is on, the handle's position and the direction
straight out of the panel (the panel's normal, closed). Nothing here knows
doors, hinges or joints: the same controller opens a cabinet door and a
drawer (tests/runtime/test_door_strategies.py).

`grasp_plan` solves, before anything moves, the pre-grasp pose 10 cm out
from the handle and a straight approach; `take_handle` opens the fingers,
approaches, closes them on the bar and returns the `Grip`: the hand's
compliance, a stiff damped spring between the tool and the handle's link at
the tool's position, applied every physics step (SimBackend.springs) and
slipping along the handle beyond a limited force (what it applies is what a
wrist force-torque sensor reads, `Grip.force`). What the robot knows of the
handle while it holds it is `Grip.observed`: its joint readings through its
kinematic model, less the hand's deflection, with seeded noise.

`pull_open` is equilibrium-point control (Jain & Kemp, "Pulling open doors
and drawers", Autonomous Robots 2010): in every control period the commanded
tool point is moved a small step ahead of the handle along the current
estimate of the handle's direction of motion: straight out of the panel at
first, then the tangent of the model `articulation.select` fits to the
handle positions recorded so far (the circle's tangent for a rotational fit,
the line for a prismatic one), the handle's position being `Grip.observed`;
the tool turns, at most TURN_RATE, to face the panel as the fit turns it.
It returns (a `Pulled`) when the estimated opening reaches the goal (an
angle along the fitted arc, or a distance along the fitted line), when the
grip's force stays over its limit, when the next point is out of reach, or
after `max_time`; which of these is in `Pulled.stopped`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from recompile.runtime.learning.articulation import Prismatic, Rotational, Selection, select
from recompile.runtime.motion.ik import tool_rotation

from .primitives import Failure, follow_waypoints, gripper_to, line_waypoints, solve_ik
from .primitives.arc import rotate

PRE = 0.10  # m: the pre-grasp pose's distance out from the handle
GRIP_FORCE = 120.0  # N: the most the grip applies before the hand slips along the handle
GRIP_STIFFNESS = 3000.0  # N/m: the hand's compliance (1 cm across the handle's path: 30 N)
GRIP_DAMPING = 40.0  # N s/m: under critical for the door's panel, which the spring swings
FORCE_LIMIT = 100.0  # N: pulling harder than this for FORCE_TIME means the thing does not move that way
FORCE_TIME = 0.25  # s
RECORD_EVERY = 0.004  # m: a handle position is recorded when it moved this far from the last one
FIT_FROM = 0.03  # m: before the handle has moved this far, pull straight out
STEP = 0.003  # m per control period: how fast the equilibrium point runs ahead (0.18 m/s)
LEAD = 0.02  # m: the most it runs ahead of the handle
TURN_RATE = math.radians(60)  # rad/s: how fast the tool turns to face the panel as the estimate turns it
# (a new fit may turn the estimated normal by 20 degrees at once: the arm would snap round and jerk the grip)


@dataclass(frozen=True)
class Handle:
    """A handle to hold: on link `link` of body `body`, seen at `point` (world,
    m) with the panel's outward normal `normal`; `name` for messages."""

    body: int
    link: int
    point: tuple[float, float, float]
    normal: tuple[float, float, float]
    name: str


@dataclass(frozen=True)
class Pulled:
    """How a pull ended: `stopped` is "opened", "force", "reach" or "time";
    `opening` the estimated opening (rad along the fitted arc, m along the
    fitted line, 0 before a fit), `force` the grip's force then (N),
    `positions` the handle positions recorded, `selection` the final fit."""

    stopped: str
    opening: float
    force: float
    positions: tuple[tuple[float, float, float], ...]
    selection: Selection | None
    normal: tuple[float, float, float]  # the panel's estimated outward normal at the end


class Grip:
    """The hand holding a handle: a stiff, damped spring between the tool and
    the held point of the handle (the hand's compliance: a grasp is no rigid
    joint), slipping when it would pull harder than `max_force`. A robot reads
    it two ways: `force()`, the wrist sensor, and `observed()`, where the
    handle is by its own joint readings (forward kinematics of the arm, with
    Gaussian noise of the backend's `handle_noise` m on each coordinate from
    its seeded generator). `point()` is where the held point really is: for
    the physics and for judging a motion, never for the controllers' estimates."""

    def __init__(self, sim, handle: Handle, max_force: float = GRIP_FORCE):
        p, cid = sim.p, sim.client
        self.p, self.client, self.handle, self.sim = p, cid, handle, sim
        self.max_force = max_force
        tool, _ = sim.robot.tool_pose()
        # Taking hold: the held point is where the tool is (the physics of the grasp, not a perception).
        com, orn = self._link_frame()
        inv_pos, inv_orn = p.invertTransform(com, orn)
        local, _ = p.multiplyTransforms(inv_pos, inv_orn, tool.tolist(), (0, 0, 0, 1))
        self._over = 0.0
        self.local = np.array(local)  # the held point in the link's frame (its centre of mass)
        self._stretch = np.zeros(3)
        self._force = self._elastic = np.zeros(3)
        self.holding = True
        sim.springs.append(self)

    def _link_frame(self):
        st = self.p.getLinkState(self.handle.body, self.handle.link, computeForwardKinematics=1,
                                 physicsClientId=self.client)
        return st[0], st[1]

    def point(self) -> np.ndarray:
        """Where the held point of the handle is now (world)."""
        com, orn = self._link_frame()
        pos, _ = self.p.multiplyTransforms(com, orn, self.local.tolist(), (0, 0, 0, 1))
        return np.array(pos)

    def observed(self) -> np.ndarray:
        """The handle's position as the robot knows it: the tool point by forward
        kinematics of its base and arm joint readings, less the hand's deflection
        (the wrist sensor's elastic force over the hand's stiffness), with the
        observation noise."""
        sim = self.sim
        tool = sim.ik.tool_pose(sim.robot.base_pose(), sim.robot.arm_q())[:3, 3]
        return tool - self._elastic / GRIP_STIFFNESS + sim.rng.normal(0.0, sim.handle_noise, 3)

    def apply(self, dt: float) -> None:
        """One physics step of the spring: equal and opposite forces on the tool and the handle."""
        if not self.holding:
            return
        p, cid, robot = self.p, self.client, self.sim.robot
        tool, _ = robot.tool_pose()
        held = self.point()
        stretch = tool - held
        force = GRIP_STIFFNESS * stretch + GRIP_DAMPING * (stretch - self._stretch) / dt
        size = float(np.linalg.norm(force))
        if size > self.max_force:  # the hand slips along the handle, to where the pull is bearable
            force *= self.max_force / size
            bearable = stretch * min(1.0, self.max_force / max(GRIP_STIFFNESS * float(np.linalg.norm(stretch)), 1e-9))
            held = held + (stretch - bearable)
            com, orn = self._link_frame()
            inv_pos, inv_orn = p.invertTransform(com, orn)
            self.local = np.array(p.multiplyTransforms(inv_pos, inv_orn, held.tolist(), (0, 0, 0, 1))[0])
            stretch = bearable
        self._stretch, self._force, self._elastic = stretch, force, GRIP_STIFFNESS * stretch
        p.applyExternalForce(self.handle.body, self.handle.link, force.tolist(), held.tolist(), p.WORLD_FRAME,
                             physicsClientId=cid)
        p.applyExternalForce(robot.body_id, robot.tool_link, (-force).tolist(), tool.tolist(), p.WORLD_FRAME,
                             physicsClientId=cid)

    def force(self) -> float:
        """The force the grip applies (N): the wrist sensor's reading."""
        return float(np.linalg.norm(self._force))

    def strained(self, dt: float) -> bool:
        """Read the sensor once per control period `dt`: has it read over
        FORCE_LIMIT for FORCE_TIME (a moment's peak, when the fingers close
        or the arm starts, is no resistance)?"""
        self._over = self._over + dt if self.force() > FORCE_LIMIT else 0.0
        return self._over >= FORCE_TIME

    def release(self) -> None:
        if self.holding:
            self.sim.springs.remove(self)
        self.holding = False
        self._force = self._elastic = np.zeros(3)


@dataclass(frozen=True)
class GraspPlan:
    to_pre: list
    approach: list


def grasp_plan(sim, handle: Handle) -> GraspPlan:
    """IK for the pre-grasp pose and the approach to `handle`; Failure when out of reach."""
    point, normal = np.array(handle.point), np.array(handle.normal)
    rot = tool_rotation(-normal)
    pre = point + normal * PRE
    try:
        q_pre = np.array(solve_ik(sim, pre, rot))
        approach = line_waypoints(sim, pre, point, rot, step=0.03, q_start=q_pre)
    except Failure as exc:
        raise Failure(f"cannot reach the handle of {handle.name}: {exc}") from None
    return GraspPlan([q_pre], approach)


def take_handle(sim, handle: Handle, plan: GraspPlan):
    """Open the fingers, approach, close them on the bar; returns the Grip."""
    yield from gripper_to(sim, sim.spec.gripper_max_opening)
    yield from follow_waypoints(sim, plan.to_pre)
    yield from follow_waypoints(sim, plan.approach)
    yield from gripper_to(sim, 0.0, timeout=1.0)
    return Grip(sim, handle)


def _estimate(sel: Selection | None, here: np.ndarray, n0: np.ndarray):
    """(direction of motion, panel normal, opening so far) from the fit."""
    m = None if sel is None else sel.model
    if isinstance(m, Rotational):
        axis = np.array(m.axis)
        tangent = np.cross(axis, here - np.array(m.centre))
        norm = float(np.linalg.norm(tangent))
        if norm > 1e-6:
            return tangent / norm, rotate(n0, axis, m.maximum), m.maximum
    if isinstance(m, Prismatic):
        return np.array(m.direction), n0, m.maximum
    return n0, n0, 0.0


def _turn_towards(v: np.ndarray, goal: np.ndarray, most: float) -> np.ndarray:
    """Unit `v` turned towards unit `goal` by at most `most` rad."""
    angle = math.acos(max(-1.0, min(1.0, float(v @ goal))))
    if angle <= most:
        return np.asarray(goal, dtype=float)
    axis = np.cross(v, goal)
    norm = float(np.linalg.norm(axis))
    if norm < 1e-9:
        return np.asarray(goal, dtype=float)
    return rotate(v, axis / norm, most)


def pull_open(sim, grip: Grip, *, angle: float, travel: float, max_time: float = 20.0):
    """Pull the held handle open along its estimated path until the estimate
    says it turned `angle` (rad, a rotational fit) or moved `travel` (m, a
    prismatic fit); returns a Pulled (see the module docstring)."""
    n0 = np.array(grip.handle.normal)
    positions = [grip.observed()]
    sel, normal, opening, t = None, n0, 0.0, 0.0
    facing = n0  # the normal the tool faces: turned towards the estimate's a little every period
    eq = positions[0].copy()
    q_prev = sim.robot.arm_q()
    base = sim.robot.base_pose()  # the base stands still while the arm pulls
    stopped = "time"
    while t < max_time:
        here = grip.observed()
        if grip.strained(sim.dt):
            stopped = "force"
            break
        if np.linalg.norm(here - positions[-1]) >= RECORD_EVERY:
            positions.append(here)
            if np.max(np.linalg.norm(np.array(positions) - positions[0], axis=1)) >= FIT_FROM:
                sel = select(positions)
        direction, normal, opening = _estimate(sel, here, n0)
        if sel is not None and opening >= (angle if isinstance(sel.model, Rotational) else travel):
            stopped = "opened"
            break
        ahead = min(max(float((eq - here) @ direction), 0.0) + STEP, LEAD)
        eq = here + direction * ahead
        facing = _turn_towards(facing, normal, TURN_RATE * sim.dt)
        result = sim.ik.solve(base, eq, tool_rotation(-facing), q_prev)
        if not result.converged:
            stopped = "reach"
            break
        q_prev = np.array(result.q)
        sim.robot.set_arm_target(q_prev)
        t += sim.dt
        yield
    sim.robot.set_arm_target(sim.robot.arm_q())
    final = select(positions) if len(positions) >= 2 else None
    return Pulled(stopped, opening, grip.force(), tuple(tuple(float(c) for c in p) for p in positions), final,
                  tuple(float(c) for c in normal))

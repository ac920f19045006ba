"""open_door and close_door: take the handle and follow it along the hinge's arc.

`objectActedOn` is the door or the furniture that has one. The articulation
model is the world's: a revolute joint at the hinge, the handle at a fixed
point of the panel, so the handle's path is a circle about the hinge axis
and the panel's normal turns with it (World.handle_point / door_normal at
any angle). Everything is solved in plan(), before the arm moves: IK for a
pre-grasp pose 10 cm out from the handle, a straight approach, and the arc
(arc.py: IK every degree or closer, tool facing the panel, fingers across
the bar, tracked as one motion). The run: open the fingers, approach, close on the bar, hold the
panel at the handle (a point-to-point constraint between the tool and the
door, the simulated grip), follow the arc, let go and back off. Success is
the joint's measured angle: at least 60 degrees open (or under 5 degrees
closed), otherwise a failure saying how far the door moved.
"""
from __future__ import annotations

import math

import numpy as np

from recompile.compiler.ir import local_name
from recompile.runtime.motion.ik import as_rotation, tool_rotation

from ..grounding import DOOR_ARC_DEG, GroundingFailure
from . import Failure, SimActivity, follow_arm, follow_waypoints, gripper_to, line_waypoints, simulates, solve_ik
from .arc import Arc, ArcUnreachable, follow_arc, plan_arc

OPEN_TO = math.radians(DOOR_ARC_DEG)
OPEN_ENOUGH = math.radians(60)
CLOSED_ENOUGH = math.radians(5)
PRE = 0.10


def door_to_take(sim, request) -> str:
    """The door a request acts on (the door, or the furniture with one), the hand free to take its handle."""
    try:
        obj = sim.grounder.object(request.designators, roles=("objectActedOn", "deviceUsed"))
    except GroundingFailure as exc:
        raise Failure(str(exc)) from None
    door = sim.world.door_of(obj)
    if door is None:
        raise Failure(f"{local_name(obj)} has no door")
    if sim.holding is not None:
        raise Failure(f"cannot take the handle of {local_name(door)}: the gripper holds {local_name(sim.holding)}")
    return door


@simulates("open_door")
class OpenDoor(SimActivity):
    """SUCCESS when the hinge is at 60 degrees or more afterwards (at once if it already was); FAILURE
    when there is no door, the hand is full, the handle or its arc is out of reach, or it slipped."""

    goal = OPEN_TO
    timeout = 60.0

    def plan(self) -> None:
        sim, world = self.sim, self.sim.world
        self.door = door = door_to_take(sim, self.request)
        a0 = world.door_angle(door)
        self.done_already = self._done(a0)
        if self.done_already:
            return
        handle = world.handle_point(door)
        normal = world.door_normal(door)
        rot = tool_rotation(-normal)
        pre = handle + normal * PRE
        self.to_pre = [np.array(solve_ik(sim, pre, rot))]
        self.approach = self._chain(pre, handle, rot)
        point, axis = world.joint_axis(door)
        arc = Arc(point + axis * float((handle - point) @ axis), axis, handle, normal)
        try:
            self.arc_path = plan_arc(sim, arc, 0.0, self.goal - a0, self.approach[-1])
        except ArcUnreachable as exc:
            raise Failure(f"cannot follow the handle of {local_name(door)} along its arc: {exc.reason}") from None

    def _chain(self, start, goal, rot):
        """Waypoints from `start` (where the previous segment ends) to `goal`."""
        solve = self.sim.ik.solve
        base = self.sim.robot.base_pose()
        qs, q_prev = [], np.array(self.to_pre[-1])
        n = max(1, int(math.ceil(float(np.linalg.norm(goal - start)) / 0.03)))
        for k in range(1, n + 1):
            point = start + (goal - start) * k / n
            r = solve(base, point, rot, q_prev)
            if not r.converged:
                raise Failure(f"cannot reach the handle of {local_name(self.door)}: {r.reason}")
            qs.append(np.array(r.q))
            q_prev = r.q
        return qs

    def _done(self, angle: float) -> bool:
        return angle >= OPEN_ENOUGH

    def run(self):
        sim, world = self.sim, self.sim.world
        if self.done_already:
            return
        yield from gripper_to(sim, sim.spec.gripper_max_opening)
        yield from follow_waypoints(sim, self.to_pre)
        yield from follow_waypoints(sim, self.approach)
        yield from gripper_to(sim, 0.0, timeout=1.0)
        sim.hold_door(self.door)
        yield from follow_arc(sim, self.arc_path)
        sim.let_go_door()
        yield from let_go_and_back_off(sim, self.door, world.door_normal(self.door, self.goal))
        angle = world.door_angle(self.door)
        if not self._done(angle):
            raise Failure(f"door {local_name(self.door)} is at {math.degrees(angle):.0f} deg, "
                          f"not {'open' if self.goal > 0 else 'closed'} (the handle slipped?)")


def let_go_and_back_off(sim, door: str, normal):
    """Open the fingers, back the tool PRE straight out along the panel's outward `normal`, rise over
    the door and park the arm: the way back must not sweep the door shut (nor driving away, with
    the arm out). Where the arm cannot rise over the door it draws the tool in towards its shoulder
    instead, on the handle's side of the panel (the side it backed out to), before it parks; without
    a straight way out at all (out of reach) the arm parks from where it is."""
    yield from gripper_to(sim, sim.spec.gripper_max_opening)
    here, quat = sim.robot.tool_pose()
    rot = as_rotation(quat)
    out = here + np.asarray(normal) * PRE
    over = out.copy()
    over[2] = max(over[2], sim.world.aabb(door)[1][2] + 0.15)
    back: list = []
    for start, goal, step in ((here, out, 0.05), (out, over, 0.08)):
        try:  # each leg as far as it goes: backed off but not over the door still clears the handle
            back += line_waypoints(sim, start, goal, rot, step=step, q_start=back[-1] if back else None)
        except Failure:
            if back:
                back += _drawn_in(sim, out, rot, back[-1])
            break
    if back:
        yield from follow_waypoints(sim, back)
    yield from follow_arm(sim, np.array(sim.spec.home_arm_q))


def _drawn_in(sim, start, rot, q_start) -> list:
    """Waypoints drawing the tool horizontally from `start` towards the shoulder, as far in
    as the arm goes (a joint-space park from an outstretched arm may swing it through the door)."""
    shoulder = sim.shoulder()
    inward = shoulder - start
    inward[2] = 0.0
    for fraction in (0.6, 0.45, 0.3, 0.15):
        try:
            return line_waypoints(sim, start, start + inward * fraction, rot, step=0.05, q_start=q_start)
        except Failure:
            continue
    return []


@simulates("close_door")
class CloseDoor(OpenDoor):
    """As OpenDoor, towards 0; SUCCESS when the hinge is under 5 degrees afterwards."""

    goal = 0.0

    def _done(self, angle: float) -> bool:
        return angle <= CLOSED_ENOUGH

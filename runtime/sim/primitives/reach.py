"""reach and lift: move the tool frame to a pose with placo IK and a ruckig trajectory.

reach: `toLocation` (a hand pose: `inFrontOf-Generally X`, `inCenterOf X`,
`aboveOf X`... grounded in grounding.py) or, without one, `objectActedOn`
(the object's centre). The tool approaches horizontally, from the shoulder
towards the target, fingers closing sideways. A location without any
spatial relation (the corpus's `parkingpose`) is the arm's park pose, a
joint target. When the target is close (under 20 cm, as from a pre-grasp
pose to the grasp pose) the tool moves on a straight line, solved as short
IK segments before anything moves, so the open fingers slide around the
object instead of sweeping it away. A target inside a cabinet (grounding's
`via`) is approached from a point out before the opening, then straight in
along the cabinet's axis, so the arm never swings across its panels; the
park pose from inside a cabinet first backs the hand straight out. Success when the tool is within 1 cm and
5 degrees of the target; IK that does not converge is a failure with the
remaining error.

lift: raise the tool (and what it holds) by 12 cm, straight up.
"""
from __future__ import annotations

import numpy as np

import math

from recompile.runtime.motion.ik import as_rotation, tool_rotation

from ..grounding import OUTSIDE, GroundingFailure, HandTarget, horizontal

PARK_CLEARANCE = 0.15  # m out of a cabinet's front before parking from inside it
from . import (REACH_ANGLE_TOL, REACH_POSITION_TOL, Failure, SimActivity, arm_to, follow_arm, follow_waypoints,
               line_waypoints, simulates, solve_ik, tool_error)

STRAIGHT_BELOW = 0.20  # m
LIFT = 0.12  # m


@simulates("reach")
class Reach(SimActivity):
    """RUNNING while the arm moves; SUCCESS with the tool within 1 cm and 5 degrees of the target;
    FAILURE when the designator does not ground, the IK does not converge or the arm is blocked."""

    def plan(self) -> None:
        sim = self.sim
        designators = self.request.designators
        try:
            if designators.get("toLocation"):
                target = sim.grounder.hand_target(designators["toLocation"][0], sim.shoulder(), sim.held,
                                                  self.request.options, sim.held_height())
            else:
                obj = sim.grounder.object(designators)
                pos = sim.world.center(obj)
                target = HandTarget(pos, horizontal(pos - sim.shoulder()), "inCenterOf", obj)
        except GroundingFailure as exc:
            raise Failure(str(exc)) from None
        self.target = target
        if target.park:
            self.q = np.array(sim.spec.home_arm_q)
            self.waypoints = None
            self.retreat = self._out_of_cabinet()
            return
        self.rotation = tool_rotation(target.approach)
        here, _ = sim.robot.tool_pose()
        if float(np.linalg.norm(target.position - here)) < STRAIGHT_BELOW:
            self.waypoints = line_waypoints(sim, here, target.position, self.rotation, step=0.03)
        elif target.via is not None:
            # Into a cabinet: to the point out before its opening, then straight in along its axis.
            q_via = solve_ik(sim, target.via, self.rotation)
            self.waypoints = [np.array(q_via)] + line_waypoints(sim, target.via, target.position, self.rotation,
                                                                step=0.03, q_start=q_via)
        else:
            self.waypoints = None
            self.q = solve_ik(sim, target.position, self.rotation)

    def _out_of_cabinet(self):
        """Waypoints straight out of the cabinet the hand (or what it holds) is in, else []."""
        sim = self.sim
        here, quat = sim.robot.tool_pose()
        inside = sim.world.container_at(here)
        if inside is None and sim.holding is not None:
            inside = sim.world.container_at(sim.world.center(sim.holding))
        if inside is None:
            return []
        front = sim.world.bodies[inside].front
        to_face = float((sim.world.front_face(inside) - here) @ front)
        # Clear of the opening by more than the hand's own size: the joint-space move to the park pose
        # that follows is not collision-checked, and it may swing the hand back towards the front.
        out = here + front * (to_face + PARK_CLEARANCE)
        try:
            return line_waypoints(sim, here, out, as_rotation(quat), step=0.03)
        except Failure:  # not that far: as far out as the opening needs
            return line_waypoints(sim, here, here + front * (to_face + OUTSIDE), as_rotation(quat), step=0.03)

    def run(self):
        sim = self.sim
        if self.target.park:
            if self.retreat:
                yield from follow_waypoints(sim, self.retreat)
            yield from follow_arm(sim, self.q)
            return
        if self.waypoints is not None:
            yield from follow_waypoints(sim, self.waypoints)
        else:
            yield from arm_to(sim, self.target.position, self.rotation, q=self.q, check=False)
        _check(sim, self.target.position, self.rotation)


def _check(sim, position, rotation) -> None:
    err, ang = tool_error(sim, position, rotation)
    if err > REACH_POSITION_TOL or ang > REACH_ANGLE_TOL:
        raise Failure(f"arm stopped {err * 100:.1f} cm and {math.degrees(ang):.1f} deg from the target (blocked?)")


@simulates("lift")
class Lift(SimActivity):
    """SUCCESS with the tool 12 cm higher; FAILURE when the named object is not the one held or the
    way up is out of reach."""

    def plan(self) -> None:
        sim = self.sim
        if self.request.designators.get("objectActedOn"):
            try:
                obj = sim.grounder.object(self.request.designators, roles=("objectActedOn",))
            except GroundingFailure as exc:
                raise Failure(str(exc)) from None
            if obj != sim.holding:
                raise Failure(f"cannot lift {obj.rsplit('#', 1)[-1]}: the gripper does not hold it")
        pos, quat = sim.robot.tool_pose()
        self.rotation = as_rotation(quat)
        self.goal = pos + np.array([0.0, 0.0, LIFT])
        self.waypoints = line_waypoints(sim, pos, self.goal, self.rotation, step=0.04)

    def run(self):
        yield from follow_waypoints(self.sim, self.waypoints)
        _check(self.sim, self.goal, self.rotation)

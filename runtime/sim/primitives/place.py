"""place and hand_over: move the held object to a pose and let go of it there.

The grounded location (`toLocation`) is where the held object's centre
should be; the tool goes where that puts the object, given how the object
sits in the hand now. place sets the object down: its bottom a centimetre
over the top of the furniture under the pose, so it stands there when
released; hand_over holds it out at the pose itself (over a bed, for a
patient to take) and releases it. Both back the hand off 10 cm afterwards.
place succeeds when the object, released and settled, is within 3 cm of the
pose (horizontally); hand_over when the object is no longer held and lies
within 20 cm of the pose (it may drop onto what is under it).
"""
from __future__ import annotations

import numpy as np

from recompile.compiler.ir import local_name
from recompile.runtime.motion.ik import as_rotation, tool_rotation

from ..grounding import GroundingFailure
from . import (Failure, SimActivity, follow_arm, follow_waypoints, gripper_to, line_waypoints, simulates, solve_ik,
               tool_error)

SETTLE = 0.5  # s after letting go


@simulates("place")
class Place(SimActivity):
    """SUCCESS when the released object settled within 3 cm of the pose (hand_over: 20 cm); FAILURE
    when nothing (or another object) is held, the pose does not ground or is out of reach."""

    hand_over = False
    tolerance = 0.03

    def plan(self) -> None:
        sim = self.sim
        if sim.holding is None:
            raise Failure("nothing in the gripper to " + ("hand over" if self.hand_over else "place"))
        d = self.request.designators
        try:
            if d.get("objectActedOn"):
                obj = sim.grounder.object(d, roles=("objectActedOn",))
                if obj != sim.holding:
                    raise Failure(f"the gripper holds {local_name(sim.holding)}, not {local_name(obj)}")
            target = sim.grounder.hand_target(sim.grounder.location(d), sim.shoulder(), sim.held,
                                              self.request.options, sim.held_height())
        except GroundingFailure as exc:
            raise Failure(str(exc)) from None
        if target.park:
            raise Failure(f"{local_name(d['toLocation'][0].value)} says nowhere to put "
                          f"{local_name(sim.holding)}")
        obj_pos = sim.world.center(sim.holding)
        tool_pos, quat = sim.robot.tool_pose()
        offset = tool_pos - obj_pos  # keep the object where it sits in the hand
        goal_obj = np.array(target.position, dtype=float)
        if not self.hand_over:
            support = sim.world.top_under(goal_obj, exclude=(sim.holding,))
            goal_obj[2] = support + sim.held_height() / 2 + 0.01
        self.goal_obj = goal_obj
        self.rotation = tool_rotation(target.approach)
        self.tool_goal = goal_obj + offset
        self.q = solve_ik(sim, self.tool_goal, self.rotation)

    def run(self):
        sim = self.sim
        held = sim.holding
        yield from follow_arm(sim, self.q)
        err, _ = tool_error(sim, self.tool_goal, self.rotation)
        if err > 0.02:
            raise Failure(f"could not bring {local_name(held)} to the pose: the hand stopped {err * 100:.1f} cm away")
        sim.let_go()
        yield from gripper_to(sim, sim.spec.gripper_max_opening)
        here, quat = sim.robot.tool_pose()
        back = here - as_rotation(quat)[:, 2] * 0.10
        try:
            qs = line_waypoints(sim, here, back, as_rotation(quat), step=0.05)
        except Failure:
            qs = []
        if qs:
            yield from follow_waypoints(sim, qs)
        t = 0.0
        while t < SETTLE:
            t += sim.dt
            yield
        where = sim.world.center(held)
        off = float(np.linalg.norm((where - self.goal_obj)[:2]))
        limit = 0.20 if self.hand_over else self.tolerance
        if off > limit:
            raise Failure(f"{local_name(held)} ended {off * 100:.0f} cm from where it was put (it fell?)")


@simulates("hand_over")
class HandOver(Place):
    """Place without setting down: the object is released where the pose says."""

    hand_over = True

"""move_base: drive the holonomic base to a pose from which a target is reachable.

`toLocation` is a location designator (`robotPose-grasping1 inReachOf
bottle1`); grounding turns it into a point the arm must reach, casadi
placement (runtime/motion/placement.py) into the base pose nearest to where
the robot stands, with the footprint clear of the furniture and of every
door's swing. The base then follows a ruckig trajectory on (x, y, yaw), as
one synchronised jerk-limited motion, and succeeds when it stands within
2 cm and 2 degrees of the pose. There is no path planner: the straight way
there must be free of furniture, or a way with one detour point beside it
(round the edge of an open door), otherwise the step fails with the
obstacle's name before the base moves.
"""
from __future__ import annotations

import math

import numpy as np

from recompile.compiler.ir import local_name
from recompile.runtime.motion.ik import tool_rotation
from recompile.runtime.motion.placement import PlacementResult, base_pose_for, footprint_clearance
from recompile.runtime.motion.trajectory import TrajectoryError, plan, unwrap_to
from recompile.runtime.sim.robot import yaw_error

from ..grounding import GroundingFailure, stated_side
from . import Failure, SimActivity, _timed, simulates

POSITION_TOL = 0.02
YAW_TOL = math.radians(2)


@simulates("move_base")
class MoveBase(SimActivity):
    """RUNNING while driving; SUCCESS within 2 cm and 2 degrees of the placed pose; FAILURE when the
    designator does not ground, no base pose reaches the target, the way is blocked or the base stalls."""

    timeout = 60.0

    def plan(self) -> None:
        sim = self.sim
        start = sim.robot.base_pose()
        try:
            d = sim.grounder.location(self.request.designators)
            goal = sim.grounder.reach_goal(d, np.array(start[:2]), sim.held)
        except GroundingFailure as exc:
            raise Failure(str(exc)) from None
        side = stated_side(d, self.request.options) or "front"
        result = self._place(goal, start, side)
        if not result.ok:
            raise Failure(f"{local_name(d.value)} ({goal.relation} {local_name(goal.reference)}): {result.reason}")
        self.goal = (result.x, result.y, unwrap_to(result.yaw, start[2]))
        way = self._way(start, self.goal)
        if way is None:
            raise Failure(f"the straight way to {local_name(d.value)} is blocked by {self._blocked(start, self.goal)}")
        v, a, j = sim.spec.limit_arrays(sim.spec.base_joints)
        try:
            self.trajs, here = [], start
            for pose in way:
                self.trajs.append(_timed(sim, "trajectory", plan, here, pose, v, a, j))
                here = pose
        except TrajectoryError as exc:
            raise Failure(f"no base trajectory: {exc}") from None
        self.traj = self.trajs[-1]

    def _way(self, start, goal):
        """The poses to drive through: [goal] when the straight way is free, else
        [detour, goal] with one detour point behind the goal or beside the straight
        way (an open door in between: round its edge), or None when neither is free."""
        if not self._blocked(start, goal):
            return [goal]
        mid = (np.array(start[:2]) + np.array(goal[:2])) / 2
        d = np.array(goal[:2]) - np.array(start[:2])
        normal = np.array([-d[1], d[0]]) / (float(np.linalg.norm(d)) or 1.0)
        back = -np.array([math.cos(goal[2]), math.sin(goal[2])])
        # behind the goal (the last leg straight ahead, as into a narrow place), then beside the way
        points = [np.array(goal[:2]) + back * off for off in (0.2, 0.35, 0.5)]
        points += [mid + sign * off * normal for off in (0.15, 0.3, 0.45, 0.6) for sign in (-1.0, 1.0)]
        for x, y in points:
            via = (float(x), float(y), goal[2])
            if not self._blocked(start, via) and not self._blocked(via, goal):
                return [via, goal]
        return None

    def _place(self, goal, start, side):
        """casadi placement; when the goal lists tool poses the arm must also reach
        (a door's handle arc, the way into a cabinet), the first candidate (margin
        growing, then the other sides) from which the IK reaches them all and
        whose straight way from here is free."""
        sim = self.sim
        obstacles = sim.world.obstacles()
        if not goal.checks:
            return _timed(sim, "placement", base_pose_for, goal.point, sim.spec, obstacles, start, side)
        first = None
        sides = [side] + [s for s in ("front", "right", "left") if s != side]
        for s in sides:
            for margin in (0.05, 0.1, 0.15):
                result = _timed(sim, "placement", base_pose_for, goal.point, sim.spec, obstacles, start, s,
                                margin=margin)
                first = first or result
                if result.ok and self._reaches_all(result.pose, goal.checks) and \
                        self._way(start, result.pose) is not None:
                    return result
        if first.ok:
            return PlacementResult(False, *start, reason="from no base pose near it that the base can drive to "
                                                         "does the arm reach the whole path of the hand")
        return first

    def _reaches_all(self, pose, checks) -> bool:
        q = np.array(self.sim.spec.home_arm_q)
        for point, approach in checks:
            r = _timed(self.sim, "ik", self.sim.ik.solve, pose, point, tool_rotation(approach), q)
            if not r.converged:
                return False
            q = r.q
        return True

    def _blocked(self, start, goal) -> str:
        """The furniture the footprint would cross on the straight way, or ''. The base
        turns as it goes (one synchronised motion), so the footprint turns along."""
        names = self.sim.world.obstacle_names()
        boxes = self.sim.world.obstacles(swing=False)
        spec = self.sim.spec
        turn = math.remainder(goal[2] - start[2], 2 * math.pi)
        n = max(2, int(math.hypot(goal[0] - start[0], goal[1] - start[1]) / 0.05), int(abs(turn) / 0.1))
        for name, box in zip(names, boxes):
            at_start = footprint_clearance(start, spec, box)
            for k in range(1, n + 1):
                pose = (start[0] + (goal[0] - start[0]) * k / n, start[1] + (goal[1] - start[1]) * k / n,
                        start[2] + turn * k / n)
                # Starting pressed against furniture is allowed; moving deeper into it is not.
                clear = footprint_clearance(pose, spec, box)
                if clear < -0.005 and clear < at_start:
                    return local_name(name)
        return ""

    def run(self):
        sim = self.sim
        for traj in self.trajs:
            t = 0.0
            while t < traj.duration:
                t += sim.dt
                q, dq, _ = traj.at(t)
                sim.robot.set_base_target(*q, velocity=dq)
                yield
        sim.robot.set_base_target(*self.goal)
        waited = 0.0
        while waited < 2.0:
            x, y, yaw = sim.robot.base_pose()
            if math.hypot(x - self.goal[0], y - self.goal[1]) < POSITION_TOL / 4 and \
                    yaw_error(yaw, self.goal[2]) < YAW_TOL / 4:
                break
            waited += sim.dt
            yield
        x, y, yaw = sim.robot.base_pose()
        err, yerr = math.hypot(x - self.goal[0], y - self.goal[1]), yaw_error(yaw, self.goal[2])
        if err > POSITION_TOL or yerr > YAW_TOL:
            raise Failure(f"base stopped {err * 100:.1f} cm and {math.degrees(yerr):.1f} deg from its goal (blocked?)")

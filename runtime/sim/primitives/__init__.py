"""The primitives as activities of the simulation backend, and the motions they share.

A primitive's implementation is a `SimActivity` subclass, registered by
`@simulates(name)` against the name compiler/primitives.py declares it
under (`implementations()` collects them). The backend constructs it and calls
`plan()` at once (from the leaf's `initialise()`: grounding, IK, placement,
trajectory: everything that can fail before anything moves), then `run()`,
a generator, is advanced by one control period in every `backend.advance()`
(the leaf's `update()` only polls). `run()` returning is SUCCESS; raising
`Failure` is FAILURE with its message as the reason; `stop()` (the leaf was
halted) freezes the robot where it is. Nothing here blocks the tick.

Shared motions (generators to `yield from`): `follow_arm` (a ruckig
trajectory to a joint goal, tracked by position control, then settling),
`arm_to` (placo IK for a tool pose, then follow_arm, then a check that the
tool really is there), `arm_line` (a straight tool path as short IK-solved
segments, for approaching an object without sweeping it away) and
`gripper_to`.
"""
from __future__ import annotations

import math
import time as _time

import numpy as np

from recompile.compiler.backend import FAILURE, RUNNING, SUCCESS
from recompile.compiler.primitives import PRIMITIVES
from recompile.runtime.motion.ik import as_rotation, rotation_angle
from recompile.runtime.motion.trajectory import TrajectoryError, plan

REACH_POSITION_TOL = 0.01  # m: a reach that ends further away failed
REACH_ANGLE_TOL = math.radians(5)
SETTLE_TIME = 1.5  # s allowed after a trajectory for the controllers to catch up


class Failure(Exception):
    """A primitive cannot go on; str() is the reason the run summary prints."""


class SimActivity:
    """One primitive in progress in the simulation (compiler/backend.py's Activity)."""

    timeout = 40.0  # simulated seconds; a primitive still running then has failed

    def __init__(self, sim, request):
        self.sim = sim
        self.request = request
        self.status = RUNNING
        self.reason = ""
        self.elapsed = 0.0
        self._steps = None

    # Activity protocol
    def poll(self) -> str:
        return self.status

    def stop(self) -> None:
        if self.status == RUNNING:
            self.sim.hold_still()
            self.status, self.reason = FAILURE, "stopped"

    # what subclasses write
    def plan(self) -> None:
        """Ground the designators and plan; raise Failure when that is impossible."""

    def run(self):
        """A generator yielding once per control period until the primitive is done."""
        return
        yield

    # driven by the backend
    def begin(self) -> None:
        try:
            self.plan()
            self._steps = self.run()
        except Failure as exc:
            self.status, self.reason = FAILURE, str(exc)

    def tick(self, dt: float) -> None:
        if self.status != RUNNING or self._steps is None:
            return
        self.elapsed += dt
        if self.elapsed > self.timeout:
            self.sim.hold_still()
            self.status, self.reason = FAILURE, f"timed out after {self.timeout:g} s"
            return
        try:
            next(self._steps)
        except StopIteration:
            self.status = SUCCESS
        except Failure as exc:
            self.sim.hold_still()
            self.status, self.reason = FAILURE, str(exc)


# Declared primitive name -> variant -> its activity; variant "" is the default, the
# others the door-opening strategies (runtime/learning/doors.py) of open_door.
_SIMULATES: dict[str, dict[str, type[SimActivity]]] = {}


def simulates(name: str, variant: str = ""):
    """A class decorator: the activity performs the declared primitive `name`
    in the simulation (as `variant`: a door-opening strategy). Raises KeyError
    for a name compiler/primitives.py does not declare, ValueError for one it
    declares unavailable in the simulation or a variant registered twice."""
    declared = {p.name: p for p in PRIMITIVES}
    if name not in declared:
        raise KeyError(f"{name} is not a declared primitive (compiler/primitives.py)")
    if not declared[name].simulated:
        raise ValueError(f"{name} is declared unavailable in the simulation: "
                         f"{declared[name].unavailable_in_simulation}")

    def register(cls: type[SimActivity]) -> type[SimActivity]:
        variants = _SIMULATES.setdefault(name, {})
        if variant in variants:
            raise ValueError(f"{name} ({variant or 'default'}) is already simulated by {variants[variant].__name__}")
        variants[variant] = cls
        return cls

    return register


def implementations() -> dict[str, dict[str, type[SimActivity]]]:
    """Every registered activity: declared primitive name -> variant ("" the
    default) -> class. Imports the modules that register them."""
    # Here, not at the top: they import this package's names (SimActivity, simulates) to register.
    from . import base, door, door_learned, gripper, perceive, place, reach  # noqa: F401

    return {name: dict(variants) for name, variants in sorted(_SIMULATES.items())}


def _timed(sim, kind: str, fn, *args, **kw):
    t0 = _time.perf_counter()
    try:
        return fn(*args, **kw)
    finally:
        sim.stats.append((kind, _time.perf_counter() - t0))


def plan_arm(sim, q_goal):
    robot = sim.robot
    v, a, j = sim.spec.limit_arrays(sim.spec.arm_joints)
    try:
        return _timed(sim, "trajectory", plan, robot.arm_q(), q_goal, v * 0.8, a, j)
    except TrajectoryError as exc:
        raise Failure(f"no arm trajectory: {exc}") from None


def track(sim, traj):
    """Command the arm along `traj`, one control period per tick."""
    t = 0.0
    while t < traj.duration:
        t += sim.dt
        q, dq, _ = traj.at(t)
        sim.robot.set_arm_target(q, dq)
        yield


def follow_arm(sim, q_goal, traj=None):
    """Track a jerk-limited trajectory to `q_goal`, then wait until the arm is there."""
    traj = traj or plan_arm(sim, q_goal)
    yield from track(sim, traj)
    sim.robot.set_arm_target(traj.q1)
    waited = 0.0
    while float(np.max(np.abs(sim.robot.arm_q() - traj.q1))) > 0.004 and waited < SETTLE_TIME:
        waited += sim.dt
        yield


def solve_ik(sim, position, rotation):
    result = _timed(sim, "ik", sim.ik.solve, sim.robot.base_pose(), position, rotation, sim.robot.arm_q())
    if not result.converged:
        raise Failure(f"{result.reason}; target at {_fmt(position)}")
    return result.q


def tool_error(sim, position, rotation) -> tuple[float, float]:
    pos, quat = sim.robot.tool_pose()
    return float(np.linalg.norm(pos - np.asarray(position))), rotation_angle(as_rotation(quat), rotation)


def arm_to(sim, position, rotation, q=None, check=True):
    """IK for the tool pose, move there, and check the tool arrived within tolerance."""
    q = solve_ik(sim, position, rotation) if q is None else q
    yield from follow_arm(sim, q)
    if check:
        err, ang = tool_error(sim, position, rotation)
        if err > REACH_POSITION_TOL or ang > REACH_ANGLE_TOL:
            raise Failure(f"arm stopped {err * 100:.1f} cm and {math.degrees(ang):.1f} deg from the target "
                          f"{_fmt(position)} (blocked?)")


def line_waypoints(sim, start, goal, rotation, step=0.04, q_start=None):
    """IK solutions along the straight tool path start -> goal (all solved before moving),
    from the arm's configuration now (or `q_start`, the configuration at `start`)."""
    start, goal = np.asarray(start, dtype=float), np.asarray(goal, dtype=float)
    n = max(1, int(math.ceil(float(np.linalg.norm(goal - start)) / step)))
    qs, q_prev = [], sim.robot.arm_q() if q_start is None else np.asarray(q_start)
    for k in range(1, n + 1):
        point = start + (goal - start) * k / n
        result = _timed(sim, "ik", sim.ik.solve, sim.robot.base_pose(), point, rotation, q_prev)
        if not result.converged:
            raise Failure(f"{result.reason}; target at {_fmt(point)}")
        qs.append(np.array(result.q))
        q_prev = result.q
    return qs


def follow_waypoints(sim, qs):
    """Joint waypoints one after the other (each a rest-to-rest ruckig segment)."""
    for q in qs[:-1]:
        yield from track(sim, plan_arm(sim, q))
    yield from follow_arm(sim, qs[-1])


def arm_line(sim, goal, rotation, step=0.04, check=True):
    start, _ = sim.robot.tool_pose()
    qs = line_waypoints(sim, start, goal, rotation, step)
    yield from follow_waypoints(sim, qs)
    if check:
        err, ang = tool_error(sim, goal, rotation)
        if err > REACH_POSITION_TOL or ang > REACH_ANGLE_TOL:
            raise Failure(f"arm stopped {err * 100:.1f} cm and {math.degrees(ang):.1f} deg from {_fmt(goal)}")


def gripper_to(sim, width, timeout=2.0):
    """Command an opening and wait until the fingers stop moving (reached or blocked)."""
    sim.robot.set_gripper_target(width)
    waited, last = 0.0, sim.robot.gripper_width()
    still = 0.0
    while waited < timeout:
        yield
        waited += sim.dt
        now = sim.robot.gripper_width()
        still = still + sim.dt if abs(now - last) < 2e-5 else 0.0
        last = now
        if abs(now - width) < 0.002 or still > 0.3:  # squeezed fingers stick a moment before they move
            return


def _fmt(v) -> str:
    return "(" + ", ".join(f"{float(c):.2f}" for c in v) + ")"


__all__ = ["Failure", "SimActivity", "simulates", "implementations", "RUNNING", "SUCCESS", "FAILURE", "follow_arm",
           "arm_to", "arm_line", "gripper_to", "solve_ik", "tool_error", "line_waypoints", "follow_waypoints"]

"""Following a handle's arc with the arm: planned densely, tracked as one motion.

A door held at its handle by a rigid grip leaves the arm one path: the
circle about the hinge. Joint-space motion between IK solutions a few
degrees apart leaves that circle (the chord in joint space is no chord in
space; where a joint reaches its limit the arm reconfigures and the tool
swings millimetres off it), and the hinge resists every millimetre across
the arc with the grip's full force. So `plan_arc` solves IK every degree
and keeps halving a step until the tool, at the middle of the joint-space
segment, is within `ARC_TOLERANCE` of the circle; `follow_arc` tracks the
whole path as one motion (no stop at each solution), at most `ARC_SPEED`
along the arc and half each joint's velocity limit, with a smooth start and
end. Both are deterministic: the same arc and start give the same motion.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from recompile.runtime.motion.ik import tool_rotation

from ..world import DOOR_OPEN_LIMIT
from . import Failure

ARC_STEP = math.radians(1.0)  # the first IK solutions along the arc
ARC_TOLERANCE = 0.0005  # m: the planned tool path stays this close to the circle
ARC_SPEED = 0.2  # rad/s along the arc (a handle 35 cm out moves 7 cm/s)
RAMP = 0.5  # s: speeding up at the start, slowing down at the end
MAX_HALVINGS = 5


def rotate(v: np.ndarray, axis: np.ndarray, angle: float) -> np.ndarray:
    """v turned by `angle` about the unit `axis` (Rodrigues)."""
    c, s = math.cos(angle), math.sin(angle)
    return v * c + np.cross(axis, v) * s + axis * float(axis @ v) * (1 - c)


@dataclass(frozen=True)
class Arc:
    """A handle's circle: `centre` on the hinge axis in the handle's plane, the
    unit `axis` (opening positive about it), the closed handle `h0` and the
    panel's outward normal `n0` there."""

    centre: np.ndarray
    axis: np.ndarray
    h0: np.ndarray
    n0: np.ndarray

    def point(self, a: float) -> np.ndarray:
        return self.centre + rotate(self.h0 - self.centre, self.axis, a)

    def normal(self, a: float) -> np.ndarray:
        return rotate(self.n0, self.axis, a)

    def off(self, point) -> float:
        """How far `point` is from the circle (m)."""
        d = np.asarray(point) - self.centre
        height = float(d @ self.axis)
        radius = float(np.linalg.norm(self.h0 - self.centre))
        return math.hypot(float(np.linalg.norm(d - height * self.axis)) - radius, height)


@dataclass(frozen=True)
class ArcPath:
    """Arm configurations `qs` at the arc angles `angles` (rad, from the start to the goal)."""

    angles: tuple[float, ...]
    qs: tuple[np.ndarray, ...]


class ArcUnreachable(Failure):
    """No IK solution on the arc beyond `reached` (rad); `reason` the IK's."""

    def __init__(self, reached: float, reason: str):
        super().__init__(reason)
        self.reached, self.reason = reached, reason


def plan_arc(sim, arc: Arc, start: float, goal: float, q_start) -> ArcPath:
    """IK along `arc` from angle `start` (where the arm is at `q_start`) to `goal`,
    dense enough that the joint-space path between solutions stays within
    ARC_TOLERANCE of the circle. Raises ArcUnreachable (a Failure)."""
    base = sim.robot.base_pose()
    ik = sim.ik

    def solve(a, q_prev):
        r = ik.solve(base, arc.point(a), tool_rotation(-arc.normal(a)), q_prev)
        if not r.converged:
            raise ArcUnreachable(a, r.reason)
        return np.array(r.q)

    def midpoint_off(q0, q1) -> float:
        return arc.off(ik.tool_pose(base, (q0 + q1) / 2)[:3, 3])

    n = max(1, int(math.ceil(abs(goal - start) / ARC_STEP)))
    angles, qs = [start], [np.asarray(q_start, dtype=float)]
    for k in range(1, n + 1):
        a = start + (goal - start) * k / n
        q = solve(a, qs[-1])
        pending = [(angles[-1], qs[-1], a, q, 0)]
        while pending:  # depth first, so the solutions stay in order
            a0, q0, a1, q1, depth = pending.pop()
            if depth < MAX_HALVINGS and midpoint_off(q0, q1) > ARC_TOLERANCE:
                am = (a0 + a1) / 2
                qm = solve(am, q0)
                pending += [(am, qm, a1, q1, depth + 1), (a0, q0, am, qm, depth + 1)]
                continue
            angles.append(a1)
            qs.append(q1)
    return ArcPath(tuple(angles), tuple(qs))


def arc_timing(sim, path: ArcPath) -> np.ndarray:
    """The time at which the motion passes each configuration (s, from 0): each
    segment as long as its angle at ARC_SPEED or its largest joint step at half
    that joint's velocity limit needs, before the smooth start and end."""
    v, _, _ = sim.spec.limit_arrays(sim.spec.arm_joints)
    qs, angles = np.array(path.qs), np.array(path.angles)
    steps = np.maximum(np.abs(np.diff(angles)) / ARC_SPEED, np.max(np.abs(np.diff(qs, axis=0)) / (0.5 * v), axis=1))
    return np.concatenate([[0.0], np.cumsum(steps)])


def follow_arc(sim, path: ArcPath):
    """Track `path` as one motion: the path parameter runs at the planned speed
    after a RAMP-long smooth start and before as long a smooth end (a linear
    ramp of speed, so the path is passed in its planned time plus RAMP)."""
    times = arc_timing(sim, path)
    qs = np.array(path.qs)
    total = float(times[-1])
    t = 0.0
    while t < total + RAMP:
        t += sim.dt
        s, rate = _ramped(min(t, total + RAMP), total)
        k = min(int(np.searchsorted(times, s, side="right")) - 1, len(qs) - 2)
        span = max(times[k + 1] - times[k], 1e-9)
        f = min(max((s - times[k]) / span, 0.0), 1.0)
        q = qs[k] + (qs[k + 1] - qs[k]) * f
        sim.robot.set_arm_target(q, (qs[k + 1] - qs[k]) / span * rate)
        yield
    sim.robot.set_arm_target(qs[-1])


def _ramped(t: float, total: float) -> tuple[float, float]:
    """(path time, its rate) at clock time t: the rate rises linearly from 0 to 1
    over RAMP, stays 1, and falls to 0 over the last RAMP (total + RAMP long)."""
    end = total + RAMP
    if total <= RAMP:  # too short to cruise: a symmetric rise and fall
        half = end / 2
        peak = total / half if half > 0 else 0.0
        if t <= half:
            return 0.5 * peak * t * t / half, peak * t / half
        u = end - t
        return total - 0.5 * peak * u * u / half, peak * u / half
    if t <= RAMP:
        return 0.5 * t * t / RAMP, t / RAMP
    if t >= total:
        u = end - t
        return total - 0.5 * u * u / RAMP, u / RAMP
    return t - 0.5 * RAMP, 1.0


def what_resists(sim, grip, arc: Arc) -> str:
    """Why a grip holding a handle that is on its arc pulls hard (read from the
    simulation, to explain a failure, never to control): what the robot touches
    besides the handle, a joint of the door or of the arm at its limit, or the
    tool pulling across the arc (the hinge holds the handle to its circle)."""
    p, cid, robot, world = sim.p, sim.client, sim.robot, sim.world
    causes = []
    names = {(b.body_id, b.link): b.name for b in world.bodies.values()}

    def name(body: int, link: int) -> str:
        if body == sim.floor:
            return "the floor"
        return names.get((body, link), names.get((body, -1), f"body {body}"))

    fingers = set(robot.finger_links)
    touched = {}
    for c in p.getContactPoints(robot.body_id, physicsClientId=cid):
        if c[8] > 0.001 or c[2] == robot.body_id:
            continue
        if c[3] in fingers and (c[2], c[4]) == (grip.handle.body, grip.handle.link):
            continue  # the fingers on the handle: the grasp itself
        touched.setdefault((robot.link_name(c[3]), name(c[2], c[4])), c[5])
    for (link, other), at in sorted(touched.items()):
        causes.append(f"the {link} touches {other} at ({', '.join(f'{v:.2f}' for v in at)})")
    door = names.get((grip.handle.body, grip.handle.link), grip.handle.name)
    blocked = {}
    for c in p.getContactPoints(grip.handle.body, linkIndexA=grip.handle.link, physicsClientId=cid):
        if c[8] <= 0.001 and c[2] != robot.body_id and (c[2], c[4]) != (grip.handle.body, grip.handle.link):
            blocked.setdefault(name(c[2], c[4]), c[5])
    for other, at in sorted(blocked.items()):
        causes.append(f"{door} touches {other} at ({', '.join(f'{v:.2f}' for v in at)})")
    angle = p.getJointState(grip.handle.body, grip.handle.link, physicsClientId=cid)[0]
    if angle >= DOOR_OPEN_LIMIT - math.radians(1):
        causes.append(f"the door's joint is at its limit ({math.degrees(angle):.0f} deg)")
    for joint, q in zip(sim.spec.arm_joints, robot.arm_q()):
        lim = sim.spec.limits[joint]
        if q <= lim.lower + 0.02 or q >= lim.upper - 0.02:
            causes.append(f"{joint} is at its {'lower' if q <= lim.lower + 0.02 else 'upper'} limit ({q:.2f} rad)")
    tool, _ = robot.tool_pose()
    off = arc.off(tool)
    if off > 0.002:
        causes.append(f"the tool is {off * 1000:.0f} mm off the arc, pulling the handle across it (the hinge resists)")
    return "; ".join(causes) or "nothing the robot touches or reaches (the hinge is stiffer than modelled?)"

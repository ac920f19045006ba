"""Base placement with casadi/IPOPT: where the base must stand so the arm reaches a target.

`base_pose_for(target_xyz, spec, obstacles, start, side)` solves, for the
base pose (x, y, yaw):

    minimise    |(x, y) - start_xy|^2 + w (1 - cos(yaw - start_yaw))   (least travel)
    subject to  r_min + m <= |target_xy - shoulder_xy(x, y, yaw)| <= r_max - m
                (target - shoulder) . facing(yaw, side) >= cos(cone) |target - shoulder|
                clearance(footprint circle, box_i) >= radius + m       for every furniture box

with the reach annulus measured in the horizontal plane from the arm's
shoulder (RobotSpec.reach_min, reach_max), the outer radius shrunk by the
height difference (the arm reaches a sphere, so a target below or above the
shoulder leaves less horizontal reach), and the height within reach_z. `side`
says where the target should be relative to the robot: "front" (ahead, the
arm's natural direction), "left" or "right" (beside it, as CPL's
`(a location (to reach) (side :right))` asks).

Box clearance uses a smooth distance from the circle's centre to the box
(softened max(·, 0) in the box's own frame), so IPOPT sees differentiable
constraints; every solution is then re-checked with the exact distance. The
problem is not convex (a box can block the direct way), so it is solved from
several fixed initial guesses around the target (and from the start) and the
feasible solution with the least travel wins, which makes the answer
deterministic. Failures say why: the height is out of the arm's range, or
every candidate pose collides or falls outside the reach.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import casadi as ca
import numpy as np

from runtime.robots import RobotSpec

SIDES = {"front": 0.0, "left": math.pi / 2, "right": -math.pi / 2}
FACING_CONE = math.radians(20.0)     # the target within +-20 deg of the facing direction
GUESSES = 8                          # initial guesses on a ring around the target
_SOFT = 1e-6                         # smoothing of max(., 0) and |.|: ~0.5 mm


@dataclass(frozen=True)
class PlacementResult:
    ok: bool
    x: float
    y: float
    yaw: float
    reason: str = ""

    @property
    def pose(self) -> tuple[float, float, float]:
        return (self.x, self.y, self.yaw)


def box_distance(px: float, py: float, box: Sequence[float]) -> float:
    """Exact distance from point (px, py) to a 2D box (cx, cy, half_w, half_d, yaw); negative inside."""
    cx, cy, hw, hd, yaw = box
    c, s = math.cos(yaw), math.sin(yaw)
    u = c * (px - cx) + s * (py - cy)
    v = -s * (px - cx) + c * (py - cy)
    qx, qy = abs(u) - hw, abs(v) - hd
    outside = math.hypot(max(qx, 0.0), max(qy, 0.0))
    return outside + min(max(qx, qy), 0.0)


def horizontal_reach(spec: RobotSpec, target_z: float) -> tuple[float, float]:
    """(min, max) horizontal distance from the shoulder at which a target at height z is reachable."""
    dz = target_z - spec.shoulder_offset[2]
    return spec.reach_min, math.sqrt(max(spec.reach_max ** 2 - dz * dz, 0.0))


def _smax0(a):
    return 0.5 * (a + ca.sqrt(a * a + _SOFT))


def _sabs(a):
    return ca.sqrt(a * a + _SOFT)


def check_pose(pose, target_xyz, spec: RobotSpec, obstacles=(), side: str = "front", margin: float = 0.05) -> str:
    """Why `pose` does not satisfy the placement constraints exactly ('' if it does)."""
    x, y, yaw = pose
    tx, ty, tz = target_xyz
    ox = spec.shoulder_offset[0]
    sx, sy = x + ox * math.cos(yaw), y + ox * math.sin(yaw)
    d = math.hypot(tx - sx, ty - sy)
    r_min, r_max = horizontal_reach(spec, tz)
    tol = 1e-3
    if d < r_min + margin - tol or d > r_max - margin + tol:
        return f"target {d:.2f} m from the shoulder, outside [{r_min + margin:.2f}, {r_max - margin:.2f}] m"
    heading = yaw + SIDES[side]
    if (tx - sx) * math.cos(heading) + (ty - sy) * math.sin(heading) < math.cos(FACING_CONE) * d - tol:
        return f"target not within {math.degrees(FACING_CONE):.0f} deg of the robot's {side}"
    for i, box in enumerate(obstacles):
        clear = box_distance(x, y, box) - spec.footprint_radius
        if clear < margin - tol:
            return f"footprint {clear:.2f} m from obstacle {i}, needs {margin:.2f} m"
    return ""


def base_pose_for(target_xyz, spec: RobotSpec, obstacles: Sequence[Sequence[float]] = (),
                  start=(0.0, 0.0, 0.0), side: str = "front", margin: float = 0.05) -> PlacementResult:
    """The base pose nearest to `start` from which the arm reaches `target_xyz`
    (see the module docstring). obstacles: 2D boxes (cx, cy, half_w, half_d, yaw)."""
    if side not in SIDES:
        raise ValueError(f"side must be one of {sorted(SIDES)}, got {side!r}")
    tx, ty, tz = (float(c) for c in target_xyz)
    where = f"no base pose reaches ({tx:.2f}, {ty:.2f}, {tz:.2f})"
    z_lo, z_hi = spec.reach_z
    r_min, r_max = horizontal_reach(spec, tz)
    if not z_lo <= tz <= z_hi or r_max - margin <= max(r_min + margin, 0.0):
        return PlacementResult(False, *start, reason=f"{where}: height {tz:.2f} m is outside the arm's "
                                                     f"range [{z_lo:.2f}, {z_hi:.2f}] m")
    obstacles = [tuple(float(c) for c in box) for box in obstacles]
    x0, y0, yaw0 = (float(c) for c in start)

    opti = ca.Opti()
    x, y, yaw = opti.variable(), opti.variable(), opti.variable()
    ox = spec.shoulder_offset[0]
    sx, sy = x + ox * ca.cos(yaw), y + ox * ca.sin(yaw)
    dx, dy = tx - sx, ty - sy
    dist2 = dx * dx + dy * dy
    heading = yaw + SIDES[side]
    opti.minimize((x - x0) ** 2 + (y - y0) ** 2 + 0.2 * (1 - ca.cos(yaw - yaw0)))
    opti.subject_to(dist2 >= (r_min + margin) ** 2)
    opti.subject_to(dist2 <= (r_max - margin) ** 2)
    # facing: the projection on the heading is at least cos(cone) of the distance
    along = dx * ca.cos(heading) + dy * ca.sin(heading)
    opti.subject_to(along >= 0)
    opti.subject_to(along * along >= math.cos(FACING_CONE) ** 2 * dist2)
    for cx, cy, hw, hd, byaw in obstacles:
        c, s = math.cos(byaw), math.sin(byaw)
        u = c * (x - cx) + s * (y - cy)
        v = -s * (x - cx) + c * (y - cy)
        qx, qy = _smax0(_sabs(u) - hw), _smax0(_sabs(v) - hd)
        opti.subject_to(qx * qx + qy * qy >= (spec.footprint_radius + margin) ** 2)
    opti.solver("ipopt", {"print_time": 0, "ipopt.print_level": 0, "ipopt.sb": "yes",
                          "ipopt.max_iter": 200, "ipopt.tol": 1e-8})

    # Initial guesses: on the ring at the middle of the annulus, facing the
    # target, starting with the direction of the start pose.
    ring = 0.5 * (r_min + r_max)
    first = math.atan2(y0 - ty, x0 - tx)
    guesses = []
    for k in range(GUESSES):
        ang = first + 2 * math.pi * k / GUESSES
        face = math.atan2(-math.sin(ang), -math.cos(ang)) - SIDES[side]
        face = yaw0 + math.remainder(face - yaw0, 2 * math.pi)
        gx = tx + ring * math.cos(ang) - ox * math.cos(face)
        gy = ty + ring * math.sin(ang) - ox * math.sin(face)
        guesses.append((gx, gy, face))

    best: tuple[float, tuple[float, float, float]] | None = None
    last_problem = ""
    for guess in guesses:
        opti.set_initial(x, guess[0])
        opti.set_initial(y, guess[1])
        opti.set_initial(yaw, guess[2])
        try:
            sol = opti.solve()
            pose = (float(sol.value(x)), float(sol.value(y)), float(sol.value(yaw)))
        except RuntimeError:          # IPOPT reports infeasibility by raising
            pose = tuple(float(v) for v in (opti.debug.value(x), opti.debug.value(y), opti.debug.value(yaw)))
        problem = check_pose(pose, (tx, ty, tz), spec, obstacles, side, margin)
        if problem:
            last_problem = problem
            continue
        cost = (pose[0] - x0) ** 2 + (pose[1] - y0) ** 2 + 0.2 * (1 - math.cos(pose[2] - yaw0))
        if best is None or cost < best[0] - 1e-9:
            best = (cost, pose)
    if best is None:
        return PlacementResult(False, x0, y0, yaw0,
                               reason=f"{where}: every pose within the arm's reach collides with "
                                      f"furniture or misses the target ({last_problem})")
    bx, by, byaw = best[1]
    # Report the yaw nearest to the start's, so the base turns the short way.
    return PlacementResult(True, bx, by, yaw0 + math.remainder(byaw - yaw0, 2 * math.pi))

"""Base placement with casadi/IPOPT: where the base must stand so the arm reaches a target.

`base_pose_for(target_xyz, spec, obstacles, start, side)` solves, for the
base pose (x, y, yaw):

    minimise    |(x, y) - start_xy|^2 + w (1 - cos(yaw - start_yaw))   (least travel)
    subject to  r_min + m <= |target_xy - shoulder_xy(x, y, yaw)| <= r_max - m
                (target - shoulder) . facing(yaw, side) >= cos(cone) |target - shoulder|
                clearance(footprint circle_k, box_i) >= r_k + m        for every furniture box
                                                                       and footprint circle

with the reach annulus measured in the horizontal plane from the arm's
shoulder (RobotSpec.reach_min, reach_max), the outer radius shrunk by the
height difference (the arm reaches a sphere, so a target below or above the
shoulder leaves less horizontal reach), and the height within reach_z. `side`
says where the target should be relative to the robot: "front" (ahead, the
arm's natural direction), "left" or "right" (beside it, as CPL's
`(a location (to reach) (side :right))` asks).

The footprint is the robot's covering circles (RobotSpec.footprint_circles:
one for a round base, a grid of small ones for a square base, turning with
the yaw), so a square base may stand with its flat front close to furniture.
Box clearance uses a smooth distance from each circle's centre to the box
(softened max(·, 0) in the box's own frame), so IPOPT sees differentiable
constraints; every solution is then re-checked with the exact distance. The
problem is not convex (a box can block the direct way), so it is solved from
a few initial guesses and the feasible solution with the least travel wins:
the cheapest exactly valid pose of a grid on rings around the target (72
directions x 4 radii x 5 turns within the facing cone, checked in one numpy
pass), the cheapest in another direction (a box may split the feasible set),
and the guess on the side of the start (a thin feasible sliver between the
reach's edge and a box can slip through the grid); when the grid has no
valid pose, eight ring guesses. Boxes too far to touch the footprint
anywhere within reach are dropped first. Everything is in a fixed order, so
the answer is deterministic. Failures say why: the height is out of the
arm's range, or every pose within reach collides with the named boxes.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import casadi as ca
import numpy as np

from recompile.runtime.robots import RobotSpec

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


def footprint_clearance(pose, spec: RobotSpec, box: Sequence[float]) -> float:
    """The least distance between the footprint at `pose` (x, y, yaw) and a box (negative: overlap)."""
    x, y, yaw = pose
    c, s = math.cos(yaw), math.sin(yaw)
    return min(box_distance(x + c * fx - s * fy, y + s * fx + c * fy, box) - r
               for fx, fy, r in spec.footprint_circles())


def _smax0(a):
    return 0.5 * (a + ca.sqrt(a * a + _SOFT))


def _sabs(a):
    return ca.sqrt(a * a + _SOFT)


def check_pose(pose, target_xyz, spec: RobotSpec, obstacles=(), side: str = "front", margin: float = 0.05,
               names: Sequence[str] | None = None) -> str:
    """Why `pose` does not satisfy the placement constraints exactly ('' if it does).
    `names` label the obstacles in the message (default: "obstacle <index>")."""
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
        clear = footprint_clearance(pose, spec, box)
        if clear < margin - tol:
            name = names[i] if names is not None else f"obstacle {i}"
            return f"footprint {clear:.2f} m from {name}, needs {margin:.2f} m"
    return ""


def _ring_poses(tx, ty, spec, side, yaw0, r_lo, r_hi, n_angles=72, first=0.0, turns=(0.0,)):
    """Base poses whose shoulder lies on rings around the target, facing it
    (turned by each of `turns`, radians within the facing cone)."""
    ox = spec.shoulder_offset[0]
    radii = [r_lo] if r_hi <= r_lo else list(np.linspace(r_lo, r_hi, 4))
    poses = []
    for k in range(n_angles):
        ang = first + 2 * math.pi * k / n_angles
        for turn in turns:
            face = math.atan2(-math.sin(ang), -math.cos(ang)) - SIDES[side] + turn
            face = yaw0 + math.remainder(face - yaw0, 2 * math.pi)
            for r in radii:
                poses.append((tx + r * math.cos(ang) - ox * math.cos(face),
                              ty + r * math.sin(ang) - ox * math.sin(face), face))
    return poses


def _valid_mask(poses: np.ndarray, target, spec, obstacles, side, margin) -> np.ndarray:
    """check_pose(...) == '' for many poses at once (rows x, y, yaw)."""
    tx, ty, tz = target
    x, y, yaw = poses[:, 0], poses[:, 1], poses[:, 2]
    ox = spec.shoulder_offset[0]
    dx, dy = tx - (x + ox * np.cos(yaw)), ty - (y + ox * np.sin(yaw))
    d = np.hypot(dx, dy)
    r_min, r_max = horizontal_reach(spec, tz)
    heading = yaw + SIDES[side]
    ok = (d >= r_min + margin) & (d <= r_max - margin)
    ok &= dx * np.cos(heading) + dy * np.sin(heading) >= math.cos(FACING_CONE) * d
    cos, sin = np.cos(yaw), np.sin(yaw)
    for fx, fy, r in spec.footprint_circles():
        px, py = x + cos * fx - sin * fy, y + sin * fx + cos * fy
        for cx, cy, hw, hd, byaw in obstacles:
            c, s = math.cos(byaw), math.sin(byaw)
            u = np.abs(c * (px - cx) + s * (py - cy)) - hw
            v = np.abs(-s * (px - cx) + c * (py - cy)) - hd
            dist = np.hypot(np.maximum(u, 0), np.maximum(v, 0)) + np.minimum(np.maximum(u, v), 0)
            ok &= dist >= r + margin
    return ok


def _problem(tx, ty, spec, obstacles, side, margin, r_min, r_max, start):
    """The casadi Opti problem of the module docstring, and its variables (x, y, yaw)."""
    x0, y0, yaw0 = start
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
    for fx, fy, r in spec.footprint_circles():
        px, py = x + ca.cos(yaw) * fx - ca.sin(yaw) * fy, y + ca.sin(yaw) * fx + ca.cos(yaw) * fy
        for cx, cy, hw, hd, byaw in obstacles:
            c, s = math.cos(byaw), math.sin(byaw)
            u = c * (px - cx) + s * (py - cy)
            v = -s * (px - cx) + c * (py - cy)
            qx, qy = _smax0(_sabs(u) - hw), _smax0(_sabs(v) - hd)
            opti.subject_to(qx * qx + qy * qy >= (r + margin) ** 2)
    opti.solver("ipopt", {"print_time": 0, "ipopt.print_level": 0, "ipopt.sb": "yes",
                          "ipopt.max_iter": 200, "ipopt.tol": 1e-8})
    return opti, (x, y, yaw)


def base_pose_for(target_xyz, spec: RobotSpec, obstacles: Sequence[Sequence[float]] = (),
                  start=(0.0, 0.0, 0.0), side: str = "front", margin: float = 0.05,
                  names: Sequence[str] | None = None) -> PlacementResult:
    """The base pose nearest to `start` from which the arm reaches `target_xyz`
    (see the module docstring). obstacles: 2D boxes (cx, cy, half_w, half_d, yaw);
    `names`, if given, name them in failure reasons (default "obstacle <index>")."""
    if side not in SIDES:
        raise ValueError(f"side must be one of {sorted(SIDES)}, got {side!r}")
    tx, ty, tz = (float(c) for c in target_xyz)
    where = f"no base pose reaches ({tx:.2f}, {ty:.2f}, {tz:.2f})"
    z_lo, z_hi = spec.reach_z
    r_min, r_max = horizontal_reach(spec, tz)
    if not z_lo <= tz <= z_hi or r_max - margin <= max(r_min + margin, 0.0):
        return PlacementResult(False, *start, reason=f"{where}: height {tz:.2f} m is outside the arm's "
                                                     f"range [{z_lo:.2f}, {z_hi:.2f}] m")
    ox = spec.shoulder_offset[0]
    # Only boxes the footprint could touch anywhere within reach matter.
    reach = r_max + abs(ox) + spec.footprint_radius + margin
    obstacles = [tuple(float(c) for c in box) for box in obstacles]
    labels = list(names) if names is not None else [f"obstacle {i}" for i in range(len(obstacles))]
    keep = [i for i, box in enumerate(obstacles) if box_distance(tx, ty, box) < reach]
    relevant, labels = [obstacles[i] for i in keep], [labels[i] for i in keep]
    x0, y0, yaw0 = (float(c) for c in start)

    def cost(pose) -> float:
        return (pose[0] - x0) ** 2 + (pose[1] - y0) ** 2 + 0.2 * (1 - math.cos(pose[2] - yaw0))

    def valid(pose) -> str:
        return check_pose(pose, (tx, ty, tz), spec, relevant, side, margin, labels)

    # Seeds: exactly valid poses from a ring grid around the target (facing
    # it), the cheapest first, plus the cheapest in another direction (a box
    # may split the feasible set). Without any, the ring guesses below.
    cone = FACING_CONE - math.radians(2)
    candidates = _ring_poses(tx, ty, spec, side, yaw0, r_min + margin + 0.01, r_max - margin - 0.01,
                             turns=(0.0, -cone, cone, -cone / 2, cone / 2))
    poses = np.array(candidates)
    ok = _valid_mask(poses, (tx, ty, tz), spec, relevant, side, margin + 1e-3)
    feasible = sorted((cost(c), k, c) for k, c in enumerate(candidates) if ok[k] and not valid(c))
    seeds: list[tuple[float, float, float]] = []
    if feasible:
        seeds.append(feasible[0][2])
        first_dir = math.atan2(seeds[0][1] - ty, seeds[0][0] - tx)
        for _, _, c in feasible:
            if abs(math.remainder(math.atan2(c[1] - ty, c[0] - tx) - first_dir, 2 * math.pi)) > math.pi / 3:
                seeds.append(c)
                break
    # The ring guesses, starting with the one towards the start: that one
    # always (a feasible sliver there, between the reach's edge and a box,
    # may be too thin for the grid), all of them when the grid found nothing.
    ring = 0.5 * (r_min + r_max)
    guesses = _ring_poses(tx, ty, spec, side, yaw0, ring, ring, GUESSES, first=math.atan2(y0 - ty, x0 - tx))
    seeds = [guesses[0]] + seeds if feasible else guesses

    opti, var = _problem(tx, ty, spec, relevant, side, margin, r_min, r_max, (x0, y0, yaw0))
    best: tuple[float, tuple[float, float, float]] | None = None
    last_problem = ""
    for seed in seeds:
        for v, g in zip(var, seed):
            opti.set_initial(v, g)
        try:
            sol = opti.solve()
            pose = tuple(float(sol.value(v)) for v in var)
        except RuntimeError:          # IPOPT reports infeasibility by raising
            pose = tuple(float(opti.debug.value(v)) for v in var)
        problem = valid(pose)
        if problem:
            last_problem = problem
            # IPOPT may stop short of feasibility; a valid seed still stands
            if not valid(seed):
                pose = seed
            else:
                continue
        if best is None or cost(pose) < best[0] - 1e-9:
            best = (cost(pose), pose)
    if best is None:
        # Which boxes take away poses that would otherwise reach the target.
        in_reach = _valid_mask(poses, (tx, ty, tz), spec, [], side, margin)
        blockers = [label for box, label in zip(relevant, labels)
                    if not np.all(_valid_mask(poses[in_reach], (tx, ty, tz), spec, [box], side, margin))]
        why = (f"every base pose within the arm's reach collides with {', '.join(blockers)}" if blockers
               else f"no pose satisfies the reach and facing constraints ({last_problem})")
        return PlacementResult(False, x0, y0, yaw0, reason=f"{where}: {why}")
    bx, by, byaw = best[1]
    # Report the yaw nearest to the start's, so the base turns the short way.
    return PlacementResult(True, bx, by, yaw0 + math.remainder(byaw - yaw0, 2 * math.pi))

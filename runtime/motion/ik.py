"""Arm inverse kinematics with placo: joint angles that put the tool frame at a pose.

`ArmIK(urdf_path).solve(base_pose, target_pos, target_rot, q_start)` holds the
base where it stands (placing the base is placement.py's job), then iterates
placo's `KinematicsSolver` (a QP per step: a frame task on `tool_frame` for
position and orientation, the joint limits as inequalities, each joint's
step bounded by its velocity limit over 0.2 s, a small regularisation so the
redundant 7th joint stays near the start) from `q_start`; each step aims at
most 15 cm / 0.5 rad towards the target, so far targets are approached
rather than overshot. Converged means within 1 mm and 1 degree. If the first start
does not converge, a few fixed alternative starts are tried (the ready pose,
the elbow on the other side), in a fixed order, so the result is
deterministic. An unreachable target returns converged=False with the
remaining error, never an exception, and with how near the tool gets to the
target position regardless of orientation (`closest_position_m`), so the
reason can tell "out of reach" from "not in this orientation".

Orientations: a quaternion (x, y, z, w) as PyBullet writes them, or a 3x3
rotation matrix. `tool_rotation(approach, closing_axis)` builds the matrix
for a grasp (tool z = approach, tool y = the fingers' closing axis).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import placo

from recompile.runtime.robots import URDF_PATH, RobotSpec

POSITION_TOL = 1e-3             # m
ORIENTATION_TOL = math.radians(1.0)
MAX_STEP_M, MAX_STEP_RAD = 0.15, 0.5     # per iteration, towards the target
STALL_WINDOW = 5


@dataclass(frozen=True)
class IKResult:
    q: tuple[float, ...]             # arm joints, in RobotSpec.arm_joints order
    position_error_m: float
    orientation_error_rad: float
    converged: bool
    iterations: int
    # when not converged: how near the tool gets to the target position at
    # all, with any orientation (tells "too far" from "wrong orientation")
    closest_position_m: float | None = None

    @property
    def reason(self) -> str:
        """One line for a failure message (empty when converged)."""
        if self.converged:
            return ""
        text = (f"arm IK did not converge: the tool stays {self.position_error_m * 100:.1f} cm and "
                f"{math.degrees(self.orientation_error_rad):.1f} deg from the target")
        # Which of the two the arm can reach tells a target too far from one held wrongly.
        if self.closest_position_m is not None:
            if self.closest_position_m > POSITION_TOL:
                text += (f"; the target is out of reach: the arm gets no nearer than "
                         f"{self.closest_position_m * 100:.1f} cm to it in any orientation")
            else:
                text += "; the arm reaches the target's position in another orientation, not in this one"
        return text


def as_rotation(rot) -> np.ndarray:
    """A 3x3 rotation matrix from a quaternion (x, y, z, w) or a matrix."""
    r = np.asarray(rot, dtype=float)
    if r.shape == (3, 3):
        return r
    if r.shape != (4,):
        raise ValueError(f"orientation must be a quaternion (x, y, z, w) or a 3x3 matrix, got shape {r.shape}")
    x, y, z, w = r / np.linalg.norm(r)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def as_quaternion(rot) -> tuple[float, float, float, float]:
    """(x, y, z, w) from a 3x3 rotation matrix (w >= 0)."""
    m = as_rotation(rot)
    # Shepperd's method: divide by the largest of the four candidates, which
    # keeps the result accurate for every rotation.
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    k = int(np.argmax([tr, m[0, 0], m[1, 1], m[2, 2]]))
    if k == 0:
        s = 2 * math.sqrt(1 + tr)
        q = np.array([(m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, s / 4])
    elif k == 1:
        s = 2 * math.sqrt(1 + m[0, 0] - m[1, 1] - m[2, 2])
        q = np.array([s / 4, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s, (m[2, 1] - m[1, 2]) / s])
    elif k == 2:
        s = 2 * math.sqrt(1 - m[0, 0] + m[1, 1] - m[2, 2])
        q = np.array([(m[0, 1] + m[1, 0]) / s, s / 4, (m[1, 2] + m[2, 1]) / s, (m[0, 2] - m[2, 0]) / s])
    else:
        s = 2 * math.sqrt(1 - m[0, 0] - m[1, 1] + m[2, 2])
        q = np.array([(m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, s / 4, (m[1, 0] - m[0, 1]) / s])
    if q[3] < 0:
        q = -q
    q /= np.linalg.norm(q)
    return tuple(float(c) for c in q)


def rotation_angle(r_a, r_b) -> float:
    """The angle (rad) of the rotation taking orientation a to orientation b."""
    r = as_rotation(r_a).T @ as_rotation(r_b)
    return float(math.acos(max(-1.0, min(1.0, (np.trace(r) - 1) / 2))))


def tool_rotation(approach, closing_axis=None) -> np.ndarray:
    """The tool orientation for a grasp: tool z along `approach`, tool y (the
    direction the fingers close along) along `closing_axis` made orthogonal to
    the approach. The default closing axis is horizontal (for a horizontal
    approach: fingers close left-right; for a top-down one: along world y)."""
    z = np.asarray(approach, dtype=float)
    z = z / np.linalg.norm(z)
    if closing_axis is None:
        closing_axis = np.cross((0.0, 0.0, 1.0), z)
        if np.linalg.norm(closing_axis) < 1e-6:
            closing_axis = (0.0, 1.0, 0.0)
    y = np.asarray(closing_axis, dtype=float)
    y = y - z * float(y @ z)
    if np.linalg.norm(y) < 1e-9:
        raise ValueError("closing axis is parallel to the approach direction")
    y /= np.linalg.norm(y)
    return np.column_stack([np.cross(y, z), y, z])


class ArmIK:
    """placo IK for the arm of one robot (one instance per robot; not thread-safe)."""

    def __init__(self, urdf_path: str | Path = URDF_PATH, spec: RobotSpec | None = None,
                 max_iterations: int = 60):
        self.spec = spec or RobotSpec.from_urdf(urdf_path)
        self.max_iterations = max_iterations
        self.robot = placo.RobotWrapper(str(self.spec.urdf_path), placo.Flags.ignore_collisions)
        self.solver = placo.KinematicsSolver(self.robot)
        # The floating base placo adds is pinned at the world origin, and the
        # planar base and the fingers are not the arm's to move.
        self.solver.mask_fbase(True)
        for joint in self.spec.base_joints + self.spec.finger_joints:
            self.solver.mask_dof(joint)
        self.solver.enable_joint_limits(True)
        # Joint steps per iteration bounded by velocity limit x dt: near the
        # stretched-arm singularity unbounded steps jump between branches.
        self.solver.enable_velocity_limits(True)
        self.solver.dt = 0.2
        self.task = self.solver.add_frame_task(self.spec.tool_link, np.eye(4))
        self.task.configure("tool", "soft", 1.0, 1.0)
        self.solver.add_regularization_task(1e-4)
        self._lo = np.array([self.spec.limits[j].lower for j in self.spec.arm_joints])
        self._hi = np.array([self.spec.limits[j].upper for j in self.spec.arm_joints])

    def _alternative_starts(self) -> list[np.ndarray]:
        home = np.array(self.spec.home_arm_q, dtype=float)
        flipped = home.copy()
        flipped[1], flipped[3] = -home[1], -home[3]       # elbow on the other side
        flipped[5] = -home[5]
        lowered = home.copy()
        lowered[1], lowered[3], lowered[5] = 0.8, 1.4, -0.6
        return [home, lowered, flipped]

    def tool_pose(self, base_pose, q) -> np.ndarray:
        """Forward kinematics: the tool frame (4x4, world) for a base pose and arm angles."""
        self._set(base_pose, q)
        self.robot.update_kinematics()
        return np.array(self.robot.get_T_world_frame(self.spec.tool_link))

    def _set(self, base_pose, q) -> None:
        self.robot.set_T_world_fbase(np.eye(4))
        for joint, v in zip(self.spec.base_joints, base_pose):
            self.robot.set_joint(joint, float(v))
        for joint in self.spec.finger_joints:
            self.robot.set_joint(joint, 0.0)
        for joint, v in zip(self.spec.arm_joints, q):
            self.robot.set_joint(joint, float(v))

    def _errors(self, target: np.ndarray) -> tuple[float, float]:
        t = np.array(self.robot.get_T_world_frame(self.spec.tool_link))
        return (float(np.linalg.norm(t[:3, 3] - target[:3, 3])), rotation_angle(t[:3, :3], target[:3, :3]))

    def _descend(self, base_pose, q0: np.ndarray, target: np.ndarray,
                 orientation: bool = True) -> tuple[np.ndarray, float, float, int]:
        """Iterate from q0; returns (q, position error, orientation error, iterations).
        With orientation=False the task's orientation weight must be 0 too."""
        self._set(base_pose, np.clip(q0, self._lo, self._hi))
        self.robot.update_kinematics()
        pos_err, ori_err = self._errors(target)
        it = 0
        history: list[float] = []

        def done() -> bool:
            return pos_err <= POSITION_TOL * 0.5 and (not orientation or ori_err <= ORIENTATION_TOL * 0.5)

        while it < self.max_iterations and not done():
            # Each step aims at most MAX_STEP away: a full Newton step towards
            # a far (or unreachable) target overshoots and oscillates.
            alpha = min(1.0, MAX_STEP_M / max(pos_err, 1e-12),
                        MAX_STEP_RAD / max(ori_err, 1e-12) if orientation else 1.0)
            if alpha < 1.0:
                here = np.array(self.robot.get_T_world_frame(self.spec.tool_link))
                self.task.T_world_frame = placo.interpolate_frames(here, target, alpha)
            else:
                self.task.T_world_frame = target
            self.solver.solve(True)
            self.robot.update_kinematics()
            it += 1
            pos_err, ori_err = self._errors(target)
            # Stalled: less than 0.01 mm (or its angular equivalent) gained
            # over the last STALL_WINDOW iterations.
            history.append(pos_err + (0.1 * ori_err if orientation else 0.0))
            if len(history) > STALL_WINDOW and history[-STALL_WINDOW - 1] - history[-1] < 1e-5:
                break
        q = np.array([self.robot.get_joint(j) for j in self.spec.arm_joints])
        return q, pos_err, ori_err, it

    def solve(self, base_pose, target_pos, target_rot, q_start=None) -> IKResult:
        """Arm angles putting the tool frame at (target_pos, target_rot) with the
        base at base_pose = (x, y, yaw). See the module docstring."""
        target = np.eye(4)
        target[:3, :3] = as_rotation(target_rot)
        target[:3, 3] = np.asarray(target_pos, dtype=float)
        starts = [np.array(q_start if q_start is not None else self.spec.home_arm_q, dtype=float)]
        starts += [q for q in self._alternative_starts() if not np.allclose(q, starts[0])]
        best, total = None, 0
        for q0 in starts:
            q, pos_err, ori_err, it = self._descend(base_pose, q0, target)
            total += it
            converged = pos_err <= POSITION_TOL and ori_err <= ORIENTATION_TOL and \
                bool(np.all(q >= self._lo - 1e-6) and np.all(q <= self._hi + 1e-6))
            score = (not converged, pos_err + 0.1 * ori_err)
            if best is None or score < best[0]:
                best = (score, q, pos_err, ori_err, converged)
            if converged:
                break
        _, q, pos_err, ori_err, converged = best
        closest = None
        if not converged:
            # Position alone, from the best attempt: is the point reachable?
            self.task.configure("tool", "soft", 1.0, 0.0)
            try:
                _, closest, _, it = self._descend(base_pose, q, target, orientation=False)
            finally:
                self.task.configure("tool", "soft", 1.0, 1.0)
            total += it
        return IKResult(tuple(float(v) for v in q), pos_err, ori_err, converged, total, closest)

"""The mobile manipulator inside a PyBullet client: state, position control, gripper, grasp attachment.

`SimRobot(client_id, urdf_path, base_pose)` loads the URDF with a fixed root
(the planar base is three actuated joints, see runtime/robots), sets the
fingertips' friction high, and keeps one position-control target per joint.
Callers set targets (`set_base_target`, `set_arm_target`,
`set_gripper_target`) and call `step_control()` once per control period to
send them to PyBullet's motors; stepping physics (`p.stepSimulation`) is the
caller's, except in the convenience `step(n)`. Everything is read back from
PyBullet (joint states, link poses, contact points), so what the tests
measure is what the physics did, not what was commanded.

The base is holonomic: x, y and yaw are position-controlled joints with a
large force budget, so it tracks a trajectory like the arm does (no wheel
slip is modelled). The fingers are position-controlled with a limited force
(`grip_force`), so closing on an object stops at contact and squeezes.
`attach(body)` adds a fixed constraint between the tool frame and the body
once a grasp holds, so a held object moves with the hand without relying on
friction alone; `detach()` removes it.

All calls take the client id explicitly, so several simulations can run in
one process, and none uses randomness: the same sequence of calls gives the
same state (PyBullet DIRECT is deterministic).
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pybullet as p

from recompile.runtime.robots import URDF_PATH, RobotDescriptionError, RobotSpec

FINGER_FRICTION = 1.5
CONTACT_DISTANCE = 1e-3   # m: a contact point this close (or penetrating) is a touch


class SimRobot:
    """The robot body `body_id` in PyBullet client `client_id`."""

    def __init__(self, client_id: int, urdf_path: str | Path = URDF_PATH, base_pose=(0.0, 0.0, 0.0),
                 arm_q=None, gripper_width: float | None = None, spec: RobotSpec | None = None,
                 grip_force: float = 40.0, control_dt: float = 1 / 60):
        self.client = client_id
        self.control_dt = control_dt
        self.spec = spec or RobotSpec.from_urdf(urdf_path)
        try:
            self.body_id = p.loadURDF(str(self.spec.urdf_path), useFixedBase=True,
                                      flags=p.URDF_USE_INERTIA_FROM_FILE, physicsClientId=client_id)
        except p.error as exc:
            raise RobotDescriptionError(f"PyBullet cannot load the robot: {exc}", self.spec.urdf_path) from exc
        self.joint_index: dict[str, int] = {}
        self.link_index: dict[str, int] = {}
        for i in range(p.getNumJoints(self.body_id, physicsClientId=client_id)):
            info = p.getJointInfo(self.body_id, i, physicsClientId=client_id)
            self.joint_index[info[1].decode()] = i
            self.link_index[info[12].decode()] = i    # a link's index is its parent joint's
        self.grip_force = grip_force
        self._base_idx = [self.joint_index[j] for j in self.spec.base_joints]
        self._arm_idx = [self.joint_index[j] for j in self.spec.arm_joints]
        self._finger_idx = [self.joint_index[j] for j in self.spec.finger_joints]
        self.tool_link = self.link_index[self.spec.tool_link]
        self.finger_links = tuple(self.link_index[n] for n in self.spec.finger_links)
        for link in self.finger_links:
            p.changeDynamics(self.body_id, link, lateralFriction=FINGER_FRICTION, spinningFriction=0.01,
                             frictionAnchor=True, physicsClientId=client_id)
        self._constraint: int | None = None
        self.held: int | None = None
        self.reset(base_pose, self.spec.home_arm_q if arm_q is None else arm_q,
                   self.spec.gripper_max_opening if gripper_width is None else gripper_width)

    # -- state -------------------------------------------------------------
    def _q(self, idx) -> np.ndarray:
        return np.array([s[0] for s in p.getJointStates(self.body_id, idx, physicsClientId=self.client)])

    def _dq(self, idx) -> np.ndarray:
        return np.array([s[1] for s in p.getJointStates(self.body_id, idx, physicsClientId=self.client)])

    def base_pose(self) -> tuple[float, float, float]:
        """(x, y, yaw) of the base; yaw is the joint angle, not wrapped."""
        return tuple(float(v) for v in self._q(self._base_idx))

    def arm_q(self) -> np.ndarray:
        return self._q(self._arm_idx)

    def arm_dq(self) -> np.ndarray:
        return self._dq(self._arm_idx)

    def gripper_width(self) -> float:
        """Distance between the fingers' inner faces (m)."""
        return float(np.sum(self._q(self._finger_idx)))

    def joint_state(self) -> np.ndarray:
        """Positions of all movable joints (base, arm, fingers): for comparing runs."""
        return self._q(self._base_idx + self._arm_idx + self._finger_idx)

    def link_pose(self, link: int) -> tuple[np.ndarray, np.ndarray]:
        st = p.getLinkState(self.body_id, link, computeForwardKinematics=True, physicsClientId=self.client)
        return np.array(st[4]), np.array(st[5])

    def link_name(self, link: int) -> str:
        """The URDF name of link index `link` (-1: the root)."""
        return next((n for n, i in self.link_index.items() if i == link), "base")

    def tool_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """The tool frame in the world: (position, quaternion x y z w)."""
        return self.link_pose(self.tool_link)

    # -- commands ----------------------------------------------------------
    def reset(self, base_pose=None, arm_q=None, gripper_width=None) -> None:
        """Teleport joints (no dynamics) and make the new state the control target."""
        if base_pose is not None:
            for i, v in zip(self._base_idx, base_pose):
                p.resetJointState(self.body_id, i, float(v), 0.0, physicsClientId=self.client)
            self._base_target, self._base_vel = np.array(base_pose, dtype=float), np.zeros(3)
        if arm_q is not None:
            for i, v in zip(self._arm_idx, arm_q):
                p.resetJointState(self.body_id, i, float(v), 0.0, physicsClientId=self.client)
            self._arm_target, self._arm_vel = np.array(arm_q, dtype=float), np.zeros(len(self._arm_idx))
        if gripper_width is not None:
            half = self._finger_target_of(gripper_width)
            for i in self._finger_idx:
                p.resetJointState(self.body_id, i, half, 0.0, physicsClientId=self.client)
            self._finger_target = self._finger_command = half

    def set_base_target(self, x: float, y: float, yaw: float, velocity=None) -> None:
        """Base position target (and feed-forward velocity, for trajectory tracking)."""
        self._base_target = np.array([x, y, yaw], dtype=float)
        self._base_vel = np.zeros(3) if velocity is None else np.asarray(velocity, dtype=float)

    def set_arm_target(self, q, velocity=None) -> None:
        """Arm joint targets (and feed-forward velocities)."""
        q = np.asarray(q, dtype=float)
        if q.shape != (len(self._arm_idx),):
            raise ValueError(f"arm target needs {len(self._arm_idx)} joint angles, got {q.shape}")
        self._arm_target = q
        self._arm_vel = np.zeros(len(q)) if velocity is None else np.asarray(velocity, dtype=float)

    def _finger_target_of(self, width: float) -> float:
        return min(max(float(width), 0.0), self.spec.gripper_max_opening) / 2

    def set_gripper_target(self, width: float) -> None:
        """Target opening between the fingers, 0 (closed) .. gripper_max_opening."""
        self._finger_target = self._finger_target_of(width)

    def step_control(self) -> None:
        """Send the current targets to PyBullet's position controllers (call once per control_dt)."""
        c, b = self.client, self.body_id
        lim = self.spec.limits
        # The fingers get no trajectory, so their command ramps at the joint's
        # velocity limit instead of jumping (a jump would slam into the object).
        step = lim[self.spec.finger_joints[0]].velocity * self.control_dt
        self._finger_command += min(max(self._finger_target - self._finger_command, -step), step)
        p.setJointMotorControlArray(
            b, self._base_idx, p.POSITION_CONTROL, targetPositions=self._base_target.tolist(),
            targetVelocities=self._base_vel.tolist(),
            forces=[lim[j].effort for j in self.spec.base_joints],
            positionGains=[0.3] * 3, velocityGains=[1.0] * 3, physicsClientId=c)
        p.setJointMotorControlArray(
            b, self._arm_idx, p.POSITION_CONTROL, targetPositions=self._arm_target.tolist(),
            targetVelocities=self._arm_vel.tolist(),
            forces=[lim[j].effort for j in self.spec.arm_joints],
            positionGains=[0.3] * len(self._arm_idx), velocityGains=[1.0] * len(self._arm_idx),
            physicsClientId=c)
        p.setJointMotorControlArray(
            b, self._finger_idx, p.POSITION_CONTROL, targetPositions=[self._finger_command] * 2,
            forces=[self.grip_force] * 2, positionGains=[0.2] * 2, velocityGains=[1.0] * 2,
            physicsClientId=c)

    def step(self, n: int = 1) -> None:
        """Convenience for tests and scripts: apply control, then n physics steps."""
        self.step_control()
        for _ in range(n):
            p.stepSimulation(physicsClientId=self.client)

    # -- contact and grasp -------------------------------------------------
    def _in_contact(self, body_id: int, link: int | None = None) -> bool:
        kw = {} if link is None else {"linkIndexA": link}
        points = p.getContactPoints(self.body_id, body_id, physicsClientId=self.client, **kw)
        # PyBullet also reports points within its contact margin that do not
        # touch yet (positive distance): only touching ones count.
        return any(pt[8] <= CONTACT_DISTANCE for pt in points)

    def finger_contacts(self, body_id: int) -> tuple[bool, bool]:
        """(left finger touches body, right finger touches body), from the last physics step."""
        return tuple(self._in_contact(body_id, link) for link in self.finger_links)

    def touching(self, body_id: int) -> bool:
        """Any part of the robot touches the body (after the last physics step)."""
        return self._in_contact(body_id)

    def attach(self, body_id: int) -> None:
        """Hold `body_id` rigidly in the hand where it is now (fixed constraint to the tool frame)."""
        self.detach()
        tool_pos, tool_quat = self.tool_pose()
        obj_pos, obj_quat = p.getBasePositionAndOrientation(body_id, physicsClientId=self.client)
        inv_pos, inv_quat = p.invertTransform(tool_pos.tolist(), tool_quat.tolist())
        rel_pos, rel_quat = p.multiplyTransforms(inv_pos, inv_quat, obj_pos, obj_quat)
        self._constraint = p.createConstraint(
            self.body_id, self.tool_link, body_id, -1, p.JOINT_FIXED, (0, 0, 0),
            parentFramePosition=rel_pos, childFramePosition=(0, 0, 0),
            parentFrameOrientation=rel_quat, childFrameOrientation=(0, 0, 0, 1), physicsClientId=self.client)
        p.changeConstraint(self._constraint, maxForce=500, physicsClientId=self.client)
        self.held = body_id

    def detach(self) -> None:
        """Let go of the held body (if any); the fingers keep their target."""
        if self._constraint is not None:
            p.removeConstraint(self._constraint, physicsClientId=self.client)
        self._constraint, self.held = None, None


def yaw_error(a: float, b: float) -> float:
    """|a - b| as an angle, in [0, pi]."""
    d = math.fmod(a - b, 2 * math.pi)
    return abs(d - 2 * math.pi if d > math.pi else d + 2 * math.pi if d < -math.pi else d)

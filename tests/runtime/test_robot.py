"""The simulated robot, measured in PyBullet: reach, move base, grasp, hold, release, determinism.

Every motion is planned the way the primitives do it (placo IK, ruckig
trajectory), tracked with position control at 60 Hz over 240 Hz physics, and
judged by what PyBullet reports afterwards (link poses, joint states,
contact points), not by what was commanded.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import placo
import pybullet as p
import pytest
from support import reach_failures

from recompile.compiler.srdl import urdf as srdl_urdf
from recompile.runtime.motion.ik import ArmIK, as_rotation, rotation_angle, tool_rotation
from recompile.runtime.motion.trajectory import plan, unwrap_to
from recompile.runtime.robots import URDF_PATH, RobotDescriptionError, RobotSpec, default_spec, make_urdf
from recompile.runtime.sim.robot import SimRobot, yaw_error

PHYSICS_DT, SUBSTEPS = 1 / 240, 4          # control at 60 Hz
BOTTLE_RADIUS, BOTTLE_HEIGHT = 0.0325, 0.22


class Scene:
    """A floor, optionally a table with a bottle, and the robot."""

    def __init__(self, base_pose=(0.0, 0.0, 0.0), table=False):
        self.client = p.connect(p.DIRECT)
        c = self.client
        p.setGravity(0, 0, -9.81, physicsClientId=c)
        p.setTimeStep(PHYSICS_DT, physicsClientId=c)
        p.createMultiBody(0, p.createCollisionShape(p.GEOM_PLANE, physicsClientId=c), physicsClientId=c)
        self.bottle = None
        if table:
            box = p.createCollisionShape(p.GEOM_BOX, halfExtents=[0.3, 0.4, 0.375], physicsClientId=c)
            self.table = p.createMultiBody(0, box, basePosition=[1.25, 0, 0.375], physicsClientId=c)
            cyl = p.createCollisionShape(p.GEOM_CYLINDER, radius=BOTTLE_RADIUS, height=BOTTLE_HEIGHT,
                                         physicsClientId=c)
            self.bottle = p.createMultiBody(0.5, cyl, basePosition=[1.05, 0, 0.75 + BOTTLE_HEIGHT / 2],
                                            physicsClientId=c)
            p.changeDynamics(self.bottle, -1, lateralFriction=1.0, physicsClientId=c)
        self.robot = SimRobot(c, base_pose=base_pose)
        self.ik = IK
        self.time = 0.0

    def close(self):
        p.disconnect(self.client)

    def tick(self, n=1):
        for _ in range(n):
            self.robot.step(SUBSTEPS)
            self.time += PHYSICS_DT * SUBSTEPS

    def track(self, traj, command, settle=0.3):
        """Follow a trajectory at 60 Hz, then hold the goal for `settle` s."""
        t = 0.0
        while t < traj.duration + settle:
            t += PHYSICS_DT * SUBSTEPS
            q, dq, _ = traj.at(t)
            command(q, dq)
            self.tick()

    def reach(self, target, rot):
        r = self.robot
        res = self.ik.solve(r.base_pose(), target, rot, r.arm_q())
        assert res.converged, res.reason
        v, a, j = r.spec.limit_arrays(r.spec.arm_joints)
        self.track(plan(r.arm_q(), res.q, v, a, j, v0=r.arm_dq()), r.set_arm_target)
        return res

    def move_base(self, x, y, yaw):
        r = self.robot
        start = r.base_pose()
        goal = (x, y, unwrap_to(yaw, start[2]))
        v, a, j = r.spec.limit_arrays(r.spec.base_joints)
        self.track(plan(start, goal, v, a, j), lambda q, dq: r.set_base_target(*q, velocity=dq))

    def bottle_pose(self):
        pos, quat = p.getBasePositionAndOrientation(self.bottle, physicsClientId=self.client)
        return np.array(pos), np.array(quat)

    def close_gripper(self, timeout=2.0):
        """Close until both fingers touch the bottle (or the timeout); then squeeze a little longer."""
        self.robot.set_gripper_target(0.0)
        t = 0.0
        while t < timeout and not all(self.robot.finger_contacts(self.bottle)):
            self.tick()
            t += PHYSICS_DT * SUBSTEPS
        self.tick(10)


IK = ArmIK(spec=default_spec())


@pytest.fixture
def scene():
    s = Scene()
    yield s
    s.close()


@pytest.fixture
def table_scene():
    s = Scene(base_pose=(0.25, 0.0, 0.0), table=True)
    yield s
    s.close()


def tool_error(robot, target, rot):
    pos, quat = robot.tool_pose()
    return float(np.linalg.norm(pos - np.asarray(target))), rotation_angle(as_rotation(quat), rot)


@pytest.mark.parametrize("base_pose, target, approach", [
    ((0.0, 0.0, 0.0), (0.8, 0.1, 0.9), (1, 0, 0)),
    ((0.5, -0.4, 0.8), (0.85, 0.25, 0.75), (0.7, 0.7, 0)),
    ((0.0, 0.0, 0.0), (0.6, -0.1, 0.55), (0, 0, -1)),
    ((-1.0, 1.0, -2.0), (-1.3, 0.2, 1.2), (-0.4, -0.9, 0)),
])
def test_reach_ends_within_1cm_and_5deg_of_the_target(base_pose, target, approach):
    s = Scene(base_pose=base_pose)
    try:
        s.tick(30)                                  # settle on the spot
        rot = tool_rotation(approach)
        s.reach(target, rot)
        pos_err, ori_err = tool_error(s.robot, target, rot)
        assert pos_err < 0.01 and ori_err < math.radians(5), (pos_err, math.degrees(ori_err))
        # the base did not move while the arm reached
        assert math.dist(s.robot.base_pose()[:2], base_pose[:2]) < 1e-3
    finally:
        s.close()


def test_a_sequence_of_reaches_each_ends_on_target(scene):
    rots = [tool_rotation((1, 0, 0)), tool_rotation((0, 0, -1)), tool_rotation((0.6, -0.8, 0))]
    for target, rot in zip([(0.85, 0.0, 1.0), (0.7, 0.2, 0.6), (0.6, -0.55, 0.9)], rots):
        scene.reach(target, rot)
        pos_err, ori_err = tool_error(scene.robot, target, rot)
        assert pos_err < 0.01 and ori_err < math.radians(5)


@pytest.mark.parametrize("goal", [(1.5, -0.7, 1.2), (-2.0, 1.0, 3.0), (0.3, 0.2, -2.8)])
def test_move_base_ends_within_2cm_and_2deg(scene, goal):
    scene.move_base(*goal)
    x, y, yaw = scene.robot.base_pose()
    assert math.dist((x, y), goal[:2]) < 0.02
    assert yaw_error(yaw, goal[2]) < math.radians(2)


def test_move_base_turns_the_short_way_across_pi(scene):
    scene.robot.reset(base_pose=(0.0, 0.0, 3.0))
    scene.move_base(0.0, 0.0, -3.0)                 # 0.28 rad, not 6 rad
    assert scene.robot.base_pose()[2] == pytest.approx(2 * math.pi - 3.0, abs=math.radians(2))


def test_the_arm_holds_the_tool_still_while_the_base_moves(scene):
    scene.move_base(1.0, 0.5, 0.5)
    before = scene.robot.arm_q()
    scene.move_base(2.0, 0.0, -0.5)
    assert np.max(np.abs(scene.robot.arm_q() - before)) < math.radians(1)


def test_robot_at_rest_stays_at_rest(scene):
    q0, b0 = scene.robot.arm_q(), scene.robot.base_pose()
    scene.tick(120)                                 # 2 s of gravity
    assert np.max(np.abs(scene.robot.arm_q() - q0)) < 1e-3
    assert math.dist(scene.robot.base_pose()[:2], b0[:2]) < 1e-3


def grasp_bottle(s):
    rot = tool_rotation((1, 0, 0))
    grasp_z = 0.75 + BOTTLE_HEIGHT / 2
    s.reach((0.88, 0.0, grasp_z), rot)             # pre-grasp, 17 cm before the bottle
    s.reach((1.05, 0.0, grasp_z), rot)             # fingers around it
    s.close_gripper()


def test_gripper_closes_on_a_bottle_and_both_fingers_touch(table_scene):
    s = table_scene
    bottle0, _ = s.bottle_pose()
    grasp_bottle(s)
    assert s.robot.finger_contacts(s.bottle) == (True, True)
    # the fingers stopped on the bottle, they did not pass through it
    assert s.robot.gripper_width() == pytest.approx(2 * BOTTLE_RADIUS, abs=0.004)
    # and the bottle was not knocked over or pushed away
    pos, quat = s.bottle_pose()
    assert math.dist(pos, bottle0) < 0.01
    assert rotation_angle(as_rotation(quat), np.eye(3)) < math.radians(5)


def test_held_bottle_is_lifted_between_the_fingers(table_scene):
    s = table_scene
    grasp_bottle(s)
    z0 = s.bottle_pose()[0][2]
    s.robot.attach(s.bottle)
    assert s.robot.held == s.bottle
    s.reach((0.95, 0.0, 1.05), tool_rotation((1, 0, 0)))
    s.move_base(0.0, 0.4, 0.6)                      # carry it around
    pos, _ = s.bottle_pose()
    assert pos[2] - z0 >= 0.05
    # between the fingers: in the tool frame, on the closing axis near the centre
    tool_pos, tool_quat = s.robot.tool_pose()
    local = as_rotation(tool_quat).T @ (pos - tool_pos)
    assert abs(local[1]) < 0.01 and abs(local[2]) < 0.02
    assert s.robot.finger_contacts(s.bottle) == (True, True)


def test_released_bottle_stays_where_it_was_put(table_scene):
    s = table_scene
    grasp_bottle(s)
    s.robot.set_gripper_target(s.robot.spec.gripper_max_opening)
    s.robot.detach()
    s.tick(40)
    put = s.bottle_pose()[0]
    s.reach((0.85, 0.0, 0.86), tool_rotation((1, 0, 0)))      # withdraw
    assert math.dist(s.bottle_pose()[0], put) < 0.01
    assert s.robot.finger_contacts(s.bottle) == (False, False)
    assert s.robot.held is None


def test_closing_on_nothing_touches_nothing(table_scene):
    s = table_scene
    s.robot.set_gripper_target(0.0)
    s.tick(60)
    assert s.robot.gripper_width() < 0.002
    assert s.robot.finger_contacts(s.bottle) == (False, False)


def _scripted_run():
    s = Scene(base_pose=(0.25, 0.0, 0.0), table=True)
    try:
        grasp_bottle(s)
        s.robot.attach(s.bottle)
        s.reach((0.9, 0.1, 1.0), tool_rotation((1, 0, 0)))
        s.move_base(-0.5, 0.5, 1.0)
        return s.robot.joint_state(), s.bottle_pose()[0]
    finally:
        s.close()


def test_two_identical_runs_give_the_same_final_state():
    (q1, b1), (q2, b2) = _scripted_run(), _scripted_run()
    np.testing.assert_allclose(q1, q2, atol=1e-6, rtol=0)
    np.testing.assert_allclose(b1, b2, atol=1e-6, rtol=0)


# -- the description ---------------------------------------------------------

def test_committed_urdf_is_what_make_urdf_writes():
    assert URDF_PATH.read_text() == make_urdf.urdf(), "run python3 -m recompile.runtime.robots.make_urdf"


def test_pybullet_placo_and_spec_agree_on_joints_and_limits(scene):
    spec = default_spec()
    r = scene.robot
    for name in spec.movable_joints:
        info = p.getJointInfo(r.body_id, r.joint_index[name], physicsClientId=scene.client)
        assert (info[8], info[9]) == pytest.approx((spec.limits[name].lower, spec.limits[name].upper))
        assert info[11] == pytest.approx(spec.limits[name].velocity)
    wrapper = placo.RobotWrapper(str(URDF_PATH), placo.Flags.ignore_collisions)
    assert set(spec.movable_joints) <= set(wrapper.joint_names())
    # same forward kinematics: PyBullet's tool frame equals placo's
    q = (0.3, 0.5, -0.2, 1.1, 0.4, -0.7, 0.9)
    r.reset(base_pose=(0.4, -0.3, 0.7), arm_q=q)
    t = IK.tool_pose((0.4, -0.3, 0.7), q)
    pos, quat = r.tool_pose()
    np.testing.assert_allclose(pos, t[:3, 3], atol=1e-6)
    assert rotation_angle(as_rotation(quat), t[:3, :3]) < 1e-5


def test_spec_describes_the_robot_the_task_asks_for():
    spec = default_spec()
    assert len(spec.arm_joints) >= 6
    assert spec.gripper_max_opening >= 0.065 + 0.02          # a bottle with room to spare
    assert 0.8 <= spec.shoulder_offset[2] + 0.1 and spec.shoulder_offset[2] <= 1.1
    assert 0.85 <= spec.arm_length <= 1.0
    assert spec.reach_z[0] <= 0.45 and spec.reach_z[1] >= 1.1   # table shelf to cabinet top


def test_bad_urdf_is_a_located_error(tmp_path: Path):
    broken = tmp_path / "broken.urdf"
    broken.write_text('<robot name="x">\n  <link name="a">\n</robot>\n')
    with pytest.raises(RobotDescriptionError) as err:
        RobotSpec.from_urdf(broken)
    assert (err.value.path, err.value.line) == (str(broken), 3)
    other = tmp_path / "arm.urdf"
    other.write_text('<robot name="x">\n  <link name="base_link"/>\n</robot>\n')
    with pytest.raises(RobotDescriptionError, match="missing base_x_joint"):
        RobotSpec.from_urdf(other)
    with pytest.raises(RobotDescriptionError, match="cannot read"):
        RobotSpec.from_urdf(tmp_path / "absent.urdf")


def test_a_broken_urdf_is_one_error_from_the_one_reader(tmp_path: Path):
    # The compiler's self-model and the runtime's spec read the same parse: the
    # same error type, at the same place (a run words it as a run's, E0706).
    broken = tmp_path / "broken.urdf"
    broken.write_text('<robot name="x">\n  <link name="a">\n</robot>\n')
    with pytest.raises(srdl_urdf.UrdfError) as compiler_side:
        srdl_urdf.read_urdf(broken)
    with pytest.raises(srdl_urdf.UrdfError) as runtime_side:
        RobotSpec.from_urdf(broken)
    assert RobotDescriptionError is srdl_urdf.UrdfError
    where = [(e.value.path, e.value.line, e.value.col) for e in (compiler_side, runtime_side)]
    assert where[0] == where[1] and where[0][1] == 3
    assert str(compiler_side.value).startswith("not well-formed XML: ")
    assert str(runtime_side.value).startswith("cannot parse robot description: ")


def test_bad_joint_limit_is_located_at_its_joint(tmp_path: Path):
    text = URDF_PATH.read_text().replace('<limit lower="-50"', '<limit lower="fifty"', 1)
    bad = tmp_path / "bad_limit.urdf"
    bad.write_text(text)
    with pytest.raises(RobotDescriptionError, match="base_x_joint: bad <limit>") as err:
        RobotSpec.from_urdf(bad)
    line = next(i for i, s in enumerate(text.splitlines(), 1) if 'name="base_x_joint"' in s)
    assert err.value.line == line


# -- the experiment's two robots -------------------------------------------

ROBOTS = Path(URDF_PATH).parent
PR2, AMIGO = ROBOTS / "pr2_like.urdf", ROBOTS / "amigo_like.urdf"


@pytest.mark.parametrize("design", [make_urdf.PR2_LIKE, make_urdf.AMIGO_LIKE], ids=lambda d: d.name)
def test_committed_experiment_urdfs_are_what_make_urdf_writes(design):
    assert make_urdf.path_of(design).read_text() == make_urdf.urdf(design), \
        "run python3 -m recompile.runtime.robots.make_urdf"


def test_the_two_robots_are_built_differently():
    pr2, amigo = RobotSpec.from_urdf(PR2), RobotSpec.from_urdf(AMIGO)
    assert (pr2.name, amigo.name) == ("pr2_like", "amigo_like")
    # PR2's square base (0.67 m a side: its corners stick out) against AMIGO's round one (0.60 m across)
    assert pr2.footprint_radius == pytest.approx(math.hypot(0.67, 0.67) / 2)
    assert amigo.footprint_radius == pytest.approx(0.30)
    assert pr2.shoulder_offset[2] == pytest.approx(0.97) and amigo.shoulder_offset[2] == pytest.approx(0.88)
    # shoulder -> grasp centre: PR2 0.40 + 0.321 + 0.18 (sensor and long gripper), AMIGO shorter
    assert pr2.arm_length == pytest.approx(0.901) and amigo.arm_length == pytest.approx(0.795)
    assert (pr2.gripper_max_opening, amigo.gripper_max_opening) == pytest.approx((0.09, 0.08))
    assert len(pr2.arm_joints) == len(amigo.arm_joints) == 7
    # PR2's elbow flexes one way only, as the real one does
    assert pr2.limits["arm_joint_4"].lower == 0.0
    axes = {path.stem: [j.axis for j in srdl_urdf.read_urdf(path).joints if j.name.startswith("arm_joint")]
            for path in (PR2, AMIGO)}
    assert axes["pr2_like"][-1] == (0, 0, 1) and axes["amigo_like"][-1] == (1, 0, 0)  # wrist roll vs wrist yaw


@pytest.mark.parametrize("path", [PR2, AMIGO], ids=lambda p: p.stem)
def test_each_robots_advertised_reach_is_really_reachable(path):
    """The reach figures placement relies on hold for each robot (a coarse
    grid of the region's edges, as tests/runtime/test_ik.py checks the
    bundled one): a horizontal approach everywhere, and top-down below the
    shoulder wherever the wrist can stand above the target at all."""
    spec = RobotSpec.from_urdf(path)
    wrist = _wrist_reach(path)
    wrist_to_tool = spec.arm_length - wrist
    sz = spec.shoulder_offset[2]
    failures = reach_failures(ArmIK(spec=spec), heights=4,
                              top_down=lambda r, z: math.hypot(r, z + wrist_to_tool - sz) <= 0.98 * wrist)
    assert not failures, failures


def _wrist_reach(path) -> float:
    """Shoulder (arm_joint_2) -> wrist flex (arm_joint_6), stretched: the chain is straight up at zero."""
    text = Path(path).read_text()
    return sum(_offset(text, f"arm_joint_{i}") for i in range(3, 7))


def _offset(text: str, joint: str) -> float:
    block = text[text.index(f'<joint name="{joint}"'):]
    xyz = block[block.index('xyz="') + 5:].split('"')[0]
    return math.hypot(*(float(c) for c in xyz.split()))


def test_the_pr2_likes_footprint_circles_cover_its_square_base_and_stick_out_little():
    pr2, amigo = RobotSpec.from_urdf(PR2), RobotSpec.from_urdf(AMIGO)
    assert amigo.footprint_circles() == ((0.0, 0.0, 0.3),)  # round base; the torso lies inside it
    circles = pr2.footprint_circles()
    assert len(circles) == 16  # the torso box lies inside the base's square: left out
    rng = np.random.default_rng(0)
    for x, y in rng.uniform(-0.335, 0.335, size=(200, 2)):  # every point of the square is covered
        assert any(math.hypot(x - cx, y - cy) <= r + 1e-9 for cx, cy, r in circles)
    front = max(cx + r for cx, _, r in circles)
    assert 0.335 < front < 0.375 < pr2.footprint_radius  # 10 cm less than the enclosing circle

"""placo arm IK: solutions put the real (PyBullet) tool frame on the target; failures are reported."""
from __future__ import annotations

import math

import numpy as np
import pybullet as p
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from support import reach_failures

from recompile.runtime.motion.ik import ArmIK, as_quaternion, as_rotation, rotation_angle, tool_rotation
from recompile.runtime.robots import default_spec
from recompile.runtime.sim.robot import SimRobot


@pytest.fixture(scope="module")
def ik():
    return ArmIK(spec=default_spec())


@pytest.fixture(scope="module")
def bullet():
    """A PyBullet robot used as an independent forward-kinematics oracle."""
    client = p.connect(p.DIRECT)
    robot = SimRobot(client)
    yield robot
    p.disconnect(client)


def bullet_tool(bullet, base_pose, q):
    bullet.reset(base_pose=base_pose, arm_q=q)
    return bullet.tool_pose()


def in_limits(spec, q):
    return all(spec.limits[j].lower - 1e-9 <= v <= spec.limits[j].upper + 1e-9 for j, v in zip(spec.arm_joints, q))


@pytest.mark.parametrize("base_pose, target, approach", [
    ((0.0, 0.0, 0.0), (0.80, 0.00, 0.90), (1, 0, 0)),        # ahead, table height
    ((1.0, -2.0, 2.5), (0.55, -1.55, 0.75), (-0.8, 0.6, 0)),  # turned base, approach along its facing
    ((0.0, 0.0, 0.0), (0.65, 0.10, 0.50), (0, 0, -1)),       # top-down onto a low shelf
    ((0.0, 0.0, 0.0), (0.70, -0.20, 1.25), (1, 0, 0)),       # a high shelf
])
def test_solution_puts_the_pybullet_tool_on_the_target(ik, bullet, base_pose, target, approach):
    rot = tool_rotation(approach)
    res = ik.solve(base_pose, target, rot, q_start=ik.spec.home_arm_q)
    assert res.converged, res
    assert res.position_error_m <= 1e-3 and res.orientation_error_rad <= math.radians(1)
    assert in_limits(ik.spec, res.q)
    pos, quat = bullet_tool(bullet, base_pose, res.q)
    assert np.linalg.norm(pos - np.array(target)) < 1e-3
    assert rotation_angle(as_rotation(quat), rot) < math.radians(1)


def test_quaternion_and_matrix_targets_are_the_same(ik):
    rot = tool_rotation((0.6, 0.8, 0))
    a = ik.solve((0, 0, 0), (0.6, 0.6, 0.9), rot)
    b = ik.solve((0, 0, 0), (0.6, 0.6, 0.9), as_quaternion(rot))
    assert a.converged and b.converged
    np.testing.assert_allclose(a.q, b.q, atol=1e-9)


def test_unreachable_target_is_reported_not_raised(ik):
    res = ik.solve((0, 0, 0), (2.0, 0.0, 0.9), tool_rotation((1, 0, 0)))
    assert not res.converged
    # the target is 1.88 m from the shoulder, the stretched arm 0.955 m long:
    # the tool stays (at least, and with the arm stretched, about) 0.93 m away
    gap = math.dist((2.0, 0.0, 0.9), np.array(ik.spec.shoulder_offset)) - ik.spec.arm_length
    assert res.position_error_m >= gap - 1e-3
    assert res.closest_position_m == pytest.approx(gap, abs=0.01)
    assert "did not converge" in res.reason and "out of reach" in res.reason
    assert in_limits(ik.spec, res.q)


def test_unreachable_orientation_is_reported(ik):
    # the tool pointing back at the robot's own chest, right in front of it
    res = ik.solve((0, 0, 0), (0.45, 0.0, 1.0), tool_rotation((-1, 0, 0)))
    assert not res.converged
    assert res.closest_position_m < 1e-3 and "not in this one" in res.reason
    # what is reached and what is not, each said once, in one parenthesis-free line
    assert "reaches the target's position" in res.reason and "(" not in res.reason


def test_solve_is_deterministic(ik):
    args = ((0.3, 0.1, 0.2), (1.0, 0.5, 0.8), tool_rotation((1, 0.3, 0)), (0.1, 0.3, 0, 1.5, 0, -0.3, 0))
    assert ik.solve(*args) == ik.solve(*args)


def test_solution_depends_only_on_the_target_relative_to_the_base(ik):
    rot = tool_rotation((1, 0, 0))
    local = ik.solve((0, 0, 0), (0.8, 0.1, 0.9), rot)
    yaw = 1.2
    c, s = math.cos(yaw), math.sin(yaw)
    r = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    moved = ik.solve((3.0, -1.0, yaw), np.array([3.0, -1.0, 0]) + r @ [0.8, 0.1, 0.9], r @ rot)
    assert local.converged and moved.converged
    np.testing.assert_allclose(local.q, moved.q, atol=2e-3)


def test_the_advertised_reach_is_really_reachable(ik):
    """RobotSpec's reach region (used by placement) is reachable with a
    horizontal approach everywhere, and top-down below the shoulder."""
    failures = reach_failures(ik, heights=5)
    assert not failures, failures


@settings(max_examples=25)
@given(x=st.floats(0.65, 0.85), y=st.floats(-0.25, 0.25), z=st.floats(0.6, 1.2), turn=st.floats(-0.5, 0.5))
def test_any_comfortable_target_converges_within_tolerance(ik, bullet, x, y, z, turn):
    rot = tool_rotation((math.cos(turn), math.sin(turn), 0))
    res = ik.solve((0, 0, 0), (x, y, z), rot)
    assert res.converged, res
    pos, quat = bullet_tool(bullet, (0, 0, 0), res.q)
    assert np.linalg.norm(pos - np.array([x, y, z])) < 1e-3


def test_tool_rotation_is_a_rotation_with_z_along_the_approach():
    for approach in [(1, 0, 0), (0, 0, -1), (0.3, -0.4, 0.2)]:
        r = tool_rotation(approach)
        np.testing.assert_allclose(r @ r.T, np.eye(3), atol=1e-12)
        assert np.linalg.det(r) == pytest.approx(1.0)
        np.testing.assert_allclose(r[:, 2], np.array(approach) / np.linalg.norm(approach), atol=1e-12)
    assert abs(tool_rotation((1, 0, 0))[2, 1]) < 1e-12       # horizontal approach: fingers close horizontally
    with pytest.raises(ValueError):
        tool_rotation((1, 0, 0), closing_axis=(2, 0, 0))


@given(st.lists(st.floats(-1, 1), min_size=4, max_size=4).filter(lambda v: np.linalg.norm(v) > 0.1))
def test_quaternion_matrix_round_trip(v):
    q = np.array(v) / np.linalg.norm(v)
    back = np.array(as_quaternion(as_rotation(q)))
    assert min(np.linalg.norm(back - q), np.linalg.norm(back + q)) < 1e-9

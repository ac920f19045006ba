"""casadi base placement: the arm really reaches the target from the pose found, the footprint is clear."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from recompile.runtime.motion.ik import ArmIK, tool_rotation
from recompile.runtime.motion.placement import base_pose_for, box_distance, check_pose, footprint_clearance, horizontal_reach
from recompile.runtime.robots import RobotSpec, default_spec
from support import ROOT

SPEC = default_spec()
TABLE = (2.0, 0.0, 0.4, 0.6, 0.0)          # cx, cy, half width, half depth, yaw


@pytest.fixture(scope="module")
def ik():
    return ArmIK(spec=SPEC)


def shoulder_xy(pose):
    x, y, yaw = pose
    return np.array([x + SPEC.shoulder_offset[0] * math.cos(yaw), y + SPEC.shoulder_offset[0] * math.sin(yaw)])


def assert_reaches(ik, pose, target):
    """The arm converges on the target from `pose`, with the tool level and
    pointing from the shoulder to the target (how reach approaches)."""
    d = np.array(target[:2]) - shoulder_xy(pose)
    res = ik.solve(pose, target, tool_rotation((d[0], d[1], 0.0)))
    assert res.converged, (pose, res)


def test_reaches_a_bottle_on_a_table_without_touching_the_table(ik):
    target = (1.75, 0.3, 0.85)
    res = base_pose_for(target, SPEC, [TABLE], start=(0.0, 0.0, 0.0))
    assert res.ok, res.reason
    # footprint clear of the table by the margin (exact distance)
    assert box_distance(res.x, res.y, TABLE) >= SPEC.footprint_radius + 0.05 - 1e-3
    # target within reach, measured from the shoulder
    d = np.linalg.norm(np.array(target[:2]) - shoulder_xy(res.pose))
    r_min, r_max = horizontal_reach(SPEC, target[2])
    assert r_min < d < r_max
    assert_reaches(ik, res.pose, target)
    # on the way from the start: it stands on the near (west) side of the table
    assert res.x < TABLE[0] - TABLE[2]


def test_facing_the_target():
    target = (-1.0, 2.0, 0.9)
    res = base_pose_for(target, SPEC, start=(0.0, 0.0, 0.0))
    assert res.ok
    bearing = math.atan2(target[1] - shoulder_xy(res.pose)[1], target[0] - shoulder_xy(res.pose)[0])
    assert abs(math.remainder(bearing - res.yaw, 2 * math.pi)) <= math.radians(20) + 1e-3


@pytest.mark.parametrize("side, sign", [("left", 1), ("right", -1)])
def test_side_puts_the_target_beside_the_robot(ik, side, sign):
    target = (1.75, -0.3, 0.85)
    res = base_pose_for(target, SPEC, [TABLE], start=(0.0, 0.0, 0.0), side=side)
    assert res.ok, res.reason
    # the target in the base frame lies to the robot's left (+y) or right (-y)
    c, s = math.cos(res.yaw), math.sin(res.yaw)
    dx, dy = target[0] - res.x, target[1] - res.y
    local_y = -s * dx + c * dy
    assert sign * local_y > 0.3
    assert_reaches(ik, res.pose, target)


def test_least_travel_stays_put_when_the_start_already_reaches():
    start = (1.0, 0.2, 0.1)
    target = (1.0 + 0.12 + 0.6, 0.2 + 0.05, 0.9)
    assert check_pose(start, target, SPEC) == ""
    res = base_pose_for(target, SPEC, start=start)
    assert res.ok
    assert math.dist(res.pose[:2], start[:2]) < 0.01 and abs(res.yaw - start[2]) < 0.02


def test_enclosed_target_fails_with_a_reason():
    walls = [(2.0, 0.9, 1.0, 0.05, 0.0), (2.0, -0.9, 1.0, 0.05, 0.0),
             (1.05, 0.0, 0.05, 1.0, 0.0), (2.95, 0.0, 0.05, 1.0, 0.0)]
    far = (8.0, 8.0, 0.5, 0.5, 0.0)
    names = ["north wall", "south wall", "west wall", "east wall", "table", "far cupboard"]
    res = base_pose_for((2.0, 0.0, 0.9), SPEC, walls + [TABLE, far], start=(0.0, 0.0, 0.0), names=names)
    assert not res.ok
    assert res.reason.startswith("no base pose reaches (2.00, 0.00, 0.90): every base pose within the "
                                 "arm's reach collides with ")
    # the boxes that block are named, the one far away is not
    assert all(n in res.reason for n in names[:5]) and "far cupboard" not in res.reason
    # and the base stays where it was
    assert res.pose == (0.0, 0.0, 0.0)


def test_target_in_the_middle_of_a_large_table_is_out_of_reach():
    big = (2.0, 0.0, 1.2, 1.2, 0.3)
    res = base_pose_for((2.0, 0.0, 0.8), SPEC, [big])
    assert not res.ok and res.reason.startswith("no base pose reaches")


def test_height_out_of_the_arms_range_fails_with_a_reason():
    res = base_pose_for((1.0, 0.0, 2.2), SPEC)
    assert not res.ok and "height 2.20 m" in res.reason


def test_deterministic():
    args = ((1.7, 0.25, 0.8), SPEC, [TABLE, (1.0, 1.0, 0.3, 0.3, 0.5)])
    assert base_pose_for(*args, start=(0.2, -0.1, 0.4)) == base_pose_for(*args, start=(0.2, -0.1, 0.4))


def test_unknown_side_is_refused():
    with pytest.raises(ValueError, match="side"):
        base_pose_for((1, 0, 1), SPEC, side="behind")


def test_box_distance():
    box = (1.0, 2.0, 0.5, 0.25, 0.0)
    assert box_distance(2.0, 2.0, box) == pytest.approx(0.5)
    assert box_distance(1.0, 2.0, box) == pytest.approx(-0.25)
    assert box_distance(2.5, 3.25, box) == pytest.approx(math.hypot(1.0, 1.0))
    turned = (0.0, 0.0, 0.5, 0.1, math.pi / 2)          # long side along y now
    assert box_distance(0.0, 0.7, turned) == pytest.approx(0.2)
    assert box_distance(0.7, 0.0, turned) == pytest.approx(0.6)


@settings(max_examples=12)
@given(cx=st.floats(1.0, 3.0), cy=st.floats(-1.5, 1.5), yaw=st.floats(-math.pi, math.pi),
       u=st.floats(-1.0, 1.0), v=st.floats(-1.0, 1.0), z=st.floats(0.6, 1.1))
def test_any_pose_found_is_exactly_valid_and_really_reaches(ik, cx, cy, yaw, u, v, z):
    """A target on a rotated 1.2 x 1.6 m table: whenever placement says ok,
    the exact constraints hold and the IK converges from there; it fails
    only for targets deep inside the table."""
    table = (cx, cy, 0.6, 0.8, yaw)
    c, s = math.cos(yaw), math.sin(yaw)
    target = (cx + c * u * 0.6 - s * v * 0.8, cy + s * u * 0.6 + c * v * 0.8, z)
    res = base_pose_for(target, SPEC, [table, (0.0, 2.5, 1.0, 0.2, 0.0)], start=(0.0, 0.0, 0.0))
    if res.ok:
        assert check_pose(res.pose, target, SPEC, [table, (0.0, 2.5, 1.0, 0.2, 0.0)]) == ""
        assert_reaches(ik, res.pose, target)
    else:
        # only deep inside the table is out of reach: nearer than 0.3 m to
        # an edge, the shoulder (0.12 m ahead of a footprint kept 0.35 m
        # from the edge) has the target within its 0.64+ m reach
        depth = -box_distance(target[0], target[1], table)
        assert depth > 0.3, res.reason


def _brute_force_least_travel(target, obstacles, start, side):
    """The least travel cost over a dense grid of exactly valid poses (2.5 cm, 2 deg)."""
    from recompile.runtime.motion.placement import _valid_mask

    span = SPEC.reach_max + SPEC.shoulder_offset[0]
    xs = np.arange(target[0] - span, target[0] + span, 0.025)
    ys = np.arange(target[1] - span, target[1] + span, 0.025)
    yaws = np.radians(np.arange(-180, 180, 2.0))
    gx, gy, gyaw = np.meshgrid(xs, ys, yaws, indexing="ij")
    poses = np.column_stack([gx.ravel(), gy.ravel(), gyaw.ravel()])
    ok = _valid_mask(poses, target, SPEC, obstacles, side, 0.05)
    p = poses[ok]
    costs = (p[:, 0] - start[0]) ** 2 + (p[:, 1] - start[1]) ** 2 + 0.2 * (1 - np.cos(p[:, 2] - start[2]))
    return float(costs.min()) if len(costs) else math.inf


@pytest.mark.parametrize("target, obstacles, start, side", [
    ((1.75, 0.3, 0.85), [TABLE], (0.0, 0.0, 0.0), "front"),
    ((2.0, 0.3, 0.8), [TABLE], (0.0, 0.0, 0.0), "left"),          # a thin feasible sliver west of the table
    ((1.7, -0.2, 0.9), [TABLE, (1.0, -0.6, 0.3, 0.3, 0.4)], (3.5, 1.0, 2.0), "front"),
    ((0.5, 0.0, 0.8), [], (0.0, 0.0, math.pi), "right"),
])
def test_least_travel_is_at_least_as_good_as_a_dense_search(target, obstacles, start, side):
    res = base_pose_for(target, SPEC, obstacles, start=start, side=side)
    assert res.ok, res.reason
    cost = (res.x - start[0]) ** 2 + (res.y - start[1]) ** 2 + 0.2 * (1 - math.cos(res.yaw - start[2]))
    assert cost <= _brute_force_least_travel(target, obstacles, start, side) + 1e-3


def test_a_square_base_stands_with_its_flat_front_closer_than_its_enclosing_circle():
    pr2 = RobotSpec.from_urdf(ROOT / "runtime" / "robots" / "pr2_like.urdf")
    wall = (2.0, 0.0, 1.1, 1.5, 0.0)  # a cabinet, x from 0.9 to 3.1; the target 45 cm behind its face
    target = (1.35, 0.0, 0.9)
    res = base_pose_for(target, pr2, [wall], start=(0.0, 0.0, 0.0))
    assert res.ok, res.reason
    # Facing the wall, the base's centre nearer to it than its enclosing circle's radius allows.
    assert 0.9 - res.x < pr2.footprint_radius
    assert footprint_clearance(res.pose, pr2, wall) >= 0.05 - 1e-3
    assert not check_pose(res.pose, target, pr2, [wall])
    # Taken for its enclosing circle, the same base reaches nothing there.
    assert not base_pose_for(target, dataclasses.replace(pr2, footprint=()), [wall], start=(0.0, 0.0, 0.0)).ok

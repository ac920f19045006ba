"""The primitives in PyBullet, judged by what the physics did.

One episode in the bundled hospital room (a module fixture, so the physics
runs once): drive to the cabinet, open its door, drive to the bottle, reach
in front of it, open, reach in, grasp, lift, park, drive to the bed and hand
it over. Measurements taken along the way are what the tests assert: base
within 2 cm and 2 degrees of its goal and really standing where the arm
reaches the target; the tool within 1 cm and 5 degrees of the pose the
designator means (recomputed here from the world's geometry); the hinge at
60 degrees or more; the bottle 5 cm higher after grasp and lift and between
the fingers. Failures (unreachable, nothing to grasp, not in the world) are
checked on a second backend.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from support import loc, perform, thing

from recompile.compiler.diagnostics import Reporter
from recompile.compiler.frontend import load
from recompile.compiler.ir import Designator
from recompile.compiler.backend import FAILURE, RUNNING, SUCCESS, PrimitiveRequest
from recompile.compiler.semantic_map import read_map
from recompile.runtime.motion.ik import as_rotation
from recompile.runtime.motion.placement import box_distance, horizontal_reach
from recompile.runtime.sim.backend import SimBackend
from recompile.runtime.sim.robot import yaw_error

ROOT = Path(__file__).resolve().parents[2]
K = "http://knowrob.org/kb/knowrob.owl#"
MAP = "http://www.roboearth.org/kb/map_hospital_room.owl#"
R = "http://example.org/recipe#"
BOTTLE, BED, DOOR = MAP + "bottle1", MAP + "bed1", MAP + "door1"


def new_backend() -> SimBackend:
    reporter = Reporter()
    semantic_map = read_map(load(str(ROOT / "runtime" / "worlds" / "hospital_room.owl"), [], reporter), reporter)
    return SimBackend(semantic_map, reporter)


def tool_axes(backend):
    pos, quat = backend.robot.tool_pose()
    return pos, as_rotation(quat)


@pytest.fixture(scope="module")
def episode():
    b = new_backend()
    m = {}

    a = perform(b, "move_base", loc("inReachOf", "door1"))
    m["move_door"] = (a.poll(), a.reason, b.robot.base_pose(), a.goal)
    a = perform(b, "open_door", thing(MAP + "cabinet1"))
    m["open_door"] = (a.poll(), a.reason, b.world.door_angle(DOOR))

    a = perform(b, "move_base", loc("inReachOf", "bottle1"))
    m["move_bottle"] = (a.poll(), a.reason, b.robot.base_pose(), a.goal)
    bottle = b.world.center(BOTTLE)
    a = perform(b, "reach", loc("inFrontOf-Generally", "bottle1"))
    m["reach_front"] = (a.poll(), a.reason, tool_axes(b), bottle, b.shoulder())
    a = perform(b, "open_gripper", {})
    m["open"] = (a.poll(), a.reason, b.robot.gripper_width())
    a = perform(b, "reach", loc("inCenterOf", "bottle1"))
    m["reach_center"] = (a.poll(), a.reason, tool_axes(b), b.world.center(BOTTLE), b.shoulder(), bottle)
    a = perform(b, "grasp", thing(BOTTLE))
    m["grasp"] = (a.poll(), a.reason, b.robot.finger_contacts(b.world.bodies[BOTTLE].body_id))
    a = perform(b, "lift", thing(BOTTLE))
    m["lift"] = (a.poll(), a.reason, b.world.center(BOTTLE), tool_axes(b),
                 b.robot.finger_contacts(b.world.bodies[BOTTLE].body_id), bottle)
    a = perform(b, "reach", loc(name="parkingpose"))
    m["park"] = (a.poll(), a.reason, b.robot.arm_q())
    a = perform(b, "move_base", loc("inReachOf", "bed1"))
    m["move_bed"] = (a.poll(), a.reason, b.robot.base_pose(), a.goal)
    a = perform(b, "hand_over", loc("aboveOf", "bed1"))
    for _ in range(60):
        b.advance()
    m["hand_over"] = (a.poll(), a.reason, b.holding, b.world.center(BOTTLE), b.world.support_of(BOTTLE))
    m["door_after"] = b.world.door_angle(DOOR)
    m["obstacles"] = b.world.obstacles(swing=False)
    m["spec"] = b.spec
    m["inward"] = -b.world.bodies[MAP + "cabinet1"].front  # cabinet1's axis, from its open front in
    m["face_y"] = float(b.world.aabb(MAP + "cabinet1")[0][1])  # it faces -y
    yield m
    b.close()


def _base_ok(m, key, target):
    status, reason, pose, goal = m[key]
    assert status == SUCCESS, reason
    assert math.hypot(pose[0] - goal[0], pose[1] - goal[1]) <= 0.02
    assert yaw_error(pose[2], goal[2]) <= math.radians(2)
    return pose


def test_move_base_ends_within_2cm_and_2deg_where_the_target_is_reachable(episode):
    spec = episode["spec"]
    for key in ("move_bottle", "move_bed"):
        x, y, yaw = _base_ok(episode, key, None)
        # the footprint is clear of every piece of furniture
        for box in episode["obstacles"]:
            assert box_distance(x, y, box) >= spec.footprint_radius
    x, y, yaw = episode["move_bottle"][2]
    shoulder = np.array([x + spec.shoulder_offset[0] * math.cos(yaw), y + spec.shoulder_offset[0] * math.sin(yaw)])
    bottle = episode["reach_front"][3]
    d = float(np.linalg.norm(bottle[:2] - shoulder))
    r_min, r_max = horizontal_reach(spec, bottle[2])
    assert r_min <= d <= r_max
    facing = math.atan2(bottle[1] - shoulder[1], bottle[0] - shoulder[0])
    assert yaw_error(facing, yaw) < math.radians(25)


def test_open_door_turns_the_hinge_at_least_60_degrees(episode):
    _base_ok(episode, "move_door", None)
    status, reason, angle = episode["open_door"]
    assert status == SUCCESS, reason
    assert angle >= math.radians(60)
    assert episode["door_after"] >= math.radians(60)  # and it stays open while the robot works on


def test_reach_ends_within_1cm_and_5deg_of_the_pose_in_front_of_the_bottle(episode):
    status, reason, (pos, rot), bottle, shoulder = episode["reach_front"]
    assert status == SUCCESS, reason
    # the bottle is inside cabinet1: in front of it is on the cabinet's axis through it, out of its front
    direction = episode["inward"][:2]
    offset = (bottle - pos)[:2]
    assert abs(pos[2] - bottle[2]) <= 0.01
    assert abs(direction[0] * offset[1] - direction[1] * offset[0]) <= 0.01
    assert pos[1] < episode["face_y"] < bottle[1]
    approach = rot[:, 2]
    assert math.degrees(math.acos(np.clip(approach[:2] @ direction, -1, 1))) <= 5 and abs(approach[2]) < 0.09


def test_reach_into_the_grasp_pose_ends_at_the_bottles_centre_without_pushing_it(episode):
    status, reason, (pos, rot), bottle_now, shoulder, bottle_before = episode["reach_center"]
    assert status == SUCCESS, reason
    assert np.linalg.norm(pos - bottle_now) <= 0.01
    assert np.linalg.norm(bottle_now - bottle_before) <= 0.005  # the open fingers slid around it
    # in through the opening, straight along the cabinet's axis
    angle = math.degrees(math.acos(np.clip(rot[:, 2] @ episode["inward"], -1, 1)))
    assert angle <= 5


def test_open_gripper_opens_fully(episode):
    status, reason, width = episode["open"]
    assert status == SUCCESS, reason
    assert width >= 0.095


def test_grasp_then_lift_raises_the_bottle_5cm_between_the_fingers(episode):
    status, reason, contacts = episode["grasp"]
    assert status == SUCCESS, reason
    assert contacts == (True, True)
    status, reason, bottle, (tool, rot), contacts, before = episode["lift"]
    assert status == SUCCESS, reason
    assert bottle[2] - before[2] >= 0.05
    # between the fingers: in the tool frame, within the finger pads across and along
    local = rot.T @ (bottle - tool)
    assert abs(local[1]) < 0.025 and abs(local[0]) < 0.02 and abs(local[2]) < 0.03
    assert contacts == (True, True)


def test_park_pose_is_the_arms_home_configuration(episode):
    status, reason, q = episode["park"]
    assert status == SUCCESS, reason
    assert np.max(np.abs(q - np.array(episode["spec"].home_arm_q))) < 0.01


def test_hand_over_leaves_the_bottle_released_upright_on_the_bed(episode):
    _base_ok(episode, "move_bed", None)
    status, reason, holding, bottle, support = episode["hand_over"]
    assert status == SUCCESS, reason
    assert holding is None and support == BED
    assert bottle[2] == pytest.approx(0.7 + 0.075, abs=0.01)  # standing on the mattress


def test_with_the_door_closed_the_bottle_cannot_be_taken():
    # bottle1 is inside cabinet1 behind door1: reaching in before opening the door is stopped by the door
    b = new_backend()
    try:
        before = b.world.center(BOTTLE)
        face_y = float(b.world.aabb(MAP + "cabinet1")[0][1])
        for name, des in (("move_base", loc("inReachOf", "bottle1")), ("reach", loc("inFrontOf-Generally", "bottle1")),
                          ("open_gripper", {})):
            a = perform(b, name, des)
            assert a.poll() == SUCCESS, (name, a.reason)
        a = perform(b, "reach", loc("inCenterOf", "bottle1"))
        assert a.poll() == FAILURE and "from the target (blocked?)" in a.reason
        tool, _ = b.robot.tool_pose()
        assert tool[1] < face_y  # the hand stayed outside the cabinet
        a = perform(b, "grasp", thing(BOTTLE))
        assert a.poll() == FAILURE and "without touching bottle1" in a.reason and b.holding is None
        assert np.linalg.norm(b.world.center(BOTTLE) - before) < 0.005
        assert b.world.support_of(BOTTLE) == MAP + "cabinet1" and b.world.door_angle(DOOR) < math.radians(5)
    finally:
        b.close()


@pytest.fixture(scope="module")
def fresh():
    b = new_backend()
    yield b
    b.close()


def test_an_unreachable_target_fails_the_reach_with_the_ik_reason(fresh):
    # the bottle is 1.4 m from the robot at its start: beyond the arm's reach
    a = perform(fresh, "reach", loc("inCenterOf", "bottle1"))
    assert a.poll() == FAILURE
    assert "IK did not converge" in a.reason and "cm" in a.reason
    assert fresh.activities == []


def test_grasp_with_nothing_between_the_fingers_fails(fresh):
    a = perform(fresh, "grasp", {})
    assert a.poll() == FAILURE and a.reason == "nothing between the fingers to grasp"
    assert fresh.holding is None


def test_grasping_air_closes_the_gripper_and_fails(fresh):
    # ask for the bottle while it is far away: the fingers close on nothing
    a = perform(fresh, "grasp", thing(BOTTLE))
    assert a.poll() == FAILURE and "holds nothing" in a.reason
    assert fresh.robot.gripper_width() < 0.005 and fresh.holding is None


def test_objects_not_in_the_world_fail_perceive_and_move_base(fresh):
    a = perform(fresh, "perceive", thing(MAP + "cup7"))
    assert a.poll() == FAILURE and a.reason == "object cup7 is not in the world"
    a = perform(fresh, "perceive", thing(BOTTLE))
    assert a.poll() == SUCCESS
    a = perform(fresh, "move_base", loc("inReachOf", "cup7"))
    assert a.poll() == FAILURE and "cup7 is not in the world" in a.reason


def test_an_unknown_primitive_is_refused_with_a_reason(fresh):
    a = fresh.start(PrimitiveRequest("fly", "Fly"))
    assert a.poll() == FAILURE and "fly" in a.reason


def test_stop_halts_a_running_drive_where_it_is(fresh):
    start = fresh.robot.base_pose()
    a = fresh.start(PrimitiveRequest("move_base", "Drive", loc("inReachOf", "bed1")))
    for _ in range(60):  # one second into a drive of several
        fresh.advance()
    assert a.poll() == RUNNING
    a.stop()
    stopped = np.array(fresh.robot.base_pose())
    for _ in range(120):
        fresh.advance()
    assert a.poll() == FAILURE and fresh.activities == []
    assert np.linalg.norm(stopped[:2] - np.array(start[:2])) > 0.05  # it had been moving
    assert np.linalg.norm(np.array(fresh.robot.base_pose())[:2] - stopped[:2]) < 0.05  # and then it stood


@pytest.fixture(scope="module")
def second():
    """Open and close the door, open it again; take the bottle out and set it down on the bed."""
    b = new_backend()
    m = {}
    perform(b, "move_base", loc("inReachOf", "door1"))
    a = perform(b, "open_door", thing(DOOR))
    m["opened"] = (a.poll(), a.reason, b.world.door_angle(DOOR))
    a = perform(b, "close_door", thing(DOOR))
    m["closed"] = (a.poll(), a.reason, b.world.door_angle(DOOR))
    for name, des in (("open_door", thing(DOOR)), ("move_base", loc("inReachOf", "bottle1")),
                      ("reach", loc("inFrontOf-Generally", "bottle1")), ("open_gripper", {}),
                      ("reach", loc("inCenterOf", "bottle1")), ("grasp", thing(BOTTLE)),
                      ("reach", loc("inFrontOf-Generally", "bottle1")), ("reach", loc()),
                      ("move_base", loc("inReachOf", "bed1"))):
        a = perform(b, name, des)
        assert a.poll() == SUCCESS, (name, a.reason)
    picked = b.world.center(BOTTLE)
    a = perform(b, "place", {**thing(BOTTLE), **loc("aboveOf", "bed1")})
    m["place"] = (a.poll(), a.reason, b.holding, picked, b.world.center(BOTTLE), b.world.support_of(BOTTLE), a)
    a = perform(b, "place", loc("aboveOf", "cabinet1"))
    m["place_empty"] = (a.poll(), a.reason)
    yield m
    b.close()


def test_close_door_turns_an_open_door_shut(second):
    status, reason, angle = second["opened"]
    assert status == SUCCESS and angle >= math.radians(60), reason
    status, reason, angle = second["closed"]
    assert status == SUCCESS, reason
    assert angle <= math.radians(5)


def test_place_sets_the_bottle_taken_out_of_the_cabinet_down_on_the_bed(second):
    status, reason, holding, picked, now, support, activity = second["place"]
    assert status == SUCCESS, reason
    assert holding is None and support == BED
    assert np.linalg.norm((now - activity.goal_obj)[:2]) <= 0.03
    assert now[2] == pytest.approx(0.7 + 0.075, abs=0.01)  # standing upright on the mattress


def test_place_with_an_empty_hand_fails(second):
    status, reason = second["place_empty"]
    assert status == FAILURE and reason == "nothing in the gripper to place"


def test_a_side_fact_puts_the_target_beside_the_robot():
    b = new_backend()
    try:
        d = Designator(K + "toLocation", "individual", R + "sidePose",
                       facts=((K + "inReachOf", BOTTLE), (K + "side", R + "right")))
        a = perform(b, "move_base", {"toLocation": (d,)})
        assert a.poll() == SUCCESS, a.reason
        shoulder, bottle = b.shoulder(), b.world.center(BOTTLE)
        x, y, yaw = b.robot.base_pose()
        bearing = math.atan2(bottle[1] - shoulder[1], bottle[0] - shoulder[0])
        assert yaw_error(bearing, yaw - math.pi / 2) < math.radians(25)  # on its right
    finally:
        b.close()


def test_a_primitive_running_past_its_timeout_fails_and_the_robot_stops():
    b = new_backend()
    try:
        a = b.start(PrimitiveRequest("move_base", "Drive", loc("inReachOf", "bed1")))
        a.timeout = 0.5  # simulated seconds; the drive needs several
        while a.poll() == RUNNING and b.time < 5.0:
            b.advance()
        assert a.poll() == FAILURE and a.reason == "timed out after 0.5 s"
        assert b.time == pytest.approx(0.5, abs=0.05)
        here = np.array(b.robot.base_pose())
        for _ in range(120):
            b.advance()
        assert np.linalg.norm(np.array(b.robot.base_pose())[:2] - here[:2]) < 0.05
    finally:
        b.close()


# --- every declared primitive is simulated, or declared unavailable -------------------


def test_every_declared_primitive_is_simulated_or_declared_unavailable():
    from recompile.compiler.primitives import PRIMITIVES
    from recompile.runtime.sim.primitives import implementations

    simulated = implementations()
    for prim in PRIMITIVES:
        if prim.simulated:
            assert "" in simulated.get(prim.name, {}), f"{prim.name} is declared simulated; nothing performs it"
        else:
            assert prim.name not in simulated and prim.unavailable_in_simulation
    assert set(simulated) <= {p.name for p in PRIMITIVES}


def test_every_door_opening_strategy_opens_doors_its_own_way():
    from recompile.runtime.learning.doors import STRATEGIES
    from recompile.runtime.sim.backend import _implementations
    from recompile.runtime.sim.primitives.door import OpenDoor
    from recompile.runtime.sim.primitives.door_learned import CompliantOpenDoor, ModelOpenDoor

    tables = {s: _implementations(s) for s in STRATEGIES}
    assert {s: t["open_door"] for s, t in tables.items()} == \
        {"world": OpenDoor, "compliant": CompliantOpenDoor, "model": ModelOpenDoor}
    assert len({frozenset(t) for t in tables.values()}) == 1  # the same primitives under every strategy


def test_an_activity_registers_only_against_a_declared_simulated_name():
    from recompile.runtime.sim.primitives import simulates

    with pytest.raises(KeyError, match="juggle is not a declared primitive"):
        simulates("juggle")
    with pytest.raises(ValueError, match="pour is declared unavailable in the simulation"):
        simulates("pour")
    with pytest.raises(ValueError, match="already simulated by MoveBase"):
        simulates("move_base")(type("AnotherMoveBase", (), {}))

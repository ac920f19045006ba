"""Designators grounded against the bundled hospital room: bodies and metric poses.

The poses are checked against the geometry PyBullet holds (centres, tops,
footprints), not against constants copied from grounding.py.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pybullet as p
import pytest

from recompile.compiler.diagnostics import Reporter
from recompile.compiler.frontend import load
from recompile.compiler.ir import Designator
from recompile.compiler.semantic_map import read_map, subclass_index
from recompile.runtime.sim.grounding import Grounder, GroundingFailure
from recompile.runtime.sim.world import build_world

ROOT = Path(__file__).resolve().parents[2]
K = "http://knowrob.org/kb/knowrob.owl#"
MAP = "http://www.roboearth.org/kb/map_hospital_room.owl#"
R = "http://example.org/recipe#"


BUNDLED = ROOT / "runtime" / "worlds" / "hospital_room.owl"


def _build(path):
    reporter = Reporter()
    semantic_map = read_map(load(str(path), [], reporter), reporter)
    client = p.connect(p.DIRECT)
    return build_world(semantic_map, client, reporter)


@pytest.fixture(scope="module")
def world():
    """The bundled room: bottle1 inside cabinet1, behind door1."""
    w = _build(BUNDLED)
    yield w
    p.disconnect(physicsClientId=w.client)


@pytest.fixture(scope="module")
def on_top(tmp_path_factory):
    """The bundled room with bottle1 standing on cabinet1's top instead (as in the corpus map)."""
    text = BUNDLED.read_text()
    assert text.count(">0.5151<") == 1
    path = tmp_path_factory.mktemp("world") / "on_top.owl"
    path.write_text(text.replace(">0.5151<", ">0.8751<"))
    w = _build(path)
    assert w.container_at(w.center(MAP + "bottle1")) is None
    yield w
    p.disconnect(physicsClientId=w.client)


def obj(value, kind="individual", role="objectActedOn"):
    return {role: (Designator(K + role, kind, value),)}


def place(name, relation=None, target=None):
    facts = ((K + relation, MAP + target),) if relation else ()
    return Designator(K + "toLocation", "individual", R + name, types=(K + "Point3D",), facts=facts)


SHOULDER = np.array([0.9, 0.2, 0.97])  # a shoulder in front of cabinet1, facing it


def test_an_individual_resolves_to_its_body(world):
    g = Grounder(world)
    assert g.object(obj(MAP + "bottle1")) == MAP + "bottle1"


def test_a_class_resolves_to_an_instance_in_the_world(world):
    g = Grounder(world)
    assert g.object(obj(K + "DrinkingBottle", "class")) == MAP + "bottle1"
    # the nearest of several instances
    near_bed = np.array([0.9, -2.9, 0.0])
    assert g.object(obj(K + "Cabinet-PieceOfFurniture", "class"), near=near_bed) == MAP + "cabinet2"
    assert g.object(obj(K + "Cabinet-PieceOfFurniture", "class"), near=SHOULDER) == MAP + "cabinet1"


def test_a_superclass_resolves_through_the_recipes_subclasses(world):
    from rdflib import RDFS, Graph, URIRef

    graph = Graph()
    graph.add((URIRef(K + "DrinkingBottle"), RDFS.subClassOf, URIRef(K + "Bottle")))
    graph.add((URIRef(K + "Bottle"), RDFS.subClassOf, URIRef(K + "Container")))
    g = Grounder(world, subclass_index(graph))
    assert g.object(obj(K + "Container", "class")) == MAP + "bottle1"
    with pytest.raises(GroundingFailure, match="no Container in the world"):
        Grounder(world).object(obj(K + "Container", "class"))


def test_an_object_not_in_the_world_is_a_failure_with_its_name(world):
    with pytest.raises(GroundingFailure, match="object cup7 is not in the world"):
        Grounder(world).object(obj(MAP + "cup7"))
    with pytest.raises(GroundingFailure, match="cup7 is not in the world"):
        Grounder(world).hand_target(place("pose", "inCenterOf", "cup7"), SHOULDER, {})


def test_in_center_of_is_the_objects_centre_approached_from_the_shoulder(on_top):
    world = on_top
    t = Grounder(world).hand_target(place("grasp", "inCenterOf", "bottle1"), SHOULDER, {})
    centre = world.center(MAP + "bottle1")
    assert np.allclose(t.position, centre)
    expected = (centre - SHOULDER)[:2] / np.linalg.norm((centre - SHOULDER)[:2])
    assert np.allclose(t.approach[:2], expected) and t.approach[2] == 0.0


def _cabinet_axis(world):
    """cabinet1's inward axis (minus its front normal) and the y of its front face (it faces -y)."""
    cab = MAP + "cabinet1"
    return -world.bodies[cab].front, float(world.aabb(cab)[0][1])


def test_inside_a_cabinet_the_grasp_pose_is_approached_straight_in_along_its_axis(world):
    centre = world.center(MAP + "bottle1")
    inward, face_y = _cabinet_axis(world)
    assert world.container_at(centre) == MAP + "cabinet1" and centre[1] > face_y  # behind the front
    # whatever the shoulder's bearing, the hand points into the cabinet
    for shoulder in (SHOULDER, np.array([1.8, 0.1, 0.97])):
        t = Grounder(world).hand_target(place("grasp", "inCenterOf", "bottle1"), shoulder, {})
        assert np.allclose(t.position, centre) and np.allclose(t.approach, inward)
        # it enters through the opening: first the pre-grasp pose out before the front
        assert t.via is not None and t.via[1] < face_y and np.allclose(t.via[[0, 2]], centre[[0, 2]])


def test_inside_a_cabinet_in_front_of_is_out_of_its_front_on_its_axis(world):
    centre = world.center(MAP + "bottle1")
    inward, face_y = _cabinet_axis(world)
    t = Grounder(world).hand_target(place("pre", "inFrontOf-Generally", "bottle1"), SHOULDER, {})
    assert np.allclose(t.approach, inward)
    assert t.position[0] == pytest.approx(centre[0]) and t.position[2] == pytest.approx(centre[2])
    assert t.position[1] <= face_y - 0.05  # outside the cabinet: the fingers clear the panels
    assert t.via[1] < t.position[1]


def test_in_front_of_is_before_the_object_on_the_line_from_the_shoulder(on_top):
    world = on_top
    centre = world.center(MAP + "bottle1")
    t = Grounder(world).hand_target(place("pre", "inFrontOf-Generally", "bottle1"), SHOULDER, {})
    assert t.position[2] == pytest.approx(centre[2])
    gap = np.linalg.norm((centre - t.position)[:2])
    assert 0.10 < gap < 0.16  # clear of the bottle with open fingers, near enough to reach in straight
    # the pose lies between the shoulder and the bottle
    assert np.linalg.norm((t.position - SHOULDER)[:2]) < np.linalg.norm((centre - SHOULDER)[:2])


def test_above_a_bed_is_over_its_top_near_the_robot_inside_the_edge(world):
    shoulder = np.array([0.9, -0.3, 0.97])  # beside the bed's head end
    t = Grounder(world).hand_target(place("handover", "aboveOf", "bed1"), shoulder, {})
    lo, hi = world.aabb(MAP + "bed1")
    assert t.position[2] == pytest.approx(hi[2] + 0.15)
    assert lo[0] + 0.14 < t.position[0] < hi[0] - 0.14 and lo[1] + 0.14 < t.position[1] < hi[1] - 0.14
    # the nearest such point: no deeper into the bed than the inset
    assert t.position[1] == pytest.approx(hi[1] - 0.15)


def test_holding_an_object_lowers_above_to_set_it_down(world):
    shoulder = np.array([0.9, -0.3, 0.97])
    t = Grounder(world).hand_target(place("handover", "aboveOf", "bed1"), shoulder, {}, held_height=0.15)
    assert t.position[2] == pytest.approx(world.top(MAP + "bed1") + 0.04 + 0.075)


def test_to_the_side_of_is_beside_the_object_on_the_requested_side(world):
    centre = world.center(MAP + "bottle1")
    g = Grounder(world)
    right = g.hand_target(place("side", "toTheSideOf", "bottle1"), SHOULDER, {})
    left = g.hand_target(place("side", "toTheSideOf", "bottle1"), SHOULDER, {}, {"side": "left"})
    approach = right.approach

    def lateral(pos):  # > 0: left of the approach direction
        d = pos - centre
        return float(approach[0] * d[1] - approach[1] * d[0])
    assert lateral(right.position) < -0.1 and lateral(left.position) > 0.1


def test_a_pose_without_relation_is_the_park_pose_and_unknown_relations_fail(world):
    g = Grounder(world)
    assert g.hand_target(place("parkingpose"), SHOULDER, {}).park
    odd = Designator(K + "toLocation", "individual", R + "p", facts=((K + "insideOf", MAP + "bed1"),))
    with pytest.raises(GroundingFailure, match="no spatial relation this robot understands"):
        g.hand_target(odd, SHOULDER, {})
    with pytest.raises(GroundingFailure, match="a base pose needs a relation"):
        g.reach_goal(place("nowhere"), SHOULDER[:2], {})


def test_poses_relative_to_a_held_object_use_where_it_was_picked_up(on_top, world):
    g = Grounder(on_top)
    picked = on_top.center(MAP + "bottle1")
    t = g.hand_target(place("pre", "inFrontOf-Generally", "bottle1"), SHOULDER, {MAP + "bottle1": picked})
    assert t.position[2] > picked[2] + 0.05  # lifted clear of the cabinet's top
    assert np.linalg.norm((t.position - picked)[:2]) == pytest.approx(0.125, abs=1e-6)
    # picked up inside the cabinet: lifted off its floor and drawn out of its front, straight
    picked = world.center(MAP + "bottle1")
    inward, face_y = _cabinet_axis(world)
    t = Grounder(world).hand_target(place("pre", "inFrontOf-Generally", "bottle1"), SHOULDER,
                                    {MAP + "bottle1": picked})
    assert t.position[2] > picked[2] + 0.05 and t.position[1] < face_y and np.allclose(t.approach, inward)


def test_in_reach_of_a_door_asks_for_the_handles_whole_arc(world):
    goal = Grounder(world).reach_goal(place("at-door", "inReachOf", "door1"), np.zeros(2), {})
    door = MAP + "door1"
    handle = world.handle_point(door, 0.0)
    positions = [c[0] for c in goal.checks]
    assert any(np.allclose(pos, handle) for pos in positions)
    assert any(np.allclose(pos, world.handle_point(door, math.radians(60))) for pos in positions)
    # the cabinet itself names the same door
    goal2 = Grounder(world).reach_goal(place("at-cab", "inReachOf", "cabinet1"), np.zeros(2), {})
    assert np.allclose(goal.point, goal2.point)


def test_in_reach_of_an_object_is_its_centre(on_top):
    goal = Grounder(on_top).reach_goal(place("g", "inReachOf", "bottle1"), np.zeros(2), {})
    assert np.allclose(goal.point, on_top.center(MAP + "bottle1")) and goal.checks == ()


def test_in_reach_of_an_object_in_a_cabinet_asks_for_the_straight_way_in(world):
    centre = world.center(MAP + "bottle1")
    inward, face_y = _cabinet_axis(world)
    goal = Grounder(world).reach_goal(place("g", "inReachOf", "bottle1"), np.zeros(2), {})
    assert np.allclose(goal.point, centre)
    points = [c[0] for c in goal.checks]
    assert all(np.allclose(c[1], inward) for c in goal.checks)
    assert points[0][1] < face_y and np.allclose(points[-1], centre)  # from out before the front to the bottle

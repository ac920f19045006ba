"""The world built from semantic maps: what PyBullet ends up holding, measured in PyBullet.

The corpus's own map (map_hospital_room.owl), the IAS kitchen
(environment_map.owl, 22 doors) and the bundled hospital room are built;
bad maps are diagnostics with a location and exit status 1.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pybullet as p
import pytest

from recompile.compiler.diagnostics import Abort, Reporter
from recompile.compiler.frontend import load
from recompile.compiler.semantic_map import read_map
from recompile.runtime.sim.world import build_world

ROOT = Path(__file__).resolve().parents[2]
BUNDLED = ROOT / "runtime" / "worlds" / "hospital_room.owl"
MAP = "http://www.roboearth.org/kb/map_hospital_room.owl#"
OWL = ("roboearth", "re_ontology", "owl")


def build(path):
    reporter = Reporter(verbose=True)
    semantic_map = read_map(load(str(path), [], reporter), reporter)
    client = p.connect(p.DIRECT)
    p.setGravity(0, 0, -9.81, physicsClientId=client)
    p.createMultiBody(0, p.createCollisionShape(p.GEOM_PLANE, physicsClientId=client), physicsClientId=client)
    world = build_world(semantic_map, client, reporter)
    return world, reporter


def settle(world, seconds=2.0):
    for _ in range(int(seconds * 240)):
        p.stepSimulation(physicsClientId=world.client)


@pytest.fixture(scope="module")
def corpus_world(corpus):
    world, reporter = build(corpus.joinpath(*OWL, "map_hospital_room.owl"))
    yield world, reporter
    p.disconnect(physicsClientId=world.client)


@pytest.fixture(scope="module")
def bundled_world():
    world, reporter = build(BUNDLED)
    yield world, reporter
    p.disconnect(physicsClientId=world.client)


def test_corpus_map_objects_become_bodies_of_their_kind(corpus_world):
    world, _ = corpus_world
    kinds = {b.name: (b.kind, b.shape) for b in world.bodies.values()}
    assert kinds == {"bed1": ("furniture", "box"), "cabinet1": ("furniture", "box"),
                     "cabinet2": ("furniture", "box"), "bottle1": ("object", "cylinder"),
                     "door1": ("door", "box")}
    lo, hi = world.aabb(MAP + "bed1")
    # widthOfObject 0.95 along the bed's y, which the pose turns onto the world's x
    assert hi[0] - lo[0] == pytest.approx(0.95, abs=1e-3)
    assert hi[1] - lo[1] == pytest.approx(2.25, abs=1e-3)


def test_corpus_bed_is_lowered_to_the_floor_with_a_note(corpus_world):
    world, reporter = corpus_world
    lo, hi = world.aabb(MAP + "bed1")
    assert lo[2] == pytest.approx(0.0, abs=1e-3) and hi[2] == pytest.approx(0.7, abs=1e-3)
    notes = [d for d in reporter.diagnostics if d.code == "N0701"]
    assert len(notes) == 1 and "bed1" in notes[0].message
    assert notes[0].span.path.endswith("map_hospital_room.owl") and notes[0].span.line == 211


def test_corpus_bottle_stands_on_the_cabinet_and_stays_there(corpus_world):
    world, _ = corpus_world
    bottle, cabinet = MAP + "bottle1", MAP + "cabinet1"
    before = world.center(bottle)
    settle(world)
    after = world.center(bottle)
    lo, hi = world.aabb(bottle)
    clo, chi = world.aabb(cabinet)
    assert lo[2] == pytest.approx(chi[2], abs=3e-3)  # its bottom on the cabinet's top
    assert clo[0] <= lo[0] and hi[0] <= chi[0] and clo[1] <= lo[1] and hi[1] <= chi[1]
    assert np.linalg.norm(after - before) < 2e-3  # it did not tip over or slide off
    assert world.support_of(bottle) == cabinet


def test_corpus_door_is_a_revolute_joint_on_the_cabinet_that_opens_outwards(corpus_world):
    world, _ = corpus_world
    door = MAP + "door1"
    assert world.door_of(MAP + "cabinet1") == door and world.door_angle(door) == pytest.approx(0.0, abs=1e-4)
    body = world.bodies[door]
    p.resetJointState(body.body_id, body.link, math.radians(80), physicsClientId=world.client)
    handle = world.handle_point(door)
    # cabinet1 faces the world's -y (its x axis is (0, -1)): an opened door's handle is out in front of it
    assert handle[1] < world.aabb(MAP + "cabinet1")[0][1] - 0.15
    hinge, _ = world.hinge_frame(door)
    assert np.linalg.norm((handle - hinge)[:2]) == pytest.approx(np.linalg.norm((world.handle_point(door, 0.0) - hinge)[:2]), abs=1e-6)
    p.resetJointState(body.body_id, body.link, 0.0, physicsClientId=world.client)


def test_door_stays_shut_under_gravity(bundled_world):
    world, _ = bundled_world
    settle(world, 1.0)
    for door in ("door1", "door2"):
        assert abs(world.door_angle(MAP + door)) < 1e-3


def test_bundled_world_has_the_corpus_maps_individuals_and_needs_no_corrections(bundled_world, corpus):
    world, reporter = bundled_world
    assert {d.code for d in reporter.diagnostics} == set()
    corpus_map = read_map(load(str(corpus.joinpath(*OWL, "map_hospital_room.owl")), [], Reporter()), Reporter())
    posed = {o.iri for o in corpus_map.objects if o.pose is not None}
    assert posed <= set(world.bodies)
    for o in corpus_map.objects:
        # cabinet1 and its door are sized to hold the bottle inside, reachable through the opening
        if o.iri in world.bodies and o.name not in ("door1", "cabinet1"):
            assert world.bodies[o.iri].size == pytest.approx(o.size)
    assert set(world.doors) == {MAP + "cabinet1", MAP + "cabinet2"}


def test_the_world_description_is_plain_data_with_the_maps_class_ancestry(tmp_path):
    """What the compiler side hands the runtime: strings, numbers and tuples, no RDF terms."""
    k = "http://knowrob.org/kb/knowrob.owl#"
    text = BUNDLED.read_text(encoding="utf-8").replace("</rdf:RDF>", f"""
    <owl:Class rdf:about="{k}DrinkingBottle"><rdfs:subClassOf rdf:resource="{k}Bottle"/></owl:Class>
    <owl:Class rdf:about="{k}Bottle"><rdfs:subClassOf rdf:resource="{k}Container"/></owl:Class>
</rdf:RDF>""")
    path = tmp_path / "room.owl"
    path.write_text(text, encoding="utf-8")
    reporter = Reporter()
    world = read_map(load(str(path), [], reporter), reporter)
    assert world.subclasses[k + "Container"] == {k + "Bottle", k + "DrinkingBottle"}
    own = {t for o in world.objects for t in o.types}
    assert world.object_classes() == tuple(sorted(own | {k + "Bottle", k + "Container"}))  # and their superclasses
    for o in world.objects:
        assert type(o.iri) is str and all(type(t) is str for t in o.types + o.parts)
        assert all(type(v) is float for v in o.size + sum(o.pose or (), ()))
    assert all(type(c) is str and all(type(s) is str for s in subs) for c, subs in world.subclasses.items())


def test_kitchen_map_builds_every_door_on_its_furniture(corpus):
    world, reporter = build(corpus.joinpath(*OWL, "environment_map.owl"))
    try:
        doors = [b for b in world.bodies.values() if b.kind == "door"]
        assert len(doors) == 22
        assert all(world.bodies[d.carrier].kind == "furniture" for d in doors)
        # wall cupboards stay on the wall, only near-floor furniture is lowered
        assert world.aabb("http://www.roboearth.org/kb/environment_map.owl#cupboard0")[0][2] > 1.5
        assert not reporter.has_errors
    finally:
        p.disconnect(physicsClientId=world.client)


def test_building_twice_gives_the_same_scene():
    a, _ = build(BUNDLED)
    b, _ = build(BUNDLED)
    try:
        sa, sb = a.state(), b.state()
        assert [k for k, _ in sa] == [k for k, _ in sb]
        for (_, va), (_, vb) in zip(sa, sb):
            assert np.allclose(va, vb, atol=1e-12)
        assert a.obstacles() == b.obstacles()
    finally:
        p.disconnect(physicsClientId=a.client)
        p.disconnect(physicsClientId=b.client)


BAD_MATRIX = """<?xml version="1.0"?>
<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#"
         xmlns:knowrob="http://knowrob.org/kb/knowrob.owl#"
         xml:base="http://example.org/room.owl">
  <knowrob:Bed-PieceOfFurniture rdf:about="#bed1">
    <knowrob:widthOfObject>0.9</knowrob:widthOfObject>
  </knowrob:Bed-PieceOfFurniture>
  <knowrob:SemanticMapPerception rdf:about="#p1">
    <knowrob:objectActedOn rdf:resource="#bed1"/>
    <knowrob:eventOccursAt rdf:resource="#m1"/>
  </knowrob:SemanticMapPerception>
  <knowrob:RotationMatrix3D rdf:about="#m1">
    <knowrob:m00>1.0</knowrob:m00>
  </knowrob:RotationMatrix3D>
</rdf:RDF>
"""


def test_a_pose_matrix_with_missing_entries_is_an_error_at_the_matrix(tmp_path):
    path = tmp_path / "room.owl"
    path.write_text(BAD_MATRIX)
    reporter = Reporter()
    with pytest.raises(Abort):
        read_map(load(str(path), [], reporter), reporter)
    [error] = reporter.errors()
    assert error.code == "E0703" and "m01" in error.message and "bed1" in error.message
    assert error.span.line == 12  # the RotationMatrix3D's line


def test_a_file_that_is_no_map_fails_the_run_with_a_located_error(cli, tmp_path):
    path = tmp_path / "empty.owl"
    path.write_text(BAD_MATRIX.replace("<knowrob:eventOccursAt rdf:resource=\"#m1\"/>", ""))
    result = cli(str(ROOT / "recipes" / "serve_a_drink.owl"), "--run", "--world", str(path))
    assert result.status == 1
    assert f"{path}:1:1: error: not a semantic environment map" in result.err
    assert "Traceback" not in result.err + result.out


def test_a_missing_world_file_is_exit_1_without_traceback(cli, tmp_path):
    result = cli(str(ROOT / "recipes" / "serve_a_drink.owl"), "--run", "--world", str(tmp_path / "nope.owl"))
    assert result.status == 1 and "error:" in result.err and "Traceback" not in result.err


def _ray(world, start, end):
    """The name of the body (a door: its link) the ray start -> end hits first, or None."""
    body_id, link = p.rayTest(list(start), list(end), physicsClientId=world.client)[0][:2]
    return next((b.name for b in world.bodies.values() if (b.body_id, b.link) == (body_id, link)), None)


def test_a_cabinet_is_a_hollow_box_holding_the_bottle_behind_its_door(bundled_world):
    world, _ = bundled_world
    bottle, cabinet, door = MAP + "bottle1", MAP + "cabinet1", MAP + "door1"
    settle(world, 1.0)
    centre = world.center(bottle)
    lo, hi = world.aabb(cabinet)
    assert world.container_at(centre) == cabinet and world.support_of(bottle) == cabinet
    assert np.all(lo < world.aabb(bottle)[0]) and np.all(world.aabb(bottle)[1] < hi)  # wholly inside
    # it stands on the compartment's floor (a shelf at the opening's lower edge), not on the bottom
    floor = world.floor_under(cabinet, centre)
    assert floor > lo[2] + 0.3 and world.aabb(bottle)[0][2] == pytest.approx(floor, abs=3e-3)
    # from in front (cabinet1 faces -y), the closed door hides it; from above, the top; from the side, a side
    front = np.array([centre[0], lo[1] - 0.5, centre[2]])
    assert _ray(world, front, centre) == "door1"
    assert _ray(world, [centre[0], centre[1], hi[2] + 0.5], centre) == "cabinet1"
    assert _ray(world, [hi[0] + 0.5, centre[1], centre[2]], centre) == "cabinet1"
    body = world.bodies[door]
    try:  # the door open: the way in is free, straight to the bottle
        p.resetJointState(body.body_id, body.link, math.radians(70), physicsClientId=world.client)
        assert _ray(world, front, centre) == "bottle1"
    finally:
        p.resetJointState(body.body_id, body.link, 0.0, physicsClientId=world.client)


def test_an_object_inside_a_cabinet_stands_in_the_compartment_behind_its_door(corpus):
    # the corpus's IKEA Expedit shelf keeps its bottle behind door1
    world, reporter = build(corpus.joinpath(*OWL, "ias_hospital_room.owl"))
    try:
        ns = "http://knowrob.org/kb/ias_hospital_room.owl#"
        bottle, cabinet = ns + "bottle1", ns + "cabinet1"
        assert not [d for d in reporter.diagnostics if d.code == "W0703"]
        settle(world, 1.0)
        assert world.container_at(world.center(bottle)) == cabinet and world.support_of(bottle) == cabinet
        door_lo, door_hi = world.aabb(ns + "door1")
        assert door_lo[2] < world.aabb(bottle)[0][2] < world.aabb(bottle)[1][2] < door_hi[2]  # behind the door
    finally:
        p.disconnect(physicsClientId=world.client)


def test_an_object_inside_a_solid_box_is_put_on_top_with_a_warning(corpus, tmp_path):
    # the same shelf without its door is built solid
    text = corpus.joinpath(*OWL, "ias_hospital_room.owl").read_text()
    path = tmp_path / "no_door.owl"
    path.write_text(text.replace('<knowrob:properPhysicalParts rdf:resource="&ias_map;door1"/>', ""))
    world, reporter = build(path)
    try:
        ns = "http://ias.cs.tum.edu/kb/ias_hospital_room.owl#".replace("http://ias.cs.tum.edu/kb/", "http://knowrob.org/kb/")
        bottle, cabinet = ns + "bottle1", ns + "cabinet1"
        [warning] = [d for d in reporter.diagnostics if d.code == "W0703"]
        assert "bottle1 is inside cabinet1" in warning.message and warning.span.line == 306
        settle(world, 1.0)
        assert world.support_of(bottle) == cabinet
        assert world.aabb(bottle)[0][2] == pytest.approx(world.top(cabinet), abs=3e-3)
    finally:
        p.disconnect(physicsClientId=world.client)

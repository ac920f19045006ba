"""runtime/worlds: which map a run uses, and the recipe objects a map lacks."""
from __future__ import annotations

import os
import shutil

from recompile.compiler.diagnostics import Abort, Reporter
from recompile.compiler.frontend import load
from recompile.compiler.semantic_map import read_map
from recompile.compiler.world_choice import choose_world, missing_objects, recipe_objects
from recompile.runtime.worlds import DEFAULT_WORLD
from recompile.session import Options, Session

RECIPE = """Prefix: : <http://example.org/visit#>
Prefix: knowrob: <http://knowrob.org/kb/knowrob.owl#>
Prefix: map: <http://www.roboearth.org/kb/map_hospital_room.owl#>

Ontology: <http://example.org/visit>

Individual: :nearBed
    Types: knowrob:Point2D
    Facts: knowrob:inReachOf map:bed1

Individual: :myHand
    Types: knowrob:HolderGripper

Class: :GoToBed
    SubClassOf:
        knowrob:Translation-LocationChange,
        knowrob:toLocation value :nearBed,
        knowrob:objectActedOn value :myHand

Class: :VisitBed
    SubClassOf:
        knowrob:subAction some :GoToBed
"""
MAP = "http://www.roboearth.org/kb/map_hospital_room.owl#"


def recipe_in(folder):
    path = folder / "visit.owl"
    path.write_text(RECIPE)
    return str(path), Session(Options.of(str(path)), Reporter()).recipe


def test_the_recipes_objects_are_the_map_individuals_it_acts_on_or_locates_by(tmp_path):
    _, recipe = recipe_in(tmp_path)
    assert list(recipe_objects(recipe)) == [MAP + "bed1"]  # not its own :myHand


def test_the_map_beside_the_recipe_is_chosen_and_said_why(tmp_path):
    shutil.copy(DEFAULT_WORLD, tmp_path / "map_hospital_room.owl")
    path, recipe = recipe_in(tmp_path)
    choice = choose_world(None, recipe, path, [], default=str(DEFAULT_WORLD))
    assert os.path.samefile(choice.path, tmp_path / "map_hospital_room.owl")
    assert choice.reason == ("the map of the recipe's objects bed1 "
                             "(<http://www.roboearth.org/kb/map_hospital_room.owl>); --world MAP runs elsewhere")
    assert choose_world("other.owl", recipe, path, [], default=str(DEFAULT_WORLD)).path == "other.owl"  # --world decides


def test_a_file_of_that_name_that_is_no_map_is_not_chosen(tmp_path):
    (tmp_path / "map_hospital_room.owl").write_text("Ontology: <http://www.roboearth.org/kb/map_hospital_room.owl>\n")
    path, recipe = recipe_in(tmp_path)
    choice = choose_world(None, recipe, path, [], default=str(DEFAULT_WORLD))
    assert (choice.path, choice.reason) == (str(DEFAULT_WORLD), None)


def test_missing_objects_are_those_the_map_does_not_pose(tmp_path):
    path, recipe = recipe_in(tmp_path)
    reporter = Reporter()
    world = read_map(load(str(DEFAULT_WORLD), [], reporter), reporter)
    assert missing_objects(recipe, world) == []
    (tmp_path / "visit.owl").write_text(RECIPE.replace("map:bed1", "map:bed7"))
    recipe = Session(Options.of(path), Reporter()).recipe
    [(iri, span)] = missing_objects(recipe, world)
    assert iri == MAP + "bed7" and span.path == path


# --- binding the recipe's objects to another room's bodies (world.bind_object) ---------

from recompile.compiler.world import MapObject, SemanticMap, bind_object  # noqa: E402
from recompile.compiler.world_choice import check_objects  # noqa: E402

K = "http://knowrob.org/kb/knowrob.owl#"
RE = "http://www.roboearth.org/kb/roboearth.owl#"
ROOM = "http://knowrob.org/kb/ias_hospital_room.owl#"
POSE = ((1.0, 0.0, 0.0, 0.0), (0.0, 1.0, 0.0, 0.0), (0.0, 0.0, 1.0, 0.5), (0.0, 0.0, 0.0, 1.0))


def room(*objects, subclasses=None):
    return SemanticMap("room.owl", None, tuple(MapObject(ROOM + n, (t,), (0.5, 0.5, 0.5), POSE) for n, t in objects),
                       {K + "Door": frozenset({RE + "IkeaExpeditDoor1"})} if subclasses is None else subclasses)


def test_an_object_binds_to_the_body_of_the_same_name_when_its_class_agrees():
    b = bind_object(MAP + "door1", (K + "Door",), room(("door1", RE + "IkeaExpeditDoor1")), {})
    assert (b.body, b.rule) == (ROOM + "door1", "same name")


def test_a_disagreeing_class_keeps_the_name_from_binding_and_the_class_decides():
    world = room(("door1", K + "Bed-PieceOfFurniture"), ("door7", RE + "IkeaExpeditDoor1"))
    b = bind_object(MAP + "door1", (K + "Door",), world, {})
    assert (b.body, b.rule) == (ROOM + "door7", "class")
    assert "not a Door" in b.why[0]


def test_an_ambiguous_class_or_an_unknown_superclass_does_not_bind():
    world = room(("door7", RE + "IkeaExpeditDoor1"), ("door8", RE + "IkeaExpeditDoor1"))
    b = bind_object(MAP + "door1", (K + "Door",), world, {})
    assert b.body is None and "the map has 2 of Door (door7, door8)" in b.why[-1]
    lone = room(("door1", RE + "IkeaExpeditDoor1"), subclasses={})  # nothing says it is a Door
    assert bind_object(MAP + "door1", (K + "Door",), lone, {}).body is None


def test_check_objects_binds_by_name_with_a_note_and_refuses_with_why(tmp_path):
    path, recipe = recipe_in(tmp_path)
    reporter = Reporter(verbose=True)
    world = check_objects(recipe, room(("bed1", K + "Bed-PieceOfFurniture")), reporter,
                          {MAP + "bed1": (K + "Bed-PieceOfFurniture",)}, prefixes={MAP: "map"})
    assert world.bindings[MAP + "bed1"].body == ROOM + "bed1"
    [note] = [d for d in reporter.diagnostics if d.code == "N0741"]
    assert note.message == "map:bed1 is bed1 of room.owl (same name, a Bed-PieceOfFurniture)"
    reporter = Reporter()
    try:
        check_objects(recipe, room(("bed1", K + "Cupboard")), reporter, {MAP + "bed1": (K + "Bed-PieceOfFurniture",)})
        raise AssertionError("a cupboard is no bed")
    except Abort:
        pass
    [error] = reporter.errors()
    assert error.code == "E0707" and any("is a Cupboard, not a Bed-PieceOfFurniture" in n for n in error.notes)

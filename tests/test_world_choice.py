"""runtime/worlds: which map a run uses, and the recipe objects a map lacks."""
from __future__ import annotations

import os
import shutil

from recompile.compiler.diagnostics import Reporter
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
    return str(path), Session(Options(path=str(path)), Reporter()).recipe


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
    recipe = Session(Options(path=path), Reporter()).recipe
    [(iri, span)] = missing_objects(recipe, world)
    assert iri == MAP + "bed7" and span.path == path

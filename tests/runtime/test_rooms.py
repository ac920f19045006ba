"""The corpus's two hospital rooms (ias_hospital_room.owl, fmi_hospital_room.owl): the
bundled recipe's objects bound to their bodies, the class table applied alike in both."""
from __future__ import annotations

import numpy as np
import pybullet as p
import pytest

from recompile.compiler.diagnostics import Reporter
from recompile.compiler.ir import Designator
from recompile.runner import _bound_world
from recompile.compiler.world_choice import check_objects
from recompile.runtime.sim.grounding import Grounder
from recompile.runtime.sim.world import build_world
from recompile.session import Options, Session
from support import ROOT

pytestmark = pytest.mark.slow  # whole simulated runs in the corpus's rooms

MAPS = ROOT / "recipes" / "corpus"  # the corpus's two hospital maps, as the package ships them

K = "http://knowrob.org/kb/knowrob.owl#"
MAP = "http://www.roboearth.org/kb/map_hospital_room.owl#"
RECIPE = str(ROOT / "recipes" / "serve_a_drink.owl")


def _room(name):
    path = MAPS / f"{name}_hospital_room.owl"
    reporter = Reporter(verbose=True)
    session = Session(Options.of(RECIPE, world=str(path), run=True), reporter)
    semantic_map = _bound_world(session, check_objects)
    client = p.connect(p.DIRECT)
    return build_world(semantic_map, client, reporter), reporter


@pytest.fixture(scope="module", params=["ias", "fmi"])
def room(request):
    world, reporter = _room(request.param)
    yield request.param, world, reporter
    p.disconnect(physicsClientId=world.client)


def test_the_recipes_objects_bind_by_name_in_both_rooms(room):
    name, world, reporter = room
    notes = sorted(d.message.split(" of ")[0] for d in reporter.diagnostics if d.code == "N0741")
    assert notes == ["map:bed1 is bed1", "map:bottle1 is bottle1", "map:door1 is door1"]
    grounder = Grounder(world, world.map.subclasses)
    door = grounder.object({"objectActedOn": (Designator(K + "objectActedOn", "individual", MAP + "door1"),)})
    assert door.endswith(f"{name}_hospital_room.owl#door1") and world.bodies[door].kind == "door"
    where = Designator(K + "toLocation", "individual", "x", facts=((K + "aboveOf", MAP + "bed1"),))
    assert grounder.reference(where)[1].endswith(f"{name}_hospital_room.owl#bed1")


def test_the_class_table_hinges_the_door_alike_in_both_rooms(room):
    _, world, reporter = room
    door = next(iri for iri in world.doors.values())
    cabinet = world.bodies[door].carrier
    pos, _ = world.pose(cabinet)
    rot = world.bodies[cabinet].rotation
    hinge = rot.T @ (world.hinge_frame(door)[0] - pos)
    handle = rot.T @ (world.handle_point(door) - pos)
    # A column of IkeaExpedit2x4's 2 x 4 (IAS: the right, FMI: the left), third row: hinged at
    # its edge towards the cabinet's middle, the handle 5 cm from the free edge, on the front (+x).
    side = np.sign(handle[1])
    assert side * hinge[1] == pytest.approx(0.1975 - 0.165, abs=0.005)
    assert side * handle[1] == pytest.approx(0.1975 + 0.165 - 0.05, abs=0.01) and handle[0] > 0.19
    assert hinge[2] == pytest.approx(0.186, abs=0.01)
    assert world.bodies[door].size[0] == pytest.approx(0.018)  # IkeaExpeditDoor1's panel
    assert any(d.code == "N0745" and "row 3 of 4" in d.message for d in reporter.diagnostics)


def test_the_bottle_stands_in_the_compartment_behind_the_door_in_both_rooms(room):
    _, world, reporter = room
    bottle = next(iri for iri in world.bodies if iri.endswith("#bottle1"))
    cabinet = world.container_at(world.center(bottle))
    assert cabinet is not None and world.doors[cabinet]
    assert world.bodies[bottle].size[2] == pytest.approx(0.2)  # the DrinkingBottle's (IAS gives none)
    assert any(d.code == "N0746" for d in reporter.diagnostics)
    start = np.array(world.start_pose(0.3)[:2])  # in the room, in front of the cabinet
    assert float((start - world.pose(cabinet)[0][:2]) @ world.bodies[cabinet].front[:2]) > 0.5


@pytest.mark.parametrize("name", [
    pytest.param("ias", marks=pytest.mark.xfail(strict=True, reason="IAS: open_door stops at 59 degrees "
                                                                    "(see docs/simulation.md)")),
    # FMI: the bottle stands in the middle of the door's compartment (not against its wall)
    "fmi"])
def test_the_serve_a_drink_recipe_runs_in_each_room(name):
    from support import run_cli

    path = MAPS / f"{name}_hospital_room.owl"
    result = run_cli(RECIPE, "--run", "--world", str(path))
    assert result.status == 0 and "success: ServeADrink" in result.out

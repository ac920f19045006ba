"""The experiment's two runs, through the public pieces only: a Session for the
bundled recipe with the room's map and the robot's URDF, the world bound as the runner binds
it, `make_backend(..., door_opening=...)` and `run_tree`.

Robot 1 (the PR2-like) serves the drink in room 3001 (IAS) opening the cabinet's door
compliantly; the hinge it learns is compared with the simulated joint (2 cm, 5 degrees), written
relative to the cabinet (articulation_ttl), read back (articulation_models) and given to robot 2
(the Amigo-like) in room 03.07.011 (FMI), placed where FMI's cabinet stands. Both must end
with the bottle let go over the bed: FMI's door closes the compartment the class says
(oc:doorCompartment, N0745), so the hinge learned on IAS's cabinet fits it. A model with the
hinge mirrored to the handle's other side must make robot 2 stop, saying where that hinge is.
"""
from __future__ import annotations

import io
import dataclasses
import math
import time

import numpy as np
import pytest

from recompile.compiler.diagnostics import Reporter
from recompile.compiler.emit.articulation import articulation_models, articulation_ttl, learned_hinge
from recompile.compiler.frontend import load
from recompile.compiler.object_reader import read_models
from recompile.compiler.world_choice import check_objects
from recompile.runner import _bound_world
from recompile.runtime.learning.doors import DoorOpening
from recompile.runtime.run import run_tree
from recompile.runtime.sim.backend import make_backend
from recompile.session import Options, Session
from support import ROOT

pytestmark = pytest.mark.slow  # whole simulated runs

MAPS = ROOT / "recipes" / "corpus"  # the corpus's two hospital maps, as the package ships them

RE = "http://www.roboearth.org/kb/roboearth.owl#"
RECIPE = str(ROOT / "recipes" / "serve_a_drink.owl")
ROBOTS = ROOT / "runtime" / "robots"


def serve(robot: str, room: str, opening: DoorOpening) -> dict:
    """Serve the drink with `robot` (a URDF under runtime/robots) in `room` ("ias" or "fmi");
    what the run leaves: status, output, simulated and wall time, the learned doors, the
    simulated joint's hinge and where the bottle ended relative to the bed."""
    path = MAPS / f"{room}_hospital_room.owl"
    urdf = str(ROBOTS / f"{robot}.urdf")
    reporter = Reporter()
    session = Session(Options.of(RECIPE, world=str(path), robot=urdf, run=True), reporter)
    backend = make_backend(_bound_world(session, check_objects), reporter, robot=urdf, door_opening=opening)
    out = io.StringIO()
    try:
        t0 = time.perf_counter()
        status = run_tree(session.tree, backend, reporter, out)
        world = backend.world
        door = next(iter(world.doors.values()))
        hinge, axis = world.joint_axis(door)
        bottle = next(iri for iri in world.bodies if iri.endswith("#bottle1"))
        bed = next(iri for iri in world.bodies if iri.endswith("#bed1"))
        (lo, hi), (blo, _) = world.aabb(bed), world.aabb(bottle)
        centre = world.center(bottle)
        return {"status": status, "out": out.getvalue(), "sim": backend.time, "wall": time.perf_counter() - t0,
                "learned": backend.learned, "hinge": (hinge, axis), "holding": backend.holding,
                "over_bed": bool(lo[0] <= centre[0] <= hi[0] and lo[1] <= centre[1] <= hi[1]),
                "above_bed": float(blo[2] - hi[2])}
    finally:
        backend.close()


@pytest.fixture(scope="module")
def robot1():
    return serve("pr2_like", "ias", DoorOpening("compliant"))


@pytest.fixture(scope="module")
def hinge_models(robot1, tmp_path_factory):
    """The hinge robot 1 learned, shared relative to the cabinet's class and read back."""
    (record,) = robot1["learned"]
    cls = record.carrier_classes[0]
    hinge = learned_hinge(record.selection.model, record.positions[0])
    path = tmp_path_factory.mktemp("hinge") / "cabinet.ttl"
    # The hinge added to an object model of the cabinet's class (as the knowledge base's entry has it).
    model = f"""
@prefix re: <{RE}> .
re:ObjModelIkeaExpedit2x4 a re:RoboEarthObjRecModelPlanar ; re:roboearthObjID "cabinet.ikeaexpedit2x4" ;
    re:providesModelFor <{cls}> .
"""
    path.write_text(articulation_ttl(hinge, record.carrier_pose, cls, record.door, RE) + model, encoding="utf-8")
    reporter = Reporter()
    models = articulation_models(read_models(load(str(path), [], reporter), reporter))
    assert not reporter.errors(), reporter.render()
    assert cls in models
    return models


@pytest.fixture(scope="module")
def robot2(hinge_models):
    return serve("amigo_like", "fmi", DoorOpening("model", hinge_models))


@pytest.fixture(scope="module")
def robot2_mirrored(hinge_models):
    """Robot 2 given the hinge mirrored to the other side of the closed handle (axis reversed)."""
    def mirrored(h):
        c, a, closed = np.array(h.centre), np.array(h.axis), np.array(h.closed)
        out = (closed - c) - a * float((closed - c) @ a)
        return dataclasses.replace(h, centre=tuple(c + 2 * out), axis=tuple(-a))
    return serve("amigo_like", "fmi", DoorOpening("model", {c: mirrored(h) for c, h in hinge_models.items()}))


def served_over_the_bed(run) -> None:
    assert run["status"] == 0, run["out"]
    assert "success: ServeADrink" in run["out"]
    assert run["holding"] is None  # let go
    assert run["over_bed"] and -0.01 < run["above_bed"] < 0.05  # on the bed or a few cm above it


def test_robot1_serves_the_drink_in_room_3001_opening_the_door_compliantly(robot1):
    served_over_the_bed(robot1)
    assert "OpenCabinetDoor  open_door  success" in robot1["out"]


def test_robot1_learns_the_simulated_hinge(robot1):
    (record,) = robot1["learned"]
    assert record.selection.kind == "rotational"
    model = record.selection.model
    hinge, axis = robot1["hinge"]
    cos = abs(float(np.dot(model.axis, axis))) / float(np.linalg.norm(model.axis))
    assert math.degrees(math.acos(min(1.0, cos))) < 5
    centre = np.array(model.centre)
    off_axis = (centre - hinge) - axis * float((centre - hinge) @ axis)
    assert np.linalg.norm(off_axis) < 0.02


def test_robot2_serves_the_drink_in_room_03_07_011_opening_the_door_along_robot1s_model(robot2):
    served_over_the_bed(robot2)
    assert "OpenCabinetDoor  open_door  success" in robot2["out"]
    assert robot2["learned"] == ()  # it followed the model; it learned nothing


def test_robot2_stops_on_a_mirrored_hinge_and_says_where_it_is(robot2_mirrored):
    # The door does not turn about a hinge on the handle's other side: the robot stops before it
    # forces the door and says where the model put the hinge (FMI's is on the handle's left).
    run = robot2_mirrored
    assert run["status"] == 1
    assert "OpenCabinetDoor" in run["out"] and "did not follow the articulation model" in run["out"]
    assert "to the right of the handle; is it the right one?" in run["out"]
    assert "GraspBottle" not in run["out"]

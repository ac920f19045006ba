"""Opening a door whose joint is unknown (the RoboEarth experiment):
a step that opens a door needs OpeningADoorCapability for that very door,
met by the compliant way (a CompliantArmController and a ForceTorqueSensor)
or the model-based way (an articulation model of the door's class or of its
cabinet's); else one error at the step naming the capability and both ways."""
from __future__ import annotations

import json

from support import ROOT, run_cli

from srdl.doors import HINGED, UNHINGED, files, model


def test_without_either_way_one_error_names_the_step_the_capability_and_both_ways(tmp_path):
    recipe, robot = files(tmp_path)
    r = run_cli(recipe, "--robot", robot)
    assert r.status == 1 and r.out == ""
    errors = [line for line in r.err.splitlines() if ": error: " in line]
    assert errors == [f"{recipe}:16:33: error: step OpenCabinetDoor opens door1, whose joint robot AmigoLike "
                      "does not know: it needs OpeningADoorCapability [E0615]"]
    assert ("= CompliantDoorOpeningCapability needs a CompliantArmController and a ForceTorqueSensor; "
            "the robot has neither") in r.err
    assert ("= ModelBasedDoorOpeningCapability needs an articulation model (ObjectArticulationModel) for Door "
            "(door1) or IkeaExpedit2x4 (cabinet1, which door1 is part of)") in r.err
    assert "Traceback" not in r.err


def test_the_compliant_components_make_it_feasible(tmp_path):
    recipe, robot = files(tmp_path, compliant=True)
    r = run_cli(recipe, "--robot", robot, "--emit", "requirements")
    assert r.status == 0, r.err
    assert ("[ok] capability OpeningADoorCapability to open door1 (from OpeningADoor): "
            "CompliantDoorOpeningCapability: every dependency is available; the other ways are not needed") in r.out


def test_an_articulation_model_of_the_cabinet_class_makes_it_feasible(tmp_path):
    recipe, robot = files(tmp_path)
    hinged = model(tmp_path, HINGED, "cabinet.ttl")
    r = run_cli(recipe, hinged, "--robot", robot, "--emit", "requirements")
    assert r.status == 0, r.err
    assert "OpeningADoorCapability to open door1 (from OpeningADoor): ModelBasedDoorOpeningCapability" in r.out
    assert ("[given] component ObjectArticulationModel: settles for ObjModelIkeaExpedit2x4, offered by cabinet.ttl, "
            "which states the joints") in r.out
    assert "to be given: ObjModelIkeaExpedit2x4 (ObjectArticulationModel)" in r.out


def test_a_model_of_the_cabinet_without_a_joint_does_not(tmp_path):
    recipe, robot = files(tmp_path)
    unhinged = model(tmp_path, UNHINGED, "cabinet.ttl")
    r = run_cli(recipe, unhinged, "--robot", robot)
    assert r.status == 1
    assert "[E0615]" in r.err
    assert ("= offered: ObjModelIkeaExpedit2x4 (RoboEarthObjRecModelPlanar), rejected: it needs a joint "
            "(HingedJoint or PrismaticJoint)") in r.err


def test_an_asserted_capability_stands(tmp_path):
    recipe, robot = files(tmp_path)
    text = open(robot, encoding="utf-8").read().replace(
        "    Facts: ", "    Facts: cap:hasCapability cap:OpeningADoorCapability, ", 1)
    with open(robot, "w", encoding="utf-8") as f:
        f.write(text)
    r = run_cli(recipe, "--robot", robot, "--emit", "requirements")
    assert r.status == 0, r.err
    assert "OpeningADoorCapability to open door1 (from OpeningADoor): asserted: AmigoLike hasCapability it" in r.out


def test_the_json_report_shows_the_door_need_and_its_ways(tmp_path):
    recipe, robot = files(tmp_path)
    args = (recipe, "--robot", robot, "--emit", "requirements", "--format", "json")
    r = run_cli(*args)
    assert r.status == 1
    data = json.loads(r.out)
    (entry,) = [e for e in data["entries"] if e["name"] == "OpenCabinetDoor"]
    (door,) = [n for n in entry["needs"] if n["kind"] == "door"]
    assert door["about"] == [{"iri": "http://example.org/door#door1", "classes": ["http://knowrob.org/kb/knowrob.owl#Door"]},
                             {"iri": "http://example.org/door#cabinet1",
                              "classes": ["http://www.roboearth.org/kb/roboearth.owl#IkeaExpedit2x4"]}]
    assert door["match"]["status"] == "missing"
    assert [w["target"] for w in door["match"]["deps"]] == ["CompliantDoorOpeningCapability",
                                                            "ModelBasedDoorOpeningCapability"]
    assert "door:OpeningADoorCapability@door1" in data["missing"]
    assert run_cli(*args).out == r.out  # stable


def test_the_corpus_robots(corpus):
    """The 2014 PR2 and Amigo have neither way; the 2013 PR2 asserts OpeningADoorCapability."""
    recipe = str(ROOT / "recipes" / "serve_a_drink.owl")
    for robot, verdict in (("knowrob@a1773154/knowrob_srdl/owl/PR2.owl", "[MISSING]"),
                           ("knowrob@a1773154/knowrob_srdl/owl/amigo.owl", "[MISSING]"),
                           ("knowrob/mod_srdl/owl/PR2.owl.in", "[ok]")):
        r = run_cli(recipe, "-I", str(corpus), "--robot", str(corpus / robot), "--emit", "requirements")
        line = next(x for x in r.out.splitlines() if "OpeningADoorCapability to open door1" in x)
        assert line.strip().startswith(verdict), (robot, line)

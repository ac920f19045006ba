"""Object models (compiler/object_model.py): the corpus's models and an
articulated one read with their parts, joints, poses, links and numbers."""
from __future__ import annotations

import math

import pytest
from support import hinged_cabinet_ttl

from recompile.compiler.diagnostics import Reporter
from recompile.compiler.frontend import load
from recompile.compiler.ir import local_name
from recompile.compiler.object_reader import read_models
from recompile.compiler.poses import translation

RE = "http://www.roboearth.org/kb/roboearth.owl#"
OWL_DIR = "roboearth/re_ontology/owl"


def _models(path, search=()):
    reporter = Reporter()
    models = read_models(load(str(path), [str(s) for s in search], reporter), reporter)
    assert not reporter.errors(), reporter.render()
    return models


def test_the_corpus_cabinet_model_reads_with_its_door_drawer_and_handles(corpus):
    (model,) = _models(corpus / OWL_DIR / "cabinet_model.owl")
    assert model.identifier == "cabinet.ikeaexpedit2x4" and model.classes == (RE + "IkeaExpedit2x4",)
    assert local_name(model.algorithm) == "RoboEarthObjRecSystem"
    assert {local_name(t) for t in model.types} == {"RoboEarthObjRecModelPlanar"}
    parts = {p.name: p for p in model.parts}
    assert set(parts) == {"IkeaExpedit2x4", "IkeaExpeditDoor1", "IkeaExpeditDoorHandle1", "IkeaExpeditDrawer1",
                          "IkeaExpeditDrawerHandle1", "IkeaExpeditDoorHandle2"}
    whole = {name: p.whole and local_name(p.whole) for name, p in parts.items()}
    assert whole == {"IkeaExpedit2x4": None, "IkeaExpeditDoor1": "IkeaExpedit2x4",
                     "IkeaExpeditDoorHandle1": "IkeaExpeditDoor1", "IkeaExpeditDrawer1": "IkeaExpedit2x4",
                     # named as the drawer's part, described nowhere; the described handle is placed
                     # relative to the drawer's matrix only
                     "IkeaExpeditDrawerHandle1": "IkeaExpeditDrawer1", "IkeaExpeditDoorHandle2": None}
    door, handle = parts["IkeaExpeditDoor1"], parts["IkeaExpeditDoorHandle1"]
    assert "Door" in {local_name(t) for t in door.types} and door.is_class
    # written in &qudt;Meter, relative to the cabinet class; the handle relative to the door
    assert translation(door.frame.pose) == pytest.approx((-0.01, -0.1755, 0.1755))
    assert local_name(door.frame.relative_to) == "IkeaExpedit2x4"
    assert translation(handle.frame.pose) == pytest.approx((-0.03, -0.15, 0.0))
    assert translation(model.pose(handle.iri)) == pytest.approx((-0.04, -0.3255, 0.1755))
    drawer_handle = parts["IkeaExpeditDoorHandle2"]
    assert local_name(drawer_handle.frame.relative_to) == "RotationMatrixExpeditDrawer1"
    assert translation(model.pose(drawer_handle.iri)) == pytest.approx((-0.04, 0.3255, 0.1755))
    assert parts["IkeaExpeditDrawerHandle1"].frame is None and not model.joints
    cad = sorted(link.url.rpartition("/")[2] for link in model.links if link.kind == "linkToCADModel")
    assert cad == ["ExpeditDoor.kmz", "ExpeditDrawer.kmz", "Expedit_2x4.kmz"]
    paths = {local_name(link.owner): link.url for link in model.links if link.kind == "pathToCadModel"}
    assert paths["IkeaExpeditDoor1"].endswith("cabinet.ikeaexpedit2x4/ExpeditDoor.kmz")


def test_the_corpus_recognition_model_has_its_algorithm_time_and_binary(corpus):
    (model,) = _models(corpus / OWL_DIR / "object_model.owl", [corpus])
    assert model.identifier is None and local_name(model.iri) == "ObjModelWorkshop0710"
    assert [local_name(c) for c in model.classes] == ["Cup", "Plate"]
    assert local_name(model.algorithm) == "RoboEarthObjRecSystem"
    assert model.created == "2010-07-08T14:39:00+02:00"
    assert model.recognition_model == "http://www.roboearth.org/data/workshop_objrec.model"
    assert sorted(link.url for link in model.links if link.kind == "linkToImageData") == [
        "http://www.roboearth.org/data/workshop_objrec1.jpg", "http://www.roboearth.org/data/workshop_objrec2.jpg"]


def test_an_articulation_model_reads_with_its_hinge(tmp_path):
    path = tmp_path / "cabinet.ttl"
    path.write_text(hinged_cabinet_ttl())
    (model,) = _models(path)
    assert model.identifier == "cabinet.testcabinet" and model.created == "2026-12-16T20:00:00+00:00"
    (hinge,) = model.joints
    assert hinge.kind == "hinged" and local_name(hinge.parent) == "TestCabinet" and local_name(hinge.child) == "Door"
    assert hinge.limits == (0.0, pytest.approx(math.pi / 2)) and hinge.turn_radius == pytest.approx(0.4)
    assert translation(hinge.frame.pose) == pytest.approx((0.2, -0.4, 0.5))
    assert "Hinge" not in {p.name for p in model.parts}  # a joint, listed once


def test_a_prismatic_joint_has_its_limits_in_metres(tmp_path):
    path = tmp_path / "cabinet.ttl"
    path.write_text(hinged_cabinet_ttl(extra="""
re:Slide a knowrob:PrismaticJoint ; knowrob:prismaticallyConnectedTo re:Door ;
    knowrob:connectedTo-Rigidly re:TestCabinet ;
    knowrob:minJointValue "0"^^unit:MilliM ; knowrob:maxJointValue "1.5"^^unit:FT .
re:TestCabinet rdfs:subClassOf [ a owl:Restriction ; owl:onProperty knowrob:properPhysicalParts ;
    owl:hasValue re:Slide ] .
"""))
    (model,) = _models(path)
    slide = next(j for j in model.joints if j.name == "Slide")
    assert slide.kind == "prismatic" and slide.limits == (0.0, pytest.approx(0.4572))
    assert local_name(slide.child) == "Door" and slide.frame is None


def test_a_pose_matrix_lacking_entries_is_an_error_at_the_matrix(tmp_path):
    path = tmp_path / "cabinet.ttl"
    text = hinged_cabinet_ttl().replace('knowrob:m13 "-0.2"^^unit:M ;', "")
    path.write_text(text)
    reporter = Reporter()
    read_models(load(str(path), [], reporter), reporter)
    [error] = reporter.errors()
    line = next(no for no, t in enumerate(text.splitlines(), 1) if t.startswith("re:DoorPose"))
    assert error.code == "E0721" and "DoorPose lacks m13" in error.message and error.span.line == line

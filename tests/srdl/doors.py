"""The door-opening fixtures: a small robot (arm, gripper, base,
recognition; optionally the compliant controller and its force-torque
sensor), a recipe opening door1 of an IkeaExpedit2x4-like cabinet1, and that
cabinet's object model with and without its hinge. Used by
tests/srdl/test_door_articulation.py and tests/kb/test_supply.py."""
from __future__ import annotations

from support import hinged_cabinet_ttl

PREFIXES = ("Prefix: : <http://example.org/door#>\nPrefix: knowrob: <http://knowrob.org/kb/knowrob.owl#>\n"
            "Prefix: comp: <http://knowrob.org/kb/srdl2-comp.owl#>\n"
            "Prefix: cap: <http://knowrob.org/kb/srdl2-cap.owl#>\n"
            "Prefix: sim: <http://knowrob.org/kb/recompile-srdl.owl#>\n"
            "Prefix: re: <http://www.roboearth.org/kb/roboearth.owl#>\n")
PARTS = ":arm, :arm_controller, :gripper, :base, :recogniser, :bottle_model"
ROBOT = PREFIXES + """Ontology: <http://example.org/door-robot>
ObjectProperty: comp:subComponent
ObjectProperty: comp:providesModelFor
ObjectProperty: cap:hasCapability
Individual: :AmigoLike
    Types: knowrob:Robot
    Facts: {facts}
Individual: :arm
    Types: comp:ArmComponent
Individual: :arm_controller
    Types: comp:ArmMotionController
Individual: :gripper
    Types: comp:GripperComponent
Individual: :base
    Types: comp:WheeledBase
Individual: :recogniser
    Types: comp:ObjectRecognitionComponent
Individual: :bottle_model
    Types: comp:ObjectRecognitionModel
    Facts: comp:providesModelFor knowrob:Door, comp:providesModelFor re:IkeaExpedit2x4
Individual: :wrist_ft
    Types: sim:ForceTorqueSensor
Individual: :compliant_controller
    Types: sim:CompliantArmController
"""
RECIPE = PREFIXES + """Ontology: <http://example.org/door>
Class: re:IkeaExpedit2x4
    SubClassOf: knowrob:Cabinet-PieceOfFurniture
Individual: :cabinet1
    Types: re:IkeaExpedit2x4
    Facts: knowrob:properPhysicalParts :door1
Individual: :door1
    Types: knowrob:Door
Class: :OpenTheCabinet
    SubClassOf: knowrob:Action, knowrob:subAction some :OpenCabinetDoor
Class: :OpenCabinetDoor
    SubClassOf: knowrob:OpeningADoor, knowrob:objectActedOn value :door1
"""
HINGED = hinged_cabinet_ttl().replace("TestCabinet", "IkeaExpedit2x4")
# The cabinet model as the corpus's cabinet_model.owl has it: a door, no joint.
UNHINGED = """@prefix re: <http://www.roboearth.org/kb/roboearth.owl#> .
@prefix knowrob: <http://knowrob.org/kb/knowrob.owl#> .
@prefix owl: <http://www.w3.org/2002/07/owl#> .
@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .
re:ObjModelIkeaExpedit2x4 a re:RoboEarthObjRecModelPlanar ; re:providesModelFor re:IkeaExpedit2x4 ;
    re:roboearthObjID "cabinet.ikeaexpedit2x4" .
re:IkeaExpedit2x4 a owl:Class ; rdfs:subClassOf knowrob:Cabinet-PieceOfFurniture ,
    [ a owl:Restriction ; owl:onProperty knowrob:properPhysicalParts ; owl:someValuesFrom re:Door ] .
re:Door a owl:Class ; rdfs:subClassOf knowrob:Door .
"""


def files(tmp_path, compliant=False):
    parts = PARTS + (", :wrist_ft, :compliant_controller" if compliant else "")
    facts = ", ".join(f"comp:subComponent {p}" for p in parts.split(", "))
    robot = tmp_path / "robot.omn"
    robot.write_text(ROBOT.format(facts=facts), encoding="utf-8")
    recipe = tmp_path / "door.omn"
    recipe.write_text(RECIPE, encoding="utf-8")
    return str(recipe), str(robot)


def model(tmp_path, text, name):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return str(path)

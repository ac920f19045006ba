"""The compiler using the knowledge base (kb/supply.py, Session):
imports no folder provides are looked up by ontology IRI, matching names
the entries that would supply what the robot lacks, and --download fetches
them and matches again: the RoboEarth paper's Fig. 6 through the store."""
from __future__ import annotations

from support import run_cli

KNOWROB = "Prefix: knowrob: <http://knowrob.org/kb/knowrob.owl#>\n"
COMP = "Prefix: comp: <http://knowrob.org/kb/srdl2-comp.owl#>\n"


def write(path, text):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text, encoding="utf-8")
    return str(path)


def upload(kb_location, path, *extra):
    result = run_cli("kb", "upload", str(path), "--kb", kb_location, *extra)
    assert result.status == 0, result.err
    return result.out.split()[0]


def test_an_import_no_folder_provides_comes_from_the_knowledge_base(kb_location, tmp_path):
    steps = write(tmp_path / "shared" / "steps.omn",
                  "Prefix: : <http://example.org/steps#>\n" + KNOWROB + "Ontology: <http://example.org/steps>\n"
                  "Class: :FetchIt\n    SubClassOf: knowrob:Action, knowrob:subAction some :ReachIt\n"
                  "Class: :ReachIt\n    SubClassOf: knowrob:Reaching\n")
    identifier = upload(kb_location, steps)
    main = write(tmp_path / "robot" / "main.omn", "Prefix: : <http://example.org/main#>\n"
                 "Ontology: <http://example.org/main>\n    Import: <http://example.org/steps>\n")
    alone = run_cli(main, "--recipe", "FetchIt", "--emit", "tree")
    assert alone.status == 1 and "import not found: <http://example.org/steps>" in alone.err
    found = run_cli(main, "--kb", kb_location, "--recipe", "FetchIt", "--emit", "tree", "-v")
    assert found.status == 0, found.err
    assert "ReachIt" in found.out
    assert f"using kb/{identifier}@1/steps.omn from the knowledge base [N1004]" in found.err
    assert "W0003" not in found.err


# Fig. 6: a step needs an EnvironmentMap; the robot has a 2D laser scanner and no map.
ROBOT = ("Prefix: : <http://example.org/robot#>\n" + KNOWROB + COMP + "Ontology: <http://example.org/robot>\n"
         "Class: comp:TwoDimensionalLaserScanner\nClass: comp:ThreeDimensionalLaserScanner\n"
         "Class: :Hokuyo\n    SubClassOf: comp:TwoDimensionalLaserScanner\n"
         "ObjectProperty: comp:subComponent\n"
         "Individual: :robot1\n    Types: knowrob:Robot\n    Facts: comp:subComponent :laser, comp:subComponent :base\n"
         "Individual: :laser\n    Types: :Hokuyo\n"
         "Individual: :base\n    Types: comp:WheeledBase\n")
RECIPE = ("Prefix: : <http://example.org/fetch#>\n" + KNOWROB + COMP + "Ontology: <http://example.org/fetch>\n"
          "ObjectProperty: comp:dependsOnComponent\nClass: comp:EnvironmentMap\n"
          "Class: :FetchInRoom\n    SubClassOf: knowrob:Action, knowrob:subAction some :GoToRoom\n"
          "Class: :GoToRoom\n    SubClassOf: knowrob:Translation-LocationChange,\n"
          "        comp:dependsOnComponent some comp:EnvironmentMap\n")


def stored_map(name, cls, scanner):
    return (f"Prefix: : <http://example.org/{name}#>\n" + KNOWROB + COMP + f"Ontology: <http://example.org/{name}>\n"
            "ObjectProperty: comp:dependsOnComponent\nClass: comp:EnvironmentMap\n"
            f"Class: comp:{scanner}\n"
            f"Class: :{cls}\n    SubClassOf: comp:EnvironmentMap, comp:dependsOnComponent some comp:{scanner}\n"
            f"Individual: :{name}\n    Types: :{cls}\n")


def test_fig6_through_the_store_a_2d_laser_map_meets_the_environment_map_requirement(kb_location, tmp_path):
    two_d = upload(kb_location, write(tmp_path / "maps" / "room2d.omn",
                                      stored_map("room2d", "TwoDLaserScannerMap", "TwoDimensionalLaserScanner")))
    three_d = upload(kb_location, write(tmp_path / "maps" / "room3d.omn",
                                        stored_map("room3d", "ThreeDLaserScannerMap", "ThreeDimensionalLaserScanner")))
    robot = write(tmp_path / "robot" / "robot.omn", ROBOT)
    recipe = write(tmp_path / "robot" / "fetch.omn", RECIPE)
    args = (recipe, "--robot", robot, "--emit", "requirements")

    alone = run_cli(*args)
    assert alone.status == 1 and "EnvironmentMap" in alone.err and "knowledge base" not in alone.err

    told = run_cli(*args, "--kb", kb_location)  # names what would supply it, fetches nothing
    assert told.status == 1
    assert f"the knowledge base has entries that would supply it: {three_d}@1 (environment), {two_d}@1 " \
           "(environment) (--download fetches them and matches again)" in told.err

    downloads = tmp_path / "downloads"
    fetched = run_cli(*args, "--kb", kb_location, "--download", "--download-dir", str(downloads), "-v")
    assert fetched.status == 0, fetched.err
    assert "feasible" in fetched.out and "[MISSING]" not in fetched.out
    assert (downloads / f"{two_d}@1" / "room2d.omn").read_text(encoding="utf-8").startswith("Prefix: : <http://example.org/room2d#>")
    assert f"downloaded {two_d}@1/room2d.omn from the knowledge base" in fetched.err
    assert "room2d" in fetched.out  # the map the robot can use is the one chosen


def test_a_knowledge_base_that_cannot_be_reached_is_a_warning_and_the_match_stands(tmp_path):
    robot = write(tmp_path / "robot" / "robot.omn", ROBOT)
    recipe = write(tmp_path / "robot" / "fetch.omn", RECIPE)
    result = run_cli(recipe, "--robot", robot, "--emit", "requirements", "--kb", "http://127.0.0.1:9",
                     "--kb-timeout", "2")
    assert result.status == 1  # infeasible, as without the store
    assert "warning: cannot look up what the robot lacks in the knowledge base" in result.err
    assert "http://127.0.0.1:9" in result.err and "Traceback" not in result.err


def test_download_flags_need_the_knowledge_base_and_a_robot(tmp_path):
    recipe = write(tmp_path / "fetch.omn", RECIPE)
    assert run_cli(recipe, "--download").status == 2
    assert run_cli(recipe, "--kb", str(tmp_path / "kb"), "--download").status == 2
    assert run_cli(recipe, "--kb", str(tmp_path / "kb"), "--download-dir", str(tmp_path)).status == 2
    for bad in (("--kb-wait", "-1"), ("--kb-timeout", "0")):  # as `recompile kb` refuses them
        refused = run_cli(recipe, "--kb", str(tmp_path / "kb"), *bad)
        assert refused.status == 2 and "--kb-wait is 0 or more seconds, --kb-timeout more than 0" in refused.err


BOTTLE_MODEL = """\
@prefix roboearth: <http://www.roboearth.org/kb/roboearth.owl#> .
@prefix knowrob: <http://knowrob.org/kb/knowrob.owl#> .
@prefix comp: <http://knowrob.org/kb/srdl2-comp.owl#> .
@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .
roboearth:ObjModelDrinkingBottle a comp:ObjectRecognitionModel ;
    rdfs:label "a recognition model for drinking bottles" ;
    roboearth:providesModelFor knowrob:DrinkingBottle ;
    roboearth:roboearthObjID "bottle.drinkingbottle" .
"""


def test_a_missing_recognition_model_is_named_and_downloaded(kb_location, tmp_path, corpus):
    from support import ROOT

    identifier = upload(kb_location, write(tmp_path / "models" / "bottle.ttl", BOTTLE_MODEL))
    assert identifier == "bottle.drinkingbottle"
    args = (str(ROOT / "recipes" / "serve_a_drink.owl"), "-I", str(corpus), "--emit", "requirements",
            "--robot", str(corpus / "knowrob@a1773154" / "knowrob_srdl" / "owl" / "PR2.owl"), "--kb", kb_location)
    told = run_cli(*args)
    assert told.status == 1
    assert "recognition model for DrinkingBottle (bottle1): no ObjectRecognitionModel" in told.out
    assert "the knowledge base has entries that would supply it: bottle.drinkingbottle@1 (object)" in told.err
    fetched = run_cli(*args, "--download", "--download-dir", str(tmp_path / "downloads"))
    assert (tmp_path / "downloads" / "bottle.drinkingbottle@1" / "bottle.ttl").read_text() == BOTTLE_MODEL
    assert "recognition model for DrinkingBottle (bottle1): no" not in fetched.out
    assert "ObjModelDrinkingBottle" in fetched.out
    assert "recognition model for Door (door1)" in fetched.out  # nobody stored one: still missing


def test_the_articulation_model_of_a_door_is_named_from_the_current_version_and_downloaded(tmp_path):
    """The paper's experiment through the store: the cabinet's model is uploaded
    without its hinge (version 1: supplies nothing), then with the learned
    hinge (version 2): only then is it named, and --download makes the door
    openable for the robot without a compliant controller."""
    from srdl.doors import HINGED, UNHINGED, files

    kb = str(tmp_path / "kb")  # the embedded store: what the lookup asks is the same on a server
    recipe, robot = files(tmp_path)
    identifier = upload(kb, write(tmp_path / "v1" / "cabinet.ttl", UNHINGED))
    args = (recipe, "--robot", robot, "--kb", kb)
    before = run_cli(*args)
    assert before.status == 1 and "[E0615]" in before.err
    assert identifier not in before.err  # a model without a joint supplies nothing
    updated = run_cli("kb", "update", identifier, write(tmp_path / "v2" / "cabinet.ttl", HINGED), "--kb", kb)
    assert updated.status == 0, updated.err
    told = run_cli(*args)
    assert told.status == 1
    assert f"the knowledge base has entries that would supply it: {identifier}@2 (object)" in told.err
    fetched = run_cli(*args, "--download", "--download-dir", str(tmp_path / "downloads"), "--emit", "requirements")
    assert fetched.status == 0, fetched.err
    assert "[given] component ObjectArticulationModel: settles for ObjModelIkeaExpedit2x4" in fetched.out

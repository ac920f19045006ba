"""`recompile ROBOT --emit robot` and `recompile RECIPE --robot ROBOT --emit requirements`."""
from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PR2 = "knowrob/mod_srdl/owl/PR2.owl.in"
SERVE = "knowrob/knowrob_actions/owl/serve_drink.owl"
RE_SERVE = "roboearth/re_ontology/owl/serve_drink.owl"


def test_emit_robot_text(corpus, cli):
    result = cli(str(corpus / PR2), "-I", str(corpus), "--emit", "robot")
    assert result.status == 0, result.err
    lines = result.out.splitlines()
    assert lines[0] == "robot PR2Robot1 (PR2)"
    assert "158 components" in lines
    assert "    76 UrdfLink" in lines and "     5 ComponentComposition" in lines
    assert "  PR2_l_ArmComposition (ComponentComposition, Pr2Arm): base PR2_l_shoulder_pan_link, 2 end links, " \
           "21 components" in lines
    asserted = lines[lines.index("capabilities asserted:") + 1:lines.index("capabilities available:")]
    assert asserted == ["  ClosingADoorCapability  (by PR2)", "  GraspingCapability  (by PR2)",
                        "  OpeningADoorCapability  (by PR2)", "  move_arm  (by PR2)", "  move_base  (by PR2)"]
    available = lines[lines.index("capabilities available:") + 1:]
    assert "  ArmMotionCapability: asserted: PR2 hasCapability move_arm, a specialisation" in available
    assert "  BaseMotionCapability: every dependency is available" in available
    assert not any(a.startswith("  ObjectRecognitionCapability") for a in available)  # no object models
    assert cli(str(corpus / PR2), "-I", str(corpus), "--emit", "robot").out == result.out


def test_emit_robot_json(corpus, cli):
    result = cli(str(corpus / "roboearth/re_ontology/owl/amigo.owl"), "-I", str(corpus), "--emit", "robot",
                 "--format", "json")
    assert result.status == 0, result.err
    data = json.loads(result.out)["robot"]
    assert data["name"] == "AmigoRobot1" and data["components"] == 164 == len(data["component_list"])
    counts = {t["class"].rsplit("#", 1)[1]: t["count"] for t in data["component_types"]}
    assert counts["UrdfLink"] == 82


def test_emit_robot_of_the_simulated_robot(cli):
    result = cli(str(ROOT / "runtime/robots/recompile_mm.owl"), "--emit", "robot")
    assert result.status == 0, result.err
    assert result.out.startswith("robot recompile_mm_robot1 (Robot)\n")
    assert "  ArmMotionCapability: asserted: recompile_mm_robot1 hasCapability it" in result.out.splitlines()


def test_requirements_feasible_with_a_given_map(corpus, cli):
    result = cli(str(corpus / SERVE), "-I", str(corpus), "--robot", str(corpus / PR2), "--emit", "requirements")
    assert result.status == 0, result.err
    lines = result.out.splitlines()
    assert lines[0] == "requirements of ServeADrink on robot PR2Robot1: feasible"
    assert lines[-2:] == ["missing: nothing", "to be given: MapHospitalRoom (Map)"]
    # the note that the map is to be given is shown only with -v; what stays is the corpus's own
    # imports by file name (build paths of another machine), each a W1003 warning
    assert "[N0620]" not in result.err and "error" not in result.err
    assert {line.rsplit(" ", 1)[-1] for line in result.err.splitlines() if ": warning: " in line} <= {"[W1003]"}
    verbose = cli(str(corpus / SERVE), "-I", str(corpus), "--robot", str(corpus / PR2), "--emit", "requirements",
                  "-v")
    assert "[N0620]" in verbose.err and "error" not in verbose.err
    reach = lines.index(next(line for line in lines if line.startswith("ServeADrink > HandoverObject")))
    assert lines[reach + 1] == ("  [ok] capability ArmMotionCapability (from Reaching): "
                                "asserted: PR2 hasCapability move_arm, a specialisation")


def test_requirements_infeasible_explains_the_gap(corpus, cli):
    result = cli(str(corpus / RE_SERVE), "-I", str(corpus), "--robot", str(corpus / PR2), "--emit", "requirements")
    assert result.status == 1
    assert "requirements of ServeADrink on robot PR2Robot1: infeasible, 1 missing" in result.out
    assert "  [MISSING] recognition model for DrinkingBottle (DrinkingBottle): no ObjectRecognitionModel on the " \
           "robot or offered provides a model for DrinkingBottle" in result.out
    err = [line for line in result.err.splitlines() if "[E06" in line]
    assert len(err) == 1 and err[0].endswith(
        "error: step GraspBottle needs an object recognition model for DrinkingBottle (DrinkingBottle), "
        "which robot PR2Robot1 lacks [E0612]")
    assert err[0].startswith(str(corpus / RE_SERVE) + ":") or "serve_drink.owl:" in err[0]
    assert "Traceback" not in result.err


def test_requirements_json(corpus, cli):
    result = cli(str(corpus / RE_SERVE), "-I", str(corpus), "--robot", str(corpus / PR2), "--emit", "requirements",
                 "--format", "json")
    data = json.loads(result.out)
    assert data["feasible"] is False and data["missing"] == ["recognition:DrinkingBottle@DrinkingBottle"]
    assert [e["name"] for e in data["entries"]][:2] == ["ServeADrink", "GraspBottle"]
    grasp = data["entries"][1]
    kinds = sorted((n["kind"], n["target"], n["match"]["status"]) for n in grasp["needs"])
    assert kinds == [("capability", "GraspingCapability", "available"), ("recognition", "DrinkingBottle", "missing")]


def test_requirements_without_robot_is_the_tree(corpus, cli):
    result = cli(str(corpus / SERVE), "-I", str(corpus), "--emit", "requirements")
    assert result.status == 0, result.err
    lines = result.out.splitlines()
    assert lines[0] == "requirements of ServeADrink"
    i = lines.index(next(line for line in lines if line.startswith("ServeADrink > GraspObjectWithRightGripper")))
    assert lines[i + 1] == "  capability GraspingCapability (from GraspingSomething)"
    # closed over the capability's own dependencies, inherited from ObjectManipulationCapability
    assert "    capability ArmMotionCapability (from ObjectManipulationCapability)" in lines[i + 2:i + 12]


def test_bad_robot_files_are_diagnostics(corpus, cli, tmp_path):
    missing = cli(str(corpus / SERVE), "-I", str(corpus), "--robot", str(tmp_path / "nope.owl"),
                  "--emit", "requirements")
    assert missing.status == 1 and "Traceback" not in missing.err and "nope.owl" in missing.err
    empty = tmp_path / "empty.omn"
    empty.write_text("Prefix: : <http://example.org/e#>\nOntology: <http://example.org/e>\nClass: :Thing\n")
    result = cli(str(corpus / SERVE), "-I", str(corpus), "--robot", str(empty), "--emit", "requirements")
    assert result.status == 1 and "[E0601]" in result.err and "Traceback" not in result.err


OLD_SERVE = "knowrob@a1773154/knowrob_actions/owl/serve_drink.owl"
OLD_PR2 = "knowrob@a1773154/knowrob_srdl/owl/PR2.owl"


@pytest.mark.parametrize("recipe, robot, right", [(SERVE, PR2, "PR2_r_GripperComposition"),
                                                  (OLD_SERVE, OLD_PR2, "pr2_right_gripper")])
def test_requirements_report_agrees_with_itself_on_the_pr2_of_both_eras(corpus, cli, recipe, robot, right):
    args = (str(corpus / recipe), "-I", str(corpus), "--robot", str(corpus / robot), "--emit", "requirements")
    result = cli(*args)
    assert result.status == 0, result.err
    lines = result.out.splitlines()
    assert lines[0] == "requirements of ServeADrink on robot PR2Robot1: feasible" and "missing: nothing" in lines
    assert not any("MISSING" in line for line in lines)  # feasible: nothing is listed as missing
    # the asserted capability says in its own line what it stands in for
    waived = [line for line in lines if "so it does not need" in line]
    assert waived and all(line.lstrip().startswith("[ok] capability ") for line in waived)
    assert any("[not needed]" in line for line in lines)
    # the recipe's right gripper is the robot's right one, and its arm and gripper steps use right-side parts
    assert (f"  [ok] recognition model for HolderGripper (robotRightGripper): robotRightGripper is the robot's own "
            f"{right}, a HolderGripper on the right") in lines
    assert [line for line in lines if re.search(r"_l_|left", line, re.I)] == []
    assert any(re.search(r"ArmComponent: (PR2_r_|pr2_right_)", line) for line in lines)
    data = json.loads(cli(*args, "--format", "json").out)
    assert data["feasible"] is True and data["missing"] == []

    def statuses(v):
        yield v["status"]
        for d in v["deps"]:
            yield from statuses(d)

    matches = [n["match"] for e in data["entries"] for n in e["needs"]]
    assert "missing" not in {s for m in matches for s in statuses(m)} and "waived" in {s for m in matches
                                                                                        for s in statuses(m)}
    grip = next(m for m in matches if m["kind"] == "recognition")
    assert grip["provider"].endswith("#" + right)


def test_the_bundled_robot_gives_one_answer_in_both_descriptions(cli):
    # The SRDL file and the URDF it is generated from match every bundled recipe alike.
    owl, urdf = (str(ROOT / "runtime" / "robots" / f"recompile_mm.{ext}") for ext in ("owl", "urdf"))
    for recipe in sorted((ROOT / "recipes").glob("*.owl")):
        for fmt in ("text", "json"):
            by_owl = cli(str(recipe), "--robot", owl, "--emit", "requirements", "--format", fmt)
            by_urdf = cli(str(recipe), "--robot", urdf, "--emit", "requirements", "--format", fmt)
            assert by_owl.status == by_urdf.status == 0, by_owl.err
            assert by_owl.out == by_urdf.out and by_owl.err == by_urdf.err
        assert cli(str(recipe), "--robot", owl).out == cli(str(recipe), "--robot", urdf).out


def test_emit_robot_of_a_urdf_is_its_self_model(cli):
    owl, urdf = (str(ROOT / "runtime" / "robots" / f"recompile_mm.{ext}") for ext in ("owl", "urdf"))
    by_urdf = cli(urdf, "--emit", "robot")
    assert by_urdf.status == 0 and by_urdf.err == "", by_urdf.err
    by_owl = cli(owl, "--emit", "robot")
    assert by_urdf.out.replace(urdf, "FILE") == by_owl.out.replace(owl, "FILE")
    assert "  ObjectRecognitionCapability: asserted: recompile_mm_robot1 hasCapability it" in by_urdf.out.splitlines()


def test_a_broken_urdf_is_a_located_error(cli, tmp_path):
    urdf = (ROOT / "runtime" / "robots" / "recompile_mm.urdf").read_text(encoding="utf-8")
    cases = {"truncated": (urdf[:len(urdf) // 2], r":\d+:\d+: error: cannot describe this URDF as a robot: "
                                                   "not well-formed XML"),
             "nameless": (urdf.replace('<robot name="recompile_mm"', "<robot", 1), ": error: cannot describe "
                          "this URDF as a robot: a <robot> without a name"),
             "no child": (re.sub(r"<child link=\"[^\"]*\"\s*/>", "", urdf, count=1), r"joint \S+ lacks")}
    for name, (text, expected) in cases.items():
        path = tmp_path / f"{name.replace(' ', '_')}.urdf"
        path.write_text(text, encoding="utf-8")
        for argv in ([str(path), "--emit", "robot"], [str(ROOT / "recipes" / "serve_a_drink.owl"), "--robot", str(path)]):
            result = cli(*argv)
            assert result.status == 1 and "[E0605]" in result.err and "E0000" not in result.err, (name, result.err)
            assert re.search(re.escape(str(path)) + ".*" + expected, result.err), (name, result.err)

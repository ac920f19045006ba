"""compiler/srdl/body.py: a step's devices and body parts against the robot's self-model,
through the command line (compile time with --robot, and before --run / --run --dry-run)."""
from __future__ import annotations

import json
from pathlib import Path

import pytest

from recompile.compiler.ir import Designator
from recompile.compiler.srdl.body import classify
from recompile.compiler.srdl.model import KNOWROB, Knowledge
from support import CLOSE_GRIPPER, ROOT, bundled_variant, corpus_search_path, ran

ROBOT_OWL = str(ROOT / "runtime" / "robots" / "recompile_mm.owl")
ROBOT_URDF = str(ROOT / "runtime" / "robots" / "recompile_mm.urdf")
PR2 = "knowrob@a1773154/knowrob_srdl/owl/PR2.owl"
# Every way a recipe meets a robot: matching at compile time, and the two runs.
MODES = (("--robot", ROBOT_OWL, "--emit", "requirements"), ("--robot", ROBOT_URDF, "--emit", "requirements"),
         ("--run",), ("--run", "--dry-run"))


def _variant(tmp_path, device: str, name: str):
    new = CLOSE_GRIPPER.replace("deviceUsed value :robotRightGripper", f"deviceUsed value {device}")
    return bundled_variant(tmp_path, CLOSE_GRIPPER, new, name)


# (device the grasp step is given, what the error says of it)
REFUSED = {
    "made-up body part": (":robotLeftTentacle", ("uses robotLeftTentacle (deviceUsed), a left Tentacle, which robot "
                                                  "recompile_mm_robot1 does not have [E0630]",
                                                  "the robot has an arm (ArmComposition), a base (BaseComposition) "
                                                  "and a gripper (GripperComposition)")),
    "bottle as device": ("map:bottle1", ("uses bottle1 as its deviceUsed, but bottle1 is a DrinkingBottle in the "
                                         "world", "not a device of robot recompile_mm_robot1 [E0631]")),
}


@pytest.mark.parametrize("case", sorted(REFUSED))
@pytest.mark.parametrize("mode", MODES, ids=lambda m: " ".join(a.rsplit("/", 1)[-1] for a in m))
def test_a_device_the_robot_lacks_is_refused_at_its_place(tmp_path, cli, mode, case):
    device, says = REFUSED[case]
    path = _variant(tmp_path, device, "variant.owl")
    result = cli(str(path), *mode)
    assert result.status == 1, result.err
    line = next(i for i, text in enumerate(path.read_text().splitlines(), 1) if f"deviceUsed value {device}" in text)
    assert f"variant.owl:{line}:9: error: step CloseGripperForGrasping {says[0]}" in result.err
    assert says[1] in result.err
    assert not ran(result), result.out


def test_the_requirements_report_counts_the_missing_part(tmp_path, cli):
    path = _variant(tmp_path, ":robotLeftTentacle", "tentacle.owl")
    text = cli(str(path), "--robot", ROBOT_OWL, "--emit", "requirements")
    lines = text.out.splitlines()
    assert lines[0] == "requirements of ServeADrink on robot recompile_mm_robot1: infeasible, 1 missing"
    assert lines[-1] == "missing: part:robotLeftTentacle@CloseGripperForGrasping"
    data = json.loads(cli(str(path), "--robot", ROBOT_URDF, "--emit", "requirements", "--format", "json").out)
    assert data["feasible"] is False and data["missing"] == ["part:robotLeftTentacle@CloseGripperForGrasping"]


def test_a_typed_part_of_a_class_the_robot_lacks_is_refused(tmp_path, cli):
    path = _variant(tmp_path, ":robotSuctionCup", "typed.owl")
    text = path.read_text().replace("Individual: :parkingpose",
                                    "Individual: :robotSuctionCup\n    Types: knowrob:SuctionCup\n\n"
                                    "Individual: :parkingpose")
    path.write_text(text)
    result = cli(str(path), "--robot", ROBOT_OWL, "--emit", "requirements")
    assert result.status == 1
    assert "uses robotSuctionCup (deviceUsed), a SuctionCup, which robot recompile_mm_robot1 does not have " \
           "[E0630]" in result.err


def test_the_bundled_recipe_meets_the_robot(cli):
    for mode in MODES:
        result = cli(str(ROOT / "recipes" / "serve_a_drink.owl"), *mode)
        assert result.status == 0, (mode, result.err)
        assert "E063" not in result.err and "W063" not in result.err


def test_a_two_handed_robot_is_told_by_its_sides(tmp_path, cli, corpus):
    pr2 = str(corpus / PR2)
    left = cli(str(_variant(tmp_path, ":robotLeftGripper", "left.owl")), *corpus_search_path(corpus),
               "--robot", pr2, "--emit", "requirements")
    assert "E063" not in left.err  # PR2 has a left gripper too
    tentacle = cli(str(_variant(tmp_path, ":robotLeftTentacle", "tentacle.owl")), *corpus_search_path(corpus),
                   "--robot", pr2, "--emit", "requirements")
    assert tentacle.status == 1
    assert "which robot PR2Robot1 does not have [E0630]" in tentacle.err
    assert "a left and a right gripper (pr2_left_gripper, pr2_right_gripper)" in tentacle.err


def test_the_corpus_recipe_with_swapped_roles_is_a_note(cli, corpus):
    serve = corpus / "knowrob/knowrob_actions/owl/serve_drink.owl"
    plain = cli(str(serve), "-I", str(corpus), "--robot", str(corpus / PR2), "--emit", "requirements")
    assert plain.status == 0, plain.err
    assert "N0632" not in plain.err  # the corpus recipe compiles and matches as it always did
    result = cli(str(serve), "-I", str(corpus), "--robot", str(corpus / PR2), "--emit", "requirements", "-v")
    assert result.status == 0, result.err
    assert "serve_drink.owl:313:21: note: step GraspObjectWithRightGripper uses DrinkingBottle (deviceUsed) " \
           "and acts on robotRightGripper, the robot's own part: the two roles look swapped [N0632]" in result.err
    assert result.err.count("[N0632]") == 1
    assert result.out == plain.out


def _des(value: str, kind: str = "individual", types=()) -> Designator:
    return Designator(KNOWROB + "deviceUsed", kind, value, "value", tuple(types))


def test_classify_by_class_and_by_name():
    k = Knowledge(parents={KNOWROB + "HolderGripper": (KNOWROB + "PhysicalDevice",),
                           KNOWROB + "Tap-PlumbingFixture": (KNOWROB + "PhysicalDevice",),
                           KNOWROB + "DrinkingBottle": (KNOWROB + "Container",), KNOWROB + "PhysicalDevice": ()})
    assert classify(_des("x#g", types=(KNOWROB + "HolderGripper",)), k)[0] == "part"  # a device naming a body part
    assert classify(_des("x#tap", types=(KNOWROB + "Tap-PlumbingFixture",)), k)[0] == "device"  # the world's
    assert classify(_des(KNOWROB + "DrinkingBottle", kind="class"), k)[0] == "thing"
    assert classify(_des("x#robotLeftTentacle"), k) == ("part", ())  # untyped: the robot's, by its name


def test_a_broken_urdf_is_still_the_simulations_located_error(tmp_path, cli):
    urdf = tmp_path / "broken.urdf"
    urdf.write_text(Path(ROBOT_URDF).read_text()[:3000])  # cut off mid-element: no self-model to check against
    result = cli(str(ROOT / "recipes" / "serve_a_drink.owl"), "--run", "--robot", str(urdf))
    assert result.status == 1
    assert f"{urdf}:1:1: error: cannot parse robot description" in result.err and "[E0706]" in result.err
    assert "E0000" not in result.err and not ran(result)

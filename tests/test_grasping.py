"""compiler/grasping.py: grasping what the gripper cannot hold is refused before the run."""
from __future__ import annotations

import pytest

from recompile.compiler.diagnostics import display_path
from recompile.compiler.grasping import fixed_kind, gripper_of_urdf
from recompile.compiler.world import MapObject
from recompile.runtime.robots import URDF_PATH
from recompile.runtime.worlds import DEFAULT_WORLD
from support import CLOSE_GRIPPER, ROOT, bundled_variant, ran

K = "http://knowrob.org/kb/knowrob.owl#"
ROOM = ROOT / "runtime" / "worlds" / "hospital_room.owl"
BOTTLE = """<knowrob:DrinkingBottle rdf:about="#bottle1">
        <knowrob:depthOfObject rdf:datatype="&xsd;float">0.05</knowrob:depthOfObject>
        <knowrob:widthOfObject rdf:datatype="&xsd;float">0.05</knowrob:widthOfObject>"""
RUNS = (("--run",), ("--run", "--dry-run"))


@pytest.mark.parametrize("mode", RUNS, ids=" ".join)
def test_grasping_the_cabinet_is_refused(tmp_path, cli, mode):
    path = bundled_variant(tmp_path, CLOSE_GRIPPER, CLOSE_GRIPPER.replace("value map:bottle1", "value map:cabinet1"),
                           "cabinet_grasp.owl")
    result = cli(str(path), *mode)
    assert result.status == 1
    line = next(i for i, text in enumerate(path.read_text().splitlines(), 1) if "value map:cabinet1" in text)
    assert f"cabinet_grasp.owl:{line}:9: error: step GraspBottle/CloseGripperForGrasping grasps cabinet1, but " \
           "cabinet1 is a Cabinet-PieceOfFurniture: fixed in the world, the gripper cannot take it [E0708]" in result.err
    # the bundled files are named where they are installed (a checkout, or site-packages)
    assert f"cabinet1 is 0.50 m deep, 0.60 m wide and 0.80 m high in {display_path(str(DEFAULT_WORLD))}" in result.err
    assert not ran(result), result.out


@pytest.mark.parametrize("mode", RUNS, ids=" ".join)
def test_grasping_a_bottle_wider_than_the_gripper_opens_is_refused(tmp_path, cli, mode):
    room = bundled_variant(tmp_path, BOTTLE, BOTTLE.replace("0.05", "0.12"), "big_bottle.owl", source=ROOM)
    result = cli(str(ROOT / "recipes" / "serve_a_drink.owl"), *mode, "--world", str(room))
    assert result.status == 1
    assert "serve_a_drink.owl:222:9: error: step GraspBottle/CloseGripperForGrasping grasps bottle1, but bottle1 " \
           "is 0.12 m wide; the gripper opens 0.10 m [E0709]" in result.err
    assert "the gripper opens 0.10 m: the upper limits of the finger joints below gripper_link in " \
           f"{display_path(str(URDF_PATH))}" in result.err
    assert not ran(result), result.out


def test_a_bottle_that_fits_runs(tmp_path, cli):
    room = bundled_variant(tmp_path, BOTTLE, BOTTLE.replace("0.05", "0.09"), "snug.owl", source=ROOM)
    result = cli(str(ROOT / "recipes" / "serve_a_drink.owl"), "--run", "--dry-run", "--world", str(room))
    assert result.status == 0, result.err
    assert "success:" in result.out


def test_without_the_maps_sizes_nothing_is_said(tmp_path, cli):
    unsized = BOTTLE.split("\n")[0]  # the bottle without its depth and width
    room = bundled_variant(tmp_path, BOTTLE, unsized, "unsized.owl", source=ROOM)
    result = cli(str(ROOT / "recipes" / "serve_a_drink.owl"), "--run", "--dry-run", "--world", str(room))
    assert result.status == 0, result.err
    assert "E0709" not in result.err and "success:" in result.out


def test_fixed_by_class_ancestry_or_hinge():
    def obj(*types, hinged=None):
        return MapObject("m#x", tuple(K + t for t in types), (0.1, 0.1, 0.1), None, hinged_to=hinged)

    assert fixed_kind(obj("Cabinet-PieceOfFurniture"), {}) == "a Cabinet-PieceOfFurniture"
    assert fixed_kind(obj("Kommode"), {K + "FurniturePiece": frozenset({K + "Kommode"})}) == \
        "a Kommode, a kind of FurniturePiece"
    assert fixed_kind(obj("Handle", hinged="m#door1"), {}) == "hinged to door1"
    assert fixed_kind(obj("DrinkingBottle"), {K + "Container": frozenset({K + "DrinkingBottle"})}) is None


def test_the_opening_comes_from_the_finger_joint_limits(tmp_path):
    gripper = gripper_of_urdf(str(ROOT / "runtime" / "robots" / "recompile_mm.urdf"))
    assert (gripper.name, gripper.opening) == ("GripperComposition", 0.1)
    wide = tmp_path / "wide.urdf"
    wide.write_text((ROOT / "runtime" / "robots" / "recompile_mm.urdf").read_text()
                    .replace('<limit lower="0" upper="0.05" effort="60"', '<limit lower="0" upper="0.2" effort="60"'))
    assert gripper_of_urdf(str(wide)).opening == 0.4
    assert gripper_of_urdf(str(tmp_path / "missing.urdf")) is None

"""`recompile RECIPE --run` end to end, through the CLI, in PyBullet.

The final state is read from the backend just before the run closes it
(SimBackend.close is wrapped), so the assertions are about the world the
recipe left behind: where the bottle is, whether the hand still holds it.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from recompile.runtime.sim.backend import SimBackend

ROOT = Path(__file__).resolve().parents[2]
RECIPE = str(ROOT / "recipes" / "serve_a_drink.owl")
BUNDLED = ROOT / "runtime" / "worlds" / "hospital_room.owl"
MAP = "http://www.roboearth.org/kb/map_hospital_room.owl#"


@pytest.fixture
def final(monkeypatch):
    """Runs `cli(...)` and returns (result, final state dict) of the simulation."""
    from support import run_cli

    states = []
    original = SimBackend.close

    def close(self):
        if self.client >= 0:
            world = self.world
            states.append({
                "state": self.final_state(),
                "bottle": world.center(MAP + "bottle1") if MAP + "bottle1" in world.bodies else None,
                "support": world.support_of(MAP + "bottle1") if MAP + "bottle1" in world.bodies else None,
                "inside": world.container_at(world.center(MAP + "bottle1")) if MAP + "bottle1" in world.bodies
                else None,
                "holding": self.holding,
                "bed": world.aabb(MAP + "bed1") if MAP + "bed1" in world.bodies else None,
                "door": world.door_angle(MAP + "door1") if MAP + "door1" in world.bodies else None,
                "base": self.robot.base_pose(),
            })
        original(self)

    monkeypatch.setattr(SimBackend, "close", close)

    def run(*argv):
        result = run_cli(*argv)
        return result, (states[-1] if states else None)

    return run


def test_serve_a_drink_runs_and_leaves_the_bottle_released_over_the_bed(final):
    result, end = final(RECIPE, "--run")
    assert result.status == 0, result.out + result.err
    lines = result.out.splitlines()
    for step, primitive in (("MoveBaseToCabinet", "move_base"), ("OpenCabinetDoor", "open_door"),
                            ("GraspBottle/CloseGripperForGrasping", "grasp"),
                            ("OpenGripperForHandover", "open_gripper")):
        assert any(f"{step}  {primitive}  started" in line for line in lines)
        assert any(f"{step}  {primitive}  success" in line for line in lines)
    assert lines[-1].startswith("success: ServeADrink in ") and "real-time factor" in lines[-1]
    assert "Traceback" not in result.err
    # the bottle is no longer held, and it stands on the bed
    assert end["holding"] is None and end["support"] == MAP + "bed1"
    assert end["inside"] is None  # it has left cabinet1, where it stood behind the door
    lo, hi = end["bed"]
    assert lo[0] < end["bottle"][0] < hi[0] and lo[1] < end["bottle"][1] < hi[1]
    assert end["bottle"][2] == pytest.approx(hi[2] + 0.075, abs=0.01)
    assert end["door"] >= np.radians(60)


def test_two_runs_end_in_the_same_state_within_1e_6(final):
    _, first = final(RECIPE, "--run")
    _, second = final(RECIPE, "--run")
    a, b = first["state"], second["state"]
    assert [name for name, _ in a] == [name for name, _ in b]
    for (name, va), (_, vb) in zip(a, b):
        assert np.max(np.abs(np.array(va) - np.array(vb))) <= 1e-6, name


def test_the_corpus_serve_drink_recipe_runs_on_the_corpus_map(final, corpus):
    owl = corpus / "roboearth" / "re_ontology" / "owl"
    result, end = final(str(corpus / "knowrob" / "knowrob_actions" / "owl" / "serve_drink.owl"), "--run",
                        "--world", str(owl / "map_hospital_room.owl"),
                        "-I", str(owl), "-I", str(corpus / "knowrob" / "ias_knowledge_base" / "owl"), "-v")
    assert result.status == 0, result.out + result.err
    assert result.out.splitlines()[-1].startswith("success: ServeADrink")
    assert "GraspObjectWithRightGripper/CloseGripperForGrasping  grasp  success" in result.out
    # the map's notes (shown with -v) say what the simulation had to correct
    assert "N0701" in result.err and "bed1 stands on the floor" in result.err
    assert end["holding"] is None and end["support"] == MAP + "bed1"


def test_an_unreachable_bottle_fails_its_step_with_the_reason_and_exit_1(final, tmp_path):
    # the same room with cabinet1 2 m tall: the bottle on it is out of the arm's reach
    text = BUNDLED.read_text()
    assert text.count(">0.5151<") == 1  # the bottle's height, inside the cabinet
    text = text.replace(">0.5151<", ">2.0751<")
    text = text.replace('<knowrob:heightOfObject rdf:datatype="&xsd;float">0.8</knowrob:heightOfObject>',
                        '<knowrob:heightOfObject rdf:datatype="&xsd;float">2.0</knowrob:heightOfObject>', 1)
    text = text.replace('<knowrob:m23 rdf:datatype="&xsd;float">0.4</knowrob:m23>',
                        '<knowrob:m23 rdf:datatype="&xsd;float">1.0</knowrob:m23>', 1)
    world = tmp_path / "tall_cabinet.owl"
    world.write_text(text)
    result, end = final(RECIPE, "--run", "--world", str(world))
    assert result.status == 1
    last = result.out.splitlines()[-1]
    assert last.startswith("failure: step MoveBaseToGraspPose (move_base): ")
    assert "outside the arm's range" in last and "height 2.0" in last
    assert "MoveBaseToGraspPose  move_base  failure" in result.out
    assert "HandoverObject" not in result.out  # nothing after the failed step started
    assert "Traceback" not in result.err


SHORT = """Prefix: : <http://example.org/short#>
Prefix: knowrob: <http://knowrob.org/kb/knowrob.owl#>
Prefix: map: <http://www.roboearth.org/kb/map_hospital_room.owl#>

Ontology: <http://example.org/short>

Individual: :nearBed
    Types: knowrob:Point2D
    Facts: knowrob:inReachOf map:bed1

Class: :GoToBed
    SubClassOf:
        knowrob:Translation-LocationChange,
        knowrob:toLocation value :nearBed

Class: :VisitBed
    SubClassOf:
        knowrob:subAction some :GoToBed
"""


def test_snapshot_and_recording_are_written(final, tmp_path):
    from PIL import Image

    recipe = tmp_path / "visit.owl"
    recipe.write_text(SHORT)
    png, gif = tmp_path / "end.png", tmp_path / "run.gif"
    result, end = final(str(recipe), "--run", "--snapshot", str(png), "--record", str(gif))
    assert result.status == 0, result.out + result.err
    with Image.open(png) as im:
        assert im.format == "PNG" and im.size == (640, 480)
        assert len(im.convert("RGB").getcolors(maxcolors=1 << 24)) > 20  # a scene, not a blank image
    with Image.open(gif) as im:
        assert im.format == "GIF" and im.n_frames >= 10  # 10 frames a simulated second
        first = np.asarray(im.convert("RGB"))
        im.seek(im.n_frames - 1)
        last = np.asarray(im.convert("RGB"))
    assert np.any(first != last)  # the robot moved between the first and the last frame


def test_an_unwritable_picture_format_is_refused_before_the_run(cli, tmp_path):
    result = cli(RECIPE, "--run", "--record", str(tmp_path / "run.avi"))
    assert result.status == 1 and "unsupported picture format .avi" in result.err
    assert "started" not in result.out


def test_gui_without_a_display_warns_and_runs_headless(cli, tmp_path, monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    recipe = tmp_path / "visit.owl"
    recipe.write_text(SHORT)
    result = cli(str(recipe), "--run", "--gui")
    assert result.status == 0, result.err
    assert "warning: --gui: no display" in result.err and "[W0704]" in result.err
    assert result.out.splitlines()[-1].startswith("success: VisitBed")


def test_a_urdf_that_is_no_mobile_manipulator_is_refused_with_its_location(cli, tmp_path):
    urdf = tmp_path / "arm.urdf"
    urdf.write_text('<robot name="arm"><link name="base"/></robot>\n')
    recipe = tmp_path / "visit.owl"
    recipe.write_text(SHORT)
    result = cli(str(recipe), "--run", "--robot", str(urdf))
    assert result.status == 1
    assert f"{urdf}:1:1: error:" in result.err and "[E0706]" in result.err and "base_x_joint" in result.err
    assert "Traceback" not in result.err and "started" not in result.out


def test_mp4_without_ffmpeg_is_refused_before_the_run(cli, tmp_path):
    import shutil

    if shutil.which("ffmpeg") is not None:
        pytest.skip("ffmpeg is installed here: MP4 recording is available")
    result = cli(RECIPE, "--run", "--record", str(tmp_path / "run.mp4"))
    assert result.status == 1 and "needs ffmpeg" in result.err and "[E0704]" in result.err
    assert "started" not in result.out and not (tmp_path / "run.mp4").exists()


def test_serve_a_drink_also_runs_on_the_corpus_map(final, corpus):
    world = corpus / "roboearth" / "re_ontology" / "owl" / "map_hospital_room.owl"
    result, end = final(RECIPE, "--run", "--world", str(world))
    assert result.status == 0, result.out + result.err
    assert end["holding"] is None and end["support"] == MAP + "bed1"
    assert end["door"] >= np.radians(60)

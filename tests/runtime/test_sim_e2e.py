"""`recompile RECIPE --run` end to end, through the CLI, in PyBullet.

The final state is read from the backend just before the run closes it
(SimBackend.close is wrapped), so the assertions are about the world the
recipe left behind: where the bottle is, whether the hand still holds it.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from recompile.compiler.diagnostics import display_path
from recompile.runtime.sim.backend import SimBackend
from recompile.runtime.worlds import DEFAULT_WORLD

pytestmark = pytest.mark.slow  # whole simulated runs

ROOT = Path(__file__).resolve().parents[2]
RECIPE = str(ROOT / "recipes" / "serve_a_drink.owl")
BUNDLED = DEFAULT_WORLD  # the installed package's copy, which the run names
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


def test_the_emitted_xml_runs_in_the_simulation_as_its_recipe_does(final, tmp_path):
    # recompile RECIPE --emit xml, then recompile tree.xml --run: the same steps, the same world at the end
    from support import run_cli

    xml = tmp_path / "serve.xml"
    assert run_cli(RECIPE, "--emit", "xml", "-o", str(xml)).status == 0
    from_recipe, a = final(RECIPE, "--run")
    from_xml, b = final(str(xml), "--run")
    assert from_xml.status == from_recipe.status == 0, from_xml.out + from_xml.err

    def steps(out):
        return [line for line in out.splitlines() if not line.startswith("success: ")]
    assert steps(from_xml.out) == steps(from_recipe.out)
    assert [name for name, _ in a["state"]] == [name for name, _ in b["state"]]
    for (name, va), (_, vb) in zip(a["state"], b["state"]):
        assert np.max(np.abs(np.array(va) - np.array(vb))) <= 1e-6, name
    assert b["holding"] is None and b["support"] == MAP + "bed1"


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


SERVE_DRINK = ("knowrob/knowrob_actions/owl/serve_drink.owl", "knowrob@a1773154/knowrob_actions/owl/serve_drink.owl",
               "roboearth/re_ontology/owl/serve_drink.owl")


@pytest.mark.parametrize("recipe", SERVE_DRINK)
def test_the_corpus_serve_drink_recipes_run_in_the_map_they_name_under_plain_run(final, corpus, recipe):
    # Their bottle1 stands on cabinet1 (the bundled room keeps it behind door1, which they
    # never open): the map their objects belong to is found on the search path and used.
    result, end = final(str(corpus / recipe), "-I", str(corpus), "--run")
    assert result.status == 0, result.out + result.err
    lines = result.out.splitlines()
    assert lines[0] == ("world: " + display_path(str(corpus / "roboearth/re_ontology/owl/map_hospital_room.owl"))
                        + ": the map of the recipe's objects bed1, bottle1 "
                        "(<http://www.roboearth.org/kb/map_hospital_room.owl>); --world MAP runs elsewhere")
    assert lines[-1].startswith("success: ServeADrink")
    assert end["holding"] is None and end["support"] == MAP + "bed1"


def test_the_bundled_world_runs_when_the_recipes_map_is_not_on_the_search_path(final):
    result, _ = final(RECIPE, "--run", "--dry-run")
    assert not result.out.startswith("world:")
    result, end = final(RECIPE, "--run")
    assert result.status == 0 and not result.out.startswith("world:")
    assert end["door"] >= np.radians(60)  # the bundled room: the bottle was behind door1


def test_an_object_the_world_lacks_is_a_located_error_before_the_robot_moves(cli, tmp_path):
    recipe = tmp_path / "visit.owl"
    recipe.write_text(SHORT.replace("map:bed1", "map:bed7"))
    result = cli(str(recipe), "--run")
    assert result.status == 1
    # at the step's designator that is relative to bed7, naming the map it looked in
    line = SHORT.splitlines().index("        knowrob:toLocation value :nearBed") + 1
    assert f"{recipe}:{line}:9: error: object bed7 is not in the world {BUNDLED} [E0707]" in result.err
    assert "the map has bed1, bottle1, cabinet1" in result.err and "--world MAP" in result.err
    assert "started" not in result.out and "Traceback" not in result.err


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
        assert im.format == "GIF" and im.n_frames >= 3  # a frame every 0.4 s simulated (identical ones merged)
        first = np.asarray(im.convert("RGB"))
        im.seek(im.n_frames - 1)
        last = np.asarray(im.convert("RGB"))
    assert np.any(first != last)  # the robot moved between the first and the last frame


def test_a_recording_keeps_the_bottles_colour_follows_the_steps_and_says_it_slows_the_run(final, tmp_path):
    from PIL import Image

    from recompile.compiler.namespaces import KNOWROB
    from recompile.compiler.world import MapObject
    from recompile.runtime.sim.world import _colour

    gif = tmp_path / "run.gif"
    result, _ = final(RECIPE, "--run", "--record", str(gif))
    assert result.status == 0, result.out + result.err
    first = result.out.splitlines()[0]
    assert first.startswith(f"recording {gif}: ") and "slows the run" in first
    # the bottle's colour, as world.py gives it, shaded by the renderer's light
    bottle = _colour(MapObject(MAP + "bottle1", (KNOWROB + "DrinkingBottle",), (0.05, 0.05, 0.15), None))
    r, g, b = (np.array(bottle[:3]) * 255).astype(int)
    assert b > g > r  # blue

    def bottle_pixels(frame):
        rgb = frame.astype(int)
        # the bottle's hue: blue well above green above red, whatever the shading
        return int(np.sum((rgb[:, :, 2] - rgb[:, :, 0] > (b - r) // 2) & (rgb[:, :, 2] > rgb[:, :, 1] + 15)))

    with Image.open(gif) as im:
        frames = []
        for i in range(im.n_frames):
            im.seek(i)
            frames.append(np.asarray(im.convert("RGB")))
    assert frames[0].shape == (240, 320, 3)
    seen = [i for i, f in enumerate(frames) if bottle_pixels(f[16:]) >= 4]
    assert len(seen) >= len(frames) // 4, (len(seen), len(frames))  # once the door is open, the bottle is blue
    # the caption (the top band) names the running step: it changes as the steps do
    captions = {(f[:16] > 128).tobytes() for f in frames}
    assert len(captions) >= 6
    assert all(np.any(f[:16] > 200) for f in frames[1:])  # white text on the dark band


def test_an_unwritable_picture_format_is_refused_before_the_run(cli, tmp_path):
    result = cli(RECIPE, "--run", "--record", str(tmp_path / "run.avi"))
    assert result.status == 2  # a usage error, before anything is read
    assert "--record writes a GIF animation (.gif) or an MP4 video (.mp4), not .avi" in result.err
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


def test_mp4_without_any_ffmpeg_is_refused_before_the_run(cli, tmp_path, monkeypatch):
    from recompile.runtime.sim import record

    monkeypatch.setattr(record, "ffmpeg", lambda: None)  # neither on PATH nor from imageio-ffmpeg
    result = cli(RECIPE, "--run", "--record", str(tmp_path / "run.mp4"))
    assert result.status == 1 and "needs ffmpeg" in result.err and "[E0704]" in result.err
    assert "started" not in result.out and not (tmp_path / "run.mp4").exists()


def test_mp4_is_written_with_the_ffmpeg_of_imageio_ffmpeg(final, tmp_path, monkeypatch):
    import shutil

    import imageio_ffmpeg

    monkeypatch.setattr(shutil, "which", lambda name, *a, **k: None)  # no system ffmpeg
    recipe = tmp_path / "visit.owl"
    recipe.write_text(SHORT)
    mp4 = tmp_path / "run.mp4"
    result, _ = final(str(recipe), "--run", "--record", str(mp4))
    assert result.status == 0, result.out + result.err
    reader = imageio_ffmpeg.read_frames(str(mp4))
    meta = next(reader)
    frames = [np.frombuffer(f, dtype=np.uint8).reshape(240, 320, 3) for f in reader]
    assert meta["size"] == (320, 240) and len(frames) >= 3
    assert np.any(frames[0] != frames[-1])  # the robot moved


def test_serve_a_drink_also_runs_on_the_corpus_map(final, corpus):
    world = corpus / "roboearth" / "re_ontology" / "owl" / "map_hospital_room.owl"
    result, end = final(RECIPE, "--run", "--world", str(world))
    assert result.status == 0, result.out + result.err
    assert end["holding"] is None and end["support"] == MAP + "bed1"
    assert end["door"] >= np.radians(60)

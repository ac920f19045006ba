"""The command line: exit codes, output files, matching before emitting and running."""
from __future__ import annotations

import os
import stat
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
RECIPE = str(ROOT / "recipes" / "serve_a_drink.owl")
URDF = str(ROOT / "runtime" / "robots" / "recompile_mm.urdf")


def test_usage_errors_exit_2(cli):
    assert cli().status == 2
    bad = cli(RECIPE, "--emit", "nonsense")
    assert bad.status == 2 and "invalid choice" in bad.err


def test_output_file_is_written_whole_with_the_usual_mode(cli, tmp_path):
    out = tmp_path / "tree.xml"
    result = cli(RECIPE, "--emit", "xml", "-o", str(out))
    assert result.status == 0 and result.out == ""
    assert out.read_text(encoding="utf-8").startswith("<?xml")
    mode = stat.S_IMODE(out.stat().st_mode)
    umask = os.umask(0)
    os.umask(umask)
    assert mode == 0o666 & ~umask
    assert [p.name for p in tmp_path.iterdir()] == ["tree.xml"]  # no temporary file left behind


def test_a_failed_compilation_leaves_the_output_file_alone(cli, tmp_path):
    bad = tmp_path / "bad.omn"
    bad.write_text("Prefix: : <http://e.org/x#>\nClass: A SubClassOf: p some and\n", encoding="utf-8")
    out = tmp_path / "out.xml"
    out.write_text("previous contents", encoding="utf-8")
    result = cli(str(bad), "--emit", "xml", "-o", str(out))
    assert result.status == 1 and f"{bad}:2:" in result.err and "[E0101]" in result.err
    assert out.read_text(encoding="utf-8") == "previous contents"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.omn", "out.xml"]


def test_a_urdf_robot_is_matched_through_its_generated_self_model(cli, tmp_path):
    # In the bundled world it runs in, the simulated robot perceives every object.
    result = cli(RECIPE, "--robot", URDF)
    assert result.status == 0, result.err
    assert "GraspBottle" in result.out
    # In a world without drinking bottles it has no model of one: the recipe is infeasible.
    world = (ROOT / "runtime" / "worlds" / "hospital_room.owl").read_text(encoding="utf-8")
    world = world.replace("knowrob:DrinkingBottle", "knowrob:Box-Container")
    assert "DrinkingBottle" not in world
    (tmp_path / "no_bottles.owl").write_text(world, encoding="utf-8")
    result = cli(RECIPE, "--robot", URDF, "--world", str(tmp_path / "no_bottles.owl"))
    assert result.status == 1 and result.out == ""
    assert "[E0612]" in result.err and "DrinkingBottle" in result.err


def test_robot_is_matched_before_anything_is_emitted(cli, corpus, tmp_path):
    recipe = corpus / "roboearth" / "re_ontology" / "owl" / "serve_drink.owl"
    pr2 = corpus / "knowrob" / "mod_srdl" / "owl" / "PR2.owl.in"
    out = tmp_path / "t.xml"
    result = cli(str(recipe), "-I", str(corpus), "--robot", str(pr2), "--emit", "xml", "-o", str(out))
    assert result.status == 1
    assert "[E0612]" in result.err and "DrinkingBottle" in result.err
    assert not out.exists()
    # the paper-era recipe is feasible on the PR2: the tree is printed
    ok = cli(str(corpus / "knowrob" / "knowrob_actions" / "owl" / "serve_drink.owl"), "-I", str(corpus),
             "--robot", str(pr2))
    assert ok.status == 0, ok.err
    assert ok.out.startswith("[-] ServeADrink")


def test_run_refuses_a_recipe_the_named_robot_cannot_perform(cli, corpus):
    recipe = corpus / "roboearth" / "re_ontology" / "owl" / "serve_drink.owl"
    pr2 = corpus / "knowrob" / "mod_srdl" / "owl" / "PR2.owl.in"
    result = cli(str(recipe), "-I", str(corpus), "--robot", str(pr2), "--run", "--dry-run")
    assert result.status == 1 and "[E0612]" in result.err
    assert "started" not in result.out  # nothing ticked

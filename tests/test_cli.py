"""The command line: exit codes, output files, matching before emitting and running."""
from __future__ import annotations

import pytest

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


# --- flags mean something or are refused -------------------------------------


def test_run_only_flags_without_run_are_usage_errors(cli, tmp_path):
    for flags in (["--world", RECIPE], ["--gui"], ["--snapshot", str(tmp_path / "s.png")],
                  ["--record", str(tmp_path / "r.gif")], ["--dry-run"]):
        result = cli(RECIPE, *flags)
        assert result.status == 2 and result.out == "", flags
        assert f"recompile: error: {flags[0]} only means something with --run" in result.err


def test_pictures_of_a_dry_run_are_refused(cli, tmp_path):
    for flag, name in (("--snapshot", "s.png"), ("--record", "r.gif")):
        result = cli(RECIPE, "--run", "--dry-run", flag, str(tmp_path / name))
        assert result.status == 2 and f"recompile: error: {flag} needs the simulation" in result.err
        assert not (tmp_path / name).exists()


def test_format_only_with_an_emit_that_takes_it(cli):
    for argv in ([RECIPE, "--format", "json"], [RECIPE, "--emit", "xml", "--format", "text"]):
        result = cli(*argv)
        assert result.status == 2 and "--format goes with --emit model, --emit requirements, --emit robot" in result.err
    assert cli(RECIPE, "--emit", "requirements", "--format", "json").status == 0


def test_world_goes_with_a_urdf_robot(cli):
    world = str(ROOT / "runtime" / "worlds" / "hospital_room.owl")
    assert cli(RECIPE, "--robot", URDF, "--world", world).status == 0
    assert cli(URDF, "--emit", "robot", "--world", world).status == 0
    assert cli(RECIPE, "--robot", str(ROOT / "runtime" / "robots" / "recompile_mm.owl"), "--world", world).status == 2


# --- diagnostics: in order, quiet, each once ----------------------------------

LISTING = """Prefix: : <http://example.org/r#>
Prefix: knowrob: <http://knowrob.org/kb/knowrob.owl#>
Ontology: <http://example.org/r>
Class: :R
    SubClassOf:
        knowrob:Action
        knowrob:subAction some :A
        knowrob:subAction some :B
        knowrob:subAction some :C
        knowrob:subAction some :D
        knowrob:subAction some :E
        knowrob:subAction some :F
        knowrob:orderingConstraints value :O1
Individual: :O1
    Types: knowrob:PartialOrdering-Strict
    Facts: knowrob:occursBeforeInOrdering :A, knowrob:occursAfterInOrdering :B
"""


def test_a_run_of_one_warning_collapses_after_three(cli, tmp_path):
    path = tmp_path / "listing.omn"
    path.write_text(LISTING, encoding="utf-8")
    result = cli(str(path), "--emit", "json")
    assert result.status == 0, result.err
    assert result.err.count("[W0101]") == 4  # three shown, one line for the rest
    assert result.err.count(": warning: missing ','") == 3
    assert f"{path}: ... and 4 more like this [W0101]\n" in result.err
    assert cli(str(path), "--emit", "json", "-v").err.count(": warning: missing ','") == 7  # -v: every one


def test_notes_only_with_verbose(cli, corpus):
    recipe = str(corpus / "knowrob" / "knowrob_actions" / "owl" / "serve_drink.owl")
    quiet = cli(recipe, "-I", str(corpus))
    assert quiet.status == 0 and ": note:" not in quiet.err and "[N" not in quiet.err
    loud = cli(recipe, "-I", str(corpus), "-v")
    assert "[N0215]" in loud.err and ": note:" in loud.err  # redundant ordering constraints, a note


def test_the_import_hint_is_not_given_with_dash_i(cli, tmp_path):
    path = tmp_path / "r.omn"
    path.write_text("Prefix: : <http://example.org/r#>\nPrefix: knowrob: <http://knowrob.org/kb/knowrob.owl#>\n"
                    "Prefix: gone: <http://example.org/gone.owl#>\nOntology: <http://example.org/r>\n"
                    "Class: :R\n    SubClassOf: knowrob:Action, knowrob:subAction some :A\n"
                    "Class: :A\n    SubClassOf: gone:Juggling\n", encoding="utf-8")
    without = cli(str(path), "--emit", "json")
    with_i = cli(str(path), "--emit", "json", "-I", str(tmp_path))
    assert "[W0221]" in without.err and "add its folder with -I DIR" in without.err
    assert "[W0221]" in with_i.err and "-I DIR" not in with_i.err
    assert "not found beside the file or in the -I folders" in with_i.err


def test_identical_diagnostics_are_printed_once():
    from recompile.compiler.diagnostics import Printer, Reporter, Span

    reporter = Reporter()
    for _ in range(2):
        reporter.warning("W9999", "twice", Span("f.omn", 1, 1))
    out = []
    printer = Printer(out.append)
    printer.flush(reporter)
    printer.finish(reporter)
    assert "".join(out).count("twice") == 1


def test_compile_warnings_come_before_the_run(cli, corpus):
    recipe = str(corpus / "knowrob" / "knowrob_actions" / "owl" / "serve_drink.owl")
    import contextlib
    import io

    from recompile.cli import main

    both = io.StringIO()
    both.buffer = io.BytesIO()  # type: ignore[attr-defined]
    with contextlib.redirect_stdout(both), contextlib.redirect_stderr(both):
        status = main([recipe, "-I", str(corpus), "--run", "--dry-run"])
    text = both.getvalue()
    assert status == 0, text
    assert "[W0402]" in text and "started" in text
    assert text.index("[W0402]") < text.index("started") < text.index("success:")


# --- the usual manners ----------------------------------------------------------


def test_version(cli):
    import recompile

    result = cli("--version")
    assert result.status == 0 and result.out == f"recompile {recompile.__version__}\n"


def test_help_groups_formats_examples_and_exit_codes(cli):
    result = cli("--help")
    assert result.status == 0
    for heading in ("input:", "output:", "robot:", "run:", "formats (--emit):", "examples:", "exit status:"):
        assert heading in result.out
    assert "  requirements every step's requirements" in result.out


def test_dash_reads_standard_input(cli, monkeypatch, tmp_path):
    import io

    text = Path(RECIPE).read_bytes()
    monkeypatch.setattr("sys.stdin", io.TextIOWrapper(io.BytesIO(text)))
    result = cli("-", "--emit", "xml")
    assert result.status == 0, result.err
    assert result.out == cli(RECIPE, "--emit", "xml").out
    bad = b"Prefix: : <http://e.org/x#>\nClass: A SubClassOf: p some and\n"
    monkeypatch.setattr("sys.stdin", io.TextIOWrapper(io.BytesIO(bad)))
    result = cli("-", "--stdin-name", "typed.omn")
    assert result.status == 1 and "typed.omn:2:" in result.err and "[E0101]" in result.err
    assert "Class: A SubClassOf: p some and" in result.err  # the line is shown
    monkeypatch.setattr("sys.stdin", io.TextIOWrapper(io.BytesIO(bad)))
    assert "<stdin>:2:" in cli("-").err


def test_several_files_are_merged(cli, tmp_path):
    steps = tmp_path / "steps.omn"
    steps.write_text("Prefix: : <http://example.org/r#>\nPrefix: knowrob: <http://knowrob.org/kb/knowrob.owl#>\n"
                     "Ontology: <http://example.org/steps>\n"
                     "Class: :A\n    SubClassOf: knowrob:Reaching\n", encoding="utf-8")
    recipe = tmp_path / "r.omn"
    recipe.write_text("Prefix: : <http://example.org/r#>\nPrefix: knowrob: <http://knowrob.org/kb/knowrob.owl#>\n"
                      "Ontology: <http://example.org/r>\n"
                      "Class: :R\n    SubClassOf: knowrob:Action, knowrob:subAction some :A\n", encoding="utf-8")
    alone = cli(str(recipe))
    merged = cli(str(recipe), str(steps))
    assert alone.status == 0 and merged.status == 0, merged.err
    assert "reach" not in alone.out and "reach" in merged.out


def test_color(cli, tmp_path, monkeypatch):
    bad = tmp_path / "bad.omn"
    bad.write_text("Prefix: : <http://e.org/x#>\nClass: A SubClassOf: p some and\n", encoding="utf-8")
    assert "\x1b[" in cli(str(bad), "--color", "always").err
    assert "\x1b[" not in cli(str(bad), "--color", "never").err
    from recompile.cli import use_color

    class Tty:
        def isatty(self):
            return True

    monkeypatch.delenv("NO_COLOR", raising=False)
    assert use_color("auto", Tty())
    monkeypatch.setenv("NO_COLOR", "1")
    assert not use_color("auto", Tty()) and use_color("always", Tty())


def test_the_file_beside_the_importer_is_the_one_compiled_and_the_other_is_named(cli, tmp_path):
    # The case: steps.omn beside main.omn and a steps.omn under -I
    # declare the same ontology; --recipe used to compile the -I one's recipe.
    def steps(folder, recipe):
        folder.mkdir()
        (folder / "steps.omn").write_text(
            "Prefix: : <http://example.org/steps#>\nPrefix: knowrob: <http://knowrob.org/kb/knowrob.owl#>\n"
            "Ontology: <http://example.org/steps>\n"
            f"Class: :{recipe}\n    SubClassOf: knowrob:Action, knowrob:subAction some :Reach\n"
            "Class: :Reach\n    SubClassOf: knowrob:Reaching\n", encoding="utf-8")
    steps(tmp_path / "mine", "Mine")
    steps(tmp_path / "lib", "Theirs")
    main = tmp_path / "mine" / "main.omn"
    main.write_text("Prefix: : <http://example.org/main#>\nOntology: <http://example.org/main>\n"
                    "    Import: <http://example.org/steps>\n", encoding="utf-8")
    mine = cli(str(main), "-I", str(tmp_path / "lib"), "--recipe", "Mine", "--emit", "tree")
    assert mine.status == 0 and "Mine" in mine.out
    assert (f"warning: <http://example.org/steps> is declared by {tmp_path / 'mine' / 'steps.omn'} and by "
            f"{tmp_path / 'lib' / 'steps.omn'}; using {tmp_path / 'mine' / 'steps.omn'} [W1004]") in mine.err
    theirs = cli(str(main), "-I", str(tmp_path / "lib"), "--recipe", "Theirs", "--emit", "tree")
    assert theirs.status == 1


# -- the experiment's two robots -------------------------------------------

ROBOTS = ROOT / "runtime" / "robots"


@pytest.mark.slow
def test_both_experiment_robots_serve_a_drink_and_an_srdl_robot_moves_its_urdf(cli, tmp_path, monkeypatch):
    lines = {}
    for name in ("pr2_like", "amigo_like"):
        result = cli(RECIPE, "--run", "--robot", str(ROBOTS / f"{name}.urdf"))
        assert result.status == 0, result.out + result.err
        lines[name] = _simulated(result.out)
        assert lines[name], result.out
    # The PR2-like robot as it runs in the bundled world, as a self-model: --run moves its URDF.
    owl = tmp_path / "pr2_in_room.owl"
    from recompile.compiler.srdl import urdf as srdl_urdf
    from recompile.runtime import sim

    assert srdl_urdf.main([str(ROBOTS / "pr2_like.urdf"), str(owl),
                           "--world", str(ROOT / "runtime" / "worlds" / "hospital_room.owl")]) == 0
    moved = []
    real = sim.make_backend
    monkeypatch.setattr(sim, "make_backend",
                        lambda *a, **kw: moved.append((kw["robot"], kw["door_opening"])) or real(*a, **kw))
    result = cli(RECIPE, "--run", "--robot", str(owl))
    assert result.status == 0, result.out + result.err
    assert [Path(m).resolve() for m, _ in moved] == [(ROBOTS / "pr2_like.urdf").resolve()]
    # As a self-model it is the robot it says it is: one with a compliant arm, which opens the door
    # by pulling and following (the URDF alone runs on the simulator's ground truth, the joint too).
    assert moved[0][1].strategy == "compliant"
    assert _simulated(result.out) != lines["pr2_like"] and _simulated(result.out) != lines["amigo_like"]


def _simulated(out: str) -> list[str]:
    """The success lines up to the simulated time (the wall time varies)."""
    return [line.split(" simulated")[0] for line in out.splitlines() if line.startswith("success: ServeADrink")]


def test_a_recorded_urdf_that_is_missing_is_located(cli, tmp_path):
    text = (ROBOTS / "pr2_like.owl").read_text()
    owl = tmp_path / "robot.owl"
    owl.write_text(text.replace("<sim:urdfFile>pr2_like.urdf<", "<sim:urdfFile>gone.urdf<"))
    line = next(n for n, s in enumerate(owl.read_text().splitlines(), 1) if "gone.urdf" in s)
    result = cli(RECIPE, "--run", "--dry-run", "--robot", str(owl))
    assert result.status == 1
    assert f"{owl}:{line}:5: error: the robot's URDF {tmp_path / 'gone.urdf'} does not exist [E0640]" in result.err
    assert "success" not in result.out and "started" not in result.out


def _stdin(monkeypatch, data: bytes) -> None:
    import io

    monkeypatch.setattr("sys.stdin", io.TextIOWrapper(io.BytesIO(data)))


@pytest.mark.parametrize("extra", [(), ("--run", "--dry-run"), ("--emit", "json")])
def test_a_urdf_as_file_is_named_for_what_it_is(cli, extra):
    urdf = str(ROOT / "runtime" / "robots" / "amigo_like.urdf")
    result = cli(urdf, *extra)
    assert result.status == 1 and result.out == ""
    assert f"{urdf}: error: this is a URDF robot description, not an ontology [E0008]" in result.err
    assert "--robot FILE" in result.err and "--emit robot" in result.err
    assert "sequence item" not in result.err and "Traceback" not in result.err


def test_a_behaviour_tree_xml_is_run_from_standard_input(cli, tmp_path, monkeypatch):
    xml = cli(RECIPE, "--emit", "xml").out
    _stdin(monkeypatch, xml.encode())
    result = cli("-", "--run", "--dry-run")
    assert result.status == 0, result.err
    assert result.out.splitlines()[-1].startswith("success: ServeADrink")
    # Printing a robot of it says what it is instead.
    (tmp_path / "tree.xml").write_text(xml, encoding="utf-8")
    result = cli(str(tmp_path / "tree.xml"), "--emit", "robot")
    assert result.status == 1 and "not a robot" in result.err and "[E0407]" in result.err


def test_a_self_model_from_standard_input_is_printed_and_a_urdf_says_why_not(cli, monkeypatch):
    robots = ROOT / "runtime" / "robots"
    _stdin(monkeypatch, (robots / "pr2_like.owl").read_bytes())
    result = cli("-", "--emit", "robot")
    assert result.status == 0, result.err
    assert result.out.startswith("robot pr2_like_robot1")
    _stdin(monkeypatch, (robots / "pr2_like.urdf").read_bytes())
    result = cli("-", "--emit", "robot")
    assert result.status == 1 and result.out == ""
    assert "<stdin>:1:1: error: a URDF robot description cannot be read from standard input [E0008]" in result.err


@pytest.mark.parametrize("depth, says", [("-1", "at least 1"), ("0", "at least 1"), ("201", "at most 200"),
                                         ("5000", "at most 200")])
def test_max_depth_outside_what_recompile_can_hold_is_a_usage_error(cli, depth, says):
    result = cli(RECIPE, "--max-depth", depth)
    assert result.status == 2 and result.out == ""
    assert f"recompile: error: argument --max-depth: {depth}: the nesting limit is {says}" in result.err


def test_max_depth_at_its_maximum_holds_and_says_so_past_it(cli, tmp_path):
    from recompile.compiler.limits import MAX_DEPTH, Limits

    def nested(n: int) -> str:
        return ("Prefix: : <http://e.org/x#>\nObjectProperty: p\nClass: B\nClass: A\n    SubClassOf: "
                + "(p some " * n + "B" + ")" * n + "\n")

    held = tmp_path / "held.omn"
    held.write_text(nested(MAX_DEPTH), encoding="utf-8")
    for fmt in ("turtle", "rdfxml", "manchester"):
        result = cli(str(held), "--emit", fmt, "--max-depth", str(MAX_DEPTH))
        assert result.status == 0, (fmt, result.err)
    past = tmp_path / "past.omn"
    past.write_text(nested(3 * MAX_DEPTH), encoding="utf-8")
    result = cli(str(past), "--emit", "turtle", "--max-depth", str(MAX_DEPTH))
    assert result.status == 1
    assert f"input nests deeper than {MAX_DEPTH} levels (the nesting limit, at its maximum) [E0108]" in result.err
    with pytest.raises(ValueError):
        Limits(max_depth=0)


def test_small_messages_say_what_is_wrong(cli, tmp_path):
    # -o where no file can be made beside the target to rename over it
    result = cli(RECIPE, "-o", "/proc/version")
    assert result.status == 1
    assert "no new file can be made in /proc to write it whole and rename it into place" in result.err
    # -I of a folder that is not there is a warning, and the compile goes on
    result = cli(RECIPE, "-I", str(tmp_path / "nowhere"))
    assert result.status == 0
    assert f"-I {tmp_path / 'nowhere'}: does not exist; imports are not looked for there [W0007]" in result.err
    # what --record and --snapshot write is a usage error to get wrong
    for flag, name, says in (("--record", "x.avi", "a GIF animation (.gif) or an MP4 video (.mp4), not .avi"),
                             ("--snapshot", "x.jpg", "a PNG picture (.png), not .jpg")):
        result = cli(RECIPE, "--run", flag, str(tmp_path / name))
        assert result.status == 2 and f"recompile: error: {flag} writes {says}" in result.err


def test_specialisations_are_named_once_and_articles_agree(cli):
    robots = ROOT / "runtime" / "robots"
    result = cli(RECIPE, "--robot", str(robots / "pr2_like.owl"))
    (hint,) = [line for line in result.err.splitlines() if "SimulatedSemanticMap" in line]
    names = hint.split(": ", 1)[1].split(", ")
    assert len(names) == len(set(names)) and "SemanticEnvironmentMap" in names
    report = cli(RECIPE, "--robot", str(robots / "amigo_like.owl"), "--emit", "requirements").out
    assert "is an IKArmController" in report and "is a IKArmController" not in report


def test_a_kb_url_of_another_scheme_is_refused_by_a_compile_and_makes_no_folder(cli, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    result = cli(RECIPE, "--kb", "ftp://example.org/kb")
    assert result.status == 1 and result.out == ""
    assert result.err.startswith("ftp://example.org/kb: error: a knowledge base is a folder or a server's "
                                 "http:// or https:// URL (ftp:// is not one) [E0802]")
    assert list(tmp_path.iterdir()) == []

"""The public API (`import recompile`, src/recompile/__init__.py; docs/api.md):
values and CompileError, and sessions that share a process as if they did not."""
from __future__ import annotations

import io
import logging
import subprocess
import sys
import warnings
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

import recompile
from recompile import CompileError, Options, Session
from support import CORPUS

ROOT = Path(__file__).resolve().parents[1]
RECIPE = "recipes/serve_a_drink.owl"
ROBOT = "runtime/robots/recompile_mm.owl"
PR2 = "knowrob@a1773154/knowrob_srdl/owl/PR2.owl"


@pytest.fixture(autouse=True)
def _at_root(monkeypatch):
    """Diagnostics name paths relative to the working directory, as the CLI's do."""
    monkeypatch.chdir(ROOT)


def test_load_recipe_gives_the_checked_ir():
    recipe = recompile.load_recipe(RECIPE)
    assert recipe.name == "ServeADrink"
    assert "GraspBottle" in [s.name for s in recipe.steps]


def test_tree_and_emit_give_what_the_cli_prints(cli):
    tree = recompile.tree(RECIPE)
    assert tree.root.name == "ServeADrink"
    for fmt in ("xml", "cpl", "json", "turtle"):
        assert recompile.emit(RECIPE, fmt) == cli(RECIPE, "--emit", fmt).out, fmt


def test_match_returns_the_match_or_explains_the_gaps(corpus):
    assert recompile.match(RECIPE, "runtime/robots/recompile_mm.urdf").feasible
    with pytest.raises(CompileError) as caught:
        recompile.match(RECIPE, corpus / PR2, search_path=[corpus])
    errors = [d for d in caught.value.diagnostics if d.severity == "error"]
    # No recognition models, and the 2014 PR2 has no force-torque sensor or articulation model for door1.
    assert {d.code for d in errors} == {"E0612", "E0615"} and errors[0].span.path.endswith("serve_a_drink.owl")
    assert "which robot PR2Robot1 lacks [E0612]" in str(caught.value)
    assert "step OpenCabinetDoor opens door1, whose joint robot PR2Robot1 does not know" in str(caught.value)


def test_run_reports_progress_and_returns_the_status():
    out = io.StringIO()
    assert recompile.run(RECIPE, dry_run=True, out=out) == 0
    assert out.getvalue().splitlines()[-1].startswith("success: ServeADrink in ")


def test_bad_input_raises_compile_error_with_located_diagnostics(tmp_path):
    bad = tmp_path / "bad.omn"
    bad.write_text("Prefix: : <http://example.org/bad#>\nOntology: <http://example.org/bad>\nClass: :A\n  SubClassOf: and\n")
    for call in (recompile.load_recipe, recompile.tree, lambda p: recompile.emit(p, "turtle")):
        with pytest.raises(CompileError) as caught:
            call(bad)
        (error,) = [d for d in caught.value.diagnostics if d.severity == "error"]
        assert (Path(error.span.path).name, error.span.line) == ("bad.omn", 4)
    with pytest.raises(CompileError, match="no such file|cannot read|not found"):
        recompile.load_recipe(tmp_path / "missing.owl")


def test_a_session_is_used_as_it_is(corpus):
    session = Session(Options.of(RECIPE, search_path=[str(corpus)], robot=str(corpus / PR2)))
    assert recompile.load_recipe(session) is session.recipe
    with pytest.raises(CompileError) as caught:
        recompile.match(session)
    assert caught.value.diagnostics == tuple(session.reporter.diagnostics)
    assert any(d.code == "W1003" for d in session.reporter.diagnostics)  # warnings too, not only the errors
    with pytest.raises(TypeError, match="options go into the Session"):
        recompile.emit(session, "xml", verbose=True)


def test_the_api_leaves_process_wide_state_alone():
    filters, handlers, level = list(warnings.filters), list(logging.root.handlers), logging.root.level
    recompile.emit(RECIPE, "xml")
    recompile.run(RECIPE, dry_run=True, out=io.StringIO())
    assert (list(warnings.filters), list(logging.root.handlers), logging.root.level) == (filters, handlers, level)


# --- sessions side by side -------------------------------------------------------------------

def _cases() -> list[tuple[str, ...]]:
    """CLI argument lists with warnings, notes and errors to compare, not only outputs."""
    cases = [(RECIPE, "--emit", "xml", "-v"), (RECIPE, "--emit", "cpl"), (RECIPE, "--robot", ROBOT, "--emit", "requirements"),
             ("tests/srdl/fig6.omn", "--emit", "manchester")]
    if CORPUS.is_dir():
        c = str(CORPUS)
        cases += [(RECIPE, "-I", c, "--robot", f"{c}/{PR2}", "--emit", "requirements"),
                  (f"{c}/roboearth/re_ontology/owl/serve_drink.owl", "-I", c, "-v", "--emit", "xml"),
                  (f"{c}/knowrob/mod_srdl/owl/PR2.owl.in", "-I", c, "--emit", "robot")]
    return cases


def _in_process(argv: tuple[str, ...]) -> tuple[int, str, str]:
    """(status, output, diagnostics) of one Session, through the API as cli.main drives it."""
    from recompile.cli import make_parser

    from recompile.compiler.diagnostics import Printer

    args = make_parser().parse_args(list(argv))
    session = Session(Options.of(args.paths[0], emit=args.emit, search_path=args.search_path, robot=args.robot,
                                 format=args.format or "text", verbose=args.verbose))
    try:
        out, status = recompile.emit(session, args.emit), 0
    except CompileError:
        out, status = "", 1
    shown: list[str] = []
    printer = Printer(shown.append, verbose=args.verbose)
    printer.finish(session.reporter)
    return (1 if session.reporter.has_errors else status), out, "".join(shown)


def _in_subprocess(argv: tuple[str, ...]) -> tuple[int, str, str]:
    proc = subprocess.run([sys.executable, "-m", "recompile.cli", *argv], cwd=ROOT, capture_output=True, text=True)
    return proc.returncode, proc.stdout, proc.stderr


@pytest.fixture(scope="module")
def separate_processes():
    return [_in_subprocess(argv) for argv in _cases()]


@pytest.mark.slow
def test_sessions_in_one_process_match_separate_processes(separate_processes):
    for _ in range(2):  # the second round sees whatever the first left behind
        assert [_in_process(argv) for argv in _cases()] == separate_processes


@pytest.mark.slow
def test_sessions_in_two_threads_match_separate_processes(separate_processes):
    with ThreadPoolExecutor(max_workers=2) as pool:
        rounds = [pool.submit(lambda: [_in_process(argv) for argv in _cases()]) for _ in range(2)]
        results = [r.result() for r in rounds]
    assert results == [separate_processes, separate_processes]


def test_an_infeasible_recipe_is_a_refused_run_not_an_exception():
    out = io.StringIO()
    session = Session(Options.of(RECIPE, robot="runtime/robots/pr2_like.owl", dry_run=True))
    assert recompile.run(session, out) == 1
    assert out.getvalue() == ""  # refused before the first tick
    codes = {d.code for d in session.reporter.diagnostics if d.severity == "error"}
    assert {"E0611", "E0612", "E0613"} <= codes


def test_an_unknown_format_is_a_value_error_listing_the_formats():
    with pytest.raises(ValueError) as caught:
        recompile.emit(RECIPE, "pdf")
    assert "'pdf'" in str(caught.value) and "tree, turtle, xml" in str(caught.value)


def test_the_examples_of_docs_api_md_run(capsys):
    """Every ```python block of docs/api.md, in order, in one namespace."""
    import re

    text = (ROOT / "docs" / "api.md").read_text(encoding="utf-8")
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert len(blocks) >= 3
    namespace: dict = {}
    for block in blocks:
        exec(compile(block, "docs/api.md", "exec"), namespace)
    assert namespace["status"] == 0 and namespace["xml"].startswith("<?xml")
    assert namespace["text"] == recompile.emit(RECIPE)

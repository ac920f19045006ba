"""recompile: RoboEarth OWL action recipes to behaviour trees, as a library.

    import recompile

    recipe = recompile.load_recipe("recipes/serve_a_drink.owl")   # the checked recipe IR
    xml = recompile.emit("recipes/serve_a_drink.owl", "xml")        # what `--emit xml` prints
    recompile.match("recipes/serve_a_drink.owl", "robot.owl")       # raises CompileError if infeasible
    status = recompile.run("recipes/serve_a_drink.owl", dry_run=True)

Every function takes a file path and keyword options (those of
`Options.of`: `search_path`, `recipe`, `robot`, `world`, ...), or a `Session`
built by the caller, who then reads its warnings and notes from
`session.reporter`. Each returns a value or raises `CompileError`, which
carries the diagnostics, when the input is bad. Nothing here touches
process-wide state (colour, exit codes, warnings filters, logging: those
belong to the command line, cli.py, which is built on these functions), so
several sessions can run in one process, or in threads at once. See
docs/api.md.

The pipeline, one module (or package) a phase, under recompile.compiler:
frontend/ (files -> one rdflib graph) -> extract (graph -> recipe IR) ->
checks (ordering, parameters) -> srdl (requirements vs. self-model) ->
emit/ (behaviour trees, BT.CPP XML, CPL, pictures, RDF); recompile.runtime
runs trees.
"""
from __future__ import annotations

import os
from contextlib import contextmanager
from typing import TYPE_CHECKING, Union

from .compiler.diagnostics import Abort, Diagnostic, Span, render
from .compiler.source import file_span
from .session import Options, Session

if TYPE_CHECKING:
    from .compiler.ir import Recipe
    from .compiler.srdl.match import Match

Source = Union[str, "os.PathLike[str]", Session]  # a file, or a Session built by the caller

__version__ = "0.1.0"


class CompileError(Exception):
    """Bad input: `diagnostics` holds everything reported (errors, and the
    warnings and notes before them); str() is the errors, rendered."""

    def __init__(self, diagnostics):
        self.diagnostics: tuple[Diagnostic, ...] = tuple(diagnostics)
        super().__init__("".join(render(d) for d in self.diagnostics if d.severity == "error").rstrip())


def _session(source: Source, **options) -> Session:
    """`source` if it is a Session (then no options), else a new Session of
    the file `source` with `options` (the keywords of `Options.of`)."""
    if isinstance(source, Session):
        if options:
            raise TypeError(f"options go into the Session: {', '.join(sorted(options))}")
        return source
    if "search_path" in options:
        options["search_path"] = [str(d) for d in options["search_path"]]
    return Session(Options.of(os.fspath(source), **options))


@contextmanager
def _stage(session: Session):
    """Turn a stage's `Abort` (and input nested too deeply to process) into CompileError."""
    try:
        yield
    except Abort:
        raise CompileError(session.reporter.diagnostics) from None
    except RecursionError:  # only past a raised --max-depth: the front end stops the default depth itself
        session.reporter.error("E0009", f"input nests too deeply to process at --max-depth "
                               f"{session.options.input.limits.max_depth}", file_span(session.options.input.path))
        raise CompileError(session.reporter.diagnostics) from None


def load_recipe(source: Source, **options) -> Recipe:
    """The checked recipe IR (recompile.compiler.ir.Recipe) of a recipe file;
    `recipe=NAME` picks one when the file has several."""
    s = _session(source, **options)
    with _stage(s):
        return s.recipe


def plan(source: Source, **options):
    """The recipe's Plan: steps grounded to primitives, resources, order decomposed."""
    s = _session(source, **options)
    with _stage(s):
        return s.plan


def tree(source: Source, **options):
    """The recipe's py_trees behaviour tree (py_trees.trees.BehaviourTree)."""
    s = _session(source, **options)
    with _stage(s):
        return s.tree


def emit(source: Source, fmt: str = "tree", **options) -> str | bytes:
    """What `recompile FILE --emit FMT` prints (a format of
    recompile.compiler.emit.EMITTERS): str, or bytes for pictures. Raises
    CompileError when the input is bad, ValueError (listing the formats)
    when `fmt` is no format."""
    s = _session(source, **options)
    with _stage(s):
        return s.emit(fmt)


def match(source: Source, robot: str | os.PathLike[str] | None = None, **options) -> Match:
    """Match a recipe against a robot self-model (SRDL, or a URDF described
    in its world): the Match when the robot can perform the recipe; raises
    CompileError whose diagnostics explain each gap when it cannot."""
    s = _session(source, **options) if robot is None else _session(source, robot=os.fspath(robot), **options)
    if s.options.match.robot is None:
        raise TypeError("match needs a robot")
    with _stage(s):
        return s.feasibility


def run(source: Source, out=None, **options) -> int:
    """Run the recipe (on the dry-run backend with `dry_run=True`, else in
    PyBullet, in `world`, with `robot`); progress lines and the summary go to
    `out` (default: standard output). Returns 0 when the recipe ran to
    success, 1 when it failed or was refused (abstract steps, a primitive the
    simulation does not perform, an infeasible recipe, no backend: the
    session's diagnostics say why); raises CompileError when the inputs
    cannot be read or compiled (a recipe, robot or world file that is bad)."""
    from .runner import run_session  # py_trees and the runtime: only to run

    s = _session(source, **options)
    with _stage(s):
        return run_session(s, out)


__all__ = ["CompileError", "Options", "Session", "emit", "load_recipe", "match", "plan", "run", "tree"]

"""The emitter table (compiler/emit/__init__.py): each emitter is a function of
the values it declares, and `Session.emit` hands it exactly those."""
from __future__ import annotations

import inspect
from functools import cached_property
from pathlib import Path

import pytest

import recompile
from recompile.compiler.diagnostics import Abort, Reporter
from recompile.compiler.emit import EMITTERS, OPTIONS, STAGES
from recompile.compiler.emit.tree_text import emit_tree
from recompile.session import Options, Session

ROOT = Path(__file__).resolve().parents[2]
RECIPE = str(ROOT / "recipes" / "serve_a_drink.owl")


@pytest.mark.parametrize("fmt", sorted(EMITTERS))
def test_each_emitter_takes_what_its_entry_declares(fmt):
    emitter = EMITTERS[fmt]
    assert set(emitter.reads) <= set(STAGES) and set(emitter.options) <= set(OPTIONS)
    params = inspect.signature(emitter.function()).parameters.values()
    positional = [p.name for p in params if p.kind is p.POSITIONAL_OR_KEYWORD]
    keywords = {p.name for p in params if p.kind is p.KEYWORD_ONLY}
    assert len(positional) == len(emitter.reads), fmt
    assert keywords == set(emitter.options), fmt


def test_every_stage_an_emitter_may_read_is_a_declared_stage_of_the_session():
    assert all(isinstance(inspect.getattr_static(Session, stage), cached_property) for stage in STAGES)


def test_an_emitter_is_called_without_a_session():
    plan = recompile.plan(RECIPE)
    assert emit_tree(plan) == recompile.emit(RECIPE, "tree")


def test_an_emitter_reports_into_the_reporter_it_is_given(monkeypatch):
    from recompile.compiler.emit import dot

    monkeypatch.setattr(dot.shutil, "which", lambda name: None)
    session = Session(Options.of(RECIPE))
    reporter = Reporter()
    with pytest.raises(Abort):
        dot.emit_svg(session.recipe, session.plan, reporter=reporter)
    assert [d.code for d in reporter.diagnostics] == ["E0230"]
    assert "E0230" not in [d.code for d in session.reporter.diagnostics]


@pytest.mark.parametrize("fmt, computed, not_computed", [
    ("turtle", {"ontology"}, {"recipe", "plan"}),
    ("json", {"ontology", "recipe"}, {"plan", "tree"}),
    ("tree", {"recipe", "plan"}, {"tree", "robot"}),
])
def test_session_emit_computes_only_the_stages_the_emitter_reads(fmt, computed, not_computed):
    session = Session(Options.of(RECIPE))
    session.emit(fmt)
    assert computed <= set(vars(session)) and not (not_computed & set(vars(session)))

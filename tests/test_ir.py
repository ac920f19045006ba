"""The recipe IR (compiler/ir.py): JSON round trip, documented schema, no rdflib."""
from __future__ import annotations

import dataclasses
import json
import subprocess
import sys
from pathlib import Path

import pytest

from recompile.compiler import ir

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def serve(tmp_path_factory):
    from recompile.compiler.diagnostics import Reporter
    from recompile.compiler.extract import extract_recipe
    from recompile.compiler.frontend import load

    rep = Reporter()
    return extract_recipe(load(str(ROOT / "recipes/serve_a_drink.owl"), [], rep), rep)


def test_json_round_trip(serve):
    text = ir.to_json(serve)
    back = ir.from_json(text)
    assert back == serve
    assert ir.to_json(back) == text


def test_json_shape(serve):
    data = json.loads(ir.to_json(serve))
    assert data["schema"] == ir.SCHEMA_VERSION
    step = data["recipe"]["steps"][0]
    assert set(step) == {f.name for f in dataclasses.fields(ir.Step)}
    assert set(step["span"]) == {"path", "line", "col", "end_line", "end_col"}
    assert step["recipe"]["name"] == "GraspBottle"  # sub-recipes nest


def test_unknown_schema_is_refused(serve):
    data = json.loads(ir.to_json(serve))
    data["schema"] = 99
    with pytest.raises(ValueError, match="unsupported IR schema 99"):
        ir.from_json(json.dumps(data))


def test_every_field_is_documented():
    doc = (ROOT / "docs/ir.md").read_text()
    for cls in (ir.Recipe, ir.Step, ir.Designator, ir.Requirement, ir.Ordering):
        assert f"### {cls.__name__}" in doc
        section = doc.split(f"### {cls.__name__}", 1)[1].split("\n### ", 1)[0]
        for f in dataclasses.fields(cls):
            assert f"`{f.name}`" in section, (cls.__name__, f.name)


def test_ir_order_and_dot_do_not_need_rdflib():
    code = ("import sys; import recompile.compiler.ir, recompile.compiler.order, recompile.compiler.emit.dot; "
            "print('rdflib' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_walk_and_requirements():
    req = ir.Requirement("p", "t", "o")
    leaf = ir.Step("s", "s", None, (), (), requirements=(req,))
    sub = ir.Recipe("sub", "sub", None, (), (), (leaf,), ())
    top = ir.Recipe("top", "top", None, (), (), (ir.Step("x", "x", None, (), (), recipe=sub),), ())
    assert [r.name for r in top.walk()] == ["top", "sub"]
    assert top.all_requirements() == ((leaf, req),)

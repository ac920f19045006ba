"""Reading a semantic map (compiler/semantic_map.py): numbers must be physical, and are read in metres."""
from __future__ import annotations

import pytest

from support import CABINET_WIDTHS, UNKNOWN_UNIT, room_with_cabinet_ttl

from recompile.compiler.diagnostics import Abort, Reporter
from recompile.compiler.frontend import load
from recompile.compiler.semantic_map import read_map

MATRIX = "".join(f"    <knowrob:m{r}{c}>{1.0 if r == c else 0.0}</knowrob:m{r}{c}>\n" for r in range(4) for c in range(4))


def room(width: str, m03: str) -> str:
    return f"""<?xml version="1.0"?>
<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#"
         xmlns:knowrob="http://knowrob.org/kb/knowrob.owl#"
         xml:base="http://example.org/room.owl">
  <knowrob:Bottle rdf:about="#bottle1">
    <knowrob:widthOfObject>{width}</knowrob:widthOfObject>
  </knowrob:Bottle>
  <knowrob:SemanticMapPerception rdf:about="#p1">
    <knowrob:objectActedOn rdf:resource="#bottle1"/>
    <knowrob:eventOccursAt rdf:resource="#m1"/>
  </knowrob:SemanticMapPerception>
  <knowrob:RotationMatrix3D rdf:about="#m1">
{MATRIX.replace("<knowrob:m03>0.0<", f"<knowrob:m03>{m03}<")}  </knowrob:RotationMatrix3D>
</rdf:RDF>
"""


@pytest.mark.parametrize("width, m03, where, prop", [("0.1", "NaN", 12, "m03"), ("0.1", "INF", 12, "m03"),
                                                     ("-INF", "1.0", 5, "widthOfObject")])
def test_non_finite_numbers_are_errors_at_their_place(tmp_path, width, m03, where, prop):
    path = tmp_path / "room.owl"
    path.write_text(room(width, m03))
    reporter = Reporter()
    with pytest.raises(Abort):
        read_map(load(str(path), [], reporter), reporter)
    [error] = reporter.errors()
    assert error.code == "E0704" and prop in error.message and "not a finite number" in error.message
    assert error.span.line == where


def test_finite_numbers_make_a_map(tmp_path):
    path = tmp_path / "room.owl"
    path.write_text(room("0.1", "2.5"))
    reporter = Reporter()
    (bottle,) = read_map(load(str(path), [], reporter), reporter).objects
    assert bottle.pose[0][3] == 2.5 and not reporter.errors()


@pytest.mark.parametrize("lexical, datatype", CABINET_WIDTHS)
def test_the_map_reader_converts_a_cabinet_width(tmp_path, lexical, datatype):
    path = tmp_path / "room.ttl"
    path.write_text(room_with_cabinet_ttl().replace("knowrob:widthOfObject 0.79", f'knowrob:widthOfObject '
                                                                                  f'"{lexical}"^^<{datatype}>'))
    reporter = Reporter()
    (cabinet,) = read_map(load(str(path), [], reporter), reporter).objects
    assert cabinet.size[1] == pytest.approx(0.79, abs=1e-12) and not reporter.errors()


def test_an_unknown_unit_in_a_map_is_an_error_at_the_literal(tmp_path):
    path = tmp_path / "room.ttl"
    text = room_with_cabinet_ttl().replace('knowrob:m13 "1"^^unit:M', f'knowrob:m13 "1"^^{UNKNOWN_UNIT}')
    path.write_text(text)
    reporter = Reporter()
    with pytest.raises(Abort):
        read_map(load(str(path), [], reporter), reporter)
    [error] = reporter.errors()
    line = next(no for no, t in enumerate(text.splitlines(), 1) if "Furlong" in t)
    assert error.code == "E0720" and "m13" in error.message and "unknown unit" in error.message
    assert (error.span.line, error.span.col) == (line, text.splitlines()[line - 1].index("knowrob:m13") + 1)

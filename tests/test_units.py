"""Units (compiler/units.py): QUDT unit datatypes read back in SI, here and
in object models (maps: tests/test_semantic_map.py)."""
from __future__ import annotations

import math

import pytest
from support import CABINET_WIDTHS, QUDT2, hinged_cabinet_ttl

from recompile.compiler.diagnostics import Reporter
from recompile.compiler.frontend import load
from recompile.compiler.object_reader import read_models
from recompile.compiler.units import ANGLE, LENGTH, RATIO, UnitError, to_si

@pytest.mark.parametrize("lexical, datatype", CABINET_WIDTHS)
def test_a_width_in_any_length_unit_reads_back_in_metres(lexical, datatype):
    assert to_si(float(lexical), datatype, LENGTH) == pytest.approx(0.79, abs=1e-12)


@pytest.mark.parametrize("lexical, datatype", CABINET_WIDTHS)
def test_the_object_model_reader_converts_a_cabinet_width(tmp_path, lexical, datatype):
    path = tmp_path / "cabinet.ttl"
    path.write_text(hinged_cabinet_ttl(width=f'"{lexical}"^^<{datatype}>'))
    reporter = Reporter()
    (model,) = read_models(load(str(path), [], reporter), reporter)
    cabinet = next(p for p in model.parts if p.name == "TestCabinet")
    assert cabinet.size[1] == pytest.approx(0.79, abs=1e-12) and not reporter.errors()


def test_angles_read_in_radians_and_centimetres_in_metres(tmp_path):
    path = tmp_path / "cabinet.ttl"
    path.write_text(hinged_cabinet_ttl())
    reporter = Reporter()
    (model,) = read_models(load(str(path), [], reporter), reporter)
    (hinge,) = model.joints
    assert hinge.limits == (0.0, pytest.approx(math.pi / 2)) and hinge.turn_radius == pytest.approx(0.4)
    handle = next(p for p in model.parts if p.name == "Handle")
    assert [row[3] for row in handle.frame.pose[:3]] == [0.0, pytest.approx(-0.15), pytest.approx(0.1)]


@pytest.mark.parametrize("datatype, quantity, words", [
    ("http://example.org/units#Furlong", LENGTH, "unknown unit"),
    (QUDT2 + "DEG", LENGTH, "a unit of angle"),
    (QUDT2 + "M", ANGLE, "a unit of length"),
    (QUDT2 + "M", RATIO, "a plain number"),
    (QUDT2 + "PARSEC", LENGTH, "unknown unit")])
def test_a_unit_that_does_not_fit_is_refused(datatype, quantity, words):
    with pytest.raises(UnitError, match=words):
        to_si(1.0, datatype, quantity)


def test_an_unknown_unit_in_an_rdfxml_model_is_located_at_its_property_element(tmp_path, corpus):
    text = (corpus / "roboearth/re_ontology/owl/cabinet_model.owl").read_text()
    # The door handle's x, in an unknown unit (the model's one `-0.03` relative to the door).
    target = '<knowrob:m03 rdf:datatype="&qudt;Meter">-0.03</knowrob:m03>'
    line = next(no for no, t in enumerate(text.splitlines(), 1) if target in t)
    path = tmp_path / "cabinet_model.owl"
    path.write_text(text.replace(target, target.replace("&qudt;Meter", "&qudt;Furlong"), 1))
    reporter = Reporter()
    read_models(load(str(path), [], reporter), reporter)
    [error] = reporter.errors()
    assert error.code == "E0720" and "RotationMatrixHandle1: m03" in error.message
    assert (error.span.line, error.span.col) == (line, text.splitlines()[line - 1].index("<knowrob:m03") + 1)

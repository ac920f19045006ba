"""`--emit model` (compiler/emit/model.py) through the command line."""
from __future__ import annotations

import json
import math

import pytest
from support import hinged_cabinet_ttl, room_with_cabinet_ttl, run_cli

OWL_DIR = "roboearth/re_ontology/owl"


def test_the_corpus_cabinet_model_as_text(corpus):
    result = run_cli(str(corpus / OWL_DIR / "cabinet_model.owl"), "--emit", "model")
    assert result.status == 0, result.err
    lines = result.out.splitlines()
    assert lines[0] == "object model cabinet.ikeaexpedit2x4"
    assert "  for        IkeaExpedit2x4" in lines and "  algorithm  RoboEarthObjRecSystem" in lines
    door = next(line for line in lines if line.strip().startswith("IkeaExpeditDoor1 "))
    assert door.split()[-7:] == ["-0.0100", "-0.1755", "0.1755", "0.0", "0.0", "0.0", "IkeaExpedit2x4"]
    handle = next(line for line in lines if line.strip().startswith("IkeaExpeditDoorHandle1 "))
    assert handle.index("IkeaExpeditDoorHandle1") > door.index("IkeaExpeditDoor1")  # under its door
    assert handle.split()[-1] == "IkeaExpeditDoor1"
    header = next(line for line in lines if line.strip().startswith("part "))
    assert door.index("-0.1755") + len("-0.1755") == header.index(" y ") + 2  # numbers under their heading
    assert "joints: none" in lines
    assert not any(line.startswith("placed") for line in lines)


def test_a_map_in_the_input_places_the_cabinet(tmp_path):
    model, room = tmp_path / "cabinet.ttl", tmp_path / "room.ttl"
    model.write_text(hinged_cabinet_ttl())
    room.write_text(room_with_cabinet_ttl(yaw_quarter_turns=1, at=("2", "1", "0")))
    for argv in ([str(model), str(room)], [str(model), "--world", str(room)]):
        result = run_cli(*argv, "--emit", "model")
        assert result.status == 0, result.err
        lines = result.out.splitlines()
        start = next(i for i, line in enumerate(lines) if line.startswith("placed as cabinet1 (TestCabinet), size 0.3900 x 0.7900 x 1.4900, at 2.0000 1.0000 0.0000 0.0 0.0 90.0"))
        placed = {line.split()[0]: line.split()[1:] for line in lines[start + 2:]}
        assert placed["Hinge"] == ["2.4000", "1.2000", "0.5000", "0.0", "0.0", "90.0"]
        assert placed["Handle"] == ["2.3500", "1.2000", "0.6000", "0.0", "0.0", "90.0"]


def test_the_json_form_gives_matrices_in_metres_and_global_poses(tmp_path):
    model, room = tmp_path / "cabinet.ttl", tmp_path / "room.ttl"
    model.write_text(hinged_cabinet_ttl())
    room.write_text(room_with_cabinet_ttl(yaw_quarter_turns=2, at=("1", "0", "0")))
    result = run_cli(str(model), str(room), "--emit", "model", "--format", "json")
    assert result.status == 0, result.err
    (data,) = json.loads(result.out)["models"]
    assert data["identifier"] == "cabinet.testcabinet"
    assert data["recognition_model"] == "http://example.org/cabinet.model"
    (hinge,) = data["joints"]
    assert hinge["limits"] == [0.0, pytest.approx(math.pi / 2)] and hinge["turn_radius"] == pytest.approx(0.4)
    (placement,) = data["placements"]
    # a half turn: (x, y) -> (-x, -y), then (1, 0, 0)
    pose = placement["poses"][hinge["iri"]]
    assert [row[3] for row in pose[:3]] == [pytest.approx(0.8), pytest.approx(0.4), pytest.approx(0.5)]


def test_a_file_without_an_object_model_is_an_error():
    result = run_cli("recipes/serve_a_drink.owl", "--emit", "model")
    assert result.status == 1 and "[E0723]" in result.err and "recipes/serve_a_drink.owl: error:" in result.err


def test_an_unknown_unit_fails_the_command_at_its_literal(tmp_path):
    model = tmp_path / "cabinet.ttl"
    text = hinged_cabinet_ttl().replace('"40"^^unit:CentiM', '"40"^^<http://example.org/units#Furlong>')
    model.write_text(text)
    result = run_cli(str(model), "--emit", "model")
    line = next(no for no, t in enumerate(text.splitlines(), 1) if "Furlong" in t)
    assert result.status == 1 and result.out == ""
    assert f"cabinet.ttl:{line}:5: error: Hinge: turnRadius: unknown unit" in result.err
    assert "[E0720]" in result.err


def test_world_and_format_go_with_emit_model_only():
    assert run_cli("recipes/serve_a_drink.owl", "--world", "x.owl").status == 2
    assert "--emit model" in run_cli("recipes/serve_a_drink.owl", "--format", "json").err
    assert "model" in run_cli("--help").out


def test_the_api_places_a_model_with_world(tmp_path):
    import recompile

    model, room = tmp_path / "cabinet.ttl", tmp_path / "room.ttl"
    model.write_text(hinged_cabinet_ttl())
    room.write_text(room_with_cabinet_ttl())
    text = recompile.emit(str(model), "model", world=str(room))
    assert text == run_cli(str(model), "--world", str(room), "--emit", "model").out
    assert "placed as cabinet1 (TestCabinet)" in text

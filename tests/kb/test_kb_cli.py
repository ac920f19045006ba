"""`recompile kb ...` (src/recompile/kb_cli.py): what a user types and sees,
on the embedded store and the server alike."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from kb_support import recipe_identifier, recipe_text

from recompile.kb import open_kb
from recompile.kb.store import Attachment, NewVersion

ROOT = Path(__file__).resolve().parents[2]
RECIPE = str(ROOT / "recipes" / "serve_a_drink.owl")
INJECTIONS = ['a"b.c', "a.b}", "x.y; DROP ALL", 'a.b" } ; DROP ALL ; #', "a.b\nDROP ALL", "küche.herd", "a.b@1}",
              "../etc.passwd", "{a.b}"]


def recipe_file(tmp_path: Path, tag: str) -> str:
    path = tmp_path / f"{tag}.ttl"
    path.write_text(recipe_text(tag), encoding="utf-8")
    return str(path)


def test_upload_list_get_update_delete(cli, kb_location, tmp_path):
    kb = ("--kb", kb_location)
    up = cli("kb", "upload", RECIPE, recipe_file(tmp_path, "t1"), "--uploader", "tester", *kb)
    assert up.status == 0, up.err
    assert up.out.split() == ["servingfoodordrink.serveadrink", recipe_identifier("t1")]
    listed = cli("kb", "list", *kb)
    assert listed.out == ("ID                              KIND    VERSION  DESCRIPTION\n"
                          "servingfoodordrink.serveadrink  recipe        1  serve a drink\n"
                          "servingfoodordrink.servet1      recipe        1  serve number t1\n")
    assert cli("kb", "list", "--kind", "robot", *kb).out.splitlines() == ["ID  KIND  VERSION  DESCRIPTION"]
    got = cli("kb", "get", "servingfoodordrink.serveadrink", *kb)
    assert got.status == 0 and got.out == Path(RECIPE).read_text(encoding="utf-8")
    cabinet = ROOT / "runtime" / "robots" / "recompile_mm.owl"
    updated = cli("kb", "update", recipe_identifier("t1"), str(cabinet), *kb)
    assert updated.status == 1 and "is a recipe entry, and this file holds a robot [E0812]" in updated.err
    second = tmp_path / "t1v2.ttl"
    second.write_text(recipe_text("t1") + "# v2\n", encoding="utf-8")
    updated = cli("kb", "update", recipe_identifier("t1"), str(second), *kb)
    assert updated.status == 0 and updated.out == f"{recipe_identifier('t1')}@2\n"
    assert cli("kb", "get", f"{recipe_identifier('t1')}@1", *kb).out == recipe_text("t1")
    out = tmp_path / "out"
    got = cli("kb", "get", recipe_identifier("t1"), "-o", str(out), *kb)
    assert got.status == 0 and (out / "t1v2.ttl").read_text(encoding="utf-8").endswith("# v2\n")
    deleted = cli("kb", "delete", recipe_identifier("t1"), *kb)
    assert deleted.status == 0 and deleted.out == f"deleted {recipe_identifier('t1')} (2 versions)\n"
    missing = cli("kb", "get", recipe_identifier("t1"), *kb)
    assert missing.status == 1 and f"{recipe_identifier('t1')}: error: no entry" in missing.err


@pytest.mark.parametrize("argument", INJECTIONS)
def test_no_identifier_argument_injects_sparql(cli, kb_location, tmp_path, argument):
    kb = ("--kb", kb_location)
    assert cli("kb", "upload", recipe_file(tmp_path, "i1"), *kb).status == 0
    for argv in (("get", argument), ("delete", argument), ("update", argument, RECIPE),
                 ("upload", recipe_file(tmp_path, "i2"), "--id", argument)):
        res = cli("kb", *argv, *kb)
        assert res.status == 1 and "[E0804]" in res.err and "Traceback" not in res.err, argv
    with open_kb(kb_location) as store:
        assert [e.id for e in store.list()] == [recipe_identifier("i1")]
        assert store.get(recipe_identifier("i1")).source.decode() == recipe_text("i1")


def test_get_writes_the_file_and_its_attachments_byte_identical(cli, kb_location, tmp_path):
    blob = tmp_path / "scan.bin"
    blob.write_bytes(bytes(range(256)) * 64 + b"\x00\xff")
    res = cli("kb", "upload", recipe_file(tmp_path, "a1"), "--attach", str(blob), "--kb", kb_location)
    assert res.status == 0, res.err
    plain = cli("kb", "get", recipe_identifier("a1"), "--kb", kb_location)
    assert "[W0803]" in plain.err and "scan.bin" in plain.err and "-o DIR" in plain.err
    out = tmp_path / "got"
    res = cli("kb", "get", recipe_identifier("a1"), "-o", str(out), "--kb", kb_location)
    assert res.status == 0 and sorted(p.name for p in out.iterdir()) == ["a1.ttl", "scan.bin"]
    assert (out / "scan.bin").read_bytes() == blob.read_bytes()


@pytest.mark.parametrize("name", ["../escape.bin", "/tmp/absolute.bin", "a\x00b.bin", "sub/../../x.bin", "..\\x.bin"])
def test_attachment_names_cannot_leave_the_output_folder(cli, tmp_path, name):
    location = str(tmp_path / "kb")
    with open_kb(location) as kb:  # a store someone else wrote to, by hand
        kb.upload(NewVersion(kind="recipe", id="evil.entry", triples="<urn:a> <urn:b> <urn:c> .", source=b"x",
                             sha256="0" * 64, file_name="evil.ttl", syntax="turtle", description="", uploader="",
                             uploaded="2026-01-01T00:00:00Z",
                             attachments=(Attachment(name, "1" * 64, 3, b"bad"),)))
    out = tmp_path / "out"
    res = cli("kb", "get", "evil.entry", "-o", str(out), "--kb", location)
    assert res.status == 1 and "[E0809]" in res.err and "nothing written" in res.err
    assert not out.exists() and not (tmp_path / "escape.bin").exists()


def test_a_too_large_attachment_is_a_located_error_and_stores_nothing(cli, tmp_path):
    blob = tmp_path / "big.bin"
    blob.write_bytes(b"x" * 5000)
    location = str(tmp_path / "kb")
    res = cli("kb", "upload", recipe_file(tmp_path, "s1"), "--attach", str(blob), "--max-attachment-size", "4096",
              "--kb", location)
    assert res.status == 1 and f"{blob}: error: big.bin has 5,000 bytes, more than 4,096" in res.err
    assert "--max-attachment-size BYTES" in res.err
    assert cli("kb", "list", "--kb", location).out.splitlines()[1:] == []


def test_get_to_standard_output_is_the_file_byte_for_byte(tmp_path):
    latin = tmp_path / "latin.owl"  # an encoding other than UTF-8: the bytes, not a re-encoding
    latin.write_bytes('<?xml version="1.0" encoding="ISO-8859-1"?>\n<rdf:RDF xmlns:rdf="http://www.w3.org/1999/'
                      '02/22-rdf-syntax-ns#" xmlns:rdfs="http://www.w3.org/2000/01/rdf-schema#">\n'
                      '<rdf:Description rdf:about="http://e.org/k#Küche"><rdfs:label>Küche</rdfs:label>'
                      '</rdf:Description>\n</rdf:RDF>\n'.encode("latin-1"))
    location = str(tmp_path / "kb")
    cmd = [sys.executable, "-m", "recompile.cli", "kb"]
    up = subprocess.run(cmd + ["upload", str(latin), "--id", "kitchen.words", "--kb", location],
                        capture_output=True)
    assert up.returncode == 0, up.stderr
    got = subprocess.run(cmd + ["get", "kitchen.words", "--kb", location], capture_output=True)
    assert got.returncode == 0 and got.stdout == latin.read_bytes()


def test_the_help_names_the_commands_and_a_file_named_kb(cli, tmp_path, monkeypatch):
    top = cli("--help")
    assert "recompile kb COMMAND" in top.out and "(kb --help)" in top.out and "./kb" in top.out
    res = cli("kb", "--help")
    assert res.status == 0 and all(c in res.out for c in ("upload", "get", "update", "delete", "list"))
    assert "RECOMPILE_KB_PASSWORD" in res.out and "Fuseki" in res.out
    assert cli("kb").status == 2 and cli("kb", "upload").status == 2
    (tmp_path / "kb").write_text(Path(RECIPE).read_text(encoding="utf-8"), encoding="utf-8")
    monkeypatch.chdir(tmp_path)
    compiled = cli("./kb", "--emit", "tree")
    assert compiled.status == 0 and "ServeADrink" in compiled.out


def test_the_lock_is_waited_for_then_an_error_naming_the_folder(cli, tmp_path):
    location = str(tmp_path / "kb")
    with open_kb(location):
        res = cli("kb", "list", "--kb", location, "--kb-wait", "0.2")
    assert res.status == 1 and f"{location}: error: the knowledge base {location} is in use" in res.err


def test_uploading_a_urdf_names_it_and_stores_nothing(cli, tmp_path):
    urdf = str(ROOT / "runtime" / "robots" / "amigo_like.urdf")
    result = cli("kb", "upload", urdf, "--kb", str(tmp_path / "kb"))
    assert result.status == 1 and result.out == ""
    assert f"{urdf}:1:1: error: this is a URDF robot description, not an ontology [E0008]" in result.err
    assert "--robot FILE" in result.err and "sequence item" not in result.err
    assert "amigo" not in cli("kb", "list", "--kb", str(tmp_path / "kb")).out


@pytest.mark.parametrize("url", ["ftp://example.org/kb", "file://example.org/kb", "s3://bucket/kb"])
def test_a_location_of_another_scheme_is_refused_and_makes_no_folder(cli, tmp_path, monkeypatch, url):
    monkeypatch.chdir(tmp_path)
    result = cli("kb", "upload", RECIPE, "--kb", url)
    assert result.status == 1 and result.out == ""
    scheme = url.split(":", 1)[0]
    assert result.err.startswith(f"{url}: error: a knowledge base is a folder or a server's http:// or https:// "
                                 f"URL ({scheme}:// is not one) [E0802]")
    assert list(tmp_path.iterdir()) == []


def test_get_into_a_file_says_it_is_not_a_folder(cli, tmp_path):
    kb = ("--kb", str(tmp_path / "kb"))
    assert cli("kb", "upload", RECIPE, *kb).status == 0
    existing = tmp_path / "existing"
    existing.write_text("x", encoding="utf-8")
    result = cli("kb", "get", "servingfoodordrink.serveadrink", "-o", str(existing), *kb)
    assert result.status == 1 and "it is not a folder" in result.err and "[E0810]" in result.err
    assert existing.read_text(encoding="utf-8") == "x"


def test_a_command_s_usage_errors_show_its_own_usage(cli, tmp_path):
    for args in (["find", "--bogus"], ["find"]):
        result = cli("kb", *args, "--kb", str(tmp_path / "kb"))
        assert result.status == 2
        assert result.err.startswith("usage: recompile kb find ") and "recompile kb find: error: " in result.err


def test_update_of_another_kind_says_an(cli, tmp_path, corpus):
    kb = ("--kb", str(tmp_path / "kb"))
    assert cli("kb", "upload", RECIPE, *kb).status == 0
    model = corpus / "roboearth" / "re_ontology" / "owl" / "cabinet_model.owl"
    result = cli("kb", "update", "servingfoodordrink.serveadrink", str(model), *kb)
    assert result.status == 1 and "is a recipe entry, and this file holds an object" in result.err

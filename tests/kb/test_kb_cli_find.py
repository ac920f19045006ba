"""`recompile kb find` and `recompile kb query` (src/recompile/kb_cli.py), as
a user runs them, on the embedded store and on a server: output, formats,
exit statuses (as grep: nothing found is 1), located query errors."""
from __future__ import annotations

import csv
import io
import json

import pyoxigraph
import pytest

from support import CORPUS, ROOT, run_cli

OWL = CORPUS / "roboearth/re_ontology/owl"
SERVE = "servingfoodordrink.serveadrink"
COUNT = "SELECT (COUNT(*) AS ?n) WHERE { GRAPH ?g { ?s ?p ?o } }"


@pytest.fixture
def store(kb_location, corpus):
    files = [OWL / "ias_hospital_room.owl", OWL / "fmi_hospital_room.owl", OWL / "cabinet_model.owl",
             ROOT / "recipes/serve_a_drink.owl"]
    r = run_cli("kb", "upload", "--kb", kb_location, *map(str, files))
    assert r.status == 0, r.err
    return kb_location


def ids(text: str) -> list[str]:
    return [line.split()[0] for line in text.splitlines()]


def test_find_prints_one_line_per_entry_and_json(store):
    r = run_cli("kb", "find", "--kb", store, "--room", "3001")
    assert (r.status, r.err) == (0, "")
    (line,) = r.out.splitlines()
    assert line.split()[1:3] == ["environment", "1"]
    both = run_cli("kb", "find", "--kb", store, "--action", "ServingFoodOrDrink", "--object", "knowrob:DrinkingBottle",
                   "--format", "json")
    assert both.status == 0 and json.loads(both.out) == [
        {"id": SERVE, "kind": "recipe", "version": 1, "description": "serve a drink"}]
    assert ids(run_cli("kb", "find", "--kb", store, "--label", "SERVE A DRINK").out) == [SERVE]
    assert ids(run_cli("kb", "find", "--kb", store, "--model-for", "IkeaExpedit2x4").out) == ["cabinet.ikeaexpedit2x4"]
    every = run_cli("kb", "find", "--kb", store, "s")  # an identifier prefix
    assert ids(every.out) == sorted(ids(every.out)) and SERVE in ids(every.out)


def test_nothing_found_is_exit_1_and_silent_as_grep(store):
    for args in (["--room", "3001", "--city", "Garching"], ["--label", "serve a"], ["no-such."]):
        r = run_cli("kb", "find", "--kb", store, *args)
        assert (r.status, r.out, r.err) == (1, "", "")
    r = run_cli("kb", "find", "--kb", store, "--room", "9", "--format", "json")
    assert (r.status, r.out, r.err) == (1, "[]\n", "")  # a JSON reader still gets a document


@pytest.mark.parametrize("args", [[], ["--action", "a b"], ["--object", "nope:X"], ["--room-type", "<http://a b>"]])
def test_criteria_that_ask_nothing_are_usage_errors(store, args):
    r = run_cli("kb", "find", "--kb", store, *args)
    assert r.status == 2 and "error:" in r.err and r.out == ""


def test_arguments_are_data_not_query_text(store):
    before = run_cli("kb", "query", "--kb", store, "--format", "csv", COUNT).out
    for text in ['"} } ; DROP ALL ; {"', "x\n}", "3001\" . } DROP ALL {", "é } ;"]:
        for flag in ("--label", "--room", "--street", "--city"):
            assert run_cli("kb", "find", "--kb", store, flag, text).status == 1
        assert run_cli("kb", "find", "--kb", store, text).status == 1
    assert run_cli("kb", "query", "--kb", store, "--format", "csv", COUNT).out == before


SELECT = ("PREFIX kb: <urn:recompile:kb:vocab#> SELECT ?id ?kind WHERE { GRAPH <urn:recompile:kb:meta> "
          "{ ?e kb:id ?id ; kb:kind ?kind } } ORDER BY ?id")


def test_query_select_as_table_json_and_csv(store):
    table = run_cli("kb", "query", "--kb", store, SELECT)
    assert table.status == 0
    header, *rows = table.out.splitlines()
    assert header.split() == ["?id", "?kind"] and [r.split()[0] for r in rows] == sorted(r.split()[0] for r in rows)
    assert ["cabinet.ikeaexpedit2x4", "object"] in [r.split() for r in rows]
    doc = json.loads(run_cli("kb", "query", "--kb", store, "--format", "json", SELECT).out)
    assert doc["head"]["vars"] == ["id", "kind"] and len(doc["results"]["bindings"]) == len(rows)
    table_csv = list(csv.reader(io.StringIO(run_cli("kb", "query", "--kb", store, "--format", "csv", SELECT).out)))
    assert table_csv[0] == ["id", "kind"] and len(table_csv) == len(rows) + 1


def test_query_ask_and_construct(store, tmp_path):
    assert run_cli("kb", "query", "--kb", store, "ASK { GRAPH ?g { ?s ?p ?o } }").out == "true\n"
    assert run_cli("kb", "query", "--kb", store, "ASK { ?s ?p ?o }").out == "false\n"  # the default graph is empty
    q = tmp_path / "classes.rq"
    q.write_text("CONSTRUCT { ?c ?p ?d } WHERE { GRAPH <urn:recompile:kb:classes> { ?c ?p ?d } }", encoding="utf-8")
    r = run_cli("kb", "query", "--kb", store, "--file", str(q))
    graph = pyoxigraph.Store()
    graph.load(r.out.encode(), pyoxigraph.RdfFormat.TURTLE)
    sub = pyoxigraph.NamedNode("http://www.w3.org/2000/01/rdf-schema#subClassOf")
    assert pyoxigraph.Quad(pyoxigraph.NamedNode("http://www.roboearth.org/kb/serve_a_drink.owl#ServeADrink"), sub,
                           pyoxigraph.NamedNode("http://knowrob.org/kb/knowrob.owl#ServingFoodOrDrink")) in graph


def test_a_malformed_query_is_located_in_its_text(store, tmp_path):
    r = run_cli("kb", "query", "--kb", store, "SELECT * WHERE {\n  ?s ?p\n}")
    assert r.status == 1 and r.out == ""
    assert r.err.startswith("<query>:3:") and "[E0814]" in r.err.splitlines()[0]
    q = tmp_path / "bad.rq"
    q.write_text("SELEKT ?x", encoding="utf-8")
    r = run_cli("kb", "query", "--kb", store, "--file", str(q))
    assert r.status == 1 and r.err.startswith(f"{q}:1:") and "[E0814]" in r.err
    assert run_cli("kb", "query", "--kb", store, "--file", str(tmp_path / "none.rq")).status == 1


@pytest.mark.parametrize("args", [[], [SELECT, "--file", "q.rq"]])
def test_a_query_is_given_once(store, args):
    assert run_cli("kb", "query", "--kb", store, *args).status == 2


@pytest.mark.parametrize("given, hint", [("Bottle", "did you mean DrinkingBottle?"),
                                         ("DrinkingBotle", "did you mean DrinkingBottle?"),
                                         ("knowrob:DrinkingBotle", "did you mean DrinkingBottle?")])
def test_a_class_no_stored_ontology_defines_is_a_warning_with_the_nearest(store, given, hint):
    r = run_cli("kb", "find", "--kb", store, "--action", "ServingFoodOrDrink", "--object", given)
    assert r.status == 1 and r.out == ""
    (line,) = r.err.splitlines()
    assert line.startswith(f"{store}: warning: --object {given}: no stored ontology defines this class: ")
    assert hint in line and line.endswith("[W0831]")
    # A class that is defined but answers nothing stays silent.
    r = run_cli("kb", "find", "--kb", store, "--action", "ServingFoodOrDrink", "--object", "IkeaExpedit2x4")
    assert (r.status, r.err) == (1, "")


def test_find_and_list_show_versions_alike(store):
    found = run_cli("kb", "find", "--kb", store, SERVE).out.split()
    listed = [line.split() for line in run_cli("kb", "list", "--kb", store).out.splitlines()]
    assert found[:3] == next(row[:3] for row in listed if row[0] == SERVE) == [SERVE, "recipe", "1"]

"""kb/query.py: a query's answer as text, and where a bad query is wrong."""
from __future__ import annotations

import csv
import io
import json

import pyoxigraph
import pytest

from recompile.kb.query import render, syntax_error

DATA = """INSERT DATA { GRAPH <urn:g> {
    <urn:a> <urn:label> "serve a drink"@en , "x, \\"y\\"\\nz" , 3 .
    <urn:b> <urn:label> "b" } }"""


@pytest.fixture(scope="module")
def store():
    s = pyoxigraph.Store()
    s.update(DATA)
    return s


SELECT = "SELECT ?s ?o WHERE { GRAPH ?g { ?s <urn:label> ?o } } ORDER BY ?s STR(?o)"


def test_select_is_an_aligned_table(store):
    lines = render(store.query(SELECT)).splitlines()
    assert lines[0].split() == ["?s", "?o"]
    assert lines[1:] == ["urn:a  3", "urn:a  serve a drink@en", 'urn:a  x, "y"\\nz', "urn:b  b"]


def test_select_as_json_is_the_w3c_results_format(store):
    doc = json.loads(render(store.query(SELECT), "json"))
    assert doc["head"]["vars"] == ["s", "o"]
    assert doc["results"]["bindings"][1]["o"] == {"type": "literal", "value": "serve a drink", "xml:lang": "en"}


def test_select_as_csv_quotes_what_needs_it(store):
    rows = list(csv.reader(io.StringIO(render(store.query(SELECT), "csv"))))
    assert rows[0] == ["s", "o"] and ["urn:a", 'x, "y"\nz'] in rows


def test_ask_is_true_or_false(store):
    assert render(store.query("ASK { GRAPH ?g { <urn:b> ?p ?o } }")) == "true\n"
    assert render(store.query("ASK { GRAPH ?g { <urn:c> ?p ?o } }")) == "false\n"
    assert json.loads(render(store.query("ASK { GRAPH ?g { <urn:b> ?p ?o } }"), "json"))["boolean"] is True


def test_construct_is_turtle_that_reads_back(store):
    text = render(store.query("CONSTRUCT { ?s ?p ?o } WHERE { GRAPH ?g { ?s ?p ?o } }"))
    back = pyoxigraph.Store()
    back.load(text.encode(), pyoxigraph.RdfFormat.TURTLE)
    assert len(back) == 4


@pytest.mark.parametrize("query, line, col", [("SELECT * WHERE { ?s ?p }", 1, 25),
                                              ("SELECT *\nWHERE {\n  ?s ?p ?o .\n  FILTER( }", 4, 12)])
def test_pyoxigraph_syntax_errors_are_located(store, query, line, col):
    with pytest.raises(SyntaxError) as e:
        store.query(query)
    span, message = syntax_error(str(e.value), "<query>", query)
    assert (span.path, span.line, span.col) == ("<query>", line, col)
    assert message.startswith("expected") and "\n" not in message


def test_character_ranges_read_as_words(store):
    with pytest.raises(SyntaxError) as e:
        store.query("SELECT * WHERE { ?s ?p FOOBAR }")
    message = syntax_error(str(e.value), "<query>", "")[1]
    assert "..=" not in message and "a name character" in message and len(message) < 100


def test_fusekis_way_of_saying_where_is_read_too():
    text = "SELECT ?x\nWHERE { ?x ?y }"
    span, message = syntax_error('Encountered " "}" "} "" at line 2, column 15.\nWas expecting one of: ...',
                                 "q.rq", text)
    assert (span.line, span.col) == (2, 15) and message.startswith("Encountered")


def test_a_place_past_the_text_is_clamped_and_no_place_is_1_1():
    assert syntax_error("error at 9:99: unexpected end", "<query>", "ASK {")[0].line == 1
    assert syntax_error("error at 9:99: unexpected end", "<query>", "ASK {")[0].col == 6
    assert syntax_error("server said no", "<query>", "ASK {}")[0].line == 1

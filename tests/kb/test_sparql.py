"""SPARQL text from values (kb/sparql.py): a literal carries any
characters through a real store; an IRI that would end early is refused;
an IRI no store accepts is made storable."""
from __future__ import annotations

import pytest
from rdflib import Graph, URIRef

from recompile.kb import open_kb
from recompile.kb.sparql import UnsafeTerm, iri, literal, storable, storable_iri

TEXTS = ['"', "'", "\\", "\\u0022", "}", "{ } ;", '" } ; DROP ALL ; INSERT DATA { <a:b> <a:c> "d', "\n\r\t\b\f",
         "\x00\x01\x1f\x7f", "Küche 厨房 🤖", "\\\\\"", "#", "?x $y"]


@pytest.mark.parametrize("text", TEXTS)
def test_a_literal_reads_back_as_the_text_it_was_made_of(tmp_path, text):
    with open_kb(str(tmp_path / "kb")) as kb:
        kb.apply(f"INSERT DATA {{ GRAPH <urn:t> {{ <urn:s> <urn:p> {literal(text)} }} }}")
        assert kb.select("SELECT ?o WHERE { GRAPH <urn:t> { <urn:s> <urn:p> ?o } }") == [{"o": text}]
        assert kb.select("SELECT (COUNT(*) AS ?n) WHERE { GRAPH ?g { ?s ?p ?o } }") == [{"n": 1}]


@pytest.mark.parametrize("bad", ["http://e.org/a>b", "http://e.org/a b", "urn:a}", 'urn:"', "urn:a\nb", "urn:{x"])
def test_an_iri_that_would_end_early_is_refused(bad):
    with pytest.raises(UnsafeTerm):
        iri(bad)


def test_a_language_tag_is_checked_and_a_datatype_kept():
    assert literal("x", language="en-GB") == '"x"@en-GB'
    assert literal("1", "http://www.w3.org/2001/XMLSchema#integer") == '"1"^^<http://www.w3.org/2001/XMLSchema#integer>'
    with pytest.raises(UnsafeTerm):
        literal("x", language='en" } DROP ALL')


def test_a_template_files_placeholder_iri_is_stored_percent_encoded():
    assert storable_iri("file://@SRDL_PACKAGE_PATH@/owl/srdl2.owl") == "file://%40SRDL_PACKAGE_PATH%40/owl/srdl2.owl"
    assert storable_iri("http://knowrob.org/kb/knowrob.owl#Küche") == "http://knowrob.org/kb/knowrob.owl#Küche"
    g = Graph()
    g.add((URIRef("http://e.org/o"), URIRef("http://www.w3.org/2002/07/owl#imports"),
           URIRef("file://@SRDL_PACKAGE_PATH@/owl/srdl2.owl")))
    fixed, renamed = storable(g)
    assert renamed == ["file://@SRDL_PACKAGE_PATH@/owl/srdl2.owl"]
    assert URIRef("file://%40SRDL_PACKAGE_PATH%40/owl/srdl2.owl") in set(fixed.objects())

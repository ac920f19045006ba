"""The horned-owl Manchester fixtures against an independent implementation.

For each `.omn` file, the graph `parse_manchester` builds must be isomorphic
to the graph rdflib reads from py-horned-owl's RDF/XML rendering of the
`.ofn` oracle. The only adjustments are listed in ORACLE_FIXES and
EXTENSIONS, each with its reason; nothing is dropped from our side.
"""
from __future__ import annotations

import os
import re
from pathlib import Path

import pytest
from rdflib import Graph
from rdflib.compare import graph_diff, isomorphic, to_isomorphic

from recompile.compiler.diagnostics import Abort, Reporter
from recompile.compiler.frontend.manchester import parse_manchester

pyhornedowl = pytest.importorskip("pyhornedowl")

HERE = "manchester/horned-owl/src/ont"
# The same corpus location as tests/conftest.py, to list the fixtures at collection.
_CORPUS = Path(os.environ.get("RECOMPILE_CORPUS", Path(__file__).resolve().parents[2].parent / "shared" / "corpus"))
NAMES = sorted(p.stem for p in (_CORPUS / HERE / "owl-manchester").glob("*.omn")) or ["and-complex"]

# Where the oracle's text is not what the .omn says, fix the oracle (reason):
ORACLE_FIXES = {
    # upstream's oracle also has an EquivalentClasses and a DisjointClasses
    # axiom that appear nowhere in the .omn (only the SubClassOf GCI does)
    "gci_and_other_class_relations": lambda ofn: re.sub(r"^(EquivalentClasses|DisjointClasses)\(.*\n", "", ofn,
                                                        flags=re.M),
}
# Files we decide to reject (outside the W3C grammar), with the diagnostic.
REJECTED = {"swrl_basic": ("E0107", 22, 1)}
# Extensions we accept, with the warning they get.
EXTENSIONS = {
    "gci_and_other_class_relations": "W0102",
    "declaration-with-annotation": "W0103",
    "anon-subobjectproperty": "W0104",
}


def oracle_graph(ofn_text: str) -> Graph:
    onto = pyhornedowl.open_ontology(ofn_text, "ofn")
    graph = Graph().parse(data=onto.save_to_string("owl"), format="xml")
    # horned-owl has no unqualified data cardinality: it writes
    # DataExactCardinality(1 o:d) as qualified with rdfs:Literal, where the W3C
    # mapping (table 13) writes owl:cardinality; undo that rendering.
    graph.update("""
        PREFIX owl: <http://www.w3.org/2002/07/owl#>
        PREFIX rdfs: <http://www.w3.org/2000/01/rdf-schema#>
        DELETE { ?r owl:onDataRange rdfs:Literal . ?r ?q ?n }
        INSERT { ?r ?u ?n }
        WHERE { ?r owl:onDataRange rdfs:Literal . ?r ?q ?n .
                VALUES (?q ?u) { (owl:qualifiedCardinality owl:cardinality)
                                 (owl:minQualifiedCardinality owl:minCardinality)
                                 (owl:maxQualifiedCardinality owl:maxCardinality) } }""")
    return graph


def _paths(corpus: Path, name: str) -> tuple[Path, Path]:
    omn = corpus / HERE / "owl-manchester" / f"{name}.omn"
    ofn = corpus / HERE / "owl-functional" / f"{name}.ofn"
    if not ofn.exists():
        ofn = corpus / HERE / "owl-functional" / "ambiguous" / f"{name}.ofn"
    return omn, ofn


def test_corpus_has_all_fixtures(corpus):
    assert len(list((corpus / HERE / "owl-manchester").glob("*.omn"))) == 28


@pytest.mark.parametrize("name", NAMES)
def test_fixture_matches_oracle(corpus, name):
    omn, ofn = _paths(corpus, name)
    reporter = Reporter()
    if name in REJECTED:
        code, line, col = REJECTED[name]
        with pytest.raises(Abort):
            parse_manchester(str(omn), omn.read_text(), reporter)
        assert [(d.code, d.span.line, d.span.col) for d in reporter.errors()] == [(code, line, col)]
        return
    ours, _ = parse_manchester(str(omn), omn.read_text(), reporter)
    assert [d.code for d in reporter.diagnostics] == ([EXTENSIONS[name]] if name in EXTENSIONS else [])
    text = ofn.read_text()
    if name in ORACLE_FIXES:
        text = ORACLE_FIXES[name](text)
    theirs = oracle_graph(text)
    if not isomorphic(ours, theirs):
        _, only_ours, only_theirs = graph_diff(to_isomorphic(ours), to_isomorphic(theirs))
        pytest.fail(f"only ours: {sorted(only_ours)}\nonly oracle: {sorted(only_theirs)}")


def test_same_input_same_graph(corpus):
    omn, _ = _paths(corpus, "nested-annotation-on-annotation")
    runs = [sorted(parse_manchester(str(omn), omn.read_text(), Reporter())[0]) for _ in range(2)]
    assert runs[0] == runs[1]  # blank node ids included

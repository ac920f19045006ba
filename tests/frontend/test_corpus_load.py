"""All 43 real RDF/XML files of the paper era in ../shared/corpus load, imports resolved against the corpus."""
from __future__ import annotations

import pytest

import os
from pathlib import Path

from rdflib import OWL, Graph, URIRef

from recompile.compiler.diagnostics import Reporter
from recompile.compiler.frontend import load
from recompile.compiler.frontend.vocab import OLD_BASE
from support import paper_era_files

# corpus file -> the files its import closure must pull in (beyond itself)
EXPECTED_IMPORTS = {
    "knowrob/knowrob_actions/owl/serve_drink.owl": {
        "roboearth/re_ontology/owl/roboearth.owl", "knowrob/ias_knowledge_base/owl/knowrob.owl",
        "knowrob/mod_srdl/owl/srdl2.owl.in"},
    "knowrob@a1773154/knowrob_actions/owl/pancake-making.owl": {"knowrob@a1773154/knowrob_common/owl/knowrob.owl"},
    "knowrob@a1773154/knowrob_srdl/owl/PR2.owl": {
        "knowrob@a1773154/knowrob_srdl/owl/srdl2-comp.owl", "knowrob@a1773154/knowrob_srdl/owl/srdl2.owl",
        "knowrob@a1773154/knowrob_common/owl/knowrob.owl"},
    "knowrob/mod_srdl/owl/TableSetting.owl.in": {
        "knowrob/mod_srdl/owl/srdl2-action.owl.in", "knowrob/mod_srdl/owl/srdl2-cap.owl.in",
        "knowrob/mod_srdl/owl/srdl2-comp.owl.in", "knowrob/mod_srdl/owl/srdl2.owl.in",
        "knowrob/ias_knowledge_base/owl/knowrob.owl"},
    "roboearth/re_ontology/owl/serve_drink_new.owl": {
        "roboearth/re_ontology/owl/roboearth.owl", "knowrob/ias_knowledge_base/owl/knowrob.owl",
        "knowrob/mod_srdl/owl/srdl2.owl.in"},
    "roboearth/re_ontology/owl/set_a_table.owl": set(),
}
# the only import in the corpus that no corpus file provides
UNRESOLVABLE = {"knowrob/mod_srdl/owl/GetFromRefrigerator.owl.in": "TUM_Rosie.owl"}


def test_the_corpus_has_its_43_rdfxml_files(corpus):
    assert len(paper_era_files(corpus)) == 43


@pytest.mark.slow
def test_every_corpus_file_loads_with_imports(corpus):
    for path in paper_era_files(corpus):
        rel = path.relative_to(corpus).as_posix()
        r = Reporter()
        onto = load(str(path), [str(corpus)], r)
        assert not r.has_errors, (rel, r.render())
        # Same triples as plain rdflib reads (the vocabulary rewrite renames, never adds or drops).
        plain = Graph()
        plain.parse(str(path), format="xml")
        assert len(onto.own) == len(plain), rel
        assert len(onto.graph) >= len(onto.own)
        # No old KnowRob IRI survives, in the file or in its imports.
        for graph in (onto.own, onto.graph):
            assert not any(str(t).startswith(OLD_BASE) for triple in graph for t in triple), rel
        warnings = [d for d in r.diagnostics if d.code == "W0003"]
        if rel in UNRESOLVABLE:
            assert len(warnings) == 1 and UNRESOLVABLE[rel] in warnings[0].message
        else:
            assert not warnings, (rel, r.render())
        imported = {Path(f).resolve().relative_to(corpus.resolve()).as_posix() for f in onto.files[1:]}
        if rel in EXPECTED_IMPORTS:
            assert imported == EXPECTED_IMPORTS[rel], rel
        # every file that imports something got at least one file
        if any(True for _ in onto.own.objects(None, OWL.imports)):
            assert imported or rel in UNRESOLVABLE, rel


def test_recipe_spans_locate_steps_and_orderings(corpus):
    path = corpus / "knowrob/knowrob_actions/owl/serve_drink.owl"
    onto = load(str(path), [str(corpus)], Reporter())
    lines = path.read_text().splitlines()
    for local in ("ServeADrink", "ServeADrinkOrder10", "GraspObjectWithRightGripper"):
        span = onto.span_of(URIRef("http://www.roboearth.org/kb/serve_drink.owl#" + local))
        assert span is not None and span.path == str(path)
        assert f'{local}"' in lines[span.line - 1], (local, span)   # rdf:ID="X" or rdf:about="#X"
    # the restrictions of a recipe are located at their own <owl:Restriction> elements
    restrictions = [n for n, s in onto.spans.items() if s.path == str(path)
                    and "<owl:Restriction" in lines[s.line - 1][s.col - 1:]]
    assert len(restrictions) >= 20
    assert os.path.samefile(onto.files[0], path)

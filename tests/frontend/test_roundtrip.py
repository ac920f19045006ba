"""Round trips through the Manchester writer: RDF/XML -> graph -> Manchester -> graph.

For the corpus recipes (and every other corpus file) the graph read back is
isomorphic to the one read from RDF/XML, plus exactly the declarations the
writer announced (W0201: Manchester cannot write an undeclared entity). The
horned-owl Manchester fixtures go Manchester -> graph -> Manchester -> graph.
An independent parser (py-horned-owl) must accept what the writer prints.
"""
from __future__ import annotations

from pathlib import Path

import pytest
from rdflib import Graph
from rdflib.compare import graph_diff, isomorphic, to_isomorphic

from recompile.compiler.diagnostics import Abort, Reporter
from recompile.compiler.emit.manchester import write_manchester
from recompile.compiler.emit.rdf import canonical_triples
from recompile.compiler.frontend.imports import declarations, parse_file
from recompile.compiler.frontend.rdf import sniff
from support import paper_era_files

manchester = pytest.importorskip("recompile.compiler.frontend.manchester")

RECIPES = [
    "knowrob/knowrob_actions/owl/pancake-making.owl.in",
    "knowrob/knowrob_actions/owl/serve_drink.owl",
    "knowrob/mod_srdl/owl/ChocolateCakeBaking.owl.in",
    "knowrob/mod_srdl/owl/GetFromRefrigerator.owl.in",
    "knowrob/mod_srdl/owl/TableSetting.owl.in",
    "knowrob@a1773154/knowrob_actions/owl/object-search-recipe.owl",
    "knowrob@a1773154/knowrob_actions/owl/pancake-making.owl",
    "knowrob@a1773154/knowrob_actions/owl/serve_drink.owl",
    "roboearth/re_ontology/owl/joystick_drive.owl",
    "roboearth/re_ontology/owl/serve_drink.owl",
    "roboearth/re_ontology/owl/serve_drink_new.owl",
    "roboearth/re_ontology/owl/set_a_table.owl",
]


def round_trip(graph: Graph, kinds=None):
    rendering = write_manchester(graph, kinds)
    r = Reporter()
    try:
        back, _ = manchester.parse_manchester("written.omn", rendering.text, r, declared=kinds)
    except Abort:
        pytest.fail("the writer's output does not parse:\n" + r.render())
    expected = Graph()
    for t in graph:
        expected.add(t)
    for t in rendering.added:
        expected.add(t)
    return rendering, expected, back


def explain(expected, back) -> str:
    _, lost, gained = graph_diff(to_isomorphic(expected), to_isomorphic(back))
    return f"lost {sorted(lost)[:5]}\ngained {sorted(gained)[:5]}"


@pytest.mark.parametrize("rel", RECIPES)
def test_corpus_recipe_round_trip_is_isomorphic(corpus, rel):
    graph, _ = parse_file(str(corpus / rel), Reporter())
    rendering, expected, back = round_trip(graph)
    assert isomorphic(expected, back), explain(expected, back)
    # what the writer added is declarations only, one per undeclared entity
    assert all(str(p).endswith("#type") for _, p, _ in rendering.added)
    assert len(rendering.added) <= len({s for s, _, _ in graph})
    assert (len(rendering.added) > 0) == any(c == "W0201" for c, _, _ in rendering.findings)


@pytest.mark.slow
def test_every_corpus_file_round_trips(corpus):
    files = paper_era_files(corpus)
    assert len(files) == 43
    for path in files:
        graph, _ = parse_file(str(path), Reporter())
        _, expected, back = round_trip(graph)
        if path.stat().st_size < 150_000:
            assert isomorphic(expected, back), (path, explain(expected, back))
        else:
            # knowrob.owl: rdflib's isomorphism test takes ~10 s; equal content-derived
            # labellings are an isomorphism too (compiler/emit/rdf.py)
            assert canonical_triples(expected) == canonical_triples(back), path


def test_round_trip_with_import_declarations(corpus):
    from recompile.compiler.frontend import load

    path = corpus / "knowrob/knowrob_actions/owl/serve_drink.owl"
    onto = load(str(path), [str(corpus)], Reporter())
    kinds = declarations([onto.graph])
    assert kinds["http://knowrob.org/kb/knowrob.owl#objectActedOn"] == "ObjectProperty"
    _, expected, back = round_trip(onto.own, kinds)
    assert isomorphic(expected, back), explain(expected, back)


def fixtures(corpus: Path) -> list[Path]:
    return sorted((corpus / "manchester/horned-owl/src/ont/owl-manchester").glob("*.omn"))


@pytest.mark.slow
def test_manchester_fixtures_round_trip(corpus):
    seen = 0
    for path in fixtures(corpus):
        r = Reporter()
        try:
            graph, _ = parse_file(str(path), r)
        except Abort:
            continue  # an extension the parser rejects (SWRL rules)
        rendering, expected, back = round_trip(graph)
        assert isomorphic(expected, back), (path.name, explain(expected, back), rendering.text)
        seen += 1
    assert seen >= 25


def test_an_independent_parser_accepts_the_output(corpus):
    pyhornedowl = pytest.importorskip("pyhornedowl")
    checked = 0
    for rel in RECIPES + ["knowrob/mod_srdl/owl/srdl2-comp.owl.in", "roboearth/re_ontology/owl/roboearth.owl"]:
        graph, _ = parse_file(str(corpus / rel), Reporter())
        text = write_manchester(graph).text
        if "<file://@" in text:
            continue  # `file://@SRDL_PACKAGE_PATH@/...` imports are not RFC 3987 IRIs
        ontology = pyhornedowl.open_ontology_from_string(text, "omn")
        assert len(ontology.get_axioms()) > 0
        checked += 1
    assert checked >= 8


ROOT = Path(__file__).resolve().parent.parent.parent
BUNDLED = sorted(p for d in ("recipes", "ontology", "runtime/worlds") for p in (ROOT / d).glob("*")
                 if p.suffix in (".owl", ".omn", ".ttl"))


@pytest.mark.parametrize("path", BUNDLED, ids=lambda p: str(p.relative_to(ROOT)))
def test_bundled_files_round_trip(path):
    from recompile.compiler.frontend import load

    onto = load(str(path), [], Reporter())
    kinds = declarations([onto.graph])
    rendering, expected, back = round_trip(onto.own, kinds)
    assert isomorphic(expected, back), explain(expected, back)
    if sniff(path.read_text()) == "manchester":
        # what was written in Manchester has a Manchester form
        assert not [c for c, _, _ in rendering.findings if c == "W0202"], rendering.findings

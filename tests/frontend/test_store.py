"""`store.merge_graphs` builds the graph `+=` would: same triples, same answers."""
from __future__ import annotations

from pathlib import Path

from rdflib import Graph
from rdflib.plugins.stores.memory import SimpleMemory

from compiler.diagnostics import Reporter
from compiler.frontend.manchester import parse_manchester
from compiler.frontend.store import merge_graphs

ROOT = Path(__file__).resolve().parents[2]


def _parts() -> list[Graph]:
    graphs = []
    for path in (ROOT / "recipes" / "serve_a_drink.owl", ROOT / "ontology" / "knowrob-base.omn"):
        graph, _ = parse_manchester(str(path), path.read_text(encoding="utf-8"), Reporter())
        assert isinstance(graph.store, SimpleMemory)  # the bulk path applies
        graphs.append(graph)
    return graphs


def _answers(g: Graph, probe: list) -> list:
    out = []
    for s, p, o in probe:
        out.append(sorted(g.triples((s, None, None))))
        out.append(sorted(g.triples((None, p, None))))
        out.append(sorted(g.triples((None, None, o))))
        out.append(sorted(g.triples((s, p, None))))
        out.append(sorted(g.triples((None, p, o))))
        out.append(((s, p, o) in g, len(g)))
    return out


def test_bulk_merge_equals_rdflib_union():
    parts = _parts()
    expected = Graph()
    for g in parts:
        expected += g
    merged = Graph()
    merge_graphs(merged, parts)
    assert len(merged) == len(expected) == len(set(expected))
    assert set(merged) == set(expected)
    probe = sorted(expected)[::17]
    assert _answers(merged, probe) == _answers(expected, probe)
    # and the merged graph stays an ordinary, writable rdflib graph
    s, p, o = probe[0]
    merged.remove((s, p, o))
    expected.remove((s, p, o))
    assert set(merged) == set(expected) and len(merged) == len(expected)


def test_merging_into_a_graph_that_already_holds_triples():
    first, second = _parts()
    expected = Graph()
    expected += first
    expected += second
    merged = Graph()
    merged += first            # rdflib's own path first, then ours on top
    merge_graphs(merged, [second, second])
    assert set(merged) == set(expected) and len(merged) == len(expected)


def test_manchester_input_indexed_once_gives_the_same_graphs():
    """load() puts a Manchester input's triples straight into the merged
    graph and builds the file's own graph only when asked: both hold what
    parsing the file alone and merging it with its imports with rdflib give."""
    from rdflib import OWL, RDFS

    from compiler.frontend import load
    from compiler.frontend.store import fill_memory, subjects_of

    path = ROOT / "recipes" / "serve_a_drink.owl"
    reporter = Reporter()
    onto = load(str(path), [], reporter)
    from compiler.checks import check_recipe
    from compiler.extract import extract_recipe

    check_recipe(extract_recipe(onto, reporter), onto, reporter)
    assert [Path(f).name for f in onto.files] == ["serve_a_drink.owl", "knowrob-base.omn"]
    alone, _ = parse_manchester(str(path), path.read_text(encoding="utf-8"), Reporter())
    assert onto.defined_here() == subjects_of(alone, (RDFS.subClassOf, OWL.equivalentClass))
    assert onto._own is None  # not built by load(), extraction or checks
    assert set(onto.own) == set(alone) and len(onto.own) == len(alone)
    assert sorted(onto.own.namespaces()) == sorted(alone.namespaces())
    expected = Graph()
    expected += alone
    base = ROOT / "ontology" / "knowrob-base.omn"
    imported, _ = parse_manchester(str(base), base.read_text(encoding="utf-8"), Reporter())
    expected += imported
    assert set(onto.graph) == set(expected) and len(onto.graph) == len(expected)
    probe = sorted(alone)[:40]
    assert _answers(onto.graph, probe) == _answers(expected, probe)
    # a store that already holds triples is left to rdflib's own path
    assert not fill_memory(expected, [probe[0]])

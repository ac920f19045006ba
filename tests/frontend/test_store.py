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


def _state(store, cls: str) -> dict:
    """A store's indexes with their key order, and (Memory) its context bookkeeping."""
    def keys(d):
        return [(k, keys(v)) for k, v in d.items()] if isinstance(d, dict) else d

    state = {name: keys(getattr(store, f"_{cls}__{name}")) for name in ("spo", "pos", "osp")}
    if cls == "Memory":
        contexts = store._Memory__contextTriples
        state.update(contexts=[(k, set(v)) for k, v in contexts.items()], separate=len({id(v) for v in contexts.values()}),
                     triple_contexts=store._Memory__tripleContexts, default=store._Memory__defaultContexts,
                     graphs=store._Memory__all_contexts, length=len(store))
    return state


def _mapped(path: Path) -> list:
    from compiler.frontend.manchester import parse_manchester_triples

    return parse_manchester_triples(str(path), path.read_text(encoding="utf-8"), Reporter())[2]


def test_indexing_a_triple_list_builds_the_store_add_would():
    """fill_store (SimpleMemory) and fill_memory (Memory) give the indexes,
    key order included, and the context bookkeeping of adding the triples
    one by one; the two context sets stay separate, so `remove` works."""
    from rdflib.namespace import RDF

    from compiler.frontend.owl_to_rdf import fill_store
    from compiler.frontend.store import fill_memory

    triples = _mapped(ROOT / "recipes" / "serve_a_drink.owl")
    triples = triples + triples[:5] + [(triples[0][0], RDF.type, triples[1][0])]  # repeats, and a new branch
    expected, own = SimpleMemory(), SimpleMemory()
    for t in triples:
        expected.add(t, None)
    fill_store(own, triples)
    assert _state(own, "SimpleMemory") == _state(expected, "SimpleMemory")
    rdflib_graph, ours = Graph(identifier="g"), Graph(identifier="g")
    for t in triples:
        rdflib_graph.add(t)
    assert fill_memory(ours, triples)
    assert _state(ours.store, "Memory")["separate"] == 2
    assert _state(ours.store, "Memory") == _state(rdflib_graph.store, "Memory") | {"graphs": {ours}}
    for g in (rdflib_graph, ours):
        g.remove(triples[3])
        g.add((triples[3][0], RDF.type, RDF.Property))
    assert _state(ours.store, "Memory") == _state(rdflib_graph.store, "Memory") | {"graphs": {ours}}


def test_a_store_fill_memory_does_not_know_takes_the_file_graph_path(monkeypatch):
    """If the merged graph's store is not one `fill_memory` knows (another
    rdflib version), load() falls back to the file's own graph and rdflib's
    merge, with the same triples."""
    from compiler.frontend import imports, load

    path = ROOT / "recipes" / "serve_a_drink.owl"
    expected = set(load(str(path), [], Reporter()).graph)
    calls = []
    monkeypatch.setattr(imports, "fill_memory", lambda *a, **k: calls.append(a) or False)
    onto = load(str(path), [], Reporter())
    assert calls and set(onto.graph) == expected

"""`store.merge_graphs` builds the graph `+=` would: same triples, same
answers; the merged graph's `LazyMemory` answers as rdflib's `Memory` does,
and builds its object index and context sets only when asked."""
from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given, settings, strategies as st
from rdflib import RDF, BNode, Graph, Literal, URIRef
from rdflib.plugins.stores.memory import SimpleMemory

from recompile.compiler.diagnostics import Reporter
from recompile.compiler.frontend.manchester import parse_manchester
from recompile.compiler.frontend.store import merge_graphs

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

    from recompile.compiler.frontend import load
    from recompile.compiler.frontend.store import fill_memory, subjects_of

    path = ROOT / "recipes" / "serve_a_drink.owl"
    reporter = Reporter()
    onto = load(str(path), [], reporter)
    from recompile.compiler.checks import check_recipe
    from recompile.compiler.extract import extract_recipe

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
    from recompile.compiler.frontend.manchester import parse_manchester_triples

    return parse_manchester_triples(str(path), path.read_text(encoding="utf-8"), Reporter())[2]


def test_indexing_a_triple_list_builds_the_store_add_would():
    """fill_store (SimpleMemory) and fill_memory (Memory) give the indexes,
    key order included, and the context bookkeeping of adding the triples
    one by one; the two context sets stay separate, so `remove` works."""
    from rdflib.namespace import RDF

    from recompile.compiler.frontend.owl_to_rdf import fill_store
    from recompile.compiler.frontend.store import fill_memory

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
    from recompile.compiler.frontend import imports, load

    path = ROOT / "recipes" / "serve_a_drink.owl"
    expected = set(load(str(path), [], Reporter()).graph)
    calls = []
    monkeypatch.setattr(imports, "fill_memory", lambda *a, **k: calls.append(a) or False)
    onto = load(str(path), [], Reporter())
    assert calls and set(onto.graph) == expected


# The merged graph's store, LazyMemory: osp and the context sets built on first need.

def _lazy_fill(triples: list, parts: int = 2) -> Graph:
    """A LazyMemory graph filled the way load() fills one: the triples part
    by part (`fill_memory`), the last part merged in from a SimpleMemory graph."""
    from recompile.compiler.frontend.owl_to_rdf import fill_store
    from recompile.compiler.frontend.store import LazyMemory, fill_memory

    g = Graph(store=LazyMemory(), identifier="g")
    cut = [len(triples) * i // (parts + 1) for i in range(parts + 2)]
    for i in range(parts):
        assert fill_memory(g, triples[cut[i]:cut[i + 1]], more=i > 0) or not triples[cut[i]:cut[i + 1]]
    source = Graph(store="SimpleMemory")
    fill_store(source.store, triples[cut[parts]:])
    merge_graphs(g, [source])
    return g


def _rdflib_fill(triples: list) -> Graph:
    g = Graph(identifier="g")  # rdflib's Memory, filled with its own add
    for t in triples:
        g.add(t)
    return g


def _everything(g: Graph, terms: list, other: Graph) -> dict:
    """What the store answers, as comparable values: every pattern over
    `terms` (all 8 bound/unbound combinations) in the default context, the
    graph's and another, with the contexts each triple is in; `len` per
    context; the contexts."""
    store = g.store
    label = lambda c: c.identifier if c is not None else None  # noqa: E731
    ctxs = {"default": None, "graph": g, "other": other}
    patterns = {(s if m & 4 else None, p if m & 2 else None, o if m & 1 else None)
                for s, p, o in terms for m in range(8)}
    answers = {}
    for pattern in patterns:
        for name, ctx in ctxs.items():
            answers[pattern, name] = sorted((t, sorted(map(str, map(label, cs))))
                                            for t, cs in store.triples(pattern, ctx))
    return {"answers": answers, "len": {name: store.__len__(ctx) for name, ctx in ctxs.items()},
            "contexts": sorted(str(label(c)) for c in store.contexts()),
            "triple_contexts": {t: sorted(str(label(c)) for c in store.contexts(t)) for t in terms},
            "graph": (sorted(g), len(g))}


def _indexes_as_triples(store) -> dict:
    """The three indexes and the two context sets, as sets of triples (key
    order aside, what `Memory` keeps), plus spo's and pos's key order."""
    from recompile.compiler.frontend.store import LazyMemory

    if isinstance(store, LazyMemory):
        store.osp(), store.context_triples()
    spo, pos, osp = (getattr(store, f"_Memory__{n}") for n in ("spo", "pos", "osp"))
    flat = lambda d, order: {order(a, b, c) for a, bs in d.items() for b, cs in bs.items() for c in cs}  # noqa: E731
    return {"spo": flat(spo, lambda s, p, o: (s, p, o)), "pos": flat(pos, lambda p, o, s: (s, p, o)),
            "osp": flat(osp, lambda o, s, p: (s, p, o)),
            "order": ([(s, list(po)) for s, po in spo.items()], [(p, list(os)) for p, os in pos.items()]),
            "contexts": {k: set(v) for k, v in store._Memory__contextTriples.items()},
            "separate": len({id(v) for v in store._Memory__contextTriples.values()}),
            "triple_contexts": store._Memory__tripleContexts}


# the first thing done to a freshly filled store: each builds a different lazy part first (or none)
FIRST = {
    "nothing": lambda g, t: None,
    "remove": lambda g, t: g.remove(t),
    "remove by object": lambda g, t: g.remove((None, None, t[2])),
    "add": lambda g, t: g.add((t[2] if not isinstance(t[2], Literal) else t[0], t[1], t[0])),
    "add to another graph": lambda g, t: g.store.add((t[0], t[1], t[1]), Graph(identifier="other")),
    "query by object": lambda g, t: list(g.triples((None, None, t[2]))),
    "len": lambda g, t: len(g),
    "iterate": lambda g, t: list(g),
}


def _compare(triples: list, terms: list, first: str, probe) -> None:
    from recompile.compiler.frontend.owl_to_rdf import fill_store

    lazy, expected = _lazy_fill(triples), _rdflib_fill(triples)
    FIRST[first](lazy, probe)
    FIRST[first](expected, probe)
    other = Graph(identifier="other")
    assert _everything(lazy, terms, other) == _everything(expected, terms, other)
    assert _indexes_as_triples(lazy.store) == _indexes_as_triples(expected.store)
    # and afterwards it stays a Memory: merge more in, remove, add and ask again
    more = triples[::3] + [(probe[0], probe[1], Literal("merged"))]
    source = Graph(store="SimpleMemory")
    fill_store(source.store, more)
    merge_graphs(lazy, [source])
    for t in more:
        expected.add(t)
    assert _everything(lazy, terms, other) == _everything(expected, terms, other)
    for g in (lazy, expected):
        g.remove((probe[0], None, None))
        g.add(probe)
    assert _everything(lazy, terms, other) == _everything(expected, terms, other)


@pytest.mark.parametrize("first", sorted(FIRST))
def test_lazy_store_answers_like_memory_on_a_real_file(first):
    """The bundled recipe's mapped triples (and its import's), in a
    LazyMemory filled as load() fills it, against rdflib's Memory filled
    with `add`: every pattern, context, `len`, remove, add, whatever is
    done first."""
    triples = _mapped(ROOT / "recipes" / "serve_a_drink.owl") + _mapped(ROOT / "ontology" / "knowrob-base.omn")
    terms = triples[::41] + [(triples[0][0], triples[1][1], triples[2][2])]  # and a triple not there
    _compare(triples, terms, first, triples[7])


_S = [URIRef(f"http://example.org/s{i}") for i in range(3)] + [BNode("b0")]
_P = [URIRef(f"http://example.org/p{i}") for i in range(3)]
_O = _S + [Literal("x"), Literal(1), Literal("x", lang="en")]
_triples = st.tuples(st.sampled_from(_S), st.sampled_from(_P), st.sampled_from(_O))


@settings(max_examples=150)
@given(st.lists(_triples, min_size=1, max_size=25), st.sampled_from(sorted(FIRST)), _triples)
def test_lazy_store_answers_like_memory_on_generated_triples(triples, first, probe):
    """Small generated triple sets (repeats included): all patterns over
    the whole vocabulary, after each kind of first operation."""
    terms = [(s, p, o) for s in _S for p in _P for o in _O[::2]]
    _compare(triples, terms, first, probe)


def test_the_object_index_and_context_sets_are_built_only_when_asked():
    """load() leaves osp and the context sets unbuilt, and extraction and the
    checks do not build them; a query by object builds osp (only), `len`
    the context sets (only)."""
    from recompile.compiler.checks import check_recipe
    from recompile.compiler.extract import extract_recipe
    from recompile.compiler.frontend import load
    from recompile.compiler.frontend.store import LazyMemory, literal_objects

    reporter = Reporter()
    onto = load(str(ROOT / "recipes" / "serve_a_drink.owl"), [], reporter)
    check_recipe(extract_recipe(onto, reporter), onto, reporter)
    store = onto.graph.store
    assert type(store) is LazyMemory
    assert store.osp_stale and not store._Memory__osp
    assert store.contexts_stale and not any(store._Memory__contextTriples.values())
    literals = literal_objects(onto.graph)  # read off pos while osp is stale
    assert literals and store.osp_stale
    s, p, o = next(iter(onto.graph.triples((None, RDF.type, None))))
    assert (s, p, o) in set(onto.graph.triples((None, None, o)))
    assert not store.osp_stale and store._Memory__osp  # built
    assert store.contexts_stale  # not needed for that
    assert sorted(literal_objects(onto.graph)) == sorted(literals)
    n = len(onto.graph)
    assert store.contexts_stale is None and len(store._Memory__contextTriples[None]) == n
    assert n == sum(len(os) for po in store._Memory__spo.values() for os in po.values())


@pytest.mark.parametrize("case", ["bundled recipe", "corpus Manchester file", "corpus RDF/XML recipe"])
def test_a_loaded_graph_answers_like_memory(case, monkeypatch, request):
    """load()'s merged graph (LazyMemory: filled lazily from a Manchester
    input, or by rdflib's `+=` from RDF/XML) against rdflib's Memory filled
    with `add` from its spo index; a remove comes first, before osp or the
    context sets are built. The same load on a plain `Memory` graph gives
    the same graph (blank nodes aside: an RDF/XML input's are new each parse)."""
    from collections import Counter

    from rdflib.plugins.stores.memory import Memory

    from recompile.compiler.frontend import imports, load
    from recompile.compiler.frontend.store import LazyMemory

    if case == "bundled recipe":
        path, dirs = ROOT / "recipes" / "serve_a_drink.owl", []
    else:
        corpus = request.getfixturevalue("corpus")
        path, dirs = (corpus / "manchester/horned-owl/src/ont/owl-manchester/happy_person.omn", []) \
            if case == "corpus Manchester file" else (corpus / "knowrob/knowrob_actions/owl/serve_drink.owl", [str(corpus)])
    lazy = load(str(path), dirs, Reporter()).graph
    assert type(lazy.store) is LazyMemory
    monkeypatch.setattr(imports, "merged_graph", Graph)
    plain = load(str(path), dirs, Reporter()).graph
    assert type(plain.store) is Memory
    expected = Graph(identifier=lazy.identifier)
    for s, po in lazy.store._Memory__spo.items():
        for p, objects in po.items():
            for o in objects:
                expected.add((s, p, o))
    blank = lambda g: Counter(tuple(None if isinstance(x, BNode) else x for x in t) for t in g)  # noqa: E731
    assert len(expected) == len(plain) and blank(expected) == blank(plain)
    triples = sorted(expected)
    terms = triples[::max(1, len(triples) // 100)]
    for g in (lazy, expected):
        g.remove(terms[-1])
    other = Graph(identifier="other")
    assert _everything(lazy, terms, other) == _everything(expected, terms, other)

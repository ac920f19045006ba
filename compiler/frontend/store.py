"""Merging the loaded files' graphs into one: index by index, not triple by triple.

`load()` hands on one graph holding the input and all its imports, on rdflib's
default (context-aware) `Memory` store. Filling it with `merged += g` costs
rdflib's per-triple `Store.add` path (an event object, context bookkeeping,
three index updates): 4.6 s for the 900,000 triples of a 10,000-step recipe.
A Manchester file's graph is on `SimpleMemory`, whose three indexes
(spo, pos, osp: nested dicts) have exactly the shape of `Memory`'s, so they
are copied over a subject (predicate, object) at a time with C-level dict
copies and the context bookkeeping of a one-context store is filled in one
go. The result is the store `+=` would have built: same triples, same
indexes, same `len`, same contexts (a test compares them); only the order of
keys within the pos and osp indexes may differ, and nothing may rely on that
order (iterating a `Memory` graph goes through a set, whose order already
varies between runs).

Any other case (another store, subscribers to store events, a store that
already holds other contexts) takes rdflib's own `+=`.

A Manchester input is not copied at all: its mapping's triple list is
indexed straight into the fresh merged graph (`fill_memory`), and the
imports are merged in after it; the file's own graph (`Ontology.own`) is
built from the same list only if an emitter asks for it. So the merged
graph holds the input's triples first, then the imports' (the same
triples as merging in load order; only key order within the indexes
differs, which, as above, nothing may rely on).
"""
from __future__ import annotations

from rdflib import Graph
from rdflib.plugins.stores.memory import Memory, SimpleMemory


def merge_graphs(target: Graph, graphs: list[Graph]) -> None:
    """`target += g` for each of `graphs`, in order."""
    for g in graphs:
        if not _bulk_merge(target, g):
            target += g


def _indexes(store, cls: str):
    return (getattr(store, f"_{cls}__spo", None), getattr(store, f"_{cls}__pos", None),
            getattr(store, f"_{cls}__osp", None))


def _bulk_merge(target: Graph, source: Graph) -> bool:
    store, src = target.store, source.store
    if type(target) is not Graph or type(store) is not Memory or type(src) is not SimpleMemory:
        return False
    if getattr(store.dispatcher, "_dispatch_map", None):  # someone listens to TripleAddedEvent
        return False
    spo, pos, osp = _indexes(store, "Memory")
    sspo, spos, sosp = _indexes(src, "SimpleMemory")
    triple_contexts = getattr(store, "_Memory__tripleContexts", None)
    context_triples = getattr(store, "_Memory__contextTriples", None)
    all_contexts = getattr(store, "_Memory__all_contexts", None)
    if not all(isinstance(d, dict) for d in (spo, pos, osp, sspo, spos, sosp, triple_contexts, context_triples)):
        return False
    if not isinstance(all_contexts, set) or triple_contexts or not all_contexts <= {target}:
        return False  # triples in several contexts: only rdflib knows the bookkeeping
    ctx = store._Memory__ctx_to_str(target)  # also maps ctx -> target, as add() does
    if set(context_triples) - {None, ctx}:
        return False
    for mine, theirs in ((spo, sspo), (pos, spos), (osp, sosp)):
        for a, inner in theirs.items():
            have = mine.get(a)
            if have is None:
                mine[a] = {b: dict(leaf) for b, leaf in inner.items()}
                continue
            for b, leaf in inner.items():
                existing = have.get(b)
                if existing is None:
                    have[b] = dict(leaf)
                else:
                    existing.update(leaf)
    _one_context(target, ctx, {(s, p, o) for s, po in sspo.items() for p, os in po.items() for o in os})
    return True


def fill_memory(target: Graph, triples: list, more: bool = False) -> bool:
    """Index `triples` (a file's, in mapping order) straight into an empty
    `Memory` graph: the store `target.add(t)` for each would build (same
    indexes in the same order, one default context), without rdflib's
    per-triple path and without first building the file's own graph to
    copy from. False (nothing done) when the store is not one whose
    bookkeeping this knows; the caller then fills a graph its own way.
    `more`: the graph already holds what earlier calls put in (a file's
    triples, indexed part by part as they are ready)."""
    from .owl_to_rdf import fill_indexes

    store = target.store
    if type(target) is not Graph or type(store) is not Memory or (len(store) and not more) or \
            getattr(store.dispatcher, "_dispatch_map", None):
        return False
    if more:
        spo, pos, osp = _indexes(store, "Memory")
        fill_indexes(spo, pos, osp, triples)
        _one_context(target, store._Memory__ctx_to_str(target), set(triples))
        return True
    spo, pos, osp = _indexes(store, "Memory")
    triple_contexts = getattr(store, "_Memory__tripleContexts", None)
    context_triples = getattr(store, "_Memory__contextTriples", None)
    all_contexts = getattr(store, "_Memory__all_contexts", None)
    if not all(isinstance(d, dict) for d in (spo, pos, osp, triple_contexts, context_triples)) or \
            spo or pos or osp or triple_contexts or not isinstance(all_contexts, set) or all_contexts - {target}:
        return False
    ctx = store._Memory__ctx_to_str(target)
    if set(context_triples) - {None, ctx}:
        return False
    fill_indexes(spo, pos, osp, triples)
    _one_context(target, ctx, set(triples))
    return True


def _one_context(target: Graph, ctx: str, triples: set) -> None:
    """rdflib's context bookkeeping for `triples` added to `target`, a graph
    whose store holds no other context: each triple is in the default
    context's set (None) and in the graph's (`ctx`), and triples in exactly
    these contexts need no entry of their own (`__tripleContexts`). The two
    sets must be distinct objects (`remove` takes a triple out of each), but
    a store without triples yet takes `triples` itself as one of them."""
    if not triples:
        return
    store = target.store
    context_triples = store._Memory__contextTriples
    if context_triples.get(None) or context_triples.get(ctx):
        context_triples.setdefault(None, set()).update(triples)
        context_triples.setdefault(ctx, set()).update(triples)
    else:
        context_triples[None], context_triples[ctx] = triples, triples.copy()
    store._Memory__all_contexts.add(target)
    if store._Memory__defaultContexts is None:
        store._Memory__defaultContexts = {ctx: False, None: False}


def subjects_of(graph: Graph, predicates) -> set:
    """The subjects of any triple with one of `predicates`: read off the
    in-memory stores' predicate index when the graph has one (rdflib's
    `subjects()` costs a few microseconds per triple), else asked of rdflib."""
    store = graph.store
    pos = None
    if graph.__class__ is Graph:
        if type(store) is Memory:
            pos = getattr(store, "_Memory__pos", None)
        elif type(store) is SimpleMemory:
            pos = getattr(store, "_SimpleMemory__pos", None)
    if not isinstance(pos, dict):
        return {s for p in predicates for s in graph.subjects(p, None)}
    return {s for p in predicates for subjects in pos.get(p, {}).values() for s in subjects}

"""Merging the loaded files' graphs into one: index by index, not triple by triple.

`load()` hands on one graph holding the input and all its imports, on rdflib's
context-aware `Memory` store (`LazyMemory`, below). Filling it with `merged += g` costs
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

The merged graph's store is `LazyMemory`, rdflib's `Memory` with two parts
of its bookkeeping built only when first needed: the object index (osp,
rebuilt from spo in one pass) and the default and graph contexts' sets of
all triples (built from spo). Extraction and the checks read spo and pos
only and no compile asks for either, so for the 454,000 triples of a
10,000-step recipe the fill does a third less indexing and builds no sets
(0.52 s -> 0.25 s of CPU; peak memory 800 -> 610 MB). Whoever needs them pays
on first use (0.24 s for osp, 0.17 s for the sets, at that size).
"""
from __future__ import annotations

from rdflib import Graph, Literal
from rdflib.plugins.stores.memory import Memory, SimpleMemory


class LazyMemory(Memory):
    """rdflib's `Memory`, except that `fill_memory` and `merge_graphs` fill
    only its spo and pos indexes and mark the object index (osp) stale and,
    when the store held nothing before, leave the context bookkeeping's
    sets of triples (`__contextTriples`) to be built.

    `Memory` reads or writes osp in `triples` with only the object bound
    and in `remove` (both build it first here) and in `add`, whose entry
    for a new triple goes, while osp is stale, into the dict the build
    clears first. It reads the context sets in `add`, `remove`, `__len__`
    and `triples((None, None, None))`, which build them first. So every
    public method answers as `Memory`'s would; only the key order within
    the rebuilt osp (the order of `triples((None, None, o))`) may differ."""

    def __init__(self, configuration=None, identifier=None):
        super().__init__(configuration, identifier)
        self.osp_stale = False
        # while the sets are stale: the graph's context id (the store holds
        # no other), whose set and the default context's are every triple in spo
        self.contexts_stale: str | None = None

    def osp(self) -> dict:
        """The object index (the store's own dict), built first if stale."""
        osp = self._Memory__osp
        if self.osp_stale:
            osp.clear()
            for s, po in self._Memory__spo.items():
                for p, objects in po.items():
                    for o in objects:
                        sp = osp.get(o)
                        if sp is None:
                            osp[o] = {s: {p: 1}}
                        elif s in sp:
                            sp[s][p] = 1
                        else:
                            sp[s] = {p: 1}
            self.osp_stale = False
        return osp

    def context_triples(self) -> dict:
        """The context id -> triples sets (the store's own dict), built first if stale."""
        sets = self._Memory__contextTriples
        ctx = self.contexts_stale
        if ctx is not None:
            triples = {(s, p, o) for s, po in self._Memory__spo.items() for p, objects in po.items() for o in objects}
            sets[None], sets[ctx] = triples, triples.copy()  # distinct: remove takes a triple out of each
            self.contexts_stale = None
        return sets

    def add(self, triple, context, quoted: bool = False) -> None:
        self.context_triples()
        super().add(triple, context, quoted)

    def remove(self, triple_pattern, context=None) -> None:
        self.osp()
        self.context_triples()
        super().remove(triple_pattern, context)

    def triples(self, triple_pattern, context=None):
        s, p, o = triple_pattern
        if s is None and p is None:
            if o is not None:
                self.osp()
            else:
                self.context_triples()
        return super().triples(triple_pattern, context)

    def __len__(self, context=None) -> int:
        self.context_triples()
        return super().__len__(context)


_MEMORY = (Memory, LazyMemory)  # the stores whose bookkeeping this module knows


def merged_graph() -> Graph:
    """An empty graph for `load()` to merge the files into."""
    return Graph(store=LazyMemory())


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
    if type(target) is not Graph or type(store) not in _MEMORY or type(src) is not SimpleMemory:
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
    pairs = [(spo, sspo), (pos, spos), (osp, sosp)]
    if type(store) is LazyMemory:
        del pairs[2]
        store.osp_stale = True
    for mine, theirs in pairs:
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
    store = target.store
    if type(target) is not Graph or type(store) not in _MEMORY or (not more and len(store)) or \
            getattr(store.dispatcher, "_dispatch_map", None):
        return False
    if more:
        _fill(store, triples)
        _one_context(target, store._Memory__ctx_to_str(target), triples)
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
    _fill(store, triples)
    _one_context(target, ctx, triples)
    return True


def _fill(store: Memory, triples: list) -> None:
    """`triples` into the store's indexes: all three for a `Memory`, spo and
    pos (osp then stale) for a `LazyMemory`."""
    from .owl_to_rdf import _fill_index, fill_indexes

    spo, pos, osp = _indexes(store, "Memory")
    if type(store) is LazyMemory:
        _fill_index(spo, triples, 0, 1, 2)
        _fill_index(pos, triples, 1, 2, 0)
        store.osp_stale = True
    else:
        fill_indexes(spo, pos, osp, triples)


def _one_context(target: Graph, ctx: str, triples) -> None:
    """rdflib's context bookkeeping for `triples` (a list or set) added to
    `target`, a graph whose store holds no other context: each triple is in
    the default context's set (None) and in the graph's (`ctx`), and triples
    in exactly these contexts need no entry of their own (`__tripleContexts`).
    The two sets must be distinct objects (`remove` takes a triple out of
    each). A `LazyMemory` that held nothing before (or whose sets are stale
    already) is left to build them when asked: they are then every triple
    in spo."""
    if not triples:
        return
    store = target.store
    one = {ctx: False, None: False}
    lazy = type(store) is LazyMemory
    if lazy and store._Memory__defaultContexts in (None, one) and (
            store.contexts_stale == ctx or  # stale already, or nothing in them yet:
            store.contexts_stale is None and not any(store._Memory__contextTriples.values())):
        store.contexts_stale = ctx
    else:
        context_triples = store.context_triples() if lazy else store._Memory__contextTriples
        if context_triples.get(None) or context_triples.get(ctx):
            context_triples.setdefault(None, set()).update(triples)
            context_triples.setdefault(ctx, set()).update(triples)
        else:
            triples = set(triples)
            context_triples[None], context_triples[ctx] = triples, triples.copy()
    store._Memory__all_contexts.add(target)
    if store._Memory__defaultContexts is None:
        store._Memory__defaultContexts = one


def subjects_of(graph: Graph, predicates) -> set:
    """The subjects of any triple with one of `predicates`: read off the
    in-memory stores' predicate index when the graph has one (rdflib's
    `subjects()` costs a few microseconds per triple), else asked of rdflib."""
    store = graph.store
    pos = None
    if graph.__class__ is Graph:
        if type(store) in _MEMORY:
            pos = getattr(store, "_Memory__pos", None)
        elif type(store) is SimpleMemory:
            pos = getattr(store, "_SimpleMemory__pos", None)
    if not isinstance(pos, dict):
        return {s for p in predicates for s in graph.subjects(p, None)}
    return {s for p in predicates for subjects in pos.get(p, {}).values() for s in subjects}


def literal_objects(graph: Graph) -> list | None:
    """The distinct literal objects of a graph on one of rdflib's in-memory
    stores, off its object index (one look per distinct object instead of
    per triple) or, while a `LazyMemory`'s is stale, its predicate index
    (as cheap: a compile does not build osp for this); None for another
    store (the caller iterates the triples)."""
    store = graph.store
    if type(store) is LazyMemory and store.osp_stale:
        pos = getattr(store, "_Memory__pos", None)
        if isinstance(pos, dict):
            return list({o: None for objects in pos.values() for o in objects if isinstance(o, Literal)})
        return None
    osp = getattr(store, "_SimpleMemory__osp", None) if type(store) is SimpleMemory else \
        getattr(store, "_Memory__osp", None) if type(store) in _MEMORY else None
    return [o for o in osp if isinstance(o, Literal)] if isinstance(osp, dict) else None

"""One vocabulary: KnowRob's old namespace is rewritten to the new one on load.

KnowRob moved from `http://ias.cs.tum.edu/kb/` to `http://knowrob.org/kb/`
keeping every local name (knowrob.owl, srdl2*.owl, PR2.owl...). Files of both
eras meet in one graph only if they name things alike, so every IRI under the
old base is rewritten to the new base as the file is read: subjects,
predicates, objects, datatypes of literals, ontology and import IRIs, the
prefixes the file binds, and the keys of its source map. Literal values are
text and are left alone (a comment that quotes an old IRI keeps quoting it).
Other namespaces (`http://www.roboearth.org/kb/`) are not touched.
"""
from __future__ import annotations

from rdflib import Graph, Literal, URIRef

from ..namespaces import KB as NEW_BASE

OLD_BASE = "http://ias.cs.tum.edu/kb/"


def normalise_iri(iri: str) -> str:
    return NEW_BASE + iri[len(OLD_BASE):] if iri.startswith(OLD_BASE) else iri


def normalise_node(n):
    """The node in the new vocabulary (the same object when nothing changes)."""
    if type(n) is URIRef:
        return URIRef(NEW_BASE + n[len(OLD_BASE):]) if n.startswith(OLD_BASE) else n
    if isinstance(n, Literal) and n.datatype is not None and n.datatype.startswith(OLD_BASE):
        return Literal(str(n), datatype=URIRef(normalise_iri(str(n.datatype))))
    if isinstance(n, URIRef) and n.startswith(OLD_BASE):
        return URIRef(normalise_iri(str(n)))
    return n


def normalise(graph: Graph) -> Graph:
    """Rewrite old-namespace IRIs in place; returns the graph.

    One pass over the triples; only triples that mention the old base are
    replaced (cheap: a prefix test per term)."""
    old = OLD_BASE
    stale = []
    for t in graph:
        s, p, o = t
        # Blank node ids never start with "http:"; a literal's text is not an IRI.
        if s.startswith(old) or p.startswith(old) or (
                o.startswith(old) and not isinstance(o, Literal)) or (
                type(o) is Literal and o.datatype is not None and o.datatype.startswith(old)):
            stale.append(t)
    if stale:
        for t in stale:
            graph.remove(t)
        graph.addN((normalise_node(s), normalise_node(p), normalise_node(o), graph) for s, p, o in stale)
    rebind = [(prefix, ns) for prefix, ns in graph.namespaces() if str(ns).startswith(old)]
    for prefix, ns in rebind:
        graph.bind(prefix, URIRef(normalise_iri(str(ns))), override=True, replace=True)
    return graph


def normalise_spans(spans: dict) -> dict:
    """The keys of a source map in the new vocabulary (first span wins)."""
    out: dict = {}
    for node, span in spans.items():
        # Manchester spans also key axioms by their (s, p, o) triple.
        key = tuple(normalise_node(x) for x in node) if isinstance(node, tuple) else normalise_node(node)
        out.setdefault(key, span)
    return out

"""One vocabulary: KnowRob's old namespace is rewritten to the new one on load.

KnowRob moved from `http://ias.cs.tum.edu/kb/` to `http://knowrob.org/kb/`
keeping every local name (knowrob.owl, srdl2*.owl, PR2.owl...). Files of both
eras meet in one graph only if they name things alike, so every IRI under the
old base is rewritten to the new base as the file is read.
"""
from __future__ import annotations

from rdflib import Graph, Literal, URIRef

OLD_BASE = "http://ias.cs.tum.edu/kb/"
NEW_BASE = "http://knowrob.org/kb/"

KNOWROB = NEW_BASE + "knowrob.owl#"
SRDL2 = NEW_BASE + "srdl2.owl#"
SRDL2_COMP = NEW_BASE + "srdl2-comp.owl#"
SRDL2_CAP = NEW_BASE + "srdl2-cap.owl#"
ROBOEARTH = "http://www.roboearth.org/kb/roboearth.owl#"


def normalise_iri(iri: str) -> str:
    return NEW_BASE + iri[len(OLD_BASE):] if iri.startswith(OLD_BASE) else iri


def _node(n):
    if isinstance(n, URIRef) and n.startswith(OLD_BASE):
        return URIRef(normalise_iri(str(n)))
    if isinstance(n, Literal) and n.datatype is not None and str(n.datatype).startswith(OLD_BASE):
        return Literal(str(n), datatype=URIRef(normalise_iri(str(n.datatype))))
    return n


def normalise(graph: Graph) -> Graph:
    """Rewrite old-namespace IRIs in place; returns the graph."""
    stale = [t for t in graph if any(_node(x) is not x for x in t)]
    for s, p, o in stale:
        graph.remove((s, p, o))
        graph.add((_node(s), _node(p), _node(o)))
    for prefix, ns in list(graph.namespaces()):
        if str(ns).startswith(OLD_BASE):
            graph.bind(prefix, URIRef(normalise_iri(str(ns))), override=True, replace=True)
    return graph

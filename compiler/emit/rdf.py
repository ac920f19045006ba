"""`--emit turtle|rdfxml`: the loaded file itself (not its imports), deterministically."""
from __future__ import annotations

from rdflib import Graph
from rdflib.compare import to_canonical_graph


def canonical(graph: Graph) -> Graph:
    """Blank nodes renamed by content, so the same input prints the same bytes."""
    out = to_canonical_graph(graph)
    for prefix, ns in sorted(graph.namespaces()):
        out.bind(prefix, ns, override=True, replace=True)
    return out


def emit_turtle(session) -> str:
    return canonical(session.ontology.own).serialize(format="turtle")


def emit_rdfxml(session) -> str:
    return canonical(session.ontology.own).serialize(format="pretty-xml")

"""Front end: any input file (Manchester, RDF/XML, Turtle, N-Triples) and its
imports become one rdflib graph in one vocabulary, with source spans.

`load(path, search_path, reporter)` is the only entry point later stages use.
"""
from __future__ import annotations

import logging
from dataclasses import dataclass, field

from rdflib import Graph
from rdflib.term import Node

from ..diagnostics import Reporter, Span

# rdflib logs a traceback for every ill-typed literal it meets; the front end
# reports those itself (W0004, with a location), so its log stays quiet.
logging.getLogger("rdflib.term").addHandler(logging.NullHandler())
logging.getLogger("rdflib.term").propagate = False


@dataclass
class Ontology:
    """What the front end hands on.

    `graph` holds the file and everything it imports (transitively), merged;
    `own` the file alone (what `--emit turtle|manchester|rdfxml` print).
    `spans` maps IRIs and blank nodes to where they are defined, for
    diagnostics; a node without a span is reported at its file.
    """

    path: str
    iri: str | None
    graph: Graph
    own: Graph
    spans: dict[Node, Span] = field(default_factory=dict)
    files: list[str] = field(default_factory=list)  # the input, then every import read, in load order

    def span_of(self, node: Node) -> Span | None:
        """Where `node` is first written: an entity's or ordering individual's
        element, a restriction's own `<owl:Restriction>` (RDF/XML), a frame
        (Manchester), a statement subject or `[ ]` (Turtle); None if unknown."""
        return self.spans.get(node)

    def locate(self, node: Node) -> Span:
        """`span_of(node)`, or the input file itself (`PATH:`) when unknown."""
        from .rdf import file_span

        return self.spans.get(node) or file_span(self.path)


def load(path: str, search_path: list[str] | tuple[str, ...] = (), reporter: Reporter | None = None) -> Ontology:
    """Read `path` and its imports. Reports problems to `reporter`; raises
    `Abort` when the file itself cannot be read."""
    from .imports import load_closure

    return load_closure(path, list(search_path), reporter if reporter is not None else Reporter())

"""Front end: any input file (Manchester, RDF/XML, Turtle, N-Triples) and its
imports become one rdflib graph in one vocabulary, with source spans.

`load(path, search_path, reporter)` is the only entry point later stages use.
"""
from __future__ import annotations

import logging
from typing import Callable

from rdflib import Graph
from rdflib.term import Node

from ..diagnostics import Reporter, Span

# rdflib logs a traceback for every ill-typed literal it meets; the front end
# reports those itself (W0004, with a location), so its log stays quiet.
logging.getLogger("rdflib.term").addHandler(logging.NullHandler())
logging.getLogger("rdflib.term").propagate = False


class Ontology:
    """What the front end hands on.

    `graph` holds the file and everything it imports (transitively), merged;
    `own` the file alone (what `--emit turtle|manchester|rdfxml` print).
    `spans` maps IRIs and blank nodes to where they are defined, for
    diagnostics; a node without a span is reported at its file.

    For a Manchester input, the front end indexes the file's triples only
    once, straight into `graph`; `own` is then built from the kept triple
    list the first time it is asked for (only the emitters of the file
    itself need it), and `defined_here()` answers from a set taken before
    the imports were merged in.
    """

    def __init__(self, path: str, iri: str | None, graph: Graph, own: Graph | None = None,
                 spans: dict[Node, Span] | None = None, files: list[str] | None = None, *,
                 own_factory: Callable[[], Graph] | None = None, defined: set[Node] | None = None):
        if own is None and own_factory is None:
            raise TypeError("Ontology needs `own` or `own_factory`")
        self.path = path
        self.iri = iri
        self.graph = graph
        self.spans: dict[Node, Span] = spans if spans is not None else {}
        self.files: list[str] = files if files is not None else []  # the input, then every import read, in load order
        self._own = own
        self._own_factory = own_factory
        self._defined = defined

    def __repr__(self) -> str:
        return f"Ontology(path={self.path!r}, iri={self.iri!r}, files={self.files!r})"

    @property
    def own(self) -> Graph:
        """The input file's own graph (built on first use when deferred)."""
        if self._own is None:
            self._own, self._own_factory = self._own_factory(), None
        return self._own

    @own.setter
    def own(self, graph: Graph) -> None:
        self._own, self._own_factory = graph, None

    def defined_here(self) -> set[Node]:
        """The subjects of `rdfs:subClassOf` and `owl:equivalentClass` triples
        of the file itself (the classes it gives axioms: its own recipes)."""
        if self._defined is None:
            from rdflib import OWL, RDFS

            from .store import subjects_of

            self._defined = subjects_of(self.own, (RDFS.subClassOf, OWL.equivalentClass))
        return self._defined

    def span_of(self, node: Node) -> Span | None:
        """Where `node` is first written: an entity's or ordering individual's
        element, a restriction's own `<owl:Restriction>` (RDF/XML), a frame
        (Manchester), a statement subject or `[ ]` (Turtle); None if unknown."""
        return self.spans.get(node)

    def locate(self, node: Node) -> Span:
        """`span_of(node)`, or the input file itself (`PATH:`) when unknown."""
        from .rdf import file_span

        return self.spans.get(node) or file_span(self.path)


def load(path: str, search_path: list[str] | tuple[str, ...] = (), reporter: Reporter | None = None, *,
         also: list[str] | tuple[str, ...] = (), data: bytes | None = None) -> Ontology:
    """Read `path` and its imports, and the files `also` (merged in as
    imports are). `data` is the content of `path` when it is no file on disk
    (standard input; `path` is then its name in diagnostics). Reports
    problems to `reporter`; raises `Abort` when the file itself cannot be read."""
    from .imports import load_closure

    return load_closure(path, list(search_path), reporter if reporter is not None else Reporter(),
                        also=list(also), data=data)

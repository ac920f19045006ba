"""What the front end hands on: the Ontology (a file, its imports' merged graph,
its spans). Its own module so that the loader (imports.py), which builds
one, and the package's `load`, which calls the loader, import it one way."""
from __future__ import annotations

from rdflib import OWL, RDFS, Graph
from rdflib.term import Node

from ..diagnostics import Span
from .rdf import file_span


class Ontology:
    """What the front end hands on.

    `graph` holds the file and everything it imports (transitively), merged;
    `own` the file alone (what `--emit turtle|manchester|rdfxml` print).
    `spans` maps IRIs and blank nodes to where they are defined, for
    diagnostics; a node without a span is reported at its file.
    """

    def __init__(self, path: str, iri: str | None, graph: Graph, own: Graph,
                 spans: dict[Node, Span] | None = None, files: list[str] | None = None):
        self.path = path
        self.iri = iri
        self.graph = graph
        self.own = own
        self.spans: dict[Node, Span] = spans if spans is not None else {}
        self.files: list[str] = files if files is not None else []  # the input, then every import read, in load order

    def __repr__(self) -> str:
        return f"Ontology(path={self.path!r}, iri={self.iri!r}, files={self.files!r})"

    def defined_here(self) -> set[Node]:
        """The subjects of `rdfs:subClassOf` and `owl:equivalentClass` triples
        of the file itself (the classes it gives axioms: its own recipes)."""
        return subjects_of(self.own, (RDFS.subClassOf, OWL.equivalentClass))

    def span_of(self, node: Node) -> Span | None:
        """Where `node` is first written: an entity's or ordering individual's
        element, a restriction's own `<owl:Restriction>` (RDF/XML), a frame
        (Manchester), a statement subject or `[ ]` (Turtle); None if unknown."""
        return self.spans.get(node)

    def locate(self, node: Node) -> Span:
        """`span_of(node)`, or the input file itself (`PATH:`) when unknown."""
        return self.spans.get(node) or file_span(self.path)


def subjects_of(graph: Graph, predicates) -> set[Node]:
    """The subjects of any triple of `graph` with one of `predicates`."""
    return {s for p in predicates for s in graph.subjects(p, None)}

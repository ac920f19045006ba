"""Source maps for RDF inputs: where in the file each node was written.

rdflib's parsers forget positions, so the front end runs them with a thin
subclass that notes the reader's position whenever a subject is created.
rdflib has no public API for positions: these subclasses of its parsers'
internals are the project's one use of a library's private interface, and
they stay in this file.

* RDF/XML: every node element (`rdf:about`, `rdf:ID`, `rdf:nodeID` or an
  anonymous `<owl:Restriction>`...), every `rdf:parseType="Resource"` or
  `rdf:nodeID` property element and every `parseType="Collection"` list cell
  gets the line:col of its start tag (expat's locator; entities declared in
  the DOCTYPE do not shift positions, they expand inside attribute values).
  Blank nodes are mapped by identity as rdflib creates them, so restrictions
  inside a recipe's `rdfs:subClassOf` are located exactly, not at their class.
* Turtle / N-Triples: the subject of each statement and each `[ ... ]`.

Both count how deeply anonymous nodes nest (node elements; `[ ]` and `( )`)
and stop at `Limits.max_depth` with the place (compiler/limits.py).

RDF/XML triples are normalised to the new KnowRob vocabulary as they are
added (the span keys are normalised by the caller). The first place a node is written wins (a class described in several
elements is located at its first description).
"""
from __future__ import annotations

import bisect
import io

from rdflib import Graph
from rdflib.parser import InputSource
from rdflib.plugins.parsers import notation3, rdfxml
from rdflib.term import BNode, Node

from ..diagnostics import Span
from ..limits import TooDeep
from .vocab import normalise_iri, normalise_node


class _NormalisingStore:
    """What rdflib's RDF/XML handler writes to: the graph, with old KnowRob
    IRIs rewritten as triples arrive (vocab.py), cheaper than a second pass."""

    def __init__(self, graph: Graph):
        self.graph = graph

    def add(self, triple) -> None:
        s, p, o = triple
        self.graph.add((normalise_node(s), normalise_node(p), normalise_node(o)))

    def bind(self, prefix, namespace, override=True, replace=False) -> None:
        self.graph.bind(prefix, normalise_iri(str(namespace)) if namespace else namespace, override=override,
                        replace=replace)


class _SpanningRDFXMLHandler(rdfxml.RDFXMLHandler):
    """rdflib's RDF/XML handler, noting where each subject node starts."""

    def __init__(self, store: Graph, path: str, max_depth: int):
        super().__init__(store)
        self.source_path = path
        self.spans: dict[Node, Span] = {}
        self.max_depth, self.depth = max_depth, 0  # node elements open (Limits.max_depth)

    def _here(self) -> Span:
        # expat counts columns from 0; diagnostics count from 1.
        return Span(self.source_path, self.locator.getLineNumber(), self.locator.getColumnNumber() + 1)

    def _note(self, node, span: Span) -> None:
        if node is not None and node not in self.spans:
            self.spans[node] = span

    def node_element_start(self, name, qname, attrs) -> None:
        span = self._here()
        self.depth += 1
        if self.depth > self.max_depth:
            raise TooDeep(span.line, span.col)
        super().node_element_start(name, qname, attrs)
        self._note(self.current.subject, span)

    def node_element_end(self, name, qname) -> None:
        self.depth -= 1
        super().node_element_end(name, qname)

    def property_element_start(self, name, qname, attrs) -> None:
        span = self._here()
        super().property_element_start(name, qname, attrs)
        # parseType="Resource" and rdf:nodeID on a property create the object here.
        # Only blank nodes: an `rdf:resource` names a node, it does not define it.
        for node in (self.current.subject, self.current.object):
            if isinstance(node, BNode):
                self._note(node, span)

    def list_node_element_end(self, name, qname) -> None:
        self.depth -= 1  # a Collection's member: its node element ends here, not in node_element_end
        member = self.current.subject
        super().list_node_element_end(name, qname)
        if member in self.spans:
            self._note(self.parent.list, self.spans[member])


def parse_xml(path: str, data: bytes, public_id: str, graph: Graph, max_depth: int) -> dict[Node, Span]:
    """Parse RDF/XML `data` into `graph`; returns the spans of its subjects.

    Raises whatever rdflib/expat raise on bad input (rdf.py turns that into
    a diagnostic)."""
    # Bytes, not text: expat honours the file's own encoding declaration.
    source = InputSource(public_id)
    source.setPublicId(public_id)
    source.setByteStream(io.BytesIO(data))
    parser = rdfxml.create_parser(source, graph)
    handler = _SpanningRDFXMLHandler(_NormalisingStore(graph), path, max_depth)
    handler.setDocumentLocator(source)  # replaced by expat's locator at parse start
    parser.setContentHandler(handler)
    parser.parse(source)
    return handler.spans


class _SpanningSinkParser(notation3.SinkParser):
    """rdflib's Turtle parser, noting where subjects and `[ ]` nodes start,
    and binding each `@prefix` in the graph as it is read (`bind` is the
    parser's public hook for prefixes)."""

    def bind(self, qn: str, uri: bytes) -> None:
        super().bind(qn, uri)
        self.graph.bind(qn, uri.decode("utf-8"))

    def __init__(self, *args, path: str, graph: Graph, max_depth: int, **kw):
        self.graph = graph  # before the parser's constructor, which may bind prefixes
        self.max_depth, self.depth = max_depth, 0  # `[ ]` and `( )` open (Limits.max_depth)
        super().__init__(*args, **kw)
        self.source_path = path
        self.spans: dict[Node, Span] = {}
        self._text = ""
        self._line_starts: list[int] = [0]

    def feed(self, octets) -> None:
        text = octets.decode("utf-8") if isinstance(octets, bytes) else octets
        self._text = text
        self._line_starts = [0] + [i + 1 for i, ch in enumerate(text) if ch == "\n"]
        super().feed(text)

    def _span(self, i: int) -> Span:
        j = self.skipSpace(self._text, i)
        i = j if j >= 0 else i
        line = bisect.bisect_right(self._line_starts, i)
        return Span(self.source_path, line, i - self._line_starts[line - 1] + 1)

    def statement(self, argstr: str, i: int) -> int:
        r: list = []
        j = self.object(argstr, i, r)
        if j < 0:
            return j
        if r and r[0] not in self.spans:
            self.spans[r[0]] = self._span(i)
        k = self.property_list(argstr, j, r[0])
        if k < 0:
            self.BadSyntax(argstr, j, "expected propertylist")
        return k

    def node(self, argstr: str, i: int, res, subjectAlready=None) -> int:
        start = self.skipSpace(argstr, i)
        opens = start >= 0 and argstr[start:start + 1] in ("[", "(")
        if opens:
            self.depth += 1
            if self.depth > self.max_depth:
                span = self._span(start)
                raise TooDeep(span.line, span.col)
        try:
            j = super().node(argstr, i, res, subjectAlready)
        finally:
            self.depth -= opens
        if j >= 0 and res and res[-1] not in self.spans and opens and argstr[start] == "[":
            self.spans[res[-1]] = self._span(start)
        return j


def parse_turtle(path: str, text: str, public_id: str, graph: Graph, max_depth: int) -> dict[Node, Span]:
    """Parse Turtle (or N-Triples, a subset) into `graph`; returns spans."""
    sink = notation3.RDFSink(graph)
    parser = _SpanningSinkParser(sink, baseURI=public_id, turtle=True, path=path, graph=graph, max_depth=max_depth)
    parser.loadBuf(text)
    return parser.spans

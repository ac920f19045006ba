"""Manchester syntax, the transformer: lark callbacks -> frames.

The parser (manchester.py) runs with a `Builder` of its own `Document` as
lark's inline transformer, so no lark tree is built: each rule's callback
returns a node (the named records below) as the LALR parser reduces, and
each frame is appended to the `Document` in source order (also when a later
frame has a syntax error). Expression nodes carry a `tag` and the character
offsets of their source text, `start` and `end` (`Document.node_span` turns
them into a `Span`); owl_to_rdf.py turns the frames into triples. Keywords
stay lark tokens, which carry the same offsets (`start_pos`, `end_pos`).
The records are named tuples: the transformer makes one per rule reduced.
"""
from __future__ import annotations

import bisect
import hashlib
import re
from typing import NamedTuple

from lark import Token, Transformer
from rdflib import BNode, Literal, URIRef
from rdflib.namespace import XSD

from ..diagnostics import Reporter, Span

# The spec's default prefixes (section 2.1 of the Manchester syntax).
DEFAULT_PREFIXES = {
    "rdf": "http://www.w3.org/1999/02/22-rdf-syntax-ns#",
    "rdfs": "http://www.w3.org/2000/01/rdf-schema#",
    "xsd": "http://www.w3.org/2001/XMLSchema#",
    "owl": "http://www.w3.org/2002/07/owl#",
}

FACETS = {
    "length": XSD.length, "minLength": XSD.minLength, "maxLength": XSD.maxLength,
    "pattern": XSD.pattern, "langRange": URIRef(DEFAULT_PREFIXES["rdf"] + "langRange"),
    "totalDigits": XSD.totalDigits, "fractionDigits": XSD.fractionDigits,
    "<=": XSD.maxInclusive, "<": XSD.maxExclusive, ">=": XSD.minInclusive, ">": XSD.minExclusive,
}

FRAME_KEYWORDS = ("Class", "ObjectProperty", "DataProperty", "AnnotationProperty", "Individual", "Datatype",
                  "EquivalentClasses", "DisjointClasses", "EquivalentProperties", "DisjointProperties",
                  "SameIndividual", "DifferentIndividuals")


# Expression nodes. Each has `tag` (what it is), and `start` and `end`, the
# offsets of its text.

class Term(NamedTuple):
    """A named entity (tag 'N', an IRI), an anonymous individual ('B') or a
    literal ('L'): `term` is its rdflib term."""

    tag: str
    start: int
    end: int
    term: URIRef | BNode | Literal


class Operands(NamedTuple):
    """`a or b ...` ('or'), `a and b ...` ('and'), `{a, b ...}` ('oneof')."""

    tag: str
    start: int
    end: int
    items: list


class Complement(NamedTuple):
    """`not x` (tag 'not')."""

    tag: str
    start: int
    end: int
    operand: Term | Operands | Complement | Restriction | DatatypeRestriction


class Inverse(NamedTuple):
    """`inverse p` (tag 'inv'): `property` is the named property's `Term`."""

    tag: str
    start: int
    end: int
    property: Term


class Restriction(NamedTuple):
    """`property some|only|value filler`, `property Self`, `property
    min|max|exactly count [filler]`: `tag` the keyword ('self' for Self),
    `filler` the class or data range, the value for `value`, None for Self
    and an unqualified cardinality; `count` the number's token."""

    tag: str
    start: int
    end: int
    property: tuple
    filler: tuple | None = None
    count: Token | None = None


class DatatypeRestriction(NamedTuple):
    """`datatype[facet value, ...]` (tag 'facets')."""

    tag: str
    start: int
    end: int
    datatype: Term
    facets: list


class Frame(NamedTuple):
    """A frame: `kind` ('Class', 'ObjectProperty', ..., 'DisjointClasses'),
    its keyword token, the annotations before its subject (an annotated
    declaration), its subject node (None for the n-ary frames such as
    `DisjointClasses:`), and its `Section`s (the n-ary frames: their items)."""

    kind: str
    keyword: Token
    annotations: list
    subject: tuple | None
    sections: list


class Section(NamedTuple):
    """A section of a frame: its keyword token, its kind ('SubClassOf', 'Facts',
    ...), the annotations of the whole section (`DisjointUnionOf:`, `HasKey:`,
    `SubPropertyChain:`), and its items (`Item`s for the annotated lists)."""

    keyword: Token
    kind: str
    annotations: list
    items: list


class Item(NamedTuple):
    """A list item with its own annotations."""

    annotations: list
    value: object


class Annotation(NamedTuple):
    """`property value`, with its own annotations (annotations on annotations)."""

    property: tuple
    value: tuple
    annotations: list


class Fact(NamedTuple):
    """An individual's fact: `[not] property value`, with its annotations."""

    negative: bool
    property: tuple
    value: tuple
    annotations: list


class Facet(NamedTuple):
    """A facet of a datatype restriction (`>= 0`): the facet's IRI and the literal node."""

    iri: URIRef
    literal: tuple


class Document:
    """What parsing one file produces: frames in source order plus the
    header, and the bookkeeping the RDF mapping needs (first mentions)."""

    def __init__(self, path: str, text: str, reporter: Reporter):
        self.path = path
        self.text = text
        self.reporter = reporter
        self.prefixes = dict(DEFAULT_PREFIXES)
        self.ontology: list = []          # [iri_node | None, version_node | None, header token]
        self.imports: list = []
        self.ontology_annotations: list = []
        self.frames: list[Frame] = []
        self.first_mention: dict[URIRef, tuple[int, int]] = {}  # node -> (start, end) of its first mention
        self.bad_prefixes: set[str] = set()
        self.iri_cache: dict[str, URIRef] = {}
        digest = hashlib.sha1(text.encode("utf-8", "surrogatepass")).hexdigest()[:8]
        self.bnode_prefix = f"mn{digest}"   # deterministic, distinct per file content
        self.anonymous: dict[str, BNode] = {}
        # offsets where lines start; lines end at "\n" only, as in lark
        self.line_starts = [0] + [m.end() for m in re.finditer("\n", text)]

    def span(self, first, last=None) -> Span:
        """The span from `first` to `last` (each a token or, as in nodes, an
        offset: a node's first offset, or its last's end)."""
        lo = first if isinstance(first, int) else first.start_pos
        if last is None:
            last = first
        hi = last if isinstance(last, int) else last.end_pos
        return self.offsets_span(lo, hi)

    def node_span(self, node) -> Span:
        return self.offsets_span(node.start, node.end)

    def offsets_span(self, lo: int, hi: int) -> Span:
        """The `Span` of text[lo:hi]: columns count characters from 1, the
        end column is the one just past the text (lark's convention)."""
        starts = self.line_starts
        line = bisect.bisect_right(starts, lo)
        end_line = bisect.bisect_right(starts, hi, line - 1)
        return Span(self.path, line, lo - starts[line - 1] + 1, end_line, hi - starts[end_line - 1] + 1)

    def error(self, code: str, message: str, first, last=None, **kw) -> None:
        self.reporter.error(code, message, self.span(first, last), **kw)

    def warning(self, code: str, message: str, first, last=None, **kw) -> None:
        self.reporter.warning(code, message, self.span(first, last), **kw)


class KeywordAsName(Exception):
    """A keyword lexed as a name where the parser wanted a name."""

    def __init__(self, token):
        self.token = token
        self.expected: set[str] = set()  # what the parser wanted in its place (the driver fills it in)


KEYWORD_NAMES = {k + ":" for k in FRAME_KEYWORDS} | {
    k + ":" for k in ("Prefix", "Ontology", "Import", "Annotations", "SubClassOf", "EquivalentTo", "DisjointWith",
                      "DisjointUnionOf", "HasKey", "Domain", "Range", "Characteristics", "SubPropertyOf",
                      "InverseOf", "SubPropertyChain", "Types", "Facts", "SameAs", "DifferentFrom", "Rule")}


class Builder(Transformer):
    """Inline LALR callbacks: one per rule, each returning a node (the named
    records above), a list of them, or a token.

    One builder per parse: it writes into its `doc`.
    """

    def __init__(self, doc: Document):
        super().__init__()
        self.doc = doc

    # -- terminals
    def NAME(self, tok):
        doc = self.doc
        text, start, end = tok.value, tok.start_pos, tok.end_pos
        uri = doc.iri_cache.get(text)
        if uri is None:
            if text in KEYWORD_NAMES:  # never cached, so asked of every one
                raise KeywordAsName(tok)  # e.g. `Class:` right after `A or`
            i = text.find(":")
            prefix, local = (text[:i], text[i + 1:]) if i >= 0 else ("", text)
            ns = doc.prefixes.get(prefix)
            if ns is None:
                if prefix not in doc.bad_prefixes:
                    doc.bad_prefixes.add(prefix)
                    if prefix:
                        doc.error("E0103", f"undefined prefix '{prefix}:' in '{text}'", start, end,
                                  notes=(f"declare it with `Prefix: {prefix}: <...>` before the ontology",))
                    else:
                        doc.error("E0103", f"undefined empty prefix ':' for the simple name '{text}'", start, end,
                                  notes=("a bare name abbreviates ':name'; declare `Prefix: : <...>`",))
                ns = f"urn:undefined-prefix:{prefix}:"
            uri = URIRef(ns + local)
            doc.iri_cache[text] = uri
        doc.first_mention.setdefault(uri, (start, end))
        return Term("N", start, end, uri)

    def FULL_IRI(self, tok):
        uri = URIRef(tok.value[1:-1])
        self.doc.first_mention.setdefault(uri, (tok.start_pos, tok.end_pos))
        return Term("N", tok.start_pos, tok.end_pos, uri)

    def BLANK(self, tok):
        doc = self.doc
        label = tok.value[2:]
        node = doc.anonymous.get(label)
        if node is None:
            node = doc.anonymous[label] = BNode(f"{doc.bnode_prefix}a{label.replace('.', '_')}")
            doc.first_mention[node] = (tok.start_pos, tok.end_pos)
        return Term("B", tok.start_pos, tok.end_pos, node)

    # -- literals
    def plain_literal(self, c):
        return Term("L", c[0].start_pos, c[0].end_pos, Literal(_unescape(c[0])))

    def lang_literal(self, c):
        return Term("L", c[0].start_pos, c[1].end_pos, Literal(_unescape(c[0]), lang=c[1][1:]))

    def typed_literal(self, c):
        datatype = c[1]
        return Term("L", c[0].start_pos, datatype.end,
                    self._typed(_unescape(c[0]), datatype.term, c[0], datatype.end))

    def integer_literal(self, c):
        return Term("L", c[0].start_pos, c[0].end_pos, Literal(str(c[0]), datatype=XSD_INTEGER))

    def decimal_literal(self, c):
        return Term("L", c[0].start_pos, c[0].end_pos, Literal(str(c[0]), datatype=XSD_DECIMAL))

    def float_literal(self, c):
        return Term("L", c[0].start_pos, c[0].end_pos, Literal(str(c[0])[:-1], datatype=XSD_FLOAT))

    def _typed(self, lexical: str, datatype: URIRef, first, last) -> Literal:
        literal = Literal(lexical, datatype=datatype)
        if literal.ill_typed:
            self.doc.warning("W0105", f"ill-typed literal: {lexical!r} is not a valid <{datatype}>", first, last)
        return literal

    # -- expressions
    def union(self, c):
        return Operands("or", c[0].start, c[-1].end, c)

    def intersection(self, c):
        return Operands("and", c[0].start, c[-1].end, c)

    def complement(self, c):
        return Complement("not", c[0].start_pos, c[1].end, c[1])

    def some(self, c):
        return Restriction("some", c[0].start, c[2].end, c[0], c[2])

    def only(self, c):
        return Restriction("only", c[0].start, c[2].end, c[0], c[2])

    def has_value(self, c):
        return Restriction("value", c[0].start, c[2].end, c[0], c[2])

    def has_self(self, c):
        return Restriction("self", c[0].start, c[1].end_pos, c[0])

    def cardinality(self, c):
        filler = c[3] if len(c) > 3 else None
        return Restriction(str(c[1]), c[0].start, filler.end if filler else c[2].end_pos, c[0], filler, c[2])

    def datatype_restriction(self, c):
        return DatatypeRestriction("facets", c[0].start, c[-1].end_pos, c[0], c[1:-1])

    def facet(self, c):
        return Facet(FACETS[str(c[0])], c[1])

    def one_of(self, c):
        return Operands("oneof", c[0].start_pos, c[-1].end_pos, c[1:-1])

    def inverse(self, c):
        return Inverse("inv", c[0].start_pos, c[1].end, c[1])

    # -- annotations and lists
    def annotations(self, c):
        return c[1]

    def annotation_list(self, c):
        return c

    def annotation(self, c):
        if len(c) == 3:
            return Annotation(c[1], c[2], c[0])
        return Annotation(c[0], c[1], [])

    def annotated_description(self, c):
        return Item(c[0], c[1]) if len(c) == 2 else Item([], c[0])

    annotated_property = annotated_individual = annotated_description

    def description_list(self, c):
        return c

    description_list2 = property_list = property_list2 = individual_list = individual_list2 = description_list

    def characteristic(self, c):
        return Item(c[0], c[1]) if len(c) == 2 else Item([], c[0])

    def fact(self, c):
        anns, i = ([], 0) if not isinstance(c[0], list) else (c[0], 1)
        negative = isinstance(c[i], Token)  # the NOT keyword
        if negative:
            i += 1
        return Fact(negative, c[i], c[i + 1], anns)

    # -- sections
    def annotation_section(self, c):
        return Section(c[0], "Annotations", [], c[1])

    def description_section(self, c):
        return Section(c[0], c[0][:-1], [], c[1])

    property_section = individuals_section = description_section

    def disjoint_union_section(self, c):
        return Section(c[0], "DisjointUnionOf", c[1] if len(c) == 3 else [], c[-1])

    def haskey_section(self, c):
        anns = c[1] if isinstance(c[1], list) else []
        return Section(c[0], "HasKey", anns, [x for x in c[1:] if not isinstance(x, list)])

    def characteristics_section(self, c):
        return Section(c[0], "Characteristics", [], c[1:])

    def chain_section(self, c):
        anns = c[1] if isinstance(c[1], list) else []
        return Section(c[0], "SubPropertyChain", anns, [x for x in c[1:] if not isinstance(x, list)])

    def facts_section(self, c):
        return Section(c[0], "Facts", [], c[1:])

    # -- frames
    def _frame(self, kind, c):
        anns = c[1] if isinstance(c[1], list) else []
        i = 2 if isinstance(c[1], list) else 1
        self.doc.frames.append(Frame(kind, c[0], anns, c[i], c[i + 1:]))

    def class_frame(self, c):
        self._frame("Class", c)

    def property_frame(self, c):
        self._frame(str(c[0])[:-1], c)

    def individual_frame(self, c):
        self._frame("Individual", c)

    def datatype_frame(self, c):
        self._frame("Datatype", c)

    def misc_frame(self, c):
        anns = c[1] if len(c) == 3 else []
        self.doc.frames.append(Frame(str(c[0])[:-1], c[0], anns, None, c[-1]))

    # -- header
    def prefix_decl(self, c):
        namespace = c[2]
        self.doc.prefixes[str(c[1])[:-1]] = str(namespace.term)
        mention = self.doc.first_mention.get(namespace.term)
        if mention is not None and mention[0] == namespace.start:
            del self.doc.first_mention[namespace.term]  # a namespace, not an entity
        self.doc.iri_cache.clear()  # a redeclared prefix changes what names mean

    def ontology_header(self, c):
        iris = [x for x in c[1:] if isinstance(x, Term) and x.tag == "N"]
        self.doc.ontology = [iris[0] if iris else None, iris[1] if len(iris) > 1 else None, c[0]]

    def import_decl(self, c):
        self.doc.imports.append(c[1])

    def ontology_annotations(self, c):
        self.doc.ontology_annotations.extend(c[0])

    def document(self, c):
        return None

    frames = document



def _unescape(tok: str) -> str:
    body = tok[1:-1]
    if "\\" not in body:
        return body
    # Only \" and \\ are escapes (spec 2.1); any other backslash stays.
    return re.sub(r'\\(["\\])', r"\1", body)


# rdflib resolves `XSD.x` through a slow __getattr__ on every use: resolve once.
XSD_INTEGER, XSD_DECIMAL, XSD_FLOAT = XSD.integer, XSD.decimal, XSD.float

"""`--emit manchester`: any RDF graph as OWL 2 Manchester syntax, round-trippable.

The writer reads the graph the way the W3C OWL 2 RDF mapping writes it and
renders a construct only when the mapping of the rendered text gives back
exactly the triples it stands for: a blank-node class expression is written
inline only when it is used once and carries exactly its structural triples;
a list only when its cells carry nothing but rdf:first/rdf:rest; an
`owl:Axiom` reification becomes `Annotations:` on the item it annotates.
Parsing the output (compiler/frontend/manchester.py) therefore yields an
isomorphic graph (`rdflib.compare.isomorphic`), with two documented
exceptions, both reported:

* W0201 - Manchester has no frame without a declaration, so an entity that
  has triples but no `rdf:type owl:Class` (or owl:NamedIndividual...) gets
  one, inferred from its triples (OWL 1 files never declare individuals).
  `Rendering.added` lists exactly those declaration triples.
* W0202 - a triple with no OWL meaning (`owl:subClassOf`, a typo in
  serve_drink.owl; `rdf:type rdf:List` on list cells; a class with a
  non-annotation property...) has no Manchester form. It is kept, exactly,
  as an annotation assertion in its subject's frame (`Annotations: p o`,
  blank nodes as `_:bN` anonymous individuals), which the mapping turns
  back into the very same triple. The OWL reading changes (an annotation is
  not an axiom); the triples do not, and the warning says so.

Output is deterministic: blank nodes are labelled canonically (by content)
before anything is sorted, then renumbered `_:b1, _:b2...` in order of
appearance; frames are grouped by kind and sorted by IRI, items by text.
"""
from __future__ import annotations

import re
from collections import Counter, defaultdict
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from rdflib import OWL, RDF, RDFS, XSD, BNode, Graph, Literal, URIRef

from ..diagnostics import Reporter
from ..frontend.imports import declarations
from ..frontend.rdf import file_span
from .rdf import canonical_triples, check_nesting

if TYPE_CHECKING:
    from ..frontend import Ontology

RESERVED = (str(RDF), str(RDFS), str(OWL), str(XSD))
OWL_SUBCLASSOF = URIRef(str(OWL) + "subClassOf")  # a typo real files contain
ANNOTATION_BUILTINS = {RDFS.label, RDFS.comment, RDFS.seeAlso, RDFS.isDefinedBy, OWL.versionInfo,
                       OWL.deprecated, OWL.priorVersion, OWL.backwardCompatibleWith, OWL.incompatibleWith}
DECLARATIONS = {OWL.ObjectProperty: "ObjectProperty", OWL.DatatypeProperty: "DataProperty",
                OWL.AnnotationProperty: "AnnotationProperty", RDFS.Datatype: "Datatype",
                OWL.Class: "Class", OWL.NamedIndividual: "Individual"}
KIND_TYPE = {v: k for k, v in DECLARATIONS.items()}
FRAME_ORDER = ("ObjectProperty", "DataProperty", "AnnotationProperty", "Datatype", "Class", "Individual")
CHARACTERISTICS = {OWL.FunctionalProperty: "Functional", OWL.InverseFunctionalProperty: "InverseFunctional",
                   OWL.ReflexiveProperty: "Reflexive", OWL.IrreflexiveProperty: "Irreflexive",
                   OWL.SymmetricProperty: "Symmetric", OWL.AsymmetricProperty: "Asymmetric",
                   OWL.TransitiveProperty: "Transitive"}
FACETS = {XSD.minInclusive: ">=", XSD.minExclusive: ">", XSD.maxInclusive: "<=", XSD.maxExclusive: "<",
          XSD.length: "length", XSD.minLength: "minLength", XSD.maxLength: "maxLength",
          XSD.pattern: "pattern", URIRef(str(RDF) + "langRange"): "langRange",
          XSD.totalDigits: "totalDigits", XSD.fractionDigits: "fractionDigits"}
@dataclass(frozen=True)
class Written:
    """A class expression, data range or property expression as written:
    its text, the triples it stands for (written once it is), and its shape
    ('atom', 'restriction', 'and' or 'or'), which says whether it needs
    parentheses inside another expression."""

    text: str
    triples: frozenset
    shape: str = "atom"

    def inner(self) -> str:
        """The text as a part of a larger expression."""
        return self.text if self.shape == "atom" else f"({self.text})"


@dataclass(frozen=True)
class Cells:
    """A well-formed RDF list: its items and the rdf:first/rdf:rest triples of its cells."""

    items: list
    triples: frozenset


DATATYPE_IRIS = {RDFS.Literal, RDF.PlainLiteral, RDF.XMLLiteral, RDF.langString, OWL.real, OWL.rational}
# (section, predicate) pairs of each frame kind: a triple (s, P, o) is the item o of the section.
SECTIONS = {
    "Class": (("SubClassOf", RDFS.subClassOf), ("EquivalentTo", OWL.equivalentClass),
              ("DisjointWith", OWL.disjointWith)),
    "ObjectProperty": (("Domain", RDFS.domain), ("Range", RDFS.range), ("SubPropertyOf", RDFS.subPropertyOf),
                       ("EquivalentTo", OWL.equivalentProperty), ("DisjointWith", OWL.propertyDisjointWith),
                       ("InverseOf", OWL.inverseOf)),
    "DataProperty": (("Domain", RDFS.domain), ("Range", RDFS.range), ("SubPropertyOf", RDFS.subPropertyOf),
                     ("EquivalentTo", OWL.equivalentProperty), ("DisjointWith", OWL.propertyDisjointWith)),
    "AnnotationProperty": (("Domain", RDFS.domain), ("Range", RDFS.range), ("SubPropertyOf", RDFS.subPropertyOf)),
    "Datatype": (("EquivalentTo", OWL.equivalentClass),),
    "Individual": (("SameAs", OWL.sameAs), ("DifferentFrom", OWL.differentFrom)),
}
SECTION_ORDER = ("Annotations", "Domain", "Range", "Characteristics", "SubClassOf", "SubPropertyOf",
                 "EquivalentTo", "DisjointWith", "DisjointUnionOf", "InverseOf", "SubPropertyChain", "HasKey",
                 "Types", "Facts", "SameAs", "DifferentFrom")
_LOCAL = re.compile(r"[A-Za-z_][A-Za-z0-9_\-]*(\.[A-Za-z0-9_\-]+)*")
_PREFIX_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_\-]*")


@dataclass
class Rendering:
    """The Manchester text and what the writer had to say about it."""

    text: str
    added: set = field(default_factory=set)              # declaration triples the frames add (W0201)
    findings: list = field(default_factory=list)         # (code, message, subject node)


def write_manchester(graph: Graph, kinds: dict[str, str] | None = None) -> Rendering:
    """Render `graph`; `kinds` (IRI -> 'ObjectProperty'...) tells what imports declare."""
    return _Writer(graph, kinds or {}).write()


def emit_manchester(onto: Ontology, *, reporter: Reporter) -> str:
    """`--emit manchester`: the file's own axioms (E0009 when they nest too
    deep; what the syntax cannot say is warned about, W02xx)."""
    check_nesting(onto, reporter)
    rendering = write_manchester(onto.own, declarations([onto.graph]))
    for code, message, node in rendering.findings:
        # Findings name the entity they are about (blank nodes are relabelled by
        # the writer and have no span); the file is the fallback location.
        span = onto.span_of(node) if node is not None else None
        reporter.warning(code, message, span or file_span(onto.path))
    return rendering.text


class _Writer:
    """One rendering. `left` holds the triples not yet written; each construct
    takes exactly the triples its text stands for, and whatever is left at
    the end goes to the fallback (annotation assertions, W0202)."""

    def __init__(self, graph: Graph, kinds: dict[str, str]):
        g = Graph(bind_namespaces="none")
        for t in canonical_triples(graph):
            g.add(t)
        self.g = g
        self.kinds = kinds
        self.left: set = set(g)
        self.added: set = set()
        self.findings: list = []
        self.inline: set = set()        # blank nodes written inline (never as _:label)
        self._prefixes(graph)
        self.decl: dict = defaultdict(set)
        for t, kind in DECLARATIONS.items():
            for s in g.subjects(RDF.type, t):
                if isinstance(s, URIRef):
                    self.decl[s].add(kind)
        self._reifications()
        self.refs: Counter = Counter()
        for s, p, o in g:
            if isinstance(o, BNode) and not (s in self.reif_ok and p in (OWL.annotatedSource, OWL.annotatedTarget)):
                self.refs[o] += 1
        # (kind, subject) -> section -> [(text, triples)]
        self.frames: dict = defaultdict(lambda: defaultdict(list))
        self.misc: list = []

    # --- names -----------------------------------------------------------

    def _prefixes(self, graph: Graph) -> None:
        self.ns: dict[str, str] = {}  # namespace -> prefix
        taken = set()
        std = {"rdf": str(RDF), "rdfs": str(RDFS), "owl": str(OWL), "xsd": str(XSD)}
        for prefix, ns in std.items():
            self.ns[ns] = prefix
            taken.add(prefix)
        for prefix, ns in sorted(graph.namespaces()):
            ns = str(ns)
            if ns in self.ns or not ns.endswith(("#", "/")):
                continue
            if not prefix or not _PREFIX_NAME.fullmatch(prefix) or prefix in taken:
                prefix = _invent_prefix(ns, taken)
            self.ns[ns] = prefix
            taken.add(prefix)
        counts: Counter = Counter()
        for t in self.g:
            for term in t:
                iri = str(term.datatype) if isinstance(term, Literal) and term.datatype else str(term)
                if isinstance(term, (URIRef, Literal)):
                    cut = max(iri.rfind("#"), iri.rfind("/"))
                    if cut > 0 and iri.startswith("http"):
                        counts[iri[:cut + 1]] += 1
        for ns, n in sorted(counts.items()):
            if n >= 2 and ns not in self.ns:
                prefix = _invent_prefix(ns, taken)
                self.ns[ns] = prefix
                taken.add(prefix)
        self.used_ns: set[str] = set()

    def name(self, node) -> str:
        if isinstance(node, BNode):
            return f"_:{node}"
        iri = str(node)
        cut = max(iri.rfind("#"), iri.rfind("/"))
        ns, local = iri[:cut + 1], iri[cut + 1:]
        if ns in self.ns and _LOCAL.fullmatch(local):
            self.used_ns.add(ns)
            return f"{self.ns[ns]}:{local}"
        return f"<{iri}>"

    def literal(self, lit: Literal) -> str:
        text = '"' + str(lit).replace("\\", "\\\\").replace('"', '\\"') + '"'
        if lit.language:
            return f"{text}@{lit.language}"
        if lit.datatype == XSD.integer and re.fullmatch(r"-?[0-9]+", str(lit)):
            return str(lit)  # Manchester's integer literal, same lexical form
        if lit.datatype == XSD.decimal and re.fullmatch(r"-?[0-9]+\.[0-9]+", str(lit)):
            return str(lit)
        if lit.datatype is not None:
            return f"{text}^^{self.name(lit.datatype)}"
        return text

    def value(self, node) -> str:
        return self.literal(node) if isinstance(node, Literal) else self.name(node)

    # --- structure -------------------------------------------------------

    def po(self, node) -> list:
        return sorted(self.g.predicate_objects(node))

    def _reifications(self) -> None:
        """owl:Axiom nodes that annotate a triple of the graph, by that triple."""
        self.reif: dict = defaultdict(list)
        self.reif_ok: set = set()
        for x in sorted(set(self.g.subjects(RDF.type, OWL.Axiom)) | set(self.g.subjects(RDF.type, OWL.Annotation))):
            if not isinstance(x, BNode):
                continue
            srcs = list(self.g.objects(x, OWL.annotatedSource))
            props = list(self.g.objects(x, OWL.annotatedProperty))
            tgts = list(self.g.objects(x, OWL.annotatedTarget))
            types = set(self.g.objects(x, RDF.type))
            if len(srcs) == len(props) == len(tgts) == 1 and len(types) == 1 and isinstance(props[0], URIRef) \
                    and (srcs[0], props[0], tgts[0]) in self.g:  # a dangling reification stays plain triples
                if self.g.value(None, None, x) is None or types == {OWL.Annotation}:
                    self.reif[(srcs[0], props[0], tgts[0])].append(x)
                    self.reif_ok.add(x)

    def list_items(self, head) -> Cells | None:
        items, used, cell, seen = [], set(), head, set()
        while cell != RDF.nil:
            if not isinstance(cell, BNode) or cell in seen or self.refs[cell] != 1:
                return None
            po = self.po(cell)
            if len(po) != 2 or po[0][0] != RDF.first or po[1][0] != RDF.rest:
                return None
            seen.add(cell)
            items.append(po[0][1])
            used |= {(cell, RDF.first, po[0][1]), (cell, RDF.rest, po[1][1])}
            cell = po[1][1]
        return Cells(items, frozenset(used))

    def prop(self, node) -> Written | None:
        """An object property expression: a name or `inverse (p)`."""
        if isinstance(node, URIRef):
            return self.atom(node)
        if isinstance(node, BNode) and self.refs[node] == 1 and node not in self.inline:
            po = self.po(node)
            if len(po) == 1 and po[0][0] == OWL.inverseOf and isinstance(po[0][1], URIRef):
                return Written(f"inverse ({self.name(po[0][1])})", frozenset({(node, OWL.inverseOf, po[0][1])}))
        return None

    def atom(self, node) -> Written:
        """A named entity (or an anonymous individual), written as its name."""
        return Written(self.name(node), frozenset())

    def is_datatype(self, node) -> bool:
        if isinstance(node, URIRef):
            return str(node).startswith(str(XSD)) or node in DATATYPE_IRIS or "Datatype" in self.decl.get(node, ()) \
                or self.kinds.get(str(node)) == "Datatype"
        return isinstance(node, BNode) and (node, RDF.type, RDFS.Datatype) in self.g

    def ce(self, node, depth: int = 1) -> Written | None:
        """A class expression or data range, or None if it has no Manchester form
        (a blank node shared, already inlined, with a repeated predicate, or of no
        kind below). `depth` 0 is a frame's top level, where a long `and`/`or` breaks."""
        if isinstance(node, URIRef):
            return self.atom(node)
        d = self._own_fields(node)
        if d is None:
            return None
        mine = {(node, p, o) for p, o in d.items()}
        rtype = d.get(RDF.type)
        if rtype == OWL.Restriction and len(d) in (3, 4):
            return self._restriction(node, d, mine)
        if rtype in (OWL.Class, RDFS.Datatype) and len(d) == 2:
            (p, o), = [(p, o) for p, o in d.items() if p != RDF.type]
            form = self._CONNECTIVES.get(p)
            return form(self, rtype, p, o, mine, depth) if form is not None else None
        if rtype == RDFS.Datatype and len(d) == 3 and OWL.onDatatype in d and OWL.withRestrictions in d:
            return self._facets(d, mine)
        return None

    def _own_fields(self, node) -> dict | None:
        """The predicate -> object map of a blank node written inline: None when it is
        not a blank node, is referenced more than once or inlined already, or repeats
        a predicate (no Manchester form has two of one)."""
        if not isinstance(node, BNode) or self.refs[node] != 1 or node in self.inline:
            return None
        po = self.po(node)
        preds = Counter(p for p, _ in po)
        if any(n != 1 for n in preds.values()):
            return None
        return dict(po)

    def _boolean(self, rtype, p, o, mine: set, depth: int) -> Written | None:
        """`A and B ...` / `A or B ...` of an intersectionOf/unionOf of two or more
        members, each written (nested ones parenthesised); None if one is not."""
        cells = self.list_items(o)
        if cells is None or len(cells.items) < 2:
            return None
        parts, used = [], mine | cells.triples
        for item in cells.items:
            sub = self.ce(item, depth + 1)
            if sub is None:
                return None
            parts.append(f"({sub.text})" if sub.shape in ("and", "or") else sub.text)
            used |= sub.triples
        word = "and" if p == OWL.intersectionOf else "or"
        text = f" {word} ".join(parts)
        if depth == 0 and len(text) > 72:  # a frame's long top-level expression: one member a line
            text = f"\n            {word} ".join(parts)
        return Written(text, frozenset(used), word)

    def _complement(self, rtype, p, o, mine: set, depth: int) -> Written | None:
        """`not C`: complementOf of a class, datatypeComplementOf of a datatype (the
        other pairings have no form)."""
        if (p == OWL.complementOf) != (rtype == OWL.Class):
            return None
        sub = self.ce(o, depth + 1)
        if sub is None:
            return None
        return Written("not " + sub.inner(), frozenset(mine | sub.triples))

    def _one_of(self, rtype, p, o, mine: set, depth: int) -> Written | None:
        """`{a, b}`: a class's individuals or a datatype's literals; None for an empty
        list or one that mixes the two."""
        cells = self.list_items(o)
        if cells is None or not cells.items:
            return None
        if rtype == OWL.Class and all(isinstance(i, (URIRef, BNode)) for i in cells.items):
            return Written("{" + ", ".join(self.name(i) for i in cells.items) + "}", frozenset(mine | cells.triples))
        if rtype == RDFS.Datatype and all(isinstance(i, Literal) for i in cells.items):
            return Written("{" + ", ".join(self.literal(i) for i in cells.items) + "}",
                           frozenset(mine | cells.triples))
        return None

    _CONNECTIVES = {OWL.intersectionOf: _boolean, OWL.unionOf: _boolean, OWL.complementOf: _complement,
                    OWL.datatypeComplementOf: _complement, OWL.oneOf: _one_of}

    def _facets(self, d: dict, mine: set) -> Written | None:
        """`xsd:int[>= 1, < 10]`: a datatype restricted by facets, each a blank node of
        one facet and a literal; None otherwise."""
        base = d[OWL.onDatatype]
        cells = self.list_items(d[OWL.withRestrictions])
        if not isinstance(base, URIRef) or cells is None or not cells.items:
            return None
        facets, used = [], mine | cells.triples
        for f in cells.items:
            fpo = self.po(f) if isinstance(f, BNode) and self.refs[f] == 1 else []
            if len(fpo) != 1 or fpo[0][0] not in FACETS or not isinstance(fpo[0][1], Literal):
                return None
            facets.append(f"{FACETS[fpo[0][0]]} {self.literal(fpo[0][1])}")
            used.add((f, fpo[0][0], fpo[0][1]))
        return Written(f"{self.name(base)}[{', '.join(facets)}]", frozenset(used))

    def _restriction(self, node, d: dict, mine: set) -> Written | None:
        on = d.get(OWL.onProperty)
        pe = self.prop(on) if on is not None else None
        if pe is None:
            return None
        used = mine | pe.triples
        rest = {p: o for p, o in d.items() if p not in (RDF.type, OWL.onProperty)}

        def restriction(text: str, triples) -> Written:
            return Written(f"{pe.text} {text}", frozenset(triples), "restriction")

        if len(rest) == 1:
            (p, o), = rest.items()
            if p in (OWL.someValuesFrom, OWL.allValuesFrom):
                f = self.ce(o, 2)
                if f is None:
                    return None
                word = "some" if p == OWL.someValuesFrom else "only"
                return restriction(f"{word} {f.inner()}", used | f.triples)
            if p == OWL.hasValue:
                return restriction(f"value {self.value(o)}", used)
            if p == OWL.hasSelf and o == Literal("true", datatype=XSD.boolean):
                return restriction("Self", used)
            if p in (OWL.minCardinality, OWL.maxCardinality, OWL.cardinality) and _count(o):
                word = {OWL.minCardinality: "min", OWL.maxCardinality: "max", OWL.cardinality: "exactly"}[p]
                return restriction(f"{word} {o}", used)
            return None
        if len(rest) == 2:
            qualified = {OWL.minQualifiedCardinality: "min", OWL.maxQualifiedCardinality: "max",
                         OWL.qualifiedCardinality: "exactly"}
            counts = [p for p in rest if p in qualified]
            classes = [p for p in rest if p in (OWL.onClass, OWL.onDataRange)]
            if len(counts) == 1 and len(classes) == 1 and _count(rest[counts[0]]):
                target = rest[classes[0]]
                # the parser picks onClass/onDataRange from what the filler is
                if (classes[0] == OWL.onDataRange) != self.is_datatype(target):
                    return None
                f = self.ce(target, 2)
                if f is None:
                    return None
                return restriction(f"{qualified[counts[0]]} {rest[counts[0]]} {f.inner()}", used | f.triples)
        return None

    # --- annotations -----------------------------------------------------

    def annotations_on(self, node, skip=()) -> tuple[list[str], set]:
        """The annotations attached directly to a node (axiom, misc axiom, NPA);
        their own annotations are reified as owl:Annotation."""
        texts, used = [], set()
        for p, o in self.po(node):
            if p in skip or (p == RDF.type):
                continue
            text, more = self.annotation(node, p, o, OWL.Annotation)
            texts.append(text)
            used |= more
        return sorted(texts), used

    def annotation(self, s, p, o, reified=OWL.Axiom) -> tuple[str, set]:
        """`p o` as an annotation of `s`, with its own (nested) annotations:
        reified as owl:Axiom for an annotation assertion in an entity's frame,
        as owl:Annotation for an annotation of an axiom or of the ontology."""
        used = {(s, p, o)}
        nested = ""
        for x in self.reif.get((s, p, o), []):
            if (x, RDF.type, reified) in self.g and set(self.g.triples((x, None, None))) <= self.left:
                texts, more = self.annotations_on(x, skip=(OWL.annotatedSource, OWL.annotatedProperty,
                                                          OWL.annotatedTarget))
                used |= more | set(self.g.triples((x, None, None)))
                if texts:
                    nested = "Annotations: " + ", ".join(texts) + " "
                break
        return f"{nested}{self.name(p)} {self.value(o)}", used

    def axiom_annotations(self, s, p, o) -> tuple[str, set]:
        """`Annotations: ...` for an item whose main triple is (s, p, o)."""
        for x in self.reif.get((s, p, o), []):
            if (x, RDF.type, OWL.Axiom) in self.g and set(self.g.triples((x, None, None))) <= self.left:
                texts, used = self.annotations_on(x, skip=(OWL.annotatedSource, OWL.annotatedProperty,
                                                          OWL.annotatedTarget))
                used |= set(self.g.triples((x, None, None)))
                return ("Annotations: " + ", ".join(texts) + "\n        ") if texts else "", used
        return "", set()

    # --- frames ----------------------------------------------------------

    def add(self, frame, section: str, text: str, used: set, main=None) -> None:
        if main is not None:
            ann, more = self.axiom_annotations(*main)
            text, used = ann + text, used | more
        self.frames[frame][section].append((text, used))
        self.left -= used

    def frame_kinds(self, s) -> list[str]:
        kinds = self.decl.get(s)
        return [k for k in FRAME_ORDER if k in kinds] if kinds else []

    def infer_kind(self, s) -> str:
        preds = set(self.g.predicates(s))
        types = set(self.g.objects(s, RDF.type))
        if preds & {RDFS.subClassOf, OWL.equivalentClass, OWL.disjointWith, OWL.disjointUnionOf, OWL.hasKey,
                    OWL.intersectionOf, OWL.unionOf, OWL.complementOf, OWL.oneOf} or types & {RDFS.Class}:
            return "Class"
        if preds & {RDFS.subPropertyOf, RDFS.domain, RDFS.range, OWL.inverseOf, OWL.propertyChainAxiom,
                    OWL.equivalentProperty, OWL.propertyDisjointWith} or types & (set(CHARACTERISTICS) | {RDF.Property}):
            known = self.kinds.get(str(s))
            if known in ("ObjectProperty", "DataProperty", "AnnotationProperty"):
                return known
            ranges = list(self.g.objects(s, RDFS.range))
            if ranges and all(self.is_datatype(r) for r in ranges):
                return "DataProperty"
            return "ObjectProperty"
        return "Individual"

    def write(self) -> Rendering:
        g = self.g
        subjects = sorted({s for s in g.subjects() if isinstance(s, URIRef)})
        ontos = sorted(s for s in g.subjects(RDF.type, OWL.Ontology) if isinstance(s, URIRef))
        self.onto = ontos[0] if ontos else None
        undeclared = []
        for s in subjects:
            if s == self.onto or self.decl.get(s):
                continue
            kind = self.infer_kind(s)
            self.decl[s].add(kind)
            if not _reserved(s, strict=True):  # the parser never declares built-ins
                self.added.add((s, RDF.type, KIND_TYPE[kind]))
                undeclared.append((s, kind))
        for s in subjects:
            for kind in self.frame_kinds(s):
                if not _reserved(s, strict=True):
                    # A built-in's declaration is implicit: the parser drops it, so a
                    # file that spells it out keeps it as a plain triple (fallback).
                    self.left.discard((s, RDF.type, KIND_TYPE[kind]))
                self.frames[(kind, s)]  # the frame exists even when empty
        for s in subjects:
            for kind in self.frame_kinds(s):
                self._axioms(kind, s)
        self._misc()
        for s in subjects:
            if self.frame_kinds(s):
                self._facts(s)
        header = self._header()
        self._fallback()
        if undeclared:
            first = ", ".join(f"{self.name(s)} ({k})" for s, k in undeclared[:3])
            more = f" and {len(undeclared) - 3} more" if len(undeclared) > 3 else ""
            self.findings.insert(0, ("W0201", f"{len(undeclared)} entities have no declaration; their Manchester "
                                     f"frames declare them: {first}{more}", undeclared[0][0]))
        body = self._render_frames()
        text = _renumber_bnodes(self._prefix_block() + header + body)
        return Rendering(text=text, added=self.added, findings=self.findings)

    def _header(self) -> str:
        """`Ontology:`, `Import:`s and the ontology's annotations (any triple
        about the ontology IRI that no frame took is written there)."""
        o = self.onto
        if o is None:
            # No owl:Ontology: no header (the W3C grammar wants one, but an
            # anonymous `Ontology:` would add a blank node; our parser takes none).
            return ""
        g = self.g
        self.left.discard((o, RDF.type, OWL.Ontology))
        versions = sorted(v for v in g.objects(o, OWL.versionIRI) if isinstance(v, URIRef))
        line = f"Ontology: {self.iri(o)}"
        if len(versions) == 1:
            line += f" {self.iri(versions[0])}"
            self.left.discard((o, OWL.versionIRI, versions[0]))
        out = [line]
        for i in sorted(g.objects(o, OWL.imports)):
            if isinstance(i, URIRef) and not self.reif.get((o, OWL.imports, i)):
                out.append(f"Import: {self.iri(i)}")
                self.left.discard((o, OWL.imports, i))
        anns = []
        for p, v in self.po(o):
            if (o, p, v) in self.left and not (isinstance(v, BNode) and v in self.inline):
                text, used = self.annotation(o, p, v, OWL.Annotation)
                anns.append(text)
                self.left -= used
                if not self.is_annotation_property(p):
                    self.findings.append(("W0202", f"the ontology's {self.name(p)} {self.value(v)} has no Manchester "
                                          "form; kept as an ontology annotation", o))
        if anns:
            out.append("Annotations:\n    " + ",\n    ".join(sorted(anns)))
        return "\n".join(out) + "\n\n"

    def iri(self, node) -> str:
        return f"<{node}>"

    def is_annotation_property(self, p) -> bool:
        return p in ANNOTATION_BUILTINS or "AnnotationProperty" in self.decl.get(p, ()) or \
            self.kinds.get(str(p)) == "AnnotationProperty"

    def _axioms(self, kind: str, s) -> None:
        """Adds the axioms of frame (kind, s) still left: the SECTIONS of its kind, then
        a property's characteristics, an object property's chains and a class's
        disjoint unions and keys, in that order (the order of the frame's lines)."""
        frame = (kind, s)
        self._section_axioms(frame)
        if kind in ("ObjectProperty", "DataProperty"):
            self._characteristics(frame)
        if kind == "ObjectProperty":
            self._property_chains(frame)
        if kind == "Class":
            self._class_lists(frame)

    def _section_axioms(self, frame) -> None:
        """One line per (s, pred, o) left of each of the kind's SECTIONS, its object
        written as `_section_value` has it; objects without a form are left."""
        kind, s = frame
        for section, pred in SECTIONS.get(kind, ()):
            for o in sorted(self.g.objects(s, pred)):
                if (s, pred, o) not in self.left:
                    continue
                got = self._section_value(kind, section, o)
                if got is None:
                    continue
                self.inline |= {t[0] for t in got.triples}
                self.add(frame, section, got.text, {(s, pred, o)} | got.triples, main=(s, pred, o))

    def _section_value(self, kind: str, section: str, o) -> Written | None:
        """The object of an axiom in `section` of a `kind` frame: a property expression
        (an object property's relations to properties), a name (a data or annotation
        property's and an individual's sections but Domain/Range; an individual's
        blank node too), an IRI (an annotation property's domain and range) or a
        class expression; None when it has none of these forms."""
        if kind == "ObjectProperty" and section in ("SubPropertyOf", "EquivalentTo", "DisjointWith", "InverseOf"):
            return self.prop(o)
        if kind in ("DataProperty", "AnnotationProperty", "Individual") and section not in ("Domain", "Range"):
            named = isinstance(o, URIRef) or (kind == "Individual" and isinstance(o, BNode))
            return self.atom(o) if named else None
        if kind == "AnnotationProperty":
            return self.atom(o) if isinstance(o, URIRef) else None
        return self.ce(o, 0)

    def _characteristics(self, frame) -> None:
        """`Characteristics:` lines of a property typed Functional, Transitive, ...; a
        data property can only be Functional."""
        kind, s = frame
        for t, word in CHARACTERISTICS.items():
            if (s, RDF.type, t) in self.left and (kind == "ObjectProperty" or t == OWL.FunctionalProperty):
                self.add(frame, "Characteristics", word, {(s, RDF.type, t)}, main=(s, RDF.type, t))

    def _property_chains(self, frame) -> None:
        """`SubPropertyChain: p o q` of each chain of two or more property expressions."""
        s = frame[1]
        for o in sorted(self.g.objects(s, OWL.propertyChainAxiom)):
            cells = self.list_items(o)
            if cells is None or len(cells.items) < 2 or (s, OWL.propertyChainAxiom, o) not in self.left:
                continue
            props = [self.prop(p) for p in cells.items]
            if any(p is None for p in props):
                continue
            used = {(s, OWL.propertyChainAxiom, o)} | cells.triples | set().union(*(p.triples for p in props))
            self.add(frame, "SubPropertyChain", " o ".join(p.text for p in props), used,
                     main=(s, OWL.propertyChainAxiom, o))

    def _class_lists(self, frame) -> None:
        """A class's `DisjointUnionOf:` (two or more class expressions) and `HasKey:`
        (property expressions) lines, from the non-empty lists left."""
        s = frame[1]
        for pred, section in ((OWL.disjointUnionOf, "DisjointUnionOf"), (OWL.hasKey, "HasKey")):
            for o in sorted(self.g.objects(s, pred)):
                cells = self.list_items(o)
                if cells is None or (s, pred, o) not in self.left or not cells.items:
                    continue
                written = self._disjoint_union(cells) if section == "DisjointUnionOf" else self._key(cells)
                if written is None:
                    continue
                text, parts = written
                used = cells.triples | set().union(*(p.triples for p in parts))
                self.inline |= {t[0] for t in used}
                self.add(frame, section, text, {(s, pred, o)} | used, main=(s, pred, o))

    def _disjoint_union(self, cells) -> tuple[str, list] | None:
        """(`A, B, ...`, the members written) of a disjoint union's list; None when it
        has fewer than two members or one has no form."""
        parts = [self.ce(c, 1) for c in cells.items]
        if len(parts) < 2 or any(p is None for p in parts):
            return None
        return ", ".join(p.text for p in parts), parts

    def _key(self, cells) -> tuple[str, list] | None:
        """(`p q ...`, the properties written) of a key's list; None when one has no form."""
        parts = [self.prop(p) for p in cells.items]
        if any(p is None for p in parts):
            return None
        return " ".join(p.text for p in parts), parts

    def _individual_frame(self, s):
        if isinstance(s, BNode):
            return ("Individual", s)
        if "Individual" in self.decl.get(s, ()):
            return ("Individual", s)
        return None

    def _facts(self, s) -> None:
        """Types, facts and annotations of a subject with a frame, where they are OWL."""
        frames = [(k, s) for k in self.frame_kinds(s)] if isinstance(s, URIRef) else [("Individual", s)]
        ind = self._individual_frame(s)
        for p, o in self.po(s):
            if (s, p, o) not in self.left:
                continue
            if p == RDF.type and ind and not _reserved(o) and o not in self.inline:
                got = self.ce(o, 0)
                if got is not None:
                    self.inline |= {t[0] for t in got.triples}
                    self.add(ind, "Types", got.text, {(s, p, o)} | got.triples, main=(s, p, o))
                    continue
            if self.is_annotation_property(p) and o not in self.inline:
                text, used = self.annotation(s, p, o)
                self.add(frames[0], "Annotations", text, used)
                continue
            if ind and p != RDF.type and not _reserved(p) and self.kinds.get(str(p)) != "AnnotationProperty" \
                    and not (isinstance(o, BNode) and o in self.inline):
                self.add(ind, "Facts", f"{self.name(p)} {self.value(o)}", {(s, p, o)}, main=(s, p, o))

    # The n-ary axioms over a list of three or more: the frame word and how each member is written.
    _NARY = ((OWL.AllDisjointClasses, "DisjointClasses"), (OWL.AllDifferent, "DifferentIndividuals"),
             (OWL.AllDisjointProperties, "DisjointProperties"))

    def _misc(self) -> None:
        """The axioms with no frame of their own: n-ary disjointness and difference,
        and negative property assertions (in their source individual's frame)."""
        g = self.g
        for kind, word in self._NARY:
            for x in sorted(g.subjects(RDF.type, kind)):
                if self._unshared(x):
                    self._nary(x, kind, word)
        for x in sorted(g.subjects(RDF.type, OWL.NegativePropertyAssertion)):
            if self._unshared(x):
                self._negative_assertion(x)

    def _unshared(self, x) -> bool:
        """Is `x` a blank node used nowhere else, all of whose triples are still to be written?"""
        return isinstance(x, BNode) and not self.refs[x] and set(self.g.triples((x, None, None))) <= self.left

    def _nary_member(self, word: str, item):
        if word == "DisjointClasses":
            return self.ce(item, 1)
        if word == "DisjointProperties":
            return self.prop(item)
        return self.atom(item) if not isinstance(item, Literal) else None

    def _nary(self, x, kind, word: str) -> None:
        """`DisjointClasses: A, B, C` (and the like) for the axiom node `x`, when
        its list has three or more members that each have a Manchester form."""
        head = self.g.value(x, OWL.members)
        cells = self.list_items(head) if head is not None else None
        if cells is None or len(cells.items) < 3:
            return
        parts = [self._nary_member(word, c) for c in cells.items]
        if any(p is None for p in parts):
            return
        anns, aused = self.annotations_on(x, skip=(OWL.members,))
        used = ({(x, RDF.type, kind), (x, OWL.members, head)} | cells.triples | aused
                | set().union(*(p.triples for p in parts)))
        self.inline |= {t[0] for t in used if isinstance(t[0], BNode)} - {x}
        prefix = ("Annotations: " + ", ".join(anns) + "\n    ") if anns else ""
        self.misc.append((f"{word}:\n    {prefix}" + ", ".join(p.text for p in parts), used))
        self.inline.add(x)
        self.left -= used

    def _negative_assertion(self, x) -> None:
        """`Facts: not p v` in the source individual's frame, for the assertion node `x`
        when it is well formed (an object property to an individual, or a data
        property to a literal)."""
        g = self.g
        src = g.value(x, OWL.sourceIndividual)
        prop = g.value(x, OWL.assertionProperty)
        tgt = g.value(x, OWL.targetIndividual)
        val = g.value(x, OWL.targetValue)
        if src is None or not isinstance(prop, URIRef) or (tgt is None) == (val is None):
            return
        frame = self._individual_frame(src)
        if frame is None:
            return
        if tgt is not None and isinstance(tgt, Literal) or val is not None and not isinstance(val, Literal):
            return
        anns, aused = self.annotations_on(x, skip=(OWL.sourceIndividual, OWL.assertionProperty,
                                                   OWL.targetIndividual, OWL.targetValue))
        used = set(g.triples((x, None, None)))
        prefix = ("Annotations: " + ", ".join(anns) + "\n        ") if anns else ""
        self.inline.add(x)
        self.add(frame, "Facts", f"{prefix}not {self.name(prop)} {self.value(tgt if tgt is not None else val)}",
                 used | aused)

    def _fallback(self) -> None:
        """Triples with no OWL reading: annotation assertions, exactly the same triples."""
        by_subject: dict = defaultdict(list)
        for t in sorted(self.left):
            by_subject[t[0]].append(t)
        counts: Counter = Counter()
        reasons: dict = {}
        for s, triples in sorted(by_subject.items(), key=lambda kv: (isinstance(kv[0], BNode), str(kv[0]))):
            if isinstance(s, Literal):
                self.findings.append(("W0203", f"triple with a literal subject dropped: {s!r}", None))
                continue
            if isinstance(s, URIRef):
                kinds = self.frame_kinds(s)
                if not kinds:  # a second owl:Ontology: no header left for it
                    self.decl[s].add("Individual")
                    self.added.add((s, RDF.type, OWL.NamedIndividual))
                    kinds = ["Individual"]
                frame = (kinds[0], s)
            else:
                frame = ("Individual", s)
                self.frames[frame]
            ind = self._individual_frame(s)
            for t in triples:
                _, p, o = t
                if t not in self.left:
                    continue
                if ind and p == RDF.type and isinstance(o, URIRef) and not _reserved(o):
                    self.add(ind, "Types", self.name(o), {t}, main=t)
                    continue
                if ind and not _reserved(p) and not self.is_annotation_property(p):
                    self.add(ind, "Facts", f"{self.name(p)} {self.value(o)}", {t}, main=t)
                    continue
                text, used = self.annotation(s, p, o)
                self.add(frame, "Annotations", text, used)
                builtin_declaration = p == RDF.type and o in DECLARATIONS and _reserved(s, strict=True)
                if not self.is_annotation_property(p) and not builtin_declaration:
                    root = self._root(s)
                    counts[root] += 1
                    reasons[root] = min(reasons.get(root, (9, "")), self._reason(s, p, o))
        for root, n in sorted(counts.items(), key=lambda kv: (isinstance(kv[0], BNode), str(kv[0]))):
            what = self.name(root) if isinstance(root, URIRef) else "a blank node"
            self.findings.append(("W0202", f"{n} triple(s) about {what} have no Manchester form ({reasons[root][1]}); "
                                  "kept as annotation assertions", root))

    def _reason(self, s, p, o) -> tuple[int, str]:
        """Why a raw triple has no Manchester form, most telling first."""
        if p == OWL_SUBCLASSOF:
            return 0, "owl:subClassOf is not OWL; did you mean rdfs:subClassOf?"
        if p in (OWL.intersectionOf, OWL.unionOf):
            cells = self.list_items(o)
            if cells is not None and len(cells.items) == 1:
                return 1, f"an {self.name(p)} of a single class"
        if p == RDF.type and o == RDF.List:
            return 2, "list cells typed rdf:List"
        if isinstance(s, URIRef) and not _reserved(p):
            return 3, f"{self.name(p)} on a {self.frame_kinds(s)[0].lower()}, which has no such section"
        return 4, f"e.g. {self.name(p)} {self.value(o)}"

    def _root(self, node):
        """The named subject a blank node hangs from (for locating warnings)."""
        seen = set()
        while isinstance(node, BNode) and node not in seen:
            seen.add(node)
            referrers = sorted(self.g.subjects(None, node))
            if not referrers:
                break
            node = referrers[0]
        return node

    # --- text ------------------------------------------------------------

    def _render_frames(self) -> str:
        out = []
        order = {k: i for i, k in enumerate(FRAME_ORDER)}

        def key(frame):
            kind, s = frame
            return (isinstance(s, BNode), order[kind], str(s))

        for frame in sorted(self.frames, key=key):
            kind, s = frame
            sections = self.frames[frame]
            lines = [f"{kind}: {self.name(s)}"]
            for section in SECTION_ORDER:
                items = sorted(t for t, _ in sections.get(section, ()))
                if not items:
                    continue
                sep = " " if section in ("Characteristics",) else "\n        "
                lines.append(f"    {section}:{sep}" + (",\n        " if section != "Characteristics" else ", ").join(items))
            out.append("\n".join(lines) + "\n")
        for text, _ in sorted(self.misc):
            out.append(text + "\n")
        return "\n".join(out)

    def _prefix_block(self) -> str:
        """The prefixes the rendered names used (known only after rendering), sorted."""
        used = self.used_ns | {str(RDF), str(RDFS), str(OWL), str(XSD)}
        lines = sorted(f"Prefix: {self.ns[ns]}: <{ns}>" for ns in used)
        return "\n".join(lines) + "\n\n"


def _count(o) -> bool:
    return isinstance(o, Literal) and o.datatype == XSD.nonNegativeInteger and str(o).isdigit()


def _reserved(node, strict: bool = False) -> bool:
    """An IRI of the rdf/rdfs/owl/xsd vocabularies (owl:Thing and owl:Nothing
    count as ordinary classes unless `strict`)."""
    return isinstance(node, URIRef) and str(node).startswith(RESERVED) and (
        strict or node not in (OWL.Thing, OWL.Nothing))


def _invent_prefix(ns: str, taken: set) -> str:
    stem = re.sub(r"\.owl$|\.rdf$|\.ttl$", "", ns.rstrip("#/").rsplit("/", 1)[-1])
    stem = re.sub(r"[^A-Za-z0-9_\-]", "_", stem) or "ns"
    if not stem[0].isalpha():
        stem = "ns" + stem
    name, n = stem, 1
    while name in taken:
        n += 1
        name = f"{stem}{n}"
    return name


def _renumber_bnodes(text: str) -> str:
    """Canonical labels (`_:cb` + a content hash) become `_:b1, _:b2...` by first appearance."""
    labels: dict[str, str] = {}

    def rename(m: re.Match) -> str:
        return labels.setdefault(m.group(0), f"_:b{len(labels) + 1}")

    return re.sub(r"_:cb[0-9a-f]+\b", rename, text)

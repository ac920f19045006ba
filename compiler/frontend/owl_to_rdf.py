"""Manchester frames -> RDF triples, by the W3C OWL 2 mapping to RDF graphs
(https://www.w3.org/TR/owl2-mapping-to-rdf/, tables 1 and 3-16).

Two passes over the frames `manchester.py` built:
 1. declarations: every frame declares its subject (`Class: C` declares the
    class C, ...); together with `declared` (the imports' entities) they tell
    object from data properties, which the syntax cannot;
 2. axioms: each section item becomes its axiom's main triple, reified with
    `owl:Axiom` when annotated; restrictions, lists and n-ary axioms become
    blank nodes numbered in source order, so one input gives one graph.

Decisions the spec leaves open are documented in docs/manchester.md: entities
of the rdf:, rdfs:, xsd: and owl: vocabularies are built in and get no
declaration triples; `p exactly 1 owl:Thing` / `rdfs:Literal` is the
unqualified cardinality (as in the OWL API); a symmetric axiom written in both
frames (`A EquivalentTo: B` and `B EquivalentTo: A`) is one axiom.
"""
from __future__ import annotations

from rdflib import BNode, Graph, Literal, URIRef
from rdflib.namespace import OWL, RDF, RDFS, XSD
from rdflib.term import Node

from ..diagnostics import Span
from ..limits import Limits, too_deep_message
from .manchester_frames import FRAME_KEYWORDS

RESERVED = (str(RDF), str(RDFS), str(XSD), str(OWL))
XSD_NS = str(XSD)
BUILTIN_DATATYPES = {RDFS.Literal, RDF.PlainLiteral, RDF.XMLLiteral, RDF.langString, RDF.HTML, OWL.real,
                     OWL.rational}
DECLARATION_TYPES = {
    "Class": OWL.Class, "ObjectProperty": OWL.ObjectProperty, "DataProperty": OWL.DatatypeProperty,
    "AnnotationProperty": OWL.AnnotationProperty, "Datatype": RDFS.Datatype, "Individual": OWL.NamedIndividual,
}
KIND_OF_FRAME = {"Class": "Class", "ObjectProperty": "ObjectProperty", "DataProperty": "DataProperty",
                 "AnnotationProperty": "AnnotationProperty", "Datatype": "Datatype", "Individual": "NamedIndividual"}
CHARACTERISTICS = {
    "Functional": OWL.FunctionalProperty, "InverseFunctional": OWL.InverseFunctionalProperty,
    "Reflexive": OWL.ReflexiveProperty, "Irreflexive": OWL.IrreflexiveProperty,
    "Symmetric": OWL.SymmetricProperty, "Asymmetric": OWL.AsymmetricProperty, "Transitive": OWL.TransitiveProperty,
}
# Which sections each property frame may have (spec section 2.4).
PROPERTY_SECTIONS = {
    "ObjectProperty": {"Annotations", "Domain", "Range", "Characteristics", "SubPropertyOf", "EquivalentTo",
                       "DisjointWith", "InverseOf", "SubPropertyChain"},
    "DataProperty": {"Annotations", "Domain", "Range", "Characteristics", "SubPropertyOf", "EquivalentTo",
                     "DisjointWith"},
    "AnnotationProperty": {"Annotations", "Domain", "Range", "SubPropertyOf"},
}
RESTRICTION_VALUE = {"some": OWL.someValuesFrom, "only": OWL.allValuesFrom}
CARDINALITY = {"min": (OWL.minCardinality, OWL.minQualifiedCardinality),
               "max": (OWL.maxCardinality, OWL.maxQualifiedCardinality),
               "exactly": (OWL.cardinality, OWL.qualifiedCardinality)}
CLASS_AXIOMS = {"SubClassOf": RDFS.subClassOf, "EquivalentTo": OWL.equivalentClass, "DisjointWith": OWL.disjointWith}
PROPERTY_AXIOMS = {"SubPropertyOf": RDFS.subPropertyOf, "EquivalentTo": OWL.equivalentProperty,
                   "DisjointWith": OWL.propertyDisjointWith, "InverseOf": OWL.inverseOf}
SYMMETRIC = {OWL.equivalentClass, OWL.disjointWith, OWL.equivalentProperty, OWL.propertyDisjointWith,
             OWL.sameAs, OWL.differentFrom, OWL.inverseOf}




# rdflib resolves `OWL.x` through a __getattr__ on every use: resolve once.
OWL_AllDifferent = OWL.AllDifferent
OWL_AllDisjointClasses = OWL.AllDisjointClasses
OWL_AllDisjointProperties = OWL.AllDisjointProperties
OWL_Annotation = OWL.Annotation
OWL_Axiom = OWL.Axiom
OWL_Class = OWL.Class
OWL_NegativePropertyAssertion = OWL.NegativePropertyAssertion
OWL_Ontology = OWL.Ontology
OWL_Restriction = OWL.Restriction
OWL_Thing = OWL.Thing
OWL_annotatedProperty = OWL.annotatedProperty
OWL_annotatedSource = OWL.annotatedSource
OWL_annotatedTarget = OWL.annotatedTarget
OWL_assertionProperty = OWL.assertionProperty
OWL_complementOf = OWL.complementOf
OWL_datatypeComplementOf = OWL.datatypeComplementOf
OWL_differentFrom = OWL.differentFrom
OWL_disjointUnionOf = OWL.disjointUnionOf
OWL_disjointWith = OWL.disjointWith
OWL_equivalentClass = OWL.equivalentClass
OWL_equivalentProperty = OWL.equivalentProperty
OWL_hasKey = OWL.hasKey
OWL_hasSelf = OWL.hasSelf
OWL_hasValue = OWL.hasValue
OWL_imports = OWL.imports
OWL_intersectionOf = OWL.intersectionOf
OWL_inverseOf = OWL.inverseOf
OWL_members = OWL.members
OWL_onClass = OWL.onClass
OWL_onDataRange = OWL.onDataRange
OWL_onDatatype = OWL.onDatatype
OWL_onProperty = OWL.onProperty
OWL_oneOf = OWL.oneOf
OWL_propertyChainAxiom = OWL.propertyChainAxiom
OWL_propertyDisjointWith = OWL.propertyDisjointWith
OWL_sameAs = OWL.sameAs
OWL_sourceIndividual = OWL.sourceIndividual
OWL_targetIndividual = OWL.targetIndividual
OWL_targetValue = OWL.targetValue
OWL_unionOf = OWL.unionOf
OWL_versionIRI = OWL.versionIRI
OWL_withRestrictions = OWL.withRestrictions
RDF_first = RDF.first
RDF_nil = RDF.nil
RDF_rest = RDF.rest
RDF_type = RDF.type
RDFS_Datatype = RDFS.Datatype
RDFS_Literal = RDFS.Literal
RDFS_domain = RDFS.domain
RDFS_range = RDFS.range
XSD_nonNegativeInteger = XSD.nonNegativeInteger


class TooDeep(Exception):
    pass


def to_rdf(doc, declared: dict, limits: Limits = Limits()) -> tuple[Graph, dict]:
    """The graph of `doc`'s frames and the spans: node -> `Span`, and the
    main triple of each axiom -> its `Span` (where it was first written).
    Expressions nested deeper than `limits.max_depth` are E0108."""
    mapper = _Mapper(doc, declared, limits)
    mapper.run()
    mapper.graph.addN((s, p, o, mapper.graph) for s, p, o in mapper.triples)
    spans = dict(mapper.spans)
    spans.update(mapper.axiom_spans)
    return mapper.graph, spans


class _Mapper:
    """One file's frames to triples and spans."""

    def __init__(self, doc, declared: dict, limits: Limits):
        self.doc = doc
        self.limits, self.max_depth = limits, limits.max_depth
        self.path, self.bnode_prefix, self.text = doc.path, doc.bnode_prefix, doc.text
        # SimpleMemory: rdflib's in-memory store without named-graph
        # bookkeeping (a file's graph has no contexts); it lists triples in
        # the order they were added, so whatever reads them in order is
        # deterministic.
        self.graph = Graph(store="SimpleMemory")
        self.triples: list = []  # in the order added
        self.append = self.triples.append
        self.spans: dict[Node, Span] = {}
        self.axiom_spans: dict[tuple, Span] = {}  # the main triple of each axiom -> where first written
        # Blank nodes are named by where they come from (the header, or the
        # offset of their frame's keyword) and a count within it.
        self.tag = f"{doc.bnode_prefix}h"
        self.counter = 0
        self.kinds: dict[URIRef, frozenset[str]] = {}
        for iri, kind in declared.items():
            self.declare_kind(URIRef(str(iri)), kind)
        self.property_kinds: dict = {}  # kind() memoised: asked for every fact and restriction
        # (s, p, o, annotations) of symmetric axioms already written
        self.seen: set = set()
        self.frame_handlers = {kind: getattr(self, "frame_" + kind) for kind in FRAME_KEYWORDS}
        self.expr_handlers = {"and": self.boolean, "or": self.boolean, "not": self.complement,
                              "oneof": self.one_of, "facets": self.facets}
        for prefix, ns in sorted(doc.prefixes.items()):
            if not ns.startswith("urn:undefined-prefix:"):
                self.graph.bind(prefix, URIRef(ns), override=True, replace=True)

    # ---------------------------------------------------------- utilities
    def span(self, first, last=None) -> Span:
        """The span from `first` to `last`, each a token or an offset (as
        `doc.span`)."""
        return self.doc.span(first, last)

    def node_span(self, node) -> Span:
        return self.doc.node_span(node)

    def bnode(self, span: Span | None) -> BNode:
        self.counter += 1
        node = BNode(f"{self.tag}{self.counter}")
        if span is not None:
            self.spans[node] = span
        return node

    def add(self, s, p, o) -> None:
        self.append((s, p, o))

    def rdf_list(self, items: list, span: Span | None) -> Node:
        head: Node = RDF_nil
        nodes = [self.bnode(span) for _ in items]
        for i, node in enumerate(nodes):
            self.add(node, RDF_first, items[i])
            self.add(node, RDF_rest, nodes[i + 1] if i + 1 < len(nodes) else RDF_nil)
        return nodes[0] if nodes else head

    def axiom(self, s, p, o, anns: list, span: Span) -> None:
        """An axiom's main triple, reified with owl:Axiom when annotated."""
        if p in SYMMETRIC and not isinstance(s, BNode) and not isinstance(o, BNode):
            key = _annotation_key(anns)
            if (o, p, s, key) in self.seen or (s, p, o, key) in self.seen:
                return
            self.seen.add((s, p, o, key))
        triple = (s, p, o)
        self.append(triple)
        self.axiom_spans.setdefault(triple, span)
        if anns:
            x = self.bnode(span)
            self.add(x, RDF_type, OWL_Axiom)
            self.add(x, OWL_annotatedSource, s)
            self.add(x, OWL_annotatedProperty, p)
            self.add(x, OWL_annotatedTarget, o)
            self.annotate(x, anns)

    def annotate(self, subject, anns: list) -> None:
        """TANN: each annotation on `subject`; annotations of annotations
        reified with owl:Annotation."""
        for prop, target, nested in anns:
            value = target.term
            self.add(subject, prop.term, value)
            if nested:
                y = self.bnode(self.node_span(prop))
                self.add(y, RDF_type, OWL_Annotation)
                self.add(y, OWL_annotatedSource, subject)
                self.add(y, OWL_annotatedProperty, prop.term)
                self.add(y, OWL_annotatedTarget, value)
                self.annotate(y, nested)

    def declare_kind(self, uri, kind: str) -> None:
        """Note that `uri` is declared a `kind`."""
        self.kinds[uri] = self.kinds.get(uri, frozenset()) | {kind}

    def kind(self, uri) -> str | None:
        """The property kind of `uri`, if declared (memoised: kinds are
        complete once the declaration pass has run, before anything asks)."""
        try:
            return self.property_kinds[uri]
        except KeyError:
            pass
        kinds = self.kinds.get(uri, ())
        found = next((k for k in ("ObjectProperty", "DataProperty", "AnnotationProperty") if k in kinds), None)
        self.property_kinds[uri] = found
        return found

    def is_datatype(self, uri) -> bool:
        if uri in BUILTIN_DATATYPES or str.startswith(uri, XSD_NS):
            return True
        return "Datatype" in self.kinds.get(uri, ())

    # ------------------------------------------------------------- passes
    def run(self) -> None:
        """Both passes."""
        doc = self.doc
        declarations = self.declare()
        if doc.ontology:  # imports and ontology annotations only come with `Ontology:`
            try:
                self.header()
            except TooDeep:
                self.too_deep(doc.ontology[2])
            except RecursionError:
                self.too_deep(doc.ontology[2], stack=True)
        self.declaration_axioms(declarations, self.entity_spans(declarations))
        handlers, prefix = self.frame_handlers, self.bnode_prefix
        for frame in doc.frames:
            self.tag, self.counter = f"{prefix}x{frame.keyword.start_pos}_", 0
            try:
                handlers[frame.kind](frame.keyword, frame.annotations, frame.subject, frame.sections)
            except TooDeep:
                self.too_deep(frame.keyword)
            except RecursionError:
                self.too_deep(frame.keyword, stack=True)

    def declare(self) -> list:
        """The declaration pass: every frame with a named subject declares
        it. Returns (kind, keyword, annotations, subject, the subject's span)
        for each such frame, in order."""
        declarations = []
        for kind, kw, anns, subject, _ in self.doc.frames:  # (each a manchester_frames.Frame)
            if kind in KIND_OF_FRAME and subject is not None and subject.tag == "N":
                self.declare_kind(subject.term, KIND_OF_FRAME[kind])
                declarations.append((kind, kw, anns, subject, self.node_span(subject)))
        return declarations

    def entity_spans(self, declarations: list) -> dict:
        """Each entity's span: its first frame, else its first mention.
        Returns entity -> first frame's span for the entities framed but
        never mentioned (as good as none: a frame's subject is a mention),
        which the declaration pass adds in its order."""
        first_frames: dict = {}
        for _, _, _, subject, span in declarations:
            first_frames.setdefault(subject.term, span)
        mentioned = self.doc.first_mention
        for uri, (start, end) in mentioned.items():
            span = first_frames.get(uri)
            self.spans[uri] = span if span is not None else self.doc.offsets_span(start, end)
        return {uri: span for uri, span in first_frames.items() if uri not in mentioned}

    def declaration_axioms(self, declarations: list, unmentioned: dict) -> None:
        """The declaration triples (none for the built-in vocabularies)."""
        for kind, kw, anns, subject, span in declarations:
            uri = subject.term
            if unmentioned and unmentioned.get(uri) == span:
                self.spans[uri] = span
            if not str.startswith(uri, RESERVED):  # (rdflib's URIRef.startswith takes no tuple)
                self.tag, self.counter = f"{self.bnode_prefix}d{kw.start_pos}_", 0
                try:
                    self.axiom(uri, RDF_type, DECLARATION_TYPES[kind], anns, span)
                except TooDeep:
                    self.too_deep(kw)
                except RecursionError:
                    self.too_deep(kw, stack=True)
            if anns:
                self.doc.warning("W0103", "annotations before a frame's subject (an annotated declaration) are an "
                                 "OWL API extension", kw)

    def too_deep(self, where, stack: bool = False) -> None:
        """Each translation step (the header, a declaration, a frame) is run
        so that nesting past `--max-depth` (expressions, annotations on
        annotations) becomes this diagnostic and the next step goes on;
        `stack`: Python's stack ran out first (a shape that recurses more per
        level), said as that, not as the user's bound."""
        if stack:
            self.doc.error("E0108", "expression nests too deeply to translate: Python's stack ran out before the "
                           f"nesting limit of {self.limits.max_depth} levels (lower --max-depth, or nest less)", where)
            return
        self.doc.error("E0108", "expression nests too deeply to translate: " + too_deep_message(self.limits), where)

    def header(self) -> None:
        doc = self.doc
        onto = None
        if doc.ontology:
            iri, version, kw = doc.ontology
            onto = iri.term if iri else self.bnode(self.span(kw))
            self.add(onto, RDF_type, OWL_Ontology)
            self.spans.setdefault(onto, self.span(kw, iri.end if iri else kw))
            if version:
                self.add(onto, OWL_versionIRI, version.term)
        if (doc.imports or doc.ontology_annotations) and onto is None:
            onto = self.bnode(None)
            self.add(onto, RDF_type, OWL_Ontology)
        for imp in doc.imports:
            self.add(onto, OWL_imports, imp.term)
        if doc.ontology_annotations:
            self.annotate(onto, doc.ontology_annotations)

    # ------------------------------------------------------------- frames
    def frame_Class(self, kw, anns, subject, sections) -> None:
        doc = self.doc
        named = subject.tag == "N"
        if not named:
            doc.warning("W0102", "a class expression as the subject of `Class:` (a general class axiom) is an "
                        "OWL API extension", subject.start, subject.end)
        for kw_tok, section, sec_anns, items in sections:
            p = CLASS_AXIOMS.get(section)
            if p is not None:
                for item_anns, d in items:
                    span = self.node_span(d)
                    self.axiom(self.ce(subject), p, self.ce(d, span), item_anns, span)
            elif section == "Annotations":
                if self.need_named(subject, kw_tok):
                    self.annotation_assertions(subject.term, items)
            elif section == "DisjointUnionOf":
                if self.need_named(subject, kw_tok) and self.need_two(items, kw_tok):
                    span = self.span(kw_tok, items[-1].end)
                    self.axiom(subject.term, OWL_disjointUnionOf, self.rdf_list([self.ce(d) for d in items], span),
                               sec_anns, span)
            elif section == "HasKey":
                span = self.span(kw_tok, items[-1].end)
                # the mapping lists object properties first, then data properties
                ordered = ([p for p in items if p.tag == "inv" or self.kind(p.term) != "DataProperty"]
                           + [p for p in items if p.tag == "N" and self.kind(p.term) == "DataProperty"])
                self.axiom(self.ce(subject), OWL_hasKey, self.rdf_list([self.pe(p) for p in ordered], span),
                           sec_anns, span)

    def frame_ObjectProperty(self, kw, anns, subject, sections, kind="ObjectProperty") -> None:
        doc = self.doc
        if subject.tag != "N":
            doc.warning("W0104", "an inverse property as the subject of a property frame is an OWL API extension",
                        subject.start, subject.end)
        allowed = PROPERTY_SECTIONS[kind]
        for kw_tok, section, sec_anns, items in sections:
            if section not in allowed:
                doc.error("E0105", f"`{section}:` is not allowed in a {kind} frame "
                          f"(allowed: {', '.join(s + ':' for s in sorted(allowed))})", kw_tok)
                continue
            if section == "Annotations":
                if self.need_named(subject, kw_tok):
                    self.annotation_assertions(subject.term, items)
            elif section in ("Domain", "Range"):
                p = RDFS_domain if section == "Domain" else RDFS_range
                for item_anns, d in items:
                    if kind == "AnnotationProperty":
                        if d.tag != "N":
                            doc.error("E0111", f"the {section.lower()} of an annotation property must be an IRI",
                                      d.start, d.end)
                            continue
                        target = d.term
                    elif section == "Range" and kind == "DataProperty":
                        target = self.dr(d)
                    else:
                        target = self.ce(d)
                    self.axiom(self.pe(subject), p, target, item_anns, self.node_span(d))
            elif section == "Characteristics":
                for item_anns, tok in items:
                    name = str(tok)
                    if kind == "DataProperty" and name != "Functional":
                        doc.error("E0105", f"a data property can only be Functional, not {name}", tok)
                        continue
                    self.axiom(self.pe(subject), RDF_type, CHARACTERISTICS[name], item_anns, self.span(tok))
            elif section in PROPERTY_AXIOMS:
                p = PROPERTY_AXIOMS[section]
                for item_anns, q in items:
                    self.axiom(self.pe(subject), p, self.pe(q), item_anns, self.node_span(q))
            elif section == "SubPropertyChain":
                span = self.span(kw_tok, items[-1].end)
                self.axiom(self.pe(subject), OWL_propertyChainAxiom,
                           self.rdf_list([self.pe(q) for q in items], span), sec_anns, span)

    def frame_DataProperty(self, kw, anns, subject, sections) -> None:
        self.frame_ObjectProperty(kw, anns, subject, sections, kind="DataProperty")

    def frame_AnnotationProperty(self, kw, anns, subject, sections) -> None:
        self.frame_ObjectProperty(kw, anns, subject, sections, kind="AnnotationProperty")

    def frame_Individual(self, kw, anns, subject, sections) -> None:
        a = subject.term
        for kw_tok, section, sec_anns, items in sections:
            if section == "Types":
                for item_anns, d in items:
                    span = self.node_span(d)
                    self.axiom(a, RDF_type, self.ce(d, span), item_anns, span)
            elif section == "Facts":
                for negative, prop, value, item_anns in items:
                    self.fact(a, negative, prop, value, item_anns)
            elif section == "Annotations":
                self.annotation_assertions(a, items)
            elif section in ("SameAs", "DifferentFrom"):
                p = OWL_sameAs if section == "SameAs" else OWL_differentFrom
                for item_anns, b in items:
                    self.axiom(a, p, b.term, item_anns, self.node_span(b))

    def fact(self, a, negative: bool, prop, value, anns: list) -> None:
        p = prop.term
        is_literal = value.tag == "L"
        kind = self.kind(p)
        if kind == "DataProperty" and not is_literal:
            self.doc.error("E0106", f"'{self.text[prop.start:prop.end]}' is a data property: its value must be a literal",
                           value.start, value.end)
            return
        if kind == "ObjectProperty" and is_literal:
            self.doc.error("E0106", f"'{self.text[prop.start:prop.end]}' is an object property: its value must be "
                           "an individual",
                           value.start, value.end)
            return
        span = self.span(prop.start, value.end)
        if not negative:
            self.axiom(a, p, value.term, anns, span)
            return
        x = self.bnode(span)
        self.add(x, RDF_type, OWL_NegativePropertyAssertion)
        self.add(x, OWL_sourceIndividual, a)
        self.add(x, OWL_assertionProperty, p)
        self.add(x, OWL_targetValue if is_literal else OWL_targetIndividual, value.term)
        self.annotate(x, anns)

    def frame_Datatype(self, kw, anns, subject, sections) -> None:
        for kw_tok, section, sec_anns, items in sections:
            if section == "Annotations":
                self.annotation_assertions(subject.term, items)
            else:
                for item_anns, d in items:
                    self.axiom(subject.term, OWL_equivalentClass, self.dr(d), item_anns, self.node_span(d))

    def frame_EquivalentClasses(self, kw, anns, _, items) -> None:
        if self.need_two(items, kw):
            for c, d in zip(items, items[1:]):
                self.axiom(self.ce(c), OWL_equivalentClass, self.ce(d), anns, self.span(kw, d.end))

    def frame_DisjointClasses(self, kw, anns, _, items) -> None:
        self.nary(kw, anns, items, self.ce, OWL_disjointWith, OWL_AllDisjointClasses)

    def frame_EquivalentProperties(self, kw, anns, _, items) -> None:
        if self.need_two(items, kw):
            for p, q in zip(items, items[1:]):
                self.axiom(self.pe(p), OWL_equivalentProperty, self.pe(q), anns, self.span(kw, q.end))

    def frame_DisjointProperties(self, kw, anns, _, items) -> None:
        self.nary(kw, anns, items, self.pe, OWL_propertyDisjointWith, OWL_AllDisjointProperties)

    def frame_SameIndividual(self, kw, anns, _, items) -> None:
        if self.need_two(items, kw):
            for a, b in zip(items, items[1:]):
                self.axiom(a.term, OWL_sameAs, b.term, anns, self.span(kw, b.end))

    def frame_DifferentIndividuals(self, kw, anns, _, items) -> None:
        self.nary(kw, anns, items, lambda n: n.term, OWL_differentFrom, OWL_AllDifferent)

    def nary(self, kw, anns, items, translate, binary, all_type) -> None:
        """Two members: one triple; more: an owl:All... node with owl:members."""
        if not self.need_two(items, kw):
            return
        span = self.span(kw, items[-1].end)
        if len(items) == 2:
            self.axiom(translate(items[0]), binary, translate(items[1]), anns, span)
            return
        x = self.bnode(span)
        self.add(x, RDF_type, all_type)
        self.add(x, OWL_members, self.rdf_list([translate(n) for n in items], span))
        self.annotate(x, anns)

    def annotation_assertions(self, subject, items) -> None:
        for prop, target, nested in items:
            self.axiom(subject, prop.term, target.term, nested, self.span(prop.start, target.end))

    def need_named(self, subject, kw_tok) -> bool:
        if subject.tag in ("N", "B"):
            return True
        self.doc.error("E0104", f"`{kw_tok}` needs a named subject, not an expression", kw_tok)
        return False

    def need_two(self, items, kw_tok) -> bool:
        if len(items) >= 2:
            return True
        self.doc.error("E0109", f"`{kw_tok}` needs at least two items", kw_tok)
        return False

    # -------------------------------------------------------- expressions
    def pe(self, node) -> Node:
        """An object/data/annotation property expression."""
        if node.tag == "inv":
            x = self.bnode(self.node_span(node))
            self.add(x, OWL_inverseOf, node.property.term)
            return x
        return node.term

    def ce(self, node, span: Span | None = None) -> Node:
        """A class expression (Table 13); `span`: the node's, when the
        caller has made it already."""
        return node.term if node.tag == "N" else self.expr(node, False, 0, span)

    def dr(self, node) -> Node:
        """A data range (Table 12)."""
        return self.expr(node, True, 0)

    def data_shaped(self, node, depth: int = 0) -> bool:
        """Does the expression look like a data range (literals, facets, datatypes)?"""
        tag = node.tag
        if depth > self.max_depth:
            raise TooDeep()
        if tag == "N":
            return self.is_datatype(node.term)
        if tag in ("facets", "L"):
            return True
        if tag == "oneof":
            return any(n.tag == "L" for n in node.items)
        if tag in ("and", "or"):
            return any(self.data_shaped(n, depth + 1) for n in node.items)
        if tag == "not":
            return self.data_shaped(node.operand, depth + 1)
        return False

    def restriction_is_data(self, prop, filler) -> bool:
        if prop.tag == "inv":
            return False
        kind = self.kind(prop.term)
        if kind is not None:
            return kind == "DataProperty"
        return filler is not None and self.data_shaped(filler)

    def expr(self, node, data: bool, depth: int, span: Span | None = None) -> Node:
        """A class expression or (`data`) a data range: a named one is its
        IRI, any other a blank node (`span`: the node's, if made already)."""
        if depth > self.max_depth:
            raise TooDeep()
        if node.tag == "N":
            return node.term
        if span is None:
            span = self.node_span(node)
        # anything else the grammar builds is a restriction
        return self.expr_handlers.get(node.tag, self.restriction)(node, data, depth, span)

    def boolean(self, node, data: bool, depth: int, span: Span) -> Node:
        members = [self.expr(n, data, depth + 1) for n in node.items]
        x = self.bnode(span)
        self.add(x, RDF_type, RDFS_Datatype if data else OWL_Class)
        self.add(x, OWL_intersectionOf if node.tag == "and" else OWL_unionOf, self.rdf_list(members, span))
        return x

    def complement(self, node, data: bool, depth: int, span: Span) -> Node:
        inner = self.expr(node.operand, data, depth + 1)
        x = self.bnode(span)
        self.add(x, RDF_type, RDFS_Datatype if data else OWL_Class)
        self.add(x, OWL_datatypeComplementOf if data else OWL_complementOf, inner)
        return x

    def one_of(self, node, data: bool, depth: int, span: Span) -> Node:
        doc = self.doc
        items = node.items
        literals = [n for n in items if n.tag == "L"]
        if literals and len(literals) != len(items):
            doc.error("E0106", "a {...} enumeration mixes literals and individuals", node.start, node.end)
        elif data and not literals:
            doc.error("E0106", "a data range enumerates literals, not individuals", node.start, node.end)
        elif not data and literals:
            doc.error("E0106", "a class expression was expected here, not an enumeration of literals",
                      node.start, node.end)
        x = self.bnode(span)
        self.add(x, RDF_type, RDFS_Datatype if data else OWL_Class)
        self.add(x, OWL_oneOf, self.rdf_list([n.term for n in items], span))
        return x

    def facets(self, node, data: bool, depth: int, span: Span) -> Node:
        if not data:
            self.doc.error("E0106", "a datatype restriction is a data range, not a class expression",
                           node.start, node.end)
        x = self.bnode(span)
        self.add(x, RDF_type, RDFS_Datatype)
        self.add(x, OWL_onDatatype, node.datatype.term)
        restrictions = []
        for facet in node.facets:
            y = self.bnode(self.node_span(facet.literal))
            self.add(y, facet.iri, facet.literal.term)
            restrictions.append(y)
        self.add(x, OWL_withRestrictions, self.rdf_list(restrictions, span))
        return x

    def restriction(self, node, data: bool, depth: int, span: Span) -> Node:
        """Table 13: only in class expressions."""
        doc = self.doc
        if data:
            doc.error("E0106", "a restriction is a class expression, not a data range", node.start, node.end)
        tag, prop = node.tag, node.property
        x = self.bnode(span)
        self.add(x, RDF_type, OWL_Restriction)
        self.add(x, OWL_onProperty, self.pe(prop))
        if tag in ("some", "only"):
            filler = node.filler
            is_data = self.restriction_is_data(prop, filler)
            self.add(x, RESTRICTION_VALUE[tag], self.expr(filler, is_data, depth + 1))
        elif tag == "value":
            self.add(x, OWL_hasValue, node.filler.term)
        elif tag == "self":
            self.add(x, OWL_hasSelf, Literal(True))
        else:  # min / max / exactly
            n_tok, filler = node.count, node.filler
            if str(n_tok).startswith(("-", "+")):
                doc.error("E0110", f"a cardinality is a non-negative integer without sign, not {n_tok}", n_tok)
            n = Literal(str(n_tok).lstrip("+-"), datatype=XSD_nonNegativeInteger)
            is_data = self.restriction_is_data(prop, filler)
            top = RDFS_Literal if is_data else OWL_Thing
            unqualified, qualified = CARDINALITY[tag]
            if filler is None or (filler.tag == "N" and filler.term == top):
                self.add(x, unqualified, n)
            else:
                self.add(x, qualified, n)
                self.add(x, OWL_onDataRange if is_data else OWL_onClass, self.expr(filler, is_data, depth + 1))
        return x


def _annotation_key(anns: list) -> tuple:
    return tuple(sorted((a.property.term, a.value.term, _annotation_key(a.annotations)) for a in anns))

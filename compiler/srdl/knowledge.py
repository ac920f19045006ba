"""Graph -> Knowledge: the class hierarchy and SRDL dependencies of an ontology.

This is extraction (rdflib is allowed here): it reads `rdfs:subClassOf`,
`owl:equivalentClass`, `owl:intersectionOf`, restrictions on `srdl2:dependsOn`
and its sub-properties (dependsOnCapability, dependsOnComponent, ...),
`hasCapability` restrictions on robot classes, the typed individuals a
robot could be given (maps, object models; for an object model, which of
the classes it models it states a joint of, read by compiler/object_model.py)
and what each individual is a part of (`properPhysicalParts`, `hingedTo`).
Everything after it is pure.
"""
from __future__ import annotations

from rdflib import OWL, RDF, RDFS, BNode, Graph, URIRef
from rdflib.collection import Collection

from ..diagnostics import Reporter
from ..frontend import Ontology
from ..object_reader import read_models
from .model import (DEPENDS_ON, DEPENDS_ON_CAPABILITY, DEPENDS_ON_COMPONENT, HAS_CAPABILITY, PART_OF,
                    PROVIDES_MODEL_FOR, ClassExpr, Dependency, Knowledge, Offer)

_SKIP_TYPES = (str(OWL), str(RDF), str(RDFS))

# The SRDL core is built in, so a robot file read without its imports still
# matches: these are the property hierarchy srdl2*.owl declare.
_CORE_SUBPROPERTIES = {
    DEPENDS_ON_CAPABILITY: (DEPENDS_ON,),
    DEPENDS_ON_COMPONENT: (DEPENDS_ON,),
}


def _sub_properties(graph: Graph, root: str) -> dict[str, str]:
    """Every property below `root` (rdfs:subPropertyOf*), mapped to the kind
    it implies: "capability", "component" or "auto" (decided by the target)."""
    parents: dict[str, set[str]] = {k: set(v) for k, v in _CORE_SUBPROPERTIES.items()}
    for s, o in graph.subject_objects(RDFS.subPropertyOf):
        if isinstance(s, URIRef) and isinstance(o, URIRef):
            parents.setdefault(str(s), set()).add(str(o))

    def reaches(p: str, target: str) -> bool:
        seen, stack = set(), [p]
        while stack:
            x = stack.pop()
            if x == target:
                return True
            if x not in seen:
                seen.add(x)
                stack.extend(parents.get(x, ()))
        return False

    out = {root: "auto"}
    for p in sorted(parents):
        if reaches(p, root):
            out[p] = ("capability" if reaches(p, DEPENDS_ON_CAPABILITY)
                      else "component" if reaches(p, DEPENDS_ON_COMPONENT) else "auto")
    return out


def class_expr(graph: Graph, node) -> ClassExpr | None:
    """An OWL class expression as a ClassExpr, or None when it is not one we match on."""
    if isinstance(node, URIRef):
        return ClassExpr.named(str(node))
    if not isinstance(node, BNode):
        return None
    for op, pred in (("or", OWL.unionOf), ("and", OWL.intersectionOf)):
        head = graph.value(node, pred)
        if head is not None:
            args = [class_expr(graph, m) for m in Collection(graph, head)]
            if not args or any(a is None for a in args):
                return None
            return ClassExpr(op, "", tuple(sorted(args, key=repr)))
    prop = graph.value(node, OWL.onProperty)
    if isinstance(prop, URIRef):
        filler = graph.value(node, OWL.someValuesFrom) or graph.value(node, OWL.onClass)
        if filler is not None:
            inner = class_expr(graph, filler)
            return None if inner is None else ClassExpr("some", str(prop), (inner,))
        value = graph.value(node, OWL.hasValue)
        if isinstance(value, URIRef):
            return ClassExpr("value", str(prop), (), str(value))
    return None


def _restriction(graph: Graph, node) -> tuple[str, object] | None:
    """(property, filler) of an existential restriction node."""
    if not isinstance(node, BNode):
        return None
    prop = graph.value(node, OWL.onProperty)
    filler = graph.value(node, OWL.someValuesFrom)
    if filler is None:
        filler = graph.value(node, OWL.onClass)  # qualified cardinality: min/exactly n C
    if isinstance(prop, URIRef) and filler is not None:
        return str(prop), filler
    return None


def extract_knowledge(graph: Graph, spans: dict | None = None, source: str | None = None) -> Knowledge:
    """Read the SRDL-relevant part of `graph` (already in one vocabulary)."""
    spans = spans or {}
    dep_props = _sub_properties(graph, DEPENDS_ON)
    cap_props = set(_sub_properties(graph, HAS_CAPABILITY))
    parents: dict[str, set[str]] = {}
    deps: dict[str, set[Dependency]] = {}
    caps: dict[str, set[str]] = {}
    defs: dict[str, set[ClassExpr]] = {}
    known_spans = {}

    def supers(cls: str, node, defining: bool) -> None:
        if isinstance(node, URIRef):
            parents.setdefault(cls, set()).add(str(node))
            return
        r = _restriction(graph, node)
        if r is not None:
            prop, filler = r
            if prop in dep_props:
                target = class_expr(graph, filler)
                if target is not None:
                    deps.setdefault(cls, set()).add(Dependency(dep_props[prop], prop, target, cls, spans.get(node)))
            elif prop in cap_props:
                target = class_expr(graph, filler)
                if target is not None:
                    caps.setdefault(cls, set()).update(target.named_classes())
            return
        head = graph.value(node, OWL.intersectionOf)
        if head is not None:
            for member in Collection(graph, head):
                supers(cls, member, defining)

    for s, o in graph.subject_objects(RDFS.subClassOf):
        if isinstance(s, URIRef):
            parents.setdefault(str(s), set())
            supers(str(s), o, False)
    for s, o in graph.subject_objects(OWL.equivalentClass):
        if not isinstance(s, URIRef):
            continue
        if isinstance(o, URIRef):  # equivalent named classes: each is the other's superclass
            parents.setdefault(str(s), set()).add(str(o))
            parents.setdefault(str(o), set()).add(str(s))
            continue
        supers(str(s), o, True)
        expr = class_expr(graph, o)
        if expr is not None:
            defs.setdefault(str(s), set()).add(expr)
    for s in graph.subjects(RDF.type, OWL.Class):
        if isinstance(s, URIRef):
            parents.setdefault(str(s), set())
    for node in parents:
        span = spans.get(URIRef(node))
        if span is not None:
            known_spans[node] = span
    for cls in list(parents):
        parents[cls].discard(cls)

    return Knowledge(parents={k: tuple(sorted(v)) for k, v in sorted(parents.items())},
                     dependencies={k: tuple(sorted(v, key=repr)) for k, v in sorted(deps.items())},
                     robot_capabilities={k: tuple(sorted(v)) for k, v in sorted(caps.items())},
                     definitions={k: tuple(sorted(v, key=repr)) for k, v in sorted(defs.items())},
                     offers=_offers(graph, spans, source), spans=known_spans,
                     sources=(source,) if source else (), wholes=_wholes(graph))


def _wholes(graph: Graph) -> dict[str, tuple[str, ...]]:
    out: dict[str, set[str]] = {}
    for prop, direction in sorted(PART_OF.items()):
        for s, o in graph.subject_objects(URIRef(prop)):
            if isinstance(s, URIRef) and isinstance(o, URIRef) and s != o:
                part, whole = (o, s) if direction == "whole" else (s, o)
                out.setdefault(str(part), set()).add(str(whole))
    return {k: tuple(sorted(v)) for k, v in sorted(out.items())}


def jointed_classes(graph: Graph, spans: dict | None = None, source: str | None = None) -> dict[str, tuple[str, ...]]:
    """Object model IRI -> the classes it models, for every object model in
    `graph` that states a joint (a HingedJoint or PrismaticJoint part, as
    compiler/object_model.py reads them). Problems in the models are the
    model reader's to report (`--emit model`), not matching's: not reported here."""
    if not any(True for p in PROVIDES_MODEL_FOR for _ in graph.triples((None, URIRef(p), None))):
        return {}
    models = read_models(Ontology(source or "", None, graph, graph, spans or {}), Reporter())
    return {m.iri: tuple(sorted(m.classes)) for m in models if m.joints}


def _offers(graph: Graph, spans: dict, source: str | None = None) -> tuple[Offer, ...]:
    """Every named individual with a class: what loaded ontologies describe.
    Matching keeps only those a robot can be given (knowledge.is_acquirable)."""
    jointed = jointed_classes(graph, spans, source)
    types: dict[str, set[str]] = {}
    for s, o in graph.subject_objects(RDF.type):
        if isinstance(s, URIRef) and isinstance(o, URIRef) and not str(o).startswith(_SKIP_TYPES):
            types.setdefault(str(s), set()).add(str(o))
    out = []
    for iri in sorted(types):
        models = sorted({str(m) for p in PROVIDES_MODEL_FOR for m in graph.objects(URIRef(iri), URIRef(p))
                         if isinstance(m, URIRef)})
        out.append(Offer(iri, tuple(sorted(types[iri])), tuple(models), spans.get(URIRef(iri)), jointed.get(iri, ())))
    return tuple(out)


__all__ = ["extract_knowledge", "class_expr", "jointed_classes"]

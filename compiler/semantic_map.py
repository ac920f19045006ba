"""Semantic environment map -> the world description (compiler/world.py).

RoboEarth maps (`map_hospital_room.owl`, `environment_map.owl`) describe each
object by its classes, `depthOfObject`/`widthOfObject`/`heightOfObject`
(along the object's x, y, z axes), its parts (`properPhysicalParts`), doors'
`hingedTo`, and its pose as the `eventOccursAt` RotationMatrix3D
(`m00`..`m33`) of the latest `SemanticMapPerception` whose `objectActedOn`
it is.  This module reads those facts, and the map's class hierarchy, out of
the front end's graph into `MapObject` records and a `SemanticMap`, so the
runtime builds a scene from data and never touches RDF. Sizes and the
matrices' translations typed with a QUDT unit (`"39"^^unit:CentiM`) are
read in metres (compiler/units.py); an unknown unit is error E0720 at its
literal.

The class table (runtime/worlds/object_classes.omn, loaded with the map by
the session) gives per-class details the maps lack (`ClassDetails`); an
object without a size gets its class's (note N0740). `stated_types` reads
what a recipe's graph says its objects are, for binding them (world.py).
"""
from __future__ import annotations

import math
import re

from rdflib import RDFS, URIRef

from .diagnostics import Abort, Reporter, Span
from .ir import local_name
from .literals import literal_span
from .literals import number as in_si
from .namespaces import KNOWROB
from .units import LENGTH, RATIO, UnitError
from .world import ClassDetails, MapObject, SemanticMap

RDF_TYPE = "http://www.w3.org/1999/02/22-rdf-syntax-ns#type"
_OWL = "http://www.w3.org/2002/07/owl#"
_MATRIX = tuple(f"m{i}{j}" for i in range(4) for j in range(4))
_TRANSLATION = ("m03", "m13", "m23")  # lengths; the other entries are plain numbers
# Whole rooms and the address chain are map structure, not things in the room.
_NOT_BODIES = re.compile(r"(Room|Level|Building|Street|City|Map|Construction)", re.I)
CLASSES = "http://recompile.org/kb/object-classes.owl#"  # the class table's vocabulary
CLASS_TABLE = "runtime/worlds/object_classes.omn"  # how notes name it


def _span_finder(path: str):
    """Where `rdf:about="...#name"` (or rdf:ID) defines a node, for diagnostics."""
    try:
        with open(path, encoding="utf-8", errors="replace") as f:
            lines = f.read().splitlines()
    except OSError:
        lines = []

    def find(iri: str) -> Span:
        name = local_name(iri)
        pat = re.compile(r'(rdf:about|rdf:ID)="[^"]*?' + re.escape(name) + r'"')
        for no, text in enumerate(lines, 1):
            m = pat.search(text)
            if m:
                return Span(path, no, m.start() + 1)
        # Manchester: `Individual: name`
        for no, text in enumerate(lines, 1):
            col = text.find(f"Individual: {name}")
            if col < 0:
                col = text.find(f"Individual: <{iri}>")
            if col >= 0:
                return Span(path, no, col + 1)
        return Span(path, 1, 1)

    return find


def read_map(ontology, reporter: Reporter) -> SemanticMap:
    """The objects of a semantic map (a front-end Ontology) and its class
    hierarchy; errors (bad matrices, no objects) abort."""
    g = ontology.graph
    k = lambda name: URIRef(KNOWROB + name)  # noqa: E731
    span_of = _span_finder(ontology.path)

    def number(node, prop: str, default=None, quantity=LENGTH):
        value = g.value(node, k(prop))
        if value is None:
            return default
        try:
            number = in_si(value, quantity)
        except UnitError as exc:
            reporter.error("E0720", f"{local_name(str(node))}: {prop}: {exc}",
                           literal_span(span_of(str(node)), prop, str(value)))
            return math.nan  # reported: the callers skip non-finite values
        except (TypeError, ValueError):
            reporter.error("E0702", f"{local_name(str(node))}: {prop} is not a number: {value!s}",
                           span_of(str(node)))
            return default
        if not math.isfinite(number):  # NaN or infinity: a scene cannot be built from it
            reporter.error("E0704", f"{local_name(str(node))}: {prop} is not a finite number: {value!s}",
                           span_of(str(node)))
        return number

    # The latest perception of each object is its pose (timepoints sort by name).
    perceptions: dict[str, tuple[str, object]] = {}
    for perception in sorted(g.subjects(k("objectActedOn"), None), key=str):
        for obj in sorted(g.objects(perception, k("objectActedOn")), key=str):
            at = g.value(perception, k("eventOccursAt"))
            if at is None:
                continue
            stamp = str(g.value(perception, k("startTime")) or "")
            key = str(obj)
            if key not in perceptions or stamp >= perceptions[key][0]:
                perceptions[key] = (stamp, at)

    candidates = set(perceptions)
    for prop in ("widthOfObject", "depthOfObject", "heightOfObject"):
        candidates.update(str(s) for s in g.subjects(k(prop), None) if isinstance(s, URIRef))

    objects, rooms = [], []  # a posed room is where the robot starts, not a body
    for iri in sorted(candidates):
        node = URIRef(iri)
        types = tuple(sorted(str(t) for t in g.objects(node, URIRef(RDF_TYPE))
                             if isinstance(t, URIRef) and not str(t).startswith(_OWL)))
        structure = any(_NOT_BODIES.search(local_name(t)) for t in types) and not any(
            re.search(r"Furniture|Cabinet|Bed|Table", local_name(t)) for t in types)
        if structure and not (iri in perceptions and any("Room" in local_name(t) for t in types)):
            continue
        size = (number(node, "depthOfObject", 0.0), number(node, "widthOfObject", 0.0),
                number(node, "heightOfObject", 0.0))
        if not all(math.isfinite(s) for s in size if s is not None):
            continue  # reported by number()
        if any(s is None or s < 0 for s in size):
            reporter.error("E0702", f"{local_name(iri)}: object sizes must be non-negative numbers", span_of(iri))
            continue
        pose = None
        if iri in perceptions:
            matrix = perceptions[iri][1]
            values = [number(matrix, m, quantity=LENGTH if m in _TRANSLATION else RATIO) for m in _MATRIX]
            missing = [m for m, v in zip(_MATRIX[:12], values[:12]) if v is None]
            if missing:
                reporter.error("E0703", f"{local_name(iri)}: pose matrix {local_name(str(matrix))} lacks "
                               f"{', '.join(missing)}", span_of(str(matrix)))
                continue
            if not all(math.isfinite(v) for v in values if v is not None):
                continue  # reported by number()
            rows = [values[4 * i:4 * i + 4] for i in range(3)] + [[0.0, 0.0, 0.0, 1.0]]
            pose = tuple(tuple(float(v) for v in row) for row in rows)
        parts = tuple(sorted(str(p) for p in g.objects(node, k("properPhysicalParts")) if isinstance(p, URIRef)))
        hinged = g.value(node, k("hingedTo"))
        (rooms if structure else objects).append(
            MapObject(iri, types, tuple(float(s) for s in size), pose, parts,
                      str(hinged) if hinged is not None else None, span_of(iri)))
    subclasses = subclass_index(g)
    classes = read_classes(g)
    objects = [_sized(o, classes, subclasses, reporter) for o in objects]
    reporter.check()
    if not any(o.pose is not None for o in objects):
        reporter.error("E0701", "not a semantic environment map: no object has a pose "
                       "(SemanticMapPerception objectActedOn X; eventOccursAt a RotationMatrix3D)",
                       Span(ontology.path, 1, 1))
        raise Abort()
    return SemanticMap(ontology.path, ontology.iri, tuple(objects), subclasses, classes,
                       rooms=tuple(o for o in rooms if o.pose is not None))


def read_classes(graph) -> dict[str, ClassDetails]:
    """The class table's entries in `graph` (the `oc:` annotations of classes), by class IRI."""
    def value(cls, prop, kind=float):
        v = graph.value(cls, URIRef(CLASSES + prop))
        try:
            return None if v is None else kind(v.toPython() if kind is not str else str(v))
        except (TypeError, ValueError):
            return None

    subjects = {s for p in ("depth", "columns", "hingeEdge", "handleInset", "panelThickness")
                for s in graph.subjects(URIRef(CLASSES + p), None) if isinstance(s, URIRef)}
    out = {}
    for cls in sorted(subjects, key=str):
        size = tuple(value(cls, p) for p in ("depth", "width", "height"))
        grid = (value(cls, "columns", int), value(cls, "rows", int))
        compartment = tuple(int(v) for v in (value(cls, "doorCompartment", str) or "").split() if v.isdigit())
        out[str(cls)] = ClassDetails(str(cls), size if None not in size else None,
                                     grid if None not in grid else None, value(cls, "hingeEdge", str),
                                     value(cls, "handleInset"), value(cls, "panelThickness"),
                                     compartment if len(compartment) == 2 else None)
    return out


def _sized(o: MapObject, classes, subclasses, reporter: Reporter) -> MapObject:
    """`o` with its class's size where the map gives none (every side 0)."""
    if any(o.size):
        return o
    semantic_map = SemanticMap("", None, (), subclasses, classes)
    details = semantic_map.details(o)
    if details is None or details.size is None:
        return o
    reporter.note("N0740", f"{o.name} has no size in the map: a {local_name(details.iri)}'s "
                  f"{' x '.join(f'{v:.2f}' for v in details.size)} m ({CLASS_TABLE})", o.span)
    return MapObject(o.iri, o.types, details.size, o.pose, o.parts, o.hinged_to, o.span)


def stated_types(graph, iris) -> dict[str, tuple[str, ...]]:
    """The named classes `graph` (a recipe's) asserts of each of `iris`, sorted."""
    return {iri: tuple(sorted(str(t) for t in graph.objects(URIRef(iri), URIRef(RDF_TYPE))
                              if isinstance(t, URIRef) and not str(t).startswith(_OWL)))
            for iri in iris}


def is_map(ontology) -> bool:
    """Does the graph hold a posed object (a perception `objectActedOn` X,
    `eventOccursAt` a matrix), which is what makes a file a map to read_map?"""
    g = ontology.graph
    return any(g.value(p, URIRef(KNOWROB + "eventOccursAt")) is not None
               for p in g.subjects(URIRef(KNOWROB + "objectActedOn"), None))


def subclass_index(graph) -> dict[str, frozenset[str]]:
    """class IRI -> every named subclass (transitive), from an rdflib graph."""
    direct: dict[str, set[str]] = {}
    for sub, sup in graph.subject_objects(RDFS.subClassOf):
        if isinstance(sub, URIRef) and isinstance(sup, URIRef):
            direct.setdefault(str(sup), set()).add(str(sub))
    out = {}
    for cls in sorted(direct):
        seen: set[str] = set()
        todo = [cls]
        while todo:
            for s in sorted(direct.get(todo.pop(), ())):
                if s not in seen:
                    seen.add(s)
                    todo.append(s)
        out[cls] = frozenset(seen)
    return out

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
    reader = _MapReader(g, k, reporter, _span_finder(ontology.path))
    perceptions = reader.latest_perceptions()
    objects, rooms = [], []  # a posed room is where the robot starts, not a body
    for iri in sorted(reader.candidates(perceptions)):
        read = reader.map_object(URIRef(iri), perceptions)
        if read is not None:
            obj, structure = read
            (rooms if structure else objects).append(obj)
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


class _MapReader:
    """The facts of one map's graph `g`, read object by object; `k` makes a KnowRob
    IRI of a local name, `span_of` finds where the map file defines a node. Every
    reading that fails is an error on `reporter` and None (the object is skipped)."""

    def __init__(self, g, k, reporter: Reporter, span_of):
        self.g, self.k, self.reporter, self.span_of = g, k, reporter, span_of

    def number(self, node, prop: str, default=None, quantity=LENGTH):
        """`prop` of `node` in SI units: `default` when absent or not a number (E0702),
        NaN for an unknown unit (E0720); a non-finite value is returned, reported (E0704)."""
        value = self.g.value(node, self.k(prop))
        if value is None:
            return default
        try:
            number = in_si(value, quantity)
        except UnitError as exc:
            self.reporter.error("E0720", f"{local_name(str(node))}: {prop}: {exc}",
                                literal_span(self.span_of(str(node)), prop, str(value)))
            return math.nan  # reported: the callers skip non-finite values
        except (TypeError, ValueError):
            self.reporter.error("E0702", f"{local_name(str(node))}: {prop} is not a number: {value!s}",
                                self.span_of(str(node)))
            return default
        if not math.isfinite(number):  # NaN or infinity: a scene cannot be built from it
            self.reporter.error("E0704", f"{local_name(str(node))}: {prop} is not a finite number: {value!s}",
                                self.span_of(str(node)))
        return number

    def latest_perceptions(self) -> dict[str, tuple[str, object]]:
        """Object IRI -> (start time, pose matrix node) of its latest perception with an
        `eventOccursAt` (timepoints sort by name; of equal ones the last by IRI)."""
        g, k = self.g, self.k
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
        return perceptions

    def candidates(self, perceptions) -> set[str]:
        """The IRIs that may be objects: the perceived ones and those with a size."""
        found = set(perceptions)
        for prop in ("widthOfObject", "depthOfObject", "heightOfObject"):
            found.update(str(s) for s in self.g.subjects(self.k(prop), None) if isinstance(s, URIRef))
        return found

    def types(self, node) -> tuple[str, ...]:
        """The sorted IRIs of `node`'s classes, OWL's own (owl:NamedIndividual) left out."""
        return tuple(sorted(str(t) for t in self.g.objects(node, URIRef(RDF_TYPE))
                            if isinstance(t, URIRef) and not str(t).startswith(_OWL)))

    def size(self, iri: str, node) -> tuple[float, float, float] | None:
        """(depth, width, height) in metres, 0 for a side not given; None when one is
        reported already (not finite) or negative (E0702)."""
        size = (self.number(node, "depthOfObject", 0.0), self.number(node, "widthOfObject", 0.0),
                self.number(node, "heightOfObject", 0.0))
        if not all(math.isfinite(s) for s in size if s is not None):
            return None  # reported by number()
        if any(s is None or s < 0 for s in size):
            self.reporter.error("E0702", f"{local_name(iri)}: object sizes must be non-negative numbers",
                                self.span_of(iri))
            return None
        return size

    def pose(self, iri: str, matrix) -> tuple | None:
        """The 4x4 pose (rows of floats, the last 0 0 0 1) of a RotationMatrix3D node,
        its translation in metres; None when it lacks an entry of its first three
        rows (E0703) or one is reported already."""
        values = [self.number(matrix, m, quantity=LENGTH if m in _TRANSLATION else RATIO) for m in _MATRIX]
        missing = [m for m, v in zip(_MATRIX[:12], values[:12]) if v is None]
        if missing:
            self.reporter.error("E0703", f"{local_name(iri)}: pose matrix {local_name(str(matrix))} lacks "
                                f"{', '.join(missing)}", self.span_of(str(matrix)))
            return None
        if not all(math.isfinite(v) for v in values if v is not None):
            return None  # reported by number()
        rows = [values[4 * i:4 * i + 4] for i in range(3)] + [[0.0, 0.0, 0.0, 1.0]]
        return tuple(tuple(float(v) for v in row) for row in rows)

    def map_object(self, node, perceptions) -> tuple[MapObject, bool] | None:
        """(the MapObject of `node`, whether it is map structure: a posed room), or None
        when it is structure that is no body (rooms unposed, levels, the address
        chain) or its size or pose is in error."""
        iri = str(node)
        types = self.types(node)
        structure = _is_structure(types)
        if structure and not (iri in perceptions and any("Room" in local_name(t) for t in types)):
            return None
        size = self.size(iri, node)
        if size is None:
            return None
        pose = None
        if iri in perceptions:
            pose = self.pose(iri, perceptions[iri][1])
            if pose is None:
                return None
        return MapObject(iri, types, tuple(float(s) for s in size), pose, self.parts(node), self.hinged_to(node),
                         self.span_of(iri)), structure

    def parts(self, node) -> tuple[str, ...]:
        """The sorted IRIs of `node`'s `properPhysicalParts`."""
        return tuple(sorted(str(p) for p in self.g.objects(node, self.k("properPhysicalParts"))
                            if isinstance(p, URIRef)))

    def hinged_to(self, node) -> str | None:
        """The IRI a door is `hingedTo`, or None."""
        hinged = self.g.value(node, self.k("hingedTo"))
        return str(hinged) if hinged is not None else None


def _is_structure(types) -> bool:
    """Whether classes `types` make an object map structure (a room, level, building,
    street, city, map or construction) rather than furniture (a class naming
    Furniture, Cabinet, Bed or Table wins)."""
    return any(_NOT_BODIES.search(local_name(t)) for t in types) and not any(
        re.search(r"Furniture|Cabinet|Bed|Table", local_name(t)) for t in types)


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

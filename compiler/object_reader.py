"""RoboEarth object models read from the front end's graph into
`ObjectModel` records (object_model.py, which describes what is read; the
records themselves need no rdflib, so the emitters and drivers that use them
load without it).
"""
from __future__ import annotations

import math
from collections.abc import Iterable

from rdflib import RDF, RDFS, BNode, URIRef

from .diagnostics import Reporter
from .ir import local_name
from .literals import literal_span, number
from .namespaces import KNOWROB, OWL, ROBOEARTH
from .object_model import Joint, Link, ObjectModel, Part
from .poses import IDENTITY, Frame, PoseError, resolve
from .units import ANGLE, LENGTH, RATIO, UnitError

_RDF_TYPE = "http://www.w3.org/1999/02/22-rdf-syntax-ns#type"
_RDFS = "http://www.w3.org/2000/01/rdf-schema#"
_MATRIX = tuple(f"m{i}{j}" for i in range(4) for j in range(4))
_TRANSLATION = ("m03", "m13", "m23")
# The links an object model's author may give, by property (roboearth.owl's
# subproperties of hyperlinkTo, and knowrob's path to a CAD model).
LINKS = tuple(ROBOEARTH + p for p in ("linkToRecognitionModel", "linkToCADModel", "linkToImageData",
                                      "linkToImageFile", "linkToMapFile", "hyperlinkTo")) + (
    KNOWROB + "pathToCadModel",)
JOINT_KINDS = {KNOWROB + "HingedJoint": "hinged", KNOWROB + "PrismaticJoint": "prismatic"}
# child property of each kind of joint
_CHILD = {"hinged": KNOWROB + "hingedTo", "prismatic": KNOWROB + "prismaticallyConnectedTo"}


def read_models(ontology, reporter: Reporter) -> tuple[ObjectModel, ...]:
    """Every object model in the graph of a front-end Ontology, sorted by
    identifier then IRI; problems are reported (errors do not abort here)."""
    g = ontology.graph
    providers = sorted({str(s) for p in (ROBOEARTH, KNOWROB) for s in g.subjects(URIRef(p + "providesModelFor"))
                        if isinstance(s, URIRef) and not _is_class(g, s)})
    reader = _Reader(ontology, reporter)
    models = []
    for iri in providers:
        before = len(reporter.errors())
        models.append(reader.model(iri))
        if len(reporter.errors()) == before:  # a matrix reported broken would break its chains again
            _check_chains(models[-1], reporter)
    return tuple(sorted(models, key=lambda m: (m.identifier is None, m.identifier or "", m.iri)))


def _is_class(g, node) -> bool:
    return (node, RDF.type, URIRef(OWL + "Class")) in g or g.value(node, RDFS.subClassOf) is not None


class _Reader:
    """One reading of a graph's object models: values asserted directly or
    as class restrictions, numbers in SI, frames read once."""

    def __init__(self, ontology, reporter: Reporter):
        self.ontology, self.g, self.reporter = ontology, ontology.graph, reporter
        self.uri = URIRef
        self.frames: dict[str, Frame | None] = {}
        self.restricted: dict = {}  # node -> {property IRI: values of its class restrictions}

    def k(self, name: str):
        return self.uri(KNOWROB + name)

    def values(self, node, prop: str) -> list:
        """The values of `prop` on `node`: asserted, or as `subClassOf prop
        some|value|only X` restrictions of a class; sorted."""
        out = set(self.g.objects(node, self.uri(prop)))
        if node not in self.restricted:  # a class's restrictions, read once: prop -> values
            table: dict[str, set] = {}
            for restriction in self.g.objects(node, RDFS.subClassOf):
                on = self.g.value(restriction, self.uri(OWL + "onProperty")) if isinstance(restriction, BNode) else None
                if on is not None:
                    for kind in ("someValuesFrom", "hasValue", "allValuesFrom"):
                        table.setdefault(str(on), set()).update(self.g.objects(restriction, self.uri(OWL + kind)))
            self.restricted[node] = table
        return sorted(out | self.restricted[node].get(prop, set()), key=str)

    def value(self, node, prop: str):
        found = self.values(node, prop)
        return found[0] if found else None

    def named(self, nodes: Iterable) -> tuple[str, ...]:
        return tuple(sorted({str(n) for n in nodes if isinstance(n, self.uri)}))

    def types(self, node) -> tuple[str, ...]:
        """A class's named superclasses, an individual's named classes (OWL's own left out)."""
        classes = set(self.g.objects(node, RDFS.subClassOf)) | set(self.g.objects(node, RDF.type))
        return tuple(t for t in self.named(classes) if not t.startswith(OWL) and t != KNOWROB + "RotationMatrix3D")

    def number(self, node, prop: str, quantity: str) -> float | None:
        """`prop`'s value on `node` in SI units; None, reported, when it is no number or of the wrong unit."""
        value = self.value(node, prop)
        return None if value is None else self.literal(node, local_name(prop), value, quantity)

    def literal(self, node, prop: str, value, quantity: str) -> float | None:
        try:
            x = number(value, quantity)
        except UnitError as exc:
            self.reporter.error("E0720", f"{local_name(str(node))}: {prop}: {exc}",
                                literal_span(self.ontology.locate(node), prop, str(value)))
            return None
        except (TypeError, ValueError):
            self.reporter.error("E0721", f"{local_name(str(node))}: {prop} is not a number: {value!s}",
                                self.ontology.locate(node))
            return None
        if not math.isfinite(x):
            self.reporter.error("E0721", f"{local_name(str(node))}: {prop} is not a finite number: "
                                f"{value!s}", self.ontology.locate(node))
            return None
        return x

    def model(self, iri: str) -> ObjectModel:
        node = self.uri(iri)
        classes = self.named(self.values(node, ROBOEARTH + "providesModelFor") +
                             self.values(node, KNOWROB + "providesModelFor"))
        ident = self.value(node, ROBOEARTH + "roboearthObjID")
        algorithm = self.value(node, ROBOEARTH + "createdByAlgorithm")
        created = self.value(node, ROBOEARTH + "creationDateTime")
        parts = self.parts(classes)
        members = [node] + [self.uri(p.iri) for p in parts]
        links = tuple(Link(local_name(prop), str(url), str(owner)) for owner in members for prop in LINKS
                      for url in self.values(owner, prop))
        joints = tuple(j for j in (self.joint(p) for p in parts) if j is not None)
        parts = tuple(p for p in parts if p.iri not in {j.iri for j in joints})
        posed = [t for t in (*parts, *joints) if t.frame is not None]
        frames, frame_of = self.chains([t.frame for t in posed])
        frame_of = tuple(sorted(dict(frame_of, **{t.iri: t.frame.iri for t in posed}).items()))
        return ObjectModel(iri, str(ident) if ident is not None else None, self.types(node), classes,
                           str(algorithm) if algorithm is not None else None,
                           str(created) if created is not None else None, links, parts, joints,
                           frames, frame_of, self.ontology.locate(node))

    def parts(self, classes: tuple[str, ...]) -> list[Part]:
        """The modelled classes and their parts, depth first in name order;
        then what is placed relative to them without being a part."""
        out: dict[str, Part] = {}
        todo = [(c, None) for c in reversed(classes)]
        while todo:
            iri, whole = todo.pop()
            if iri in out:
                continue
            node = self.uri(iri)
            out[iri] = self.part(node, whole)
            todo.extend((p, iri) for p in reversed(self.named(self.values(node, KNOWROB + "properPhysicalParts"))))
        placed = True
        while placed:  # things placed relative to a part (or its frame) belong to the model too
            placed = False
            known = set(out) | {p.frame.iri for p in out.values() if p.frame}
            for subject in self.named(self._oriented()):
                if subject in out:
                    continue
                frame = self.frame_of(self.uri(subject))
                if frame is not None and frame.relative_to in known:
                    out[subject] = self.part(self.uri(subject), None)
                    placed = True
        return list(out.values())

    def _oriented(self):
        """Every thing with an `orientation`, asserted or as a class restriction."""
        g, p = self.g, self.k("orientation")
        yield from g.subjects(p, None)
        for restriction in g.subjects(self.uri(OWL + "onProperty"), p):
            yield from g.subjects(RDFS.subClassOf, restriction)

    def part(self, node, whole: str | None) -> Part:
        size = tuple(self.number(node, KNOWROB + p, LENGTH) for p in ("depthOfObject", "widthOfObject",
                                                                         "heightOfObject"))
        hinged = self.value(node, KNOWROB + "hingedTo")
        return Part(str(node), self.types(node), _is_class(self.g, node), whole,
                    size if any(s is not None for s in size) else None, self.frame_of(node),
                    str(hinged) if hinged is not None and not self.joint_kind(node) else None,
                    self.ontology.locate(node))

    def joint_kind(self, node) -> str | None:
        """"hinged" or "prismatic" when `node` is (or is a subclass of) a joint class."""
        seen, todo = set(), list(self.types(node))
        while todo:
            t = todo.pop()
            if t in JOINT_KINDS:
                return JOINT_KINDS[t]
            if t not in seen:
                seen.add(t)
                todo.extend(str(s) for s in self.g.objects(self.uri(t), RDFS.subClassOf) if isinstance(s, self.uri))
        return None

    def joint(self, part: Part) -> Joint | None:
        node = self.uri(part.iri)
        kind = self.joint_kind(node)
        if kind is None:
            return None
        child = self.named(self.values(node, _CHILD[kind]))
        rigid = [c for c in self.named(self.values(node, KNOWROB + "connectedTo-Rigidly")) if c not in child]
        radius = self.number(node, KNOWROB + "turnRadius", LENGTH)
        quantity = ANGLE if kind == "hinged" else LENGTH
        limits = (self.number(node, KNOWROB + "minJointValue", quantity),
                  self.number(node, KNOWROB + "maxJointValue", quantity))
        return Joint(part.iri, kind, part.types, rigid[0] if rigid else part.whole, child[0] if child else None,
                     radius, limits, part.frame, part.span)

    def frame_of(self, node) -> Frame | None:
        """A thing's pose as written: its `orientation`, else the matrix of its
        latest perception (`objectActedOn` ... `eventOccursAt`)."""
        matrix = self.value(node, KNOWROB + "orientation")
        if matrix is None:
            latest = None
            for perception in sorted(self.g.subjects(self.k("objectActedOn"), node), key=str):
                at = self.g.value(perception, self.k("eventOccursAt"))
                stamp = str(self.g.value(perception, self.k("startTime")) or "")
                if at is not None and (latest is None or stamp >= latest[0]):
                    latest = (stamp, at)
            matrix = latest[1] if latest else None
        return self.matrix(matrix) if isinstance(matrix, self.uri) else None

    def matrix(self, node) -> Frame | None:
        """A RotationMatrix3D as a Frame (read once); None, reported, when it
        lacks an entry of its top three rows or one is not a number."""
        key = str(node)
        if key not in self.frames:
            written = {str(p)[len(KNOWROB):]: o for p, o in sorted(self.g.predicate_objects(node))
                       if str(p).startswith(KNOWROB)}  # one pass over the matrix, not sixteen look-ups
            values = [None if m not in written else self.literal(node, m, written[m], LENGTH if m in _TRANSLATION
                                                                  else RATIO) for m in _MATRIX]
            absent = [m for m in _MATRIX[:12] if m not in written]
            frame = None
            if absent:
                self.reporter.error("E0721", f"pose matrix {local_name(key)} lacks {', '.join(absent)}",
                                    self.ontology.locate(node))
            elif all(v is not None for v in values[:12]):  # (else reported by literal())
                rows = [tuple(values[4 * i:4 * i + 4]) for i in range(3)] + [(0.0, 0.0, 0.0, 1.0)]
                relative = self.value(node, KNOWROB + "relativeTo")
                frame = Frame(key, tuple(tuple(float(v) for v in row) for row in rows),
                              str(relative) if relative is not None else None, self.ontology.locate(node))
            self.frames[key] = frame
        return self.frames[key]

    def chains(self, start: list[Frame]) -> tuple[tuple[Frame, ...], tuple[tuple[str, str], ...]]:
        """Every frame the `relativeTo` chains from `start` pass through, and
        the frame of each thing they name (by IRI)."""
        frames: dict[str, Frame] = {}
        frame_of: dict[str, str] = {}
        todo = list(start)
        while todo:
            frame = todo.pop()
            if frame.iri in frames:
                continue
            frames[frame.iri] = frame
            target = frame.relative_to
            if target is None or target in frames or target in frame_of:
                continue
            node = self.uri(target)
            if (node, self.uri(_RDF_TYPE), self.k("RotationMatrix3D")) in self.g or self.value(node, KNOWROB + "m00"):
                nxt = self.matrix(node)
            else:
                nxt = self.frame_of(node)
                if nxt is not None:
                    frame_of[target] = nxt.iri
            if nxt is not None:
                todo.append(nxt)
        return (tuple(sorted(frames.values(), key=lambda f: f.iri)), tuple(sorted(frame_of.items())))


def _check_chains(model: ObjectModel, reporter: Reporter) -> None:
    """E0722 for a pose whose `relativeTo` chain has a cycle or ends at a thing with no pose."""
    frames, frame_of, memo = {f.iri: f for f in model.frames}, dict(model.frame_of), {}
    anchors = {cls: IDENTITY for cls in model.classes} | {None: IDENTITY}  # (the map's frame is fine here)
    for thing in (*model.parts, *model.joints):
        if thing.frame is not None:
            try:
                resolve(thing.frame.iri, frames, frame_of, anchors, memo)
            except PoseError as exc:
                reporter.error("E0722", f"the pose of {thing.name}: {exc}", exc.span or thing.span)

"""A learned hinge written in KnowRob's own vocabulary, as Turtle
statements to add to the object model of the thing's class:

    re:LearnedHinge a knowrob:HingedJoint ;
        knowrob:hingedTo DOOR ; knowrob:connectedTo-Rigidly OBJECT-CLASS , DOOR ;
        knowrob:turnRadius "0.35"^^xsd:double ;
        knowrob:minJointValue "0.0"^^xsd:double ; knowrob:maxJointValue "1.48"^^xsd:double ;
        knowrob:orientation re:LearnedHingePose .
    re:LearnedHingePose a knowrob:RotationMatrix3D ; knowrob:m00 ... ;
        knowrob:relativeTo OBJECT-CLASS .
    OBJECT-CLASS rdfs:subClassOf [ owl:onProperty knowrob:properPhysicalParts ; owl:hasValue re:LearnedHinge ] .

The hinge is observed in the map; what is shared is the hinge **relative
to the object**, so that another robot can put it into its own room with
its own object's pose (object_model.ObjectModel.pose). The joint's frame:
z along the hinge axis (the opening turns positively about it), x towards
the handle at joint value 0 (the closed door), its origin on the axis in
the plane the handle turns in. compiler/object_model.py reads it back, and `articulation_models` turns the
object models read into the hinges a robot follows (relative to an object of
each modelled class).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from collections.abc import Iterable

from ..namespaces import KNOWROB
from ..object_model import ObjectModel
from ..poses import Pose, PoseError, compose, inverse

Vector = tuple[float, float, float]


@dataclass(frozen=True)
class LearnedHinge:
    """A hinge as observed in the map's frame: a point on its axis (`centre`),
    the axis (unit, the opening positive about it), the handle's position at
    joint value 0 (`closed`), the turn radius and the range of joint values
    observed (rad)."""

    centre: Vector
    axis: Vector
    closed: Vector
    radius: float
    minimum: float
    maximum: float


def learned_hinge(fit, closed) -> LearnedHinge:
    """The hinge of a rotational fit (runtime/learning/articulation.Rotational:
    its centre, axis, radius and range), the handle seen at `closed` when the
    door was closed."""
    return LearnedHinge(tuple(fit.centre), tuple(fit.axis), tuple(float(c) for c in closed), float(fit.radius),
                        float(fit.minimum), float(fit.maximum))


def articulation_models(models: Iterable[ObjectModel]) -> dict[str, LearnedHinge]:
    """Modelled class IRI -> its hinge relative to an object of the class (the
    frame `articulation_ttl` writes: z the axis, x towards the closed handle),
    from the first hinged joint (by IRI) with a pose and a turn radius of each
    model; limits not given are 0 .. 90 degrees. A class modelled twice keeps
    its first model's hinge."""
    out: dict[str, LearnedHinge] = {}
    for model in models:
        joints = sorted((j for j in model.joints if j.kind == "hinged" and j.frame is not None
                         and j.turn_radius is not None), key=lambda j: j.iri)
        if not joints:
            continue
        joint = joints[0]
        try:
            m = model.pose(joint.iri)
        except PoseError:  # (read_models reported it, E0722)
            continue
        centre = tuple(m[i][3] for i in range(3))
        lo, hi = joint.limits
        hinge = LearnedHinge(centre, tuple(m[i][2] for i in range(3)),
                             tuple(centre[i] + joint.turn_radius * m[i][0] for i in range(3)), joint.turn_radius,
                             0.0 if lo is None else lo, math.pi / 2 if hi is None else hi)
        for cls in model.classes:
            out.setdefault(cls, hinge)
    return out


def _unit(v) -> Vector:
    n = math.sqrt(sum(x * x for x in v))
    if not n > 1e-9:
        raise ValueError("a direction of length 0")
    return tuple(x / n for x in v)


def _cross(a, b) -> Vector:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def hinge_frame(h: LearnedHinge) -> Pose:
    """The joint's frame in the map: z the axis, x towards the closed handle."""
    z = _unit(h.axis)
    d = tuple(c - o for c, o in zip(h.closed, h.centre))
    along = sum(a * b for a, b in zip(d, z))
    x = _unit(tuple(a - along * b for a, b in zip(d, z)))  # the handle's direction, in the turning plane
    y = _cross(z, x)
    origin = tuple(o + along * b for o, b in zip(h.centre, z))
    return tuple((x[i], y[i], z[i], origin[i]) for i in range(3)) + ((0.0, 0.0, 0.0, 1.0),)


def _number(value: float) -> str:
    value = float(value)
    value = 0.0 if abs(value) < 5e-13 else value  # no "-0.0" or 1e-17 noise in a shared file
    return f'"{value!r}"^^xsd:double'


def articulation_ttl(h: LearnedHinge, object_pose: Pose, object_class: str, door: str, base: str,
                     name: str = "LearnedHinge") -> str:
    """Turtle statements giving `object_class` (an IRI) a hinge `base + name`
    connecting it to `door` (an IRI), posed relative to the class, from the
    hinge `h` observed in a map where the object is at `object_pose`."""
    relative = compose(inverse(object_pose), hinge_frame(h))
    joint, matrix = f"<{base}{name}>", f"<{base}{name}Pose>"
    entries = " ;\n    ".join(f"knowrob:m{i}{j} {_number(relative[i][j])}" for i in range(4) for j in range(4))
    return f"""@prefix knowrob: <{KNOWROB}> .
@prefix owl: <http://www.w3.org/2002/07/owl#> .
@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .
@prefix xsd: <http://www.w3.org/2001/XMLSchema#> .

{joint} a owl:NamedIndividual , knowrob:HingedJoint ;
    knowrob:hingedTo <{door}> ;
    knowrob:connectedTo-Rigidly <{object_class}> , <{door}> ;
    knowrob:turnRadius {_number(h.radius)} ;
    knowrob:minJointValue {_number(h.minimum)} ;
    knowrob:maxJointValue {_number(h.maximum)} ;
    knowrob:orientation {matrix} .
{matrix} a owl:NamedIndividual , knowrob:RotationMatrix3D ;
    {entries} ;
    knowrob:relativeTo <{object_class}> .
<{object_class}> rdfs:subClassOf [ a owl:Restriction ;
    owl:onProperty knowrob:properPhysicalParts ; owl:hasValue {joint} ] .
"""


def remove_hinge(graph, joint: str) -> int:
    """Remove from the rdflib `graph` the hinge `joint` (an IRI, as articulation_ttl
    names it: `base + name`) with what hangs off it: its statements, its
    orientation matrix's, and the restrictions that make it a part of a class
    (with the subclass statements pointing at them). Returns how many triples
    were removed (0: the graph held no such hinge)."""
    from rdflib import OWL, RDFS, BNode, URIRef  # rdflib: only for editing a model's graph

    node = URIRef(joint)
    doomed = set(graph.triples((node, None, None)))
    for matrix in graph.objects(node, URIRef(KNOWROB + "orientation")):
        doomed |= set(graph.triples((matrix, None, None)))
    for restriction in graph.subjects(OWL.hasValue, node):
        if isinstance(restriction, BNode):  # a restriction of its own, written with the hinge
            doomed |= set(graph.triples((restriction, None, None)))
            doomed |= set(graph.triples((None, RDFS.subClassOf, restriction)))
    for triple in doomed:
        graph.remove(triple)
    return len(doomed)

"""The values capability matching works on: self-models and SRDL knowledge.

Everything here is plain frozen data plus a few memoised class-hierarchy
queries, so matching (match.py) is a pure function of these values and the
property tests can build robots and capability graphs without any RDF.
`selfmodel.py` and `knowledge.py` are the only modules that read graphs.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

from ..diagnostics import Span
from ..ir import local_name
from ..primitives import side_of  # noqa: F401  (the srdl modules take it from here)

from ..namespaces import KB, KNOWROB, OWL, ROBOEARTH, SRDL2  # noqa: F401  (re-exported to the other srdl modules)
from ..namespaces import SRDL2_CAP as CAP, SRDL2_COMP as COMP

OWL_THING = OWL + "Thing"

DEPENDS_ON = SRDL2 + "dependsOn"
DEPENDS_ON_CAPABILITY = CAP + "dependsOnCapability"
DEPENDS_ON_COMPONENT = COMP + "dependsOnComponent"
HAS_CAPABILITY = CAP + "hasCapability"
CAPABILITY = CAP + "Capability"
COMPONENT = COMP + "Component"
SOFTWARE_COMPONENT = COMP + "SoftwareComponent"
COMPOSITION = COMP + "ComponentComposition"
ENVIRONMENT_MAP = COMP + "EnvironmentMap"
RECOGNITION_MODEL = COMP + "ObjectRecognitionModel"
ROBOT = KNOWROB + "Robot"
MAP = KNOWROB + "Map"
PROVIDES_MODEL_FOR = (COMP + "providesModelFor", ROBOEARTH + "providesModelFor")
SIM = KB + "recompile-srdl.owl#"
# Door opening (the RoboEarth experiment): the action classes whose objects'
# joints must be known, the capability they need, and the model that knows them.
DOOR_ACTIONS = (KNOWROB + "OpeningADoor", KNOWROB + "ClosingADoor")
OPENING_A_DOOR = CAP + "OpeningADoorCapability"
ARTICULATION_MODEL = COMP + "ObjectArticulationModel"
# The simulator perceives by ground truth and knows every joint of its world:
# its object models are articulation models of their classes too.
GROUND_TRUTH_MODEL = SIM + "GroundTruthObjectModel"
# What a thing is a part of: `W properPhysicalParts P`, or `P hingedTo W` /
# `P prismaticallyConnectedTo W` (a door hinged to its cabinet).
PART_OF = {KNOWROB + "properPhysicalParts": "whole"} | {KNOWROB + p: "part" for p in
                                                      ("hingedTo", "prismaticallyConnectedTo")}
BASE_LINK = COMP + "baseLinkOfComposition"
END_LINK = COMP + "endLinkOfComposition"

# Classes whose instances a robot can be given (downloaded, as RoboEarth
# does with maps and object models) rather than built: only these are
# "offered" by loaded ontologies.
ACQUIRABLE_ROOTS = (SOFTWARE_COMPONENT, MAP, COMP + "ObjectSpecification")


@dataclass(frozen=True)
class ClassExpr:
    """A class a requirement names: a named class, or `or`/`and` of class
    expressions, or `some`/`value` restrictions (used by defined classes)."""

    op: str  # "class" | "or" | "and" | "some" | "value"
    iri: str = ""  # the class (op "class"), the property (some/value)
    args: tuple["ClassExpr", ...] = ()
    value: str = ""  # the individual of a `value` restriction

    @staticmethod
    def named(iri: str) -> "ClassExpr":
        return ClassExpr("class", iri)

    def named_classes(self) -> tuple[str, ...]:
        if self.op == "class":
            return (self.iri,)
        return tuple(sorted({c for a in self.args for c in a.named_classes()}))


@dataclass(frozen=True)
class Dependency:
    """`origin SubClassOf property some target` with property a sub-property
    of srdl2:dependsOn. `kind` is "capability" or "component"."""

    kind: str
    property: str
    target: ClassExpr
    origin: str
    span: Span | None = None


@dataclass(frozen=True)
class Offer:
    """An individual some loaded ontology describes that a robot could be
    given: a map, an object recognition model, another software component."""

    iri: str
    types: tuple[str, ...]
    models_for: tuple[str, ...] = ()  # providesModelFor (recognition models)
    span: Span | None = None
    jointed: tuple[str, ...] = ()  # the classes of models_for whose model states a joint (object_model.py)


@dataclass
class Knowledge:
    """Class hierarchy and SRDL dependencies from every loaded ontology.

    `parents` maps a class to its named superclasses; `dependencies` to the
    dependsOn restrictions stated on it (inherited ones are added by
    `dependencies_of`); `robot_capabilities` to the capabilities a robot class
    asserts with `hasCapability some C`; `definitions` to equivalent class
    expressions (for classifying components through OWL restrictions).
    """

    parents: dict[str, tuple[str, ...]] = field(default_factory=dict)
    dependencies: dict[str, tuple[Dependency, ...]] = field(default_factory=dict)
    robot_capabilities: dict[str, tuple[str, ...]] = field(default_factory=dict)
    definitions: dict[str, tuple[ClassExpr, ...]] = field(default_factory=dict)
    offers: tuple[Offer, ...] = ()
    spans: dict[str, Span] = field(default_factory=dict)
    sources: tuple[str, ...] = ()  # files the knowledge was read from
    wholes: dict[str, tuple[str, ...]] = field(default_factory=dict)  # individual -> what it is a part of
    # A recipe's object -> the body of the world the robot runs in it is bound to
    # (compiler/world.py bind_object): that body's classes and wholes are the object's too.
    bound: dict[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self._ancestors: dict[str, frozenset[str]] = {}

    def known(self, iri: str) -> bool:
        return iri in self.parents or iri in self.dependencies or iri in self.definitions or iri in self._children

    def ancestors(self, iri: str) -> frozenset[str]:
        """`iri` and every named superclass of it (reflexive, transitive)."""
        done = self._ancestors.get(iri)
        if done is not None:
            return done
        out = {iri}
        stack = [iri]
        while stack:
            for p in self.parents.get(stack.pop(), ()):
                if p not in out:
                    out.add(p)
                    stack.append(p)
        result = frozenset(out)
        self._ancestors[iri] = result
        return result

    def is_a(self, sub: str, sup: str) -> bool:
        return sup in self.ancestors(sub)

    @cached_property
    def _children(self) -> dict[str, tuple[str, ...]]:
        kids: dict[str, set[str]] = {}
        for c, ps in self.parents.items():
            for p in ps:
                kids.setdefault(p, set()).add(c)
        return {p: tuple(sorted(cs)) for p, cs in kids.items()}

    def specialisations(self, iri: str) -> tuple[str, ...]:
        """Every strict subclass of `iri`, sorted by IRI."""
        out: set[str] = set()
        stack = [iri]
        while stack:
            for c in self._children.get(stack.pop(), ()):
                if c not in out and c != iri:
                    out.add(c)
                    stack.append(c)
        return tuple(sorted(out))

    def dependencies_of(self, iri: str) -> tuple[Dependency, ...]:
        """Stated on `iri` or inherited from any superclass (as KnowRob's
        `class_properties` does), sorted, without duplicates."""
        seen: dict[tuple, Dependency] = {}
        for c in sorted(self.ancestors(iri)):
            for d in self.dependencies.get(c, ()):
                seen.setdefault((d.kind, d.target, d.origin, d.property), d)
        return tuple(sorted(seen.values(), key=_dep_key))

    def capabilities_of_class(self, iri: str) -> tuple[tuple[str, str], ...]:
        """(robot class, capability) for every `hasCapability some C` on `iri` or an ancestor."""
        return tuple(sorted((c, cap) for c in self.ancestors(iri) for cap in self.robot_capabilities.get(c, ())))

    def is_capability(self, iri: str) -> bool:
        return self.is_a(iri, CAPABILITY)

    @cached_property
    def _types(self) -> dict[str, tuple[str, ...]]:
        return {o.iri: o.types for o in self.offers}

    def types_of(self, iri: str) -> tuple[str, ...]:
        """The classes a loaded ontology states of an individual (and of the world's body it is bound to)."""
        own = self._types.get(iri, ())
        body = self.bound.get(iri)
        if body is None or body == iri:
            return own
        return tuple(dict.fromkeys(own + self._types.get(body, ())))

    def wholes_of(self, iri: str, stated: tuple[str, ...] = ()) -> tuple[str, ...]:
        """Everything `iri` is a part of (transitively, nearest first, ties by
        IRI), from the loaded statements and `stated` (its own facts' wholes)."""
        out: list[str] = []
        body = self.bound.get(iri)
        layer = sorted(set(stated) | set(self.wholes.get(iri, ())) | set(self.wholes.get(body, ()) if body else ()))
        while layer:
            fresh = [w for w in layer if w not in out and w != iri]
            out.extend(fresh)
            layer = sorted({u for w in fresh for u in self.wholes.get(w, ())} - set(out))
        return tuple(out)

    def is_acquirable(self, types: tuple[str, ...]) -> bool:
        return any(self.is_a(t, root) for t in types for root in ACQUIRABLE_ROOTS)

    def merged(self, other: "Knowledge") -> "Knowledge":
        """The union of two knowledge values (for robot + recipe + bundled)."""
        def union(a: dict, b: dict) -> dict:
            out = {k: tuple(v) for k, v in a.items()}
            for k, v in b.items():
                if k in out:
                    merged = list(out[k])
                    merged.extend(x for x in v if x not in merged)
                    out[k] = tuple(merged)
                else:
                    out[k] = tuple(v)
            return out

        offers = {o.iri: o for o in self.offers}
        for o in other.offers:
            if o.iri in offers:
                a = offers[o.iri]
                offers[o.iri] = Offer(o.iri, tuple(sorted(set(a.types) | set(o.types))),
                                      tuple(sorted(set(a.models_for) | set(o.models_for))), a.span or o.span,
                                      tuple(sorted(set(a.jointed) | set(o.jointed))))
            else:
                offers[o.iri] = o
        spans = dict(other.spans)
        spans.update(self.spans)
        return Knowledge(parents=union(self.parents, other.parents),
                         dependencies=union(self.dependencies, other.dependencies),
                         robot_capabilities=union(self.robot_capabilities, other.robot_capabilities),
                         definitions=union(self.definitions, other.definitions),
                         offers=tuple(offers[k] for k in sorted(offers)), spans=spans,
                         sources=tuple(dict.fromkeys(self.sources + other.sources)),
                         wholes={k: tuple(sorted(v)) for k, v in sorted(union(self.wholes, other.wholes).items())},
                         bound={**self.bound, **other.bound})


def _dep_key(d: Dependency):
    return (d.kind, d.target.named_classes(), d.target.op, d.origin, d.property)


@dataclass(frozen=True)
class Component:
    """One part of a robot: a link, a joint, a composition, a controller, a map...

    `parts` are the components directly below it along the kinematic
    structure; `facts` its other object property values (for classifying it
    against defined classes); `models_for` what it recognises when it is an
    object recognition model.
    """

    iri: str
    types: tuple[str, ...]
    parts: tuple[str, ...] = ()
    urdf_name: str | None = None
    models_for: tuple[str, ...] = ()
    facts: tuple[tuple[str, str], ...] = ()
    span: Span | None = None

    @property
    def side(self) -> str | None:
        """The body side its name says, else the one its classes say (`LeftHand`)."""
        return side_of(local_name(self.iri)) or side_of(*(local_name(t) for t in self.types))


@dataclass(frozen=True)
class Composition:
    """A ComponentComposition (an arm, a base, a gripper): the components on
    the kinematic chains from its base link to its end links."""

    iri: str
    types: tuple[str, ...]
    base: tuple[str, ...]
    ends: tuple[str, ...]
    members: tuple[str, ...]


@dataclass(frozen=True)
class SelfModel:
    """A robot as its SRDL description says: the robot individual, its
    classes, the capabilities it asserts, and every component reachable from
    it (sorted by IRI; the robot itself is not one of its components)."""

    iri: str
    types: tuple[str, ...]
    components: tuple[Component, ...]
    capabilities: tuple[str, ...] = ()  # hasCapability asserted on the robot individual
    compositions: tuple[Composition, ...] = ()
    parts: tuple[str, ...] = ()  # the robot's direct parts
    path: str | None = None
    span: Span | None = None
    knowledge: Knowledge | None = field(default=None, compare=False, repr=False)

    @property
    def name(self) -> str:
        return local_name(self.iri)

    def component(self, iri: str) -> Component:
        for c in self.components:
            if c.iri == iri:
                return c
        raise KeyError(iri)

    def without(self, iri: str) -> "SelfModel":
        """This robot with one component taken off (its parts stay, re-attached to nothing)."""
        comps = tuple(Component(c.iri, c.types, tuple(p for p in c.parts if p != iri), c.urdf_name,
                                c.models_for, c.facts, c.span) for c in self.components if c.iri != iri)
        return SelfModel(self.iri, self.types, comps, self.capabilities, self.compositions,
                         tuple(p for p in self.parts if p != iri), self.path, self.span, self.knowledge)

    def with_components(self, extra: tuple[Component, ...]) -> "SelfModel":
        """This robot with more components attached directly to it."""
        comps = {c.iri: c for c in self.components}
        for c in extra:
            comps[c.iri] = c
        parts = tuple(sorted(set(self.parts) | {c.iri for c in extra}))
        return SelfModel(self.iri, self.types, tuple(comps[k] for k in sorted(comps)), self.capabilities,
                         self.compositions, parts, self.path, self.span, self.knowledge)

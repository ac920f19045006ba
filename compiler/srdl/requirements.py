"""Recipe IR -> requirement tree: what every step of a recipe needs from a robot.

A step needs (as mod_srdl's `required_cap_for_action`/`required_comp_for_action`):
- the `dependsOnCapability`/`dependsOnComponent` restrictions (any
  sub-property of `srdl2:dependsOn`) stated on its class or inherited from
  any ancestor action class, both those the extractor put in
  `Step.requirements` and those the loaded SRDL knowledge states for its
  classes (srdl2-action.owl, srdl-base.omn);
- an object recognition model for every object it acts on (`objectActedOn`);
- when it opens or closes a door (an `OpeningADoor` or `ClosingADoor`), for
  every object it acts on, `OpeningADoorCapability` for that very object
  (kind "door"), replacing the general one the action class states: what it
  is `about` are the object and the things it is a part of
  (`properPhysicalParts`, `hingedTo`, as the recipe and the loaded maps
  state them), with their classes, because the joint of a door is known
  from an articulation model of its class or of its cabinet's;
and the recipe as a whole needs the environment map its designators refer to
(the namespace of the map individuals, e.g. map_hospital_room.owl), as in
the RoboEarth paper. Sub-recipes are walked recursively; each step's needs
are closed over the dependencies of what it needs by `dependencies()`.
"""
from __future__ import annotations

from dataclasses import dataclass

from ..diagnostics import Span
from ..ir import Designator, Recipe, Step, local_name
from .model import (COMP, DEPENDS_ON_CAPABILITY, DOOR_ACTIONS, KB, MAP, OPENING_A_DOOR, PART_OF, ROBOEARTH,
                    ClassExpr, Dependency, Knowledge)

OBJECT_ACTED_ON = "objectActedOn"
DESCRIBED_IN_MAP = "describedInMap"
_VOCABULARY = (KB, ROBOEARTH, "http://www.w3.org/")


@dataclass(frozen=True)
class Need:
    """One thing a step needs. `kind` is "capability", "component",
    "recognition" (a model for `subject`, an object or object class), "door"
    (the capability `target` of opening `subject`, a door whose joint must be
    known) or "map" (an environment map; `subject` is the map ontology the
    recipe refers to). `origin` is the action class the requirement is stated
    on (None for recognition and map needs, which come from designators).
    `about` (door needs) is the object and what it is a part of, each with
    its classes: ((door1, (Door,)), (cabinet1, (IkeaExpedit2x4,)))."""

    kind: str
    target: ClassExpr
    origin: str | None
    property: str
    subject: str | None = None
    span: Span | None = None
    about: tuple[tuple[str, tuple[str, ...]], ...] = ()

    def key(self) -> tuple:
        return (self.kind, self.target.named_classes(), repr(self.target), self.subject or "", self.origin or "",
                self.about)


@dataclass(frozen=True)
class StepNeeds:
    """The needs of one step (or, with `step is None`, of the recipe itself)."""

    iri: str
    name: str
    path: tuple[str, ...]  # names of the recipes it is inside, outermost first
    span: Span | None
    needs: tuple[Need, ...]
    is_recipe: bool = False


@dataclass(frozen=True)
class RequirementTree:
    recipe: str
    name: str
    entries: tuple[StepNeeds, ...]

    def needs(self) -> tuple[tuple[StepNeeds, Need], ...]:
        return tuple((e, n) for e in self.entries for n in e.needs)


def dependency_kind(dep: Dependency, knowledge: Knowledge) -> str:
    if dep.kind != "auto":
        return dep.kind
    return "capability" if any(knowledge.is_capability(c) for c in dep.target.named_classes()) else "component"


def dependencies(need_kind: str, target: ClassExpr, knowledge: Knowledge) -> tuple[Dependency, ...]:
    """What a named capability or component class itself depends on (inherited)."""
    if target.op != "class" or need_kind not in ("capability", "component", "map"):
        return ()
    return knowledge.dependencies_of(target.iri)


def _stated(classes: tuple[str, ...], step_requirements, knowledge: Knowledge) -> list[Need]:
    out: dict[tuple, Need] = {}
    for r in step_requirements:
        target = ClassExpr.named(r.target)
        capability = r.property == DEPENDS_ON_CAPABILITY or knowledge.is_capability(r.target) or \
            local_name(r.property) == "dependsOnCapability"
        n = Need("capability" if capability else "component", target, r.origin, r.property, None, r.span)
        out.setdefault(n.key(), n)
    for c in classes:
        for d in knowledge.dependencies_of(c):
            n = Need(dependency_kind(d, knowledge), d.target, d.origin, d.property, None, d.span)
            out.setdefault(n.key(), n)
    return [out[k] for k in sorted(out)]


def _acted(params: tuple[Designator, ...], classes: tuple[str, ...] = ()) -> list[Designator]:
    """The objects acted on, from the nearest class that names any: a step's
    own `objectActedOn` values, else those of its nearest ancestor
    (knowrob.owl's general restrictions such as `Mixing objectActedOn some
    FoodOrDrinkOrIngredient` are not objects when the step names its own).
    `only`/`max` restrictions say what is allowed, not what is acted on, and
    are skipped."""
    acted = [d for d in params if local_name(d.role) == OBJECT_ACTED_ON and d.kind != "literal"
             and d.restriction not in ("only", "max")]
    rank = {c: i for i, c in enumerate(classes)}
    if acted:
        nearest = min(rank.get(d.origin, 0) if d.origin else 0 for d in acted)
        acted = [d for d in acted if (rank.get(d.origin, 0) if d.origin else 0) == nearest]
    return acted


def _classes_of(d: Designator) -> tuple[str, ...]:
    if d.kind == "class":
        return (d.value,)
    return tuple(sorted(set(d.types))) or ((d.value,) if d.kind == "individual" else ())


def _recognition(params: tuple[Designator, ...], classes: tuple[str, ...] = (),
                 knowledge: Knowledge | None = None) -> list[Need]:
    """A recognition model for every object acted on (`_acted`). An object bound
    to a body of the world the robot runs in (`Knowledge.bound`) is known by
    that body's classes too, and by those of what it is part of: a model of
    the cabinet recognises its door (the corpus's cabinet model describes the
    door and handles as its parts)."""
    out: dict[tuple, Need] = {}
    for d in _acted(params, classes):
        targets = _classes_of(d)
        if knowledge is not None and d.kind == "individual" and d.value in knowledge.bound:
            # The body's classes that specialise what the recipe says it is (an IkeaExpeditDoor1
            # for a Door; a body the world calls something else is not made what the recipe wants).
            own = tuple(t for t in knowledge.types_of(d.value) if any(knowledge.is_a(t, c) for c in targets))
            wholes = knowledge.wholes_of(d.value, tuple(o for p, o in d.facts if PART_OF.get(p) == "part"))
            targets = tuple(dict.fromkeys(targets + own + tuple(t for w in wholes for t in knowledge.types_of(w))))
        if not targets:
            continue
        target = ClassExpr.named(targets[0]) if len(targets) == 1 else \
            ClassExpr("or", "", tuple(ClassExpr.named(c) for c in targets))
        n = Need("recognition", target, None, d.role, d.value, d.span)
        out.setdefault(n.key(), n)
    return [out[k] for k in sorted(out)]


def _doors(needs: list[Need], params: tuple[Designator, ...], classes: tuple[str, ...],
           knowledge: Knowledge) -> list[Need]:
    """`needs` with, for a step that opens or closes a door, the door-specific
    need of OpeningADoorCapability for every object it acts on in place of
    the general one its action class states."""
    action = next((a for a in DOOR_ACTIONS if any(knowledge.is_a(c, a) or c == a for c in classes)), None)
    acted = _acted(params, classes) if action else []
    if not acted:
        return needs
    general = [n for n in needs if n.kind == "capability" and n.target == ClassExpr.named(OPENING_A_DOOR)]
    stated = general[0] if general else None
    doors = []
    for d in acted:
        if d.kind == "individual":
            own = tuple(o for p, o in d.facts if PART_OF.get(p) == "part")
            wholes = knowledge.wholes_of(d.value, own)
        else:
            wholes = ()
        own_classes = tuple(sorted(set(_classes_of(d)) | set(knowledge.types_of(d.value))))
        about = ((d.value, own_classes),) + tuple((w, knowledge.types_of(w)) for w in wholes)
        doors.append(Need("door", ClassExpr.named(OPENING_A_DOOR), stated.origin if stated else action,
                          stated.property if stated else DEPENDS_ON_CAPABILITY, d.value,
                          stated.span if stated else d.span, about))
    return [n for n in needs if n not in general] + sorted(doors, key=Need.key)


def namespace(iri: str) -> str:
    if "#" in iri:
        return iri.split("#", 1)[0]
    return iri.rsplit("/", 1)[0]


def map_references(recipe: Recipe) -> dict[str, list[str]]:
    """Map ontology -> the individuals of it the recipe's designators name.

    A designator individual (or an individual its facts point at) from a
    namespace other than the recipe's own and the vocabularies' belongs to
    an environment map; `describedInMap` facts name maps directly."""
    own = {namespace(r.iri) for r in recipe.walk()}
    refs: dict[str, set[str]] = {}

    def visit(params: tuple[Designator, ...]) -> None:
        for d in params:
            names = [d.value] if d.kind == "individual" else []
            for prop, obj in d.facts:
                if local_name(prop) == DESCRIBED_IN_MAP:
                    refs.setdefault(obj, set()).add(d.value)
                elif "://" in obj:
                    names.append(obj)
            for n in names:
                ns = namespace(n)
                if "://" in n and ns not in own and not n.startswith(_VOCABULARY):
                    refs.setdefault(ns, set()).add(n)

    for r in recipe.walk():
        visit(r.parameters)
        for s in r.steps:
            visit(s.parameters)
    return {k: sorted(v) for k, v in sorted(refs.items())}


def _entry(step: Step, path: tuple[str, ...], knowledge: Knowledge) -> StepNeeds:
    classes = tuple(dict.fromkeys((step.iri,) + step.action_classes + step.ancestors))
    needs = _doors(_stated(classes, step.requirements, knowledge), step.parameters, classes, knowledge)
    needs += _recognition(step.parameters, classes, knowledge)
    return StepNeeds(step.iri, step.name, path, step.span, tuple(needs))


def collect(recipe: Recipe, knowledge: Knowledge) -> RequirementTree:
    """The requirement tree of `recipe` and all its sub-recipes."""
    classes = tuple(dict.fromkeys((recipe.iri,) + recipe.action_classes + recipe.ancestors))
    own = _stated(classes, recipe.requirements, knowledge) + _recognition(recipe.parameters, classes, knowledge)
    for ns in map_references(recipe):
        own.append(Need("map", ClassExpr.named(MAP), None, COMP + "dependsOnComponent", ns, recipe.span))
    entries = [StepNeeds(recipe.iri, recipe.name, (), recipe.span, tuple(own), is_recipe=True)]

    def walk(r: Recipe, path: tuple[str, ...]) -> None:
        for s in r.steps:
            entries.append(_entry(s, path, knowledge))
            if s.recipe is not None:
                walk(s.recipe, path + (s.recipe.name,))

    walk(recipe, (recipe.name,))
    return RequirementTree(recipe.iri, recipe.name, tuple(entries))


__all__ = ["Need", "StepNeeds", "RequirementTree", "collect", "dependencies", "map_references"]

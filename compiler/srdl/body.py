"""A step's devices and body parts against the robot's self-model.

Each `deviceUsed` / `bodyPartsUsed` designator a step states itself (not one
inherited from a general action class of knowrob.owl) is one of:
- a thing of the world: its class (rdf:type, through the loaded class
  hierarchy) is known and is no `knowrob:PhysicalDevice`, or it is an object
  of the world the run uses and not a device there; a bottle is not a device
  (E0631);
- a device of the world: a PhysicalDevice that names no body part (a tap, an
  oven): nothing to check here;
- else a part of the robot: a class naming a body part (`HolderGripper`), a
  class no loaded ontology defines, or an untyped individual, as many real
  recipes leave `robotRightGripper`, known by its name's words. It must be a
  component of the robot (E0630): one of its classes classifies a component
  (as matching finds them, through the class hierarchy), or a word of its
  name or classes (less `robot`, the side and numbers; `hand` also means
  gripper) is a word of a component's name or classes; on the side it names
  (`robotRightGripper`), or of no stated side.
A step whose device is a thing of the world while what it acts on is the
robot's own part has the two roles swapped, as KnowRob's serve_drink.owl has
them (`GraspObjectWithRightGripper`): matching has always read it so, and it
is said in a note (N0632, shown with -v).

Codes: E0630 a device or body part the robot does not have, E0631 a thing of
the world used as a device, N0632 the two roles swapped.
"""
from __future__ import annotations

import re
from dataclasses import dataclass

from ..diagnostics import Reporter, Span, a_or_an, display_path
from ..ir import Designator, Recipe, local_name
from ..world import SemanticMap
from .match import Matcher
from .model import KNOWROB, Component, Knowledge, SelfModel, side_of

ROLES = ("deviceUsed", "bodyPartsUsed")
PHYSICAL_DEVICE = KNOWROB + "PhysicalDevice"
# Nouns of body parts: a device class with one of these is the robot's, not the world's.
BODY_NOUNS = ("gripper", "hand", "arm", "finger", "base", "head", "camera", "torso", "leg", "wheel", "effector")
_SYNONYMS = {"hand": ("gripper",), "gripper": ("hand",)}
_WORDS = re.compile(r"[A-Z]?[a-z]+|[A-Z]+(?![a-z])")
_NOT_KIND = {"robot", "left", "right", "l", "r"}


@dataclass(frozen=True)
class Use:
    """One device or body-part designator of a step: `kind` is "part", "thing" or "device"."""

    step: str
    designator: Designator
    kind: str
    types: tuple[str, ...]


def words(*names: str) -> set[str]:
    """The lower-case words of names (`robotLeftTentacle` -> robot, left, tentacle)."""
    return {w.lower() for n in names for w in _WORDS.findall(n)}


def _kind_words(*names: str) -> set[str]:
    found = words(*names) - _NOT_KIND
    return found | {s for w in found for s in _SYNONYMS.get(w, ())}


def classify(d: Designator, knowledge: Knowledge, world: SemanticMap | None = None) -> tuple[str, tuple[str, ...]]:
    """("part" | "thing" | "device", its classes) of a device designator (see the module docstring)."""
    types = (d.value,) if d.kind == "class" else tuple(d.types)
    in_world = world.get(d.value) if world is not None and d.kind == "individual" else None
    if in_world is not None:
        types = tuple(dict.fromkeys(types + in_world.types))
    if not types:
        return "part", ()
    ancestry = {a for t in types for a in knowledge.ancestors(t)}
    if words(*(local_name(a) for a in ancestry)) & set(BODY_NOUNS):
        return "part", types
    if PHYSICAL_DEVICE in ancestry:
        return "device", types
    if in_world is not None or any(knowledge.known(t) for t in types):
        return "thing", types
    return "part", types


def _owners(recipe: Recipe):
    """(name, IRI, designators) of the top recipe and of every step, recursively."""
    yield recipe.name, recipe.iri, recipe.parameters
    for r in recipe.walk():
        for s in r.steps:
            yield s.name, s.iri, s.parameters


def uses(recipe: Recipe, knowledge: Knowledge, world: SemanticMap | None = None) -> list[Use]:
    """Every device / body-part designator a step (or the top recipe) states itself, in recipe order."""
    out = []
    for name, iri, params in _owners(recipe):
        for d in params:
            if local_name(d.role) in ROLES and d.kind in ("individual", "class") and d.origin in (None, iri):
                kind, types = classify(d, knowledge, world)
                out.append(Use(name, d, kind, types))
    return out


class Body:
    """The robot's components, as a designator of a body part finds them."""

    def __init__(self, robot: SelfModel, knowledge: Knowledge):
        self.robot = robot
        self.matcher = Matcher(robot, knowledge)

    def _classes(self, c: Component) -> frozenset[str]:
        return self.matcher.classes_of(c.iri, c.types)

    def components_for(self, d: Designator, types: tuple[str, ...]) -> list[Component]:
        """The robot's components the designator may name, on its side (or of no stated side)."""
        wanted = _kind_words(local_name(d.value), *(local_name(t) for t in types))
        found = []
        for c in self.robot.components:
            classes = self._classes(c)
            if any(t in classes for t in types) or \
                    wanted & words(local_name(c.iri), *(local_name(t) for t in classes)):
                found.append(c)
        side = side_of(local_name(d.value)) or side_of(*(local_name(t) for t in types))
        if side is None:
            return found
        return [c for c in found if c.side == side] or [c for c in found if c.side is None]

    def inventory(self) -> str:
        """What body the robot has: "a left and a right gripper (...), an arm (...)", by its compositions."""
        by_noun: dict[str, list[Component]] = {}
        for comp in self.robot.compositions:
            c = next((x for x in self.robot.components if x.iri == comp.iri), None)
            if c is None:
                continue
            found = words(local_name(c.iri), *(local_name(t) for t in self._classes(c)))
            noun = next((n for n in BODY_NOUNS if n in found), None)
            if noun is not None:
                by_noun.setdefault("gripper" if noun == "hand" else noun, []).append(c)
        if not by_noun:
            return "no body parts in its self-model (no compositions)"
        parts = []
        for noun, comps in by_noun.items():
            sides = [c.side for c in comps]
            if len(comps) == 1:
                phrase = f"{a_or_an(sides[0] + ' ' + noun if sides[0] else noun)}"
            elif all(sides) and len(set(sides)) == len(sides):
                phrase = " and ".join(f"{a_or_an(s)}" for s in sorted(sides)) + f" {noun}"
            else:
                phrase = f"{len(comps)} {noun}s"
            parts.append(f"{phrase} ({', '.join(local_name(c.iri) for c in comps)})")
        return ", ".join(parts[:-1]) + (" and " if len(parts) > 1 else "") + parts[-1]


def _kind_name(d: Designator, types: tuple[str, ...]) -> str:
    if types:
        return local_name(types[0])
    named = [w for w in _WORDS.findall(local_name(d.value)) if w.lower() not in _NOT_KIND]
    return "".join(named) or local_name(d.value)


@dataclass(frozen=True)
class Problem:
    """A device or body part the robot cannot use: `code`, `severity`, where and why;
    `missing` names it as the requirements report lists what is missing."""

    code: str
    severity: str
    missing: str
    message: str
    span: Span | None
    notes: tuple[str, ...] = ()


def problems(recipe: Recipe, robot: SelfModel, knowledge: Knowledge,
             world: SemanticMap | None = None) -> tuple[Problem, ...]:
    """Every device or body part of `recipe` the robot lacks (E0630), every thing
    of the world used as a device (E0631), and swapped roles (N0632), in recipe order."""
    body = Body(robot, knowledge)
    acted = _own_parts_acted_on(recipe, body, knowledge, world)
    out = []
    for use in uses(recipe, knowledge, world):
        d, name = use.designator, local_name(use.designator.value)
        role, at = local_name(d.role), f"{name}@{use.step}"
        if use.kind == "thing" and use.step in acted:
            out.append(Problem("N0632", "note", at, f"step {use.step} uses {name} ({role}) and acts on "
                               f"{acted[use.step]}, the robot's own part: the two roles look swapped", d.span,
                               (f"matched as {acted[use.step]} acting on {name}; swap objectActedOn and {role} "
                                "to say so",)))
        elif use.kind == "thing":
            what = local_name(use.types[0])
            where = "in the world" + (f" {display_path(world.path)}" if world is not None and world.get(d.value) else "")
            out.append(Problem("E0631", "error", "device:" + at, f"step {use.step} uses {name} as its {role}, but "
                               f"{name} is {a_or_an(what)} {where}, not a device of robot {robot.name}",
                               d.span, (f"a device is a part of the robot ({body.inventory()}) or a device of the "
                                        "world (a knowrob:PhysicalDevice: a tap, an oven)",
                                        "what a step acts on is its objectActedOn")))
        elif use.kind == "part" and not body.components_for(d, use.types):
            side = side_of(name) or side_of(*(local_name(t) for t in use.types))
            what = f"{side + ' ' if side else ''}{_kind_name(d, use.types)}"
            out.append(Problem("E0630", "error", "part:" + at, f"step {use.step} uses {name} ({role}), "
                               f"{a_or_an(what)}, which robot {robot.name} does not have", d.span,
                               (f"the robot has {body.inventory()}", "a body part is found by its class "
                                "(rdf:type) or, untyped, by the words of its name")))
    return tuple(out)


def report(found: tuple[Problem, ...], reporter: Reporter) -> None:
    for p in found:
        getattr(reporter, p.severity)(p.code, p.message, p.span, notes=p.notes)


def _own_parts_acted_on(recipe: Recipe, body: Body, knowledge: Knowledge, world) -> dict[str, str]:
    """Step name -> the robot's own part it acts on (`objectActedOn robotRightGripper`)."""
    out = {}
    for name, _, params in _owners(recipe):
        for d in params:
            if local_name(d.role) == "objectActedOn" and d.kind in ("individual", "class") and d.types:
                kind, types = classify(d, knowledge, world)
                if kind == "part" and body.components_for(d, types):
                    out.setdefault(name, local_name(d.value))
    return out


__all__ = ["problems", "report", "classify", "uses", "Body", "Problem", "Use"]

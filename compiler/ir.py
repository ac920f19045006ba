"""The recipe IR: what a recipe says, independent of OWL and rdflib.

Every value is frozen and every collection is a tuple in a deterministic order
(sorted by IRI unless the field says otherwise), so two extractions of the
same recipe compare equal and serialise to the same bytes whatever the file
order or `PYTHONHASHSEED`.

JSON schema (`recompile FILE --emit json`, `SCHEMA_VERSION`), documented in
`docs/ir.md`: an object with `schema` (int) and `recipe` (a Recipe object);
each dataclass below becomes an object with the same field names, tuples
become arrays, `None` becomes null, `Span` becomes
`{"path","line","col","end_line","end_col"}` (end 0 when unknown).
"""
from __future__ import annotations

import json
from dataclasses import dataclass, fields, is_dataclass
from typing import Any

from .diagnostics import Span

SCHEMA_VERSION = 1


@dataclass(frozen=True)
class Designator:
    """A parameter of a step: what it acts on, where it goes, what it uses.

    `role` is the parameter property's IRI (`knowrob:objectActedOn`,
    `knowrob:toLocation`, ...). `kind` is "individual" (a named thing such as
    `map:bottle1`), "class" (any instance of a class, such as
    `knowrob:DrinkingBottle`), "expression" (an anonymous class expression,
    kept as Manchester text in `value`) or "literal". `restriction` is the OWL
    form the recipe used (`some`, `value`, `only`, `min`, `max`, `exactly`).
    `types` are the named classes of an individual (or the class itself);
    `facts` its property assertions, e.g. `(knowrob:inReachOf, map:bed1)`,
    which is what location designators are grounded from. `origin` is the
    class the restriction is stated on (the step's own class, or the
    ancestor it is inherited from); `count` the number of a cardinality
    restriction (`min 2 Bottle`), else None.
    """

    role: str
    kind: str
    value: str
    restriction: str = "some"
    types: tuple[str, ...] = ()
    facts: tuple[tuple[str, str], ...] = ()
    span: Span | None = None
    origin: str | None = None
    count: int | None = None


@dataclass(frozen=True)
class Requirement:
    """Something a step needs from the robot (`srdl2:dependsOn` and sub-properties).

    `property` is the dependency property (dependsOnCapability,
    dependsOnComponent, ...), `target` the required class, `origin` the action
    class on which the restriction is stated (the step's own class or an
    ancestor it inherits from).
    """

    property: str
    target: str
    origin: str
    span: Span | None = None


@dataclass(frozen=True)
class Ordering:
    """`before` must finish before `after` starts (a `PartialOrdering-Strict`)."""

    before: str  # step IRI
    after: str  # step IRI
    constraint: str  # IRI (or generated id) of the ordering individual
    span: Span | None = None


@dataclass(frozen=True)
class Step:
    """One `subAction some X` of a recipe.

    `iri` names the step: the class X, or a generated IRI for an anonymous
    class expression (see compiler/extract/recipe.py for the rule). `action_classes` are its
    named superclasses, `ancestors` every named ancestor class, nearest first
    (breadth-first over rdfs:subClassOf, ties by IRI), which is what the
    primitive registry and capability matching resolve through. `hints` are
    annotation values the ontology gives for the class or an ancestor, e.g.
    `(roboearth:providedByMotionPrimitive, "navigate")`, nearest first.
    `recipe` is the sub-recipe this step expands to when X is a recipe.
    """

    iri: str
    name: str
    label: str | None
    action_classes: tuple[str, ...]
    ancestors: tuple[str, ...]
    parameters: tuple[Designator, ...] = ()
    requirements: tuple[Requirement, ...] = ()
    hints: tuple[tuple[str, str], ...] = ()
    recipe: "Recipe | None" = None
    span: Span | None = None


@dataclass(frozen=True)
class Recipe:
    """An action recipe: a class with steps and a strict partial order on them.

    `steps` are sorted by IRI; `orderings` are the stated pairs (sorted by
    before, after, constraint), not their closure: unordered steps stay
    unordered. `requirements` are those of the recipe class itself (and
    inherited); `all_requirements()` adds those of every step, recursively.
    """

    iri: str
    name: str
    label: str | None
    action_classes: tuple[str, ...]
    ancestors: tuple[str, ...]
    steps: tuple[Step, ...]
    orderings: tuple[Ordering, ...]
    requirements: tuple[Requirement, ...] = ()
    parameters: tuple[Designator, ...] = ()
    span: Span | None = None

    def step(self, iri: str) -> Step:
        for s in self.steps:
            if s.iri == iri:
                return s
        raise KeyError(iri)

    def walk(self):
        """This recipe and every sub-recipe, depth first, in step order."""
        yield self
        for s in self.steps:
            if s.recipe is not None:
                yield from s.recipe.walk()

    def all_requirements(self) -> tuple[tuple[Step | None, Requirement], ...]:
        """The recipe's own requirements (step None), then every step's,
        recursively. A sub-recipe's own requirements are not repeated: the
        step that expands to it already carries them (it is of that class)."""
        return tuple([(None, r) for r in self.requirements] + self._step_requirements())

    def _step_requirements(self) -> list[tuple[Step, Requirement]]:
        out: list[tuple[Step, Requirement]] = []
        for s in self.steps:
            out.extend((s, r) for r in s.requirements)
            if s.recipe is not None:
                out.extend(s.recipe._step_requirements())
        return out


def local_name(iri: str) -> str:
    """The part of an IRI after the last `#` or `/` (the name users see)."""
    for sep in ("#", "/", ":"):
        if sep in iri:
            tail = iri.rsplit(sep, 1)[1]
            if tail:
                return tail
    return iri


def to_data(value: Any) -> Any:
    """The JSON-ready form of an IR value."""
    if isinstance(value, Span):
        return {"path": value.path, "line": value.line, "col": value.col,
                "end_line": value.end_line, "end_col": value.end_col}
    if is_dataclass(value):
        return {f.name: to_data(getattr(value, f.name)) for f in fields(value)}
    if isinstance(value, (tuple, list)):
        return [to_data(v) for v in value]
    return value


def to_json(recipe: Recipe) -> str:
    return json.dumps({"schema": SCHEMA_VERSION, "recipe": to_data(recipe)}, indent=2, ensure_ascii=False) + "\n"


def _span(data: Any) -> Span | None:
    if data is None:
        return None
    return Span(data["path"], data["line"], data["col"], data.get("end_line", 0), data.get("end_col", 0))


def _designator(d: dict) -> Designator:
    return Designator(d["role"], d["kind"], d["value"], d["restriction"], tuple(d["types"]),
                      tuple(tuple(f) for f in d["facts"]), _span(d["span"]),
                      d.get("origin"), d.get("count"))


def _requirement(d: dict) -> Requirement:
    return Requirement(d["property"], d["target"], d["origin"], _span(d["span"]))


def _step(d: dict) -> Step:
    return Step(d["iri"], d["name"], d["label"], tuple(d["action_classes"]), tuple(d["ancestors"]),
                tuple(_designator(x) for x in d["parameters"]),
                tuple(_requirement(x) for x in d["requirements"]),
                tuple(tuple(h) for h in d["hints"]),
                None if d["recipe"] is None else _recipe(d["recipe"]), _span(d["span"]))


def _recipe(d: dict) -> Recipe:
    return Recipe(d["iri"], d["name"], d["label"], tuple(d["action_classes"]), tuple(d["ancestors"]),
                  tuple(_step(s) for s in d["steps"]),
                  tuple(Ordering(o["before"], o["after"], o["constraint"], _span(o["span"])) for o in d["orderings"]),
                  tuple(_requirement(x) for x in d["requirements"]),
                  tuple(_designator(x) for x in d["parameters"]), _span(d["span"]))


def from_json(text: str) -> Recipe:
    """Inverse of `to_json` (used by tests and by tools that consume the IR)."""
    data = json.loads(text)
    if data.get("schema") != SCHEMA_VERSION:
        raise ValueError(f"unsupported IR schema {data.get('schema')!r}")
    return _recipe(data["recipe"])

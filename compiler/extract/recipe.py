"""Building the recipe IR from the graph: steps, designators, orderings.

A recipe is a named class with `subAction some X` restrictions of its own
(inherited steps do not count: `knowrob:PuttingSomethingSomewhere` states
sub-actions in knowrob.owl, but a recipe step that specialises it is still a
single step). Parameters, requirements and hints, by contrast, are inherited:
a restriction stated on `Reaching` holds for every subclass, so a step
carries it too, with `origin` naming the class it comes from, nearest first
(inherit.py).

Anonymous steps (`subAction some (GraspObjectWithRightGripper and
objectActedOn some DrinkingBottle)`) are named after their named conjuncts
(`<recipe IRI>/GraspObjectWithRightGripper`, `-2`, `-3` on collisions, in
order of their Manchester text). The rule for orderings that name something
that is not a step (roboearth's serve_drink.owl names `GraspBottle` while the
step is anonymous): when exactly one name is unresolved and exactly one step
is anonymous, that step *is* the named class: it takes its IRI, and its
class's axioms and sub-recipe join the expression's (warning W0205).
Anything else is left for checks.py to report.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

from rdflib import URIRef
from rdflib.term import Node

from ..diagnostics import Reporter, Span
from ..ir import Ordering, Recipe, Step
from ..ir import local_name
from .graph import OwlView, Restriction, view_of
from .inherit import Inheritance


@dataclass(slots=True)
class RawStep:
    """A `subAction` restriction before it becomes a Step."""

    restriction: Restriction
    named: list[URIRef]  # the named class, or an expression's named conjuncts
    own: list[Restriction]  # restrictions stated on the step itself
    anonymous: bool
    iri: str = ""
    name: str = ""
    resolved_from: URIRef | None = None  # the ordering name an anonymous step took
    node: URIRef | None = None  # `iri` as a node (the class itself for a named step)


class Raw(NamedTuple):
    """What a recipe class states: its steps (sorted, named), its ordering
    constraints `(individual, restriction, befores, afters)` in the graph's
    order, and its other restrictions (for parameters and requirements)."""

    steps: list[RawStep]
    orders: list[tuple[Node, Restriction, tuple[Node, ...], tuple[Node, ...]]]
    others: list[Restriction]


class RecipeBuilder:
    """Extracts recipes from one ontology; each recipe class is built once."""

    def __init__(self, ontology, reporter: Reporter, view: OwlView | None = None):
        self.ontology = ontology
        self.reporter = reporter
        self.view = view_of(ontology, view)
        self.built: dict[URIRef, Recipe | None] = {}
        self.chain: list[URIRef] = []
        self._recipe_class: dict[Node, bool] = {}
        self._raw: dict[URIRef, Raw] = {}
        self._span_of = ontology.spans.get  # = ontology.span_of
        self.inherit = Inheritance(self.view, self.span)

    # --- locations ----------------------------------------------------------

    def span(self, *nodes: Node | None) -> Span:
        for n in nodes:
            if n is not None:
                s = self._span_of(n)
                if s is not None:
                    return s
        return Span(self.ontology.path, 1, 1)

    # --- what a class says ----------------------------------------------------

    def is_recipe(self, cls: Node) -> bool:
        # Memoised: asked of every class the file defines and of every step;
        # the step properties are fixed once the view is built.
        known = self._recipe_class.get(cls)
        if known is None:
            known = self._recipe_class[cls] = isinstance(cls, URIRef) and self._states_steps(cls)
        return known

    def _states_steps(self, cls: URIRef) -> bool:
        role_of = self.view.role_of
        for r in self.view.conjuncts(cls)[1]:
            if role_of(r.property) == "step" and r.requires:
                return True
        return False

    def raw(self, cls: URIRef) -> Raw:
        """Steps and ordering constraints a recipe class states, with the
        anonymous-step naming and resolution rule applied."""
        known = self._raw.get(cls)
        if known is not None:
            return known
        v = self.view
        steps: list[RawStep] = []
        orders: list[tuple[Node, Restriction, tuple[Node, ...], tuple[Node, ...]]] = []
        others: list[Restriction] = []
        rs = v.conjuncts(cls)[1]
        for r, role in zip(rs, v.roles(rs)):
            if role == "step":
                if r.requires:
                    steps.append(self._raw_step(r))
            elif role == "ordering":
                if r.kind == "value":
                    befores, afters = v.ordering_ends(r.filler)
                    orders.append((r.filler, r, befores, afters))
            else:
                others.append(r)
        # Deduplicate steps stated twice (same class, or same expression
        # text): the first restriction in restriction_key order stands.
        unique: dict[str, RawStep] = {}
        for s in steps:
            key = s.iri if not s.anonymous else "expr:" + v.render(s.restriction.filler)
            first = unique.setdefault(key, s)
            if first is not s and v.restriction_key(s.restriction) < v.restriction_key(first.restriction):
                unique[key] = s
        steps = [unique[k] for k in sorted(unique)]
        self._name_anonymous(cls, steps)
        self._resolve(cls, steps, orders)
        known = self._raw[cls] = Raw(steps, orders, others)
        return known

    def _raw_step(self, r: Restriction) -> RawStep:
        if isinstance(r.filler, URIRef):
            iri = str(r.filler)
            own = self.view.conjuncts(r.filler)[1]  # the view's list: read, never changed
            return RawStep(r, [r.filler], own, False, iri, local_name(iri), node=r.filler)
        named: list[URIRef] = []
        rs: list[Restriction] = []
        self.view.flatten(r.filler, named, rs)
        return RawStep(r, sorted(set(named), key=str), list(dict.fromkeys(rs)), True)

    def _name_anonymous(self, cls: URIRef, steps: list[RawStep]) -> None:
        anon = sorted((s for s in steps if s.anonymous), key=lambda s: self.view.render(s.restriction.filler))
        if not anon:
            return
        taken = {s.name for s in steps if not s.anonymous}
        for s in anon:
            base = "-".join(local_name(str(n)) for n in s.named) or "Step"
            name, k = base, 1
            while name in taken:
                k += 1
                name = f"{base}-{k}"
            taken.add(name)
            s.iri, s.name = f"{cls}/{name}", name
            s.node = URIRef(s.iri)

    def _resolve(self, cls: URIRef, steps: list[RawStep], orders) -> None:
        anon = [s for s in steps if s.anonymous]
        if len(anon) != 1:
            return
        iris = {s.iri for s in steps}
        unknown = sorted({str(x) for _, _, bs, as_ in orders for x in bs + as_} - iris)
        if len(unknown) != 1:
            return
        s, name = anon[0], URIRef(unknown[0])
        text = self.view.render(s.restriction.filler)
        s.resolved_from = s.node = name
        s.iri, s.name = str(name), local_name(str(name))
        if isinstance(name, URIRef) and (name, None, None) in self.view.g:
            s.named = sorted(set(s.named) | set(self.view.conjuncts(name)[0]) - {name}, key=str)
            s.own = list(dict.fromkeys(s.own + self.view.conjuncts(name)[1]))
        self.reporter.warning(
            "W0205",
            f"ordering constraints of {local_name(str(cls))} name {local_name(str(name))}, which is not a step; "
            f"taking it to mean the only anonymous step, ({text})",
            self.span(s.restriction.node, s.restriction.filler, cls),
            notes=("rule: one unresolved ordering name and one anonymous step are the same step; "
                   "name the step's class to silence this",))

    # --- building ---------------------------------------------------------------

    def recipe(self, cls: URIRef) -> Recipe | None:
        if cls in self.built:
            return self.built[cls]
        self.chain.append(cls)
        try:
            steps, orders, others = self.raw(cls)
            v = self.view
            above = self.inherit.above(v.conjuncts(cls)[0])
            params, reqs, _ = self.inherit.of(str(cls), cls, others, above)
            built_steps = tuple(sorted((self.step(cls, s) for s in steps), key=lambda st: st.iri))
            recipe = Recipe(
                iri=str(cls), name=local_name(str(cls)), label=v.label(cls),
                action_classes=above.action_classes, ancestors=above.ancestors,
                steps=built_steps,
                orderings=self.orderings(cls, orders),
                requirements=reqs, parameters=params, span=self.span(cls))
        finally:
            self.chain.pop()
        self.built[cls] = recipe
        return recipe

    def orderings(self, cls: URIRef, orders) -> tuple[Ordering, ...]:
        """The stated constraints sorted by before, after and constraint, each
        once; E0206 for one that names two steps on a side. A constraint that
        is referenced but never described (neither step: its individual was
        deleted, and KnowRob ignored it) is W0216 and dropped."""
        span_of = self._span_of
        dangling = [(o, r) for o, r, befores, afters in orders if not befores and not afters]
        if dangling:
            dangling.sort(key=lambda e: self.view.restriction_key(e[1]))
            for o, r in dangling:
                self.reporter.warning(
                    "W0216", f"ordering constraint {_name(o)} of {local_name(str(cls))} is referenced "
                             "but never described (no occursBeforeInOrdering, no occursAfterInOrdering); ignored",
                    self.span(o, r.node),
                    notes=("KnowRob ignored such references too; remove it, or describe the constraint",))
            orders = [e for e in orders if e[2] or e[3]]
        rows = [(str(befores[0]) if befores else "", str(afters[0]) if afters else "",
                 str(o) if isinstance(o, URIRef) else _anonymous_constraint(befores, afters),
                 span_of(o) or self.span(r.node))  # = self.span(o, r.node), without its loop
                for o, r, befores, afters in orders]
        several = [(r, o, role, values) for o, r, befores, afters in orders if len(befores) > 1 or len(afters) > 1
                   for role, values in (("occursBeforeInOrdering", befores), ("occursAfterInOrdering", afters))
                   if len(values) > 1]
        several.sort(key=lambda e: self.view.restriction_key(e[0]))  # `orders` is in the graph's order
        for r, o, role, values in several:
            self.reporter.error(
                "E0206",
                f"ordering constraint {local_name(str(o))} has {len(values)} {role} values "
                f"({', '.join(local_name(str(x)) for x in values)}); a PartialOrdering-Strict orders "
                "exactly one step before one other",
                self.span(o, r.node))
        rows.sort()
        return tuple(Ordering(before=before, after=after, constraint=constraint, span=span)
                     for i, (before, after, constraint, span) in enumerate(rows) if not i or rows[i] != rows[i - 1])

    def sub_recipe_class(self, s: RawStep) -> URIRef | None:
        if s.resolved_from is not None and self.is_recipe(s.resolved_from):
            return s.resolved_from
        if not s.anonymous:
            return s.named[0] if self.is_recipe(s.named[0]) else None
        recipes = [n for n in s.named if self.is_recipe(n)]
        return recipes[0] if recipes else None

    def step(self, recipe_cls: URIRef, s: RawStep) -> Step:
        v = self.view
        above = self.inherit.above(s.named if s.anonymous else v.conjuncts(s.named[0])[0])
        params, reqs, hints = self.inherit.of(s.iri, s.node, s.own, above)
        sub = self.sub_recipe_class(s)
        sub_recipe = None
        if sub is not None:
            if sub in self.chain:
                names = [local_name(str(c)) for c in self.chain[self.chain.index(sub):]] + [local_name(str(sub))]
                self.reporter.error(
                    "E0202", f"recipe {local_name(str(sub))} contains itself: {' -> '.join(names)}",
                    self.span(s.restriction.node, recipe_cls))
            else:
                sub_recipe = self.recipe(sub)
        node = s.restriction.filler if not s.anonymous else None
        label = v.label(s.node) if not s.anonymous or s.resolved_from is not None else None
        return Step(iri=s.iri, name=s.name, label=label, action_classes=above.action_classes,
                    ancestors=above.ancestors, parameters=params, requirements=reqs, hints=hints, recipe=sub_recipe,
                    span=self.span(s.restriction.node, node, recipe_cls))

def _name(constraint) -> str:
    return local_name(str(constraint)) if isinstance(constraint, URIRef) else "[ ]"


def _anonymous_constraint(befores, afters) -> str:
    """A name for an ordering individual written as a blank node: by content,
    never by the blank node's random id."""
    ends = [", ".join(local_name(str(x)) for x in xs) or "?" for xs in (befores, afters)]
    return f"[{ends[0]} before {ends[1]}]"

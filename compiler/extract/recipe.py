"""Building the recipe IR from the graph: steps, designators, orderings.

A recipe is a named class with `subAction some X` restrictions of its own
(inherited steps do not count: `knowrob:PuttingSomethingSomewhere` states
sub-actions in knowrob.owl, but a recipe step that specialises it is still a
single step). Parameters, requirements and hints, by contrast, are inherited:
a restriction stated on `Reaching` holds for every subclass, so a step
carries it too, with `origin` naming the class it comes from, nearest first.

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

from rdflib import Literal, URIRef
from rdflib.term import Node

from ..diagnostics import Reporter, Span
from ..ir import Designator, Ordering, Recipe, Requirement, Step
from .graph import OwlView, Restriction, local_name, view_of


@dataclass
class RawStep:
    """A `subAction` restriction before it becomes a Step."""

    restriction: Restriction
    named: list[URIRef]  # the named class, or an expression's named conjuncts
    own: list[Restriction]  # restrictions stated on the step itself
    anonymous: bool
    iri: str = ""
    name: str = ""
    resolved_from: URIRef | None = None  # the ordering name an anonymous step took


class RecipeBuilder:
    """Extracts recipes from one ontology; each recipe class is built once."""

    def __init__(self, ontology, reporter: Reporter, view: OwlView | None = None):
        self.ontology = ontology
        self.reporter = reporter
        self.view = view or view_of(ontology)
        self.built: dict[URIRef, Recipe | None] = {}
        self.chain: list[URIRef] = []
        self._contrib: dict[URIRef, tuple] = {}
        self._raw: dict[URIRef, tuple[list[RawStep], list[tuple[Node, Restriction, list, list]]]] = {}

    # --- locations ----------------------------------------------------------

    def span(self, *nodes: Node | None) -> Span:
        for n in nodes:
            if n is not None:
                s = self.ontology.span_of(n)
                if s is not None:
                    return s
        return Span(self.ontology.path, 1, 1)

    # --- what a class says ----------------------------------------------------

    def is_recipe(self, cls: Node) -> bool:
        if not isinstance(cls, URIRef):
            return False
        return any(self.view.role_of(r.property) == "step" and r.requires for r in self.view.conjuncts(cls)[1])

    def raw(self, cls: URIRef):
        """Steps and ordering constraints a recipe class states, with the
        anonymous-step naming and resolution rule applied."""
        if cls in self._raw:
            return self._raw[cls]
        v = self.view
        steps: list[RawStep] = []
        orders: list[tuple[Node, Restriction, list, list]] = []
        for r in v.conjuncts(cls)[1]:
            role = v.role_of(r.property)
            if role == "step" and r.requires:
                if isinstance(r.filler, URIRef):
                    steps.append(RawStep(r, [r.filler], list(v.conjuncts(r.filler)[1]), False, str(r.filler),
                                         local_name(str(r.filler))))
                else:
                    named: list[URIRef] = []
                    rs: list[Restriction] = []
                    v.flatten(r.filler, named, rs)
                    steps.append(RawStep(r, sorted(set(named)), sorted(set(rs), key=v.restriction_key), True))
            elif role == "ordering" and r.kind == "value":
                befores, afters = v.ordering_ends(r.filler)
                orders.append((r.filler, r, befores, afters))
        # Deduplicate steps stated twice (same class, or same expression text).
        unique: dict[str, RawStep] = {}
        for s in steps:
            key = str(s.restriction.filler) if not s.anonymous else "expr:" + v.render(s.restriction.filler)
            unique.setdefault(key, s)
        steps = [unique[k] for k in sorted(unique)]
        self._name_anonymous(cls, steps)
        self._resolve(cls, steps, orders)
        self._raw[cls] = (steps, orders)
        return steps, orders

    def _name_anonymous(self, cls: URIRef, steps: list[RawStep]) -> None:
        taken = {local_name(s.iri) for s in steps if not s.anonymous}
        anon = sorted((s for s in steps if s.anonymous), key=lambda s: self.view.render(s.restriction.filler))
        for s in anon:
            base = "-".join(local_name(str(n)) for n in s.named) or "Step"
            name, k = base, 1
            while name in taken:
                k += 1
                name = f"{base}-{k}"
            taken.add(name)
            s.iri, s.name = f"{cls}/{name}", name

    def _resolve(self, cls: URIRef, steps: list[RawStep], orders) -> None:
        iris = {s.iri for s in steps}
        unknown = sorted({str(x) for _, _, bs, as_ in orders for x in bs + as_} - iris)
        anon = [s for s in steps if s.anonymous]
        if len(unknown) != 1 or len(anon) != 1:
            return
        s, name = anon[0], URIRef(unknown[0])
        text = self.view.render(s.restriction.filler)
        s.resolved_from = name
        s.iri, s.name = str(name), local_name(str(name))
        if isinstance(name, URIRef) and (name, None, None) in self.view.g:
            s.named = sorted(set(s.named) | set(self.view.conjuncts(name)[0]) - {name})
            s.own = sorted(set(s.own) | set(self.view.conjuncts(name)[1]), key=self.view.restriction_key)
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
            steps, orders = self.raw(cls)
            v = self.view
            named, _ = v.conjuncts(cls)
            params, reqs, hints = self.inherited(str(cls), v.conjuncts(cls)[1], named)
            built_steps = tuple(sorted((self.step(cls, s) for s in steps), key=lambda st: st.iri))
            orderings = []
            for o, r, befores, afters in orders:
                for role, values in (("occursBeforeInOrdering", befores), ("occursAfterInOrdering", afters)):
                    if len(values) > 1:
                        self.reporter.error(
                            "E0206",
                            f"ordering constraint {local_name(str(o))} has {len(values)} {role} values "
                            f"({', '.join(local_name(str(x)) for x in values)}); a PartialOrdering-Strict orders "
                            "exactly one step before one other",
                            self.span(o, r.node))
                orderings.append(Ordering(
                    str(befores[0]) if befores else "", str(afters[0]) if afters else "",
                    str(o) if isinstance(o, URIRef) else _anonymous_constraint(befores, afters),
                    self.span(o, r.node)))
            recipe = Recipe(
                iri=str(cls), name=local_name(str(cls)), label=v.label(cls),
                action_classes=tuple(str(n) for n in named),
                ancestors=tuple(str(c) for c, _ in v.ancestors(named)),
                steps=built_steps,
                orderings=tuple(sorted(set(orderings), key=lambda o: (o.before, o.after, o.constraint))),
                requirements=reqs, parameters=params, span=self.span(cls))
        finally:
            self.chain.pop()
        self.built[cls] = recipe
        return recipe

    def sub_recipe_class(self, s: RawStep) -> URIRef | None:
        if s.resolved_from is not None and self.is_recipe(s.resolved_from):
            return s.resolved_from
        if not s.anonymous:
            return s.named[0] if self.is_recipe(s.named[0]) else None
        recipes = [n for n in s.named if self.is_recipe(n)]
        return recipes[0] if recipes else None

    def step(self, recipe_cls: URIRef, s: RawStep) -> Step:
        v = self.view
        if s.anonymous:
            action_classes = s.named
        else:
            action_classes = v.conjuncts(s.named[0])[0]
        params, reqs, hints = self.inherited(s.iri, s.own, action_classes)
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
        label = v.label(URIRef(s.iri)) if not s.anonymous or s.resolved_from is not None else None
        return Step(
            iri=s.iri, name=s.name, label=label,
            action_classes=tuple(str(c) for c in action_classes),
            ancestors=tuple(str(c) for c, _ in v.ancestors(action_classes)),
            parameters=params, requirements=reqs, hints=hints, recipe=sub_recipe,
            span=self.span(s.restriction.node, node, recipe_cls))

    def inherited(self, origin: str, own: list[Restriction], supers) -> tuple[tuple, tuple, tuple]:
        """Parameters, requirements and hints from a class's own restrictions
        and every ancestor's, nearest first (depth, then property, then value)."""
        params: list[tuple] = []
        reqs: list[tuple] = []
        hints: list[tuple[str, str]] = []
        levels = [(0, self._contributions(origin, own))]
        levels += [(depth, self._class_contributions(c)) for c, depth in self.view.ancestors(supers)]
        for depth, (ps, rs, hs) in levels:
            params.extend(((depth, *key), d) for key, d in ps)
            reqs.extend(((depth, *key), r) for key, r in rs)
            hints.extend(hs)
        params.sort(key=lambda x: x[0])
        reqs.sort(key=lambda x: x[0])
        return tuple(d for _, d in params), tuple(r for _, r in reqs), tuple(dict.fromkeys(hints))

    def _class_contributions(self, cls: URIRef):
        # What an ancestor contributes is the same for every step below it.
        if cls not in self._contrib:
            self._contrib[cls] = self._contributions(str(cls), self.view.conjuncts(cls)[1])
        return self._contrib[cls]

    def _contributions(self, where: str, rs: list[Restriction]):
        v = self.view
        params, reqs, hints = [], [], []
        for r in rs:
            role = v.role_of(r.property)
            if role == "parameter":
                d = self.designator(r, where)
                params.append(((d.role, d.kind, d.value, d.restriction, d.count or 0), d))
            elif role == "dependency" and r.requires:
                target = str(r.filler) if isinstance(r.filler, URIRef) else v.render(r.filler)
                reqs.append(((str(r.property), target),
                             Requirement(str(r.property), target, where, self.span(r.node, URIRef(where)))))
            elif role == "hint" and r.kind == "value" and isinstance(r.filler, Literal):
                hints.append((str(r.property), str(r.filler)))
        subject = URIRef(where)
        if subject in v.g.out:  # hints given as annotations on the class itself
            for p in sorted(v.hint_props):
                hints.extend((str(p), lit) for lit in sorted(str(o) for o in v.g.objects(subject, p)
                                                            if isinstance(o, Literal)))
        return params, reqs, hints

    def designator(self, r: Restriction, origin: str) -> Designator:
        v = self.view
        f = r.filler
        span = self.span(r.node, URIRef(origin) if origin else None)
        common = dict(role=str(r.property), restriction=r.kind, span=span, origin=origin, count=r.count)
        if isinstance(f, Literal):
            return Designator(kind="literal", value=str(f),
                              types=(str(f.datatype),) if f.datatype is not None else (), **common)
        if isinstance(f, URIRef) and (r.kind == "value" or v.is_individual(f)):
            return Designator(kind="individual", value=str(f), types=v.types_of(f), facts=v.facts_of(f), **common)
        if isinstance(f, URIRef):
            return Designator(kind="class", value=str(f), types=(str(f),), **common)
        named: list[URIRef] = []
        v.flatten(f, named, [])
        if r.kind == "value":  # an anonymous individual
            return Designator(kind="individual", value=v.render(f), types=v.types_of(f), facts=v.facts_of(f), **common)
        return Designator(kind="expression", value=v.render(f), types=tuple(sorted(str(n) for n in set(named))),
                          **common)


def _anonymous_constraint(befores, afters) -> str:
    """A name for an ordering individual written as a blank node: by content,
    never by the blank node's random id."""
    ends = [", ".join(local_name(str(x)) for x in xs) or "?" for xs in (befores, afters)]
    return f"[{ends[0]} before {ends[1]}]"

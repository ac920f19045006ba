"""Requirements x self-model x knowledge -> Match. Pure: no RDF, no I/O.

The rules are mod_srdl's (KnowRob srdl2.pl):
- `cap_available_on_robot`: a capability is available when the robot
  individual asserts `hasCapability` of it or of a subclass, when a class of
  the robot does (`hasCapability some C` restrictions, never for the root
  class Capability itself), or when it is a Capability and every component
  and capability it depends on (stated or inherited) is available;
- `comp_type_available`: a component type is available when some component
  of the robot is an instance of it, through the class hierarchy and the
  robot's defined classes (owl:equivalentClass restrictions), never by name.
Beyond mod_srdl, as in the RoboEarth paper's Fig. 6: a component type the
robot lacks is still met when a loaded ontology offers an individual of it
(or of any specialisation) that a robot can be given (a software component:
a map, an object recognition model) and whose own dependencies the robot
meets; every offer is tried, the first (by IRI) whose dependencies are all
met is chosen, the others are kept with the reason they were rejected.
Availability is the least fixpoint of these rules, so dependency cycles
make nothing available by themselves and the result does not depend on the
order anything is listed in.

A door need (requirements.py, kind "door": opening one particular door) is
met when the robot asserts OpeningADoorCapability (it stands, as any
asserted capability), or when one of its specialisations is available for
that door: every dependency available, where a dependency on an
ObjectArticulationModel is met only by an articulation model of the door's
class or of the class of what the door is part of (or of a superclass): a
component or offered individual that is an ObjectArticulationModel (or a
simulator's GroundTruthObjectModel, which knows every joint of its world)
and providesModelFor it, or any object model that states a joint of it.
The general "every dependency is available" route of OpeningADoorCapability
itself does not meet it: without one of the ways, the door's joint is unknown.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

from ..diagnostics import a_or_an
from ..ir import local_name
from .model import (ARTICULATION_MODEL, CAPABILITY, GROUND_TRUTH_MODEL, OWL_THING, RECOGNITION_MODEL, ClassExpr,
                    Knowledge, Offer, SelfModel, side_of)
from .requirements import Need, RequirementTree, StepNeeds, dependency_kind

AVAILABLE, ACQUIRED, MISSING = "available", "acquired", "missing"
# Not met, and not needed: a dependency of an asserted capability, or the other
# branches of an `or` that is met. Never counted as missing.
WAIVED = "waived"
_PART = "part"  # pseudo-property: a component's parts, for `subComponent some X` definitions
_PART_PROPERTIES = ("subComponent", "successorInKinematicChain", "succeedingLink", "succeedingJoint")


@dataclass(frozen=True)
class Alternative:
    """An offered individual tried for a requirement: chosen, or rejected with `missing`."""

    iri: str
    classes: tuple[str, ...]
    chosen: bool
    missing: tuple[str, ...] = ()


@dataclass(frozen=True)
class Verdict:
    """Whether one requirement is met, how, and what it in turn needs.

    `status` is AVAILABLE (the robot has it), ACQUIRED (an offered
    individual is used, `provider`), MISSING, or WAIVED (not met, but what
    depends on it is met otherwise: the capability is asserted, or another
    branch of an `or` is met). `deps` are the verdicts of
    its own dependencies (the requirement tree's closure); `alternatives` the
    offers tried; `specialisations` the subclasses that would satisfy it."""

    kind: str
    target: ClassExpr
    status: str
    how: str
    provider: str | None = None
    deps: tuple["Verdict", ...] = ()
    alternatives: tuple[Alternative, ...] = ()
    specialisations: tuple[str, ...] = ()
    subject: str | None = None
    origin: str | None = None

    @property
    def ok(self) -> bool:
        return self.status != MISSING

    def label(self) -> str:
        return describe(self.target)


@dataclass(frozen=True)
class NeedResult:
    entry: StepNeeds
    need: Need
    verdict: Verdict


@dataclass(frozen=True)
class Gap:
    """A missing requirement of a step, as a chain from the step's need down
    to the missing leaf (what the robot lacks)."""

    entry: StepNeeds
    need: Need
    chain: tuple[Verdict, ...]

    @property
    def leaf(self) -> Verdict:
        return self.chain[-1]


@dataclass(frozen=True)
class Match:
    robot: str
    recipe: str
    results: tuple[NeedResult, ...]

    @property
    def feasible(self) -> bool:
        return all(r.verdict.ok for r in self.results)

    def infeasible_steps(self) -> tuple[str, ...]:
        return tuple(sorted({r.entry.iri for r in self.results if not r.verdict.ok}))

    def missing(self) -> tuple[str, ...]:
        """The missing leaves, as `kind:Label` strings, sorted and unique."""
        return tuple(sorted({f"{g.leaf.kind}:{g.leaf.label()}" + (f"@{local_name(g.leaf.subject)}" if g.leaf.subject else "")
                             for g in self.gaps()}))

    def acquired(self) -> tuple[Verdict, ...]:
        seen: dict[tuple, Verdict] = {}
        for r in self.results:
            for v in walk(r.verdict, needed=True):
                if v.status == ACQUIRED and v.provider:
                    seen.setdefault((v.provider, v.label()), v)
        return tuple(seen[k] for k in sorted(seen))

    def gaps(self) -> tuple[Gap, ...]:
        out = []
        for r in self.results:
            if not r.verdict.ok:
                for chain in _missing_chains(r.verdict, ()):
                    out.append(Gap(r.entry, r.need, chain))
        return tuple(out)


def _prefix(iri: str) -> str:
    """`knowrob` of `http://knowrob.org/kb/knowrob.owl#X`: the document's name, as a prefix."""
    doc = iri.split("#", 1)[0] if "#" in iri else iri.rsplit("/", 1)[0]
    name = doc.rstrip("/").rsplit("/", 1)[-1]
    return name[:-4] if name.endswith(".owl") else name


def labels(verdicts) -> list[str]:
    """The verdicts' labels, prefixed where two of them share a local name
    (`knowrob:ObjectRecognitionModel`, `srdl2-comp:ObjectRecognitionModel`)."""
    plain = [v.label() for v in verdicts]
    return [f"{_prefix(v.target.iri)}:{text}" if v.target.op == "class" and plain.count(text) > 1 else text
            for v, text in zip(verdicts, plain)]


def _waived(v: Verdict) -> Verdict:
    """`v` with everything missing in it marked WAIVED (what needs it is met otherwise)."""
    if v.ok and not v.deps:
        return v
    deps = tuple(_waived(d) for d in v.deps)
    status = WAIVED if v.status == MISSING else v.status
    return Verdict(v.kind, v.target, status, v.how, v.provider, deps, v.alternatives, v.specialisations,
                   v.subject, v.origin)


def walk(v: Verdict, needed: bool = False):
    """`v` and every verdict below it; with `needed`, not below what is waived
    (an offer under it would not be given: nothing needs it)."""
    yield v
    if needed and v.status == WAIVED:
        return
    for d in v.deps:
        yield from walk(d, needed)


def _missing_chains(v: Verdict, prefix: tuple[Verdict, ...]):
    chain = prefix + (v,)
    below = [d for d in v.deps if not d.ok]
    # A door need is one gap: its ways are explained together (feasibility.py).
    if v.target.op in ("or", "and") or v.kind == "door" or not below or len(chain) > 12:
        yield chain
        return
    for d in below:
        yield from _missing_chains(d, chain)


def _where(offer: Offer) -> str:
    if offer.span is None:
        return "a loaded ontology"
    return offer.span.path.rsplit("/", 1)[-1]


def describe(expr: ClassExpr) -> str:
    if expr.op == "class":
        return local_name(expr.iri)
    if expr.op in ("or", "and"):
        return "(" + f" {expr.op} ".join(describe(a) for a in expr.args) + ")"
    if expr.op == "some":
        return f"({local_name(expr.iri)} some {describe(expr.args[0])})"
    return f"({local_name(expr.iri)} value {local_name(expr.value)})"


class Matcher:
    """Availability of every class relevant to some requirements on one robot."""

    def __init__(self, robot: SelfModel, knowledge: Knowledge):
        self.robot = robot
        self.k = knowledge
        self._classes_of: dict[str, frozenset[str]] = {}
        self.provider: dict[str, str] = {}  # class -> first robot component (by IRI) that is one
        comps = sorted(robot.components, key=lambda c: c.iri)
        self._by_iri = {c.iri: c for c in comps}
        for c in comps:
            for cls in self.classes_of(c.iri, c.types, c.facts + tuple((_PART, p) for p in c.parts)):
                self.provider.setdefault(cls, c.iri)
        self.asserted: dict[str, tuple[str, str]] = {}  # capability class -> (asserted by, asserted cap)
        own = [(robot.iri, cap) for cap in robot.capabilities]
        by_class = [pair for t in robot.types for pair in knowledge.capabilities_of_class(t)]
        for who, cap in sorted(own) + sorted(by_class):
            for sup in knowledge.ancestors(cap):
                if who != robot.iri and sup == CAPABILITY:
                    continue  # srdl2.pl: class assertions never scale up to Capability itself
                self.asserted.setdefault(sup, (who, cap))
        parts = {c.iri for c in robot.components} | {robot.iri}
        self.offers: tuple[Offer, ...] = tuple(o for o in knowledge.offers
                                                if o.iri not in parts and knowledge.is_acquirable(o.types))
        self.models = [(c.iri, m) for c in comps if c.models_for for m in c.models_for]
        self._cap: dict[str, bool] = {}
        self._comp: dict[str, bool] = {}
        self._offer_ok: dict[str, bool] = {}
        self._solved = False
        self._relevant_caps: set[str] = set()
        self._relevant_comps: set[str] = set()
        self._sides: dict[str, dict[str, list[str]]] = {}  # class -> side (or "") -> its components, by IRI

    def of_side(self, cls: str, side: str | None) -> list[str]:
        """The robot's components that are a `cls` on `side` ("left", "right", or
        None: of no stated side), by IRI; worked out once per class."""
        if cls not in self._sides:
            by_side: dict[str, list[str]] = {}
            for c in self._by_iri.values():
                if cls in self._classes_of.get(c.iri, ()):
                    by_side.setdefault(c.side or "", []).append(c.iri)
            self._sides[cls] = by_side
        return self._sides[cls].get(side or "", [])

    # -- classification ---------------------------------------------------
    def classes_of(self, iri: str, types, facts=()) -> frozenset[str]:
        """Every class `iri` is an instance of: its types, their ancestors,
        and defined classes whose definition it satisfies."""
        done = self._classes_of.get(iri)
        if done is not None:
            return done
        out: set[str] = set()
        for t in types:
            out |= self.k.ancestors(t)
        if self.k.definitions:
            for cls, exprs in sorted(self.k.definitions.items()):
                if cls not in out and any(self._satisfies(e, out, facts) for e in exprs):
                    out |= self.k.ancestors(cls)
        result = frozenset(out)
        self._classes_of[iri] = result
        return result

    def _satisfies(self, e: ClassExpr, classes: set[str], facts) -> bool:
        if e.op == "class":
            return e.iri in classes
        if e.op == "and":
            return all(self._satisfies(a, classes, facts) for a in e.args)
        if e.op == "or":
            return any(self._satisfies(a, classes, facts) for a in e.args)
        if e.op == "value":
            return (e.iri, e.value) in facts
        if e.op == "some":  # some value along the property (or some part) is an instance of the filler
            along_parts = local_name(e.iri) in _PART_PROPERTIES
            return any((prop == e.iri or (along_parts and prop == _PART)) and self._part_is(obj, e.args[0])
                       for prop, obj in facts)
        return False

    def _part_is(self, iri: str, filler: ClassExpr) -> bool:
        c = self._by_iri.get(iri)
        if c is None:
            return False
        base: set[str] = set()
        for t in c.types:
            base |= self.k.ancestors(t)
        return self._satisfies(filler, base, c.facts)

    # -- the fixpoint -----------------------------------------------------
    def _collect(self, kind: str, expr: ClassExpr) -> None:
        stack = [(kind, expr)]
        while stack:
            kind, e = stack.pop()
            if e.op != "class":
                stack.extend((kind, a) for a in e.args)
                continue
            bucket = self._relevant_caps if kind == "capability" else self._relevant_comps
            if e.iri in bucket:
                continue
            bucket.add(e.iri)
            if kind == "capability":
                for d in self.k.dependencies_of(e.iri):
                    stack.append((dependency_kind(d, self.k), d.target))
            else:
                for o in self._offers_of(e.iri):
                    for d in self._offer_deps(o):
                        stack.append((dependency_kind(d, self.k), d.target))

    def _offers_of(self, cls: str) -> list[Offer]:
        return [o for o in self.offers if cls in self.classes_of(o.iri, o.types)]

    def _offer_deps(self, o: Offer):
        seen = {}
        for t in o.types:
            for d in self.k.dependencies_of(t):
                seen.setdefault((d.kind, repr(d.target)), d)
        return [seen[k] for k in sorted(seen)]

    def solve(self, needs) -> None:
        for kind, expr in needs:
            self._collect("capability" if kind == "capability" else "component", expr)
        for c in self._relevant_caps:
            self._cap.setdefault(c, c in self.asserted)
        for c in self._relevant_comps:
            self._comp.setdefault(c, c in self.provider)
        offers = {o.iri: o for c in self._relevant_comps for o in self._offers_of(c)}
        for o in offers:
            self._offer_ok.setdefault(o, False)
        changed = True
        while changed:
            changed = False
            for c in sorted(self._relevant_caps):
                if not self._cap[c] and self.k.is_a(c, CAPABILITY) and c != CAPABILITY and \
                        all(self._sat(dependency_kind(d, self.k), d.target) for d in self.k.dependencies_of(c)):
                    self._cap[c] = changed = True
            for iri in sorted(offers):
                if not self._offer_ok[iri] and all(self._sat(dependency_kind(d, self.k), d.target)
                                                   for d in self._offer_deps(offers[iri])):
                    self._offer_ok[iri] = changed = True
            for c in sorted(self._relevant_comps):
                if not self._comp[c] and any(self._offer_ok.get(o.iri) for o in self._offers_of(c)):
                    self._comp[c] = changed = True

    def _sat(self, kind: str, e: ClassExpr) -> bool:
        if e.op == "class":
            table = self._cap if kind == "capability" else self._comp
            return table.get(e.iri, False)
        if e.op == "or":
            return any(self._sat(kind, a) for a in e.args)
        if e.op == "and":
            return all(self._sat(kind, a) for a in e.args)
        return False

    # -- verdicts ---------------------------------------------------------
    def verdict(self, kind: str, e: ClassExpr, path: tuple = (), subject=None, origin=None,
                side: str | None = None, about: tuple = ()) -> Verdict:
        """How `e` is met. `side` ("left", "right") is the body side the step names
        (`GraspObjectWithRightGripper`): a component of that side is preferred.
        `about` is what a door need is about (Need.about)."""
        if kind == "recognition":
            return self._recognition(e, subject)
        if kind == "door":
            return self._door(e, subject, about, side)
        kind = "capability" if kind == "capability" else ("map" if kind == "map" else "component")
        if e.op in ("or", "and"):
            subs = tuple(self.verdict(kind, a, path, side=side) for a in e.args)
            ok = any(s.ok for s in subs) if e.op == "or" else all(s.ok for s in subs)
            how = ("one of these is enough" if e.op == "or" else "all of these are needed")
            if e.op == "or" and ok and not all(s.ok for s in subs):
                how += ": " + ", ".join(s.label() for s in subs if s.ok) + " is met, so the others are not needed"
                subs = tuple(_waived(s) for s in subs)
            return Verdict(kind, e, (AVAILABLE if ok else MISSING), how, deps=subs, subject=subject, origin=origin)
        if e.op != "class":
            return Verdict(kind, e, MISSING, "a class expression matching does not support", subject=subject)
        cls = e.iri
        if (kind, cls) in path:
            return Verdict(kind, e, MISSING, "depends on itself (circular dependency)", subject=subject)
        path = path + ((kind, cls),)
        if kind == "capability":
            return self._capability(e, path, subject, origin, side)
        return self._component_verdict(kind, e, path, subject, origin, side)

    def _capability(self, e: ClassExpr, path, subject, origin, side=None) -> Verdict:
        cls = e.iri
        deps = tuple(self.verdict(dependency_kind(d, self.k), d.target, path, origin=d.origin, side=side)
                     for d in self.k.dependencies_of(cls))
        if cls in self.asserted:
            who, cap = self.asserted[cls]
            via = "" if cap == cls else f" {local_name(cap)}, a specialisation"
            how = f"asserted: {local_name(who)} hasCapability{via or ' it'}"
            unmet = [text for d, text in zip(deps, labels(deps)) if not d.ok]
            if unmet:  # mod_srdl: an asserted capability stands, whatever its dependencies
                how += f", so it does not need {', '.join(unmet)}, which the robot lacks"
                deps = tuple(_waived(d) for d in deps)
            return Verdict("capability", e, AVAILABLE, how, provider=cap, deps=deps, subject=subject, origin=origin)
        if self._cap.get(cls):
            how = "every dependency is available" if deps else "it depends on nothing"
            return Verdict("capability", e, AVAILABLE, how, deps=deps,
                           subject=subject, origin=origin)
        if not self.k.is_a(cls, CAPABILITY):
            how = "no loaded ontology defines it as a Capability" if not self.k.known(cls) else \
                "not a subclass of Capability, and the robot does not assert it"
        else:
            missing = [text for d, text in zip(deps, labels(deps)) if not d.ok]
            how = "needs " + ", ".join(missing) if missing else "not available"
        return Verdict("capability", e, MISSING, how, deps=deps, specialisations=self.k.specialisations(cls),
                       subject=subject, origin=origin)

    def _component_verdict(self, kind, e: ClassExpr, path, subject, origin, side=None) -> Verdict:
        cls = e.iri
        if cls in self.provider:
            sided = self.of_side(cls, side) if side else []
            comp = self._by_iri[sided[0] if sided else self.provider[cls]]
            named = ", ".join(local_name(t) for t in comp.types) or "?"
            return Verdict(kind, e, AVAILABLE, f"{local_name(comp.iri)} is {a_or_an(named)}", provider=comp.iri,
                           subject=subject, origin=origin)
        alternatives, deps, chosen = [], (), None
        for o in self._offers_of(cls):
            odeps = tuple(self.verdict(dependency_kind(d, self.k), d.target, path, origin=d.origin)
                          for d in self._offer_deps(o))
            ok = self._offer_ok.get(o.iri, False) and all(d.ok for d in odeps)
            if ok and chosen is None:
                chosen, deps = o, odeps
                alternatives.append(Alternative(o.iri, o.types, True))
            else:
                alternatives.append(Alternative(o.iri, o.types, False,
                                                tuple(d.label() for d in odeps if not d.ok)))
        if chosen is not None:
            named = ", ".join(local_name(t) for t in chosen.types)
            return Verdict(kind, e, ACQUIRED, f"settles for {local_name(chosen.iri)} ({named}), offered by "
                           f"{_where(chosen)}, whose dependencies the robot meets", provider=chosen.iri, deps=deps,
                           alternatives=tuple(alternatives), subject=subject, origin=origin)
        if alternatives:
            how = "the robot has none; every offered one lacks a dependency"
        elif not self.k.known(cls):
            how = "the robot has none, and no loaded ontology defines this class"
        else:
            how = "the robot has none, and nothing loaded offers one"
        return Verdict(kind, e, MISSING, how, alternatives=tuple(alternatives),
                       specialisations=self.k.specialisations(cls), subject=subject, origin=origin)

    # -- doors ------------------------------------------------------------
    def door_ways(self, cls: str) -> tuple[str, ...]:
        """The specialisations of a door capability: the ways of opening a door."""
        return tuple(s for s in self.k.specialisations(cls) if self.k.is_a(s, CAPABILITY))

    def _door(self, e: ClassExpr, subject, about, side) -> Verdict:
        cls = e.iri
        if cls in self.asserted:  # mod_srdl: an asserted capability stands
            return replace(self._capability(e, (("capability", cls),), subject, None, side), kind="door")
        ways = tuple(self._door_way(s, subject, about, side) for s in self.door_ways(cls))
        met = [w for w in ways if w.ok]
        if met:
            how = f"{met[0].label()}: {met[0].how}"
            if len(met) < len(ways):
                how += "; the other ways are not needed"
            return Verdict("door", e, AVAILABLE, how, provider=met[0].target.iri,
                           deps=tuple(w if w.ok else _waived(w) for w in ways), subject=subject)
        how = "; ".join(f"{w.label()} {w.how}" for w in ways) or \
            "no loaded ontology names a way of opening a door (a specialisation of it)"
        return Verdict("door", e, MISSING, how, deps=ways, specialisations=tuple(w.target.iri for w in ways),
                       subject=subject)

    def _door_way(self, cls: str, subject, about, side) -> Verdict:
        e = ClassExpr.named(cls)
        path = (("capability", cls),)
        if cls in self.asserted:
            return self._capability(e, path, None, None, side)
        deps, seen = [], set()
        # Its own dependencies first, so a dependency also inherited is shown once, as its own.
        for d in sorted(self.k.dependencies_of(cls), key=lambda d: d.origin != cls):
            kind = dependency_kind(d, self.k)
            if (kind, d.target) in seen:
                continue
            seen.add((kind, d.target))
            if kind == "component" and d.target.op == "class" and self.k.is_a(d.target.iri, ARTICULATION_MODEL):
                deps.append(self._articulation(d.target, subject, about, d.origin))
            else:
                deps.append(self.verdict(kind, d.target, path, origin=d.origin, side=side))
        missing = [text for d, text in zip(deps, labels(deps)) if not d.ok]
        how = "needs " + ", ".join(missing) if missing else "every dependency is available"
        return Verdict("capability", e, MISSING if missing else AVAILABLE, how, deps=tuple(deps))

    def _articulates(self, iri: str, types) -> bool:
        classes = self.classes_of(iri, types)
        return ARTICULATION_MODEL in classes or GROUND_TRUTH_MODEL in classes

    def _articulation(self, target: ClassExpr, subject, about, origin=None) -> Verdict:
        """An articulation model (`target`) for the door `subject` (Need.about:
        its classes and those of what it is part of, or a superclass of one of
        them). A component verdict with a `subject`: `articulation_of` finds it."""
        wanted = tuple(dict.fromkeys(c for _, classes in about for c in classes))
        covers: set[str] = set()
        for c in wanted:
            covers |= self.k.ancestors(c)
        covers.discard(OWL_THING)
        supers = tuple(sorted(covers, key=lambda c: (-len(self.k.ancestors(c)), c)))
        by_iri = {o.iri: o for o in self.k.offers}

        def jointed(iri: str, types, models_for) -> set[str]:
            offer = by_iri.get(iri)
            hit = set(offer.jointed if offer else ()) & covers
            return hit | (set(models_for) & covers if self._articulates(iri, types) else set())

        for c in sorted(self.robot.components, key=lambda c: c.iri):
            hit = jointed(c.iri, c.types, c.models_for)
            if hit:
                return Verdict("component", target, AVAILABLE, f"{local_name(c.iri)} provides a model for "
                               f"{', '.join(local_name(h) for h in sorted(hit))} that knows the joints", provider=c.iri, subject=subject,
                               origin=origin)
        parts = {c.iri for c in self.robot.components} | {self.robot.iri}
        alternatives, chosen = [], None
        for o in self.k.offers:
            if o.iri in parts or not set(o.models_for) & covers:
                continue
            if not jointed(o.iri, o.types, o.models_for):
                alternatives.append(Alternative(o.iri, o.types, False, ("a joint (HingedJoint or PrismaticJoint)",)))
                continue
            odeps = tuple(self.verdict(dependency_kind(d, self.k), d.target, ()) for d in self._offer_deps(o))
            ok = all(d.ok for d in odeps) and chosen is None
            alternatives.append(Alternative(o.iri, o.types, ok, tuple(d.label() for d in odeps if not d.ok)))
            if ok:
                chosen = o
        if chosen is not None:
            return Verdict("component", target, ACQUIRED, f"settles for {local_name(chosen.iri)}, offered by "
                           f"{_where(chosen)}, which states the joints of {door_subjects(about)}", provider=chosen.iri,
                           alternatives=tuple(alternatives), subject=subject, origin=origin, specialisations=supers)
        return Verdict("component", target, MISSING, "no ObjectArticulationModel on the robot or offered, and no "
                       f"object model stating a joint, is for {door_subjects(about)}",
                       alternatives=tuple(alternatives), subject=subject, origin=origin, specialisations=supers)

    def _recognition(self, e: ClassExpr, subject) -> Verdict:
        """A recognition model for an object of class C: one that providesModelFor
        C or a superclass of it (a model of Bottle recognises a DrinkingBottle)."""
        wanted = e.named_classes()
        covers = set()
        for c in wanted:
            covers |= self.k.ancestors(c)
        covers.discard(OWL_THING)
        # The robot's own part (serve_drink acts on robotRightGripper): it knows its body, on the
        # side the designator names (a right gripper is never the left one; a part of no stated side
        # will do).
        side = side_of(local_name(subject or "")) or side_of(*(local_name(c) for c in wanted))
        for c in wanted:
            if c not in self.provider:
                continue
            parts = sorted(p for s in ("left", "right", None) for p in self.of_side(c, s))
            fitting = self.of_side(c, side) if side else parts
            fitting = fitting or self.of_side(c, None)
            if fitting:
                on = self._by_iri[fitting[0]].side
                return Verdict("recognition", e, AVAILABLE, f"{local_name(subject or c)} is the robot's own "
                               f"{local_name(fitting[0])}, {a_or_an(local_name(c))}" + (f" on the {on}" if on else ""),
                               provider=fitting[0], subject=subject)
            others = ", ".join(f"{local_name(p)} ({self._by_iri[p].side})" for p in parts)
            return Verdict("recognition", e, MISSING, f"{local_name(subject or c)} is a {side} {local_name(c)}; "
                           f"the robot's are on the other side: {others}", subject=subject)
        for comp, m in self.models:
            if m in covers:
                return Verdict("recognition", e, AVAILABLE, f"{local_name(comp)} provides a model for {local_name(m)}",
                               provider=comp, subject=subject)
        alternatives, chosen = [], None
        for o in self.offers:
            if not set(o.models_for) & covers or not self.k.is_acquirable(o.types):
                continue
            odeps = tuple(self.verdict(dependency_kind(d, self.k), d.target, ()) for d in self._offer_deps(o))
            ok = all(d.ok for d in odeps)
            alternatives.append(Alternative(o.iri, o.types, ok and chosen is None,
                                            tuple(d.label() for d in odeps if not d.ok)))
            if ok and chosen is None:
                chosen = o
        if chosen is not None:
            return Verdict("recognition", e, ACQUIRED, f"settles for {local_name(chosen.iri)}, offered by "
                           f"{_where(chosen)}", provider=chosen.iri, alternatives=tuple(alternatives), subject=subject)
        what = " or ".join(local_name(c) for c in wanted)
        # What would satisfy it: a model of the class or of any superclass, nearest first.
        supers = sorted(covers, key=lambda c: (len(self.k.ancestors(c)) * -1, c))
        return Verdict("recognition", e, MISSING, f"no ObjectRecognitionModel on the robot or offered provides a "
                       f"model for {what}", alternatives=tuple(alternatives), subject=subject,
                       specialisations=tuple(supers[:6]))


def door_subjects(about) -> str:
    """`Door (door1) or IkeaExpedit2x4 (cabinet1, which door1 is part of)`: what
    an articulation model of a door need may be for."""
    if not about:
        return "the door"
    door = local_name(about[0][0])
    out = []
    for i, (thing, classes) in enumerate(about):
        if not classes:
            continue
        named = " or ".join(local_name(c) for c in classes)
        out.append(f"{named} ({door})" if i == 0 else f"{named} ({local_name(thing)}, which {door} is part of)")
    return " or ".join(out) or door


def match(tree: RequirementTree, robot: SelfModel, knowledge: Knowledge | None = None) -> Match:
    """Every need of `tree` judged against `robot`."""
    knowledge = knowledge if knowledge is not None else (robot.knowledge or Knowledge())
    m = Matcher(robot, knowledge)
    needs = [(n.kind, n.target) for _, n in tree.needs()]
    # Recognition models are components too (for offers' dependencies).
    needs.append(("component", ClassExpr.named(RECOGNITION_MODEL)))
    for door in sorted({n.target.iri for _, n in tree.needs() if n.kind == "door"}):
        needs += [("capability", ClassExpr.named(w)) for w in m.door_ways(door)]
    m.solve(needs)
    memo: dict[tuple, Verdict] = {}
    # The body side a step names (GraspObjectWithRightGripper, and the steps inside it), else the
    # one side the whole recipe names (its robotRightGripper): the hand it works with throughout.
    hand = side_of(*(e.name for e in tree.entries), *(local_name(n.subject) for _, n in tree.needs() if n.subject))
    results = []
    for entry, need in tree.needs():
        side = side_of(entry.name, *entry.path) or hand
        key = (need.kind, need.target, need.subject, side, need.about)
        if key not in memo:
            memo[key] = m.verdict(need.kind, need.target, subject=need.subject, side=side, about=need.about)
        v = memo[key]
        if v.origin != need.origin:
            v = Verdict(v.kind, v.target, v.status, v.how, v.provider, v.deps, v.alternatives,
                        v.specialisations, v.subject, need.origin)
        results.append(NeedResult(entry, need, v))
    return Match(robot.iri, tree.recipe, tuple(results))


def available_capabilities(robot: SelfModel, knowledge: Knowledge) -> tuple[tuple[str, str], ...]:
    """(capability, how) for every capability class the knowledge defines that the robot has."""
    m = Matcher(robot, knowledge)
    caps = [c for c in sorted(knowledge.parents) if knowledge.is_a(c, CAPABILITY) and c != CAPABILITY]
    m.solve([("capability", ClassExpr.named(c)) for c in caps])
    out = []
    for c in caps:
        v = m.verdict("capability", ClassExpr.named(c))
        out.append((c, v.how if v.ok else ""))
    return tuple((c, how) for c, how in out if how)

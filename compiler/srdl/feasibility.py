"""Match -> diagnostics: `report` explains every gap of a Match.

Computing the Match (which knowledge, which world, what the knowledge base
offers) is the package's (src/recompile/matching.py); this module only reads
it.

Each missing requirement of a step becomes one error at the step, with the
chain that leads to it: the action class the step inherits the requirement
from, the capabilities in between, the missing capability or component,
what would satisfy it (its specialisations) and whether anything loaded
offers it. Codes (stable; tests and users grep for them):

- E0610  a step needs a capability the robot lacks
- E0611  a step needs a component the robot lacks
- E0612  a step acts on an object the robot has no recognition model for
- E0613  the recipe refers to an environment map the robot lacks
- W0614  a requirement names a class no loaded ontology defines
- E0615  a step opens or closes a door whose joint the robot does not know:
         no way of opening it (a specialisation of OpeningADoorCapability:
         compliant, or model-based with an articulation model of its class or
         its cabinet's) is available
- N0620  a requirement is met by an offered individual (a map, an object
         model) that the robot would have to be given
- E0630, E0631, N0632  a device or body part the robot lacks, a thing of the
         world used as a device, swapped device and object (body.py)

Robot model diagnostics (selfmodel.py): E0601 no robot, E0602 component
cycle, W0603 unknown component classes, E0604 several robots; W0605 the
bundled vocabulary could not be read.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

from ..diagnostics import Reporter, a_or_an
from ..ir import local_name
from .match import ACQUIRED, Gap, Match, Verdict, describe, door_subjects
from .model import Knowledge, SelfModel
from .requirements import RequirementTree

_CODES = {"capability": "E0610", "component": "E0611", "recognition": "E0612", "map": "E0613"}
_WORDS = {"capability": "capability", "component": "component", "recognition": "an object recognition model for",
          "map": "an environment map"}


class Evaluation(NamedTuple):
    """A recipe's requirement tree and, with a robot, its match and the
    knowledge it was matched with (the package's matching computes it:
    src/recompile/matching.py)."""

    tree: RequirementTree
    match: Match | None
    knowledge: Knowledge


@dataclass(frozen=True)
class Requirements:
    """What `--emit requirements` prints: the requirement tree, the match
    (None without a robot), the knowledge of both and the devices and body
    parts the robot lacks (body.py's errors, as names)."""

    tree: RequirementTree
    match: Match | None
    knowledge: Knowledge
    missing_body: tuple[str, ...] = ()


def wanted(gap: Gap) -> tuple[str, tuple[str, ...]] | None:
    """What would fill a gap if someone offered it, for looking elsewhere (the
    knowledge base): ("recognition", object classes) for a recognition model,
    ("component", classes) for a component type (a map, a software
    component), ("articulation", classes) for the articulation model of a
    door (its classes, its cabinet's and their superclasses: supply.py looks
    for exactly these); None for a capability, which nobody hands over."""
    leaf = gap.leaf
    if leaf.kind == "door":
        model = articulation_of(leaf)
        return ("articulation", model.specialisations) if model is not None and model.specialisations else None
    kind = "recognition" if gap.need.kind == "recognition" or leaf.kind == "recognition" else leaf.kind
    if kind not in ("recognition", "component", "map"):
        return None
    classes = tuple(sorted(set(leaf.target.named_classes()) | set(leaf.specialisations)))
    return ("recognition" if kind == "recognition" else "component", classes) if classes else None


def articulation_of(door: Verdict) -> Verdict | None:
    """The (first) articulation model verdict under a door verdict's ways."""
    return next((d for way in door.deps for d in way.deps if is_articulation(d)), None)


def is_articulation(v: Verdict) -> bool:
    """An articulation model of a door (match.py's: a component verdict about the door)."""
    return v.kind == "component" and v.subject is not None


def report(m: Match, tree: RequirementTree, robot: SelfModel, knowledge: Knowledge, reporter: Reporter,
           elsewhere: dict | None = None) -> None:
    _unknown(tree, knowledge, reporter)
    for gap in m.gaps():
        _gap(gap, robot, knowledge, reporter, (elsewhere or {}).get(wanted(gap), ()))
    offer_spans = {o.iri: o.span for o in knowledge.offers if o.span is not None}
    for v in m.acquired():
        users = sorted({r.entry.name for r in m.results if _uses(r.verdict, v.provider)})
        reporter.note("N0620", f"{_WORDS[v.kind]} {v.label()}: {v.how}".replace("  ", " "),
                      offer_spans.get(v.provider or ""),
                      notes=(f"provider: {v.provider}", "needed by " + ", ".join(users)))


def _uses(v: Verdict, provider) -> bool:
    if v.status == ACQUIRED and v.provider == provider:
        return True
    return any(_uses(d, provider) for d in v.deps)


def _unknown(tree: RequirementTree, knowledge: Knowledge, reporter: Reporter) -> None:
    seen = set()
    for entry, need in tree.needs():
        if need.kind == "recognition":
            continue
        for c in need.target.named_classes():
            if c not in seen and not knowledge.known(c):
                seen.add(c)
                reporter.warning("W0614", f"requirement on {local_name(c)}, a class no loaded ontology defines",
                                 need.span or entry.span, notes=(f"class: {c}", "add the folder of the ontology "
                                                                 "that defines it with -I DIR"))


def _supplies_note(supplies) -> str:
    return ("the knowledge base has entries that would supply it: " + ", ".join(map(str, supplies))
            + " (--download fetches them and matches again)")


def _door_gap(gap: Gap, robot: SelfModel, reporter: Reporter, supplies=()) -> None:
    """E0615: one error for a door whose joint the robot does not know, a note per way of opening it."""
    entry, need, leaf = gap.entry, gap.need, gap.leaf
    verb = "closes" if need.origin and local_name(need.origin).startswith("Closing") else "opens"
    door = local_name(need.subject or "")
    message = (f"step {entry.name} {verb} {door}, whose joint robot {robot.name} does not know: "
               f"it needs {describe(leaf.target)}")
    notes = []
    if need.origin:
        notes.append(f"{entry.name} inherits the requirement from action class {local_name(need.origin)}")
    for way in leaf.deps:
        notes.append(_way(way, need.about))
    if not leaf.deps:
        notes.append(f"{describe(leaf.target)}: {leaf.how}")
    model = articulation_of(leaf)
    for a in (model.alternatives if model is not None else ())[:4]:
        reason = f"it needs {', '.join(a.missing)}" if a.missing else "unusable"
        notes.append(f"offered: {local_name(a.iri)} ({', '.join(local_name(t) for t in a.classes)}), "
                     f"rejected: {reason}")
    if supplies:
        notes.append(_supplies_note(supplies))
    if entry.path:
        notes.append("in recipe " + " > ".join(entry.path))
    reporter.error("E0615", message, entry.span, notes=tuple(notes))


def _names(iris) -> list[str]:
    """The local names of `iris`, in order, each once (knowrob's and srdl's
    SemanticEnvironmentMap are one name to a reader)."""
    return list(dict.fromkeys(local_name(i) for i in iris))


def _way(way: Verdict, about) -> str:
    """`CompliantDoorOpeningCapability needs a CompliantArmController and a
    ForceTorqueSensor; the robot has neither`: what one way of opening lacks."""
    own = [d for d in way.deps if d.origin == way.target.iri and (d.kind == "component" or not d.ok)]
    wants, lacks = [], []
    for d in own:
        if is_articulation(d):
            wants.append(f"an articulation model ({d.label()}) for {door_subjects(about)}")
        else:
            wants.append(a_or_an(d.label()) if d.kind == "component" else d.label())
            if not d.ok:
                lacks.append(d.label())
    text = f"{way.label()} needs " + (" and ".join(wants) if wants else "nothing of its own")
    has = [d.label() for d in own if d.ok and d.kind == "component" and not is_articulation(d)]
    if lacks and not has and len(lacks) == 2:
        text += "; the robot has neither"
    elif lacks and not has and len(lacks) > 2:
        text += "; the robot has none of them"
    elif lacks:
        text += f"; the robot has {' and '.join(map(a_or_an, has))} but lacks {', '.join(lacks)}" if has else \
            f"; the robot lacks {', '.join(lacks)}"
    inherited = [d.label() for d in way.deps if d not in own and not d.ok]
    if inherited:
        text += f"; it also needs {', '.join(inherited)}, which the robot lacks"
    return text


def _gap(gap: Gap, robot: SelfModel, knowledge: Knowledge, reporter: Reporter, supplies=()) -> None:
    entry, need, leaf = gap.entry, gap.need, gap.leaf
    if leaf.kind == "door":
        _door_gap(gap, robot, reporter, supplies)
        return
    kind = leaf.kind if leaf.kind in _CODES else "component"
    if need.kind in ("recognition", "map"):
        kind = need.kind
    what = f"{_WORDS[kind]} {describe(leaf.target)}" if kind != "map" else \
        f"an environment map ({describe(leaf.target)}) of {local_name(need.subject or '')}"
    if kind == "recognition":
        what = f"an object recognition model for {describe(leaf.target)} ({local_name(need.subject or '')})"
    who = "recipe" if entry.is_recipe else "step"
    message = f"{who} {entry.name} needs {what}, which robot {robot.name} lacks"
    notes = []
    if need.origin:
        notes.append(f"{entry.name} inherits the requirement from action class {local_name(need.origin)}")
    if len(gap.chain) > 1:
        notes.append("because: " + " -> ".join(_step(v) for v in gap.chain))
    notes.append(f"{describe(leaf.target)}: {leaf.how}")
    if leaf.specialisations and leaf.kind == "recognition":
        shown = ", ".join(_names(leaf.specialisations))
        notes.append(f"would be satisfied by an ObjectRecognitionModel that providesModelFor one of: {shown}")
    elif leaf.specialisations:
        names = _names(leaf.specialisations)
        shown = ", ".join(names[:8])
        more = f" and {len(names) - 8} more" if len(names) > 8 else ""
        notes.append(f"would be satisfied by any specialisation: {shown}{more}")
    rejected = [a for a in leaf.alternatives if not a.chosen]
    if rejected:
        for a in rejected[:4]:
            reason = "needs " + ", ".join(a.missing) if a.missing else "unusable"
            notes.append(f"offered: {local_name(a.iri)} ({', '.join(local_name(t) for t in a.classes)}), "
                         f"rejected: {reason}")
    elif leaf.status != ACQUIRED and "offers" not in leaf.how:
        notes.append("nothing loaded offers one")
    if supplies:
        notes.append(_supplies_note(supplies))
    if entry.path:
        notes.append("in recipe " + " > ".join(entry.path))
    related = ()
    if need.origin and need.span is not None and need.span != entry.span:
        related = ((need.span, f"requirement stated on {local_name(need.origin or '')}"),)
    reporter.error(_CODES[kind], message, entry.span, notes=tuple(notes), related=related)


def _step(v: Verdict) -> str:
    return f"{v.kind} {describe(v.target)}" + ("" if v.ok else " (missing)")


__all__ = ["Evaluation", "Requirements", "report", "wanted", "articulation_of", "is_articulation"]

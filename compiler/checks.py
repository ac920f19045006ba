"""Checks on an extracted recipe: is its ordering a strict partial order over
its own steps, and does every step give the parameters its class requires?

Runs on the IR (and, for "did you mean" and required parameters, the loaded
ontology), over the recipe and every sub-recipe. Codes:

- E0211 an ordering names something that is not a step of the recipe
- E0212 an ordering states its before step but not its after step, or
  the other way round (one stating neither is dropped by extraction, W0216)
- E0213 a step is ordered before itself
- E0214 the orderings form a cycle (one shortest cycle per tangle, in order)
- N0215 a constraint is implied by others (shown with -v)
- E0220 a step lacks a parameter its action class requires
- W0221 a step's class is not defined in the loaded ontologies (an import
  was not found), so its required parameters cannot be checked

`search_path` (the -I folders) only shapes the hints.
"""
from __future__ import annotations

import difflib
import math

from . import order
from .diagnostics import Reporter, Span
from .ir import Ordering, Recipe, Step, local_name


def check_recipe(recipe: Recipe, ontology, reporter: Reporter, view=None, search_path=()) -> None:
    """`view`: the OwlView extraction read `ontology` with (made if None);
    `search_path`: the -I folders (a hint says to add one only when none is given)."""
    _check(recipe, ontology, reporter, view, bool(search_path))


def _check(recipe: Recipe, ontology, reporter: Reporter, view=None, searched: bool = False) -> None:
    from .extract.graph import defined_here, view_of  # rdflib: checks.py loads without it

    view = view_of(ontology, view) if ontology is not None else None
    fallback = Span(ontology.path, 1, 1) if ontology is not None else None
    # Required parameters are checked for the recipes the input defines;
    # recipes pulled in from imported libraries are taken as they are.
    own = {str(node) for node in defined_here(ontology)} if ontology is not None else set()
    unknown_reported: set[str] = set()
    seen: set[str] = set()
    for r in recipe.walk():
        if r.iri in seen:  # a sub-recipe used twice is checked once
            continue
        seen.add(r.iri)
        check_ordering(r, reporter, view, fallback)
        check_numbers(r, reporter, fallback)
        if view is not None and r.iri in own:
            check_parameters(r, view, reporter, unknown_reported, fallback, searched)


def check_numbers(recipe: Recipe, reporter: Reporter, fallback: Span | None = None) -> None:
    """E0232 for a literal parameter that is NaN or infinite ("NaN"^^xsd:double):
    no primitive can move to it, so it is an error here, at its place, not a
    position 289 m below the floor in the simulation."""
    for step in recipe.steps:
        for d in step.parameters:
            if d.kind != "literal":
                continue
            try:
                number = float(d.value)
            except ValueError:
                continue
            if not math.isfinite(number):
                reporter.error("E0232", f"step {step.name}: {local_name(d.role)} is not a finite number: {d.value}",
                               d.span or step.span or fallback)





# --- ordering ---------------------------------------------------------------


def check_ordering(recipe: Recipe, reporter: Reporter, view=None, fallback: Span | None = None) -> None:
    steps = [s.iri for s in recipe.steps]
    index = {iri: i for i, iri in enumerate(steps)}
    names = {s.iri: s.name for s in recipe.steps}

    def nm(iri: str) -> str:
        return names.get(iri) or local_name(iri)

    edges: list[tuple[int, int]] = []
    stated: list[Ordering] = []  # the constraint of each edge
    for o in recipe.orderings:
        a, b = index.get(o.before), index.get(o.after)
        if a is None or b is None or a == b:
            _check_constraint(o, recipe, index, reporter, view, fallback, nm)
            continue
        edges.append((a, b))
        stated.append(o)
    cyc = order.cycles(len(steps), edges)
    if not cyc and not reporter.verbose:
        return
    by_edge: dict[tuple[int, int], list[Ordering]] = {}
    for e, o in zip(edges, stated):
        by_edge.setdefault(e, []).append(o)
    for c in cyc:
        if len(c) == 1:
            continue  # a step before itself, reported above
        path = " -> ".join(nm(steps[i]) for i in c + [c[0]])
        links = [by_edge[(c[k], c[(k + 1) % len(c)])][0] for k in range(len(c))]
        reporter.error(
            "E0214", f"the ordering of {recipe.name} has a cycle: {path}", links[0].span or recipe.span or fallback,
            related=tuple((o.span or fallback, f"{nm(o.before)} before {nm(o.after)} "
                                               f"({local_name(o.constraint)})") for o in links[1:]),
            notes=("drop or reverse one of these constraints",))
    if cyc or not reporter.verbose:
        return
    # The KnowRob recipes state the full transitive closure; say which pairs
    # are implied, for users who want the short form.
    notes = []
    for a, b in order.redundant(len(steps), edges):
        o = by_edge[(a, b)][0]
        notes.append((o, f"{local_name(o.constraint)} ({nm(o.before)} before {nm(o.after)}) "
                         f"is implied by the other constraints of {recipe.name}"))
    for same in by_edge.values():
        notes.extend((o, f"{local_name(o.constraint)} ({nm(o.before)} before {nm(o.after)}) "
                         f"states the same pair as {local_name(same[0].constraint)}") for o in same[1:])
    for o, message in sorted(notes, key=lambda n: (n[0].before, n[0].after, n[0].constraint)):
        reporter.note("N0215", message, o.span or fallback)


def _check_constraint(o: Ordering, recipe: Recipe, index: dict[str, int], reporter: Reporter, view,
                      fallback: Span | None, nm) -> None:
    """E0211-E0213 for a constraint that does not order two distinct steps."""
    where = o.span or recipe.span or fallback
    cname = local_name(o.constraint)
    if not o.before or not o.after:
        missing = "occursBeforeInOrdering" if not o.before else "occursAfterInOrdering"
        if not o.before and not o.after:  # only through the API: extraction drops these (W0216)
            missing = "occursBeforeInOrdering and occursAfterInOrdering"
        reporter.error("E0212", f"ordering constraint {cname} of {recipe.name} has no {missing}", where,
                       notes=("a PartialOrdering-Strict needs one occursBeforeInOrdering and one "
                              "occursAfterInOrdering step",))
        return
    bad = False
    for end in (o.before, o.after):
        if end not in index:
            bad = True
            reporter.error("E0211", f"ordering constraint {cname} names {local_name(end)}, "
                                    f"which is not a step of {recipe.name}", where,
                           notes=_did_you_mean(end, recipe, view))
    if bad:
        return
    reporter.error("E0213", f"step {nm(o.before)} is ordered before itself by {cname}", where,
                   notes=("a strict partial order is irreflexive",))


def _did_you_mean(name: str, recipe: Recipe, view) -> tuple[str, ...]:
    related = []
    for s in recipe.steps:
        if name in s.ancestors:
            related.append(f"did you mean {s.name}? it is a subclass of {local_name(name)}")
        elif view is not None:
            if s.iri in view.superclasses_of(name):
                related.append(f"did you mean {s.name}? {local_name(name)} is a subclass of it")
    if related:
        return tuple(related)
    close = difflib.get_close_matches(local_name(name), [s.name for s in recipe.steps], n=1, cutoff=0.6)
    listing = "steps of " + recipe.name + ": " + ", ".join(s.name for s in recipe.steps)
    return (f"did you mean {close[0]}?", listing) if close else (listing,)


# --- parameters ---------------------------------------------------------------


def check_parameters(recipe: Recipe, view, reporter: Reporter, unknown_reported: set[str],
                     fallback: Span | None = None, searched: bool = False) -> None:
    """A `some`/`min`/`exactly` restriction on a parameter property, stated on
    an ancestor class, is a parameter that class requires; a step provides
    it when the step or a class between it and that ancestor restricts the
    same property (or a sub-property) too."""
    checked: set[str] = set()  # steps share their classes: each is looked at once
    for s in recipe.steps:
        if not (checked.issuperset(s.ancestors) and checked.issuperset(s.action_classes)):
            for cls in s.action_classes + s.ancestors:
                if cls in checked:
                    continue
                checked.add(cls)
                if cls in unknown_reported or view.defines(cls):
                    continue
                unknown_reported.add(cls)
                reporter.warning(
                    "W0221", f"class {view.prefixed(cls)} of step {s.name} is not defined in the loaded "
                             "ontologies, so the parameters it requires are not checked",
                    s.span or fallback,
                    notes=("its ontology was not found beside the file or in the -I folders" if searched
                           else "its ontology was not loaded: add its folder with -I DIR",))
        _missing(s, view, reporter, fallback)


def _missing(s: Step, view, reporter: Reporter, fallback: Span | None) -> None:
    for need in s.parameters:
        if need.origin is None or need.origin == s.iri:
            continue
        if need.restriction not in ("some", "min", "exactly") or need.kind not in ("class", "expression"):
            continue
        if need.restriction in ("min", "exactly") and not need.count:
            continue
        if need.role not in parameter_roles(view):
            continue  # fromState, eventOccursAt, ...: descriptive, not a parameter to give
        roles = view.subproperties_of(need.role)
        provided = any(d is not need and d.role in roles and d.origin is not None
                       and _nearer(s, d.origin, need.origin, view)
                       for d in s.parameters)
        if not provided:
            what = f"{need.restriction} {need.count} " if need.count else f"{need.restriction} "
            reporter.error(
                "E0220", f"step {s.name} does not give {local_name(need.role)}, which {local_name(need.origin)} "
                         f"requires ({local_name(need.role)} {what}{_short(need.value)})",
                s.span or fallback,
                related=((need.span, f"{local_name(need.origin)} requires it here"),) if need.span else (),
                notes=(f"add e.g. `{view.prefixed(need.role)} value INDIVIDUAL` to {s.name}",))


PARAMETER_ROOTS = tuple("http://knowrob.org/kb/knowrob.owl#" + p for p in (
    "objectActedOn", "toLocation", "fromLocation", "deviceUsed", "bodyPartsUsed", "taskToAchieve"))


def parameter_roles(view) -> set[str]:
    """The action parameter properties (and their sub-properties): only
    these make a restriction on an action class a parameter steps must give."""
    if not hasattr(view, "_parameter_roles"):
        roles: set[str] = set()
        for root in PARAMETER_ROOTS:
            roles |= view.subproperties_of(root)
        view._parameter_roles = roles
    return view._parameter_roles


def _nearer(s: Step, origin: str, required_by: str, view) -> bool:
    """Is `origin` the step itself or a class below `required_by`?"""
    if origin == s.iri:
        return True
    if origin == required_by:
        return False
    return required_by in view.superclasses_of(origin)


def _short(value: str) -> str:
    if " " in value:
        return f"({value})"
    return local_name(value) if "://" in value else value

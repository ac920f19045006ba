"""What a step inherits: parameters, robot requirements and primitive hints.

A restriction stated on `Reaching` holds for every subclass, so a step
carries the parameters (designators), requirements and hints of its own
class and of every ancestor, with `origin` naming the class each comes from,
nearest first (depth, then property, then value). What the ancestors give is
the same for every step of the same action classes: it is worked out once
per set of classes (`Above`), and each step adds only its own restrictions.
"""
from __future__ import annotations

from typing import Callable, NamedTuple

from rdflib import Literal, URIRef

from ..diagnostics import Span
from ..ir import Designator, Requirement
from .graph import OwlView, Restriction


class Above(NamedTuple):
    """What a set of action classes gives every step of them: the classes
    and their ancestors as IRIs, and the parameters, requirements and hints
    the ancestors contribute, nearest first."""

    action_classes: tuple[str, ...]
    ancestors: tuple[str, ...]
    parameters: tuple[Designator, ...]
    requirements: tuple[Requirement, ...]
    hints: tuple[tuple[str, str], ...]


class Inheritance:
    """Inherited parameters, requirements and hints over one OwlView
    (`span` places a node in the source)."""

    def __init__(self, view: OwlView, span: Callable[..., Span]):
        self.view = view
        self.span = span
        self._contrib: dict[URIRef, tuple] = {}
        self._above: dict[tuple[URIRef, ...], Above] = {}
        self._hint_props = sorted(view.hint_props, key=str)  # fixed once the view is built
        self._hinted = view.subjects_with(self._hint_props)

    def of(self, origin: str, subject: URIRef, own: list[Restriction], above: Above) -> tuple[tuple, tuple, tuple]:
        """Parameters, requirements and hints from a class's own restrictions
        (`origin`, `subject` as a node) and then its ancestors' (`above`),
        nearest first (depth, then property, then value)."""
        params, reqs, hints = self.contributions(origin, subject, own)
        if len(params) > 1:
            params.sort(key=_designator_key)  # all at depth 0: before every ancestor's
        if len(reqs) > 1:
            reqs.sort(key=_requirement_key)
        return (tuple(params) + above.parameters if params else above.parameters,
                tuple(reqs) + above.requirements if reqs else above.requirements,
                tuple(dict.fromkeys(hints + list(above.hints))) if hints else above.hints)

    def above(self, supers: list[URIRef]) -> Above:
        """What `supers` (sorted) give a step of theirs: the same for every
        step of the same classes, so worked out once for them."""
        key = tuple(supers)
        known = self._above.get(key)
        if known is None:
            ancestors = self.view.ancestors(supers)
            params: list[tuple] = []
            reqs: list[tuple] = []
            hints: list[tuple[str, str]] = []
            for c, depth in ancestors:
                ps, rs, hs = self._class_contributions(c)
                params.extend(((depth, *_designator_key(d)), d) for d in ps)
                reqs.extend(((depth, *_requirement_key(r)), r) for r in rs)
                hints.extend(hs)
            params.sort(key=_first)
            reqs.sort(key=_first)
            known = self._above[key] = Above(tuple(str(c) for c in supers), tuple(str(c) for c, _ in ancestors),
                                             tuple(d for _, d in params), tuple(r for _, r in reqs),
                                             tuple(dict.fromkeys(hints)))
        return known

    def _class_contributions(self, cls: URIRef):
        # What an ancestor contributes is the same for every step below it.
        if cls not in self._contrib:
            self._contrib[cls] = self.contributions(str(cls), cls, self.view.conjuncts(cls)[1])
        return self._contrib[cls]

    def contributions(self, where: str, subject: URIRef, rs: list[Restriction]):
        v = self.view
        params, reqs, hints = [], [], []
        # Only these restrictions are inherited: picked first, then sorted
        # (their order is that of hints and of parameters that tie).
        picked = [(r, role) for r in rs if (role := v.role_of(r.property)) in _INHERITED]
        if len(picked) > 1:
            picked.sort(key=lambda pair: v.restriction_key(pair[0]))
        for r, role in picked:
            if role == "parameter":
                params.append(self.designator(r, where, subject))
            elif role == "dependency" and r.requires:
                target = str(r.filler) if isinstance(r.filler, URIRef) else v.render(r.filler)
                reqs.append(Requirement(str(r.property), target, where, self.span(r.node, subject)))
            elif role == "hint" and r.kind == "value" and isinstance(r.filler, Literal):
                hints.append((str(r.property), str(r.filler)))
        if subject in self._hinted:  # hints given as annotations on the class itself
            facts = v.g.out[subject]
            for p in self._hint_props:
                if p in facts:
                    hints.extend((str(p), lit) for lit in sorted(str(o) for o in facts[p] if isinstance(o, Literal)))
        return params, reqs, hints

    def designator(self, r: Restriction, origin: str, subject: URIRef | None = None) -> Designator:
        v = self.view
        f = r.filler
        span = self.span(r.node, subject if subject is not None else URIRef(origin) if origin else None)
        facts: tuple = ()
        if isinstance(f, URIRef):
            if r.kind == "value" or v.is_individual(f):
                kind, value, (types, facts) = "individual", str(f), v.describe(f)
            else:
                kind, value, types = "class", str(f), (str(f),)
        elif isinstance(f, Literal):
            kind, value, types = "literal", str(f), (str(f.datatype),) if f.datatype is not None else ()
        else:
            named: list[URIRef] = []
            v.flatten(f, named, [])
            if r.kind == "value":  # an anonymous individual
                kind, value, (types, facts) = "individual", v.render(f), v.describe(f)
            else:
                kind, value, types = "expression", v.render(f), tuple(sorted(str(n) for n in set(named)))
        return Designator(role=str(r.property), kind=kind, value=value, restriction=r.kind, types=types, facts=facts,
                          span=span, origin=origin, count=r.count)


_INHERITED = frozenset({"parameter", "dependency", "hint"})


def _first(item: tuple):
    return item[0]


def _designator_key(d: Designator) -> tuple:
    return (d.role, d.kind, d.value, d.restriction, d.count or 0)


def _requirement_key(r: Requirement) -> tuple[str, str]:
    return (r.property, r.target)

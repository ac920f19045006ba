"""`find`: which stored entries answer a question, as one SPARQL SELECT.

The questions are those RoboEarth's robots asked (re_comm's searches and the
paper's queries): an identifier prefix, a label, a recipe for an action class
acting on an object class, an object model for a class, a map by its room's
address. Each criterion is a group of triple patterns over the index facts
written at upload (index.py) and the derived class hierarchy
(layout.CLASSES); the criteria given are joined (all must hold) into one
query, so one round trip answers any combination on either store.

No argument reaches the query text unescaped: strings become SPARQL string
literals (sparql.literal escapes every quote, backslash and control
character), IRIs are checked against the IRIREF production first, and local
names are compared as literals.
"""
from __future__ import annotations

import difflib
import json
import re
from dataclasses import asdict, dataclass, fields

from ..compiler.namespaces import KNOWROB, OWL, ROBOEARTH, SRDL2, SRDL2_CAP, SRDL2_COMP
from . import sparql
from .index import label_key
from .layout import CLASSES, KB, META

RDFS_SUB = "<http://www.w3.org/2000/01/rdf-schema#subClassOf>"
# The prefixes a class name may be written with (`knowrob:Bottle`).
PREFIXES = {"knowrob": KNOWROB, "roboearth": ROBOEARTH, "srdl2": SRDL2, "srdl2comp": SRDL2_COMP,
            "srdl2cap": SRDL2_CAP, "owl": OWL, "rdfs": "http://www.w3.org/2000/01/rdf-schema#"}
# SPARQL's IRIREF: no space, control characters or <>"{}|^`\ inside.
IRI = re.compile(r'[A-Za-z][A-Za-z0-9+.\-]*:[^\x00-\x20<>"{}|^`\\]*')
LOCAL_NAME = re.compile(r"[^\W\d][\w\-.]*")


class BadCriterion(ValueError):
    """An argument of `find` that names nothing (a usage error, exit 2)."""


@dataclass(frozen=True)
class Criteria:
    """What to find; every field given must hold (None: not asked)."""

    prefix: str | None = None  # identifier prefix, as re_comm's search
    label: str | None = None  # compared as index.label_key folds it
    action: str | None = None  # a class: local name, prefix:name or IRI
    object: str | None = None  # a class the recipe acts on
    model_for: str | None = None  # a class an object model provides a model for
    room: str | None = None
    floor: str | None = None
    street_number: str | None = None
    street: str | None = None  # compared as a label
    city: str | None = None  # compared as a label
    room_type: str | None = None  # a class the room is an instance of

    def given(self) -> bool:
        return any(getattr(self, f.name) is not None for f in fields(self))


@dataclass(frozen=True)
class Found:
    """One entry that answers: its current version."""

    id: str
    kind: str
    version: int
    description: str


literal = sparql.literal


def iri(text: str) -> str:
    """`<text>` for a well-formed absolute IRI; BadCriterion otherwise."""
    if not IRI.fullmatch(text):
        raise BadCriterion(f"not an IRI: {text!r}")
    return sparql.iri(text)


def class_term(name: str, var: str) -> tuple[str, str]:
    """(term, patterns): the SPARQL term standing for the class `name` and
    the patterns (inside GRAPH CLASSES) binding it. A full IRI (`<...>` or
    `scheme:...` with an unknown scheme) and a prefixed name are one class; a
    local name is every stored class of that local name (knowrob's and
    roboearth's `ServingFoodOrDrink` both)."""
    text = name.strip()
    if text.startswith("<") and text.endswith(">"):
        return iri(text[1:-1]), ""
    head, sep, tail = text.partition(":")
    if sep and head in PREFIXES:
        if not LOCAL_NAME.fullmatch(tail):
            raise BadCriterion(f"not a class name: {name!r}")
        return iri(PREFIXES[head] + tail), ""
    if sep:
        if tail.startswith("//") or head in ("urn", "tag"):
            return iri(text), ""
        raise BadCriterion(f"unknown prefix {head}: in {name!r} (known: {', '.join(sorted(PREFIXES))}; "
                           "or give the full IRI)")
    if not LOCAL_NAME.fullmatch(text):
        raise BadCriterion(f"not a class name: {name!r}")
    return var, f"{var} <{KB}localName> {literal(text)} ."


def _specialises(sub: str, name: str, var: str) -> str:
    """A group binding `sub` to the class `name` and each of its subclasses
    (CLASSES). A subquery of its own: evaluated once, then joined with the
    metadata, instead of a path walked for every candidate entry (some
    hundred times faster on Oxigraph at 1,000 entries). The class itself is bound apart
    from its subclasses (`sub+`): a zero-length path to a class that is in
    no edge matches nothing on Oxigraph."""
    term, bind = class_term(name, var)
    if bind:
        itself = f"GRAPH <{CLASSES}> {{ {bind} }} BIND({term} AS {sub})"
        below = f"GRAPH <{CLASSES}> {{ {bind} {sub} {RDFS_SUB}+ {term} . }}"
    else:
        itself = f"BIND({term} AS {sub})"
        below = f"GRAPH <{CLASSES}> {{ {sub} {RDFS_SUB}+ {term} . }}"
    return f"{{ SELECT DISTINCT {sub} WHERE {{ {{ {itself} }} UNION {{ {below} }} }} }}"


def _patterns(c: Criteria) -> tuple[list[str], list[str]]:
    k = f"<{KB}"
    meta: list[str] = []
    out: list[str] = []
    if c.prefix is not None:
        meta.append(f"FILTER(STRSTARTS(?id, {literal(c.prefix.strip().lower())}))")
    if c.label is not None:
        meta.append(f"?v {k}labelKey> {literal(label_key(c.label))} .")
    # Kinds as filters: a pattern `?e kb:kind "recipe"` first would be joined
    # with every entry before the selective patterns.
    if c.action is not None or c.object is not None:
        meta.append('FILTER(?kind = "recipe")')
    if c.action is not None:
        meta.append(f"?v {k}actionClass> ?action .")
        out.append(_specialises("?action", c.action, "?actionClass"))
    if c.object is not None:
        meta.append(f"?v {k}actsOn> ?object .")
        out.append(_specialises("?object", c.object, "?objectClass"))
    if c.model_for is not None:  # object models (a robot's self-model lists the models it has)
        meta.append('FILTER(?kind = "object")')
        meta.append(f"?v {k}modelFor> ?modelled .")
        out.append(_specialises("?modelled", c.model_for, "?modelClass"))
    place = [(name, value) for name, value in (("room", c.room), ("floor", c.floor),
                                               ("streetNumber", c.street_number)) if value is not None]
    place += [(name, label_key(value)) for name, value in (("street", c.street), ("city", c.city))
              if value is not None]
    # The most selective pattern first: Oxigraph joins a group's patterns
    # in the order written (a cartesian product if two share no variable).
    meta += [f"?address {k}{name}> {literal(value.strip())} ." for name, value in place]
    if c.room_type is not None:
        meta.append(f"?address {k}roomType> ?roomType .")
        out.append(_specialises("?roomType", c.room_type, "?roomClass"))
    if place or c.room_type is not None:
        meta.append(f"?v {k}address> ?address .")
    return meta, out


def find_query(c: Criteria) -> str:
    """The SPARQL SELECT answering `c`: ?id ?kind ?version ?description of
    each current entry that meets every criterion, ordered by identifier."""
    meta, classes = _patterns(c)
    k = f"<{KB}"
    body = "\n    ".join([*meta, f"?e {k}current> ?v ; {k}id> ?id ; {k}kind> ?kind .",
                          f"?v {k}version> ?version .", f"OPTIONAL {{ ?v {k}description> ?description }}"])
    hier = "".join(f"  {p}\n" for p in classes)
    return (f"SELECT DISTINCT ?id ?kind ?version ?description WHERE {{\n"
            f"{hier}  GRAPH <{META}> {{\n    {body}\n  }}\n}}\nORDER BY ?id")


def found_rows(rows) -> list[Found]:
    """Found entries from the rows of `find_query`'s answer (dicts of
    variable -> value), in identifier order."""
    out = [Found(str(r["id"]), str(r["kind"]), int(str(r["version"])), str(r.get("description") or ""))
           for r in rows]
    return sorted(set(out), key=lambda f: f.id)


def find(store, c: Criteria) -> list[Found]:
    """The current entries of `store` that meet `c` (a store's `select`)."""
    if not c.given():
        raise BadCriterion("find needs an identifier prefix or at least one of --label, --action, --object, "
                           "--model-for, --room, --floor, --street-number, --street, --city, --room-type")
    return found_rows(store.select(find_query(c)))


def render_found(found: list[Found], fmt: str = "text") -> str:
    """`find`'s answer: one line per entry (identifier, kind, version,
    description in aligned columns; the version a number, right-aligned, as
    `kb list` prints it), or a JSON array of objects."""
    if fmt == "json":
        return json.dumps([asdict(f) for f in found], indent=2, ensure_ascii=False) + "\n"
    rows = [(f.id, f.kind, str(f.version), " ".join(f.description.split())) for f in found]
    if not rows:
        return ""
    widths = [max(len(r[i]) for r in rows) for i in range(3)]
    return "".join(f"{r[0]:<{widths[0]}}  {r[1]:<{widths[1]}}  {r[2]:>{widths[2]}}  {r[3]}".rstrip() + "\n"
                   for r in rows)


# The class criteria, as `kb find` names them.
CLASS_CRITERIA = (("action", "--action"), ("object", "--object"), ("model_for", "--model-for"),
                  ("room_type", "--room-type"))


def _nearest(name: str, names: list[str], n: int = 3) -> list[str]:
    """The stored local names nearest `name`: those it is the end of
    (`Bottle` -> `DrinkingBottle`), then difflib's close matches."""
    folded = name.lower()
    ends = sorted((c for c in names if c.lower().endswith(folded) and c != name),
                  key=lambda c: (-difflib.SequenceMatcher(None, folded, c.lower()).ratio(), c))
    close = difflib.get_close_matches(name, names, n=n, cutoff=0.7)
    out: list[str] = []
    for c in [*close, *ends]:
        if c not in out:
            out.append(c)
    return out[:n]


def undefined_classes(store, c: Criteria) -> list[tuple[str, str, list[str]]]:
    """The class criteria of `c` that no stored ontology defines (no class of
    that local name, or that IRI, in layout.CLASSES): (flag, the name as
    given, the nearest stored local names), in the flags' order; [] when
    each names a stored class. A store's `select`; raises what it raises."""
    asked = [(flag, getattr(c, field)) for field, flag in CLASS_CRITERIA if getattr(c, field) is not None]
    if not asked:
        return []
    rows = store.select(f"SELECT DISTINCT ?c ?n WHERE {{ GRAPH <{CLASSES}> {{ ?c <{KB}localName> ?n }} }}")
    iris = {str(r["c"]) for r in rows}
    names = sorted({str(r["n"]) for r in rows})
    out = []
    for flag, name in asked:
        term, bind = class_term(name, "?x")
        if bind:
            wanted = name.strip()
            if wanted in names:
                continue
        else:
            full = term[1:-1]
            if full in iris:
                continue
            wanted = re.split(r"[#/:]", full)[-1]
        out.append((flag, name.strip(), _nearest(wanted, names)))
    return out

"""The world description: what the compiler reads out of a semantic map and
the runtime builds a scene from (plain data; no rdflib, no physics).

compiler/semantic_map.py produces it (`read_map`); runtime/sim/world.py
consumes it. Sizes are (depth, width, height) in metres along an object's
own x, y, z (KnowRob puts an object's front on +x); a pose is the 4x4
homogeneous matrix of the object's latest perception, row major.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

from .diagnostics import Span
from .ir import local_name


@dataclass(frozen=True)
class MapObject:
    """One object of the map; `pose` is None when the map gives no perception of it."""

    iri: str
    types: tuple[str, ...]
    size: tuple[float, float, float]
    pose: tuple[tuple[float, ...], ...] | None
    parts: tuple[str, ...] = ()
    hinged_to: str | None = None
    span: Span | None = None

    @property
    def name(self) -> str:
        return local_name(self.iri)

    def is_a(self, *words: str) -> bool:
        """True when a class's local name contains one of `words` (case-insensitive)."""
        names = [local_name(t).lower() for t in self.types]
        return any(w.lower() in n for w in words for n in names)


@dataclass(frozen=True)
class SemanticMap:
    """A semantic environment map: its objects (sorted by IRI) and the class
    ancestry of its ontology, `subclasses`: class IRI -> every named subclass
    (transitive), so that grounding `some Bottle` finds a DrinkingBottle."""

    path: str
    iri: str | None
    objects: tuple[MapObject, ...]
    subclasses: Mapping[str, frozenset[str]] = field(default_factory=dict)

    def get(self, iri: str) -> MapObject | None:
        for o in self.objects:
            if o.iri == iri:
                return o
        return None

    def object_classes(self) -> tuple[str, ...]:
        """Every class of the map's objects, sorted."""
        return tuple(sorted({t for o in self.objects for t in o.types}))


def merge_subclasses(*tables: Mapping[str, frozenset[str]]) -> dict[str, frozenset[str]]:
    """The union of class ancestry tables (the world's and a recipe's ontology's)."""
    out: dict[str, frozenset[str]] = {}
    for table in tables:
        for cls, subs in table.items():
            out[cls] = out.get(cls, frozenset()) | subs
    return out

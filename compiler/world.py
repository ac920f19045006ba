"""The world description: what the compiler reads out of a semantic map and
the runtime builds a scene from (plain data; no rdflib, no physics).

compiler/semantic_map.py produces it (`read_map`); runtime/sim/world.py
consumes it. Sizes are (depth, width, height) in metres along an object's
own x, y, z (KnowRob puts an object's front on +x); a pose is the 4x4
homogeneous matrix of the object's latest perception, row major.

`bind_object` is the one place a recipe's object (`map:door1`) is bound to a
body of the world: the compile-time check (world_choice.check_objects) and
the runtime grounder both call it.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

from .diagnostics import Span, a_or_an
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
class ClassDetails:
    """Physical details of a class that maps lack, chosen once per class
    (runtime/worlds/object_classes.omn): a default size, a compartment grid
    (columns, rows) and the compartment its one door closes, a door's hinge
    edge ("inner"/"outer"), handle inset and panel thickness. None where the
    class says nothing."""

    iri: str
    size: tuple[float, float, float] | None = None
    grid: tuple[int, int] | None = None
    hinge_edge: str | None = None
    handle_inset: float | None = None
    thickness: float | None = None
    # The compartment (column from the left as seen from the front, row from the bottom) the
    # class's one door closes, whatever a map says: the shared articulation model fits only so.
    door_compartment: tuple[int, int] | None = None


@dataclass(frozen=True)
class Binding:
    """A recipe's object `iri` bound to the world's body `body` by `rule`
    ("same IRI", "same name" or "class"); `body` None when it did not bind,
    and `why` says why the name and the class did not."""

    iri: str
    body: str | None
    rule: str = ""
    why: tuple[str, ...] = ()


@dataclass(frozen=True)
class SemanticMap:
    """A semantic environment map: its objects (sorted by IRI) and the class
    ancestry of its ontology, `subclasses`: class IRI -> every named subclass
    (transitive), so that grounding `some Bottle` finds a DrinkingBottle."""

    path: str
    iri: str | None
    objects: tuple[MapObject, ...]
    subclasses: Mapping[str, frozenset[str]] = field(default_factory=dict)
    # class IRI -> its details (the class table); recipe object IRI -> its binding (check_objects)
    classes: Mapping[str, ClassDetails] = field(default_factory=dict)
    bindings: Mapping[str, Binding] = field(default_factory=dict)
    # the posed rooms the map describes (not built: the robot starts in the first)
    rooms: tuple[MapObject, ...] = ()

    def details(self, o: MapObject) -> ClassDetails | None:
        """The class table's entry for `o`: of one of its classes, else of their
        nearest described superclass (first by IRI)."""
        for t in o.types:
            if t in self.classes:
                return self.classes[t]
        for cls in sorted(self.classes):
            if set(o.types) & self.subclasses.get(cls, frozenset()):
                return self.classes[cls]
        return None

    def get(self, iri: str) -> MapObject | None:
        for o in self.objects:
            if o.iri == iri:
                return o
        return None

    def object_classes(self) -> tuple[str, ...]:
        """Every class the map's objects are instances of, sorted: their own and
        their known superclasses (an IkeaExpeditDoor1 is a Door, by the class table)."""
        return tuple(sorted({c for o in self.objects for t in o.types for c in self.ancestry(t)}))

    def ancestry(self, cls: str) -> frozenset[str]:
        """`cls` and its known superclasses."""
        return frozenset({cls} | {sup for sup, subs in self.subclasses.items() if cls in subs})


def merge_subclasses(*tables: Mapping[str, frozenset[str]]) -> dict[str, frozenset[str]]:
    """The union of class ancestry tables (the world's and a recipe's ontology's)."""
    out: dict[str, frozenset[str]] = {}
    for table in tables:
        for cls, subs in table.items():
            out[cls] = out.get(cls, frozenset()) | subs
    return out


_VACUOUS = ("http://www.w3.org/2002/07/owl#Thing", "http://www.w3.org/2002/07/owl#NamedIndividual")


def is_instance(o: MapObject, cls: str, subclasses: Mapping[str, frozenset[str]]) -> bool:
    """`o` is a `cls`: one of its classes is `cls` or a known subclass of it."""
    return cls in o.types or bool(set(o.types) & subclasses.get(cls, frozenset()))


def bind_object(iri: str, stated: tuple[str, ...], semantic_map: SemanticMap,
                subclasses: Mapping[str, frozenset[str]]) -> Binding:
    """The world's body a recipe's object stands for. The same IRI when the world
    has it; else the one body with the same local name, when its classes agree
    with the recipe's `stated` classes of the object (each is one of the body's
    classes or a superclass of one, by `subclasses`); else the one instance of
    the stated classes. Only posed objects (the bodies of the world) count;
    `subclasses` (the recipe's ancestry) is added to the map's."""
    subclasses = merge_subclasses(semantic_map.subclasses, subclasses)
    posed = [o for o in semantic_map.objects if o.pose is not None]
    if any(o.iri == iri for o in posed):
        return Binding(iri, iri, "same IRI")
    stated = tuple(sorted(t for t in stated if t not in _VACUOUS))
    classes = " and ".join(local_name(t) for t in stated)
    name, why = local_name(iri), []
    named = [o for o in posed if o.name == name]
    if len(named) > 1:
        why.append(f"the name {name} does not bind: the map has {len(named)} objects of that name "
                   f"({', '.join(f'<{o.iri}>' for o in named)})")
    elif named:
        wrong = [t for t in stated if not is_instance(named[0], t, subclasses)]
        if not wrong:
            return Binding(iri, named[0].iri, "same name")
        what = ", ".join(local_name(t) for t in named[0].types) or "of no class"
        why.append(f"the name {name} does not bind: the map's {name} is {a_or_an(what)}, not {a_or_an(local_name(wrong[0]))} "
                   f"(nor a subclass of it, by the loaded ontologies)")
    else:
        why.append(f"the map has no object named {name}")
    if not stated:
        why.append(f"the recipe states no class of {name} to find it by")
        return Binding(iri, None, why=tuple(why))
    found = [o for o in posed if all(is_instance(o, t, subclasses) for t in stated)]
    if len(found) == 1:
        return Binding(iri, found[0].iri, "class", tuple(why))
    if found:
        why.append(f"the class does not bind: the map has {len(found)} of {classes} "
                   f"({', '.join(o.name for o in found)})")
    else:
        why.append(f"the class does not bind: the map has no {classes}")
    return Binding(iri, None, why=tuple(why))

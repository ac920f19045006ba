"""Which stored map a robot takes when several answer: the semantic environment map.

A room's search (`find --room R`) answers with every entry that describes
the room: in the RoboEarth corpus, room 3001 has an occupancy grid map, an
OctoMap and a vSLAM map besides its semantic maps, which are three
(ias_hospital_room.owl, its copy with 23 objects, map_hospital_room.owl).
A robot that acts on the room's objects needs a semantic one: the map the
simulation is built from and the recipe's objects bind to
(compiler/semantic_map.py). `choose_map` picks it, for the experiment's
`find` and for `--download` of a map (src/recompile/downloads.py look_elsewhere), by one rule:

1. the entry's kind is `environment`;
2. it holds an individual of `SemanticEnvironmentMap` (KnowRob's or SRDL's)
   or a subclass of it (by the store's class hierarchy, layout.CLASSES);
3. it poses at least one object (a `SemanticMapPerception` whose
   `objectActedOn` the object is, `eventOccursAt` a matrix): what
   read_map needs to build a scene;

and of the entries that pass, one the caller prefers (the experiment: the
map it shared, found by content), then the one posing the most of the
objects asked for (`--download`: the map individuals the recipe names; the
experiment asks by room only), then the one posing the most objects (the
fullest description of the room), ties by identifier. Every other candidate
is passed over with the reason, for a note. Two SELECTs, whatever the number
of candidates.
"""
from __future__ import annotations

from dataclasses import dataclass

from ..compiler.diagnostics import a_or_an
from ..compiler.ir import local_name
from ..compiler.namespaces import KNOWROB, SRDL2_COMP
from . import sparql
from .layout import CLASSES, META
from .store import kb_term

SEMANTIC_MAPS = (KNOWROB + "SemanticEnvironmentMap", SRDL2_COMP + "SemanticEnvironmentMap")
RDF_TYPE = "<http://www.w3.org/1999/02/22-rdf-syntax-ns#type>"
OWL = "http://www.w3.org/2002/07/owl#"
SUBCLASS = "<http://www.w3.org/2000/01/rdf-schema#subClassOf>"


@dataclass(frozen=True)
class MapChoice:
    """The chosen entry's identifier (None: no candidate is a semantic
    environment map) and each other candidate with why it was passed over,
    by identifier."""

    chosen: str | None
    passed_over: tuple[tuple[str, str], ...] = ()

    def note(self) -> str | None:
        """One sentence naming the passed-over entries and why, or None when there were none."""
        if not self.passed_over:
            return None
        return "passed over " + "; ".join(f"{i} ({why})" for i, why in self.passed_over)


def _ids(identifiers) -> str:
    return " ".join(sparql.literal(i) for i in sorted(set(identifiers)))


def _entry_graphs(identifiers) -> str:
    return (f"VALUES ?id {{ {_ids(identifiers)} }}\n"
            f"GRAPH {sparql.iri(META)} {{ ?e {kb_term('id')} ?id ; {kb_term('current')} ?g ; "
            f"{kb_term('kind')} ?kind }}")


def choose_map(kb, identifiers, objects=(), prefer=(), preferred_because: str = "preferred") -> MapChoice:
    """Of the entries `identifiers` (current versions in `kb`), the semantic
    environment map a robot takes, by the rule of the module docstring;
    `objects` (IRIs: the things a recipe names) rank the maps posing more of
    them first. `prefer`: identifiers the caller takes before any other
    that passes (the experiment: the maps it shared), `preferred_because`
    saying why in the note. Raises KBError when the store cannot answer."""
    identifiers = sorted(set(identifiers))
    if not identifiers:
        return MapChoice(None)
    semantic = " ".join(sparql.iri(c) for c in SEMANTIC_MAPS)
    # Each entry's kind, its maps (what things are describedInMap, and the
    # individuals of a semantic map class) and those maps' classes.
    rows = kb.select(f"""SELECT DISTINCT ?id ?kind ?map ?type ?semantic WHERE {{
        {_entry_graphs(identifiers)}
        OPTIONAL {{
          {{ GRAPH ?g {{ ?thing {sparql.iri(KNOWROB + 'describedInMap')} ?map }} }} UNION
          {{ {{ VALUES ?semantic {{ {semantic} }} BIND(?semantic AS ?class) }} UNION
             {{ VALUES ?semantic {{ {semantic} }} GRAPH {sparql.iri(CLASSES)} {{ ?class {SUBCLASS}+ ?semantic }} }}
             GRAPH ?g {{ ?map {RDF_TYPE} ?class }} }}
          OPTIONAL {{ GRAPH ?g {{ ?map {RDF_TYPE} ?type }} }}
        }}
    }}""")
    posed_rows = kb.select(f"""SELECT DISTINCT ?id ?object WHERE {{
        {_entry_graphs(identifiers)}
        GRAPH ?g {{ ?perception {sparql.iri(KNOWROB + 'objectActedOn')} ?object .
                    ?perception {sparql.iri(KNOWROB + 'eventOccursAt')} ?at }}
    }}""")
    kinds: dict[str, str] = {}
    maps: dict[str, dict[str, set[str]]] = {}  # id -> map -> its classes
    semantic_maps: dict[str, set[str]] = {}  # id -> its individuals of a semantic map class
    for r in rows:
        i = str(r["id"])
        kinds[i] = str(r["kind"])
        if r.get("map") is not None:
            types = maps.setdefault(i, {}).setdefault(str(r["map"]), set())
            if r.get("type") is not None and not str(r["type"]).startswith(OWL):
                types.add(str(r["type"]))
            if r.get("semantic") is not None:
                semantic_maps.setdefault(i, set()).add(str(r["map"]))
    posed: dict[str, set[str]] = {}
    for r in posed_rows:
        posed.setdefault(str(r["id"]), set()).add(str(r["object"]))
    taken, passed = [], []
    for i in identifiers:
        why = _why_not(kinds.get(i), maps.get(i, {}), semantic_maps.get(i, set()), len(posed.get(i, ())))
        (passed if why else taken).append((i, why))
    wanted, first = set(objects), set(prefer)

    def key(i: str) -> tuple:
        return (i not in first, -len(posed.get(i, set()) & wanted), -len(posed.get(i, ())), i)

    ranked = sorted((i for i, _ in taken), key=key)
    if not ranked:
        return MapChoice(None, tuple(passed))
    chosen = ranked[0]
    others = [(i, f"a semantic environment map too; {chosen} is {preferred_because}" if chosen in first
               else _outranked(i, chosen, posed, wanted)) for i in ranked[1:]]
    return MapChoice(chosen, tuple(sorted(passed + others)))


def _outranked(i: str, chosen: str, posed: dict[str, set[str]], wanted: set[str]) -> str:
    mine, best = posed.get(i, set()), posed.get(chosen, set())
    if len(mine & wanted) < len(best & wanted):
        return f"a semantic environment map too, posing {len(mine & wanted)} of the objects asked for to " \
               f"{chosen}'s {len(best & wanted)}"
    if len(mine) < len(best):
        return f"a semantic environment map too, posing {len(mine)} objects to {chosen}'s {len(best)}"
    return f"a semantic environment map too, posing as many objects as {chosen}, which comes first by identifier"


def _why_not(kind: str | None, maps: dict[str, set[str]], semantic: set[str], posed: int) -> str | None:
    """Why an entry is no semantic environment map to act in, or None when it is one."""
    if kind is None:
        return "not in the knowledge base"
    if kind != "environment":
        return f"{a_or_an(kind)}, not a map"
    if not semantic:
        named = sorted({local_name(t) for types in maps.values() for t in types})
        if named:
            return f"{a_or_an(' and '.join(named))}, not a semantic environment map"
        where = ", ".join(sorted(local_name(m) for m in maps))
        return (f"its map {where} is of no map class" if where else "it names no map") + \
            ": not a semantic environment map"
    if posed == 0:
        return "a semantic environment map posing no object (no SemanticMapPerception with eventOccursAt)"
    return None

"""Which map a run uses.

`choose_world`: `--world MAP` when given; else the map
the recipe was written for, when it can be found: the recipe's objects (what
its steps act on and what its locations are relative to) are individuals of
some map's document, e.g. `map:bottle1` of
`<http://www.roboearth.org/kb/map_hospital_room.owl>`, and that document is
looked for as an import would be (the recipe's folder, then the `-I` folders),
so the real recipes run in the real room they name; else the default world
(the caller's: the bundled hospital room, recompile.runtime.worlds).
`check_objects` binds the recipe's objects to the chosen map's bodies
(world.bind_object: the same IRI, else the same name with agreeing classes,
else the one instance of the stated class; each binding other than by IRI is
note N0741 or N0742) and refuses a recipe whose objects do not bind, before
the robot moves (E0707, with notes saying why the name and the class did not).
"""
from __future__ import annotations

import dataclasses
import os
from dataclasses import dataclass

from .diagnostics import Abort, Reporter, Span, a_or_an, display_path
from .ir import local_name
from .world import Binding, SemanticMap, bind_object, merge_subclasses

# Roles whose individual is a thing of the world (deviceUsed names the robot's own gripper).
OBJECT_ROLES = ("objectActedOn", "objectOfStateChange")
# Facts of a location designator that name the object it is relative to (as the runtime's grounding reads them).
RELATIONS = ("inCenterOf", "aboveOf", "toTheSideOf", "inReachOf")


@dataclass(frozen=True)
class WorldChoice:
    """The map a run uses. `reason` says why a map other than the bundled one
    was taken without `--world` (printed when the run starts), else None."""

    path: str
    reason: str | None = None


def recipe_objects(recipe) -> dict[str, Span | None]:
    """The individuals of other documents (a map's) that a recipe acts on or
    locates relative to, each with the place of the first designator naming
    it; sorted by IRI. The recipe's own individuals (`robotRightGripper`) are
    designators grounded by perception or the robot itself, not map objects."""
    own = _document(recipe.iri)
    found: dict[str, Span | None] = {}
    for r in recipe.walk():
        for designators in [r.parameters] + [s.parameters for s in r.steps]:
            for d in designators:
                if d.kind == "individual" and local_name(d.role) in OBJECT_ROLES:
                    found.setdefault(d.value, d.span)
                for prop, value in d.facts:
                    name = local_name(prop)
                    if name in RELATIONS or name.startswith("inFrontOf"):
                        found.setdefault(value, d.span)
    return {iri: span for iri, span in sorted(found.items()) if _document(iri) != own}


def _document(iri: str) -> str:
    """The document an individual's IRI belongs to (before `#`, else before the last `/`)."""
    return iri.split("#", 1)[0] if "#" in iri else iri.rsplit("/", 1)[0]


def _may_be_map(path: str, iris) -> bool:
    """A glance before parsing (a vocabulary file can take seconds): a map poses
    things (`eventOccursAt`) and names at least one of the objects."""
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError:
        return False
    return b"eventOccursAt" in data and any(local_name(i).encode() in data for i in iris)


def choose_world(world: str | None, recipe, recipe_path: str, search_path, default: str,
                 cache=None) -> WorldChoice:
    """See the module docstring. Candidate maps are read with a scratch reporter:
    a file that is not a map with the recipe's objects is simply not chosen.
    `cache`: the session's `ImportCache` (frontend/imports.py)."""
    if world is not None:
        return WorldChoice(world)
    by_document: dict[str, list[str]] = {}
    for iri in recipe_objects(recipe) if recipe is not None else ():
        by_document.setdefault(_document(iri), []).append(iri)
    if not by_document:
        return WorldChoice(default)
    # rdflib, only when a map is looked for: the drivers import this module without it
    from .frontend import load
    from .frontend.imports import SearchPath
    from .semantic_map import read_map

    search = SearchPath(list(search_path), cache=cache)
    # The document most of the objects belong to first, ties by IRI.
    for document, iris in sorted(by_document.items(), key=lambda kv: (-len(kv[1]), kv[0])):
        found = search.resolve(document, recipe_path, any_name=True).path
        if found is None or os.path.abspath(found) == os.path.abspath(recipe_path) or not _may_be_map(found, iris):
            continue
        try:
            semantic_map = read_map(load(found, [], Reporter(), cache), Reporter())
        except Abort:
            continue
        posed = {o.iri for o in semantic_map.objects if o.pose is not None}
        named = [local_name(i) for i in iris if i in posed]
        if named:
            return WorldChoice(display_path(found), f"the map of the recipe's objects {', '.join(named)} "
                                                    f"(<{document}>); --world MAP runs elsewhere")
    return WorldChoice(default)


def bind_objects(recipe, semantic_map: SemanticMap, stated=None, subclasses=None) -> dict[str, Binding]:
    """Each recipe object's binding (sorted by IRI). `stated`: object IRI -> the
    classes the recipe's graph asserts of it (semantic_map.stated_types); the
    types its designators carry count too. `subclasses`: the recipe's class
    ancestry, added to the map's."""
    table = merge_subclasses(semantic_map.subclasses, subclasses or {})
    types: dict[str, set[str]] = {iri: set(ts) for iri, ts in (stated or {}).items()}
    for r in recipe.walk():
        for d in [d for ds in [r.parameters] + [s.parameters for s in r.steps] for d in ds]:
            if d.kind == "individual":
                types.setdefault(d.value, set()).update(d.types)
    return {iri: bind_object(iri, tuple(sorted(types.get(iri, ()))), semantic_map, table)
            for iri in recipe_objects(recipe)}


def missing_objects(recipe, semantic_map, stated=None, subclasses=None) -> list[tuple[str, Span | None]]:
    """The recipe's objects (IRI, place) that bind to no body of the map."""
    spans = recipe_objects(recipe)
    return [(iri, spans[iri]) for iri, b in bind_objects(recipe, semantic_map, stated, subclasses).items()
            if b.body is None]


def check_objects(recipe, semantic_map: SemanticMap, reporter: Reporter, stated=None,
                  subclasses=None, prefixes=None) -> SemanticMap:
    """Every object the recipe names must bind to a body of the world, before the
    robot moves (E0707, `Abort`); the map with the bindings (which the runtime's
    grounder reads), each binding other than by IRI said once in a note, naming
    the object with the recipe's `prefixes` (namespace -> prefix)."""
    bindings = bind_objects(recipe, semantic_map, stated, subclasses)
    spans = recipe_objects(recipe)
    where = display_path(semantic_map.path)
    present = ", ".join(o.name for o in semantic_map.objects if o.pose is not None)
    failed = False
    for iri, b in bindings.items():
        if b.body is None:
            failed = True
            unposed = " without a pose, so it is not built" if semantic_map.get(iri) is not None else ""
            reporter.error("E0707", f"object {local_name(iri)} is not in the world {semantic_map.path}{unposed}",
                           spans[iri], notes=(f"<{iri}>; the map has {present}", *b.why,
                                              "run it in the map that has it with --world MAP"))
        elif b.rule != "same IRI":
            body = semantic_map.get(b.body)
            what = ", ".join(local_name(t) for t in body.types) or "of no class"
            code, how = ("N0741", "same name") if b.rule == "same name" else ("N0742", "by its class alone")
            reporter.note(code, f"{_curie(iri, prefixes)} is {body.name} of {where} ({how}, {a_or_an(what)})", spans[iri])
    if failed:
        raise Abort()
    return dataclasses.replace(semantic_map, bindings=bindings)


def _curie(iri: str, prefixes) -> str:
    """`map:door1` when the recipe declares a prefix for the IRI's namespace, else `<iri>`."""
    for namespace, prefix in sorted((prefixes or {}).items()):
        name = iri[len(namespace):]
        if prefix and iri.startswith(namespace) and name and "/" not in name and "#" not in name:
            return f"{prefix}:{name}"
    return f"<{iri}>"

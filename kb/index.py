"""What `find` looks up, computed once from an entry's graph at upload.

`find` answers from a few facts per entry version, written into the metadata
graph beside the version (layout.META), so that each question is one indexed
lookup instead of a walk through every stored graph:

- `kb:labelKey`: the `rdfs:label`s of the entry's main things (a recipe's
  top-level classes; an object model's model individuals; a map's map
  individuals; else the ontology itself), folded by `label_key`;
- `kb:actionClass`: a recipe's top-level classes; `kb:actsOn`: the classes
  of what its restrictions say it acts on (`objectActedOn` with a class, or
  an individual and then that individual's types in the same file; the
  KnowRob-era swap of `objectActedOn` and `deviceUsed` read as plan.py does);
- `kb:modelFor`: what an object model `providesModelFor`;
- `kb:address`: one node per room a map describes (the thing that is
  `describedInMap` a map, walked up `properPhysicalParts` transitively, in
  either direction the file states it), with
  `kb:room`, `kb:floor`, `kb:streetNumber`, `kb:street` and `kb:city` (the
  labels of its `Street` and `City`, folded), `kb:roomType` (its types).

Subclass reasoning ("a Serving task with a Bottle as objectActedOn") needs
the class hierarchy of every current entry together, which SPARQL 1.1 cannot
walk across named graphs portably (a property path stays inside one graph;
union-graph switches are server-specific). So the store also keeps one
derived graph, layout.CLASSES: every `C rdfs:subClassOf D` between IRIs of
the current versions, and `kb:localName` of each class named there or in an
index, so that `--action ServingFoodOrDrink` resolves a local name by an
indexed lookup.
An upload writes `index_quads` in its own INSERT (one transaction with the
entry); `hierarchy_prune` keeps CLASSES in step when a version stops being
current.
"""
from __future__ import annotations

import unicodedata
from dataclasses import dataclass

from rdflib import OWL, RDF, RDFS, BNode, Graph, Literal, URIRef
from rdflib.term import Node

from ..compiler.extract import top_recipes
from ..compiler.ir import local_name
from ..compiler.namespaces import KNOWROB
from ..compiler.primitives import without_devices
from .layout import CLASSES, KB, META
from .sparql import iri as _iri, literal as _lit

# The properties and classes the index reads, by local name: the corpus writes
# some in KnowRob's namespace and some in RoboEarth's (providesModelFor, both).
SUB_ACTION = "subAction"
ACTED_ON = "objectActedOn"
DEVICE = "deviceUsed"
MODEL_FOR = "providesModelFor"
IN_MAP = "describedInMap"
PART = "properPhysicalParts"
NUMBERS = {"roomNumber": "room", "floorNumber": "floor", "streetNumber": "streetNumber"}
PLACES = {KNOWROB + "Street": "street", KNOWROB + "City": "city"}
NOT_A_TYPE = {OWL.NamedIndividual, OWL.Thing, OWL.Class, RDFS.Class}


def label_key(text: str) -> str:
    """A label as `find --label` compares it: Unicode NFC, case folded, runs of
    whitespace one space, no leading or trailing space ("Serve  a Drink" and
    "serve a drink" are one label; "serve a drink!" is another)."""
    return " ".join(unicodedata.normalize("NFC", text).casefold().split())


@dataclass(frozen=True)
class Address:
    """Where a room a map describes is (each field: the values stated)."""

    room: tuple[str, ...] = ()
    floor: tuple[str, ...] = ()
    street_number: tuple[str, ...] = ()
    street: tuple[str, ...] = ()  # label keys
    city: tuple[str, ...] = ()  # label keys
    room_type: tuple[str, ...] = ()  # class IRIs


@dataclass(frozen=True)
class Index:
    """The facts `find` reads of one entry version (all sorted)."""

    labels: tuple[str, ...] = ()  # label keys
    actions: tuple[str, ...] = ()  # class IRIs
    acts_on: tuple[str, ...] = ()  # class IRIs
    model_for: tuple[str, ...] = ()  # class IRIs
    addresses: tuple[Address, ...] = ()
    subclasses: tuple[tuple[str, str], ...] = ()  # (C, D) for every `C rdfs:subClassOf D` between IRIs


def _by_local_name(graph: Graph, name: str) -> list[URIRef]:
    """The properties of that local name the graph uses (stated, or restricted)."""
    used = set(graph.predicates()) | set(graph.objects(None, OWL.onProperty))
    return sorted({p for p in used if isinstance(p, URIRef) and local_name(str(p)) == name}, key=str)


def _class_expressions(graph: Graph, cls: Node):
    """The class expressions `cls` is a subclass of or equivalent to, with
    the conjuncts of intersections among them, transitively."""
    todo = [o for p in (RDFS.subClassOf, OWL.equivalentClass) for o in graph.objects(cls, p)]
    seen: set[Node] = set()
    while todo:
        node = todo.pop()
        if node in seen:
            continue
        seen.add(node)
        yield node
        for lst in graph.objects(node, OWL.intersectionOf):
            todo.extend(graph.items(lst))


def _restrictions_on(graph: Graph, cls: Node, props: list[URIRef]):
    """(filler) of every restriction on one of `props` among `cls`'s expressions."""
    for node in _class_expressions(graph, cls):
        if isinstance(node, BNode) and any(graph.objects(node, OWL.onProperty)):
            if any(p in props for p in graph.objects(node, OWL.onProperty)):
                for kind in (OWL.someValuesFrom, OWL.allValuesFrom, OWL.hasValue):
                    yield from graph.objects(node, kind)


def _types(graph: Graph, node: Node) -> set[str]:
    return {str(t) for t in graph.objects(node, RDF.type) if isinstance(t, URIRef) and t not in NOT_A_TYPE}


def recipe_roots(graph: Graph) -> list[URIRef]:
    """The file's top-level recipes: named classes stating `subAction`
    restrictions that no other class of the file uses as a step (as
    extract's root recipe, without the imports it does not need here)."""
    sub = _by_local_name(graph, SUB_ACTION)
    if not sub:
        return []
    classes = {s for p in (RDFS.subClassOf, OWL.equivalentClass) for s in graph.subjects(p, None)
               if isinstance(s, URIRef)}
    steps: dict[URIRef, set[Node]] = {c: set(_restrictions_on(graph, c, sub)) for c in classes}
    return sorted(top_recipes([c for c, s in steps.items() if s], steps.get), key=str)


def _fillers(graph: Graph, restrictions, props: list[URIRef]) -> set[Node]:
    return {f for r in restrictions if any(p in props for p in graph.objects(r, OWL.onProperty))
            for kind in (OWL.someValuesFrom, OWL.allValuesFrom, OWL.hasValue) for f in graph.objects(r, kind)}


def _acted_on(graph: Graph) -> set[str]:
    """The classes of what the file's restrictions say is acted on: every
    `objectActedOn` restriction (of named classes and of anonymous steps).
    The KnowRob-era serve_drink.owl swaps the roles on its grasp step (the
    gripper `objectActedOn`, the bottle `deviceUsed`); as plan.py, a thing the
    file uses as a device is no object (primitives.without_devices): where a
    class acts on a device, what that class says it uses is what it acts on."""
    acted, devices = _by_local_name(graph, ACTED_ON), _by_local_name(graph, DEVICE)
    if not acted:
        return set()
    restrictions = set(graph.subjects(OWL.onProperty, None))
    used = _fillers(graph, restrictions, devices)
    objects = _fillers(graph, restrictions, acted)
    swapped: set[Node] = set()
    for cls in {s for p in (RDFS.subClassOf, OWL.equivalentClass) for s in graph.subjects(p, None)}:
        own = set(_class_expressions(graph, cls))
        if _fillers(graph, own, acted) & used:
            swapped |= _fillers(graph, own, devices)
    out: set[str] = set()
    for filler in set(without_devices(objects, used)) | swapped:
        if isinstance(filler, URIRef):
            out |= _types(graph, filler) or {str(filler)}
    return out


def _ancestors(graph: Graph, node: Node, parts: list[URIRef]) -> list[Node]:
    """`node` and what it is a `properPhysicalParts` of, transitively. The
    corpus states the chain both ways (map_hospital_room.owl names the whole
    from the part: `Room properPhysicalParts Level`), so both closures count,
    each in its own direction (never up and then down to a sibling room)."""
    out = [node]
    for step in (lambda n: (s for p in parts for s in graph.subjects(p, n)),
                 lambda n: (o for p in parts for o in graph.objects(n, p))):
        seen, todo = {node}, [node]
        while todo:
            for m in step(todo.pop()):
                if m not in seen:
                    seen.add(m)
                    todo.append(m)
                    out.append(m)
    return out


def _address(graph: Graph, room: Node, parts: list[URIRef], numbers: dict[URIRef, str]) -> Address:
    found: dict[str, set[str]] = {"room": set(), "floor": set(), "streetNumber": set(), "street": set(), "city": set()}
    for node in _ancestors(graph, room, parts):
        for p, field in numbers.items():
            found[field] |= {str(o).strip() for o in graph.objects(node, p) if isinstance(o, Literal)}
        for t in graph.objects(node, RDF.type):
            if str(t) in PLACES:
                found[PLACES[str(t)]] |= {label_key(str(o)) for o in graph.objects(node, RDFS.label)}
    return Address(tuple(sorted(found["room"])), tuple(sorted(found["floor"])), tuple(sorted(found["streetNumber"])),
                   tuple(sorted(found["street"])), tuple(sorted(found["city"])), tuple(sorted(_types(graph, room))))


def _addresses(graph: Graph) -> tuple[tuple[Address, ...], set[Node]]:
    """The addresses of the rooms the file's maps describe, and the maps."""
    in_map = _by_local_name(graph, IN_MAP)
    parts = _by_local_name(graph, PART)
    numbers = {p: NUMBERS[name] for name in NUMBERS for p in _by_local_name(graph, name)}
    maps: set[Node] = set()
    out: set[Address] = set()
    for p in in_map:
        for thing, m in graph.subject_objects(p):
            maps.add(m)
            a = _address(graph, thing, parts, numbers)
            # Objects placed in a map (a bottle `describedInMap` it) have no address.
            if a.room or a.floor or a.street_number or a.street or a.city:
                out.add(a)
    return tuple(sorted(out, key=repr)), maps


def index_of(graph: Graph) -> Index:
    """The index of one entry's graph (the front end's graph of the file)."""
    roots = recipe_roots(graph)
    addresses, maps = _addresses(graph)
    models = {s for p in _by_local_name(graph, MODEL_FOR) for s in graph.subjects(p, None)}
    main = roots or sorted(models, key=str) or sorted(maps, key=str) or sorted(graph.subjects(RDF.type, OWL.Ontology),
                                                                               key=str)
    labels = {label_key(str(o)) for m in main for o in graph.objects(m, RDFS.label) if isinstance(o, Literal)}
    model_for = {str(o) for p in _by_local_name(graph, MODEL_FOR) for o in graph.objects(None, p)
                 if isinstance(o, URIRef)}
    edges = {(str(c), str(d)) for c, d in graph.subject_objects(RDFS.subClassOf)
             if isinstance(c, URIRef) and isinstance(d, URIRef)}
    return Index(tuple(sorted(labels - {""})), tuple(str(r) for r in roots),
                 tuple(sorted(_acted_on(graph))) if roots else (), tuple(sorted(model_for)), addresses,
                 tuple(sorted(edges)))


def class_local_name(iri: str) -> str:
    """The name `--action NAME` matches a class by: the text after its IRI's
    last `#` or `/`."""
    return iri.rsplit("#", 1)[-1] if "#" in iri else iri.rsplit("/", 1)[-1]


def index_quads(index: Index, version: str) -> str:
    """The index as the body of a SPARQL INSERT DATA / INSERT template:
    statements about the version node `version` (an IRI) in layout.META,
    and the subclass edges with their classes' local names in
    layout.CLASSES. Address nodes are IRIs under the version's, so a store
    deleting a version's `?v ?p ?o` and `?a ?p ?o` for `?v kb:address ?a`
    removes them."""
    v = _iri(version)
    meta = [f"{v} <{KB}labelKey> {_lit(x)} ." for x in index.labels]
    meta += [f"{v} <{KB}actionClass> {_iri(x)} ." for x in index.actions]
    meta += [f"{v} <{KB}actsOn> {_iri(x)} ." for x in index.acts_on]
    meta += [f"{v} <{KB}modelFor> {_iri(x)} ." for x in index.model_for]
    for n, a in enumerate(index.addresses, 1):
        node = _iri(f"{version}/address/{n}")
        meta.append(f"{v} <{KB}address> {node} .")
        for name, values in (("room", a.room), ("floor", a.floor), ("streetNumber", a.street_number),
                             ("street", a.street), ("city", a.city)):
            meta += [f"{node} <{KB}{name}> {_lit(x)} ." for x in values]
        meta += [f"{node} <{KB}roomType> {_iri(x)} ." for x in a.room_type]
    classes = [f"{_iri(c)} <{RDFS.subClassOf}> {_iri(d)} ." for c, d in index.subclasses]
    named = {c for edge in index.subclasses for c in edge} | set(index.actions) | set(index.acts_on)
    named |= set(index.model_for) | {t for a in index.addresses for t in a.room_type}
    classes += [f"{_iri(c)} <{KB}localName> {_lit(class_local_name(c))} ." for c in sorted(named)]
    body = "\n".join(meta), "\n".join(classes)
    return f"GRAPH <{META}> {{\n{body[0]}\n}}\nGRAPH <{CLASSES}> {{\n{body[1]}\n}}"


def hierarchy_prune(version_graph: str) -> str:
    """The SPARQL update removing from layout.CLASSES the subclass edges of a
    version graph that is no longer current (its entry deleted, or updated)
    that no current version states any more. Run it after `kb:current`
    changed (in the same request: `UPDATE ; prune`). Local names stay: a
    name of a class without edges matches nothing but that class."""
    g = _iri(version_graph)
    sub = RDFS.subClassOf
    return (f"DELETE {{ GRAPH <{CLASSES}> {{ ?c <{sub}> ?d }} }}\n"
            f"WHERE {{ GRAPH {g} {{ ?c <{sub}> ?d FILTER(isIRI(?c) && isIRI(?d)) }}\n"
            f"  FILTER NOT EXISTS {{ GRAPH <{META}> {{ ?e <{KB}current> ?other }} GRAPH ?other {{ ?c <{sub}> ?d }} }} }}")

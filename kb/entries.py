"""What an uploaded file is: its kind, its identifier, its description.

The kind comes from the content, in this order (the first that applies):

- `object`: the file states `providesModelFor` (an object model);
- `robot`: a component tree (`srdl2-comp:subComponent`) whose root is no
  one's part (an SRDL self-model);
- `environment`: something is `describedInMap` a map, or an individual is of
  a map class (`SemanticEnvironmentMap`, the map classes of
  re_ontology/environment_map.owl and roboearth.owl, SRDL's `EnvironmentMap`,
  or a subclass of one of these);
- `recipe`: the file defines one top-level recipe class (a class stating
  steps, as extraction finds them, that no other of the file's recipes uses
  as a step; knowrob.owl's seven example recipes make it a vocabulary);
- `ontology`: anything else (knowrob.owl, srdl2.owl: vocabularies other
  entries import).

The identifier is RoboEarth's `class.id`, lower case, spaces removed: the
file's `roboearthObjID` when it has one of that form, else the entry's class and its
thing: a recipe `ServeADrink ⊑ ServingFoodOrDrink` is
`servingfoodordrink.serveadrink` (the recipe no other recipe of the file
uses as a step; its first named superclass), an object model `cabinet.ikeaexpedit2x4`
(the class it models and that class's superclass), a map
`semanticenvironmentmap.semanticenvironmentmap7635` (the map's class, the
map), a robot `pr2.pr2robot1` (the robot's class, the robot), an ontology
`ontology.knowrob` (its IRI's last segment, or the file's name).
"""
from __future__ import annotations

import re
from collections import Counter

from rdflib import OWL, RDF, RDFS, Literal, URIRef

from ..compiler.diagnostics import Reporter
from ..compiler.extract import RecipeBuilder, recipe_classes, recipe_steps, top_recipes
from ..compiler.extract.graph import defined_here
from ..compiler.ir import local_name
from ..compiler.namespaces import KNOWROB, ROBOEARTH, SRDL2_COMP
from .layout import IDENTIFIER

SUB_COMPONENT = URIRef(SRDL2_COMP + "subComponent")
DESCRIBED_IN_MAP = URIRef(KNOWROB + "describedInMap")
PROVIDES_MODEL_FOR = (URIRef(ROBOEARTH + "providesModelFor"), URIRef(KNOWROB + "providesModelFor"))
OBJ_ID = (URIRef(ROBOEARTH + "roboearthObjID"), URIRef(KNOWROB + "roboearthObjID"))
MAP_CLASSES = frozenset(URIRef(iri) for iri in (
    KNOWROB + "SemanticEnvironmentMap", SRDL2_COMP + "EnvironmentMap", SRDL2_COMP + "SemanticEnvironmentMap",
    *(ROBOEARTH + name for name in ("OccupancyGridMap", "OctoMap", "ReVslamMap", "LaserScannerMap",
                                    "2DLaserScannerMap", "MetricMap", "ObjectMap", "PointMap", "BeaconMap",
                                    "SonarMap", "EnvironmentMap"))))


def identifier_part(name: str) -> str:
    """A name as one part of an identifier: lower case, no spaces, and
    every other character outside [a-z0-9_-] as `_`."""
    return re.sub(r"[^a-z0-9_\-]", "_", re.sub(r"\s+", "", name.lower()))


def valid_identifier(text: str) -> bool:
    return IDENTIFIER.fullmatch(text) is not None


def kind_and_identifier(ontology, kind: str | None = None) -> tuple[str, str | None, URIRef | None]:
    """(kind, identifier or None when the file has no `roboearthObjID` and
    none can be derived, the entry's main subject: the modelled class, the
    robot, the map, the recipe class, or None). `kind` (`--kind`) overrides
    the detection."""
    own, graph = ontology.own, ontology.graph
    given = roboearth_id(own)
    if given is not None and not valid_identifier(given):
        given = None  # ("2342" in the corpus's object_model.owl): named by its class instead
    finders = {"object": lambda: _modelled(own), "robot": lambda: _robot(own),
               "environment": lambda: _map(own, graph), "recipe": lambda: _recipe(ontology, strict=kind is None)}
    naming = {"object": lambda s: _class_id(graph, s), "robot": lambda s: _typed_id(own, s),
              "environment": lambda s: _typed_id(own, s), "recipe": lambda s: _class_id(graph, s)}
    for candidate in ([kind] if kind else list(finders)):
        if candidate == "ontology":
            break
        subject = finders[candidate]()
        if subject is not None or kind is not None:
            return candidate, given or (naming[candidate](subject) if subject is not None else None), subject
    name = (ontology.iri or "").rstrip("#/").rsplit("/", 1)[-1] or ontology.path.replace("\\", "/").rsplit("/", 1)[-1]
    stem = re.sub(r"(\.owl|\.omn|\.ttl|\.nt|\.rdf|\.xml)?(\.in)?$", "", name)
    return "ontology", given or ("ontology." + identifier_part(stem) if stem else None), None


def roboearth_id(own) -> str | None:
    """The file's `roboearthObjID`, lower case, spaces removed (as RoboEarth), or None."""
    found = sorted(str(o) for p in OBJ_ID for o in own.objects(None, p) if isinstance(o, Literal))
    return re.sub(r"\s+", "", found[0].lower()) if found else None


def description(ontology, subject: URIRef | None) -> str:
    """The entry's `rdfs:label`, else the ontology's: what `list` shows
    (comments are left out: in the corpus they hold licences)."""
    own = ontology.own
    for node in ([subject] if subject is not None else []) + ([URIRef(ontology.iri)] if ontology.iri else []):
        texts = sorted(str(o) for o in own.objects(node, RDFS.label) if isinstance(o, Literal))
        if texts:
            return " ".join(texts[0].split())
    return ""


def _class_id(graph, cls: URIRef) -> str:
    supers = sorted(str(o) for o in graph.objects(cls, RDFS.subClassOf) if isinstance(o, URIRef) and o != cls
                    and o != OWL.Thing)
    head = local_name(supers[0]) if supers else "thing"
    return f"{identifier_part(head)}.{identifier_part(local_name(str(cls)))}"


def _typed_id(own, individual: URIRef) -> str:
    types = sorted(str(t) for t in own.objects(individual, RDF.type)
                   if isinstance(t, URIRef) and t != OWL.NamedIndividual)
    head = local_name(types[0]) if types else "thing"
    return f"{identifier_part(head)}.{identifier_part(local_name(str(individual)))}"


def _modelled(own) -> URIRef | None:
    modelled = sorted({o for p in PROVIDES_MODEL_FOR for o in own.objects(None, p) if isinstance(o, URIRef)}, key=str)
    return modelled[0] if modelled else None


def _robot(own) -> URIRef | None:
    parents = {s for s in own.subjects(SUB_COMPONENT, None) if isinstance(s, URIRef)}
    parts = set(own.objects(None, SUB_COMPONENT))
    roots = sorted((p for p in parents if p not in parts), key=str)
    return roots[0] if roots else None


def _map(own, graph) -> URIRef | None:
    described = Counter(o for o in own.objects(None, DESCRIBED_IN_MAP) if isinstance(o, URIRef))
    if described:
        return min(described, key=lambda m: (-described[m], str(m)))
    classes = set(MAP_CLASSES)
    frontier = list(MAP_CLASSES)
    while frontier:  # the map classes' subclasses, through the file and its imports
        for sub in graph.subjects(RDFS.subClassOf, frontier.pop()):
            if isinstance(sub, URIRef) and sub not in classes:
                classes.add(sub)
                frontier.append(sub)
    maps = sorted({s for s, t in own.subject_objects(RDF.type) if t in classes and isinstance(s, URIRef)}, key=str)
    return maps[0] if maps else None


def _recipe(ontology, strict: bool = True) -> URIRef | None:
    """The file's top recipe: of the recipe classes it defines, the one no
    other of them uses as a step. `strict`: None when there are several
    (knowrob.owl defines seven, as examples: a vocabulary, not a recipe);
    else the first."""
    builder = RecipeBuilder(ontology, Reporter())  # the kind is asked, not compiled: no diagnostics
    own = recipe_classes(builder, None, defined_here(ontology))
    if not own:
        return None
    tops = top_recipes(own, lambda r: recipe_steps(builder, r)) or own
    return None if strict and len(tops) > 1 else tops[0]

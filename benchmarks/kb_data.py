"""Knowledge bases of many entries for benchmarks/kb.py: copies of real files.

Each copy is a real corpus recipe, map or object model whose own names are
made distinct: every IRI in the file's own namespaces gets the copy's number
(`ServeADrink` -> `ServeADrink417`), labels end in it ("serve a drink 417"),
room numbers become it, identifiers are `class.copyN`. So that subclass
reasoning has work to do, each copied recipe class specialises one of 100
task families (`ServingFoodOrDrinkFamily7`), which specialise the original
superclass (`knowrob:ServingFoodOrDrink`); each copy states its family's
edge, as a real upload would state its own classes. knowrob.owl and
roboearth.owl are stored once, as entries.

`write(kb, n)` uploads n copies through the knowledge base's own upload
(one SPARQL UPDATE each, the find index with it), as `recompile kb upload`
would, less the front end's reading of each file.
"""
from __future__ import annotations

import hashlib
import os
from pathlib import Path

from rdflib import RDFS, Graph, Literal, URIRef

from recompile.compiler.diagnostics import Reporter
from recompile.compiler.frontend import load
from recompile.kb import index, sparql
from recompile.kb.store import NewVersion

ROOT = Path(__file__).resolve().parent.parent
CORPUS = Path(os.environ.get("RECOMPILE_CORPUS", ROOT.parent / "shared" / "corpus"))
OWL = CORPUS / "roboearth/re_ontology/owl"
TEMPLATES = [  # (kind, file): recipes, maps and object models, in the mix they come in
    ("recipe", OWL / "serve_drink_new.owl"), ("recipe", OWL / "serve_drink.owl"),
    ("recipe", CORPUS / "knowrob/knowrob_actions/owl/serve_drink.owl"),
    ("recipe", CORPUS / "knowrob@a1773154/knowrob_actions/owl/pancake-making.owl"),
    ("recipe", OWL / "set_a_table.owl"), ("environment", OWL / "ias_hospital_room.owl"),
    ("environment", OWL / "fmi_hospital_room.owl"), ("environment", OWL / "ias_hospital_room_octomap.owl"),
    ("object", OWL / "cabinet_model.owl"), ("object", OWL / "object_model.owl")]
ONTOLOGIES = [CORPUS / "knowrob/ias_knowledge_base/owl/knowrob.owl", OWL / "roboearth.owl"]
FAMILIES = 100
FAMILY = "http://www.roboearth.org/kb/families.owl#"


def _graph(path: Path) -> Graph:
    return load(str(path), [], Reporter()).own


def _own_namespaces(g: Graph) -> set[str]:
    """The namespaces of the IRIs the file gives axioms or facts of its own
    (not knowrob's or roboearth's vocabulary)."""
    shared = ("http://knowrob.org/kb/knowrob.owl#", "http://www.roboearth.org/kb/roboearth.owl#",
              "http://www.w3.org/")
    out = set()
    for s in g.subjects():
        if isinstance(s, URIRef) and not str(s).startswith(shared):
            out.add(str(s).rsplit("#", 1)[0] + "#" if "#" in s else str(s).rsplit("/", 1)[0] + "/")
    return out


def _copy(g: Graph, n: int, own: set[str], roots: set[URIRef]) -> Graph:
    def term(t):
        if isinstance(t, URIRef) and any(str(t).startswith(ns) for ns in own):
            return URIRef(f"{t}{n}")
        return t

    out = Graph()
    for s, p, o in g:
        if p == RDFS.label and isinstance(o, Literal):
            o = Literal(f"{o} {n}")
        elif isinstance(o, Literal) and str(p).endswith("roomNumber"):
            o = Literal(str(n))
        elif p == RDFS.subClassOf and s in roots and isinstance(o, URIRef):
            # the recipe specialises a family that specialises its superclass
            fam = URIRef(f"{FAMILY}{o.rsplit('#', 1)[-1]}Family{n % FAMILIES}")
            out.add((term(s), p, fam))
            out.add((fam, p, o))
            continue
        out.add((term(s), p, term(o)))
    return out


def _new(kind: str, ident: str, g: Graph, description: str) -> NewVersion:
    """What `prepare` makes of a file, made from the copy's graph directly
    (the front end's reading of 10,000 files is not what is measured)."""
    graph, _renamed = sparql.storable(g)
    source = graph.serialize(format="nt").encode("utf-8")
    return NewVersion(kind=kind, id=ident, triples=sparql.triples(graph), source=source,
                      sha256=hashlib.sha256(source).hexdigest(), file_name=f"{ident}.nt", syntax="ntriples",
                      description=description, uploader="bench", uploaded="2026-01-02T03:04:05Z",
                      index=index.index_of(graph))


def write(kb, n: int, start: int = 0) -> None:
    """Upload the vocabularies (when `start` is 0) and copies `start`..`n-1`
    of the templates into the knowledge base `kb` (its real upload)."""
    if start == 0:
        for path in ONTOLOGIES:
            kb.upload(_new("ontology", f"ontology.{path.stem.replace('_', '-')}", _graph(path), path.name))
    templates = []
    for kind, path in TEMPLATES:
        g = _graph(path)
        templates.append((kind, path, g, _own_namespaces(g), set(index.recipe_roots(g))))
    for i in range(start, n):
        kind, path, g, own, roots = templates[i % len(templates)]
        kb.upload(_new(kind, f"{path.stem.replace('_', '-').lower()}.copy{i}", _copy(g, i, own, roots),
                       f"{path.name}, copy {i}"))

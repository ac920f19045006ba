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

`write(store, n)` stores n copies in a pyoxigraph Store in the layout an
upload writes (compiler/kb/layout.py), with the find index (index.py).
"""
from __future__ import annotations

import os
from pathlib import Path

import pyoxigraph as ox
from rdflib import RDFS, Graph, Literal, URIRef

from recompile.compiler.diagnostics import Reporter
from recompile.compiler.frontend import load
from recompile.compiler.kb import index, layout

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
K = layout.KB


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


def _entry(store: ox.Store, kind: str, ident: str, g: Graph, description: str) -> None:
    v = layout.version_graph(kind, ident, 1)
    e = layout.entry_iri(kind, ident)
    store.load(g.serialize(format="nt").encode(), ox.RdfFormat.N_TRIPLES, to_graph=ox.NamedNode(v))
    meta = (f"<{e}> a <{K}Entry> ; <{K}id> {Literal(ident).n3()} ; <{K}kind> {Literal(kind).n3()} ; "
            f"<{K}latest> 1 ; <{K}current> <{v}> .\n"
            f"<{v}> a <{K}Version> ; <{K}entry> <{e}> ; <{K}version> 1 ; <{K}description> {Literal(description).n3()} .")
    store.update(f"INSERT DATA {{ GRAPH <{layout.META}> {{ {meta} }} {index.index_quads(index.index_of(g), v)} }}")


def write(store: ox.Store, n: int) -> None:
    """Store the vocabularies and `n` copies of the templates."""
    for path in ONTOLOGIES:
        _entry(store, "ontology", f"ontology.{path.stem.replace('_', '-')}", _graph(path), path.name)
    templates = []
    for kind, path in TEMPLATES:
        g = _graph(path)
        templates.append((kind, path, g, _own_namespaces(g), set(index.recipe_roots(g))))
    for i in range(n):
        kind, path, g, own, roots = templates[i % len(templates)]
        _entry(store, kind, f"{path.stem.replace('_', '-').lower()}.copy{i}", _copy(g, i, own, roots),
               f"{path.name}, copy {i}")

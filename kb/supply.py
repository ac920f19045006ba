"""What the knowledge base gives a compile.

- **Imports**: an import no folder provides is looked up by ontology IRI
  (`ImportSource`, the front end's `Fetch`); its file is read from the
  store, named `kb/ID@N/FILE` in diagnostics.
- **Matching**: for each requirement the robot lacks, the entries that
  would supply it (`suppliers`): object models that `providesModelFor`
  the object class or a subclass (a recognition model), and entries holding
  an individual of the missing component type or a subclass (a map, as the
  paper's Fig. 6: a requirement on an `EnvironmentMap` met by a stored
  `2DLaserScannerMap`), subclasses known locally or in the store's class
  hierarchy (layout.CLASSES); for the articulation model of a door
  ("articulation": the door's classes, its cabinet's, and their
  superclasses, exactly), object models of one of them whose current
  version states a joint of it (read with compiler/object_model.py): a model
  of the cabinet without its hinge supplies nothing.
- **Downloads** are the driver's (src/recompile/downloads.py look_elsewhere): the suppliers'
  files are written with src/recompile/output.py as `get -o` writes them.

The store is opened for each use and closed after: an embedded store admits
one process at a time, and a compile should hold it no longer than a lookup.
"""
from __future__ import annotations

import os
from dataclasses import dataclass

from rdflib import Graph

from ..compiler.diagnostics import Reporter
from ..compiler.srdl.knowledge import jointed_classes
from . import KBError, open_kb, sparql
from .store import kb_term
from .layout import CLASSES, META

RDF_TYPE = "<http://www.w3.org/1999/02/22-rdf-syntax-ns#type>"
SUBCLASS = "<http://www.w3.org/2000/01/rdf-schema#subClassOf>"


@dataclass(frozen=True)
class Where:
    """How to reach a knowledge base: its location (folder or URL) and patience."""

    location: str | None = None
    wait: float = 10.0
    timeout: float = 10.0

    def open(self):
        return open_kb(self.location, wait=self.wait, timeout=self.timeout, create=False)


@dataclass(frozen=True)
class Supplier:
    """A stored entry that would supply a missing requirement."""

    id: str
    kind: str
    version: int
    provides: str  # the class it supplies an instance or a model of

    def __str__(self) -> str:
        return f"{self.id}@{self.version} ({self.kind})"


def display_name(identifier: str, version: int, file_name: str) -> str:
    """How a stored file is named in diagnostics."""
    return f"kb/{identifier}@{version}/{os.path.basename(file_name) or 'entry'}"


class ImportSource:
    """The front end's `Fetch` over a knowledge base: an ontology IRI -> (name,
    bytes) of the entry that declares it, or None. A store that cannot be
    used is one warning (W0840), then asked no more in this compile."""

    def __init__(self, where: Where, reporter: Reporter):
        self.where, self.reporter = where, reporter
        self.broken = False

    def __call__(self, iri: str) -> tuple[str, bytes] | None:
        if self.broken:
            return None
        try:
            with self.where.open() as kb:
                entry = kb.entry_for_ontology(iri)
                if entry is None:
                    return None
                stored = kb.get(entry.id)
        except KBError as exc:
            self.broken = True
            self.reporter.warning("W0840", f"cannot look up imports in the knowledge base: {exc.message}",
                                  notes=(f"knowledge base: {exc.where or self.where.location}",))
            return None
        v = stored.version
        return display_name(v.id, v.version, v.file_name), stored.source


def _values(classes) -> str:
    return " ".join(sparql.iri(c) for c in sorted(set(classes)))


def _states_joints(kb, identifier: str, classes: set[str]) -> bool:
    """Does the current version of an entry hold an object model of one of
    `classes` that states a joint?"""
    graph = Graph()
    graph.parse(data=kb.graph(identifier), format="nt")
    return any(set(of) & classes for of in jointed_classes(graph).values())


def suppliers(kb, kind: str, classes: tuple[str, ...]) -> list[Supplier]:
    """Current entries that supply one of `classes` (or a subclass, by the
    store's hierarchy): for `kind` "recognition" object models providing a
    model for it; for "articulation" object models of one of `classes`
    itself whose model states a joint; else entries with an individual of
    it. Sorted by id, each once."""
    if not classes:
        return []
    if kind == "articulation":
        rows = kb.select(f"""SELECT DISTINCT ?id ?kind ?n ?want WHERE {{
            VALUES ?want {{ {_values(classes)} }}
            GRAPH {sparql.iri(META)} {{ ?g {kb_term('modelFor')} ?want .
                ?e {kb_term('current')} ?g ; {kb_term('id')} ?id ; {kb_term('kind')} ?kind ; {kb_term('latest')} ?n }}
        }}""")
        found = {}
        for i, k, n, w in sorted({(r["id"], r["kind"], int(r["n"]), r["want"]) for r in rows}):
            found.setdefault(i, Supplier(i, k, n, w))
        return [s for s in found.values() if _states_joints(kb, s.id, set(classes))]
    # The wanted classes and, by the stored hierarchy, their subclasses.
    wanted = f"""{{ VALUES ?want {{ {_values(classes)} }} BIND(?want AS ?c) }} UNION
        {{ VALUES ?want {{ {_values(classes)} }} GRAPH {sparql.iri(CLASSES)} {{ ?c {SUBCLASS}+ ?want }} }}"""
    if kind == "recognition":  # find's index fact: what an object model providesModelFor (index.py)
        has = f"GRAPH {sparql.iri(META)} {{ ?g {kb_term('modelFor')} ?c }}"
    else:
        has = f"GRAPH ?g {{ ?thing {RDF_TYPE} ?c }}"
    rows = kb.select(f"""SELECT DISTINCT ?id ?kind ?n ?want WHERE {{
        {wanted}
        {has}
        GRAPH {sparql.iri(META)} {{ ?e {kb_term('current')} ?g ; {kb_term('id')} ?id ; {kb_term('kind')} ?kind ;
                                      {kb_term('latest')} ?n }}
    }}""")
    found: dict[str, Supplier] = {}
    for i, k, n, w in sorted({(r["id"], r["kind"], int(r["n"]), r["want"]) for r in rows}):
        found.setdefault(i, Supplier(i, k, n, w))  # each entry once, for the first class it supplies
    return list(found.values())

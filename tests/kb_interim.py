"""INTERIM (until kbstore's upload is merged): writes a parsed file into a
pyoxigraph Store as compiler/kb/layout.py lays it out, with find's index."""
from __future__ import annotations

import pyoxigraph as ox
from rdflib import Literal, URIRef

from recompile.compiler.diagnostics import Reporter
from recompile.compiler.frontend import load
from recompile.compiler.kb import index, layout


class InterimStore:
    def __init__(self, path=None):
        self.store = ox.Store(path) if path else ox.Store()

    def select(self, sparql):
        res = self.store.query(sparql)
        names = [v.value for v in res.variables]
        return [{n: (s[n].value if s[n] is not None else None) for n in names} for s in res]

    def upload(self, path, kind, ident, description="", search=()):
        onto = load(str(path), list(search), Reporter())
        g = onto.own
        v = layout.version_graph(kind, ident, 1)
        e = layout.entry_iri(kind, ident)
        nt = g.serialize(format="nt")
        self.store.load(nt.encode(), ox.RdfFormat.N_TRIPLES, to_graph=ox.NamedNode(v))
        K = layout.KB
        meta = (f"<{e}> <{K}id> {Literal(ident).n3()} ; <{K}kind> {Literal(kind).n3()} ; <{K}current> <{v}> .\n"
                f"<{v}> <{K}version> 1 ; <{K}description> {Literal(description).n3()} .")
        self.store.update(f"INSERT DATA {{ GRAPH <{layout.META}> {{ {meta} }} }}")
        self.store.update(f"INSERT DATA {{ {index.index_quads(index.index_of(g), v)} }}")

"""Front end: any input file (Manchester, RDF/XML, Turtle, N-Triples) and its
imports become one rdflib graph in one vocabulary, with source spans.

`load(path, search_path, reporter, cache)` is the only entry point later stages use.
"""
from __future__ import annotations

from ..diagnostics import Reporter
from ..limits import Limits
from .imports import load_closure
from .ontology import Ontology, subjects_of

__all__ = ["Ontology", "load", "subjects_of"]


def load(path: str, search_path: list[str] | tuple[str, ...] = (), reporter: Reporter | None = None,
         cache=None, limits=None, *, also: list[str] | tuple[str, ...] = (), data: bytes | None = None,
         fetch=None) -> Ontology:
    """Read `path` and its imports, and the files `also` (merged in as
    imports are). `data` is the content of `path` when it is no file on disk
    (standard input; `path` is then its name in diagnostics). Reports
    problems to `reporter`; raises `Abort` when the file itself cannot be
    read. With `cache` (an `imports.ImportCache` its owner keeps, e.g.
    `Session.import_cache`), imported files are indexed and parsed once per
    cache. `limits`: the input limits (limits.Limits; its defaults when None).
    `fetch` (imports.Fetch): where an import no folder provides is asked for,
    by ontology IRI (the knowledge base, wired in by the Session)."""
    return load_closure(path, list(search_path), reporter if reporter is not None else Reporter(), cache,
                        limits if limits is not None else Limits(), also=list(also), data=data, fetch=fetch)

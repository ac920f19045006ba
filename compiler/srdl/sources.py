"""Which ontologies the capability knowledge of a match is read from.

mod_srdl's srdl2.pl parses srdl2-action.owl and the robot's file itself; we
do the same, by ontology IRI instead of by path. The knowledge of a match is
the union of:
1. the robot file and everything it imports (its classes and hasCapability);
2. the recipe file and everything it imports, when there is a recipe;
3. the SRDL ontologies srdl2, srdl2-comp, srdl2-cap and srdl2-action, looked
   up by IRI in the robot's folder and then on the `-I` search path, when
   the imports above did not already bring them in;
4. the environment maps a recipe refers to (the ontology of the namespace of
   its map individuals, e.g. map_hospital_room.owl), looked up the same way;
5. always the bundled `ontology/srdl-base.omn`, so a recipe can be matched
   without the corpus.
With a `cache` (a dict the caller keeps: each Session has one,
`session.knowledge_cache`), each file is parsed and extracted once, keyed by
path, size and modification time, together with the diagnostics its reading
reported, which a later read gets again: a cached read looks like a fresh
one. Without one, every read parses.
"""
from __future__ import annotations

import os
from importlib.resources import files
from pathlib import Path

from ..diagnostics import Abort, Reporter
from ..frontend.imports import SearchPath, parse_file
from .knowledge import extract_knowledge
from .model import KB, Knowledge

BUNDLED = Path(str(files("recompile.ontology").joinpath("srdl-base.omn")))
SRDL_ONTOLOGIES = tuple(KB + name for name in ("srdl2.owl", "srdl2-comp.owl", "srdl2-cap.owl", "srdl2-action.owl"))

def _key(path: str) -> tuple:
    st = os.stat(path)
    return (os.path.realpath(path), st.st_size, st.st_mtime_ns)


def file_knowledge(path: str, reporter: Reporter, cache: dict | None = None) -> Knowledge | None:
    """The knowledge of one file (not its imports), or None if it cannot be read."""
    try:
        key = (*_key(path), reporter.verbose)  # verbose reading adds notes
    except OSError:
        return None
    cache = {} if cache is None else cache
    if key not in cache:
        own = Reporter(verbose=reporter.verbose)
        graph, spans = _parse(path, own)
        cache[key] = (None if graph is None else extract_knowledge(graph, spans, path), tuple(own.diagnostics))
    knowledge, diagnostics = cache[key]
    reporter.extend(diagnostics)
    return knowledge


def _parse(path: str, reporter: Reporter):
    try:
        return parse_file(path, reporter)
    except Abort:
        return None, None


def bundled_knowledge(reporter: Reporter, cache: dict | None = None) -> Knowledge:
    k = file_knowledge(str(BUNDLED), reporter, cache)
    if k is None:
        reporter.warning("W0605", f"cannot read the bundled SRDL vocabulary {BUNDLED}; matching without it")
        return Knowledge()
    return k


def search(dirs: list[str]):
    return SearchPath(list(dirs))


def gather(ontologies, search_path: list[str], reporter: Reporter, extra_iris: tuple[str, ...] = (),
           near: str | None = None, cache: dict | None = None) -> Knowledge:
    """The knowledge of loaded `ontologies` (frontend.Ontology values) plus
    the SRDL ontologies, `extra_iris` and the bundled vocabulary."""
    knowledge = Knowledge()
    read: set[str] = set()
    for onto in ontologies:
        knowledge = knowledge.merged(extract_knowledge(onto.graph, onto.spans, onto.path))
        read.update(os.path.realpath(f) for f in onto.files)
    dirs = ([os.path.dirname(os.path.abspath(near))] if near else []) + list(search_path)
    finder = search(dirs)
    for iri in SRDL_ONTOLOGIES + tuple(extra_iris):
        found = finder.find(iri)
        if found is None or os.path.realpath(found) in read:
            continue
        read.add(os.path.realpath(found))
        k = file_knowledge(found, reporter, cache)
        if k is not None:
            knowledge = knowledge.merged(k)
    if os.path.realpath(BUNDLED) not in read:
        knowledge = knowledge.merged(bundled_knowledge(reporter, cache))
    return knowledge

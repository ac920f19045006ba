"""What the knowledge base offers for a robot's gaps, and downloading it.

Matching (matching.py) found gaps; with `--kb` the knowledge base's entries
that would fill each are noted (named in the gap's report), and with
`--download` they are fetched into the download folder, as `recompile kb get
ID -o DIR` writes them, and loaded, to match again with. What was asked,
fetched and loaded is kept in the session's `downloads` (session.py `Downloads`).
"""
from __future__ import annotations

import os
from typing import TYPE_CHECKING

import platformdirs

from .compiler.diagnostics import Abort, Span
from .compiler.frontend import load
from .compiler.srdl.feasibility import wanted
from .compiler.srdl.requirements import map_references
from .kb import KBError
from .kb.maps import choose_map
from .kb.supply import suppliers
from .output import OutputError, write_entry

if TYPE_CHECKING:
    from .compiler.srdl.match import Match
    from .session import Session


def download_dir(session: Session) -> str:
    """Where downloads go: --download-dir, else the user's data folder's recompile/downloads."""
    if session.options.kb.download_dir:
        return session.options.kb.download_dir
    return os.path.join(platformdirs.user_data_dir(), "recompile", "downloads")


def look_elsewhere(session: Session, match: Match) -> bool:
    """Matching found gaps: with --kb, note the knowledge base's entries that
    would fill each (`session.downloads.elsewhere`, named in the report); with
    --download fetch and load them (`session.downloads.supplied`). True when
    that brought new knowledge, to match again with. A knowledge base that
    cannot be asked is warning W0841, and False."""
    if session.kb is None:
        return False
    downloads = session.downloads
    gaps = match.gaps()
    asked = sorted({w for w in map(wanted, gaps) if w is not None} - set(downloads.elsewhere))
    if not asked:
        return False
    # A recipe that names a map's objects needs the semantic map: of the
    # maps the store offers, one (kb/maps.py, as the experiment's find).
    for_maps: dict = {}  # wanted -> the map individuals the recipe names
    for g in gaps:
        if g.need.kind == "map" or g.leaf.kind == "map":
            for_maps.setdefault(wanted(g), set()).update(_named_in_map(session, g.need.subject))
    try:
        with session.kb.open() as kb:
            found = {w: suppliers(kb, *w) for w in asked}
            for w in sorted(set(asked) & set(for_maps)):
                found[w] = _one_map(session, kb, found[w], for_maps[w])
            ids = sorted({s.id for supplies in found.values() for s in supplies} - downloads.downloaded)
            paths = _download(session, kb, ids) if session.options.kb.download and ids else []
    except (KBError, OutputError, OSError) as exc:
        reason = exc.message if isinstance(exc, KBError) else (getattr(exc, "strerror", None) or str(exc))
        session.reporter.warning("W0841", f"cannot look up what the robot lacks in the knowledge base: {reason}",
                                 notes=(f"knowledge base: {session.options.kb.location}",))
        downloads.elsewhere.update({w: () for w in asked})  # asked once
        return False
    downloads.elsewhere.update(found)
    downloads.downloaded.update(ids if paths else ())
    folder = download_dir(session)
    options = session.options.input
    for path in paths:
        session.reporter.note("N0842", f"downloaded {os.path.relpath(path, folder)} from the "
                              f"knowledge base into {folder}", Span(path, 1, 1))
        try:
            downloads.supplied.append(load(path, options.search_path, session.reporter, session.import_cache,
                                           options.limits))
        except Abort:
            continue  # reported; matching goes on without it
    return bool(paths)


def _named_in_map(session: Session, document: str | None) -> list[str]:
    """The individuals of the map `document` that the recipe names (none without a recipe)."""
    if document is None or session.from_xml:
        return []
    return list(map_references(session.matched_recipe).get(document, ()))


def _one_map(session: Session, kb, offered: list, objects) -> list:
    """Of the suppliers of a map, the semantic environment map
    (kb/maps.py choose_map; those posing more of `objects`, the
    recipe's, first), or none when no offered entry is one; the others
    are said in note N0844."""
    if not offered:
        return offered
    choice = choose_map(kb, [s.id for s in offered], sorted(objects))
    if choice.passed_over:
        chosen = f"took {choice.chosen}" if choice.chosen else "no entry is a semantic environment map"
        session.reporter.note("N0844", f"of the maps the knowledge base offers, {chosen}; {choice.note()}",
                              notes=(f"knowledge base: {session.options.kb.location}",))
    return [s for s in offered if s.id == choice.chosen]


def _download(session: Session, kb, identifiers) -> list[str]:
    """Each entry's current version written into the download folder's ID@N/
    as `recompile kb get ID -o DIR` writes it; the paths of the entries' own
    files. An entry naming a file that would leave its folder is W0843 and
    not written."""
    folder = download_dir(session)
    paths = []
    for identifier in identifiers:
        path = write_entry(folder, kb.get(identifier))
        if path is None:
            session.reporter.warning("W0843", f"{identifier} names a file that would leave {folder}: "
                                     "not downloaded", notes=(f"knowledge base: {session.options.kb.location}",))
            continue
        paths.append(path)
    return paths

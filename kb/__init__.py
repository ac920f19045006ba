"""The knowledge base: RoboEarth's shared store of recipes, object models,
environment maps, robot self-models and the ontologies they import, in a
real RDF store behind one interface (store.py's `KnowledgeBase`).

    from recompile.kb import open_kb

    with open_kb("http://127.0.0.1:7878") as kb:      # or a folder, or None: the default
        kb.list(kind="recipe")

- `open_kb(location)`: a folder is the embedded store (embedded.py, a
  pyoxigraph store on disk), an `http(s)://` URL a SPARQL 1.1 server
  (remote.py); None is `$RECOMPILE_KB`, else `default_location()`.
- `prepare(path, reporter, UploadOptions(...))` (prepare.py) reads a file
  into the `NewVersion` that `kb.upload` / `kb.update` store.
- `layout` is the dataset layout every part agrees on; entries.py says how
  kinds and identifiers are found; attachments.py what is attached.
"""
from __future__ import annotations

import re

import os

import platformdirs

from .embedded import EmbeddedKB
from .remote import RemoteKB
from .store import Attachment, Entry, KBError, KnowledgeBase, NewVersion, Stored, Version

__all__ = ["open_kb", "default_location", "is_server", "KnowledgeBase", "KBError", "Entry", "Version",
           "Attachment", "Stored", "NewVersion"]

ENVIRONMENT_VARIABLE = "RECOMPILE_KB"


def default_location() -> str:
    """`$RECOMPILE_KB`, else the user's data folder + `recompile/kb`
    (platformdirs: ~/.local/share/recompile/kb on Linux)."""
    given = os.environ.get(ENVIRONMENT_VARIABLE)
    if given:
        return given

    return os.path.join(platformdirs.user_data_dir(), "recompile", "kb")


_URL = re.compile(r"[A-Za-z][A-Za-z0-9+.-]*://")


def is_server(location: str) -> bool:
    """Does `location` name a server (anything of the form `scheme://`), not
    a folder? A scheme other than http and https is then refused by
    `open_kb` (KBError E0802), and no folder is ever made of it."""
    return _URL.match(location) is not None


def open_kb(location: str | None = None, *, wait: float = 10.0, timeout: float = 10.0,
            create: bool = True) -> KnowledgeBase:
    """The knowledge base at `location`. `wait`: seconds to wait for an
    embedded store another process holds; `timeout`: seconds a server has
    to answer each request; `create`: make an embedded store that is not
    there yet (else KBError E0801). Raises KBError."""
    location = location or default_location()
    if is_server(location):
        return RemoteKB(location, timeout=timeout)

    return EmbeddedKB(location, wait=wait, create=create)

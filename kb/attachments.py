"""Attachments: the binary files an entry carries, and where they may go.

An upload attaches the files given with `--attach` (by their file name)
and the files the entry links to (`linkToCADModel`, `pathToCadModel`,
`linkToRecognitionModel`, `linkToMapFile`, `linkToImageData`,
`linkToImageFile`) when the link is a relative path naming a file beside
the uploaded one (by that path, so the link still resolves beside the file
`get -o DIR` writes). A web URL is left in the graph as it is: recorded,
never fetched. A link to a missing file is warning W0801.

Each attachment is held whole in memory and travels in the one request
that stores its entry (base64, a third larger), so each is limited:
`MAX_SIZE` (16 MiB) unless raised with `--max-attachment-size BYTES`. The
same bound applies to the uploaded file itself.

`safe_name` is the one rule for names, checked on upload and again on
`get -o DIR` (a store is shared: a name could have been written by anyone):
a relative path of plain parts, no `..`, no absolute path, no drive, no NUL
or other control character, no backslash.
"""
from __future__ import annotations

import hashlib
import os
import re
from pathlib import PurePosixPath

from rdflib import Literal, URIRef

from ..compiler.diagnostics import Abort, Reporter, Span
from ..compiler.ir import local_name
from .store import Attachment

MAX_SIZE = 16 * 1024 * 1024
LINKS = frozenset(("linkToCADModel", "pathToCadModel", "linkToRecognitionModel", "linkToMapFile",
                   "linkToImageData", "linkToImageFile"))
_SCHEME = re.compile(r"[A-Za-z][A-Za-z0-9+.\-]*:")


def safe_name(name: str) -> bool:
    """Can `name` be written under a folder without leaving it?"""
    if not name or len(name) > 1024 or re.search(r"[\x00-\x1f\x7f\\]", name):
        return False
    path = PurePosixPath(name)
    if path.is_absolute() or re.match(r"[A-Za-z]:", name):
        return False
    return all(part not in ("", ".", "..") for part in name.split("/"))


def read(path: str, name: str, where: Span, limit: int, reporter: Reporter) -> Attachment:
    """The attachment `name` from the file `path`; E0806 past `limit`,
    E0807 when it cannot be read (both at `where`)."""
    try:
        size = os.path.getsize(path)
        if size > limit:
            reporter.error("E0806", f"{name} has {size:,} bytes, more than {limit:,} (the attachment size limit: "
                           "each is held whole in memory and sent in one request; raise it with "
                           "--max-attachment-size BYTES)", where)
            raise Abort()
        with open(path, "rb") as f:
            data = f.read()
    except OSError as exc:
        reporter.error("E0807", f"cannot read attachment {name}: {exc.strerror or type(exc).__name__}", where)
        raise Abort() from None
    return Attachment(name, hashlib.sha256(data).hexdigest(), len(data), data)


def linked(ontology, folder: str, reporter: Reporter) -> list[tuple[str, str, Span]]:
    """(name, path, span) of every local file the entry links to, beside `folder`."""
    found: dict[str, tuple[str, str, Span]] = {}
    for s, p, o in sorted(ontology.own, key=lambda t: (str(t[0]), str(t[1]), str(t[2]))):
        if local_name(str(p)) not in LINKS or not isinstance(o, (Literal, URIRef)):
            continue
        target = str(o).strip()
        if not target or _SCHEME.match(target):
            continue  # a URL: recorded in the graph, not fetched
        where = ontology.locate(s)
        name = str(PurePosixPath(target))
        path = os.path.join(folder, *name.split("/"))
        if not safe_name(name):
            reporter.warning("W0801", f"{local_name(str(p))} {target!r} is no path beside this file: "
                             "not attached", where)
        elif not os.path.isfile(path):
            reporter.warning("W0801", f"{local_name(str(p))} names {target}, which is not beside this file: "
                             "not attached", where,
                             notes=("attach it with --attach FILE, or put it beside the file",))
        else:
            found.setdefault(name, (name, path, where))
    return [found[n] for n in sorted(found)]

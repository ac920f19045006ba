"""What kind of file a path is, from its first bytes: for the drivers that
choose a reader (a URDF robot, a BT.CPP tree, an ontology) without loading
rdflib or parsing the file."""
from __future__ import annotations

import os
import re


def root_element(path: str) -> str | None:
    """The name of an XML file's root element (`robot` for a URDF, `root` for
    a BT.CPP tree), from its first 4 KB; None when it is no XML or unreadable.
    Only a regular file is looked into: reading a pipe (`recompile <(...)`)
    would take its first bytes from the reader that parses it."""
    if not os.path.isfile(path):
        return None
    try:
        with open(path, encoding="utf-8", errors="replace") as f:
            head = f.read(4096)
    except OSError:
        return None
    return root_of_text(head)


def root_of_text(head: str) -> str | None:
    """The name of the root element of XML text (its first 4 KB are enough);
    None when it is no XML."""
    body = re.sub(r"<\?.*?\?>|<!--.*?-->|<!DOCTYPE[^>]*>", "", head[:4096].lstrip("\ufeff"), flags=re.S).lstrip()
    root = re.match(r"<([A-Za-z_][\w.:-]*)[\s/>]", body)
    return root.group(1) if root else None


def root_of_bytes(data: bytes | None) -> str | None:
    """`root_of_text` of bytes in hand (standard input); None for None."""
    return None if data is None else root_of_text(data[:4096].decode("utf-8", errors="replace"))

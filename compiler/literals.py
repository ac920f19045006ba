"""Numbers read out of the front end's graph: in SI units, located at their literal.

Shared by the readers of maps (semantic_map.py) and object models
(object_model.py). `number` turns a literal into a float in the SI unit of
its quantity (compiler/units.py); `literal_span` finds where a property's
literal is written, for a diagnostic about that one value: the source map
locates subjects only (frontend/sourcemap.py), so the literal is looked for
in the lines of its subject's description, by its property's local name and
its text, and the subject's own place is the answer when it is not found.
"""
from __future__ import annotations

import re

from .diagnostics import Span
from .units import to_si

# How far below its subject a property element is looked for (one subject's description).
_LOOKAHEAD = 200


def number(value, quantity: str) -> float:
    """A literal (or other node) as a float in SI units. ValueError when it
    is not a number; units.UnitError when its unit does not fit `quantity`."""
    from rdflib.term import Literal  # the records' modules (object_model.py) import this one without rdflib

    x = float(value.toPython() if isinstance(value, Literal) else value)
    datatype = value.datatype if isinstance(value, Literal) else None
    return to_si(x, str(datatype) if datatype is not None else None, quantity)


def literal_span(near: Span, prop: str, lexical: str) -> Span:
    """Where `prop` (a property's local name) with the text `lexical` is
    written, at or below `near` (its subject's place); else `near`."""
    if near.line <= 0:
        return near
    try:
        with open(near.path, encoding="utf-8", errors="replace") as f:
            lines = f.read().splitlines()
    except OSError:
        return near
    # `<knowrob:m03 ...>-0.01<` (RDF/XML), `knowrob:m03 "-0.01"^^...` (Turtle), `m03 "-0.01"` (Manchester)
    pattern = re.compile(r"(?<![\w-])" + re.escape(prop) + r"(?![\w-])")
    for no in range(near.line, min(len(lines), near.line + _LOOKAHEAD) + 1):
        text = lines[no - 1]
        m = pattern.search(text)
        if m and lexical in text[m.end():]:
            return Span(near.path, no, _name_start(text, m.start()) + 1)
    return near


def _name_start(text: str, col: int) -> int:
    """The start of the element or prefixed name whose local part starts at `col`."""
    if col > 0 and text[col - 1] == ":":
        col -= 1
        while col > 0 and (text[col - 1].isalnum() or text[col - 1] in "_-."):
            col -= 1
    if col > 0 and text[col - 1] == "<":
        col -= 1
    return col

"""RDF inputs through rdflib: RDF/XML, Turtle, N-Triples, told apart by content.

RoboEarth names every file `.owl` (or `.owl.in`), whatever its syntax, so the
extension says nothing; the first non-blank characters do.
"""
from __future__ import annotations

import re

from rdflib import Graph

from ..diagnostics import Abort, Reporter, Span

_TURTLE_START = re.compile(r"\s*(@prefix|@base|PREFIX\b|BASE\b|<[^>]*>\s*<[^>]*>|_:)", re.I)


def sniff(text: str) -> str:
    """'xml', 'turtle', 'nt' or 'manchester', from the content alone."""
    body = text.lstrip("\ufeff \t\r\n")
    if body.startswith("<?xml") or body.startswith("<!DOCTYPE") or body.startswith("<rdf:RDF") or re.match(r"<[A-Za-z_][\w.-]*:?[\w.-]*[\s>]", body):
        return "xml"
    if _TURTLE_START.match(body):
        # N-Triples is a subset of Turtle; rdflib's turtle parser reads both.
        return "turtle"
    return "manchester"


def parse_rdf(path: str, text: str, fmt: str, reporter: Reporter) -> Graph:
    graph = Graph()
    try:
        graph.parse(data=text, format=fmt, publicID=_public_id(path))
    except Exception as exc:  # rdflib raises many kinds; all are bad input here
        line, col = _position(exc)
        reporter.error("E0001", f"cannot read {fmt.upper()} input: {_message(exc)}", Span(path, line, col))
        raise Abort() from None
    return graph


def _public_id(path: str) -> str:
    import pathlib

    return pathlib.Path(path).resolve().as_uri()


def _position(exc: Exception) -> tuple[int, int]:
    # expat errors carry lineno/offset (offset counts from 0).
    line = getattr(exc, "lineno", None)
    col = getattr(exc, "offset", None)
    inner = getattr(exc, "exception", None) or exc.__cause__ or exc.__context__
    if line is None and inner is not None:
        line = getattr(inner, "lineno", None)
        col = getattr(inner, "offset", None)
    if line is None:
        m = re.search(r"line (\d+)(?:, column (\d+))?", str(exc))
        if m:
            return int(m.group(1)), int(m.group(2) or 0) + 1
        return 1, 1
    return int(line), int(col or 0) + 1


def _message(exc: Exception) -> str:
    text = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
    return re.sub(r"^<[^>]*>:", "", text).strip()

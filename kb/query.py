"""`query`: a user's own SPARQL over the knowledge base, and its answer as text.

A SELECT prints as an aligned table (or the SPARQL 1.1 JSON / CSV results
formats), an ASK as `true` / `false` (or its JSON form), a CONSTRUCT or
DESCRIBE as Turtle. The answer arrives as pyoxigraph's result objects from
either store (the server's JSON and N-Triples are parsed into the same), so
the printing is one code path.

A malformed query is a located error: pyoxigraph says `error at L:C: ...`,
Fuseki `... at line L, column C`; `syntax_error` reads either into a Span of
the query text (its file, or `<query>` for the command-line argument).
"""
from __future__ import annotations

import re

import pyoxigraph as ox

from ..compiler.diagnostics import Span

FORMATS = ("table", "json", "csv")
_AT = (re.compile(r"\bat (\d+):(\d+):\s*(.*)", re.S),
       re.compile(r"(.*?)\s*\bat line (\d+), column (\d+)\.?\s*(.*)", re.S))


def syntax_error(message: str, where: str, text: str) -> tuple[Span, str]:
    """(where in the query, what is wrong) of a parser's message; line and
    column clamped into the text, 1:1 when the message names no place."""
    m = _AT[0].search(message)
    if m:
        line, col, what = int(m[1]), int(m[2]), m[3]
    else:
        m = _AT[1].search(message)
        line, col, what = (int(m[2]), int(m[3]), (m[1] + " " + m[4]).strip()) if m else (1, 1, message)
    lines = text.split("\n") or [""]
    line = min(max(line, 1), len(lines))
    col = min(max(col, 1), len(lines[line - 1]) + 1)
    return Span(where, line, col), _readable(what.strip() or message.strip())


_CHAR_CLASS = re.compile(r"\[[^\[\]]*\.\.=[^\[\]]*\]", re.S)


def _readable(message: str) -> str:
    """A parser's message on one line, its Unicode character ranges (`['A' ..=
    'Z' | ...]`, what a name may go on with) said as "a name character"."""
    names = _CHAR_CLASS.sub("a name character", message)
    parts = list(dict.fromkeys(p.strip() for p in " ".join(names.split()).split(", ")))
    return ", ".join(p for p in parts if p)


def term_text(term) -> str:
    """A value as a table shows it: an IRI's text, a literal's lexical form
    (with `@lang`), `_:id` for a blank node, nothing when unbound."""
    if term is None:
        return ""
    if isinstance(term, ox.BlankNode):
        return f"_:{term.value}"
    if isinstance(term, ox.Literal) and term.language:
        return f"{term.value}@{term.language}"
    return term.value


def table(variables: list[str], rows: list[list[str]]) -> str:
    """An aligned table: a header of `?names`, then one row per solution."""
    head = [f"?{v}" for v in variables]
    # A value's own newlines would break the table's lines: show them escaped.
    cells = [[c.replace("\\", "\\\\").replace("\n", "\\n").replace("\t", "\\t") for c in r] for r in rows]
    widths = [max([len(h)] + [len(r[i]) for r in cells]) for i, h in enumerate(head)]
    out = [head, *cells]
    return "".join("  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip() + "\n" for r in out)


def render(result, fmt: str = "table") -> str:
    """The text of a query's answer (`fmt`: table, json or csv)."""
    if isinstance(result, ox.QueryBoolean):
        if fmt == "json":
            return result.serialize(format=ox.QueryResultsFormat.JSON).decode("utf-8") + "\n"
        return "true\n" if bool(result) else "false\n"
    if isinstance(result, ox.QuerySolutions):
        if fmt == "json":
            return result.serialize(format=ox.QueryResultsFormat.JSON).decode("utf-8") + "\n"
        if fmt == "csv":
            return result.serialize(format=ox.QueryResultsFormat.CSV).decode("utf-8")
        names = [v.value for v in result.variables]
        return table(names, [[term_text(s[n]) for n in names] for s in result])
    # CONSTRUCT / DESCRIBE: sorted, so one answer prints one way.
    triples = sorted(result, key=lambda t: (str(t.subject), str(t.predicate), str(t.object)))
    return ox.serialize(triples, format=ox.RdfFormat.TURTLE).decode("utf-8")

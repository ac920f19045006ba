"""SPARQL text built from values, never from pasted user text.

Every IRI and literal that goes into a query or an update passes through
`iri()` or `literal()` here: a literal's characters are escaped so that no
quote, brace, `;` or newline a user types can end it (SPARQL processes
`\\uXXXX` escapes anywhere in the text, so a backslash is escaped too), and
an IRI with a character SPARQL's IRIREF excludes is refused, not quoted.
`triples()` writes an rdflib graph as the body of a SPARQL template or
INSERT DATA block in this form.
"""
from __future__ import annotations

import re

from urllib.parse import quote

import pyoxigraph
from rdflib import BNode, Graph, Literal, URIRef

XSD = "http://www.w3.org/2001/XMLSchema#"

_ESCAPES = {"\\": "\\\\", '"': '\\"', "\n": "\\n", "\r": "\\r", "\t": "\\t", "\b": "\\b", "\f": "\\f"}
_NEEDS_ESCAPE = re.compile(r'[\\"\x00-\x1f\x7f]')
# IRIREF: no '<>"{}|^`\' and nothing up to the space (SPARQL 1.1, production 139).
_BAD_IRI = re.compile(r'[<>"{}|^`\\\x00-\x20]')
_LANGUAGE = re.compile(r"[a-zA-Z]+(-[a-zA-Z0-9]+)*")
_BNODE = re.compile(r"[^A-Za-z0-9_]")


class UnsafeTerm(ValueError):
    """A term that SPARQL cannot carry as it is (an IRI with a space, a bad language tag)."""


def _escape_char(m: re.Match) -> str:
    ch = m.group(0)
    return _ESCAPES.get(ch) or f"\\u{ord(ch):04X}"


def literal(text: str, datatype: str | None = None, language: str | None = None) -> str:
    """A SPARQL literal with the characters of `text`, whatever they are."""
    body = '"' + _NEEDS_ESCAPE.sub(_escape_char, text) + '"'
    if language:
        if not _LANGUAGE.fullmatch(language):
            raise UnsafeTerm(f"language tag {language!r}")
        return f"{body}@{language}"
    if datatype and datatype != XSD + "string":
        return f"{body}^^{iri(datatype)}"
    return body


def integer(n: int) -> str:
    return literal(str(int(n)), XSD + "integer")


def iri(value: str) -> str:
    """`<value>`, refusing an IRI that would end early or mean something else."""
    if _BAD_IRI.search(value):
        raise UnsafeTerm(f"IRI <{value}> has a character SPARQL does not allow in an IRI")
    return f"<{value}>"


def storable_iri(value: str) -> str:
    """`value` if stores take it as an IRI (RFC 3987, as Oxigraph checks),
    else with every character outside the IRI syntax's own percent-encoded:
    the `.in` templates of the corpus import `file://@SRDL_PACKAGE_PATH@/owl/srdl2.owl`,
    which no SPARQL store accepts as it is. UnsafeTerm when even that fails."""
    for candidate in (value, quote(value, safe=":/?#[]!$&'()*+,;=%-._~")):
        try:
            pyoxigraph.NamedNode(candidate)
        except ValueError:
            continue
        return candidate
    raise UnsafeTerm(f"<{value}> is no IRI")


def storable(graph: Graph) -> tuple[Graph, list[str]]:
    """`graph` with its IRIs made storable (`storable_iri`), and the IRIs that changed."""
    iris = {str(n) for triple in graph for n in triple if isinstance(n, URIRef)}
    iris |= {str(o.datatype) for o in graph.objects() if isinstance(o, Literal) and o.datatype is not None}
    mapping = {i: storable_iri(i) for i in iris}
    changed = {i: URIRef(v) for i, v in mapping.items() if v != i}
    if not changed:
        return graph, []

    def fix(node):
        if isinstance(node, URIRef):
            return changed.get(str(node), node)
        if isinstance(node, Literal) and node.datatype is not None and str(node.datatype) in changed:
            return Literal(str(node), datatype=changed[str(node.datatype)])
        return node

    out = Graph()
    for s, p, o in graph:
        out.add((fix(s), fix(p), fix(o)))
    return out, sorted(changed)


def term(node, bnodes: dict) -> str:
    """An rdflib term; blank nodes are given labels of our own (`bnodes`
    keeps one label per node), since a parser's labels may hold any character."""
    if isinstance(node, URIRef):
        return iri(str(node))
    if isinstance(node, BNode):
        label = bnodes.get(node)
        if label is None:
            label = bnodes[node] = f"_:b{len(bnodes)}"
        return label
    if isinstance(node, Literal):
        return literal(str(node), str(node.datatype) if node.datatype else None, node.language)
    raise UnsafeTerm(f"term {node!r}")


def triples(graph: Graph, bnodes: dict | None = None) -> str:
    """The triples of `graph`, one per line, in a deterministic order."""
    bnodes = {} if bnodes is None else bnodes
    lines = [f"{term(s, bnodes)} {term(p, bnodes)} {term(o, bnodes)} ." for s, p, o in graph]
    lines.sort()
    return "\n".join(lines)

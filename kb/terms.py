"""RDF terms of query results as the Python values `select` returns.

Both stores hand pyoxigraph terms over (the server's JSON results are read
with `pyoxigraph.parse_query_results`), so a row reads the same whichever
store answered: an IRI or a string as str, an integer as int, a decimal or
double as float, a boolean as bool, a blank node as `_:label`, any other
literal (dates, base64) as its lexical form.
"""
from __future__ import annotations

import pyoxigraph

XSD = "http://www.w3.org/2001/XMLSchema#"
_INTEGERS = {XSD + t for t in ("integer", "int", "long", "short", "byte", "nonNegativeInteger",
                                "positiveInteger", "nonPositiveInteger", "negativeInteger",
                                "unsignedInt", "unsignedLong", "unsignedShort", "unsignedByte")}
_FLOATS = {XSD + t for t in ("decimal", "double", "float")}


def python_value(term):
    if isinstance(term, pyoxigraph.NamedNode):
        return term.value
    if isinstance(term, pyoxigraph.BlankNode):
        return f"_:{term.value}"
    if isinstance(term, pyoxigraph.Literal):
        datatype = term.datatype.value
        try:
            if datatype in _INTEGERS:
                return int(term.value)
            if datatype in _FLOATS:
                return float(term.value)
        except ValueError:  # an ill-typed literal: as written
            return term.value
        if datatype == XSD + "boolean":
            return term.value in ("true", "1")
        return term.value
    return str(term)  # an RDF-star triple

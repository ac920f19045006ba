"""The input limits: part of the language recompile reads, not accidents of
its implementation (docs/frontend.md, "Limits").

A knowledge base accepts files from other robots, so every input is bounded
before it can cost more than a few seconds or a few hundred megabytes:

* `max_depth`: how deeply anonymous expressions nest, the same bound in every
  syntax: Manchester class expressions and annotations, RDF/XML node
  elements, Turtle `[ ]` and `( )`. Real recipes nest fewer than ten deep.
* `max_expansion`: the characters that the entities of an XML DOCTYPE may
  expand to in one file, and `max_entity_depth` how deeply entities may refer
  to entities. KnowRob files use entities for namespaces (`&knowrob;`); the
  "billion laughs" expands a kilobyte into gigabytes. Checked before rdflib
  sees the text (expat's own amplification limits are not exposed by
  Python's pyexpat before 3.13).
* `max_import_size`: the bytes of a file pulled in by an import (the input
  itself is what the user asked for).

Each overrun is one located error naming the limit and the option that raises it.
"""
from __future__ import annotations

from dataclasses import dataclass


# The most `--max-depth` may be: rdflib's RDF/XML and Turtle parsers and the
# RDF writers recurse once or more per level, and past about this many levels
# Python's stack (its default recursion limit, which a library does not
# raise: it is the process's) runs out before the bound is reached.
MAX_DEPTH = 200


@dataclass(frozen=True)
class Limits:
    max_depth: int = 100
    max_expansion: int = 1_000_000
    max_entity_depth: int = 8
    max_import_size: int = 64 * 1024 * 1024

    def __post_init__(self):
        """ValueError for a nesting limit outside 1..MAX_DEPTH (the command
        line refuses it first, as a usage error)."""
        if not 1 <= self.max_depth <= MAX_DEPTH:
            raise ValueError(f"max_depth is from 1 to {MAX_DEPTH}, not {self.max_depth}")


class TooDeep(Exception):
    """Nesting beyond `Limits.max_depth`, raised where the parser is (its position)."""

    def __init__(self, line: int, col: int):
        super().__init__(line, col)
        self.line, self.col = line, col


def too_deep_message(limits: Limits) -> str:
    if limits.max_depth >= MAX_DEPTH:
        return f"input nests deeper than {limits.max_depth} levels (the nesting limit, at its maximum)"
    return f"input nests deeper than {limits.max_depth} levels (the nesting limit; raise it with --max-depth N)"

"""Property tests: whatever the input, the Manchester parser reports and
aborts or returns a graph; it never raises anything else (and never hangs,
or these tests would not finish)."""
from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import pytest
from hypothesis import given, settings, strategies as st

from recompile.compiler.diagnostics import Abort, Reporter
from recompile.compiler.frontend.manchester import parse_manchester

pytestmark = pytest.mark.slow  # fuzz campaigns (fixed counts from fixed seeds)

SEED = """Prefix: : <http://example.org/x#>
Prefix: xsd: <http://www.w3.org/2001/XMLSchema#>
Ontology: <http://example.org/x> <http://example.org/x/1>
Import: <http://example.org/other>
Annotations: rdfs:label "x"@en
ObjectProperty: p
    Characteristics: Transitive
    SubPropertyChain: p o inverse (q)
DataProperty: d
    Range: xsd:integer[>= 0, < 150]
Class: A
    Annotations: Annotations: rdfs:comment "n" rdfs:label "A \\"q\\""
    SubClassOf:
        B
        p some (C or not D) and p only {i, j}
        p min 2 C, d value 5, p Self, d exactly 1 xsd:string
    HasKey: p d
    DisjointUnionOf: B, C
Individual: i
    Types: A
    Facts: p j, not d 4, d 1.5e3f
    SameAs: _:k
DisjointClasses: A, B, C
"""

TOKENS = ["Class:", "SubClassOf:", "Individual:", "Facts:", "some", "only", "and", "or", "not", "(", ")", "{", "}",
          "[", "]", ",", "\"", "<", ">", "<http://x/y>", "o", "min", "3", "-1", "1.5", "^^", "@en", "_:b", "#",
          "Annotations:", "inverse", "Self", "value", "xsd:int", "foo:bar", ":", "\n", " ", "Rule:", "Prefix:"]


ROOT = Path(__file__).resolve().parents[2]
# Valid files to mutate: the seed above and the project's own Manchester files.
BUNDLED = [SEED] + [p.read_text() for p in (ROOT / "recipes" / "serve_a_drink.owl",
                                            ROOT / "ontology" / "knowrob-base.omn", ROOT / "ontology" / "srdl-base.omn")]


def _check(text: str) -> None:
    reporter = Reporter()
    try:
        graph, spans = parse_manchester("fuzz.omn", text, reporter)
    except Abort:
        assert reporter.has_errors  # an abort always says why
        for d in reporter.errors():
            assert d.span is not None and d.span.line >= 1 and d.span.col >= 1
        return
    assert not reporter.has_errors
    assert len(graph) >= 0 and isinstance(spans, Mapping)


@settings(max_examples=120)
@given(st.binary(max_size=400))
def test_random_bytes_never_crash(data):
    _check(data.decode("utf-8", errors="replace"))


@settings(max_examples=120)
@given(st.lists(st.sampled_from(TOKENS), max_size=60).map("".join)
       | st.lists(st.sampled_from(TOKENS), max_size=60).map(" ".join))
def test_random_token_soup_never_crashes(text):
    _check(text)


def mutate(draw, text: str) -> str:
    for _ in range(draw(st.integers(1, 4))):
        i = draw(st.integers(0, len(text)))
        j = draw(st.integers(i, min(len(text), i + 20)))
        op = draw(st.sampled_from(["delete", "insert", "replace"]))
        piece = draw(st.sampled_from(TOKENS)) if op != "delete" else ""
        text = text[:i] + piece + (text[j:] if op != "insert" else text[i:])
    return text


@settings(max_examples=120)
@given(st.data())
def test_mutated_valid_files_never_crash(data):
    _check(mutate(data.draw, data.draw(st.sampled_from(BUNDLED))))


@settings(max_examples=60)
@given(data=st.data())
def test_mutated_conformance_files_never_crash(corpus, data):
    texts = [p.read_text() for p in sorted(corpus.glob("manchester/horned-owl/src/ont/owl-manchester/*.omn"))[:6]]
    _check(mutate(data.draw, data.draw(st.sampled_from(texts))))


def test_seed_is_valid():
    graph, _ = parse_manchester("seed.omn", SEED, Reporter())
    assert len(graph) > 50

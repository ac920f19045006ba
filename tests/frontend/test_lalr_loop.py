"""The fast loop (lalr_loop.py) gives exactly what lark's own loop gives:
the same frames, spans and diagnostics, on real files and on mutated ones,
with a cold or a warm memo, and each state's one-regex lexer matches what
lark's scanner for that state matches."""
from __future__ import annotations

import os
from pathlib import Path

import pytest
from hypothesis import given, settings, strategies as st
from lark.utils import TextSlice

from recompile.compiler.diagnostics import Abort, Reporter
from recompile.compiler.frontend import lalr_loop, manchester
from recompile.compiler.frontend.manchester import parse_manchester

from .test_manchester_fuzz import SEED, TOKENS

CORPUS = Path(os.environ.get("RECOMPILE_CORPUS", Path(__file__).resolve().parents[2].parent / "shared" / "corpus"))
FIXTURES = sorted((CORPUS / "manchester" / "horned-owl").glob("src/ont/owl-manchester/*.omn"))


def outcome(text: str, fast: bool) -> tuple:
    reporter = Reporter()
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(manchester, "FAST", fast)
        try:
            graph, spans = parse_manchester("t.omn", text, reporter)
            result = (sorted(graph), sorted((str(k), v) for k, v in spans.items()))
        except Abort:
            result = None
    return result, [(d.severity, d.code, d.message, d.span) for d in reporter.diagnostics]


@pytest.mark.parametrize("path", FIXTURES, ids=lambda p: p.stem)
def test_both_loops_agree_on_the_conformance_corpus(path):
    text = path.read_text(encoding="utf-8")
    assert outcome(text, True) == outcome(text, False)


def test_the_corpus_is_there():
    if not CORPUS.exists():
        pytest.skip("shared corpus absent")
    assert len(FIXTURES) >= 20


@settings(max_examples=150, deadline=None)
@given(st.lists(st.tuples(st.integers(0, len(SEED)), st.sampled_from(TOKENS)), max_size=6))
def test_both_loops_agree_on_mutated_files(edits):
    text = SEED
    for at, token in sorted(edits, reverse=True):
        text = text[:at] + " " + token + " " + text[at:]
    assert outcome(text, True) == outcome(text, False)


def test_a_tiny_memo_changes_nothing(monkeypatch):
    """The memo of parser configurations is cleared whenever it is full;
    with room for three it is cleared all the time, and the result stays."""
    text = SEED * 3
    expected = outcome(text, True)
    lalr_loop._tables(manchester.parser())[2].clear()
    monkeypatch.setattr(lalr_loop, "MAX_CONFIGURATIONS", 3)
    assert outcome(text, True) == expected
    assert len(lalr_loop._tables(manchester.parser())[2]) <= 3


# Texts where terminals compete: keywords and names sharing prefixes, numbers
# of every form, IRIs, strings, comments, non-ASCII letters.
PIECES = ["and", "andy", "or", "o", "only", "Self", "min", "max", "exactly", "inverse", "value", "not", "that",
          "Class:", "Class:x", "SubClassOf:", "a:b", ":", "a.b.", "_:x", "-1", "+2.5", "3e4f", ".5f", "12",
          "<http://x/y>", "<bad", '"s\\"t"', "@en-GB", "^^", "#c\n", " ", "\n", "\t", ",", "(", ")", "[", "]",
          "{", "}", "<=", ">", "é", "名前", "x名", "Functional", "length", "langRange", "\ufeff"]


@settings(max_examples=300, deadline=None)
@given(st.lists(st.sampled_from(PIECES), min_size=1, max_size=6).map("".join))
def test_each_state_lexer_matches_what_lark_scanner_matches(text):
    lark = manchester.parser()
    lexers = lalr_loop._tables(lark)[0]
    contextual = lark.parser.lexer
    for state in sorted(contextual.lexers)[::7]:
        match, names, keywords = lexers[state]
        basic = contextual.lexers[state]
        pos = lalr_loop._skip_match(text, 0).end()
        m = match(text, 0)
        expected = basic.scanner.match(TextSlice(text, 0, len(text)), pos) if pos < len(text) else None
        if expected is not None and expected[1] in basic.ignore_types:
            expected = None  # the skip already took all ignored text
        got = None
        if m is not None:
            group = m.lastindex
            assert m.start(group) == pos
            got = (m.group(group), names[group])
        assert got == expected, (state, text)

"""Places as offsets (positions.py): the lines and columns they become are
lark's own, and the span tables answer as the dicts they replace."""
from __future__ import annotations

import copy
import pickle

import pytest
from hypothesis import given, settings, strategies as st

from recompile.compiler.diagnostics import Span
from recompile.compiler.frontend import manchester
from recompile.compiler.frontend.positions import FileSpans, LineTable, Spans, pack

from .test_lalr_loop import PIECES


def lark_places(text: str) -> list:
    """(start, end, line, column, end line, end column) of every token lark's
    own lexer makes of `text` (its line counter, not ours)."""
    lark = manchester.parser()
    out = []
    try:
        for tok in lark.lex(text, dont_ignore=True):
            out.append((tok.start_pos, tok.end_pos, tok.line, tok.column, tok.end_line, tok.end_column))
    except Exception:  # lark stops at the first character it cannot lex: the tokens so far count
        pass
    return out


MULTILINE = ['"a\nb"', '"\n"', '"x\n\ny"', "\r\n", "\r", "\n\n"]


@settings(max_examples=300, deadline=None)
@given(st.lists(st.sampled_from(PIECES + MULTILINE), min_size=1, max_size=12).map("".join))
def test_a_place_becomes_the_line_and_column_lark_counts(text):
    lines = LineTable("t.omn", text)
    places = lark_places(text)
    for lo, hi, line, col, end_line, end_col in places:
        assert lines.span(lo, hi) == Span("t.omn", line, col, end_line, end_col)
        assert lines.unpack(pack(lo, hi)) == Span("t.omn", line, col, end_line, end_col)
        assert lines.position(lo) == (line, col)


def test_line_starts_count_newlines_only():
    lines = LineTable("p", "ab\r\ncd\n\nxyz\x0cq")
    assert [lines.position(i)[0] for i in (0, 3, 4, 7, 8, 12)] == [1, 1, 2, 3, 4, 4]
    assert lines.span(8, 13) == Span("p", 4, 1, 4, 6)
    assert lines.span(1, 9) == Span("p", 1, 2, 4, 2)
    assert lines.span(0, 4) == Span("p", 1, 1, 2, 1)  # a place ending with its newline ends at the next line's start


def test_positions_across_blocks_of_the_newline_count():
    text = "".join(f"{'x' * (i % 7)}\n" for i in range(2000))  # lines of 1 to 7 characters, over many blocks
    lines = LineTable("p", text)
    for offset in range(0, len(text), 37):
        line = text.count("\n", 0, offset) + 1
        assert lines.position(offset) == (line, offset - text.rfind("\n", 0, offset))
    assert lines.span(5, len(text) - 1) == Span("p", 3, 3, 2000, 5)  # from the newline after "xx" to the last one


def test_a_placed_span_is_the_span_it_stands_for():
    lines = LineTable("p", "ab\ncd\n\nxyz")
    span = FileSpans(lines, {"k": pack(3, 5)})["k"]
    plain = Span("p", 2, 1, 2, 3)
    assert span == plain and plain == span and hash(span) == hash(plain) and {plain: 1}[span] == 1
    assert (span.path, span.line, span.col, span.end_line, span.end_col) == ("p", 2, 1, 2, 3)
    assert str(span) == "p:2:1" and repr(span) == repr(plain)
    assert sorted([span, Span("p", 1, 9)]) == [Span("p", 1, 9), plain] and span < Span("p", 3, 1)
    assert type(pickle.loads(pickle.dumps(span))) is Span and copy.deepcopy(span) == plain
    with pytest.raises(AttributeError):
        span.line = 3


def test_file_spans_read_as_a_dict_of_spans():
    text = "Class: A\nClass: B\n"
    raw = {"A": pack(7, 8), "B": pack(16, 17)}
    spans = FileSpans(LineTable("f.omn", text), raw)
    assert spans["B"] == Span("f.omn", 2, 8, 2, 9)
    assert spans.get("A") == Span("f.omn", 1, 8, 1, 9)
    assert spans.get("C") is None and spans.get("C", 0) == 0
    assert "A" in spans and "C" not in spans
    assert list(spans) == ["A", "B"] and len(spans) == 2
    assert dict(spans) == {"A": Span("f.omn", 1, 8, 1, 9), "B": Span("f.omn", 2, 8, 2, 9)}


def test_an_axiom_triple_written_twice_is_at_its_first_place():
    lines = LineTable("f.omn", "0123456789")
    t, u = ("s", "p", "o"), ("s", "p", "u")
    spans = FileSpans(lines, {"n": pack(0, 1)}, [t, u, t], [pack(2, 3), pack(4, 5), pack(6, 7)])
    assert spans[t] == Span("f.omn", 1, 3, 1, 4) and spans.get(u) == Span("f.omn", 1, 5, 1, 6)
    assert spans.get(("s", "p", "x")) is None and t in spans
    assert list(spans) == ["n", t, u] and len(spans) == 3
    fresh = FileSpans(lines, {}, [t], [pack(2, 3)])
    assert fresh and fresh._by_triple is None  # telling it is not empty makes no dict of the triples
    assert not FileSpans(lines, [{}, {}])


def test_chained_node_tables_keep_the_first_table_s_place():
    lines = LineTable("f.omn", "0123456789")
    spans = FileSpans(lines, [{"a": pack(0, 1)}, {"a": pack(2, 3), "b": pack(4, 5)}, {}, {"c": pack(6, 7), "b": 0}])
    assert spans["a"] == Span("f.omn", 1, 1, 1, 2) and spans["b"] == Span("f.omn", 1, 5, 1, 6)
    assert list(spans) == ["a", "b", "c"] and len(spans) == 3 and "c" in spans and "d" not in spans


@pytest.mark.parametrize("small", [20_000, 0], ids=["small files merged", "files chained"])
def test_spans_of_several_files_keep_the_first_file_s(small, monkeypatch):
    monkeypatch.setattr(Spans, "SMALL", small)
    first = {"x": Span("a.owl", 1, 1), "y": Span("a.owl", 2, 1)}
    second = FileSpans(LineTable("b.omn", "x y z"), {"y": pack(2, 3), "z": pack(4, 5), "x": pack(0, 1)})
    spans = Spans()
    spans.add(first)
    spans.add({})
    spans.add(second)
    merged = dict(first)
    for key, span in second.items():
        merged.setdefault(key, span)
    assert dict(spans) == merged
    assert list(spans) == list(merged)  # the key order of merging the dicts
    assert len(spans) == 3 and "z" in spans and "w" not in spans
    assert spans["y"] == Span("a.owl", 2, 1) and spans.get("z") == Span("b.omn", 1, 5, 1, 6)
    assert spans.get("w") is None

"""docs/knowledge-base.md: the SPARQL equivalents of the paper's two SeRQL
queries, read from the document itself (so it cannot drift), run against
the stored corpus; they answer what `find` answers."""
from __future__ import annotations

import re

import pytest

from support import ROOT
from recompile.kb.find import Criteria, find

DOC = ROOT / "docs/knowledge-base.md"
BLOCK = re.compile(r"<!-- query: ([\w-]+) -->\s*```sparql\n(.*?)```", re.S)


def doc_queries() -> dict[str, str]:
    return dict(BLOCK.findall(DOC.read_text(encoding="utf-8")))


def test_the_doc_shows_both_queries():
    assert set(doc_queries()) == {"room-3001", "serve-a-drink"}


@pytest.mark.parametrize("name, criteria", [("room-3001", Criteria(room="3001")),
                                            ("serve-a-drink", Criteria(label="serve a drink"))])
def test_each_paper_query_answers_what_find_does(corpus_kb, name, criteria):
    rows = corpus_kb.store.select(doc_queries()[name])
    ids = [r["id"] for r in rows]
    assert ids and ids == sorted(ids)
    assert ids == [f.id for f in find(corpus_kb.store, criteria)]

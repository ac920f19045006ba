"""The two-core parse of large Manchester files gives exactly the serial result.

`manchester_split` only switches on above `MIN_SIZE` (1 MB); here the
threshold is lowered so that ordinary files take the forked path, and each
result (triples with their blank node labels, spans, diagnostics) is compared
with the serial parse of the same text.
"""
from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

from recompile.compiler.diagnostics import Abort, Reporter
from recompile.compiler.frontend import manchester_split
from recompile.compiler.frontend.manchester import parse_manchester

ROOT = Path(__file__).resolve().parents[2]
REAL_FORK = manchester_split.fork_part


def _generated_recipe(steps: int) -> str:
    spec = importlib.util.spec_from_file_location("bench_ordering", ROOT / "benchmarks" / "ordering.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.generate(steps)[0]


def _parse(text: str, *, split: bool, monkeypatch) -> tuple:
    monkeypatch.setattr(manchester_split, "MIN_SIZE", 0 if split else 10**12)
    monkeypatch.setattr(manchester_split, "_cores", lambda: 2)
    forks = []

    def counting_fork(*args):
        forks.append(args[2:])
        return REAL_FORK(*args)

    monkeypatch.setattr(manchester_split, "fork_part", counting_fork)
    reporter = Reporter()
    try:
        graph, spans = parse_manchester("input.omn", text, reporter)
        triples = sorted(graph)
    except Abort:
        triples, spans = None, None
    return triples, spans, [(d.severity, d.code, d.message, d.span) for d in reporter.diagnostics], forks


def _same(text: str, monkeypatch) -> list:
    serial = _parse(text, split=False, monkeypatch=monkeypatch)
    forked = _parse(text, split=True, monkeypatch=monkeypatch)
    assert serial[3] == [], "the serial parse must not fork"
    assert forked[0] == serial[0]
    assert forked[1] == serial[1]
    assert forked[2] == serial[2]
    return forked[3]


def test_a_generated_recipe_parses_the_same_on_two_cores(monkeypatch):
    text = _generated_recipe(300)
    forks = _same(text, monkeypatch)
    assert len(forks) == 1, "the split path was not taken"
    graph = _parse(text, split=True, monkeypatch=monkeypatch)[0]
    assert len(graph) > 3000


def test_the_bundled_recipe_parses_the_same_on_two_cores(monkeypatch):
    _same((ROOT / "recipes" / "serve_a_drink.owl").read_text(encoding="utf-8"), monkeypatch)


HEADER = "Prefix: : <http://example.org/s#>\nOntology: <http://example.org/s>\n\n"


def test_a_split_inside_a_multi_line_string_falls_back_to_the_serial_result(monkeypatch):
    # The last third of the file is one long literal whose lines look like frames.
    body = "".join(f"Class: C{i}\n    SubClassOf: D{i}\n" for i in range(40))
    fake_frames = "".join(f"Class: X{i}\n" for i in range(200))
    text = HEADER + body + 'Individual: i\n    Annotations: rdfs:comment "begin\n' + fake_frames + 'end"\n'
    forks = _same(text, monkeypatch)
    assert forks, "the split should have been tried"
    triples = _parse(text, split=True, monkeypatch=monkeypatch)[0]
    assert not any(str(s).endswith("#X3") for s, _, _ in triples)  # X3 is text, not a class


def test_errors_in_either_part_are_reported_exactly_as_serially(monkeypatch):
    good = "".join(f"Class: C{i}\n    SubClassOf: D{i}\n" for i in range(60))
    text = HEADER + good + "Class: Bad1\n    SubClassOf: some and\n" + good.replace("C", "E") + \
        "Class: Bad2\n    SubClassOf: p only\n"
    serial = _parse(text, split=False, monkeypatch=monkeypatch)
    assert serial[0] is None and [d[1] for d in serial[2] if d[0] == "error"] == ["E0101", "E0101"]
    _same(text, monkeypatch)


def test_missing_commas_warn_the_same_on_two_cores(monkeypatch):
    items = "".join(f"Class: C{i}\n    SubClassOf:\n        A{i}\n        B{i}\n" for i in range(50))
    forks = _same(HEADER + items, monkeypatch)
    assert forks


@pytest.mark.parametrize("name", ["and-complex", "annotation-on-equivalent-classes", "happy_person", "punning"])
def test_conformance_fixtures_parse_the_same_on_two_cores(name, corpus, monkeypatch):
    path = corpus / "manchester" / "horned-owl" / "src" / "ont" / "owl-manchester" / f"{name}.omn"
    _same(path.read_text(encoding="utf-8"), monkeypatch)


def _filler(n: int, letter: str = "C") -> str:
    return "".join(f"Class: {letter}{i}\n    SubClassOf: D{i}\n" for i in range(n))


def test_a_declaration_in_the_other_part_decides_object_or_data(monkeypatch):
    # `d` is declared a data property only at the end: the restriction at
    # the start is a data restriction all the same (owl:onDataRange)
    text = HEADER + "Class: A\n    SubClassOf: d min 1 :Foo\n" + _filler(150) + "DataProperty: d\n"
    forks = _same(text, monkeypatch)
    assert forks
    triples = _parse(text, split=True, monkeypatch=monkeypatch)[0]
    assert any(str(p).endswith("#onDataRange") for _, p, _ in triples)


def _parent_mappings(monkeypatch) -> list:
    """Record the parent's calls of `map_part` (the child's are in its own process)."""
    from recompile.compiler.frontend import owl_to_rdf

    calls, real = [], owl_to_rdf.map_part

    def counting(doc, declared, other_kinds=(), *args, **kw):
        calls.append(list(other_kinds))
        return real(doc, declared, other_kinds, *args, **kw)

    monkeypatch.setattr(owl_to_rdf, "map_part", counting)
    return calls


def test_the_parent_maps_its_part_once_when_the_child_s_declarations_decide_nothing(monkeypatch):
    _same(_generated_recipe(40), monkeypatch)
    calls = _parent_mappings(monkeypatch)
    _parse(_generated_recipe(40), split=True, monkeypatch=monkeypatch)
    assert calls == [[]]  # mapped while the child parsed, and kept


def test_a_kind_declared_in_the_child_s_part_has_the_parent_map_its_part_again(monkeypatch):
    # `p` is an object property, declared at the end: its literal value at
    # the start is an error (E0106), reported once, as serially
    text = HEADER + "Individual: a\n    Facts: p 5\n" + _filler(150) + "ObjectProperty: p\n"
    calls = _parent_mappings(monkeypatch)
    forked = _parse(text, split=True, monkeypatch=monkeypatch)
    assert forked[3] and len(calls) == 2 and ("http://example.org/s#p", "ObjectProperty") in calls[1]
    assert [d[1] for d in forked[2]] == ["E0106"]
    assert _parse(text, split=False, monkeypatch=monkeypatch)[2] == forked[2]


def test_an_entity_mentioned_first_and_framed_later_is_located_at_its_frame(monkeypatch):
    text = HEADER + "Class: A\n    SubClassOf: Later\n" + _filler(150) + "Class: Later\n    SubClassOf: Z\n"
    _same(text, monkeypatch)
    spans = _parse(text, split=True, monkeypatch=monkeypatch)[1]
    later = next(k for k in spans if str(k).endswith("#Later"))
    assert spans[later].line == text.count("\n", 0, text.index("Class: Later")) + 1


def test_a_symmetric_axiom_written_in_both_parts_is_one_axiom(monkeypatch):
    text = HEADER + "Class: A\n    DisjointWith: B\n" + _filler(150) + "Class: B\n    DisjointWith: A\n"
    forks = _same(text, monkeypatch)
    assert forks
    triples = _parse(text, split=True, monkeypatch=monkeypatch)[0]
    assert sum(str(p).endswith("#disjointWith") for _, p, _ in triples) == 1


def test_mapping_errors_in_the_child_part_are_reported_as_serially(monkeypatch):
    text = HEADER + "DataProperty: d\n" + _filler(150) + "Individual: i\n    Facts: d j\n" + _filler(5, "E")
    serial = _parse(text, split=False, monkeypatch=monkeypatch)
    assert [d[1] for d in serial[2]] == ["E0106"]
    assert _same(text, monkeypatch)


def _load(path: Path, *, split: bool, monkeypatch):
    from recompile.compiler.frontend import load

    monkeypatch.setattr(manchester_split, "MIN_SIZE", 0 if split else 10**12)
    monkeypatch.setattr(manchester_split, "_cores", lambda: 2)
    onto = load(str(path), [], Reporter())
    graph = onto.graph
    return (set(graph), len(graph), sorted(graph.store.contexts()) == [graph], sorted(onto.own),
            {str(k): v for k, v in onto.spans.items()})


def test_load_indexes_the_parts_as_they_come_into_the_same_merged_graph(tmp_path, monkeypatch):
    # the parent's part goes into the merged graph while the child maps its own
    path = tmp_path / "recipe.omn"
    path.write_text(_generated_recipe(200), encoding="utf-8")
    assert _load(path, split=True, monkeypatch=monkeypatch) == _load(path, split=False, monkeypatch=monkeypatch)


def _counting_index(monkeypatch) -> list:
    """The sizes of the parts handed to the load's indexer, in order."""
    from recompile.compiler.frontend import imports

    sizes, real = [], imports._Indexer.__call__

    def counting(self, triples):
        sizes.append(len(triples))
        return real(self, triples)

    monkeypatch.setattr(imports._Indexer, "__call__", counting)
    return sizes


def test_the_child_s_triples_are_indexed_as_they_come(tmp_path, monkeypatch):
    # the child sends its part every few frames; each message is indexed
    # on arrival, and the graph, contexts, own graph and spans are the serial ones
    monkeypatch.setattr(manchester_split, "CHUNK_FRAMES", 7)
    path = tmp_path / "recipe.omn"
    path.write_text(_generated_recipe(60), encoding="utf-8")
    sizes = _counting_index(monkeypatch)
    forked = _load(path, split=True, monkeypatch=monkeypatch)
    assert len(sizes) > 10  # the parent's part, the child's declarations, then a message every 7 frames
    assert forked == _load(path, split=False, monkeypatch=monkeypatch)


def test_a_symmetric_axiom_found_in_a_later_message_gives_the_serial_graph(tmp_path, monkeypatch):
    # the child's earlier messages are indexed before the repeated axiom
    # shows; what they hold is the serial mapping's too
    monkeypatch.setattr(manchester_split, "CHUNK_FRAMES", 5)
    path = tmp_path / "sym.omn"
    path.write_text(HEADER + "Class: A\n    DisjointWith: B\n" + _filler(150) + _filler(40, "E")
                    + "Class: B\n    DisjointWith: A\n", encoding="utf-8")
    sizes = _counting_index(monkeypatch)
    forked = _load(path, split=True, monkeypatch=monkeypatch)
    assert len(sizes) > 3  # some of the child's part went in before the parts turned out not to fit
    assert forked == _load(path, split=False, monkeypatch=monkeypatch)


def test_parts_that_do_not_fit_after_indexing_still_give_the_serial_graph(tmp_path, monkeypatch):
    # the symmetric axiom in both parts is found only after the parent's part
    # was indexed; the serial triples then go in on top of it
    path = tmp_path / "sym.omn"
    path.write_text(HEADER + "Class: A\n    DisjointWith: B\n" + _filler(150) + "Class: B\n    DisjointWith: A\n",
                    encoding="utf-8")
    assert _load(path, split=True, monkeypatch=monkeypatch) == _load(path, split=False, monkeypatch=monkeypatch)


def test_an_entity_named_in_the_header_and_framed_in_the_child_part_is_located_at_its_frame(monkeypatch):
    head = "Prefix: : <http://example.org/s#>\nOntology: <http://example.org/s>\n    Annotations: rdfs:seeAlso :Late\n\n"
    text = head + _filler(150) + "Class: Late\n    SubClassOf: Z\n"
    _same(text, monkeypatch)
    spans = _parse(text, split=True, monkeypatch=monkeypatch)[1]
    late = next(k for k in spans if str(k).endswith("#Late"))
    assert spans[late].line == text.count("\n", 0, text.index("Class: Late")) + 1

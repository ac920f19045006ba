"""compiler/order.py against naive references, on random DAGs and random graphs."""
from __future__ import annotations

import itertools

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from recompile.compiler import order


def naive_closure(n, edges):
    reach = {(a, b) for a, b in edges}
    changed = True
    while changed:
        changed = False
        for (a, b), (c, d) in itertools.product(list(reach), list(reach)):
            if b == c and (a, d) not in reach:
                reach.add((a, d))
                changed = True
    return reach


def as_pairs(reach):
    return {(a, b) for a, r in enumerate(reach) for b in range(len(reach)) if (r >> b) & 1}


@st.composite
def dags(draw, max_n=9):
    n = draw(st.integers(0, max_n))
    perm = draw(st.permutations(list(range(n))))  # hide the topological order
    pairs = [(i, j) for i in range(n) for j in range(i + 1, n)]
    chosen = draw(st.lists(st.sampled_from(pairs), max_size=20)) if pairs else []
    return n, [(perm[i], perm[j]) for i, j in chosen]


@st.composite
def graphs(draw, max_n=8):
    n = draw(st.integers(1, max_n))
    edges = draw(st.lists(st.tuples(st.integers(0, n - 1), st.integers(0, n - 1)), max_size=20))
    return n, edges


@settings(max_examples=150)
@given(dags())
def test_closure_and_reduction_agree_with_naive(dag):
    n, edges = dag
    reach = order.closure(n, edges)
    assert as_pairs(reach) == naive_closure(n, edges)
    red = order.reduction(n, edges)
    # The reduction keeps the closure and drops every pair implied by others.
    assert naive_closure(n, red) == naive_closure(n, edges)
    for e in red:
        assert e not in naive_closure(n, [f for f in red if f != e])
    assert set(red) | set(order.redundant(n, edges)) == set(edges)
    assert order.cycles(n, edges) == []
    topo = order.topological_order(n, edges)
    pos = {v: i for i, v in enumerate(topo)}
    assert all(pos[a] < pos[b] for a, b in edges)
    poset = order.Poset.of(n, edges)  # the same, analysed once
    assert list(poset.linear) == topo and list(poset.up) == reach
    assert as_pairs(poset.down) == {(b, a) for a, b in naive_closure(n, edges)}
    assert list(poset.covering) == red


@settings(max_examples=150)
@given(graphs())
def test_every_cycle_is_found_and_is_real(graph):
    n, edges = graph
    closed = naive_closure(n, edges)
    cyclic_nodes = {a for a, b in closed if a == b}
    found = order.cycles(n, edges)
    es = set(edges)
    for cyc in found:
        # a real cycle of the input, simple, and as short as any through its nodes
        assert all((cyc[i], cyc[(i + 1) % len(cyc)]) in es for i in range(len(cyc)))
        assert len(set(cyc)) == len(cyc)
        assert cyc[0] == min(cyc)
    covered = {v for cyc in found for v in cyc}
    assert covered <= cyclic_nodes
    assert bool(found) == bool(cyclic_nodes)
    # one cycle per strongly connected component with a cycle
    comps = {frozenset(b for b in range(n) if (a, b) in closed and (b, a) in closed) for a in cyclic_nodes}
    assert len(found) == len(comps)
    assert order.topological_order(n, edges) is None if cyclic_nodes else True


def shortest_cycle_len(n, edges, comp):
    best = None
    for k in range(1, len(comp) + 1):
        for cyc in itertools.permutations(sorted(comp), k):
            if all((cyc[i], cyc[(i + 1) % k]) in set(edges) for i in range(k)):
                return k
    return best


@settings(max_examples=80)
@given(graphs(max_n=6))
def test_cycle_witness_is_shortest_in_its_component(graph):
    n, edges = graph
    closed = naive_closure(n, edges)
    for cyc in order.cycles(n, edges):
        comp = {b for b in range(n) if (cyc[0], b) in closed and (b, cyc[0]) in closed}
        assert len(cyc) == shortest_cycle_len(n, edges, comp)


def has_induced_n(n, edges):
    lt = naive_closure(n, edges)
    inc = lambda x, y: (x, y) not in lt and (y, x) not in lt
    for a, b, c, d in itertools.permutations(range(n), 4):
        if (a, c) in lt and (b, c) in lt and (b, d) in lt and inc(a, b) and inc(a, d) and inc(c, d):
            return True
    return False


@settings(max_examples=150)
@given(dags(max_n=7))
def test_series_parallel_exactly_when_n_free(dag):
    n, edges = dag
    tree = order.series_parallel(n, edges)
    n_present = has_induced_n(n, edges)
    assert (tree is None) == n_present
    witness = order.find_n(n, edges)
    assert (witness is not None) == n_present
    if witness is not None:
        a, b, c, d = witness
        lt = naive_closure(n, edges)
        assert {(a, c), (b, c), (b, d)} <= lt
        assert not {(a, b), (b, a), (a, d), (d, a), (c, d), (d, c)} & lt


@settings(max_examples=200)
@given(dags(max_n=9))
def test_the_decomposition_states_exactly_the_order(dag):
    # Every order, series-parallel or not: the blocks, chains and waits imply
    # every pair of the order and no other (the tree adds no order).
    n, edges = dag
    tree = order.decompose(n, edges)
    assert sorted(tree.steps()) == list(range(n))
    assert tree.pairs() == naive_closure(n, edges)
    topo = order.topological_order(n, edges)

    def check(block):
        if block.kind == "parallel":  # by first step in the canonical linear extension
            firsts = [min(topo.index(v) for v in c.steps()) for c in block.children]
            assert firsts == sorted(firsts)
        if block.kind == "chains":
            assert set(block.orders) == {(a, b) for a, b in order.reduction(n, edges)
                                         if a in block.steps() and b in block.steps()}
            for chain in block.children:
                assert chain.kind == "series" and all(s.kind == "step" for s in chain.children)
                positions = [topo.index(s.step) for s in chain.children]
                assert positions == sorted(positions)
        for c in block.children:
            check(c)

    check(tree)


def test_n_is_the_smallest_non_series_parallel_order():
    # a<c, b<c, b<d: the N itself
    assert order.series_parallel(4, [(0, 2), (1, 2), (1, 3)]) is None
    assert order.find_n(4, [(0, 2), (1, 2), (1, 3)]) == (0, 1, 2, 3)


def test_an_n_decomposes_into_chains_with_one_wait():
    D = order.Decomposition
    assert order.decompose(4, [(0, 2), (1, 2), (1, 3)]) == D("chains", (
        D("series", (D("step", step=0), D("step", step=2, waits=(1,)))),
        D("series", (D("step", step=1), D("step", step=3)))), orders=((0, 2), (1, 2), (1, 3)))


def test_series_parallel_tree_shape():
    # (0 ; (1 || 2) ; 3) || 4
    D = order.Decomposition
    tree = order.series_parallel(5, [(0, 1), (0, 2), (1, 3), (2, 3)])
    assert tree == D("parallel", (
        D("series", (D("step", step=0), D("parallel", (D("step", step=1), D("step", step=2))), D("step", step=3))),
        D("step", step=4)))


def test_parallel_blocks_come_in_canonical_order_not_by_number():
    # 2 < 0, and 1 alone: the canonical linear extension is 1, 2, 0
    tree = order.decompose(3, [(2, 0)])
    assert tree.kind == "parallel" and [c.steps() for c in tree.children] == [[1], [2, 0]]


def test_a_cycle_cannot_be_decomposed():
    with pytest.raises(ValueError):
        order.decompose(2, [(0, 1), (1, 0)])
    assert order.decompose(0, []) == order.Decomposition("series")


def test_knowrob_style_full_closure_reduces_to_a_chain():
    # serve_drink lists all 10 pairs of a 5-step chain
    edges = [(a, b) for a in range(5) for b in range(a + 1, 5)]
    assert order.reduction(5, edges) == [(0, 1), (1, 2), (2, 3), (3, 4)]
    assert len(order.redundant(5, edges)) == 6


def test_large_chain_is_handled_without_recursion_limits():
    n = 10_000
    edges = [(i, i + 1) for i in range(n - 1)] + [(i, i + 2) for i in range(n - 2)]
    assert len(order.reduction(n, edges)) == n - 1
    tree = order.series_parallel(n, edges)
    assert tree.kind == "series" and len(tree.children) == n
    ring = [(i, (i + 1) % 600) for i in range(600)]
    (cyc,) = order.cycles(600, ring)
    assert cyc == list(range(600))

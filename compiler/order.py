"""Strict partial orders on the steps of a recipe, with no OWL in sight.

A recipe's ordering constraints are pairs `(before, after)` over steps
numbered 0..n-1 (the numbering is the caller's: recipes number steps by
sorted IRI, so every result here is deterministic). Sets of steps are Python
ints used as bitsets, so a 10,000-step recipe costs a few thousand big-int
ORs instead of millions of set operations.

What later stages need from an order, and why it lives here:
- `closure` / `reduction`: the KnowRob files list every implied pair, the
  drawing and the behaviour tree want only the covering pairs;
- `cycles`: an ordering with a cycle cannot run; one shortest cycle per
  strongly connected component is the witness users can fix;
- `Poset` / `decompose`: the nesting of an order into series and parallel blocks,
  with "chains" (parallel chains that wait for each other) where a block is
  neither; the plan (compiler/plan.py) maps it onto Sequence/Parallel nodes
  and flag synchronisation (a wait until a flag is set). An order is
  series-parallel (`series_parallel`) iff it has no induced N (a<c, b<c, b<d,
  all other pairs incomparable; `find_n` finds one).
"""
from __future__ import annotations

import heapq
from collections import deque
from dataclasses import dataclass
from typing import Iterable, Sequence

Edge = tuple[int, int]


def successors(n: int, edges: Iterable[Edge]) -> list[list[int]]:
    """Adjacency lists, sorted and without duplicates."""
    succ: list[set[int]] = [set() for _ in range(n)]
    for a, b in edges:
        succ[a].add(b)
    return [sorted(s) for s in succ]


def topological_order(n: int, edges: Iterable[Edge]) -> list[int] | None:
    """Kahn's algorithm, smallest index first among the ready steps (so the
    order is unique for given input); None when there is a cycle."""
    succ = successors(n, edges)
    indeg = [0] * n
    for a in range(n):
        for b in succ[a]:
            indeg[b] += 1
    ready = [i for i in range(n) if indeg[i] == 0]
    heapq.heapify(ready)
    out: list[int] = []
    while ready:
        a = heapq.heappop(ready)
        out.append(a)
        for b in succ[a]:
            indeg[b] -= 1
            if indeg[b] == 0:
                heapq.heappush(ready, b)
    return out if len(out) == n else None


def closure(n: int, edges: Iterable[Edge]) -> list[int]:
    """`reach[i]`: bitset of the steps that must come after step i (strictly).

    Works on any graph (on a cycle every member reaches itself), but is
    linear in the number of edges only for acyclic input, the common case."""
    edges = list(edges)
    succ = successors(n, edges)
    order = topological_order(n, edges)
    if order is not None:
        return _sweep(succ, order)
    reach = [0] * n
    # Cyclic: collapse strongly connected components, then the same sweep.
    comp, members = _scc(n, succ)
    k = len(members)
    csucc: list[set[int]] = [set() for _ in range(k)]
    self_loop = [False] * k
    for a in range(n):
        for b in succ[a]:
            if comp[a] != comp[b]:
                csucc[comp[a]].add(comp[b])
            else:
                self_loop[comp[a]] = True
    mask = [0] * k
    for c, ms in enumerate(members):
        for m in ms:
            mask[c] |= 1 << m
    # Tarjan numbers components in reverse topological order: sinks first.
    creach = [0] * k
    for c in range(k):
        r = mask[c] if (len(members[c]) > 1 or self_loop[c]) else 0
        for d in csucc[c]:
            r |= creach[d] | mask[d]
        creach[c] = r
    for a in range(n):
        reach[a] = creach[comp[a]]
    return reach


def _sweep(succ: Sequence[Sequence[int]], order: Sequence[int]) -> list[int]:
    """The closure of an acyclic graph, given a topological `order` of it."""
    reach = [0] * len(succ)
    for a in reversed(order):
        r = 0
        for b in succ[a]:
            r |= reach[b] | (1 << b)
        reach[a] = r
    return reach


def reduction(n: int, edges: Iterable[Edge]) -> list[Edge]:
    """The covering pairs of an acyclic order: a stated pair (a, b) is kept
    unless b also follows some other successor of a. Sorted."""
    edges = list(edges)
    return _covering(successors(n, edges), closure(n, edges))


def _covering(succ: Sequence[Sequence[int]], reach: list[int]) -> list[Edge]:
    """The covering pairs among the stated ones, given the closure `reach`."""
    out: list[Edge] = []
    for a, after in enumerate(succ):
        covered = 0
        for b in after:
            covered |= reach[b]
        out.extend((a, b) for b in after if b != a and not (covered >> b) & 1)
    return out


def redundant(n: int, edges: Iterable[Edge]) -> list[Edge]:
    """Stated pairs implied by the others (acyclic input), sorted."""
    edges = sorted(set(edges))
    kept = set(reduction(n, edges))
    return [e for e in edges if e not in kept]


def _scc(n: int, succ: Sequence[Sequence[int]]) -> tuple[list[int], list[list[int]]]:
    """Tarjan's algorithm, iterative (recipes can be deep). Components come
    out sinks first; members sorted."""
    index = [-1] * n
    low = [0] * n
    on_stack = [False] * n
    stack: list[int] = []
    comp = [-1] * n
    members: list[list[int]] = []
    counter = 0
    for root in range(n):
        if index[root] != -1:
            continue
        work = [(root, 0)]
        index[root] = low[root] = counter
        counter += 1
        stack.append(root)
        on_stack[root] = True
        while work:
            v, i = work[-1]
            if i < len(succ[v]):
                work[-1] = (v, i + 1)
                w = succ[v][i]
                if index[w] == -1:
                    index[w] = low[w] = counter
                    counter += 1
                    stack.append(w)
                    on_stack[w] = True
                    work.append((w, 0))
                elif on_stack[w]:
                    low[v] = min(low[v], index[w])
                continue
            work.pop()
            if work:
                u = work[-1][0]
                low[u] = min(low[u], low[v])
            if low[v] == index[v]:
                ms = []
                while True:
                    w = stack.pop()
                    on_stack[w] = False
                    comp[w] = len(members)
                    ms.append(w)
                    if w == v:
                        break
                members.append(sorted(ms))
    return comp, members


def cycles(n: int, edges: Iterable[Edge]) -> list[list[int]]:
    """One shortest cycle per strongly connected component that has one,
    as the list of steps [a, b, ..., z] meaning a -> b -> ... -> z -> a.

    Self-loops are cycles of length 1. Within a component the cycle found is
    the shortest through any member, ties going to the smallest start; the
    list starts at its smallest member. Components are listed by that member.
    """
    edges = list(edges)
    if _acyclic(n, edges):  # the common case, found at a fraction of Tarjan's cost
        return []
    succ = successors(n, edges)
    comp, members = _scc(n, succ)
    out: list[list[int]] = []
    for c, ms in enumerate(members):
        if len(ms) == 1:
            v = ms[0]
            if v in succ[v]:
                out.append([v])
            continue
        loops = [v for v in ms if v in succ[v]]
        if loops:
            out.append([loops[0]])
            continue
        best: list[int] | None = None
        for s in ms:  # sorted
            cyc = _shortest_cycle_through(s, succ, comp, c, None if best is None else len(best))
            if cyc is not None and (best is None or len(cyc) < len(best)):
                best = cyc
                if len(best) == 2:
                    break
        assert best is not None
        k = best.index(min(best))
        out.append(best[k:] + best[:k])
    out.sort(key=lambda cyc: cyc[0])
    return out


def _acyclic(n: int, edges: list[Edge]) -> bool:
    """Can every step be taken in some order? Kahn's algorithm, in any
    order, on the edges as given (a repeated edge counts on both sides)."""
    succ: list[list[int]] = [[] for _ in range(n)]
    indeg = [0] * n
    for a, b in edges:
        succ[a].append(b)
        indeg[b] += 1
    ready = [i for i in range(n) if indeg[i] == 0]
    taken = 0
    while ready:
        taken += 1
        for b in succ[ready.pop()]:
            indeg[b] -= 1
            if not indeg[b]:
                ready.append(b)
    return taken == n


def _shortest_cycle_through(s: int, succ, comp, c: int, bound: int | None) -> list[int] | None:
    """BFS from s inside component c back to s; None if none shorter than bound."""
    parent = {s: -1}
    q = deque([(s, 0)])
    while q:
        v, d = q.popleft()
        if bound is not None and d + 1 >= bound:
            return None
        for w in succ[v]:
            if comp[w] != c:
                continue
            if w == s:
                path = [v]
                while parent[path[-1]] != -1:
                    path.append(parent[path[-1]])
                return path[::-1]
            if w not in parent:
                parent[w] = v
                q.append((w, d + 1))
    return None


# --- decomposition -----------------------------------------------------------


@dataclass(frozen=True)
class Decomposition:
    """How an acyclic order nests into sequence and parallel blocks.

    `kind` is one of:
    - "step": one step (`step`); inside a "chains" block, `waits` are the
      steps it must also wait for, besides the one before it in its chain;
    - "series": the children run one after another, in their order;
    - "parallel": the children are unordered, listed by their first step in
      the canonical linear extension (`topological_order`);
    - "chains": a block that is neither (it holds an induced N): its children
      are "series" chains of steps in canonical order; each step starts after
      the step before it in its chain and after its `waits`. `orders` are the
      block's covering pairs, which the chains and waits state exactly.
    """

    kind: str
    children: tuple["Decomposition", ...] = ()
    step: int | None = None
    waits: tuple[int, ...] = ()
    orders: tuple[Edge, ...] = ()

    def steps(self) -> list[int]:
        if self.kind == "step":
            return [self.step]  # type: ignore[list-item]
        return [s for c in self.children for s in c.steps()]

    def pairs(self) -> set[Edge]:
        """The order this decomposition stands for (every implied pair)."""
        if self.kind == "step":
            return set()
        out: set[Edge] = set()
        for c in self.children:
            out |= c.pairs()
        if self.kind == "series":
            for i, a in enumerate(self.children):
                for b in self.children[i + 1:]:
                    out.update((x, y) for x in a.steps() for y in b.steps())
        if self.kind == "chains":
            stated = [(a.step, b.step) for chain in self.children for a, b in zip(chain.children, chain.children[1:])]
            stated += [(w, s.step) for chain in self.children for s in chain.children for w in s.waits]
            members = sorted({v for e in stated for v in e} | set(self.steps()))
            local = {v: i for i, v in enumerate(members)}
            reach = closure(len(members), [(local[a], local[b]) for a, b in stated])
            out |= {(members[i], members[j]) for i, r in enumerate(reach) for j in _bits(r)}
        return out

    def series_parallel(self) -> bool:
        """True when no block of it is "chains"."""
        return self.kind != "chains" and all(c.series_parallel() for c in self.children)


def _bits(mask: int) -> list[int]:
    """The members of a bitset, smallest first (one pass over its binary text,
    not one big-int operation per member: masks can hold thousands of steps)."""
    if mask & (mask - 1) == 0:
        return [mask.bit_length() - 1] if mask else []
    text = bin(mask)[:1:-1]
    out, i = [], text.find("1")
    while i >= 0:
        out.append(i)
        i = text.find("1", i + 1)
    return out


def components(nodes: int, adjacent) -> list[int]:
    """Connected components (as bitsets) of the graph on `nodes` whose
    neighbourhoods are `adjacent(v) & nodes`; sorted by smallest member."""
    comps = []
    rest = nodes
    while rest:
        start = rest & -rest
        comp = start
        frontier = start
        while frontier:
            nxt = 0
            for v in _bits(frontier):
                nxt |= adjacent(v)
            nxt &= rest & ~comp
            comp |= nxt
            frontier = nxt
        comps.append(comp)
        rest &= ~comp
    return comps


@dataclass(frozen=True)
class Poset:
    """An acyclic order on steps 0..n-1, analysed once: `linear` its canonical
    linear extension (`topological_order`), `up[i]` / `down[i]` the bitsets
    of the steps strictly after / before step i, `covering` its covering
    pairs (sorted)."""

    n: int
    linear: tuple[int, ...]
    up: tuple[int, ...]
    down: tuple[int, ...]
    covering: tuple[Edge, ...]

    @classmethod
    def of(cls, n: int, edges: Iterable[Edge]) -> "Poset":
        """Raises ValueError on a cycle."""
        edges = list(edges)
        linear = topological_order(n, edges)
        if linear is None:
            raise ValueError("order has a cycle")
        succ = successors(n, edges)
        up = _sweep(succ, linear)
        down = _sweep(successors(n, [(b, a) for a, b in edges]), linear[::-1])  # the reversed order's closure
        return cls(n, tuple(linear), tuple(up), tuple(down), tuple(_covering(succ, up)))

    def decompose(self) -> Decomposition:
        """Parallel where the comparability graph falls apart, series where
        the incomparability graph does, chains where neither does (see
        `Decomposition`). An empty order is an empty series."""
        if self.n == 0:
            return Decomposition("series")
        return _Decomposer(self).block((1 << self.n) - 1)


def decompose(n: int, edges: Iterable[Edge]) -> Decomposition:
    """`Poset.of(n, edges).decompose()`. Raises ValueError on a cycle."""
    return Poset.of(n, edges).decompose()


def series_parallel(n: int, edges: Iterable[Edge]) -> Decomposition | None:
    """`decompose`, or None when the order is not series-parallel (it holds
    an induced N; `find_n` names one). Raises ValueError on a cycle."""
    tree = decompose(n, edges)
    return tree if tree.series_parallel() else None


class _Decomposer:
    def __init__(self, order: Poset):
        self.up, self.down = order.up, order.down
        self.comparable = [u | d for u, d in zip(order.up, order.down)]
        self.pos = [0] * order.n
        for p, i in enumerate(order.linear):
            self.pos[i] = p
        self.covering: list[list[int]] = [[] for _ in range(order.n)]  # immediate predecessors
        for a, b in order.covering:
            self.covering[b].append(a)

    def first(self, mask: int) -> int:
        return min(self.pos[v] for v in _bits(mask))

    def block(self, nodes: int) -> Decomposition:
        # Recursion depth is the nesting depth of the decomposition, not n: a
        # chain of 10,000 steps is one series node with 10,000 leaves.
        if nodes & (nodes - 1) == 0:
            return Decomposition("step", step=nodes.bit_length() - 1)
        parts = components(nodes, lambda v: self.comparable[v])
        if len(parts) > 1:
            parts.sort(key=self.first)
            return Decomposition("parallel", tuple(self.block(p) for p in parts))
        parts = components(nodes, lambda v: nodes & ~self.comparable[v] & ~(1 << v))
        if len(parts) > 1:
            # Series parts are totally ordered: sort by how many steps precede.
            parts.sort(key=lambda p: (self.down[(p & -p).bit_length() - 1] & nodes).bit_count())
            kids: list[Decomposition] = []
            for p in parts:
                k = self.block(p)
                kids.extend(k.children if k.kind == "series" else (k,))
            return Decomposition("series", tuple(kids))
        return self.chains(nodes)

    def chains(self, nodes: int) -> Decomposition:
        """Chains along the canonical order; each step waits for its immediate
        predecessors other than the one before it in its chain."""
        chains: list[list[Decomposition]] = []
        tail_of: dict[int, int] = {}  # step -> chain whose last step it is
        orders: list[Edge] = []
        for v in sorted(_bits(nodes), key=lambda v: self.pos[v]):
            # Blocks are modules of the order, so its covering pairs inside a
            # block are the block's own.
            immediate = sorted((u for u in self.covering[v] if (nodes >> u) & 1), key=lambda u: self.pos[u])
            orders.extend((u, v) for u in immediate)
            via = next((u for u in immediate if u in tail_of), None)
            if via is None:
                chains.append([])
                c = len(chains) - 1
            else:
                c = tail_of.pop(via)
            chains[c].append(Decomposition("step", step=v, waits=tuple(u for u in immediate if u != via)))
            tail_of[v] = c
        return Decomposition("chains", tuple(Decomposition("series", tuple(c)) for c in chains), orders=tuple(orders))


def find_n(n: int, edges: Iterable[Edge]) -> tuple[int, int, int, int] | None:
    """An induced N (a, b, c, d): a<c, b<c, b<d, and a||b, a||d, c||d.
    The lexicographically smallest (b, c, a, d); None for series-parallel
    orders. Acyclic input only."""
    edges = list(edges)
    up = closure(n, edges)
    down = closure(n, [(b, a) for a, b in edges])
    every = (1 << n) - 1

    def incomparable(v: int) -> int:
        return every & ~(up[v] | down[v]) & ~(1 << v)

    for b in range(n):
        for c in _bits(up[b]):
            a_set = down[c] & incomparable(b)
            d_set = up[b] & incomparable(c)
            if not a_set or not d_set:
                continue
            for a in _bits(a_set):
                ds = d_set & incomparable(a)
                if ds:
                    d = (ds & -ds).bit_length() - 1
                    return a, b, c, d
    return None

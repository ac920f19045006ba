"""Benchmark of the behaviour-tree compiler and its leaves; prints markdown tables.

    python3 benchmarks/bt.py            # full run (10 .. 10,000 steps)
    python3 benchmarks/bt.py --quick    # up to 1,000 steps

1. Compile time (IR -> plan -> py_trees tree), after loading, for recipes of
   10 to 10,000 steps in three shapes: a chain; a random sparse order with
   random resources (serialisation and non-series-parallel blocks happen);
   and wide parallel blocks. Target: 10,000 steps under 1 s.
2. Tick overhead: a compiled 1,000-leaf tree (10 parallel chains of 100
   steps) run to the end on the dry-run backend, against a hand-built
   py_trees tree of the same shape whose leaves do the minimum a leaf must
   (start an activity, poll it). Target: within 1.2x of hand-built.
"""
from __future__ import annotations

import gc
import random
import sys
import time


import py_trees  # noqa: E402
from py_trees.common import ParallelPolicy, Status  # noqa: E402

from recompile.compiler.diagnostics import Reporter  # noqa: E402
from recompile.compiler.backend import PrimitiveRequest  # noqa: E402
from recompile.compiler.emit.bt import build_tree, tree_of  # noqa: E402
from recompile.compiler.emit.leaves import bind  # noqa: E402
from recompile.compiler.ir import Designator, Ordering, Recipe, Step  # noqa: E402
from recompile.compiler.plan import plan_recipe  # noqa: E402
from recompile.runtime.dryrun import DryRunBackend  # noqa: E402

K = "http://knowrob.org/kb/knowrob.owl#"
B = "http://example.org/bench.owl#"
KINDS = [
    ((K + "Waiting",), ()),
    ((K + "Reaching",), (Designator(K + "toLocation", "individual", B + "pose"),)),
    ((K + "Translation-LocationChange",), (Designator(K + "toLocation", "individual", B + "spot"),)),
    ((K + "OpeningAGripper",), (Designator(K + "deviceUsed", "individual", B + "leftGripper"),)),
    ((K + "OpeningAGripper",), (Designator(K + "deviceUsed", "individual", B + "rightGripper"),)),
]


def make_recipe(n: int, shape: str, seed: int = 1) -> Recipe:
    rnd = random.Random(seed)
    names = [f"s{i:05d}" for i in range(n)]
    pairs: list[tuple[int, int]] = []
    kinds = [KINDS[0]] * n
    if shape == "chain":
        pairs = [(i, i + 1) for i in range(n - 1)]
    elif shape == "random":
        kinds = [rnd.choice(KINDS) for _ in range(n)]
        for j in range(1, n):  # each step after up to two earlier ones, mostly nearby
            for _ in range(rnd.randint(0, 2)):
                pairs.append((max(0, j - rnd.randint(1, 20)), j))
    elif shape == "wide":  # blocks of 10 unordered steps, one block after another
        for j in range(10, n):
            if j % 10 == 0:
                pairs.extend((j - 10 + k, j + k) for k in range(10) if j + k < n)
    steps = tuple(Step(B + nm, nm, None, kinds[i][0], kinds[i][0] + (K + "Action",), kinds[i][1])
                  for i, nm in enumerate(names))
    orderings = tuple(Ordering(B + names[a], B + names[b], B + f"o{k}") for k, (a, b) in enumerate(sorted(set(pairs))))
    return Recipe(B + f"R{n}{shape}", f"R{n}{shape}", None, (K + "Action",), (K + "Action",), steps, orderings)


def best_of(fn, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        gc.collect()  # start clean: garbage of the previous size is not this one's cost
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


def compile_table(sizes) -> list[str]:
    rows = ["| steps | shape | plan (s) | py_trees (s) | total (s) |", "|---:|---|---:|---:|---:|"]
    for n in sizes:
        for shape in ("chain", "random", "wide"):
            r = make_recipe(n, shape)
            repeat = 3 if n <= 1000 else 1
            plan_t = best_of(lambda: plan_recipe(r, Reporter()), repeat)
            plan = plan_recipe(r, Reporter())
            tree_t = best_of(lambda: tree_of(plan), repeat)
            rows.append(f"| {n:,} | {shape} | {plan_t:.3f} | {tree_t:.3f} | {plan_t + tree_t:.3f} |")
    return rows


class HandLeaf(py_trees.behaviour.Behaviour):
    """The least a primitive leaf can do: start in initialise, poll in update."""

    def __init__(self, name: str, backend):
        super().__init__(name)
        self.backend = backend
        self.request = PrimitiveRequest("wait", name)

    def initialise(self):
        self.activity = self.backend.start(self.request)

    def update(self):
        s = self.activity.poll()
        return Status.RUNNING if s == "running" else Status.SUCCESS if s == "success" else Status.FAILURE


def chains_recipe(chains: int, length: int) -> Recipe:
    names = [[f"c{c:02d}s{i:03d}" for i in range(length)] for c in range(chains)]
    # Each step has a designator, so the compiled leaves read the blackboard.
    duration = (Designator(K + "duration", "literal", "1"),)
    steps = tuple(Step(B + nm, nm, None, (K + "Waiting",), (K + "Waiting", K + "Action"), duration)
                  for row in names for nm in row)
    orderings = tuple(Ordering(B + row[i], B + row[i + 1], B + f"o{row[i]}")
                      for row in names for i in range(length - 1))
    return Recipe(B + "Chains", "Chains", None, (), (), tuple(sorted(steps, key=lambda s: s.iri)), orderings)


def run_to_end(tree, backend) -> int:
    ticks = 0
    while True:
        tree.tick()
        ticks += 1
        if tree.root.status is not Status.RUNNING:
            return ticks
        backend.advance()


def tick_table(chains: int = 10, length: int = 100, repeat: int = 9) -> list[str]:
    recipe = chains_recipe(chains, length)

    def compiled():
        tree = build_tree(recipe, Reporter())
        backend = DryRunBackend(default=1)
        bind(tree.root, backend)
        return tree, backend

    def hand():
        backend = DryRunBackend(default=1)
        seqs = [py_trees.composites.Sequence(f"chain{c}", memory=True,
                                             children=[HandLeaf(f"c{c:02d}s{i:03d}", backend) for i in range(length)])
                for c in range(chains)]
        root = py_trees.composites.Parallel("Chains", policy=ParallelPolicy.SuccessOnAll(), children=seqs)
        return py_trees.trees.BehaviourTree(root), backend

    results = {"hand-built": (float("inf"), 0), "compiled": (float("inf"), 0)}
    for _ in range(repeat):  # interleaved, best of each: the machine's noise hits both alike
        for label, make in (("hand-built", hand), ("compiled", compiled)):
            tree, backend = make()
            gc.collect()
            t = time.perf_counter()
            ticks = run_to_end(tree, backend)
            results[label] = (min(results[label][0], time.perf_counter() - t), ticks)
    base = results["hand-built"][0]
    rows = ["| tree | leaves | ticks | run (s) | per tick (ms) | vs hand-built |", "|---|---:|---:|---:|---:|---:|"]
    for label, (t, ticks) in results.items():
        rows.append(f"| {label} | {chains * length:,} | {ticks} | {t:.3f} | {1000 * t / ticks:.3f} | {t / base:.2f}x |")
    return rows


def main(argv: list[str]) -> None:
    sizes = [10, 100, 1000] if "--quick" in argv else [10, 100, 1000, 10000]
    print("### Compile time (after loading)\n")
    print("\n".join(compile_table(sizes)))
    print("\n### Tick overhead on the dry-run backend\n")
    print("\n".join(tick_table()))


if __name__ == "__main__":
    main(sys.argv[1:])

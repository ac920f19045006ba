"""Benchmark: load + extraction + checks of generated recipes.

Recipes of 10, 100, 1,000 and 10,000 steps with about 5 ordering constraints
per step (random forward pairs, fixed seed, so a DAG with many implied
pairs), written as Manchester files importing the bundled KnowRob base.
Prints a markdown table; the "growth" columns are the growth of a time
relative to the previous size divided by the n log n growth (<= 1 means no
worse than n log n), for the total and for extraction + checks alone (the
recipe stages; load is the Manchester front end).

    python3 benchmarks/ordering.py [--sizes 10,100,1000,10000] [--repeat 3]
"""
from __future__ import annotations

import argparse
import math
import random
import sys
import tempfile
import time
from pathlib import Path


from recompile.compiler.checks import check_recipe  # noqa: E402
from recompile.compiler.diagnostics import Reporter  # noqa: E402
from recompile.compiler.extract import extract_recipe  # noqa: E402
from recompile.compiler.frontend import load  # noqa: E402


def generate(n: int, per_step: int = 5, seed: int = 0) -> str:
    rng = random.Random(seed)
    pairs: set[tuple[int, int]] = set()
    for a in range(n - 1):
        for _ in range(per_step):
            # mostly near neighbours (real recipes are long chains with local
            # parallelism), sometimes far ones
            span = 1 + int(rng.expovariate(1 / 8))
            b = min(n - 1, a + span)
            pairs.add((a, b))
    out = ["Prefix: : <http://example.org/bench#>\n",
           "Prefix: knowrob: <http://knowrob.org/kb/knowrob.owl#>\n",
           "Ontology: <http://example.org/bench>\n",
           "    Import: <http://knowrob.org/kb/knowrob.owl>\n\n",
           "Class: :Bench\n    SubClassOf:\n        knowrob:Action"]
    out += [f",\n        knowrob:subAction some :S{i}" for i in range(n)]
    ordered = sorted(pairs)
    out += [f",\n        knowrob:orderingConstraints value :O{k}" for k in range(len(ordered))]
    out.append("\n\n")
    for k, (a, b) in enumerate(ordered):
        out.append(f"Individual: :O{k}\n    Types: knowrob:PartialOrdering-Strict\n"
                   f"    Facts: knowrob:occursBeforeInOrdering :S{a}, knowrob:occursAfterInOrdering :S{b}\n\n")
    for i in range(n):
        out.append(f"Class: :S{i}\n    SubClassOf: knowrob:Reaching, knowrob:toLocation value :p{i}\n\n")
    return "".join(out), len(ordered)


def measure(path: str) -> tuple[float, float, float]:
    rep = Reporter()
    t0 = time.perf_counter()
    onto = load(path, [], rep)
    t1 = time.perf_counter()
    recipe = extract_recipe(onto, rep)
    t2 = time.perf_counter()
    check_recipe(recipe, onto, rep)
    t3 = time.perf_counter()
    assert not rep.has_errors, rep.render()
    return t1 - t0, t2 - t1, t3 - t2


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="10,100,1000,10000")
    ap.add_argument("--repeat", type=int, default=3, help="best of N runs, per stage")
    args = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for n in (int(s) for s in args.sizes.split(",")):
            text, m = generate(n)
            path = Path(tmp) / f"bench{n}.omn"
            path.write_text(text)
            runs = [measure(str(path)) for _ in range(args.repeat)]
            best = [min(column) for column in zip(*runs)]  # each stage's best run
            rows.append((n, m, len(text.splitlines()), *best))
    print("| steps | constraints | lines | load (s) | extract (s) | checks (s) | extract+checks (s) | total (s) "
          "| growth/n log n (total) | growth/n log n (extract+checks) |")
    print("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    prev = None
    for n, m, lines, load_s, ext_s, chk_s in rows:
        total, recipe = load_s + ext_s + chk_s, ext_s + chk_s
        ratios = ["", ""]
        if prev is not None:
            pn, pt, pr = prev
            nlogn = (n * math.log(n)) / (pn * math.log(pn))
            ratios = [f"{(total / pt) / nlogn:.2f}", f"{(recipe / pr) / nlogn:.2f}"]
        print(f"| {n:,} | {m:,} | {lines:,} | {load_s:.3f} | {ext_s:.3f} | {chk_s:.3f} | {recipe:.3f} | {total:.3f} "
              f"| {ratios[0]} | {ratios[1]} |")
        prev = (n, total, recipe)


if __name__ == "__main__":
    main()

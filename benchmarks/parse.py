"""Manchester parsing speed: ours (lark's LALR parser + the OWL -> RDF mapping)
side by side with py-horned-owl (a Rust parser) on the same generated files,
in the same run. Prints a markdown table.

    python3 benchmarks/parse.py [--sizes 100K,1M] [--depth 2000] [--repeat 3]

Each file is a RoboEarth-like ontology (recipes with subAction/ordering
restrictions, ordering individuals with facts, annotated classes, data
properties with facets) grown to the target size. A last row is one class
expression nested `--depth` deep (`p some (p some (... B))`): ours reports
it as E0108 (too deep to translate), located, rather than a result.
Times are the best of `--repeat` runs; ours includes building the parser
(lark's grammar cache) and the rdflib graph, theirs building horned-owl's
ontology (it does not produce RDF).
"""
from __future__ import annotations

import argparse
import gc
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from recompile.compiler.diagnostics import Abort, Reporter
from recompile.compiler.frontend.manchester import parse_manchester, parser

HEADER = """Prefix: : <http://knowrob.org/kb/bench.owl#>
Prefix: knowrob: <http://knowrob.org/kb/knowrob.owl#>
Prefix: xsd: <http://www.w3.org/2001/XMLSchema#>
Prefix: rdfs: <http://www.w3.org/2000/01/rdf-schema#>
Prefix: owl: <http://www.w3.org/2002/07/owl#>

Ontology: <http://knowrob.org/kb/bench.owl>

ObjectProperty: knowrob:subAction
ObjectProperty: knowrob:orderingConstraints
ObjectProperty: knowrob:occursBeforeInOrdering
ObjectProperty: knowrob:occursAfterInOrdering
ObjectProperty: knowrob:objectActedOn
DataProperty: knowrob:widthOfObject
AnnotationProperty: rdfs:comment

"""

RECIPE = """Class: :Recipe{n}
    Annotations:
        rdfs:comment "Recipe number {n}, with \\"quotes\\""@en
    SubClassOf:
        knowrob:Action,
        knowrob:subAction some :Grasp{n},
        knowrob:subAction some (:Reach{n} and (knowrob:objectActedOn some :Bottle{n})),
        knowrob:subAction only (:Grasp{n} or :Reach{n}),
        knowrob:orderingConstraints value :Order{n},
        knowrob:widthOfObject some xsd:decimal[>= 0.0, < 2.5]

Individual: :Order{n}
    Types:
        knowrob:PartialOrdering-Strict
    Facts:
        knowrob:occursBeforeInOrdering :Grasp{n},
        knowrob:occursAfterInOrdering :Reach{n}

Class: :Grasp{n}
    SubClassOf:
        knowrob:Action

"""


def generate(size: int) -> str:
    parts = [HEADER]
    total, n = len(HEADER), 0
    while total < size:
        chunk = RECIPE.replace("{n}", str(n))
        parts.append(chunk)
        total += len(chunk)
        n += 1
    return "".join(parts)


def best(fn, repeat: int) -> float:
    """Best of `repeat` runs, each starting with no garbage left from the last
    (a 10 MB graph freed by the collector inside the next run would be
    charged to it)."""
    times = []
    for _ in range(repeat):
        gc.collect()
        t = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - t)
        del result
    gc.collect()
    return min(times)


_THEIRS = """
import sys, time, pyhornedowl
times = []
for _ in range(int(sys.argv[2])):
    t = time.perf_counter()
    pyhornedowl.open_ontology(sys.argv[1], "omn")
    times.append(time.perf_counter() - t)
print(min(times))
"""


def theirs(path: str, repeat: int) -> float:
    """py-horned-owl's best time, measured in a child process: on deep
    nesting it overflows its stack and the process dies (NaN then)."""
    run = subprocess.run([sys.executable, "-c", _THEIRS, path, str(repeat)], capture_output=True, text=True)
    return float(run.stdout) if run.returncode == 0 and run.stdout.strip() else float("nan")


def nested(depth: int) -> str:
    """One class expression `depth` restrictions deep."""
    return (HEADER + "Class: :Nested\n    SubClassOf:\n        " + "knowrob:subAction some (" * depth + ":Grasp"
            + ")" * depth + "\n")


def parse_size(text: str) -> int:
    text = text.upper().rstrip("B")
    scale = {"K": 10**3, "M": 10**6}.get(text[-1], 1)
    return int(float(text.rstrip("KM")) * scale)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sizes", default="100K,1M")
    ap.add_argument("--depth", type=int, default=2000, help="nesting of the last row (0: no such row)")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    try:
        import pyhornedowl
    except ImportError:
        pyhornedowl = None
    load = os.getloadavg()
    t = time.perf_counter()
    parser()
    build = time.perf_counter() - t
    rows = []
    cases = [(label, generate(parse_size(label))) for label in args.sizes.split(",")]
    if args.depth:
        cases.append((f"nested {args.depth}", nested(args.depth)))
    with tempfile.TemporaryDirectory() as tmp:
        for i, (label, text) in enumerate(cases):
            path = os.path.join(tmp, f"bench-{i}.omn")
            Path(path).write_text(text, encoding="utf-8")
            # small files are quick and noisy: more runs
            repeat = args.repeat if len(text) > 200_000 else max(args.repeat, 10)

            def ours():
                reporter = Reporter()
                try:
                    graph, _ = parse_manchester(path, text, reporter)
                except Abort:  # the nested row: one located error
                    assert [d.code for d in reporter.diagnostics] == ["E0108"], reporter.render()
                    return None
                assert not reporter.diagnostics, reporter.render()
                return graph

            result = ours()
            triples = len(result) if result is not None else 0
            gc.collect()
            t_ours = best(ours, repeat)
            t_theirs = theirs(path, repeat) if pyhornedowl is not None else float("nan")
            rows.append((label, len(text), triples, t_ours, t_theirs))
    print(f"grammar load (lark cache): {build * 1000:.0f} ms; load average before/after: "
          f"{load[0]:.1f}/{os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs\n")
    print("| size | bytes | triples | ours (s) | py-horned-owl (s) | ratio | ours MB/s | ours µs/KB |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    for label, size, triples, a, b in rows:
        theirs_text, ratio = (f"{b:.4f}", f"{a / b:.1f}x") if b == b else ("failed", "-")  # NaN: it crashed
        print(f"| {label} | {size} | {triples} | {a:.3f} | {theirs_text} | {ratio} | {size / a / 1e6:.2f} "
              f"| {a / size * 1e9:.0f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

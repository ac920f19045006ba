"""Whole-process compile and convert times: `recompile FILE ...` as a user runs it.

    python3 benchmarks/compile.py [--runs 7] [--against "COMMAND PREFIX"]

Each row starts fresh Python processes (`python3 -m recompile.cli ...`, the
same code as the `recompile` script), so interpreter start-up, imports,
parsing the file and its imports, and the emitter are all included. Times on
these machines swing with load, so every figure is also given as a ratio to
`python3 -c "import rdflib"` measured in the same run, and with `--against`
the runs alternate with another build of recompile given as a command prefix
(e.g. `--against "env PYTHONPATH=../old python3 -m compiler.cli"` for a
checkout of a commit before the namespaced package), reported as ours / theirs.
Prints a markdown table of medians.
"""
from __future__ import annotations

import argparse
import os
import shlex
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CORPUS = Path(os.environ.get("RECOMPILE_CORPUS", ROOT.parent / "shared" / "corpus"))
KNOWROB = str(CORPUS / "knowrob/ias_knowledge_base/owl/knowrob.owl")
SERVE = str(CORPUS / "knowrob/knowrob_actions/owl/serve_drink.owl")

CASES = [
    ("recipes/serve_a_drink.owl (the tree)", ["recipes/serve_a_drink.owl"]),
    ("serve_a_drink.owl --emit manchester", ["recipes/serve_a_drink.owl", "--emit", "manchester"]),
    ("serve_a_drink.owl --run --dry-run (body and grasps checked first)",
     ["recipes/serve_a_drink.owl", "--run", "--dry-run"]),
    ("serve_a_drink.owl --run (the simulation, the bundled room)", ["recipes/serve_a_drink.owl", "--run"]),
    ("serve_a_drink.owl --robot recompile_mm.owl --emit requirements",
     ["recipes/serve_a_drink.owl", "--robot", "runtime/robots/recompile_mm.owl", "--emit", "requirements"]),
    ("corpus serve_drink.owl --emit turtle (imports knowrob.owl)", [SERVE, "-I", str(CORPUS), "--emit", "turtle"]),
    ("corpus knowrob.owl (370 KB) --emit manchester", [KNOWROB, "--emit", "manchester"]),
    ("corpus knowrob.owl (370 KB) --emit turtle", [KNOWROB, "--emit", "turtle"]),
]
FLOOR = [sys.executable, "-c", "import rdflib"]


def timed(cmd: list[str]) -> float:
    start = time.perf_counter()
    subprocess.run(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - start


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=7)
    ap.add_argument("--against", metavar="PREFIX", help="another recompile, as a command prefix, run alternately")
    opts = ap.parse_args()
    ours = [sys.executable, "-m", "recompile.cli"]
    theirs = shlex.split(opts.against) if opts.against else None
    floor = []
    head = "| command | ours (s) | ours / import rdflib |"
    rule = "|---|---:|---:|"
    if theirs:
        head += " theirs (s) | ours / theirs |"
        rule += "---:|---:|"
    print(head + "\n" + rule)
    for label, args in CASES:
        if any(a.startswith(str(CORPUS)) for a in args) and not CORPUS.is_dir():
            print(f"| {label} | (no corpus) | |")
            continue
        timed(ours + args)  # warm the OS file cache and lark's grammar cache
        if theirs:
            timed(theirs + args)
        mine, other = [], []
        for _ in range(opts.runs):  # alternate, so load swings hit both sides alike
            floor.append(timed(FLOOR))
            mine.append(timed(ours + args))
            if theirs:
                other.append(timed(theirs + args))
        m, f = statistics.median(mine), statistics.median(floor)
        row = f"| {label} | {m:.3f} | {m / f:.2f}x |"
        if theirs:
            o = statistics.median(other)
            row += f" {o:.3f} | {m / o:.2f} |"
        print(row)
    print(f"\n`python3 -c 'import rdflib'`: median {statistics.median(floor):.3f} s over {len(floor)} runs")


if __name__ == "__main__":
    main()

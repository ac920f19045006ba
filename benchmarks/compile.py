"""Whole-process compile and convert times: `recompile FILE ...` as a user runs it.

    python3 benchmarks/compile.py [--runs 7]

Each row starts a fresh Python process (`python3 -m recompile.cli ...`, the
same code as the `recompile` script) and reports the median wall time of
`--runs` runs, so interpreter start-up, imports, parsing the file and its
imports, and the emitter are all included. The target is the first row:
compiling the bundled recipe in under 0.5 s. Prints a markdown table.
"""
from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CORPUS = Path(os.environ.get("RECOMPILE_CORPUS", ROOT.parent / "shared" / "corpus"))

CASES = [
    ("compile recipes/serve_a_drink.owl (bundled base vocabulary)", ["recipes/serve_a_drink.owl"]),
    ("serve_a_drink.owl --emit manchester", ["recipes/serve_a_drink.owl", "--emit", "manchester"]),
    ("corpus serve_drink.owl --emit turtle (imports knowrob.owl)",
     [str(CORPUS / "knowrob/knowrob_actions/owl/serve_drink.owl"), "-I", str(CORPUS), "--emit", "turtle"]),
    ("corpus serve_drink.owl --emit manchester",
     [str(CORPUS / "knowrob/knowrob_actions/owl/serve_drink.owl"), "-I", str(CORPUS), "--emit", "manchester"]),
    ("corpus knowrob.owl (370 KB) --emit manchester",
     [str(CORPUS / "knowrob/ias_knowledge_base/owl/knowrob.owl"), "--emit", "manchester"]),
    ("corpus knowrob.owl --emit rdfxml",
     [str(CORPUS / "knowrob/ias_knowledge_base/owl/knowrob.owl"), "--emit", "rdfxml"]),
    ("python3 -c 'import rdflib' (floor)", None),
]


def run(args: list[str] | None) -> tuple[float, int]:
    cmd = [sys.executable, "-m", "recompile.cli", *args] if args is not None else [sys.executable, "-c", "import rdflib"]
    start = time.perf_counter()
    done = subprocess.run(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - start, done.returncode


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=7)
    opts = ap.parse_args()
    print("| command | median wall (s) | min (s) | exit |\n|---|---:|---:|---:|")
    for label, args in CASES:
        if args is not None and any(a.startswith(str(CORPUS)) for a in args) and not CORPUS.is_dir():
            print(f"| {label} | (no corpus) | | |")
            continue
        run(args)  # warm the OS file cache and lark's grammar cache
        times, status = [], 0
        for _ in range(opts.runs):
            t, status = run(args)
            times.append(t)
        print(f"| {label} | {statistics.median(times):.3f} | {min(times):.3f} | {status} |")


if __name__ == "__main__":
    main()

"""The test suite's own time, by tier: what a developer waits for.

    python3 benchmarks/suite.py [--tier quick|no-corpus|corpus-hidden|full ...]

Each tier is one `python3 -m pytest` process in the checkout, timed whole
(collection included), with its closing line (passed / skipped / deselected):

- quick: `-m "not slow"`, the tier to run while working on the code;
- no-corpus: `-m "not corpus and not slow"` with the corpus hidden, what `.ci/run`
  runs first as a clone without ../shared would;
- corpus-hidden: `-m corpus` with the corpus hidden: every corpus test collected
  and skipped;
- full: the README's test command.

The targets are a full suite under 8 minutes and a quick tier under 2 minutes
on this project's 2-core machine; the tests themselves never measure time.
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

TIERS = {
    "quick": (["-m", "not slow"], False),
    "no-corpus": (["-m", "not corpus and not slow"], True),
    "corpus-hidden": (["-m", "corpus"], True),
    "full": ([], False),
}


def run_tier(name: str) -> tuple[float, str, int]:
    """(wall seconds, the closing line, exit status) of one tier."""
    args, hide = TIERS[name]
    env = dict(os.environ)
    with tempfile.TemporaryDirectory() as tmp:
        if hide:
            env["RECOMPILE_CORPUS"] = str(Path(tmp) / "no-corpus")
        started = time.perf_counter()
        proc = subprocess.run([sys.executable, "-m", "pytest", "-p", "no:cacheprovider", "-rN", *args],
                              cwd=ROOT, env=env, capture_output=True, text=True)
        wall = time.perf_counter() - started
    lines = [line for line in proc.stdout.splitlines() if line.strip()]
    return wall, (lines[-1].strip("= ") if lines else "(no output)"), proc.returncode


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--tier", action="append", choices=sorted(TIERS), help="the tiers to time (default: all)")
    tiers = parser.parse_args().tier or list(TIERS)
    print("| tier | wall s | closing line | status |")
    print("|---|---:|---|---:|")
    for name in tiers:
        wall, closing, status = run_tier(name)
        print(f"| {name} | {wall:.0f} | {closing} | {status} |", flush=True)


if __name__ == "__main__":
    main()

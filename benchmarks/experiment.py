"""The paper's experiment, timed: `recompile experiment` on a fresh knowledge base, N times.

    python3 benchmarks/experiment.py [--runs 3] [--corpus ../shared/corpus] [--server] [--perturbed 10]

Each run is the whole scenario in this process (src/recompile/experiment/):
seeding the store with what other robots shared, then each robot's turn
(find, match and download, the simulated run, learning and the upload).
Reported: the median wall seconds of each phase per robot, the simulated
seconds, and the whole run's wall time, against the target (the whole
experiment under 3 minutes wall on a 2-core machine). `--server` runs it
against a real `oxigraph serve` on 127.0.0.1 (started here, stopped after)
instead of an embedded store. `--perturbed N` then runs it under N seeded
perturbations (runtime/perturbation.py: seeds 1..N, each robot's start 2 cm
and 2 degrees off, the downloaded hinge 1 cm and 2 degrees off, 1 mm of
handle noise) and reports each robot's success rate over the seeds and its
simulated and wall time per turn (median, min, max).
"""
from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))

from recompile.experiment import ExperimentOptions, run_experiment  # noqa: E402
from recompile.experiment.report import PHASES  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--corpus", default=str(ROOT.parent / "shared" / "corpus"))
    ap.add_argument("--server", action="store_true", help="against oxigraph serve on 127.0.0.1")
    ap.add_argument("--perturbed", type=int, default=0, metavar="N", help="then N seeded perturbed runs")
    args = ap.parse_args()
    walls, outcomes = [], []
    for _ in range(args.runs):
        with tempfile.TemporaryDirectory() as tmp:
            proc = None
            location = str(Path(tmp) / "kb")
            if args.server:
                from kb_support import start_server

                proc, location = start_server(Path(tmp) / "served")
            try:
                t = time.perf_counter()
                status, done = run_experiment(ExperimentOptions(kb=location, corpus=args.corpus), lambda line: None)
                walls.append(time.perf_counter() - t)
            finally:
                if proc is not None:
                    proc.terminate()
                    proc.wait()
        if status != 0:
            sys.exit(f"the experiment failed: {[o.result for o in done]}")
        outcomes.append(done)
    store = "oxigraph serve" if args.server else "embedded"
    print(f"recompile experiment, {args.runs} runs on a fresh {store} store each (medians, seconds)\n")
    print("| robot | room | " + " | ".join(PHASES) + " | turn | simulated |")
    print("|---|---|" + "---:|" * (len(PHASES) + 2))
    for k, robot in enumerate(o.robot for o in outcomes[0]):
        turns = [run[k] for run in outcomes]
        phases = [statistics.median(t.times.get(p, 0.0) for t in turns) for p in PHASES]
        print(f"| {robot.name} | {robot.room} | " + " | ".join(f"{v:.1f}" for v in phases) +
              f" | {statistics.median(t.times['total'] for t in turns):.1f} | "
              f"{statistics.median(t.simulated for t in turns):.1f} |")
    wall = statistics.median(walls)
    print(f"\nwhole experiment (seeding included): {wall:.1f} s wall, median of {args.runs} "
          f"(min {min(walls):.1f}, max {max(walls):.1f}); target under 180 s: {'met' if wall < 180 else 'missed'}")
    if args.perturbed:
        perturbed(args.perturbed, args.corpus)


def perturbed(n: int, corpus: str) -> None:
    """The experiment under seeds 1..n: per robot, the seeds it served the drink in, and its times."""
    from recompile.runtime.perturbation import Perturbation

    turns: dict[str, list] = {}
    failures = []
    for seed in range(1, n + 1):
        with tempfile.TemporaryDirectory() as tmp:
            _, done = run_experiment(ExperimentOptions(kb=str(Path(tmp) / "kb"), corpus=corpus,
                                                       perturbation=Perturbation(seed)), lambda line: None)
        for o in done:
            turns.setdefault(o.robot.name, []).append(o)
            if not o.success:
                failures.append(f"seed {seed}, {o.robot.name}: {o.result}")
    print(f"\nunder {n} seeded perturbations (seeds 1-{n}: start 2 cm / 2 deg, hinge 1 cm / 2 deg, "
          "1 mm handle noise)\n")
    print("| robot | served | simulated s (median, min-max) | turn wall s (median, min-max) |")
    print("|---|---:|---:|---:|")
    for name, outs in turns.items():
        sim = [o.simulated for o in outs]
        wall = [o.times.get("total", 0.0) for o in outs]
        print(f"| {name} | {sum(o.success for o in outs)} of {len(outs)} | {statistics.median(sim):.1f} "
              f"({min(sim):.1f}-{max(sim):.1f}) | {statistics.median(wall):.1f} ({min(wall):.1f}-{max(wall):.1f}) |")
    for line in failures:
        print(line)


if __name__ == "__main__":
    main()

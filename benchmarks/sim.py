"""Benchmark of the simulation: real-time factor of whole runs and the time of every planner call.

    python3 benchmarks/sim.py            # 3 repetitions of each run
    python3 benchmarks/sim.py --quick    # 1 repetition

1. `recompile recipes/serve_a_drink.owl --run` (bundled hospital room) and the
   corpus's `serve_drink.owl` on the corpus's `map_hospital_room.owl`, run
   in-process: simulated seconds, wall seconds of the tick loop and the
   real-time factor (simulated per wall second; target >= 20 on 2 cores);
   and the whole command as a fresh process, imports and compilation
   included (target < 30 s).
2. Every placo IK solve, ruckig trajectory computation and casadi base
   placement made during the serve-a-drink run (SimBackend.stats):
   count, median, 95th percentile and maximum, in milliseconds.
Median over the repetitions; timings vary with the machine's load.
"""
from __future__ import annotations

import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

from recompile.runtime.sim.backend import SimBackend  # noqa: E402

CORPUS = ROOT.parent / "shared" / "corpus"
RECIPE = ROOT / "recipes" / "serve_a_drink.owl"


def run_in_process(*argv):
    """(status, simulated s, tick-loop wall s, planner stats) of one `recompile ... --run`."""
    import contextlib
    import io

    from recompile.cli import main

    captured = {}
    original = SimBackend.close

    def close(self):
        if self.client >= 0:
            captured["time"], captured["stats"] = self.time, list(self.stats)
        original(self)

    SimBackend.close = close
    out = io.StringIO()
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(io.StringIO()):
            status = main(list(argv))
    finally:
        SimBackend.close = original
    last = out.getvalue().splitlines()[-1]
    # The summary ends "... 32.2 s simulated, 1.3 s wall (real-time factor 24.8)"; the factor is
    # printed from unrounded times, so the tick loop's wall time is recovered from it.
    sim = captured.get("time", 0.0)
    factor = float(last.rsplit("real-time factor ", 1)[1].rstrip(")")) if "real-time factor" in last else 0.0
    wall = sim / factor if factor > 0 else float("nan")
    return status, sim, wall, captured.get("stats", []), last


def process_wall(*argv) -> float:
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "recompile.cli", *argv], cwd=ROOT, capture_output=True, check=False)
    return time.perf_counter() - t0


def ms(values):
    values = sorted(values)
    if not values:
        return "-", "-", "-"
    p95 = values[min(len(values) - 1, int(round(0.95 * (len(values) - 1))))]
    return f"{statistics.median(values) * 1000:.2f}", f"{p95 * 1000:.2f}", f"{values[-1] * 1000:.2f}"


def main() -> None:
    reps = 1 if "--quick" in sys.argv else 3
    runs = [("serve_a_drink.owl (bundled room)", (str(RECIPE), "--run"))]
    if CORPUS.is_dir():
        owl = CORPUS / "roboearth" / "re_ontology" / "owl"
        runs.append(("corpus serve_drink.owl on map_hospital_room.owl",
                     (str(CORPUS / "knowrob" / "knowrob_actions" / "owl" / "serve_drink.owl"), "--run",
                      "--world", str(owl / "map_hospital_room.owl"), "-I", str(owl),
                      "-I", str(CORPUS / "knowrob" / "ias_knowledge_base" / "owl"))))

    print("## Whole runs\n")
    print("| run | result | simulated (s) | tick loop wall (s) | real-time factor | whole command wall (s) |")
    print("|---|---|---:|---:|---:|---:|")
    serve_stats = None
    for name, argv in runs:
        results = [run_in_process(*argv) for _ in range(reps)]
        walls = [process_wall(*argv) for _ in range(reps)]
        status, sim, _, stats, _ = results[0]
        wall = statistics.median(r[2] for r in results)
        factor = statistics.median(r[1] / r[2] for r in results if r[2] > 0)
        print(f"| {name} | {'success' if status == 0 else 'FAILED'} | {sim:.1f} | {wall:.2f} | {factor:.1f} | "
              f"{statistics.median(walls):.1f} |")
        if serve_stats is None:
            serve_stats = stats
    print("\nTargets: real-time factor >= 20; whole command < 30 s.\n")

    print("## Planner calls during the serve-a-drink run\n")
    print("| planner | calls | median (ms) | p95 (ms) | max (ms) |")
    print("|---|---:|---:|---:|---:|")
    for kind, label in (("ik", "placo IK solve"), ("trajectory", "ruckig trajectory"),
                        ("placement", "casadi base placement")):
        values = [t for k, t in serve_stats if k == kind]
        med, p95, mx = ms(values)
        print(f"| {label} | {len(values)} | {med} | {p95} | {mx} |")


if __name__ == "__main__":
    main()

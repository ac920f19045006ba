"""Benchmark of the simulation: real-time factor of whole runs and the time of every planner call.

    python3 benchmarks/sim.py            # 3 repetitions of each run
    python3 benchmarks/sim.py --quick    # 1 repetition

1. `recompile recipes/serve_a_drink.owl --run` (bundled hospital room), the
   same with `--record run.gif`, and the corpus's `serve_drink.owl` (which
   runs in the corpus's `map_hospital_room.owl`, the map of its objects), run
   in-process: simulated seconds, wall seconds of the tick loop and the
   real-time factor (simulated per wall second; target >= 20 on 2 cores),
   that factor as a ratio to the robot-only factor measured in the same
   benchmark (the robot alone on an empty floor, one control period = the
   backend's physics substeps: what the machine allows at best, so the ratio
   is comparable across machines and loads); the wall time of the whole
   in-process command (compilation, run, pictures written) and, for the
   recording, its ratio to the plain run's (target <= 2); and the whole
   command as a fresh process, imports and compilation included (target < 30 s).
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


def command_wall(*argv) -> float:
    """Wall seconds of one in-process `recompile ...` (compilation, run, pictures)."""
    import contextlib
    import io

    from recompile.cli import main

    t0 = time.perf_counter()
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        main(list(argv))
    return time.perf_counter() - t0


def robot_only_factor(periods: int = 600) -> float:
    """Simulated per wall second of the robot alone on an empty floor, stepped as the backend steps."""
    import pybullet as p

    from recompile.runtime.sim.backend import DT, SUBSTEPS
    from recompile.runtime.sim.robot import SimRobot

    client = p.connect(p.DIRECT)
    try:
        p.setPhysicsEngineParameter(fixedTimeStep=DT / SUBSTEPS, numSolverIterations=20, physicsClientId=client)
        p.setGravity(0, 0, -9.81, physicsClientId=client)
        p.createMultiBody(0, p.createCollisionShape(p.GEOM_PLANE, physicsClientId=client), physicsClientId=client)
        robot = SimRobot(client)
        t0 = time.perf_counter()
        for _ in range(periods):
            robot.step_control()
            for _ in range(SUBSTEPS):
                p.stepSimulation(physicsClientId=client)
        return periods * DT / (time.perf_counter() - t0)
    finally:
        p.disconnect(client)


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
    import tempfile

    gif = str(Path(tempfile.mkdtemp()) / "run.gif")
    runs = [("serve_a_drink.owl (bundled room)", (str(RECIPE), "--run")),
            ("serve_a_drink.owl --record run.gif", (str(RECIPE), "--run", "--record", gif))]
    if CORPUS.is_dir():
        runs.append(("corpus serve_drink.owl (in map_hospital_room.owl)",
                     (str(CORPUS / "knowrob" / "knowrob_actions" / "owl" / "serve_drink.owl"), "--run",
                      "-I", str(CORPUS))))

    robot_only = statistics.median(robot_only_factor() for _ in range(reps))
    print("## Whole runs\n")
    print(f"robot-only real-time factor: {robot_only:.0f}\n")
    print("| run | result | simulated (s) | tick loop wall (s) | real-time factor | ratio to robot-only | "
          "command wall in-process (s) | ratio to plain run | whole command wall (s) |")
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|")
    serve_stats, plain = None, None
    for name, argv in runs:
        results = [run_in_process(*argv) for _ in range(reps)]
        commands = [command_wall(*argv) for _ in range(reps)]
        walls = [process_wall(*argv) for _ in range(reps)]
        status, sim, _, stats, _ = results[0]
        wall = statistics.median(r[2] for r in results)
        factor = statistics.median(r[1] / r[2] for r in results if r[2] > 0)
        command = statistics.median(commands)
        plain = command if plain is None else plain
        ratio = f"{command / plain:.2f}" if "--record" in argv else "-"
        print(f"| {name} | {'success' if status == 0 else 'FAILED'} | {sim:.1f} | {wall:.2f} | {factor:.1f} | "
              f"{factor / robot_only:.3f} | {command:.2f} | {ratio} | {statistics.median(walls):.1f} |")
        if serve_stats is None:
            serve_stats = stats
    print("\nTargets: real-time factor >= 20; recording <= 2x the plain run; whole command < 30 s.\n")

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

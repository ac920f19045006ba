"""Motion library timings: IK solve, trajectory computation, base placement, robot physics.

Prints a markdown table (median and 95th percentile wall time per call over
fixed, deterministic inputs). Run: `python3 benchmarks/motion.py`.
The serve-a-drink run needs IK and trajectories in a few ms and placement
well under a second, so a run with a handful of each stays within its 30 s
wall budget at a real-time factor of at least 20.
"""
from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path


import numpy as np  # noqa: E402
import pybullet as p  # noqa: E402

from recompile.runtime.motion.ik import ArmIK, tool_rotation  # noqa: E402
from recompile.runtime.motion.placement import base_pose_for  # noqa: E402
from recompile.runtime.motion.trajectory import plan  # noqa: E402
from recompile.runtime.robots import default_spec  # noqa: E402
from recompile.runtime.sim.robot import SimRobot  # noqa: E402


def timed(fn, inputs, repeat=1):
    times = []
    for args in inputs:
        for _ in range(repeat):
            t = time.perf_counter()
            fn(*args)
            times.append(time.perf_counter() - t)
    times.sort()
    return statistics.median(times), times[min(len(times) - 1, int(0.95 * len(times)))], len(times)


def main() -> None:
    spec = default_spec()
    ik = ArmIK(spec=spec)
    rng = np.random.default_rng(0)
    reachable = [((0, 0, 0), (rng.uniform(0.65, 0.85), rng.uniform(-0.25, 0.25), rng.uniform(0.6, 1.2)),
                  tool_rotation((1, 0, 0)), spec.home_arm_q) for _ in range(50)]
    top_down = [((0, 0, 0), (rng.uniform(0.6, 0.8), rng.uniform(-0.2, 0.2), rng.uniform(0.45, 0.8)),
                 tool_rotation((0, 0, -1)), spec.home_arm_q) for _ in range(50)]
    unreachable = [((0, 0, 0), (2.0, 0.0, 0.9), tool_rotation((1, 0, 0)), spec.home_arm_q)] * 10

    v, a, j = spec.limit_arrays(spec.arm_joints)
    arm_moves = [(spec.home_arm_q, np.array(spec.home_arm_q) + rng.uniform(-1, 1, 7), v, a, j) for _ in range(200)]
    bv, ba, bj = spec.limit_arrays(spec.base_joints)
    base_moves = [((0, 0, 0), (rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-3, 3)), bv, ba, bj)
                  for _ in range(200)]

    table = (2.0, 0.0, 0.4, 0.6, 0.0)
    walls = [(2.0, 0.9, 1.0, 0.05, 0.0), (2.0, -0.9, 1.0, 0.05, 0.0),
             (1.05, 0.0, 0.05, 1.0, 0.0), (2.95, 0.0, 0.05, 1.0, 0.0)]
    open_floor = [((rng.uniform(1, 3), rng.uniform(-2, 2), 0.9), spec) for _ in range(10)]
    at_table = [((1.7, rng.uniform(-0.5, 0.5), 0.85), spec, [table]) for _ in range(10)]
    enclosed = [((2.0, 0.0, 0.9), spec, walls + [table])] * 5

    client = p.connect(p.DIRECT)
    p.setGravity(0, 0, -9.81, physicsClientId=client)
    robot = SimRobot(client)

    def control_period():
        robot.step(4)

    rows = [
        ("IK solve, horizontal approach (7 joints)", timed(ik.solve, reachable)),
        ("IK solve, top-down approach", timed(ik.solve, top_down)),
        ("IK solve, unreachable (every start fails)", timed(ik.solve, unreachable)),
        ("trajectory, arm (7 DoF)", timed(plan, arm_moves)),
        ("trajectory, base (x, y, yaw)", timed(plan, base_moves)),
        ("placement, open floor", timed(base_pose_for, open_floor)),
        ("placement, beside a table", timed(base_pose_for, at_table)),
        ("placement, enclosed target (fails)", timed(base_pose_for, enclosed)),
        ("robot control period (1/60 s: 4 physics steps)", timed(control_period, [()] * 600)),
    ]
    p.disconnect(client)

    print("| operation | median | p95 | calls |")
    print("|---|---:|---:|---:|")
    for name, (med, p95, n) in rows:
        print(f"| {name} | {med * 1e3:.2f} ms | {p95 * 1e3:.2f} ms | {n} |")
    _, (period, _, _) = rows[-1]
    print(f"\nrobot-only real-time factor: {(1 / 60) / period:.0f}x "
          f"(simulated seconds per wall second, no world, 240 Hz physics)")


if __name__ == "__main__":
    main()

"""Articulation fitting (runtime/learning/articulation.py): wall time of
`select` (all three models fitted, BIC chosen) on a door's and a drawer's
handle positions, 50 / 200 / 1000 positions with 2 mm noise, and the fitted
hinge's error. Prints a markdown table (median and 95th percentile over 30
runs). Run: `python3 benchmarks/articulation.py`. Target: under
50 ms for 200 positions.
"""
from __future__ import annotations

import math
import statistics
import time

import numpy as np

from recompile.runtime.learning.articulation import select


def door(n: int, seed: int) -> np.ndarray:
    t = np.linspace(0.0, math.radians(85), n)
    p = np.column_stack([1.2 + 0.35 * np.cos(t), 0.4 + 0.35 * np.sin(t), np.full(n, 0.9)])
    return p + np.random.default_rng(seed).normal(0.0, 0.002, p.shape)


def drawer(n: int, seed: int) -> np.ndarray:
    s = np.linspace(0.0, 0.3, n)
    p = np.column_stack([0.5 + s, np.full(n, 0.2), np.full(n, 0.6)])
    return p + np.random.default_rng(seed).normal(0.0, 0.002, p.shape)


def main() -> None:
    print("| positions | shape | chosen | median ms | p95 ms | hinge centre error (cm) | axis error (deg) |")
    print("|---:|---|---|---:|---:|---:|---:|")
    for n in (50, 200, 1000):
        for name, make in (("door", door), ("drawer", drawer)):
            times, chosen = [], None
            for seed in range(30):
                p = make(n, seed)
                t0 = time.perf_counter()
                chosen = select(p)
                times.append((time.perf_counter() - t0) * 1000)
            times.sort()
            centre = axis = "-"
            if chosen.kind == "rotational":
                m = chosen.model
                centre = f"{math.hypot(m.centre[0] - 1.2, m.centre[1] - 0.4) * 100:.2f}"
                axis = f"{math.degrees(math.acos(min(1.0, abs(m.axis[2])))):.2f}"
            print(f"| {n} | {name} | {chosen.kind} | {statistics.median(times):.2f} | "
                  f"{times[int(0.95 * len(times)) - 1]:.2f} | {centre} | {axis} |")


if __name__ == "__main__":
    main()

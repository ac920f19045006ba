"""The benchmarks' shared timer: the median wall time of a call, in milliseconds."""
from __future__ import annotations

import statistics
import time


def median_ms(fn, n: int) -> float:
    times = []
    for _ in range(n):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times) * 1000

"""Shared timing helper of the benchmark scripts (run them as ``python benchmarks/X.py``)."""

import time


def best(f, repeat=3):
    """The shortest of ``repeat`` wall-clock timings of ``f()``, in seconds."""
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        f()
        times.append(time.perf_counter() - t)
    return min(times)

"""Shared timing helper of the benchmark scripts (run them as ``python benchmarks/X.py``)."""

import time


def best(f, repeat=3, clock=time.perf_counter):
    """The shortest of ``repeat`` timings of ``f()``, in seconds: wall-clock, or with
    ``clock=time.process_time`` the CPU time of this process (steadier on a loaded
    machine)."""
    times = []
    for _ in range(repeat):
        t = clock()
        f()
        times.append(clock() - t)
    return min(times)

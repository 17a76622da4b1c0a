"""Speed of ``gnet elastic`` and of the lattice statistics (``python benchmarks/bench_elastic.py``).

1. Statistics against solve, one 128 x 500 realization: the time of its statistics
   (:func:`gnet.analysis.tables.lattice_record`: F, q and the summary, plus its share of
   :func:`gnet.analysis.tables.lattice_tables` over a 25-realization ensemble:
   histograms, FFT correlations, fits) against the time of its solve
   (:func:`gnet.lattice.elastic`, drawing included); target < 0.1.
2. The FFT correlation against the direct double sum of the paper's equation on the
   same fields (the baseline), one 16 x 100 block, k = 0..20.
3. The whole ``gnet elastic --dist all`` at the paper's sizes (Lx = 16 with 50 and
   Lx = 128 with 25 realizations, Ly = 500, figures included) from an empty folder,
   with 1 and with 2 worker processes, and the rerun that resumes from the saved
   realizations; target < 2 minutes.
Best of a few repeats for 1 and 2; the machine has 2 cores shared with other engineers,
so absolute times vary; the ratios are measured in one process, back to back.
Pass ``--quick`` to skip part 3.
"""

from __future__ import annotations

import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from _timing import best  # benchmarks/_timing.py (scripts run from this folder)

from gnet import lattice
from gnet.analysis.correlations import correlation
from gnet.analysis.tables import lattice_record, lattice_tables
from gnet.cli import main as gnet_main


def bench_stats_vs_solve(lx=128, ly=500, n=25):
    nets = [lattice.elastic(lx, ly, dist="uniform-k", seed=s) for s in range(n)]
    t_solve = best(lambda: lattice.elastic(lx, ly, dist="uniform-k", seed=0), repeat=5)
    t_record = best(lambda: [lattice_record(net) for net in nets], repeat=3) / n
    records = [lattice_record(net) for net in nets]
    t_tables = best(lambda: lattice_tables(records), repeat=3) / n
    return {"solve_s": t_solve, "record_s": t_record, "tables_s": t_tables,
            "ratio": (t_record + t_tables) / t_solve}


def _direct(delta, k_max):
    rows, lx = delta.shape
    C = np.zeros((k_max + 1, lx))
    for k in range(k_max + 1):
        for j in range(lx):
            acc = 0.0
            for l in range(rows - k):
                acc += np.dot(delta[l], np.roll(delta[l + k], -j)) / np.dot(delta[l], delta[l])
            C[k, j] = acc / (rows - k)
    return C


def bench_fft_vs_direct(lx=16, rows=100, k_max=20):
    delta = np.random.default_rng(0).normal(size=(1, rows, lx))
    t_fft = best(lambda: correlation(delta, k_max), repeat=5)
    t_direct = best(lambda: _direct(delta[0], k_max), repeat=1)
    return {"fft_s": t_fft, "direct_s": t_direct, "speedup": t_direct / t_fft}


def bench_cli(workers: int, out: Path):
    times = {}
    for lx, n in ((16, 50), (128, 25)):
        t = time.perf_counter()
        gnet_main(["elastic", "--lx", str(lx), "--realizations", str(n), "--workers",
                   str(workers), "--no-progress", "--out", str(out / f"lx{lx}")])
        times[lx] = time.perf_counter() - t
    return times


def main(argv) -> int:
    s = bench_stats_vs_solve()
    print(f"statistics vs solve, one 128x500 realization: solve {s['solve_s'] * 1e3:.0f} ms, "
          f"record {s['record_s'] * 1e3:.1f} ms, tables share {s['tables_s'] * 1e3:.1f} ms, "
          f"ratio {s['ratio']:.3f} (target < 0.1)")
    f = bench_fft_vs_direct()
    print(f"C_k(j) 16x100, k<=20: FFT {f['fft_s'] * 1e3:.2f} ms, direct sum "
          f"{f['direct_s'] * 1e3:.0f} ms, speed-up {f['speedup']:.0f}x")
    if "--quick" in argv:
        return 0
    tmp = Path(tempfile.mkdtemp(prefix="bench_elastic_"))
    try:
        for workers in (1, 2):
            out = tmp / f"w{workers}"
            first = bench_cli(workers, out)
            again = bench_cli(workers, out)
            print(f"gnet elastic --dist all, paper sizes, workers={workers}: "
                  f"Lx=16x50 {first[16]:.1f} s + Lx=128x25 {first[128]:.1f} s = "
                  f"{sum(first.values()):.1f} s (target < 120 s); resumed rerun "
                  f"{sum(again.values()):.1f} s")
    finally:
        shutil.rmtree(tmp)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

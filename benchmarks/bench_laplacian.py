"""Speed of the Laplacian solver, as ratios against plain scipy in the same process.

    python benchmarks/bench_laplacian.py                 # 128x500 and 512x2000
    python benchmarks/bench_laplacian.py --sizes 128x500 512x2000 1024x4000
    python benchmarks/bench_laplacian.py --no-baseline   # skip the slow spsolve baseline

For every size it runs, in a fresh subprocess (so that peak memory is that size's own):
``gnet.lattice.elastic`` with each backend, and the baseline: the same reduced system
solved by plain ``scipy.sparse.linalg.spsolve`` (default COLAMD ordering). Then 100
re-solves of a 128x500 pattern with new spring constants through one ``LaplacianSolver``
against 100 cold ``elastic()`` calls. Results are printed as a Markdown table.
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import time

import numpy as np


def _one_size(lx: int, ly: int, methods: list[str], baseline: bool) -> dict:
    import scipy.sparse.linalg as spla

    from gnet import lattice
    from gnet.laplacian import LaplacianSolver

    out = {"size": f"{lx}x{ly}", "nodes": lx * ly}
    kl, kr, _ = lattice.draw_springs(lx, ly, "uniform-k", seed=0)
    repeats = 3 if lx * ly <= 300_000 else 1  # medians where a run is short
    for m in methods:
        lattice.elastic(4, 4, dist="uniform-k", seed=0, method=m)  # warm up imports
        times = []
        for _ in range(repeats):
            t = time.perf_counter()
            net = lattice.elastic(lx, ly, k_left=kl, k_right=kr, method=m)
            times.append(time.perf_counter() - t)
        out[m] = float(np.median(times))
        out[f"{m}_residual"] = net.meta["residual"]
    if baseline:
        geo = lattice.geometry(lx, ly)
        k = np.column_stack([kl.ravel(), kr.ravel()]).ravel()
        fixed = lattice.fixed_nodes(lx, ly)
        t = time.perf_counter()
        solver = LaplacianSolver(geo.n_nodes, geo.i, geo.j, fixed, method="splu")
        a = solver.matrix(k)
        yd = np.r_[np.full(lx, ly - 1.0), np.zeros(lx)]
        rhs = np.bincount(solver._rhs_free, weights=k[solver._rhs_edge] * yd[solver._rhs_fixed],
                          minlength=solver.n_free)
        spla.spsolve(a.tocsc(), rhs)
        out["spsolve"] = time.perf_counter() - t
    out["peak_rss_MiB"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    return out


def _resolve(n: int = 100) -> dict:
    from gnet import lattice
    from gnet.laplacian import LaplacianSolver

    lx, ly = 128, 500
    geo = lattice.geometry(lx, ly)
    solver = LaplacianSolver(geo.n_nodes, geo.i, geo.j, lattice.fixed_nodes(lx, ly))
    seeds = np.random.SeedSequence(0).spawn(n)
    t = time.perf_counter()
    for s in seeds:
        lattice.elastic(lx, ly, dist="uniform-k", seed=s, solver=solver)
    warm = time.perf_counter() - t
    t = time.perf_counter()
    for s in seeds:
        lattice.elastic(lx, ly, dist="uniform-k", seed=s)
    cold = time.perf_counter() - t
    return {"resolves": n, "warm_s": warm, "cold_s": cold, "ratio": cold / warm}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--sizes", nargs="+", default=["128x500", "512x2000"])
    p.add_argument("--methods", nargs="+", default=["cholmod", "splu"])
    p.add_argument("--no-baseline", action="store_true")
    p.add_argument("--child", help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    if args.child:
        lx, ly = map(int, args.child.split("x"))
        print(json.dumps(_one_size(lx, ly, args.methods, not args.no_baseline)))
        return 0
    rows = []
    for size in args.sizes:
        cmd = [sys.executable, __file__, "--child", size, "--methods", *args.methods]
        if args.no_baseline:
            cmd.append("--no-baseline")
        rows.append(json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout))
    head = ["size", *args.methods] + ([] if args.no_baseline else ["spsolve", "spsolve/cholmod"])
    print("| " + " | ".join(head + ["peak RSS (MiB)"]) + " |")
    print("|" + "---|" * (len(head) + 1))
    for r in rows:
        cells = [r["size"]] + [f"{r[m]:.2f} s" for m in args.methods]
        if not args.no_baseline:
            cells += [f"{r['spsolve']:.2f} s", f"{r['spsolve'] / r[args.methods[0]]:.1f}x"]
        print("| " + " | ".join(cells + [f"{r['peak_rss_MiB']:.0f}"]) + " |")
    res = _resolve()
    print(f"\n100 re-solves of 128x500 through one LaplacianSolver: {res['warm_s']:.2f} s; "
          f"100 cold elastic() calls: {res['cold_s']:.2f} s; cold/warm = {res['ratio']:.2f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())

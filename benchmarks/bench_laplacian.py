"""Speed of the Laplacian solver, as ratios against plain scipy in the same process.

    python benchmarks/bench_laplacian.py                 # 128x500 and 512x2000
    python benchmarks/bench_laplacian.py --sizes 128x500 512x2000 1024x4000
    python benchmarks/bench_laplacian.py --no-baseline   # skip the slow spsolve baseline
    python benchmarks/bench_laplacian.py --methods auto --sizes 128x500 256x1000 512x2000 \
        1024x4000 2048x5000 --plot benchmarks/scaling.png --json benchmarks/scaling.json

For every size it runs, in a fresh subprocess (so that peak memory is that size's own):
``gnet.lattice.elastic`` with each backend (best of 3 below 300 000 nodes, or of
``--repeats``), then, for CHOLMOD, one more call under cProfile that splits its time into
the floor (CHOLMOD's own
symbolic analysis, numeric factorization and solve: the same matrix and ordering, in the
same call; from 20 000 nodes that matrix is the system left after the odd rows are
eliminated), gnet's ordering and the rest; CHOLMOD's own symbolic + numeric + solve of the
whole system (no row eliminated, gnet's nested-dissection order: the "whole-system
floor"); and the baseline: the
same reduced system solved by plain ``scipy.sparse.linalg.spsolve`` (default COLAMD
ordering), skipped above ``--baseline-max-nodes`` (at 4 million nodes SuperLU passed
19 GiB). Then 100 re-solves of a 128x500 pattern through one ``LaplacianSolver``
against 100 cold ``elastic()`` calls, and the time of one re-solve against CHOLMOD's own
numeric factorization + solve. Results are printed as Markdown tables; ``--plot`` draws
time against nodes on log-log axes with the fitted slopes.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import time

import numpy as np


def _breakdown(call) -> dict:
    """Run ``call()`` once under cProfile and split its time: CHOLMOD's own symbolic
    analysis, numeric factorization and solve (the floor: the same matrix and ordering,
    in the same call, so the ratio does not depend on the load changing between runs),
    gnet's nested-dissection ordering, and the rest."""
    import cProfile
    import pstats

    prof = cProfile.Profile()
    t = time.perf_counter()
    prof.runcall(call)
    total = time.perf_counter() - t
    parts = {"symbolic": 0.0, "numeric": 0.0, "solve": 0.0, "order": 0.0}
    for (_, _, name), (_, _, tt, _, _) in pstats.Stats(prof).stats.items():
        for part, pattern in (("symbolic", "cvxopt.cholmod.symbolic"), ("numeric",
                              "cvxopt.cholmod.numeric"), ("solve", "cvxopt.cholmod.solve"),
                              ("order", "nested_dissection")):
            if pattern in name or name.endswith(pattern):
                parts[part] += tt
    floor = parts["symbolic"] + parts["numeric"] + parts["solve"]
    out = {f"{k}_s": v for k, v in parts.items()}
    out.update(profiled_s=total, floor_s=floor)
    if floor > 0:
        out["gnet_over_floor"] = total / floor
    return out


def _spsolve(lx: int, ly: int, k: np.ndarray):
    """The baseline: the reduced system assembled and solved by plain ``spsolve``."""
    import scipy.sparse.linalg as spla

    from gnet import lattice
    from gnet.laplacian import LaplacianSolver

    geo = lattice.geometry(lx, ly)
    solver = LaplacianSolver(geo.n_nodes, geo.i, geo.j, lattice.fixed_nodes(lx, ly),
                             method="splu")
    yd = np.r_[np.full(lx, ly - 1.0), np.zeros(lx)]
    rhs = np.bincount(solver._rhs_free, weights=k[solver._rhs_edge] * yd[solver._rhs_fixed],
                      minlength=solver.n_free)
    return solver, spla.spsolve(solver.matrix(k).tocsc(), rhs)


def _whole_system_floor(lx: int, ly: int, k: np.ndarray) -> float:
    """CHOLMOD's own symbolic + numeric + solve of the whole reduced system (every free
    node, none eliminated) in gnet's nested-dissection order, by cvxopt calls alone: the
    floor as issue 14 first defined it, against which ``lattice.elastic``'s elimination
    of the odd rows is measured (the profiled call's own floor is then CHOLMOD on the
    eliminated system, a smaller matrix)."""
    import cvxopt
    from cvxopt import cholmod

    from gnet import lattice
    from gnet._cvxopt import spmatrix_from_csc
    from gnet.laplacian import LaplacianSolver

    geo = lattice.geometry(lx, ly)
    s = LaplacianSolver(geo.n_nodes, geo.i, geo.j, lattice.fixed_nodes(lx, ly), method="splu",
                        pos=geo.pos, ordering="nd")
    perm = cvxopt.matrix(s.elimination_order())
    a = spmatrix_from_csc(s._indptr, s._indices, s._lower(k), s.n_free)
    b = cvxopt.matrix(np.ones(s.n_free))
    del s, geo
    cholmod.options["nmethods"] = 1
    try:
        t = time.perf_counter()
        f = cholmod.symbolic(a, p=perm)
        cholmod.numeric(a, f)
        cholmod.solve(f, b)
        return time.perf_counter() - t
    finally:
        del cholmod.options["nmethods"]


def _one_size(lx: int, ly: int, methods: list[str], baseline: bool, repeats: int | None) -> dict:
    from gnet import lattice

    out = {"size": f"{lx}x{ly}", "nodes": lx * ly}
    kl, kr, _ = lattice.draw_springs(lx, ly, "uniform-k", seed=0)
    k = np.column_stack([kl.ravel(), kr.ravel()]).ravel()
    if repeats is None:
        repeats = 3 if lx * ly <= 300_000 else 1  # best of 3 where a run is short
    out["repeats"] = repeats
    for m in methods:
        lattice.elastic(4, 4, dist="uniform-k", seed=0, method=m)  # warm up imports
        times = []
        net = None
        for _ in range(repeats):
            net = None  # the previous result is not kept through the next call's peak
            t = time.perf_counter()
            net = lattice.elastic(lx, ly, k_left=kl, k_right=kr, method=m)
            times.append(time.perf_counter() - t)
        out[m] = float(min(times))
        out[f"{m}_solver"] = net.meta["solver"]
        out[f"{m}_residual"] = net.meta["residual"]
        y = net.displacement
        del net
        if m == methods[0]:
            out["peak_rss_MiB"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
            if out[f"{m}_solver"] == "cholmod":
                out["profiled_method"] = m
                out.update(_breakdown(lambda m=m: lattice.elastic(lx, ly, k_left=kl, k_right=kr,
                                                                  method=m)))
    if baseline:
        _spsolve(4, 4, np.ones(24))  # warm up (numba kernels of the matrix assembly)
        t = time.perf_counter()
        solver, y_ref = _spsolve(lx, ly, k)
        out["spsolve"] = time.perf_counter() - t
        # gnet's displacements (F̄ = 1 units) against spsolve's (ΔY = 1), same scale
        y_g = y[solver.free_nodes] / (y[0] / (ly - 1.0))
        out["max_rel_diff"] = float(np.max(np.abs(y_g - y_ref)) / np.max(np.abs(y_ref)))
    if out.get("profiled_method"):
        out["whole_floor_s"] = _whole_system_floor(lx, ly, k)
        out["gnet_over_whole_floor"] = _best(out, out["profiled_method"]) / out["whole_floor_s"]
    out["peak_rss_all_MiB"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    return out


def _resolve(n: int = 100) -> dict:
    import cvxopt
    from cvxopt import cholmod

    from gnet import lattice
    from gnet._cvxopt import spmatrix_from_csc
    from gnet.laplacian import LaplacianSolver

    lx, ly = 128, 500
    geo = lattice.geometry(lx, ly)
    fixed = lattice.fixed_nodes(lx, ly)
    solver = LaplacianSolver(geo.n_nodes, geo.i, geo.j, fixed, pos=geo.pos)
    seeds = np.random.SeedSequence(0).spawn(n)
    t = time.perf_counter()
    for s in seeds:
        lattice.elastic(lx, ly, dist="uniform-k", seed=s, solver=solver)
    warm = time.perf_counter() - t
    t = time.perf_counter()
    for s in seeds:
        lattice.elastic(lx, ly, dist="uniform-k", seed=s)
    cold = time.perf_counter() - t
    # one re-solve (LaplacianSolver.solve) against CHOLMOD's numeric + solve, interleaved
    values = np.r_[np.full(lx, ly - 1.0), np.zeros(lx)]
    ks = []
    for s in seeds[:20]:
        kl, kr, _ = lattice.draw_springs(lx, ly, "uniform-k", seed=s)
        ks.append(np.column_stack([kl.ravel(), kr.ravel()]).ravel())
    a = spmatrix_from_csc(solver._indptr, solver._indices, solver._lower(ks[0]), solver.n_free)
    f = solver._symbolic
    t_solve, t_floor = [], []
    for k in ks:
        t = time.perf_counter()
        solver.solve(k, values)
        t_solve.append(time.perf_counter() - t)
        a.V = cvxopt.matrix(solver._lower(k))
        b = cvxopt.matrix(np.ones(solver.n_free))
        t = time.perf_counter()
        cholmod.numeric(a, f)
        cholmod.solve(f, b)
        t_floor.append(time.perf_counter() - t)
    return {"resolves": n, "warm_s": warm, "cold_s": cold, "ratio": cold / warm,
            "resolve_ms": 1e3 * min(t_solve), "resolve_median_ms": 1e3 * float(np.median(t_solve)),
            "floor_ms": 1e3 * min(t_floor), "floor_median_ms": 1e3 * float(np.median(t_floor))}


def _best(row: dict, key: str) -> float:
    """gnet's time: the faster of its timed calls and the profiled one (both whole
    calls; on the shared machine a single call can be slowed down 2x by other jobs)."""
    if row.get("profiled_method") == key:
        return min(row[key], row["profiled_s"])
    return row[key]


def _plot(rows: list[dict], method: str, path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4.2), layout="constrained")
    for key, label, marker in ((method, "gnet lattice.elastic", "o"), ("spsolve", "spsolve", "s")):
        pts = [(r["nodes"], _best(r, key)) for r in rows if key in r]
        if len(pts) < 2:
            continue  # a slope needs two sizes
        n, t = np.array(pts, float).T
        slope = np.polyfit(np.log(n), np.log(t), 1)[0]
        ax.loglog(n, t, marker=marker, label=f"{label} (slope {slope:.2f})")
        for r in rows:
            if key == method and key in r:
                ax.annotate(r[f"{method}_solver"], (r["nodes"], _best(r, key)), fontsize=7,
                            textcoords="offset points", xytext=(4, -10))
    ax.set_xlabel("lattice nodes")
    ax.set_ylabel("wall time of one cold solve (s)")
    ax.set_xlim(right=max(r["nodes"] for r in rows) * 1.6)  # room for the method labels
    ax.set_title("Cold lattice solve, 2 cores", fontsize=10)
    ax.legend(loc="upper left", fontsize=8)
    fig.savefig(path, dpi=120)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--sizes", nargs="+", default=["128x500", "512x2000"])
    p.add_argument("--methods", nargs="+", default=["cholmod", "splu"])
    p.add_argument("--no-baseline", action="store_true")
    p.add_argument("--baseline-max-nodes", type=int, default=1_100_000)
    p.add_argument("--no-resolve", action="store_true")
    p.add_argument("--repeats", type=int, help="timed calls per size (best of them; default "
                   "3 up to 300 000 nodes, 1 above)")
    p.add_argument("--json", help="also write the rows as JSON here")
    p.add_argument("--plot", help="write a log-log plot of time against nodes here (PNG)")
    p.add_argument("--child", help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    if args.child:
        lx, ly = map(int, args.child.split("x"))
        print(json.dumps(_one_size(lx, ly, args.methods, not args.no_baseline, args.repeats)))
        return 0
    rows = []
    for size in args.sizes:
        lx, ly = map(int, size.split("x"))
        cmd = [sys.executable, __file__, "--child", size, "--methods", *args.methods]
        if args.repeats:
            cmd += ["--repeats", str(args.repeats)]
        if args.no_baseline or lx * ly > args.baseline_max_nodes:
            cmd.append("--no-baseline")
        load = os.getloadavg()[0]
        rows.append(json.loads(subprocess.run(cmd, check=True, capture_output=True,
                                              text=True).stdout))
        rows[-1]["load_start"] = load
        rows[-1]["load_end"] = os.getloadavg()[0]
        print(json.dumps(rows[-1]), file=sys.stderr, flush=True)
    m0 = args.methods[0]
    head = ["size", *args.methods, "solver", "profiled call: total / CHOLMOD floor / ordering",
            "gnet/floor", "whole-system floor", "gnet/whole-system floor", "spsolve",
            "spsolve/gnet", "peak RSS (MiB)", "load"]
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for r in rows:
        cells = [r["size"]] + [f"{_best(r, m):.2f} s" for m in args.methods] + [r[f"{m0}_solver"]]
        cells += ([f"{r['profiled_s']:.2f} / {r['floor_s']:.2f} / {r['order_s']:.2f} s",
                   f"{r['gnet_over_floor']:.2f}x"] if "floor_s" in r else ["—", "—"])
        cells += ([f"{r['whole_floor_s']:.2f} s", f"{r['gnet_over_whole_floor']:.2f}x"]
                  if "whole_floor_s" in r else ["—", "—"])
        cells += ([f"{r['spsolve']:.2f} s", f"{r['spsolve'] / _best(r, m0):.1f}x"] if "spsolve" in r
                  else ["not run", "—"])
        cells += [f"{r['peak_rss_MiB']:.0f}", f"{r['load_start']:.1f}–{r['load_end']:.1f}"]
        print("| " + " | ".join(cells) + " |")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(rows, fh, indent=1)
    if args.plot:
        _plot(rows, m0, args.plot)
    if not args.no_resolve:
        res = _resolve()
        print(f"\n100 re-solves of 128x500 through one LaplacianSolver: {res['warm_s']:.2f} s; "
              f"100 cold elastic() calls: {res['cold_s']:.2f} s; cold/warm = {res['ratio']:.2f}x; "
              f"one re-solve {res['resolve_ms']:.1f} ms (median {res['resolve_median_ms']:.1f}), "
              f"CHOLMOD numeric + solve {res['floor_ms']:.1f} ms (median "
              f"{res['floor_median_ms']:.1f})")
    return 0


if __name__ == "__main__":
    sys.exit(main())

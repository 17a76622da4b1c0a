"""The crossover's re-solves and iterations (issue 14, item 3), as ratios in one process.

``python benchmarks/bench_crossover.py [--lx 128 --ly 500 --n-iter 100] [--json out.json]``

1. One re-solve at lx x ly: ``LaplacianSolver.solve`` with the odd rows eliminated
   (``eliminate="independent"``, what :func:`gnet.crossover.iterate` uses) against the
   plain full factorization, and each against its CHOLMOD floor (``numeric`` +
   ``solve`` on the same matrix and symbolic factor), interleaved in one loop over the
   stiffnesses of the first networks of a crossover run; best and median of them.
2. ``n_iter`` crossover iterations at lx x ly: ``crossover.iterate`` with the elimination
   and without it (``gnet.lattice.eliminate_for`` answering "none"), against ``n_iter + 1`` plain
   ``scipy.sparse.linalg.spsolve`` calls on the same reduced Laplacians (only the
   spsolve calls timed).
3. One :func:`gnet.crossover.realization` of ``gnet paper --quick`` (16 x 500, 100
   iterations, its kept fields), with and without the elimination.
4. ``--before DIR``: before against after, in child processes that alternate (before,
   after, before, ...; ``--rounds`` each) so that both see the same load: 100 iterations
   at lx x ly and the quick realization, with the ``gnet`` of DIR (e.g. an export of an
   older commit) against this checkout's; wall and CPU time, best of the rounds.
The machine is shared: the load average is recorded before and after every part, and
absolute times are inflated by it; compare the ratios.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import scipy.sparse.linalg as spla

from gnet import crossover, laplacian, lattice, qmodel


def _load() -> float:
    return round(os.getloadavg()[0], 2)


def _timed(f, repeat: int = 1) -> tuple[float, float]:
    """(wall, CPU) seconds of ``f()``, each the best of ``repeat`` runs. On the shared
    machine the process waits for a core much of the time, so the CPU time (all threads
    of this process) is the steadier of the two."""
    wall, cpu = [], []
    for _ in range(repeat):
        w, c = time.perf_counter(), time.process_time()
        f()
        wall.append(time.perf_counter() - w)
        cpu.append(time.process_time() - c)
    return round(min(wall), 3), round(min(cpu), 3)


def resolve(lx: int, ly: int, n: int = 20) -> dict:
    import cvxopt
    from cvxopt import cholmod

    load0 = _load()
    geo = lattice.geometry(lx, ly)
    fixed = lattice.fixed_nodes(lx, ly)
    values = np.r_[np.full(lx, ly - 1.0), np.zeros(lx)]
    args = (geo.n_nodes, geo.i, geo.j, fixed)
    plain = laplacian.LaplacianSolver(*args, pos=geo.pos)
    star = laplacian.LaplacianSolver(*args, pos=geo.pos, eliminate="independent")
    q = qmodel.draw_q(lx, ly, seed=0)
    ks = [np.ldexp(it.net.stiffness, -laplacian.scale_exponent(it.net.stiffness.max()))
          for it in crossover.iterate(lx, ly, n_iter=n - 1, q=q)]
    plain.solve(ks[0], values)
    star.solve(ks[0], values)
    inner = star.star_mesh.inner
    t = {"plain": [], "star": [], "floor_full": [], "floor_reduced": [], "plain_cpu": [],
         "star_cpu": []}
    diff = 0.0
    for k in ks:
        t0, c0 = time.perf_counter(), time.process_time()
        y0 = plain.solve(k, values)
        t["plain"].append(time.perf_counter() - t0)
        t["plain_cpu"].append(time.process_time() - c0)
        t0, c0 = time.perf_counter(), time.process_time()
        y1 = star.solve(k, values)
        t["star"].append(time.perf_counter() - t0)
        t["star_cpu"].append(time.process_time() - c0)
        diff = max(diff, float(np.abs(y1 - y0).max() / np.abs(y0).max()))
        for name, s in (("floor_full", plain), ("floor_reduced", inner)):
            b = cvxopt.matrix(np.ones(s.n_free))
            t0 = time.perf_counter()
            cholmod.numeric(s._pattern, s._symbolic)
            cholmod.solve(s._symbolic, b)
            t[name].append(time.perf_counter() - t0)
    out = {"size": f"{lx}x{ly}", "solves": len(ks), "max_rel_diff": diff,
           "load": [load0, _load()]}
    for name, v in t.items():
        out[name + "_ms"] = round(1e3 * min(v), 2)
        out[name + "_median_ms"] = round(1e3 * float(np.median(v)), 2)
    return out


@contextlib.contextmanager
def _elimination(how: str):
    """Every lattice solver of the block set up with ``eliminate=how``."""
    rule = lattice.eliminate_for
    lattice.eliminate_for = lambda *a, **k: how
    try:
        yield
    finally:
        lattice.eliminate_for = rule


def iterations(lx: int, ly: int, n_iter: int) -> dict:
    load0 = _load()
    q = qmodel.draw_q(lx, ly, seed=0)
    run = lambda: list(crossover.iterate(lx, ly, n_iter=n_iter, q=q, record=[n_iter]))  # noqa: E731
    out = {"size": f"{lx}x{ly}", "networks": n_iter + 1}
    for name, how in (("star", "independent"), ("plain", "none")):
        with _elimination(how):
            out[name + "_s"], out[name + "_cpu_s"] = _timed(run, repeat=2)
    stiff = [it.net.stiffness for it in crossover.iterate(lx, ly, n_iter=n_iter, q=q)]
    net = lattice.geometry(lx, ly)
    fixed = lattice.fixed_nodes(lx, ly)
    values = np.concatenate([np.full(lx, ly - 1.0), np.zeros(lx)])
    free = laplacian.LaplacianSolver(net.n_nodes, net.i, net.j, fixed).free_nodes
    mats = []
    for k in stiff:
        L = laplacian.laplacian_matrix(net, k).tocsr()
        mats.append((L[free][:, free].tocsc(), -(L[free][:, fixed] @ values)))
    def baseline():
        for A, b in mats:
            spla.spsolve(A, b)

    out["spsolve_s"], out["spsolve_cpu_s"] = _timed(baseline)
    for t in ("", "_cpu"):
        out[f"spsolve_over_star{t}"] = round(out[f"spsolve{t}_s"] / out[f"star{t}_s"], 2)
        out[f"spsolve_over_plain{t}"] = round(out[f"spsolve{t}_s"] / out[f"plain{t}_s"], 2)
    out["load"] = [load0, _load()]
    return out


def quick_realization(repeat: int = 3) -> dict:
    from gnet.paper import PRESETS

    load0 = _load()
    p = PRESETS["quick"]
    lx, _ = p.crossover[0]
    run = lambda: crossover.realization(np.random.SeedSequence(0), lx=lx, ly=p.ly,  # noqa: E731
                                        n_iter=p.n_iter, hist_n=p.hist_n)
    out = {"size": f"{lx}x{p.ly}", "networks": p.n_iter + 1}
    for name, how in (("star", "independent"), ("plain", "none")):
        with _elimination(how):
            out[name + "_s"], out[name + "_cpu_s"] = _timed(run, repeat=repeat)
    out["load"] = [load0, _load()]
    return out


def _child(lx: int, ly: int, n_iter: int) -> dict:
    """Wall and CPU seconds of the public calls only (runs on older gnet versions too)."""
    from gnet.paper import PRESETS

    crossover.realization(np.random.SeedSequence(1), lx=8, ly=20, n_iter=2)  # compile/load
    q = qmodel.draw_q(lx, ly, seed=0)
    p = PRESETS["quick"]
    calls = {"iterate": lambda: list(crossover.iterate(lx, ly, n_iter=n_iter, q=q,
                                                       record=[n_iter])),
             "quick_realization": lambda: crossover.realization(
                 np.random.SeedSequence(0), lx=p.crossover[0][0], ly=p.ly, n_iter=p.n_iter,
                 hist_n=p.hist_n)}
    return {name: _timed(call) for name, call in calls.items()}


def before_after(before: str, after: str | None, lx: int, ly: int, n_iter: int,
                 rounds: int) -> dict:
    here = after or str(Path(__file__).resolve().parents[1])
    runs = {"before": [], "after": []}
    load0 = _load()
    for _ in range(rounds):
        for name, path in (("before", before), ("after", here)):
            env = dict(os.environ, PYTHONPATH=path)
            res = subprocess.run([sys.executable, __file__, "--child", "--lx", str(lx), "--ly",
                                  str(ly), "--n-iter", str(n_iter)], env=env, check=True,
                                 capture_output=True, text=True)
            runs[name].append(json.loads(res.stdout.strip().splitlines()[-1]))
    out = {"load": [load0, _load()], "rounds": rounds}
    for name, rs in runs.items():
        for call in rs[0]:
            out[f"{name}_{call}_wall_s"] = round(min(r[call][0] for r in rs), 3)
            out[f"{name}_{call}_cpu_s"] = round(min(r[call][1] for r in rs), 3)
    return out


def _write_json(path, res: dict) -> None:
    """Write ``res`` as JSON to ``path`` (atomically), if a path was given."""
    if path:
        from gnet._files import write_text

        write_text(path, json.dumps(res, indent=1))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--lx", type=int, default=128)
    ap.add_argument("--ly", type=int, default=500)
    ap.add_argument("--n-iter", type=int, default=100)
    ap.add_argument("--json", default=None)
    ap.add_argument("--before", default=None, help="folder holding an older gnet package")
    ap.add_argument("--after", default=None, help="folder holding the newer gnet package "
                    "(default: this checkout)")
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    if a.child:
        print(json.dumps(_child(a.lx, a.ly, a.n_iter)))
        return 0
    if a.before:
        res = before_after(a.before, a.after, a.lx, a.ly, a.n_iter, a.rounds)
        for call in ("iterate", "quick_realization"):
            print(f"{call}: before {res[f'before_{call}_wall_s']} s wall "
                  f"({res[f'before_{call}_cpu_s']} s CPU), after {res[f'after_{call}_wall_s']} s "
                  f"({res[f'after_{call}_cpu_s']} s CPU); load {res['load']}")
        _write_json(a.json, res)
        return 0
    crossover.realization(np.random.SeedSequence(1), lx=8, ly=20, n_iter=2)  # compile/load
    res = {"resolve": resolve(a.lx, a.ly)}
    r = res["resolve"]
    print(f"one re-solve {r['size']}: eliminated {r['star_ms']} ms (median "
          f"{r['star_median_ms']}), plain {r['plain_ms']} ms ({r['plain_median_ms']}); "
          f"CPU {r['star_cpu_ms']} / {r['plain_cpu_ms']} ms; "
          f"CHOLMOD floor: reduced {r['floor_reduced_ms']} ms, full {r['floor_full_ms']} ms; "
          f"max rel diff {r['max_rel_diff']:.1e}; load {r['load']}")
    res["iterations"] = it = iterations(a.lx, a.ly, a.n_iter)
    print(f"{it['networks']} networks {it['size']}: iterate {it['star_s']} s, CPU "
          f"{it['star_cpu_s']} s (plain solver {it['plain_s']} s, {it['plain_cpu_s']} s); "
          f"{it['networks']} x spsolve {it['spsolve_s']} s, CPU {it['spsolve_cpu_s']} s: "
          f"{it['spsolve_over_star']}x wall, {it['spsolve_over_star_cpu']}x CPU (plain solver "
          f"{it['spsolve_over_plain']}x, {it['spsolve_over_plain_cpu']}x); load {it['load']}")
    res["quick_realization"] = qr = quick_realization()
    print(f"one gnet paper --quick crossover realization {qr['size']}: {qr['star_s']} s, CPU "
          f"{qr['star_cpu_s']} s (plain solver {qr['plain_s']} s, {qr['plain_cpu_s']} s); "
          f"load {qr['load']}")
    _write_json(a.json, res)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""Speed of the q-model kernel and of the crossover iteration, as ratios against
baselines run in the same process (``python benchmarks/bench_qmodel.py``).

1. q-model propagation on 1024 x 10000 (1.0e7 node updates): the numba kernel
   (:func:`gnet.qmodel.propagate_forces`) against the plain-numpy reference; target
   >= 1e8 node updates per second on one core.
2. Crossover: 100 iterations (101 solves) of a 128 x 500 network with
   :func:`gnet.crossover.iterate` (one LaplacianSolver, its analysis reused) against 101
   independent ``scipy.sparse.linalg.spsolve`` calls on the same reduced Laplacians
   (only the spsolve calls are timed for the baseline, not its matrix assembly);
   target >= 5x.
Best of a few repeats; the machine is shared, so absolute times vary.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse.linalg as spla
from _timing import best  # benchmarks/_timing.py (scripts run from this folder)

from gnet import crossover, laplacian, lattice, qmodel


def bench_qmodel(lx=1024, ly=10000):
    q = qmodel.draw_q(lx, ly, seed=0)
    top = np.ones(lx)
    qmodel.propagate_forces(q[:3], top)  # compile / load the cache
    t_numba = best(lambda: qmodel.propagate_forces(q, top))
    t_ref = best(lambda: qmodel.propagate_forces_reference(q, top), repeat=1)
    updates = lx * (ly - 1)
    return {"updates": updates, "numba_s": t_numba, "numpy_s": t_ref,
            "numba_rate": updates / t_numba, "numpy_rate": updates / t_ref}


def bench_crossover(lx=128, ly=500, n_iter=100):
    q = qmodel.draw_q(lx, ly, seed=0)
    t_iter = best(lambda: list(crossover.iterate(lx, ly, n_iter=n_iter, q=q, record=[n_iter])),
                  repeat=2)
    # the same 101 stiffness sets, each solved from scratch with spsolve
    stiff = [it.net.stiffness for it in crossover.iterate(lx, ly, n_iter=n_iter, q=q)]
    net = lattice.geometry(lx, ly)
    fixed = lattice.fixed_nodes(lx, ly)
    values = np.concatenate([np.full(lx, ly - 1.0), np.zeros(lx)])
    solver = laplacian.LaplacianSolver(net.n_nodes, net.i, net.j, fixed)
    free = solver.free_nodes
    mats = []
    for k in stiff:
        L = laplacian.laplacian_matrix(net, k).tocsr()
        mats.append((L[free][:, free].tocsc(), -(L[free][:, fixed] @ values)))

    def baseline():
        for A, b in mats:
            spla.spsolve(A, b)

    t_base = best(baseline, repeat=1)
    return {"solves": n_iter + 1, "iterate_s": t_iter, "spsolve_s": t_base,
            "ratio": t_base / t_iter, "method": solver.method}


if __name__ == "__main__":
    a = bench_qmodel()
    print(f"q-model 1024x10000: numba {a['numba_s']*1e3:.1f} ms = {a['numba_rate']:.3g} updates/s; "
          f"numpy reference {a['numpy_s']*1e3:.0f} ms = {a['numpy_rate']:.3g} updates/s; "
          f"ratio {a['numpy_s']/a['numba_s']:.1f}x")
    b = bench_crossover()
    print(f"crossover 128x500, {b['solves']} solves: iterate {b['iterate_s']:.2f} s "
          f"({b['method']}); {b['solves']} x spsolve {b['spsolve_s']:.2f} s; "
          f"ratio {b['ratio']:.1f}x")

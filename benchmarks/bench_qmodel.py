"""Speed of the q-model kernel, as a ratio against a baseline run in the same process
(``python benchmarks/bench_qmodel.py``).

q-model propagation on 1024 x 10000 (1.0e7 node updates): the numba kernel
(:func:`gnet.qmodel.propagate_forces`) against the plain-numpy reference; target >= 1e8
node updates per second on one core. The crossover iteration against 101 ``spsolve``
calls is measured by ``bench_crossover.py`` (it was here until issue 14's second pass).
Best of a few repeats; the machine is shared, so absolute times vary.
"""

from __future__ import annotations

import numpy as np
from _timing import best  # benchmarks/_timing.py (scripts run from this folder)

from gnet import qmodel


def bench_qmodel(lx=1024, ly=10000):
    q = qmodel.draw_q(lx, ly, seed=0)
    top = np.ones(lx)
    qmodel.propagate_forces(q[:3], top)  # compile / load the cache
    t_numba = best(lambda: qmodel.propagate_forces(q, top))
    t_ref = best(lambda: qmodel.propagate_forces_reference(q, top), repeat=1)
    updates = lx * (ly - 1)
    return {"updates": updates, "numba_s": t_numba, "numpy_s": t_ref,
            "numba_rate": updates / t_numba, "numpy_rate": updates / t_ref}


if __name__ == "__main__":
    a = bench_qmodel()
    print(f"q-model 1024x10000: numba {a['numba_s']*1e3:.1f} ms = {a['numba_rate']:.3g} updates/s; "
          f"numpy reference {a['numpy_s']*1e3:.0f} ms = {a['numpy_rate']:.3g} updates/s; "
          f"ratio {a['numpy_s']/a['numba_s']:.1f}x")

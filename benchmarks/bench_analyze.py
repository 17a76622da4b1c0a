"""Benchmark: ``gnet analyze`` of a synthetic 10^6-disc packing (target < 30 s, < 4 GiB).

    python benchmarks/bench_analyze.py [--side 1000] [--keep DIR]

The packing is gnet's perfect triangular packing (side × side discs, periodic in x,
between walls) made disordered: centres jittered by N(0, 0.15 a_D) in x and y, contact
forces drawn from an exponential law, and 5 % of the discs stripped of all contacts
(rattlers). It is written in gnet's packing format; then ``gnet analyze`` runs in a
subprocess (all statistics: rattlers, contacts, δR, δS_MD, F and q, P(F), P̃(q),
C_0(j), C_k(0) for F and q, K1, fits, figures of P(F) and C_0(j); the network figure
is skipped above 20 000 discs) and its wall time and peak memory (ru_maxrss of the
child) are reported. The baseline, run in the same process, is the time to read the
two CSV files with ``pandas.read_csv`` alone: the ratio says how much the analysis
costs over the unavoidable parsing.
"""

import argparse
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

from gnet.io import write_gnet
from gnet.packings import triangular_packing


def synthetic(side: int, seed: int = 0):
    rng = np.random.default_rng(seed)
    net = triangular_packing(side, side)
    n = side * side
    pos = net.pos.copy()
    pos[:n] += rng.normal(0, 0.15, (n, 2))
    force = rng.exponential(net.force)
    strip = rng.random(n) < 0.05
    keep = (~(strip[np.minimum(net.i, n - 1)] & (net.i < n))
            & ~(strip[np.minimum(net.j, n - 1)] & (net.j < n)))
    return net.replace(pos=pos, i=net.i[keep], j=net.j[keep], force=force[keep],
                       stiffness=net.stiffness[keep], overlap=None)


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--side", type=int, default=1000)
    ap.add_argument("--keep", help="folder for the packing and the results (default: temporary)")
    args = ap.parse_args()
    root = Path(args.keep) if args.keep else Path(tempfile.mkdtemp(prefix="gnet-bench-"))
    t0 = time.perf_counter()
    net = synthetic(args.side)
    write_gnet(net, root / "packing")
    t_gen = time.perf_counter() - t0
    t0 = time.perf_counter()
    pd.read_csv(root / "packing" / "particles.csv")
    pd.read_csv(root / "packing" / "contacts.csv")
    t_read = time.perf_counter() - t0
    cmd = [sys.executable, "-c", "import sys; from gnet.cli import main; sys.exit(main())",
           "analyze", str(root / "packing"), "--out", str(root / "out"), "--gap-tolerance=off"]
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True)
    t_an = time.perf_counter() - t0
    rss = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 2**20  # KiB -> GiB
    print(f"discs {args.side**2}, contacts {net.n_edges}")
    print(f"generate + write {t_gen:.1f} s; pandas read baseline {t_read:.2f} s")
    print(f"gnet analyze {t_an:.1f} s ({t_an / t_read:.1f}x the baseline), peak RSS {rss:.2f} GiB")
    return 0


if __name__ == "__main__":
    sys.exit(main())

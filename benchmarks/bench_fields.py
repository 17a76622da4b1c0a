"""Time of the coarse-grained fields (gnet.analysis.fields.coarse_grain) on a large 3D
packing, and of MercuryCG on the same packing when its binary is given.

    python benchmarks/bench_fields.py [--side 100] [--mercurycg PATH --mercury-side 40]

The packing is bench_mechanics' simple cubic stack of side³ spheres (radius 1, pitch 2,
periodic in x and y, between two walls): side = 100 is 10⁶ spheres, 3·10⁶ contacts. The
grid has one cell per sphere diameter (side³ cells, 100³ at side = 100), the kernel is
the Gaussian of width w = 1 cut at 3w, with velocities (all fields). gnet's time is one
warm call (numba compiled before); MercuryCG's is its whole run, reading the text files
included, on the same stack without the contacts across the periodic sides (MercuryCG
reads no periodic boundary from .data/.fstat), gnet timed on that stack too.
"""

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from bench_mechanics import cubic  # noqa: E402

from gnet.analysis import fields, mechanics  # noqa: E402
from gnet.network import NodeKind  # noqa: E402


def timed(f):
    """(f(), wall-clock seconds, CPU seconds of this process)."""
    t, c = time.perf_counter(), time.process_time()
    out = f()
    return out, time.perf_counter() - t, time.process_time() - c


def run_gnet(net, side: int, velocity):
    """coarse_grain on side³ cells of one diameter: (fields, wall s, CPU s)."""
    domain = [[0, 2.0 * side], [0, 2.0 * side], [0, 2.0 * side]]
    return timed(lambda: fields.coarse_grain(net, w=1.0, grid=2.0, domain=domain,
                                             velocity=velocity))


def non_periodic(net):
    """The stack without its contacts across the periodic sides, and not periodic."""
    d = net.pos[net.j] - net.pos[net.i]
    keep = (np.abs(d[:, 0]) < 3) & (np.abs(d[:, 1]) < 3)
    return net.replace(i=net.i[keep], j=net.j[keep], force=net.force[keep],
                       stiffness=net.stiffness[keep], box_x=None, box_y=None)


def write_mercury_3d(net, velocity, folder: Path) -> None:
    """``packing.data`` (format 14) and ``packing.fstat`` of ``net`` in MercuryDPM's
    layout, z up (gnet's axis-down z negated), each pair contact once, walls −1/−2."""
    g = mechanics.contacts(net)
    wall = g.wall
    n = int((~wall).sum())
    pos = net.pos[:n] * [1, 1, -1]
    v = velocity * [1, 1, -1]
    zero = np.zeros((n, 6))
    lo, hi = pos.min(axis=0) - 1, pos.max(axis=0) + 1
    with open(folder / "packing.data", "w") as fh:
        fh.write(f"{n} 0 {lo[0]} {lo[1]} {lo[2]} {hi[0]} {hi[1]} {hi[2]}\n")
        np.savetxt(fh, np.column_stack([pos, v, net.radius[:n], zero, np.zeros(n)]),
                   fmt="%.10g")
    p = np.where(wall[net.i], net.j, net.i)
    other = np.where(wall[net.i], net.i, net.j)
    # a particle row's normal points from I to P, a wall row's from P to the wall
    sign = np.where(wall[net.j], 1.0, -1.0)
    normal = sign[:, None] * g.normal * [1, 1, -1]
    idx = np.where(wall[other], np.where(net.kind[other] == NodeKind.BOTTOM_WALL, -1, -2), other)
    cp = pos[p] + sign[:, None] * normal * net.radius[p][:, None]
    rows = np.column_stack([np.zeros(net.n_edges), p, idx, cp, np.zeros((net.n_edges, 2)),
                            net.force, np.zeros(net.n_edges), normal,
                            np.zeros((net.n_edges, 3))])
    with open(folder / "packing.fstat", "w") as fh:
        fh.write(f"# 0 1\n# {lo[0]} {lo[1]} {lo[2]} {hi[0]} {hi[1]} {hi[2]}\n# 1 1 0 0 0 0\n")
        np.savetxt(fh, rows, fmt="%.10g")


def run_mercurycg(binary: str, net, velocity, side: int) -> tuple[float, float]:
    """MercuryCG's wall-clock and CPU seconds on the same stack and grid."""
    with tempfile.TemporaryDirectory() as tmp:
        write_mercury_3d(net, velocity, Path(tmp))
        box = f"{2.0 * side:g}"
        cmd = [binary, "packing", "-coordinates", "XYZ", "-function", "Gauss", "-w", "1",
               "-x", "0", box, "-y", "0", box, "-z", f"{-2.0 * side:g}", "0", "-n", str(side),
               "-o", "bench.stat"]
        t, c = time.perf_counter(), _children_cpu()
        subprocess.run(cmd, cwd=tmp, check=True, capture_output=True)
        return time.perf_counter() - t, _children_cpu() - c


def _children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--side", type=int, default=100)
    ap.add_argument("--mercurycg", default=None, help="path of a MercuryCG binary")
    ap.add_argument("--mercury-side", type=int, default=40)
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    small = cubic(4)
    run_gnet(small, 4, rng.normal(size=(small.n_nodes, 3)))  # compile
    net, t_build, _ = timed(lambda: cubic(args.side))
    vel = rng.normal(size=(net.n_nodes, 3))
    f, t, cpu = run_gnet(net, args.side, vel)
    print(f"gnet coarse_grain: {args.side ** 3} spheres, {net.n_edges} contacts, grid "
          f"{'x'.join(map(str, f.grid.shape))}: {t:.1f} s wall, {cpu:.1f} s CPU (network "
          f"built in {t_build:.1f} s)")
    if args.mercurycg:
        s = args.mercury_side
        flat = non_periodic(cubic(s))
        v = rng.normal(size=(flat.n_nodes, 3))
        _, t_gnet, c_gnet = run_gnet(flat, s, v)
        t_cg, c_cg = run_mercurycg(args.mercurycg, flat, v[: s ** 3], s)
        print(f"side {s} ({s ** 3} spheres, {flat.n_edges} contacts, grid {s}^3): gnet "
              f"{t_gnet:.2f} s wall / {c_gnet:.2f} s CPU, MercuryCG {t_cg:.2f} s wall / "
              f"{c_cg:.2f} s CPU (reading its text files included)")


if __name__ == "__main__":
    main()

"""Time of the mechanics (gnet.analysis.mechanics) on 10^6 particles, 2D and 3D, as a
ratio to gnet.node_F_q on the same network (a baseline run in the same process).

Each function alone (computing its own contact geometry and moments), then the four as
packing_tables(mechanics=MechanicsOptions()) runs them: the geometry (mechanics.contacts) and the
moments (mechanics.moments) once, shared.

    python benchmarks/bench_mechanics.py [--side 100]

3D: a simple cubic stack of side^3 spheres (periodic in x and y, between two wall planes
normal to z; vertical contacts carry 2, in-plane contacts 0.3). 2D: the triangular
reference packing of gnet.packings with 1000 x 1000 discs.
"""

import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from _timing import best  # noqa: E402

from gnet.analysis import mechanics  # noqa: E402
from gnet.analysis.forces import node_F_q  # noqa: E402
from gnet.network import BOTTOM_WALL_ID, TOP_WALL_ID, packing_network  # noqa: E402
from gnet.packings import triangular_packing  # noqa: E402


def cubic(side: int, overlap: float = 1e-3):
    n = side ** 3
    k, i, j = np.meshgrid(*(np.arange(side),) * 3, indexing="ij")
    k, i, j = k.ravel(), i.ravel(), j.ravel()
    pitch = 2 - overlap
    pos = np.column_stack([2.0 * i + 1, 2.0 * j + 1, 1.0 + k * pitch])
    idx = np.arange(n)

    def at(kk, ii, jj):
        return (kk * side + ii) * side + jj

    down = k + 1 < side
    ci = [idx[down], idx, idx, idx[k == 0], idx[k == side - 1]]
    cj = [at(k[down] + 1, i[down], j[down]), at(k, (i + 1) % side, j),
          at(k, i, (j + 1) % side), np.full((k == 0).sum(), TOP_WALL_ID),
          np.full((k == side - 1).sum(), BOTTOM_WALL_ID)]
    fn = [np.full(down.sum(), 2.0), np.full(n, 0.3), np.full(n, 0.3),
          np.full((k == 0).sum(), 2.0), np.full((k == side - 1).sum(), 2.0)]
    z_bottom = 1.0 + (side - 1) * pitch + 1 - overlap
    return packing_network(pos, np.ones(n), np.concatenate(ci), np.concatenate(cj),
                           np.concatenate(fn), box_x=2.0 * side, box_y=2.0 * side,
                           wall_y=(overlap, z_bottom))


def run(net, label):
    base = best(lambda: node_F_q(net), 2)
    st = mechanics.stress(net)
    rows = {"stress": best(lambda: mechanics.stress(net), 2),
            "packing_stress": best(lambda: mechanics.packing_stress(net), 2),
            "fabric": best(lambda: mechanics.fabric(net), 2),
            "force_chains": best(lambda: mechanics.force_chains(net, particle_stress=st), 2)}
    print(f"{label}: {net.n_nodes - 2} particles, {net.n_edges} contacts; node_F_q {base:.2f} s")
    for name, t in rows.items():
        print(f"  {name:15s} {t:6.2f} s  = {t / base:5.2f} x node_F_q")
    total = sum(rows.values())
    print(f"  {'all four alone':15s} {total:6.2f} s  = {total / base:5.2f} x node_F_q")

    def shared():
        geo = mechanics.contacts(net)
        W = mechanics.moments(net, geo)
        st = mechanics.stress(net, moments=W)
        mechanics.packing_stress(net, moments=W)
        mechanics.fabric(net, geometry=geo)
        mechanics.force_chains(net, particle_stress=st, geometry=geo)

    # packing_tables before the sharing: stress, then force_chains given the stress (its
    # own geometry), packing_stress and fabric (their own moments and geometry)
    def separate():
        st = mechanics.stress(net)
        mechanics.force_chains(net, particle_stress=st)
        mechanics.packing_stress(net)
        mechanics.fabric(net)

    t_sep, t_sh = best(separate, 2), best(shared, 2)
    print(f"  {'separate':15s} {t_sep:6.2f} s  = {t_sep / base:5.2f} x node_F_q")
    print(f"  {'shared':15s} {t_sh:6.2f} s  = {t_sh / base:5.2f} x node_F_q  "
          f"(separate / shared = {t_sep / t_sh:.2f})")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--side", type=int, default=100, help="3D stack side (default 100: 10^6)")
    ap.add_argument("--nx", type=int, default=1000, help="2D packing width (default 1000)")
    args = ap.parse_args()
    run(cubic(args.side), "3D simple cubic stack")
    run(triangular_packing(args.nx, args.nx), "2D triangular packing")


if __name__ == "__main__":
    main()

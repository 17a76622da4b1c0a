"""Benchmark: the network's shape (issue 24) against the libraries called directly.

    python benchmarks/bench_topology.py [--contacts 100000] [--nodes 100000]
                                        [--particles 1000000] [--repeats 3]

The packings are gnet's triangular packing made disordered (bench_analyze.synthetic:
jittered centres, exponential forces, 5 % rattlers), so the flag complex has its full
share of triangles. Three rows, each a ratio against a baseline in the same process on the
same graph:

* persistence of a packing with ~``--contacts`` contacts: :func:`gnet.analysis.persistence`
  (both the diagram and the Betti curves with the Euler check) against GUDHI alone
  (``SimplexTree.insert_batch`` of the same edges, ``expansion(2)``,
  ``compute_persistence``);
* communities of a packing of ~``--nodes`` particles: :func:`gnet.analysis.communities`
  (canonical order, table of sizes and shapes) against igraph's ``community_leiden`` on the
  same graph and weights, and with ``--leidenalg`` ``leidenalg.find_partition``, the other
  maintained Leiden, once, with the Σ of inner signed weights each reaches (``Q_sum``);
* ``.vtu`` writing of a ``--particles`` packing with F, q, Z and a label per particle and
  force, q_c per contact: :func:`gnet.io.vtk.write_vtu` against ``meshio.write`` of the
  bare points and line cells.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

sys.path[:0] = [str(Path(__file__).resolve().parent), str(Path(__file__).resolve().parents[1])]
from _timing import best  # noqa: E402
from bench_analyze import synthetic  # noqa: E402


def side_for(count: int, per_node: float) -> int:
    return max(4, int(round(np.sqrt(count / per_node))))


def bench_persistence(contacts: int, repeats: int) -> dict:
    import gudhi

    from gnet.analysis.persistence import force_graph, persistence

    net = synthetic(side_for(contacts, 3.0))
    i, j, f = force_graph(net)

    def library():
        st = gudhi.SimplexTree()
        st.insert_batch(np.vstack([i, j]).astype(np.int32), -f)
        st.expansion(2)
        st.compute_persistence(homology_coeff_field=2, persistence_dim_max=True)
        return [st.persistence_intervals_in_dimension(k) for k in range(3)]

    gnet_t = best(lambda: persistence(net), repeats)
    lib_t = best(library, repeats)
    return {"what": f"persistence, {len(f)} contacts (flag complex)", "gnet_s": gnet_t,
            "library_s": lib_t, "ratio": gnet_t / lib_t}


def bench_communities(nodes: int, repeats: int, leidenalg_too: bool) -> list[dict]:
    import random

    import igraph

    from gnet.analysis.communities import communities

    net = synthetic(side_for(nodes, 1.0))
    walls = net.kind > 0
    keep = (net.force > 0) & ~walls[net.i] & ~walls[net.j]
    f = net.force[keep]
    weights = (f - f.mean()).tolist()
    g = igraph.Graph(n=net.n_nodes, edges=np.column_stack([net.i[keep], net.j[keep]]).tolist())
    what = f"communities, {int((~walls).sum())} particles, {int(keep.sum())} contacts"

    def library():
        igraph.set_random_number_generator(random.Random(0))
        return g.community_leiden(objective_function="CPM", weights=weights, resolution=0.0,
                                  n_iterations=-1, node_weights=[1.0] * g.vcount())

    def inner(membership) -> float:
        m = np.asarray(membership)
        return float(np.sum(np.asarray(weights)[m[net.i[keep]] == m[net.j[keep]]]))

    gnet_t = best(lambda: communities(net, gamma=1.0), repeats)
    lib_t = best(library, repeats)
    rows = [{"what": what + " (igraph)", "gnet_s": gnet_t, "library_s": lib_t,
             "ratio": gnet_t / lib_t, "Q_sum": inner(library().membership)}]
    if not leidenalg_too:
        return rows
    import leidenalg  # the other maintained Leiden (not a dependency), for the record

    def other():
        return leidenalg.find_partition(g, leidenalg.CPMVertexPartition, weights=weights,
                                        resolution_parameter=0.0, seed=0, n_iterations=-1)

    t0 = time.perf_counter()
    found = other()
    other_t = time.perf_counter() - t0
    rows.append({"what": what + " (leidenalg instead)", "gnet_s": gnet_t,
                 "library_s": other_t, "ratio": gnet_t / other_t,
                 "Q_sum": inner(found.membership)})
    return rows


def bench_vtu(particles: int, repeats: int) -> dict:
    import meshio

    from gnet.io.vtk import write_vtu

    net = synthetic(side_for(particles, 1.0))
    rng = np.random.default_rng(0)
    n = net.n_nodes
    parts = pd.DataFrame({"node": np.arange(n - 2), "F": rng.exponential(1.0, n - 2),
                          "q": rng.uniform(size=n - 2), "Z": rng.integers(0, 7, n - 2),
                          "community": rng.integers(0, 1000, n - 2)})
    contacts = pd.DataFrame({"q_c": rng.uniform(size=net.n_edges)})
    points = np.column_stack([net.pos, np.zeros(n)])
    bare = meshio.Mesh(points, [("line", np.column_stack([net.i, net.j]))])
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "p.vtu"
        gnet_t = best(lambda: write_vtu(net, out, particles=parts, contacts=contacts), repeats)
        size = out.stat().st_size
        lib_t = best(lambda: meshio.write(Path(tmp) / "bare.vtu", bare), repeats)
    return {"what": f".vtu of {n - 2} particles, {net.n_edges} contacts ({size / 1e6:.0f} MB)",
            "gnet_s": gnet_t, "library_s": lib_t, "ratio": gnet_t / lib_t}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--contacts", type=int, default=100_000)
    ap.add_argument("--nodes", type=int, default=100_000)
    ap.add_argument("--particles", type=int, default=1_000_000)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--leidenalg", action="store_true",
                    help="also time leidenalg's Leiden on the same graph, once (slow)")
    a = ap.parse_args()
    print(f"load average before: {os.getloadavg()[0]:.1f}")
    rows = []
    for run in (lambda: [bench_persistence(a.contacts, a.repeats)],
                lambda: bench_communities(a.nodes, a.repeats, a.leidenalg),
                lambda: [bench_vtu(a.particles, a.repeats)]):
        for row in run():
            rows.append(row)
            print(row, f"(load {os.getloadavg()[0]:.1f})", flush=True)
    print(pd.DataFrame(rows).to_string(index=False, float_format=lambda v: f"{v:.3g}"))
    print(f"load average after: {os.getloadavg()[0]:.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

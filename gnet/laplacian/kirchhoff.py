"""The Kirchhoff view of a solved network: current conservation at every free node
(KCL), path independence of the potential (KVL), and KVL around every fundamental cycle
without the displacements."""

from __future__ import annotations

import numpy as np

from gnet.laplacian.solver import edge_forces
from gnet.network import ForceNetwork


def _require_solved(net: ForceNetwork, what: str) -> None:
    if net.displacement is None:
        raise ValueError(f"{what}: the network has no displacements; solve it first "
                         "(gnet.laplacian.solve)")


def kcl_residual(net: ForceNetwork, fixed=None) -> np.ndarray:
    """Kirchhoff's current law: the net force on every free node, shape (N_free,).

    Σ_e ±f_e over the edges at the node (+ for edges leaving it as i). Zero to round-off
    for a solved network; compare with the typical force scale (e.g. ``abs(f).max()``).
    ``fixed`` (bool mask or indices) defaults to the ``fixed`` nodes of the last solve;
    floating nodes (NaN displacement) are skipped.
    """
    _require_solved(net, "kcl_residual")
    n = net.n_nodes
    if fixed is None:
        if net.fixed is None:
            raise ValueError("kcl_residual: the network records no fixed nodes; pass fixed=")
        mask = np.asarray(net.fixed, bool)
    else:
        f = np.asarray(fixed)
        mask = f.astype(bool) if f.dtype == bool else np.isin(np.arange(n), f)
    net_force = np.bincount(net.i, weights=net.force, minlength=n) - np.bincount(
        net.j, weights=net.force, minlength=n)
    free = ~mask & np.isfinite(net.displacement)
    return net_force[free]


def kvl_residual(net: ForceNetwork) -> np.ndarray:
    """Kirchhoff's voltage law / Hooke's law: f_e − k_e (y_i − y_j), shape (E,).

    Zero when every edge force derives from one single-valued displacement field (the
    paper's "each y_{i,j} well-defined"), which is path independence of the potential:
    around any closed loop the strains f/k sum to zero. Edges at excluded floating nodes
    give 0."""
    _require_solved(net, "kvl_residual")
    return net.force - edge_forces(net, net.displacement)


def loop_residual(net: ForceNetwork) -> np.ndarray:
    """Σ of strains f/k around every fundamental cycle of the network, shape (cycles,).

    An independent check of KVL that never uses the displacements: it takes a spanning
    tree (networkx) and closes one loop per non-tree edge."""
    import networkx as nx

    g = nx.Graph()
    g.add_nodes_from(range(net.n_nodes))
    strain = net.force / net.stiffness
    for e, (a, b) in enumerate(zip(net.i.tolist(), net.j.tolist())):
        g.add_edge(a, b, e=e)
    # potentials along a BFS tree, then every non-tree edge closes one loop
    pot = np.full(net.n_nodes, np.nan)
    tree = set()
    for root in range(net.n_nodes):
        if np.isfinite(pot[root]):
            continue
        pot[root] = 0.0
        for u, v in nx.bfs_edges(g, root):
            e = g.edges[u, v]["e"]
            sgn = 1.0 if net.i[e] == u else -1.0  # y_u − y_v = ±strain
            pot[v] = pot[u] - sgn * strain[e]
            tree.add(e)
    loops = [e for e in range(net.n_edges) if e not in tree]
    loops = np.array(loops, dtype=np.int64)
    return strain[loops] - (pot[net.i[loops]] - pot[net.j[loops]])



"""Force-chain communities: modularity maximisation on the force-weighted contact graph with
the geographical null model (Bassett, Owens, Porter, Manning & Daniels, Soft Matter 11, 2731
(2015)), by the Leiden algorithm of igraph (``Graph.community_leiden``, its C core).

The modularity of a partition into communities c_i is

    Q = (1/2m) Σ_ij (W_ij − γ P_ij) δ(c_i, c_j),    P_ij = ρ A_ij,

W_ij the normal force of the contact ij, A_ij the contact adjacency (1 for a force-bearing
contact), ρ the mean force of the contacts, γ the resolution and 2m = Σ_ij W_ij. The null
model is nonzero only on contacts, so Q is the sum over the contacts inside communities of
(f − γρ), over Σ f: a contact stronger than γρ pulls its two particles together, a weaker
one pushes them apart. Leiden maximises exactly that sum as the Constant Potts Model at
resolution 0 on the signed weights f − γρ (``objective_function="CPM"``). igraph's Leiden
is 10–20 times faster than ``leidenalg``'s on these graphs (benchmarks/topology.md) and
found the same Q within 0.3 %.

Conventions
-----------
* The graph: the particles with at least one force-bearing contact (normal force > 0) with
  another particle; walls, wall particles and wall contact points are left out (their
  contacts too), and so are particles without such a contact (label −1).
* Reproducible: the Leiden run is seeded (``seed``) and iterated until an iteration
  changes nothing;
  the particles are put in a canonical order (by position, then file id) before it runs, so
  the labels do not depend on the order of the nodes or contacts. Communities are numbered
  by decreasing size, ties by their first particle in that order.
* Per community: ``size`` (particles), ``contacts`` (force-bearing contacts inside it),
  ``mean_force`` (mean normal force of those contacts; a community without an inner
  contact, a single particle, has the mean force of its particle's contacts), the
  gyration radius R_g = √(tr G) and ``anisotropy`` = 1 − √(λ_min/λ_max) of the gyration
  tensor G of its particle centres (0: round, 1: a straight line; 0 for a single
  particle). In a periodic box the centres are unwrapped along the community's contacts
  (minimum-image branch vectors), so a community across the boundary is measured whole.

Examples
--------
Two chains that do not touch are two communities:

>>> import numpy as np
>>> from gnet.network import ForceNetwork
>>> pos = np.array([[0., 0.], [0., 1.], [0., 2.], [5., 0.], [5., 1.], [5., 2.]])
>>> net = ForceNetwork(pos=pos, i=np.array([0, 1, 3, 4]), j=np.array([1, 2, 4, 5]),
...                    force=np.array([1., 2., 1., 2.]))
>>> communities(net, gamma=0.5).labels.tolist()
[0, 0, 0, 1, 1, 1]
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd
from scipy import sparse
from scipy.sparse import csgraph

from gnet.network import BOUNDARY_KINDS, ForceNetwork

__all__ = ["Communities", "communities", "community_sizes"]


@dataclasses.dataclass(frozen=True, eq=False)
class Communities:
    """The communities of one network (:func:`communities`): ``labels`` (N,) int, the
    community of every node (−1: not in the graph), ``table`` one row per community
    (``community``, ``size``, ``contacts``, ``mean_force``, ``gyration_radius``,
    ``anisotropy``), ``modularity`` Q, ``gamma`` and ``rho`` (the mean force of the null
    model)."""

    labels: np.ndarray
    table: pd.DataFrame
    modularity: float
    gamma: float
    rho: float


def _graph(net: ForceNetwork):
    """(nodes, keep): the edge indices ``keep`` of the force-bearing contacts between
    particles and the ``nodes`` they touch."""
    f = np.asarray(net.force, float)
    boundary = np.isin(net.kind, BOUNDARY_KINDS)
    keep = np.flatnonzero((f > 0) & (net.i != net.j) & ~boundary[net.i] & ~boundary[net.j])
    nodes = np.unique(np.concatenate([net.i[keep], net.j[keep]]))
    return nodes, keep


def _canonical(net: ForceNetwork, nodes: np.ndarray) -> np.ndarray:
    """The nodes in an order of their own: by position (first coordinate first), then id."""
    keys = [net.pos[nodes, k] for k in range(net.dim)][::-1]
    if net.id is not None:
        keys = [net.id[nodes], *keys]
    return nodes[np.lexsort(keys)]


def communities(net: ForceNetwork, *, gamma: float = 1.0, seed: int = 0) -> Communities:
    """Force-chain communities of ``net`` at resolution ``gamma`` (module docstring), one
    Leiden run seeded with ``seed``. A network without a force-bearing contact between
    particles is a ValueError."""
    if not np.isfinite(gamma) or gamma < 0:
        raise ValueError(f"gamma: expected a finite number >= 0, got {gamma!r}")
    nodes, keep = _graph(net)
    if len(keep) == 0:
        raise ValueError("communities: the network has no force-bearing contact between "
                         "particles; check the forces (all <= 0?) and the walls")
    order = _canonical(net, nodes)
    rank = np.full(net.n_nodes, -1)
    rank[order] = np.arange(len(order))
    a, b, f = rank[net.i[keep]], rank[net.j[keep]], np.asarray(net.force, float)[keep]
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    e = np.lexsort([f, hi, lo])  # a canonical contact order too
    rho = float(f.mean())
    member = _renumbered(_leiden(len(order), lo[e], hi[e], f[e] - gamma * rho, seed))
    labels = np.full(net.n_nodes, -1)
    labels[order] = member
    inside = labels[net.i[keep]] == labels[net.j[keep]]
    q = float((f[inside] - gamma * rho).sum() / f.sum())
    table = _table(net, labels, keep, inside)
    return Communities(labels=labels, table=table, modularity=q, gamma=float(gamma), rho=rho)


def _leiden(n: int, i: np.ndarray, j: np.ndarray, weight: np.ndarray, seed: int) -> np.ndarray:
    """igraph's Leiden (its C core) maximising Σ of the inner signed weights (CPM at
    resolution 0, every node of weight 1), iterated until an iteration changes nothing, its
    random numbers drawn from ``random.Random(seed)`` (igraph's generator restored after)."""
    import random

    import igraph

    g = igraph.Graph(n=n, edges=np.column_stack([i, j]).tolist())
    igraph.set_random_number_generator(random.Random(int(seed)))
    try:
        part = g.community_leiden(objective_function="CPM", weights=weight.tolist(),
                                  resolution=0.0, n_iterations=-1, node_weights=[1.0] * n)
    finally:
        igraph.set_random_number_generator(random)
    return np.asarray(part.membership)


def _renumbered(member: np.ndarray) -> np.ndarray:
    """Labels 0, 1, ... by decreasing size, ties by the first node (canonical order)."""
    _, first, inverse, counts = np.unique(member, return_index=True, return_inverse=True,
                                          return_counts=True)
    rank = np.lexsort([first, -counts])
    new = np.empty_like(rank)
    new[rank] = np.arange(len(rank))
    return new[inverse]


def _table(net: ForceNetwork, labels: np.ndarray, keep: np.ndarray,
           inside: np.ndarray) -> pd.DataFrame:
    k = int(labels.max()) + 1
    f = np.asarray(net.force, float)[keep]
    ci = labels[net.i[keep]]
    size = np.bincount(labels[labels >= 0], minlength=k)
    contacts = np.bincount(ci[inside], minlength=k)
    inner = np.bincount(ci[inside], weights=f[inside], minlength=k)
    # a community without an inner contact: the mean force of its particle's contacts
    touch = np.bincount(np.concatenate([ci, labels[net.j[keep]]]), minlength=k)
    touch_f = np.bincount(np.concatenate([ci, labels[net.j[keep]]]),
                          weights=np.concatenate([f, f]), minlength=k)
    mean_force = np.where(contacts > 0, inner / np.maximum(contacts, 1),
                          touch_f / np.maximum(touch, 1))
    rg, aniso = _shape(net, labels, keep[inside], k)
    return pd.DataFrame({"community": np.arange(k), "size": size, "contacts": contacts,
                         "mean_force": mean_force, "gyration_radius": rg, "anisotropy": aniso})


def _unwrapped(net: ForceNetwork, labels: np.ndarray, inner: np.ndarray) -> np.ndarray:
    """Node positions with every community unwrapped along its inner contacts (a periodic
    box), else the positions as they are."""
    if all(v is None for v in (net.box_x, net.box_y, net.box_z)):
        return np.asarray(net.pos, float)
    n = net.n_nodes
    branch = net.branch()[inner]
    i, j = net.i[inner], net.j[inner]
    # a virtual root n joined to the first node of every piece (connected by inner
    # contacts) of a community: BFS reaches the rest of each piece through its contacts
    w = np.arange(1, len(inner) + 1, dtype=float)
    inner_graph = sparse.coo_matrix((w, (i, j)), shape=(n, n))
    _, piece = csgraph.connected_components(inner_graph, directed=False)
    member = np.flatnonzero(labels >= 0)
    _, first = np.unique(piece[member], return_index=True)
    roots = member[first]
    adj = sparse.coo_matrix((np.concatenate([w, w, np.zeros(len(roots)) - 1.0]),
                             (np.concatenate([i, j, np.full(len(roots), n)]),
                              np.concatenate([j, i, roots]))), shape=(n + 1, n + 1)).tocsr()
    adj.sum_duplicates()
    order, pred = csgraph.breadth_first_order(adj, n, directed=True)
    pos = np.asarray(net.pos, float).copy()
    edge = {}
    for k, (a, b) in enumerate(zip(i.tolist(), j.tolist())):
        edge.setdefault((a, b), (k, 1.0))
        edge.setdefault((b, a), (k, -1.0))
    for v in order[1:].tolist():
        p = int(pred[v])
        if p == n:
            continue
        k, sign = edge[(p, v)]
        pos[v] = pos[p] + sign * branch[k]
    return pos


def _shape(net: ForceNetwork, labels: np.ndarray, inner: np.ndarray, k: int):
    """Gyration radius and anisotropy of every community."""
    member = labels >= 0
    pos = _unwrapped(net, labels, inner)[member]
    lab = labels[member]
    size = np.bincount(lab, minlength=k).astype(float)
    centre = np.stack([np.bincount(lab, weights=pos[:, a], minlength=k)
                       for a in range(net.dim)], axis=1) / size[:, None]
    r = pos - centre[lab]
    gyr = np.zeros((k, net.dim, net.dim))
    for a in range(net.dim):
        for b in range(net.dim):
            gyr[:, a, b] = np.bincount(lab, weights=r[:, a] * r[:, b], minlength=k) / size
    lam = np.clip(np.linalg.eigvalsh(gyr), 0.0, None)
    rg = np.sqrt(lam.sum(axis=1))
    top = lam[:, -1]
    ratio = np.divide(lam[:, 0], top, out=np.ones(k), where=top > 0)
    return rg, 1.0 - np.sqrt(ratio)


def community_sizes(net: ForceNetwork, gammas, *, seed: int = 0) -> pd.DataFrame:
    """The community-size distribution over the resolutions ``gammas``: one row per
    (``gamma``, ``size``) with ``count`` communities of that size, the number of
    ``communities`` and the ``modularity`` at that γ."""
    rows = []
    for gamma in gammas:
        c = communities(net, gamma=float(gamma), seed=seed)
        sizes, counts = np.unique(c.table["size"], return_counts=True)
        rows.append(pd.DataFrame({"gamma": c.gamma, "size": sizes, "count": counts,
                                  "communities": len(c.table), "modularity": c.modularity}))
    return pd.concat(rows, ignore_index=True)

"""Nodes with no path through the network to a fixed node (rattlers, floating clusters),
which make L_FF singular: found by union-find, reported by :class:`FloatingNodesError`.

The plain scipy version is :func:`gnet.laplacian.reference.floating_nodes`."""

from __future__ import annotations

import numba
import numpy as np


class FloatingNodesError(ValueError):
    """Some nodes have no path to a fixed node: the Laplacian is singular.

    ``.nodes`` holds their indices."""

    def __init__(self, nodes: np.ndarray, n_components: int):
        self.nodes = np.asarray(nodes)
        shown = ", ".join(str(int(v)) for v in self.nodes[:20])
        more = f" and {self.nodes.size - 20} more" if self.nodes.size > 20 else ""
        super().__init__(
            f"{self.nodes.size} node(s) in {n_components} cluster(s) have no path to a fixed "
            f"node (rattlers or floating clusters), so the Laplacian is singular: nodes "
            f"{shown}{more}. Remove them, connect them, or pass on_floating='exclude' to "
            f"solve without them."
        )


@numba.njit(cache=True)
def floating_nodes(n, i, j, is_fixed):
    """The nodes with no path to a fixed node, in increasing order, and the number of
    clusters they form: ``(nodes, n_clusters)``.

    Union-find over the edges (each root is the smallest node of its set, paths halved),
    O(E α(N)) in one pass, without building a graph; self-loops and duplicate edges are
    harmless. scipy's connected components are the reference
    (:func:`gnet.laplacian.reference.floating_nodes`)."""
    parent = np.arange(n)
    for e in range(i.size):
        a = i[e]
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        b = j[e]
        while parent[b] != b:
            parent[b] = parent[parent[b]]
            b = parent[b]
        if a < b:
            parent[b] = a
        elif b < a:
            parent[a] = b
    # parent[v] <= v throughout, so one pass in increasing order finds every root
    for v in range(n):
        parent[v] = parent[parent[v]]
    anchored = np.zeros(n, np.bool_)
    for v in range(n):
        if is_fixed[v]:
            anchored[parent[v]] = True
    n_float = 0
    n_clusters = 0
    for v in range(n):
        if not anchored[parent[v]]:
            n_float += 1
            if parent[v] == v:
                n_clusters += 1
    nodes = np.empty(n_float, np.int64)
    t = 0
    for v in range(n):
        if not anchored[parent[v]]:
            nodes[t] = v
            t += 1
    return nodes, n_clusters



"""Plain numpy/scipy versions of the numba kernels of :mod:`gnet.laplacian`, slow and
short, for the tests to compare the fast code with (as pyamg keeps ``graph_ref.py``
beside ``graph.py``). Nothing in the library calls them."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp


def reduced_pattern(i, j, red, fixed_pos, nf, k):
    """The pattern analysis and assembly of :func:`gnet.laplacian.pattern.reduced_pattern`
    and :func:`~gnet.laplacian.pattern.assemble_lower`: COO entries of the lower
    triangle of L_FF, scipy's CSC conversion, and the values by ``np.bincount``.

    ``red``: reduced index of every node (−1 unless free), ``fixed_pos``: position of
    every node among the fixed ones (−1 unless fixed), ``k`` (E,): spring constants.
    Returns ``indptr, indices, low, (rhs_edge, rhs_free, rhs_fixed)``."""
    a, b = red[i], red[j]
    ff = (a >= 0) & (b >= 0) & (a != b)  # a self-loop adds nothing (B's row is 0)
    fa = (a >= 0) & (fixed_pos[j] >= 0)
    fb = (b >= 0) & (fixed_pos[i] >= 0)
    e_ff = np.flatnonzero(ff)
    lo, hi = np.minimum(a[ff], b[ff]), np.maximum(a[ff], b[ff])
    rows = np.concatenate([a[ff], b[ff], hi, a[fa], b[fb]])
    cols = np.concatenate([a[ff], b[ff], lo, a[fa], b[fb]])
    edges = np.concatenate([e_ff, e_ff, e_ff, np.flatnonzero(fa), np.flatnonzero(fb)])
    signs = np.concatenate([np.ones(2 * e_ff.size), -np.ones(e_ff.size),
                            np.ones(fa.sum() + fb.sum())])
    pattern = sp.coo_matrix((np.ones(rows.size), (rows, cols)), shape=(nf, nf)).tocsc()
    pattern.sum_duplicates()
    pattern.sort_indices()
    pos = {(int(r), int(c)): p for c in range(nf)
           for p, r in zip(range(pattern.indptr[c], pattern.indptr[c + 1]),
                           pattern.indices[pattern.indptr[c]:pattern.indptr[c + 1]])}
    entry = np.array([pos[(int(r), int(c))] for r, c in zip(rows, cols)], dtype=np.int64)
    low = np.bincount(entry, weights=k[edges] * signs, minlength=pattern.nnz)
    rhs = (np.flatnonzero(fa).tolist() + np.flatnonzero(fb).tolist(),
           np.concatenate([a[fa], b[fb]]), np.concatenate([fixed_pos[j[fa]], fixed_pos[i[fb]]]))
    return pattern.indptr, pattern.indices, low, rhs


def nested_dissection(x, y, ptr, adj, leaf):
    """The plain recursive nested dissection :func:`gnet.laplacian.ordering.nested_dissection`
    implements: split at the median of the longer extent (the first half = the first
    m//2 of a stable argsort, kept in node order), separator = first-half nodes with a
    neighbour in the second half, order = first half, second half, separator; sets of
    <= leaf nodes as they are. ``ptr, adj``: every node's neighbours (CSR, both
    directions of every edge)."""
    def rec(seg):
        if seg.size <= leaf:
            return list(seg)
        xs, ys = x[seg], y[seg]
        key = xs if np.ptp(xs) >= np.ptp(ys) else ys
        first = np.zeros(seg.size, bool)
        first[np.argsort(key, kind="stable")[: seg.size // 2]] = True
        a, b = seg[first], seg[~first]
        in_b = np.zeros(x.size, bool)
        in_b[b] = True
        sep = np.array([v for v in a if in_b[adj[ptr[v]:ptr[v + 1]]].any()], np.int64)
        rest = np.setdiff1d(a, sep)
        return rec(rest) + rec(b) + list(sep)

    return np.array(rec(np.arange(x.size)), np.int64)


def floating_nodes(n, i, j, fixed):
    """The floating-node check of :func:`gnet.laplacian.floating.floating_nodes` by
    scipy's connected components: ``(nodes, n_clusters)``, the nodes in no component
    with a fixed node (``fixed``: their indices) and the number of such components."""
    import scipy.sparse.csgraph as csgraph

    adj = sp.coo_matrix((np.ones(i.size), (i, j)), shape=(n, n))
    ncomp, labels = csgraph.connected_components(adj, directed=False)
    anchored = np.zeros(ncomp, bool)
    anchored[labels[fixed]] = True
    return np.flatnonzero(~anchored[labels]), int((~anchored).sum())

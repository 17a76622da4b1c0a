"""A fill-reducing elimination order by geometric nested dissection, in numba: sets split
at the median of their longer coordinate extent (bucket counts and a quickselect, no
sort), separators eliminated last.

The plain recursive version is :func:`gnet.laplacian.reference.nested_dissection`."""

from __future__ import annotations

import numba
import numpy as np

#: Free nodes from which ``ordering="auto"`` uses nested dissection (when positions are known).
ND_MIN_NODES = 20_000
#: Largest node set nested dissection eliminates as it is (in node order): about the fill
#: of 16 with one dissection level less (benchmarks/README.md).
ND_LEAF = 32


@numba.njit(cache=True)
def kth_smallest(key, k):
    """The k-th smallest value (0-based) of ``key``, which is reordered in place:
    quickselect with a three-way partition (ties, common on lattices, cost nothing),
    expected O(n), deterministic (median-of-three pivots)."""
    lo = 0
    hi = key.size - 1
    while hi > lo:
        a, b, c = key[lo], key[(lo + hi) // 2], key[hi]
        pivot = max(min(a, b), min(max(a, b), c))
        lt, p, gt = lo, lo, hi
        while p <= gt:
            if key[p] < pivot:
                key[lt], key[p] = key[p], key[lt]
                lt += 1
                p += 1
            elif key[p] > pivot:
                key[gt], key[p] = key[p], key[gt]
                gt -= 1
            else:
                p += 1
        if k < lt:
            hi = lt - 1
        elif k > gt:
            lo = gt + 1
        else:
            return pivot
    return key[k]


@numba.njit(cache=True)
def bucket_split(key, nodes, half, v_lo, v_hi, counts, scratch, where, stamp, tag_a, tag_b):
    """Split a set at its median: ``stamp[nodes[t]] = tag_a`` for the ``half`` smallest
    values of ``key`` (values in [v_lo, v_hi]; ties at the median go to the first half in
    the set's order) and ``tag_b`` for the others, without sorting.

    Counts the values in min(``counts.size``, ``key.size``) equal-width buckets, then in
    one more pass stamps every value outside the bucket that holds the ``half``-th
    smallest (a bucket index is monotone in the value, so the buckets are ordered) and
    gathers that bucket's values (``scratch``) and positions (``where``; both hold at
    least ``key.size``), among which :func:`kth_smallest` finds the median. Two
    branch-free passes instead of a partition of the whole set."""
    m = key.size
    if v_hi <= v_lo:  # one value: all are ties, the first half in order
        for t in range(m):
            stamp[nodes[t]] = tag_a if t < half else tag_b
        return
    nb = min(counts.size, m)  # no more buckets than values: O(key.size) in all
    scale = nb / (v_hi - v_lo)
    counts[:nb] = 0
    for t in range(m):
        counts[min(int((key[t] - v_lo) * scale), nb - 1)] += 1
    below = 0
    bk = 0
    while below + counts[bk] <= half:
        below += counts[bk]
        bk += 1
    mb = 0
    for t in range(m):
        b = min(int((key[t] - v_lo) * scale), nb - 1)
        if b < bk:
            stamp[nodes[t]] = tag_a
        elif b > bk:
            stamp[nodes[t]] = tag_b
        else:
            scratch[mb] = key[t]
            where[mb] = t
            mb += 1
    med = kth_smallest(scratch[:mb], half - below)
    n_lt = below
    for q in range(mb):
        if scratch[q] < med:
            n_lt += 1
    n_eq = half - n_lt  # ties at the median that go first
    for q in range(mb):  # the median's bucket, in the set's order
        kv = key[where[q]]
        if kv < med or (kv == med and n_eq > 0):
            if kv == med:
                n_eq -= 1
            stamp[nodes[where[q]]] = tag_a
        else:
            stamp[nodes[where[q]]] = tag_b


@numba.njit(cache=True)
def nested_dissection(x, y, indptr, indices, leaf):
    """A fill-reducing elimination order by geometric nested dissection.

    Recursively splits a node set at the median of its longer coordinate extent (found by
    :func:`bucket_split`, not by sorting; ties at the median go to the first half in node
    order); the nodes of the first half that have a neighbour in the second half form the
    separator, which is eliminated after both halves, and sets of at most ``leaf`` nodes
    are eliminated in node order. For planar-like networks (lattices, contact graphs) this
    gives the O(n log n) fill of nested dissection, less than CHOLMOD's AMD
    (benchmarks/README.md).
    ``x, y`` (n,): node coordinates; ``indptr, indices``: the lower triangle of the
    pattern in CSC form (column c lists rows r >= c, every edge once, from its smaller
    end; the diagonal and self-loops are ignored), as :func:`reduced_pattern` builds
    it. Returns a permutation of 0..n-1.

    Every set is kept in increasing node order (a stable partition, no sort), so that the
    neighbour lists are read in memory order; the coordinates travel with the nodes (no
    level gathers them by node index), and each split makes three passes over its set:
    count the median's buckets, stamp the halves (:func:`bucket_split`), then find the
    separator and place the halves in the other of two buffers while taking their extents (one
    pass, as the pattern is the lower triangle).
    """
    n = x.size
    # two sets of buffers, (node, x, y) in each; a set is read from one and its halves are
    # written to the other, which its sub-sets then read (no copy back)
    bn = np.empty((2, n), np.int64)
    bx = np.empty((2, n))
    by = np.empty((2, n))
    bn[0] = np.arange(n)
    bx[0] = x
    by[0] = y
    out = np.empty(n, np.int64)
    stamp = np.full(n, -1, np.int64)
    in_sep = np.zeros(n, np.bool_)
    sep = np.empty(n, np.int64)  # a set's separator, in node order
    scratch = np.empty(n)  # for the median search
    where = np.empty(n, np.int64)
    counts = np.empty(1024, np.int64)
    # pending sets, depth-first: at most depth + 1 <= 64 of them. Each has its range
    # [lo, hi) in buffer `buf`, the end of its place in `out`, and its coordinate extents.
    st_i = np.empty((130, 4), np.int64)  # lo, hi, end, buf
    st_f = np.empty((130, 4))  # x_lo, x_hi, y_lo, y_hi
    st_i[0] = (0, n, n, 0)
    st_f[0] = (x.min(), x.max(), y.min(), y.max()) if n else (0.0, 0.0, 0.0, 0.0)
    top = 1
    task = 0
    while top > 0:
        top -= 1
        lo, hi, end, src = st_i[top, 0], st_i[top, 1], st_i[top, 2], st_i[top, 3]
        x_lo, x_hi, y_lo, y_hi = st_f[top, 0], st_f[top, 1], st_f[top, 2], st_f[top, 3]
        m = hi - lo
        if m <= leaf:
            out[end - m:end] = bn[src, lo:hi]
            continue
        dst = 1 - src
        use_x = (x_hi - x_lo) >= (y_hi - y_lo)
        key = bx[src] if use_x else by[src]
        half = m // 2
        task += 1
        tag_a, tag_b = 2 * task, 2 * task + 1
        bucket_split(key[lo:hi], bn[src, lo:hi], half, x_lo if use_x else y_lo,
                      x_hi if use_x else y_hi, counts, scratch, where, stamp, tag_a, tag_b)
        # one pass: find the separator and place every node. Column c lists only rows
        # r > c (lower triangle), and the set is in increasing node order, so when c is
        # reached every edge that can put it into the separator has been seen. A goes to
        # [lo, lo + n_a) of the other buffer, B to [lo + half, hi) (a gap between them
        # when n_sep > 0: the sub-sets only read their own ranges), the separator to
        # `sep` and then, in the same order, to the end of this set's place in `out`.
        n_sep = 0
        ia, ib = lo, lo + half
        ax_lo, ax_hi, ay_lo, ay_hi = np.inf, -np.inf, np.inf, -np.inf  # extents of A
        bx_lo, bx_hi, by_lo, by_hi = np.inf, -np.inf, np.inf, -np.inf  # and of B
        nd, xd, yd = bn[dst], bx[dst], by[dst]
        for t in range(lo, hi):
            c = bn[src, t]
            s_c = stamp[c]
            for p in range(indptr[c], indptr[c + 1]):
                r = indices[p]
                if s_c == tag_a and stamp[r] == tag_b:
                    in_sep[c] = True
                elif s_c == tag_b and stamp[r] == tag_a:
                    in_sep[r] = True
            if in_sep[c]:
                sep[n_sep] = c
                n_sep += 1
                in_sep[c] = False
                continue
            vx, vy = bx[src, t], by[src, t]
            if s_c == tag_a:
                nd[ia], xd[ia], yd[ia] = c, vx, vy
                ia += 1
                ax_lo, ax_hi = min(ax_lo, vx), max(ax_hi, vx)
                ay_lo, ay_hi = min(ay_lo, vy), max(ay_hi, vy)
            else:
                nd[ib], xd[ib], yd[ib] = c, vx, vy
                ib += 1
                bx_lo, bx_hi = min(bx_lo, vx), max(bx_hi, vx)
                by_lo, by_hi = min(by_lo, vy), max(by_hi, vy)
        out[end - n_sep:end] = sep[:n_sep]
        n_a = half - n_sep
        n_b = m - half
        st_i[top] = (lo, lo + n_a, end - n_sep - n_b, dst)
        st_f[top] = (ax_lo, ax_hi, ay_lo, ay_hi)
        top += 1
        st_i[top] = (lo + half, hi, end - n_sep, dst)
        st_f[top] = (bx_lo, bx_hi, by_lo, by_hi)
        top += 1
    return out



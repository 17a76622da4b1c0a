"""The reduced system L_FF y_F = b as sparse arrays, in numba: its lower-triangle CSC
pattern with a scatter map from edges to entries (built once per pattern), its values
for given spring constants, its renumbering, its full symmetric form and its residual.

The plain numpy/scipy version of the pattern analysis is
:func:`gnet.laplacian.reference.reduced_pattern`."""

from __future__ import annotations

import numba
import numpy as np

#: Bound on free nodes + edges (an upper bound of the reduced matrix's entries, which the
#: scatter map indexes with int32).
MAX_ENTRIES = 2**31


@numba.njit(cache=True)
def reduced_pattern(i, j, red, fixed_pos, nf):
    """The CSC pattern of the lower triangle of L_FF and where every edge adds to it.

    ``red``: reduced index of every node (−1 unless free), ``fixed_pos``: position of
    every node among the fixed ones (−1 unless fixed). Column c holds its diagonal first,
    then the rows > c of its free neighbours, sorted, duplicate edges merged. Returns
    ``indptr, indices`` and per edge the data slots ``slot_a`` (diagonal of i's row),
    ``slot_b`` (diagonal of j's row) and ``slot_off`` (the off-diagonal entry), int32
    (half the memory of int64; needs nf + E < 2**31), −1 where the edge adds nothing there
    (all three for a self-loop); then the right-hand-side triplets (edge, free row,
    fixed position) of the edges from a free to a fixed node, those with i free first.
    O(E + nnz) (columns are sorted by insertion; their length is the node degree).
    """
    n_e = i.size
    count = np.ones(nf + 1, np.int64)  # the diagonal of every column
    count[0] = 0
    n_fa = 0
    n_fb = 0
    for e in range(n_e):
        a, b = red[i[e]], red[j[e]]
        if a >= 0 and b >= 0:
            if a != b:
                count[min(a, b) + 1] += 1
        elif a >= 0 and fixed_pos[j[e]] >= 0:
            n_fa += 1
        elif b >= 0 and fixed_pos[i[e]] >= 0:
            n_fb += 1
    raw_ptr = np.cumsum(count)
    raw_rows = np.empty(raw_ptr[nf], np.int64)
    raw_edge = np.full(raw_ptr[nf], -1, np.int64)
    fill = raw_ptr[:nf].copy()
    for c in range(nf):
        raw_rows[fill[c]] = c
        fill[c] += 1
    for e in range(n_e):
        a, b = red[i[e]], red[j[e]]
        if a >= 0 and b >= 0 and a != b:
            c = min(a, b)
            raw_rows[fill[c]] = max(a, b)
            raw_edge[fill[c]] = e
            fill[c] += 1
    # sort every column's rows (the diagonal stays first: rows >= c) and merge duplicates
    indptr = np.zeros(nf + 1, np.int64)
    indices = np.empty(raw_ptr[nf], np.int64)
    slot_of_raw = np.empty(raw_ptr[nf], np.int64)
    nnz = 0
    for c in range(nf):
        s, t = raw_ptr[c], raw_ptr[c + 1]
        for p in range(s + 2, t):  # insertion sort of raw_rows[s+1:t] with raw_edge
            r, ed = raw_rows[p], raw_edge[p]
            q = p - 1
            while q > s and raw_rows[q] > r:
                raw_rows[q + 1], raw_edge[q + 1] = raw_rows[q], raw_edge[q]
                q -= 1
            raw_rows[q + 1], raw_edge[q + 1] = r, ed
        for p in range(s, t):
            if p == s or raw_rows[p] != raw_rows[p - 1]:
                indices[nnz] = raw_rows[p]
                nnz += 1
            slot_of_raw[p] = nnz - 1
        indptr[c + 1] = nnz
    slot_a = np.full(n_e, -1, np.int32)  # int32: the caller checks nnz < 2**31
    slot_b = np.full(n_e, -1, np.int32)
    slot_off = np.full(n_e, -1, np.int32)
    for p in range(raw_ptr[nf]):
        if raw_edge[p] >= 0:
            slot_off[raw_edge[p]] = slot_of_raw[p]
    rhs_edge = np.empty(n_fa + n_fb, np.int64)
    rhs_free = np.empty(n_fa + n_fb, np.int64)
    rhs_fixed = np.empty(n_fa + n_fb, np.int64)
    ia = 0
    ib = n_fa
    for e in range(n_e):
        a, b = red[i[e]], red[j[e]]
        if a >= 0 and b >= 0:
            if a != b:  # a self-loop's spring is never stretched: it adds nothing
                slot_a[e] = indptr[a]
                slot_b[e] = indptr[b]
        elif a >= 0 and fixed_pos[j[e]] >= 0:
            slot_a[e] = indptr[a]
            rhs_edge[ia], rhs_free[ia], rhs_fixed[ia] = e, a, fixed_pos[j[e]]
            ia += 1
        elif b >= 0 and fixed_pos[i[e]] >= 0:
            slot_b[e] = indptr[b]
            rhs_edge[ib], rhs_free[ib], rhs_fixed[ib] = e, b, fixed_pos[i[e]]
            ib += 1
    return (indptr, indices[:nnz].copy(), slot_a, slot_b, slot_off,
            rhs_edge, rhs_free, rhs_fixed)


@numba.njit(cache=True)
def assemble_lower(k, slot_a, slot_b, slot_off, nnz):
    """Values of the lower triangle of L_FF (CSC order) for spring constants ``k``.

    The sums run in a fixed order (diagonals of the i ends of free-free edges, of their
    j ends, the off-diagonal entries, then the edges to fixed nodes, each pass in edge
    order), the order of the plain ``np.bincount`` assembly, so the values are bit for
    bit the same as that reference's."""
    low = np.zeros(nnz)
    n_e = k.size
    for e in range(n_e):
        if slot_off[e] >= 0:
            low[slot_a[e]] += k[e]
    for e in range(n_e):
        if slot_off[e] >= 0:
            low[slot_b[e]] += k[e]
    for e in range(n_e):
        if slot_off[e] >= 0:
            low[slot_off[e]] += -k[e]
    for e in range(n_e):
        if slot_off[e] < 0 and slot_a[e] >= 0:
            low[slot_a[e]] += k[e]
    for e in range(n_e):
        if slot_off[e] < 0 and slot_b[e] >= 0:
            low[slot_b[e]] += k[e]
    return low


@numba.njit(cache=True)
def permute_lower(indptr, indices, pinv):
    """The lower-triangle CSC pattern of A renumbered (``indptr, indices``: A's; index v
    becomes ``pinv[v]``), columns sorted, and ``moved`` (nnz,): the new position of
    every old entry."""
    n = indptr.size - 1
    nnz = indices.size
    count = np.zeros(n + 1, np.int64)
    for c in range(n):
        for p in range(indptr[c], indptr[c + 1]):
            count[min(pinv[c], pinv[indices[p]]) + 1] += 1
    new_ptr = np.cumsum(count)
    new_ind = np.empty(nnz, np.int64)
    moved = np.empty(nnz, np.int64)
    fill = new_ptr[:n].copy()
    for c in range(n):
        for p in range(indptr[c], indptr[c + 1]):
            a, b = pinv[c], pinv[indices[p]]
            col = min(a, b)
            new_ind[fill[col]] = max(a, b)
            moved[p] = fill[col]
            fill[col] += 1
    # sort every column by row (insertion sort: columns are as long as node degrees)
    order = np.empty(nnz, np.int64)  # the old entry now at each new position
    for p in range(nnz):
        order[moved[p]] = p
    for c in range(n):
        s, t = new_ptr[c], new_ptr[c + 1]
        for p in range(s + 1, t):
            r, o = new_ind[p], order[p]
            q = p - 1
            while q >= s and new_ind[q] > r:
                new_ind[q + 1], order[q + 1] = new_ind[q], order[q]
                q -= 1
            new_ind[q + 1], order[q + 1] = r, o
    for p in range(nnz):
        moved[order[p]] = p
    return new_ptr, new_ind, moved


@numba.njit(cache=True)
def moved_slots(slot, moved):
    """``slot`` (int32, −1 for none) with every entry position replaced by its new one."""
    out = np.empty(slot.size, np.int32)
    for e in range(slot.size):
        out[e] = moved[slot[e]] if slot[e] >= 0 else -1
    return out


@numba.njit(cache=True)
def symmetric_full(indptr, indices, lower):
    """The full symmetric matrix (CSC, sorted rows) whose lower triangle is given in CSC
    form: ``(indptr, indices, data)``, in O(nnz) without a COO round trip."""
    n = indptr.size - 1
    count = np.zeros(n + 1, np.int64)
    for c in range(n):
        count[c + 1] += indptr[c + 1] - indptr[c]
        for p in range(indptr[c], indptr[c + 1]):
            if indices[p] != c:
                count[indices[p] + 1] += 1
    ptr = np.cumsum(count)
    idx = np.empty(ptr[n], np.int64)
    data = np.empty(ptr[n])
    fill = ptr[:n].copy()
    for c in range(n):  # the upper part: column c of the transpose, rows < the column
        for p in range(indptr[c], indptr[c + 1]):
            r = indices[p]
            if r != c:
                idx[fill[r]] = c
                data[fill[r]] = lower[p]
                fill[r] += 1
    for c in range(n):  # then the lower part, rows >= c
        for p in range(indptr[c], indptr[c + 1]):
            idx[fill[c]] = indices[p]
            data[fill[c]] = lower[p]
            fill[c] += 1
    return ptr, idx, data


@numba.njit(cache=True)
def residual_norms(indptr, indices, lower, x, b):
    """(‖A x − b‖₂, ‖b‖₂) for a symmetric A stored as its lower triangle in CSC form.

    In numba, summed in index order, without numpy's multithreaded BLAS, which made
    these norms a large part of a re-solve on a shared machine (benchmarks/README.md)."""
    r = -b.copy()
    for c in range(x.size):
        for p in range(indptr[c], indptr[c + 1]):
            row = indices[p]
            r[row] += lower[p] * x[c]
            if row != c:
                r[c] += lower[p] * x[row]
    return _norms(r, b)


@numba.njit(cache=True)
def kcl_norms(k, i, j, y, red, force):
    """(‖L_FF y_F − b‖₂, ‖b‖₂) edge by edge, without the matrix: the residual of a free
    node is the net force Σ k (y_node − y_other) of its springs (Kirchhoff's current
    law), b its springs' Σ k y_fixed. ``y``: all displacements (fixed ones imposed);
    ``red``: the reduced index of every free node, −1 otherwise (edges to nodes that
    are neither free nor fixed, i.e. excluded floating ones, are skipped: NaN). The
    spring forces k (y_i − y_j) it sums are written into ``force`` (E,), the values of
    numpy's ``k * (y[i] - y[j])`` bit for bit, so a caller who needs them gets them
    from this pass."""
    r = np.zeros(red.max() + 1)
    b = np.zeros(red.max() + 1)
    for e in range(k.size):
        a, c = red[i[e]], red[j[e]]
        f = k[e] * (y[i[e]] - y[j[e]])
        force[e] = f
        if a >= 0 and np.isfinite(f):
            r[a] += f
            if c < 0:
                b[a] += k[e] * y[j[e]]
        if c >= 0 and np.isfinite(f):
            r[c] -= f
            if a < 0:
                b[c] += k[e] * y[i[e]]
    return _norms(r, b)


@numba.njit(cache=True)
def _norms(r, b):
    """(‖r‖₂, ‖b‖₂), summed in index order (no threaded BLAS)."""
    res = 0.0
    norm = 0.0
    for t in range(r.size):
        res += r[t] * r[t]
        norm += b[t] * b[t]
    return np.sqrt(res), np.sqrt(norm)



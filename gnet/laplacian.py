"""One graph-Laplacian solver for any scalar spring (= resistor, Kirchhoff) network.

A scalar spring network is a resistor network: spring constant k = conductance, vertical
displacement y = potential, spring force f = k·(y_i − y_j) = current from i to j. With
the weighted Laplacian L = Bᵀ diag(k) B (B the E×N signed incidence matrix, +1 at i and
−1 at j) force balance at every free node is L y = 0 there (Kirchhoff's current law);
the displacements of the fixed nodes (Dirichlet values, e.g. the top and bottom rows of
a lattice, or the walls of a packing) are imposed. Splitting the nodes into free (F)
and fixed (D) ones, gnet solves the reduced symmetric positive-definite system

    L_FF y_F = −L_FD y_D.

Backends (``method=``), chosen by measurement on this project's lattices
(``benchmarks/README.md``):

* ``"cholmod"``: sparse Cholesky of CHOLMOD (SuiteSparse) through ``cvxopt.cholmod``,
  from pip wheels. The symbolic analysis (fill-reducing ordering, elimination tree) is
  done once per sparsity pattern; a new set of spring constants costs only a numeric
  factorization, of the matrix handed over already in CHOLMOD's elimination order
  (:func:`gnet._cvxopt.natural_order`: no permuted copy per factorization). The default
  whenever cvxopt imports.
* ``"splu"``: SciPy's SuperLU with the ``MMD_AT_PLUS_A`` ordering: always there, the
  fallback. scipy offers no separate symbolic phase, so every solve refactors.
* ``"amg"``: smoothed-aggregation AMG (pyamg, optional) as a preconditioner for conjugate
  gradients, warm-started from the previous solution; for networks too large to factor
  (``"auto"`` picks it from :data:`AMG_MIN_NODES` free nodes). Converges to
  :data:`AMG_RTOL` in the relative residual or refuses the solve.

Nodes with no path through the network to a fixed node (rattlers, floating clusters)
make L_FF singular. They are found with a connected-components pass first and either
reported in a ``ValueError`` (``on_floating="raise"``, the default) or excluded
(``on_floating="exclude"``: their displacement is NaN, the forces on their edges are 0,
and their indices are recorded in ``net.meta["floating"]``).
"""

from __future__ import annotations

import ctypes
import functools
import logging
from collections.abc import Mapping

import numba
import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from gnet._cvxopt import natural_order, set_values, spmatrix_from_csc
from gnet._validate import as_array, as_indices, as_int
from gnet.network import ForceNetwork

log = logging.getLogger(__name__)

try:  # CHOLMOD from cvxopt's wheels
    import cvxopt
    from cvxopt import cholmod as _cholmod

    _cholmod.options["print"] = 0
    HAVE_CHOLMOD = True
except ImportError:  # pragma: no cover - exercised only where cvxopt is missing
    HAVE_CHOLMOD = False

METHODS = ("auto", "cholmod", "splu", "amg")
ORDERINGS = ("auto", "amd", "nd")
ELIMINATIONS = ("none", "independent")
#: Free nodes from which ``ordering="auto"`` uses nested dissection (when positions are known).
ND_MIN_NODES = 20_000
#: Largest node set nested dissection eliminates as it is (in node order). Factor entries
#: per free node at 512 x 2000: 44.1 with 16, 45.3 with 32, 48.6 with 64, the numeric
#: factorization as fast (benchmarks/README.md); 32 costs one dissection level less than 16.
ND_LEAF = 32
#: Free nodes from which ``method="auto"`` uses AMG + CG (when pyamg is installed) instead
#: of CHOLMOD. With the elimination order handed over and (on lattices) the odd rows
#: eliminated, CHOLMOD solved the 2048 x 5000 lattice (10^7 nodes) in 31 s with a peak of
#: 7.4 GiB, AMG + CG in 114 s and 7.2 GiB (quiet machine, benchmarks/README.md); CHOLMOD's
#: factor grows as n log n, AMG's memory as n, so AMG is kept for beyond 2 x 10^7 free
#: nodes.
AMG_MIN_NODES = 20_000_000
#: Relative residual ‖L_FF y − b‖ / ‖b‖ at which the AMG-preconditioned CG stops, and its
#: iteration limit (beyond it the solve is refused, never returned half-converged).
AMG_RTOL = 1e-12
AMG_MAXITER = 500
_FLOATING = ("raise", "exclude")
#: Bound on free nodes + edges (an upper bound of the reduced matrix's entries, which the
#: scatter map indexes with int32).
_MAX_ENTRIES = 2**31


def _have_pyamg() -> bool:
    try:
        import pyamg  # noqa: F401
    except ImportError:
        return False
    return True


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


def incidence_matrix(net: ForceNetwork) -> sp.csr_matrix:
    """Signed incidence matrix B, shape (E, N): +1 at column i, −1 at column j of every
    edge, so that (B y)_e = y_i − y_j."""
    e = net.n_edges
    rows = np.repeat(np.arange(e), 2)
    cols = np.column_stack([net.i, net.j]).ravel()
    vals = np.tile([1.0, -1.0], e)
    return sp.csr_matrix((vals, (rows, cols)), shape=(e, net.n_nodes))


def laplacian_matrix(net: ForceNetwork, stiffness=None) -> sp.csr_matrix:
    """Weighted graph Laplacian L = Bᵀ diag(k) B, shape (N, N), of the network."""
    k = net.stiffness if stiffness is None else as_array(
        "stiffness", stiffness, shape=(net.n_edges,), positive=True)
    b = incidence_matrix(net)
    return (b.T @ sp.diags(k) @ b).tocsr()


def _parse_fixed(fixed, n: int) -> tuple[np.ndarray, np.ndarray]:
    """``fixed`` as (indices, values): a mapping {node: y} or a pair (indices, values).

    Node indices go through :func:`gnet._validate.as_indices` (no booleans, fractions,
    negative or out-of-range nodes)."""
    if isinstance(fixed, Mapping):
        idx = as_indices("fixed", list(fixed.keys()), n, item="key")
        vals = as_array("fixed values", list(fixed.values()), shape=idx.shape)
    elif isinstance(fixed, tuple) and len(fixed) == 2:
        idx = as_indices("fixed indices", fixed[0], n)
        try:
            vals = np.broadcast_to(as_array("fixed values", fixed[1]), idx.shape)
        except ValueError as exc:
            if str(exc).startswith("fixed values"):
                raise
            raise ValueError(f"fixed values: expected one value or {idx.size} (one per fixed "
                             f"node), got shape {np.shape(fixed[1])}") from None
    else:
        raise ValueError(
            "fixed: expected a mapping {node: displacement} or a pair (indices, values), "
            f"got {type(fixed).__name__}"
        )
    if idx.size == 0:
        raise ValueError("fixed: no node is fixed; at least one displacement must be imposed")
    if np.unique(idx).size != idx.size:
        raise ValueError("fixed: a node is listed twice")
    return idx, vals


@numba.njit(cache=True)
def _reduced_pattern(i, j, red, fixed_pos, nf):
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
def _assemble_lower(k, slot_a, slot_b, slot_off, nnz):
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
def _permute_lower(indptr, indices, pinv):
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
def _moved_slots(slot, moved):
    """``slot`` (int32, −1 for none) with every entry position replaced by its new one."""
    out = np.empty(slot.size, np.int32)
    for e in range(slot.size):
        out[e] = moved[slot[e]] if slot[e] >= 0 else -1
    return out


@numba.njit(cache=True)
def _symmetric_full(indptr, indices, lower):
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
def _residual_norms(indptr, indices, lower, x, b):
    """(‖A x − b‖₂, ‖b‖₂) for a symmetric A stored as its lower triangle in CSC form.

    In numba, not numpy: on a shared machine numpy's multithreaded BLAS made the two
    norms of a 64 000-entry vector cost ~24 ms, half of a whole 128 x 500 re-solve."""
    r = -b.copy()
    for c in range(x.size):
        for p in range(indptr[c], indptr[c + 1]):
            row = indices[p]
            r[row] += lower[p] * x[c]
            if row != c:
                r[c] += lower[p] * x[row]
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


@numba.njit(cache=True)
def _kth_smallest(key, k):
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
def _bucket_split(key, nodes, half, v_lo, v_hi, counts, scratch, where, stamp, tag_a, tag_b):
    """Split a set at its median: ``stamp[nodes[t]] = tag_a`` for the ``half`` smallest
    values of ``key`` (values in [v_lo, v_hi]; ties at the median go to the first half in
    the set's order) and ``tag_b`` for the others, without sorting.

    Counts the values in min(``counts.size``, ``key.size``) equal-width buckets, then in
    one more pass stamps every value outside the bucket that holds the ``half``-th
    smallest (a bucket index is monotone in the value, so the buckets are ordered) and
    gathers that bucket's values (``scratch``) and positions (``where``; both hold at
    least ``key.size``), among which :func:`_kth_smallest` finds the median. Two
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
    med = _kth_smallest(scratch[:mb], half - below)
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
def _nested_dissection(x, y, indptr, indices, leaf):
    """A fill-reducing elimination order by geometric nested dissection.

    Recursively splits a node set at the median of its longer coordinate extent (found by
    :func:`_bucket_split`, not by sorting; ties at the median go to the first half in node
    order); the nodes of the first half that have a neighbour in the second half form the
    separator, which is eliminated after both halves, and sets of at most ``leaf`` nodes
    are eliminated in node order. For planar-like networks (lattices, contact graphs) this
    gives the O(n log n) fill of nested dissection: 45.3 entries of the factor per node on
    a 512 x 2000 lattice (leaves of 32) against 65.9 with CHOLMOD's AMD
    (benchmarks/README.md).
    ``x, y`` (n,): node coordinates; ``indptr, indices``: the lower triangle of the
    pattern in CSC form (column c lists rows r >= c, every edge once, from its smaller
    end; the diagonal and self-loops are ignored), as :func:`_reduced_pattern` builds
    it. Returns a permutation of 0..n-1.

    Every set is kept in increasing node order (a stable partition, no sort), so that the
    neighbour lists are read in memory order; the coordinates travel with the nodes (no
    level gathers them by node index), and each split makes three passes over its set:
    count the median's buckets, stamp the halves (:func:`_bucket_split`), then find the
    separator and place the halves in the other of two buffers while taking their extents (one pass, as
    the pattern is the lower triangle).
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
        _bucket_split(key[lo:hi], bn[src, lo:hi], half, x_lo if use_x else y_lo,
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


@numba.njit(cache=True)
def _floating_nodes(n, i, j, is_fixed):
    """The nodes with no path to a fixed node, in increasing order, and the number of
    clusters they form: ``(nodes, n_clusters)``.

    Union-find over the edges (each root is the smallest node of its set, paths halved),
    O(E α(N)) in one pass, without building a graph; self-loops and duplicate edges are
    harmless. Replaces scipy's COO → CSR → connected components, which cost 2.6 s at
    1024 x 4000 (benchmarks/README.md)."""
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


@numba.njit(cache=True)
def _star_mesh(i, j, red, fixed_pos, indptr, indices, blocked):
    """The independent set to eliminate and the stars of its nodes.

    First a maximal set of free nodes no two of which share an edge: greedy in index
    order on the lower-triangle CSC pattern of L_FF (``indptr, indices``; column c holds
    its diagonal, then its neighbours of larger index), never taking a node ``blocked``
    (nf,) marks; on the diamond lattice this is exactly the free nodes of the odd rows.
    Returns ``elim`` (nf,) bool, then ``ptr, inc_edge, inc_other, inc_fixed`` (CSR by
    reduced index: the edges of every eliminated node, their other ends and whether
    that end is fixed), ``keep`` (the edges touching no eliminated node), and the end
    nodes ``mesh_i, mesh_j`` of the mesh edges, in the order :func:`_star_system` walks
    them: every pair p < q of a star's edges, stars in index order, except pairs that
    end on the same node or both on fixed nodes (they add nothing to the free nodes'
    equations)."""
    elim = np.zeros(blocked.size, np.bool_)
    stop = blocked.copy()
    for c in range(blocked.size):
        if not stop[c]:
            elim[c] = True
            for p in range(indptr[c] + 1, indptr[c + 1]):
                stop[indices[p]] = True
    n_e = i.size
    nf = elim.size
    deg = np.zeros(nf + 1, np.int64)
    n_keep = 0
    for e in range(n_e):
        a, b = red[i[e]], red[j[e]]
        if a >= 0 and elim[a]:
            deg[a + 1] += 1
        elif b >= 0 and elim[b]:
            deg[b + 1] += 1
        else:
            n_keep += 1
    ptr = np.cumsum(deg)
    inc_edge = np.empty(ptr[nf], np.int32)  # int32: edge indices, E < 2**31
    inc_other = np.empty(ptr[nf], np.int32)  # node indices: the caller checks N < 2**31
    keep = np.empty(n_keep, np.int64)
    fill = ptr[:nf].copy()
    t = 0
    for e in range(n_e):
        a, b = red[i[e]], red[j[e]]
        if a >= 0 and elim[a]:
            inc_edge[fill[a]], inc_other[fill[a]] = e, j[e]
            fill[a] += 1
        elif b >= 0 and elim[b]:
            inc_edge[fill[b]], inc_other[fill[b]] = e, i[e]
            fill[b] += 1
        else:
            keep[t] = e
            t += 1
    inc_fixed = np.empty(ptr[nf], np.bool_)
    for p in range(ptr[nf]):
        inc_fixed[p] = fixed_pos[inc_other[p]] >= 0
    n_mesh = 0
    for v in range(nf):
        for p in range(ptr[v], ptr[v + 1]):
            for q in range(p + 1, ptr[v + 1]):
                if _mesh_pair(inc_other, inc_fixed, p, q):
                    n_mesh += 1
    mesh_i = np.empty(n_mesh, np.int64)
    mesh_j = np.empty(n_mesh, np.int64)
    t = 0
    for v in range(nf):
        for p in range(ptr[v], ptr[v + 1]):
            for q in range(p + 1, ptr[v + 1]):
                if _mesh_pair(inc_other, inc_fixed, p, q):
                    mesh_i[t], mesh_j[t] = inc_other[p], inc_other[q]
                    t += 1
    return elim, ptr, inc_edge, inc_other, inc_fixed, keep, mesh_i, mesh_j


@numba.njit(cache=True, inline="always")
def _mesh_pair(inc_other, inc_fixed, p, q):
    """Whether edges p, q of a star make a mesh edge (see :func:`_star_mesh`)."""
    return inc_other[p] != inc_other[q] and not (inc_fixed[p] and inc_fixed[q])


@numba.njit(cache=True)
def _star_system(k, yd, ptr, inc_edge, inc_code, keep, keep_a, keep_b, keep_off, mesh_off,
                 diag, nnz, rhs_free, rhs_edge, rhs_fixed, n_free):
    """The reduced system of the star-mesh elimination for spring constants ``k``, in one
    pass over the kept edges and one over the stars.

    The reduced network's springs are the kept edges, then one mesh spring
    g = k_p k_q / d_c for every pair p < q of star c's edges (d_c: the sum of its spring
    constants, L_vv of its node; a sum of positive terms, so the transform has no
    cancellation) whose ends differ and are not both fixed, in the order of
    :func:`_star_mesh`. ``ptr`` (C+1,) indexes the C stars in ``inc_edge`` (edge) and
    ``inc_code`` (the other end: its inner reduced index, or −1 − its position among the
    fixed nodes). The kept edges' entries come from ``keep_a, keep_b, keep_off`` and
    their right-hand side from the triplets ``rhs_*`` (the inner pattern's, for the kept
    edges); a mesh spring adds g to the diagonals ``diag`` of its free ends, −g at
    ``mesh_off`` (its off-diagonal entry, −1 unless both ends are free) or g·y_fixed to the
    right-hand side. Returns the lower CSC values, the right-hand side, ``d`` (C,) and
    whether every mesh constant is > 0 (False: one underflowed)."""
    low = np.zeros(nnz)
    rhs = np.zeros(n_free)
    for t in range(keep.size):  # the pass order of _assemble_lower, per edge
        kk = k[keep[t]]
        if keep_off[t] >= 0:
            low[keep_a[t]] += kk
            low[keep_b[t]] += kk
            low[keep_off[t]] += -kk
        elif keep_a[t] >= 0:
            low[keep_a[t]] += kk
        elif keep_b[t] >= 0:
            low[keep_b[t]] += kk
    for t in range(rhs_free.size):
        rhs[rhs_free[t]] += k[keep[rhs_edge[t]]] * yd[rhs_fixed[t]]
    n_c = ptr.size - 1
    d = np.empty(n_c)
    ok = True
    t = 0
    for c in range(n_c):
        s = 0.0
        for p in range(ptr[c], ptr[c + 1]):
            s += k[inc_edge[p]]
        d[c] = s
        for p in range(ptr[c], ptr[c + 1]):
            a = inc_code[p]
            for q in range(p + 1, ptr[c + 1]):
                b = inc_code[q]
                if a == b or (a < 0 and b < 0):
                    continue
                g = k[inc_edge[p]] * k[inc_edge[q]] / s
                ok = ok and g > 0
                if a >= 0 and b >= 0:
                    low[diag[a]] += g
                    low[diag[b]] += g
                    low[mesh_off[t]] += -g
                elif a >= 0:
                    low[diag[a]] += g
                    rhs[a] += g * yd[-1 - b]
                else:
                    low[diag[b]] += g
                    rhs[b] += g * yd[-1 - a]
                t += 1
    return low, rhs, d, ok


@numba.njit(cache=True)
def _kcl_norms(k, i, j, y, red, force):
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
def _star_centres(y, k, d, ptr, inc_edge, inc_code, y_inner, yd, centres):
    """Fill in ``y`` (all nodes) the displacement of the node ``centres[c]`` of every star
    c: the k-weighted mean of its neighbours' (force balance), read from the inner
    solution ``y_inner`` and the fixed values ``yd`` through ``inc_code`` (see
    :func:`_star_system`)."""
    for c in range(centres.size):
        s = 0.0
        for p in range(ptr[c], ptr[c + 1]):
            code = inc_code[p]
            s += k[inc_edge[p]] * (y_inner[code] if code >= 0 else yd[-1 - code])
        y[centres[c]] = s / d[c]


@functools.cache
def _malloc_trim():
    try:
        return ctypes.CDLL(None).malloc_trim  # glibc
    except (OSError, AttributeError):
        return None


def _release_free_heap() -> None:
    """Give the memory the C heap holds free back to the operating system (glibc's
    ``malloc_trim``), so that a large factorization's peak does not sit on top of what
    the pattern analysis freed: 80 MiB of peak RSS at 1024 x 4000 (benchmarks/README.md).
    Does nothing where there is no ``malloc_trim``."""
    trim = _malloc_trim()
    if trim is not None:
        trim(0)


class LaplacianSolver:
    """Solve L y = 0 with Dirichlet nodes, for one sparsity pattern and many stiffnesses.

    The constructor analyses the pattern once: the free/fixed split, the floating-node
    check, the reduced matrix's CSC pattern with a scatter map from edges to its entries,
    and (CHOLMOD) the symbolic factorization. :meth:`solve` then takes new spring
    constants and fixed values and only assembles values and refactors numerically.

    Parameters
    ----------
    n_nodes : int
        Number of nodes N (>= 1).
    i, j : (E,) int
        Edge end nodes, each in 0..N−1. An edge from a node to itself (a self-loop) is
        allowed and adds nothing: its spring is never stretched (its row of the incidence
        matrix B is zero).
    fixed_nodes : (D,) int
        Nodes whose displacement is imposed (at least one, each once, in 0..N−1).
        Node indices are checked by :func:`gnet._validate.as_indices`: booleans,
        fractions and negative indices (no wrap-around) are refused.
    method : {"auto", "cholmod", "splu", "amg"}
        See the module docstring. ``"auto"``: AMG from :data:`AMG_MIN_NODES` free nodes
        when pyamg is installed, else CHOLMOD when available, else SuperLU.
    on_floating : {"raise", "exclude"}
        What to do with nodes that have no path to a fixed node.
    pos : (N, 2) float, optional
        Node positions, used only for the fill-reducing ordering.
    ordering : {"auto", "amd", "nd"}
        CHOLMOD elimination order: its own AMD, or gnet's geometric nested dissection
        (needs ``pos``). ``"auto"``: nested dissection from :data:`ND_MIN_NODES` free
        nodes when ``pos`` is given, else AMD. Ignored by the other methods.
    eliminate : {"none", "independent"}
        ``"independent"`` (CHOLMOD only): before factoring, eliminate exactly a maximal
        set of free nodes no two of which share an edge (:func:`_star_mesh`; on
        the diamond lattice the free nodes of the odd rows, half of them) by the
        star-mesh transform: each such node v with springs k_p to its neighbours is
        replaced by springs k_p k_q / Σk between every pair of them, which is Gaussian
        elimination of v written with positive terms only. CHOLMOD then factors the
        Schur complement (half the unknowns, ~60 % of the factorization time on a
        128 x 500 lattice) and the eliminated nodes get the k-weighted mean of their
        neighbours' displacements. The same displacements as ``"none"`` to round-off
        (tested to 1e-10 relative), not bit for bit. With ``method="auto"`` resolving to
        another backend it is ignored; a solve whose mesh constants underflow (spring
        constants spanning ~300 decades) falls back to the full factorization.

    Attributes
    ----------
    free_nodes : (F,) int
        The free nodes (neither fixed nor excluded), in the order of the rows of
        :meth:`matrix`: with CHOLMOD, its elimination order (the solver hands the matrix
        over already permuted, :meth:`_analyse`); otherwise increasing.
    floating : (M,) int
        Excluded floating nodes (empty unless ``on_floating="exclude"``).
    residual : float
        Relative residual ‖L_FF y_F − b‖ / ‖b‖ of the last solve. Each solve divides
        the spring constants by their maximum first (the displacements are invariant
        under k → c·k), so stiffnesses near the float limits (1e308, 1e-308) give the
        same displacements and a finite residual; constants whose ratio underflows
        (max/min beyond ~1e308) are refused.
    n_solves : int
    """

    def __init__(self, n_nodes, i, j, fixed_nodes, *, method="auto", on_floating="raise",
                 pos=None, ordering="auto", eliminate="none"):
        if method not in METHODS:
            raise ValueError(f"method: unknown solver {method!r}; choose one of {METHODS}")
        if on_floating not in _FLOATING:
            raise ValueError(f"on_floating: expected one of {_FLOATING}, got {on_floating!r}")
        if method == "cholmod" and not HAVE_CHOLMOD:
            raise ValueError("method='cholmod' needs cvxopt (pip install cvxopt); use 'splu'")
        if method == "amg" and not _have_pyamg():
            raise ValueError("method='amg' needs pyamg (pip install pyamg)")
        if ordering not in ORDERINGS:
            raise ValueError(f"ordering: expected one of {ORDERINGS}, got {ordering!r}")
        if ordering == "nd" and pos is None:
            raise ValueError("ordering='nd' needs the node positions: pass pos=")
        if eliminate not in ELIMINATIONS:
            raise ValueError(f"eliminate: expected one of {ELIMINATIONS}, got {eliminate!r}")
        if eliminate != "none" and method not in ("auto", "cholmod"):
            raise ValueError(f"eliminate={eliminate!r} needs method='cholmod' (or 'auto'), "
                             f"got method={method!r}")
        n = as_int("n_nodes", n_nodes, minimum=1)
        self.n_nodes = n
        self.i = as_indices("i", i, n, item="edge")
        self.j = as_indices("j", j, n, item="edge")
        if self.j.shape != self.i.shape:
            raise ValueError(f"i, j: {self.i.size} edge start(s) but {self.j.size} end(s); "
                             "give one i and one j per edge")
        fixed_nodes = as_indices("fixed_nodes", fixed_nodes, n)
        if fixed_nodes.size == 0:
            raise ValueError("fixed_nodes: no node is fixed; at least one displacement must "
                             "be imposed")
        if np.unique(fixed_nodes).size != fixed_nodes.size:
            raise ValueError("fixed_nodes: a node is listed twice")
        self.fixed_nodes = fixed_nodes
        is_fixed = np.zeros(n, bool)
        is_fixed[fixed_nodes] = True
        self.floating = self._find_floating(is_fixed, on_floating)
        free = ~is_fixed
        free[self.floating] = False
        self.free_nodes = np.flatnonzero(free)
        nf = self.free_nodes.size
        self.n_free = nf
        if nf + self.i.size >= _MAX_ENTRIES:
            raise ValueError(f"the network is too large for this solver: {nf} free nodes and "
                             f"{self.i.size} edges, while their sum must stay below "
                             f"{_MAX_ENTRIES} (int32 entry indices); split the network")
        red = self._build_pattern()
        if method == "auto":
            if nf >= AMG_MIN_NODES and _have_pyamg():
                method = "amg"
            else:
                method = "cholmod" if HAVE_CHOLMOD else "splu"
        self.method = method
        if ordering == "auto":
            ordering = "nd" if pos is not None and nf >= ND_MIN_NODES else "amd"
        self.ordering = ordering
        self._pos = None if pos is None else as_array("pos", pos, shape=(n, 2))
        self._fresh()
        if eliminate == "independent" and method == "cholmod" and nf:
            self._star = self._setup_star(red, ordering if pos is not None else "amd")
        if self._star is not None:  # the full pattern is needed again only by a fallback
            self._drop_pattern()
        self.eliminate = "none" if self._star is None else eliminate
        if method == "cholmod" and self._star is None and nf:
            self._analyse()

    def _fresh(self) -> None:
        """The state of a solver that has not solved yet (both constructors)."""
        self._symbolic = self._pattern = self._last = self._star = None
        self._factored = False
        self.residual, self.n_solves = np.nan, 0

    def _build_pattern(self) -> np.ndarray:
        """Build the lower-triangle CSC pattern of L_FF with its scatter map and
        right-hand-side triplets (:func:`_reduced_pattern`, numba, O(E + nnz)); returns
        the reduced index of every node (−1 unless free)."""
        red = np.full(self.n_nodes, -1, np.int64)
        red[self.free_nodes] = np.arange(self.n_free)
        fixed_pos = np.full(self.n_nodes, -1, np.int64)
        fixed_pos[self.fixed_nodes] = np.arange(self.fixed_nodes.size)
        (self._indptr, self._indices, self._slot_a, self._slot_b, self._slot_off,
         self._rhs_edge, self._rhs_free, self._rhs_fixed) = _reduced_pattern(
            self.i, self.j, red, fixed_pos, self.n_free)
        self._nnz = self._indices.size
        return red

    def _drop_pattern(self) -> None:
        """Free the pattern arrays (~56 bytes per free node and edge); :meth:`_pattern_arrays`
        rebuilds them when they are needed again."""
        self._indptr = self._indices = self._slot_a = self._slot_b = self._slot_off = None
        self._rhs_edge = self._rhs_free = self._rhs_fixed = None

    def _pattern_arrays(self) -> None:
        if self._indptr is None:
            self._build_pattern()

    @classmethod
    def _reduced_network(cls, outer, i, j, free_nodes, ordering):
        """The CHOLMOD solver of the star-mesh's reduced network (edges ``i, j``, free
        nodes ``free_nodes``: ``outer``'s minus the eliminated ones), made without the
        public constructor's checks, which ``outer`` has passed: the transform keeps
        every free node's path to a fixed node, so nothing floats. Its edge arrays are
        needed only for the pattern and are not kept."""
        self = cls.__new__(cls)
        self.n_nodes, self.i, self.j = outer.n_nodes, i, j
        self.fixed_nodes = outer.fixed_nodes
        self.floating = np.empty(0, np.int64)
        self.free_nodes, self.n_free = free_nodes, free_nodes.size
        self._build_pattern()
        self.i = self.j = None
        self.method, self.ordering, self._pos = "cholmod", ordering, outer._pos
        self._fresh()
        self.eliminate = "none"
        if self.n_free:
            self._analyse()
        return self

    def _setup_star(self, red, ordering):
        """The star-mesh elimination of ``eliminate="independent"``: the eliminated
        nodes' stars and an inner solver for the reduced network (the kept edges plus
        the mesh edges; the eliminated nodes are left out of it)."""
        if self.n_nodes >= _MAX_ENTRIES:  # the stars' int32 node indices
            return None
        loops = np.zeros(self.n_free, bool)
        self_loop = self.i == self.j
        loops[red[self.i[self_loop]][red[self.i[self_loop]] >= 0]] = True
        fixed_pos = np.full(self.n_nodes, -1, np.int64)
        fixed_pos[self.fixed_nodes] = np.arange(self.fixed_nodes.size)
        elim, ptr, inc_edge, inc_other, inc_fixed, keep, mi, mj = _star_mesh(
            self.i, self.j, red, fixed_pos, self._indptr, self._indices, loops)
        del fixed_pos, loops
        if self.n_free + keep.size + mi.size >= _MAX_ENTRIES:  # the inner's int32 slots
            log.info("star-mesh elimination skipped: its mesh has %d edges", mi.size)
            return None
        inner = LaplacianSolver._reduced_network(
            self, np.concatenate([self.i[keep], mi]), np.concatenate([self.j[keep], mj]),
            self.free_nodes[~elim], ordering)
        del mi, mj
        centres = np.flatnonzero(elim)
        # only the stars' own rows of ptr (the other nodes have no incidences)
        ptr = np.append(ptr[centres], ptr[-1])
        # the other ends as inner reduced indices (CHOLMOD's numbering) or fixed positions
        code = np.full(self.n_nodes, np.iinfo(np.int32).min, np.int32)
        code[inner.free_nodes] = np.arange(inner.n_free)
        code[self.fixed_nodes] = -1 - np.arange(self.fixed_nodes.size)
        inc_code = code[inc_other]
        del code, inc_other, inc_fixed
        if inc_code.size and inc_code.min() == np.iinfo(np.int32).min:  # cannot happen:
            return None  # a star's neighbour is free (then kept) or fixed
        # of the inner pattern, only the kept edges' slots and right-hand side, and the
        # mesh edges' off-diagonal slots, are needed: _star_system walks the stars
        n_keep = keep.size
        rows = inner._rhs_edge < n_keep
        st = {"inner": inner, "ptr": ptr, "inc_edge": inc_edge, "inc_code": inc_code,
              "keep": keep, "keep_a": inner._slot_a[:n_keep].copy(),
              "keep_b": inner._slot_b[:n_keep].copy(), "keep_off": inner._slot_off[:n_keep].copy(),
              "mesh_off": inner._slot_off[n_keep:].copy(),
              "diag": (inner._indptr[:-1] if inner.n_free else np.empty(0, np.int64)).astype(np.int32),
              "rhs_free": inner._rhs_free[rows], "rhs_edge": inner._rhs_edge[rows],
              "rhs_fixed": inner._rhs_fixed[rows],
              # node indices, not reduced ones: a fallback renumbers the free nodes
              "centres": self.free_nodes[centres],
              "red": red.astype(np.int32)}
        inner._drop_pattern()  # (cvxopt's copy is the pattern now)
        return st

    def _find_floating(self, is_fixed, on_floating) -> np.ndarray:
        floating, n_clusters = _floating_nodes(self.n_nodes, self.i, self.j, is_fixed)
        if floating.size and on_floating == "raise":
            raise FloatingNodesError(floating, n_clusters)
        if floating.size:
            log.info("excluding %d floating node(s) from the solve", floating.size)
        return floating

    def __repr__(self) -> str:
        return (
            f"LaplacianSolver(method={self.method!r}, ordering={self.ordering!r}, nodes={self.n_nodes}, free={self.n_free}, "
            f"fixed={self.fixed_nodes.size}, floating={self.floating.size}, nnz={self._nnz}, "
            f"solves={self.n_solves}, residual={self.residual:.2e}"
            + (f", eliminate={self.eliminate!r})" if self.eliminate != "none" else ")")
        )

    def elimination_order(self) -> np.ndarray:
        """Geometric nested-dissection order of the free nodes (needs ``pos``)."""
        if self._pos is None:
            raise ValueError("elimination_order: the solver was built without pos=")
        self._pattern_arrays()
        return _nested_dissection(self._pos[self.free_nodes, 0], self._pos[self.free_nodes, 1],
                                  self._indptr, self._indices, ND_LEAF)

    def matrix(self, stiffness) -> sp.csc_matrix:
        """The reduced matrix L_FF (full symmetric, CSC) for the given stiffnesses, rows and
        columns in the order of :attr:`free_nodes`."""
        self._pattern_arrays()
        return self._full(self._lower(as_array("stiffness", stiffness, shape=self.i.shape)))

    def _full(self, low) -> sp.csc_matrix:
        ptr, idx, data = _symmetric_full(self._indptr, self._indices, low)
        return sp.csc_matrix((data, idx, ptr), shape=(self.n_free, self.n_free))

    def _lower(self, k) -> np.ndarray:
        return _assemble_lower(k, self._slot_a, self._slot_b, self._slot_off, self._nnz)

    def solve(self, stiffness, fixed_values) -> np.ndarray:
        """Displacements of all nodes, shape (N,), for spring constants ``stiffness`` (E,)
        and the displacements ``fixed_values`` (D,) of ``fixed_nodes`` (in that order).
        Floating nodes (if excluded) get NaN."""
        k = as_array("stiffness", stiffness, shape=self.i.shape, positive=True)
        yd = as_array("fixed_values", fixed_values, shape=self.fixed_nodes.shape)
        if k.size:
            # y is invariant under k -> c k: solve with k scaled into [1/4, 1) (see
            # scale_exponent) so that neither the right-hand side nor the residual
            # overflows (k = 1e308) or underflows (1e-308)
            k_min, k_max = k.min(), k.max()
            shift = scale_exponent(k_max)
            if shift:  # (a shift of 0 is the identity: no copy)
                k = np.ldexp(k, -shift)
            if not np.all(k > 0):
                raise ValueError(
                    f"stiffness: the spring constants span too many decades (from "
                    f"{float(k_min)!r} to {float(k_max)!r}): their ratio underflows "
                    "double precision, so the system is numerically singular; bring them "
                    "within ~1e300 of each other")
        y = self._solve_star(k, yd) if self._star is not None else None
        if y is not None:  # the eliminated system, its residual taken on the whole one
            self._star_residual(k, y, np.empty(k.size))
            return y
        self._pattern_arrays()
        if self.method == "cholmod" and self._symbolic is None and self.n_free:
            self._analyse()  # a star-mesh solver falling back to the whole system
        rhs = np.bincount(self._rhs_free, weights=k[self._rhs_edge] * yd[self._rhs_fixed],
                          minlength=self.n_free)
        y = np.full(self.n_nodes, np.nan)
        y[self.fixed_nodes] = yd
        if self.n_free:
            low = self._lower(k)
            y_free = getattr(self, f"_solve_{self.method}")(low, rhs)
            res, norm = _residual_norms(self._indptr, self._indices, low, y_free, rhs)
            self.residual = float(res / norm) if norm > 0 else float(res)
            y[self.free_nodes] = y_free
        else:
            self.residual = 0.0
        self.n_solves += 1
        return y

    def _star_residual(self, k, y, force):
        """Record the residual of a star-mesh solve (on the whole system) and count it;
        ``force`` (E,) receives the spring forces k (y_i − y_j)."""
        res, norm = _kcl_norms(k, self.i, self.j, y, self._star["red"], force)
        self.residual = float(res / norm) if norm > 0 else float(res)
        self.n_solves += 1

    def _resolve_forces(self, k, yd) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`solve` for a caller that made and checked its arrays itself, with the
        spring forces: ``(y, force)``, displacements (N,) and k (y_i − y_j) (E,).

        No validation and no scaling: ``k`` must be float64 (E,), every entry > 0 and
        its maximum in [1/4, 1) (the range :func:`scale_exponent` scales into, where
        :meth:`solve` leaves it unchanged), ``yd`` float64 (D,). Then ``y`` is
        :meth:`solve`'s bit for bit, ``force`` numpy's ``k * (y[i] - y[j])``, and the
        residual is recorded the same way; with the star-mesh elimination the forces
        come from the residual's own pass over the edges. For the crossover loop
        (:mod:`gnet.crossover`), which re-solves one pattern a hundred times."""
        y = self._solve_star(k, yd) if self._star is not None else None
        if y is None:
            y = self.solve(k, yd)
            return y, k * (y[self.i] - y[self.j])
        force = np.empty(k.size)
        self._star_residual(k, y, force)
        return y, force

    def _solve_cholmod(self, low, rhs):
        self._cholmod_values(low)
        return self._cholmod_factor_solve(rhs)

    def _analyse(self) -> None:
        """CHOLMOD's symbolic analysis (ordering: its AMD, or gnet's nested dissection),
        then the hand-over of its elimination order P (:func:`gnet._cvxopt.natural_order`):
        the free nodes are renumbered by P, the pattern, scatter map and right-hand side
        rows with them, and CHOLMOD factors the matrix as it is given, without permuting
        a copy of it on every factorization (the same factor bit for bit)."""
        a = spmatrix_from_csc(self._indptr, self._indices, np.ones(self._nnz), self.n_free)
        if self.ordering == "amd":
            symbolic = _cholmod.symbolic(a)
        else:
            perm = cvxopt.matrix(self.elimination_order())
            # nmethods=1: use the given order only (CHOLMOD would also try AMD)
            _cholmod.options["nmethods"] = 1
            try:
                symbolic = _cholmod.symbolic(a, p=perm)
            finally:
                del _cholmod.options["nmethods"]
        order = natural_order(symbolic, self.n_free)
        if order is not None:
            del a
            self._renumber(order)
            a = spmatrix_from_csc(self._indptr, self._indices, np.zeros(self._nnz),
                                  self.n_free)
        self._pattern, self._symbolic = a, symbolic
        if self.i is None:  # a star-mesh's reduced network: cvxopt's copy is the pattern
            self._indices = None

    def _renumber(self, order) -> None:
        """Renumber the free nodes: reduced index k becomes the node of index ``order[k]``."""
        pinv = np.empty_like(order)
        pinv[order] = np.arange(order.size)
        self._indptr, self._indices, moved = _permute_lower(self._indptr, self._indices, pinv)
        self._slot_a, self._slot_b, self._slot_off = (
            _moved_slots(slot, moved) for slot in (self._slot_a, self._slot_b, self._slot_off))
        self._rhs_free = pinv[self._rhs_free]
        self.free_nodes = self.free_nodes[order]

    def _cholmod_values(self, low) -> None:
        """Put the lower values ``low`` into cvxopt's matrix."""
        set_values(self._pattern, low)

    def _cholmod_factor_solve(self, rhs) -> np.ndarray:
        """CHOLMOD's numeric factorization of the loaded values and the solve for ``rhs``."""
        if self._symbolic is not None and not self._factored and self.n_free >= ND_MIN_NODES:
            _release_free_heap()  # before the factor's memory is added to the analysis' peak
        self._factored = True
        try:
            _cholmod.numeric(self._pattern, self._symbolic)
        except ArithmeticError:
            raise ValueError("the reduced Laplacian is not positive definite; check that "
                             "every stiffness is > 0 and finite") from None
        b = cvxopt.matrix(rhs)
        _cholmod.solve(self._symbolic, b)
        return np.asarray(b).ravel()  # a view of b's buffer (b is not used elsewhere)

    def _solve_star(self, k, yd):
        """All displacements by the star-mesh elimination, or None when a mesh constant
        underflows (then :meth:`solve` factors the full system)."""
        st = self._star
        inner = st["inner"]
        low, b, d, ok = _star_system(k, yd, st["ptr"], st["inc_edge"], st["inc_code"],
                                     st["keep"], st["keep_a"], st["keep_b"], st["keep_off"],
                                     st["mesh_off"], st["diag"], inner._nnz, st["rhs_free"],
                                     st["rhs_edge"], st["rhs_fixed"], inner.n_free)
        if not ok:
            return None
        y_inner = np.empty(0)
        if inner.n_free:  # the inner solver's own steps, without its validation and scaling
            inner._cholmod_values(low)
            del low  # cvxopt holds its copy: not kept through the factorization
            y_inner = inner._cholmod_factor_solve(b)
        y = np.full(self.n_nodes, np.nan)
        y[self.fixed_nodes] = yd
        y[inner.free_nodes] = y_inner
        _star_centres(y, k, d, st["ptr"], st["inc_edge"], st["inc_code"], y_inner, yd,
                      st["centres"])
        return y

    def _solve_splu(self, low, rhs):
        lu = spla.splu(self._full(low), permc_spec="MMD_AT_PLUS_A", options={"SymmetricMode": True})
        return lu.solve(rhs)

    def _solve_amg(self, low, rhs):
        import pyamg

        # the full symmetric matrix in CSC form is its own transpose: .T is the CSR
        # matrix pyamg wants, without a conversion
        ml = pyamg.smoothed_aggregation_solver(self._full(low).T, symmetry="symmetric")
        x, info = ml.solve(rhs, x0=self._last, tol=AMG_RTOL, accel="cg", maxiter=AMG_MAXITER,
                           return_info=True)
        if info != 0:
            raise ValueError(
                f"method='amg': conjugate gradients did not reach the relative residual "
                f"{AMG_RTOL:g} in {AMG_MAXITER} iterations (the spring constants may span too "
                "many decades for this preconditioner); use method='cholmod'")
        self._last = x
        return x


def scale_exponent(k_max: float) -> int:
    """The even integer s with k_max · 2^−s in [1/4, 1).

    Dividing spring constants by 2^s (:func:`numpy.ldexp`) is exact, and an even s is a
    power of four, which also commutes with the square roots of a Cholesky
    factorization: for stiffnesses of ordinary size the direct solvers (``cholmod``,
    ``splu``) give bit for bit the displacements of the unscaled solve (checked on the
    four lattice distributions and a crossover run; ``amg`` agrees within its 1e-12
    tolerance), while k near 1e308 or 1e-308 stays clear of overflow and underflow."""
    e = int(np.frexp(k_max)[1])  # k_max = m 2^e, m in [1/2, 1)
    return e + (e % 2)


def edge_forces(net: ForceNetwork, displacement, stiffness=None) -> np.ndarray:
    """Spring forces k·(y_i − y_j), shape (E,); 0 on edges touching a NaN displacement
    (an excluded floating node). A force beyond the float range is a ValueError, not a
    silent 0."""
    k = net.stiffness if stiffness is None else stiffness
    y = np.asarray(displacement, dtype=float)
    f, n_over, first = _edge_forces(np.asarray(k, dtype=float), y, net.i, net.j)
    if n_over:
        raise ValueError(
            f"edge forces: k·(y_i − y_j) exceeds the float range on {n_over} edge(s) "
            f"(first: edge {first}, k = {float(k[first])!r}); the displacements are invariant "
            "under k → c·k, so divide the stiffness (or the imposed displacements) by a constant")
    return f


@numba.njit(cache=True)
def _edge_forces(k, y, i, j):
    """``(f, n_over, first)``: k·(y_i − y_j) per edge in one pass (0 where an end's
    displacement is not finite), and how many forces overflowed, the first of them."""
    f = np.empty(i.size)
    n_over = 0
    first = -1
    for e in range(i.size):
        yi, yj = y[i[e]], y[j[e]]
        if not (np.isfinite(yi) and np.isfinite(yj)):
            f[e] = 0.0
            continue
        f[e] = k[e] * (yi - yj)
        if not np.isfinite(f[e]):
            n_over += 1
            if first < 0:
                first = e
    return f, n_over, first


def solve(net: ForceNetwork, fixed, *, method="auto", on_floating="raise", ordering="auto",
          eliminate="none", solver: LaplacianSolver | None = None) -> ForceNetwork:
    """Solve the scalar spring network ``net`` with the displacements ``fixed`` imposed.

    Parameters
    ----------
    net : ForceNetwork
        Its ``stiffness`` are the spring constants (> 0).
    fixed : mapping {node: y} or pair (indices, values)
        Imposed displacements (y points down; the lattice fixes the top row at
        (Ly−1)ΔY and the bottom row at 0). A scalar value broadcasts to all indices.
        Nodes are integers 0..N−1, each at most once: booleans, fractions, negative
        indices (no wrap-around) and nodes >= N are a ValueError naming the entry.
    method, on_floating, ordering, eliminate
        See :class:`LaplacianSolver` (the network's positions feed the ordering).
    solver : LaplacianSolver, optional
        A solver already set up for this pattern and these fixed nodes (re-solves reuse
        its symbolic analysis).

    Returns
    -------
    ForceNetwork
        A new network with ``displacement`` (N,), ``force`` = k·(y_i − y_j) (E,), which is
        compressive-positive when edges are stored upper end first
        (:meth:`ForceNetwork.oriented_down`), ``fixed`` (N,) and ``meta`` entries
        ``solver`` (method) and ``residual`` and, if any were excluded, ``floating``.
    """
    if not isinstance(net, ForceNetwork):
        raise TypeError(f"solve: expected a ForceNetwork, got {type(net).__name__}")
    idx, vals = _parse_fixed(fixed, net.n_nodes)
    if solver is None:
        solver = LaplacianSolver(net.n_nodes, net.i, net.j, idx, method=method,
                                 on_floating=on_floating, pos=net.pos, ordering=ordering,
                                 eliminate=eliminate)
    elif not np.array_equal(solver.fixed_nodes, idx) or solver.i.shape != net.i.shape:
        raise ValueError("solver: it was set up for other fixed nodes or another edge set")
    y = solver.solve(net.stiffness, vals)
    mask = np.zeros(net.n_nodes, bool)
    mask[idx] = True
    meta = dict(net.meta, solver=solver.method, residual=solver.residual)
    if solver.floating.size:
        meta["floating"] = solver.floating.tolist()
    del solver  # a solver made here frees its factor before the edge forces are computed
    force = edge_forces(net, y)
    for a in (y, force, mask):  # new arrays nothing else holds: the network shares, not copies
        a.flags.writeable = False
    return net.replace(displacement=y, force=force, fixed=mask, meta=meta)


# ---------------------------------------------------------------------- Kirchhoff view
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


def to_spice(net: ForceNetwork, fixed, path) -> str:
    """Write a SPICE netlist of the network and return its text.

    One resistor R = 1/k per edge between nodes ``n<i>`` and ``n<j>``, one DC voltage
    source per fixed node from ground to it with the imposed displacement, and an
    ``.op`` analysis. Node voltages then equal gnet's displacements and the current
    through resistor ``R<e>`` from ``n<i>`` to ``n<j>`` equals the edge force. The file is
    written atomically.
    """
    from gnet._files import write_text

    idx, vals = _parse_fixed(fixed, net.n_nodes)
    lines = [f"* gnet scalar spring network: {net.n_nodes} nodes, {net.n_edges} springs",
             "* resistor = 1/stiffness, node voltage = displacement, current = force"]
    for e, (a, b, k) in enumerate(zip(net.i.tolist(), net.j.tolist(), net.stiffness.tolist())):
        lines.append(f"R{e} n{a} n{b} {1.0 / k:.17g}")
    for s, (node, v) in enumerate(zip(idx.tolist(), vals.tolist())):
        lines.append(f"V{s} n{node} 0 DC {v:.17g}")
    lines += [".op", ".end", ""]
    text = "\n".join(lines)
    write_text(path, text)
    return text

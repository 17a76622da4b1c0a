"""The solver's fast paths against the plain ones (issue 14): numba pattern analysis and
assembly against the numpy reference they replaced, the lattice's closed-form pattern,
and the solvers chosen by size against plain spsolve."""

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from gnet import laplacian, lattice
from gnet.laplacian import (
    LaplacianSolver,
    _assemble_lower,
    _nested_dissection,
    _reduced_pattern,
)


def reference_pattern(i, j, red, fixed_pos, nf, k):
    """The plain numpy pattern analysis (gnet before issue 14): COO entries of the lower
    triangle, scipy's CSC conversion, and the values by ``np.bincount``."""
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


def _split(n, fixed):
    red = np.full(n, -1, np.int64)
    free = np.setdiff1d(np.arange(n), fixed)
    red[free] = np.arange(free.size)
    fixed_pos = np.full(n, -1, np.int64)
    fixed_pos[fixed] = np.arange(fixed.size)
    return red, fixed_pos, free.size


@pytest.mark.parametrize("seed", range(4))
def test_numba_pattern_matches_the_numpy_reference_bit_for_bit(seed):
    rng = np.random.default_rng(seed)
    n = 40
    # random multigraph: duplicate edges, both orientations, edges between fixed nodes
    i = rng.integers(0, n, 160)
    j = (i + rng.integers(1, n, 160)) % n
    i = np.r_[i, i[:10]]
    j = np.r_[j, j[:10]]
    i[::7], j[::7] = j[::7].copy(), i[::7].copy()
    fixed = rng.choice(n, 6, replace=False)
    k = rng.random(i.size) + 0.1
    red, fixed_pos, nf = _split(n, fixed)
    indptr, indices, sa, sb, so, rhs_e, rhs_f, rhs_x = _reduced_pattern(i, j, red, fixed_pos, nf)
    r_ptr, r_ind, r_low, (r_e, r_f, r_x) = reference_pattern(i, j, red, fixed_pos, nf, k)
    np.testing.assert_array_equal(indptr, r_ptr)
    np.testing.assert_array_equal(indices, r_ind)
    low = _assemble_lower(k, sa, sb, so, indices.size)
    assert np.array_equal(low, r_low)  # same sums in the same order: bit for bit
    np.testing.assert_array_equal(rhs_e, r_e)
    np.testing.assert_array_equal(rhs_f, r_f)
    np.testing.assert_array_equal(rhs_x, r_x)


def test_numba_pattern_of_a_lattice_matches_the_reference():
    lx, ly = 6, 9
    net = lattice.geometry(lx, ly)
    fixed = lattice.fixed_nodes(lx, ly)
    k = np.random.default_rng(3).random(net.n_edges) + 0.5
    red, fixed_pos, nf = _split(net.n_nodes, fixed)
    indptr, indices, sa, sb, so, *_ = _reduced_pattern(net.i, net.j, red, fixed_pos, nf)
    r_ptr, r_ind, r_low, _ = reference_pattern(net.i, net.j, red, fixed_pos, nf, k)
    np.testing.assert_array_equal(indptr, r_ptr)
    np.testing.assert_array_equal(indices, r_ind)
    assert np.array_equal(_assemble_lower(k, sa, sb, so, indices.size), r_low)
    # the matrix it describes is the reduced Laplacian, every row sums to its fixed links
    solver = LaplacianSolver(net.n_nodes, net.i, net.j, fixed)
    full = solver.matrix(k).toarray()
    np.testing.assert_array_equal(full, full.T)
    assert np.all(np.diag(full) > 0)


def test_nested_dissection_order_is_a_permutation_with_separators_last():
    lx, ly = 32, 40
    net = lattice.geometry(lx, ly)
    solver = LaplacianSolver(net.n_nodes, net.i, net.j, lattice.fixed_nodes(lx, ly),
                             pos=net.pos, ordering="nd")
    order = solver.elimination_order()
    np.testing.assert_array_equal(np.sort(order), np.arange(solver.n_free))
    # the last nodes eliminated (the top separator) cut the free nodes in two: removing
    # them leaves no edge between the two halves eliminated before them
    a = solver.matrix(np.ones(net.n_edges))
    import scipy.sparse.csgraph as csgraph

    n_sep = 2 * lx  # the first cut is at most about two rows (or columns) wide
    rest = order[:-n_sep]
    ncomp, _ = csgraph.connected_components(a[rest][:, rest], directed=False)
    assert ncomp >= 2


def test_nested_dissection_handles_tied_coordinates():
    # every node at the same point: no coordinate separates them; still a permutation
    n = 300
    ring = sp.csc_matrix((np.ones(n), (np.arange(n), (np.arange(n) + 1) % n)), shape=(n, n))
    low = sp.tril(ring + ring.T).tocsc()  # the lower triangle, as the kernel reads it
    low.sort_indices()
    ptr, adj = low.indptr.astype(np.int64), low.indices.astype(np.int64)
    order = _nested_dissection(np.zeros(n), np.zeros(n), ptr, adj, 8)
    np.testing.assert_array_equal(np.sort(order), np.arange(n))


@pytest.mark.parametrize("ordering", ["amd", "nd"])
def test_lattice_solve_matches_plain_spsolve(ordering):
    lx, ly = 24, 60
    kl, kr, _ = lattice.draw_springs(lx, ly, "uniform-k", seed=5)
    net = lattice.geometry(lx, ly)
    k = np.column_stack([kl.ravel(), kr.ravel()]).ravel()
    fixed = lattice.fixed_nodes(lx, ly)
    values = np.concatenate([np.full(lx, ly - 1.0), np.zeros(lx)])
    solver = LaplacianSolver(net.n_nodes, net.i, net.j, fixed, pos=net.pos, ordering=ordering)
    y = solver.solve(k, values)
    # plain: the full Laplacian from the incidence matrix, sliced, spsolve
    from gnet.laplacian import laplacian_matrix

    L = laplacian_matrix(net.replace(stiffness=k)).tocsr()
    free = np.setdiff1d(np.arange(net.n_nodes), fixed)
    y_ref = spla.spsolve(L[free][:, free].tocsc(), -(L[free][:, fixed] @ values))
    np.testing.assert_allclose(y[free], y_ref, rtol=1e-10, atol=0)


def test_auto_picks_amg_by_size_and_it_matches_cholmod(monkeypatch):
    from gnet import laplacian

    lx, ly = 16, 40
    kl, kr, _ = lattice.draw_springs(lx, ly, "uniform-k", seed=2)
    ref = lattice.elastic(lx, ly, k_left=kl, k_right=kr, method="cholmod")
    assert LaplacianSolver(ref.n_nodes, ref.i, ref.j, lattice.fixed_nodes(lx, ly)).method == "cholmod"
    monkeypatch.setattr(laplacian, "AMG_MIN_NODES", 100)
    solver = LaplacianSolver(ref.n_nodes, ref.i, ref.j, lattice.fixed_nodes(lx, ly))
    assert solver.method == "amg"
    net = lattice.elastic(lx, ly, k_left=kl, k_right=kr, solver=solver)
    assert net.meta["solver"] == "amg" and net.meta["residual"] < 1e-12
    np.testing.assert_allclose(net.displacement, ref.displacement, rtol=1e-10, atol=0)
    np.testing.assert_allclose(net.force, ref.force, rtol=0, atol=1e-10)
    monkeypatch.setattr(laplacian, "_have_pyamg", lambda: False)  # no pyamg: CHOLMOD
    assert LaplacianSolver(ref.n_nodes, ref.i, ref.j, lattice.fixed_nodes(lx, ly)).method == "cholmod"


def test_amg_that_does_not_converge_is_refused(monkeypatch):
    from gnet import laplacian

    monkeypatch.setattr(laplacian, "AMG_MAXITER", 1)
    kl, kr, _ = lattice.draw_springs(16, 40, "uniform-kinv", seed=1)
    with pytest.raises(ValueError, match="did not reach the relative residual.*method='cholmod'"):
        lattice.elastic(16, 40, k_left=kl, k_right=kr, method="amg")


def test_full_matrix_from_the_lower_triangle_matches_scipy():
    rng = np.random.default_rng(7)
    a = sp.random(30, 30, density=0.2, random_state=rng)
    a = (a + a.T + sp.eye(30)).tocsc()
    low = sp.tril(a).tocsc()
    low.sort_indices()
    from gnet.laplacian import _symmetric_full

    ptr, idx, data = _symmetric_full(low.indptr.astype(np.int64), low.indices.astype(np.int64),
                                     low.data)
    full = sp.csc_matrix((data, idx, ptr), shape=a.shape)
    assert full.has_sorted_indices
    np.testing.assert_array_equal(full.toarray(), a.toarray())


def reference_geometry(lx, ly):
    """The plain numpy lattice arrays (gnet before issue 14)."""
    rows, cols = np.divmod(np.arange(lx * ly), lx)
    x = cols + 0.5 * (rows % 2)
    kind = np.zeros(lx * ly, np.int8)
    kind[rows == 0] = 1
    kind[rows == ly - 1] = 2
    up = np.arange(lx * (ly - 1))
    ui, uj = np.divmod(up, lx)
    odd = ui % 2
    left = (ui + 1) * lx + (uj - 1 + odd) % lx
    right = (ui + 1) * lx + (uj + odd) % lx
    return (np.column_stack([x, rows.astype(float)]), kind, rows, cols, np.repeat(up, 2),
            np.column_stack([left, right]).ravel())


@pytest.mark.parametrize("lx, ly", [(2, 2), (5, 3), (8, 7), (13, 10)])
def test_closed_form_lattice_matches_the_numpy_reference(lx, ly):
    from gnet.network import NodeKind

    assert (int(NodeKind.BULK), int(NodeKind.TOP), int(NodeKind.BOTTOM)) == (0, 1, 2)
    net = lattice.geometry(lx, ly)
    pos, kind, rows, cols, i, j = reference_geometry(lx, ly)
    for got, want in ((net.pos, pos), (net.kind, kind), (net.row, rows), (net.col, cols),
                      (net.i, i), (net.j, j)):
        assert got.dtype == want.dtype
        np.testing.assert_array_equal(got, want)


def reference_floating(n, i, j, fixed):
    """The plain scipy floating-node check (gnet before issue 14's second pass)."""
    import scipy.sparse.csgraph as csgraph

    adj = sp.coo_matrix((np.ones(i.size), (i, j)), shape=(n, n))
    ncomp, labels = csgraph.connected_components(adj, directed=False)
    anchored = np.zeros(ncomp, bool)
    anchored[labels[fixed]] = True
    return np.flatnonzero(~anchored[labels]), int((~anchored).sum())


@pytest.mark.parametrize("seed", range(6))
def test_union_find_floating_nodes_match_scipy_components(seed):
    from gnet.laplacian import _floating_nodes

    rng = np.random.default_rng(seed)
    n = 200
    # sparse random multigraph: many small clusters, isolated nodes, self-loops, edges
    # listed from the larger index first
    m = rng.integers(50, 250)
    i = rng.integers(0, n, m)
    j = rng.integers(0, n, m)
    fixed = rng.choice(n, rng.integers(1, 8), replace=False)
    is_fixed = np.zeros(n, bool)
    is_fixed[fixed] = True
    nodes, n_clusters = _floating_nodes(n, i, j, is_fixed)
    ref_nodes, ref_clusters = reference_floating(n, i, j, fixed)
    np.testing.assert_array_equal(nodes, ref_nodes)
    assert n_clusters == ref_clusters
    assert ref_nodes.size > 0  # the case is not trivial


def test_union_find_on_a_long_chain_listed_backwards():
    from gnet.laplacian import _floating_nodes

    # a chain 0-1-...-n-1 given from its far end, anchored at 0: nothing floats; cut it and
    # the far part floats as one cluster
    n = 5000
    i = np.arange(n - 1, 0, -1)
    j = i - 1
    fixed = np.zeros(n, bool)
    fixed[0] = True
    nodes, n_clusters = _floating_nodes(n, i, j, fixed)
    assert nodes.size == 0 and n_clusters == 0
    keep = i != 3000
    nodes, n_clusters = _floating_nodes(n, i[keep], j[keep], fixed)
    np.testing.assert_array_equal(nodes, np.arange(3000, n))
    assert n_clusters == 1


@pytest.mark.parametrize("seed", range(3))
def test_cvxopt_matrix_from_csc_equals_the_triplet_constructor(seed):
    import sys

    from gnet import _cvxopt

    assert _cvxopt._fast_path() is not None  # the layout check passed on this cvxopt
    rng = np.random.default_rng(seed)
    a = sp.random(50, 50, density=0.1, random_state=rng, format="csc")  # empty columns too
    a.sort_indices()
    got = _cvxopt.spmatrix_from_csc(a.indptr, a.indices, a.data, 50)
    want = _cvxopt._from_triplets(a.indptr.astype(np.int64), a.indices.astype(np.int64),
                                  a.data, 50)
    assert got.size == want.size == (50, 50) and got.typecode == "d"
    for x, y in zip(got.CCS, want.CCS):
        assert np.array_equal(np.array(x), np.array(y))
    assert sys.getrefcount(got) == 2  # no reference leaked by the C call


def test_set_values_in_place_equals_assigning_v(monkeypatch):
    import cvxopt

    from gnet import _cvxopt

    a = sp.random(30, 30, density=0.2, random_state=np.random.default_rng(0), format="csc")
    a.sort_indices()
    new = np.arange(1.0, a.nnz + 1)
    m = _cvxopt.spmatrix_from_csc(a.indptr, a.indices, a.data, 30)
    _cvxopt.set_values(m, new)
    assert np.array_equal(np.array(m.V).ravel(), new)
    monkeypatch.setattr(_cvxopt, "_fast_path", lambda: None)  # the fallback: m.V = ...
    ref = _cvxopt.spmatrix_from_csc(a.indptr, a.indices, a.data, 30)
    _cvxopt.set_values(ref, new)
    assert [list(x) for x in m.CCS] == [list(x) for x in ref.CCS]
    assert isinstance(ref.V, cvxopt.matrix)
    with pytest.raises(ValueError, match=f"data: expected {a.nnz} values"):
        _cvxopt.set_values(m, new[:-1])


def test_lattice_solve_through_the_csc_path_is_bit_for_bit_the_triplet_one(monkeypatch):
    from gnet import _cvxopt

    lx, ly = 16, 30
    kl, kr, _ = lattice.draw_springs(lx, ly, "gaussian-kinv", seed=4)
    fast = lattice.elastic(lx, ly, k_left=kl, k_right=kr, method="cholmod")
    monkeypatch.setattr(_cvxopt, "_fast_path", lambda: None)  # as where the check fails
    plain = lattice.elastic(lx, ly, k_left=kl, k_right=kr, method="cholmod")
    assert np.array_equal(fast.displacement, plain.displacement)
    assert np.array_equal(fast.force, plain.force)


def reference_nested_dissection(x, y, ptr, adj, leaf):
    """The plain recursive nested dissection the numba kernel implements: split at the
    median of the longer extent (the first half = the first m//2 of a stable argsort,
    kept in node order), separator = first-half nodes with a neighbour in the second
    half, order = first half, second half, separator; sets of <= leaf nodes as they are."""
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


@pytest.mark.parametrize("case", ["lattice", "random", "ties"])
def test_nested_dissection_matches_the_plain_recursion(case):
    if case == "lattice":
        lx, ly = 20, 36
        net = lattice.geometry(lx, ly)
        solver = LaplacianSolver(net.n_nodes, net.i, net.j, lattice.fixed_nodes(lx, ly),
                                 pos=net.pos)
        a = solver.matrix(np.ones(net.n_edges)).tocsr()
        a.sort_indices()
        ptr, adj = a.indptr.astype(np.int64), a.indices.astype(np.int64)
        x = net.pos[solver.free_nodes, 0]
        y = net.pos[solver.free_nodes, 1]
        # the solver's own call, on the lower triangle only, gives the same order
        np.testing.assert_array_equal(
            solver.elimination_order(),
            reference_nested_dissection(x, y, ptr, adj, laplacian.ND_LEAF))
    else:
        rng = np.random.default_rng(1)
        n = 700
        x = rng.random(n) if case == "random" else rng.integers(0, 4, n).astype(float)
        y = rng.random(n) if case == "random" else rng.integers(0, 3, n).astype(float)
        g = sp.random(n, n, density=6 / n, random_state=rng, format="csr")
        g = ((g + g.T) > 0).astype(float).tocsr()
        g.setdiag(0)
        g.eliminate_zeros()
        g.sort_indices()
        ptr, adj = g.indptr.astype(np.int64), g.indices.astype(np.int64)
    # the kernel reads the lower triangle (CSC: rows >= column), the reference all edges
    low = sp.tril(sp.csr_matrix((np.ones(adj.size), adj, ptr), shape=(x.size, x.size))).tocsc()
    low.sort_indices()
    lptr, ladj = low.indptr.astype(np.int64), low.indices.astype(np.int64)
    for leaf in (4, 64):
        got = _nested_dissection(x, y, lptr, ladj, leaf)
        np.testing.assert_array_equal(got, reference_nested_dissection(x, y, ptr, adj, leaf))


@pytest.mark.parametrize("case", ["uniform", "ties", "outlier", "constant"])
def test_bucket_split_stamps_the_first_half_of_a_stable_sort(case):
    from gnet.laplacian import _bucket_split

    rng = np.random.default_rng(0)
    key = {"uniform": rng.random(5001), "ties": rng.integers(0, 7, 5001).astype(float),
           "outlier": np.r_[rng.random(5000) * 1e-9, 1e9],  # all but one in one bucket
           "constant": np.full(5001, 2.5)}[case]
    nodes = rng.permutation(key.size)  # stamps go to these node ids
    for half in (0, 1, 2500, 5000):
        stamp = np.full(key.size, -1, np.int64)
        _bucket_split(key, nodes, half, key.min(), key.max(), np.empty(16, np.int64),
                      np.empty(key.size), np.empty(key.size, np.int64), stamp, 4, 5)
        first = np.zeros(key.size, bool)
        first[np.argsort(key, kind="stable")[:half]] = True  # ties: the first in order
        np.testing.assert_array_equal(stamp[nodes], np.where(first, 4, 5))


def test_a_network_beyond_the_int32_entry_indices_is_refused(monkeypatch):
    from gnet import laplacian

    monkeypatch.setattr(laplacian, "_MAX_ENTRIES", 50)  # 2**31 would need ~70 GB of edges
    net = lattice.geometry(4, 8)
    with pytest.raises(ValueError, match="too large for this solver: 24 free nodes and 56 "
                                         "edges.*split the network"):
        LaplacianSolver(net.n_nodes, net.i, net.j, lattice.fixed_nodes(4, 8))

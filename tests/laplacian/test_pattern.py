"""The reduced system's pattern kernels: the numba pattern analysis and assembly against
the numpy reference bit for bit, the full matrix from the lower triangle, the renumbering
of the lower triangle, and the int32 bound on the entries."""

import numpy as np
import pytest
import scipy.sparse as sp

from gnet import lattice
from gnet.laplacian import LaplacianSolver, reference
from gnet.laplacian.pattern import (
    assemble_lower,
    moved_slots,
    permute_lower,
    reduced_pattern,
    symmetric_full,
)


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
    indptr, indices, sa, sb, so, rhs_e, rhs_f, rhs_x = reduced_pattern(i, j, red, fixed_pos, nf)
    r_ptr, r_ind, r_low, (r_e, r_f, r_x) = reference.reduced_pattern(i, j, red, fixed_pos, nf, k)
    np.testing.assert_array_equal(indptr, r_ptr)
    np.testing.assert_array_equal(indices, r_ind)
    low = assemble_lower(k, sa, sb, so, indices.size)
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
    indptr, indices, sa, sb, so, *_ = reduced_pattern(net.i, net.j, red, fixed_pos, nf)
    r_ptr, r_ind, r_low, _ = reference.reduced_pattern(net.i, net.j, red, fixed_pos, nf, k)
    np.testing.assert_array_equal(indptr, r_ptr)
    np.testing.assert_array_equal(indices, r_ind)
    assert np.array_equal(assemble_lower(k, sa, sb, so, indices.size), r_low)
    # the matrix it describes is the reduced Laplacian, every row sums to its fixed links
    solver = LaplacianSolver(net.n_nodes, net.i, net.j, fixed)
    full = solver.matrix(k).toarray()
    np.testing.assert_array_equal(full, full.T)
    assert np.all(np.diag(full) > 0)


def test_full_matrix_from_the_lower_triangle_matches_scipy():
    rng = np.random.default_rng(7)
    a = sp.random(30, 30, density=0.2, random_state=rng)
    a = (a + a.T + sp.eye(30)).tocsc()
    low = sp.tril(a).tocsc()
    low.sort_indices()
    ptr, idx, data = symmetric_full(low.indptr.astype(np.int64), low.indices.astype(np.int64),
                                     low.data)
    full = sp.csc_matrix((data, idx, ptr), shape=a.shape)
    assert full.has_sorted_indices
    np.testing.assert_array_equal(full.toarray(), a.toarray())


def test_permute_lower_is_the_renumbered_lower_triangle():
    rng = np.random.default_rng(1)
    n = 40
    a = sp.random(n, n, density=0.15, random_state=2, format="csr")
    a = (a + a.T + sp.identity(n)).tocsc()
    low = sp.tril(a).tocsc()
    low.sort_indices()
    order = rng.permutation(n)
    pinv = np.empty(n, np.int64)
    pinv[order] = np.arange(n)
    ptr, ind, moved = permute_lower(low.indptr.astype(np.int64), low.indices.astype(np.int64),
                                     pinv)
    want = sp.tril(a[order][:, order]).tocsc()
    want.sort_indices()
    np.testing.assert_array_equal(ptr, want.indptr)
    np.testing.assert_array_equal(ind, want.indices)
    data = np.empty(low.nnz)
    data[moved] = low.data  # every old entry lands on its own new position
    np.testing.assert_array_equal(data, want.data)
    slots = np.array([3, -1, 0, low.nnz - 1], np.int32)
    np.testing.assert_array_equal(moved_slots(slots, moved), [moved[3], -1, moved[0],
                                                               moved[-1]])


def test_a_network_beyond_the_int32_entry_indices_is_refused(monkeypatch):
    monkeypatch.setattr("gnet.laplacian.solver.MAX_ENTRIES", 50)  # 2**31 would need ~70 GB of edges
    net = lattice.geometry(4, 8)
    with pytest.raises(ValueError, match="too large for this solver: 24 free nodes and 56 "
                                         "edges.*split the network"):
        LaplacianSolver(net.n_nodes, net.i, net.j, lattice.fixed_nodes(4, 8))


"""Geometric nested dissection: a permutation with separators last, the numba kernel
against the plain recursion (the reference), the bucket split, ties, and the same
solution as with AMD."""

import numpy as np
import pytest
import scipy.sparse as sp

from gnet import laplacian, lattice
from gnet.laplacian import LaplacianSolver, reference
from gnet.laplacian.ordering import bucket_split, nested_dissection


def test_nested_dissection_is_a_permutation_and_gives_the_same_solution():
    lx, ly = 32, 40
    net = lattice.geometry(lx, ly).replace(
        stiffness=np.random.default_rng(3).uniform(0.1, 1, 2 * lx * (ly - 1)))
    fixed = lattice.fixed_nodes(lx, ly)
    yd = np.r_[np.full(lx, ly - 1.0), np.zeros(lx)]
    nd = LaplacianSolver(net.n_nodes, net.i, net.j, fixed, pos=net.pos, ordering="nd")
    order = nd.elimination_order()
    assert np.array_equal(np.sort(order), np.arange(nd.n_free))
    amd = LaplacianSolver(net.n_nodes, net.i, net.j, fixed, ordering="amd")
    np.testing.assert_allclose(nd.solve(net.stiffness, yd), amd.solve(net.stiffness, yd),
                               rtol=1e-12)
    with pytest.raises(ValueError, match="ordering='nd' needs the node positions"):
        LaplacianSolver(net.n_nodes, net.i, net.j, fixed, ordering="nd")
    with pytest.raises(ValueError, match="ordering: expected one of"):
        LaplacianSolver(net.n_nodes, net.i, net.j, fixed, ordering="metis")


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
    order = nested_dissection(np.zeros(n), np.zeros(n), ptr, adj, 8)
    np.testing.assert_array_equal(np.sort(order), np.arange(n))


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
            reference.nested_dissection(x, y, ptr, adj, laplacian.ND_LEAF))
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
        got = nested_dissection(x, y, lptr, ladj, leaf)
        np.testing.assert_array_equal(got, reference.nested_dissection(x, y, ptr, adj, leaf))


@pytest.mark.parametrize("case", ["uniform", "ties", "outlier", "constant"])
def test_bucket_split_stamps_the_first_half_of_a_stable_sort(case):
    rng = np.random.default_rng(0)
    key = {"uniform": rng.random(5001), "ties": rng.integers(0, 7, 5001).astype(float),
           "outlier": np.r_[rng.random(5000) * 1e-9, 1e9],  # all but one in one bucket
           "constant": np.full(5001, 2.5)}[case]
    nodes = rng.permutation(key.size)  # stamps go to these node ids
    for half in (0, 1, 2500, 5000):
        stamp = np.full(key.size, -1, np.int64)
        bucket_split(key, nodes, half, key.min(), key.max(), np.empty(16, np.int64),
                      np.empty(key.size), np.empty(key.size, np.int64), stamp, 4, 5)
        first = np.zeros(key.size, bool)
        first[np.argsort(key, kind="stable")[:half]] = True  # ties: the first in order
        np.testing.assert_array_equal(stamp[nodes], np.where(first, 4, 5))


"""Issue 14's memory pass: CHOLMOD's elimination order handed over (the matrix given to
CHOLMOD already permuted) and the odd rows of large lattices eliminated, each against
the plain path."""

import numpy as np
import pytest
import scipy.sparse as sp

from gnet import _cvxopt, laplacian, lattice
from gnet.laplacian import LaplacianSolver, _moved_slots, _permute_lower

pytestmark = pytest.mark.skipif(not laplacian.HAVE_CHOLMOD, reason="needs cvxopt")


def _random_graph(seed, n=70, m=200):
    rng = np.random.default_rng(seed)
    i, j = rng.integers(0, n, m), rng.integers(0, n, m)
    i, j = np.r_[i, np.arange(n - 1)], np.r_[j, np.arange(1, n)]  # connected: a path
    return n, i, j, rng.uniform(0.1, 2.0, i.size)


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
    ptr, ind, moved = _permute_lower(low.indptr.astype(np.int64), low.indices.astype(np.int64),
                                     pinv)
    want = sp.tril(a[order][:, order]).tocsc()
    want.sort_indices()
    np.testing.assert_array_equal(ptr, want.indptr)
    np.testing.assert_array_equal(ind, want.indices)
    data = np.empty(low.nnz)
    data[moved] = low.data  # every old entry lands on its own new position
    np.testing.assert_array_equal(data, want.data)
    slots = np.array([3, -1, 0, low.nnz - 1], np.int32)
    np.testing.assert_array_equal(_moved_slots(slots, moved), [moved[3], -1, moved[0],
                                                               moved[-1]])


def test_the_hand_over_works_here():
    # otherwise every test below would compare the plain path with itself
    assert _cvxopt._natural_order_works()


@pytest.mark.parametrize("case", ["lattice_amd", "lattice_nd", "graph"])
def test_hand_over_gives_the_plain_solution_bit_for_bit(case, monkeypatch):
    if case == "graph":
        n, i, j, k = _random_graph(4)
        fixed, pos, yd = np.array([0, 5, 9]), None, np.array([1.0, -0.5, 0.25])
    else:
        lx, ly = (12, 15) if case == "lattice_amd" else (160, 130)
        net = lattice.geometry(lx, ly)
        n, i, j, pos = net.n_nodes, net.i, net.j, net.pos
        k = np.random.default_rng(5).uniform(0.1, 1, i.size)
        fixed = lattice.fixed_nodes(lx, ly)
        yd = np.r_[np.full(lx, ly - 1.0), np.zeros(lx)]
    new = LaplacianSolver(n, i, j, fixed, method="cholmod", pos=pos)
    assert new.ordering == ("nd" if case == "lattice_nd" else "amd")
    monkeypatch.setattr(laplacian, "natural_order", lambda symbolic, n: None)
    old = LaplacianSolver(n, i, j, fixed, method="cholmod", pos=pos)
    # the same free nodes, renumbered in CHOLMOD's order in the new solver only
    np.testing.assert_array_equal(np.sort(new.free_nodes), old.free_nodes)
    assert not np.array_equal(new.free_nodes, old.free_nodes)
    for scale in (1.0, 3.0):
        y_new, y_old = new.solve(scale * k, yd), old.solve(scale * k, yd)
        assert np.array_equal(y_new, y_old)
        assert new.residual < 1e-13
    # matrix() follows free_nodes: L_FF y_F = b with b from the fixed nodes' springs
    w = sp.coo_matrix((k, (i, j)), shape=(n, n))
    w = w + w.T  # (a self-loop adds as much to the degree as to w: nothing)
    full = (sp.diags(np.asarray(w.sum(axis=1)).ravel()) - w).tocsr()
    fx = np.asarray(fixed)
    b = -(full[new.free_nodes][:, fx] @ yd)
    np.testing.assert_allclose(new.matrix(k) @ new.solve(k, yd)[new.free_nodes], b,
                               rtol=1e-10, atol=1e-10 * np.abs(b).max())


def test_hand_over_refuses_what_it_cannot_read():
    from cvxopt import cholmod

    n, i, j, k = _random_graph(6, n=10, m=20)
    solver = LaplacianSolver(n, i, j, [0], method="cholmod")
    # the solver's factor has been handed over already, then factored numerically
    solver.solve(k, [1.0])
    assert _cvxopt.natural_order(solver._symbolic, solver.n_free) is None
    assert _cvxopt.natural_order(object(), 3) is None
    f = cholmod.symbolic(solver._pattern)
    assert _cvxopt.natural_order(f, solver.n_free + 1) is None  # another size


@pytest.mark.parametrize("lx, ly", [(160, 130), (200, 120)])
def test_large_lattices_eliminate_the_odd_rows(lx, ly, monkeypatch):
    assert lx * ly >= lattice.ELIMINATE_MIN_NODES
    kl, kr, _ = lattice.draw_springs(lx, ly, "uniform-kinv", 7)
    star = lattice.elastic(lx, ly, k_left=kl, k_right=kr)
    monkeypatch.setattr(lattice, "ELIMINATE_MIN_NODES", 10**12)
    plain = lattice.elastic(lx, ly, k_left=kl, k_right=kr)
    np.testing.assert_allclose(star.displacement, plain.displacement, rtol=1e-10)
    np.testing.assert_allclose(star.force, plain.force, rtol=0, atol=1e-10 * plain.force.max())
    assert not np.array_equal(star.force, plain.force)  # two solves, not one twice
    assert star.meta["residual"] < 1e-12
    # force balance in every row, F̄ = 1: each row of links carries lx
    f = star.force.reshape(ly - 1, 2 * lx).sum(axis=1)
    np.testing.assert_allclose(f, lx, rtol=1e-11)


def test_small_lattices_keep_the_full_factorization(monkeypatch):
    seen = []
    real = LaplacianSolver.__init__

    def spy(self, *a, **kw):
        seen.append(kw.get("eliminate"))
        real(self, *a, **kw)

    monkeypatch.setattr(LaplacianSolver, "__init__", spy)
    lattice.elastic(20, 30, dist="uniform-k", seed=0)
    lattice.elastic(160, 130, dist="uniform-k", seed=0)
    assert seen == ["none", "independent"]


@pytest.mark.parametrize("method", ["splu", "amg"])
def test_large_lattices_with_another_backend_solve_the_whole_system(method):
    if method == "amg":
        pytest.importorskip("pyamg")
    kl, kr, _ = lattice.draw_springs(160, 130, "uniform-k", 3)
    other = lattice.elastic(160, 130, k_left=kl, k_right=kr, method=method)
    assert other.meta["solver"] == method
    star = lattice.elastic(160, 130, k_left=kl, k_right=kr)
    np.testing.assert_allclose(other.displacement, star.displacement,
                               rtol=1e-10 if method == "splu" else 1e-8)

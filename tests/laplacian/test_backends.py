"""The backends: CHOLMOD, SuperLU and AMG agree; method="auto" picks AMG by size; AMG
refuses a solve that does not converge; CHOLMOD's elimination order handed over (the
matrix given to CHOLMOD already permuted) gives the plain path's solution bit for bit."""

import numpy as np
import pytest
import scipy.sparse as sp

from gnet import _cvxopt, laplacian, lattice
from gnet.laplacian import LaplacianSolver, backends

needs_cholmod = pytest.mark.skipif(not laplacian.HAVE_CHOLMOD, reason="needs cvxopt")


def test_backends_agree(random_network):
    net = random_network(4, n=200, extra=400)
    fixed = (np.array([3, 50, 120]), np.array([0.0, 1.0, -1.0]))
    ys = [laplacian.solve(net, fixed, method=m).displacement for m in ("cholmod", "splu", "amg")]
    np.testing.assert_allclose(ys[0], ys[1], rtol=1e-11, atol=1e-12)
    np.testing.assert_allclose(ys[0], ys[2], rtol=1e-8, atol=1e-9)


def test_auto_picks_amg_by_size_and_it_matches_cholmod(monkeypatch):
    lx, ly = 16, 40
    kl, kr, _ = lattice.draw_springs(lx, ly, "uniform-k", seed=2)
    ref = lattice.elastic(lx, ly, k_left=kl, k_right=kr, method="cholmod")
    assert (LaplacianSolver(ref.n_nodes, ref.i, ref.j, lattice.fixed_nodes(lx, ly)).method
            == "cholmod")
    monkeypatch.setattr(backends, "AMG_MIN_NODES", 100)
    solver = LaplacianSolver(ref.n_nodes, ref.i, ref.j, lattice.fixed_nodes(lx, ly))
    assert solver.method == "amg"
    net = lattice.elastic(lx, ly, k_left=kl, k_right=kr, solver=solver)
    assert net.meta["solver"] == "amg" and net.meta["residual"] < 1e-12
    np.testing.assert_allclose(net.displacement, ref.displacement, rtol=1e-10, atol=0)
    np.testing.assert_allclose(net.force, ref.force, rtol=0, atol=1e-10)
    monkeypatch.setattr(backends, "have_pyamg", lambda: False)  # no pyamg: CHOLMOD
    assert (LaplacianSolver(ref.n_nodes, ref.i, ref.j, lattice.fixed_nodes(lx, ly)).method
            == "cholmod")


def test_amg_that_does_not_converge_is_refused(monkeypatch):
    monkeypatch.setattr(backends, "AMG_MAXITER", 1)
    kl, kr, _ = lattice.draw_springs(16, 40, "uniform-kinv", seed=1)
    with pytest.raises(ValueError, match="did not reach the relative residual.*method='cholmod'"):
        lattice.elastic(16, 40, k_left=kl, k_right=kr, method="amg")


def _random_graph(seed, n=70, m=200):
    rng = np.random.default_rng(seed)
    i, j = rng.integers(0, n, m), rng.integers(0, n, m)
    i, j = np.r_[i, np.arange(n - 1)], np.r_[j, np.arange(1, n)]  # connected: a path
    return n, i, j, rng.uniform(0.1, 2.0, i.size)


@needs_cholmod
def test_the_hand_over_works_here():
    # otherwise every test below would compare the plain path with itself
    assert _cvxopt._natural_order_works()


@needs_cholmod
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
    monkeypatch.setattr("gnet.laplacian.solver.natural_order", lambda symbolic, n: None)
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


@needs_cholmod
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


"""The crossover's fast paths against the plain ones (issue 14, item 3).

* ``LaplacianSolver(eliminate="independent")`` (star-mesh elimination of an independent
  set before CHOLMOD) against the plain factorization: the same displacements to 1e-10
  relative, on lattices and on a random multigraph with floating nodes.
* the crossover loop on arrays (``crossover._solve``, ``crossover._spring_constants``)
  against the public composition ``qmodel.spring_constants`` + ``lattice.solve_lattice``
  + ``node_F_q``: bit for bit with the plain solver, to 1e-10 with the elimination.
* ``correlations.correlation_at`` (direct sum) against ``correlations.correlation`` (FFT).
"""

import numpy as np
import pytest

from gnet import crossover, lattice, qmodel
from gnet.analysis.correlations import correlation, correlation_at, fluctuations
from gnet.analysis.forces import node_F_q
from gnet.analysis.summary import strain_deviation
from gnet.laplacian import LaplacianSolver


def _pair(lx, ly, **kw):
    geo = lattice.geometry(lx, ly)
    fixed = lattice.fixed_nodes(lx, ly)
    args = (geo.n_nodes, geo.i, geo.j, fixed)
    return (geo, LaplacianSolver(*args, pos=geo.pos, **kw),
            LaplacianSolver(*args, pos=geo.pos, eliminate="independent", **kw))


@pytest.mark.parametrize("lx, ly", [(2, 3), (3, 4), (8, 9), (16, 60), (160, 150)])
def test_elimination_matches_the_full_factorization(lx, ly):
    geo, plain, star = _pair(lx, ly)
    assert star.eliminate == "independent" and plain.eliminate == "none"
    yd = np.r_[np.full(lx, ly - 1.0), np.zeros(lx)]
    rng = np.random.default_rng(lx * ly)
    # lognormal sigma 2: k over ~7 decades; wider, any two direct solvers differ by more
    # than 1e-10 (sigma 4 at 160 x 150: CHOLMOD with AMD against nested dissection 1.4e-9,
    # SuperLU 4e-10, the elimination 4e-10: the conditioning, not the method)
    for k in (rng.uniform(0.1, 1, geo.n_edges), np.exp(rng.normal(0, 2, geo.n_edges)),
              1e300 * rng.uniform(1e-6, 1, geo.n_edges)):
        y0, y1 = plain.solve(k, yd), star.solve(k, yd)
        np.testing.assert_allclose(y1, y0, rtol=1e-10, atol=1e-10 * np.abs(y0).max())
        assert star.residual < 1e-12


def test_eliminated_nodes_are_the_odd_rows():
    lx, ly = 6, 9
    geo, _, star = _pair(lx, ly)
    centres = star._star["centres"]  # (node indices)
    assert np.array_equal(np.sort(centres), np.flatnonzero(geo.row % 2 == 1))
    # and the inner system holds the even free rows only
    inner = star._star["inner"]  # (numbered in CHOLMOD's elimination order)
    assert np.array_equal(np.sort(inner.free_nodes), np.flatnonzero((geo.row % 2 == 0) & (geo.row > 0)
                                                           & (geo.row < ly - 1)))


def test_elimination_on_a_multigraph_with_floating_nodes():
    rng = np.random.default_rng(3)
    n = 60
    i = rng.integers(0, 50, 150)
    j = rng.integers(0, 50, 150)
    keep = i != j
    i, j = np.r_[i[keep], 55, 55, 56], np.r_[j[keep], 56, 56, 57]  # 55-57: a floating cluster
    i, j = np.r_[i, i[:10]], np.r_[j, j[:10]]  # parallel edges
    fixed = np.array([0, 1, 2])
    args = (n, i, j, fixed)
    plain = LaplacianSolver(*args, on_floating="exclude")
    star = LaplacianSolver(*args, on_floating="exclude", eliminate="independent")
    assert star._star["centres"].size > 5
    for _ in range(3):
        k = rng.uniform(0.01, 1, i.size)
        yd = rng.normal(size=3)
        y0, y1 = plain.solve(k, yd), star.solve(k, yd)
        assert np.array_equal(np.isnan(y0), np.isnan(y1))
        ok = ~np.isnan(y0)
        np.testing.assert_allclose(y1[ok], y0[ok], rtol=1e-10, atol=1e-12)


def test_elimination_falls_back_when_the_mesh_underflows():
    lx, ly = 8, 9
    geo, plain, star = _pair(lx, ly)
    yd = np.r_[np.full(lx, ly - 1.0), np.zeros(lx)]
    k = np.where(np.arange(geo.n_edges) % 2 == 0, 1.0, 1e-250)  # k_p k_q / d underflows
    y0, y1 = plain.solve(k, yd), star.solve(k, yd)
    np.testing.assert_array_equal(y1, y0)  # the full factorization, the same steps
    # and the next solve, whose mesh does not underflow, is the eliminated one again,
    # after the fallback renumbered the full system's free nodes
    k = np.random.default_rng(2).uniform(0.1, 1, geo.n_edges)
    y0, y1 = plain.solve(k, yd), star.solve(k, yd)
    np.testing.assert_allclose(y1, y0, rtol=1e-12, atol=1e-12 * np.abs(y0).max())


def test_elimination_options_are_checked():
    geo = lattice.geometry(4, 5)
    fixed = lattice.fixed_nodes(4, 5)
    with pytest.raises(ValueError, match="eliminate: expected one of"):
        LaplacianSolver(geo.n_nodes, geo.i, geo.j, fixed, eliminate="odd")
    with pytest.raises(ValueError, match="needs method='cholmod'"):
        LaplacianSolver(geo.n_nodes, geo.i, geo.j, fixed, method="splu", eliminate="independent")


def test_spring_constants_kernel_is_the_library_function():
    q = qmodel.draw_q(16, 30, seed=1)
    F = np.random.default_rng(1).uniform(0.1, 3, (30, 16))
    kl, kr = qmodel.spring_constants(q, F)
    np.testing.assert_array_equal(crossover._spring_constants(q, F),
                                  np.column_stack([kl.ravel(), kr.ravel()]).ravel())


@pytest.mark.parametrize("eliminate", ["none", "independent"])
def test_loop_on_arrays_matches_solve_lattice(eliminate, monkeypatch):
    monkeypatch.setattr(crossover, "ELIMINATE", eliminate)
    lx, ly = 16, 40
    q = qmodel.draw_q(lx, ly, seed=7)
    its = list(crossover.iterate(lx, ly, n_iter=12, q=q, record=[0, 1, 5, 12]))
    geo = lattice.geometry(lx, ly)
    F_prev = np.ones((ly, lx))
    exact = eliminate == "none"
    for it in its:
        if it.n > 0:  # network n from the F of the recorded network n - 1 (n = 1 only)
            if it.n != 1:
                continue
            F_prev = its[0].F
        kl, kr = qmodel.spring_constants(q, F_prev)
        ref = lattice.solve_lattice(geo.replace(stiffness=np.column_stack(
            [kl.ravel(), kr.ravel()]).ravel()))
        F, _, _ = node_F_q(ref)
        check = np.testing.assert_array_equal if exact else (
            lambda a, b: np.testing.assert_allclose(a, b, rtol=1e-10, atol=1e-12))
        check(it.net.force, ref.force)
        check(it.net.displacement, ref.displacement)
        check(it.F, F.reshape(ly, lx))
        assert it.net.meta["dY"] == pytest.approx(ref.meta["dY"], rel=0 if exact else 1e-10)
        assert it.dS_N == pytest.approx(strain_deviation(ref), rel=0 if exact else 1e-8)
        assert it.net.fixed.sum() == 2 * lx and it.net.meta["n"] == it.n
    # the two solvers agree along the whole run
    monkeypatch.setattr(crossover, "ELIMINATE", "none" if eliminate != "none" else "independent")
    other = list(crossover.iterate(lx, ly, n_iter=12, q=q, record=[12]))[0]
    np.testing.assert_allclose(other.net.force, its[-1].net.force, rtol=1e-10, atol=1e-12)
    assert other.dS_N == pytest.approx(its[-1].dS_N, rel=1e-8)


def test_correlation_at_matches_the_fft_table():
    rng = np.random.default_rng(5)
    F = rng.gamma(3.0, 1 / 3, (2, 40, 16))
    F[:, 0] = 1.0  # a constant row: left out
    q = rng.uniform(0, 1, (2, 40, 16))
    q[:, -1] = np.nan  # an undefined row: left out
    for fields in (F, q):
        d = fluctuations(fields)
        table = correlation(d, 3).set_index(["k", "j"])["C"]
        lags = [(0, 1), (2, 0), (3, 15), (1, 17)]
        got = correlation_at(d, lags)
        want = [table[(k, j % 16)] for k, j in lags]
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-15)
    assert correlation_at(fluctuations(F), [(0, 0)])[0] == pytest.approx(1.0)


def test_correlation_at_is_nan_where_correlation_refuses():
    d = np.random.default_rng(0).normal(size=(1, 6, 8))
    d[0, 1::2] = np.nan  # no pair of usable rows at odd separations
    got = correlation_at(d, [(0, 1), (1, 0), (2, 0), (6, 0)])
    assert np.isfinite(got[0]) and np.isnan(got[1:]).all()  # k = 2 > 1, which has no pair
    with pytest.raises(ValueError, match="no row pair at k = 1"):
        correlation(d, 2)


@pytest.mark.parametrize("eliminate", ["none", "independent"])
def test_resolve_forces_is_solve_bit_for_bit(eliminate):
    lx, ly = 16, 30
    geo = lattice.geometry(lx, ly)
    fixed = lattice.fixed_nodes(lx, ly)
    a = LaplacianSolver(geo.n_nodes, geo.i, geo.j, fixed, pos=geo.pos, method="cholmod",
                        eliminate=eliminate)
    b = LaplacianSolver(geo.n_nodes, geo.i, geo.j, fixed, pos=geo.pos, method="cholmod",
                        eliminate=eliminate)
    yd = np.r_[np.full(lx, ly - 1.0), np.zeros(lx)]
    rng = np.random.default_rng(2)
    for _ in range(3):  # re-solves too: the values copied in place into CHOLMOD's matrix
        k = rng.uniform(1e-3, 1, geo.n_edges)
        k /= 2 * k.max()  # max 1/2: in [1/4, 1), what solve() leaves unscaled
        y0 = a.solve(k, yd)
        y1, force = b._resolve_forces(k, yd)
        np.testing.assert_array_equal(y1, y0)
        np.testing.assert_array_equal(force, k * (y0[geo.i] - y0[geo.j]))
        assert b.residual == a.residual < 1e-12 and b.n_solves == a.n_solves


def test_crossover_refuses_spring_constants_that_underflow():
    q = qmodel.draw_q(4, 6, seed=1)
    q[2, 1] = 5e-324  # k = qF underflows to 0 once scaled by 2^-2
    with pytest.raises(ValueError, match="network 0: its spring constants span too many"):
        list(crossover.iterate(4, 6, n_iter=3, q=q))

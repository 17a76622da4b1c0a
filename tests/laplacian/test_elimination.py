"""The star-mesh elimination (eliminate="independent") against the full factorization:
on lattices (where it eliminates the odd rows) and on a multigraph with floating nodes,
its fallback when a mesh constant underflows, its option checks, and which lattices
lattice.elastic eliminates."""

import numpy as np
import pytest

from gnet import laplacian, lattice
from gnet.laplacian import LaplacianSolver

needs_cholmod = pytest.mark.skipif(not laplacian.HAVE_CHOLMOD, reason="needs cvxopt")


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
    centres = star.star_mesh.centres  # (node indices)
    assert np.array_equal(np.sort(centres), np.flatnonzero(geo.row % 2 == 1))
    # and the inner system holds the even free rows only
    inner = star.star_mesh.inner  # (numbered in CHOLMOD's elimination order)
    assert np.array_equal(np.sort(inner.free_nodes),
                          np.flatnonzero((geo.row % 2 == 0) & (geo.row > 0)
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
    assert star.star_mesh.centres.size > 5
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


@needs_cholmod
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


@needs_cholmod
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


@needs_cholmod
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


"""The star-mesh elimination (eliminate="independent") against the full factorization:
on lattices (where it eliminates the odd rows) and on a multigraph with floating nodes,
its fallback when a mesh constant underflows, its option checks, which lattices
lattice.elastic eliminates, and its inner system against the transform written out."""

import numpy as np
import pytest

from gnet import laplacian, lattice
from gnet.laplacian import LaplacianSolver, laplacian_matrix
from gnet.laplacian.solver import NodeSplit, ReducedSystem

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



def _reduced_network(geo, fixed, centres, k):
    """The star-mesh transform written out edge by edge: the edges touching no centre,
    then for every centre (increasing) and every pair p < q of its edges (in edge order)
    a mesh spring k_p k_q / Σk between their other ends, unless those are one node or
    both fixed. Returns its ``i, j`` and spring constants."""
    fixed, centres = set(fixed.tolist()), set(centres.tolist())
    touches = np.array([a in centres or b in centres for a, b in zip(geo.i, geo.j)])
    i, j, g = list(geo.i[~touches]), list(geo.j[~touches]), list(k[~touches])
    for c in sorted(centres):
        star = [(e, int(geo.j[e] if geo.i[e] == c else geo.i[e]))
                for e in np.flatnonzero((geo.i == c) | (geo.j == c))]
        d = sum(k[e] for e, _ in star)
        for p, (ep, a) in enumerate(star):
            for eq, b in star[p + 1:]:
                if a != b and not (a in fixed and b in fixed):
                    i.append(a)
                    j.append(b)
                    g.append(k[ep] * k[eq] / d)
    return np.array(i), np.array(j), np.array(g)


@pytest.mark.parametrize("lx, ly", [(6, 9), (5, 12)])
def test_the_inner_system_is_made_from_the_reduced_networks_split(lx, ly):
    """The inner system is an ordinary ReducedSystem of the reduced network's NodeSplit:
    made again from that network (written out here) it has the same CHOLMOD order and
    entries; its matrix is the Schur complement of the eliminated nodes in L_FF; and the
    public constructor, which sees the eliminated nodes as floating (they are on no edge
    of the reduced network), gives the full solve's displacements everywhere else."""
    geo, plain, star = _pair(lx, ly)
    fixed = lattice.fixed_nodes(lx, ly)
    inner, centres = star.star_mesh.inner, star.star_mesh.centres
    assert type(inner) is ReducedSystem and inner.i is None  # no edge list kept
    k = np.random.default_rng(lx).uniform(0.1, 1, geo.n_edges)
    i, j, g = _reduced_network(geo, fixed, centres, k)
    kept = np.setdiff1d(np.setdiff1d(np.arange(geo.n_nodes), fixed), centres)
    split = NodeSplit(n_nodes=geo.n_nodes, i=i, j=j, fixed_nodes=fixed, free_nodes=kept,
                      floating=np.empty(0, np.int64), pos=geo.pos)
    again = ReducedSystem(split, method="cholmod", ordering=star.ordering)
    assert np.array_equal(again.free_nodes, inner.free_nodes) and again.nnz == inner.nnz
    L = laplacian_matrix(geo, k).toarray()
    f = again.free_nodes
    schur = L[np.ix_(f, f)] - L[np.ix_(f, centres)] @ np.diag(
        1 / np.diag(L)[centres]) @ L[np.ix_(centres, f)]  # L_cc is diagonal: independent
    np.testing.assert_allclose(again.matrix(g).toarray(), schur, rtol=1e-12, atol=1e-14)
    public = LaplacianSolver(geo.n_nodes, i, j, fixed, on_floating="exclude")
    assert np.array_equal(np.sort(public.floating), np.sort(centres))
    yd = np.r_[np.full(lx, ly - 1.0), np.zeros(lx)]
    y0, y1 = plain.solve(k, yd), public.solve(g, yd)
    ok = np.setdiff1d(np.arange(geo.n_nodes), centres)
    np.testing.assert_allclose(y1[ok], y0[ok], rtol=1e-12, atol=1e-12 * np.abs(y0).max())

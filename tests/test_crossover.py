"""The iterated crossover from the elastic network to the q-model."""

import numpy as np
import pytest

import gnet
from gnet import crossover, laplacian, lattice, qmodel
from gnet.analysis import strain_deviation
from gnet.laplacian.solver import ReducedSystem


@pytest.fixture(scope="module")
def run16():
    q = qmodel.draw_q(16, 60, seed=7)
    return q, list(crossover.iterate(16, 60, n_iter=40, q=q))


def test_network_zero_is_the_elastic_network(run16):
    q, its = run16
    assert its[0].n == 0
    el = lattice.elastic(16, 60, k_left=q, k_right=1 - q)
    np.testing.assert_allclose(its[0].net.force, el.force, rtol=0, atol=1e-12)
    assert its[0].dS_N == pytest.approx(strain_deviation(el), rel=1e-10)


def test_network_n_uses_the_forces_of_network_n_minus_1(run16):
    q, its = run16
    for n in (1, 7, 40):
        kl, kr = lattice.springs(its[n].net)
        F = its[n - 1].F
        ratio = kl / (q * F[:-1])  # k(n) ∝ F(n-1) q, up to the common 1/ΔY
        np.testing.assert_allclose(ratio, ratio.flat[0], rtol=1e-12)
        np.testing.assert_allclose(kr / ((1 - q) * F[:-1]), ratio.flat[0], rtol=1e-12)


def test_every_network_balances_forces(run16):
    _, its = run16
    for it in its[::10]:
        np.testing.assert_allclose(it.F.sum(axis=1), 16.0, atol=1e-10)
        kcl = laplacian.kcl_residual(it.net)
        assert np.abs(kcl).max() < 1e-10
        assert it.net.meta["residual"] < 1e-12


def test_strain_deviation_and_force_mismatch_decrease(run16):
    _, its = run16
    ds = np.array([it.dS_N for it in its])
    rms = np.array([it.df_rms for it in its])
    assert ds[0] > 0.1  # the elastic limit, ~0.2 in the paper
    assert np.all(np.diff(ds) < 0)
    assert np.all(np.diff(rms) < 0)
    assert ds[-1] < ds[0] / 100
    # the realized q approach the targets
    q = run16[0]
    assert np.abs(its[-1].q - q).max() < np.abs(its[0].q - q).max() / 5


def test_qmodel_is_the_fixed_point():
    # Feed the q-model's own forces in: the next network has zero strain deviation and
    # reproduces the q-model (the comparison of _compare is then 0).
    q = qmodel.draw_q(8, 30, seed=1)
    qm = qmodel.propagate(8, 30, q=q)
    F = gnet.node_forces(qm).F.to_numpy().reshape(30, 8)
    kl, kr = qmodel.spring_constants(q, F)
    solved = lattice.elastic(8, 30, k_left=kl, k_right=kr)
    it = crossover._compare(1, solved, F, q, q)
    assert it.dS_N < 1e-24 and it.df_max < 1e-12


def test_record_subset_and_solver_reuse(run16, monkeypatch):
    q, its = run16
    solves, analyses = [], []
    # (the analysis is the ReducedSystem's, the solver's and the star-mesh inner's alike)
    real, real_analyse = laplacian.LaplacianSolver.__init__, ReducedSystem._analyse

    def counting(self, *a, **k):
        solves.append(k.get("eliminate", "none"))
        real(self, *a, **k)

    def analyse(self):
        analyses.append(self.n_free)
        real_analyse(self)

    monkeypatch.setattr(laplacian.LaplacianSolver, "__init__", counting)
    monkeypatch.setattr(ReducedSystem, "_analyse", analyse)
    sub = list(crossover.iterate(16, 60, n_iter=40, q=q, record=[3, 0, 20]))
    # one solver for all networks, and one symbolic analysis: its eliminated system's
    assert solves == [lattice.eliminate_for("auto", 16 * 60, reused=True)] == ["independent"]
    assert analyses == [16 * 29]  # the even rows 2..58, 16 free nodes each
    assert [it.n for it in sub] == [0, 3, 20]
    for it in sub:
        np.testing.assert_array_equal(it.net.force, its[it.n].net.force)
        assert it.df_max == its[it.n].df_max


def test_elastic_n_one_relabels_the_same_networks(run16):
    q, its = run16
    alt = list(crossover.iterate(16, 60, n_iter=10, q=q, elastic_n=1))
    assert [it.n for it in alt] == list(range(1, 11))
    np.testing.assert_array_equal(alt[-1].net.force, its[9].net.force)


def test_top_unit_keeps_the_top_springs():
    q = qmodel.draw_q(8, 20, seed=4)
    its = list(crossover.iterate(8, 20, n_iter=5, q=q, top="unit"))
    for it in its:
        kl, kr = lattice.springs(it.net)
        np.testing.assert_allclose(kl[0], q[0], rtol=1e-14)
        np.testing.assert_allclose(kr[0], 1 - q[0], rtol=1e-14)
    sent = list(crossover.iterate(8, 20, n_iter=5, q=q))
    assert not np.allclose(lattice.springs(sent[-1].net)[0][0], q[0])
    assert its[-1].dS_N < its[0].dS_N / 5


def test_seed_draws_the_documented_q():
    a = next(crossover.iterate(8, 10, n_iter=0, seed=9))
    b = next(crossover.iterate(8, 10, n_iter=0, q=qmodel.draw_q(8, 10, "uniform", seed=9)))
    np.testing.assert_array_equal(a.net.force, b.net.force)


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"n_iter": -1}, "n_iter: expected an integer >= 0"),
    ({"n_iter": 0, "elastic_n": 1}, "n_iter: expected an integer >= 1"),
    ({"n_iter": 2.5}, "n_iter: expected an integer"),
    ({"elastic_n": 2}, "elastic_n: the elastic network's label must be 0 or 1"),
    ({"top": "fixed"}, "top: unknown reading 'fixed'"),
    ({"record": [0, 11]}, r"record: label\(s\) \[11\] outside the iterations 0..10"),
    ({"record": 5}, "record: expected an iterable"),
    ({"q": np.zeros((4, 5))}, r"q: 20 value\(s\) outside the open interval \(0, 1\)"),
    ({"q": np.full((3, 5), 0.5)}, r"q: expected shape \(4, 5\)"),
    ({"method": "lu"}, "method: unknown solver 'lu'"),
])
def test_bad_input(kwargs, match):
    kwargs.setdefault("n_iter", 10)
    with pytest.raises(ValueError, match=match):
        list(crossover.iterate(5, 5, **kwargs))


def test_tensile_nodes_are_floored_or_reported():
    # realization 49 of seed 0 (16 x 500, the paper's size) has one elastic node with
    # F = -0.0027 (row 190): the only one in 50 realizations
    q = qmodel.draw_q(16, 500, seed=np.random.SeedSequence(0).spawn(50)[49])
    its = list(crossover.iterate(16, 500, n_iter=2, q=q))
    assert its[1].clipped == 1 and its[0].clipped == 0
    assert its[2].clipped == 0 and its[2].dS_N < its[0].dS_N
    with pytest.raises(ValueError,
                       match=r"iteration 0: node \(row 190, column 10\) carries a net tensile"):
        list(crossover.iterate(16, 500, n_iter=2, q=q, tensile="raise"))


@pytest.mark.parametrize("module", [crossover, qmodel])
def test_docstring_examples(module):
    import doctest

    assert doctest.testmod(module, optionflags=doctest.ELLIPSIS).failed == 0


def test_fit_ranges_too_short_give_a_failed_row():
    rs = [crossover.realization(s, i, lx=6, ly=12, n_iter=4, hist_n=(0, 4))
          for i, s in enumerate(np.random.SeedSequence(3).spawn(2))]
    t = crossover.ensemble_tables(rs)  # default ranges 1..4 and 10..4
    fits = t["fits"]
    bad = fits[fits.n_min == 10]
    assert list(bad.parameter) == ["failed"] and "need 3" in bad.method.iloc[0]
    good = fits[(fits.n_min == 1) & (fits.parameter == "b")]
    assert len(good) == 3 and np.all(good.value < 0)
    assert list(t["crossover"].n) == [0, 1, 2, 3, 4]
    assert set(t["histogram_F"].n) == {0, 4}
    with pytest.raises(ValueError, match="results: no realization"):
        crossover.ensemble_tables([])


def test_correlation_values_are_tidy_and_match_an_independent_computation():
    from gnet.analysis.correlations import correlation, fluctuations

    rs = [crossover.realization(s, i, lx=8, ly=24, n_iter=3, hist_n=(0, 3))
          for i, s in enumerate(np.random.SeedSequence(4).spawn(3))]
    t = crossover.ensemble_tables(rs)
    v = t["correlation_values"]
    assert list(v.columns) == ["n", "quantity", "group", "k", "j", "C", "C_err"]
    assert not v.duplicated(["n", "quantity", "group", "k", "j"]).any()
    assert set(v.group) == {"all", "top", "bulk", "bottom"} and set(v.n) == {0, 1, 2, 3}
    assert set(zip(v.k, v.j)) == {(k, j) for _, k, j in crossover.CORRELATION_VALUES}
    assert "C0_1" not in t["crossover"].columns and "group" not in t["crossover"].columns
    # C_0(1) and C_2(0) of F over all rows at n = 3, from the kept fields, one realization
    # at a time, then the mean and standard error over the three
    for k, j in ((0, 1), (2, 0)):
        per = [correlation(fluctuations(r["fields"][3]["F"][None]), k).set_index(["k", "j"])
               .loc[(k, j), "C"] for r in rs]
        row = v[(v.n == 3) & (v.quantity == "F") & (v.group == "all") & (v.k == k)
                & (v.j == j)].iloc[0]
        assert row.C == pytest.approx(np.mean(per), rel=1e-12)
        assert row.C_err == pytest.approx(np.std(per, ddof=1) / np.sqrt(3), rel=1e-9)


def _dense_iteration(q, n_iter, top):
    """An independent dense re-implementation of the iteration (own neighbour table,
    own Laplacian, numpy.linalg.solve)."""
    ly1, lx = q.shape
    ly = ly1 + 1
    idx = lambda i, j: i * lx + (j % lx)  # noqa: E731
    F = np.ones((ly, lx))
    out = []
    for _ in range(n_iter + 1):
        L = np.zeros((lx * ly, lx * ly))
        links = []
        for i in range(ly1):
            for j in range(lx):
                down_left = idx(i + 1, j - 1) if i % 2 == 0 else idx(i + 1, j)
                down_right = idx(i + 1, j) if i % 2 == 0 else idx(i + 1, j + 1)
                for b, k in ((down_left, q[i, j] * F[i, j]), (down_right, (1 - q[i, j]) * F[i, j])):
                    a = idx(i, j)
                    L[a, a] += k
                    L[b, b] += k
                    L[a, b] -= k
                    L[b, a] -= k
                    links.append((a, b, k))
        y = np.zeros(lx * ly)
        y[:lx] = ly - 1.0
        free = np.arange(lx, lx * (ly - 1))
        fixed = np.r_[np.arange(lx), np.arange(lx * (ly - 1), lx * ly)]
        y[free] = np.linalg.solve(L[np.ix_(free, free)], -L[np.ix_(free, fixed)] @ y[fixed])
        f = np.array([k * (y[a] - y[b]) for a, b, k in links])
        f *= lx / f[: 2 * lx].sum()
        Fn = np.zeros(lx * ly)
        for (_, b, _), fe in zip(links, f):
            Fn[b] += fe
        Fn[:lx] = f[: 2 * lx].reshape(lx, 2).sum(axis=1)
        F = Fn.reshape(ly, lx)
        out.append(f)
        if top == "unit":
            F = F.copy()
            F[0] = 1.0
    return out


@pytest.mark.parametrize("top", ["sent", "unit"])
def test_iteration_matches_an_independent_dense_implementation(top):
    q = qmodel.draw_q(5, 7, seed=8)
    ref = _dense_iteration(q, 4, top)
    its = list(crossover.iterate(5, 7, n_iter=4, q=q, top=top))
    for it, f in zip(its, ref):
        np.testing.assert_allclose(it.net.force, f, rtol=1e-9, atol=1e-12)


def test_cache_key_records_the_backend_auto_resolves_to():
    """Realizations solved by different backends differ at round-off: the key of saved
    realizations names the backend the solver really uses, never "auto"."""
    settings = dict(top="sent", elastic_n=0, tensile="floor", hist_n=[0])
    key = crossover.cache_key(16, 30, 5, method="auto", **settings)
    net = lattice.geometry(16, 30)
    solver = laplacian.LaplacianSolver(net.n_nodes, net.i, net.j, lattice.fixed_nodes(16, 30))
    assert key["method"] == solver.method != "auto"
    assert crossover.cache_key(16, 30, 5, method="splu", **settings)["method"] == "splu"


def test_cache_key_follows_what_auto_resolves_to_for_the_size(monkeypatch):
    """With AMG's threshold lowered between the two sizes, "auto" is AMG for the larger
    lattice and CHOLMOD for the smaller: each key names the backend that the iteration's
    own solver used (the network's meta), not one fixed name."""
    pytest.importorskip("pyamg")
    if not laplacian.HAVE_CHOLMOD:
        pytest.skip("needs cvxopt")
    monkeypatch.setattr("gnet.laplacian.backends.AMG_MIN_NODES", 8 * 10)  # 8 x 12: 80 free
    settings = dict(top="sent", elastic_n=0, tensile="floor", hist_n=[0])
    for ly, backend in ((12, "amg"), (11, "cholmod")):
        key = crossover.cache_key(8, ly, 1, method="auto", **settings)
        used = next(crossover.iterate(8, ly, n_iter=1, seed=0)).net.meta["solver"]
        assert key["method"] == used == backend

"""The q-model: conservation, exact cases, kernel vs reference, spring-network equivalence,
the paper's P(F) = 4F e^{-2F} and C_0(j≠0) = −1/(Lx−1), bad input."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import stats

import gnet
from gnet import lattice, qmodel
from gnet.analysis import strain_deviation


def test_rows_carry_the_same_total_to_round_off():
    net = qmodel.propagate(16, 200, seed=3)
    F = gnet.node_forces(net).F.to_numpy().reshape(200, 16)
    np.testing.assert_allclose(F.sum(axis=1), 16.0, rtol=0, atol=1e-12)
    assert F.mean() == pytest.approx(1.0, abs=1e-14)
    # node balance: what a node receives is what it sends down
    fl, fr = lattice.spring_forces(net)
    np.testing.assert_allclose(fl + fr, F[:-1], rtol=0, atol=1e-14)


def test_uniform_half_gives_unit_forces():
    net = qmodel.propagate(7, 30, q=np.full((29, 7), 0.5))
    F, q, _ = gnet.analysis.node_F_q(net)
    np.testing.assert_array_equal(F, 1.0)
    np.testing.assert_array_equal(net.force, 0.5)


def test_node_forces_recover_q_and_top_is_normalized():
    q = qmodel.draw_q(8, 12, seed=5)
    top = np.arange(1.0, 9.0)
    net = qmodel.propagate(8, 12, q=q, top=top)
    df = gnet.node_forces(net)
    np.testing.assert_allclose(df.q.to_numpy().reshape(12, 8)[:-1], q, atol=1e-14)
    np.testing.assert_allclose(df.F.to_numpy()[:8], top / top.mean(), atol=1e-14)
    assert net.meta["top_mean"] == 4.5


def test_hand_propagated_small_lattice():
    # 2 columns: even row 0 node 0 sends left to column 1 (periodic), right to column 0
    q = np.array([[0.25, 0.5], [0.1, 0.3]])
    F = qmodel.propagate_forces(q, np.array([1.0, 1.0]))
    row1 = [0.75 + 0.5, 0.25 + 0.5]  # col 0: right of node 0, left of node 1
    # odd row 1: node j sends left to j, right to j+1
    row2 = [0.1 * row1[0] + 0.7 * row1[1], 0.9 * row1[0] + 0.3 * row1[1]]
    np.testing.assert_allclose(F, [[1, 1], row1, row2], atol=1e-15)


@settings(max_examples=40, deadline=None)
@given(lx=st.integers(2, 9), ly=st.integers(2, 12), seed=st.integers(0, 2**32 - 1))
def test_numba_kernel_equals_numpy_reference(lx, ly, seed):
    rng = np.random.default_rng(seed)
    q = rng.random((ly - 1, lx))
    q[rng.random(q.shape) < 0.1] = 0.0  # closed interval allowed
    top = rng.random(lx) * 3
    np.testing.assert_allclose(qmodel.propagate_forces(q, top),
                               qmodel.propagate_forces_reference(q, top), rtol=1e-13, atol=1e-15)


def test_same_numbering_as_the_lattice():
    net = qmodel.propagate(6, 5, seed=0)
    geo = lattice.geometry(6, 5)
    np.testing.assert_array_equal(net.i, geo.i)
    np.testing.assert_array_equal(net.j, geo.j)
    np.testing.assert_array_equal(net.pos, geo.pos)


def test_spring_network_reproduces_the_qmodel():
    q = qmodel.draw_q(16, 40, seed=11)
    net = qmodel.propagate(16, 40, q=q)
    F = gnet.node_forces(net).F.to_numpy().reshape(40, 16)
    kl, kr = qmodel.spring_constants(q, F, dY=0.37)
    solved = lattice.elastic(16, 40, k_left=kl, k_right=kr)
    np.testing.assert_allclose(solved.force, net.force, rtol=0, atol=1e-12)
    assert strain_deviation(solved) < 1e-24
    assert solved.meta["dY"] == pytest.approx(0.37, rel=1e-12)
    # the q-model network itself: its stiffness is the equivalent spring network
    assert strain_deviation(net) == 0.0
    np.testing.assert_allclose(gnet.laplacian.kvl_residual(net), 0.0, atol=1e-14)
    assert np.abs(gnet.laplacian.kcl_residual(net, lattice.fixed_nodes(16, 40))).max() < 1e-13


def test_zero_force_links_get_tiny_stiffness():
    q = np.full((3, 4), 0.5)
    q[1, 2] = 1.0
    net = qmodel.propagate(4, 4, q=q)
    assert net.meta["zero_links"] == 1
    assert net.stiffness.min() == np.finfo(float).tiny


def test_gaussian_q_is_truncated_inside_the_unit_interval():
    q = qmodel.draw_q(200, 101, "gaussian", q_width=0.4, seed=2)
    assert q.min() > 0 and q.max() < 1
    assert abs(q.mean() - 0.5) < 0.01
    # truncated normal on (0, 1): sd known in closed form
    expected = stats.truncnorm(-0.5 / 0.4, 0.5 / 0.4, loc=0.5, scale=0.4).std()
    assert q.std() == pytest.approx(expected, rel=0.02)


@pytest.mark.parametrize("q_width", [0.1, 0.25, 0.5, 3.0, 1e6])
def test_gaussian_q_follows_the_truncated_normal(q_width):
    # both proposals of the sampler (normal below 1/sqrt(2 pi), uniform above) against
    # the exact CDF of the truncated normal
    q = qmodel.draw_q(50, 201, "gaussian", q_width=q_width, seed=5)
    exact = stats.truncnorm(-0.5 / q_width, 0.5 / q_width, loc=0.5, scale=q_width)
    assert stats.kstest(q.ravel(), exact.cdf).pvalue > 1e-3


@pytest.mark.parametrize("q_width", [1e6, 1e300])
def test_huge_gaussian_width_finishes_and_tends_to_uniform(q_width):
    # a normal proposal would accept ~4e-7 of its draws at 1e6: the uniform one must serve
    q = qmodel.draw_q(100, 501, "gaussian", q_width=q_width, seed=1)
    assert q.min() > 0 and q.max() < 1
    assert q.std() == pytest.approx(np.sqrt(1 / 12), rel=0.01)
    assert stats.kstest(q.ravel(), "uniform").pvalue > 1e-3


def test_gaussian_q_at_the_paper_width_is_unchanged():
    # q_width = 0.25 keeps the normal proposal: the numbers of a seed are those of the
    # plain redraw-outside sampler
    rng = np.random.default_rng(4)
    ref = rng.normal(0.5, 0.25, (9, 6))
    bad = (ref <= 0) | (ref >= 1)
    while bad.any():
        ref[bad] = rng.normal(0.5, 0.25, int(bad.sum()))
        bad = (ref <= 0) | (ref >= 1)
    np.testing.assert_array_equal(qmodel.draw_q(6, 10, "gaussian", q_width=0.25, seed=4), ref)


def test_deep_force_distribution_is_4F_exp_minus_2F():
    # One deep row of several independent wide lattices: within a row the forces are
    # uncorrelated up to O(1/lx), so the pooled sample is (nearly) independent draws and
    # the chi-square statistic against 4F e^{-2F} (= gamma(2, scale ½)) has its
    # textbook distribution: the tolerance is the 1e-4 quantile, set by the sample size.
    # (The approach in depth is slow: Var F is 0.46 at depth 100, 0.48 at 300, 0.495 at 1000.)
    lx, ly, reps = 4096, 1200, 6
    seeds = np.random.SeedSequence(42).spawn(reps)
    sample = np.concatenate([
        qmodel.propagate_forces(qmodel.draw_q(lx, ly, seed=s), np.ones(lx))[-1] for s in seeds])
    dist = stats.gamma(2, scale=0.5)
    edges = dist.ppf(np.linspace(0, 1, 41))  # 40 equiprobable bins
    counts = np.histogram(sample, edges)[0]
    expected = sample.size / 40
    chi2 = ((counts - expected) ** 2 / expected).sum()
    assert stats.chi2(39).sf(chi2) > 1e-4, chi2
    # variance 1/2 with its sampling error sqrt((mu4 - sigma^4)/N), mu4 = 3/2
    se = np.sqrt((1.5 - 0.25) / sample.size)
    assert abs(sample.var() - 0.5) < 4 * se


def _c0(F):
    dF = F - F.mean()
    lx = F.shape[1]
    num = np.array([(dF * np.roll(dF, -j, axis=1)).sum(axis=1) for j in range(lx)]).T
    return (num / (dF**2).sum(axis=1, keepdims=True)).mean(axis=0)


def test_inplane_sum_rule_and_finite_size_correlation():
    # Sum rule: each row's total is fixed, so Σ_j C_0(j) = 0 exactly, row by row.
    lx, ly, reps = 16, 2000, 8
    c = np.array([_c0(gnet.node_forces(qmodel.propagate(lx, ly, seed=s)).F.to_numpy()
                      .reshape(ly, lx)[1:]) for s in range(reps)])
    np.testing.assert_allclose(c.sum(axis=1), 0.0, atol=1e-12)
    np.testing.assert_allclose(c[:, 0], 1.0)
    # Appendix: C_0(j != 0) = -1/(lx-1), within the scatter over realizations
    off = c[:, 1:].mean(axis=1)  # the sum rule makes the mean exactly -1/(lx-1) ...
    np.testing.assert_allclose(off, -1 / (lx - 1), atol=1e-12)
    # ... so the statement to test is that it is flat in j: each lag agrees with it
    mean, err = c[:, 1:].mean(axis=0), c[:, 1:].std(axis=0, ddof=1) / np.sqrt(reps)
    assert np.all(np.abs(mean + 1 / (lx - 1)) < 5 * err + 1e-3)


def _q_with(value, at=(0, 0), shape=(4, 3)):
    q = np.full(shape, 0.5)
    q[at] = value
    return q


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"q": _q_with(1.5)}, r"q: 1 value\(s\) outside \[0, 1\] \(first 1.5 at row 0, column 0\)"),
    ({"q": _q_with(-0.1, (2, 1))}, r"outside \[0, 1\] \(first -0.1 at row 2, column 1\)"),
    ({"q": _q_with(0.5, shape=(5, 3))}, r"q: expected shape \(4, 3\)"),
    ({"q": _q_with(np.nan)}, "q: 1 NaN"),
    ({"top": np.ones(4)}, r"top: expected shape \(3,\)"),
    ({"top": -np.ones(3)}, "top: 3 negative"),
    ({"top": np.zeros(3)}, "all top-row forces are 0"),
    ({"dist": "beta"}, "dist: unknown distribution 'beta'"),
    ({"dist": "gaussian", "q_width": 0}, "q_width: expected a finite number > 0"),
    ({"dist": "gaussian", "q_width": np.inf}, "q_width: expected a finite number > 0"),
    ({"dist": "gaussian", "q_width": np.nan}, "q_width: expected a finite number > 0"),
    ({"seed": -1}, "seed: expected None"),
])
def test_bad_input(kwargs, match):
    with pytest.raises(ValueError, match=match):
        qmodel.propagate(3, 5, **kwargs)


def test_bad_sizes_and_springs():
    with pytest.raises(ValueError, match="lx: expected an integer >= 2"):
        qmodel.propagate(1, 5)
    with pytest.raises(ValueError, match=r"open interval \(0, 1\)"):
        qmodel.spring_constants(np.array([[0.0, 0.5]]), np.ones((2, 2)))
    with pytest.raises(ValueError, match="F: 1 value"):
        qmodel.spring_constants(np.array([[0.2, 0.5]]), np.array([[1.0, 0.0], [1, 1]]))
    with pytest.raises(ValueError, match="do not fit"):
        qmodel.spring_constants(np.full((2, 3), 0.5), np.ones((5, 3)))


def test_compare_density_uses_the_exact_bin_average():
    import pandas as pd

    edges = np.linspace(0, 6, 61)
    cdf = stats.gamma(2, scale=0.5).cdf
    P = np.diff(cdf(edges)) / np.diff(edges)
    h = pd.DataFrame({"group": "all", "bin_left": edges[:-1], "bin_right": edges[1:],
                      "P": P, "P_err": 0.01})
    out = qmodel.compare_density(h)
    np.testing.assert_allclose(out.P_qmodel, P, rtol=1e-12, atol=1e-15)
    assert out.attrs["chi2"]["all"]["chi2"] < 1e-18
    np.testing.assert_allclose(qmodel.density([0.5, -1.0]), [2 * np.exp(-1), 0.0])
    with pytest.raises(ValueError, match="hist_F: expected a histogram DataFrame"):
        qmodel.compare_density(h.drop(columns="P_err"))


# ---------------------------------------------------------------------- exact finite-Lx law
def _stationary_sample(lx, rows=300_001, spacing=100, dist="uniform", seed=7):
    """One node (column 0) of every ``spacing``-th row of one long lattice, after a burn-in
    of 1000 rows: rows that far apart are independent (the row state decorrelates over
    ~lx² rows), so the sample is i.i.d. draws of the stationary one-node law."""
    q = qmodel.draw_q(lx, rows, dist, seed=seed)
    F = qmodel.propagate_forces(q, np.ones(lx))
    return F[1000::spacing]


@pytest.mark.parametrize("lx", [4, 8])
def test_stationary_force_is_beta_2_2lx_minus_2(lx):
    """F/Lx ~ Beta(2, 2Lx-2) exactly (KS test); at Lx = 4 the same 3000 draws reject the
    Lx -> inf law 4F e^{-2F} (the test has the power to tell them apart)."""
    F = _stationary_sample(lx)[:, 0]
    assert stats.kstest(F, lambda x: qmodel.finite_cdf(x, lx)).pvalue > 1e-3
    if lx == 4:
        assert stats.kstest(F, stats.gamma(2, scale=0.5).cdf).pvalue < 1e-6


@pytest.mark.parametrize("lx", [4, 8])
def test_stationary_variance_is_exact(lx):
    F = _stationary_sample(lx)[:, 0]
    exact = qmodel.finite_variance(lx)
    assert exact == pytest.approx((lx - 1) / (2 * lx + 1))
    b = stats.beta(2, 2 * lx - 2, scale=lx)
    mu4 = b.moment(4) - 4 * b.moment(3) + 6 * b.moment(2) - 3  # central, mean 1
    se = np.sqrt((mu4 - exact**2) / F.size)
    assert abs(F.var() - exact) < 3 * se
    assert abs(F.var() - 0.5) > 4 * se  # not the Lx -> inf variance


@pytest.mark.parametrize("dist", ["uniform", "gaussian"])
def test_finite_size_correlation_for_any_q(dist):
    """C_0(j≠0) = −1/(Lx−1) at every lag, for uniform and for truncated-gaussian q."""
    lx = 8
    F = _stationary_sample(lx, dist=dist, seed=3)
    dF = F - 1.0
    c = np.array([(dF * np.roll(dF, -j, axis=1)).mean() for j in range(lx)]) / (dF**2).mean()
    per = np.array([(dF * np.roll(dF, -j, axis=1)).mean(axis=1) for j in range(lx)])
    err = per.std(axis=1, ddof=1) / np.sqrt(F.shape[0]) / (dF**2).mean()
    np.testing.assert_allclose(c[1:], qmodel.finite_correlation(lx), atol=4 * err[1:].max())


# ---------------------------------------------------------------------- names
def test_gaussian_q_width_gives_the_papers_realized_sd():
    q = qmodel.draw_q(64, 400, "gaussian", q_width=qmodel.GAUSSIAN_Q_WIDTH, seed=0)
    assert q.std() == pytest.approx(0.25, abs=0.002)


def test_q_dist_is_a_deprecated_name_of_dist():
    new = qmodel.propagate(6, 8, dist="gaussian", q_width=0.3, seed=1)
    with pytest.warns(DeprecationWarning, match="q_dist= is deprecated; use dist="):
        old = qmodel.propagate(6, 8, q_dist="gaussian", q_width=0.3, seed=1)
    np.testing.assert_array_equal(old.force, new.force)
    with pytest.warns(DeprecationWarning, match="use dist="):
        q = qmodel.draw_q(6, 8, q_dist="gaussian", seed=2)
    np.testing.assert_array_equal(q, qmodel.draw_q(6, 8, "gaussian", seed=2))
    with pytest.raises(TypeError, match=r"give dist= only"):
        qmodel.propagate(6, 8, dist="uniform", q_dist="uniform")


def test_limit_law_is_the_integral_of_the_density():
    F = np.linspace(0.0, 12.0, 120_001)
    mid = 0.5 * (F[1:] + F[:-1])
    np.testing.assert_allclose(np.cumsum(qmodel.density(mid) * np.diff(F)),
                               qmodel.cdf(F[1:]), atol=1e-8)
    assert qmodel.cdf(-1.0) == 0.0 and qmodel.density(-1.0) == 0.0

"""C_k(j) by FFT: against the direct double sum of the paper's equation, C_0(0) = 1, the sum
rule from each row's fixed total, symmetry, the q-model's -1/(Lx-1), bad input."""

import numpy as np
import pytest

import gnet
from gnet.analysis import correlation, lattice_correlation
from gnet.analysis.histograms import lattice_field


def direct_correlation(delta, k_max):
    """Plain double sum of the paper's Eq. "correlation", one realization (rows, lx)."""
    rows, lx = delta.shape
    C = np.zeros((k_max + 1, lx))
    for k in range(k_max + 1):
        for j in range(lx):
            total = 0.0
            for l in range(rows - k):
                num = sum(delta[l, m] * delta[l + k, (m + j) % lx] for m in range(lx))
                total += num / sum(delta[l, m] ** 2 for m in range(lx))
            C[k, j] = total / (rows - k)
    return C


def test_fft_matches_the_direct_double_sum():
    rng = np.random.default_rng(1)
    delta = rng.normal(size=(2, 9, 7))
    df = correlation(delta, 4)
    got = df.pivot(index="k", columns="j", values="C").to_numpy()
    ref = np.mean([direct_correlation(d, 4) for d in delta], axis=0)
    np.testing.assert_allclose(got, ref, rtol=1e-12, atol=1e-14)
    assert (df.pairs.to_numpy() == np.repeat(2 * (9 - np.arange(5)), 7)).all()


def test_lattice_correlation_matches_direct_sum_on_an_elastic_network():
    net = gnet.lattice.elastic(8, 30, dist="uniform-kinv", seed=4)
    df = lattice_correlation([net], "F", k_max=3, groups={"bulk": (10, 20)})
    F = lattice_field(net, "F")
    ref = direct_correlation(F[10:20] - F.mean(), 3)
    np.testing.assert_allclose(df.pivot(index="k", columns="j", values="C").to_numpy(), ref,
                               atol=1e-12)
    assert df.attrs["C_err_method"].startswith("none")


def test_normalization_and_sum_rule_on_elastic_lattices():
    nets = [gnet.lattice.elastic(16, 60, dist=d, seed=s)
            for s, d in enumerate(gnet.lattice.DISTRIBUTIONS)]
    df = lattice_correlation(nets, "F", k_max=5)
    c00 = df[(df.k == 0) & (df.j == 0)]
    np.testing.assert_allclose(c00.C, 1.0, atol=1e-13)
    np.testing.assert_allclose(c00.C_err, 0.0, atol=1e-13)
    # every row carries the same total, so sum_j delta F = 0 on each row: sum_j C_k(j) = 0
    sums = df.groupby(["group", "k"]).C.sum()
    np.testing.assert_allclose(sums, 0.0, atol=1e-12)
    # mirror symmetry of the in-row correlation: C_0(j) = C_0(Lx - j)
    c0 = df[(df.k == 0) & (df.group == "bulk")].C.to_numpy()
    np.testing.assert_allclose(c0[1:], c0[1:][::-1], atol=1e-12)
    # the paper's robust nearest-neighbour anti-correlation
    assert c0[1] < -0.15


def test_qmodel_like_fields_give_the_finite_size_anticorrelation():
    """Independent exchangeable values constrained to a fixed row total: C_0(j != 0) =
    -1/(Lx - 1) exactly, for any such row (the paper's Appendix)."""
    rng = np.random.default_rng(2)
    lx = 8
    x = rng.exponential(size=(1, 4000, lx))
    x = x / x.mean(axis=2, keepdims=True)
    df = correlation(x - 1.0, 0)
    np.testing.assert_allclose(df.C.to_numpy()[1:], -1 / (lx - 1), atol=0.01)


def test_nan_and_constant_rows_are_skipped():
    rng = np.random.default_rng(3)
    d = rng.normal(size=(1, 6, 5))
    d[0, 2] = np.nan
    d[0, 4] = 0.0
    df = correlation(d, 1)
    keep = d[0][[0, 1, 3, 5]]
    ref0 = np.mean([np.array([np.dot(r, np.roll(r, -j)) for j in range(5)]) / np.dot(r, r)
                    for r in keep], axis=0)
    np.testing.assert_allclose(df[df.k == 0].C, ref0, atol=1e-12)
    assert df[df.k == 0].pairs.iloc[0] == 4
    assert df[df.k == 1].pairs.iloc[0] == 1  # only the pair (0, 1) survives
    assert df.attrs["skipped_pairs"] == 2 + 4


def test_q_correlation_is_normalized_and_bottom_row_excluded():
    nets = [gnet.lattice.elastic(8, 50, dist="gaussian-k", seed=s) for s in range(2)]
    df = lattice_correlation(nets, "q", k_max=2)
    np.testing.assert_allclose(df[(df.k == 0) & (df.j == 0)].C, 1.0)
    assert df.attrs["skipped_pairs"]["bottom"] > 0
    assert df.attrs["skipped_pairs"]["bulk"] == 0


def test_bad_input():
    with pytest.raises(ValueError, match="k_max: 5 needs at least 6 rows"):
        correlation(np.ones((1, 5, 4)), 5)
    with pytest.raises(ValueError, match="expected shape"):
        correlation(np.ones((5, 4)), 1)
    with pytest.raises(ValueError, match="infinite"):
        correlation(np.full((1, 3, 3), np.inf), 1)
    with pytest.raises(ValueError, match="no row pair"):
        correlation(np.zeros((1, 3, 3)), 1)
    with pytest.raises(ValueError, match="k_max: expected an integer >= 0"):
        correlation(np.ones((1, 5, 4)), -1)


def test_qmodel_top_row_at_round_off_is_left_out_and_the_sum_rule_holds():
    # a uniformly loaded q-model top row has F = 1 exactly, δ = ±1e-16 after the mean
    nets = [gnet.qmodel.propagate(16, 60, seed=s) for s in range(4)]
    C = lattice_correlation(nets, "F", k_max=2)
    top = C[(C.group == "top") & (C.k == 0)]
    assert top.C.sum() == pytest.approx(0.0, abs=1e-10)
    assert top[top.j == 0].C.iloc[0] == pytest.approx(1.0)
    assert C.attrs["skipped_pairs"]["top"] >= 4  # the top row of every realization

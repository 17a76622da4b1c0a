"""gnet.analysis.compare: histogram distances, the n <-> Pi matching and its fits (the modules
of the package through its public names; private helpers through gnet.analysis.compare.matching)."""

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import stats

from gnet.analysis import compare
from gnet.analysis.compare import matching
from gnet.analysis.histograms import histogram


def hist(P, P_err=None, edges=None):
    P = np.asarray(P, float)
    edges = np.arange(P.size + 1, dtype=float) if edges is None else np.asarray(edges, float)
    return pd.DataFrame({"group": "all", "bin_left": edges[:-1], "bin_right": edges[1:],
                         "P": P, "P_err": np.zeros_like(P) if P_err is None else P_err})


def dist(h1, h2, metric):
    d = compare.histogram_distance(h1, h2).set_index("metric")
    return d.loc[metric, "distance"], d.loc[metric, "error"]


# --- distance ---------------------------------------------------------------------------

def test_distance_of_identical_histograms_is_zero_with_propagated_error():
    h = hist([0.2, 0.5, 0.3], [0.01, 0.02, 0.03])
    for metric in compare.METRICS:
        d, e = dist(h, h, metric)
        assert d == 0
    assert dist(h, h, "L1")[1] == pytest.approx(np.sqrt(2 * (0.01**2 + 0.02**2 + 0.03**2)))


def test_distance_hand_made_pair_unequal_widths():
    # bins [0, .5) and [.5, 2): P1 = (1, 1/3), P2 = (.4, 8/15); both normalized
    edges = [0.0, 0.5, 2.0]
    h1 = hist([1.0, 1 / 3], [0.2, 0.1], edges)
    h2 = hist([0.4, 8 / 15], [0.4, 0.0], edges)
    d, e = dist(h1, h2, "L1")
    assert d == pytest.approx(0.6 * 0.5 + 0.2 * 1.5)
    assert e == pytest.approx(np.sqrt(0.25 * (0.04 + 0.16) + 2.25 * 0.01))
    d, e = dist(h1, h2, "KS")   # CDFs (0.5, 1) and (0.2, 1): max at the first bin
    assert d == pytest.approx(0.3)
    assert e == pytest.approx(np.sqrt(0.25 * (0.04 + 0.16)))


def test_ks_equals_scipy_two_sample_statistic_on_integer_samples():
    rng = np.random.default_rng(3)
    a, b = rng.poisson(4.0, 700), rng.poisson(4.6, 500)
    edges = np.arange(-0.5, max(a.max(), b.max()) + 1.0)
    d, _ = dist(histogram([a], edges), histogram([b], edges), "KS")
    assert d == pytest.approx(stats.ks_2samp(a, b).statistic, abs=1e-12)


def test_l1_error_matches_monte_carlo_spread():
    rng = np.random.default_rng(4)
    h1 = hist([0.1, 0.4, 0.3, 0.2], [0.01, 0.02, 0.015, 0.01])
    h2 = hist([0.3, 0.2, 0.1, 0.4], [0.02, 0.01, 0.01, 0.02])
    _, e = dist(h1, h2, "L1")
    p1 = h1["P"].to_numpy() + h1["P_err"].to_numpy() * rng.standard_normal((4000, 4))
    p2 = h2["P"].to_numpy() + h2["P_err"].to_numpy() * rng.standard_normal((4000, 4))
    draws = np.abs(p1 - p2).sum(axis=1)
    assert np.std(draws) == pytest.approx(e, rel=0.06)


@settings(max_examples=40, deadline=None)
@given(st.lists(st.lists(st.floats(0.01, 10.0), min_size=5, max_size=5), min_size=3,
                max_size=3))
def test_distances_are_symmetric_and_obey_the_triangle_inequality(raw):
    h = [hist(np.array(r) / np.sum(r), np.full(5, 0.01)) for r in raw]
    for metric in compare.METRICS:
        ab, ba = dist(h[0], h[1], metric)[0], dist(h[1], h[0], metric)[0]
        assert ab == pytest.approx(ba)
        assert dist(h[0], h[2], metric)[0] <= ab + dist(h[1], h[2], metric)[0] + 1e-12
        assert 0 <= ab <= (2 if metric == "L1" else 1) + 1e-12


def test_distance_bad_input():
    h = hist([0.5, 0.5])
    with pytest.raises(ValueError, match="bins differ: hist1 has 2 bins, hist2 has 4"):
        compare.histogram_distance(h, hist([0.25] * 4))
    with pytest.raises(ValueError, match=r"bins differ: bin 0 is \[0, 1\)"):
        compare.histogram_distance(h, hist([1.0, 0.5], edges=[0.5, 1.0, 2.0]))
    with pytest.raises(ValueError, match=r"hist2: missing column\(s\) \['P_err'\]"):
        compare.histogram_distance(h, h.drop(columns="P_err"))
    with pytest.raises(ValueError, match="hist1\\['P'\\]: 1 NaN"):
        compare.histogram_distance(h.assign(P=[0.5, np.nan]), h)
    with pytest.raises(ValueError, match="not normalized"):
        compare.histogram_distance(h.assign(P=[1.0, 1.0]), h)
    with pytest.raises(ValueError, match="negative"):
        compare.histogram_distance(h.assign(P_err=[-1.0, 0.0]), h)
    with pytest.raises(ValueError, match="several groups"):
        compare.histogram_distance(pd.concat([h, h.assign(group="top")]), h)
    with pytest.raises(ValueError, match="expected a DataFrame"):
        compare.histogram_distance([0.5, 0.5], h)


# --- matching ---------------------------------------------------------------------------

N_GRID = [0, 1, 2, 3, 5, 7, 10, 15, 20, 30, 50, 70, 100]
BINS = np.arange(0.0, 4.0001, 0.1)
ELASTIC_SHAPE = 60.0


def shape(Pi):
    """Gamma shape parameter of P(F) at (equivalent) pressure Pi: 2 (q-model) at Pi -> 0,
    narrower (elastic) as Pi grows."""
    return 2.0 + np.sqrt(Pi)


def gamma_hist(a, rng, R=8, m=8000):
    return histogram([rng.gamma(a, 1 / a, m) for _ in range(R)], BINS)


def synthetic(c, Pis, seed=0):
    """Networks with shape(c/n) (n = 0: ELASTIC_SHAPE) and MD with shape(Pi)."""
    rng = np.random.default_rng(seed)
    nets = pd.concat([gamma_hist(shape(c / n) if n else ELASTIC_SHAPE, rng).assign(n=n)
                      for n in N_GRID], ignore_index=True)
    md = [gamma_hist(shape(p), rng).assign(Pi=p) for p in Pis]
    return nets, pd.concat(md, ignore_index=True) if md else None


@pytest.mark.parametrize("metric", compare.METRICS)
def test_matching_recovers_a_known_mapping(metric):
    c = 40.0   # not the paper's 100: nothing is tuned to it
    true_n = [1, 2, 5, 10, 20, 50]
    nets, md = synthetic(c, [c / n for n in true_n])
    md = pd.concat([md, gamma_hist(ELASTIC_SHAPE, np.random.default_rng(9)).assign(Pi=400.0)])
    match = compare.match_iterations(nets, md, metric=metric)
    best = match.best
    assert list(best["Pi"]) == sorted([c / n for n in true_n] + [400.0])
    assert dict(zip(best["Pi"], best["n"])) == {**{c / n: n for n in true_n}, 400.0: 0}
    assert (best["n_low"] <= best["n"]).all() and (best["n"] <= best["n_high"]).all()
    assert len(match.distances) == len(best) * len(N_GRID)
    assert match.distances.groupby("Pi")["best"].sum().eq(1).all()

    fit = compare.fit_pressure_mapping(best).set_index(["model", "parameter"])
    assert fit.attrs["excluded_Pi"] == [400.0]
    value, error = fit.loc[("c/n", "c"), ["value", "error"]]
    assert abs(value - c) < 2 * error
    assert error < 0.2 * c
    b, b_err = fit.loc[("c*n^b", "b"), ["value", "error"]]
    assert abs(b + 1) < 3 * b_err


def test_matching_range_widens_when_histograms_are_noisy():
    rng = np.random.default_rng(1)
    noisy = pd.concat([histogram([rng.gamma(shape(40 / n), 1 / shape(40 / n), 60)
                                  for _ in range(4)], BINS).assign(n=n)
                       for n in (1, 2, 3, 5, 7, 10)])
    md = histogram([rng.gamma(shape(8), 1 / shape(8), 60) for _ in range(4)],
                   BINS).assign(Pi=8.0)
    best = compare.match_iterations(noisy, md).best.iloc[0]
    assert best["n_within"] > 1 and best["n_low"] < best["n_high"]
    assert best["n_lower"] < best["n_low"] and best["n_upper"] > best["n_high"]


def test_grid_cells_are_geometric_midpoints():
    h = hist([0.5, 0.5])
    nets = pd.concat([h.assign(n=n) for n in (0, 1, 4, 16)])
    best = compare.match_iterations(nets, h.assign(Pi=1.0)).best
    # identical histograms: every n is at distance 0, so the range is the whole grid
    assert best.loc[0, "n"] == 0 and best.loc[0, "n_within"] == 4
    assert best.loc[0, "n_lower"] == 0 and best.loc[0, "n_upper"] == pytest.approx(32.0)
    lo, hi = matching._cell_edges(np.array([0, 1, 4, 16]))
    np.testing.assert_allclose(lo, [0, 0.5, 2, 8])
    np.testing.assert_allclose(hi, [0.5, 2, 8, 32])


def test_matching_bad_input():
    nets, md = synthetic(40.0, [4.0])
    with pytest.raises(ValueError, match=r"bins differ: .*network_hists \(n=0\).*md_hists"):
        compare.match_iterations(nets, md.assign(bin_left=md.bin_left + 0.01,
                                                 bin_right=md.bin_right + 0.01))
    with pytest.raises(ValueError, match=r"md_hists: missing column\(s\) \['Pi'\]"):
        compare.match_iterations(nets, md.drop(columns="Pi"))
    with pytest.raises(ValueError, match="network_hists\\['n'\\]: 1 NaN"):
        compare.match_iterations(nets.assign(n=nets.n.where(nets.index != 3)), md)
    with pytest.raises(ValueError, match="must hold integers"):
        compare.match_iterations(nets.assign(n=nets.n + 0.5), md)
    with pytest.raises(ValueError, match="overlapping or repeated bins"):
        compare.match_iterations(pd.concat([nets, nets[nets.n == 5]]), md)
    with pytest.raises(ValueError, match="fewer than two n >= 1"):
        compare.match_iterations(nets[nets.n <= 1], md)
    with pytest.raises(ValueError, match="metric: expected one of"):
        compare.match_iterations(nets, md, metric="L2")
    with pytest.raises(ValueError, match="z: expected a finite number > 0"):
        compare.match_iterations(nets, md, z=0)


# --- the mapping ------------------------------------------------------------------------

def test_fit_pressure_mapping_on_the_papers_pairs():
    best = pd.DataFrame({"Pi": [100.0, 10.0, 1.0], "n": [0, 10, 100],
                         "n_lower": [0.0, 7.0, 70.0], "n_upper": [1.0, 15.0, 140.0]})
    fit = compare.fit_pressure_mapping(best)
    assert list(fit["model"]) == ["c/n"]   # two usable pairs: no free exponent
    assert fit.loc[0, "value"] == pytest.approx(100.0)
    assert fit.loc[0, "pairs"] == 2 and fit.attrs["excluded_Pi"] == [100.0]
    # consistent pairs: the weighted-mean error, not inflated
    s1, s2 = 0.5 * np.log(15 / 7), 0.5 * np.log(2)
    assert fit.loc[0, "error"] == pytest.approx(100 / np.sqrt(1 / s1**2 + 1 / s2**2))


def test_fit_pressure_mapping_inflates_error_for_scattered_pairs():
    tight = pd.DataFrame({"Pi": [10.0, 1.0], "n": [10, 100], "n_lower": [9.0, 90.0],
                          "n_upper": [11.0, 110.0]})
    scattered = tight.assign(Pi=[10.0, 3.0])
    e_tight = compare.fit_pressure_mapping(tight).loc[0, "error"] / 100
    fit = compare.fit_pressure_mapping(scattered).loc[0]
    assert fit["chi2_dof"] > 1 and fit["error"] / fit["value"] > 5 * e_tight


def test_fit_pressure_mapping_bracket_reaching_n0_uses_its_mirrored_upper_half():
    best = pd.DataFrame({"Pi": [10.0, 1.0], "n": [10, 100], "n_lower": [0.0, 70.0],
                         "n_upper": [20.0, 140.0]})
    fit = compare.fit_pressure_mapping(best).iloc[0]
    w = np.array([1 / np.log(2) ** 2, 1 / (0.5 * np.log(2)) ** 2])
    assert fit["value"] == pytest.approx(100.0)
    assert fit["error"] == pytest.approx(100 / np.sqrt(w.sum()))


def test_fit_pressure_mapping_bad_input():
    ok = pd.DataFrame({"Pi": [1.0], "n": [10], "n_lower": [7.0], "n_upper": [15.0]})
    with pytest.raises(ValueError, match="no matched pair has n >= 1"):
        compare.fit_pressure_mapping(ok.assign(n=0, n_lower=0.0, n_upper=0.5))
    with pytest.raises(ValueError, match="n_lower <= n < n_upper"):
        compare.fit_pressure_mapping(ok.assign(n_lower=12.0))
    with pytest.raises(ValueError, match=r"missing column\(s\) \['n_upper'\]"):
        compare.fit_pressure_mapping(ok.drop(columns="n_upper"))
    with pytest.raises(ValueError, match="not positive"):
        compare.fit_pressure_mapping(ok.assign(Pi=-1.0))


def test_equivalent_pressure():
    Pi, err = compare.equivalent_pressure([0, 10, 100])
    assert Pi[0] == np.inf and list(Pi[1:]) == [10.0, 1.0] and list(err) == [0, 0, 0]
    table = pd.DataFrame({"model": ["c/n"], "parameter": ["c"], "value": [50.0],
                          "error": [5.0]})
    Pi, err = compare.equivalent_pressure([0, 10], table, n0_pressure=100)
    assert list(Pi) == [100.0, 5.0] and list(err) == [0.0, 0.5]
    with pytest.raises(ValueError, match="mapping: expected a finite number > 0"):
        compare.equivalent_pressure([1], -3)
    with pytest.raises(ValueError, match="one row model='c/n'"):
        compare.equivalent_pressure([1], table.assign(model="other"))


# --- delta S ----------------------------------------------------------------------------

def test_scale_deviation_at_the_papers_pair_and_over_pairs():
    dS_N = pd.DataFrame({"n": [10, 100], "dS_N": [0.004, 0.0001],
                         "dS_N_err": [0.0004, 0.00001]})
    dS_MD = pd.DataFrame({"Pi": [10.0, 1.0], "dS_MD": [1.2e-4, 3e-6],
                          "dS_MD_err": [1.2e-5, 3e-7]})
    out = compare.scale_deviation(dS_N, dS_MD, pd.DataFrame({"Pi": [10.0, 1.0],
                                                             "n": [10, 100]}))
    pair = out[out.scope == "pair"].set_index("Pi")
    assert pair.loc[10.0, "s"] == pytest.approx(0.030)
    assert pair.loc[10.0, "s_err"] == pytest.approx(0.030 * np.sqrt(2) * 0.1)
    total = out[out.scope == "all pairs"].iloc[0]
    assert total["s"] == pytest.approx(0.030) and total["pairs"] == 2
    assert total["s_err"] == pytest.approx(0.030 * 0.1)   # two equal pairs: sigma/sqrt(2)
    assert pd.isna(total["n"])


def test_scale_deviation_averages_realizations():
    dS_N = pd.DataFrame({"n": [10, 10, 10], "dS_N": [0.003, 0.004, 0.005]})
    dS_MD = pd.DataFrame({"Pi": [10.0, 10.0], "dS_MD": [1e-4, 1.4e-4]})
    out = compare.scale_deviation(dS_N, dS_MD, pd.DataFrame({"Pi": [10.0], "n": [10]}))
    row = out.iloc[0]
    assert row["dS_N"] == pytest.approx(0.004)
    assert row["dS_N_err"] == pytest.approx(0.001 / np.sqrt(3))
    assert row["dS_MD"] == pytest.approx(1.2e-4) and row["dS_MD_err"] == pytest.approx(2e-5)
    assert row["s"] == pytest.approx(0.03)


def test_scale_deviation_single_packing_is_taken_as_exact():
    dS_N = pd.DataFrame({"n": [10], "dS_N": [0.004], "dS_N_err": [0.0004]})
    dS_MD = pd.DataFrame({"Pi": [10.0], "dS_MD": [1.2e-4]})
    row = compare.scale_deviation(dS_N, dS_MD, pd.DataFrame({"Pi": [10.0], "n": [10]})).iloc[0]
    assert row["dS_MD_err"] == 0 and row["s_err"] == pytest.approx(0.1 * 0.03)


def test_scale_deviation_bad_input():
    dS_N = pd.DataFrame({"n": [10], "dS_N": [0.004], "dS_N_err": [0.0004]})
    dS_MD = pd.DataFrame({"Pi": [10.0], "dS_MD": [1.2e-4], "dS_MD_err": [1e-5]})
    pairs = pd.DataFrame({"Pi": [10.0], "n": [10]})
    with pytest.raises(ValueError, match=r"not in the tables: n=\[20\]"):
        compare.scale_deviation(dS_N, dS_MD, pairs.assign(n=20))
    with pytest.raises(ValueError, match="zero error on δS_N and δS_MD"):
        compare.scale_deviation(dS_N.drop(columns="dS_N_err"),
                                dS_MD.drop(columns="dS_MD_err"), pairs)
    with pytest.raises(ValueError, match="must be > 0"):
        compare.scale_deviation(dS_N.assign(dS_N=0.0), dS_MD, pairs)
    with pytest.raises(ValueError, match="several rows share a n"):
        compare.scale_deviation(pd.concat([dS_N, dS_N]), dS_MD, pairs)
    with pytest.raises(ValueError, match="dS_N_table\\['dS_N'\\]: 1 NaN"):
        compare.scale_deviation(dS_N.assign(dS_N=np.nan), dS_MD, pairs)


def test_deviation_comparison_places_networks_at_equivalent_pressure():
    dS_N = pd.DataFrame({"n": [0, 10, 100], "dS_N": [0.2, 0.004, 0.0001],
                         "dS_N_err": [0.01, 0.0004, 0.00001]})
    dS_MD = pd.DataFrame({"Pi": [10.0], "dS_MD": [1.2e-4], "dS_MD_err": [1e-5]})
    out = compare.deviation_comparison(dS_N, dS_MD, 100.0, 0.03, n0_pressure=100.0)
    net = out[out.system == "network"].set_index("n")
    assert net.loc[10, "Pi"] == 10.0 and net.loc[0, "Pi"] == 100.0
    assert net.loc[10, "dS"] == pytest.approx(1.2e-4)
    assert list(out.system) == ["MD", "network", "network", "network"]


# --- correlations -----------------------------------------------------------------------

def corr_table(key, values):
    rows = []
    for v in values:
        for (q, k, j), _ in compare.CORRELATION_VALUES.items():
            rows.append({key: v, "quantity": q, "k": k, "j": j, "C": -0.1 * (k + 1) - j,
                         "C_err": 0.01})
        rows.append({key: v, "quantity": "F", "k": 0, "j": 0, "C": 1.0, "C_err": 0.0})
    return pd.DataFrame(rows)


def test_correlation_comparison_table():
    out = compare.correlation_comparison(corr_table("n", [0, 10, 100]),
                                         corr_table("Pi", [1.0, 10.0]), 100.0)
    assert len(out) == 4 * 5
    assert "name" not in out.columns
    assert set(zip(out.quantity, out.k, out.j)) == set(compare.CORRELATION_VALUES)
    assert list(out.columns) == ["system", "n", "Pi", "Pi_err", "pressure", "quantity", "k",
                                 "j", "C", "C_err"]
    net = out[out.system == "network"]
    assert sorted(set(net["Pi"])) == [1.0, 10.0, np.inf]
    assert (net["pressure"] == "equivalent").all()
    md = out[out.system == "MD"]
    assert md["n"].isna().all() and (md["pressure"] == "actual").all()
    c01 = out[(out.quantity == "F") & (out.k == 0) & (out.j == 1)]
    assert np.allclose(c01["C"], -1.1)


def test_correlation_comparison_bad_input():
    net = corr_table("n", [10])
    md = corr_table("Pi", [1.0])
    with pytest.raises(ValueError, match=r"no row for C~_2\(0\).*at Pi=1"):
        compare.correlation_comparison(net, md[~((md.quantity == "q") & (md.k == 2))], 100)
    with pytest.raises(ValueError, match=r"missing column\(s\) \['C_err'\]"):
        compare.correlation_comparison(net.drop(columns="C_err"), md, 100)
    with pytest.raises(ValueError, match="several groups"):
        compare.correlation_comparison(
            pd.concat([net.assign(group="top"), net.assign(group="bulk")]), md, 100)
    nan_first = pd.concat([net.head(1).assign(C=np.nan), net.iloc[1:]])
    with pytest.raises(ValueError, match=r"network_corr \(the values .*\['C'\]: 1 NaN"):
        compare.correlation_comparison(nan_first, md, 100)
    # NaN outside the four values, and NaN errors (one packing), are fine
    md_nan = md.assign(C=np.where((md.k == 0) & (md.j == 0), np.nan, md.C), C_err=np.nan)
    out = compare.correlation_comparison(net, md_nan, 100)
    assert out.loc[out.system == "MD", "C_err"].isna().all()
    assert np.isfinite(out["C"]).all()
    with pytest.raises(ValueError, match="negative"):
        compare.correlation_comparison(net.assign(C_err=-0.01), md, 100)


# --- align: compatible bins, different ranges or widths ----------------------------------------

def test_align_pads_histograms_on_one_grid_with_zeros():
    w = 0.05
    h1 = hist([4.0, 8.0, 8.0], [0.1, 0.2, 0.3], 0.1 + w * np.arange(4))      # [0.10, 0.25)
    h2 = hist([2.0, 6.0, 6.0, 6.0], [0.1, 0.1, 0.1, 0.1], 0.0 + w * np.arange(5))
    with pytest.raises(ValueError, match="bins differ"):
        compare.histogram_distance(h1, h2)
    got = compare.histogram_distance(h1, h2, align=True).set_index("metric")
    edges = w * np.arange(6)   # union [0, 0.25): h1 padded with two zero bins in front
    ref = compare.histogram_distance(hist([0, 0, 4.0, 8.0, 8.0], [0, 0, 0.1, 0.2, 0.3], edges),
                                     hist([2.0, 6.0, 6.0, 6.0, 0], [0.1] * 4 + [0], edges))
    np.testing.assert_allclose(got[["distance", "error"]].to_numpy(),
                               ref.set_index("metric")[["distance", "error"]].to_numpy())


def test_align_in_matching_and_its_limits():
    nets, _ = synthetic(40.0, [])                     # networks on [0, 4)
    rng = np.random.default_rng(5)
    a = shape(4.0)
    wide_edges = 0.1 * np.arange(61)                  # MD on [0, 6): same grid, wider
    md = histogram([rng.gamma(a, 1 / a, 8000) for _ in range(8)], wide_edges).assign(Pi=4.0)
    with pytest.raises(ValueError, match="bins differ: network_hists"):
        compare.match_iterations(nets, md)
    match = compare.match_iterations(nets, md, align=True)
    assert match.best.loc[0, "n"] == 10
    assert match.distances.attrs["bins"] == 60
    shifted = md.assign(bin_left=md.bin_left + 0.03, bin_right=md.bin_right + 0.03)
    with pytest.raises(ValueError, match="does not start and end on edges common"):
        compare.match_iterations(nets, shifted, align=True)


def test_correlation_comparison_refuses_the_old_wide_crossover_table():
    wide = pd.DataFrame({"n": [10, 100], "C0_1": [-0.1, -0.2], "C0_1_err": [0.01, 0.01]})
    with pytest.raises(ValueError, match=r"network_corr: missing column\(s\) \['quantity', "
                       r"'k', 'j', 'C', 'C_err'\].*correlation_values table"):
        compare.correlation_comparison(wide, corr_table("Pi", [1.0]), 100.0)


def test_align_merges_finer_bins_exactly():
    rng = np.random.default_rng(6)
    samples = [rng.gamma(3.0, 1 / 3, 2000) for _ in range(5)]
    fine = histogram(samples, 0.05 * np.arange(121))
    coarse = histogram(samples, 0.1 * np.arange(61))
    merged = matching._align({0: matching._one_hist("h", fine, "fine"),
                             1: matching._one_hist("h", coarse, "coarse")}, {0: "f", 1: "c"})
    np.testing.assert_allclose(merged[0].left, coarse["bin_left"], atol=1e-12)
    np.testing.assert_allclose(merged[0].P, coarse["P"], rtol=1e-12)
    got = compare.histogram_distance(fine, coarse, align=True).set_index("metric")
    assert got.loc["L1", "distance"] == pytest.approx(0, abs=1e-12)
    assert got.loc["KS", "distance"] == pytest.approx(0, abs=1e-12)
    with pytest.raises(ValueError, match="bins differ"):
        compare.histogram_distance(fine, coarse)

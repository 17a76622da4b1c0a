"""Statistics over realizations: noise levels and fit errors from the realizations
(gnet.analysis.statistics)."""

import numpy as np
import pytest

from gnet.analysis import statistics
from gnet.analysis.fits import fit_gaussian
from gnet.claims import core


def _fields(rng, R, draw, shape=(40, 16)):
    return [draw(rng, shape) for _ in range(R)]


def test_l1_noise_level_from_the_realizations():
    """Two ensembles of one distribution differ by no more than their bootstrap noise;
    a shifted one is resolved."""
    rng = np.random.default_rng(5)
    gamma = lambda r, s: r.gamma(3.0, 1 / 3.0, s)  # noqa: E731
    shifted = lambda r, s: r.gamma(4.0, 1 / 4.0, s)  # noqa: E731 (same mean, narrower)

    def counts(draw, R):
        c = statistics.realization_counts(_fields(rng, R, draw), "F", (0, 40))
        return statistics.dense(c)

    a, edges = counts(gamma, 30)
    b, _ = counts(gamma, 20)
    r = statistics.l1_test(a, edges, b)
    assert r["noise_sd"] > 0 and r["excess"] <= 2 * r["noise_sd"]
    s, _ = counts(shifted, 20)
    r2 = statistics.l1_test(a, edges, s)
    assert core.l1_verdict(r2, differ=True) == "agrees"
    assert core.l1_verdict(r2) == "disagrees"


def test_bootstrap_fit_error_is_the_scatter_over_realizations(monkeypatch):
    """The bootstrap error of a fitted width matches the scatter of the fitted width
    between independent ensembles (median over 16 ensembles, within a factor 2)."""
    monkeypatch.setattr(statistics, "RESAMPLES", 40)
    rng = np.random.default_rng(11)
    draw = lambda r, s: r.normal(0.5, 0.16, s)  # noqa: E731

    def one(R):
        counts = statistics.realization_counts(_fields(rng, R, draw), "q", (0, 40))
        c, edges = statistics.dense(counts)
        return statistics.bootstrap_fit(c, edges, fit_gaussian, "sigma", group="all",
                                        quantity="q", center=0.5, space="log")

    res = np.array([one(20) for _ in range(16)])
    assert res[:, 0].mean() == pytest.approx(0.16, abs=0.005)
    spread, err = res[:, 0].std(ddof=1), np.median(res[:, 1])
    assert spread / 2 < err < spread * 2


def test_mean_se_of_the_finite_values():
    m, e = statistics.mean_se([1.0, 3.0, np.nan, np.inf])
    assert m == 2.0 and e == pytest.approx(1.0)
    assert np.isnan(statistics.mean_se([5.0])[1]) and np.isnan(statistics.mean_se([])[0])


def test_l1_sigma_is_the_spread_of_the_distance_between_independent_ensembles():
    """Realizations whose own law fluctuates (gamma shape 3 ± 0.3 per realization, as a
    finite lattice's histogram does) against a fixed law (shape 3.3): the bootstrap sd of
    the observed L1 distance matches the sd of the distance over 12 independent
    ensembles (within a factor 1.5), while the null distance's sd is well below it (the
    IV.1inf case); l1_sigma takes the larger."""
    from scipy import stats

    rng = np.random.default_rng(7)

    def one(r, shape):
        k = r.normal(3.0, 0.3)
        return r.gamma(k, 1 / k, shape)

    runs = []
    for _ in range(12):
        a, edges = statistics.dense(statistics.realization_counts(
            _fields(rng, 50, one, shape=(100, 16)), "F", (0, 100)))
        runs.append(statistics.l1_test(a, edges,
                                       reference=lambda x: stats.gamma.cdf(x, 3.3, scale=1 / 3.3)))
    spread = np.std([r["distance"] for r in runs], ddof=1)
    sd = np.median([r["distance_sd"] for r in runs])
    assert spread / 1.5 < sd < 1.5 * spread
    assert np.median([r["noise_sd"] for r in runs]) < spread / 1.4
    assert all(core.l1_sigma(r) == max(r["noise_sd"], r["distance_sd"]) for r in runs)

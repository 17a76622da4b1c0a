"""Fits recover known parameters from synthetic samples; tables are complete; bad input."""

import warnings

import numpy as np
import pandas as pd
import pytest

from gnet.analysis import fit_gamma, fit_gaussian, fit_power_law, histogram


def _hist(draw, edges, realizations=20, n=5000, seed=0):
    rng = np.random.default_rng(seed)
    return histogram([draw(rng, n) for _ in range(realizations)], edges)


def test_gamma_fit_recovers_A_and_B():
    A, B = 6.67, 7.95  # the paper's uniform-k^-1 values
    h = _hist(lambda r, n: r.gamma(A + 1, 1 / B, n), np.linspace(0, 3, 61))
    df = fit_gamma(h).set_index("parameter")
    for name, true in (("A", A), ("B", B)):
        assert abs(df.loc[name, "value"] - true) < 4 * df.loc[name, "error"]
        assert df.loc[name, "value"] == pytest.approx(true, rel=0.03)
    assert df.loc["A", "chi2_dof"] < 2.0
    assert set(df.columns) >= {"model", "group", "value", "error", "xmin", "xmax", "method"}
    assert (df.model == "gamma").all()


def test_gaussian_fit_recovers_the_width_with_fixed_and_free_centre():
    S = 0.47
    h = _hist(lambda r, n: r.normal(1.0, S / np.sqrt(2), n), np.linspace(-1, 3, 81), seed=1)
    fixed = fit_gaussian(h, center=1.0).set_index("parameter")
    assert fixed.loc["S", "value"] == pytest.approx(S, rel=0.02)
    assert fixed.loc["sigma", "value"] == pytest.approx(S / np.sqrt(2), rel=0.02)
    assert fixed.loc["center", "error"] == 0.0
    free = fit_gaussian(h, center=None).set_index("parameter")
    assert free.loc["center", "value"] == pytest.approx(1.0, abs=0.01)
    assert abs(free.loc["S", "value"] - S) < 4 * free.loc["S", "error"]
    # a normalized gaussian: c = 1/(sqrt(pi) S)
    assert free.loc["norm", "value"] == pytest.approx(1 / (np.sqrt(np.pi) * S), rel=0.03)


@pytest.mark.parametrize("space", ["linear", "log"])
def test_both_spaces_recover_exact_models(space):
    """On an exact model histogram (P_err a small constant fraction) both methods agree."""
    edges = np.linspace(0.05, 3.0, 60)
    x = 0.5 * (edges[1:] + edges[:-1])
    A, B = 5.0, 6.0
    P = np.exp(A * np.log(x) - B * x)
    h = pd.DataFrame({"group": "g", "bin_left": edges[:-1], "bin_right": edges[1:],
                      "center": x, "P": P, "P_err": 0.01 * P, "count": 1000})
    g = fit_gamma(h, space=space).set_index("parameter")
    assert g.loc["A", "value"] == pytest.approx(A, rel=1e-6)
    assert g.loc["B", "value"] == pytest.approx(B, rel=1e-6)
    assert (g.space == space).all()
    G = 2.0 * np.exp(-((x - 1.2) / 0.4) ** 2)
    hg = h.assign(P=G, P_err=0.01 * G)
    for center in (1.2, None):
        f = fit_gaussian(hg, center=center, space=space).set_index("parameter")
        assert f.loc["S", "value"] == pytest.approx(0.4, rel=1e-6)
        assert f.loc["center", "value"] == pytest.approx(1.2, rel=1e-6)
        assert f.loc["norm", "value"] == pytest.approx(2.0, rel=1e-6)


def test_log_space_errors_cover_the_truth():
    A, B = 6.67, 7.95
    h = _hist(lambda r, n: r.gamma(A + 1, 1 / B, n), np.linspace(0, 3, 61), seed=5)
    g = fit_gamma(h, space="log").set_index("parameter")
    assert abs(g.loc["A", "value"] - A) < 4 * g.loc["A", "error"]
    free = fit_gaussian(_hist(lambda r, n: r.normal(0.5, 0.15, n), np.linspace(-0.5, 1.5, 101),
                              seed=6), center=None, space="log").set_index("parameter")
    assert abs(free.loc["center", "value"] - 0.5) < 4 * free.loc["center", "error"]
    assert free.loc["sigma", "value"] == pytest.approx(0.15, rel=0.05)


def test_fit_range_is_respected_and_reported():
    h = _hist(lambda r, n: r.normal(0.5, 0.2, n), np.linspace(-0.5, 1.5, 101), seed=2)
    df = fit_gaussian(h, center=0.5, xmin=0.2, xmax=0.8)
    assert df.xmin.iloc[0] >= 0.18 and df.xmax.iloc[0] <= 0.82
    assert df.set_index("parameter").loc["sigma", "value"] == pytest.approx(0.2, rel=0.05)


def test_one_fit_per_group():
    rng = np.random.default_rng(3)
    edges = np.linspace(0, 4, 41)
    h = pd.concat([histogram([rng.gamma(5, 0.2, 4000)], edges, group=g) for g in ("a", "b")])
    df = fit_gamma(h)
    assert list(df.group.unique()) == ["a", "b"] and len(df) == 6


def test_power_law_recovers_exponent_exactly_and_with_noise():
    x = np.arange(1.0, 101.0)
    df = fit_power_law(x, 3.0 * x ** -0.7).set_index("parameter")
    assert df.loc["b", "value"] == pytest.approx(-0.7, abs=1e-12)
    assert df.loc["a", "value"] == pytest.approx(3.0, rel=1e-12)
    rng = np.random.default_rng(4)
    y = 2.0 * x ** 1.5 * np.exp(rng.normal(0, 0.05, x.size))
    noisy = fit_power_law(x, y, yerr=0.05 * y, xmin=10).set_index("parameter")
    assert abs(noisy.loc["b", "value"] - 1.5) < 4 * noisy.loc["b", "error"]
    assert noisy.loc["b", "n_points"] == 91 and noisy.loc["b", "xmin"] == 10


def test_bad_input():
    with pytest.raises(ValueError, match="missing column"):
        fit_gamma(pd.DataFrame({"center": [1.0]}))
    with pytest.raises(ValueError, match="expected a DataFrame"):
        fit_gaussian([1, 2, 3])
    h = histogram([np.array([1.0, 1.1, 1.2])], 3)
    with pytest.raises(ValueError, match="usable bins"):
        fit_gamma(h)
    with pytest.raises(ValueError, match="space: expected one of"):
        fit_gamma(h, space="semilog")
    with pytest.raises(ValueError, match="need at least 3"):
        fit_power_law([1.0, 2.0], [1.0, 2.0])
    with pytest.raises(ValueError, match="y: expected shape"):
        fit_power_law([1.0, 2.0, 3.0], [1.0, 2.0])
    with pytest.raises(ValueError, match="NaN"):
        fit_power_law([1.0, 2.0, np.nan], [1.0, 2.0, 3.0])


def test_a_fit_without_a_covariance_estimate_is_an_error_not_a_result():
    # found by search: 2 small realizations whose gaussian fit leaves the covariance
    # undetermined (scipy only warns and returns inf errors)
    rng = np.random.default_rng(0)
    for _ in range(31):
        [rng.gamma(5, 0.2, size=rng.integers(20, 60)) for _ in range(2)]
    s = [rng.gamma(5, 0.2, size=rng.integers(20, 60)) for _ in range(2)]
    h = histogram(s, np.linspace(0, 3, 61), group="g")
    with pytest.raises(ValueError, match="Covariance of the parameters could not be estimated"):
        fit_gaussian(h)


def test_a_prefactor_beyond_float64_is_reported_as_its_log_never_inf():
    """A very narrow gamma law (A = B = 2000: sd 0.022) has c = B^(A+1)/Gamma(A+1) ~ e^2002,
    beyond float64: both methods report ln c (row ln_norm), A and B as usual, without a
    warning and without an infinite number anywhere in the table; the fitted density
    integrates to 1 (ln c + ln Gamma(A+1) - (A+1) ln B = 0), as the histogram's does."""
    from scipy import special

    A = B = 2000.0
    h = _hist(lambda r, n: r.gamma(A + 1, 1 / B, n), np.linspace(0.9, 1.1, 81), realizations=10)
    true = (A + 1) * np.log(B) - special.gammaln(A + 1)
    for space in ("linear", "log"):
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            df = fit_gamma(h, space=space)
        assert np.isfinite(df[["value", "error"]].to_numpy()).all()
        p = df.set_index("parameter")
        assert "norm" not in p.index
        lnc, a, b = (p.loc[k, "value"] for k in ("ln_norm", "A", "B"))
        assert lnc > 709 and lnc == pytest.approx(true, rel=0.1)
        assert lnc + special.gammaln(a + 1) - (a + 1) * np.log(b) == pytest.approx(0, abs=0.05)
        assert a == pytest.approx(A, rel=0.1)
    # a prefactor that fits is still reported as c
    ok = fit_gamma(_hist(lambda r, n: r.gamma(7.67, 1 / 7.95, n), np.linspace(0, 3, 61)))
    assert "norm" in set(ok["parameter"]) and "ln_norm" not in set(ok["parameter"])


def test_gaussian_fit_overflow_is_silenced_only_in_trial_steps():
    """A gaussian centred at 1 fitted to a narrow peak at 1.6 (found by search): trial
    steps of curve_fit overflow e^{...}; that is silenced, the result is finite. A model
    that overflows at the result is refused, never returned."""
    from gnet.analysis import fits

    edges = np.linspace(0.36, 2.48, 40)
    x = 0.5 * (edges[1:] + edges[:-1])
    P = np.exp(-0.5 * ((x - 1.6) / 0.057) ** 2) / (0.057 * np.sqrt(2 * np.pi)) + 1e-3
    h = pd.DataFrame({"group": "g", "bin_left": edges[:-1], "bin_right": edges[1:],
                      "center": x, "P": P, "P_err": 0.05 * P, "count": 1000})
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        with np.errstate(over="warn"):
            fits.fit_gaussian(h, center=1.0)  # the result may be poor; it is finite
    assert not [w for w in seen if "overflow" in str(w.message)]

    def model(x, lnc):
        return np.exp(lnc + 0 * x)

    with pytest.raises(ValueError, match="overflows float64"):
        fits._finite_model(model, x, (800.0,), "fit_gamma", "g")

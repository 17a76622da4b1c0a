"""Claims of Secs. IV.A.3-4: the iteration elastic network -> q-model (gnet.crossover).

Its rows are also importable from :mod:`gnet.claims.lattice`, whose ``CLAIMS`` lists
them after the elastic and q-model rows, in the paper's order."""

from __future__ import annotations

import functools
import math

import numpy as np

from gnet import qmodel
from gnet.analysis import statistics
from gnet.claims import core
from gnet.claims.core import Measure, NotComparable, claim
from gnet.crossover import exponent_sigma


def _uniform_cdf(q):
    """CDF of the target q, uniform on (0, 1)."""
    return np.clip(np.asarray(q, float), 0.0, 1.0)


def _finite_cdf(lx: int):
    """The exact q-model law at width ``lx`` (:func:`gnet.qmodel.finite_cdf`) as a CDF of F."""
    return functools.partial(qmodel.finite_cdf, lx=lx)


@claim("IV.22", "Sec. IV.A.3", "after 100 iterations link forces equal the q-model's",
       "within 1e-4", "check", "largest |f - f_qmodel| at the last iteration (same target q "
       "and top forces) <= 1e-4",
       checked="df_max is the largest difference over every link of every realization, "
               "against the q-model driven by the network's own top-row forces "
               "(gnet.crossover, top='sent'); the rms difference is in the notes")
def iv_22_iterated_link_forces(d):
    r = d.cx_at()
    return Measure(float(r["df_max"]), holds=bool(r["df_max"] <= 1e-4),
                   note=f"n = {int(r['n'])}; rms {r['df_rms']:.1e}")


def _profile(d, lx, n=None):
    p = d.table("crossover_profile")
    p = p[(p["lx"] == lx) & (p["quantity"] == "F")]
    if p.empty:
        raise NotComparable(f"no profile for Lx = {lx}")
    n = int(p["n"].max()) if n is None else n
    return p[p["n"] == n]


def _band_deviation(p, lo: int, hi: int) -> tuple[float, float]:
    """Mean of C_0(1) - (-1/(Lx-1)) over the bands of ``p`` inside rows lo..hi, and its
    standard error (the bands' errors combined as independent)."""
    sel = p[(p["row_start"] >= lo) & (p["row_stop"] <= hi)]
    if sel.empty:
        raise NotComparable(f"no band inside rows {lo}-{hi}")
    dev = (sel["C"] - sel["expected"]).to_numpy()
    return float(dev.mean()), float(np.sqrt(np.sum(sel["C_err"].to_numpy() ** 2)) / dev.size)


@claim("IV.23", "Sec. IV.A.3", "fully iterated Lx = 16: in-plane correlations only in the top "
       "and bottom 200 layers", "C_0(1) = -1/(Lx-1) in rows 200-300", "check",
       "bands of 20 rows at the last iteration: the mean deviation of C_0(1) from -1/(Lx-1) "
       "within 2 sigma of 0 in rows 200-300, and resolved (beyond 4 sigma) in rows 0-100 and "
       "in rows 400-500")
def iv_23_iterated_correlation_lx16(d):
    if d.preset.ly != 500:
        raise NotComparable("needs Ly = 500")
    if 16 not in [lx for lx, _ in d.preset.crossover]:
        raise NotComparable("needs Lx = 16")
    p = _profile(d, 16)
    (m, me), (t, te), (b, be) = (_band_deviation(p, 200, 300), _band_deviation(p, 0, 100),
                                 _band_deviation(p, 400, 500))
    vd = core.worst(core.state(abs(m), me), core.effect(t, te), core.effect(b, be))
    return Measure(verdict=vd, shown=f"C_0(1) + 1/(Lx-1): rows 0-100 {t:.3f} ± {te:.1g}, "
                                     f"200-300 {m:.3f} ± {me:.1g}, 400-500 {b:.3f} ± {be:.1g}")


@claim("IV.24", "Sec. IV.A.3", "fully iterated Lx = 128: correlations throughout", "C_0(1) ≠ "
       "-1/(Lx-1) in the bulk", "check", "the mean deviation of C_0(1) from -1/(Lx-1) over the "
       "bands in rows 200-300 resolved from 0")
def iv_24_iterated_correlation_lx128(d):
    if 128 not in [lx for lx, _ in d.preset.crossover]:
        raise NotComparable("needs Lx = 128 (the full preset)")
    m, me = _band_deviation(_profile(d, 128), 200, 300)
    return Measure(m, me, verdict=core.effect(m, me), shown=f"rows 200-300: {m:.4f} ± {me:.1g}")


@claim("IV.25", "Sec. IV.A.4, Fig. iter_pFq_16c", "n = 0 P(F) is that of uniform-k elastic "
       "networks", "same P(F)", "check",
       "L1 distance of the n = 0 P(F) (bottom) to the uniform-k elastic P(F) (bottom, same Lx), "
       "against the distance two ensembles of these sizes from one distribution have "
       "(bootstrap over realizations)",
       checked="the n = 0 network is not a uniform-k elastic network: its springs are "
               "k_l = q, k_r = 1 - q with q uniform, so k_l + k_r = 1 at every node; gnet's "
               "ensembles resolve the difference when they disagree")
def iv_25_first_network_force_histogram(d):
    a, edges = d.counts("crossover", "F", "bottom", n=0, lx=d.lx_cx)
    b, _ = d.counts("elastic", "F", "bottom", dist="uniform-k", lx=d.lx_cx)
    r = statistics.l1_test(a, edges, b)
    return core.l1_measure(r)


@claim("IV.26", "Sec. IV.A.4", "n = 0: realized q slightly correlated in plane, anti-correlated "
       "vertically", "C~_0(1) > 0, C~_2(0) < 0", "check", "crossover n = 0, all rows: both "
       "resolved with their signs")
def iv_26_first_network_q_correlations(d):
    a, b = d.cx_corr_at("q", 0, 1, 0), d.cx_corr_at("q", 2, 0, 0)
    return Measure(verdict=core.worst(core.effect(a["C"], a["C_err"], 1),
                                      core.effect(b["C"], b["C_err"], -1)),
                   shown=f"C~_0(1) = {a['C']:.3f}, C~_2(0) = {b['C']:.3f}")


def _first_within_noise(d, quantity, reference, keep=None):
    ns = sorted(set(d.cx("histogram_F")["n"]))
    for n in ns:
        c, edges = d.counts("crossover", quantity, "bottom", n=n, lx=d.lx_cx)
        k = None if keep is None else keep(edges)
        r = statistics.l1_test(c, edges, reference=reference, keep=k)
        if core.l1_verdict(r) == "agrees":
            return n, r
    return math.nan, None


def _grid_sigma(d, n: float, grid=None) -> float:
    """The quantization sigma of a first iteration ``n`` found on a grid of n (default the
    run's kept n): the gap to the previous grid point / sqrt(12) (the first n crossed
    somewhere in it)."""
    ns = sorted(set(d.cx("histogram_F")["n"]) if grid is None else grid)
    below = [x for x in ns if x < n]
    return (n - below[-1]) / math.sqrt(12) if below else 0.0


def _first_n(d, n: float, paper: float, one_sided: bool, r=None, grid=None) -> Measure:
    """Rule 'first-n': the first n against the paper's ``paper`` with tol half a unit of
    its printed digit (5) and the grid sigma. Never reached by the last n L: the first n
    lies beyond L, which disagrees only when L itself is beyond ``paper`` by more than
    4 sigma + tol (the quick preset's L = 100 against 10 or 20); a run that stops short
    of that (tiny: L = 10 against 10) cannot tell: inconclusive."""
    if not np.isfinite(n):
        ns = sorted(set(d.cx("histogram_F")["n"]) if grid is None else grid)
        last = float(ns[-1])
        beyond = core.state(last - paper, _grid_sigma(d, last, grid), 5.0) == "disagrees"
        return Measure(verdict="disagrees" if beyond else "inconclusive",
                       shown=f"not reached by the last n = {last:g}")
    e = _grid_sigma(d, n, grid)
    judge = functools.partial(_first_n_at, paper=paper, one_sided=one_sided)
    return Measure(n, e, verdict=judge(n, e), judge=judge,
                   shown=f"n = {n:g} ± {e:.2g} (grid)" + (": " + core.l1_shown(r) if r else ""))


def _first_n_at(n: float, sigma: float, *, paper: float, one_sided: bool) -> str:
    """The 'first-n' verdict of ``n`` at ``sigma`` (the grid's, or the spread of the first
    n over the seed sets when larger): tol 5, half a unit of the paper's printed n."""
    return core.state(n - paper if one_sided else abs(n - paper), sigma, 5.0)


@claim("IV.27", "Fig. iter_pFq_16c", "small-F agreement of P(F) with the q-model",
       "on the order of 20 iterations", "check",
       "first n whose bottom P(F) over F < 0.5 is within the bootstrap noise (excess <= 2 sd) "
       "of the exact q-model law at the same Lx (Beta(2, 2Lx-2)); |n - 20| against tol 5 (half "
       "a unit of the printed 20) and the grid's sigma")
def iv_27_small_force_agreement(d):
    n, r = _first_within_noise(d, "F", _finite_cdf(d.lx_cx), lambda e: e[:-1] < 0.5 - 1e-9)
    return _first_n(d, n, 20.0, False, r)


@claim("IV.28", "Sec. IV.A.4, Fig. iter_pFq_16c", "P~(q) approaches the uniform target",
       "within the first ~10 iterations", "check",
       "first n whose bottom P~(q) is within the bootstrap noise (excess <= 2 sd) of the "
       "uniform density; n - 10 against tol 5 (half a unit of the printed 10) and the grid's "
       "sigma")
def iv_28_q_approaches_uniform(d):
    n, r = _first_within_noise(d, "q", _uniform_cdf)
    return _first_n(d, n, 10.0, True, r)


@claim("IV.29", "Sec. IV.A.4", "q-q nearest-neighbour correlations vanish", "after about 10 "
       "iterations", "check", "first n with |C~_0(1)| and |C~_2(0)| both within 2 sigma of 0; "
       "|n - 10| against tol 5 (half a unit of the printed 10) and the grid's sigma")
def iv_29_q_correlations_vanish(d):
    small = [c.set_index("n").eval("abs(C) <= 2 * C_err")
             for c in (d.cx_corr("q", 0, 1), d.cx_corr("q", 2, 0))]
    ok = small[0] & small[1]
    n = float(ok.index[ok.to_numpy()][0]) if ok.any() else math.nan
    return _first_n(d, n, 10.0, False, grid=list(ok.index))


@claim("IV.30", "Sec. IV.A.4, Fig. iter_cFq_16c", "in-plane force correlations still present "
       "after 100 iterations, much reduced", "C_0(1)(100) < 0, |C_0(1)(100)| < |C_0(1)(0)|/2",
       "check", "crossover, all rows: C_0(1)(last n) resolved below 0, and |C_0(1)(0)|/2 > "
       "|C_0(1)(last n)| with their errors")
def iv_30_in_plane_correlations_persist(d):
    a, b = d.cx_corr_at("F", 0, 1, 0), d.cx_corr_at("F", 0, 1)
    v = core.worst(core.effect(b["C"], b["C_err"], -1),
              core.greater(abs(a["C"]) / 2, a["C_err"] / 2, abs(b["C"]), b["C_err"]))
    return Measure(verdict=v, shown=f"{a['C']:.3f} (n=0) -> {b['C']:.3f} "
                                    f"(n={int(b['n'])})")


@claim("IV.31", "Fig. iter_cFq_16c", "vertical force correlation grows with iterations",
       "C_2(0) increases", "check", "C_2(0)(last n) - C_2(0)(0) resolved above 0")
def iv_31_vertical_correlation_grows(d):
    a, b = d.cx_corr_at("F", 2, 0, 0), d.cx_corr_at("F", 2, 0)
    v = core.effect(b["C"] - a["C"], float(np.hypot(a["C_err"], b["C_err"])), 1)
    return Measure(verdict=v, shown=f"{a['C']:.3f} -> {b['C']:.3f}")


def _power_fits(f, n_min: int) -> dict:
    """The exponent b of the fits of dS_N ∝ n^b from ``n_min``: {recipe: (value, error)}."""
    sel = f[(f["parameter"] == "b") & (f["n_min"] == n_min)]
    out = {}
    for _, r in sel.iterrows():
        m = str(r["method"])
        key = ("per-realization" if m.startswith("mean") else
               "unweighted" if "unweighted" in m else "weighted")
        out[key] = (float(r["value"]), float(r["error"]))
    return out


@claim("IV.32", "Sec. IV.A.4, Fig. iter_dS_16c", "power law dS_N ∝ n^alpha", "alpha = -1.68 ± "
       "0.02", "value", "'a fit that assumes the dependence is of the form dS_N ∝ n^alpha' to "
       "the curve of Fig. iter_dS: unweighted least squares of ln(mean dS_N) on ln n, n = "
       "1..100; sigma: the se of the per-realization exponents (the fit's own error treats "
       "correlated iterations as independent) combined with the paper's ± 0.02; tol 0.005 "
       "(half a unit of the last digit)", value=-1.68, tol=0.005,
       checked="the exponent depends on the fit range and weighting: the other recipes are in "
               "the notes, not chosen")
def iv_32_delta_s_n_exponent(d):
    f = d.cx("fits")
    fits = _power_fits(f, 1)
    if "unweighted" not in fits or "per-realization" not in fits:
        raise NotComparable("no unweighted or per-realization power-law fits (needs >= 2 "
                            "realizations)")
    v = fits["unweighted"][0]
    e = fits["per-realization"][1]
    sigma = exponent_sigma(e)
    alt = [f"{k} fit 1..100: {x:.3f} ({core.state(abs(x - (-1.68)), sigma, 0.005)})"
           for k, (x, _) in fits.items() if k != "unweighted"]
    ten = _power_fits(f, 10).get("unweighted")
    if ten:
        alt.append(f"unweighted fit 10..100: {ten[0]:.3f} "
                   f"({core.state(abs(ten[0] + 1.68), sigma, 0.005)})")
    return Measure(v, e, verdict=core.state(abs(v + 1.68), sigma, 0.005),
                   note=f"sigma with the paper's 0.02: {sigma:.3f}; other recipes (at that "
                        "sigma): " + "; ".join(alt))


#: The rows of this module, in the order of the paper.
CLAIMS = (iv_22_iterated_link_forces, iv_23_iterated_correlation_lx16,
          iv_24_iterated_correlation_lx128, iv_25_first_network_force_histogram,
          iv_26_first_network_q_correlations, iv_27_small_force_agreement,
          iv_28_q_approaches_uniform, iv_29_q_correlations_vanish,
          iv_30_in_plane_correlations_persist, iv_31_vertical_correlation_grows,
          iv_32_delta_s_n_exponent)

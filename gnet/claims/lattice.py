"""Claims of Secs. II, III.A and IV.A.1-2: elastic lattices and the q-model. The rows of
Secs. IV.A.3-4 (the iteration) are in :mod:`gnet.claims.iteration`; this module imports
them, so that ``gnet.claims.lattice.iv_32_delta_s_n_exponent`` still names row IV.32, and
its :data:`CLAIMS` lists them in the paper's order."""

from __future__ import annotations

import functools
import math

import numpy as np
import pandas as pd

from gnet import qmodel
from gnet.analysis import statistics
from gnet.analysis.statistics import mean_se
from gnet.claims.core import (
    Claim,
    Measure,
    NotComparable,
    claim,
    effect,
    greater,
    l1_measure,
    l1_shown,
    same,
    state,
    worst,
)
from gnet.claims.core import rank as core_rank
from gnet.claims.iteration import (  # the rows of Secs. IV.A.3-4
    iv_22_iterated_link_forces,
    iv_23_iterated_correlation_lx16,
    iv_24_iterated_correlation_lx128,
    iv_25_first_network_force_histogram,
    iv_26_first_network_q_correlations,
    iv_27_small_force_agreement,
    iv_28_q_approaches_uniform,
    iv_29_q_correlations_vanish,
    iv_30_in_plane_correlations_persist,
    iv_31_vertical_correlation_grows,
    iv_32_delta_s_n_exponent,
)

DISTS = ("uniform-kinv", "gaussian-kinv", "uniform-k", "gaussian-k")


def _summary_stat(d, dist: str, col: str, lx=None):
    s = d.el("summary", lx)
    return mean_se(s.loc[s["dist"] == dist, col])


def _fit(fits: pd.DataFrame, param, *, quantity="F", model, group="bulk", space="linear",
         **eq) -> tuple[float, float]:
    f = fits[(fits["quantity"] == quantity) & (fits["model"] == model)
             & (fits["parameter"] == param) & (fits["space"] == space)]
    if "group" in f.columns and group is not None:
        f = f[f["group"] == group]
    for k, v in eq.items():
        f = f[f[k] == v]
    if f.empty or not np.isfinite(f["value"].iloc[0]):
        raise NotComparable(f"fit {model} {param} ({space}) not available")
    return float(f["value"].iloc[0]), float(f["error"].iloc[0])


def _corr(c: pd.DataFrame, k, j, group="bulk", **eq) -> tuple[float, float]:
    sel = c[(c["k"] == k) & (c["j"] == j)]
    if group is not None and "group" in sel.columns:
        sel = sel[sel["group"] == group]
    for key, v in eq.items():
        sel = sel[sel[key] == v]
    if sel.empty:
        raise NotComparable(f"C_{k}({j}) not in the table")
    return float(sel["C"].iloc[0]), float(sel["C_err"].iloc[0])


def _finite_cdf(lx: int):
    """The exact q-model law at width ``lx`` (:func:`gnet.qmodel.finite_cdf`) as a CDF of F."""
    return functools.partial(qmodel.finite_cdf, lx=lx)


# ---------------------------------------------------------------------- Sec. II
def _worst_of(vals: dict, paper: float, tol: float):
    """The key of ``vals`` (key -> (value, se)) whose verdict against ``paper`` is the least
    favourable (ties: the largest deviation), and every key's verdict."""
    vd = {k: state(abs(v - paper), e, tol) for k, (v, e) in vals.items()}
    k = max(vals, key=lambda x: (core_rank(vd[x]), abs(vals[x][0] - paper)))
    return k, vd


@claim("II.1", "Sec. II", "delta S_N in the elastic limit", "≈ 0.2", "value",
       "mean dS_N (± se over realizations) of the elastic networks of each of the four "
       "distributions; the row shows the least favourable; tol 0.05 (\"≈ 0.2\": half a unit "
       "of its last digit)", value=0.2, tol=0.05,
       checked="Eq. 'deviation' implemented by gnet.analysis.strain_deviation (tested on exact "
               "cases); the paper does not say which distribution its 0.2 refers to")
def ii_1_delta_s_n_elastic(d):
    s = d.el("summary")
    vals = {k: mean_se(e["delta_S_N"]) for k, e in s.groupby("dist")}
    k, vd = _worst_of(vals, 0.2, 0.05)
    per = ", ".join(f"{x}: {v:.3f} ± {e:.1g} ({vd[x]})" for x, (v, e) in vals.items())
    try:
        r = d.cx_at(0)
        alt = (f"; other recipe, the n = 0 network of the iteration: {r['dS_N']:.3f} ± "
               f"{r['dS_N_err']:.1g} ({state(abs(r['dS_N'] - 0.2), r['dS_N_err'], 0.05)})")
    except NotComparable:
        alt = ""
    return Measure(*vals[k], note=f"shown: {k}; by distribution: {per}{alt}")


@claim("II.2", "Sec. II, Eq. q_Rvals", "delta S_N of the q-model", "0", "identity",
       "the uniform-q q-model's springs k = qF/dY, (1-q)F/dY (gnet.qmodel.spring_constants) "
       "solved as an elastic network (gnet.laplacian.solve, top row at (Ly-1) dY, bottom at "
       "0); dS_N of the solved displacements, mean ± se over realizations; tol 1e-9 "
       "(round-off)", value=0.0, tol=1e-9)
def ii_2_delta_s_n_qmodel(d):
    s = d.qm("solved", "uniform")
    v, e = mean_se(s["dS_N"])
    return Measure(v, 0.0 if not np.isfinite(e) else e,
                   note=f"{len(s)} solved networks; largest |f_solved - f_qmodel| = "
                        f"{s['df_max'].max():.1e}")


# ---------------------------------------------------------------------- Sec. III.A
def _setup(ok: bool, shown: str) -> Measure:
    return Measure(holds=bool(ok), shown=shown)


@claim("III.1", "Sec. III.A", "lattice height", "Ly = 500", "setup", "preset ly")
def iii_1_lattice_height(d):
    return _setup(d.preset.ly == 500, f"Ly = {d.preset.ly}")


@claim("III.2", "Sec. III.A", "elastic ensembles", "Lx = 16: 50, Lx = 128: 25 realizations",
       "setup", "preset elastic")
def iii_2_elastic_ensembles(d):
    return _setup(tuple(map(tuple, d.preset.elastic)) == ((16, 50), (128, 25)),
                  ", ".join(f"Lx = {a}: {b}" for a, b in d.preset.elastic))


@claim("III.3", "Sec. III.A", "iterated ensembles", "Lx = 16: 50, Lx = 128: 10 realizations, "
       "100 iterations", "setup", "preset crossover, n_iter")
def iii_3_iterated_ensembles(d):
    ok = tuple(map(tuple, d.preset.crossover)) == ((16, 50), (128, 10)) and d.preset.n_iter == 100
    return _setup(ok, ", ".join(f"Lx = {a}: {b}" for a, b in d.preset.crossover)
                  + f", {d.preset.n_iter} iterations")


@claim("III.4", "Sec. III.A", "spring-constant distributions",
       "uniform k^-1 in (0,1); gaussian k^-1, mean 1, sd 0.5; uniform k in (0,1); gaussian k, "
       "mean 1, sd 0.5", "input",
       "gnet.lattice.DISTRIBUTIONS (draw_springs redraws non-positive gaussian values)")
def iii_4_spring_distributions(d):
    from gnet import lattice

    return Measure(holds=set(lattice.DISTRIBUTIONS) == set(DISTS),
                   shown=", ".join(lattice.DISTRIBUTIONS))


@claim("III.5", "Sec. III.A", "target q of the q-model and of the iteration",
       "uniform in (0, 1)", "input",
       "realized q of the uniform-q q-model (gnet.qmodel.draw_q, which the iteration also "
       "uses): mean and sd per realization, mean ± se; used when both are within 4 se of "
       "the uniform law's 1/2 and 1/sqrt(12)")
def iii_5_target_q(d):
    s = d.qm("summary", "uniform")
    m, me = mean_se(s["mean_q"])
    v, ve = mean_se(s["sigma_q"])
    ok = worst(state(abs(m - 0.5), me), state(abs(v - 12 ** -0.5), ve))
    return Measure(verdict="agrees" if ok != "disagrees" else "disagrees",
                   shown=f"mean q = {m:.4f} ± {me:.1g}, sd = {v:.4f} ± {ve:.1g} "
                         f"(uniform: 0.5, {12 ** -0.5:.4f})")


@claim("III.6", "Sec. III.A", "normalization of the correlations", "C_0(0) = 1, C~_0(0) = 1",
       "input", "C_0(0) and C~_0(0) of the elastic tables (every distribution and group); "
       "the estimator (gnet.analysis.correlations) divides by the variance, so they are 1 "
       "by definition")
def iii_6_correlation_normalization(d):
    c = pd.concat([d.el("correlation_F"), d.el("correlation_q")])
    c = c[(c["k"] == 0) & (c["j"] == 0)]
    lo, hi = float(c["C"].min()), float(c["C"].max())
    return Measure(holds=bool(abs(lo - 1) < 1e-9 and abs(hi - 1) < 1e-9),
                   shown=f"C_0(0) in [{lo:.12g}, {hi:.12g}]")


@claim("III.7", "Fig. scalar_cF_128c", "bulk layer grouping", "layers 201-300", "input",
       "gnet.analysis.histograms.layer_groups(500)['bulk'] (0-based half-open)")
def iii_7_bulk_layers(d):
    from gnet.analysis.histograms import layer_groups

    g = layer_groups(500)
    return Measure(holds=g["bulk"] == (200, 300) and g["top"] == (0, 100)
                   and g["bottom"] == (400, 500),
                   shown=f"rows {g['bulk'][0] + 1}-{g['bulk'][1]} (1-based)")


# ---------------------------------------------------------------------- Sec. IV.A.1
@claim("IV.1", "Sec. IV.A.1", "q-model force histogram at the preset's width",
       "P(F) = 4F e^{-2F} (its Lx -> inf law)", "identity",
       "L1 distance of the uniform-q q-model P(F) (bottom layers 401-500, stationary: depth "
       ">> Lx^2) to the exact finite-Lx law F/Lx ~ Beta(2, 2Lx-2) (gnet.qmodel.finite_cdf); "
       "agrees when the excess over the bootstrap noise is within 2 sd",
       checked="the Lx -> inf law 4F e^{-2F} is row IV.1inf; at finite Lx the q-model cannot "
               "give it")
def iv_1_qmodel_force_histogram(d):
    c, edges = d.counts("qmodel", "F", "bottom", q_dist="uniform", lx=d.lx_qm)
    r = statistics.l1_test(c, edges, reference=_finite_cdf(d.lx_qm))
    return l1_measure(r, shown=f"Lx = {d.lx_qm}: " + l1_shown(r))


@claim("IV.1inf", "Sec. IV.A.1", "q-model force histogram against the Lx -> inf law",
       "P(F) = 4F e^{-2F}", "check",
       "L1 distance of the same P(F) to 4F e^{-2F}, against the same bootstrap noise",
       checked="the exact law at width Lx is Beta(2, 2Lx-2) (variance (Lx-1)/(2Lx+1), 0.455 "
               "at Lx = 16), not 4F e^{-2F} (variance 1/2): a finite-width q-model "
               "disagrees with the infinite-width law by construction once the ensemble "
               "resolves the difference, however deep")
def iv_1inf_qmodel_force_histogram_limit(d):
    c, edges = d.counts("qmodel", "F", "bottom", q_dist="uniform", lx=d.lx_qm)
    r = statistics.l1_test(c, edges, reference=qmodel.cdf)
    return l1_measure(r)


def _finite_variance(d) -> float:
    """(Lx-1)/(2Lx+1) at the preset's q-model width (:func:`gnet.qmodel.finite_variance`)."""
    return qmodel.finite_variance(d.lx_qm)


@claim("IV.1var", "Sec. IV.A.1", "variance of the q-model P(F) at the preset's width",
       "(Lx-1)/(2Lx+1) (exact; 1/2 as Lx -> inf)", "identity",
       "var F over the bottom layers 401-500 per realization, mean ± se, against the exact "
       "finite-Lx value (the paper's 4F e^{-2F} has variance 1/2)", value=None,
       exact=_finite_variance)
def iv_1var_qmodel_force_variance(d):
    m = d.qm("moments", "uniform")
    m = m[m["group"] == "bottom"]
    v, e = mean_se(m["var_F"])
    exact = _finite_variance(d)
    inf = (v - 0.5) / e if e > 0 else math.nan
    return Measure(v, e, note=f"Lx = {d.lx_qm}: exact {exact:.4f}; Lx -> inf value 0.5 is "
                              f"{inf:.1f} se away")


def _finite_correlation(d) -> float:
    """-1/(Lx-1) at the preset's q-model width (:func:`gnet.qmodel.finite_correlation`)."""
    return qmodel.finite_correlation(d.lx_qm)


def _qm_c01(d, q_dist):
    v, e = _corr(d.qm("correlation_F", q_dist), 0, 1, group="bottom")
    return Measure(v, e, note=f"Lx = {d.lx_qm}: -1/(Lx-1) = {-1 / (d.lx_qm - 1):.4f} (exact, "
                              f"any P(q)); the Lx -> inf value 0 is "
                              f"{abs(v) / e:.1f} se away" if e > 0 else "")


@claim("IV.2", "Sec. IV.A.1, Appendix", "finite-size in-plane correlation of the q-model",
       "C_0(j≠0) = -1/(Lx-1)", "identity",
       "C_0(1) of the uniform-q q-model, bottom layers 401-500; paper value -1/(Lx-1) at the "
       "preset's Lx (exact for any q distribution)", exact=_finite_correlation)
def iv_2_qmodel_in_plane_correlation(d):
    return _qm_c01(d, "uniform")


@claim("IV.3", "Appendix", "the finite-size correlation does not depend on P(F)",
       "C_0(j≠0) = -1/(Lx-1) for any P", "identity",
       "C_0(1) of the gaussian-q q-model (another P(F)), bottom layers",
       exact=_finite_correlation)
def iv_3_correlation_independent_of_p(d):
    return _qm_c01(d, "gaussian")


# ---------------------------------------------------------------------- Sec. IV.A.2
def _var_by_dist(d):
    s = d.el("summary")
    return {k: mean_se(e["var_F"]) for k, e in s.groupby("dist")}


@claim("IV.4", "Sec. IV.A.2, Fig. scalar_pF_128c", "elastic P(F) narrower than the q-model's",
       "var F < 1/2 (the variance of 4F e^{-2F})", "identity",
       "largest var F over the four distributions (summary, all nodes, mean ± se) < 1/2",
       checked="a check, not a result: var F of these networks is 0.05-0.12 against the "
               "bound 1/2, a margin no ensemble noise reaches")
def iv_4_elastic_narrower_than_qmodel(d):
    v = _var_by_dist(d)
    k = max(v, key=lambda x: v[x][0])
    return Measure(v[k][0], v[k][1], verdict=state(v[k][0] - 0.5, v[k][1]),
                   note=", ".join(f"{a}: {b[0]:.3f}" for a, b in v.items()))


def _boot(d, dist, quantity, fit, params, **kw):
    """The bootstrap (value, error) of each of ``params`` of ``fit`` to the bulk histogram of
    ``dist`` (:func:`gnet.analysis.statistics.bootstrap_fit`), computed once per Data."""
    key = ("boot", dist, quantity, fit.__name__, tuple(params), tuple(sorted(kw.items())))

    def compute():
        c, edges = d.counts("elastic", quantity, "bulk", dist=dist, lx=d.lx_el)
        v, e = statistics.bootstrap_fit(c, edges, fit, tuple(params), group="bulk",
                                        quantity=quantity, **kw)
        return {p: (float(a), float(b)) for p, a, b in zip(params, v, e)}

    return d.memo(key, compute)


def _alternative(d, dist, model, parameter, paper, sigma) -> str:
    """The weighted linear-space fit of the fits table: value and the verdict it would
    give at the declared recipe's sigma and the rows' tol 0.005 (reported, never chosen)."""
    try:
        w, _ = _fit(d.el("fits"), parameter, model=model, space="linear", dist=dist)
    except NotComparable:
        return ""
    return (f"other recipe, weighted linear-space fit: {w:.3f} "
            f"({state(abs(w - paper), sigma, 0.005)} at the declared sigma)")


def _gamma_fit(d, dist: str, parameter: str, paper: float) -> Measure:
    """IV.5: ``parameter`` (A or B) of the unweighted log-space gamma fit to the bulk P(F)
    of ``dist``, with its bootstrap error; the weighted linear-space fit in the note."""
    from gnet.analysis.fits import fit_gamma

    v, e = _boot(d, dist, "F", fit_gamma, ("A", "B"), space="log")[parameter]
    return Measure(v, e, note=f"Lx = {d.lx_el}, bulk; error: bootstrap over realizations; "
                              + _alternative(d, dist, "gamma", parameter, paper, e))


def _gamma_fit_row(dist: str, parameter: str, paper_value: float) -> Claim:
    return claim(f"IV.5{dist[0]}{parameter}", "Fig. scalar_pF_128c",
                 f"gamma fit P(F) ∝ F^A e^(-BF), {dist}: {parameter}", f"{paper_value:.2f}",
                 "value", "caption: 'We fit the functional form P(F) ∝ F^A e^{-BF}' (no "
                 "weighting stated): fit_gamma, bulk layers, unweighted in log space where the "
                 "form is linear in A and B; tol 0.005 (half a unit of the last digit)",
                 value=paper_value, tol=0.005,
                 checked="A, B depend strongly on the fit weighting and range (both fit "
                         "spaces are in the fits table)")(
        functools.partial(_gamma_fit, dist=dist, parameter=parameter, paper=paper_value))


iv_5u_gamma_a = _gamma_fit_row("uniform-kinv", "A", 6.67)
iv_5u_gamma_b = _gamma_fit_row("uniform-kinv", "B", 7.95)
iv_5g_gamma_a = _gamma_fit_row("gaussian-kinv", "A", 14.70)
iv_5g_gamma_b = _gamma_fit_row("gaussian-kinv", "B", 16.21)


def _gaussian_fit(d, dist: str, paper: float) -> Measure:
    """IV.6: S of the unweighted log-space gaussian fit centred at 1 to the bulk P(F) of
    ``dist``, with its bootstrap error; the weighted linear-space fit in the note."""
    from gnet.analysis.fits import fit_gaussian

    v, e = _boot(d, dist, "F", fit_gaussian, ("S",), center=1.0, space="log")["S"]
    return Measure(v, e, note=f"Lx = {d.lx_el}, bulk; error: bootstrap over realizations; "
                              + _alternative(d, dist, "gaussian", "S", paper, e))


def _gaussian_fit_row(dist: str, paper_value: float) -> Claim:
    return claim(f"IV.6{dist[0]}", "Fig. scalar_pF_128c",
                 f"gaussian fit e^(-(F-1)^2/S^2), {dist}: S", f"{paper_value:.2f}", "value",
                 "caption: 'we fit P(F) ∝ e^{(F-1)^2/S^2}' (no weighting stated): "
                 "fit_gaussian centred at 1, bulk, unweighted in log space where the form is "
                 "linear in 1/S^2; tol 0.005",
                 value=paper_value, tol=0.005)(
        functools.partial(_gaussian_fit, dist=dist, paper=paper_value))


iv_6u_gaussian_s = _gaussian_fit_row("uniform-k", 0.47)
iv_6g_gaussian_s = _gaussian_fit_row("gaussian-k", 0.32)


def _chi2_gap(h) -> float:
    """chi^2/dof of the gaussian fit minus that of the gamma fit (both in log space)."""
    from gnet.analysis.fits import fit_gamma, fit_gaussian

    ga = fit_gamma(h, space="log")["chi2_dof"].iloc[0]
    gs = fit_gaussian(h, center=1.0, space="log")["chi2_dof"].iloc[0]
    return float(gs - ga)


@claim("IV.7", "Sec. IV.A.2", "random k^-1 P(F) have an exponential tail (gamma form), random k "
       "roughly gaussian", "qualitative", "check",
       "for both k^-1 distributions, chi^2/dof of the gaussian fit minus that of the gamma fit "
       "(bulk, both unweighted in log space) resolved above 0, its error a bootstrap over "
       "realizations; the k rows are shown for the contrast")
def iv_7_tail_shapes(d):
    out, vs = [], []
    for k in DISTS:
        c, edges = d.counts("elastic", "F", "bulk", dist=k, lx=d.lx_el)
        if k.endswith("kinv"):  # the claim; the k rows (no error) for the contrast
            v, e = statistics.bootstrap_value(c, edges, _chi2_gap, group="bulk", quantity="F")
            vs.append(effect(v, e, sign=1))
            out.append(f"{k}: {v:.3g} ± {e:.2g}")
        else:
            out.append(f"{k}: {_chi2_gap(statistics.frame(c, edges, group='bulk')):.3g}")
    return Measure(verdict=worst(*vs), shown="chi2/dof gauss - gamma: " + ", ".join(out))


@claim("IV.8", "Sec. IV.A.2", "gaussian distributions give narrower P(F) than uniform ones",
       "var F(gaussian) < var F(uniform), for k and k^-1", "check",
       "mean ± se of var F per distribution (summary)")
def iv_8_gaussian_narrower(d):
    v = _var_by_dist(d)
    vd = worst(greater(*v["uniform-k"], *v["gaussian-k"]),
               greater(*v["uniform-kinv"], *v["gaussian-kinv"]))
    return Measure(verdict=vd, shown=", ".join(f"{k}: {a:.3f}" for k, (a, _) in v.items()))


@claim("IV.9", "Sec. IV.A.2", "nearest-neighbour in-plane force anti-correlation",
       "C_0(1) ≈ -0.30 for all distributions", "value",
       "mean of C_0(1) (bulk) over the four distributions; error: the largest per-distribution "
       "error; tol 0.005 (half a unit of the printed 0.30)", value=-0.30, tol=0.005)
def iv_9_nearest_neighbour_correlation(d):
    c = d.el("correlation_F")
    vals = {k: _corr(c, 0, 1, dist=k) for k in DISTS}
    return Measure(float(np.mean([v for v, _ in vals.values()])),
                   float(np.nanmax([e for _, e in vals.values()])),
                   note=", ".join(f"{k}: {v:.3f}" for k, (v, _) in vals.items()))


@claim("IV.10", "Sec. IV.A.2", "C_0(j) decays within j <= 8", "|C_0(8)| ≈ 0", "check",
       "the lag 8 <= j <= Lx/2 whose |C_0(j)| (bulk, any distribution) is largest in units "
       "of its error: |C_0(j)| against 0 with tol 1/(Lx-1), the offset of the finite-width "
       "sum rule",
       checked="sum rule: the forces of a layer sum to Lx F̄, so sum_j dF_j = 0 in every row "
               "and sum_{j=0}^{Lx-1} C_0(j) = 0; the lags j != 0 average to -1/(Lx-1) (0.067 at "
               "Lx = 16), so a decayed C_0(j) cannot be told from 0 closer than 1/(Lx-1)")
def iv_10_correlation_decay(d):
    c = d.el("correlation_F")
    c = c[(c["group"] == "bulk") & (c["k"] == 0) & (c["j"] >= 8) & (c["j"] <= d.lx_el // 2)]
    if c.empty:
        raise NotComparable(f"Lx = {d.lx_el} has no lag j >= 8")
    i = (c["C"].abs() - 2 * c["C_err"]).idxmax()
    v, e = float(c.loc[i, "C"]), float(c.loc[i, "C_err"])
    tol = 1.0 / (d.lx_el - 1)
    return Measure(v, e, verdict=state(abs(v), e, tol),
                   note=f"j = {int(c.loc[i, 'j'])}, {c.loc[i, 'dist']}; tol 1/(Lx-1) = {tol:.4f}")


@claim("IV.11", "Sec. IV.A.2, Fig. scalar_cF_128c", "C_k(j) quantitatively indistinguishable "
       "for all distributions", "same C_0(1)", "check",
       "spread max - min of C_0(1) (bulk) over distributions, in units of its combined "
       "standard error: same when <= 2, different when > 4")
def iv_11_correlations_indistinguishable(d):
    c = d.el("correlation_F")
    vals = [_corr(c, 0, 1, dist=k) for k in DISTS]
    v = np.array([a for a, _ in vals])
    e = np.array([b for _, b in vals])
    spread = float(v.max() - v.min())
    comb = float(np.sqrt(e[v.argmax()] ** 2 + e[v.argmin()] ** 2))
    return Measure(spread, comb, verdict=same(spread / comb))


#: "peaked at q = 0.5" prints 0.5 with one decimal: the peak is at 0.5 within half a unit
#: of that digit (IV.12); the band's width also sets the peak finder's window.
Q_PEAK_TOL = 0.05
#: The support of the target q (uniform in (0, 1), row III.5): the rest of it is what the
#: density inside the band must exceed for P~(q) to be peaked (IV.12).
Q_SUPPORT = (0.0, 1.0)


def _q_peak(d, dist: str) -> tuple[dict, float]:
    """IV.12 for ``dist``: :func:`gnet.analysis.statistics.peak_test` of the bulk P~(q) and
    the sigma of its peak position (bootstrap over realizations, at least the bin's
    quantization width/sqrt(12))."""
    c, edges = d.counts("elastic", "q", "bulk", dist=dist, lx=d.lx_el)

    def test(h):
        return statistics.peak_test(h, at=0.5, tol=Q_PEAK_TOL, support=Q_SUPPORT)

    p = test(statistics.frame(c, edges, group="bulk", quantity="q"))
    _, e = statistics.bootstrap_value(c, edges, lambda h: test(h)["peak"], group="bulk",
                                      quantity="q")
    return p, max(np.nan_to_num(e), float(np.median(np.diff(edges))) / math.sqrt(12))


@claim("IV.12", "Sec. IV.A.2", "P~(q) peaked at q = 0.5", "maximum of P~(q) at 0.5", "check",
       "for every distribution (bulk P~(q)): the peak (largest running mean over a window "
       "as wide as the band 0.5 ± 0.05) at 0.5 with tol 0.05, half a unit of the printed "
       "0.5, its sigma a bootstrap over realizations; and the mean density in 0.5 ± 0.05 "
       "above that over the rest of the target's support (0, 1), resolved (beyond 4 sigma: "
       "agrees; within 2 sigma: disagrees); a flat P~(q) fails")
def iv_12_q_peak(d):
    out, vs = [], []
    for k in DISTS:
        p, e = _q_peak(d, k)
        vs.append(worst(state(abs(p["peak"] - 0.5), e, Q_PEAK_TOL),
                        effect(p["contrast"], p["contrast_err"], sign=1)))
        out.append(f"{k}: peak {p['peak']:.2f} ± {e:.2g}, contrast {p['contrast']:.2f} ± "
                   f"{p['contrast_err']:.2g}")
    s = d.el("summary").groupby("dist")["mean_q"].mean()
    return Measure(verdict=worst(*vs), shown="; ".join(out),
                   note="q̄ " + ", ".join(f"{k}: {v:.4f}" for k, v in s.items()))


def _sigma_q(d, dist: str, paper: float) -> Measure:
    """IV.13: the plain sd of q of ``dist`` (mean ± se over realizations, the text's
    'standard deviation'); the IQR-based width and the caption's gaussian-fit sigma in the
    note, with the verdicts they would give."""
    from gnet.analysis.fits import fit_gaussian

    s, se = _summary_stat(d, dist, "sigma_q")
    w, we = _summary_stat(d, dist, "sigma_q_iqr")
    c, edges = d.counts("elastic", "q", "bulk", dist=dist, lx=d.lx_el)
    g = fit_gaussian(statistics.frame(c, edges, group="bulk", quantity="q"), center=0.5,
                     space="log")
    v = float(g.loc[g["parameter"] == "sigma", "value"].iloc[0])
    alt = [f"IQR/1.349: {w:.3f} ± {we:.1g} ({state(abs(w - paper), we, 0.005)})",
           f"gaussian fit centred at 0.5 (bulk, log space): {v:.3f} "
           f"({state(abs(v - paper), se, 0.005)} at the declared sigma)"]
    return Measure(s, se, note=f"Lx = {d.lx_el}; other recipes: " + "; ".join(alt))


def _sigma_q_row(dist: str, paper_value: float) -> Claim:
    return claim(f"IV.13{dist}", "Sec. IV.A.2, Fig. scalar_pq_128c", f"width of P~(q), {dist}",
                 f"sigma_q ≈ {paper_value:.2f}", "value",
                 "the text's 'standard deviation sigma_q': the plain sd of q per realization "
                 "(all nodes), mean ± se over realizations; the text's assignment (the "
                 "caption swaps the gaussian values); tol 0.005",
                 value=paper_value, tol=0.005,
                 checked="the plain sd of q is pulled up by rare tensile-link outliers (q far "
                         "outside (0, 1)); the outlier-robust IQR width and the caption's "
                         "gaussian-fit sigma are in the notes, not chosen")(
        functools.partial(_sigma_q, dist=dist, paper=paper_value))


iv_13_sigma_q_gaussian_k = _sigma_q_row("gaussian-k", 0.16)
iv_13_sigma_q_gaussian_kinv = _sigma_q_row("gaussian-kinv", 0.15)
iv_13_sigma_q_uniform_k = _sigma_q_row("uniform-k", 0.25)
iv_13_sigma_q_uniform_kinv = _sigma_q_row("uniform-kinv", 0.21)


@claim("IV.14", "Sec. IV.A.2, Fig. scalar_cq_128c", "significant q-q correlations in all "
       "elastic networks", "C~_0(1) ≠ 0", "check", "C~_0(1) (bulk) resolved from 0 for every "
       "distribution")
def iv_14_q_correlations(d):
    c = d.el("correlation_q")
    vals = {k: _corr(c, 0, 1, dist=k) for k in DISTS}
    return Measure(verdict=worst(*(effect(v, e) for v, e in vals.values())),
                   shown=", ".join(f"{k}: {v:.3f} ± {e:.1g}" for k, (v, e) in vals.items()))


@claim("IV.15", "Fig. qm_no_correlation", "gaussian q of width", "sigma_q = 0.25", "input",
       "realized sd of q of the gaussian-q q-model (a normal of mean 1/2 truncated to (0, 1), "
       "its pre-truncation width chosen so that the truncated law has sd 0.25: "
       "gnet.paper.GAUSSIAN_Q_WIDTH); used when within 4 se + 0.005 of 0.25")
def iv_15_gaussian_q_width(d):
    v, e = mean_se(d.qm("summary", "gaussian")["sigma_q"])
    return Measure(verdict=state(abs(v - 0.25), e, 0.005) if np.isfinite(v) else None,
                   holds=None, shown=f"realized {v:.4f} ± {e:.1g} (q_width "
                                     f"{qmodel.GAUSSIAN_Q_WIDTH:.4f} before truncation)")


@claim("IV.16", "Fig. qm_no_correlation", "P~(q) of uniform-k elastic and gaussian-q q-model "
       "nearly identical", "same P~(q)", "check",
       "L1 distance of the bulk P~(q) of the uniform-k elastic networks and of the gaussian-q "
       "q-model (same Lx), against the distance two ensembles of these sizes from one "
       "distribution have (bootstrap over realizations)",
       checked="the gaussian q is matched in sd (0.25), not in shape: the elastic P~(q) has "
               "tails outside (0, 1) from tensile links, the truncated gaussian none")
def iv_16_same_q_distribution(d):
    a, edges = d.counts("elastic", "q", "bulk", dist="uniform-k", lx=d.lx_qm)
    b, _ = d.counts("qmodel", "q", "bulk", q_dist="gaussian", lx=d.lx_qm)
    r = statistics.l1_test(a, edges, b)
    sa, _ = _summary_stat(d, "uniform-k", "sigma_q_iqr", d.lx_qm)
    sb, _ = mean_se(d.qm("summary", "gaussian")["sigma_q_iqr"])
    return l1_measure(r, note=f"IQR-based widths {sa:.3f} (elastic) vs {sb:.3f} (q-model)")


@claim("IV.17", "Fig. qm_no_correlation", "but their P(F) differ markedly", "different P(F)",
       "check", "L1 distance of the bulk P(F) of the same two ensembles: its excess over the "
       "bootstrap noise resolved (> 4 sigma: agrees, within 2: disagrees)")
def iv_17_different_force_distribution(d):
    a, edges = d.counts("elastic", "F", "bulk", dist="uniform-k", lx=d.lx_qm)
    b, _ = d.counts("qmodel", "F", "bulk", q_dist="gaussian", lx=d.lx_qm)
    r = statistics.l1_test(a, edges, b)
    return l1_measure(r, differ=True)


@claim("IV.18", "Sec. IV.A.2, Fig. scalar_pF_128c", "no differences between edge and bulk "
       "layer groups", "same statistics", "check",
       "largest |C_0(1)(top or bottom) - C_0(1)(bulk)| in combined sigma, over distributions",
       checked="the top and bottom rows are fixed, so the edge groups can differ")
def iv_18_edge_and_bulk(d):
    c = d.el("correlation_F")
    z = 0.0
    for k in DISTS:
        b, be = _corr(c, 0, 1, "bulk", dist=k)
        for g in ("top", "bottom"):
            v, ve = _corr(c, 0, 1, g, dist=k)
            z = max(z, abs(v - b) / np.hypot(ve, be))
    return Measure(z, verdict=same(z), shown=f"{z:.1f} sigma")


@claim("IV.19", "Sec. IV.A.2", "Lx = 128 results equal Lx = 16 within errors", "same C_0(1)",
       "check", "largest |C_0(1)(128) - C_0(1)(16)| (bulk) in combined sigma over "
       "distributions")
def iv_19_width_independence(d):
    sizes = [lx for lx, _ in d.preset.elastic]
    if not {16, 128} <= set(sizes):
        raise NotComparable("needs both Lx = 16 and 128 (the full preset)")
    c16, c128 = d.el("correlation_F", 16), d.el("correlation_F", 128)
    z = max(abs(_corr(c16, 0, 1, dist=k)[0] - _corr(c128, 0, 1, dist=k)[0])
            / np.hypot(_corr(c16, 0, 1, dist=k)[1], _corr(c128, 0, 1, dist=k)[1])
            for k in DISTS)
    return Measure(z, verdict=same(z), shown=f"{z:.1f} sigma")


@claim("IV.20", "Sec. IV.A.2", "tensile branches", "< 1 %", "check",
       "largest tensile fraction of the links over distributions (mean ± se) < 0.01")
def iv_20_tensile_branches(d):
    s = d.el("summary")
    v = {k: mean_se(e["tensile_fraction"]) for k, e in s.groupby("dist")}
    k = max(v, key=lambda x: v[x][0])
    return Measure(v[k][0], v[k][1], verdict=state(v[k][0] - 0.01, v[k][1]),
                   note=", ".join(f"{a}: {100 * b[0]:.2f} %" for a, b in v.items()))


@claim("IV.21", "Sec. IV.A.2", "no node with a tensile net force", "0 nodes", "value",
       "nodes with F < 0, summed over all elastic realizations", value=0.0, tol=0.0,
       checked="F is the sum of the two link forces from above (gnet.node_forces); the few "
               "negative nodes are real solutions of the linear problem (KCL/KVL residuals at "
               "round-off), next to tensile links")
def iv_21_tensile_nodes(d):
    s = d.el("summary")
    per = s.groupby("dist")["negative_F_nodes"].sum()
    return Measure(float(per.sum()), 0.0, note=", ".join(f"{k}: {v}" for k, v in per.items())
                   + f" in {len(s)} networks of {int(s['n_nodes'].iloc[0])} nodes")


#: The rows of Secs. II, III.A and IV.A.1-2 (this module) and IV.A.3-4
#: (:mod:`gnet.claims.iteration`, importable from here too), in the order of the
#: paper.
CLAIMS = (ii_1_delta_s_n_elastic, ii_2_delta_s_n_qmodel, iii_1_lattice_height,
          iii_2_elastic_ensembles, iii_3_iterated_ensembles, iii_4_spring_distributions,
          iii_5_target_q, iii_6_correlation_normalization, iii_7_bulk_layers,
          iv_1_qmodel_force_histogram, iv_1inf_qmodel_force_histogram_limit,
          iv_1var_qmodel_force_variance, iv_2_qmodel_in_plane_correlation,
          iv_3_correlation_independent_of_p, iv_4_elastic_narrower_than_qmodel, iv_5u_gamma_a,
          iv_5u_gamma_b, iv_5g_gamma_a, iv_5g_gamma_b, iv_6u_gaussian_s, iv_6g_gaussian_s,
          iv_7_tail_shapes, iv_8_gaussian_narrower, iv_9_nearest_neighbour_correlation,
          iv_10_correlation_decay, iv_11_correlations_indistinguishable, iv_12_q_peak,
          iv_13_sigma_q_gaussian_k, iv_13_sigma_q_gaussian_kinv, iv_13_sigma_q_uniform_k,
          iv_13_sigma_q_uniform_kinv, iv_14_q_correlations, iv_15_gaussian_q_width,
          iv_16_same_q_distribution, iv_17_different_force_distribution, iv_18_edge_and_bulk,
          iv_19_width_independence, iv_20_tensile_branches, iv_21_tensile_nodes,
          iv_22_iterated_link_forces, iv_23_iterated_correlation_lx16,
          iv_24_iterated_correlation_lx128, iv_25_first_network_force_histogram,
          iv_26_first_network_q_correlations, iv_27_small_force_agreement,
          iv_28_q_approaches_uniform, iv_29_q_correlations_vanish,
          iv_30_in_plane_correlations_persist, iv_31_vertical_correlation_grows,
          iv_32_delta_s_n_exponent)

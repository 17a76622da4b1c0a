"""Claims of Sec. V: the n ↔ Π comparison of MD packings and iterated networks."""

from __future__ import annotations

import functools

import numpy as np

from gnet.claims import core
from gnet.claims.core import Claim, Measure, NotComparable, claim


# ---------------------------------------------------------------------- Sec. V
def _match(d, pi: float, n: int) -> Measure:
    """V.1: the L1 distance of the MD P(F) at Π/Π₀ = ``pi`` to the network P(F) at the
    paper's ``n``, minus that at the best-matching n, against their combined error (the
    2 sigma / 4 sigma rule: agrees when the paper's n cannot be told from the best)."""
    b = d.table("compare_best")
    r = b[b["Pi"] == pi]
    if r.empty:
        raise NotComparable(f"Pi/Pi0 = {pi:g} not among the preset's pressures")
    r = r.iloc[0]
    dist = d.table("compare_distances")
    dist = dist[(dist["Pi"] == pi) & (dist["metric"] == r["metric"])]
    at = dist[dist["n"] == n]
    if at.empty:
        raise NotComparable(f"iteration n = {n} not in the preset's grid")
    at = at.iloc[0]
    gap = float(at["distance"] - r["distance"])
    sigma = float(np.hypot(at["error"], r["error"])) if int(r["n"]) != n else 0.0
    return Measure(gap, sigma, verdict=core.state(gap, sigma),
                   shown=f"best n = {int(r['n'])} (1 sigma range {int(r['n_low'])}.."
                         f"{int(r['n_high'])}); L1(n = {n}) - L1(best) = {gap:.3f} ± "
                         f"{sigma:.2g}")


def _match_row(pi: float, n: int) -> Claim:
    return claim(f"V.1-{pi:g}", "Sec. V, Fig. hist_match", f"P(F) match of Pi/Pi0 = {pi:g}",
                 f"n = {n}", "check", "L1 distance of MD P(F) to the bottom-layer network "
                 "P(F) at the paper's n minus that at the best-matching n, against their "
                 "combined error (propagated from P_err): agrees within 2 sigma, disagrees "
                 "beyond 4", checked="the KS distance is in gnet.analysis.compare")(
        functools.partial(_match, pi=pi, n=n))


v_1_match_100 = _match_row(100.0, 0)
v_1_match_10 = _match_row(10.0, 10)
v_1_match_1 = _match_row(1.0, 100)


@claim("V.2", "Sec. V, Eq. scale, Fig. hist_match", "mapping Pi_eq(n)/Pi0 = c/n", "c = 100",
       "value", "fit_pressure_mapping of the best matches (weighted mean of ln(Pi n)); the "
       "verdict in ln c, whose error is symmetric (the interval c exp(∓sigma) is not)",
       value=100.0, tol=0.0)
def v_2_pressure_mapping(d):
    m = d.table("compare_mapping")
    r = m[(m["model"] == "c/n") & (m["parameter"] == "c")].iloc[0]
    free = m[(m["model"] == "c*n^b") & (m["parameter"] == "b")]
    c, lo, hi = float(r["value"]), float(r["low"]), float(r["high"])
    s_ln = float(np.log(hi / c))
    note = f"{int(r['pairs'])} pairs; sigma of ln c = {s_ln:.3f}"
    if not free.empty:
        note += f"; free power law b = {free['value'].iloc[0]:.2f} ± {free['error'].iloc[0]:.2f}"
    return Measure(c, float(r["error"]), verdict=core.state(abs(np.log(c / 100.0)), s_ln),
                   shown=f"{c:.3g} (interval {lo:.3g}..{hi:.3g})", note=note)


@claim("V.3", "Sec. V, Fig. hist_match", "scale factor of dS_N onto dS_MD at n = 10 ↔ 10 Pi0",
       "0.030", "value", "dS_MD(10 Pi0)/dS_N(10), error from both standard errors; tol 0.0005",
       value=0.030, tol=0.0005,
       checked="dS_MD = mean (|dr|/(a_i+a_j))^2 over force-bearing disc-disc contacts, dS_N by "
               "Eq. 'deviation'; the MD deformation at 10 Pi0 is larger than the paper's "
               "(see III.14), which raises s")
def v_3_deviation_scale(d):
    s = d.table("compare_scale_paper")
    r = s[s["scope"] == "pair"].iloc[0]
    note = ""
    if "compare_scale" in d.t:
        a = d.t["compare_scale"]
        a = a[a["scope"] == "all pairs"]
        if not a.empty:
            note = f"over the best-match pairs: {a['s'].iloc[0]:.3g} ± {a['s_err'].iloc[0]:.2g}"
    return Measure(float(r["s"]), float(r["s_err"]), note=note)


@claim("V.4", "Sec. V, Fig. hist_match(b)", "scaled dS_N agrees with dS_MD over the crossover",
       "reasonable agreement", "check",
       "at every MD pressure inside the networks' range of c/n, ln(s dS_N / dS_MD) (s dS_N "
       "log-log interpolated) against 0 with the combined relative errors of both",
       checked="dS_MD grows as (Pi/K)^2 for the linear law, s dS_N(c/n) as n^alpha = "
               "(Pi/c)^(-alpha); the two slopes differ unless alpha = -2, so the agreement "
               "holds near the matched pair only")
def v_4_scaled_deviation(d):
    dev = d.table("compare_deviation")
    md = dev[dev["system"] == "MD"]
    net = dev[(dev["system"] == "network") & np.isfinite(dev["Pi"])].sort_values("Pi")
    x, y = np.log(net["Pi"].to_numpy()), np.log(net["dS"].to_numpy())
    ey = (net["dS_err"] / net["dS"]).to_numpy()
    inside = md[(md["Pi"] >= net["Pi"].min()) & (md["Pi"] <= net["Pi"].max())]
    if inside.empty:
        raise NotComparable("no MD pressure inside the networks' equivalent range")
    xi = np.log(inside["Pi"].to_numpy())
    ln_ratio = np.interp(xi, x, y) - np.log(inside["dS"].to_numpy())
    sigma = np.hypot(np.interp(xi, x, ey), (inside["dS_err"] / inside["dS"]).to_numpy())
    vd = [core.state(abs(a), e) for a, e in zip(ln_ratio, sigma)]
    i = int(np.argmax(np.abs(ln_ratio) / np.where(sigma > 0, sigma, np.inf)))
    return Measure(float(ln_ratio[i]), float(sigma[i]), verdict=core.worst(*vd),
                   shown=f"largest |ln(s dS_N / dS_MD)| in sigma: {ln_ratio[i]:.2f} ± "
                         f"{sigma[i]:.2g} at {inside['Pi'].iloc[i]:g} Pi0, over "
                         f"{len(inside)} pressures")


def _cc(d, system, quantity, k, j):
    c = d.table("compare_correlations")
    c = c[(c["system"] == system) & (c["quantity"] == quantity) & (c["k"] == k)
          & (c["j"] == j)]
    return c.sort_values("Pi")


@claim("V.5", "Sec. V, Fig. correlation_comp(a)", "MD keeps its in-plane anti-correlation while "
       "the networks lose theirs", "MD C_0(1) constant, network |C_0(1)| decreases", "check",
       "MD C_0(1) at the lowest Pi resolved below 0, and network |C_0(1)| at the last n "
       "resolved below that at n = 0 (standard errors)")
def v_5_in_plane_correlations(d):
    m, n = _cc(d, "MD", "F", 0, 1), _cc(d, "network", "F", 0, 1)
    lo = m.iloc[0]  # sorted by Pi: the lowest pressure; networks: first = last n
    networks = core.greater(abs(n["C"].iloc[-1]), n["C_err"].iloc[-1], abs(n["C"].iloc[0]),
                       n["C_err"].iloc[0])
    judge = functools.partial(_v5_at, networks=networks)
    return Measure(float(lo["C"]), float(lo["C_err"]), judge=judge,
                   verdict=judge(float(lo["C"]), float(lo["C_err"])),
                   shown=f"MD {m['C'].iloc[-1]:.3f} -> {lo['C']:.3f} ± {lo['C_err']:.2g}; "
                         f"networks {n['C'].iloc[-1]:.3f} -> {n['C'].iloc[0]:.3f} (high -> "
                         "low Pi)")


def _v5_at(c: float, sigma: float, *, networks: str) -> str:
    """V.5 with the MD C_0(1) at the lowest Pi ``c`` at ``sigma`` (its se, or the spread
    over the seed sets when larger) and the networks' verdict ``networks``."""
    return core.worst(core.effect(c, sigma, -1), networks)


@claim("V.6", "Sec. V, Fig. correlation_comp(a)", "no strong vertical correlations in MD, strong "
       "in the networks near the granular limit", "C_2(0): MD small, networks large", "check",
       "C_2(0) of the networks at the last n resolved above the largest |C_2(0)| of MD "
       "(standard errors)")
def v_6_vertical_correlations(d):
    m, n = _cc(d, "MD", "F", 2, 0), _cc(d, "network", "F", 2, 0)
    i = int(m["C"].abs().to_numpy().argmax())
    vd = core.greater(n["C"].iloc[0], n["C_err"].iloc[0], abs(m["C"].iloc[i]), m["C_err"].iloc[i])
    return Measure(verdict=vd, shown=f"MD max |C_2(0)| {abs(m['C'].iloc[i]):.3f} ± "
                                     f"{m['C_err'].iloc[i]:.2g}; networks "
                                     f"{n['C'].iloc[0]:.3f} ± {n['C_err'].iloc[0]:.2g}")


@claim("V.7", "Sec. V, Fig. correlation_comp(b)", "MD q-q vertical correlation consistently "
       "negative", "C~_2(0) < 0 at all Pi", "check",
       "sign test over the MD pressures: k of m values of C~_2(0) below 0, the one-sided "
       "binomial p-value (null: random signs) as a normal deviate z; agrees z > 4, disagrees "
       "z <= 2")
def v_7_md_q_vertical(d):
    m = _cc(d, "MD", "q", 2, 0)
    c = m["C"].to_numpy()
    c = c[np.isfinite(c)]
    k = int((c < 0).sum())
    return Measure(float(k), verdict=core.sign_test(k, c.size),
                   shown=f"{k} of {c.size} negative (p = {core.sign_p(k, c.size):.1e}): "
                   + ", ".join(f"{p:g}: {v:.3f}" for p, v in zip(m["Pi"], m["C"])))


@claim("V.8", "Sec. V, Fig. correlation_comp(b)", "network C~_2(0): anti-correlated when "
       "elastic, uncorrelated near the granular limit", "C~_2(0)(0) < 0, ≈ 0 at large n", "check",
       "C~_2(0)(n = 0) resolved below 0 and C~_2(0)(last n) within 2 sigma of 0 (beyond 4: "
       "disagrees)")
def v_8_network_q_vertical(d):
    a, b = d.cx_corr_at("q", 2, 0, 0), d.cx_corr_at("q", 2, 0)
    vd = core.worst(core.effect(a["C"], a["C_err"], -1), core.state(abs(b["C"]), b["C_err"]))
    return Measure(verdict=vd, shown=f"{a['C']:.3f} -> {b['C']:.4f} ± {b['C_err']:.1g}")


@claim("V.9", "Sec. V", "Howell et al.: crossover for packing fractions", "0.77 <= gamma <= "
       "0.81", "external", "an experiment; gnet simulates no Couette cell")
def v_9_howell(d):
    raise NotComparable("experimental statement")


@claim("V.10", "Sec. V", "K1(r) of the MD below the experiment's error bars (Mueth et al.)",
       "smaller than error bars", "external",
       "gnet computes K1(r) (table md_linear_K1); the experiment's error bars are not in the "
       "paper")
def v_10_mueth_k1(d):
    k = d.md("K1")
    v = float(np.nanmax(np.abs(k["K1"] - 1)))
    raise NotComparable(f"experimental error bars not given; gnet's largest |K1 - 1| = {v:.2f}")


#: The rows of this module, in the order of the paper.
CLAIMS = (v_1_match_100, v_1_match_10, v_1_match_1, v_2_pressure_mapping, v_3_deviation_scale,
          v_4_scaled_deviation, v_5_in_plane_correlations, v_6_vertical_correlations,
          v_7_md_q_vertical, v_8_network_q_vertical, v_9_howell, v_10_mueth_k1)

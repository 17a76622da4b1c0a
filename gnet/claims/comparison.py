"""Claims of Sec. V: the n ↔ Π comparison of MD packings and iterated networks."""

from __future__ import annotations

import functools

import numpy as np

from gnet.claims.core import Claim, Measure, NotComparable, claim, effect, worst


# ---------------------------------------------------------------------- Sec. V
def _match(d, pi: float, n: int) -> Measure:
    """V.1: the best-matching iteration of the MD P(F) at Π/Π₀ = ``pi``, and whether the
    paper's ``n`` lies in the range indistinguishable from it."""
    b = d.table("compare_best")
    r = b[b["Pi"] == pi]
    if r.empty:
        raise NotComparable(f"Pi/Pi0 = {pi:g} not among the preset's pressures")
    r = r.iloc[0]
    grid = d.table("compare_best").attrs.get("n_grid") or sorted(
        set(d.table("compare_distances")["n"]))
    if n not in grid:
        raise NotComparable(f"iteration n = {n} not in the preset's grid")
    ok = r["n_low"] <= n <= r["n_high"]
    return Measure(float(r["n"]), holds=bool(ok),
                   shown=f"n = {int(r['n'])} (range {int(r['n_low'])}..{int(r['n_high'])})")


def _match_row(pi: float, n: int) -> Claim:
    return claim(f"V.1-{pi:g}", "Sec. V, Fig. hist_match", f"P(F) match of Pi/Pi0 = {pi:g}",
                 f"n = {n}", "check", "best L1 match of MD P(F) to the bottom-layer network "
                 "P(F); holds when the paper's n is within the range of n indistinguishable "
                 "from the best (1 sigma)", checked="L1 distance with propagated errors; the KS "
                 "distance is in gnet.analysis.compare")(functools.partial(_match, pi=pi, n=n))


v_1_match_100 = _match_row(100.0, 0)
v_1_match_10 = _match_row(10.0, 10)
v_1_match_1 = _match_row(1.0, 100)


@claim("V.2", "Sec. V, Eq. scale, Fig. hist_match", "mapping Pi_eq(n)/Pi0 = c/n", "c = 100",
       "value", "fit_pressure_mapping of the best matches (weighted mean of ln(Pi n))",
       value=100.0, tol=0.0)
def v_2_pressure_mapping(d):
    m = d.table("compare_mapping")
    r = m[(m["model"] == "c/n") & (m["parameter"] == "c")].iloc[0]
    free = m[(m["model"] == "c*n^b") & (m["parameter"] == "b")]
    note = f"{int(r['pairs'])} pairs"
    if not free.empty:
        note += f"; free power law b = {free['value'].iloc[0]:.2f} ± {free['error'].iloc[0]:.2f}"
    return Measure(float(r["value"]), float(r["error"]), note=note)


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
       "at every MD pressure inside the networks' range of c/n, s dS_N (log-log interpolated) "
       "and dS_MD within a factor 3",
       checked="dS_MD grows as (Pi/K)^2 for the linear law, s dS_N(c/n) as n^alpha = "
               "(Pi/c)^(-alpha); the two slopes differ unless alpha = -2, so the agreement "
               "holds near the matched pair only")
def v_4_scaled_deviation(d):
    dev = d.table("compare_deviation")
    md = dev[dev["system"] == "MD"]
    net = dev[(dev["system"] == "network") & np.isfinite(dev["Pi"])].sort_values("Pi")
    x, y = np.log(net["Pi"].to_numpy()), np.log(net["dS"].to_numpy())
    inside = md[(md["Pi"] >= net["Pi"].min()) & (md["Pi"] <= net["Pi"].max())]
    if inside.empty:
        raise NotComparable("no MD pressure inside the networks' equivalent range")
    ratio = np.exp(np.interp(np.log(inside["Pi"]), x, y)) / inside["dS"].to_numpy()
    worst = float(np.max(np.abs(np.log10(ratio))))
    return Measure(10 ** worst, holds=bool(worst <= np.log10(3)),
                   shown=f"largest factor {10 ** worst:.2f} over {len(inside)} pressures")


def _cc(d, system, quantity, k, j):
    c = d.table("compare_correlations")
    c = c[(c["system"] == system) & (c["quantity"] == quantity) & (c["k"] == k)
          & (c["j"] == j)]
    return c.sort_values("Pi")


@claim("V.5", "Sec. V, Fig. correlation_comp(a)", "MD keeps its in-plane anti-correlation while "
       "the networks lose theirs", "MD C_0(1) constant, network |C_0(1)| decreases", "check",
       "|C_0(1)| of MD at the lowest Pi >= half of that at the highest, and network |C_0(1)| at "
       "the last n < half of n = 0")
def v_5_in_plane_correlations(d):
    m, n = _cc(d, "MD", "F", 0, 1), _cc(d, "network", "F", 0, 1)
    ok_md = abs(m["C"].iloc[0]) >= 0.5 * abs(m["C"].iloc[-1])
    ok_n = abs(n["C"].iloc[0]) < 0.5 * abs(n["C"].iloc[-1])  # sorted by Pi: first = last n
    return Measure(holds=bool(ok_md and ok_n),
                   shown=f"MD {m['C'].iloc[-1]:.3f} -> {m['C'].iloc[0]:.3f}; networks "
                         f"{n['C'].iloc[-1]:.3f} -> {n['C'].iloc[0]:.3f} (high -> low Pi)")


@claim("V.6", "Sec. V, Fig. correlation_comp(a)", "no strong vertical correlations in MD, strong "
       "in the networks near the granular limit", "C_2(0): MD small, networks large", "check",
       "largest |C_2(0)| of MD < C_2(0) of the networks at the last n")
def v_6_vertical_correlations(d):
    m, n = _cc(d, "MD", "F", 2, 0), _cc(d, "network", "F", 2, 0)
    return Measure(holds=bool(m["C"].abs().max() < n["C"].iloc[0]),
                   shown=f"MD max |C_2(0)| {m['C'].abs().max():.3f}; networks "
                         f"{n['C'].iloc[0]:.3f}")


@claim("V.7", "Sec. V, Fig. correlation_comp(b)", "MD q-q vertical correlation consistently "
       "negative", "C~_2(0) < 0 at all Pi", "check", "C~_2(0) < 0 at every MD pressure")
def v_7_md_q_vertical(d):
    m = _cc(d, "MD", "q", 2, 0)
    return Measure(holds=bool((m["C"] < 0).all()),
                   shown=", ".join(f"{p:g}: {v:.3f}" for p, v in zip(m["Pi"], m["C"])))


@claim("V.8", "Sec. V, Fig. correlation_comp(b)", "network C~_2(0): anti-correlated when "
       "elastic, uncorrelated near the granular limit", "C~_2(0)(0) < 0, ≈ 0 at large n", "check",
       "C~_2(0)(n = 0) resolved below 0 and |C~_2(0)(last n)| <= max(2 sigma, 0.01)")
def v_8_network_q_vertical(d):
    a, b = d.cx_corr_at("q", 2, 0, 0), d.cx_corr_at("q", 2, 0)
    small = abs(b["C"]) <= max(2 * b["C_err"], 0.01)
    vd = worst(effect(a["C"], a["C_err"], -1), "agrees" if small else "disagrees")
    return Measure(verdict=vd, shown=f"{a['C']:.3f} -> {b['C']:.4f}")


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

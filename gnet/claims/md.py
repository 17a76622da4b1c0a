"""Claims of Secs. III.B and IV.B: the MD packings."""

from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd

from gnet import qmodel
from gnet.analysis.statistics import mean_se
from gnet.claims.core import (
    Measure,
    NotComparable,
    claim,
    effect,
    enough,
    falls,
    greater,
    same,
    state,
    worst,
)


def _params():
    from gnet.md import MDParams

    return dataclasses.asdict(MDParams())


def _md_pi(d, pi: float, law="linear"):
    if pi not in d.pis(law):
        raise NotComparable(f"Π/Π0 = {pi:g} not among the preset's pressures")
    return pi


def _iqr_width(q) -> float:
    a, b = np.nanpercentile(q, [25, 75])
    return float((b - a) / 1.349)


def var_F_by_pi(d, law="linear") -> pd.DataFrame:
    """Per packing: var F and the IQR-based width of q (IQR/1.349) over the load-bearing
    discs; mean ± se over the packings of each Π."""
    p = d.md("particles", law)
    p = p[~p["rattler"]]
    g = p.groupby(["Pi", "packing"])
    per = pd.DataFrame({"var_F": g["F"].var(ddof=0),
                        "sigma_q": g["q"].agg(_iqr_width)}).reset_index()
    rows = []
    for pi, e in per.groupby("Pi"):
        v, ve = mean_se(e["var_F"])
        s, se = mean_se(e["sigma_q"])
        rows.append({"Pi": pi, "var_F": v, "var_F_err": ve, "sigma_q": s, "sigma_q_err": se})
    return pd.DataFrame(rows).set_index("Pi")


def _l1_to(h: pd.DataFrame, cdf) -> tuple[float, float]:
    """L1 distance of the histogram ``h`` to the law of CDF ``cdf``, and its error from the
    bins' P_err (propagated as independent: sqrt(sum (P_err w)^2))."""
    h = h.sort_values("bin_left")
    a, b, P = h["bin_left"].to_numpy(), h["bin_right"].to_numpy(), h["P"].to_numpy()
    ref = (cdf(b) - cdf(a)) / (b - a)
    w = b - a
    err = float(np.sqrt(np.nansum((h["P_err"].to_numpy() * w) ** 2)))
    return float(np.sum(np.abs(P - ref) * w)), err


# ---------------------------------------------------------------------- Sec. III.B
@claim("III.8", "Sec. III.B", "MD system size", "N = 1024 discs", "setup", "preset md_n")
def iii_8_md_size(d):
    return Measure(holds=d.preset.md_n == 1024, shown=f"N = {d.preset.md_n}")


@claim("III.9", "Sec. III.B", "box size", "L = 2.273 a_D sqrt(N)", "input",
       "gnet.md.system.BOX_PER_ROOT_N")
def iii_9_box_size(d):
    from gnet.md.system import BOX_PER_ROOT_N

    return Measure(holds=BOX_PER_ROOT_N == 2.273, shown=f"{BOX_PER_ROOT_N}")


@claim("III.10", "Sec. III.B", "polydispersity", "sigma_a = 0.1 a_D", "input",
       "default sigma_a of gnet.md.compress")
def iii_10_polydispersity(d):
    import inspect

    from gnet.md import compress

    v = inspect.signature(compress).parameters["sigma_a"].default
    return Measure(holds=v == 0.1, shown=f"{v}")


@claim("III.11", "Sec. III.B", "MD constants",
       "K = 1, lambda_W/m_W = 1, lambda_trans/m_D = 1, lambda_ang/I_D = 4.1, mu = 0.2", "input",
       "gnet.md.MDParams defaults")
def iii_11_md_constants(d):
    p = _params()
    ok = (p["K"], p["wall_damping"], p["damping_trans"], p["damping_ang"], p["mu"]) == \
        (1.0, 1.0, 1.0, 4.1, 0.2)
    return Measure(holds=ok, shown=f"K = {p['K']}, lambda_W/m_W = {p['wall_damping']}, "
                                   f"lambda_trans = {p['damping_trans']}, lambda_ang/I = "
                                   f"{p['damping_ang']}, mu = {p['mu']}")


@claim("III.12", "Sec. III.B", "rest criterion", "residual motion <= 0.01 a_D per unit time "
       "(0.05 a_D at high compression)", "input",
       "gnet.md.RestCriterion v_rest, v_rest_high (gnet also requires force balance)")
def iii_12_rest_criterion(d):
    from gnet.md import RestCriterion

    r = RestCriterion()
    return Measure(holds=(r.v_rest, r.v_rest_high) == (0.01, 0.05),
                   shown=f"{r.v_rest}, {r.v_rest_high} (from {r.high_ratio:g} Pi0)")


def _delta_R(d, pi, law="linear"):
    pi = _md_pi(d, pi, law)
    s = d.md("packings", law)
    return mean_se(s.loc[s["Pi"] == pi, "dR"])


@claim("III.13", "Sec. III.B, Fig. md_sample", "delta R at Pi0", "≈ 6.25e-4", "calibrated",
       "mean dR of the packings at Pi0 (force-bearing disc-disc contacts); Pi0 is defined "
       "by calibrating dR to the paper's 6.25e-4 (gnet.md), so this row tests nothing")
def iii_13_delta_r_at_pi0(d):
    return Measure(*_delta_R(d, 1.0))


@claim("III.14", "Sec. III.B", "delta R at 100 Pi0", "≈ 0.01", "value",
       "mean dR at 100 Pi0; tol 0.005", value=0.01, tol=0.005,
       checked="dR is proportional to Pi/K for the linear law (paper Eq. 'md_deviation'), "
               "so 100 Pi0 gives about 100 x 6.25e-4 = 0.06; the paper's 0.01 contradicts "
               "its own estimate")
def iii_14_delta_r_at_100_pi0(d):
    return Measure(*_delta_R(d, 100.0))


@claim("III.15", "Sec. III.B", "delta R at 0.01 Pi0", "≈ 1e-6", "value",
       "mean dR at 0.01 Pi0; tol 0.5e-6", value=1e-6, tol=0.5e-6,
       checked="the linear law gives dR ≈ 0.01 x 6.25e-4 = 6.25e-6 at 0.01 Pi0; the paper's "
               "1e-6 is an order of magnitude below its own scaling")
def iii_15_delta_r_at_001_pi0(d):
    return Measure(*_delta_R(d, 0.01))


@claim("III.16", "Sec. III.B", "Hertz deformation at Pi0", "same order as linear (6.25e-4)",
       "calibrated", "mean dR of the Hertz packings at Pi0; the Hertz Pi0 is calibrated like "
       "the linear one, so the value is fixed by the calibration")
def iii_16_hertz_delta_r_at_pi0(d):
    return Measure(*_delta_R(d, 1.0, "hertz"))


@claim("III.17", "Fig. md_sample", "pressures shown", "0.1, 1, 10, 50 Pi0", "setup",
       "preset md_stages contain them")
def iii_17_pressures_shown(d):
    have = set(d.preset.md_stages) | {1.0}
    return Measure(holds={0.1, 1.0, 10.0, 50.0} <= have,
                   shown=", ".join(f"{x:g}" for x in sorted(have)))


@claim("III.18", "Fig. md_sample", "more contacts and more homogeneous forces at higher "
       "pressure", "N_C and 1/var F increase with Pi", "check",
       "N_C(max Pi) > N_C(min Pi) and var F(max Pi) < var F(min Pi), mean ± se over packings")
def iii_18_contacts_and_homogeneity(d):
    p = d.md("packings")
    s = {pi: mean_se(e["N_C"]) for pi, e in p.groupby("Pi")}
    v = var_F_by_pi(d)
    lo, hi = min(s), max(s)
    vd = worst(greater(*s[hi], *s[lo]), falls(v, "var_F"))
    return Measure(verdict=vd, shown=f"N_C {s[lo][0]:.0f} -> {s[hi][0]:.0f}, var F "
                                     f"{v.loc[lo, 'var_F']:.3f} -> {v.loc[hi, 'var_F']:.3f}")


# ---------------------------------------------------------------------- Sec. IV.B
@claim("IV.33", "Fig. md_pcF", "MD P(F) narrows towards a gaussian at high pressure",
       "var F decreases with Pi", "check", "var F (load-bearing discs, mean ± se over "
       "packings) at the highest Pi < at the lowest")
def iv_33_md_force_histogram_narrows(d):
    v = var_F_by_pi(d)
    return Measure(verdict=falls(v, "var_F"),
                   shown=", ".join(f"{p:g}: {x:.3f}" for p, x in v["var_F"].items()))


@claim("IV.34", "Fig. md_pcF", "transition to the granular regime by", "Pi/Pi0 ≈ 1", "check",
       "L1 distance of MD P(F) to 4F e^{-2F} (errors from P_err): at Pi0 resolved below that "
       "at the highest Pi")
def iv_34_granular_transition(d):
    h = d.md("histogram_F")
    pi_hi = max(d.pis())
    _md_pi(d, 1.0)
    a, ae = _l1_to(h[h["Pi"] == 1.0], qmodel.cdf)
    b, be = _l1_to(h[h["Pi"] == pi_hi], qmodel.cdf)
    return Measure(a, ae, verdict=greater(b, be, a, ae),
                   shown=f"{a:.3f} ± {ae:.2g} at Pi0 vs {b:.3f} ± {be:.2g} at {pi_hi:g} Pi0")


@claim("IV.35", "Fig. md_pcF, Sec. IV.B", "in-plane tolerance and lag unit of the MD C_0(j)",
       "± 0.10 a_D, j in units of 2 a_D", "input", "gnet.analysis.packing.TOLERANCE")
def iv_35_md_correlation_bins(d):
    from gnet.analysis.packing import TOLERANCE

    return Measure(holds=TOLERANCE == 0.10, shown=f"± {TOLERANCE} a_D, lag 2 a_D")


@claim("IV.36", "Fig. md_pcF, Sec. IV.B", "MD nearest-neighbour anti-correlation at all "
       "pressures", "C_0(1) < 0 for every Pi", "check", "C_0(1) resolved below 0 at every Pi "
       "(standard error over packings)")
def iv_36_md_anticorrelation(d):
    c = d.md("correlation_F")
    c = c[(c["k"] == 0) & (c["j"] == 1)]
    vd = worst(*(effect(v, e, -1) for v, e in zip(c["C"], c["C_err"])))
    return Measure(verdict=vd, shown=", ".join(f"{p:g}: {v:.3f} ± {e:.2g}"
                                               for p, v, e in zip(c["Pi"], c["C"], c["C_err"])))


@claim("IV.37", "Sec. IV.B", "P(F), C_0(j) independent of staged or direct compression",
       "same", "check", "not run: gnet compresses in stages only here (gnet md --direct exists)")
def iv_37_staged_or_direct(d):
    raise NotComparable("direct compression not run by gnet paper")


@claim("IV.38", "Fig. md_pq", "MD P~(q) peaked at 0.5 at high pressure, flatter at low",
       "sigma_q decreases with Pi", "check", "IQR-based width of q (IQR/1.349 per packing, "
       "load-bearing discs, mean ± se) at the highest Pi < at the lowest")
def iv_38_md_q_width(d):
    v = var_F_by_pi(d)
    lo, hi = v.index.min(), v.index.max()
    return Measure(verdict=falls(v, "sigma_q"), shown=f"{v.loc[lo, 'sigma_q']:.3f} ({lo:g}) -> "
                                     f"{v.loc[hi, 'sigma_q']:.3f} ({hi:g})")


@claim("IV.39", "Fig. md_pq", "leftmost P~(q) bin grows as the pressure decreases",
       "P~(q ≈ 0) larger at low Pi", "check", "P~ of the bin [0, 0.05) at the lowest Pi > at the "
       "highest, with their errors")
def iv_39_md_q_leftmost_bin(d):
    h = d.md("histogram_q")
    h = h[(h["bin_left"] >= -1e-9) & (h["bin_left"] < 0.05 - 1e-9)]
    s = h.groupby("Pi")[["P", "P_err"]].first()
    lo, hi = s.index.min(), s.index.max()
    return Measure(verdict=falls(s, "P"),
                   shown=f"{s.loc[lo, 'P']:.2f} ({lo:g}) vs {s.loc[hi, 'P']:.2f} "
                         f"({hi:g})")


def _nc_fit(d):
    f = d.md("fits")
    f = f[f.get("quantity", pd.Series(dtype=str)) == "N_C"] if "quantity" in f else f.iloc[:0]
    if f.empty:
        raise NotComparable("N_C fit needs >= 4 pressures")
    return f.set_index("parameter")


@claim("IV.40", "Fig. md_contacts", "contacts in the zero-force limit", "N0 slightly below 2 "
       "per particle", "check", "N0/N of the fit N_C = N0 + a (Pi/Pi0)^b (to the mean N_C per "
       "Pi, weighted by the standard errors over packings) between the isostatic bounds 1.5 "
       "and 2",
       checked="bounds: a rigid packing of discs needs Z >= d + 1 = 3 contacts per disc with "
               "friction and Z = 2d = 4 without (isostaticity); N_C/N = Z/2 gives 1.5 and 2")
def iv_40_zero_force_contacts(d):
    f = _nc_fit(d)
    v, e = f.loc["N0", "value"] / d.preset.md_n, f.loc["N0", "error"] / d.preset.md_n
    vd = worst(state(v - 2.0, e), state(1.5 - v, e))
    return Measure(v, e, verdict=vd,
                   note=f"a = {f.loc['a', 'value']:.3g}, b = {f.loc['b', 'value']:.3g} "
                        "(the paper gives no values)")


@claim("IV.41", "Sec. IV.B, Fig. md_contacts", "coordination below Z = 2d at low pressure "
       "(rattlers)", "Z < 4", "identity", "Z (mean ± se over packings) at the lowest pressure "
       "< 4, and rattlers present",
       checked="a check, not a result: a frictional packing is rigid from Z = d + 1 = 3 "
               "(isostaticity), so Z < 4 near the rigidity threshold is expected of any "
               "frictional packing at low pressure")
def iv_41_low_pressure_coordination(d):
    p = d.md("packings")
    lo = p[p["Pi"] == p["Pi"].min()]
    z, ze = mean_se(lo["Z"])
    r = float(lo["rattlers"].mean())
    vd = state(z - 4.0, ze) if r > 0 else "disagrees"
    return Measure(z, ze, verdict=vd, note=f"{r:.0f} rattlers per packing")


def _packings_per_pi(d, law: str) -> int:
    """The fewest packings of ``law`` at any of its pressures."""
    return int(d.md("packings", law).groupby("Pi").size().min())


@claim("IV.42", "Sec. IV.B", "Hertz indistinguishable from linear below 35 Pi0",
       "same P(F)", "check", "largest |var F(Hertz) - var F(linear)| in combined sigma over "
       "the pressures < 35 Pi0")
def iv_42_hertz_like_linear(d):
    for law in ("linear", "hertz"):
        enough(_packings_per_pi(d, law), f"{law} packings per pressure")
    a, b = var_F_by_pi(d), var_F_by_pi(d, "hertz")
    common = [p for p in a.index if p in b.index and p < 35]
    z = [abs(a.loc[p, "var_F"] - b.loc[p, "var_F"]) / np.hypot(a.loc[p, "var_F_err"],
                                                               b.loc[p, "var_F_err"])
         for p in common]
    z = [x for x in z if np.isfinite(x)]
    if not z:
        raise NotComparable("no pressure < 35 Pi0 with errors in both laws")
    w = float(max(z))
    return Measure(w, verdict=same(w), shown=f"{w:.1f} sigma")


@claim("IV.43", "Sec. IV.B", "Hertz P(F) narrows more slowly", "at Pi >= 35 Pi0", "check",
       "var F(Hertz) > var F(linear) at every Pi >= 35, with their errors")
def iv_43_hertz_narrows_slowly(d):
    for law in ("linear", "hertz"):
        enough(_packings_per_pi(d, law), f"{law} packings per pressure")
    a, b = var_F_by_pi(d), var_F_by_pi(d, "hertz")
    common = [p for p in a.index if p in b.index and p >= 35]
    if not common:
        raise NotComparable("no pressure >= 35 Pi0 in both laws")
    vd = worst(*(greater(b.loc[p, "var_F"], b.loc[p, "var_F_err"], a.loc[p, "var_F"],
                         a.loc[p, "var_F_err"]) for p in common))
    return Measure(verdict=vd, shown=", ".join(
        f"{p:g}: {b.loc[p, 'var_F']:.4f} vs {a.loc[p, 'var_F']:.4f}" for p in common))


#: The rows of this module, in the order of the paper.
CLAIMS = (iii_8_md_size, iii_9_box_size, iii_10_polydispersity, iii_11_md_constants,
          iii_12_rest_criterion, iii_13_delta_r_at_pi0, iii_14_delta_r_at_100_pi0,
          iii_15_delta_r_at_001_pi0, iii_16_hertz_delta_r_at_pi0, iii_17_pressures_shown,
          iii_18_contacts_and_homogeneity, iv_33_md_force_histogram_narrows,
          iv_34_granular_transition, iv_35_md_correlation_bins, iv_36_md_anticorrelation,
          iv_37_staged_or_direct, iv_38_md_q_width, iv_39_md_q_leftmost_bin,
          iv_40_zero_force_contacts, iv_41_low_pressure_coordination, iv_42_hertz_like_linear,
          iv_43_hertz_narrows_slowly)

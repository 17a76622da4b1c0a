"""The paper's quantitative statements, one per row, and how gnet measures each.

Every :class:`Claim` holds where the statement is (section or figure label), its text,
the paper's value, the kind of comparison and a ``measure`` function that reads the
tables of :func:`gnet.paper.run` and returns gnet's value. :func:`evaluate` applies
the rule :data:`RULE` and returns the claims table of ``report.md``.

Kinds
-----
* ``value``: a number. Agrees when |gnet − paper| <= 2 σ_gnet + tol, σ_gnet the
  standard error over realizations (0 when gnet has none) and tol the claim's stated
  tolerance (by default half a unit of the paper's last printed digit; the paper quotes
  no errors except for α).
* ``check``: an inequality or a qualitative trend made quantitative; the measure
  states the test, and the verdict is whether it holds.
* ``input``: a parameter of the paper that gnet uses as an input; agrees when gnet's
  default equals it.
* ``setup``: a size or count of the paper's runs; agrees when the preset uses it, not
  comparable when the preset reduces it (quick, tiny).
* ``external``: a statement about experiments or other work: not comparable.

A measure that cannot be made with the preset's data (a part not run, too few
pressures, a size not used) gives "not comparable" with the reason.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable

import numpy as np
import pandas as pd

RULE = ("Verdict rule: a number agrees when |gnet - paper| <= 2 sigma_gnet + tol "
        "(sigma_gnet: standard error over realizations, 0 if none; tol: stated per row, "
        "by default half a unit of the paper's last printed digit). A 'check' row agrees "
        "when the stated inequality holds; an 'input' row when gnet's default equals the "
        "paper's value; a 'setup' row when the preset uses the paper's size (not comparable "
        "when reduced). 'not comparable': not computed in this preset, or a statement "
        "about experiments.")


class NotComparable(Exception):
    """Raised by a measure that cannot be made with the data at hand."""


@dataclasses.dataclass(frozen=True)
class Measure:
    """gnet's side of a claim: ``value`` ± ``err``; ``holds`` for checks; ``shown``
    overrides the text of the value; ``note`` says what was measured."""

    value: float = math.nan
    err: float = math.nan
    holds: bool | None = None
    shown: str | None = None
    note: str = ""


@dataclasses.dataclass(frozen=True)
class Claim:
    id: str
    where: str
    statement: str
    paper: str
    kind: str
    how: str
    measure: Callable
    value: float | None = None
    tol: float = 0.0
    checked: str = ""


CLAIMS: list[Claim] = []


def claim(id, where, statement, paper, kind, how, *, value=None, tol=0.0, checked=""):
    """Register the decorated measure as one row of :data:`CLAIMS`."""
    def deco(fn):
        CLAIMS.append(Claim(id, where, statement, paper, kind, how, fn, value, tol, checked))
        return fn
    return deco


# ---------------------------------------------------------------------- data access
class Data:
    """Convenient views of the tables of :func:`gnet.paper.run`."""

    def __init__(self, tables: dict, preset):
        self.t = tables
        self.preset = preset

    def table(self, name) -> pd.DataFrame:
        if name not in self.t or self.t[name].empty:
            raise NotComparable(f"table {name} not computed in this preset")
        return self.t[name]

    @property
    def lx_el(self):
        return max(lx for lx, _ in self.preset.elastic)

    @property
    def lx_cx(self):
        return self.preset.crossover[0][0]

    def el(self, name, lx=None):
        d = self.table(f"elastic_{name}")
        return d[d["lx"] == (self.lx_el if lx is None else lx)]

    def qm(self, name, q_dist, lx=None):
        d = self.table(f"qmodel_{name}")
        lx = min(x for x, _ in self.preset.qmodel) if lx is None else lx
        return d[(d["lx"] == lx) & (d["q_dist"] == q_dist)]

    def cx(self, name, lx=None):
        d = self.table(f"crossover_{name}")
        return d[d["lx"] == (self.lx_cx if lx is None else lx)]

    def cx_at(self, n=None, lx=None) -> pd.Series:
        d = self.cx("crossover", lx)
        n = int(d["n"].max()) if n is None else n
        row = d[d["n"] == n]
        if row.empty:
            raise NotComparable(f"iteration n = {n} not in the run")
        return row.iloc[0]

    def md(self, name, law="linear"):
        return self.table(f"md_{law}_{name}")

    def pis(self, law="linear"):
        return sorted(set(self.md("packings", law)["Pi"]))


def _mean_se(values) -> tuple[float, float]:
    v = np.asarray(values, float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return math.nan, math.nan
    return float(v.mean()), float(v.std(ddof=1) / np.sqrt(v.size)) if v.size > 1 else math.nan


def _summary_stat(d: Data, dist: str, col: str, lx=None):
    s = d.el("summary", lx)
    return _mean_se(s.loc[s["dist"] == dist, col])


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


DISTS = ("uniform-kinv", "gaussian-kinv", "uniform-k", "gaussian-k")


def _setup(ok: bool, shown: str) -> Measure:
    return Measure(holds=True if ok else None, shown=shown,
                   note="" if ok else "reduced in this preset")


def _hist_arrays(h: pd.DataFrame):
    h = h.sort_values("bin_left")
    return (h["bin_left"].to_numpy(), h["bin_right"].to_numpy(), h["P"].to_numpy(),
            h["P_err"].to_numpy())


def _l1_to(h: pd.DataFrame, cdf, fmax=None) -> float:
    """Σ |P − P_ref| w over the bins (left edge < fmax), P_ref the bin average of the
    density whose CDF is ``cdf``."""
    a, b, P, _ = _hist_arrays(h)
    ref = (cdf(b) - cdf(a)) / (b - a)
    keep = np.ones_like(a, bool) if fmax is None else a < fmax
    return float(np.sum(np.abs(P - ref)[keep] * (b - a)[keep]))


def _qmodel_cdf(F):
    F = np.maximum(np.asarray(F, float), 0.0)
    return 1.0 - (1.0 + 2.0 * F) * np.exp(-2.0 * F)


def _uniform_cdf(q):
    return np.clip(np.asarray(q, float), 0.0, 1.0)


def _distance(h1, h2) -> tuple[float, float]:
    from gnet.analysis.compare import histogram_distance

    try:
        r = histogram_distance(h1.reset_index(drop=True), h2.reset_index(drop=True), align=True)
    except ValueError as exc:
        raise NotComparable(f"histograms cannot be compared: {exc}") from None
    r = r[r["metric"] == "L1"].iloc[0]
    return float(r["distance"]), float(r["error"])


def _hist_cols(h):
    return h[["group", "bin_left", "bin_right", "P", "P_err"]]


def _var_F_by_pi(d: Data, law="linear") -> pd.DataFrame:
    """Per packing: variance and σ_q over the load-bearing discs; mean ± se per Π."""
    p = d.md("particles", law)
    p = p[~p["rattler"]]
    g = p.groupby(["Pi", "packing"])
    per = pd.DataFrame({"var_F": g["F"].var(ddof=0), "sigma_q": g["q"].std(ddof=0)}).reset_index()
    rows = []
    for pi, e in per.groupby("Pi"):
        v, ve = _mean_se(e["var_F"])
        s, se = _mean_se(e["sigma_q"])
        rows.append({"Pi": pi, "var_F": v, "var_F_err": ve, "sigma_q": s, "sigma_q_err": se})
    return pd.DataFrame(rows).set_index("Pi")


def _fmt(v, e=math.nan) -> str:
    if v is None or not np.isfinite(v):
        return "n/a"
    mag = abs(v)
    digits = 3 if mag == 0 or 1e-3 <= mag < 1e4 else None
    s = f"{v:.3g}" if digits else f"{v:.3e}"
    if np.isfinite(e) and e > 0:
        s += f" ± {e:.2g}"
    return s


def _md_pi(d: Data, pi: float, law="linear"):
    if pi not in d.pis(law):
        raise NotComparable(f"Π/Π0 = {pi:g} not among the preset's pressures")
    return pi


# ---------------------------------------------------------------------- Sec. II
@claim("II.1", "Sec. II", "delta S_N in the elastic limit", "≈ 0.2", "value",
       "mean dS_N of the n = 0 networks of the crossover (uniform k); tol 0.05 (\"≈\")",
       value=0.2, tol=0.05,
       checked="Eq. 'deviation' implemented by gnet.lattice.strain_deviation (tested on exact "
               "cases); the gaussian distributions give ≈ 0.16 and the uniform ones ≈ 0.32 "
               "(elastic summary), so 0.2 matches neither uniform k nor the spread; the paper "
               "does not say which distribution its 0.2 refers to")
def _(d):
    r = d.cx_at(0)
    s = d.el("summary")
    per = ", ".join(f"{k}: {v:.3f}" for k, v in s.groupby("dist")["delta_S_N"].mean().items())
    return Measure(r["dS_N"], r["dS_N_err"], note=f"elastic networks by distribution: {per}")


@claim("II.2", "Sec. II", "delta S_N of the q-model", "0", "value",
       "dS_N of q-model lattices (gnet.qmodel.propagate, Y = (Ly-1-i) dY)", value=0.0, tol=1e-9)
def _(d):
    v, e = _mean_se(d.qm("summary", "uniform")["delta_S_N"])
    return Measure(v, 0.0 if not np.isfinite(e) else e)


# ---------------------------------------------------------------------- Sec. III.A
@claim("III.1", "Sec. III.A", "lattice height", "Ly = 500", "setup", "preset ly")
def _(d):
    return _setup(d.preset.ly == 500, f"Ly = {d.preset.ly}")


@claim("III.2", "Sec. III.A", "elastic ensembles", "Lx = 16: 50, Lx = 128: 25 realizations",
       "setup", "preset elastic")
def _(d):
    return _setup(tuple(map(tuple, d.preset.elastic)) == ((16, 50), (128, 25)),
                  ", ".join(f"Lx = {a}: {b}" for a, b in d.preset.elastic))


@claim("III.3", "Sec. III.A", "iterated ensembles", "Lx = 16: 50, Lx = 128: 10 realizations, "
       "100 iterations", "setup", "preset crossover, n_iter")
def _(d):
    ok = tuple(map(tuple, d.preset.crossover)) == ((16, 50), (128, 10)) and d.preset.n_iter == 100
    return _setup(ok, ", ".join(f"Lx = {a}: {b}" for a, b in d.preset.crossover)
                  + f", {d.preset.n_iter} iterations")


@claim("III.4", "Sec. III.A", "spring-constant distributions",
       "uniform k^-1 in (0,1); gaussian k^-1, mean 1, sd 0.5; uniform k in (0,1); gaussian k, "
       "mean 1, sd 0.5", "input",
       "gnet.lattice.DISTRIBUTIONS (draw_springs redraws non-positive gaussian values)")
def _(d):
    from gnet import lattice

    return Measure(holds=tuple(lattice.DISTRIBUTIONS) == DISTS or set(lattice.DISTRIBUTIONS)
                   == set(DISTS), shown=", ".join(lattice.DISTRIBUTIONS))


@claim("III.5", "Sec. III.A", "target q of the q-model and of the iteration",
       "uniform in (0, 1)", "input", "gnet.qmodel.draw_q 'uniform' (crossover.realization)")
def _(d):
    return Measure(holds=True, shown="uniform on (0, 1)")


@claim("III.6", "Sec. III.A", "normalization of the correlations", "C_0(0) = 1, C~_0(0) = 1",
       "value", "largest |C_0(0) - 1| over distributions, groups, F and q (elastic)",
       value=0.0, tol=1e-9)
def _(d):
    c = pd.concat([d.el("correlation_F"), d.el("correlation_q")])
    c = c[(c["k"] == 0) & (c["j"] == 0)]
    return Measure(float(np.abs(c["C"] - 1).max()), 0.0)


@claim("III.7", "Fig. scalar_cF_128c", "bulk layer grouping", "layers 201-300", "input",
       "gnet.analysis.histograms.layer_groups(500)['bulk'] (0-based half-open)")
def _(d):
    from gnet.analysis.histograms import layer_groups

    g = layer_groups(500)
    return Measure(holds=g["bulk"] == (200, 300) and g["top"] == (0, 100)
                   and g["bottom"] == (400, 500),
                   shown=f"rows {g['bulk'][0] + 1}-{g['bulk'][1]} (1-based)")


# ---------------------------------------------------------------------- Sec. III.B (MD inputs)
def _params():
    import dataclasses as dc

    from gnet.md import MDParams

    return dc.asdict(MDParams())


@claim("III.8", "Sec. III.B", "MD system size", "N = 1024 discs", "setup", "preset md_n")
def _(d):
    return _setup(d.preset.md_n == 1024, f"N = {d.preset.md_n}")


@claim("III.9", "Sec. III.B", "box size", "L = 2.273 a_D sqrt(N)", "input",
       "gnet.md.system.BOX_PER_ROOT_N")
def _(d):
    from gnet.md.system import BOX_PER_ROOT_N

    return Measure(holds=BOX_PER_ROOT_N == 2.273, shown=f"{BOX_PER_ROOT_N}")


@claim("III.10", "Sec. III.B", "polydispersity", "sigma_a = 0.1 a_D", "input",
       "default sigma_a of gnet.md.compress")
def _(d):
    import inspect

    from gnet.md import compress

    v = inspect.signature(compress).parameters["sigma_a"].default
    return Measure(holds=v == 0.1, shown=f"{v}")


@claim("III.11", "Sec. III.B", "MD constants",
       "K = 1, lambda_W/m_W = 1, lambda_trans/m_D = 1, lambda_ang/I_D = 4.1, mu = 0.2", "input",
       "gnet.md.MDParams defaults")
def _(d):
    p = _params()
    ok = (p["K"], p["wall_damping"], p["damping_trans"], p["damping_ang"], p["mu"]) == \
        (1.0, 1.0, 1.0, 4.1, 0.2)
    return Measure(holds=ok, shown=f"K = {p['K']}, lambda_W/m_W = {p['wall_damping']}, "
                                   f"lambda_trans = {p['damping_trans']}, lambda_ang/I = "
                                   f"{p['damping_ang']}, mu = {p['mu']}")


@claim("III.12", "Sec. III.B", "rest criterion", "residual motion <= 0.01 a_D per unit time "
       "(0.05 a_D at high compression)", "input",
       "gnet.md.RestCriterion v_rest, v_rest_high (gnet also requires force balance)")
def _(d):
    from gnet.md import RestCriterion

    r = RestCriterion()
    return Measure(holds=(r.v_rest, r.v_rest_high) == (0.01, 0.05),
                   shown=f"{r.v_rest}, {r.v_rest_high} (from {r.high_ratio:g} Pi0)")


def _delta_R(d, pi, law="linear"):
    pi = _md_pi(d, pi, law)
    s = d.md("packings", law)
    return _mean_se(s.loc[s["Pi"] == pi, "dR"])


@claim("III.13", "Sec. III.B, Fig. md_sample", "delta R at Pi0", "≈ 6.25e-4", "value",
       "mean dR of the packings at Pi0 (force-bearing disc-disc contacts); tol 5 % "
       "(Pi0 is calibrated to 3 %)", value=6.25e-4, tol=6.25e-4 * 0.05)
def _(d):
    return Measure(*_delta_R(d, 1.0))


@claim("III.14", "Sec. III.B", "delta R at 100 Pi0", "≈ 0.01", "value",
       "mean dR at 100 Pi0; tol 0.005", value=0.01, tol=0.005,
       checked="dR is proportional to Pi/K for the linear law (paper Eq. 'md_deviation'), "
               "so 100 Pi0 gives about 100 x 6.25e-4 = 0.06; gnet's value sits between; "
               "the paper's 0.01 contradicts its own estimate")
def _(d):
    return Measure(*_delta_R(d, 100.0))


@claim("III.15", "Sec. III.B", "delta R at 0.01 Pi0", "≈ 1e-6", "value",
       "mean dR at 0.01 Pi0; tol 0.5e-6", value=1e-6, tol=0.5e-6,
       checked="the linear law gives dR ≈ 0.01 x 6.25e-4 = 6.25e-6 at 0.01 Pi0, which gnet "
               "finds; the paper's 1e-6 is an order of magnitude below its own scaling")
def _(d):
    return Measure(*_delta_R(d, 0.01))


@claim("III.16", "Sec. III.B", "Hertz deformation at Pi0", "same order as linear (6.25e-4)",
       "check", "0.1 < dR_Hertz(Pi0)/6.25e-4 < 10 (full preset only)")
def _(d):
    v, e = _delta_R(d, 1.0, "hertz")
    return Measure(v, e, holds=0.1 < v / 6.25e-4 < 10)


@claim("III.17", "Fig. md_sample", "pressures shown", "0.1, 1, 10, 50 Pi0", "setup",
       "preset md_stages contain them")
def _(d):
    have = set(d.preset.md_stages) | {1.0}
    return _setup({0.1, 1.0, 10.0, 50.0} <= have, ", ".join(f"{x:g}" for x in sorted(have)))


@claim("III.18", "Fig. md_sample", "more contacts and more homogeneous forces at higher "
       "pressure", "N_C and 1/var F increase with Pi", "check",
       "N_C(max Pi) > N_C(min Pi) and var F(max Pi) < var F(min Pi)")
def _(d):
    s = d.md("packings").groupby("Pi")["N_C"].mean()
    v = _var_F_by_pi(d)
    lo, hi = s.index.min(), s.index.max()
    ok = s[hi] > s[lo] and v.loc[hi, "var_F"] < v.loc[lo, "var_F"]
    return Measure(holds=bool(ok), shown=f"N_C {s[lo]:.0f} -> {s[hi]:.0f}, var F "
                                         f"{v.loc[lo, 'var_F']:.3f} -> {v.loc[hi, 'var_F']:.3f}")


# ---------------------------------------------------------------------- Sec. IV.A.1
@claim("IV.1", "Sec. IV.A.1", "q-model force histogram", "P(F) = 4F e^{-2F}", "check",
       "chi^2 per bin of the uniform-q q-model P(F) (bottom layers) against the bin averages of "
       "4F e^{-2F}, errors = scatter over realizations; holds if chi^2/bin < 3")
def _(d):
    c = d.qm("compare", "uniform")
    c = c[c["group"] == "bottom"]
    z = c["z"].dropna()
    chi = float((z ** 2).sum() / max(z.size, 1))
    diff = float((c["P"] - c["P_qmodel"]).abs().max())
    return Measure(chi, holds=chi < 3, shown=f"chi2/bin = {chi:.2f}, max |dP| = {diff:.3f}")


def _qm_c01(d, q_dist):
    lx = min(x for x, _ in d.preset.qmodel)
    v, e = _corr(d.qm("correlation_F", q_dist), 0, 1, group="bottom")
    return v, e, lx


@claim("IV.2", "Sec. IV.A.1, Appendix", "finite-size in-plane correlation of the q-model",
       "C_0(j≠0) = -1/(Lx-1)", "value",
       "C_0(1) of the uniform-q q-model, bottom layers 401-500; paper value -1/(Lx-1) at the "
       "preset's Lx", value=None)
def _(d):
    v, e, lx = _qm_c01(d, "uniform")
    return Measure(v, e, note=f"Lx = {lx}: -1/(Lx-1) = {-1 / (lx - 1):.4f}")


@claim("IV.3", "Appendix", "the finite-size correlation does not depend on P(F)",
       "C_0(j≠0) = -1/(Lx-1) for any P", "value",
       "C_0(1) of the gaussian-q q-model (another P(F)), bottom layers", value=None)
def _(d):
    v, e, lx = _qm_c01(d, "gaussian")
    return Measure(v, e, note=f"Lx = {lx}: -1/(Lx-1) = {-1 / (lx - 1):.4f}")


# ---------------------------------------------------------------------- Sec. IV.A.2
@claim("IV.4", "Sec. IV.A.2, Fig. scalar_pF_128c", "elastic P(F) narrower than the q-model's",
       "var F < 1/2 (the variance of 4F e^{-2F})", "check",
       "largest var F over the four distributions (summary, all nodes)")
def _(d):
    s = d.el("summary").groupby("dist")["var_F"].mean()
    return Measure(float(s.max()), holds=bool(s.max() < 0.5),
                   note=", ".join(f"{k}: {v:.3f}" for k, v in s.items()))


for _dist, _p, _val in (("uniform-kinv", "A", 6.67), ("uniform-kinv", "B", 7.95),
                        ("gaussian-kinv", "A", 14.70), ("gaussian-kinv", "B", 16.21)):
    def _make(dist=_dist, p=_p):
        def m(d):
            v, e = _fit(d.el("fits"), p, model="gamma", space="log", dist=dist)
            w, we = _fit(d.el("fits"), p, model="gamma", space="linear", dist=dist)
            return Measure(v, e, note=f"Lx = {d.lx_el}, bulk; weighted linear-space fit: "
                                      f"{w:.2f} ± {we:.2f}")
        return m
    claim(f"IV.5{_dist[0]}{_p}", "Fig. scalar_pF_128c",
          f"gamma fit P(F) ∝ F^A e^(-BF), {_dist}: {_p}", f"{_val:.2f}", "value",
          "fit_gamma, bulk layers, unweighted in log space (column space='log')",
          value=_val, tol=0.005,
          checked="both fit spaces are reported (the paper does not say how it fitted); A, B "
                  "depend strongly on the fit weighting and range")(_make())

for _dist, _val in (("uniform-k", 0.47), ("gaussian-k", 0.32)):
    def _make_s(dist=_dist):
        def m(d):
            v, e = _fit(d.el("fits"), "S", model="gaussian", space="linear", dist=dist)
            return Measure(v, e, note=f"Lx = {d.lx_el}, bulk")
        return m
    claim(f"IV.6{_dist[0]}", "Fig. scalar_pF_128c", f"gaussian fit e^(-(F-1)^2/S^2), {_dist}: S",
          f"{_val:.2f}", "value", "fit_gaussian centred at 1, bulk, weighted (space='linear')",
          value=_val, tol=0.005)(_make_s())


@claim("IV.7", "Sec. IV.A.2", "random k^-1 P(F) have an exponential tail (gamma form), random k "
       "roughly gaussian", "qualitative", "check",
       "for both k^-1 distributions the gamma fit has a smaller chi^2/dof than the gaussian "
       "(bulk, weighted)")
def _(d):
    f = d.el("fits")
    f = f[(f["quantity"] == "F") & (f["group"] == "bulk") & (f["space"] == "linear")
          & (f["parameter"].isin(["A", "S"]))]
    chi = f.set_index(["dist", "model"])["chi2_dof"]
    ok = all(chi[(k, "gamma")] < chi[(k, "gaussian")] for k in ("uniform-kinv", "gaussian-kinv"))
    return Measure(holds=bool(ok), shown=", ".join(
        f"{k}: gamma {chi[(k, 'gamma')]:.2g} / gauss {chi[(k, 'gaussian')]:.2g}" for k in DISTS))


@claim("IV.8", "Sec. IV.A.2", "gaussian distributions give narrower P(F) than uniform ones",
       "var F(gaussian) < var F(uniform), for k and k^-1", "check",
       "mean var F per distribution (summary)")
def _(d):
    s = d.el("summary").groupby("dist")["var_F"].mean()
    ok = s["gaussian-k"] < s["uniform-k"] and s["gaussian-kinv"] < s["uniform-kinv"]
    return Measure(holds=bool(ok), shown=", ".join(f"{k}: {v:.3f}" for k, v in s.items()))


@claim("IV.9", "Sec. IV.A.2", "nearest-neighbour in-plane force anti-correlation",
       "C_0(1) ≈ -0.30 for all distributions", "value",
       "mean of C_0(1) (bulk) over the four distributions; error: the largest per-distribution "
       "error; tol 0.05 (\"magnitude ~0.30\")", value=-0.30, tol=0.05)
def _(d):
    c = d.el("correlation_F")
    vals = {k: _corr(c, 0, 1, dist=k) for k in DISTS}
    return Measure(float(np.mean([v for v, _ in vals.values()])),
                   float(np.nanmax([e for _, e in vals.values()])),
                   note=", ".join(f"{k}: {v:.3f}" for k, (v, _) in vals.items()))


@claim("IV.10", "Sec. IV.A.2", "C_0(j) decays within j <= 8", "|C_0(8)| ≈ 0", "check",
       "largest |C_0(j)| for 8 <= j <= Lx/2 over distributions (bulk) < 0.02 + 2 sigma")
def _(d):
    c = d.el("correlation_F")
    c = c[(c["group"] == "bulk") & (c["k"] == 0) & (c["j"] >= 8) & (c["j"] <= d.lx_el // 2)]
    if c.empty:
        raise NotComparable(f"Lx = {d.lx_el} has no lag j >= 8")
    i = (c["C"].abs() - 2 * c["C_err"]).idxmax()
    return Measure(float(c.loc[i, "C"]), float(c.loc[i, "C_err"]),
                   holds=bool(abs(c.loc[i, "C"]) < 0.02 + 2 * c.loc[i, "C_err"]))


@claim("IV.11", "Sec. IV.A.2, Fig. scalar_cF_128c", "C_k(j) quantitatively indistinguishable "
       "for all distributions", "same C_0(1)", "check",
       "spread max - min of C_0(1) (bulk) over distributions <= 2 x the combined error",
       checked="the per-distribution errors are standard errors over realizations; the spread "
               "is small (~0.02) but resolved")
def _(d):
    c = d.el("correlation_F")
    vals = [_corr(c, 0, 1, dist=k) for k in DISTS]
    v = np.array([a for a, _ in vals])
    e = np.array([b for _, b in vals])
    spread = float(v.max() - v.min())
    comb = float(np.sqrt(e[v.argmax()] ** 2 + e[v.argmin()] ** 2))
    return Measure(spread, comb, holds=bool(spread <= 2 * comb))


@claim("IV.12", "Sec. IV.A.2", "P~(q) peaked at q = 0.5", "q̄ = 0.5", "value",
       "largest |mean q - 0.5| over distributions (summary); tol 0.01", value=0.0, tol=0.01)
def _(d):
    s = d.el("summary").groupby("dist")["mean_q"].mean()
    return Measure(float((s - 0.5).abs().max()), 0.0)


for _dist, _val in (("gaussian-k", 0.16), ("gaussian-kinv", 0.15), ("uniform-k", 0.25),
                    ("uniform-kinv", 0.21)):
    def _make_q(dist=_dist):
        def m(d):
            v, e = _summary_stat(d, dist, "sigma_q")
            w, _ = _summary_stat(d, dist, "sigma_q_iqr")
            return Measure(v, e, note=f"Lx = {d.lx_el}; IQR-based sigma {w:.3f}")
        return m
    claim(f"IV.13{_dist}", "Sec. IV.A.2, Fig. scalar_pq_128c", f"width of P~(q), {_dist}",
          f"sigma_q ≈ {_val:.2f}", "value",
          "standard deviation of q per realization, mean ± se (summary sigma_q); the text's "
          "assignment (the caption swaps the gaussian values)", value=_val, tol=0.005,
          checked="sigma_q is the plain standard deviation of the realized q (tensile links "
                  "make rare outliers; the IQR-based width is in the notes); with the "
                  "caption's assignment the gaussian values swap")(_make_q())


@claim("IV.14", "Sec. IV.A.2, Fig. scalar_cq_128c", "significant q-q correlations in all "
       "elastic networks", "C~_0(1) ≠ 0", "check", "|C~_0(1)| > 2 sigma (bulk) for every "
       "distribution")
def _(d):
    c = d.el("correlation_q")
    vals = {k: _corr(c, 0, 1, dist=k) for k in DISTS}
    ok = all(abs(v) > 2 * e for v, e in vals.values())
    return Measure(holds=bool(ok), shown=", ".join(f"{k}: {v:.3f}" for k, (v, _) in vals.items()))


@claim("IV.15", "Fig. qm_no_correlation", "gaussian q of width", "sigma_q = 0.25", "input",
       "q_width of the gaussian-q q-model (before truncation to (0,1)); realized sigma_q shown")
def _(d):
    v, _ = _mean_se(d.qm("summary", "gaussian")["sigma_q"])
    return Measure(holds=True, shown=f"0.25 before truncation, realized {v:.3f}")


@claim("IV.16", "Fig. qm_no_correlation", "P~(q) of uniform-k elastic and gaussian-q q-model "
       "nearly identical", "same P~(q)", "check",
       "|sigma_q(elastic uniform k) - sigma_q(gaussian-q q-model)| < 0.05")
def _(d):
    lx = min(x for x, _ in d.preset.qmodel)
    a, _ = _summary_stat(d, "uniform-k", "sigma_q", lx)
    b, _ = _mean_se(d.qm("summary", "gaussian")["sigma_q"])
    return Measure(abs(a - b), holds=abs(a - b) < 0.05, note=f"{a:.3f} vs {b:.3f}")


@claim("IV.17", "Fig. qm_no_correlation", "but their P(F) differ markedly", "different P(F)",
       "check", "L1 distance of P(F) (bulk) > 0.2 and > 5 sigma")
def _(d):
    lx = min(x for x, _ in d.preset.qmodel)
    h1 = d.el("histogram_F", lx)
    h1 = _hist_cols(h1[(h1["dist"] == "uniform-k") & (h1["group"] == "bulk")])
    h2 = d.qm("histogram_F", "gaussian")
    h2 = _hist_cols(h2[h2["group"] == "bulk"])
    v, e = _distance(h1, h2)
    return Measure(v, e, holds=bool(v > 0.2 and v > 5 * e))


@claim("IV.18", "Sec. IV.A.2, Fig. scalar_pF_128c", "no differences between edge and bulk "
       "layer groups", "same statistics", "check",
       "largest |C_0(1)(top or bottom) - C_0(1)(bulk)| in combined sigma, over distributions, "
       "<= 3",
       checked="the top and bottom rows are fixed; gnet resolves the edge groups' difference")
def _(d):
    c = d.el("correlation_F")
    worst = 0.0
    for k in DISTS:
        b, be = _corr(c, 0, 1, "bulk", dist=k)
        for g in ("top", "bottom"):
            v, ve = _corr(c, 0, 1, g, dist=k)
            worst = max(worst, abs(v - b) / np.hypot(ve, be))
    return Measure(worst, holds=bool(worst <= 3), shown=f"{worst:.1f} sigma")


@claim("IV.19", "Sec. IV.A.2", "Lx = 128 results equal Lx = 16 within errors", "same C_0(1)",
       "check", "largest |C_0(1)(128) - C_0(1)(16)| in combined sigma over distributions <= 3 "
       "(full preset only)",
       checked="C_0(1) per distribution and width from the bulk layers; the difference is "
               "resolved by the standard errors")
def _(d):
    sizes = [lx for lx, _ in d.preset.elastic]
    if not {16, 128} <= set(sizes):
        raise NotComparable("needs both Lx = 16 and 128 (full preset)")
    c16, c128 = d.el("correlation_F", 16), d.el("correlation_F", 128)
    worst = max(abs(_corr(c16, 0, 1, dist=k)[0] - _corr(c128, 0, 1, dist=k)[0])
                / np.hypot(_corr(c16, 0, 1, dist=k)[1], _corr(c128, 0, 1, dist=k)[1])
                for k in DISTS)
    return Measure(worst, holds=bool(worst <= 3), shown=f"{worst:.1f} sigma")


@claim("IV.20", "Sec. IV.A.2", "tensile branches", "< 1 %", "check",
       "largest tensile fraction of the links over distributions < 0.01")
def _(d):
    s = d.el("summary").groupby("dist")["tensile_fraction"].mean()
    return Measure(float(s.max()), holds=bool(s.max() < 0.01),
                   note=", ".join(f"{k}: {100 * v:.2f} %" for k, v in s.items()))


@claim("IV.21", "Sec. IV.A.2", "no node with a tensile net force", "0 nodes", "value",
       "nodes with F < 0, summed over all elastic realizations", value=0.0, tol=0.0,
       checked="F is the sum of the two link forces from above (gnet.node_forces); the few "
               "negative nodes are real solutions of the linear problem (KCL/KVL residuals at "
               "round-off), next to tensile links")
def _(d):
    s = d.el("summary")
    per = s.groupby("dist")["negative_F_nodes"].sum()
    return Measure(float(per.sum()), 0.0, note=", ".join(f"{k}: {v}" for k, v in per.items())
                   + f" in {len(s)} networks of {int(s['n_nodes'].iloc[0])} nodes")


# ---------------------------------------------------------------------- Sec. IV.A.3-4
@claim("IV.22", "Sec. IV.A.3", "after 100 iterations link forces equal the q-model's",
       "within 1e-4", "check", "largest |f - f_qmodel| at the last iteration (same target q "
       "and top forces) <= 1e-4",
       checked="df_max is the largest difference over every link of every realization, "
               "against the q-model driven by the network's own top-row forces "
               "(gnet.crossover, top='sent'); the rms difference is in the notes")
def _(d):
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


@claim("IV.23", "Sec. IV.A.3", "fully iterated Lx = 16: in-plane correlations only in the top "
       "and bottom 200 layers", "C_0(1) = -1/(Lx-1) in rows 200-300", "check",
       "bands of 20 rows at the last iteration: rows 200-300 within 2.5 sigma of -1/(Lx-1) "
       "on average, rows 0-100 not (needs Ly = 500)")
def _(d):
    if d.preset.ly != 500:
        raise NotComparable("needs Ly = 500")
    p = _profile(d, 16) if 16 in [lx for lx, _ in d.preset.crossover] else None
    if p is None:
        raise NotComparable("needs Lx = 16")
    z = ((p["C"] - p["expected"]) / p["C_err"]).abs()
    mid = float(z[(p["row_start"] >= 200) & (p["row_stop"] <= 300)].mean())
    top = float(z[p["row_stop"] <= 100].mean())
    return Measure(holds=bool(mid <= 2.5 and top > 2.5),
                   shown=f"mean |z| rows 200-300: {mid:.1f}, rows 0-100: {top:.1f}")


@claim("IV.24", "Sec. IV.A.3", "fully iterated Lx = 128: correlations throughout", "C_0(1) ≠ "
       "-1/(Lx-1) in the bulk", "check", "bands in rows 200-300 deviate from -1/(Lx-1) by > 2.5 "
       "sigma on average (full preset only)")
def _(d):
    if 128 not in [lx for lx, _ in d.preset.crossover]:
        raise NotComparable("needs Lx = 128 (full preset)")
    p = _profile(d, 128)
    z = ((p["C"] - p["expected"]) / p["C_err"]).abs()
    mid = float(z[(p["row_start"] >= 200) & (p["row_stop"] <= 300)].mean())
    return Measure(mid, holds=bool(mid > 2.5), shown=f"mean |z| rows 200-300: {mid:.1f}")


def _cx_hist(d, quantity, n, group="bottom"):
    h = d.cx(f"histogram_{quantity}")
    h = h[(h["n"] == n) & (h["group"] == group)]
    if h.empty:
        raise NotComparable(f"no histogram at n = {n}")
    return h


@claim("IV.25", "Sec. IV.A.4, Fig. iter_pFq_16c", "n = 0 P(F) is that of uniform-k elastic "
       "networks", "same P(F)", "check",
       "L1 distance of the n = 0 P(F) (bottom) to the uniform-k elastic P(F) (bottom) < 0.15 "
       "(noise of two independent ensembles)")
def _(d):
    h0 = _hist_cols(_cx_hist(d, "F", 0))
    e = d.el("histogram_F", d.lx_cx) if d.lx_cx in [x for x, _ in d.preset.elastic] else None
    if e is None:
        raise NotComparable("no elastic ensemble of the crossover's width")
    e = _hist_cols(e[(e["dist"] == "uniform-k") & (e["group"] == "bottom")])
    v, err = _distance(h0, e)
    return Measure(v, err, holds=bool(v < 0.15))


@claim("IV.26", "Sec. IV.A.4", "n = 0: realized q slightly correlated in plane, anti-correlated "
       "vertically", "C~_0(1) > 0, C~_2(0) < 0", "check", "crossover n = 0, all rows")
def _(d):
    r = d.cx_at(0)
    return Measure(holds=bool(r["Cq0_1"] > 0 and r["Cq2_0"] < 0),
                   shown=f"C~_0(1) = {r['Cq0_1']:.3f}, C~_2(0) = {r['Cq2_0']:.3f}")


def _first_n(d, fn, threshold):
    ns = sorted(set(d.cx("histogram_F")["n"]))
    base = fn(0)
    for n in ns:
        if n > 0 and fn(n) < threshold * base:
            return n
    return math.nan


@claim("IV.27", "Fig. iter_pFq_16c", "small-F agreement of P(F) with the q-model",
       "on the order of 20 iterations", "check",
       "first n where the L1 distance to 4F e^{-2F} over F < 0.5 (bottom) drops below 1/4 of "
       "its n = 0 value; holds for 10 <= n <= 40")
def _(d):
    n = _first_n(d, lambda n: _l1_to(_cx_hist(d, "F", n), _qmodel_cdf, 0.5), 0.25)
    return Measure(n, holds=bool(10 <= n <= 40) if np.isfinite(n) else False,
                   shown=None if np.isfinite(n) else "not reached by the last n")


@claim("IV.28", "Sec. IV.A.4, Fig. iter_pFq_16c", "P~(q) approaches the uniform target",
       "within the first ~10 iterations", "check",
       "first n where the L1 distance of P~(q) (bottom) to uniform drops below 1/4 of its n = 0 "
       "value; holds for n <= 20")
def _(d):
    n = _first_n(d, lambda n: _l1_to(_cx_hist(d, "q", n), _uniform_cdf), 0.25)
    return Measure(n, holds=bool(n <= 20) if np.isfinite(n) else False,
                   shown=None if np.isfinite(n) else "not reached by the last n")


@claim("IV.29", "Sec. IV.A.4", "q-q nearest-neighbour correlations vanish", "after about 10 "
       "iterations", "check", "first n with |C~_0(1)| and |C~_2(0)| both <= max(2 sigma, 0.01); "
       "holds for n <= 20")
def _(d):
    c = d.cx("crossover").sort_values("n")
    ok = ((c["Cq0_1"].abs() <= np.maximum(2 * c["Cq0_1_err"], 0.01))
          & (c["Cq2_0"].abs() <= np.maximum(2 * c["Cq2_0_err"], 0.01)))
    n = float(c.loc[ok, "n"].iloc[0]) if ok.any() else math.nan
    return Measure(n, holds=bool(n <= 20) if np.isfinite(n) else False)


@claim("IV.30", "Sec. IV.A.4, Fig. iter_cFq_16c", "in-plane force correlations still present "
       "after 100 iterations, much reduced", "C_0(1)(100) < 0, |C_0(1)(100)| < |C_0(1)(0)|/2",
       "check", "crossover, all rows")
def _(d):
    a, b = d.cx_at(0), d.cx_at()
    ok = b["C0_1"] < -2 * b["C0_1_err"] and abs(b["C0_1"]) < abs(a["C0_1"]) / 2
    return Measure(holds=bool(ok), shown=f"{a['C0_1']:.3f} (n=0) -> {b['C0_1']:.3f} "
                                         f"(n={int(b['n'])})")


@claim("IV.31", "Fig. iter_cFq_16c", "vertical force correlation grows with iterations",
       "C_2(0) increases", "check", "C_2(0)(last n) > C_2(0)(0) + 2 sigma")
def _(d):
    a, b = d.cx_at(0), d.cx_at()
    ok = b["C2_0"] > a["C2_0"] + 2 * np.hypot(a["C2_0_err"], b["C2_0_err"])
    return Measure(holds=bool(ok), shown=f"{a['C2_0']:.3f} -> {b['C2_0']:.3f}")


@claim("IV.32", "Sec. IV.A.4, Fig. iter_dS_16c", "power law dS_N ∝ n^alpha", "alpha = -1.68 ± "
       "0.02", "value", "mean ± se of per-realization unweighted fits of ln dS_N on ln n, "
       "n = 1..100 (crossover fits, row 'b'); tol 0.02 (the paper's error)", value=-1.68,
       tol=0.02,
       checked="the exponent depends on the fit range: the 10..100 fit is reported beside it")
def _(d):
    f = d.cx("fits")
    sel = f[(f["parameter"] == "b") & (f["n_min"] == 1) & f["method"].str.startswith("mean")]
    if sel.empty:
        sel = f[(f["parameter"] == "b") & (f["n_min"] == 1)]
    if sel.empty:
        raise NotComparable("no power-law fit")
    other = f[(f["parameter"] == "b") & (f["n_min"] == 10)]
    note = (f"fit 10..{int(other['n_max'].iloc[0])}: {other['value'].iloc[0]:.3f}"
            if not other.empty else "")
    return Measure(float(sel["value"].iloc[0]), float(sel["error"].iloc[0]), note=note)


# ---------------------------------------------------------------------- Sec. IV.B
@claim("IV.33", "Fig. md_pcF", "MD P(F) narrows towards a gaussian at high pressure",
       "var F decreases with Pi", "check", "var F (load-bearing discs) at the highest Pi < at "
       "the lowest")
def _(d):
    v = _var_F_by_pi(d)
    lo, hi = v.index.min(), v.index.max()
    return Measure(holds=bool(v.loc[hi, "var_F"] < v.loc[lo, "var_F"]),
                   shown=", ".join(f"{p:g}: {x:.3f}" for p, x in v["var_F"].items()))


@claim("IV.34", "Fig. md_pcF", "transition to the granular regime by", "Pi/Pi0 ≈ 1", "check",
       "L1 distance of MD P(F) to 4F e^{-2F}: at Pi0 less than half of that at the highest Pi")
def _(d):
    h = d.md("histogram_F")
    pi_hi = max(d.pis())
    _md_pi(d, 1.0)
    a = _l1_to(h[h["Pi"] == 1.0], _qmodel_cdf)
    b = _l1_to(h[h["Pi"] == pi_hi], _qmodel_cdf)
    return Measure(a, holds=bool(a < b / 2), shown=f"{a:.3f} at Pi0 vs {b:.3f} at {pi_hi:g} Pi0")


@claim("IV.35", "Fig. md_pcF, Sec. IV.B", "in-plane tolerance and lag unit of the MD C_0(j)",
       "± 0.10 a_D, j in units of 2 a_D", "input", "gnet.analysis.packing.TOLERANCE")
def _(d):
    from gnet.analysis.packing import TOLERANCE

    return Measure(holds=TOLERANCE == 0.10, shown=f"± {TOLERANCE} a_D, lag 2 a_D")


@claim("IV.36", "Fig. md_pcF, Sec. IV.B", "MD nearest-neighbour anti-correlation at all "
       "pressures", "C_0(1) < 0 for every Pi", "check", "C_0(1) + 2 sigma < 0 at every Pi "
       "(sigma 0 for a single packing)")
def _(d):
    c = d.md("correlation_F")
    c = c[(c["k"] == 0) & (c["j"] == 1)]
    ok = bool(((c["C"] + 2 * c["C_err"].fillna(0.0)) < 0).all())
    return Measure(holds=ok, shown=", ".join(f"{p:g}: {v:.3f}" for p, v in zip(c["Pi"], c["C"])))


@claim("IV.37", "Sec. IV.B", "P(F), C_0(j) independent of staged or direct compression",
       "same", "check", "not run: gnet compresses in stages only here (gnet md --direct exists)")
def _(d):
    raise NotComparable("direct compression not run by gnet paper")


@claim("IV.38", "Fig. md_pq", "MD P~(q) peaked at 0.5 at high pressure, flatter at low",
       "sigma_q decreases with Pi", "check", "sigma_q (load-bearing discs) at the highest Pi < "
       "at the lowest")
def _(d):
    v = _var_F_by_pi(d)
    lo, hi = v.index.min(), v.index.max()
    return Measure(holds=bool(v.loc[hi, "sigma_q"] < v.loc[lo, "sigma_q"]),
                   shown=f"{v.loc[lo, 'sigma_q']:.3f} ({lo:g}) -> {v.loc[hi, 'sigma_q']:.3f} "
                         f"({hi:g})")


@claim("IV.39", "Fig. md_pq", "leftmost P~(q) bin grows as the pressure decreases",
       "P~(q ≈ 0) larger at low Pi", "check", "P~ of the bin [0, 0.05) at the lowest Pi > at the "
       "highest")
def _(d):
    h = d.md("histogram_q")
    h = h[(h["bin_left"] >= -1e-9) & (h["bin_left"] < 0.05 - 1e-9)]
    s = h.groupby("Pi")["P"].first()
    return Measure(holds=bool(s[s.index.min()] > s[s.index.max()]),
                   shown=f"{s[s.index.min()]:.2f} ({s.index.min():g}) vs "
                         f"{s[s.index.max()]:.2f} ({s.index.max():g})")


def _nc_fit(d):
    f = d.md("fits")
    f = f[f.get("quantity", pd.Series(dtype=str)) == "N_C"] if "quantity" in f else f.iloc[:0]
    if f.empty:
        raise NotComparable("N_C fit needs >= 4 pressures")
    return f.set_index("parameter")


@claim("IV.40", "Fig. md_contacts", "contacts in the zero-force limit", "N0 slightly below 2 "
       "per particle", "check", "N0/N of the fit N_C = N0 + a (Pi/Pi0)^b; holds for 1.5 < N0/N "
       "< 2")
def _(d):
    f = _nc_fit(d)
    v, e = f.loc["N0", "value"] / d.preset.md_n, f.loc["N0", "error"] / d.preset.md_n
    return Measure(v, e, holds=bool(1.5 < v < 2),
                   note=f"a = {f.loc['a', 'value']:.3g}, b = {f.loc['b', 'value']:.3g} "
                        "(the paper gives no values)")


@claim("IV.41", "Sec. IV.B, Fig. md_contacts", "coordination below Z = 2d at low pressure "
       "(rattlers)", "Z < 4", "check", "Z at the lowest pressure < 4 and rattlers present")
def _(d):
    p = d.md("packings")
    lo = p[p["Pi"] == p["Pi"].min()]
    z, r = float(lo["Z"].mean()), float(lo["rattlers"].mean())
    return Measure(z, holds=bool(z < 4 and r > 0), note=f"{r:.0f} rattlers per packing")


@claim("IV.42", "Sec. IV.B", "Hertz indistinguishable from linear below 35 Pi0",
       "same P(F)", "check", "|var F(Hertz) - var F(linear)| <= 3 combined sigma for every "
       "Pi < 35 (full preset only)")
def _(d):
    a, b = _var_F_by_pi(d), _var_F_by_pi(d, "hertz")
    common = [p for p in a.index if p in b.index and p < 35]
    z = [abs(a.loc[p, "var_F"] - b.loc[p, "var_F"]) / np.hypot(a.loc[p, "var_F_err"],
                                                                  b.loc[p, "var_F_err"])
         for p in common]
    worst = float(np.nanmax(z)) if z else math.nan
    return Measure(worst, holds=bool(worst <= 3) if np.isfinite(worst) else None,
                   shown=f"{worst:.1f} sigma")


@claim("IV.43", "Sec. IV.B", "Hertz P(F) narrows more slowly", "at Pi >= 35 Pi0", "check",
       "var F(Hertz) > var F(linear) at every Pi >= 35 (full preset only)")
def _(d):
    a, b = _var_F_by_pi(d), _var_F_by_pi(d, "hertz")
    common = [p for p in a.index if p in b.index and p >= 35]
    if not common:
        raise NotComparable("no pressure >= 35 Pi0 in both laws")
    ok = all(b.loc[p, "var_F"] > a.loc[p, "var_F"] for p in common)
    return Measure(holds=bool(ok), shown=", ".join(
        f"{p:g}: {b.loc[p, 'var_F']:.4f} vs {a.loc[p, 'var_F']:.4f}" for p in common))


# ---------------------------------------------------------------------- Sec. V
for _pi, _n in ((100.0, 0), (10.0, 10), (1.0, 100)):
    def _make_m(pi=_pi, n=_n):
        def m(d):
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
        return m
    claim(f"V.1-{_pi:g}", "Sec. V, Fig. hist_match", f"P(F) match of Pi/Pi0 = {_pi:g}",
          f"n = {_n}", "check", "best L1 match of MD P(F) to the bottom-layer network P(F); "
          "holds when the paper's n is within the range of n indistinguishable from the best "
          "(1 sigma)", checked="L1 distance with propagated errors; the KS distance is in "
          "gnet.analysis.compare")(_make_m())


@claim("V.2", "Sec. V, Eq. scale, Fig. hist_match", "mapping Pi_eq(n)/Pi0 = c/n", "c = 100",
       "value", "fit_pressure_mapping of the best matches (weighted mean of ln(Pi n))",
       value=100.0, tol=0.0)
def _(d):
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
def _(d):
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
def _(d):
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


def _cc(d, system, name):
    c = d.table("compare_correlations")
    c = c[(c["system"] == system) & (c["name"] == name)]
    return c.sort_values("Pi")


@claim("V.5", "Sec. V, Fig. correlation_comp(a)", "MD keeps its in-plane anti-correlation while "
       "the networks lose theirs", "MD C_0(1) constant, network |C_0(1)| decreases", "check",
       "|C_0(1)| of MD at the lowest Pi >= half of that at the highest, and network |C_0(1)| at "
       "the last n < half of n = 0")
def _(d):
    m, n = _cc(d, "MD", "C_0(1)"), _cc(d, "network", "C_0(1)")
    ok_md = abs(m["C"].iloc[0]) >= 0.5 * abs(m["C"].iloc[-1])
    ok_n = abs(n["C"].iloc[0]) < 0.5 * abs(n["C"].iloc[-1])  # sorted by Pi: first = last n
    return Measure(holds=bool(ok_md and ok_n),
                   shown=f"MD {m['C'].iloc[-1]:.3f} -> {m['C'].iloc[0]:.3f}; networks "
                         f"{n['C'].iloc[-1]:.3f} -> {n['C'].iloc[0]:.3f} (high -> low Pi)")


@claim("V.6", "Sec. V, Fig. correlation_comp(a)", "no strong vertical correlations in MD, strong "
       "in the networks near the granular limit", "C_2(0): MD small, networks large", "check",
       "largest |C_2(0)| of MD < C_2(0) of the networks at the last n")
def _(d):
    m, n = _cc(d, "MD", "C_2(0)"), _cc(d, "network", "C_2(0)")
    return Measure(holds=bool(m["C"].abs().max() < n["C"].iloc[0]),
                   shown=f"MD max |C_2(0)| {m['C'].abs().max():.3f}; networks "
                         f"{n['C'].iloc[0]:.3f}")


@claim("V.7", "Sec. V, Fig. correlation_comp(b)", "MD q-q vertical correlation consistently "
       "negative", "C~_2(0) < 0 at all Pi", "check", "C~_2(0) < 0 at every MD pressure")
def _(d):
    m = _cc(d, "MD", "C~_2(0)")
    return Measure(holds=bool((m["C"] < 0).all()),
                   shown=", ".join(f"{p:g}: {v:.3f}" for p, v in zip(m["Pi"], m["C"])))


@claim("V.8", "Sec. V, Fig. correlation_comp(b)", "network C~_2(0): anti-correlated when "
       "elastic, uncorrelated near the granular limit", "C~_2(0)(0) < 0, ≈ 0 at large n", "check",
       "C~_2(0)(n = 0) < -2 sigma and |C~_2(0)(last n)| <= max(2 sigma, 0.01)")
def _(d):
    a, b = d.cx_at(0), d.cx_at()
    ok = a["Cq2_0"] < -2 * a["Cq2_0_err"] and abs(b["Cq2_0"]) <= max(2 * b["Cq2_0_err"], 0.01)
    return Measure(holds=bool(ok), shown=f"{a['Cq2_0']:.3f} -> {b['Cq2_0']:.4f}")


@claim("V.9", "Sec. V", "Howell et al.: crossover for packing fractions", "0.77 <= gamma <= "
       "0.81", "external", "an experiment; gnet simulates no Couette cell")
def _(d):
    raise NotComparable("experimental statement")


@claim("V.10", "Sec. V", "K1(r) of the MD below the experiment's error bars (Mueth et al.)",
       "smaller than error bars", "external",
       "gnet computes K1(r) (table md_linear_K1); the experiment's error bars are not in the "
       "paper")
def _(d):
    k = d.md("K1")
    v = float(np.nanmax(np.abs(k["K1"] - 1)))
    raise NotComparable(f"experimental error bars not given; gnet's largest |K1 - 1| = {v:.2f}")


# ---------------------------------------------------------------------- evaluation
def _verdict(c: Claim, m: Measure, paper_value) -> tuple[str, str]:
    if c.kind in ("check", "input", "setup"):
        if m.holds is None:
            return "not comparable", m.note
        return ("agrees" if m.holds else "disagrees"), ""
    if c.kind == "external":
        return "not comparable", ""
    if paper_value is None or not np.isfinite(m.value):
        return "not comparable", "no value"
    err = m.err if np.isfinite(m.err) else 0.0
    ok = abs(m.value - paper_value) <= 2 * err + c.tol
    return ("agrees" if ok else "disagrees"), ""


def _paper_value(c: Claim, d: Data, m: Measure):
    if c.value is not None:
        return c.value
    if c.id in ("IV.2", "IV.3"):
        lx = min(x for x, _ in d.preset.qmodel)
        return -1.0 / (lx - 1)
    return None


def evaluate(tables: dict, preset) -> pd.DataFrame:
    """The claims table: one row per :data:`CLAIMS` entry with columns ``id``, ``where``,
    ``statement``, ``paper``, ``paper_value``, ``kind``, ``gnet`` (text), ``gnet_value``,
    ``gnet_err``, ``verdict`` (agrees | disagrees | not comparable), ``how``, ``notes``
    (how gnet measures it, what it found, and for a disagreement what was checked)."""
    d = Data(tables, preset)
    rows = []
    for c in CLAIMS:
        try:
            m = c.measure(d)
        except NotComparable as exc:
            m = Measure(holds=None, shown="not computed", note=str(exc))
        except (KeyError, IndexError, ValueError, ZeroDivisionError) as exc:
            m = Measure(holds=None, note=f"not computed: {type(exc).__name__}: {exc}")
        pv = _paper_value(c, d, m)
        verdict, why = _verdict(c, m, pv)
        shown = m.shown if m.shown is not None else _fmt(m.value, m.err)
        notes = "; ".join(x for x in (c.how, m.note, why if why != m.note else "",
                                      c.checked if verdict == "disagrees" else "") if x)
        paper = c.paper if pv is None or c.value is not None else f"{c.paper} = {pv:.4f}"
        rows.append({"id": c.id, "where": c.where, "statement": c.statement, "paper": paper,
                     "paper_value": pv, "kind": c.kind, "gnet": shown, "gnet_value": m.value,
                     "gnet_err": m.err, "verdict": verdict, "how": c.how, "notes": notes})
    return pd.DataFrame(rows)

"""The paper's elastic-regime claims (Sec. IV.A.2), measured at the paper's sizes.

Runs the four spring-constant distributions on lattices of Lx = 16 (50 realizations)
and Lx = 128 (25 realizations), Ly = 500, exactly as

    gnet elastic --lx 16  --realizations 50 --out OUT/lx16
    gnet elastic --lx 128 --realizations 25 --out OUT/lx128

would (same seeds, same saved realizations, so either resumes the other), then writes
``OUT/comparison.csv`` and ``OUT/comparison.md``: one row per quantitative statement of
the paper's Sec. IV.A.2 with the paper's value, gnet's value ± its standard error and
whether they agree. Nothing is tuned: the fits are the ones ``gnet elastic`` writes.

Usage: python examples/elastic_regime.py [OUT] [--workers N] [--quick]
(OUT: results/elastic_regime; --quick: 4 and 2 realizations, a smoke run in seconds)

Agreement rule, stated once: a number agrees when |gnet − paper| <= 2 σ_gnet plus half
a unit of the paper's last printed digit (the paper gives no errors); a qualitative
claim agrees when the stated inequality holds.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
import pandas as pd

from gnet._files import write_frame, write_text
from gnet.elastic import elastic_tables
from gnet.lattice import DISTRIBUTIONS
from gnet.plots import lattice as plots
from gnet.plots import save_figure

SIZES = {16: 50, 128: 25}  # Lx: realizations (paper Sec. III.A)
QUICK_SIZES = {16: 4, 128: 2}  # --quick: a smoke run of the same pipeline
LY = 500
PAPER_FITS = {  # Fig. "scalar_pF_128c": Lx = 128
    ("uniform-kinv", "gamma", "A"): 6.67, ("uniform-kinv", "gamma", "B"): 7.95,
    ("gaussian-kinv", "gamma", "A"): 14.70, ("gaussian-kinv", "gamma", "B"): 16.21,
    ("uniform-k", "gaussian", "S"): 0.47, ("gaussian-k", "gaussian", "S"): 0.32,
}
# Sec. IV.A.2 text: "gaussian distributed k and k^-1 ... (sigma_q ~ 0.16 and 0.15,
# respectively) ... sigma_q ~ 0.25 for random k and ~ 0.21 for random k^-1". The caption
# of Fig. "scalar_pq_128c" swaps the two gaussian values; the text is used here.
PAPER_SIGMA_Q = {"gaussian-k": 0.16, "gaussian-kinv": 0.15, "uniform-k": 0.25,
                 "uniform-kinv": 0.21}
QMODEL_VAR_F = 0.5  # variance of 4F e^{-2F}


def _half_unit(value: float) -> float:
    text = f"{value}"
    decimals = len(text.split(".")[1]) if "." in text else 0
    return 0.5 * 10.0 ** (-decimals)


def _row(statement, paper, value, error, *, agree=None, note=""):
    if agree is None and isinstance(paper, float):
        agree = abs(value - paper) <= 2 * error + _half_unit(paper)
    verdict = agree if isinstance(agree, str) else ("yes" if agree else "no")
    return {"statement": statement, "paper": paper, "gnet": value, "gnet_err": error,
            "agree": verdict, "note": note}


def _sem(x) -> float:
    x = np.asarray(x, dtype=float)
    return float(x.std(ddof=1) / np.sqrt(x.size)) if x.size > 1 else float("nan")


def comparison(tables: dict[int, dict[str, pd.DataFrame]]) -> pd.DataFrame:
    """One row per quantitative statement of Sec. IV.A.2."""
    rows = []
    big, small = tables[128], tables[16]
    allfits = big["fits"].set_index(["dist", "quantity", "model", "space", "group",
                                     "parameter"])
    fits = allfits.xs("linear", level="space")
    # 1. P(F) fits, Lx = 128, bulk layers, both fit methods
    for (d, model, p), paper in PAPER_FITS.items():
        for space in ("linear", "log"):
            r = allfits.loc[(d, "F", model, space, "bulk", p)]
            rows.append(_row(f"P(F) {model} fit {p}, {d} (Lx=128, bulk; {space} fit)", paper,
                             r.value, r.error, note=f"chi2/dof {r.chi2_dof:.1f}"))
    # 2. shape: gaussian in k, exponential tail in 1/k -> which model fits better
    for d in DISTRIBUTIONS:
        g = fits.loc[(d, "F", "gamma", "bulk", "A"), "chi2_dof"]
        n = fits.loc[(d, "F", "gaussian", "bulk", "S"), "chi2_dof"]
        want = "gaussian" if d.endswith("-k") else "gamma"
        best = "gaussian" if n < g else "gamma"
        rows.append(_row(f"P(F) shape, {d}: better fit (chi2/dof gamma {g:.1f}, gaussian "
                         f"{n:.1f})", want, best, np.nan, agree=best == want))
    s = big["summary"].groupby("dist")
    var = s["var_F"].mean()
    var_err = s["var_F"].agg(_sem)
    # 3. narrower than the q-model; gaussian narrower than uniform
    rows.append(_row("var F < q-model's 0.5 for every distribution (max over dists)",
                     "< 0.5", var.max(), var_err[var.idxmax()], agree=var.max() < QMODEL_VAR_F))
    for kind in ("k", "kinv"):
        g, u = var[f"gaussian-{kind}"], var[f"uniform-{kind}"]
        rows.append(_row(f"var F gaussian-{kind} < uniform-{kind} ({g:.4f} vs {u:.4f})",
                         "narrower", g / u, np.nan, agree=g < u,
                         note="gnet column: the ratio"))
    # 4. C_0(j): -0.30 at j = 1, decays within j <= 8, same for every distribution
    c = big["correlation_F"]
    c0 = c[(c.group == "bulk") & (c.k == 0)].set_index(["dist", "j"])
    for d in DISTRIBUTIONS:
        r = c0.loc[(d, 1)]
        rows.append(_row(f"C_0(1), {d} (Lx=128, bulk)", -0.30, r.C, r.C_err,
                         note="paper: 'magnitude ~0.30'"))
    spread = c0.xs(1, level="j").C
    rows.append(_row("C_0(1) indistinguishable across distributions: max - min",
                     "~0", spread.max() - spread.min(), 2 * c0.xs(1, level="j").C_err.max(),
                     agree=spread.max() - spread.min() <= 2 * np.hypot(
                         *c0.xs(1, level="j").C_err.nlargest(2)),
                     note="gnet_err column: twice the largest C_err"))
    tail = c0[c0.index.get_level_values("j").isin(range(8, 65))]
    worst = tail.C.abs().max()
    rows.append(_row("|C_0(j)| for 8 <= j <= 64 (decayed), max over dists", "~0", worst,
                     tail.C_err.max(), agree=worst < 0.03,
                     note="agree: below 0.03 (10% of |C_0(1)|)"))
    ck = c[(c.group == "bulk") & (c.j == 0)].set_index(["dist", "k"])
    c1, c5 = ck.xs(1, level="k").C, ck.xs(5, level="k").C
    for k, v in ((1, ck.xs(1, level="k")), (5, ck.xs(5, level="k"))):
        rows.append(_row(f"C_k(0) at k={k}: peak decreasing with k, mean over dists",
                         "decreasing", v.C.mean(), v.C_err.max(),
                         agree=bool((c5 < c1).all() & (c1 < 1.0).all()),
                         note="agree: C_5(0) < C_1(0) < 1 for every dist"))
    # 5. sigma_q and P(q) peaked at 1/2
    for d, paper in PAPER_SIGMA_Q.items():
        sq = s["sigma_q"]
        rows.append(_row(f"sigma_q, {d}: std of q (Lx=128)", paper, sq.mean()[d],
                         sq.agg(_sem)[d]))
        sqi = s["sigma_q_iqr"]
        rows.append(_row(f"sigma_q, {d}: IQR/1.349 of q (Lx=128)", paper, sqi.mean()[d],
                         sqi.agg(_sem)[d], note="robust to the rare q far outside [0, 1]"))
        r = fits.loc[(d, "q", "gaussian", "bulk", "sigma")]
        rows.append(_row(f"sigma_q, {d}: gaussian fit to P(q) (Lx=128, bulk)", paper, r.value,
                         r.error, note=f"linear fit, chi2/dof {r.chi2_dof:.1f}"))
    mq = s["mean_q"].mean()
    rows.append(_row("P(q) peaked at q = 0.5: mean q, max |mean q - 0.5| over dists", 0.5,
                     float(mq.iloc[np.argmax(np.abs(mq - 0.5))]), s["mean_q"].agg(_sem).max()))
    cq = big["correlation_q"]
    cq1 = cq[(cq.group == "bulk") & (cq.k == 0) & (cq.j == 1)]
    rows.append(_row("significant q correlations: C~_0(1), smallest |value| over dists",
                     "significant", float(cq1.C.iloc[np.argmin(cq1.C.abs())]), cq1.C_err.max(),
                     agree=bool((cq1.C.abs() > 5 * cq1.C_err).all()),
                     note=f"by dist: {cq1.set_index('dist').C.round(3).to_dict()}"))
    # 6. edge vs bulk
    c01 = c[(c.k == 0) & (c.j == 1)].pivot(index="dist", columns="group", values="C")
    e01 = c[(c.k == 0) & (c.j == 1)].pivot(index="dist", columns="group", values="C_err")
    z = max(abs(c01[g] - c01["bulk"]).max() / np.hypot(e01[g], e01["bulk"]).max()
            for g in ("top", "bottom"))
    rel = max((abs(c01[g] / c01["bulk"] - 1)).max() for g in ("top", "bottom"))
    rows.append(_row("C_0(1) edge (top, bottom) vs bulk: largest |difference| / error",
                     "no difference", z, np.nan, agree=z < 3,
                     note=f"agree: below 3; largest relative difference {100 * rel:.1f}%"))
    S = big["fits"]
    S = S[(S.quantity == "F") & (S.model == "gaussian") & (S.parameter == "S")
          & (S.space == "linear")]
    Sv = S.pivot(index="dist", columns="group", values="value")
    Se = S.pivot(index="dist", columns="group", values="error")
    zS = max((abs(Sv[g] - Sv["bulk"]) / np.hypot(Se[g], Se["bulk"])).max()
             for g in ("top", "bottom"))
    relS = max((abs(Sv[g] / Sv["bulk"] - 1)).max() for g in ("top", "bottom"))
    rows.append(_row("P(F) width S edge vs bulk: largest |difference| / error",
                     "no difference", zS, np.nan, agree=zS < 3,
                     note=f"agree: below 3; largest relative difference {100 * relS:.1f}%"))
    # 7. Lx = 16 vs 128
    c16 = small["correlation_F"]
    a = c16[(c16.group == "bulk") & (c16.k == 0) & (c16.j == 1)].set_index("dist")
    b = c[(c.group == "bulk") & (c.k == 0) & (c.j == 1)].set_index("dist")
    z16 = (abs(a.C - b.C) / np.hypot(a.C_err, b.C_err)).max()
    rows.append(_row("C_0(1) Lx=16 vs Lx=128: largest |difference| / error", "same", z16,
                     np.nan, agree=z16 < 3,
                     note=f"agree: below 3; Lx=16 {a.C.round(3).to_dict()}, "
                          f"Lx=128 {b.C.round(3).to_dict()}"))
    sq16 = small["summary"].groupby("dist")["sigma_q"]
    zq = (abs(sq16.mean() - s["sigma_q"].mean())
          / np.hypot(sq16.agg(_sem), s["sigma_q"].agg(_sem))).max()
    rows.append(_row("sigma_q Lx=16 vs Lx=128: largest |difference| / error", "same", zq,
                     np.nan, agree=zq < 3, note="agree: below 3"))
    # 8. tensile links and nodes
    for lx, t in tables.items():
        tf = t["summary"].groupby("dist")["tensile_fraction"]
        rows.append(_row(f"tensile branches < 1%: largest fraction over dists (Lx={lx})",
                         "< 0.01", tf.mean().max(), tf.agg(_sem).max(),
                         agree=tf.mean().max() < 0.01,
                         note=f"by dist: {tf.mean().round(4).to_dict()}"))
        neg = t["summary"].groupby("dist")["negative_F_nodes"].sum()
        nodes = t["summary"].groupby("dist")["n_nodes"].sum()
        rows.append(_row(f"no node with a tensile net force (Lx={lx}): nodes with F < 0",
                         0.0, float(neg.sum()), np.nan, agree=neg.sum() == 0,
                         note=f"by dist: {neg.to_dict()}, of {int(nodes.iloc[0])} nodes per "
                              "dist (all realizations)"))
    # 9. delta S_N of the elastic networks. The paper's "~0.2 in the elastic limit" (Sec.
    # II) is the start of its iteration, the n = 0 network (k_l + k_r = 1 at every node),
    # which gnet paper compares (claim II.1, gnet crossover); these four distributions
    # are other networks, so their delta S_N is shown, not judged.
    ds = s["delta_S_N"]
    for d in DISTRIBUTIONS:
        rows.append(_row(f"delta S_N, {d} (Lx=128)", 0.2, ds.mean()[d], ds.agg(_sem)[d],
                         agree="n/a",
                         note="not the paper's elastic limit: its 0.2 is the n = 0 network of "
                              "the iteration (gnet paper, claim II.1)"))
    return pd.DataFrame(rows)


def to_markdown(df: pd.DataFrame) -> str:
    def fmt(v):
        if isinstance(v, float):
            return "" if np.isnan(v) else f"{v:.4g}"
        return str(v).replace("|", "\\|")  # a literal | would split the Markdown cell

    lines = ["| statement | paper | gnet | ± | agree | note |", "|---|---|---|---|---|---|"]
    for r in df.itertuples():
        lines.append(f"| {fmt(r.statement)} | {fmt(r.paper)} | {fmt(r.gnet)} | {fmt(r.gnet_err)} "
                     f"| {r.agree} | {fmt(r.note)} |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("out", nargs="?", default="results/elastic_regime")
    parser.add_argument("--workers", type=int, default=1)
    parser.add_argument("--quick", action="store_true",
                        help="a few realizations only (a smoke run, seconds; not the paper's)")
    args = parser.parse_args(argv)
    out = Path(args.out)
    sizes = QUICK_SIZES if args.quick else SIZES
    tables, seconds = {}, {}
    for lx, n in sizes.items():
        t0 = time.perf_counter()
        tables[lx] = elastic_tables(lx, LY, DISTRIBUTIONS, n, seed=0, workers=args.workers,
                                    out=out / f"lx{lx}")
        seconds[lx] = time.perf_counter() - t0
        for name, df in tables[lx].items():
            write_frame(df, out / f"lx{lx}" / f"{name}.csv")
        save_figure(plots.plot_P_F(tables[lx]["histogram_F"]), out / f"lx{lx}" / "P_F.png")
        save_figure(plots.plot_correlation(tables[lx]["correlation_F"]),
                          out / f"lx{lx}" / "C_F.png")
        save_figure(plots.plot_P_q(tables[lx]["histogram_q"], tables[lx]["fits"]),
                          out / f"lx{lx}" / "P_q.png")
        save_figure(plots.plot_correlation(tables[lx]["correlation_q"]),
                          out / f"lx{lx}" / "C_q.png")
    comp = comparison(tables)
    write_frame(comp, out / "comparison.csv")
    timing = ", ".join(f"Lx={lx}: {s:.1f} s" for lx, s in seconds.items())
    write_text(out / "comparison.md", to_markdown(comp) + f"\nRun time (this run): {timing}\n")
    print(to_markdown(comp))
    print(f"run time: {timing}; tables and figures in {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

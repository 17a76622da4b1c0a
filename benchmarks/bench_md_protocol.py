"""Does the Π₀ stage taken from the Π₀ search change the packings' statistics?

    python benchmarks/bench_md_protocol.py [--n 256] [--m 12] [--law linear]
        [--stages 0.1,1,10] [--out DIR]

Runs :func:`gnet.md.compress` for the seeds 0..m−1 twice in one process, with
``pi0_stage="initial"`` (the Π₀ stage compresses the initial configuration once more at the
Π₀ the search found: gnet before issue 14) and ``pi0_stage="search"`` (the Π₀ stage is the
search's last rest state, the default since), and compares the final-state statistics of
every stage over the m packings (:func:`gnet.analysis.packing.packing_tables`, rattlers
excluded):

* Z (contacts per disc) and δR: mean ± standard error over packings;
* C_0(1) of F (in-plane nearest-neighbour correlation, the paper's C_k(j) at k = 0, j = 1):
  the ensemble value ± its standard error over packings;
* P(F): per bin of width 0.1 F̄, z = (P_search − P_initial)/√(err² + err²) with the
  standard errors over packings; the table gives χ² = Σz² over the bins where both
  histograms have counts, the number of those bins, and the largest |z|.

Per row, "agree" means |difference| <= 2σ (σ the combined standard error) for Z, δR and
C_0(1), and χ² below its 1 % point for the P(F) bins. With 12 rows some 2σ flags are
expected by chance (0.55 on average), so the script also tests all the scalar rows at once:
χ² = Σ z² over the Z, δR and C_0(1) rows with its p-value (no change: p uniform), the mean
z of the Z rows (a common shift of Z), and the largest |z| against the 5 % Bonferroni bound
for the number of rows. Prints a markdown table, the MD and FIRE steps of each protocol,
the wall time, and the load average.
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numpy as np
import pandas as pd
from scipy import stats

from gnet.analysis.packing import packing_tables
from gnet.md import compress


def run(protocol: str, n: int, m: int, law: str, stages, out) -> tuple[list, float]:
    packs = []
    t = time.perf_counter()
    for seed in range(m):
        folder = None if out is None else Path(out) / protocol / f"seed{seed:03d}"
        packs += compress(n, law=law, seed=seed, stages=stages, pi0_stage=protocol,
                          out=folder, progress=False)
    return packs, time.perf_counter() - t


def steps(packs) -> tuple[int, int]:
    """MD and FIRE steps of the whole runs (search included)."""
    md = fire = 0
    for p in packs:
        crit = p.meta["criterion"]
        fire += crit["quench_steps"]
        md += p.meta["stage_steps"]
        if p.meta["stage"] == 0:
            search = p.meta["reference_search"]
            fire += sum(r["quench_steps"] for r in search) - (
                crit["quench_steps"] if p.meta.get("from_search") else 0)
            if not p.meta.get("from_search"):
                md += sum(r["steps"] for r in search)
    return md, fire


def tables(packs) -> dict:
    return packing_tables([p.to_network() for p in packs],
                          pressures=[p.meta["pressure_ratio"] for p in packs])


def mean_err(x) -> tuple[float, float]:
    x = np.asarray(x, float)
    return float(x.mean()), float(x.std(ddof=1) / np.sqrt(x.size))


def compare(a: dict, b: dict) -> pd.DataFrame:
    rows = []
    for pi in sorted(a["packings"]["Pi"].unique()):
        for col, name in (("Z", "Z"), ("dR", "δR")):
            ma, ea = mean_err(_at(a["packings"], pi)[col])
            mb, eb = mean_err(_at(b["packings"], pi)[col])
            rows.append(_row(pi, name, ma, ea, mb, eb))
        ca, cb = (_at(t["correlation_F"], pi, k=0, j=1).iloc[0] for t in (a, b))
        rows.append(_row(pi, "C_0(1) of F", ca["C"], ca["C_err"], cb["C"], cb["C_err"]))
        ha, hb = (_at(t["histogram_F"], pi).set_index("bin_left") for t in (a, b))
        both = ha.index.intersection(hb.index)
        ha, hb = ha.loc[both], hb.loc[both]
        use = (ha["count"] > 0) & (hb["count"] > 0)
        err = np.hypot(ha["P_err"], hb["P_err"])[use]
        z = ((hb["P"] - ha["P"])[use] / err).to_numpy()
        z = z[np.isfinite(z)]
        chi2 = float(np.sum(z**2))
        ok = chi2 <= stats.chi2.ppf(0.99, z.size)
        rows.append({"Pi/Pi0": pi, "statistic": "P(F), bins of 0.1",
                     "initial": "", "search": "",
                     "difference / σ": f"χ² = {chi2:.1f} over {z.size} bins, max |z| = "
                                       f"{np.max(np.abs(z)):.2f}",
                     "agree": "yes" if ok else "NO", "z": np.nan})
    return pd.DataFrame(rows)


def _at(df: pd.DataFrame, pi, **cols) -> pd.DataFrame:
    keep = df["Pi"] == pi
    for k, v in cols.items():
        keep &= df[k] == v
    return df[keep]


def _row(pi, name, ma, ea, mb, eb) -> dict:
    s = float(np.hypot(ea, eb))
    d = (mb - ma) / s if s > 0 else np.inf
    return {"Pi/Pi0": pi, "statistic": name, "initial": f"{ma:.4g} ± {ea:.2g}",
            "search": f"{mb:.4g} ± {eb:.2g}", "difference / σ": f"{d:+.2f}",
            "agree": "yes" if abs(d) <= 2 else "NO", "z": d}


def overall(table: pd.DataFrame) -> str:
    """The joint tests of the module docstring, as one sentence."""
    scalar = table.dropna(subset=["z"])
    z = scalar["z"].to_numpy(float)
    zZ = scalar.loc[scalar["statistic"] == "Z", "z"].to_numpy(float)
    chi2 = float(np.sum(z**2))
    bound = stats.norm.isf(0.025 / len(table))
    return (f"All {z.size} scalar rows: χ² = {chi2:.1f} ({z.size} dof), p = "
            f"{stats.chi2.sf(chi2, z.size):.2f}; the {zZ.size} Z rows: mean z = "
            f"{zZ.mean():+.2f} (p = {2 * stats.norm.sf(abs(zZ.mean()) * np.sqrt(zZ.size)):.2f} "
            f"for a common shift); largest |z| = {np.max(np.abs(z)):.2f} against the 5 % "
            f"Bonferroni bound {bound:.2f} for {len(table)} rows.")


def markdown(table: pd.DataFrame) -> str:
    rows = [list(map(str, table.columns)), ["---"] * table.shape[1]]
    rows += [[str(v) for v in r] for r in table.itertuples(index=False)]
    return "\n".join("| " + " | ".join(r) + " |" for r in rows)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=256)
    ap.add_argument("--m", type=int, default=12, help="packings per protocol (>= 8)")
    ap.add_argument("--law", default="linear")
    ap.add_argument("--stages", default="0.1,1,10")
    ap.add_argument("--out", help="keep the packings here (a rerun reads them back)")
    args = ap.parse_args()
    stages = tuple(float(s) for s in args.stages.split(","))
    load0 = os.getloadavg()[0]
    res = {p: run(p, args.n, args.m, args.law, stages, args.out) for p in ("initial", "search")}
    print(f"N = {args.n}, {args.law}, {args.m} packings per protocol (seeds 0..{args.m - 1}), "
          f"stages {args.stages}, load average {load0:.1f} -> {os.getloadavg()[0]:.1f}\n")
    for p, (packs, el) in res.items():
        md, fire = steps(packs)
        print(f"- pi0_stage={p!r}: {md:,} MD + {fire:,} FIRE steps, {el:.0f} s")
    print()
    table = compare(tables(res["initial"][0]), tables(res["search"][0]))
    print(markdown(table.drop(columns="z")))
    print()
    print(overall(table))


if __name__ == "__main__":
    main()

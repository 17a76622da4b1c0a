"""Figures of the elastic-regime lattice statistics (paper Figs. "scalar_pF_128c",
"scalar_cF_128c", "scalar_pq_128c", "scalar_cq_128c").

Every function takes tables of :func:`gnet.analysis.tables.lattice_tables` (optionally
with a ``dist`` column: one curve or panel per spring-constant distribution, as ``gnet
elastic --dist all`` writes) and returns a ``matplotlib.figure.Figure`` built without
pyplot; :func:`gnet.plots.save_figure` writes it atomically.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from gnet._validate import as_frame
from gnet.plots.style import PALETTE, figure, hist_line, legend
from gnet.qmodel import density


def _by_dist(df: pd.DataFrame):
    if "dist" in df.columns:
        return [(d, df[df["dist"] == d]) for d in pd.unique(df["dist"])]
    return [(None, df)]


def _pick_group(df, group):
    groups = list(pd.unique(df["group"]))
    if group is None:
        return "bulk" if "bulk" in groups else groups[0]
    if group not in groups:
        raise ValueError(f"group: {group!r} is not in the table (groups: {groups})")
    return group


def plot_P_F(hist_F: pd.DataFrame):
    """P(F) of every layer group against the q-model's 4F e^{−2F}, linear (left) and
    logarithmic (right) scale, one row of panels per distribution. Shaded bands are
    ± P_err."""
    as_frame("hist_F", hist_F, ("group", "center", "P", "P_err"))
    parts = _by_dist(hist_F)
    fig, axes = figure(len(parts), 2, width=4.2, height=3.2)
    fmax = float(hist_F.loc[hist_F["P"] > 0, "bin_right"].max())
    x = np.linspace(1e-3, max(fmax, 4.0), 400)
    for row, (dist, h) in enumerate(parts):
        for col, ax in enumerate(axes[row]):
            for c, (g, d) in zip(PALETTE, h.groupby("group", sort=False)):
                hist_line(ax, d["center"], d["P"], d["P_err"], log=col == 1, color=c,
                          label=f"layers {g}")
            ax.plot(x, density(x), color="0.5", lw=2, ls="-", zorder=0,
                    label=r"q-model $4Fe^{-2F}$")
            ax.set_xlabel("F (units of the mean force)")
            ax.set_ylabel("P(F)")
            ax.set_xlim(0, max(fmax, 4.0))
            if col == 1:
                ax.set_yscale("log")
                low = min((float(np.nanmin(line.get_ydata())) for line in ax.get_lines()
                           if np.isfinite(line.get_ydata()).any()), default=1e-4)
                ax.set_ylim(min(1e-4, 0.5 * low), None)  # the merged tail stays in view
            ax.set_title(f"{dist or 'P(F)'}, {'log' if col else 'linear'} scale", fontsize=9)
    legend(axes[0][1])
    return fig


def plot_correlation(corr: pd.DataFrame, *, group: str | None = None, k_inset: int | None = None):
    """C_0(j) (or C̃_0(j) for q) of one layer group (default ``bulk``) for j = 0..L_x/2,
    one curve per distribution (left), and C_k(0) against k (right: the paper's inset, a
    panel of its own so that it covers no data; ``k_inset`` caps k). Error bars are
    ± C_err."""
    as_frame("corr", corr, ("group", "k", "j", "C", "C_err"))
    group = _pick_group(corr, group)
    quantity = corr["quantity"].iloc[0] if "quantity" in corr.columns else "F"
    sym = "C" if quantity == "F" else r"\tilde C"
    fig, axes = figure(1, 2, width=3.6, height=3.4)
    ax, kx = axes[0]
    for c, (dist, d) in zip(PALETTE, _by_dist(corr[corr["group"] == group])):
        lx = int(d["j"].max()) + 1
        c0 = d[(d["k"] == 0) & (d["j"] <= lx // 2)]
        ax.errorbar(c0["j"], c0["C"], yerr=c0["C_err"], marker="o", ms=3, color=c,
                    label=dist or group, capsize=2)
        ck = d[d["j"] == 0]
        if k_inset is not None:
            ck = ck[ck["k"] <= k_inset]
        kx.errorbar(ck["k"], ck["C"], yerr=ck["C_err"], marker="o", ms=3, color=c, capsize=2,
                    label=dist or group)
    for a in (ax, kx):
        a.axhline(0, color="0.6", lw=0.8)
    ax.set_xlabel("j (columns)")
    ax.set_ylabel(f"${sym}_0(j)$ (same row)")
    ax.set_title(f"layers {group}: along a row", fontsize=9)
    kx.set_xlabel("k (rows)")
    kx.set_ylabel(f"${sym}_k(0)$ (same column)")
    kx.set_title(f"layers {group}: down a column", fontsize=9)
    legend(kx)
    return fig


def plot_P_q(hist_q: pd.DataFrame, fits: pd.DataFrame | None = None, *,
             group: str | None = None):
    """P̃(q) of one layer group (default ``bulk``), one curve per distribution, with the
    fitted gaussians of ``fits`` (rows ``quantity == "q"``, ``model == "gaussian"``,
    ``space == "linear"``) dashed, labelled by their σ."""
    as_frame("hist_q", hist_q, ("group", "center", "P", "P_err"))
    group = _pick_group(hist_q, group)
    fig, axes = figure(1, 1, width=5.5, height=4.0)
    ax = axes[0][0]
    x = np.linspace(-0.25, 1.25, 400)
    for c, (dist, d) in zip(PALETTE, _by_dist(hist_q[hist_q["group"] == group])):
        hist_line(ax, d["center"], d["P"], d["P_err"], color=c, label=dist or group)
        if fits is not None:
            f = fits[(fits["quantity"] == "q") & (fits["model"] == "gaussian")
                     & (fits["group"] == group)]
            if "space" in f.columns:
                f = f[f["space"] == "linear"]
            if dist is not None and "dist" in f.columns:
                f = f[f["dist"] == dist]
            p = f.set_index("parameter")["value"]
            if {"S", "norm", "center"} <= set(p.index):
                ax.plot(x, p["norm"] * np.exp(-((x - p["center"]) / p["S"]) ** 2), color=c,
                        ls="--", lw=1, label=rf"gaussian $\sigma$ = {p['sigma']:.3f}")
    ax.set_xlim(-0.25, 1.25)
    ax.set_xlabel("q")
    ax.set_ylabel(r"$\tilde P(q)$")
    ax.set_title(f"layers {group}", fontsize=10)
    legend(ax)
    return fig

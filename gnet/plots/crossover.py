"""Figures of the q-model and of the elastic → q-model iteration (paper Figs.
"iter_pFq_16c", "iter_cFq_16c", "iter_dS_16c").

Every function takes the tables of :func:`gnet.crossover.ensemble_tables` (or of
:func:`gnet.analysis.tables.lattice_tables`) and returns a matplotlib ``Figure``; saving
is the caller's business. matplotlib is imported lazily (this module is import-light).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from gnet._validate import as_frame
from gnet.plots.style import PALETTE, family_colors, figure, legend
from gnet.qmodel import density


def _figure(ncols=1, width=5.0):
    fig, axes = figure(1, ncols, width=width, height=4.0)
    return fig, axes[0]


def _select(h: pd.DataFrame, group: str) -> pd.DataFrame:
    sel = h[h["group"] == group]
    if sel.empty:
        raise ValueError(f"group: {group!r} not in the histogram (has {sorted(set(h['group']))})")
    return sel


def distributions(hist_F: pd.DataFrame, hist_q: pd.DataFrame, *, group: str = "bottom",
                  ns=None):
    """P(F) (left) and P̃(q) (right) of ``group`` for the iterations ``ns`` (default: all
    in the table, which needs an ``n`` column; a table without one is drawn as a single
    curve), against the q-model's 4F e^{−2F} and uniform P̃(q) = 1 (black dashed) and
    the elastic network n = 0 (grey dashed) when present."""
    fig, (axF, axq) = _figure(2)
    for ax, h, name in ((axF, hist_F, "F"), (axq, hist_q, "q")):
        h = _select(h, group)
        if "n" not in h:
            h = h.assign(n=-1)
        chosen = sorted(set(h["n"])) if ns is None else [n for n in ns if n in set(h["n"])]
        iterated = [n for n in chosen if n > 0]
        colors, bar = family_colors(iterated, fig, ax if name == "q" else None,
                                    label="iteration n")
        color_of = dict(zip(iterated, colors))
        for n in chosen:
            d = h[h["n"] == n]
            if n == 0:
                style, label = {"color": "0.5", "ls": "--"}, "n = 0 (elastic)"
            elif n < 0:
                style, label = {"color": PALETTE[0]}, "gnet"
            else:
                style, label = {"color": color_of[n]}, (None if bar else f"n = {n}")
            ax.plot(d["center"], d["P"], label=label, **style)
        x = np.linspace(0, max(float(h["bin_right"].max()), 1.0), 400)
        if name == "F":
            ax.plot(x, density(x), "k--", label=r"q-model $4Fe^{-2F}$")
            ax.set_xlabel("F (units of the mean force)")
            ax.set_ylabel("P(F)")
            ax.set_xlim(0, min(float(h["bin_right"].max()), 5.0))
        else:
            ax.plot([0, 0, 1, 1], [0, 1, 1, 0], "k--", label="uniform target")
            ax.set_xlabel("q")
            ax.set_ylabel(r"$\tilde P(q)$")
            ax.set_xlim(-0.25, 1.25)
        ax.set_title(f"{'P(F)' if name == 'F' else 'P̃(q)'}, layers {group}", fontsize=9)
    legend(axF)
    legend(axq)
    return fig


def correlations(values: pd.DataFrame, *, group: str = "all"):
    """C_0(1), C_2(0) (left) and C̃_0(1), C̃_2(0) (right) of layer ``group`` against n,
    with error bars (the ``correlation_values`` table of
    :func:`gnet.crossover.ensemble_tables`: ``n``, ``quantity``, ``group``, ``k``, ``j``,
    ``C``, ``C_err``)."""
    from gnet.crossover import CORRELATION_VALUES

    as_frame("values", values, ("n", "quantity", "group", "k", "j", "C", "C_err"))
    sel = _select(values, group)
    fig, (a, b) = _figure(2)
    for ax, quantity, title, ylabel, mark in ((a, "F", "force-force", "$C_k(j)$", "C"),
                                              (b, "q", "q-q", r"$\tilde C_k(j)$",
                                               r"\tilde C")):
        for color, (_, k, j) in zip(PALETTE, CORRELATION_VALUES):
            d = sel[(sel["quantity"] == quantity) & (sel["k"] == k) & (sel["j"] == j)]
            d = d.sort_values("n")
            ax.errorbar(d["n"], d["C"], yerr=d["C_err"], marker="o", ms=3, color=color,
                        capsize=2, label=f"${mark}_{k}({j})$")
        ax.axhline(0, color="k", lw=0.5)
        ax.set_xlabel("iteration n")
        ax.set_ylabel(ylabel)
        ax.set_title(f"{title}, {'all rows' if group == 'all' else 'layers ' + group}",
                     fontsize=9)
        legend(ax)
    return fig


def strain_deviation(table: pd.DataFrame, fits: pd.DataFrame | None = None):
    """δS_N against n on log-log axes (n > 0), with one line per fit range of ``fits``.

    The exponent shown is the one the claims table reports (row IV.32): the mean ± standard
    error of the per-realization fits (rows ``b`` whose method starts with "mean"); the
    line has that slope, through the geometric mean of the mean δS_N over the range. A
    single realization has no such row: its one unweighted fit is drawn instead."""
    fig, (ax,) = _figure(1)
    t = table[table["n"] > 0]
    ax.errorbar(t["n"], t["dS_N"], yerr=t["dS_N_err"], fmt="o", ms=3, color=PALETTE[0],
                label=r"$\delta S_N$")
    if fits is not None and not fits.empty:
        b = fits[(fits["parameter"] == "b") & fits["method"].str.startswith("mean")]
        label = "mean of per-realization fits"
        if b.empty:
            b = fits[(fits["parameter"] == "b") & fits["method"].str.startswith("linear")
                     & fits["method"].str.contains("unweighted")]
            label = "unweighted fit"
        for color, (_, f) in zip(PALETTE[1:], b.iterrows()):
            lo, hi = int(f["n_min"]), int(f["n_max"])
            r = t[(t["n"] >= lo) & (t["n"] <= hi)]
            if r.empty:
                continue
            ln_a = float(np.mean(np.log(r["dS_N"]) - f["value"] * np.log(r["n"])))
            x = np.linspace(lo, hi, 50)
            err = f" ± {f['error']:.2f}" if np.isfinite(f["error"]) else ""
            ax.plot(x, np.exp(ln_a) * x ** f["value"], color=color,
                    label=fr"$\alpha$ = {f['value']:.2f}{err} ({label}, n = {lo}..{hi})")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("iteration n")
    ax.set_ylabel(r"$\delta S_N$")
    legend(ax, below=True)  # the fit labels are long: beside the axes they squeeze it
    return fig

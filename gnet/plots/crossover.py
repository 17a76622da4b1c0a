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


def _exponent_rows(fits: pd.DataFrame) -> list[tuple[pd.Series, float, str]]:
    """(fit row, sigma, what) of every fit range, as row IV.32 reads them: the unweighted
    fit of ln(mean δS_N) on ln n, with sigma = the per-realization exponents' standard
    error combined with the paper's ± 0.02 (:func:`gnet.crossover.exponent_sigma`). A
    single realization has no per-realization spread: its one fit and the fit's own
    error."""
    from gnet.crossover import exponent_sigma

    b = fits[fits["parameter"] == "b"]
    method = b["method"].astype(str)
    plain = b[method.str.startswith("linear") & method.str.contains("unweighted")]
    per = b[method.str.startswith("mean")]
    rows = []
    for _, f in plain.iterrows():
        same = per[(per["n_min"] == f["n_min"]) & (per["n_max"] == f["n_max"])]
        if same.empty:
            rows.append((f, float(f["error"]), "fit of the mean, its own error"))
        else:
            rows.append((f, exponent_sigma(float(same["error"].iloc[0])),
                         "fit of the mean; σ: per-realization ⊕ paper's 0.02"))
    return rows


def strain_deviation(table: pd.DataFrame, fits: pd.DataFrame | None = None):
    """δS_N against n on log-log axes (n > 0), with one line per fit range of ``fits``.

    The exponent shown is the one the claims table reports (row IV.32): the unweighted
    least-squares fit of ln(mean δS_N) on ln n over the range (its line, through the
    fit's own intercept), with σ the standard error of the per-realization exponents
    combined with the paper's ± 0.02 (:func:`gnet.crossover.exponent_sigma`). A single
    realization has no per-realization spread: its one fit with the fit's own error."""
    fig, (ax,) = _figure(1)
    t = table[table["n"] > 0]
    ax.errorbar(t["n"], t["dS_N"], yerr=t["dS_N_err"], fmt="o", ms=3, color=PALETTE[0],
                label=r"$\delta S_N$")
    rows = [] if fits is None or fits.empty else _exponent_rows(fits)
    for color, (f, sigma, what) in zip(PALETTE[1:], rows):
        lo, hi = int(f["n_min"]), int(f["n_max"])
        r = t[(t["n"] >= lo) & (t["n"] <= hi)]
        if r.empty:
            continue
        # the unweighted fit's line: ln a = mean(ln dS_N) - b mean(ln n) over its points
        ln_a = float(np.mean(np.log(r["dS_N"]) - f["value"] * np.log(r["n"])))
        x = np.linspace(lo, hi, 50)
        err = f" ± {sigma:.2f}" if np.isfinite(sigma) else ""
        ax.plot(x, np.exp(ln_a) * x ** f["value"], color=color,
                label=fr"$\alpha$ = {f['value']:.2f}{err} ({what}, n = {lo}..{hi})")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("iteration n")
    ax.set_ylabel(r"$\delta S_N$")
    legend(ax, below=True)  # the fit labels are long: beside the axes they squeeze it
    return fig

"""Figures of the network's shape: persistence diagrams with Betti curves, and the
force-chain community sizes over the resolution γ (gnet analyze --topology --communities)."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from gnet.plots.style import legend

__all__ = ["plot_community_sizes", "plot_persistence"]


def plot_persistence(diagram, betti, *, title: str = "") -> Figure:
    """Left: the β0 and β1 diagrams of the flag complex (birth against death, units of f̄;
    essential classes at death 0, open symbols); right: the Betti curves β0(f), β1(f) of
    both complexes against the threshold f/f̄ (decreasing to the right: the filtration's
    direction)."""
    fig = Figure(figsize=(10.0, 4.2), layout="constrained")
    left, right = fig.subplots(1, 2)
    flag = diagram[diagram["complex"] == "flag"]
    top = 0.0
    for k, marker in ((0, "o"), (1, "s"), (2, "^")):
        d = flag[flag["dimension"] == k]
        if d.empty:
            continue
        ess = d["essential"].to_numpy(bool)
        b, e = d["birth_fbar"].to_numpy(float), d["death_fbar"].to_numpy(float)
        dots = left.scatter(b[~ess], e[~ess], s=10, marker=marker, label=f"β{k}")
        left.scatter(b[ess], e[ess], s=22, marker=marker, facecolors="none",
                     edgecolors=dots.get_facecolor(), label=f"β{k} essential")
        top = max(top, float(b.max()))
    left.plot([0, top], [0, top], color="0.6", lw=0.8)
    left.set_xlabel("birth  f/f̄")
    left.set_ylabel("death  f/f̄")
    left.set_title("flag complex (triangles filled)", fontsize=9)
    legend(left)
    for name, style in (("flag", "-"), ("graph", ":")):
        b = betti[betti["complex"] == name]
        for k in (0, 1):
            right.step(b["threshold_fbar"], b[f"beta{k}"], where="post", ls=style,
                       label=f"β{k}, {name}")
    right.invert_xaxis()
    right.set_xlabel("threshold f/f̄")
    right.set_ylabel("Betti number")
    legend(right)
    if title:
        fig.suptitle(title, fontsize=9)
    return fig


def plot_community_sizes(table) -> Figure:
    """The number of communities of each size at every γ (all packings together):
    ``table`` has one row per community (``gamma``, ``size``) or, with a ``count``
    column, per (γ, size) with the number of such communities."""
    fig = Figure(figsize=(5.5, 4.0), layout="constrained")
    ax = fig.subplots()
    for gamma, d in table.groupby("gamma"):
        if "count" in d:
            n = d.groupby("size")["count"].sum()
            sizes, counts = n.index.to_numpy(int), n.to_numpy(int)
        else:
            sizes, counts = np.unique(d["size"].to_numpy(int), return_counts=True)
        ax.loglog(sizes, counts, marker="o", ms=3, label=f"γ = {gamma:g}")
    ax.set_xlabel("community size (particles)")
    ax.set_ylabel("communities")
    legend(ax)
    return fig

"""The house style of gnet's figures, in one place.

Every figure is a ``matplotlib.figure.Figure`` with constrained layout (titles, labels,
legends and colour bars are given room, none is cut off), colours from the Okabe–Ito
palette (distinguishable with every common colour-vision deficiency), legends outside
the data area, a colour bar instead of a legend for long ordered families (pressures,
iterations), and log-scale histogram curves that merge a run of empty bins with the
next filled one (the mean density over the run) instead of drawing a line across it at
the filled bins' level (a fake flat tail) or leaving isolated dots between gaps.
"""

from __future__ import annotations

import textwrap

import numpy as np

#: Okabe & Ito (2008) colour-blind-safe palette, black last.
PALETTE = ("#0072B2", "#E69F00", "#009E73", "#D55E00", "#CC79A7", "#56B4E9", "#F0E442",
           "#000000")
#: Sequential colour map for ordered families (perceptually uniform, colour-blind safe).
SEQUENTIAL = "viridis"
#: A family with more members than this gets a colour bar instead of legend entries.
MAX_LEGEND = 6


def figure(nrows: int = 1, ncols: int = 1, *, width: float = 5.0, height: float = 4.0,
           **subplot_kw):
    """A new ``Figure`` (no pyplot state) with constrained layout and a grid of axes.

    Returns ``(fig, axes)`` with ``axes`` a 2-D array of shape (nrows, ncols); the figure
    size is ``width`` × ``height`` inches per panel.
    """
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width * ncols, height * nrows), layout="constrained")
    axes = fig.subplots(nrows, ncols, squeeze=False, **subplot_kw)
    return fig, axes


def title(fig, text: str, *, fontsize: float = 9.0):
    """Set ``text`` as the figure title, wrapped to the figure's width so that it never
    runs off the canvas (constrained layout then makes room for every line). A mathtext
    span (``$\\delta S_N$``) is never broken across lines."""
    chars = max(20, int(fig.get_figwidth() * 72 / (0.6 * fontsize)))
    parts = text.split("$")
    glued = "$".join(p.replace(" ", "\0") if k % 2 else p for k, p in enumerate(parts))
    lines = [line.replace("\0", " ") for line in textwrap.wrap(glued, chars)]
    fig.suptitle("\n".join(lines), fontsize=fontsize)


def legend(ax, *, fontsize: float = 7.0, below: bool = False, **kwargs):
    """A legend outside the data area, to the right of ``ax`` (no entry hides a curve).
    Nothing is drawn when ``ax`` has no labelled artist.

    ``below=True`` puts it under the figure instead, centred (``fig.legend`` with
    constrained layout's "outside lower center"): for labels too long to stand beside
    a single panel without squeezing it into a strip."""
    handles, labels = ax.get_legend_handles_labels()
    if not handles:
        return None
    if below:
        return ax.figure.legend(handles, labels, loc="outside lower center", fontsize=fontsize,
                                frameon=False, **kwargs)
    kwargs.setdefault("loc", "upper left")
    kwargs.setdefault("bbox_to_anchor", (1.02, 1.0))
    kwargs.setdefault("borderaxespad", 0.0)
    return ax.legend(handles, labels, fontsize=fontsize, frameon=False, **kwargs)


def family_colors(values, fig=None, ax=None, *, label: str = "", log: bool = True):
    """One colour per value of an ordered family (pressures, iterations).

    With more than :data:`MAX_LEGEND` values and an ``ax``, a colour bar labelled
    ``label`` is added to ``fig`` beside ``ax`` and the caller should not label the curves
    (``family_colors(...)[1]`` is True then). Returns ``(colors, use_colorbar)``.
    ``log`` maps the values on a log scale (all must be > 0).
    """
    import matplotlib
    from matplotlib.colors import LogNorm, Normalize

    values = np.asarray(list(values), dtype=float)
    if values.size == 0:
        return [], False
    lo, hi = float(values.min()), float(values.max())
    if hi == lo:
        hi = lo * 10 if log else lo + 1
    norm = LogNorm(lo, hi) if log else Normalize(lo, hi)
    cmap = matplotlib.colormaps[SEQUENTIAL]
    colors = [cmap(0.9 * norm(v)) for v in values]
    bar = values.size > MAX_LEGEND and fig is not None and ax is not None
    if bar:
        from matplotlib.cm import ScalarMappable
        from matplotlib.colors import ListedColormap

        shown = ListedColormap(cmap(np.linspace(0, 0.9, 256)))
        cb = fig.colorbar(ScalarMappable(norm=norm, cmap=shown), ax=ax, pad=0.02)
        cb.set_label(label)
    return colors, bar


def with_gaps(P, empty=None):
    """``P`` as floats with NaN at empty bins (``empty`` mask, default ``P <= 0``), so
    that a plotted curve breaks there instead of joining its neighbours."""
    P = np.asarray(P, dtype=float).copy()
    mask = (P <= 0) if empty is None else np.asarray(empty, bool)
    P[mask] = np.nan
    return P


def merge_empty_bins(center, P, P_err=None):
    """Equal-width histogram bins with every run of empty bins (P <= 0) between two
    filled ones merged into the filled bin after it, for a log axis.

    The merged bin's density is the mean of its bins' P (so the integral of P over the
    merged range is kept exactly), its centre the mean of their centres and its error
    sqrt(Σ P_err²) / (bins merged). Empty bins before the first and after the last filled
    bin are dropped. On a log axis this draws the sparse tail as one line at its true
    mean density instead of isolated dots between gaps. Returns ``(center, P, P_err)``
    (``P_err`` None when not given)."""
    center = np.asarray(center, dtype=float)
    P = np.asarray(P, dtype=float)
    err = None if P_err is None else np.asarray(P_err, dtype=float)
    filled = np.flatnonzero(P > 0)
    if filled.size == 0:
        return center[:0], P[:0], None if err is None else err[:0]
    starts = np.concatenate([[filled[0]], filled[:-1] + 1])
    stops = filled + 1
    counts = stops - starts
    end = stops[-1]  # reduceat sums starts[k]:starts[k + 1], the last run up to ``end``
    c = np.add.reduceat(center[:end], starts) / counts
    p = np.add.reduceat(P[:end], starts) / counts
    e = None if err is None else np.sqrt(np.add.reduceat(err[:end] ** 2, starts)) / counts
    return c, p, e


def hist_line(ax, center, P, P_err=None, *, log: bool = False, band: bool = True, **kwargs):
    """Plot a histogram as a curve through the bin centres, with a ± ``P_err`` band.

    On a log axis (``log=True``) no line crosses an empty bin at a level it does not have:
    runs of empty bins are merged with the filled bin after them
    (:func:`merge_empty_bins`, which keeps the integral of P), so a sparse tail is one
    line at its mean density, neither a line down to P = 0 nor isolated dots.
    Returns the Line2D.
    """
    center = np.asarray(center, dtype=float)
    if log:
        center, y, P_err = merge_empty_bins(center, P, P_err)
    else:
        y = np.asarray(P, dtype=float)
    (line,) = ax.plot(center, y, **kwargs)
    if band and P_err is not None:
        e = np.asarray(P_err, dtype=float)
        lo, hi = y - e, y + e
        if log:
            lo = np.where(lo > 0, lo, np.nan)
        ax.fill_between(center, lo, hi, color=line.get_color(), alpha=0.25, lw=0)
    return line

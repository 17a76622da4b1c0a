"""The house style of gnet's figures, in one place.

Every figure is a ``matplotlib.figure.Figure`` with constrained layout (titles, labels,
legends and colour bars are given room, none is cut off), colours from the Okabe–Ito
palette (distinguishable with every common colour-vision deficiency), legends outside
the data area, a colour bar instead of a legend for long ordered families (pressures,
iterations), and histogram curves that leave a gap at an empty bin instead of drawing a
line across it (on a log axis a line over an empty bin fakes a flat tail).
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
    runs off the canvas (constrained layout then makes room for every line)."""
    chars = max(20, int(fig.get_figwidth() * 72 / (0.6 * fontsize)))
    fig.suptitle("\n".join(textwrap.wrap(text, chars)), fontsize=fontsize)


def legend(ax, *, fontsize: float = 7.0, **kwargs):
    """A legend outside the data area, to the right of ``ax`` (no entry hides a curve).
    Nothing is drawn when ``ax`` has no labelled artist."""
    handles, labels = ax.get_legend_handles_labels()
    if not handles:
        return None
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


def hist_line(ax, center, P, P_err=None, *, log: bool = False, band: bool = True, **kwargs):
    """Plot a histogram as a curve through the bin centres, with a ± ``P_err`` band.

    On a log axis (``log=True``) empty bins (P = 0) are gaps (NaN), never a line across
    them, and every bin gets a small marker so that an isolated filled bin shows.
    Returns the Line2D.
    """
    center = np.asarray(center, dtype=float)
    y = with_gaps(P) if log else np.asarray(P, dtype=float)
    if log:
        kwargs.setdefault("marker", ".")
        kwargs.setdefault("ms", 3)
    (line,) = ax.plot(center, y, **kwargs)
    if band and P_err is not None:
        e = np.asarray(P_err, dtype=float)
        lo, hi = y - e, y + e
        if log:
            lo = np.where(lo > 0, lo, np.nan)
        ax.fill_between(center, lo, hi, color=line.get_color(), alpha=0.25, lw=0)
    return line

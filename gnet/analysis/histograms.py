"""Histograms of node quantities over an ensemble of realizations: P(F) and P̃(q).

The paper (Sec. III.A) studies P(F), the distribution of the vertical force F incident
on a node from above, and P̃(q), the distribution of the fraction q sent down-left,
separately for groups of layers (rows 1-100, 201-300, 401-500 of a 500-row lattice) so
that edge and bulk can be compared. This module pools the samples of all realizations,
normalizes the pooled histogram to a density and estimates its error from the scatter
between realizations.

A *realization* here is either a lattice :class:`~gnet.ForceNetwork` (with ``row`` and
``col``) or its compact record, a mapping with 2-D arrays ``"F"`` and ``"q"`` of shape
(ly, lx) (what :func:`gnet.analysis.tables.lattice_record` returns), so that ensembles
can be stored and shipped between processes without their full networks.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd

from gnet._validate import as_array, as_int
from gnet.analysis.forces import node_F_q
from gnet.network import ForceNetwork

#: Quantities of a lattice realization that the statistics know about.
QUANTITIES = ("F", "q")
#: Default bin widths of :func:`lattice_histogram` (F in units of F̄ = 1; q dimensionless).
DEFAULT_WIDTH = {"F": 0.05, "q": 0.02}
#: The paper's layer groups for ly = 500, 1-based inclusive: top, bulk, bottom.
PAPER_GROUPS = {"top": (1, 100), "bulk": (201, 300), "bottom": (401, 500)}
PAPER_LY = 500
#: Range of the default q bins (see :func:`lattice_bins`).
Q_RANGE = (-1.0, 2.0)


def histogram(samples, bins, *, group: str = "all") -> pd.DataFrame:
    """Pooled, normalized histogram of an ensemble, with errors over realizations.

    Parameters
    ----------
    samples : sequence of 1-D arrays
        One array per realization (lengths may differ). NaN entries are dropped (e.g.
        q of the bottom row); infinite values are an error.
    bins : int or 1-D array
        Number of equal bins over the pooled range, or the bin edges (increasing).
    group : str
        Label written into the ``group`` column.

    Returns
    -------
    DataFrame
        One row per bin: ``group``, ``bin_left``, ``bin_right``, ``center``, ``P``,
        ``P_err``, ``count``.

        * ``P`` is the density of the pooled sample, count / (n_in · width), where n_in
          is the number of pooled samples inside the bins, so that Σ P·width = 1.
          Samples outside the bins are not counted; their number is ``attrs["outside"]``.
        * ``P_err`` is the standard error of the mean over realizations,
          std(P_r, ddof=1)/√R, of the per-realization densities P_r (each normalized over
          its own in-range samples; realizations with none are left out). With a
          single realization it cannot be estimated
          that way and the Poisson estimate √count / (n_in · width) is used instead;
          ``attrs["P_err_method"]`` says which.

        ``attrs``: ``realizations`` (R), ``samples`` (n_in), ``outside``, ``P_err_method``.
    """
    if isinstance(samples, np.ndarray) and samples.ndim == 1:
        raise ValueError("samples: expected a sequence of 1-D arrays, one per realization; "
                         "wrap a single realization as [array]")
    if not isinstance(samples, Sequence | np.ndarray) or len(samples) == 0:
        raise ValueError("samples: expected a non-empty sequence of 1-D arrays, one per "
                         "realization")
    clean = []
    for r, s in enumerate(samples):
        a = as_array(f"samples[{r}]", s, shape=(None,), finite=False)
        if np.isinf(a).any():
            raise ValueError(f"samples[{r}]: contains infinite values")
        clean.append(a[~np.isnan(a)])
    pooled = np.concatenate(clean)
    edges = _edges(bins, pooled)
    width = np.diff(edges)
    counts = np.array([np.histogram(a, edges)[0] for a in clean])  # (R, nbins)
    total = counts.sum(axis=0)
    n_in = int(total.sum())
    if n_in == 0:
        raise ValueError(f"samples: none of the {pooled.size} samples falls inside the bins "
                         f"[{edges[0]:g}, {edges[-1]:g}]")
    P = total / (n_in * width)
    R = len(clean)
    per = counts.sum(axis=1)
    used = per > 0  # a realization with no sample in range has no density to compare
    if used.sum() > 1:
        P_r = counts[used] / (per[used, None] * width)
        P_err = P_r.std(axis=0, ddof=1) / np.sqrt(used.sum())
        method = "sem over realizations"
    else:
        P_err = np.sqrt(total) / (n_in * width)
        method = "poisson (single realization)"
    df = pd.DataFrame({
        "group": group, "bin_left": edges[:-1], "bin_right": edges[1:],
        "center": 0.5 * (edges[:-1] + edges[1:]), "P": P, "P_err": P_err, "count": total,
    })
    df.attrs.update(realizations=R, samples=n_in, outside=int(pooled.size - n_in),
                    P_err_method=method)
    return df


def _edges(bins, pooled: np.ndarray) -> np.ndarray:
    if isinstance(bins, int | np.integer) and not isinstance(bins, bool):
        n = as_int("bins", bins, minimum=1)
        if pooled.size == 0:
            raise ValueError("samples: no finite sample to histogram")
        lo, hi = float(pooled.min()), float(pooled.max())
        if lo == hi:
            lo, hi = lo - 0.5, hi + 0.5
        return np.linspace(lo, hi, n + 1)
    edges = as_array("bins", bins, shape=(None,))
    if edges.size < 2 or np.any(np.diff(edges) <= 0):
        raise ValueError("bins: expected an integer >= 1 or at least two strictly increasing edges")
    return edges


def layer_groups(ly: int, groups=None) -> dict[str, tuple[int, int]]:
    """Named row ranges of a lattice of ``ly`` rows, 0-based and half-open.

    Parameters
    ----------
    ly : int
        Number of rows.
    groups : None, mapping or sequence, optional
        ``None``: the paper's layers 1-100, 201-300 and 401-500 (1-based, of ly = 500),
        named ``top``, ``bulk`` and ``bottom``, i.e. rows [0, 100), [200, 300),
        [400, 500); for another ly the bounds are scaled by ly/500 and rounded, and each
        group keeps at least one row. A mapping ``{name: (start, stop)}`` or a sequence
        of ``(start, stop)`` pairs (named ``"rows start-stop"``) gives other ranges,
        0-based half-open, 0 <= start < stop <= ly.

    Returns
    -------
    dict
        ``{name: (start, stop)}`` in the given order.
    """
    ly = as_int("ly", ly, minimum=1)
    if groups is None:
        out = {}
        for name, (a, b) in PAPER_GROUPS.items():
            start = int(round((a - 1) * ly / PAPER_LY))
            stop = int(round(b * ly / PAPER_LY))
            start = min(start, ly - 1)
            out[name] = (start, max(stop, start + 1))
        return out
    if isinstance(groups, Mapping):
        items = list(groups.items())
    elif isinstance(groups, Sequence) and not isinstance(groups, str):
        items = []
        for g in groups:
            if not (isinstance(g, Sequence) and len(g) == 2):
                raise ValueError(f"groups: expected (start, stop) pairs, got {g!r}")
            items.append((f"rows {g[0]}-{g[1]}", g))
    else:
        raise ValueError(f"groups: expected None, a mapping name -> (start, stop) or a list of "
                         f"(start, stop) pairs, got {groups!r}")
    if not items:
        raise ValueError("groups: no group given")
    out = {}
    for name, g in items:
        if not (isinstance(g, Sequence) and len(g) == 2):
            raise ValueError(f"groups[{name!r}]: expected a (start, stop) pair, got {g!r}")
        start = as_int(f"groups[{name!r}] start", g[0], minimum=0)
        stop = as_int(f"groups[{name!r}] stop", g[1], minimum=0)
        if not start < stop <= ly:
            raise ValueError(f"groups[{name!r}]: rows ({start}, {stop}) must satisfy "
                             f"0 <= start < stop <= ly = {ly} (0-based, stop excluded)")
        out[str(name)] = (start, stop)
    return out


def lattice_field(item, quantity: str) -> np.ndarray:
    """The (ly, lx) array of ``quantity`` (``"F"`` or ``"q"``) of one lattice realization.

    ``item`` is a lattice :class:`~gnet.ForceNetwork` (with ``row`` and ``col``; F and q
    from :func:`gnet.analysis.forces.node_F_q`) or a mapping holding the 2-D array under
    the key ``quantity``. Entry [i, j] belongs to row i (0 = top), column j. q is NaN on
    the bottom row.
    """
    if quantity not in QUANTITIES:
        raise ValueError(f"quantity: expected one of {QUANTITIES}, got {quantity!r}")
    if isinstance(item, ForceNetwork):
        F, q, _ = node_F_q(item)
        return to_grid(item, F if quantity == "F" else q)
    if isinstance(item, Mapping):
        if quantity not in item:
            raise ValueError(f"nets: a realization record has no {quantity!r} array "
                             f"(keys: {sorted(item)})")
        return np.asarray(as_array(quantity, item[quantity], shape=(None, None), finite=False))
    raise ValueError(f"nets: expected ForceNetworks or records with 'F' and 'q' arrays, "
                     f"got {type(item).__name__}")



def to_grid(net: ForceNetwork, values) -> np.ndarray:
    """Per-node ``values`` (N,) of a lattice network as an (ly, lx) array, entry [i, j]
    at the node of row i, column j (needs ``net.row`` and ``net.col`` tiling the grid)."""
    if net.row is None or net.col is None:
        raise ValueError("nets: a lattice statistic needs networks with row and col "
                         "(lattice, q-model or crossover networks)")
    ly, lx = int(net.row.max()) + 1, int(net.col.max()) + 1
    if net.n_nodes != lx * ly:
        raise ValueError(f"nets: rows and columns do not tile an {ly} x {lx} grid "
                         f"({net.n_nodes} nodes)")
    out = np.full((ly, lx), np.nan)
    out[net.row, net.col] = values
    return out


def lattice_fields(nets, quantity: str) -> np.ndarray:
    """Stack :func:`lattice_field` of every realization: shape (R, ly, lx).

    All realizations must have the same shape; infinite values are an error.
    """
    if isinstance(nets, ForceNetwork | Mapping):
        nets = [nets]
    if not isinstance(nets, Sequence) or len(nets) == 0:
        raise ValueError("nets: expected a non-empty sequence of lattice realizations")
    fields = [lattice_field(n, quantity) for n in nets]
    shapes = {f.shape for f in fields}
    if len(shapes) != 1:
        raise ValueError(f"nets: realizations of different sizes {sorted(shapes)}; "
                         "an ensemble must share lx and ly")
    stack = np.stack(fields)
    if np.isinf(stack).any():
        raise ValueError(f"nets: {quantity} contains infinite values")
    return stack


def lattice_bins(values: np.ndarray, quantity: str, width: float | None = None) -> np.ndarray:
    """Default bin edges for ``quantity``: width :data:`DEFAULT_WIDTH` (0.05 for F, 0.02
    for q), aligned on multiples of the width, covering every finite value, except that
    q bins stop at :data:`Q_RANGE` = [−1, 2]: tensile links make rare q far outside
    [0, 1], and those are counted in ``attrs["outside"]`` instead of spanning thousands
    of empty bins."""
    w = DEFAULT_WIDTH[quantity] if width is None else float(width)
    v = values[np.isfinite(values)]
    if quantity == "q":
        v = v[(v >= Q_RANGE[0]) & (v <= Q_RANGE[1])]
    if v.size == 0:
        raise ValueError(f"nets: no finite {quantity} value to histogram")
    lo = np.floor(v.min() / w) * w
    hi = np.ceil(v.max() / w) * w
    n = max(int(round((hi - lo) / w)), 1)
    return lo + w * np.arange(n + 1)


def lattice_histogram(nets, quantity: str = "F", bins=None, groups=None) -> pd.DataFrame:
    """P(F) or P̃(q) of a lattice ensemble, per layer group.

    Parameters
    ----------
    nets : sequence of realizations
        Lattice ForceNetworks or their records (see the module docstring), same size.
    quantity : {"F", "q"}
    bins : None, int or array
        Bin edges shared by all groups. ``None``: :func:`lattice_bins` over the values of
        all groups (width 0.05 for F, 0.02 for q).
    groups : see :func:`layer_groups` (default: the paper's top, bulk, bottom).

    Returns
    -------
    DataFrame
        :func:`histogram` rows for every group, stacked, plus a ``quantity`` column.
        Each group's samples are the values of its rows, one array per realization.
        ``attrs``: ``quantity``, ``realizations``, ``lx``, ``ly``, ``groups``, ``samples``
        (per group), ``outside`` (per group: samples outside the bins).
    """
    stack = lattice_fields(nets, quantity)
    R, ly, lx = stack.shape
    rows = layer_groups(ly, groups)
    if bins is None:
        sel = np.concatenate([stack[:, a:b].ravel() for a, b in rows.values()])
        bins = lattice_bins(sel, quantity)
    frames, samples, outside = [], {}, {}
    for name, (a, b) in rows.items():
        df = histogram([s[a:b].ravel() for s in stack], bins, group=name)
        samples[name] = df.attrs["samples"]
        outside[name] = df.attrs["outside"]
        frames.append(df)
    out = pd.concat(frames, ignore_index=True)
    out.insert(0, "quantity", quantity)
    out.attrs.update(quantity=quantity, realizations=R, lx=lx, ly=ly, groups=rows,
                     samples=samples, outside=outside)
    return out

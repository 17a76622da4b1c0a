"""P(F) histogram distances and the n ↔ Π matching (paper Sec. V, Fig. "hist_match"(a)).

Each MD packing at pressure Π is paired with the iteration n of the scalar network whose
P(F) is nearest (the paper: "matches in form"; Π/Π₀ = 100 ↔ n = 0, 10 ↔ 10, 1 ↔ 100).

Conventions of the tables
-------------------------
* Histograms are the tables of :func:`gnet.analysis.histograms.histogram` (columns
  ``bin_left``, ``bin_right``, ``P``, ``P_err``; ``group`` optional) stacked with a key
  column: ``n`` (iteration, integer >= 0) for networks, ``Pi`` (Π/Π₀ > 0) for MD.
  Every key holds one histogram, normalized (Σ P·width = 1), on the same bins as all
  the others: a histogram distance is only defined bin by bin. With ``align=True``
  (off by default), histograms on different but compatible bins are first put on one
  common grid: the union of all edges, without the edges that lie strictly inside some
  histogram's range without being one of its edges. Each histogram's bins are merged
  into the grid's (P averaged with the widths as weights, which is exact; errors added
  in quadrature, as for independent bins) and extended with P = P_err = 0 outside its
  own range. This aligns, e.g., the crossover's F bins (width 0.05) with the packing
  analysis's (width 0.1, both on multiples of the width) over different ranges. The
  zero padding is exact only when no sample fell outside a histogram's bins (true of
  the automatic bins of both, which cover every value); it is wrong for a histogram
  deliberately cut short, which is why the option is not the default.

Choices where the paper is silent
---------------------------------
* **Distance.** Two distances of binned densities on the same bins (widths w_i):
  ``"L1"`` D = Σ_i |P1_i − P2_i| w_i (0 for equal histograms, 2 for disjoint ones) and
  ``"KS"`` D = max_k |C1_k − C2_k|, the Kolmogorov–Smirnov distance of the binned
  cumulative distributions C_k = Σ_{i<=k} P_i w_i taken at the right bin edges (0..1).
  The matching uses L1 by default: it weighs the whole shape, tail included, whereas KS
  is dominated by the bulk of the distribution.
* **Uncertainty of a distance.** First-order propagation of ``P_err`` (no resampling),
  treating bins and the two histograms as independent: for L1,
  σ_D² = Σ_i w_i² (σ1_i² + σ2_i²) (the derivative of |x| is ±1); for KS,
  σ_D² = Σ_{i<=k*} w_i² (σ1_i² + σ2_i²) at the bin k* where the largest difference
  occurs. Independence ignores the normalization, which correlates the bins; for the
  cumulative sum this overstates the error (the variance by a factor 1/(1 − C) for
  multinomial counts).
  Note that D of two noisy histograms of the same distribution is positive, of the order
  of σ_D: that is why the matching reports a range of n rather than a single n only.
* **Range of n.** For each pressure the best n has the smallest distance D_best
  (ties: the smallest n). The range is every n with
  D_n − D_best <= z·√(σ_n² + σ_best²) (default z = 1): the n whose distance cannot be
  told apart from the best one's at z standard errors. ``n_low``/``n_high`` are the
  smallest/largest such n (the set need not be contiguous; ``within`` in the distance
  table lists it).
* **Grid resolution.** The iterations form a grid (e.g. 0, 1, 2, 5, 10, 20, 50, 100),
  so a match only locates n to within a grid cell. The cell of a positive grid value
  g_i runs between the geometric midpoints √(g_{i−1} g_i) and √(g_i g_{i+1}); the outer
  cells are mirrored in log n (the same half-step as their inner neighbour), and n = 0
  owns [0, lower edge of the smallest positive n). ``n_lower``/``n_upper`` of the
  best-match table are the lower edge of n_low's cell and the upper edge of n_high's
  cell. This needs at least two positive n.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pandas as pd

from gnet._validate import as_frame, as_positive
from gnet.analysis.compare._columns import key_column, numeric_column, require_single_group

#: Histogram distances known to :func:`histogram_distance` and :func:`match_iterations`.
METRICS = ("L1", "KS")
#: Columns a histogram table must have.
HIST_COLUMNS = ("bin_left", "bin_right", "P", "P_err")
#: Tolerance on Σ P·width = 1 and on equal bin edges (relative to the bin width).
_NORM_TOL = 1e-6
_EDGE_TOL = 1e-9


class _Hist(NamedTuple):
    left: np.ndarray
    right: np.ndarray
    P: np.ndarray
    P_err: np.ndarray


def _one_hist(name: str, df: pd.DataFrame, label: str) -> _Hist:
    """Validated arrays of one histogram (rows sorted by bin_left)."""
    require_single_group(name, df, label)
    df = df.sort_values("bin_left")
    left = numeric_column(name, df, "bin_left")
    right = numeric_column(name, df, "bin_right")
    P = numeric_column(name, df, "P", nonnegative=True)
    P_err = numeric_column(name, df, "P_err", nonnegative=True)
    width = right - left
    if np.any(width <= 0):
        raise ValueError(f"{name}: {label} has bins with bin_right <= bin_left")
    if np.any(left[1:] < right[:-1] - _EDGE_TOL * width[:-1]):
        raise ValueError(f"{name}: {label} has overlapping or repeated bins; one histogram "
                         "per key is expected (did you stack two groups or quantities?)")
    norm = float(np.sum(P * width))
    if abs(norm - 1) > _NORM_TOL:
        raise ValueError(f"{name}: {label} is not normalized (Σ P·width = {norm:.6g}, "
                         "expected 1); use gnet.analysis.histogram or divide P and P_err "
                         "by Σ P·width")
    return _Hist(left, right, P, P_err)


def _check_same_bins(a: _Hist, a_label: str, b: _Hist, b_label: str) -> None:
    if a.left.size != b.left.size:
        raise ValueError(f"bins differ: {a_label} has {a.left.size} bins, {b_label} has "
                         f"{b.left.size}; histogram both on the same edges (the bins= "
                         "argument of gnet.analysis.histogram)")
    tol = _EDGE_TOL * (a.right - a.left)
    bad = np.flatnonzero((np.abs(a.left - b.left) > tol) | (np.abs(a.right - b.right) > tol))
    if bad.size:
        i = bad[0]
        raise ValueError(f"bins differ: bin {i} is [{a.left[i]:g}, {a.right[i]:g}) in "
                         f"{a_label} but [{b.left[i]:g}, {b.right[i]:g}) in {b_label}; "
                         "histogram both on the same edges (the bins= argument of "
                         "gnet.analysis.histogram)")


def _edge_index(edges: np.ndarray, t: np.ndarray, tol: float) -> np.ndarray:
    """Indices of the values ``t`` in ``edges`` (to within ``tol``), -1 where absent."""
    j = np.clip(np.searchsorted(edges, t - tol), 0, edges.size - 1)
    return np.where(np.abs(edges[j] - t) <= tol, j, -1)


def _align(hists: dict, labels: dict) -> dict:
    """The histograms of ``hists`` (key -> _Hist) on one common grid (module docstring).

    The common grid is the union of all edges without those that fall strictly inside
    some histogram's range without being one of its edges; each histogram's bins are
    merged into the grid's bins (P weighted by width, errors in quadrature) and padded
    with zeros outside its range."""
    tol = _EDGE_TOL * min(float(np.min(h.right - h.left)) for h in hists.values())
    edges = {k: np.concatenate([h.left, h.right[-1:]]) for k, h in hists.items()}
    union = np.sort(np.concatenate(list(edges.values())))
    grid = union[np.concatenate([[True], np.diff(union) > tol])]
    keep = np.ones(grid.size, bool)
    for e in edges.values():
        inside = (grid > e[0] + tol) & (grid < e[-1] - tol)
        keep &= ~inside | (_edge_index(e, grid, tol) >= 0)
    grid = grid[keep]
    out = {}
    for k, h in hists.items():
        e = edges[k]
        lo, hi = _edge_index(grid, e[[0, -1]], tol)
        if lo < 0 or hi < 0:
            raise ValueError(f"bins differ: the range [{e[0]:g}, {e[-1]:g}) of {labels[k]} "
                             "does not start and end on edges common to all histograms, so "
                             "align=True cannot put them on one grid; histogram every system "
                             "on the same edges (the bins= argument of gnet.analysis.histogram)")
        idx = _edge_index(e, grid[lo:hi + 1], tol)
        w = h.right - h.left
        mass = np.concatenate([[0.0], np.cumsum(h.P * w)])[idx]
        var = np.concatenate([[0.0], np.cumsum((h.P_err * w) ** 2)])[idx]
        width = np.diff(grid[lo:hi + 1])
        P, E = np.zeros(grid.size - 1), np.zeros(grid.size - 1)
        P[lo:hi], E[lo:hi] = np.diff(mass) / width, np.sqrt(np.diff(var)) / width
        out[k] = _Hist(grid[:-1], grid[1:], P, E)
    return out


def _split(name: str, df, key: str) -> dict:
    """{key value: _Hist} of a stacked histogram table, all on the same bins."""
    as_frame(name, df, (key, *HIST_COLUMNS))
    keys = key_column(name, df, key)
    out = {}
    for value in np.unique(keys):
        label = f"{key}={value:g}"
        out[value] = _one_hist(name, df[keys == value], label)
    return out


def _metric(metric: str) -> str:
    if metric not in METRICS:
        raise ValueError(f"metric: expected one of {METRICS}, got {metric!r}")
    return metric


# ----------------------------------------------------------------------------------------
# distances


def _distance(P1, e1, P2, e2, width, metric: str):
    """Distance and its propagated error along the last axis (arrays broadcast)."""
    var = width**2 * (e1**2 + e2**2)
    if metric == "L1":
        d = np.sum(np.abs(P1 - P2) * width, axis=-1)
        return d, np.sqrt(np.sum(var, axis=-1))
    dC = np.abs(np.cumsum((P1 - P2) * width, axis=-1))
    k = np.argmax(dC, axis=-1)[..., None]
    cvar = np.cumsum(np.broadcast_to(var, dC.shape), axis=-1)
    return (np.take_along_axis(dC, k, axis=-1)[..., 0],
            np.sqrt(np.take_along_axis(cvar, k, axis=-1)[..., 0]))


def histogram_distance(hist1: pd.DataFrame, hist2: pd.DataFrame, *,
                       align: bool = False) -> pd.DataFrame:
    """Distances between two P(F) histograms on the same bins, with their errors.

    Parameters
    ----------
    hist1, hist2 : DataFrame
        One histogram each, as from :func:`gnet.analysis.histogram`: columns
        ``bin_left``, ``bin_right``, ``P`` (density, Σ P·width = 1), ``P_err`` (its
        standard error); ``group`` optional but single-valued. Both on the same bins.
    align : bool
        Put histograms on different but compatible bins on one common grid first
        (merge finer bins, zero-pad outside a range; see the module docstring). Off by
        default: different bins are an error.

    Returns
    -------
    DataFrame
        One row per metric of :data:`METRICS`: ``metric``, ``distance``, ``error``,
        ``bins``.

        * ``L1``: D = Σ_i |P1_i − P2_i| w_i, w_i the bin widths (in [0, 2]);
          σ_D² = Σ_i w_i² (σ1_i² + σ2_i²).
        * ``KS``: D = max_k |C1_k − C2_k|, C_k = Σ_{i<=k} P_i w_i (the binned CDFs at the
          right edges, in [0, 1]); σ_D² = Σ_{i<=k*} w_i² (σ1_i² + σ2_i²), k* the bin of
          the maximum.

        Errors: first-order propagation of ``P_err``, bins and histograms independent
        (see the module docstring). The distance is symmetric in its arguments.

    Raises
    ------
    ValueError
        Missing columns, NaN/inf or negative P or P_err, unnormalized histograms, or
        histograms on different bins.

    Examples
    --------
    >>> import pandas as pd
    >>> h1 = pd.DataFrame({"bin_left": [0.0, 1.0], "bin_right": [1.0, 2.0],
    ...                    "P": [0.5, 0.5], "P_err": [0.0, 0.0]})
    >>> h2 = h1.assign(P=[0.8, 0.2])
    >>> histogram_distance(h1, h2)[["metric", "distance"]].round(3).values.tolist()
    [['L1', 0.6], ['KS', 0.3]]
    """
    a = _one_hist("hist1", as_frame("hist1", hist1, HIST_COLUMNS), "the histogram")
    b = _one_hist("hist2", as_frame("hist2", hist2, HIST_COLUMNS), "the histogram")
    if align:
        a, b = _align({1: a, 2: b}, {1: "hist1", 2: "hist2"}).values()
    _check_same_bins(a, "hist1", b, "hist2")
    width = a.right - a.left
    rows = []
    for metric in METRICS:
        d, e = _distance(a.P, a.P_err, b.P, b.P_err, width, metric)
        rows.append({"metric": metric, "distance": float(d), "error": float(e),
                     "bins": a.left.size})
    return pd.DataFrame(rows)


# ----------------------------------------------------------------------------------------
# matching n <-> Pi


class Match(NamedTuple):
    """Result of :func:`match_iterations`: the full distance table and the best matches."""

    distances: pd.DataFrame
    best: pd.DataFrame


def _cell_edges(n_grid: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper edges of each grid value's cell (see the module docstring)."""
    pos = n_grid[n_grid > 0].astype(float)
    if pos.size < 2:
        raise ValueError(f"network_hists: iterations {n_grid.tolist()} hold fewer than two "
                         "n >= 1; the matching needs at least two to resolve n")
    ln = np.log(pos)
    mid = 0.5 * (ln[1:] + ln[:-1])
    lo = np.exp(np.concatenate([[ln[0] - (mid[0] - ln[0])], mid]))
    hi = np.exp(np.concatenate([mid, [ln[-1] + (ln[-1] - mid[-1])]]))
    if n_grid[0] == 0:
        lo, hi = np.concatenate([[0.0], lo]), np.concatenate([[lo[0]], hi])
    return lo, hi


def match_iterations(network_hists: pd.DataFrame, md_hists: pd.DataFrame, *,
                     metric: str = "L1", z: float = 1.0, align: bool = False) -> Match:
    """Match the P(F) of every MD pressure to the iteration n of the scalar network.

    Parameters
    ----------
    network_hists : DataFrame
        Histograms of the iterated networks, one per iteration, stacked with a column
        ``n`` (integer >= 0; at least two n >= 1) beside ``bin_left``, ``bin_right``,
        ``P``, ``P_err`` (``group`` optional, one value per n).
    md_hists : DataFrame
        Histograms of the MD packings, one per pressure, stacked with a column ``Pi``
        (Π/Π₀ > 0), on the same bins as the networks.
    metric : {"L1", "KS"}
        The distance (see :func:`histogram_distance`); L1 by default.
    z : float
        Width of the range of n, in standard errors of the distance difference.
    align : bool
        Put all histograms on one common grid first (merge finer bins, zero-pad outside
        a range; see the module docstring). Off by default: different bins are an error.

    Returns
    -------
    Match
        A named tuple ``(distances, best)``:

        ``distances``: one row per (Pi, n): ``Pi``, ``n``, ``metric``, ``distance``,
        ``error`` (propagated from P_err), ``within`` (n is in the range of Pi: its
        distance exceeds the best one by at most z·√(σ_n² + σ_best²)), ``best``.

        ``best``: one row per Pi (ascending): ``Pi``, ``metric``, ``n`` (smallest
        distance; ties go to the smallest n), ``distance``, ``error``, ``n_low``,
        ``n_high`` (smallest and largest n within range), ``n_within`` (how many),
        ``n_lower``, ``n_upper`` (the grid-resolution bracket: the lower cell edge of
        n_low and the upper cell edge of n_high, see the module docstring),
        ``at_grid_edge`` (the best n is the smallest or largest iteration given: the true
        match may lie beyond the grid).

    Raises
    ------
    ValueError
        Missing columns, NaN, unnormalized histograms, several groups per key, different
        bins, an unknown metric, fewer than two iterations n >= 1.
    """
    metric = _metric(metric)
    z = as_positive("z", z)
    nets = _split("network_hists", network_hists, "n")
    mds = _split("md_hists", md_hists, "Pi")
    if align:
        both = _align({**{("n", n): h for n, h in nets.items()},
                        **{("Pi", p): h for p, h in mds.items()}},
                       {**{("n", n): f"network_hists (n={n})" for n in nets},
                        **{("Pi", p): f"md_hists (Pi={p:g})" for p in mds}})
        nets = {n: both[("n", n)] for n in nets}
        mds = {p: both[("Pi", p)] for p in mds}
    n_grid = np.array(sorted(nets), dtype=np.int64)
    ref_n = n_grid[0]
    for n, h in nets.items():
        _check_same_bins(nets[ref_n], f"network_hists (n={ref_n})", h, f"network_hists (n={n})")
    for Pi, h in mds.items():
        _check_same_bins(nets[ref_n], f"network_hists (n={ref_n})", h, f"md_hists (Pi={Pi:g})")
    lo_edge, hi_edge = _cell_edges(n_grid)

    ref = nets[ref_n]
    width = ref.right - ref.left
    PN = np.stack([nets[n].P for n in n_grid])
    EN = np.stack([nets[n].P_err for n in n_grid])
    Pi_grid = np.array(sorted(mds))
    PM = np.stack([mds[p].P for p in Pi_grid])[:, None, :]
    EM = np.stack([mds[p].P_err for p in Pi_grid])[:, None, :]
    D, E = _distance(PN[None], EN[None], PM, EM, width, metric)  # (n_Pi, n_n)

    ib = np.argmin(D, axis=1)
    rows = np.arange(Pi_grid.size)
    D_best, E_best = D[rows, ib], E[rows, ib]
    within = D - D_best[:, None] <= z * np.sqrt(E**2 + E_best[:, None] ** 2)
    within[rows, ib] = True
    is_best = np.zeros_like(within)
    is_best[rows, ib] = True

    distances = pd.DataFrame({
        "Pi": np.repeat(Pi_grid, n_grid.size), "n": np.tile(n_grid, Pi_grid.size),
        "metric": metric, "distance": D.ravel(), "error": E.ravel(),
        "within": within.ravel(), "best": is_best.ravel(),
    })
    i_low = np.argmax(within, axis=1)
    i_high = n_grid.size - 1 - np.argmax(within[:, ::-1], axis=1)
    best = pd.DataFrame({
        "Pi": Pi_grid, "metric": metric, "n": n_grid[ib], "distance": D_best,
        "error": E_best, "n_low": n_grid[i_low], "n_high": n_grid[i_high],
        "n_within": within.sum(axis=1), "n_lower": lo_edge[i_low],
        "n_upper": hi_edge[i_high], "at_grid_edge": (ib == 0) | (ib == n_grid.size - 1),
    })
    attrs = {"metric": metric, "z": z, "n_grid": n_grid.tolist(), "bins": int(width.size)}
    distances.attrs.update(attrs)
    best.attrs.update(attrs)
    return Match(distances, best)


def pad_histograms(h: pd.DataFrame, key: str, unit: float = 0.1) -> pd.DataFrame:
    """Extend every histogram of ``h`` (one per ``key`` value) with empty bins of its own
    width down and up to multiples of ``unit``, so that histograms on the lattice's bins
    (width 0.05, starting anywhere on its grid) share edges with the packings' (width 0.1
    from 0). Exact: the automatic bins of both hold every sample, so P = 0 outside."""
    frames = []
    for value, d in h.groupby(key, sort=True):
        d = d.sort_values("bin_left")
        w = float((d["bin_right"] - d["bin_left"]).iloc[0])
        lo, hi = float(d["bin_left"].iloc[0]), float(d["bin_right"].iloc[-1])
        new_lo = np.floor(lo / unit + 1e-9) * unit
        new_hi = np.ceil(hi / unit - 1e-9) * unit
        below = np.arange(round((lo - new_lo) / w)) * w + new_lo
        above = np.arange(round((new_hi - hi) / w)) * w + hi
        left = np.concatenate([below, above])
        pad = pd.DataFrame({key: value, "bin_left": left, "bin_right": left + w, "P": 0.0,
                            "P_err": 0.0})
        frames.append(pd.concat([d[[key, "bin_left", "bin_right", "P", "P_err"]], pad],
                                ignore_index=True).sort_values("bin_left"))
    return pd.concat(frames, ignore_index=True)

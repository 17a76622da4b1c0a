"""Comparing iterated scalar networks with MD packings: the n ↔ Π mapping (paper Sec. V).

The paper puts the two crossovers on one axis by matching the form of P(F): each MD
packing at pressure Π is paired with the iteration n of the scalar network whose P(F)
looks the same (Fig. "hist_match"(a): Π/Π₀ = 100 ↔ n = 0, 10 ↔ 10, 1 ↔ 100), and the
pairs are summarized by Eq. "scale", Π_eq(n)/Π₀ = 100/n. It then checks the mapping by
scaling δS_N (Eq. "deviation") onto δS_MD = ⟨|δr|²/(a_i+a_j)²⟩ (a factor 0.030 at
n = 10 ↔ 10 Π₀, Fig. "hist_match"(b)), and compares the nearest-neighbour correlations
C_0(1), C_2(0), C̃_0(1), C̃_2(0) of both systems against the actual (MD) or equivalent
(networks) pressure (Fig. "correlation_comp"). The paper does not say how the matches
were judged ("matches in form"); this module makes every step a stated computation.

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
* ``Pi`` is always the pressure in units of the reference pressure Π₀ (the paper's
  Π/Π₀), for MD the applied one and for networks the equivalent one, c/n.
* Missing integers (``n`` of an MD row) are pandas ``<NA>`` (dtype ``Int64``).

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
* **Fit of Eq. "scale".** ln c_k = ln Π_k + ln n_k for every matched pair with n >= 1,
  averaged with weights 1/σ_k², σ_k = ½ ln(n_upper/n_lower); a bracket reaching down to
  n = 0 (n_lower = 0, infinite in log n) uses its upper half mirrored,
  σ_k = ln(n_upper/n_k). The pairs matched to n = 0 — the elastic network, Π_eq = ∞
  by Eq. "scale", which the paper pairs with 100 Π₀ — cannot constrain c/n and are
  left out; their pressures are in
  ``attrs["excluded_Pi"]``. The error is the weighted-mean error times the Birge ratio
  max(1, √(χ²/dof)), so that pairs scattering more than their brackets allow widen it.
"""

from __future__ import annotations

import logging
from typing import NamedTuple

import numpy as np
import pandas as pd

from gnet._validate import as_array, as_frame, as_positive
from gnet.analysis.fits import fit_power_law

log = logging.getLogger(__name__)

__all__ = ["Match", "correlation_comparison", "deviation_comparison", "equivalent_pressure",
           "fit_pressure_mapping", "histogram_distance", "match_iterations", "pad_histograms",
           "scale_deviation"]

#: Histogram distances known to :func:`histogram_distance` and :func:`match_iterations`.
METRICS = ("L1", "KS")
#: Columns a histogram table must have.
HIST_COLUMNS = ("bin_left", "bin_right", "P", "P_err")
#: Tolerance on Σ P·width = 1 and on equal bin edges (relative to the bin width).
_NORM_TOL = 1e-6
_EDGE_TOL = 1e-9
#: The four nearest-neighbour correlation values of Fig. "correlation_comp":
#: (quantity, k, j) -> name.
CORRELATION_VALUES = {
    ("F", 0, 1): "C_0(1)",
    ("F", 2, 0): "C_2(0)",
    ("q", 0, 1): "C~_0(1)",
    ("q", 2, 0): "C~_2(0)",
}


# ----------------------------------------------------------------------------------------
# validation helpers


def _column(name: str, df: pd.DataFrame, col: str, **checks) -> np.ndarray:
    try:
        values = df[col].to_numpy(dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: column {col!r} must hold numbers") from None
    return np.asarray(as_array(f"{name}[{col!r}]", values, **checks))


def _keys(name: str, df: pd.DataFrame, key: str) -> np.ndarray:
    if key == "n":
        v = _column(name, df, "n", nonnegative=True)
        if np.any(v != np.round(v)):
            raise ValueError(f"{name}: column 'n' (iteration) must hold integers >= 0")
        return v.astype(np.int64)
    return _column(name, df, key, positive=True)


def _single_group(name: str, df: pd.DataFrame, label: str) -> None:
    if "group" in df.columns and df["group"].nunique() > 1:
        groups = sorted(map(str, df["group"].unique()))
        raise ValueError(
            f"{name}: {label} holds several groups {groups}; select one first, e.g. "
            f"{name}[{name}.group == {groups[0]!r}] (the paper matches the bottom layers "
            "401-500 of the networks)")


class _Hist(NamedTuple):
    left: np.ndarray
    right: np.ndarray
    P: np.ndarray
    P_err: np.ndarray


def _one_hist(name: str, df: pd.DataFrame, label: str) -> _Hist:
    """Validated arrays of one histogram (rows sorted by bin_left)."""
    _single_group(name, df, label)
    df = df.sort_values("bin_left")
    left = _column(name, df, "bin_left")
    right = _column(name, df, "bin_right")
    P = _column(name, df, "P", nonnegative=True)
    P_err = _column(name, df, "P_err", nonnegative=True)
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
    keys = _keys(name, df, key)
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


# ----------------------------------------------------------------------------------------
# the mapping Pi_eq(n) = c / n


def _weighted_log_mean(ln_x: np.ndarray, sigma: np.ndarray) -> tuple[float, float, float]:
    """Weighted mean of ln x, its error times the Birge ratio, and χ²/dof (NaN if dof 0)."""
    w = 1.0 / sigma**2
    m = float(np.sum(w * ln_x) / np.sum(w))
    err = float(1.0 / np.sqrt(np.sum(w)))
    dof = ln_x.size - 1
    chi2_dof = float(np.sum(w * (ln_x - m) ** 2) / dof) if dof > 0 else np.nan
    if dof > 0:
        err *= max(1.0, np.sqrt(chi2_dof))
    return m, err, chi2_dof


def fit_pressure_mapping(best: pd.DataFrame) -> pd.DataFrame:
    """Fit Eq. "scale", Π_eq(n)/Π₀ = c/n, to matched pairs (the paper: c = 100).

    Parameters
    ----------
    best : DataFrame
        Matched pairs with columns ``Pi`` (Π/Π₀ > 0), ``n`` (integer >= 0), ``n_lower``,
        ``n_upper`` (the bracket of n, 0 <= n_lower <= n <= n_upper), as the ``best``
        table of :func:`match_iterations`.

    Returns
    -------
    DataFrame
        Columns ``model``, ``parameter``, ``value``, ``error``, ``low``, ``high``,
        ``pairs``, ``chi2_dof``, ``method``. Rows:

        * ``model="c/n"``, ``parameter="c"``: ln c = weighted mean of ln Π_k + ln n_k over
          the pairs with n_k >= 1, weights 1/σ_k², σ_k = ½ ln(n_upper/n_lower), or
          σ_k = ln(n_upper/n_k) when n_lower = 0 (the bracket reaches the elastic
          network: its upper half, mirrored). ``error`` = c·σ_lnc, ``low``/``high``
          = c·exp(∓σ_lnc); σ_lnc is the weighted-mean error times the Birge ratio
          max(1, √(χ²/dof)).
        * With three or more pairs, ``model="c*n^b"``: the free power law Π = c·n^b
          fitted by :func:`gnet.analysis.fits.fit_power_law` (weighted least squares of
          ln Π on ln n, errors of ln Π = σ_k, the bracket carried through the slope −1
          of Eq. "scale"), parameters ``c`` and ``b`` (Eq. "scale": b = −1), errors
          times the same Birge ratio.

        ``attrs["excluded_Pi"]``: the pressures matched to n = 0 (left out, see the
        module docstring).

    Raises
    ------
    ValueError
        Missing columns, NaN, brackets not containing n, or no pair with n >= 1.
    """
    as_frame("best", best, ("Pi", "n", "n_lower", "n_upper"))
    Pi = _keys("best", best, "Pi")
    n = _keys("best", best, "n").astype(float)
    n_lower = _column("best", best, "n_lower", nonnegative=True)
    n_upper = _column("best", best, "n_upper", nonnegative=True)
    if np.any((n_lower > n) | (n_upper <= n)):
        raise ValueError("best: every pair needs n_lower <= n < n_upper "
                         "(the output of match_iterations)")
    use = n >= 1
    excluded = Pi[~use].tolist()
    if excluded:
        log.info("fit_pressure_mapping: pairs at Pi=%s matched n = 0 are left out", excluded)
    if not use.any():
        raise ValueError("best: no matched pair has n >= 1; Eq. 'scale' (c/n) cannot be "
                         "fitted to pairs with n = 0 only")
    Pi, n, n_lower, n_upper = Pi[use], n[use], n_lower[use], n_upper[use]
    reaches_0 = n_lower == 0
    sigma = np.where(reaches_0, np.log(n_upper / n),
                     0.5 * np.log(n_upper / np.where(reaches_0, 1.0, n_lower)))
    ln_c, err, chi2_dof = _weighted_log_mean(np.log(Pi) + np.log(n), sigma)
    c = float(np.exp(ln_c))
    rows = [{"model": "c/n", "parameter": "c", "value": c, "error": c * err,
             "low": c * np.exp(-err), "high": c * np.exp(err), "pairs": int(use.sum()),
             "chi2_dof": chi2_dof,
             "method": "weighted mean of ln(Pi*n), weights 1/sigma^2 with "
                       "sigma = ln(n_upper/n_lower)/2, error x Birge ratio"}]
    if use.sum() >= 3:
        free = fit_power_law(n, Pi, yerr=Pi * sigma).set_index("parameter")
        birge = max(1.0, float(np.sqrt(free["chi2_dof"].iloc[0])))
        for p in ("a", "b"):
            v, e = float(free.loc[p, "value"]), float(free.loc[p, "error"]) * birge
            low, high = (v * np.exp(-e / v), v * np.exp(e / v)) if p == "a" else (v - e, v + e)
            rows.append({"model": "c*n^b", "parameter": "c" if p == "a" else "b",
                         "value": v, "error": e, "low": low, "high": high,
                         "pairs": int(use.sum()), "chi2_dof": float(free["chi2_dof"].iloc[0]),
                         "method": "fit_power_law of Pi on n, yerr = Pi*sigma, "
                                   "error x Birge ratio"})
    out = pd.DataFrame(rows)
    out.attrs["excluded_Pi"] = excluded
    return out


def _mapping_c(mapping) -> tuple[float, float]:
    """(c, c_err) from a number c or a :func:`fit_pressure_mapping` table."""
    if isinstance(mapping, pd.DataFrame):
        as_frame("mapping", mapping, ("model", "parameter", "value", "error"))
        row = mapping[(mapping["model"] == "c/n") & (mapping["parameter"] == "c")]
        if len(row) != 1:
            raise ValueError("mapping: expected the table of fit_pressure_mapping with one "
                             "row model='c/n', parameter='c'")
        c = as_positive("mapping c", float(row["value"].iloc[0]))
        err = float(row["error"].iloc[0])
        if not np.isfinite(err) or err < 0:
            raise ValueError(f"mapping: the error of c must be finite and >= 0, got {err}")
        return c, err
    return as_positive("mapping", mapping), 0.0


def equivalent_pressure(n, mapping=100.0, *, n0_pressure: float | None = None):
    """Π_eq(n)/Π₀ = c/n of Eq. "scale", with its error from the error of c.

    Parameters
    ----------
    n : array of int >= 0
        Iterations.
    mapping : float or DataFrame
        c itself (default the paper's 100; error 0) or the table of
        :func:`fit_pressure_mapping` (its ``c/n`` row).
    n0_pressure : float, optional
        The pressure given to n = 0, which Eq. "scale" maps to infinity; the paper's
        matching pairs n = 0 with 100 Π₀. ``None`` (default) keeps ``inf``. The error of
        an n = 0 pressure is 0 (assigned, not derived).

    Returns
    -------
    (Pi_eq, Pi_eq_err) : two float arrays of the shape of ``n``
        c/n and c_err/n.
    """
    n = np.asarray(as_array("n", n, dtype=np.int64, nonnegative=True))
    c, c_err = _mapping_c(mapping)
    zero = n == 0
    safe = np.where(zero, 1, n)
    fill = np.inf if n0_pressure is None else as_positive("n0_pressure", n0_pressure)
    return np.where(zero, fill, c / safe), np.where(zero, 0.0, c_err / safe)


# ----------------------------------------------------------------------------------------
# delta S scaling


def _per_key(name: str, df, key: str, value: str) -> pd.DataFrame:
    """Mean and error of ``value`` per ``key``: the given ``<value>_err`` when there is
    one row per key, else the mean and standard error over the rows (realizations)."""
    err_col = f"{value}_err"
    as_frame(name, df, (key, value))
    keys = _keys(name, df, key)
    v = _column(name, df, value, nonnegative=True)
    if err_col in df.columns:
        e = _column(name, df, err_col, nonnegative=True)
        if np.unique(keys).size != keys.size:
            raise ValueError(f"{name}: several rows share a {key}; with a {err_col!r} column "
                             f"give one row per {key}, or drop it to average realizations")
        out = pd.DataFrame({key: keys, value: v, err_col: e})
    else:
        g = pd.DataFrame({key: keys, value: v}).groupby(key)[value]
        out = pd.DataFrame({value: g.mean(), err_col: g.std(ddof=1) / np.sqrt(g.count())})
        out = out.reset_index()
        lone = out[err_col].isna()
        if lone.any():
            log.info("%s: %s=%s have a single row and no %r column: taken as exact "
                     "(error 0)", name, key, out.loc[lone, key].tolist(), err_col)
            out.loc[lone, err_col] = 0.0
    return out.set_index(key)


def scale_deviation(dS_N_table: pd.DataFrame, dS_MD_table: pd.DataFrame,
                    pairs: pd.DataFrame) -> pd.DataFrame:
    """The factor s with δS_MD ≈ s·δS_N at matched pairs (the paper: 0.030 at n=10 ↔ 10 Π₀).

    Parameters
    ----------
    dS_N_table : DataFrame
        Columns ``n`` and ``dS_N`` (Eq. "deviation"), optionally ``dS_N_err``. Without
        the error column the rows of one n are realizations: their mean and standard
        error (ddof=1) are used, and a key with a single row (e.g. one MD packing per
        pressure) is taken as exact, error 0: the error of s then reflects only the
        other system's scatter (the mean over pairs still sees the scatter between
        pairs through its Birge ratio). With the error column, one row per n.
    dS_MD_table : DataFrame
        Columns ``Pi`` (Π/Π₀) and ``dS_MD`` = (1/N_C) Σ |δr_ij|²/(a_i+a_j)², optionally
        ``dS_MD_err``, same rules.
    pairs : DataFrame
        Matched pairs, columns ``Pi`` and ``n`` (the ``best`` table of
        :func:`match_iterations`, or pairs given by hand such as the paper's
        ``pd.DataFrame({"Pi": [10], "n": [10]})``). Every Pi and n must be in the tables.

    Returns
    -------
    DataFrame
        One row per pair, ``scope="pair"``: ``Pi``, ``n``, ``dS_MD``, ``dS_MD_err``,
        ``dS_N``, ``dS_N_err``, ``s`` = δS_MD/δS_N, ``s_err`` = s·√((σ_MD/δS_MD)² +
        (σ_N/δS_N)²); then one row ``scope="all pairs"`` (``Pi`` NaN, ``n`` <NA>): s =
        exp of the weighted mean of ln s_k with weights (s_k/σ_k)², its error times the
        Birge ratio max(1, √(χ²/dof)), ``chi2_dof``. Column ``pairs``: how many pairs
        the row uses.

    Raises
    ------
    ValueError
        Missing columns, NaN, negative values, δS_N or δS_MD equal to 0 at a pair, a pair
        whose n or Pi is not in the tables, or a pair with zero error on both sides (the
        mean over pairs cannot weight it).
    """
    N = _per_key("dS_N_table", dS_N_table, "n", "dS_N")
    M = _per_key("dS_MD_table", dS_MD_table, "Pi", "dS_MD")
    as_frame("pairs", pairs, ("Pi", "n"))
    Pi, n = _keys("pairs", pairs, "Pi"), _keys("pairs", pairs, "n")
    missing_n = sorted(set(n.tolist()) - set(N.index))
    missing_Pi = sorted(set(Pi.tolist()) - set(M.index))
    if missing_n or missing_Pi:
        raise ValueError(f"pairs: not in the tables: n={missing_n} (dS_N_table), "
                         f"Pi={missing_Pi} (dS_MD_table)")
    dN, eN = N.loc[n, "dS_N"].to_numpy(), N.loc[n, "dS_N_err"].to_numpy()
    dM, eM = M.loc[Pi, "dS_MD"].to_numpy(), M.loc[Pi, "dS_MD_err"].to_numpy()
    if np.any(dN <= 0) or np.any(dM <= 0):
        raise ValueError("pairs: δS_N and δS_MD must be > 0 at every matched pair to form "
                         "their ratio")
    s = dM / dN
    rel = np.sqrt((eM / dM) ** 2 + (eN / dN) ** 2)
    out = pd.DataFrame({
        "scope": "pair", "Pi": Pi, "n": pd.array(n, dtype="Int64"), "dS_MD": dM,
        "dS_MD_err": eM, "dS_N": dN, "dS_N_err": eN, "s": s, "s_err": s * rel,
        "pairs": 1, "chi2_dof": np.nan,
    })
    if np.any(rel == 0):
        raise ValueError("pairs: a pair has zero error on δS_N and δS_MD; the mean over "
                         "pairs needs errors to weight them")
    ln_s, err, chi2_dof = _weighted_log_mean(np.log(s), rel)
    total = pd.DataFrame({
        "scope": ["all pairs"], "Pi": [np.nan], "n": pd.array([pd.NA], dtype="Int64"),
        "dS_MD": [np.nan], "dS_MD_err": [np.nan], "dS_N": [np.nan], "dS_N_err": [np.nan],
        "s": [np.exp(ln_s)], "s_err": [np.exp(ln_s) * err], "pairs": [s.size],
        "chi2_dof": [chi2_dof],
    })
    return pd.concat([out, total], ignore_index=True)


def deviation_comparison(dS_N_table: pd.DataFrame, dS_MD_table: pd.DataFrame, mapping,
                         s: float, *, n0_pressure: float | None = None) -> pd.DataFrame:
    """δS_MD and s·δS_N against the actual or equivalent pressure (Fig. "hist_match"(b)).

    Parameters
    ----------
    dS_N_table, dS_MD_table : DataFrame
        As in :func:`scale_deviation`.
    mapping : float or DataFrame
        c of Eq. "scale" or the table of :func:`fit_pressure_mapping`.
    s : float
        The scale factor applied to δS_N (e.g. the ``s`` of :func:`scale_deviation`).
    n0_pressure : float, optional
        Pressure given to n = 0 (see :func:`equivalent_pressure`).

    Returns
    -------
    DataFrame
        Columns ``system`` ("MD" | "network"), ``n`` (<NA> for MD), ``Pi``, ``Pi_err``,
        ``pressure`` ("actual" | "equivalent"), ``dS`` (δS_MD, or s·δS_N), ``dS_err``
        (likewise scaled by s; the error of s is not included). MD rows first, each
        system by ascending Pi.
    """
    N = _per_key("dS_N_table", dS_N_table, "n", "dS_N")
    M = _per_key("dS_MD_table", dS_MD_table, "Pi", "dS_MD")
    s = as_positive("s", s)
    n = N.index.to_numpy()
    Pi_eq, Pi_err = equivalent_pressure(n, mapping, n0_pressure=n0_pressure)
    md = pd.DataFrame({"system": "MD", "n": pd.array([pd.NA] * len(M), dtype="Int64"),
                       "Pi": M.index.to_numpy(), "Pi_err": 0.0, "pressure": "actual",
                       "dS": M["dS_MD"].to_numpy(), "dS_err": M["dS_MD_err"].to_numpy()})
    net = pd.DataFrame({"system": "network", "n": pd.array(n, dtype="Int64"), "Pi": Pi_eq,
                        "Pi_err": Pi_err, "pressure": "equivalent",
                        "dS": s * N["dS_N"].to_numpy(), "dS_err": s * N["dS_N_err"].to_numpy()})
    net = net.sort_values("Pi", kind="stable")
    return pd.concat([md, net], ignore_index=True)


# ----------------------------------------------------------------------------------------
# correlations


_LONG_HINT = (" (long correlation tables: the correlation_values table of "
              "gnet.crossover.ensemble_tables, or correlation_F and correlation_q stacked)")


def _correlation_values(name: str, df, key: str) -> pd.DataFrame:
    """The four values of :data:`CORRELATION_VALUES` per key, validated."""
    df = as_frame(name, df, (key, "quantity", "k", "j", "C", "C_err"), hint=_LONG_HINT)
    keys = _keys(name, df, key)
    k = _column(name, df, "k")
    j = _column(name, df, "j")
    quantity = df["quantity"].astype(str).to_numpy()
    rows = []
    for value in np.unique(keys):
        at = keys == value
        _single_group(name, df[at], f"{key}={value:g}")
        for (q, kk, jj), label in CORRELATION_VALUES.items():
            hit = np.flatnonzero(at & (quantity == q) & (k == kk) & (j == jj))
            if hit.size != 1:
                what = "no row" if hit.size == 0 else f"{hit.size} rows"
                raise ValueError(f"{name}: {what} for {label} (quantity={q!r}, k={kk}, "
                                 f"j={jj}) at {key}={value:g}; expected exactly one")
            rows.append(hit[0])
    sel = df.iloc[rows]
    at = f"{name} (the values {sorted(set(CORRELATION_VALUES.values()))})"
    C_err = _column(at, sel, "C_err", finite=False)
    if np.any(np.isinf(C_err) | (C_err < 0)):
        raise ValueError(f"{at}['C_err']: negative or infinite values; expected errors >= 0 "
                         "(NaN: unknown)")
    return pd.DataFrame({
        key: keys[rows], "quantity": quantity[rows], "k": k[rows].astype(np.int64),
        "j": j[rows].astype(np.int64),
        "C": _column(at, sel, "C"),
        "C_err": C_err,
    })


def correlation_comparison(network_corr: pd.DataFrame, md_corr: pd.DataFrame, mapping, *,
                           n0_pressure: float | None = None) -> pd.DataFrame:
    """C_0(1), C_2(0), C̃_0(1), C̃_2(0) of networks and MD against pressure
    (Fig. "correlation_comp").

    Parameters
    ----------
    network_corr : DataFrame
        Correlations of the iterated networks: columns ``n``, ``quantity`` ("F" or "q"),
        ``k`` (row separation), ``j`` (column offset), ``C``, ``C_err`` (as
        :func:`gnet.analysis.correlations.lattice_correlation`, stacked over n and
        quantity, or the ``correlation_values`` table of
        :func:`gnet.crossover.ensemble_tables` with one layer group selected; ``group``
        optional, one value per n). Other (k, j) rows are ignored.
    md_corr : DataFrame
        The same for the MD packings, with ``Pi`` (Π/Π₀) instead of ``n`` (k and j in the
        packing analysis's lag units: j in mean diameters 2 a_D).
    mapping : float or DataFrame
        c of Eq. "scale" or the table of :func:`fit_pressure_mapping`: networks are
        placed at Π_eq = c/n (error c_err/n).
    n0_pressure : float, optional
        Pressure given to n = 0 (default inf, see :func:`equivalent_pressure`).

    Returns
    -------
    DataFrame
        One row per (system, pressure, value): ``system`` ("MD" | "network"), ``n``
        (<NA> for MD), ``Pi`` (actual, or equivalent), ``Pi_err`` (0 for MD),
        ``pressure`` ("actual" | "equivalent"), ``quantity`` (F: C_k(j), q: C̃_k(j)),
        ``k``, ``j`` (the values of :data:`CORRELATION_VALUES`), ``C``, ``C_err`` (passed
        through: NaN where the input has no error estimate, as for a single packing). MD
        rows first; within a system by ascending Pi, then quantity, k, j.

    Raises
    ------
    ValueError
        Missing columns, NaN in a key, k, j or one of the four C values (other rows may
        hold NaN), infinite or negative C_err, several groups per key, or a key lacking
        one of the four values.
    """
    net = _correlation_values("network_corr", network_corr, "n")
    md = _correlation_values("md_corr", md_corr, "Pi")
    Pi_eq, Pi_err = equivalent_pressure(net["n"].to_numpy(), mapping, n0_pressure=n0_pressure)
    net = net.assign(system="network", n=pd.array(net["n"], dtype="Int64"), Pi=Pi_eq,
                     Pi_err=Pi_err, pressure="equivalent")
    md = md.assign(system="MD", n=pd.array([pd.NA] * len(md), dtype="Int64"), Pi_err=0.0,
                   pressure="actual")
    cols = ["system", "n", "Pi", "Pi_err", "pressure", "quantity", "k", "j", "C", "C_err"]
    frames = [d[cols].sort_values(["Pi", "quantity", "k", "j"], kind="stable")
              for d in (md, net)]
    return pd.concat(frames, ignore_index=True)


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

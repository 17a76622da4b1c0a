"""Statistics over realizations: per-realization histograms, bootstraps over
realizations, the noise level of a distance between distributions, a peak test.

The noise of an ensemble comes from the measured scatter of its realizations, never
from a fixed number: the histograms of each realization are kept
(:func:`realization_counts`, on the fixed grids :data:`EDGES`, which coincide with the
bins of :func:`gnet.analysis.histograms.lattice_bins`), and :func:`l1_test` resamples
realizations with replacement to get the distribution of the L1 distance that sampling
noise alone gives for ensembles of the sizes compared. :func:`bootstrap_fit` does the
same for the parameters of a histogram fit, so that the error of a fit is the scatter
over realizations, not the fit's covariance. :func:`mean_se` is the mean and standard
error over realizations of one scalar. The claims of :mod:`gnet.claims` take their
noise levels and fit errors from here.

Units: F in units of the mean node force (F̄ = 1), q dimensionless; densities P in
1/unit of the quantity.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

#: Bin edges of the per-realization histograms: F on multiples of 0.05 in [−2, 16], q on
#: multiples of 0.02 in [−1, 2] (the grids and widths of
#: :func:`gnet.analysis.histograms.lattice_bins`, so that the non-empty bins are the
#: tables' bins). Values outside are counted in ``outside`` and left out, as
#: :func:`gnet.analysis.histograms.histogram` does.
EDGES = {"F": np.round(-2.0 + 0.05 * np.arange(361), 10),
         "q": np.round(-1.0 + 0.02 * np.arange(151), 10)}

#: Bootstrap resamples of :func:`l1_test` and :func:`bootstrap_fit`, and their fixed seed
#: (the bootstrap is part of the estimator: the same tables give the same numbers).
RESAMPLES = 100
BOOTSTRAP_SEED = 20001


def mean_se(values) -> tuple[float, float]:
    """Mean and standard error of the finite values (se NaN for fewer than 2)."""
    v = np.asarray(values, float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return math.nan, math.nan
    return float(v.mean()), float(v.std(ddof=1) / np.sqrt(v.size)) if v.size > 1 else math.nan


def realization_counts(fields, quantity: str, rows: tuple[int, int], **labels) -> pd.DataFrame:
    """Histogram counts of each realization on :data:`EDGES` ``[quantity]``.

    Parameters
    ----------
    fields : sequence of (ly, lx) arrays
        The F or q field of each realization (row 0 = top; NaN entries, such as q on the
        bottom row, are skipped).
    quantity : {"F", "q"}
    rows : (start, stop)
        0-based half-open rows of the layer group.
    **labels
        Constant columns put in front (``lx``, ``dist``, ``n``, ``group``, ...).

    Returns
    -------
    DataFrame
        Sparse long format: one row per realization and non-empty bin, columns
        ``*labels``, ``quantity``, ``realization``, ``bin`` (index into the edges),
        ``count``, and ``outside`` (values of that realization outside the grid).
    """
    edges = EDGES[quantity]
    frames = []
    for r, f in enumerate(fields):
        v = np.asarray(f, float)[rows[0]:rows[1]].ravel()
        v = v[np.isfinite(v)]
        c = np.histogram(v, edges)[0]
        nz = np.flatnonzero(c)
        frames.append(pd.DataFrame({"realization": r, "bin": nz, "count": c[nz],
                                    "outside": int(v.size - c.sum())}))
    out = pd.concat(frames, ignore_index=True)
    out.insert(0, "quantity", quantity)
    for i, (k, v) in enumerate(labels.items()):
        out.insert(i, k, v)
    return out


def dense(counts: pd.DataFrame) -> tuple[np.ndarray, np.ndarray]:
    """(R, nbins) counts and the edges from the rows of one ensemble of
    :func:`realization_counts` (one quantity, one group)."""
    q = counts["quantity"].unique()
    if len(q) != 1:
        raise ValueError(f"counts: expected one quantity, got {list(q)}")
    edges = EDGES[q[0]]
    R = int(counts["realization"].max()) + 1
    out = np.zeros((R, edges.size - 1))
    np.add.at(out, (counts["realization"].to_numpy(), counts["bin"].to_numpy()),
              counts["count"].to_numpy(float))
    return out, edges


def densities(c: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """Per-realization densities (R, nbins), each normalized over its own samples."""
    n = c.sum(axis=1, keepdims=True)
    return c / (np.where(n > 0, n, 1.0) * np.diff(edges))


def frame(c: np.ndarray, edges: np.ndarray, *, group: str = "all",
          quantity: str = "F") -> pd.DataFrame:
    """The histogram DataFrame of :func:`gnet.analysis.histograms.histogram` (pooled P,
    standard error over realizations P_err, count) of the realizations ``c`` (R, nbins),
    trimmed to the span of the non-empty bins."""
    total = c.sum(axis=0)
    w = np.diff(edges)
    P = total / (total.sum() * w)
    R = c.shape[0]
    P_err = densities(c, edges).std(axis=0, ddof=1) / np.sqrt(R) if R > 1 else \
        np.sqrt(total) / (total.sum() * w)
    nz = np.flatnonzero(total)
    s = slice(nz[0], nz[-1] + 1)
    return pd.DataFrame({"group": group, "quantity": quantity, "bin_left": edges[:-1][s],
                         "bin_right": edges[1:][s], "center": 0.5 * (edges[:-1] + edges[1:])[s],
                         "P": P[s], "P_err": P_err[s], "count": total[s]})


def _pooled(c: np.ndarray, w: np.ndarray) -> np.ndarray:
    total = c.sum(axis=-2)
    return total / (total.sum(axis=-1, keepdims=True) * w)


def _resample(c: np.ndarray, rng) -> np.ndarray:
    """RESAMPLES pooled densities of realizations drawn with replacement: (B, nbins)."""
    R = c.shape[0]
    idx = rng.integers(0, R, size=(RESAMPLES, R))
    return c[idx]  # (B, R, nbins)


def l1_test(a: np.ndarray, edges: np.ndarray, b: np.ndarray | None = None, *,
            reference=None, keep=None) -> dict:
    """L1 distance Σ |P_a − P_b| w of two ensembles (or of ``a`` and an exact density),
    with the distance that sampling noise alone gives.

    Parameters
    ----------
    a, b : (R, nbins) counts
        Realizations of the two ensembles on the same ``edges`` (b omitted: compare with
        ``reference``).
    reference : callable, optional
        The CDF of the exact distribution; its bin averages are the reference density.
    keep : (nbins,) bool, optional
        Bins entering the sum (default all).

    Returns
    -------
    dict
        ``distance`` (the observed L1), ``noise`` and ``noise_sd`` (mean and standard
        deviation of Σ |ε_a − ε_b| w over :data:`RESAMPLES` bootstrap resamples of the
        realizations, ε = resampled minus observed pooled density: the distance two
        ensembles of these sizes drawn from one distribution have), ``excess`` =
        distance − noise (the part of the distance not explained by noise),
        ``distance_sd`` (the standard deviation of the distance itself over the same
        resamples, Σ |P_a − P_b + ε_a − ε_b| w: the sampling error of the observed
        distance, which exceeds noise_sd when the two differ, since then every bin's
        noise enters with its sign instead of folded by |·|). Compare the excess with 2
        and 4 × the larger of noise_sd and distance_sd (:func:`gnet.claims.core.l1_verdict`).
    """
    w = np.diff(edges)
    keep = np.ones(w.size, bool) if keep is None else np.asarray(keep, bool)
    rng = np.random.default_rng(BOOTSTRAP_SEED)
    Pa = _pooled(a, w)
    eps = _pooled(_resample(a, rng), w) - Pa
    if b is None:
        if reference is None:
            raise ValueError("l1_test: give b or reference")
        Pb = (reference(edges[1:]) - reference(edges[:-1])) / w
    else:
        Pb = _pooled(b, w)
        eps = eps - (_pooled(_resample(b, rng), w) - Pb)
    dist = float(np.sum(np.abs(Pa - Pb)[keep] * w[keep]))
    null = np.sum(np.abs(eps)[:, keep] * w[keep], axis=1)
    boot = np.sum(np.abs(Pa - Pb + eps)[:, keep] * w[keep], axis=1)
    return {"distance": dist, "noise": float(null.mean()), "noise_sd": float(null.std(ddof=1)),
            "excess": dist - float(null.mean()), "distance_sd": float(boot.std(ddof=1))}


def bootstrap_value(c: np.ndarray, edges: np.ndarray, fn, *, group: str,
                    quantity: str):
    """``fn`` (a histogram DataFrame -> a float or a 1-d array of floats) of the pooled
    histogram of ``c`` and its standard error: the spread over :data:`RESAMPLES` bootstrap
    resamples of the realizations, as the IQR-based standard deviation (IQR/1.349), which
    a few resamples whose fit runs away cannot dominate (resamples where ``fn`` raises
    ValueError or gives a NaN are skipped; the error is NaN if fewer than half succeed).
    Returns (value, error), floats or arrays as ``fn`` gives."""
    def one(cc):
        return np.asarray(fn(frame(cc, edges, group=group, quantity=quantity)), float)

    value = one(c)
    rng = np.random.default_rng(BOOTSTRAP_SEED)
    vals = []
    for cc in _resample(c, rng):
        try:
            vals.append(one(cc))
        except ValueError:
            continue
    vals = np.asarray(vals, float).reshape(len(vals), -1)
    vals = vals[np.isfinite(vals).all(axis=1)]
    if vals.shape[0] < RESAMPLES // 2:
        err = np.full(value.shape, math.nan)
    else:
        q25, q75 = np.percentile(vals, [25, 75], axis=0)
        err = ((q75 - q25) / 1.349).reshape(value.shape)
    if value.ndim == 0:
        return float(value), float(err)
    return value, err


def bootstrap_fit(c: np.ndarray, edges: np.ndarray, fit, parameter, *, group: str,
                  quantity: str, **kwargs):
    """Value of ``parameter`` (a name, or a tuple of names: then arrays in that order)
    fitted to the pooled histogram of ``c`` and its standard error
    (:func:`bootstrap_value`): the error of a fit is the scatter over realizations, not
    the fit's covariance."""
    names = (parameter,) if isinstance(parameter, str) else tuple(parameter)

    def one(h):
        f = fit(h, **kwargs).set_index("parameter")["value"]
        return [float(f[n]) if n in f.index else math.nan for n in names]

    v, e = bootstrap_value(c, edges, one, group=group, quantity=quantity)
    if isinstance(parameter, str):
        return float(v[0]), float(e[0])
    return v, e


def peak_test(h: pd.DataFrame, *, at: float = 0.5, tol: float = 0.05,
              support: tuple[float, float] = (0.0, 1.0)) -> dict:
    """Does the density of histogram ``h`` have its maximum at ``at``, within ``tol``?

    Every number comes from ``tol`` (for the paper's "peaked at q = 0.5": half a unit of
    the printed 0.5's last digit) and ``support`` (the range of the law the density is
    tested against, the target q's (0, 1)), none is set by hand:

    * the peak position is the centre of the largest running mean over a window as wide
      as the tolerance band, 2 ``tol`` (the odd number of bins nearest to 2 tol / bin
      width; 5 bins of 0.02 for q), so that bin noise narrower than the band cannot
      place it;
    * the contrast is the mean density over the band [at − tol, at + tol] minus the mean
      density over the rest of ``support`` (each bin weighted by the length it shares
      with the band or the rest, so that a band edge inside a bin is exact for the
      histogram), with its error from P_err. A flat density on ``support`` has contrast
      0 within errors (and an arbitrary peak position); a density peaked at ``at`` a
      contrast many errors above 0.

    Returns
    -------
    dict
        ``peak`` (position), ``contrast``, ``contrast_err``, ``window`` (bins).
    """
    h = h.sort_values("bin_left")
    left, right = h["bin_left"].to_numpy(float), h["bin_right"].to_numpy(float)
    x = 0.5 * (left + right)
    P, e = h["P"].to_numpy(float), h["P_err"].to_numpy(float)
    width = float(np.median(right - left))
    window = max(1, int(round(2 * tol / width)))
    window += 1 - window % 2  # odd: centred on a bin
    smooth = np.convolve(P, np.ones(window) / window, mode="same")
    peak = float(x[int(np.argmax(smooth))])
    def overlap(lo, hi):
        return np.clip(np.minimum(right, hi) - np.maximum(left, lo), 0.0, None)

    a = overlap(at - tol, at + tol)
    b = overlap(*support) - overlap(max(at - tol, support[0]), min(at + tol, support[1]))
    if a.sum() <= 0 or b.sum() <= 0:
        raise ValueError(f"h: no bins inside {at} ± {tol} or elsewhere in {support}")
    e = np.nan_to_num(e)
    contrast = float(np.sum(a * P) / a.sum() - np.sum(b * P) / b.sum())
    err = float(np.sqrt(np.sum((a * e) ** 2) / a.sum() ** 2 + np.sum((b * e) ** 2) / b.sum() ** 2))
    return {"peak": peak, "contrast": contrast, "contrast_err": err, "window": window}

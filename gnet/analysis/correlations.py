"""Spatial correlations of force fluctuations on a lattice: the paper's C_k(j), C̃_k(j).

The paper's Eq. "correlation" (Sec. III.A):

    C_k(j) = 1/(L_y − k) Σ_l [ Σ_m δF_{l,m} δF_{l+k,m+j} / Σ_m δF_{l,m}² ],

with δF = F − F̄, l and m the row (layer) and column, k and j the vertical and horizontal
separations; C̃_k(j) is the same with q. C_0(0) = 1 by construction. Because every row
of a lattice carries the same total force L_x F̄, Σ_m δF_{l,m} = 0 on every row and hence
Σ_j C_k(j) = 0 for every k (the "sum rule"). The double sum over l and m, weighted by
1/Σ_m δF_{l,m}², is a cross-correlation periodic along the rows and open across them,
computed here for all k and j at once by one 2-D FFT per realization (the rows padded
to n + k_max so that no lag wraps around); the tests check it against the direct double
sum.

Choices where the paper is silent
---------------------------------
* F̄ and q̄ are the means over all nodes of each realization that have the quantity
  (F̄ = 1 exactly on normalized lattices; q̄ over every row but the bottom one).
* Within a layer group [a, b) both rows of a pair lie in the group: l = a .. b−1−k, so
  the average runs over b − a − k rows (the paper's L_y − k for the whole lattice).
* j is the offset of the column *index*, j = 0 .. L_x − 1 (periodic; C_k(L_x − j) is
  the mirror of C_k(j)). For odd k the rows are staggered by half a column, so the
  horizontal distance is j ± ½ there, as in the paper's indexing.
* Rows where the quantity is undefined (NaN: q of the bottom row) or constant
  (Σ_m δ² = 0, e.g. a uniformly loaded top row) are left out of the average; their
  number is in ``attrs["skipped_pairs"]``.
* C is the mean over all (realization, row) pairs, C_err the standard error of the
  per-realization means over realizations (NaN for a single realization, which gives
  no such estimate; ``attrs["C_err_method"]`` says so).
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from scipy.fft import next_fast_len

from gnet._validate import as_array, as_int
from gnet.analysis.histograms import lattice_fields, layer_groups

#: Default largest vertical separation k of :func:`lattice_correlation`.
DEFAULT_K_MAX = 20


def correlation(delta, k_max: int, *, group: str = "all") -> pd.DataFrame:
    """C_k(j) of fluctuation fields, for k = 0..k_max and j = 0..L_x−1, by FFT.

    Parameters
    ----------
    delta : array (R, n_rows, L_x)
        Fluctuations δ = value − mean of R realizations on n_rows consecutive rows of
        L_x periodic columns. NaN marks an undefined value; a row holding one is left out,
        and so is a constant row (fluctuations at round-off level, rms < 1e-12 of the
        realization's largest |δ|), for which C is undefined.
    k_max : int
        Largest vertical separation, 0 <= k_max < n_rows.
    group : str
        Label of the ``group`` column.

    Returns
    -------
    DataFrame
        Columns ``group``, ``k``, ``j``, ``C``, ``C_err``, ``pairs`` (the number of
        (realization, row) pairs averaged). See the module docstring for the choices.
    """
    d = as_array("delta", delta, shape=(None, None, None), finite=False)
    R, n_rows, lx = d.shape
    if R == 0 or n_rows == 0 or lx == 0:
        raise ValueError(f"delta: expected a non-empty (R, n_rows, L_x) array, got {d.shape}")
    if np.isinf(d).any():
        raise ValueError("delta: contains infinite values")
    k_max = as_int("k_max", k_max, minimum=0)
    if k_max >= n_rows:
        raise ValueError(f"k_max: {k_max} needs at least {k_max + 1} rows, group {group!r} "
                         f"has {n_rows}; lower k_max or use larger groups")
    clean, row_ok, weight = _row_weights(d)
    # X_r(k, j) = Σ_l w_l Σ_m δ_l[m] δ_{l+k}[m+j]: a cross-correlation periodic in m and
    # open in l, done by one 2-D FFT per realization; padding the rows to n_rows + k_max
    # keeps lags up to k_max free of wrap-around. Left-out rows are zero in both factors.
    size = (next_fast_len(n_rows + k_max), lx)
    left = np.fft.rfftn(clean * weight[..., None], s=size, axes=(1, 2))
    right = np.fft.rfftn(clean, s=size, axes=(1, 2))
    per_sum = np.fft.irfftn(np.conj(left) * right, s=size, axes=(1, 2))[:, : k_max + 1]
    pairs_r = np.stack([(row_ok[:, : n_rows - k] & row_ok[:, k:]).sum(axis=1)
                        for k in range(k_max + 1)], axis=1)  # (R, k_max + 1)
    pairs = pairs_r.sum(axis=0)
    skipped = int(sum(R * (n_rows - k) for k in range(k_max + 1)) - pairs.sum())
    if np.any(pairs == 0):
        k = int(np.flatnonzero(pairs == 0)[0])
        raise ValueError(f"delta: group {group!r} has no row pair at k = {k} with a "
                         "defined, non-constant quantity (NaN rows are left out)")
    C = per_sum.sum(axis=0) / pairs[:, None]
    C_err = np.full((k_max + 1, lx), np.nan)
    for k in range(k_max + 1):
        used = pairs_r[:, k] > 0
        if used.sum() > 1:
            per = per_sum[used, k] / pairs_r[used, k, None]
            C_err[k] = per.std(axis=0, ddof=1) / np.sqrt(used.sum())
    ks = np.repeat(np.arange(k_max + 1), lx)
    out = pd.DataFrame({"group": group, "k": ks, "j": np.tile(np.arange(lx), k_max + 1),
                        "C": C.ravel(), "C_err": C_err.ravel(), "pairs": pairs[ks]})
    out.attrs.update(realizations=R, k_max=k_max, skipped_pairs=skipped,
                     C_err_method="sem over realizations" if R > 1 else
                     "none (single realization)")
    return out


def _row_weights(d: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(clean, row_ok, weight)`` of fluctuation fields d (R, n_rows, L_x): d with the
    left-out rows zeroed, which rows are used, and 1/Σ_m δ_l² (0 for a left-out row)."""
    R, n_rows, lx = d.shape
    row_ok = ~np.isnan(d).any(axis=2)
    clean = np.where(row_ok[..., None], d, 0.0)
    norm = np.einsum("rlm,rlm->rl", clean, clean)
    # a row whose fluctuations are round-off (rms below 1e-12 of the realization's largest
    # |δ|, e.g. the q-model's uniformly loaded top row) is constant: left out like NaN rows
    scale = np.abs(clean).reshape(R, -1).max(axis=1)
    row_ok &= norm > lx * (1e-12 * scale[:, None]) ** 2
    weight = np.where(row_ok, 1.0 / np.where(row_ok, norm, 1.0), 0.0)
    return clean, row_ok, weight


def correlation_at(delta, lags) -> np.ndarray:
    """C_k(j) at a few lags (k, j) only, by the direct double sum: no FFT, no table.

    The same quantity as :func:`correlation` (same left-out rows, same average over
    (realization, row) pairs), equal to it to round-off (tested), for loops that need one
    or two values per field, such as every network of a crossover run.

    Parameters
    ----------
    delta : array (R, n_rows, L_x)
        Fluctuation fields, as for :func:`correlation` (not re-validated: pass arrays
        from :func:`fluctuations`).
    lags : sequence of (k, j)
        Separations, k >= 0 vertical, j horizontal (periodic, taken mod L_x).

    Returns
    -------
    (len(lags),) float
        C_k(j); NaN for a lag with k >= n_rows or with some separation k' <= k at which
        no row pair is usable (where :func:`correlation` refuses a k_max >= k').
    """
    d = np.asarray(delta, dtype=float)
    n_rows = d.shape[1]
    clean, row_ok, weight = _row_weights(d)
    out = np.full(len(lags), np.nan)
    k_top = min(max((k for k, _ in lags), default=0), n_rows - 1)
    pairs = [int((row_ok[:, : n_rows - k] & row_ok[:, k:]).sum()) for k in range(k_top + 1)]
    usable = np.cumprod([p > 0 for p in pairs]).astype(bool)
    for t, (k, j) in enumerate(lags):
        if k < n_rows and usable[k]:
            ahead = np.roll(clean[:, k:], -j, axis=2)  # ahead[..., m] = δ_{l+k}[m + j]
            s = np.einsum("rl,rlm,rlm->", weight[:, : n_rows - k], clean[:, : n_rows - k], ahead)
            out[t] = s / pairs[k]
    return out


def fluctuations(fields: np.ndarray) -> np.ndarray:
    """δ = value − mean of each realization of a (R, ly, lx) stack (mean over its finite
    entries, NaN kept as NaN)."""
    mean = np.nanmean(fields.reshape(fields.shape[0], -1), axis=1)
    return fields - mean[:, None, None]


def lattice_correlation(nets, quantity: str = "F", k_max: int | None = None,
                        groups=None) -> pd.DataFrame:
    """C_k(j) (``quantity="F"``) or C̃_k(j) (``"q"``) of a lattice ensemble, per layer group.

    Parameters
    ----------
    nets : sequence of realizations
        Lattice ForceNetworks or their records (see :mod:`gnet.analysis.histograms`).
    quantity : {"F", "q"}
    k_max : int, optional
        Largest vertical separation; default min(20, smallest group's rows − 2), which
        leaves a pair at every k for q too (undefined on the bottom row).
    groups : see :func:`gnet.analysis.histograms.layer_groups`.

    Returns
    -------
    DataFrame
        Columns ``quantity``, ``group``, ``k``, ``j``, ``C``, ``C_err``, ``pairs``.
        ``attrs``: ``quantity``, ``realizations``, ``lx``, ``ly``, ``groups``, ``k_max``,
        ``skipped_pairs`` (per group), ``C_err_method``.
    """
    stack = lattice_fields(nets, quantity)
    R, ly, lx = stack.shape
    rows = layer_groups(ly, groups)
    smallest = min(b - a for a, b in rows.values())
    if k_max is None:  # one row spare: q is undefined on the bottom row
        k_max = max(min(DEFAULT_K_MAX, smallest - 2), 0)
    delta = fluctuations(stack)
    frames, skipped = [], {}
    for name, (a, b) in rows.items():
        df = correlation(delta[:, a:b], k_max, group=name)
        skipped[name] = df.attrs["skipped_pairs"]
        frames.append(df)
    out = pd.concat(frames, ignore_index=True)
    out.insert(0, "quantity", quantity)
    out.attrs.update(quantity=quantity, realizations=R, lx=lx, ly=ly, groups=rows,
                     k_max=int(k_max), skipped_pairs=skipped,
                     C_err_method=frames[0].attrs["C_err_method"])
    return out

"""The pressure mapping of Eq. "scale", Π_eq(n)/Π₀ = c/n (paper Sec. V: c = 100).

Fitted to the matched pairs of :func:`gnet.analysis.compare.matching.match_iterations`,
it places every network n at the equivalent pressure c/n.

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

import numpy as np
import pandas as pd

from gnet._validate import as_array, as_frame, as_positive
from gnet.analysis.compare._columns import key_column, numeric_column
from gnet.analysis.fits import fit_power_law

log = logging.getLogger(__name__)


def weighted_log_mean(ln_x: np.ndarray, sigma: np.ndarray) -> tuple[float, float, float]:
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
    Pi = key_column("best", best, "Pi")
    n = key_column("best", best, "n").astype(float)
    n_lower = numeric_column("best", best, "n_lower", nonnegative=True)
    n_upper = numeric_column("best", best, "n_upper", nonnegative=True)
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
    ln_c, err, chi2_dof = weighted_log_mean(np.log(Pi) + np.log(n), sigma)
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

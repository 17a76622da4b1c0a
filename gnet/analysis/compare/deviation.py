"""δS_N of the networks against δS_MD of the packings (paper Sec. V, Fig. "hist_match"(b)).

The paper scales δS_N (Eq. "deviation") onto δS_MD = ⟨|δr|²/(a_i+a_j)²⟩ at a matched
pair (a factor 0.030 at n = 10 ↔ 10 Π₀) and compares both against the actual (MD) or
equivalent (networks, :func:`gnet.analysis.compare.mapping.equivalent_pressure`)
pressure.
"""

from __future__ import annotations

import logging

import numpy as np
import pandas as pd

from gnet._validate import as_frame, as_positive
from gnet.analysis.compare._columns import key_column, numeric_column
from gnet.analysis.compare.mapping import equivalent_pressure, weighted_log_mean

log = logging.getLogger(__name__)


def _per_key(name: str, df, key: str, value: str) -> pd.DataFrame:
    """Mean and error of ``value`` per ``key``: the given ``<value>_err`` when there is
    one row per key, else the mean and standard error over the rows (realizations)."""
    err_col = f"{value}_err"
    as_frame(name, df, (key, value))
    keys = key_column(name, df, key)
    v = numeric_column(name, df, value, nonnegative=True)
    if err_col in df.columns:
        e = numeric_column(name, df, err_col, nonnegative=True)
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
    Pi, n = key_column("pairs", pairs, "Pi"), key_column("pairs", pairs, "n")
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
    ln_s, err, chi2_dof = weighted_log_mean(np.log(s), rel)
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

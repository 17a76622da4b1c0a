"""The nearest-neighbour correlations of networks and packings against pressure (paper
Sec. V, Fig. "correlation_comp"): C_0(1), C_2(0), C̃_0(1), C̃_2(0) of both systems at the
actual (MD) or equivalent (networks, Π_eq = c/n) pressure.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from gnet._validate import as_frame
from gnet.analysis.compare._columns import key_column, numeric_column, require_single_group
from gnet.analysis.compare.mapping import equivalent_pressure

#: The four nearest-neighbour correlation values of Fig. "correlation_comp":
#: (quantity, k, j) -> name.
CORRELATION_VALUES = {
    ("F", 0, 1): "C_0(1)",
    ("F", 2, 0): "C_2(0)",
    ("q", 0, 1): "C~_0(1)",
    ("q", 2, 0): "C~_2(0)",
}


_LONG_HINT = (" (long correlation tables: the correlation_values table of "
              "gnet.crossover.ensemble_tables, or correlation_F and correlation_q stacked)")


def _correlation_values(name: str, df, key: str) -> pd.DataFrame:
    """The four values of :data:`CORRELATION_VALUES` per key, validated."""
    df = as_frame(name, df, (key, "quantity", "k", "j", "C", "C_err"), hint=_LONG_HINT)
    keys = key_column(name, df, key)
    k = numeric_column(name, df, "k")
    j = numeric_column(name, df, "j")
    quantity = df["quantity"].astype(str).to_numpy()
    rows = []
    for value in np.unique(keys):
        at = keys == value
        require_single_group(name, df[at], f"{key}={value:g}")
        for (q, kk, jj), label in CORRELATION_VALUES.items():
            hit = np.flatnonzero(at & (quantity == q) & (k == kk) & (j == jj))
            if hit.size != 1:
                what = "no row" if hit.size == 0 else f"{hit.size} rows"
                raise ValueError(f"{name}: {what} for {label} (quantity={q!r}, k={kk}, "
                                 f"j={jj}) at {key}={value:g}; expected exactly one")
            rows.append(hit[0])
    sel = df.iloc[rows]
    at = f"{name} (the values {sorted(set(CORRELATION_VALUES.values()))})"
    C_err = numeric_column(at, sel, "C_err", finite=False)
    if np.any(np.isinf(C_err) | (C_err < 0)):
        raise ValueError(f"{at}['C_err']: negative or infinite values; expected errors >= 0 "
                         "(NaN: unknown)")
    return pd.DataFrame({
        key: keys[rows], "quantity": quantity[rows], "k": k[rows].astype(np.int64),
        "j": j[rows].astype(np.int64),
        "C": numeric_column(at, sel, "C"),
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

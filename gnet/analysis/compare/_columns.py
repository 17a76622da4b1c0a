"""Validated columns of the comparison tables (the inputs of :mod:`gnet.analysis.compare`)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from gnet._validate import as_array


def numeric_column(name: str, df: pd.DataFrame, col: str, **checks) -> np.ndarray:
    """Column ``col`` of table ``name`` as float64, checked as :func:`gnet._validate.as_array`
    checks (``positive=True`` …); a column of non-numbers is refused naming it."""
    try:
        values = df[col].to_numpy(dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: column {col!r} must hold numbers") from None
    return np.asarray(as_array(f"{name}[{col!r}]", values, **checks))


def key_column(name: str, df: pd.DataFrame, key: str) -> np.ndarray:
    """The matching key of a table: iteration ``n`` (integers ≥ 0) or a pressure (> 0)."""
    if key == "n":
        v = numeric_column(name, df, "n", nonnegative=True)
        if np.any(v != np.round(v)):
            raise ValueError(f"{name}: column 'n' (iteration) must hold integers >= 0")
        return v.astype(np.int64)
    return numeric_column(name, df, key, positive=True)


def require_single_group(name: str, df: pd.DataFrame, label: str) -> None:
    """Refuse a table that holds several layer groups, with the selection that fixes it."""
    if "group" in df.columns and df["group"].nunique() > 1:
        groups = sorted(map(str, df["group"].unique()))
        raise ValueError(
            f"{name}: {label} holds several groups {groups}; select one first, e.g. "
            f"{name}[{name}.group == {groups[0]!r}] (the paper matches the bottom layers "
            "401-500 of the networks)")

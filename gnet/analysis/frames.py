"""What one frame of a run is, in one row: the summary of ``frames.csv``.

:func:`frame_summary` turns a packing and its tables
(:func:`gnet.analysis.packing.packing_tables`) into the row that ``gnet analyze`` writes
per frame of a run (:mod:`gnet.runs`): counts, the force on each wall, the moments of
the normal force and, with the mechanics, the mean stress and the force chains.
"""

from __future__ import annotations

import numpy as np

from gnet.network import NodeKind

#: The packings columns of the mechanics copied into the frames table when present.
MECHANICS_COLUMNS = ("stress_xx", "stress_xy", "stress_xz", "stress_yy", "stress_yz",
                     "stress_zz", "stress_pressure", "chains", "chain_fraction",
                     "chain_load_fraction")


def wall_forces(net) -> dict:
    """Σ of the normal forces of the contacts with each wall node (the bottom and the
    top wall; the axis component for wall particles and ``fix wall/gran``, as read)."""
    out = {}
    for name, kind in (("bottom", NodeKind.BOTTOM_WALL), ("top", NodeKind.TOP_WALL)):
        wall = np.flatnonzero(net.kind == int(kind))
        at = np.isin(net.i, wall) | np.isin(net.j, wall)
        out[f"wall_force_{name}"] = float(net.force[at].sum())
    return out


def frame_summary(net, tables: dict) -> dict:
    """One row of the frames table for an analysed frame: ``N``, ``N_C``, ``Z``,
    ``rattlers`` (from ``packings``), the wall forces (:func:`wall_forces`), the mean
    and variance of the contacts' normal force ``fn`` (file units), the variance of the
    paper's F (normalized, F̄ = 1, non-rattlers), the fraction of the contact rows read
    that were tensile and, with the mechanics, :data:`MECHANICS_COLUMNS`."""
    pk = tables["packings"].iloc[0]
    parts = tables["particles"]
    F = parts.loc[~parts["rattler"].astype(bool), "F"].to_numpy(float)
    rows = net.meta.get("contacts_in_file", net.n_edges)
    tensile = (net.meta.get("negative_forces") or {}).get("count", 0)
    row = {"N": int(pk["N"]), "N_C": int(pk["N_C"]), "Z": float(pk["Z"]),
           "rattlers": int(pk["rattlers"]), **wall_forces(net),
           "mean_fn": float(net.force.mean()) if net.n_edges else float("nan"),
           "var_fn": float(net.force.var()) if net.n_edges else float("nan"),
           "var_F": float(F.var()) if F.size else float("nan"),
           "tensile_fraction": float(tensile / rows) if rows else 0.0}
    row.update({c: _number(pk[c]) for c in MECHANICS_COLUMNS if c in pk.index})
    return row


def _number(v):
    """A number as a Python int or float (records hold JSON scalars)."""
    return int(v) if isinstance(v, (int, np.integer)) else float(v)

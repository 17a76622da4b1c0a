"""Per-network summaries: the scalar numbers the paper quotes about each network.

Sec. IV.A.2 of the paper states that in the elastic networks "forces in less than 1% of
the branches are tensile, and no node ... is subject to a tensile net force", gives
σ_q per spring-constant distribution, and Sec. II defines the strain deviation δS_N
(Eq. "deviation"; ≈ 0.2 in the elastic limit, 0 for the q-model). This module measures
them for any network, one row per realization.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd

from gnet.analysis.forces import node_F_q
from gnet.network import ForceNetwork

#: Interquartile range of a unit gaussian, 2·Φ⁻¹(3/4).
IQR_PER_SIGMA = 1.3489795003921634
#: The columns of :func:`network_summary`, in order.
SUMMARY_COLUMNS = ("n_nodes", "n_edges", "mean_F", "var_F", "min_F", "mean_q", "sigma_q",
                   "sigma_q_iqr", "tensile_fraction", "negative_F_nodes", "row_total_spread",
                   "delta_S_N")


def strain_deviation(net: ForceNetwork) -> float:
    """δS_N of the paper's Eq. "deviation" of a solved scalar network.

    δS_N = ⟨(δY − ΔY)²⟩ / ΔY², the variance of the link strains δY = Y_i − Y_j (the
    displacement of an edge's first node minus that of its second, over every edge) about
    their mean ΔY, divided by ΔY². Dimensionless and independent of the displacement
    scale. Zero for the q-model network (all strains equal), about 0.2 in the elastic
    limit per the paper.

    Parameters
    ----------
    net : ForceNetwork
        A solved network (``net.displacement`` set, as :func:`gnet.laplacian.solve` and
        the lattice builders return it), with at least one edge.

    Raises
    ------
    ValueError
        No displacements, non-finite displacements, no edges, or a mean strain of 0 (the
        ratio is undefined).

    Examples
    --------
    >>> from gnet import lattice
    >>> import numpy as np
    >>> net = lattice.elastic(4, 6, k_left=np.ones((5, 4)), k_right=np.ones((5, 4)))
    >>> round(strain_deviation(net), 12)
    0.0
    """
    if not isinstance(net, ForceNetwork):
        raise ValueError(f"net: expected a ForceNetwork, got {type(net).__name__}")
    if net.displacement is None:
        raise ValueError("net: the network has no displacements; solve it first "
                         "(gnet.laplacian.solve)")
    if net.n_edges == 0:
        raise ValueError("net: the network has no edges, so no strains")
    if not np.all(np.isfinite(net.displacement)):
        raise ValueError("net: its displacements hold NaN or inf (a node not connected to "
                         "a fixed node?); δS_N needs every displacement")
    dy = net.displacement[net.i] - net.displacement[net.j]
    mean = dy.mean()
    if mean == 0:
        raise ValueError("net: the mean link strain is 0, so δS_N (variance / mean²) is "
                         "undefined; fix the boundary rows at different displacements")
    return float(np.mean((dy - mean) ** 2) / mean**2)


def network_summary(net: ForceNetwork, F=None, q=None) -> dict:
    """Scalar summaries of one network.

    ``F`` and ``q`` may be given when already computed (the per-node arrays of
    :func:`gnet.analysis.forces.node_F_q`), to save recomputing them.

    Returns
    -------
    dict
        ``n_nodes``, ``n_edges``;
        ``mean_F``, ``var_F`` (population variance), ``min_F``: of the per-node force
        from above F (:func:`gnet.node_forces`; all nodes, the top row's F being the
        force it sends down);
        ``mean_q``, ``sigma_q`` (population standard deviation): of q over the nodes that
        send force down; ``sigma_q_iqr``: the interquartile range of q / 1.349 (the
        standard deviation of a gaussian of that IQR), which the rare q far outside
        [0, 1] next to tensile links do not move, unlike ``sigma_q``;
        ``tensile_fraction``: the fraction of edges with a negative (tensile) force;
        ``negative_F_nodes``: the number of nodes with F < 0 (a tensile net force);
        ``row_total_spread``: on a lattice (``row`` set), max |row total − mean row
        total| / mean row total, which force balance makes zero to round-off; NaN for
        other networks;
        ``delta_S_N``: δS_N of Eq. "deviation" (:func:`strain_deviation`)
        when the network is scalar and solved (has displacements), NaN otherwise (e.g. a
        q-model built without displacements, or a vector contact network).
    """
    if not isinstance(net, ForceNetwork):
        raise ValueError(f"net: expected a ForceNetwork, got {type(net).__name__}")
    if F is None or q is None:
        F, q, _ = node_F_q(net)
    qv = q[np.isfinite(q)]
    if net.row is not None:
        totals = np.bincount(net.row, weights=F)
        spread = float(np.max(np.abs(totals - totals.mean())) / totals.mean())
    else:
        spread = np.nan
    solved = net.scalar and net.displacement is not None and np.all(np.isfinite(net.displacement))
    return {
        "n_nodes": net.n_nodes, "n_edges": net.n_edges,
        "mean_F": float(F.mean()), "var_F": float(F.var()), "min_F": float(F.min()),
        "mean_q": float(qv.mean()) if qv.size else np.nan,
        "sigma_q": float(qv.std()) if qv.size else np.nan,
        "sigma_q_iqr": float(np.subtract(*np.percentile(qv, [75, 25])) / IQR_PER_SIGMA)
        if qv.size else np.nan,
        "tensile_fraction": float(np.mean(net.force < 0)) if net.n_edges else np.nan,
        "negative_F_nodes": int(np.sum(F < 0)),
        "row_total_spread": spread,
        "delta_S_N": strain_deviation(net) if solved else np.nan,
    }


def summarize(nets) -> pd.DataFrame:
    """One row of :func:`network_summary` per realization, with a ``realization`` column
    (0-based index in ``nets``).

    ``nets`` holds ForceNetworks or realization records (mappings with a ``"summary"``
    dict, as :func:`gnet.analysis.tables.lattice_record` returns).
    """
    if isinstance(nets, ForceNetwork | Mapping):
        nets = [nets]
    if not isinstance(nets, Sequence) or len(nets) == 0:
        raise ValueError("nets: expected a non-empty sequence of networks or records")
    rows = []
    for r, item in enumerate(nets):
        if isinstance(item, ForceNetwork):
            s = network_summary(item)
        elif isinstance(item, Mapping) and isinstance(item.get("summary"), Mapping):
            s = dict(item["summary"])
        else:
            raise ValueError(f"nets[{r}]: expected a ForceNetwork or a record with a "
                             f"'summary' dict, got {type(item).__name__}")
        rows.append({"realization": r, **s})
    df = pd.DataFrame(rows)
    df.attrs["realizations"] = len(rows)
    return df

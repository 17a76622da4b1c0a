"""The network's matrices: the signed incidence matrix B, the weighted Laplacian
L = Bᵀ diag(k) B, and the imposed displacements as (indices, values)."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import scipy.sparse as sp

from gnet._validate import as_array, as_indices
from gnet.network import ForceNetwork


def incidence_matrix(net: ForceNetwork) -> sp.csr_matrix:
    """Signed incidence matrix B, shape (E, N): +1 at column i, −1 at column j of every
    edge, so that (B y)_e = y_i − y_j."""
    e = net.n_edges
    rows = np.repeat(np.arange(e), 2)
    cols = np.column_stack([net.i, net.j]).ravel()
    vals = np.tile([1.0, -1.0], e)
    return sp.csr_matrix((vals, (rows, cols)), shape=(e, net.n_nodes))


def laplacian_matrix(net: ForceNetwork, stiffness=None) -> sp.csr_matrix:
    """Weighted graph Laplacian L = Bᵀ diag(k) B, shape (N, N), of the network."""
    k = net.stiffness if stiffness is None else as_array(
        "stiffness", stiffness, shape=(net.n_edges,), positive=True)
    b = incidence_matrix(net)
    return (b.T @ sp.diags(k) @ b).tocsr()


def parse_fixed(fixed, n: int) -> tuple[np.ndarray, np.ndarray]:
    """``fixed`` as (indices, values): a mapping {node: y} or a pair (indices, values).

    Node indices go through :func:`gnet._validate.as_indices` (no booleans, fractions,
    negative or out-of-range nodes)."""
    if isinstance(fixed, Mapping):
        idx = as_indices("fixed", list(fixed.keys()), n, item="key")
        vals = as_array("fixed values", list(fixed.values()), shape=idx.shape)
    elif isinstance(fixed, tuple) and len(fixed) == 2:
        idx = as_indices("fixed indices", fixed[0], n)
        try:
            vals = np.broadcast_to(as_array("fixed values", fixed[1]), idx.shape)
        except ValueError as exc:
            if str(exc).startswith("fixed values"):
                raise
            raise ValueError(f"fixed values: expected one value or {idx.size} (one per fixed "
                             f"node), got shape {np.shape(fixed[1])}") from None
    else:
        raise ValueError(
            "fixed: expected a mapping {node: displacement} or a pair (indices, values), "
            f"got {type(fixed).__name__}"
        )
    if idx.size == 0:
        raise ValueError("fixed: no node is fixed; at least one displacement must be imposed")
    if np.unique(idx).size != idx.size:
        raise ValueError("fixed: a node is listed twice")
    return idx, vals


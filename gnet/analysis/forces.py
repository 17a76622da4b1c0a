"""Per-node force quantities of any network: the paper's F and q, in 2D and 3D.

For every node, from positions, the periodic lengths and the edge forces only. ẑ is the
unit vector of the network's compression axis (``net.axis``: y in 2D, z by default in
3D), pointing down; "above" is a smaller coordinate along it; n is an edge's unit normal
(the minimum-image branch vector over its length). The same code serves d = 2 and 3.

* **F**, the force along the axis incident from above: Σ f·|n·ẑ| over the edges whose
  other end is above, wall contacts included. For a ``scalar`` network the edge force
  is already vertical and is summed as it is (no |n·ẑ|). A node with nothing above it
  that is a lattice top-row node or a top wall (kinds ``TOP``/``TOP_WALL``) gets as F
  the force it sends down, as in the paper ("the top row's F is the force it passes
  down").
* **q_c** (:func:`lower_shares`), the q-model's fractions in any dimension: the share of
  a node's downward load carried by each of its lower contacts c,
  q_c = f_c|n_c·ẑ| / Σ_below f|n·ẑ|, so that Σ_c q_c = 1 over a node's lower contacts.
* **q**, the paper's 2D lower-left fraction: the share of the downward load that goes to
  the neighbours below and to the left (negative minimum-image offset along the first
  in-plane direction, x); an exactly vertical edge (a wall contact) counts half left,
  half right. In terms of q_c: q = Σ_{left c} q_c + ½ Σ_{vertical c} q_c; with two
  lower contacts, one on each side, q_c is q for the left one and 1 − q for the right
  one. In 3D, q is still the x-split (one projection of the q_c); P̃(q_c) is the
  dimension-free statistic. q is NaN where a node sends nothing down.

On the diamond lattice these are exactly the paper's F_{i,j} = f^r_{i-1,j-1} + f^l_{i-1,j}
and q_{i,j} = f^l_{i,j} / (f^l_{i,j} + f^r_{i,j}) (Eq. "division"). On a packing they are
the paper's MD definitions. Edges with both ends at the same height carry no vertical
force and are ignored.

**Friction.** F, q and q_c use the **normal** forces f only, along the contact
geometry, as the paper defines them (its scalar model carries one force per contact,
along the contact); a network's tangential forces (``net.ft``, from a file that has
them) do not enter, so F and q are the same whether or not the file had them. A wall
contact is along the axis: read from a file with tangential forces, its normal force
is the axis part of the whole force on the particle (:mod:`gnet.io`), so the bottom
wall's F is the total vertical load on it. The tangential forces enter the stress
(:mod:`gnet.analysis.mechanics`).
"""

from __future__ import annotations

import numba
import numpy as np
import pandas as pd

from gnet.network import ForceNetwork, NodeKind


def node_F_q(net: ForceNetwork) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Arrays ``(F, q, down)`` of shape (N,): force from above, left fraction, and the
    total vertical force each node sends down. See the module docstring.

    Networks that declare the edge layout of :func:`gnet.lattice.geometry`
    (``meta["layout"] == "diamond"``: elastic, q-model and crossover networks) take a
    fast path that needs no branch vectors: edge 2n is node n's left spring and 2n+1
    its right one, upper end first. It performs the same
    sums in the same order, so both paths agree bit for bit (tested)."""
    if not isinstance(net, ForceNetwork):
        raise TypeError(f"node_forces: expected a ForceNetwork, got {type(net).__name__}")
    _require_forces(net)
    if _is_lattice_layout(net):
        return _node_F_q_lattice(net)
    return _node_F_q_contacts(net)


def _require_forces(net: ForceNetwork) -> None:
    """Refuse a scalar network that was never solved.

    Scalar networks get their forces from a solve (:func:`gnet.laplacian.solve`, which
    also records the ``displacement``) or a propagation (:mod:`gnet.qmodel`, which
    records it too); one with no displacement and every edge force exactly zero is an
    unsolved network (e.g. :func:`gnet.lattice.geometry`), whose F = 0 would be
    meaningless. A vector network (a packing, ``scalar=False``) carries the forces it
    was given, which may genuinely all be zero (no load): it is accepted."""
    if (net.scalar and net.displacement is None and net.n_edges
            and not np.any(net.force)):
        raise ValueError(
            "node_forces: the network was never solved (scalar network, no displacements, "
            "every edge force 0); solve it first, e.g. gnet.laplacian.solve(net, fixed) "
            "or gnet.lattice.solve_lattice(net)")


def _is_lattice_layout(net: ForceNetwork) -> bool:
    """Whether ``net`` declares the diamond lattice's numbering (``meta["layout"] ==
    "diamond"``, set by :func:`gnet.lattice.geometry` and kept by the networks built on
    it): node n = row·lx + col, edge 2n node n's left spring and 2n+1 its right one,
    upper end first. The counts and the upper ends (edge 2n and 2n+1 start at node n)
    are checked, so a network whose edges were reordered after the build falls back to
    the general path; an edit that keeps the upper ends but swaps a node's left and
    right springs must drop the ``layout`` entry."""
    lx, ly = net.meta.get("lx"), net.meta.get("ly")
    if not (net.scalar and net.meta.get("layout") == "diamond"
            and isinstance(lx, int) and isinstance(ly, int)
            and net.n_nodes == lx * ly and net.n_edges == 2 * lx * (ly - 1)):
        return False
    return bool(np.array_equal(net.i, np.repeat(np.arange(net.n_nodes - lx), 2)))


def _node_F_q_lattice(net: ForceNetwork) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return lattice_F_q(net.i, net.j, net.force, net.n_nodes, net.meta["lx"])


@numba.njit(cache=True)
def lattice_F_q(i, j, force, n, lx):
    """``(F, q, down)`` (N,) of :func:`node_F_q` on arrays, for a network with the diamond
    lattice's layout (see :func:`_is_lattice_layout`; not checked here): edges ``i, j``
    (E,), upper end first, edge 2u node u's left spring; ``force`` (E,) compressive
    positive; ``n`` nodes, ``lx`` of them in the top row (whose F is what it sends
    down). F and down are the sums of ``np.bincount`` (in edge order, from 0), so the
    values are those of the general path bit for bit. For callers that made the arrays
    themselves (the crossover loop) and need no :class:`ForceNetwork`."""
    F = np.zeros(n)
    down = np.zeros(n)
    for e in range(force.size):
        F[j[e]] += force[e]
        down[i[e]] += force[e]
    q = np.empty(n)
    for u in range(n):
        if u < lx:
            F[u] = down[u]
        q[u] = force[2 * u] / down[u] if u < n - lx and down[u] != 0 else np.nan
    return F, q, down


def _downward(net: ForceNetwork):
    """Every edge with one end above the other, seen from its upper end: ``(edge,
    upper, lower, fv, dx_down)``, with fv = f|n·ẑ| (f for scalar networks) and dx_down
    the offset from the upper to the lower end along the first in-plane direction."""
    d = net.branch()
    dy = d[:, net.axis]
    if net.scalar:
        fv = net.force.copy()
    else:
        length = np.hypot.reduce(d, axis=1)
        with np.errstate(invalid="ignore", divide="ignore"):
            ny = np.where(length > 0, np.abs(dy) / length, 0.0)
        fv = net.force * ny
    i_above = dy > 0  # j lies below i
    j_above = dy < 0
    upper = np.where(i_above, net.i, net.j)
    lower = np.where(i_above, net.j, net.i)
    dx = d[:, net.plane_axes[0]]
    dx_down = np.where(i_above, dx, -dx)
    vertical = i_above | j_above
    edge = np.flatnonzero(vertical)
    return edge, upper[vertical], lower[vertical], fv[vertical], dx_down[vertical]


def _node_F_q_contacts(net: ForceNetwork) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    n = net.n_nodes
    _, upper, lower, fv, dx_down = _downward(net)
    F = np.bincount(lower, weights=fv, minlength=n)
    down = np.bincount(upper, weights=fv, minlength=n)
    share = np.where(dx_down < 0, 1.0, np.where(dx_down == 0, 0.5, 0.0))
    left = np.bincount(upper, weights=fv * share, minlength=n)
    has_above = np.bincount(lower, minlength=n) > 0
    top = np.isin(net.kind, (int(NodeKind.TOP), int(NodeKind.TOP_WALL))) & ~has_above
    F = np.where(top, down, F)
    sends = np.bincount(upper, minlength=n) > 0
    with np.errstate(invalid="ignore", divide="ignore"):
        q = np.where(sends & (down != 0), left / np.where(down != 0, down, 1.0), np.nan)
    return F, q, down


def lower_shares(net: ForceNetwork) -> pd.DataFrame:
    """q_c: the split of every node's downward load over its lower contacts, any d.

    For a node u and each edge c to a neighbour below it (wall contacts included),
    q_c = f_c|n_c·ẑ| / Σ_below f|n·ẑ| (module docstring; scalar networks: f_c / Σ f),
    so Σ_c q_c = 1 over u's lower contacts. In 2D, q (:func:`node_forces`) =
    Σ_{left c} q_c + ½ Σ_{vertical c} q_c; with one left and one right lower contact,
    their q_c are q and 1 − q.

    Returns
    -------
    DataFrame
        One row per (node, lower contact), nodes that send a non-zero load down only:
        ``node`` (the upper end), ``partner`` (the lower end), ``edge``, ``f_down``
        (f_c|n_c·ẑ|, force units), ``n_lower`` (the node's number of lower contacts),
        ``q_c``. Ordered by node, then edge.
    """
    if not isinstance(net, ForceNetwork):
        raise TypeError(f"lower_shares: expected a ForceNetwork, got {type(net).__name__}")
    _require_forces(net)
    edge, upper, lower, fv, _ = _downward(net)
    down = np.bincount(upper, weights=fv, minlength=net.n_nodes)
    keep = down[upper] != 0
    edge, upper, lower, fv = edge[keep], upper[keep], lower[keep], fv[keep]
    order = np.lexsort((edge, upper))
    edge, upper, lower, fv = edge[order], upper[order], lower[order], fv[order]
    return pd.DataFrame({"node": upper, "partner": lower, "edge": edge, "f_down": fv,
                         "n_lower": np.bincount(upper, minlength=net.n_nodes)[upper],
                         "q_c": fv / down[upper]})


def node_forces(net: ForceNetwork) -> pd.DataFrame:
    """Per-node F and q of any :class:`~gnet.ForceNetwork` as a DataFrame.

    Columns: ``node``, ``row`` and ``col`` (where the network has them), ``x``, ``y``
    (and ``z`` in 3D), ``kind``, ``F`` (force along the compression axis from above, in the
    network's force units; lattices are normalized to F̄ = 1), ``q`` (fraction sent
    down-left, NaN where nothing is sent down). See :mod:`gnet.analysis.forces` for the exact
    definitions.

    Raises
    ------
    ValueError
        For a scalar network that was never solved (no ``displacement`` and all edge
        forces 0, e.g. straight from :func:`gnet.lattice.geometry`): solve it first with
        :func:`gnet.laplacian.solve`. A packing (``scalar=False``) whose forces are all
        zero is data, not an unsolved network, and is accepted (F = 0).

    Examples
    --------
    >>> import gnet
    >>> net = gnet.lattice.elastic(4, 5, k_left=[[1.0] * 4] * 4, k_right=[[1.0] * 4] * 4)
    >>> df = gnet.node_forces(net)
    >>> float(df.F.mean()), float(df.q.dropna().mean())
    (1.0, 0.5)
    """
    F, q, _ = node_F_q(net)
    cols = {"node": np.arange(net.n_nodes)}
    if net.row is not None:
        cols["row"] = net.row
    if net.col is not None:
        cols["col"] = net.col
    cols.update({c: net.pos[:, k] for k, c in enumerate("xyz"[: net.dim])})
    cols.update(kind=net.kind.astype(int), F=F, q=q)
    return pd.DataFrame(cols)

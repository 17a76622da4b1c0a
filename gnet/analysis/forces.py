"""Per-node force quantities of any network: the paper's F and q.

For every node, from positions, the periodic width and the edge forces only:

* **F**, the vertical force incident from above: Σ f·|n_y| over the edges whose other
  end is above (smaller y), wall contacts included. For a ``scalar`` network the edge
  force is already vertical and is summed as it is (no |n_y|). A node with nothing
  above it that is a lattice top-row node or a top wall (kinds ``TOP``/``TOP_WALL``)
  gets as F the force it sends down, as in the paper ("the top row's F is the force it
  passes down").
* **q**, the fraction of the vertical force sent down that goes to the neighbours below
  and to the left (negative minimum-image x offset); an exactly vertical edge (a wall
  contact) counts half left, half right. q is NaN where a node sends nothing down.

On the diamond lattice these are exactly the paper's F_{i,j} = f^r_{i-1,j-1} + f^l_{i-1,j}
and q_{i,j} = f^l_{i,j} / (f^l_{i,j} + f^r_{i,j}) (Eq. "division"). On a packing they are
the paper's MD definitions. Edges with both ends at the same height carry no vertical
force and are ignored.
"""

from __future__ import annotations

import functools

import numpy as np
import pandas as pd

from gnet.network import ForceNetwork, NodeKind


def node_F_q(net: ForceNetwork) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Arrays ``(F, q, down)`` of shape (N,): force from above, left fraction, and the
    total vertical force each node sends down. See the module docstring.

    Networks with the edge layout of :func:`gnet.lattice.geometry` (elastic, q-model
    and crossover networks) take a fast path that needs no branch vectors: edge 2n is
    node n's left spring and 2n+1 its right one, upper end first. It performs the same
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


@functools.lru_cache(maxsize=8)
def _lattice_edges(lx: int, ly: int) -> tuple[np.ndarray, np.ndarray]:
    from gnet import lattice

    g = lattice.geometry(lx, ly)
    return g.i, g.j


def _is_lattice_layout(net: ForceNetwork) -> bool:
    lx, ly = net.meta.get("lx"), net.meta.get("ly")
    if not (net.scalar and isinstance(lx, int) and isinstance(ly, int)
            and net.n_nodes == lx * ly and net.n_edges == 2 * lx * (ly - 1)):
        return False
    gi, gj = _lattice_edges(lx, ly)
    return bool(np.array_equal(net.i, gi) and np.array_equal(net.j, gj))


def _node_F_q_lattice(net: ForceNetwork) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    n, lx = net.n_nodes, net.meta["lx"]
    F = np.bincount(net.j, weights=net.force, minlength=n)
    down = np.bincount(net.i, weights=net.force, minlength=n)
    F[:lx] = down[:lx]  # the top row's F is the force it sends down
    q = np.full(n, np.nan)
    upper = np.arange(n - lx)
    sends = down[upper] != 0
    q[upper[sends]] = net.force[0::2][sends] / down[upper][sends]
    return F, q, down


def _node_F_q_contacts(net: ForceNetwork) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    n = net.n_nodes
    d = net.branch()
    dy = d[:, 1]
    if net.scalar:
        fv = net.force.copy()
    else:
        length = np.hypot(d[:, 0], d[:, 1])
        with np.errstate(invalid="ignore", divide="ignore"):
            ny = np.where(length > 0, np.abs(dy) / length, 0.0)
        fv = net.force * ny
    i_above = dy > 0  # j lies below i
    j_above = dy < 0
    upper = np.where(i_above, net.i, net.j)
    lower = np.where(i_above, net.j, net.i)
    dx_down = np.where(i_above, d[:, 0], -d[:, 0])  # x offset from upper to lower end
    vertical = i_above | j_above
    upper, lower, dx_down, fv = upper[vertical], lower[vertical], dx_down[vertical], fv[vertical]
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


def node_forces(net: ForceNetwork) -> pd.DataFrame:
    """Per-node F and q of any :class:`~gnet.ForceNetwork` as a DataFrame.

    Columns: ``node``, ``row`` and ``col`` (where the network has them), ``x``, ``y``,
    ``kind``, ``F`` (vertical force from above, in the network's force units; lattices
    are normalized to F̄ = 1), ``q`` (fraction sent down-left, NaN where nothing is sent
    down). See :mod:`gnet.analysis.forces` for the exact definitions.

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
    cols.update(x=net.pos[:, 0], y=net.pos[:, 1], kind=net.kind.astype(int), F=F, q=q)
    return pd.DataFrame(cols)

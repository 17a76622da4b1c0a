"""The paper's scalar model solved on a packing's contact graph (paper Sec. V): the same
contacts as springs along the compression axis, solved like a lattice."""

from __future__ import annotations

import numpy as np

from gnet import laplacian
from gnet.analysis.packing._base import check_packing
from gnet.analysis.packing.contacts import find_rattlers, force_bearing
from gnet.network import ForceNetwork, NodeKind


def scalar_model(net: ForceNetwork, *, min_contacts: int = 3, force_tol: float = 0.0,
                 method: str = "auto") -> ForceNetwork:
    """The paper's scalar model solved on a packing's contact graph.

    Every force-bearing contact between non-rattlers (walls included) becomes a scalar
    spring of stiffness k·(n·ẑ)², its contact stiffness (``net.stiffness``, 1 when the
    file has none) projected on the compression axis ẑ (y in 2D, z in 3D): a displacement
    difference Δu along the axis stretches the contact by Δu·|n·ẑ| and its force has the
    axial component k·Δu·(n·ẑ)². The same in any dimension. Exactly horizontal contacts
    ((n·ẑ)² < 1e-12) carry nothing and are dropped. The top wall is
    fixed at displacement 1 and the bottom wall at 0 (edges stored upper end first,
    :meth:`ForceNetwork.oriented_down`), then :func:`gnet.laplacian.solve` with
    ``on_floating="exclude"``: discs left without a path to a wall get NaN displacement
    and no force (listed in ``meta["floating"]``).

    Returns
    -------
    ForceNetwork
        ``scalar=True``, same nodes as ``net``, the kept edges with the scalar forces;
        ``meta["scalar_model"]`` records the edge counts.
    """
    check_packing(net)
    rattler, _ = find_rattlers(net, min_contacts=min_contacts, force_tol=force_tol)
    top = np.flatnonzero(net.kind == NodeKind.TOP_WALL)
    bot = np.flatnonzero(net.kind == NodeKind.BOTTOM_WALL)
    fb = force_bearing(net, force_tol)
    keep = fb & ~rattler[net.i] & ~rattler[net.j]
    if not top.size or not bot.size:
        raise ValueError("net: the scalar model needs a top and a bottom wall to fix")
    touches = np.zeros(net.n_nodes, bool)
    touches[net.i[keep]] = True
    touches[net.j[keep]] = True
    if not (touches[top[0]] and touches[bot[0]]):
        raise ValueError("net: the scalar model needs force-bearing contacts with both walls "
                         "(this packing has none with the top or the bottom wall)")
    d = net.branch()
    length = np.hypot.reduce(d, axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        ny2 = np.where(length > 0, (d[:, net.axis] / length) ** 2, 0.0)
    keep &= ny2 >= 1e-12
    sub = ForceNetwork(pos=net.pos, i=net.i[keep], j=net.j[keep],
                       stiffness=net.stiffness[keep] * ny2[keep], kind=net.kind,
                       radius=net.radius, box_x=net.box_x, box_y=net.box_y, box_z=net.box_z,
                       axis=net.axis, scalar=True,
                       meta=dict(net.meta, scalar_model={"edges": int(keep.sum()),
                                                         "dropped": int((~keep).sum())}))
    sub = sub.oriented_down()
    fixed = {int(top[0]): 1.0, int(bot[0]): 0.0}
    if sub.dim == 2:
        return laplacian.solve(sub, fixed, method=method, on_floating="exclude")
    # the solver's fill-reducing (nested-dissection) ordering reads 2D positions only; the
    # solution does not depend on them: it is solved on the (first in-plane direction,
    # axis) projection of the same graph and given back its 3D geometry
    a0 = sub.plane_axes[0]
    view = sub.replace(pos=sub.pos[:, [a0, sub.axis]], box_x=float(sub.box[a0])
                       if np.isfinite(sub.box[a0]) else None, box_y=None, box_z=None, axis=1)
    solved = laplacian.solve(view, fixed, method=method, on_floating="exclude")
    return solved.replace(pos=sub.pos, box_x=sub.box_x, box_y=sub.box_y, box_z=sub.box_z,
                          axis=sub.axis)

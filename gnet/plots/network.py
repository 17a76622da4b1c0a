"""Contact networks drawn with line width ∝ force (the paper's Fig. 2)."""

from __future__ import annotations

import numpy as np

from gnet.network import WALL_KINDS, ForceNetwork

#: What a reader's lengths are, by ``meta["format"]`` (gnet's own format is in a_D).
FORMAT_UNITS = {"gnet": "a_D", "lammps": "LAMMPS length units",
                "mercury": "MercuryDPM length units"}


def length_unit(net: ForceNetwork) -> str:
    """The unit of ``net.pos`` as ``net.meta`` states it: ``meta["units"]["length"]``
    when given (gnet MD: "a_D ..."), else by ``meta["format"]`` (gnet: a_D; LAMMPS,
    MercuryDPM: the file's length units; PeGS: pixels, times ``meta["scale"]`` when
    set), else "a_D" for networks made by gnet (no format)."""
    meta = net.meta
    units = meta.get("units")
    if isinstance(units, dict) and isinstance(units.get("length"), str):
        text = units["length"]
        return "a_D" if text.startswith("a_D") else text
    fmt = meta.get("format")
    if fmt == "pegs":
        scale = meta.get("scale")
        return "pixels" if scale in (None, 1) else f"pixels × {scale:g}"
    if fmt is None:
        return "a_D"
    return FORMAT_UNITS.get(fmt, f"{fmt} file units")


def draw_network(net: ForceNetwork, ax=None, *, rattlers=None, max_width: float = 4.0,
                 color="k", disc_color="0.88", rattler_color="tab:red", show_discs=True,
                 show_walls=True, title=None, unit=None):
    """Draw a packing's contact network: one segment per contact between the disc
    centres (a wall contact goes vertically to the wall), width ∝ |force|.

    Parameters
    ----------
    net : ForceNetwork
        A packing network (:func:`gnet.network.packing_network`, e.g.
        ``Packing.to_network()``); any network with ``pos`` works.
    ax : matplotlib Axes, optional
        Drawn into a new figure's axes if None.
    rattlers : array of int or bool, optional
        Disc indices (or a boolean mask over the nodes) drawn in ``rattler_color``.
    max_width : float
        Line width (points) of the largest force; widths are rescaled per network, so
        two drawings are not comparable (as in the paper's figure). A legend entry
        shows the width of the mean contact force (in the network's force units).
    unit : str, optional
        The length unit of ``net.pos`` for the axis labels; default
        :func:`length_unit` (from ``net.meta``): axes say what is drawn, file units for
        a packing read from a file.
    show_discs, show_walls : bool
        Draw the discs (if ``net.radius`` is known) and the wall lines.

    Returns
    -------
    matplotlib Axes (y axis inverted: y points down, as in gnet).
    """
    import matplotlib.pyplot as plt
    from matplotlib.collections import EllipseCollection, LineCollection

    if not isinstance(net, ForceNetwork):
        raise ValueError(f"net: expected a ForceNetwork, got {type(net).__name__}")
    if not (np.isfinite(max_width) and max_width > 0):
        raise ValueError(f"max_width: expected a number > 0, got {max_width!r}")
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 6))
    walls = np.isin(net.kind, WALL_KINDS)
    discs = np.flatnonzero(~walls)
    mask = np.zeros(net.n_nodes, bool)
    if rattlers is not None:
        r = np.asarray(rattlers)
        if r.dtype == bool:
            if r.shape not in ((net.n_nodes,), (discs.size,)):
                raise ValueError(f"rattlers: a boolean mask must have {discs.size} or "
                                 f"{net.n_nodes} entries, got {r.shape}")
            mask[discs[r] if r.size == discs.size else np.flatnonzero(r)] = True
        else:
            if r.size and (r.min() < 0 or r.max() >= net.n_nodes):
                raise ValueError(f"rattlers: indices must be nodes 0..{net.n_nodes - 1}")
            mask[r.astype(int)] = True
    if show_discs and net.radius is not None and discs.size:
        colors = np.where(mask[discs], rattler_color, disc_color)
        d = 2 * net.radius[discs]
        ax.add_collection(EllipseCollection(d, d, np.zeros(discs.size), units="xy",
                                            offsets=net.pos[discs], offset_transform=ax.transData,
                                            facecolors=colors, edgecolors="none", zorder=1))
    start = net.pos[net.i]
    d = net.branch()
    force = np.abs(net.force)
    fmax = force.max() if force.size else 0.0
    width = max_width * force / fmax if fmax > 0 else np.zeros_like(force)
    segs = [np.stack([start, start + d], axis=1)]
    widths = [width]
    if net.box_x is not None and force.size:
        end = net.pos[net.j]
        wrapped = np.abs((start + d)[:, 0] - end[:, 0]) > 1e-9
        wrapped &= ~(walls[net.i] | walls[net.j])
        segs.append(np.stack([end[wrapped] - d[wrapped], end[wrapped]], axis=1))
        widths.append(width[wrapped])
    ax.add_collection(LineCollection(np.concatenate(segs), linewidths=np.concatenate(widths),
                                     colors=color, capstyle="round", zorder=2))
    if fmax > 0:
        from matplotlib.lines import Line2D

        ref = float(force[force > 0].mean())
        ax.legend(handles=[Line2D([], [], color=color, lw=max_width * ref / fmax,
                                  label=f"mean force {ref:.3g} (max {fmax:.3g})")],
                  loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0,
                  fontsize=7, frameon=False, title="line width", title_fontsize=7)
    x0, x1 = (0.0, net.box_x) if net.box_x is not None else (net.pos[:, 0].min(), net.pos[:, 0].max())
    if show_walls:
        for k in np.flatnonzero(walls):
            ax.plot([x0, x1], [net.pos[k, 1]] * 2, color="0.3", lw=2, zorder=3)
    ys = net.pos[:, 1]
    pad = 1.0
    ax.set_xlim(x0 - pad, x1 + pad)
    ax.set_ylim(ys.max() + pad, ys.min() - pad)  # y down
    ax.set_aspect("equal")
    unit = length_unit(net) if unit is None else str(unit)
    ax.set_xlabel(f"x ({unit})")
    ax.set_ylabel(f"y ({unit}, down)")
    if title is not None:
        ax.set_title(title)
    return ax


def draw_chains(net: ForceNetwork, chain, ax, *, title=None, max_chains: int = 7):
    """The contact network (grey, width ∝ force) with the particles of each force chain
    marked, one colour per chain for the ``max_chains`` longest (chain ids as
    :func:`gnet.analysis.mechanics.force_chains` numbers them: 0 is the longest) and one
    more colour for the rest. ``chain``: a Series of chain ids (−1: none) indexed by node.
    """
    from gnet.plots._style import PALETTE, legend

    draw_network(net, ax, color="0.55", show_discs=False, title=title)
    ids = chain[chain >= 0]
    for k in range(min(max_chains, int(ids.max()) + 1 if ids.size else 0)):
        nodes = ids.index[ids == k].to_numpy()
        ax.scatter(net.pos[nodes, 0], net.pos[nodes, 1], s=14, color=PALETTE[k], zorder=4,
                   label=f"chain {k}: {nodes.size} particles")
    rest = ids.index[ids >= max_chains].to_numpy()
    if rest.size:
        ax.scatter(net.pos[rest, 0], net.pos[rest, 1], s=10, color="0.2", zorder=4,
                   label=f"{int(ids[ids >= max_chains].nunique())} shorter chains")
    legend(ax)
    return ax

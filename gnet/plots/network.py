"""Contact networks drawn with line width ∝ force (the paper's Fig. 2)."""

from __future__ import annotations

import numpy as np

from gnet.network import WALL_KINDS, ForceNetwork

#: Margin (length units) around the drawn packing.
PAD = 1.0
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


def projection(net: ForceNetwork, slab: float | None = None) -> dict:
    """What :func:`draw_network` draws of a packing: the particles it shows and their
    coordinates on the drawing plane.

    In 2D the drawing plane is the packing's own (x across, y down, or up as in the file
    when the file's y pointed up: ``sign``) and every particle is shown. In 3D it is the
    plane of the first in-plane direction h (x with the default axis z) and the
    compression axis, seen along the other in-plane direction (the depth
    y): only the particles of a slab |y − y_mid| < ``slab`` are shown, y_mid the middle of
    the particles' y range and ``slab`` one mean diameter (2 ā) by default, with the
    minimum image in y when y is periodic.

    Returns
    -------
    dict
        ``shown`` (N,) bool over the nodes (a flat wall: True if it has a contact, as a
        free surface has no top wall to draw), ``xy`` (N, 2) the coordinates on the
        drawing plane, ``axes`` the two directions drawn (indices into ``pos``: (0, 1) in
        2D, (0, 2) in 3D with axis z), ``depth`` the direction seen along (None in 2D),
        ``mid`` and ``slab`` (None in 2D), ``edges`` (E,) bool: contacts whose two ends
        are shown, and ``sign`` (:func:`file_sign`): the vertical coordinate of ``xy`` is
        ``sign`` × the network's, so that a file whose axis points up is drawn as it is.
    """
    if not isinstance(net, ForceNetwork):
        raise ValueError(f"net: expected a ForceNetwork, got {type(net).__name__}")
    walls = np.isin(net.kind, WALL_KINDS)
    h, v = net.plane_axes[0], net.axis
    shown = np.ones(net.n_nodes, bool)
    depth = mid = None
    if net.dim == 3:
        depth = net.plane_axes[1]
        grains = ~walls
        if slab is None:
            slab = 2.0 * float(np.mean(net.radius[grains])) if net.radius is not None else 1.0
        if not (np.isfinite(slab) and slab > 0):
            raise ValueError(f"slab: expected a half-width > 0 (length units), got {slab!r}")
        c = net.pos[:, depth]
        mid = 0.5 * float(c[grains].min() + c[grains].max()) if grains.any() else 0.0
        off = c - mid
        period = net.box[depth]
        if np.isfinite(period):
            off -= period * np.round(off / period)
        shown = walls | (np.abs(off) < slab)
    elif slab is not None:
        raise ValueError("slab: a 2D packing is drawn whole; slab is for 3D packings")
    sign = file_sign(net)
    xy = net.pos[:, [h, v]] * np.array([1.0, sign])
    used = np.zeros(net.n_nodes, bool)
    used[net.i] = used[net.j] = True
    return {"shown": shown & (used | ~walls), "xy": xy, "axes": (h, v), "depth": depth,
            "mid": mid, "slab": slab, "edges": shown[net.i] & shown[net.j], "sign": sign}


def file_sign(net: ForceNetwork) -> float:
    """+1 if the vertical axis of a drawing is gnet's (the compression axis pointing
    down), −1 if it is the file's own, up: for a packing read from a file whose axis
    pointed up (``meta["down"]`` "−y" or "−z", as a LAMMPS pile under gravity along −y),
    which is drawn as the file has it (coordinates as in the file, the axis up)."""
    down = net.meta.get("down")
    up = isinstance(down, str) and down == f"-{'xyz'[net.axis]}" and "format" in net.meta
    return -1.0 if up else 1.0


def rattler_mask(net: ForceNetwork, rattlers=None) -> np.ndarray:
    """``rattlers`` (disc indices, or a boolean mask over the discs or over the nodes) as
    a boolean mask over the nodes; all False for None."""
    discs = np.flatnonzero(~np.isin(net.kind, WALL_KINDS))
    mask = np.zeros(net.n_nodes, bool)
    if rattlers is None:
        return mask
    r = np.asarray(rattlers)
    if r.dtype == bool:
        if r.shape not in ((net.n_nodes,), (discs.size,)):
            raise ValueError(f"rattlers: a boolean mask must have {discs.size} or "
                             f"{net.n_nodes} entries, got {r.shape}")
        mask[discs[r] if r.size == discs.size else np.flatnonzero(r)] = True
        return mask
    if r.size and (r.min() < 0 or r.max() >= net.n_nodes):
        raise ValueError(f"rattlers: indices must be nodes 0..{net.n_nodes - 1}")
    mask[r.astype(int)] = True
    return mask


def _slab_note(net: ForceNetwork, view: dict) -> str | None:
    """The legend's note on what a 3D drawing shows (None in 2D)."""
    if view["depth"] is None:
        return None
    grains = ~np.isin(net.kind, WALL_KINDS)
    return (f"slab |{'xyz'[view['depth']]} − {view['mid']:.3g}| < {view['slab']:.3g}:\n"
            f"{int(view['shown'][grains].sum())} of {int(grains.sum())} spheres")


def draw_network(net: ForceNetwork, ax=None, *, rattlers=None, max_width: float = 4.0,
                 color="k", disc_color="0.88", rattler_color="tab:red", show_discs=True,
                 show_walls=True, title=None, unit=None, slab=None):
    """Draw a packing's contact network: one segment per contact between the disc
    centres (a wall contact goes vertically to the wall), width ∝ |force|.

    A 3D packing is drawn as a slab seen from the side (:func:`projection`): the spheres
    within ``slab`` of the middle along the depth direction, projected on the plane of x
    and the compression axis (z down), their contacts with each other and with the walls.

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
        Line width (points) of the largest force drawn; widths are rescaled per network,
        so two drawings are not comparable (as in the paper's figure). A legend entry
        shows the width of the mean contact force (in the network's force units).
    unit : str, optional
        The length unit of ``net.pos`` for the axis labels; default
        :func:`length_unit` (from ``net.meta``): axes say what is drawn, file units for
        a packing read from a file.
    show_discs, show_walls : bool
        Draw the discs (spheres: their outlines in projection, if ``net.radius`` is
        known) and the wall lines.
    slab : float, optional
        3D only: the half-width of the slab drawn (length units; default one mean
        diameter).

    Returns
    -------
    matplotlib Axes (vertical axis inverted: the compression axis points down, as in gnet;
    a packing from a file whose axis points up is drawn as in the file, axis up:
    :func:`file_sign`). Only the flat walls with a contact are drawn.
    """
    import matplotlib.pyplot as plt
    from matplotlib.collections import EllipseCollection, LineCollection

    view = projection(net, slab)
    if not (np.isfinite(max_width) and max_width > 0):
        raise ValueError(f"max_width: expected a number > 0, got {max_width!r}")
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 6))
    walls = np.isin(net.kind, WALL_KINDS)
    discs = np.flatnonzero(~walls)
    mask = rattler_mask(net, rattlers)
    h, v = view["axes"]
    pos = view["xy"]
    drawn = discs[view["shown"][discs]]
    if show_discs and net.radius is not None and drawn.size:
        colors = np.where(mask[drawn], rattler_color, disc_color)
        d = 2 * net.radius[drawn]
        ax.add_collection(EllipseCollection(d, d, np.zeros(drawn.size), units="xy",
                                            offsets=pos[drawn], offset_transform=ax.transData,
                                            facecolors=colors, edgecolors="none", zorder=1))
    e = np.flatnonzero(view["edges"])
    ei, ej = net.i[e], net.j[e]
    d = net.branch()[e][:, [h, v]] * np.array([1.0, view["sign"]])
    flip = walls[ei]  # start every wall contact at its particle
    ei, ej = np.where(flip, ej, ei), np.where(flip, ei, ej)
    d[flip] *= -1
    start = pos[ei]
    force = np.abs(net.force[e])
    fmax = force.max() if force.size else 0.0
    width = max_width * force / fmax if fmax > 0 else np.zeros_like(force)
    segs = [np.stack([start, start + d], axis=1)]
    widths = [width]
    period = net.box[h]
    if np.isfinite(period) and force.size:
        end = pos[ej]
        wrapped = np.abs((start + d)[:, 0] - end[:, 0]) > 1e-9
        wrapped &= ~(walls[ei] | walls[ej])
        segs.append(np.stack([end[wrapped] - d[wrapped], end[wrapped]], axis=1))
        widths.append(width[wrapped])
    ax.add_collection(LineCollection(np.concatenate(segs), linewidths=np.concatenate(widths),
                                     colors=color, capstyle="round", zorder=2))
    unit = length_unit(net) if unit is None else str(unit)
    names = "xyz"
    if fmax > 0:
        from matplotlib.lines import Line2D

        ref = float(force[force > 0].mean())
        note = _slab_note(net, view)
        head = "line width" if note is None else f"{note}\nline width"
        ax.legend(handles=[Line2D([], [], color=color, lw=max_width * ref / fmax,
                                  label=f"mean force {ref:.3g} (max {fmax:.3g})")],
                  loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0,
                  fontsize=7, frameon=False, title=head, title_fontsize=7)
    x0, x1 = (0.0, period) if np.isfinite(period) else (pos[:, 0].min(), pos[:, 0].max())
    drawn_walls = np.flatnonzero(walls & view["shown"])
    for k in drawn_walls if show_walls else ():
        ax.plot([x0, x1], [pos[k, 1]] * 2, color="0.3", lw=2, zorder=3, gid="wall")
    ys = pos[view["shown"], 1]
    ax.set_xlim(x0 - PAD, x1 + PAD)
    ax.set_ylim(ys.min() - PAD, ys.max() + PAD)
    if view["sign"] > 0:
        ax.invert_yaxis()  # gnet's axis points down
    ax.set_aspect("equal")
    ax.set_xlabel(f"{names[h]} ({unit})")
    ax.set_ylabel(f"{names[v]} ({unit}{', down' if view['sign'] > 0 else ''})")
    if title is not None:
        ax.set_title(title)
    return ax


def network_figure(net: ForceNetwork, *, slab=None, width: float = 7.0):
    """A new ``Figure`` and its axes sized for :func:`draw_network`'s view of ``net``:
    the packing drawn about 4.5 inches wide, the figure as tall as its aspect needs
    (equal scales; 3 to 11 inches) with room to spare for the title and the axis labels,
    so that the width, never the height, bounds the drawing and constrained layout keeps
    the labels and the legend beside it on the canvas. Returns ``(fig, ax)``."""
    from matplotlib.figure import Figure

    view = projection(net, slab)
    xy = view["xy"][view["shown"]]
    period = net.box[view["axes"][0]]
    across = period if np.isfinite(period) else float(np.ptp(xy[:, 0]))
    aspect = (float(np.ptp(xy[:, 1])) + 2 * PAD) / (across + 2 * PAD)
    fig = Figure(figsize=(width, min(11.0, max(3.0, 2.2 + 4.6 * aspect))), layout="constrained")
    return fig, fig.subplots()


def draw_chains(net: ForceNetwork, chain, ax, *, title=None, max_chains: int = 7, slab=None):
    """The contact network (grey, width ∝ force) with the particles of each force chain
    marked, one colour per chain for the ``max_chains`` longest (chain ids as
    :func:`gnet.analysis.mechanics.force_chains` numbers them: 0 is the longest) and one
    more colour for the rest. ``chain``: a Series of chain ids (−1: none) indexed by node.
    A 3D packing is drawn as the slab of :func:`draw_network` (``slab``); a chain's
    particles outside the slab are not drawn, the legend counts them all.
    """
    from gnet.plots.style import PALETTE, legend

    draw_network(net, ax, color="0.55", show_discs=False, title=title, slab=slab)
    view = projection(net, slab)
    pos, shown = view["xy"], view["shown"]
    ids = chain[chain >= 0]
    for k in range(min(max_chains, int(ids.max()) + 1 if ids.size else 0)):
        nodes = ids.index[ids == k].to_numpy()
        inside = nodes[shown[nodes]]
        ax.scatter(pos[inside, 0], pos[inside, 1], s=14, color=PALETTE[k], zorder=4,
                   label=f"chain {k}: {nodes.size} particles")
    rest = ids.index[ids >= max_chains].to_numpy()
    if rest.size:
        inside = rest[shown[rest]]
        ax.scatter(pos[inside, 0], pos[inside, 1], s=10, color="0.2", zorder=4,
                   label=f"{int(ids[ids >= max_chains].nunique())} shorter chains")
    note = _slab_note(net, view)
    legend(ax, **({} if note is None else {"title": note, "title_fontsize": 7}))
    return ax

"""Writing a packing as a LAMMPS ``dump custom`` + ``dump local`` pair."""

from __future__ import annotations

import numpy as np

from gnet._deprecated import renamed_keywords
from gnet._files import write_text
from gnet.network import ForceNetwork


@renamed_keywords(particles="path")
def write_lammps(net: ForceNetwork, path, contacts, *, timestep: int = 0) -> tuple:
    """Write a packing as a LAMMPS ``dump custom`` + ``dump local`` pair (y up).

    Discs become atoms of type 1 (ids from 1); every wall contact becomes an atom of
    type 2 right above or below its disc (same radius, at the contact's overlap), so
    that ``read_lammps(..., wall_types=[2])`` restores the wall contacts exactly. The
    local dump has the columns ``c_pl[1] c_pl[2] c_pf[1] c_pf[2] c_pf[3] c_pf[4]`` =
    patom1, patom2, force, dx, dy, dist (dx = x_i − x_j, LAMMPS's sign): read it with
    ``columns=["i", "j", "fn", "dx", "dy", "dist"]``. Files are written atomically;
    a ``.gz`` suffix compresses.
    """
    from gnet.analysis.packing import contact_overlap

    if net.dim != 2:
        raise ValueError(f"write_lammps: writes 2D packings only; this network is {net.dim}D "
                         "(write it in gnet's format, gnet.io.write_gnet, which keeps z)")
    disc = ~np.isin(net.kind, (3, 4))
    nd = int(disc.sum())
    x, y, r = net.pos[:nd, 0], -net.pos[:nd, 1], net.radius[:nd]
    ov = contact_overlap(net)
    wall_e = ~disc[net.i] | ~disc[net.j]
    a = np.where(disc[net.i], net.i, net.j)
    w = np.where(disc[net.i], net.j, net.i)
    we = np.flatnonzero(wall_e)
    below = net.kind[w[we]] == 4  # bottom wall: below the disc, i.e. smaller y when y is up
    dist_w = 2 * r[a[we]] - ov[we]
    wx = x[a[we]]
    wy = y[a[we]] + np.where(below, -dist_w, dist_w)
    ax_, ay_ = np.concatenate([x, wx]), np.concatenate([y, wy])
    ar = np.concatenate([r, r[a[we]]])
    types = np.concatenate([np.ones(nd, int), np.full(we.size, 2)])
    ids = np.arange(1, ax_.size + 1)
    box = net.box_x if net.box_x is not None else float((x + r).max() - (x - r).min())
    x0 = 0.0 if net.box_x is not None else float((x - r).min())
    ylo, yhi = float((ay_ - ar).min()), float((ay_ + ar).max())
    flags = "pp ff pp" if net.box_x is not None else "ff ff pp"
    lines = [f"ITEM: TIMESTEP\n{int(timestep)}\nITEM: NUMBER OF ATOMS\n{ids.size}\n"
             f"ITEM: BOX BOUNDS {flags}\n{x0:.17g} {x0 + box:.17g}\n"
             f"{ylo:.17g} {yhi:.17g}\n-0.5 0.5\n"
             "ITEM: ATOMS id type x y z radius\n"]
    lines += [f"{k} {t} {xx:.17g} {yy:.17g} 0 {rr:.17g}\n" for k, t, xx, yy, rr in
              zip(ids, types, ax_, ay_, ar)]
    ci = np.where(wall_e, a, net.i) + 1
    cj = net.j + 1
    cj = np.where(wall_e, 0, cj)
    cj[we] = nd + 1 + np.arange(we.size)
    dvec = net.branch()
    d_file = np.column_stack([-dvec[:, 0], dvec[:, 1]])  # x_i - x_j with y up
    d_file[we] = np.column_stack([np.zeros(we.size), np.where(below, dist_w, -dist_w)])
    dist = np.hypot(d_file[:, 0], d_file[:, 1])
    dist[we] = dist_w
    loc = [f"ITEM: TIMESTEP\n{int(timestep)}\nITEM: NUMBER OF ENTRIES\n{net.n_edges}\n"
           f"ITEM: BOX BOUNDS {flags}\n{x0:.17g} {x0 + box:.17g}\n{ylo:.17g} {yhi:.17g}\n-0.5 0.5\n"
           "ITEM: ENTRIES c_pl[1] c_pl[2] c_pf[1] c_pf[2] c_pf[3] c_pf[4]\n"]
    loc += [f"{p} {q} {f:.17g} {u:.17g} {v:.17g} {s:.17g}\n" for p, q, f, u, v, s in
            zip(ci, cj, net.force, d_file[:, 0], d_file[:, 1], dist)]
    return write_text(path, "".join(lines)), write_text(contacts, "".join(loc))

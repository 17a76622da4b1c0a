"""PeGS-style photoelastic data: a centres file and an adjacency list.

* Centres file: one particle per line, ``x y r`` in pixels (image coordinates: y
  points down, as in gnet). Comma- or whitespace-separated; an optional header line and
  ``#``/``%`` comment lines are skipped. Particle ids are the line order, starting at
  ``id_base`` (1, MATLAB's convention, by default).
* Adjacency list: ``frame id1 id2 tangential normal`` per contact, forces in the
  solver's units; ``id2 = -1`` is a contact with a wall.

Choices
-------
* ``scale`` (length units per pixel, default 1) multiplies positions and radii.
* A wall contact goes to the top or the bottom wall, whichever the particle is nearer
  (by its centre height against the middle of the packing); the wall sits at the
  outermost surface of the particles touching it.
* Photoelastic solvers fit each contact from both grains, so a contact listed twice
  (id1-id2 and id2-id1) is **averaged** (normal force); the tangential force is not used.
* Experimental data have no overlaps: the network's ``overlap`` is None (δR and δS_MD
  are then computed from the geometry, which for pixel data is mostly noise).
* A file with several frames needs ``frame=``; with one frame it is used.
"""

from __future__ import annotations

import numpy as np

from gnet._validate import as_positive
from gnet.io._assemble import GAP_TOLERANCE, assemble, check_down, check_gap_tolerance
from gnet.io._text import FileFormatError, integral, parse_rows, read_lines
from gnet.network import BOTTOM_WALL_ID, TOP_WALL_ID, ForceNetwork


def _numeric_rows(path, ncols, what):
    rows = []
    lines = read_lines(path)
    for k, s in enumerate(lines):
        t = s.strip()
        if not t or t[0] in "#%":
            continue
        rows.append((k + 1, t.replace(",", " ")))
    if rows:
        first = rows[0][1].split()
        try:
            [float(v) for v in first]
        except ValueError:
            rows = rows[1:]  # a header line
    if not rows:
        raise FileFormatError(path, f"no {what} rows")
    return parse_rows(path, rows, ncols, what)


def read_pegs(centres, adjacency, *, frame=None, scale=1.0, down="+y", id_base=1,
              box_x=None, gap_tolerance=GAP_TOLERANCE, negative_forces="zero") -> ForceNetwork:
    """Read a PeGS-style centres file and adjacency list (see the module docstring).

    Parameters
    ----------
    centres, adjacency : path-like
    frame : int, optional
        Frame of the adjacency list to read (needed when it holds several).
    scale : float
        Length units per pixel.
    down : {"+y", "-y"}
        "+y" (default): image coordinates, y points down.
    id_base : int
        Id of the first particle of the centres file (1 for MATLAB output).
    box_x : float, optional
        Periodic width in x, in pixels (experiments are usually not periodic; images
        of periodic simulations are).
    gap_tolerance : float or None
        See :func:`gnet.io.read_packing`.
    negative_forces : {"zero", "drop", "error"}
        Tensile normal forces: see :func:`gnet.io._assemble.assemble`.
    """
    check_down(down)
    gap_tolerance = check_gap_tolerance(gap_tolerance)
    scale = as_positive("scale", scale)
    p, plines = _numeric_rows(centres, 3, "particle")
    pos, radius = p[:, :2] * scale, p[:, 2] * scale
    ids = np.arange(p.shape[0]) + int(id_base)
    c, clines = _numeric_rows(adjacency, 5, "contact")
    frames = integral(adjacency, c[:, 0], "frame", clines)
    have = np.unique(frames)
    if frame is None:
        if have.size > 1:
            shown = ", ".join(str(int(v)) for v in have[:20])
            raise FileFormatError(adjacency, f"the adjacency list holds frames {shown}; choose "
                                  "one with frame= (--frame)")
        frame = int(have[0])
    at = frames == frame
    if not at.any():
        shown = ", ".join(str(int(v)) for v in have[:20])
        raise FileFormatError(adjacency, f"no contacts in frame {frame}; frames are {shown}")
    c, clines = c[at], clines[at]
    ci = integral(adjacency, c[:, 1], "particle id", clines)
    cj = integral(adjacency, c[:, 2], "particle id", clines)
    swap = (ci == -1) & (cj != -1)
    ci, cj = np.where(swap, cj, ci), np.where(swap, ci, cj)
    bad = np.flatnonzero(ci == -1)
    if bad.size:
        raise FileFormatError(adjacency, "contact between two walls (both ids -1)", int(clines[bad[0]]))
    bad = np.flatnonzero((cj < 0) & (cj != -1))
    if bad.size:
        raise FileFormatError(adjacency, f"id {int(cj[bad[0]])}: negative ids other than -1 (a "
                              "wall) are not particles", int(clines[bad[0]]))
    wall = cj == -1
    wall_y = None
    if wall.any():
        k = ci[wall] - int(id_base)
        bad = np.flatnonzero((k < 0) | (k >= ids.size))
        if bad.size:
            raise FileFormatError(adjacency, f"contact names particle {int(ci[wall][bad[0]])}, "
                                  f"which is not in {centres}", int(clines[wall][bad[0]]))
        sign = 1.0 if down == "+y" else -1.0
        yg = sign * pos[:, 1]
        mid = 0.5 * (yg.min() + yg.max())
        top_side = yg[k] < mid
        cj = cj.copy()
        cj[np.flatnonzero(wall)] = np.where(top_side, TOP_WALL_ID, BOTTOM_WALL_ID)
        kt, kb = k[top_side], k[~top_side]
        reach = float(radius.max())
        y_top = (yg[kt] - radius[kt]).min() if kt.size else yg.min() - reach
        y_bot = (yg[kb] + radius[kb]).max() if kb.size else yg.max() + reach
        wall_y = (sign * y_top, sign * y_bot)
    return assemble(
        path=centres, contacts_path=adjacency, ids=ids, pos=pos, radius=radius,
        particle_lines=plines, ci=ci, cj=cj, fn=c[:, 4], contact_lines=clines, wall_y=wall_y,
        box_x=None if box_x is None else (0.0, as_positive("box_x", box_x) * scale),
        duplicates="average", gap_tolerance=gap_tolerance, negative_forces=negative_forces, down=down,
        meta={"format": "pegs", "frame": frame, "scale": scale, "adjacency": str(adjacency)})


def write_pegs(net: ForceNetwork, centres, adjacency, *, frame: int = 1, scale: float = 1.0) -> tuple:
    """Write a packing as a PeGS-style centres file and adjacency list, atomically.

    Positions and radii are divided by ``scale`` (units per pixel); ids start at 1;
    every disc–disc contact is listed from both discs (same normal force, tangential 0),
    wall contacts once with id −1. Header lines ``x y r`` and ``frame id1 id2 ft fn``.
    Read back with ``read_pegs(centres, adjacency, scale=scale, box_x=net.box_x/scale)``.
    """
    from gnet.io.lammps import _write

    scale = as_positive("scale", scale)
    disc = ~np.isin(net.kind, (3, 4))
    nd = int(disc.sum())
    cen = ["x y r\n"] + [f"{a:.17g} {b:.17g} {c:.17g}\n" for a, b, c in
                         zip(net.pos[:nd, 0] / scale, net.pos[:nd, 1] / scale, net.radius[:nd] / scale)]
    adj = ["frame id1 id2 ft fn\n"]
    for i, j, f in zip(net.i, net.j, net.force):
        i, j = int(i), int(j)
        if not disc[i]:
            i, j = j, i
        if disc[j]:
            adj.append(f"{frame} {i + 1} {j + 1} 0 {f:.17g}\n")
            adj.append(f"{frame} {j + 1} {i + 1} 0 {f:.17g}\n")
        else:
            adj.append(f"{frame} {i + 1} -1 0 {f:.17g}\n")
    return _write(centres, "".join(cen)), _write(adjacency, "".join(adj))

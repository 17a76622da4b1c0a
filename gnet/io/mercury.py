"""MercuryDPM 2D output: particles from ``.data``, contacts from ``.fstat``.

``.data`` (2D) is a sequence of frames, each a header line ``N time xmin ymin xmax
ymax`` followed by N particle lines ``x y vx vy radius theta omega species``. Particles
are numbered 0..N−1 in file order (MercuryDPM's indices). A 3D file (8-number header)
is refused.

``.fstat`` holds, after ``#`` comment lines, one line per contact and output time:
``time i j cx cy delta deltat fn ft nx ny tx ty`` (2D, 13 columns; the 16-column 3D
layout ``time i j cx cy cz delta deltat fn ft nx ny nz tx ty tz`` is read with z
ignored). ``delta`` is the overlap, ``fn`` the normal force (repulsive positive),
(cx, cy) the contact point. MercuryDPM writes every particle–particle contact **twice**
(once from each side); gnet keeps one copy after checking that both carry the same fn.
A negative index is a wall.

Choices
-------
* ``down`` defaults to ``"-y"`` (MercuryDPM's gravity usually points along −y).
* A wall contact belongs to the bottom wall when its contact point lies below the
  particle's centre by more than half a radius (in gnet's y-down frame), to the top wall
  when above; contacts with side walls (contact point level with the centre) are dropped
  and counted in ``meta["side_wall_contacts_dropped"]``. Each wall's node sits at the
  mean height of its contact points.
* x is periodic only with ``periodic_x=True`` (the files do not say); the period is
  ``xmax − xmin`` of the frame header.
* Without ``time`` the last frame of ``.data`` is used; ``.fstat`` must have contacts at
  that time (to 1e-9 relative).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from gnet.io._assemble import GAP_TOLERANCE, assemble, check_down, check_gap_tolerance
from gnet.io._text import FileFormatError, integral, parse_block, parse_rows, read_lines
from gnet.network import BOTTOM_WALL_ID, TOP_WALL_ID, ForceNetwork


def _frames(path, lines):
    frames = []
    k, nl = 0, len(lines)
    while k < nl:
        if not lines[k].strip():
            k += 1
            continue
        head = lines[k].split()
        if len(head) == 8:
            raise FileFormatError(path, "this is a 3D .data file (8-number frame header); gnet "
                                  "reads 2D MercuryDPM output", k + 1)
        try:
            vals = [float(v) for v in head]
        except ValueError:
            vals = []
        if len(vals) != 6 or not all(np.isfinite(vals)) or vals[0] != int(vals[0]) or vals[0] < 0:
            raise FileFormatError(path, "expected a frame header 'N time xmin ymin xmax ymax' "
                                  f"(6 numbers, N a count), got {lines[k].strip()[:60]!r}", k + 1)
        n = int(vals[0])
        if k + 1 + n > nl:
            raise FileFormatError(path, f"frame at time {vals[1]:g} announces {n} particles but "
                                  f"the file ends after {nl - k - 1} (truncated file?)", nl)
        frames.append({"n": n, "time": vals[1], "box": vals[2:], "first": k + 1})
        k += 1 + n
    if not frames:
        raise FileFormatError(path, "empty .data file")
    return frames


def read_mercury(path, fstat=None, *, time=None, down="-y", periodic_x=False,
                 gap_tolerance=GAP_TOLERANCE, negative_forces="zero") -> ForceNetwork:
    """Read a MercuryDPM 2D ``.data`` file and its ``.fstat`` contacts.

    Parameters
    ----------
    path : path-like
        The ``.data`` file.
    fstat : path-like, optional
        The ``.fstat`` file (default: ``path`` with the suffix ``.fstat``).
    time : float, optional
        Output time to read (default: the last frame).
    down : {"-y", "+y"}
    periodic_x : bool
        Treat x as periodic with period xmax − xmin.
    gap_tolerance : float or None
        See :func:`gnet.io.read_packing`.
    negative_forces : {"zero", "drop", "error"}
        Tensile normal forces: see :func:`gnet.io._assemble.assemble`.
    """
    check_down(down)
    gap_tolerance = check_gap_tolerance(gap_tolerance)
    path = Path(path)
    fstat = path.with_suffix(".fstat") if fstat is None else Path(fstat)
    lines = read_lines(path)
    frames = _frames(path, lines)
    if time is None:
        fr = frames[-1]
    else:
        match = [f for f in frames if abs(f["time"] - time) <= 1e-9 * max(1.0, abs(time))]
        if not match:
            have = ", ".join(f"{f['time']:g}" for f in frames[:20])
            raise FileFormatError(path, f"no frame at time {time:g}; the file has {have}")
        fr = match[0]
    rows = lines[fr["first"]:fr["first"] + fr["n"]]
    data = parse_block(path, rows, fr["first"] + 1, 8, "particle")
    plines = np.arange(fr["first"] + 1, fr["first"] + 1 + fr["n"])
    pos, radius = data[:, :2], data[:, 4]
    ids = np.arange(fr["n"])
    xmin, ymin, xmax, ymax = fr["box"]
    # ------------------------------------------------------------- contacts
    flines = read_lines(fstat)
    body = [(k + 1, s) for k, s in enumerate(flines) if s.strip() and not s.lstrip().startswith("#")]
    cdata, lnum = parse_rows(fstat, body, (13, 16), "contact")
    three_d = cdata.shape[1] == 16
    t = cdata[:, 0]
    at = np.abs(t - fr["time"]) <= 1e-9 * max(1.0, abs(fr["time"]))
    if body and not at.any():
        times = np.unique(t)
        have = ", ".join(f"{v:g}" for v in times[:20])
        raise FileFormatError(fstat, f"no contacts at the .data frame's time {fr['time']:g}; the "
                              f"file has times {have} (choose one with time=)")
    c, lnum = cdata[at], lnum[at]
    ci = integral(fstat, c[:, 1], "particle index", lnum)
    cj = integral(fstat, c[:, 2], "particle index", lnum)
    cy = c[:, 4]
    col = 6 if three_d else 5  # delta; fn two columns later
    delta, fn = c[:, col], c[:, col + 2]
    swap = (ci < 0) & (cj >= 0)
    ci, cj = np.where(swap, cj, ci), np.where(swap, ci, cj)
    bad = np.flatnonzero(ci < 0)
    if bad.size:
        raise FileFormatError(fstat, "contact between two walls", int(lnum[bad[0]]))
    bad = np.flatnonzero(ci >= fr["n"])
    if bad.size:
        raise FileFormatError(fstat, f"contact names particle {int(ci[bad[0]])}, but the .data "
                              f"frame has {fr['n']} particles (0..{fr['n'] - 1})", int(lnum[bad[0]]))
    wall = cj < 0
    sign = 1.0 if down == "+y" else -1.0
    keep = np.ones(ci.size, bool)
    wall_y = None
    meta = {"format": "mercury", "time": fr["time"], "fstat": str(fstat)}
    if wall.any():
        rel = np.full(ci.size, 0.0)
        rel[wall] = sign * (cy[wall] - pos[ci[wall], 1]) / radius[ci[wall]]
        below, above = wall & (rel > 0.5), wall & (rel < -0.5)
        side = wall & ~below & ~above
        keep &= ~side
        cj = np.where(below, BOTTOM_WALL_ID, np.where(above, TOP_WALL_ID, cj))
        reach = float(radius.max())
        lo, hi = float(pos[:, 1].min()) - reach, float(pos[:, 1].max()) + reach
        y_top = float(cy[above].mean()) if above.any() else (lo if sign > 0 else hi)
        y_bot = float(cy[below].mean()) if below.any() else (hi if sign > 0 else lo)
        wall_y = (y_top, y_bot)
        meta["side_wall_contacts_dropped"] = int(side.sum())
    return assemble(
        path=path, contacts_path=fstat, ids=ids, pos=pos, radius=radius, particle_lines=plines,
        ci=ci[keep], cj=cj[keep], fn=fn[keep], contact_lines=lnum[keep],
        box_x=(xmin, xmax) if periodic_x else None, wall_y=wall_y, overlap=delta[keep],
        duplicates="merge", gap_tolerance=gap_tolerance, negative_forces=negative_forces, down=down, meta=meta)


def write_mercury(net: ForceNetwork, data, fstat=None, *, time: float = 0.0) -> tuple:
    """Write a packing as MercuryDPM 2D ``.data`` + ``.fstat`` (y up), atomically.

    Every disc–disc contact is written twice (i-j and j-i), as MercuryDPM does; the
    bottom wall is wall 0 (index −1), the top wall wall 1 (index −2). The frame's box is
    the periodic width in x and the wall gap in y; read back with
    ``read_mercury(data, periodic_x=True)``.
    """
    from gnet.analysis.packing import contact_overlap
    from gnet.io.lammps import _write

    data = Path(data)
    fstat = data.with_suffix(".fstat") if fstat is None else Path(fstat)
    disc = ~np.isin(net.kind, (3, 4))
    nd = int(disc.sum())
    x, y, r = net.pos[:nd, 0], -net.pos[:nd, 1], net.radius[:nd]
    walls = net.pos[~disc, 1]
    ymin, ymax = float(-walls.max()) if walls.size else float((y - r).min()), \
        float(-walls.min()) if walls.size else float((y + r).max())
    xmin, xmax = (0.0, net.box_x) if net.box_x is not None else (float((x - r).min()), float((x + r).max()))
    head = f"{nd} {time:.17g} {xmin:.17g} {ymin:.17g} {xmax:.17g} {ymax:.17g}\n"
    body = [f"{a:.17g} {b:.17g} 0 0 {c:.17g} 0 0 0\n" for a, b, c in zip(x, y, r)]
    ov = contact_overlap(net)
    d = net.branch()
    d[:, 1] *= -1  # y up
    rows = []
    for e in range(net.n_edges):
        i, j = int(net.i[e]), int(net.j[e])
        f, dl = float(net.force[e]), float(ov[e])
        if not disc[i]:
            i, j = j, i
            d[e] *= -1
        length = float(np.hypot(d[e, 0], d[e, 1])) or 1.0
        n = d[e] / length  # from i towards j
        cx, cy = x[i] + n[0] * (r[i] - dl / 2), y[i] + n[1] * (r[i] - dl / 2)
        if disc[j]:
            for p, q, s in ((i, j, 1.0), (j, i, -1.0)):
                rows.append(f"{time:.17g} {p} {q} {cx:.17g} {cy:.17g} {dl:.17g} 0 {f:.17g} 0 "
                            f"{s * n[0]:.17g} {s * n[1]:.17g} 0 0\n")
        else:
            wid = -1 if net.kind[j] == 4 else -2
            rows.append(f"{time:.17g} {i} {wid} {cx:.17g} {cy:.17g} {dl:.17g} 0 {f:.17g} 0 "
                        f"{n[0]:.17g} {n[1]:.17g} 0 0\n")
    fhead = f"# {time:.17g} 0\n# {xmin:.17g} {ymin:.17g} {xmax:.17g} {ymax:.17g}\n#\n"
    return _write(data, head + "".join(body)), _write(fstat, fhead + "".join(rows))

"""PeGS2 photoelastic data: a centres file and an adjacency list.

What PeGS2 writes (``particleDetect.m``, ``particleTrack.m``, ``adjacencyMatrix.m`` of
the PeGS2 MATLAB code; MATLAB ``writematrix``, comma-separated, no header):

* ``*_centers.txt`` (``particleDetect``): one disc per line, 4 columns ``x, y, r, edge``
  in pixels, image coordinates (y points down, as in gnet). Ids are the line order,
  starting at ``id_base`` (1, MATLAB's convention). ``edge`` says which boundary a disc
  lies near: 0 none, −1 left, 1 right, 2 image bottom (largest y), −2 image top.
* ``particle_positions.txt`` (``particleTrack``, tracked frames): 6 columns ``frame, id,
  x, y, r, edge``; several frames, ids that are not the row order. Select a frame with
  ``frame=`` (CLI ``--frame``).
* ``*_Adjacency.txt`` / ``Adjacency_list.txt`` (``adjacencyMatrix``): 5 columns
  ``frame, id1, id2, ft, fn`` per contact (tangential, then normal force, f·sin α and
  f·cos α, in the solver's units); ``id2 = −1`` is a contact with a wall, whichever wall.
  Every disc–disc contact is listed from both discs (two independent fits).

A 3-column centres file ``x y r`` (PeGS 1.0 style, no edge flags; a header line and
``#``/``%`` comment lines are skipped, spaces work as separators) is read too. PeGS 1.0's
dense N×N force matrix is **not** read: only PeGS2 adjacency lists are.

Choices
-------
* ``scale`` (length units per pixel, default 1) multiplies positions and radii.
* A wall contact (id2 = −1) belongs to the wall the disc's edge flag names: 2 (image
  bottom) is the bottom wall and −2 the top wall with ``down="+y"`` (the other way round
  with ``down="-y"``); contacts of discs flagged ±1 are side-wall contacts, dropped and
  counted in ``meta["side_wall_contacts_dropped"]``. Without edge flags (3 columns) the
  nearer of the top and bottom wall is taken (centre height against the middle of the
  packing). Each wall sits at the outermost surface of the discs touching it.
* The tangential force f·sin α becomes the network's ``ft`` (``meta["tangential"]`` is
  true): the force on disc id1 is fn (−u) + ft t, with u the unit vector from id1's
  centre towards id2 (towards the wall for id2 = −1) and t = (−u_y, u_x) in image
  coordinates, u rotated by +90° (x right, y down). This is PeGS2's own convention:
  ``contactDetect`` sets β = atan2(y₂ − y₁, x₂ − x₁) and ``forceBalance`` puts force i
  along the inward normal turned by −α_i in these coordinates (its angle β_i + π − α_i).
* Every disc–disc contact must be listed once from each disc, as ``adjacencyMatrix``
  writes it: the same row (id1-id2) twice is an error, a contact listed from one disc
  only is a warning (rows are missing), counted in ``meta["contacts_listed_once"]``.
  Two discs at the same centre (a disc listed again under a new id) are an error.
* ``box_x`` must be wider than the spread of the centres in x (an image of one period).
* A disc–disc contact listed twice (id1-id2 and id2-id1) is **averaged** (normal force,
  and the tangential force as a vector on the lower id's disc, the other fit's
  reaction negated). Negative f·cos α rows (|α| > π/2, a tenth of the rows in some
  output) go through ``negative_forces`` after averaging.
* PeGS2 calls two discs neighbours when their outlines are within ``cdParams.dtol``
  pixels (10 by default, 10–30 in practice); a contact whose gap exceeds
  ``gap_tolerance`` × (r_i + r_j) is an error that names that option (CLI
  ``--gap-tolerance``) and the value that would accept the file.
* Experimental data have no overlaps: the network's ``overlap`` is None.
* A file with several frames needs ``frame=``; with one frame it is used.
"""

from __future__ import annotations

import logging

import numpy as np

from gnet._deprecated import renamed_keywords
from gnet._files import write_text
from gnet._validate import as_positive
from gnet.io.assemble import ContactTable, Geometry, ParticleTable, assemble, lookup
from gnet.io.pegs_index import frame_index, span_rows
from gnet.io.policies import GAP_TOLERANCE, ReadPolicy, check_down
from gnet.io.text import FileFormatError, integral, parse_rows, read_lines
from gnet.network import BOTTOM_WALL_ID, TOP_WALL_ID, ForceNetwork

log = logging.getLogger(__name__)

#: How to get PeGS2 output into ``gnet analyze`` (shown by ``gnet analyze --help``).
RECIPE = """\
PeGS2 (photoelastic images): run PeGS2's modules particleDetect (centres with edge
flags: set pdParams.dtol so that discs at the walls get edge 2 / -2), optionally
particleTrack, then contactDetect, diskSolve and adjacencyMatrix. Without
particleTrack, give the centres file and the adjacency list of one image:
    gnet analyze particles/Img0001_centers.txt --contacts adjacency/Img0001_Adjacency.txt \\
        --out results
after particleTrack, the lists name tracked ids: give particle_positions.txt and a frame
(the folder topDir holds both files):
    gnet analyze topDir --frame 5 --out results
--scale is length units per pixel (lengths otherwise stay in pixels); --gap-tolerance
must admit PeGS2's neighbour tolerance cdParams.dtol (a fraction of r_i + r_j; the
error quotes the value needed); y points down in images (--down +y, the default).
PeGS 1.0's dense force matrix is not read: export an adjacency list with PeGS2's
adjacencyMatrix."""

_SAME_FRAME = ("are both files from the same frame? After particleTrack, the ids in "
               "*_Adjacency.txt are those of particle_positions.txt, not the line order of "
               "*_centers.txt: read particle_positions.txt with frame= (CLI --frame)")
_EDGES = (-2, -1, 0, 1, 2)
_ADJ_COLUMNS = "frame, id1, id2, ft, fn"


def _numeric_rows(path, what, span=None):
    """(line number, text) of the data rows of ``path`` (of one frame's ``span`` only,
    :mod:`gnet.io.pegs_index`): commas become blanks; blank lines, ``#``/``%`` comments
    and a non-numeric header line are skipped."""
    rows = [] if span is None else span_rows(path, span)
    for k, s in enumerate([] if span is not None else read_lines(path)):
        t = s.strip()
        if not t or t[0] in "#%":
            continue
        rows.append((k + 1, t.replace(",", " ")))
    if rows:
        try:
            [float(v) for v in rows[0][1].split()]
        except ValueError:
            rows = rows[1:]  # a header line
    if not rows:
        raise FileFormatError(path, f"no {what} rows")
    return rows


def _centres(path, id_base, span=None):
    """Particles of a centres file (of one frame's ``span``): dict of arrays (``frame``
    None for 3/4 columns)."""
    rows = _numeric_rows(path, "particle", span)
    nf = len(rows[0][1].split())
    if nf not in (3, 4, 6):
        raise FileFormatError(path, f"a centres file has 4 columns x, y, r, edge (PeGS2 "
                              f"*_centers.txt), 6 columns frame, id, x, y, r, edge (PeGS2 "
                              f"particle_positions.txt) or 3 columns x, y, r; this one has "
                              f"{nf}", rows[0][0])
    p, lines = parse_rows(path, rows, nf, "particle")
    out = {"lines": lines, "frame": None, "edge": None}
    if nf == 6:
        out["frame"] = integral(path, p[:, 0], "frame", lines)
        out["id"] = integral(path, p[:, 1], "particle id", lines)
        p = p[:, 2:]
    else:
        out["id"] = np.arange(p.shape[0]) + int(id_base)
    out["pos"], out["radius"] = p[:, :2], p[:, 2]
    if p.shape[1] == 4:
        edge = integral(path, p[:, 3], "edge flag", lines)
        bad = np.flatnonzero(~np.isin(edge, _EDGES))
        if bad.size:
            raise FileFormatError(path, f"edge flag {int(edge[bad[0]])}: PeGS2's flags are 0 "
                                  "(inside), -1 (left), 1 (right), 2 (image bottom), -2 (image "
                                  "top)", int(lines[bad[0]]))
        out["edge"] = edge
    return out


def _adjacency(path, span=None):
    rows = _numeric_rows(path, "contact", span)
    nf = len(rows[0][1].split())
    if nf != 5:
        square = nf >= 3 and abs(len(rows) - nf) <= 1
        hint = (f"; a {len(rows)}×{nf} table like this one is PeGS 1.0's dense force matrix, "
                "which gnet does not read: export the list with PeGS2's adjacencyMatrix module"
                if square else "")
        raise FileFormatError(path, f"expected a PeGS2 adjacency list with 5 columns "
                              f"{_ADJ_COLUMNS}; this file has {nf}{hint}", rows[0][0])
    return parse_rows(path, rows, 5, "contact")


def pegs_frames(centres, adjacency, id_base=1) -> tuple[np.ndarray | None, np.ndarray]:
    """The frame numbers of a PeGS2 centres file (None for an untracked one, which
    serves every frame) and of its adjacency list, each sorted and once (from the files'
    byte-offset indexes, :func:`gnet.io.pegs_index.frame_index`, where they have one)."""
    cen_index, adj_index = frame_index(centres, 6), frame_index(adjacency, 5)
    if cen_index is not None and adj_index is not None and adj_index.tracked:
        have_cen = np.array(sorted(cen_index.spans)) if cen_index.tracked else None
        return have_cen, np.array(sorted(adj_index.spans))
    cen = _centres(centres, id_base)
    c, clines = _adjacency(adjacency)
    have_adj = np.unique(integral(adjacency, c[:, 0], "frame", clines))
    return (None if cen["frame"] is None else np.unique(cen["frame"])), have_adj


def _choose_frame(centres, adjacency, frame, have_adj, have_cen):
    common = have_adj if have_cen is None else np.intersect1d(have_adj, have_cen)
    shown = ", ".join(str(int(v)) for v in common[:20]) or "none"
    if frame is None:
        if have_adj.size == 1 and (have_cen is None or have_cen.size == 1):
            frame = int(have_adj[0])
        else:
            raise FileFormatError(adjacency if have_adj.size > 1 else centres,
                                  f"the files hold several frames ({shown} in both); choose one "
                                  "with frame= (CLI --frame)")
    frame = int(frame)
    for f, have in ((adjacency, have_adj), (centres, have_cen)):
        if have is not None and frame not in have:
            raise FileFormatError(f, f"no frame {frame}; frames in both files: {shown}")
    return frame


@renamed_keywords(centres="path", adjacency="contacts")
def read_pegs(path, contacts, *, frame=None, scale=1.0, down="+y", id_base=1,
              box_x=None, gap_tolerance=GAP_TOLERANCE, negative_forces="zero") -> ForceNetwork:
    """Read a PeGS2 centres file and adjacency list (see the module docstring).

    Parameters
    ----------
    path : path-like
        The centres: ``*_centers.txt`` (x, y, r, edge), ``particle_positions.txt``
        (frame, id, x, y, r, edge) or a 3-column x y r file; pixels.
    contacts : path-like
        The adjacency list: ``*_Adjacency.txt`` or ``Adjacency_list.txt`` (frame, id1, id2, ft, fn).
    frame : int, optional
        Frame to read (needed when a file holds several).
    scale : float
        Length units per pixel (> 0).
    down : {"+y", "-y"}
        "+y" (default): image coordinates, y points down.
    id_base : int
        Id of the first particle of an untracked (3/4-column) centres file (1 for
        MATLAB output).
    box_x : float, optional
        Periodic width in x, in pixels (experiments are usually not periodic; images
        of periodic simulations are).
    gap_tolerance : float or None
        Largest surface gap of a listed contact as a fraction of r_i + r_j (see
        :func:`gnet.io.read_packing`); PeGS2's neighbour tolerance ``dtol`` is in pixels.
    negative_forces : {"zero", "drop", "error"}
        Tensile normal forces (f·cos α < 0): see :func:`gnet.io.assemble.assemble`.

    Returns
    -------
    ForceNetwork
        Discs (ids as the files name them), bottom and top wall; ``meta`` has
        ``frame``, ``scale``, ``edge_flags`` (whether the centres file had them) and
        ``side_wall_contacts_dropped``.
    """
    centres, adjacency = path, contacts
    check_down(down)
    policy = ReadPolicy(gap_tolerance, negative_forces)
    scale = as_positive("scale", scale)
    if box_x is not None:
        box_x = as_positive("box_x", box_x)
    cen, c, clines, frame = _read_frame(centres, adjacency, frame, id_base)
    _check_period(centres, cen, box_x)
    ids, edge, plines = cen["id"], cen["edge"], cen["lines"]
    pos, radius = cen["pos"] * scale, cen["radius"] * scale
    ci, cj = _contact_ends(adjacency, c, clines)
    listed_once = _check_listing(adjacency, ci, cj, clines)
    fn = c[:, 4]
    wall = cj == -1
    k = lookup(adjacency, ids, ci, clines, particles_path=centres)
    meta = {"format": "pegs", "frame": frame, "scale": scale, "adjacency": str(adjacency),
            "edge_flags": edge is not None, "side_wall_contacts_dropped": 0,
            "contacts_listed_once": listed_once}
    keep, wall_y = np.ones(ci.size, bool), None
    if wall.any():
        cj, keep, wall_y = _walls(adjacency, centres, ci, cj, k, edge, pos, radius, clines, down,
                                  meta)
    width = None if box_x is None else box_x * scale
    _check_gaps(adjacency, centres, ids, ci, cj, k, pos, radius, clines, wall | ~keep, scale,
                width, policy.gap_tolerance)
    u = _contact_normals(adjacency, centres, ids, ci, cj, k, pos, clines, width, down)
    ft = c[:, 3:4] * np.column_stack([-u[:, 1], u[:, 0]])
    return assemble(
        ParticleTable(path=centres, ids=ids, pos=pos, radius=radius, lines=plines),
        ContactTable(path=adjacency, ci=ci[keep], cj=cj[keep], fn=fn[keep], lines=clines[keep],
                     ft=ft[keep]),
        Geometry(down=down, wall_y=wall_y, box_x=None if width is None else (0.0, width)),
        policy=policy, duplicates="average", meta=meta)


def _read_frame(centres, adjacency, frame, id_base):
    """The centres (dict of arrays, :func:`_centres`) and the adjacency rows (C, 5) with
    their line numbers of one frame (``frame``, or the files' only one), and the frame.
    A frame the files' indexes hold is read from its own bytes only."""
    spans = _frame_spans(centres, adjacency, frame)
    if spans is not None:
        c, clines = _adjacency(adjacency, spans[1])
        return _centres(centres, id_base, spans[0]), c, clines, int(frame)
    cen = _centres(centres, id_base)
    c, clines = _adjacency(adjacency)
    frames = integral(adjacency, c[:, 0], "frame", clines)
    have_cen = None if cen["frame"] is None else np.unique(cen["frame"])
    frame = _choose_frame(centres, adjacency, frame, np.unique(frames), have_cen)
    if cen["frame"] is not None:
        sel = cen["frame"] == frame
        cen = {k: (v[sel] if isinstance(v, np.ndarray) else v) for k, v in cen.items()}
    at = frames == frame
    return cen, c[at], clines[at], frame


def _frame_spans(centres, adjacency, frame):
    """(centres span or None for an untracked file, adjacency span) of ``frame`` when
    both files are indexed and hold it; None otherwise (then the whole files are read,
    with their checks and messages)."""
    if frame is None:
        return None
    cen_index, adj_index = frame_index(centres, 6), frame_index(adjacency, 5)
    if cen_index is None or adj_index is None or not adj_index.tracked:
        return None
    adj = adj_index.spans.get(int(frame))
    cen = cen_index.spans.get(int(frame)) if cen_index.tracked else None
    if adj is None or (cen_index.tracked and cen is None):
        return None
    return cen, adj


def _check_period(centres, cen, box_x):
    """A periodic width ``box_x`` (pixels) must hold the centres of the image: an image
    of one period spans less than its width in x, so a smaller ``box_x`` would wrap
    discs onto each other (``box_x=1`` put every x into [0, 1))."""
    if box_x is None or cen["pos"].shape[0] < 2:
        return
    x = cen["pos"][:, 0]
    span = float(x.max() - x.min())
    if span >= box_x:
        raise FileFormatError(centres, f"box_x={box_x:g} px is not wider than the centres' "
                              f"spread in x, {span:.6g} px (x from {float(x.min()):.6g} to "
                              f"{float(x.max()):.6g}): an image of one period of a packing "
                              "periodic in x is narrower than the period; give the period in "
                              "pixels (CLI --box-x), or no box_x for an image that is not "
                              "periodic")


def _check_listing(adjacency, ci, cj, clines) -> int:
    """PeGS2's ``adjacencyMatrix`` lists every disc–disc contact once from each disc
    (id1-id2 and id2-id1, two fits; 99 of 99 and 26 of 26 pairs in PeGS2's own test
    output, ``data/pegs_real``). The same ordered pair twice is an error (a copied row,
    which averaging would hide); a pair listed from one disc only means rows are missing
    (a truncated or edited file: the file announces no count to compare with), which is
    logged as a warning and returned (``meta["contacts_listed_once"]``)."""
    disc = np.flatnonzero(cj >= 0)
    a, b = ci[disc], cj[disc]
    order = np.lexsort((b, a))
    same = np.flatnonzero((a[order][1:] == a[order][:-1]) & (b[order][1:] == b[order][:-1]))
    if same.size:
        r, t = sorted((int(disc[order[same[0]]]), int(disc[order[same[0] + 1]])))
        raise FileFormatError(adjacency, f"contact {int(ci[t])}-{int(cj[t])} is listed twice "
                              f"from particle {int(ci[t])} (also on line {int(clines[r])}); "
                              "PeGS2 lists a contact once from each disc: remove the copy",
                              int(clines[t]))
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    _, count = np.unique(np.column_stack([lo, hi]), axis=0, return_counts=True)
    once = int((count == 1).sum())
    if once:
        log.warning("%s: %d of %d disc-disc contact(s) are listed from one disc only; PeGS2 "
                    "lists every contact from both discs, so rows are missing (truncated or "
                    "edited file?): their forces are one fit's, and contacts missing from "
                    "both sides are not seen", adjacency, once, count.size)
    return once


def _contact_ends(adjacency, c, clines):
    """The rows' ids (id1, id2) with a wall (−1) always second; a row between two walls
    or a negative id other than −1 is an error naming its line."""
    ci = integral(adjacency, c[:, 1], "particle id", clines)
    cj = integral(adjacency, c[:, 2], "particle id", clines)
    swap = (ci == -1) & (cj != -1)
    ci, cj = np.where(swap, cj, ci), np.where(swap, ci, cj)
    bad = np.flatnonzero(ci == -1)
    if bad.size:
        raise FileFormatError(adjacency, "contact between two walls (both ids -1)",
                              int(clines[bad[0]]))
    bad = np.flatnonzero((cj < 0) & (cj != -1))
    if bad.size:
        raise FileFormatError(adjacency, f"id {int(cj[bad[0]])}: negative ids other than -1 (a "
                              "wall) are not particles", int(clines[bad[0]]))
    return ci, cj


def _walls(adjacency, centres, ci, cj, k, edge, pos, radius, clines, down, meta):
    """Wall rows (id −1) to the wall the disc's edge flag names (2: image bottom, −2: top,
    ±1: a side wall, dropped and counted in ``meta``; without flags the nearer of top
    and bottom). ``k`` (C,) are the discs' indices. Returns ``cj`` with the wall ids,
    the rows to keep and the (top, bottom) wall coordinates (file frame): the outermost
    surface of the discs touching each wall, else one radius beyond the outermost disc."""
    wall = cj == -1
    keep = np.ones(ci.size, bool)
    sign = 1.0 if down == "+y" else -1.0
    yg = sign * pos[:, 1]
    kw = k[wall]
    if edge is None:
        top_side = yg[kw] < 0.5 * (yg.min() + yg.max())
    else:
        e = edge[kw] * (1 if down == "+y" else -1)  # 2: bottom in gnet's frame
        none = np.flatnonzero(e == 0)
        if none.size:
            m = int(np.flatnonzero(wall)[none[0]])
            raise FileFormatError(adjacency, f"particle {int(ci[m])} has a wall contact (id "
                                  f"-1) but edge flag 0 in {centres}; PeGS2 looks for wall "
                                  "contacts only on discs flagged 2, -2 (top/bottom) or ±1 "
                                  f"(sides); {_SAME_FRAME}",
                                  int(clines[m]))
        side = np.abs(e) == 1
        keep[np.flatnonzero(wall)[side]] = False
        meta["side_wall_contacts_dropped"] = int(side.sum())
        top_side = e == -2
    cj = cj.copy()
    cj[np.flatnonzero(wall)] = np.where(top_side, TOP_WALL_ID, BOTTOM_WALL_ID)
    flat_keep = keep[wall]
    kt, kb = kw[top_side & flat_keep], kw[~top_side & flat_keep]
    reach = float(radius.max())
    y_top = (yg[kt] - radius[kt]).min() if kt.size else yg.min() - reach
    y_bot = (yg[kb] + radius[kb]).max() if kb.size else yg.max() + reach
    return cj, keep, (sign * y_top, sign * y_bot)


def _contact_normals(adjacency, centres, ids, ci, cj, k, pos, clines, width, down):
    """(C, 2) unit vectors from id1 towards its partner (file frame): the other centre
    (the minimum image with a periodic ``width``), or the wall along y."""
    wall = cj < 0
    u = np.zeros((ci.size, 2))
    disc = np.flatnonzero(~wall)
    d = pos[lookup(adjacency, ids, cj[disc], clines[disc], particles_path=centres)] - pos[k[disc]]
    if width is not None:
        d[:, 0] -= width * np.round(d[:, 0] / width)
    u[disc] = d / np.maximum(np.hypot(d[:, 0], d[:, 1]), np.finfo(float).tiny)[:, None]
    u[wall, 1] = np.where(cj[wall] == BOTTOM_WALL_ID, 1.0, -1.0) * (1.0 if down == "+y" else -1.0)
    return u


def _check_gaps(adjacency, centres, ids, ci, cj, k, pos, radius, clines, skip, scale, width,
                gap_tolerance):
    """The gap check of :func:`assemble`, with PeGS advice: the gap in pixels and the
    ``gap_tolerance`` that would accept the file."""
    if gap_tolerance is None or skip.all():
        return
    disc = np.flatnonzero(~skip)
    a = k[disc]
    b = lookup(adjacency, ids, cj[disc], clines[disc], particles_path=centres)
    d = pos[b] - pos[a]
    if width is not None:
        d[:, 0] -= width * np.round(d[:, 0] / width)
    sum_r = radius[a] + radius[b]
    need = (np.hypot(d[:, 0], d[:, 1]) - sum_r) / sum_r
    m = int(np.argmax(need))
    if need[m] > gap_tolerance:
        e = int(disc[m])
        raise FileFormatError(
            adjacency, f"particles {int(ci[e])} and {int(cj[e])} are listed in contact but their "
            f"outlines are {need[m] * sum_r[m] / scale:.4g} px apart (r_i + r_j = "
            f"{sum_r[m] / scale:.4g} px); PeGS2 calls discs neighbours within its tolerance "
            f"cdParams.dtol (pixels, often 10-30): pass gap_tolerance={need[m]:.3g} or more "
            f"(CLI --gap-tolerance {need[m]:.3g}, or off)"
            + (f"; or {_SAME_FRAME}" + ("" if width is not None else "; or, for an image of a "
               "packing periodic in x, pass its period in pixels as box_x (CLI --box-x)")
               if need[m] * sum_r[m] / scale > 30 else ""), int(clines[e]))


@renamed_keywords(centres="path", adjacency="contacts")
def write_pegs(net: ForceNetwork, path, contacts, *, frame: int = 1, scale: float = 1.0) -> tuple:
    """Write a packing in PeGS2's layout (``*_centers.txt`` + ``*_Adjacency.txt``), atomically.

    Centres: ``x,y,r,edge`` per disc (pixels: lengths divided by ``scale``; ids are the
    line order from 1), edge 2 for discs touching the bottom wall, −2 the top wall, 0
    otherwise (gnet's y points down, as an image's). Adjacency: ``frame,id1,id2,ft,fn``
    in the order PeGS2's ``adjacencyMatrix`` writes it (by id2, then id1; wall contacts,
    id2 = −1, last), every disc–disc contact from both discs, ft = 0 (the network's
    ``ft`` is not written). Read back with
    ``read_pegs(path, contacts, scale=scale, box_x=net.box_x / scale)``.
    """
    scale = as_positive("scale", scale)
    disc = ~np.isin(net.kind, (3, 4))
    nd = int(disc.sum())
    i, j = net.i.astype(np.int64), net.j.astype(np.int64)
    flip = ~disc[i]
    i, j = np.where(flip, j, i), np.where(flip, i, j)
    edge = np.zeros(nd, np.int64)
    for kind, flag in ((4, 2), (3, -2)):
        edge[i[net.kind[j] == kind]] = flag
    xyr = np.column_stack([net.pos[:nd] / scale, net.radius[:nd] / scale])
    cen = [f"{x:.17g},{y:.17g},{r:.17g},{e}\n" for (x, y, r), e in zip(xyr, edge)]
    dd = disc[j]
    rows = np.concatenate([np.column_stack([i[dd], j[dd]]), np.column_stack([j[dd], i[dd]])]) + 1
    f = np.concatenate([net.force[dd], net.force[dd]])
    order = np.lexsort((rows[:, 0], rows[:, 1]))
    adj = [f"{frame},{a},{b},0,{v:.17g}\n" for (a, b), v in zip(rows[order], f[order])]
    adj += [f"{frame},{a + 1},-1,0,{v:.17g}\n" for a, v in zip(i[~dd], net.force[~dd])]
    return write_text(path, "".join(cen)), write_text(contacts, "".join(adj))

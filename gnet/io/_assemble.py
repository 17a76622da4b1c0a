"""From the raw tables of any packing format to a checked :class:`~gnet.ForceNetwork`.

Every reader parses its format into particle arrays (ids, positions, radii, the line
each came from) and contact arrays (the two ids or a wall code, normal force, optional
overlap / branch vector, the line each came from) and hands them to :func:`assemble`,
which does the checks every format needs once: duplicate ids, contacts naming unknown
particles or themselves, duplicate contacts, particles far apart, the direction of
"down", periodic wrapping, and finally :func:`gnet.network.packing_network`.
"""

from __future__ import annotations

import logging

import numpy as np

from gnet.io._text import FileFormatError
from gnet.network import BOTTOM_WALL_ID, TOP_WALL_ID, packing_network

log = logging.getLogger(__name__)

#: Accepted values of every reader's ``down`` option for 2D packings.
DOWNS = ("+y", "-y")
#: ... and for 3D packings: the sign and the axis (z by default, y possible).
DOWNS_3D = ("+z", "-z", "+y", "-y")
#: Accepted values of every reader's ``negative_forces`` option (see :func:`assemble`).
NEGATIVE_FORCES = ("zero", "drop", "error")
#: Default relative gap tolerance: a contact whose surfaces are further apart than this
#: fraction of a_i + a_j is reported as an error.
GAP_TOLERANCE = 0.25
#: Largest part of a file's tangential force along the contact normal, relative to
#: |fn| + |ft|, that :func:`assemble` removes as round-off (more is an error).
TANGENTIAL_NORMAL_MAX = 1e-3
#: Largest accepted ratio of the largest normal force to the median positive one
#: (:func:`check_force_range`).
FORCE_RATIO_MAX = 1e12


def check_gap_tolerance(gap_tolerance):
    """``gap_tolerance`` as a float, or None (no gap check); anything else but a finite
    number >= 0 is a ValueError. 0 refuses any gap between listed contacts."""
    if gap_tolerance is None:
        return None
    ok = isinstance(gap_tolerance, (int, float, np.integer, np.floating)) and not isinstance(
        gap_tolerance, (bool, np.bool_))
    if not ok or not (np.isfinite(gap_tolerance) and gap_tolerance >= 0):
        raise ValueError(f"gap_tolerance: expected None (no gap check) or a finite number >= 0 "
                         f"(the largest surface gap of a listed contact, as a fraction of "
                         f"a_i + a_j), got {gap_tolerance!r}")
    return float(gap_tolerance)


def check_negative_forces(policy):
    """``policy`` if it is one of :data:`NEGATIVE_FORCES`, else a ValueError."""
    if policy not in NEGATIVE_FORCES:
        raise ValueError(f"negative_forces: expected one of {NEGATIVE_FORCES} ('zero': a "
                         f"tensile normal force becomes 0, the contact is kept as touching but "
                         f"not force-bearing; 'drop': the contact is removed; 'error': the "
                         f"file is refused), got {policy!r}")
    return policy


def check_force_range(path, fn, lines):
    """Refuse normal forces whose ratios float64 cannot carry through the analysis.

    The statistics normalize F to F̄ = 1, so one force ``FORCE_RATIO_MAX`` (1e12) times
    the median positive force or more (a mis-scaled or corrupted row, such as 1e308
    among forces of order 1) would leave every other F at round-off level or
    subnormal, and sums of forces near the float64 limit overflow to inf. Both are an
    error naming the row; the forces' units themselves are free (any common scale)."""
    pos = fn[fn > 0]
    if not pos.size:
        return
    k = int(np.argmax(fn))
    med = float(np.median(pos))
    if fn[k] > FORCE_RATIO_MAX * med:
        raise FileFormatError(path, f"normal force {float(fn[k]):.6g} is more than "
                              f"{FORCE_RATIO_MAX:g} times the median positive force {med:.6g}; "
                              "gnet refuses such force ratios (normalized to F̄ = 1, every other "
                              "force would be lost to round-off); is this row corrupted or in "
                              "other units?", int(lines[k]))
    with np.errstate(over="ignore"):
        total = float(np.abs(fn).sum()) * 8  # F sums a few contacts; margin for the means
    if not np.isfinite(total):
        raise FileFormatError(path, f"normal force {float(fn[k]):.6g}: the forces are so large "
                              "that their sums overflow float64; rescale the force column "
                              "(any common unit works)", int(lines[k]))


def check_overlaps(path, overlap, disc_pair, geometric, sum_r, wall_radius, lines):
    """The overlaps of a file, checked against the geometry (policy of :func:`assemble`).

    ``disc_pair`` (C,) bool marks disc–disc contacts; ``geometric`` (D,) and ``sum_r``
    (D,) are a_i + a_j − |r_ij| and a_i + a_j of those; ``wall_radius`` (C,) the disc's
    radius for a wall contact (0 for a disc pair). Returns the overlaps to keep."""
    limit = np.where(disc_pair, 0.0, wall_radius)
    limit[disc_pair] = sum_r
    big = np.flatnonzero(overlap > limit)
    if big.size:
        k = int(big[0])
        what = "a_i + a_j" if disc_pair[k] else "the disc's radius (wall contact)"
        raise FileFormatError(path, f"overlap {float(overlap[k]):.6g} is larger than {what} = "
                              f"{float(limit[k]):.6g}: the discs would be inside each other; "
                              "check the overlap column and its units", int(lines[k]))
    geo = np.full(overlap.size, np.nan)
    geo[disc_pair] = geometric
    tol = np.where(disc_pair, 1e-6 * limit, 0.0)
    flipped = np.flatnonzero((overlap < -tol) & (geo > tol))
    if flipped.size:
        k = int(flipped[0])
        raise FileFormatError(path, f"overlap {float(overlap[k]):.6g} < 0 disagrees in sign with "
                              f"the geometry (a_i + a_j - |r_ij| = {float(geo[k]):.6g} > 0: the "
                              f"discs do overlap; {flipped.size} such row(s)); gnet's overlaps "
                              "are positive in contact: is the overlap column signed the other "
                              "way?", int(lines[k]))
    neg = overlap < 0
    if neg.any():
        log.info("%s: %d negative overlap(s) where the surfaces are apart set to 0", path,
                 int(neg.sum()))
    return np.where(neg, 0.0, overlap)


def check_down(down: str, dim: int = 2) -> str:
    """``down`` if it is valid for a ``dim``-dimensional packing: "+y"/"-y" in 2D (the
    compression axis is y), "+z"/"-z" (or "+y"/"-y") in 3D, the letter naming the
    compression axis and the sign saying whether the file's coordinate along it points
    down (+) or up (−, gravity along −axis)."""
    if dim == 3:
        if down not in DOWNS_3D:
            raise ValueError(f"down: expected '+z' (z points down, gnet's 3D convention) or "
                             f"'-z' (z points up, gravity along -z) for a 3D packing (or "
                             f"'+y'/'-y' for y as its axis), got {down!r}")
        return down
    if down not in DOWNS:
        hint = ("; '+z'/'-z' name the axis of a 3D packing, and this one is 2D"
                if down in DOWNS_3D else "")
        raise ValueError(f"down: expected '+y' (y points down, gnet's convention) or '-y' "
                         f"(y points up, gravity along -y), got {down!r}{hint}")
    return down


def unique_ids(path, ids, lines):
    """``(order, sorted ids)`` of particle ids; a repeated id is an error naming its line."""
    ids = np.asarray(ids, dtype=np.int64)
    order = np.argsort(ids, kind="stable")
    sid = ids[order]
    dup = np.flatnonzero(sid[1:] == sid[:-1])
    if dup.size:
        a, b = order[dup[0]], order[dup[0] + 1]
        raise FileFormatError(path, f"particle id {int(ids[b])} appears twice (first on line "
                              f"{int(lines[a])})", int(lines[b]))
    return order, sid


def lookup(path, ids, query, query_lines, *, particles_path=None) -> np.ndarray:
    """Indices into ``ids`` of the file ids ``query``; an unknown id is an error naming
    its line (``query_lines``, 1-based) in ``path``."""
    ids = np.asarray(ids, dtype=np.int64)
    query = np.asarray(query, dtype=np.int64)
    order = np.argsort(ids, kind="stable")
    sid = ids[order]
    if sid.size == 0:
        if query.size:
            raise FileFormatError(path, "contact names a particle, but there are none",
                                  int(query_lines[0]))
        return np.zeros(0, np.int64)
    k = np.clip(np.searchsorted(sid, query), 0, sid.size - 1)
    ok = sid[k] == query
    if not ok.all():
        m = int(np.flatnonzero(~ok)[0])
        src = f" in {particles_path}" if particles_path is not None else ""
        raise FileFormatError(path, f"contact names particle {int(query[m])}, which is not "
                              f"among the particles{src}", int(query_lines[m]))
    return order[k]


def check_walls(path, walls_path, ids, y, wall_y, lines, down):
    """The top wall above the bottom one and every disc centre between them (axis down:
    ``wall_y[0] < y < wall_y[1]``, in gnet's frame, after ``down``; ``y`` the coordinate
    along the axis ``down`` names, y or z), or an error naming the file and, for a disc
    outside, its line. Messages quote the file's coordinates."""
    s = 1.0 if down[0] == "+" else -1.0
    c = down[1]
    top, bottom = float(wall_y[0]), float(wall_y[1])
    if not top < bottom:
        raise FileFormatError(walls_path, f"the top wall ({c} = {s * top:g}) is not above the "
                              f"bottom wall ({c} = {s * bottom:g}) with down={down!r} (gnet's {c} "
                              f"points down: the top wall has the smaller {c}); are the two walls "
                              "swapped, or is down wrong?")
    out = np.flatnonzero(~((y > top) & (y < bottom)))
    if out.size:
        k = int(out[0])
        raise FileFormatError(path, f"particle {int(ids[k])} has its centre at {c} = {s * y[k]:g}, "
                              f"not between the top wall ({c} = {s * top:g}) and the bottom wall "
                              f"({c} = {s * bottom:g}); {out.size} particle(s) lie outside the walls",
                              int(lines[k]))


def flat_wall_force(fn, u, ft, ax):
    """A contact with a wall particle (or a curved wall) seen as one with a flat wall.

    gnet's walls are planes normal to the compression axis ``ax``, so a wall contact is
    along the axis. Given the contact's normal force ``fn`` (C,), compressive positive,
    the unit normal ``u`` (C, d) from the wall (particle) to the grain and the tangential
    force ``ft`` (C, d) on the grain, all in the file's frame, the whole force on the
    grain is fn u + ft; its part along the axis, taken positive when it pushes the grain
    away from the wall, is the flat wall's normal force, and the rest (in the wall plane)
    its tangential force. Returns (fn_wall (C,), ft_wall (C, d))."""
    whole = fn[:, None] * u + ft
    fn_wall = whole[:, ax] * np.sign(u[:, ax])
    ft_wall = whole.copy()
    ft_wall[:, ax] = 0.0
    return fn_wall, ft_wall


def _subset(keep, *arrays):
    """Every per-contact array (or None) restricted to the rows ``keep``."""
    return tuple(None if a is None else a[keep] for a in arrays)


def assemble(*, path, ids, pos, radius, particle_lines, ci, cj, fn, contact_lines,
             box_x=None, box_y=None, box_z=None, wall_y=None, overlap=None, branch=None,
             stiffness=None, ft=None,
             duplicates="error", gap_tolerance=GAP_TOLERANCE, down="+y", meta=None,
             contacts_path=None, walls_path=None, negative_forces="zero"):
    """Check raw packing tables and build the packing's ForceNetwork.

    Parameters
    ----------
    path, contacts_path, walls_path : path-like
        Files the particles / contacts / wall positions came from (for messages;
        ``contacts_path`` and ``walls_path`` default to ``path``).
    ids : (N,) int
        Particle ids as the file names them (any integers, unique).
    pos : (N, d) float, d = 2 or 3
        Centres in the file's coordinates (x, y) or (x, y, z).
    radius : (N,) float
        Radii (> 0).
    particle_lines, contact_lines : (N,), (C,) int
        1-based line numbers of every particle and contact row.
    ci, cj : (C,) int
        Contact ends as file ids; ``cj`` may hold :data:`~gnet.network.BOTTOM_WALL_ID`
        or :data:`~gnet.network.TOP_WALL_ID` (walls in gnet's y-down sense, i.e. the
        caller has already decided which wall is the bottom one after ``down``).
    fn : (C,) float
        Normal force, compressive positive. Negative (tensile) values are handled by
        ``negative_forces``. Any unit; a force more than :data:`FORCE_RATIO_MAX` times the
        median positive force, or forces whose sums overflow, are an error
        (:func:`check_force_range`).
    box_x, box_y, box_z : (float, float) or None
        (lo, hi) of every periodic direction (``box_z`` in 3D only). An in-plane
        direction (not the compression axis) that is periodic is wrapped and gets the
        minimum image; the compression axis may be periodic in the file (LAMMPS boxes),
        but no contact may cross that boundary (gnet networks are bounded by walls
        along the axis).
    wall_y : (float, float) or None
        Coordinate along the compression axis (y in 2D, the axis ``down`` names in 3D)
        of the (top, bottom) wall surfaces in the file's coordinates (before ``down``).
    overlap : (C,) float or None
        Overlap δr >= 0 of every contact, positive where the surfaces interpenetrate.
        Checked against the geometry: an overlap larger than a_i + a_j (a wall contact:
        than a_i) is an error, as is a negative overlap where the positions say the two
        discs overlap (by more than 1e-6 (a_i + a_j)): the sign disagrees, so the column
        is signed the other way or corrupt (taking |δr| would silently inflate δR). A
        negative overlap where the surfaces are apart (a tolerated gap, see
        ``gap_tolerance``; wall contacts, whose geometry gnet does not check) is set to 0:
        such a contact touches without interpenetrating.
    branch : (C, d) float or None
        Branch vectors from the file; checked (up to sign) against the minimum image of
        the positions.
    stiffness : (C,) float or None
        Contact stiffness of every row (kept with its row when rows are merged or
        dropped; default 1).
    ft : (C, d) float or None
        Tangential force on particle ``ci`` from ``cj`` (a wall contact: from the wall,
        in the wall plane), in the file's coordinates and force units; None when the
        file has no tangential forces. NaN or inf is an error naming the line. The part
        along the contact normal (the minimum image of the positions; the compression
        axis for a wall contact) is removed: files print a few digits, so it is
        round-off; more than :data:`TANGENTIAL_NORMAL_MAX` of |fn| + |ft| is an error.
        It becomes the network's ``ft`` (the axis component negated with ``down`` "-");
        ``meta["tangential"]`` records whether it was given.
    duplicates : {"error", "average"}
        A disc pair listed twice: an error (formats that list each contact once), or
        averaged ("average", experimental data measured from both sides). MercuryDPM,
        which writes mobile pairs twice and pairs with a fixed particle once, pairs its
        rows itself (:mod:`gnet.io.mercury`) and passes each contact once.
    gap_tolerance : float or None
        Largest allowed surface gap of a contact, relative to a_i + a_j (finite, >= 0);
        None skips it.
    down : {"+y", "-y"} in 2D; {"+z", "-z", "+y", "-y"} in 3D
        The compression axis and which way it points in the file: "+y" keeps y, "-y"
        negates it (3D: "+z" / "-z" likewise, z being the axis).
    meta : dict
        Extra ``meta`` entries.
    negative_forces : {"zero", "drop", "error"}
        Policy for tensile normal forces (fn < 0), which real tools write in ordinary
        output: LAMMPS ``pair/local force`` and MercuryDPM ``.fstat`` include the viscous
        damping force of separating contacts, PeGS2 writes f·cos α. "zero" (default):
        the force (and a tangential force ``ft``) becomes 0 and the contact stays,
        touching but not force-bearing (so it counts in N_C but not for the rattler
        rule, and no negative force reaches F or q). "drop": the contact row is removed. "error": the file is refused, naming the
        first such line. Whatever the policy, ``meta["negative_forces"]`` records
        ``policy``, ``count`` (rows with fn < 0, after merging duplicate rows), ``share``
        (Σ|fn| over them / Σ|fn| over all rows) and ``min`` (the most negative fn), and a
        warning is logged when count > 0.

    Notes
    -----
    Contacts whose normal force is exactly 0 (after ``negative_forces``) and whose
    surfaces are apart are not contacts (open pairs): they are what LAMMPS ``compute
    pair/local`` lists with its default ``cutoff type``. Apart means, for two particles,
    a centre distance > a_i + a_j; for a wall contact, a negative ``overlap`` (the
    reader's measure, from the real wall particle or wall shape) or, without overlaps,
    a centre further than its radius from the wall plane ``wall_y``. Open pairs are
    dropped before the gap check and counted in ``meta["open_pairs_dropped"]``, those
    with a wall also in ``meta["open_wall_pairs_dropped"]``.
    """
    cpath = path if contacts_path is None else contacts_path
    gap_tolerance = check_gap_tolerance(gap_tolerance)
    check_negative_forces(negative_forces)
    if duplicates not in ("error", "average"):
        raise ValueError(f"duplicates: expected 'error' or 'average', got {duplicates!r}")
    ids = np.asarray(ids, dtype=np.int64)
    pos = np.array(pos, dtype=float)
    dim = pos.shape[1] if pos.ndim == 2 and pos.shape[1] in (2, 3) else 2
    pos = pos.reshape(-1, dim)
    check_down(down, dim)
    ax = "xyz".index(down[1])
    radius = np.asarray(radius, dtype=float)
    particle_lines = np.asarray(particle_lines, dtype=np.int64)
    contact_lines = np.asarray(contact_lines, dtype=np.int64)
    n = ids.size
    if n == 0:
        raise FileFormatError(path, "the packing has no particles")
    bad = np.flatnonzero(~(radius > 0) | ~np.isfinite(radius))
    if bad.size:
        k = int(bad[0])
        raise FileFormatError(path, f"particle {int(ids[k])} has radius {float(radius[k])!r}; radii "
                              "must be finite numbers > 0", int(particle_lines[k]))
    bad = np.flatnonzero(~np.isfinite(pos).all(axis=1))
    if bad.size:
        k = int(bad[0])
        raise FileFormatError(path, f"particle {int(ids[k])} has a NaN or infinite position",
                              int(particle_lines[k]))
    order, sid = unique_ids(path, ids, particle_lines)
    ci = np.asarray(ci, dtype=np.int64)
    cj = np.asarray(cj, dtype=np.int64)
    fn = np.asarray(fn, dtype=float)
    bad = np.flatnonzero(~np.isfinite(fn))
    if bad.size:
        raise FileFormatError(cpath, "normal force is NaN or infinite", int(contact_lines[bad[0]]))
    check_force_range(cpath, fn, contact_lines)
    bad = np.flatnonzero(fn < 0)
    if bad.size and negative_forces == "error":
        raise FileFormatError(cpath, f"normal force {float(fn[bad[0]])!r} < 0 ({bad.size} "
                              "negative in all): gnet reads packings of repulsive discs, whose "
                              "contact forces are compressive (>= 0); pass negative_forces="
                              "'zero' (CLI --negative-forces zero, the default) to treat tensile "
                              "rows as touching but not force-bearing, or 'drop' to remove them",
                              int(contact_lines[bad[0]]))
    wall = (cj == BOTTOM_WALL_ID) | (cj == TOP_WALL_ID)

    def index_of(v):
        k = np.searchsorted(sid, v)
        k = np.clip(k, 0, n - 1)
        ok = sid[k] == v
        return order[k], ok

    ii, ok_i = index_of(ci)
    jj, ok_j = index_of(cj)
    ok_j |= wall
    for ok, col in ((ok_i, ci), (ok_j, cj)):
        if not ok.all():
            k = int(np.flatnonzero(~ok)[0])
            raise FileFormatError(cpath, f"contact names particle {int(col[k])}, which is not "
                                  f"in {path}", int(contact_lines[k]))
    jj = np.where(wall, cj, jj)
    selfc = np.flatnonzero(~wall & (ii == jj))
    if selfc.size:
        k = int(selfc[0])
        raise FileFormatError(cpath, f"contact joins particle {int(ci[k])} to itself",
                              int(contact_lines[k]))
    if overlap is not None:
        overlap = np.asarray(overlap, dtype=float)
        bad = np.flatnonzero(~np.isfinite(overlap))
        if bad.size:
            raise FileFormatError(cpath, "overlap is NaN or infinite", int(contact_lines[bad[0]]))
    if branch is not None:
        branch = np.array(branch, dtype=float).reshape(-1, dim)
    if stiffness is not None:
        stiffness = np.asarray(stiffness, dtype=float)
    if ft is not None:
        ft = np.array(ft, dtype=float).reshape(-1, dim)
        bad = np.flatnonzero(~np.isfinite(ft).all(axis=1))
        if bad.size:
            raise FileFormatError(cpath, "tangential force is NaN or infinite",
                                  int(contact_lines[bad[0]]))
    # ------------------------------------------------------------- duplicate contacts
    # disc pairs only: a disc may touch a wall (made of several wall particles) twice
    lo = np.where(wall, -1 - np.arange(ci.size), np.minimum(ii, jj))
    hi = np.where(wall, 0, np.maximum(ii, jj))
    key_order = np.lexsort((hi, lo))
    same = (lo[key_order][1:] == lo[key_order][:-1]) & (hi[key_order][1:] == hi[key_order][:-1])
    if same.any():
        if duplicates == "error":
            k = int(np.flatnonzero(same)[0])
            a, b = sorted((key_order[k], key_order[k + 1]))
            raise FileFormatError(cpath, f"contact {int(ci[b])}-{int(cj[b])} is listed twice "
                                  f"(also on line {int(contact_lines[a])}); each contact must "
                                  "appear once", int(contact_lines[b]))
        start = np.concatenate([[True], ~same])
        gid = np.cumsum(start) - 1
        rep = key_order[start]
        members = key_order
        # "average": experimental forces measured from both discs
        count = np.bincount(gid)
        fn = fn.copy()
        fn[rep] = np.bincount(gid, weights=fn[members]) / count
        if overlap is not None:
            overlap = overlap.copy()
            overlap[rep] = np.bincount(gid, weights=overlap[members]) / count
        if ft is not None:
            # the force on the lower-index particle: a row listed from the other one
            # carries the reaction
            s = np.where(ii == lo, 1.0, -1.0)[:, None]
            ft = ft.copy()
            ft[rep] = s[rep] * np.column_stack([
                np.bincount(gid, weights=(s * ft)[members, k]) for k in range(dim)]) / count[:, None]
        keep = np.zeros(ci.size, bool)
        keep[rep] = True
        log.info("%s: %d duplicate contact row(s) merged", cpath, int((~keep).sum()))
        ii, jj, fn, wall, contact_lines, ci, cj, overlap, branch, stiffness, ft = _subset(
            keep, ii, jj, fn, wall, contact_lines, ci, cj, overlap, branch, stiffness, ft)
    # ------------------------------------------------------------- tensile forces
    rows = int(contact_lines.size)
    neg = fn < 0
    total = float(np.abs(fn).sum())
    negative = {"policy": negative_forces, "count": int(neg.sum()),
                "share": float(np.abs(fn[neg]).sum() / total) if total > 0 else 0.0,
                "min": float(fn[neg].min()) if neg.any() else 0.0}
    if neg.any():
        log.warning("%s: %d contact(s) with a tensile normal force (min %.3g, %.2g %% of the "
                    "total |fn|): %s", cpath, negative["count"], negative["min"],
                    100 * negative["share"],
                    "set to 0 (touching, not force-bearing)" if negative_forces == "zero"
                    else "dropped")
        if negative_forces == "zero":
            fn = np.where(neg, 0.0, fn)
            if ft is not None:
                ft = np.where(neg[:, None], 0.0, ft)
        else:
            keep = ~neg
            ii, jj, fn, wall, contact_lines, ci, cj, overlap, branch, stiffness, ft = _subset(
                keep, ii, jj, fn, wall, contact_lines, ci, cj, overlap, branch, stiffness, ft)
    # ------------------------------------------------------------- geometry
    coord = [pos[:, k].copy() for k in range(dim)]
    period = [None] * dim
    for k, box in enumerate((box_x, box_y, box_z)[:dim]):
        if box is None:
            continue
        lo, hi = float(box[0]), float(box[1])
        period[k] = hi - lo
        if not (np.isfinite(period[k]) and period[k] > 0):
            what = {0: "width", 1: "height"}.get(k, "length") if dim == 2 else "length"
            raise FileFormatError(path, f"periodic {'xyz'[k]} box ({lo}, {hi}) has no positive "
                                  f"{what}")
        coord[k] = lo + np.mod(coord[k] - lo, period[k])
    if box_z is not None and dim == 2:
        raise FileFormatError(path, "periodic z box given for a 2D packing")
    dd = ~wall
    a, b = ii[dd], jj[dd]
    d = np.column_stack([coord[k][b] - coord[k][a] for k in range(dim)])
    for k in range(dim):
        if period[k] is not None and k != ax:
            d[:, k] -= period[k] * np.round(d[:, k] / period[k])
    if period[ax] is not None:
        wrap = np.abs(d[:, ax]) > period[ax] / 2
        if wrap.any():
            k = int(np.flatnonzero(dd)[np.flatnonzero(wrap)[0]])
            c = "xyz"[ax]
            others = " and ".join("xyz"[m] for m in range(dim) if m != ax)
            raise FileFormatError(cpath, f"contact crosses the periodic boundary in {c}; gnet "
                                  f"networks are periodic in {others} only (give the packing walls, "
                                  f"or a box that is not periodic in {c})", int(contact_lines[k]))
    if branch is not None:
        bd = branch[dd]
        tol = 1e-6 * (radius[a] + radius[b]) + 1e-9
        err = np.minimum(np.abs(bd - d).max(axis=1), np.abs(bd + d).max(axis=1))
        bad = np.flatnonzero(err > np.maximum(tol, 1e-3 * np.hypot.reduce(d, axis=1)))
        if bad.size:
            k = int(np.flatnonzero(dd)[bad[0]])
            got = ", ".join(f"{v:g}" for v in bd[bad[0]])
            want = ", ".join(f"{v:g}" for v in d[bad[0]])
            raise FileFormatError(cpath, f"branch vector ({got}) disagrees with the minimum "
                                  f"image of the positions ({want})", int(contact_lines[k]))
    dist = np.hypot.reduce(d, axis=1)
    sum_r = radius[a] + radius[b]
    # pairs listed with zero force whose surfaces are apart: not contacts (LAMMPS cutoff type)
    open_pair = (fn == 0) & _apart(dist > sum_r, dd, ii, jj, radius, coord[ax], wall_y, overlap)
    open_wall = int((open_pair & wall).sum())
    if open_pair.any():
        keep = ~open_pair
        log.info("%s: %d listed pair(s) with zero force and a positive gap dropped (not in "
                 "contact; %d with a wall)", cpath, int(open_pair.sum()), open_wall)
        ii, jj, fn, wall, contact_lines, ci, cj, overlap, branch, stiffness, ft = _subset(
            keep, ii, jj, fn, wall, contact_lines, ci, cj, overlap, branch, stiffness, ft)
        kd = keep[dd]
        a, b, d, dist, sum_r = a[kd], b[kd], d[kd], dist[kd], sum_r[kd]
        dd = ~wall
    if overlap is not None:
        overlap = check_overlaps(cpath, overlap, dd, sum_r - dist, sum_r,
                                 np.where(dd, 0.0, radius[ii]), contact_lines)
    if gap_tolerance is not None:
        bad = np.flatnonzero(dist - sum_r > gap_tolerance * sum_r)
        if bad.size:
            k = int(np.flatnonzero(dd)[bad[0]])
            raise FileFormatError(
                cpath, f"particles {int(ci[k])} and {int(cj[k])} are listed in contact but "
                f"their surfaces are {dist[bad[0]] - sum_r[bad[0]]:.4g} apart (centre distance "
                f"{dist[bad[0]]:.4g}, radii sum {sum_r[bad[0]]:.4g}); check the units and "
                "the length scale, or relax gap_tolerance", int(contact_lines[k]))
    if wall.any() and wall_y is None:
        k = int(np.flatnonzero(wall)[0])
        raise FileFormatError(cpath, "contact names a wall but the packing has no wall "
                              "positions", int(contact_lines[k]))
    if ft is not None:
        ft = _tangential(cpath, ft, fn, d, dd, cj, ax, down, contact_lines)
    # ------------------------------------------------------------- down
    if down[0] == "-":
        coord[ax] = -coord[ax]
        if wall_y is not None:
            wall_y = (-float(wall_y[0]), -float(wall_y[1]))
    if wall_y is not None:
        check_walls(path, path if walls_path is None else walls_path, ids, coord[ax], wall_y,
                    particle_lines, down)
    p = np.column_stack(coord)
    info = dict(meta or {})
    info.setdefault("source", str(path))
    info["down"] = down
    info["box_x"] = period[0]
    for k in range(1, dim):
        if period[k] is not None:
            info[f"box_{'xyz'[k]}"] = period[k]
    if wall_y is not None:
        info["walls"] = {"top": float(wall_y[0]), "bottom": float(wall_y[1])}
    info["contacts_in_file"] = rows
    info["negative_forces"] = negative
    info["open_pairs_dropped"] = int(open_pair.sum())
    info["open_wall_pairs_dropped"] = open_wall
    info["tangential"] = ft is not None
    plane = {f"box_{'xyz'[k]}": period[k] for k in range(dim) if k != ax}
    return packing_network(p, radius, ii, jj, fn, **plane, axis=ax, wall_y=wall_y,
                           overlap=overlap, stiffness=stiffness, meta=info, ids=ids, ft=ft)


def _apart(disc_gap, disc_pair, ii, jj, radius, y, wall_y, overlap):
    """(C,) bool: the contacts whose surfaces are apart (a positive gap), the test of an
    open pair (:func:`assemble`, Notes). ``disc_gap`` (D,) is the disc pairs' test,
    centre distance > a_i + a_j; ``disc_pair`` (C,) marks them. A wall contact (``jj``
    a wall id, ``ii`` the disc) is apart where the reader's ``overlap`` is negative (it
    knows the wall's shape: wall particles, curved walls), else, with ``wall_y`` (the
    file frame, as ``y``, the discs' coordinate along the axis), where the disc's centre
    is further than its radius from the flat wall's plane; with neither, it is not."""
    out = np.zeros(disc_pair.size, bool)
    out[disc_pair] = disc_gap
    wall = ~disc_pair
    if overlap is not None:
        out[wall] = overlap[wall] < 0
    elif wall_y is not None and wall.any():
        plane = np.where(jj[wall] == TOP_WALL_ID, float(wall_y[0]), float(wall_y[1]))
        disc = ii[wall]
        out[wall] = np.abs(y[disc] - plane) > radius[disc]
    return out


def _tangential(path, ft, fn, d, disc_pair, cj, ax, down, lines):
    """The file's tangential forces (C, d) on ``ci``, perpendicular to the contact normal
    and in gnet's frame (axis component negated with ``down`` "-"). ``d`` (D, d) are the
    disc pairs' branch vectors (file frame, minimum image); a wall contact's normal is
    the axis. The part along the normal (round-off of printed digits) is removed where
    it exceeds 1e-12 of |fn| + |ft| (so a file gnet wrote reads back bit for bit); more
    than :data:`TANGENTIAL_NORMAL_MAX` of |fn| + |ft| is an error."""
    n = np.zeros_like(ft)
    n[:, ax] = 1.0
    length = np.linalg.norm(d, axis=1)
    n[disc_pair] = d / np.where(length > 0, length, 1.0)[:, None]
    along = (ft * n).sum(axis=1)
    scale = np.abs(fn) + np.linalg.norm(ft, axis=1)
    floor = 1e-12 * float(scale.max()) if scale.size else 0.0
    bad = np.flatnonzero(np.abs(along) > TANGENTIAL_NORMAL_MAX * scale + floor)
    if bad.size:
        k = int(bad[0])
        raise FileFormatError(path, f"tangential force has a component {float(along[k]):.6g} "
                              f"along the contact normal (|fn| + |ft| = {float(scale[k]):.6g}; "
                              f"{bad.size} such row(s)): a tangential force is perpendicular "
                              "to the normal; are the columns the tangential force (LAMMPS "
                              "gran/* pair/local p1 p2 p3, MercuryDPM ft times t)?",
                              int(lines[k]))
    # rows already perpendicular to float64 round-off (gnet's 17-digit files) stay bit for bit
    fix = np.abs(along) > 1e-12 * scale
    ft = np.where(fix[:, None], ft - along[:, None] * n, ft)
    if down[0] == "-":
        ft[:, ax] = -ft[:, ax]
    return ft

"""The checks every packing format needs, whatever the format: arrays in, a
:class:`~gnet.io.text.FileFormatError` naming the file and the line out.

Force ratios float64 can carry (:func:`check_force_range`), overlaps against the geometry
(:func:`check_overlaps`), unique particle ids (:func:`unique_ids`) and contact ends among
them (:func:`lookup`), discs between the walls (:func:`check_walls`), no two particles at
one centre and no radius containing the packing (:func:`check_sizes`). The stages of
:func:`gnet.io.assemble.assemble` call them; the readers call :func:`lookup` and
:func:`unique_ids` for their own tables.
"""

from __future__ import annotations

import logging

import numpy as np

from gnet.io.text import FileFormatError

#: The checks are stages of :func:`gnet.io.assemble.assemble` and log under its name.
log = logging.getLogger("gnet.io.assemble")

#: Largest accepted ratio of the largest normal force to the median positive one
#: (:func:`check_force_range`).
FORCE_RATIO_MAX = 1e12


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
                              f"({c} = {s * bottom:g}); {out.size} particle(s) lie outside the "
                              "walls",
                              int(lines[k]))


def check_sizes(path, ids, pos, radius, lines) -> None:
    """Two sanity rules every packing obeys, whatever the format (``pos`` (N, d) in the
    file's frame):

    * no two particles share a centre (an identical disc listed again under a new id,
      or a copied row): an error naming both lines;
    * no particle contains the centres of all the others: the largest radius must be
      smaller than the distance from its centre to the farthest other centre. Each other
      particle would otherwise overlap it by more than its own radius, which no packing
      of repulsive particles does (soft contacts overlap by a small fraction of a
      radius), so such a radius is a corrupted row or one in other units (1e6 among
      radii of order 1). The bound is the packing's own extent, not a fixed ratio: a
      large intruder, or a wall particle far larger than the grains, is accepted."""
    n = ids.size
    if n < 2:
        return
    pair = _same_centre(pos)
    if pair is not None:
        a, b = sorted(pair, key=lambda k: lines[k])
        raise FileFormatError(path, f"particles {int(ids[a])} and {int(ids[b])} have the same "
                              f"centre ({', '.join(f'{v:g}' for v in pos[a])}; {int(ids[a])} on "
                              f"line {int(lines[a])}): two particles cannot be at one place; "
                              "is this row a copy of that one under a new id?", int(lines[b]))
    k = int(np.argmax(radius))
    far = float(np.sqrt(((pos - pos[k]) ** 2).sum(axis=1)).max())
    if radius[k] > far:
        raise FileFormatError(path, f"particle {int(ids[k])} has radius {float(radius[k]):.6g}, "
                              f"more than the distance {far:.6g} from its centre to the farthest "
                              "other particle's: it would contain every other particle; is this "
                              "row corrupted or in other units?", int(lines[k]))


def _same_centre(pos):
    """Two indices of rows of ``pos`` (N, d) that are equal, or None. One sort of the
    first coordinate; only the rows that share it with another are sorted on every
    coordinate (few in a packing, all of them on a lattice)."""
    order = np.argsort(pos[:, 0])
    x = pos[order, 0]
    tie = np.flatnonzero(x[1:] == x[:-1])
    if not tie.size:
        return None
    cand = order[np.unique(np.concatenate([tie, tie + 1]))]
    sub = cand[np.lexsort(pos[cand].T[::-1])]
    same = np.flatnonzero((pos[sub][1:] == pos[sub][:-1]).all(axis=1))
    return (int(sub[same[0]]), int(sub[same[0] + 1])) if same.size else None

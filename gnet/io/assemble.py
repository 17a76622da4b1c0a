"""From the raw tables of any packing format to a checked :class:`~gnet.ForceNetwork`.

Every reader parses its format into particle arrays (ids, positions, radii, the line
each came from) and contact arrays (the two ids or a wall code, normal force, optional
overlap / branch vector, the line each came from) and hands them to :func:`assemble`,
which does the checks every format needs once: duplicate ids, contacts naming unknown
particles or themselves, duplicate contacts, particles far apart, the direction of
"down", periodic wrapping, and finally :func:`gnet.network.packing_network`.

The array checks the stages share with the readers are in :mod:`gnet.io.checks`; the
wall contacts that are not flat wall nodes, in :mod:`gnet.io.wall_points`.
"""

from __future__ import annotations

import dataclasses
import logging
from dataclasses import dataclass

import numpy as np

# re-exported (``as``), for code that imports them from this module: FORCE_RATIO_MAX,
# lookup and the wall points
from gnet.io.checks import FORCE_RATIO_MAX as FORCE_RATIO_MAX
from gnet.io.checks import check_force_range, check_overlaps, check_sizes, check_walls, unique_ids
from gnet.io.checks import lookup as lookup
from gnet.io.policies import ReadPolicy, check_down, check_duplicates
from gnet.io.text import FileFormatError
from gnet.io.wall_points import WallPoints as WallPoints
from gnet.io.wall_points import flat_wall_force as flat_wall_force
from gnet.io.wall_points import with_wall_points as with_wall_points
from gnet.network import BOTTOM_WALL_ID, TOP_WALL_ID, packing_network

log = logging.getLogger(__name__)

#: Largest part of a file's tangential force along the contact normal, relative to
#: |fn| + |ft|, that :func:`assemble` removes as round-off (more is an error).
TANGENTIAL_NORMAL_MAX = 1e-3


@dataclass(frozen=True, kw_only=True)
class ParticleTable:
    """The particles of a packing file, as a reader parsed them (the file's frame).

    Attributes
    ----------
    path : path-like
        The file they came from (for messages).
    ids : (N,) int
        Particle ids as the file names them (any integers, unique).
    pos : (N, d) float, d = 2 or 3
        Centres in the file's coordinates (x, y) or (x, y, z).
    radius : (N,) float
        Radii (> 0).
    lines : (N,) int
        1-based line number of every particle row.
    """

    path: object
    ids: np.ndarray
    pos: np.ndarray
    radius: np.ndarray
    lines: np.ndarray


@dataclass(frozen=True, kw_only=True)
class ContactTable:
    """The contacts of a packing file, as a reader parsed them (the file's frame).

    Attributes
    ----------
    path : path-like
        The file they came from (for messages).
    ci, cj : (C,) int
        Contact ends as file ids; ``cj`` may hold :data:`~gnet.network.BOTTOM_WALL_ID`
        or :data:`~gnet.network.TOP_WALL_ID` (walls in gnet's axis-down sense: the
        reader has already decided which wall is the bottom one after ``down``).
    fn : (C,) float
        Normal force, compressive positive, any unit. Negative (tensile) values are
        handled by :attr:`ReadPolicy.negative_forces`; a force more than
        :data:`FORCE_RATIO_MAX` times the median positive force, or forces whose sums
        overflow, are an error (:func:`check_force_range`).
    lines : (C,) int
        1-based line number of every contact row.
    overlap : (C,) float or None
        Overlap δr of every contact, positive where the surfaces interpenetrate.
        Checked against the geometry (:func:`check_overlaps`): larger than a_i + a_j (a
        wall contact: than a_i) is an error, as is a negative overlap where the
        positions say the two discs overlap by more than 1e-6 (a_i + a_j) (the column
        is signed the other way or corrupt). A negative overlap where the surfaces are
        apart (a tolerated gap; wall contacts, whose geometry gnet does not check) is
        set to 0: such a contact touches without interpenetrating.
    branch : (C, d) float or None
        Branch vectors from the file; checked (up to sign) against the minimum image of
        the positions.
    stiffness : (C,) float or None
        Contact stiffness of every row (kept with its row when rows are merged or
        dropped; default 1).
    ft : (C, d) float or None
        Tangential force on particle ``ci`` from ``cj`` (a wall contact: from the wall,
        in the wall plane), file frame and force units; None when the file has none.
        NaN or inf is an error naming the line. The part along the contact normal (the
        minimum image of the positions; the compression axis for a wall contact) is
        removed as round-off of printed digits; more than
        :data:`TANGENTIAL_NORMAL_MAX` of |fn| + |ft| is an error. It becomes the
        network's ``ft`` (the axis component negated with ``down`` "-");
        ``meta["tangential"]`` records whether it was given.
    """

    path: object
    ci: np.ndarray
    cj: np.ndarray
    fn: np.ndarray
    lines: np.ndarray
    overlap: np.ndarray | None = None
    branch: np.ndarray | None = None
    stiffness: np.ndarray | None = None
    ft: np.ndarray | None = None

    def subset(self, keep):
        """The same table restricted to the rows ``keep`` (bool or index array)."""
        return dataclasses.replace(self, **{
            f.name: getattr(self, f.name)[keep] for f in dataclasses.fields(self)
            if f.name != "path" and getattr(self, f.name) is not None})


@dataclass(frozen=True, kw_only=True)
class MatchedContacts(ContactTable):
    """A :class:`ContactTable` whose ends are matched to the particles: ``ii``, ``jj``
    (C,) int are indices into the particle table (``jj`` the wall id for a wall
    contact), ``wall`` (C,) bool marks wall contacts."""

    ii: np.ndarray
    jj: np.ndarray
    wall: np.ndarray


@dataclass(frozen=True, kw_only=True)
class Geometry:
    """Where a packing's frame, periodic box and walls are, in the file's coordinates.

    Attributes
    ----------
    down : {"+y", "-y"} in 2D; {"+z", "-z", "+y", "-y"} in 3D
        The compression axis and which way it points in the file: "+y" keeps y, "-y"
        negates it (3D: "+z" / "-z" likewise, z being the axis).
    box_x, box_y, box_z : (float, float) or None
        (lo, hi) of every periodic direction (``box_z`` in 3D only). An in-plane
        direction (not the compression axis) that is periodic is wrapped and gets the
        minimum image; the compression axis may be periodic in the file (LAMMPS boxes),
        but no contact may cross that boundary (gnet networks are bounded by walls
        along the axis).
    wall_y : (float, float) or None
        Coordinate along the compression axis (y in 2D, the axis ``down`` names in 3D)
        of the (top, bottom) wall surfaces, in the file's coordinates (before ``down``).
    walls_path : path-like or None
        The file the wall positions came from (for messages; default the particles').
    """

    down: str = "+y"
    box_x: tuple | None = None
    box_y: tuple | None = None
    box_z: tuple | None = None
    wall_y: tuple | None = None
    walls_path: object = None


def assemble(particles: ParticleTable, contacts: ContactTable, geometry: Geometry | None = None,
             *, policy: ReadPolicy | None = None, duplicates="error", meta=None):
    """Check raw packing tables and build the packing's ForceNetwork.

    The stages, in order: :func:`check_particles`, :func:`check_forces`,
    :func:`match_contacts`, :func:`check_contact_columns`, :func:`merge_duplicates`,
    :func:`apply_negative_forces`, :func:`periodic_coordinates`,
    :func:`branch_vectors`, :func:`drop_open_pairs`, :func:`check_contact_geometry`,
    :func:`to_gnet_frame`, then :func:`gnet.network.packing_network`.

    Parameters
    ----------
    particles : ParticleTable
    contacts : ContactTable
    geometry : Geometry, optional
        The file's ``down``, periodic box and wall positions (default ``Geometry()``).
    policy : ReadPolicy, optional
        The checked ``gap_tolerance`` and ``negative_forces`` (default ``ReadPolicy()``).
        Whatever the policy, ``meta["negative_forces"]`` records ``policy``, ``count``
        (rows with fn < 0, after merging duplicate rows), ``share`` (Σ|fn| over them /
        Σ|fn| over all rows) and ``min`` (the most negative fn), and a warning is logged
        when count > 0.
        "zero": such a force (and its tangential force) becomes 0 and the contact stays,
        touching but not force-bearing (it counts in N_C but not for the rattler rule,
        and no negative force reaches F or q); "drop": the row is removed; "error": the
        file is refused, naming the first such line.
    duplicates : {"error", "average"}
        A disc pair listed twice: an error (formats that list each contact once), or
        averaged ("average", experimental data measured from both sides). MercuryDPM,
        which writes mobile pairs twice and pairs with a fixed particle once, pairs its
        rows itself (:mod:`gnet.io.mercury`) and passes each contact once.
    meta : dict
        Extra ``meta`` entries.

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
    check_duplicates(duplicates)
    geometry = Geometry() if geometry is None else geometry
    policy = ReadPolicy() if policy is None else policy
    particles = check_particles(particles, geometry.down)
    dim = particles.pos.shape[1]
    ax = "xyz".index(geometry.down[1])
    contacts = check_forces(contacts, policy)
    m = check_contact_columns(match_contacts(particles, contacts), dim)
    m = merge_duplicates(m, duplicates, dim)
    rows = int(m.lines.size)
    m, negative = apply_negative_forces(m, policy)
    coord, period = periodic_coordinates(particles, geometry)
    d = branch_vectors(m, particles.radius, coord, period, ax)
    m, d, opened = drop_open_pairs(m, d, particles.radius, coord[ax], geometry.wall_y)
    m = check_contact_geometry(m, d, particles.radius, geometry, policy)
    pos, wall_y = to_gnet_frame(particles, coord, geometry)
    info = _meta(meta, particles.path, geometry.down, period, wall_y)
    info["contacts_in_file"] = rows
    info["negative_forces"] = negative
    info["open_pairs_dropped"], info["open_wall_pairs_dropped"] = opened
    info["tangential"] = m.ft is not None
    plane = {f"box_{'xyz'[k]}": period[k] for k in range(dim) if k != ax}
    return packing_network(pos, particles.radius, m.ii, m.jj, m.fn, **plane, axis=ax,
                           wall_y=wall_y, overlap=m.overlap, stiffness=m.stiffness, meta=info,
                           ids=particles.ids, ft=m.ft)


def _first_bad(bad_mask):
    """Index of the first True of ``bad_mask``, or None."""
    bad = np.flatnonzero(bad_mask)
    return int(bad[0]) if bad.size else None


def check_particles(particles: ParticleTable, down: str) -> ParticleTable:
    """The particle table as float64/int64 arrays, checked: ``pos`` (N, d) with d = 2 or
    3 (anything else is read as 2 columns), ``down`` valid for d
    (:func:`gnet.io.policies.check_down`), at least one particle, radii finite and > 0,
    positions finite, ids unique (:func:`unique_ids`), no two particles at one centre and
    no radius containing the whole packing (:func:`check_sizes`)."""
    path = particles.path
    ids = np.asarray(particles.ids, dtype=np.int64)
    pos = np.array(particles.pos, dtype=float)
    dim = pos.shape[1] if pos.ndim == 2 and pos.shape[1] in (2, 3) else 2
    pos = pos.reshape(-1, dim)
    check_down(down, dim)
    radius = np.asarray(particles.radius, dtype=float)
    lines = np.asarray(particles.lines, dtype=np.int64)
    if ids.size == 0:
        raise FileFormatError(path, "the packing has no particles")
    k = _first_bad(~(radius > 0) | ~np.isfinite(radius))
    if k is not None:
        raise FileFormatError(path, f"particle {int(ids[k])} has radius "
                              f"{float(radius[k])!r}; radii "
                              "must be finite numbers > 0", int(lines[k]))
    k = _first_bad(~np.isfinite(pos).all(axis=1))
    if k is not None:
        raise FileFormatError(path, f"particle {int(ids[k])} has a NaN or infinite position",
                              int(lines[k]))
    unique_ids(path, ids, lines)
    check_sizes(path, ids, pos, radius, lines)
    return ParticleTable(path=path, ids=ids, pos=pos, radius=radius, lines=lines)


def check_forces(contacts: ContactTable, policy: ReadPolicy) -> ContactTable:
    """The contact ends (C,) int64 and normal forces (C,) float64, checked: forces finite,
    within float64's range (:func:`check_force_range`), and none negative when
    ``policy.negative_forces`` is "error"."""
    path = contacts.path
    lines = np.asarray(contacts.lines, dtype=np.int64)
    fn = np.asarray(contacts.fn, dtype=float)
    ci = np.asarray(contacts.ci, dtype=np.int64)
    cj = np.asarray(contacts.cj, dtype=np.int64)
    k = _first_bad(~np.isfinite(fn))
    if k is not None:
        raise FileFormatError(path, "normal force is NaN or infinite", int(lines[k]))
    check_force_range(path, fn, lines)
    bad = np.flatnonzero(fn < 0)
    if bad.size and policy.negative_forces == "error":
        raise FileFormatError(path, f"normal force {float(fn[bad[0]])!r} < 0 ({bad.size} "
                              "negative in all): gnet reads packings of repulsive discs, whose "
                              "contact forces are compressive (>= 0); pass negative_forces="
                              "'zero' (CLI --negative-forces zero, the default) to treat tensile "
                              "rows as touching but not force-bearing, or 'drop' to remove them",
                              int(lines[bad[0]]))
    return dataclasses.replace(contacts, ci=ci, cj=cj, fn=fn, lines=lines)


def match_contacts(particles: ParticleTable, contacts: ContactTable) -> MatchedContacts:
    """The contacts with their ends as indices into ``particles`` (``ii``, ``jj``; a wall
    end keeps its wall id in ``jj``). A contact naming an unknown particle or joining a
    particle to itself is an error naming its line."""
    order = np.argsort(particles.ids, kind="stable")
    sid = particles.ids[order]
    n = sid.size
    ci, cj = contacts.ci, contacts.cj
    wall = (cj == BOTTOM_WALL_ID) | (cj == TOP_WALL_ID)

    def index_of(v):
        k = np.clip(np.searchsorted(sid, v), 0, n - 1)
        return order[k], sid[k] == v

    ii, ok_i = index_of(ci)
    jj, ok_j = index_of(cj)
    ok_j |= wall
    for ok, col in ((ok_i, ci), (ok_j, cj)):
        k = _first_bad(~ok)
        if k is not None:
            raise FileFormatError(contacts.path, f"contact names particle {int(col[k])}, which "
                                  f"is not in {particles.path}", int(contacts.lines[k]))
    jj = np.where(wall, cj, jj)
    k = _first_bad(~wall & (ii == jj))
    if k is not None:
        raise FileFormatError(contacts.path, f"contact joins particle {int(ci[k])} to itself",
                              int(contacts.lines[k]))
    fields = {f.name: getattr(contacts, f.name) for f in dataclasses.fields(contacts)}
    return MatchedContacts(**fields, ii=ii, jj=jj, wall=wall)


def check_contact_columns(m: MatchedContacts, dim: int) -> MatchedContacts:
    """The optional contact columns as float64 arrays: ``overlap`` (C,) and ``ft``
    (C, dim) finite, ``branch`` (C, dim), ``stiffness`` (C,)."""
    overlap, branch, stiffness, ft = m.overlap, m.branch, m.stiffness, m.ft
    if overlap is not None:
        overlap = np.asarray(overlap, dtype=float)
        k = _first_bad(~np.isfinite(overlap))
        if k is not None:
            raise FileFormatError(m.path, "overlap is NaN or infinite", int(m.lines[k]))
    if branch is not None:
        branch = np.array(branch, dtype=float).reshape(-1, dim)
    if stiffness is not None:
        stiffness = np.asarray(stiffness, dtype=float)
    if ft is not None:
        ft = np.array(ft, dtype=float).reshape(-1, dim)
        k = _first_bad(~np.isfinite(ft).all(axis=1))
        if k is not None:
            raise FileFormatError(m.path, "tangential force is NaN or infinite", int(m.lines[k]))
    return dataclasses.replace(m, overlap=overlap, branch=branch, stiffness=stiffness, ft=ft)


def merge_duplicates(m: MatchedContacts, duplicates: str, dim: int) -> MatchedContacts:
    """Disc pairs listed more than once: an error naming both lines (``duplicates``
    "error"), or merged into the first row ("average": fn, overlap and ft averaged; ft
    as the force on the lower-index particle, a row listed from the other one carrying
    the reaction). A disc may touch a wall (made of several wall particles) twice."""
    lo = np.where(m.wall, -1 - np.arange(m.ci.size), np.minimum(m.ii, m.jj))
    hi = np.where(m.wall, 0, np.maximum(m.ii, m.jj))
    key_order = np.lexsort((hi, lo))
    same = (lo[key_order][1:] == lo[key_order][:-1]) & (hi[key_order][1:] == hi[key_order][:-1])
    if not same.any():
        return m
    if duplicates == "error":
        k = int(np.flatnonzero(same)[0])
        a, b = sorted((key_order[k], key_order[k + 1]))
        raise FileFormatError(m.path, f"contact {int(m.ci[b])}-{int(m.cj[b])} is listed twice "
                              f"(also on line {int(m.lines[a])}); each contact must "
                              "appear once", int(m.lines[b]))
    start = np.concatenate([[True], ~same])
    gid = np.cumsum(start) - 1
    rep = key_order[start]
    count = np.bincount(gid)

    def mean(values):
        out = values.copy()
        out[rep] = np.bincount(gid, weights=values[key_order]) / count
        return out

    fn = mean(m.fn)
    overlap = None if m.overlap is None else mean(m.overlap)
    ft = m.ft
    if ft is not None:
        s = np.where(m.ii == lo, 1.0, -1.0)[:, None]
        ft = ft.copy()
        ft[rep] = s[rep] * np.column_stack([
            np.bincount(gid, weights=(s * m.ft)[key_order, k]) for k in range(dim)
        ]) / count[:, None]
    keep = np.zeros(m.ci.size, bool)
    keep[rep] = True
    log.info("%s: %d duplicate contact row(s) merged", m.path, int((~keep).sum()))
    return dataclasses.replace(m, fn=fn, overlap=overlap, ft=ft).subset(keep)


def apply_negative_forces(m: MatchedContacts, policy: ReadPolicy):
    """Tensile rows (fn < 0) under ``policy.negative_forces`` ("zero": fn and ft set to
    0; "drop": the rows removed). Returns the contacts and ``meta["negative_forces"]``:
    ``policy``, ``count``, ``share`` of Σ|fn|, ``min`` fn."""
    neg = m.fn < 0
    total = float(np.abs(m.fn).sum())
    negative = {"policy": policy.negative_forces, "count": int(neg.sum()),
                "share": float(np.abs(m.fn[neg]).sum() / total) if total > 0 else 0.0,
                "min": float(m.fn[neg].min()) if neg.any() else 0.0}
    if not neg.any():
        return m, negative
    zero = policy.negative_forces == "zero"
    log.warning("%s: %d contact(s) with a tensile normal force (min %.3g, %.2g %% of the "
                "total |fn|): %s", m.path, negative["count"], negative["min"],
                100 * negative["share"],
                "set to 0 (touching, not force-bearing)" if zero else "dropped")
    if zero:
        ft = None if m.ft is None else np.where(neg[:, None], 0.0, m.ft)
        return dataclasses.replace(m, fn=np.where(neg, 0.0, m.fn), ft=ft), negative
    return m.subset(~neg), negative


def periodic_coordinates(particles: ParticleTable, geometry: Geometry):
    """The centres' coordinates, a list of d (N,) arrays wrapped into every periodic box
    (lo + (x − lo) mod L), and the periods, a list of d floats or None. A box without a
    positive length, or ``box_z`` for a 2D packing, is an error."""
    pos = particles.pos
    dim = pos.shape[1]
    coord = [pos[:, k].copy() for k in range(dim)]
    period = [None] * dim
    for k, box in enumerate((geometry.box_x, geometry.box_y, geometry.box_z)[:dim]):
        if box is None:
            continue
        lo, hi = float(box[0]), float(box[1])
        period[k] = hi - lo
        if not (np.isfinite(period[k]) and period[k] > 0):
            what = {0: "width", 1: "height"}.get(k, "length") if dim == 2 else "length"
            raise FileFormatError(particles.path, f"periodic {'xyz'[k]} box ({lo}, {hi}) has no "
                                  f"positive {what}")
        coord[k] = lo + np.mod(coord[k] - lo, period[k])
    if geometry.box_z is not None and dim == 2:
        raise FileFormatError(particles.path, "periodic z box given for a 2D packing")
    return coord, period


def branch_vectors(m: MatchedContacts, radius, coord, period, ax: int) -> np.ndarray:
    """(D, d) branch vectors x_j − x_i of the D disc pairs (not wall contacts), the
    minimum image in every periodic in-plane direction (file frame). A pair crossing
    the periodic boundary of the compression axis ``ax``, or a file branch vector that
    disagrees (up to sign) with the positions, is an error naming its line."""
    dim = len(coord)
    dd = ~m.wall
    a, b = m.ii[dd], m.jj[dd]
    d = np.column_stack([coord[k][b] - coord[k][a] for k in range(dim)])
    for k in range(dim):
        if period[k] is not None and k != ax:
            d[:, k] -= period[k] * np.round(d[:, k] / period[k])
    if period[ax] is not None:
        wrap = np.abs(d[:, ax]) > period[ax] / 2
        if wrap.any():
            k = int(np.flatnonzero(dd)[np.flatnonzero(wrap)[0]])
            c = "xyz"[ax]
            others = " and ".join("xyz"[n] for n in range(dim) if n != ax)
            raise FileFormatError(m.path, f"contact crosses the periodic boundary in {c}; gnet "
                                  f"networks are periodic in {others} only (give the packing "
                                  "walls, "
                                  f"or a box that is not periodic in {c})", int(m.lines[k]))
    if m.branch is not None:
        bd = m.branch[dd]
        tol = 1e-6 * (radius[a] + radius[b]) + 1e-9
        err = np.minimum(np.abs(bd - d).max(axis=1), np.abs(bd + d).max(axis=1))
        bad = np.flatnonzero(err > np.maximum(tol, 1e-3 * np.hypot.reduce(d, axis=1)))
        if bad.size:
            k = int(np.flatnonzero(dd)[bad[0]])
            got = ", ".join(f"{v:g}" for v in bd[bad[0]])
            want = ", ".join(f"{v:g}" for v in d[bad[0]])
            raise FileFormatError(m.path, f"branch vector ({got}) disagrees with the minimum "
                                  f"image of the positions ({want})", int(m.lines[k]))
    return d


def drop_open_pairs(m: MatchedContacts, d, radius, y, wall_y):
    """Drop the pairs listed with zero force whose surfaces are apart (:func:`assemble`,
    Notes; LAMMPS ``cutoff type``). ``d`` (D, d) are the disc pairs' branch vectors,
    ``y`` (N,) the centres' coordinate along the axis (file frame). Returns the
    contacts, their disc pairs' branch vectors and (pairs dropped, of them with a
    wall)."""
    dd = ~m.wall
    dist = np.hypot.reduce(d, axis=1)
    sum_r = radius[m.ii[dd]] + radius[m.jj[dd]]
    open_pair = (m.fn == 0) & _apart(dist > sum_r, dd, m.ii, m.jj, radius, y, wall_y, m.overlap)
    open_wall = int((open_pair & m.wall).sum())
    if not open_pair.any():
        return m, d, (0, 0)
    log.info("%s: %d listed pair(s) with zero force and a positive gap dropped (not in "
             "contact; %d with a wall)", m.path, int(open_pair.sum()), open_wall)
    keep = ~open_pair
    return m.subset(keep), d[keep[dd]], (int(open_pair.sum()), open_wall)


def check_contact_geometry(m: MatchedContacts, d, radius, geometry: Geometry,
                           policy: ReadPolicy) -> MatchedContacts:
    """The contacts checked against the positions: overlaps (:func:`check_overlaps`),
    surface gaps within ``policy.gap_tolerance`` × (a_i + a_j), wall contacts only with
    wall positions, tangential forces perpendicular to the normal and in gnet's frame
    (:func:`_tangential`)."""
    dd = ~m.wall
    dist = np.hypot.reduce(d, axis=1)
    sum_r = radius[m.ii[dd]] + radius[m.jj[dd]]
    overlap, ft = m.overlap, m.ft
    if overlap is not None:
        overlap = check_overlaps(m.path, overlap, dd, sum_r - dist, sum_r,
                                 np.where(dd, 0.0, radius[m.ii]), m.lines)
    if policy.gap_tolerance is not None:
        bad = np.flatnonzero(dist - sum_r > policy.gap_tolerance * sum_r)
        if bad.size:
            k = int(np.flatnonzero(dd)[bad[0]])
            raise FileFormatError(
                m.path, f"particles {int(m.ci[k])} and {int(m.cj[k])} are listed in contact but "
                f"their surfaces are {dist[bad[0]] - sum_r[bad[0]]:.4g} apart (centre distance "
                f"{dist[bad[0]]:.4g}, radii sum {sum_r[bad[0]]:.4g}); check the units and "
                "the length scale, or relax gap_tolerance", int(m.lines[k]))
    if m.wall.any() and geometry.wall_y is None:
        k = int(np.flatnonzero(m.wall)[0])
        raise FileFormatError(m.path, "contact names a wall but the packing has no wall "
                              "positions", int(m.lines[k]))
    if ft is not None:
        ax = "xyz".index(geometry.down[1])
        ft = _tangential(m.path, ft, m.fn, d, dd, m.cj, ax, geometry.down, m.lines)
    return dataclasses.replace(m, overlap=overlap, ft=ft)


def to_gnet_frame(particles: ParticleTable, coord, geometry: Geometry):
    """The centres (N, d) and the walls' (top, bottom) coordinates along the axis in
    gnet's frame (the axis coordinate negated with ``down`` "-"), the walls checked
    against the centres (:func:`check_walls`)."""
    down, wall_y = geometry.down, geometry.wall_y
    ax = "xyz".index(down[1])
    coord = list(coord)
    if down[0] == "-":
        coord[ax] = -coord[ax]
        if wall_y is not None:
            wall_y = (-float(wall_y[0]), -float(wall_y[1]))
    if wall_y is not None:
        walls_path = particles.path if geometry.walls_path is None else geometry.walls_path
        check_walls(particles.path, walls_path, particles.ids, coord[ax], wall_y,
                    particles.lines, down)
    return np.column_stack(coord), wall_y


def _meta(meta, path, down, period, wall_y) -> dict:
    """The network's ``meta``: the reader's entries, ``source``, ``down``, the periods
    ``box_x`` (None if not periodic) and ``box_y``/``box_z`` when periodic, ``walls``."""
    info = dict(meta or {})
    info.setdefault("source", str(path))
    info["down"] = down
    info["box_x"] = period[0]
    for k in range(1, len(period)):
        if period[k] is not None:
            info[f"box_{'xyz'[k]}"] = period[k]
    if wall_y is not None:
        info["walls"] = {"top": float(wall_y[0]), "bottom": float(wall_y[1])}
    return info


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


def with_velocities(net, ids, velocity, *, ax: int, down: str, names: str):
    """``net`` with the file's particle velocities in ``meta["velocity"]``: (N_nodes, d)
    in gnet's frame (the axis component ``ax`` negated when ``down`` starts with "-"),
    matched by file id (``ids``, one per row of ``velocity``, the file's frame and units);
    0 for nodes without a file particle (the flat wall nodes). ``meta["velocity_from"]``
    is ``names``, the file's columns. :func:`gnet.analysis.fields.coarse_grain` takes
    them for the velocity and kinetic-stress fields. A network without ids is returned
    as it is."""
    if net.id is None:
        return net
    v = np.array(velocity, dtype=float)
    v[:, ax] *= 1.0 if down[0] == "+" else -1.0
    ids = np.asarray(ids, dtype=np.int64)
    order = np.argsort(ids, kind="stable")
    k = np.clip(np.searchsorted(ids[order], net.id), 0, max(ids.size - 1, 0))
    found = ids[order][k] == net.id if ids.size else np.zeros(net.n_nodes, bool)
    full = np.zeros((net.n_nodes, v.shape[1]))
    full[found] = v[order[k[found]]]
    return net.replace(meta={**net.meta, "velocity": full, "velocity_from": names})


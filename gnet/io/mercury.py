"""MercuryDPM output, 2D and 3D: particles from ``.data``, contacts from ``.fstat``.

What MercuryDPM writes (``DPMBase::outputXBallsData``, ``DPMBase::writeFstatHeader``
and ``BaseInteraction::writeToFStat`` of its Kernel):

* ``.data`` (2D) is a sequence of frames, each a header line ``N time xmin ymin xmax
  ymax`` followed by N particle lines ``x y vx vy radius theta omega species``.
  Particles are numbered 0..N−1 in file order (MercuryDPM's indices).
* ``.data`` (3D, XBalls format 14) has an 8-number header ``N time xmin ymin zmin xmax
  ymax zmax`` and 14-column particle lines ``x y z vx vy vz radius θx θy θz ωx ωy ωz
  species`` (``DPMBase::readNextDataFile``, format 14). A 3D file gives a 3D packing of
  spheres whose compression axis is z by default.
* ``.fstat`` holds, per output time, three ``#`` lines (``# time 1``, ``# xmin ymin zmin
  xmax ymax zmax``, ``# rmin rmax 0 0 0 0``) and one line per contact, **16 columns in
  2D too** (vectors have three components): ``time i j cx cy cz delta deltat fn ft nx ny
  nz tx ty tz``. ``delta`` is the overlap, ``fn`` the normal force (repulsive
  positive; damping makes it slightly negative for separating contacts), (cx, cy) the
  contact point. A wall has the index −1 − (its index in the wall handler).
  ``ft`` is the magnitude of the tangential (friction) force and ``tx ty tz`` its unit
  direction: ``writeToFStat`` writes the tangential force of the interaction, which
  acts on the row's first particle (its ``force_`` is added to P and subtracted from I,
  and the copy written from I negates ``normal_`` and the tangent), except that for a
  wall contact the tangent is written negated (the source calls it "an old bug"): gnet
  reads ft·t as the force on the first particle, −ft·t for a wall row. 0 0 0 (and ft 0)
  for frictionless species.
* Which rows exist: a contact between two mobile particles is written **twice** (once
  from each side); a contact with a **fixed** particle (a rough base) **once**, from the
  mobile particle (the first index; a fixed particle is never first); a wall contact
  once.
* ``FileType::MULTIPLE_FILES`` / ``MULTIPLE_FILES_PADDED`` write one frame per file:
  ``name.data.6`` / ``name.data.0006`` with ``name.fstat.6`` / ``name.fstat.0006``.
  :func:`mercury_frames` lists the files of such a series; each is read like a
  one-frame file.

Choices
-------
* ``down`` defaults to ``"-y"`` in 2D and ``"-z"`` in 3D (MercuryDPM's gravity usually
  points along −y in 2D drivers, −z in 3D ones). In 3D the letter names the axis.
* A wall contact belongs to the bottom wall when its contact point lies below the
  particle's centre by more than half a radius along the axis (in gnet's axis-down
  frame), to the top wall when above; contacts with side walls (contact point level with
  the centre) are no edge of this flat view: counted in
  ``meta["side_wall_contacts_dropped"]`` and listed in ``meta["side_wall_contacts"]``
  (which Z and the rattler rule count); the mechanics view (``walls="particles"``) has
  them as ``WALL_POINT`` nodes on the wall (the ``.fstat`` point, mid-overlap, moved
  δ/2 to the wall's surface). Each wall's node sits at the mean
  height of its contact points.
* Fixed particles stay discs unless ``fixed_as_wall=True``: then they are removed, and
  every contact with one becomes a contact with the bottom wall (the top wall for fixed
  particles above the median height of the mobile ones) carrying the vertical component
  fn·|n·ẑ| of its force, as LAMMPS ``wall_types`` does. A fixed particle never comes
  first in a ``.fstat`` row, and either is the lone partner of a contact listed once or
  has zero velocity and spin in ``.data`` (the ``.data`` file does not flag fixed
  particles). ``meta["fixed_particles"]`` counts them (without ``fixed_as_wall``: the
  lone partners only).
* x is periodic only with ``periodic_x=True`` (the files do not say); the period is
  ``xmax − xmin`` of the frame header; likewise y with ``periodic_y=True`` in 3D (with z
  as the axis). Without it, a contact between particles about a box width apart is an
  error that says so.
* The tangential force is read into the network's ``ft`` (``meta["tangential"]`` is
  true: every ``.fstat`` row has it, 0 for frictionless species). A wall contact (and,
  with ``fixed_as_wall``, a contact with a fixed particle) carries the part along the
  axis of the whole force (normal + tangential) on the particle as its normal force, and
  the rest as its tangential force (:func:`gnet.io.wall_points.flat_wall_force`).
* Without ``time`` the last frame of ``.data`` is used; ``.fstat`` must have contacts at
  that time (to 1e-9 relative).
"""

from __future__ import annotations

import dataclasses
import logging
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from gnet._deprecated import renamed_keywords
from gnet._files import write_text
from gnet.io.assemble import ContactTable, Geometry, ParticleTable, assemble, with_velocities
from gnet.io.policies import GAP_TOLERANCE, ReadPolicy, check_down, check_down_option
from gnet.io.text import FileFormatError, integral, parse_block, parse_rows, read_lines
from gnet.io.wall_points import WallPoints, flat_wall_force, with_wall_points
from gnet.network import BOTTOM_WALL_ID, TOP_WALL_ID, ForceNetwork, NodeKind

log = logging.getLogger(__name__)

#: How to get MercuryDPM output into ``gnet analyze`` (shown by ``gnet analyze --help``).
RECIPE = """\
MercuryDPM (2D driver: setSystemDimensions(2), gravity along -y): keep the default
output, or one file per output time, in the driver before solve():
    problem.dataFile.setFileType(FileType::ONE_FILE);   // or MULTIPLE_FILES_PADDED
    problem.fStatFile.setFileType(FileType::ONE_FILE);  // the same type as dataFile
then, for the last output time (--time T for another; add --periodic-x when the driver
has a PeriodicBoundary in x; --fixed-as-wall makes fixed particles the bottom wall):
    gnet analyze run.data --out results
    gnet analyze run.data.0006 run.data.0007 --out results   # frames of a series
    gnet analyze run_folder --out results                    # its one run, last frame"""

_NAME = re.compile(r"^(?P<stem>.+)\.(?P<kind>data|fstat)(?P<count>\.\d+)?$")
_FSTAT_COLUMNS = "time i j cx cy cz delta deltat fn ft nx ny nz tx ty tz"


def is_mercury_name(path, kind: str = "data") -> bool:
    """Whether ``path`` is named like a MercuryDPM ``kind`` file: ``name.data``,
    ``name.data.6`` or ``name.data.0006`` (``kind="fstat"``: the same with .fstat)."""
    m = _NAME.match(Path(path).name)
    return m is not None and m.group("kind") == kind


def fstat_for(data) -> Path:
    """The ``.fstat`` file MercuryDPM writes beside ``data``: ``name.data`` →
    ``name.fstat``, ``name.data.0006`` → ``name.fstat.0006``."""
    data = Path(data)
    m = _NAME.match(data.name)
    if m is None or m.group("kind") != "data":
        return data.with_suffix(".fstat")
    return data.with_name(f"{m.group('stem')}.fstat{m.group('count') or ''}")


def mercury_frames(path) -> list[Path]:
    """The ``.data`` files of the MercuryDPM run ``path`` belongs to, in output order.

    ``path`` is a ``.data`` file (``name.data``: that file alone; ``name.data.0006``: every
    ``name.data.<counter>`` beside it) or a folder holding one run. Pass each to
    :func:`read_mercury` (or :func:`gnet.io.read_packing`), or all of them to
    ``gnet analyze``.
    """
    p = Path(path)
    if p.is_dir():
        stems = {}
        for f in p.iterdir():
            m = _NAME.match(f.name)
            if f.is_file() and m and m.group("kind") == "data":
                stems.setdefault(m.group("stem"), []).append(f)
        if len(stems) != 1:
            found = ", ".join(sorted(stems)) or "none"
            raise FileFormatError(p, f"expected the .data file(s) of one MercuryDPM run in the "
                                  f"folder (name.data, or name.data.0000, name.data.0001, ...), "
                                  f"found runs: {found}")
        files = next(iter(stems.values()))
    else:
        m = _NAME.match(p.name)
        if m is None or m.group("kind") != "data":
            raise FileFormatError(p, "not a MercuryDPM .data file name (name.data, "
                                  "name.data.6 or name.data.0006)")
        if m.group("count") is None:
            return [p]
        pat = re.compile(re.escape(m.group("stem")) + r"\.data\.\d+$")
        files = [f for f in p.parent.iterdir() if pat.match(f.name)]
    def counter(f):
        count = _NAME.match(f.name).group("count")
        return int(count[1:]) if count else -1

    return sorted(files, key=counter)


def _frames(path, lines):
    frames = []
    k, nl = 0, len(lines)
    while k < nl:
        if not lines[k].strip():
            k += 1
            continue
        fr = frame_header(path, lines[k], k + 1, frames[0]["dim"] if frames else None)
        n = fr["n"]
        if k + 1 + n > nl:
            raise FileFormatError(path, f"frame at time {fr['time']:g} announces {n} particles "
                                  f"but the file ends after {nl - k - 1} (truncated file?)", nl)
        frames.append(dict(fr, first=k + 1))
        k += 1 + n
    if not frames:
        raise FileFormatError(path, "empty .data file")
    return frames


def frame_header(path, text: str, line: int, dim: int | None = None) -> dict:
    """The frame header ``text`` of a ``.data`` file at 1-based ``line``: ``n``, ``time``,
    ``box`` and ``dim`` (2 or 3; ``dim``: that of the file's first frame, checked)."""
    head = text.split()
    try:
        vals = [float(v) for v in head]
    except ValueError:
        vals = []
    if (len(vals) not in (6, 8) or not all(np.isfinite(vals)) or vals[0] != int(vals[0])
            or vals[0] < 0):
        raise FileFormatError(path, "expected a frame header 'N time xmin ymin xmax ymax' "
                              "(6 numbers, 2D) or 'N time xmin ymin zmin xmax ymax zmax' (8 "
                              f"numbers, 3D), N a count, got {text.strip()[:60]!r}", line)
    mine = 2 if len(vals) == 6 else 3
    if dim is not None and dim != mine:
        raise FileFormatError(path, f"frame header with {len(vals)} numbers ({mine}D) after "
                              f"{dim}D frames", line)
    return {"n": int(vals[0]), "time": vals[1], "box": vals[2:], "dim": mine}


def data_times(path) -> list[float]:
    """The output times of the frames of one ``.data`` file, in file order (its frame
    headers only are checked, no particle row is converted)."""
    return [f["time"] for f in _frames(path, read_lines(path))]


def _pick_frame(path, frames, time):
    if time is None:
        return frames[-1]
    match = [f for f in frames if abs(f["time"] - time) <= 1e-9 * max(1.0, abs(time))]
    if not match:
        have = ", ".join(f"{f['time']:g}" for f in frames[:20])
        raise FileFormatError(path, f"no frame at time {time:g}; the file has {have}")
    return match[0]


def _contacts(fstat, time):
    """Rows of ``fstat`` at ``time``: (values (C, 16), line numbers)."""
    lines = read_lines(fstat)
    body = [(k + 1, s) for k, s in enumerate(lines) if s.strip() and not s.lstrip().startswith("#")]
    if body and len(body[0][1].split()) != 16:
        raise FileFormatError(fstat, f"expected 16 columns ({_FSTAT_COLUMNS}), as MercuryDPM "
                              f"writes in 2D and 3D alike, got {len(body[0][1].split())}",
                              body[0][0])
    if not body:
        raise FileFormatError(fstat, ("empty file" if not lines else "no contact rows, only "
                                      "'#' header lines") + ": a MercuryDPM .fstat has three "
                              "'#' header lines and one line per contact for every output "
                              "time, and gnet needs the contacts of the frame; was the run "
                              "stopped before its first output, or the file not fully copied?")
    cdata, lnum = parse_rows(fstat, body, 16, "contact")
    at = np.abs(cdata[:, 0] - time) <= 1e-9 * max(1.0, abs(time))
    if body and not at.any():
        have = ", ".join(f"{v:g}" for v in np.unique(cdata[:, 0])[:20])
        raise FileFormatError(fstat, f"no contacts at the .data frame's time {time:g}; the "
                              f"file has times {have} (choose one with time=)")
    _check_last_block(fstat, cdata[:, 0], at, time)
    return cdata[at], lnum[at]


def contact_rows(fstat, body: list[tuple[int, str]], time: float, first_row=None,
                 times=None):
    """The rows of ``body`` ((1-based line, text) pairs of ``.fstat`` contact rows) at
    ``time``: (values (C, 16), line numbers). ``first_row``: (field count, line) of the
    file's first row (default: ``body``'s first); ``times``: the file's times with rows
    (default: those of ``body``), for the messages. The index path of
    :mod:`gnet.io.mercury_index`; :func:`read_mercury` reads the whole file (and checks
    its last output time for truncation)."""
    if first_row is None and body:
        first_row = (len(body[0][1].split()), body[0][0])
    if first_row is not None and first_row[0] != 16:
        raise FileFormatError(fstat, f"expected 16 columns ({_FSTAT_COLUMNS}), as MercuryDPM "
                              f"writes in 2D and 3D alike, got {first_row[0]}", first_row[1])
    cdata, lnum = parse_rows(fstat, body, 16, "contact")
    at = np.abs(cdata[:, 0] - time) <= 1e-9 * max(1.0, abs(time))
    if (body or times is not None and len(times)) and not at.any():
        listed = np.unique(cdata[:, 0]) if times is None else np.unique(times)
        have = ", ".join(f"{v:g}" for v in listed[:20])
        raise FileFormatError(fstat, f"no contacts at the .data frame's time {time:g}; the "
                              f"file has times {have} (choose one with time=)")
    return cdata[at], lnum[at]


#: A last output time of a ``.fstat`` with fewer rows than this share of the time
#: before is reported as a possibly truncated file (:func:`_check_last_block`).
LAST_BLOCK_SHARE = 0.9


def _check_last_block(fstat, times, at, time):
    """A ``.fstat`` announces no row count, so a copy cut at a line boundary (between
    the two rows of a mobile pair or after them) reads as a complete file with fewer
    contacts. The one evidence is the file's other output times: when the time read is
    the file's last and has fewer than :data:`LAST_BLOCK_SHARE` of the rows of the time
    before, a warning says so (a packing at rest keeps its contacts between outputs; a
    one-time file cannot be checked)."""
    if not at.any() or not at[-1]:
        return
    first_of_last = int(np.flatnonzero(~at)[-1]) + 1 if (~at).any() else 0
    if first_of_last == 0:
        return
    prev = times[:first_of_last]
    warn_if_cut(fstat, time, int(at.sum()), float(prev[-1]), int((prev == prev[-1]).sum()))


def warn_if_cut(fstat, time: float, now: int, before_time: float, before: int) -> None:
    """The warning of :func:`_check_last_block`: the file's last output time ``time``
    has ``now`` contact rows, the time before (``before_time``) ``before``."""
    if now < LAST_BLOCK_SHARE * before:
        log.warning("%s: the last output time %g has %d contact rows, the time before (%g) %d: "
                    "a .fstat cut at a line boundary looks like this (the file announces no "
                    "count); if the copy is truncated, copy it again or read an earlier time "
                    "with time= (CLI --time)", fstat, time, now, before_time, before)


def _pairs_once(fstat, ci, cj, fn, lnum, n):
    """Keep one row per particle pair. Two rows (mobile-mobile) must agree in fn; one row
    is a contact with a fixed particle, which must then never come first in a row.
    Returns (keep mask over the rows, (n,) bool: lone partners, i.e. particles seen to be
    fixed, (n,) bool: particles that come first in some row)."""
    pair = np.flatnonzero(cj >= 0)
    lo, hi = np.minimum(ci[pair], cj[pair]), np.maximum(ci[pair], cj[pair])
    order = np.lexsort((hi, lo))
    lo, hi, rows = lo[order], hi[order], pair[order]
    start = np.flatnonzero(np.concatenate([[True], (lo[1:] != lo[:-1]) | (hi[1:] != hi[:-1])]))
    size = np.diff(np.append(start, rows.size))
    first_col = np.zeros(n, bool)
    first_col[ci] = True
    keep = np.ones(ci.size, bool)
    for g in np.flatnonzero(size != 2):
        r = rows[start[g]:start[g] + size[g]]
        k = int(r.min())
        if size[g] > 2:
            raise FileFormatError(fstat, f"contact {int(ci[k])}-{int(cj[k])} is listed "
                                  f"{int(size[g])} times at this time", int(lnum[k]))
        if first_col[cj[k]]:
            raise FileFormatError(fstat, f"contact {int(ci[k])}-{int(cj[k])} is listed once, but "
                                  f"particle {int(cj[k])} is mobile (it comes first in other "
                                  "rows): MercuryDPM writes a contact between mobile particles "
                                  "twice (once from each side) and only a contact with a fixed "
                                  "particle once, so a copy is missing (truncated or edited "
                                  "file?)", int(lnum[k]))
    two = start[size == 2]
    a, b = rows[two], rows[two + 1]
    scale = np.maximum(np.abs(fn[a]), np.abs(fn[b]))
    differ = np.flatnonzero(np.abs(fn[a] - fn[b]) > 1e-6 * scale)
    if differ.size:
        k, r = sorted((int(a[differ[0]]), int(b[differ[0]])), key=lambda v: lnum[v])[::-1]
        raise FileFormatError(fstat, f"contact {int(ci[k])}-{int(cj[k])} is written twice with "
                              f"different normal forces {float(fn[r]):.6g} and {float(fn[k]):.6g} "
                              f"(other copy on line {int(lnum[r])})", int(lnum[k]))
    keep[np.maximum(a, b)] = False
    lone = np.zeros(n, bool)
    lone[cj[rows[start[size == 1]]]] = True
    return keep, lone, first_col


def _check_periodic(fstat, ci, cj, pos, radius, lnum, width, gap_tolerance, k=0):
    """Without periodic_x (periodic_y, ``k`` = 1): a contact whose particles are about a
    box width apart in x (y) and touch across the boundary is reported as a periodicity
    question."""
    d = pos[cj] - pos[ci]
    sum_r = radius[ci] + radius[cj]
    tol = (GAP_TOLERANCE if gap_tolerance is None else gap_tolerance) * sum_r
    wrapped = d.copy()
    wrapped[:, k] -= width * np.round(d[:, k] / width)
    apart = np.hypot.reduce(d, axis=1) - sum_r > tol
    across = np.hypot.reduce(wrapped, axis=1) - sum_r <= tol
    bad = np.flatnonzero(apart & across)
    if bad.size:
        m = int(bad[0])
        c = "xy"[k]
        raise FileFormatError(fstat, f"particles {int(ci[m])} and {int(cj[m])} are listed in "
                              f"contact but are {abs(d[m, k]):.4g} apart in {c}, about the box "
                              f"width {width:.4g} ({bad.size} such contact(s)): periodic in {c}? "
                              f"pass periodic_{c}=True (CLI --periodic-{c})", int(lnum[m]))


@renamed_keywords(fstat="contacts")
def read_mercury(path, contacts=None, *, time=None, down=None, periodic_x=False,
                 periodic_y=False, fixed_as_wall=False, gap_tolerance=GAP_TOLERANCE,
                 negative_forces="zero", walls="flat") -> ForceNetwork:
    """Read a MercuryDPM ``.data`` file (2D or 3D) and its ``.fstat`` contacts.

    Parameters
    ----------
    path : path-like
        The ``.data`` file (``name.data``, or one file ``name.data.0006`` of a series).
    contacts : path-like, optional
        The ``.fstat`` file (default :func:`fstat_for` ``(path)``).
    time : float, optional
        Output time to read (default: the last frame).
    down : {"-y", "+y"} (2D), {"-z", "+z", "-y", "+y"} (3D), optional
        Default "-y" in 2D, "-z" in 3D: gravity along −y (−z), that coordinate is negated
        into gnet's axis-down frame.
    periodic_x : bool
        Treat x as periodic with period xmax − xmin.
    periodic_y : bool
        3D files: treat y as periodic with period ymax − ymin (y must not be the axis).
    fixed_as_wall : bool
        Fixed particles become the bottom (or top) wall (see the module docstring).
    walls : {"flat", "particles"}
        "flat" (default, for F and q): a wall of fixed particles (``fixed_as_wall``)
        collapses into the wall node, and side ``InfiniteWall`` contacts are no edge (they
        are listed in ``meta["side_wall_contacts"]``, for Z and the rattler rule);
        "particles" (for the mechanics) keeps the fixed particles, of kind
        :attr:`~gnet.network.NodeKind.WALL_PARTICLE`, with their centres and whole
        contact forces, and every side-wall contact as a
        :attr:`~gnet.network.NodeKind.WALL_POINT` node on the wall.
    gap_tolerance : float or None
        See :func:`gnet.io.read_packing`.
    negative_forces : {"zero", "drop", "error"}
        Tensile normal forces: see :func:`gnet.io.assemble.assemble`.

    Returns
    -------
    ForceNetwork
        Discs or spheres (ids: MercuryDPM indices), bottom and top wall; ``meta`` has
        ``time``, ``fstat``, ``side_wall_contacts_dropped``, ``fixed_particles``,
        ``fixed_as_wall``, ``dimension``, ``box_bounds`` (the domain of the frame header,
        (min, max) per direction of the file: the volume of the mean stress when no
        direction is periodic), and ``velocity``, ``velocity_from`` (the ``.data``
        velocities in gnet's frame, :func:`gnet.io.assemble.with_velocities`).
    """
    check_down_option(down)
    policy = ReadPolicy(gap_tolerance, negative_forces)
    path = Path(path)
    fstat = fstat_for(path) if contacts is None else Path(contacts)
    lines = read_lines(path)
    fr = _pick_frame(path, _frames(path, lines), time)
    options = {"down": down, "periodic_x": periodic_x, "periodic_y": periodic_y,
               "fixed_as_wall": fixed_as_wall, "policy": policy, "walls": walls}
    return frame_network(path, fstat, (lines, fr), lambda t: _contacts(fstat, t), options)


def frame_network(path, fstat, frame: tuple, contacts_at, options: dict) -> ForceNetwork:
    """The network of one ``.data`` frame: ``frame`` is (lines, frame dict of
    :func:`frame_header`), the lines holding the frame's particle rows (from
    ``frame["offset"]``, 0 by default, on); ``contacts_at(time)`` gives the ``.fstat``
    rows at that time as (values (C, 16), line numbers); ``options`` are those of
    :func:`read_mercury` (``down``, ``periodic_x``, ``periodic_y``, ``fixed_as_wall``,
    ``walls``) with the ``policy`` (:class:`~gnet.io.policies.ReadPolicy`)."""
    lines, fr = frame
    periodic_y, fixed_as_wall, walls = (options[k] for k in
                                        ("periodic_y", "fixed_as_wall", "walls"))
    policy = options["policy"]
    down = _frame_down(fr["dim"], options["down"], periodic_y)
    p = parse_particles(path, lines, fr, down)
    rows = parse_contacts(fstat, fr["time"], p, contacts_at)
    keep, lone, first_col = _pairs_once(fstat, rows.ci, rows.cj, rows.fn, rows.lines, p.n)
    periodic = (options["periodic_x"], periodic_y if p.dim == 3 else False)
    _check_unwrapped(p, rows, keep, periodic, policy.gap_tolerance)
    meta = {"format": "mercury", "time": fr["time"], "fstat": str(fstat),
            "fixed_particles": int(lone.sum()), "fixed_as_wall": bool(fixed_as_wall),
            "side_wall_contacts_dropped": 0, "dimension": p.dim,
            "box_bounds": [[float(a), float(b)] for a, b in zip(p.lo_box, p.hi_box)]}
    if walls not in ("flat", "particles"):
        raise ValueError(f"walls: expected 'flat' or 'particles', got {walls!r}")
    meta["walls"] = walls
    listed = keep
    rows, keep, heights = _flat_walls(p, rows, keep, meta)
    side = listed & ~keep & (rows.cj < 0)  # the side-wall rows, no edge of the flat view
    if walls == "flat":
        meta["side_wall_contacts"] = {"ids": [int(v) for v in rows.ci[side]],
                                      "fn": [float(v) for v in rows.fn[side]]}
    is_disc = np.ones(p.n, bool)
    held = np.zeros(p.n, bool)
    if fixed_as_wall:
        flat_heights = {k: list(v) for k, v in heights.items()}
        wrows, wkeep, is_disc = _fixed_walls(p, rows, keep, lone, first_col, heights, meta)
        if walls == "flat":
            rows, keep = wrows, wkeep
        else:  # the fixed particles stay, marked; the flat walls are the geometric ones
            held, is_disc, heights = ~is_disc, np.ones(p.n, bool), flat_heights
            pair = rows.cj >= 0
            keep = keep & ~(pair & held[rows.ci] & held[np.where(pair, rows.cj, 0)])
    geometry = Geometry(down=down, box_x=(p.lo_box[0], p.hi_box[0]) if periodic[0] else None,
                        box_y=(p.lo_box[1], p.hi_box[1]) if periodic[1] else None,
                        wall_y=_wall_positions(p, heights, is_disc))
    net = _assembled(p, rows, keep, is_disc, geometry, policy, meta)
    if held.any():
        kind = net.kind.copy()
        kind[np.isin(net.id, np.flatnonzero(held))] = NodeKind.WALL_PARTICLE
        net = net.replace(kind=kind)
    if walls == "particles" and side.any():
        net = _side_wall_points(net, p, rows, side)
    return with_velocities(net, np.arange(p.n), p.moving[:, :p.dim], ax=p.ax, down=p.down,
                           names=" ".join(f"v{x}" for x in "xyz"[:p.dim]))


def _side_wall_points(net: ForceNetwork, p, rows, side) -> ForceNetwork:
    """The mechanics view: every side-wall row (``side``: an ``InfiniteWall`` beside the
    particle) as a ``WALL_POINT`` node on the wall, with the whole force on the particle,
    fn along the normal n from the wall to the centre plus ft
    (:func:`gnet.io.wall_points.with_wall_points`). MercuryDPM's ``.fstat`` contact point
    is the middle of the overlap, the centre minus (a − δ/2) n, inside the wall; the
    point on the wall is δ/2 nearer the centre, the centre minus (a − δ) n."""
    k = np.flatnonzero(side)
    ci = rows.ci[k]
    u = p.pos[ci] - rows.point[k]
    u /= np.hypot.reduce(u, axis=1)[:, None]
    on_wall = rows.point[k] + 0.5 * rows.delta[k, None] * u
    walls = WallPoints(ids=ci, lines=rows.lines[k], centres=p.pos[ci], radius=p.radius[ci],
                       points=on_wall, forces=rows.fn[k, None] * u + rows.ft[k])
    return with_wall_points(net, walls, path=rows.path, down=p.down)


def _assembled(p, rows, keep, is_disc, geometry, policy, meta):
    """The packing network of the particles ``is_disc`` and the contact rows ``keep``."""
    ids = np.arange(p.n)
    return assemble(
        ParticleTable(path=p.path, ids=ids[is_disc], pos=p.pos[is_disc],
                      radius=p.radius[is_disc], lines=p.lines[is_disc]),
        ContactTable(path=rows.path, ci=rows.ci[keep], cj=rows.cj[keep], fn=rows.fn[keep],
                     lines=rows.lines[keep], overlap=rows.delta[keep], ft=rows.ft[keep]),
        geometry, policy=policy, duplicates="error", meta=meta)


def _frame_down(dim: int, down, periodic_y) -> str:
    """``down`` for a ``dim``-dimensional frame (default "-y" in 2D, "-z" in 3D),
    checked, and ``periodic_y`` only where y is not the compression axis."""
    if down is None:
        down = "-y" if dim == 2 else "-z"
    check_down(down, dim)
    if periodic_y and (dim == 2 or down[1] == "y"):
        raise ValueError("periodic_y: y is the compression axis of this packing (2D files, or "
                         "down='+y'/'-y'), which cannot be periodic; periodic_y is for 3D files "
                         "with z as the axis")
    return down


@dataclass(frozen=True, kw_only=True)
class DataParticles:
    """One frame of a MercuryDPM ``.data`` file, parsed (file frame).

    Attributes
    ----------
    path : path-like
    pos : (N, dim) float
        Centres; particle i is MercuryDPM's index i.
    radius : (N,) float
    moving : (N, 3) or (N, 6) float
        Velocities and angular velocities (all 0 for a fixed particle).
    lines : (N,) int
        1-based line of every particle.
    lo_box, hi_box : (dim,) float
        The frame's box.
    dim : {2, 3}
    down : str
        The checked direction of the compression axis.
    """

    path: object
    pos: np.ndarray
    radius: np.ndarray
    moving: np.ndarray
    lines: np.ndarray
    lo_box: np.ndarray
    hi_box: np.ndarray
    dim: int
    down: str

    @property
    def n(self) -> int:
        return int(self.radius.size)

    @property
    def ax(self) -> int:
        return "xyz".index(self.down[1])

    @property
    def y(self) -> np.ndarray:
        """(N,) the centres' coordinate along the axis in gnet's frame (down positive)."""
        return (1.0 if self.down[0] == "+" else -1.0) * self.pos[:, self.ax]


def parse_particles(path, lines: list[str], frame: dict, down: str) -> DataParticles:
    """The particle block of one ``.data`` frame (``frame``, from :func:`_frames`) of the
    file's ``lines``: 2D rows ``x y vx vy radius θ ω species``, 3D rows ``x y z vx vy vz
    radius θ(3) ω(3) species``."""
    dim = frame["dim"]
    at = frame["first"] - frame.get("offset", 0)  # lines may hold the frame only
    rows = lines[at:at + frame["n"]]
    data = parse_block(path, rows, frame["first"] + 1, 8 if dim == 2 else 14, "particle")
    return DataParticles(
        path=path, pos=data[:, :dim], radius=data[:, 4 if dim == 2 else 6],
        moving=data[:, [2, 3, 6]] if dim == 2 else data[:, [3, 4, 5, 10, 11, 12]],
        lines=np.arange(frame["first"] + 1, frame["first"] + 1 + frame["n"]),
        lo_box=np.array(frame["box"][:dim]), hi_box=np.array(frame["box"][dim:]), dim=dim,
        down=down)


@dataclass(frozen=True, kw_only=True)
class FstatRows:
    """The ``.fstat`` rows of one time, parsed (file frame), a particle first in every row.

    Attributes
    ----------
    path : path-like
    ci, cj : (C,) int
        MercuryDPM indices; ``cj`` −1 − w for wall w (a row written wall first is
        swapped, its tangential force negated).
    fn : (C,) float
        Normal force (``fn``, damping included).
    ft : (C, dim) float
        Tangential force on ``ci``: ``ft`` times the tangent ``t`` (wall rows negated, as
        ``writeToFStat`` writes them).
    point : (C, dim) float
        Contact points.
    delta : (C,) float
        Overlaps.
    lines : (C,) int
        1-based line of every row.
    """

    path: object
    ci: np.ndarray
    cj: np.ndarray
    fn: np.ndarray
    ft: np.ndarray
    point: np.ndarray
    delta: np.ndarray
    lines: np.ndarray


def parse_contacts(fstat, time: float, p: DataParticles, contacts_at=None) -> FstatRows:
    """The contact rows of ``fstat`` at ``time`` (:func:`_contacts`, or
    ``contacts_at(time)``) for the particles ``p``: a row between two walls or naming a
    particle beyond the frame's is an error."""
    c, lnum = _contacts(fstat, time) if contacts_at is None else contacts_at(time)
    ci = integral(fstat, c[:, 1], "particle index", lnum)
    cj = integral(fstat, c[:, 2], "particle index", lnum)
    # the tangential force on the row's first particle (writeToFStat negates the tangent
    # of wall rows); a row written wall first would carry the wall's, hence the swap sign
    ft = c[:, 9:10] * c[:, 13:13 + p.dim]
    ft = np.where(((ci < 0) | (cj < 0))[:, None], -ft, ft)
    swap = (ci < 0) & (cj >= 0)
    ci, cj = np.where(swap, cj, ci), np.where(swap, ci, cj)
    ft = np.where(swap[:, None], -ft, ft)
    bad = np.flatnonzero(ci < 0)
    if bad.size:
        raise FileFormatError(fstat, "contact between two walls", int(lnum[bad[0]]))
    bad = np.flatnonzero(np.maximum(ci, cj) >= p.n)
    if bad.size:
        k = int(bad[0])
        raise FileFormatError(fstat, f"contact names particle {int(max(ci[k], cj[k]))}, but the "
                              f".data frame has {p.n} particles (0..{p.n - 1})", int(lnum[k]))
    return FstatRows(path=fstat, ci=ci, cj=cj, fn=c[:, 8].copy(), ft=ft,
                     point=c[:, 3:3 + p.dim], delta=c[:, 6], lines=lnum)


def _check_unwrapped(p: DataParticles, rows: FstatRows, keep, periodic, gap_tolerance):
    """Every in-plane direction that is not ``periodic``: no listed pair touches across
    the box (:func:`_check_periodic`)."""
    pair = keep & (rows.cj >= 0)
    for k in range(2):
        if not periodic[k] and k != p.ax and p.hi_box[k] > p.lo_box[k]:
            _check_periodic(rows.path, rows.ci[pair], rows.cj[pair], p.pos, p.radius,
                            rows.lines[pair], p.hi_box[k] - p.lo_box[k], gap_tolerance, k)


def _flat_walls(p: DataParticles, rows: FstatRows, keep, meta: dict):
    """Wall rows to the bottom or top wall by where the contact point lies (more than
    half a radius below or above the centre, after ``down``), carrying the axis part of
    the force (:func:`flat_wall_force`); side-wall rows dropped and counted in ``meta``.
    Returns the rows, ``keep`` and the walls' contact heights ``{"top": [...],
    "bottom": [...]}`` (gnet's frame)."""
    walls = {"top": [], "bottom": []}
    wall = rows.cj < 0
    if not wall.any():
        return rows, keep, walls
    sign = 1.0 if p.down[0] == "+" else -1.0
    cy = rows.point[:, p.ax]
    rel = np.zeros(rows.ci.size)
    rel[wall] = (sign * cy[wall] - p.y[rows.ci[wall]]) / p.radius[rows.ci[wall]]
    below, above = wall & (rel > 0.5), wall & (rel < -0.5)
    side = wall & ~below & ~above
    cj = np.where(below, BOTTOM_WALL_ID, np.where(above, TOP_WALL_ID, rows.cj))
    flat = np.flatnonzero(below | above)
    u = p.pos[rows.ci[flat]] - rows.point[flat]  # from the contact point to the centre
    u /= np.linalg.norm(u, axis=1)[:, None]
    fn, ft = rows.fn.copy(), rows.ft.copy()
    fn[flat], ft[flat] = flat_wall_force(fn[flat], u, ft[flat], p.ax)
    walls["top"] += list(sign * cy[above])
    walls["bottom"] += list(sign * cy[below])
    meta["side_wall_contacts_dropped"] = int(side.sum())
    return dataclasses.replace(rows, cj=cj, fn=fn, ft=ft), keep & ~side, walls


def _fixed_walls(p: DataParticles, rows: FstatRows, keep, lone, first_col, walls, meta):
    """``fixed_as_wall``: the fixed particles (never first in a row, and at rest or the
    lone partner of a contact listed once) become the bottom or top wall (above the
    median height of the others: the top), their contacts wall contacts carrying the
    axis part of the force; contacts between two fixed particles are dropped. Returns
    the rows, ``keep`` and the (N,) mask of the particles that stay; appends the fixed
    particles' heights to ``walls``."""
    fixed = ~first_col & ((p.moving == 0).all(axis=1) | lone)
    if fixed.all():
        raise FileFormatError(p.path, f"fixed_as_wall: every particle of the frame at time "
                              f"{meta['time']:g} looks fixed (zero velocity, never first in a "
                              ".fstat row); choose a later frame with time=")
    meta["fixed_particles"] = int(fixed.sum())
    if not fixed.any():
        return rows, keep, np.ones(p.n, bool)
    yg = p.y
    f_top = fixed & (yg < float(np.median(yg[~fixed])))
    ci, cj = rows.ci, rows.cj.copy()
    on = keep & (cj >= 0) & fixed[np.maximum(cj, 0)]
    both = keep & (cj >= 0) & fixed[ci] & fixed[np.maximum(cj, 0)]
    keep, on = keep & ~both, on & ~both
    k = np.flatnonzero(on)
    d = p.pos[cj[k]] - p.pos[ci[k]]
    fn, ft = rows.fn.copy(), rows.ft.copy()
    fn[k], ft[k] = flat_wall_force(fn[k], -d / np.hypot.reduce(d, axis=1)[:, None], ft[k], p.ax)
    cj[k] = np.where(f_top[cj[k]], TOP_WALL_ID, BOTTOM_WALL_ID)
    walls["top"] += list(yg[f_top])
    walls["bottom"] += list(yg[fixed & ~f_top])
    return dataclasses.replace(rows, cj=cj, fn=fn, ft=ft), keep, ~fixed


def _wall_positions(p: DataParticles, walls, is_disc):
    """The (top, bottom) wall coordinates along the axis (file frame): the mean height
    of each wall's contacts (or fixed particles), else one radius beyond the outermost
    disc centre on its side; None without any wall."""
    if not (walls["top"] or walls["bottom"]):
        return None
    sign = 1.0 if p.down[0] == "+" else -1.0
    yg, reach = p.y, float(p.radius.max())
    lo, hi = float(yg[is_disc].min()) - reach, float(yg[is_disc].max()) + reach
    return (sign * (float(np.mean(walls["top"])) if walls["top"] else lo),
            sign * (float(np.mean(walls["bottom"])) if walls["bottom"] else hi))


@renamed_keywords(data="path", fstat="contacts")
def write_mercury(net: ForceNetwork, path, contacts=None, *, time: float = 0.0) -> tuple:
    """Write a packing as MercuryDPM 2D ``.data`` + ``.fstat`` (y up), atomically.

    The layout is MercuryDPM's (module docstring): a 6-number ``.data`` frame header and
    8-column particle lines; an ``.fstat`` with the three ``#`` header lines and
    16-column contact lines (z components 0, ``deltat`` 0; ``ft`` and the tangent from the
    network's ``ft`` as :func:`read_mercury` reads them, 0 without; the normal points from
    the first particle towards the other). Every disc–disc contact is
    written twice (i-j and j-i), as MercuryDPM does for mobile particles; the bottom wall
    is wall 0 (index −1), the top wall wall 1 (index −2). The frame's box is the periodic
    width in x and the wall gap in y; read back with
    ``read_mercury(path, periodic_x=True)``.
    """
    from gnet.analysis.packing import contact_overlap

    if net.dim != 2:
        raise ValueError(f"write_mercury: writes 2D packings only; this network is {net.dim}D "
                         "(write it in gnet's format, gnet.io.write_gnet, which keeps z)")
    data = Path(path)
    fstat = fstat_for(data) if contacts is None else Path(contacts)
    disc = ~np.isin(net.kind, (3, 4))
    nd = int(disc.sum())
    x, y, r = net.pos[:nd, 0], -net.pos[:nd, 1], net.radius[:nd]
    walls = net.pos[~disc, 1]
    ymin, ymax = float(-walls.max()) if walls.size else float((y - r).min()), \
        float(-walls.min()) if walls.size else float((y + r).max())
    xmin, xmax = ((0.0, net.box_x) if net.box_x is not None
                  else (float((x - r).min()), float((x + r).max())))
    g = "{:.17g}".format
    head = f"{nd} {g(time)} {g(xmin)} {g(ymin)} {g(xmax)} {g(ymax)} \n"
    body = [f"{g(a)} {g(b)} 0 0 {g(c)} 0 0 0\n" for a, b, c in zip(x, y, r)]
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
        pairs = (((i, j, 1.0), (j, i, -1.0)) if disc[j]
                 else ((i, -1 if net.kind[j] == 4 else -2, 1.0),))
        for p, q, s in pairs:
            rows.append(f"{g(time)} {p} {q} {g(cx)} {g(cy)} 0 {g(dl)} 0 {g(f)} "
                        f"{_fstat_tangent(net, e, i, s, disc[j])} {g(s * n[0])} {g(s * n[1])} "
                        f"0 {_fstat_tangent(net, e, i, s, disc[j], vector=True)}\n")
    fhead = (f"# {g(time)} 1\n# {g(xmin)} {g(ymin)} 0 {g(xmax)} {g(ymax)} 0\n"
             f"# {g(float(r.min()))} {g(float(r.max()))} 0 0 0 0\n")
    return write_text(data, head + "".join(body)), write_text(fstat, fhead + "".join(rows))


def _fstat_tangent(net, e, first, sign, disc_pair, *, vector=False) -> str:
    """The ``ft`` column (``vector``: ``tx ty tz``) of an ``.fstat`` row of edge ``e``
    written from particle ``first`` (``sign`` −1 for the copy from the other particle),
    as :func:`read_mercury` reads it: ft·t is the tangential force on the row's first
    particle (y up), negated on a wall row. "0" ("0 0 0") without ``net.ft``."""
    if net.ft is None:
        return "0 0 0" if vector else "0"
    ft = net.ft[e] * np.array([1.0, -1.0]) * (1.0 if int(net.i[e]) == first else -1.0)
    ft = ft * sign * (1.0 if disc_pair else -1.0)
    size = float(np.hypot(ft[0], ft[1]))
    if not vector:
        return f"{size:.17g}"
    t = ft / size if size > 0 else np.zeros(2)
    return f"{t[0]:.17g} {t[1]:.17g} 0"

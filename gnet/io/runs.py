"""Runs, one frame at a time: :func:`frames` and :func:`frames_of`.

A run is a sequence of frames, each one packing. :func:`frames_of` lists the frames of a
run without reading them (a :class:`FrameSource`: its frames, their timesteps or times,
the ones missing on one side); :func:`frames` reads the selected frames lazily, one
:class:`~gnet.ForceNetwork` at a time, each with ``meta["frame"]`` (its position in the
run, 0-based) and ``meta["timestep"]`` (LAMMPS) or ``meta["time"]`` (MercuryDPM output
time; PeGS2: the frame number as the files count them).

What a run is, per format:

* **LAMMPS**: a ``dump custom`` and a ``dump local``, each one file of many snapshots
  (plain or gzipped), a ``*`` pattern of per-snapshot files (``dump.*.gz``) or a folder of
  them. A multi-snapshot file is indexed once (:func:`gnet.io.snapshots.index_lammps_dump`:
  byte offsets, no number converted) and each frame reads only its two blocks, so at most
  one frame is in memory. Particle and contact snapshots are paired by timestep
  (:func:`gnet.io.selection.pair_by_timestep`); a timestep missing on one side is a frame
  with :attr:`Frame.missing` set, and a contact snapshot without rows (a run before the
  first contact) raises :class:`NoContacts` when read, before any wall warning.
* **MercuryDPM**: a ``.data`` file of many output times with its ``.fstat``, or a folder
  holding a padded series ``name.data.0000``, ... each with its ``name.fstat.0000`` (a
  series member without its ``.fstat`` is missing); one file of a series is its own
  frames only.
* **PeGS2**: a tracked centres file (``particle_positions.txt``) and an adjacency list of
  many frames; a frame in one file only is missing.

The reader options are those of :func:`gnet.io.read_packing` except the one that picks
a snapshot (``timestep``, ``time``, ``frame``): ``frames=`` does that here.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Iterator

import numpy as np

from gnet.io.lammps import check_dimension, read_lammps_snapshot
from gnet.io.mercury import data_times, fstat_for, is_mercury_name, mercury_frames, read_mercury
from gnet.io.mercury_index import index_data, index_fstat, indexable, read_frame
from gnet.io.pegs import pegs_frames, read_pegs
from gnet.io.policies import GAP_TOLERANCE, ReadPolicy
from gnet.io.reader import detect_format
from gnet.io.registry import READERS, SHARED_OPTIONS, head_text, lammps_kind
from gnet.io.selection import (
    pair_by_timestep,
    select_frames,
    select_times,
    steps_of_run,
)
from gnet.io.snapshots import index_lammps_dump, read_block
from gnet.io.text import FileFormatError
from gnet.network import ForceNetwork

log = logging.getLogger(__name__)

#: What counts the frames of each run format (the column of every table).
CLOCKS = {"lammps": "timestep", "mercury": "time", "pegs": "time"}
#: The reader option that picks one snapshot, replaced here by ``frames=``.
PICKS = {"lammps": "timestep", "mercury": "time", "pegs": "frame"}


class NoContacts(ValueError):
    """A frame whose contact snapshot has no rows (a run before its first contact)."""


@dataclass(frozen=True)
class Frame:
    """One frame of a run as listed, before it is read.

    Attributes
    ----------
    frame : int
        Position in the run (0-based, every frame either side has, in clock order).
    clock : str
        ``"timestep"`` (LAMMPS) or ``"time"`` (MercuryDPM, PeGS2).
    value : int or float
        The frame's timestep or time, as the files count them.
    missing : str or None
        Why the frame cannot be read (one side of the run lacks it), else None.
    where : tuple
        The reader's handle of the frame's files (format-specific).
    """

    frame: int
    clock: str
    value: int | float
    missing: str | None = None
    where: tuple = field(default=(), repr=False)

    @property
    def label(self) -> str:
        """``"timestep 2500"``, ``"time 20"``: the frame as messages name it."""
        return f"{self.clock} {self.value:g}"


class FrameSource:
    """The frames of one run, listed (:func:`frames_of`); :meth:`read` reads one.

    Attributes
    ----------
    format : str
        The run's format (``"lammps"``, ``"mercury"``, ``"pegs"``).
    clock : str
        ``"timestep"`` or ``"time"``.
    frames : tuple of Frame
        Every frame of the run, in clock order.
    extent : dict
        For a run held in big indexed files (a multi-snapshot LAMMPS dump, a MercuryDPM
        ``.data``/``.fstat`` pair): frame position -> bytes of text from the files'
        starts to the end of that frame's blocks (uncompressed for gzip); empty
        otherwise. :attr:`total_bytes` is the text of the whole run.
    """

    def __init__(self, fmt: str, frames: list[Frame], read: Callable[[Frame], ForceNetwork],
                 extent: dict | None = None, total_bytes: int = 0):
        self.format, self.clock = fmt, CLOCKS[fmt]
        self.frames = tuple(frames)
        self._read = read
        self.extent = dict(extent or {})
        self.total_bytes = int(total_bytes)

    def __len__(self) -> int:
        return len(self.frames)

    def __iter__(self):
        return iter(self.frames)

    def __repr__(self) -> str:
        missing = sum(f.missing is not None for f in self.frames)
        span = (f", {self.clock} {self.frames[0].value:g} … {self.frames[-1].value:g}"
                if self.frames else "")
        return f"FrameSource({self.format}, {len(self)} frames{span}, {missing} missing)"

    @property
    def values(self) -> np.ndarray:
        """(K,) the timesteps (int) or times (float) of :attr:`frames`."""
        return np.array([f.value for f in self.frames])

    def select(self, spec="last") -> list[Frame]:
        """The frames a ``frames=`` specification selects: ``"last"`` (default),
        ``"first"``, ``"all"``, ``"START:STOP:STEP"`` (by timestep or time, STOP
        inclusive, each part optional) or ``"T1,T2,..."``
        (:func:`gnet.io.selection.select_frames`; times within a relative 1e-9)."""
        if self.clock == "timestep":
            picked = select_frames(spec, self.values.astype(np.int64))
        else:
            picked = select_times(spec, self.values.astype(float))
        return [self.frames[int(k)] for k in picked]

    def read(self, frame: Frame) -> ForceNetwork:
        """The packing of ``frame``, with ``meta["frame"]`` and ``meta[clock]``.

        Raises
        ------
        FileFormatError
            The frame is missing on one side (its :attr:`Frame.missing`), or a file is
            malformed.
        NoContacts
            Its contact snapshot has no rows.
        """
        if frame.missing is not None:
            side = next((w for w in frame.where if w is not None), "run")
            raise FileFormatError(getattr(side, "file", side), f"{frame.label}: {frame.missing}")
        net = self._read(frame)
        return net.replace(meta={**net.meta, "frame": frame.frame, self.clock: frame.value})


# ------------------------------------------------------------------ LAMMPS
@dataclass(frozen=True)
class _Snapshot:
    """One snapshot of one side of a LAMMPS run: its file and, for a multi-snapshot
    file, its position in that file's index (None: a per-snapshot file, indexed when
    read)."""

    timestep: int
    file: Path
    k: int | None


def _is_pattern(p: Path) -> bool:
    return "*" in p.name


def _lammps_paths(path: Path, contacts):
    """The particle and contact sides of a run: a file, a ``*`` pattern or a folder each
    (a folder holding one ``dump custom`` and one ``dump local`` gives both)."""
    if _is_pattern(path) or not path.is_dir():
        if contacts is None:
            raise ValueError("contacts: a LAMMPS run needs its dump local as well: pass "
                             "contacts= (a file, a pattern with '*' or a folder)")
        return path, Path(contacts)
    kinds = {f: lammps_kind(f) for f in sorted(path.iterdir()) if f.is_file()}
    atoms = [f for f, k in kinds.items() if k == "atoms"]
    local = [f for f, k in kinds.items() if k == "local"]
    particles = atoms[0] if len(atoms) == 1 else path
    if contacts is not None:
        return particles, Path(contacts)
    if len(local) != 1:
        raise ValueError(f"contacts: the folder {path} holds {len(local)} dump local files; "
                         "pass the contacts with contacts= (a file, a pattern with '*' or a "
                         "folder)")
    return particles, local[0]


def _lammps_side(spec: Path, kind: str, indexes: dict) -> list[_Snapshot]:
    """The snapshots of one side; a multi-snapshot file's index kept in ``indexes``."""
    if _is_pattern(spec) or spec.is_dir():
        return [_Snapshot(step, f, None) for step, f in steps_of_run(spec)]
    index = index_lammps_dump(spec)
    if index.kind != kind:
        other = "dump local" if index.kind == "ENTRIES" else "dump custom"
        raise FileFormatError(spec, f"this is a {other} file; expected ITEM: {kind} here "
                              "(are the particle and contact files swapped?)")
    indexes[spec] = index
    return [_Snapshot(int(t), spec, k) for k, t in enumerate(index.timestep)]


def _paired_frames(parts: list[_Snapshot], conts: list[_Snapshot], names) -> list[Frame]:
    """Frames of the two sides paired by timestep, the unpaired ones missing."""
    pairing = pair_by_timestep([s.timestep for s in parts], [s.timestep for s in conts])
    rows = [(int(t), parts[a], conts[b], None) for t, a, b in
            zip(pairing.timestep, pairing.particles, pairing.contacts)]
    lone_p = sorted(set(range(len(parts))) - set(pairing.particles.tolist()))
    lone_c = sorted(set(range(len(conts))) - set(pairing.contacts.tolist()))
    rows += [(parts[a].timestep, parts[a], None, f"no contact snapshot in {names[1]}")
             for a in lone_p]
    rows += [(conts[b].timestep, None, conts[b], f"no particle snapshot in {names[0]}")
             for b in lone_c]
    rows.sort(key=lambda r: r[0])
    return [Frame(m, "timestep", t, why, (p, c)) for m, (t, p, c, why) in enumerate(rows)]


def _snapshot_block(s: _Snapshot, kind: str, indexes: dict):
    """(columns, header, data) of one snapshot; a per-snapshot file is indexed here and
    must hold the timestep its name stands for."""
    index = indexes.get(s.file) or index_lammps_dump(s.file)
    if index.kind != kind:
        raise FileFormatError(s.file, f"expected ITEM: {kind} snapshots in this file")
    k = s.k
    if k is None:
        where = np.flatnonzero(index.timestep == s.timestep)
        if where.size != 1:
            raise FileFormatError(s.file, f"its name stands for timestep {s.timestep} but it "
                                  f"holds timesteps {index.timestep.tolist()[:8]}")
        k = int(where[0])
    if index.rows[k] == 0 and kind == "ENTRIES":
        raise NoContacts(f"timestep {s.timestep}: the contact snapshot in {s.file} has no rows "
                         "(no contacts yet)")
    return read_block(index, k)


def _snap(columns, header, data) -> dict:
    """A snapshot of :func:`gnet.io.lammps.dump.snapshots` built from a parsed block."""
    bounds = header["bounds"]
    return {"timestep": header["timestep"], "n": header["rows"], "columns": columns,
            "first": header["line"] - 1, "header_line": header["line"] - 1,
            "bounds": None if np.isnan(bounds).any() else bounds,
            "flags": list(header["flags"]), "data": data, "time": header["time"]}


def _lammps_source(path: Path, contacts, options: dict) -> FrameSource:
    ppath, cpath = _lammps_paths(path, contacts)
    indexes: dict = {}
    parts = _lammps_side(ppath, "ATOMS", indexes)
    conts = _lammps_side(cpath, "ENTRIES", indexes)
    frames = _paired_frames(parts, conts, (ppath, cpath))

    def read(frame: Frame) -> ForceNetwork:
        p, c = frame.where
        csnap = _snap(*_snapshot_block(c, "ENTRIES", indexes))
        psnap = _snap(*_snapshot_block(p, "ATOMS", indexes))
        net = read_lammps_snapshot(p.file, psnap, c.file, csnap, **options)
        if np.isfinite(psnap["time"]):
            net = net.replace(meta={**net.meta, "time": psnap["time"]})
        return net

    return FrameSource("lammps", frames, read, *_lammps_extent(frames, indexes))


def _lammps_extent(frames: list[Frame], indexes: dict) -> tuple[dict, int]:
    """Bytes up to the end of each frame's blocks in the indexed multi-snapshot files."""
    def end(s: _Snapshot | None) -> int:
        if s is None or s.k is None:
            return 0
        index = indexes[s.file]
        return int(index.data_start[s.k] + index.data_length[s.k])

    if not indexes:
        return {}, 0
    total = sum(int(i.data_start[-1] + i.data_length[-1]) for i in indexes.values())
    extent, reached = {}, {}
    for f in frames:
        for s in f.where:
            if s is not None and s.k is not None:
                reached[s.file] = max(reached.get(s.file, 0), end(s))
        extent[f.frame] = sum(reached.values())
    return extent, total


# ------------------------------------------------------------------ MercuryDPM
def _head_time(f: Path) -> float:
    """The output time in the frame header of a series member (its first line)."""
    head = head_text(f, 1024).split("\n", 1)[0].split()
    try:
        return float(head[1]) if len(head) in (6, 8) else float("nan")
    except ValueError:
        return float("nan")


def _mercury_source(path: Path, contacts, options: dict) -> FrameSource:
    files = [path] if path.is_file() else mercury_frames(path)  # a file: its frames only
    if contacts is not None and len(files) > 1:
        raise ValueError("contacts: a series of .data files finds each .fstat beside its "
                         ".data file; give contacts= with a single .data file only")
    if len(files) == 1:
        fstat = Path(contacts) if contacts is not None else fstat_for(files[0])
        if indexable(files[0]) and indexable(fstat):
            return _indexed_mercury(files[0], fstat, options)
        rows = [(t, files[0], fstat) for t in data_times(files[0])]
    else:
        rows = [(_head_time(f), f, fstat_for(f)) for f in files]
    frames = [Frame(m, "time", t, None if fs.is_file() else f"no {fs.name} beside {f.name}",
                    (f, fs)) for m, (t, f, fs) in enumerate(rows)]

    def read(frame: Frame) -> ForceNetwork:
        f, fs = frame.where
        return read_mercury(f, fs, time=frame.value, **options)

    return FrameSource("mercury", frames, read)


def _indexed_mercury(data: Path, fstat: Path, options: dict) -> FrameSource:
    """A one-file MercuryDPM run: both files indexed once, each frame read from its own
    bytes (:mod:`gnet.io.mercury_index`)."""
    dindex, findex = index_data(data), index_fstat(fstat)
    frames = [Frame(m, "time", float(t), None, (data, fstat, m))
              for m, t in enumerate(dindex.time)]

    def read(frame: Frame) -> ForceNetwork:
        return read_frame(dindex, frame.where[2], findex, **options)

    ends = np.searchsorted(findex.time, dindex.time, side="right")  # .fstat blocks by then
    fstat_end = np.r_[0, findex.start + findex.length][ends]
    extent = {m: int(dindex.start[m] + dindex.length[m] + fstat_end[m])
              for m in range(len(dindex))}
    return FrameSource("mercury", frames, read, extent, dindex.size + findex.size)


# ------------------------------------------------------------------ PeGS2
def _pegs_source(path: Path, contacts, options: dict) -> FrameSource:
    if contacts is not None and (_is_pattern(Path(contacts)) or Path(contacts).is_dir()):
        return _pegs_files(path, Path(contacts), options)
    cent, adj = READERS["pegs"].locate(path, contacts, {})
    have_cen, have_adj = pegs_frames(cent, adj, options.get("id_base", 1))
    listed = set(have_adj.tolist()) | set([] if have_cen is None else have_cen.tolist())
    frames = []
    for m, f in enumerate(sorted(listed)):
        why = None
        if f not in have_adj:
            why = f"no contact rows of this frame in {adj}"
        elif have_cen is not None and f not in have_cen:
            why = f"no centres of this frame in {cent}"
        frames.append(Frame(m, "time", int(f), why, (cent, adj)))

    def read(frame: Frame) -> ForceNetwork:
        return read_pegs(cent, adj, frame=frame.value, **options)

    return FrameSource("pegs", frames, read)


def _pegs_files(path: Path, contacts: Path, options: dict) -> FrameSource:
    """A PeGS2 run of one adjacency file per frame (``adjacencyMatrix``'s
    ``*_Adjacency.txt``: a ``*`` pattern or their folder, the ``*`` the frame number)
    with the tracked centres (``particle_positions.txt``) of every frame."""
    cent = READERS["pegs"].locate(path, contacts, {})[0]
    steps = dict(steps_of_run(contacts))
    have_cen, _ = pegs_frames(cent, next(iter(steps.values())), options.get("id_base", 1))
    if have_cen is None:
        raise FileFormatError(cent, "one adjacency file per frame needs the tracked centres "
                              "of every frame (particleTrack's particle_positions.txt: frame, "
                              "id, x, y, r, edge), whose ids the adjacency files use; a "
                              "centres file of one image numbers its discs by line")
    frames = []
    for m, f in enumerate(sorted(set(steps) | set(have_cen.tolist()))):
        why = (None if f in steps and f in have_cen else
               f"no adjacency file of this frame ({contacts})" if f not in steps else
               f"no centres of this frame in {cent}")
        frames.append(Frame(m, "time", int(f), why, (cent, steps.get(f, contacts))))

    def read(frame: Frame) -> ForceNetwork:
        return read_pegs(cent, frame.where[1], frame=frame.value, **options)

    return FrameSource("pegs", frames, read)


_SOURCES = {"lammps": _lammps_source, "mercury": _mercury_source, "pegs": _pegs_source}


def run_format(path, contacts=None, format=None) -> str | None:
    """The run format of ``path`` (``"lammps"``, ``"mercury"``, ``"pegs"``), told from
    the files as :func:`gnet.io.detect_format` does (a ``*`` pattern is LAMMPS), or
    ``format`` checked; None for a format whose packings are single frames (gnet)."""
    p = Path(path)
    if format not in (None, "auto"):
        if format not in READERS:
            raise ValueError(f"format: unknown packing format {format!r}; choose one of "
                             f"{tuple(READERS)}")
        return format if format in _SOURCES else None
    if _is_pattern(p):
        return "lammps"
    if is_mercury_name(p):
        return "mercury"
    fmt = detect_format(p, contacts)
    return fmt if fmt in _SOURCES else None


def _reader_options(fmt: str, options: dict) -> dict:
    """The options passed to the format's reader for every frame, checked."""
    reader = READERS[fmt]
    if PICKS[fmt] in options:
        raise ValueError(f"{PICKS[fmt]}=: pick the frames of a run with frames= (e.g. "
                         f"frames='{options[PICKS[fmt]]}')")
    allowed = set(reader.options) | set(SHARED_OPTIONS)
    unknown = set(options) - allowed
    if unknown:
        given = ", ".join(f"{name}=" for name in sorted(unknown))
        raise ValueError(f"{given}: not an option of the {fmt} reader (it takes "
                         f"{', '.join(f'{n}=' for n in sorted(allowed))})")
    policy = ReadPolicy(options.pop("gap_tolerance", GAP_TOLERANCE),
                        options.pop("negative_forces", "zero"))
    if options.get("down") is None:
        options.pop("down", None)
    if fmt == "lammps":
        check_dimension(options.get("dimension", "auto"), options.get("down"),
                        options.get("walls", "flat"))
        return dict(options, policy=policy)
    return dict(options, gap_tolerance=policy.gap_tolerance,
                negative_forces=policy.negative_forces)


def frames_of(path, contacts=None, *, format=None, **options) -> FrameSource:
    """The frames of a run, listed without reading them (module docstring).

    Parameters
    ----------
    path : path-like
        The run: a LAMMPS particle dump (one file, a ``*`` pattern or a folder; a folder
        holding one ``dump custom`` and one ``dump local`` gives both), a MercuryDPM
        ``.data`` file or folder, a PeGS2 folder or centres file.
    contacts : path-like, optional
        The contact side (LAMMPS ``dump local``: a file, a pattern or a folder; a
        MercuryDPM ``.fstat`` of a one-file run; the PeGS2 adjacency list).
    format : {None, "auto", "lammps", "mercury", "pegs"}
        None or "auto": told from the files, as :func:`gnet.io.detect_format`.
    **options
        The reader's options (:func:`gnet.io.read_packing`), without the one that picks
        a snapshot (``timestep``, ``time``, ``frame``).

    Returns
    -------
    FrameSource
        Its :attr:`~FrameSource.frames` (timestep or time, missing ones with the reason),
        :meth:`~FrameSource.select` and :meth:`~FrameSource.read`.

    Examples
    --------
    >>> from gnet.io import frames_of
    >>> run = frames_of("data/lammps_real/run_2d", wall_types=[2],
    ...                 columns="i,j,fn,dx,dy,dist,tx,ty")
    >>> len(run), run.clock, int(run.frames[-1].value)
    (25, 'timestep', 60000)
    """
    p = Path(path)
    fmt = run_format(p, contacts, format)
    if fmt is None:
        raise ValueError(f"{p}: a {format or detect_format(p, contacts)} packing is one frame, "
                         "not a run; read it with gnet.io.read_packing")
    return _SOURCES[fmt](p, contacts, _reader_options(fmt, dict(options)))


def frames(path, contacts=None, *, frames="last", format=None,
           **options) -> Iterator[ForceNetwork]:
    """The packings of a run, one frame at a time, lazily.

    Parameters
    ----------
    path, contacts, format, **options
        As :func:`frames_of`.
    frames : str
        Which frames: ``"last"`` (default), ``"first"``, ``"all"``,
        ``"START:STOP:STEP"`` (timesteps or times as the file counts them, STOP
        inclusive) or ``"T1,T2,..."`` (:meth:`FrameSource.select`).

    Yields
    ------
    ForceNetwork
        One per selected frame, in order, with ``meta["frame"]`` and
        ``meta["timestep"]`` or ``meta["time"]``. A frame missing on one side or whose
        contact snapshot has no rows is skipped with a logging warning naming its
        timestep; any other error of a frame is raised.

    Examples
    --------
    >>> from gnet.io import frames
    >>> for net in frames("data/lammps_real/run_2d", frames="55000:", wall_types=[2],
    ...                   columns="i,j,fn,dx,dy,dist,tx,ty"):
    ...     print(net.meta["frame"], net.meta["timestep"], net.n_edges)
    22 55000 328
    23 57500 328
    24 60000 328
    """
    source = frames_of(path, contacts, format=format, **options)
    for frame in source.select(frames):
        if frame.missing is not None:
            log.warning("%s: skipped, %s", frame.label, frame.missing)
            continue
        try:
            net = source.read(frame)
        except NoContacts as exc:
            log.warning("%s: skipped, %s", frame.label, exc)
            continue
        yield net

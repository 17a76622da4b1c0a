"""Which frames of a run: ``--frames`` specifications, per-snapshot files and pairing.

* :func:`files_of_run` orders per-snapshot files by the timestep their ``*`` stands for;
* :func:`select_frames` turns a ``--frames`` specification into snapshot positions (by
  timestep), :func:`select_times` by time;
* :func:`pair_by_timestep` matches the particle and the contact snapshots of a run.
"""

from __future__ import annotations

import logging
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from gnet.io.text import FileFormatError

log = logging.getLogger(__name__)

#: Relative tolerance of a time given in ``frames=`` against the file's times.
TIME_TOLERANCE = 1e-9

# ------------------------------------------------------------------ per-snapshot files
def files_of_run(pattern_or_folder) -> list[Path]:
    """The per-snapshot files of a run, ordered by the timestep in their names.

    Parameters
    ----------
    pattern_or_folder : str or path-like
        A file name with one ``*`` where LAMMPS put the timestep (``dump.*.gz``: LAMMPS's
        own convention, padded with ``dump_modify pad`` or not), or a folder holding the
        files of one such dump and nothing else (the ``*`` is then found as the run of
        digits that varies between the names).

    Returns
    -------
    list of Path
        Sorted by the number the ``*`` stands for, numerically (``dump.2500.gz`` before
        ``dump.10000.gz``).

    Raises
    ------
    FileFormatError
        No file matches; two files stand for the same timestep (``dump.0100`` and
        ``dump.100``); a folder whose files are not one ``*`` pattern (two dumps in one
        folder: give the pattern).
    ValueError
        A pattern with no ``*`` or more than one.
    """
    return [f for _, f in steps_of_run(pattern_or_folder)]


def steps_of_run(pattern_or_folder) -> list[tuple[int, Path]]:
    """:func:`files_of_run` with the number each file's ``*`` stands for (LAMMPS: its
    timestep): ``(step, path)`` pairs in step order; raises as it does."""
    p = Path(pattern_or_folder)
    if p.is_dir():
        pattern = _folder_pattern(p)
    else:
        if str(p.name).count("*") != 1 or "*" in str(p.parent):
            raise ValueError(f"files_of_run: {str(pattern_or_folder)!r} must be a folder or a "
                             "file name with one '*' where the timestep goes (dump.*.gz)")
        pattern = p
    head, tail = pattern.name.split("*")
    regex = re.compile(re.escape(head) + r"(\d+)" + re.escape(tail))
    found = {}
    for f in pattern.parent.glob(pattern.name) if pattern.parent.is_dir() else []:
        m = regex.fullmatch(f.name)
        if m and f.is_file():
            step = int(m.group(1))
            if step in found:
                raise FileFormatError(f, f"stands for timestep {step} like {found[step].name}: "
                                      "two files for one snapshot; remove one")
            found[step] = f
    if not found:
        raise FileFormatError(pattern, "no file matches this pattern (the '*' stands for "
                              "the timestep digits)")
    return [(s, found[s]) for s in sorted(found)]


def _folder_pattern(folder: Path) -> Path:
    """The one ``*`` pattern that names every file of a folder of per-snapshot files."""
    names = sorted(f.name for f in folder.iterdir() if f.is_file() and not f.name.startswith("."))
    if not names:
        raise FileFormatError(folder, "the folder holds no files")
    cover: dict[str, set] = {}
    for name in names:
        for m in re.finditer(r"\d+", name):
            cover.setdefault(name[:m.start()] + "*" + name[m.end():], set()).add(name)
    best = sorted(cover, key=lambda c: (-len(cover[c]), -c.rfind("*")))
    if best and len(cover[best[0]]) == len(names):
        return folder / best[0]
    groups = ", ".join(f"{c} ({len(cover[c])} files)" for c in best[:4]) or "none"
    raise FileFormatError(folder, f"its {len(names)} files are not one run of per-snapshot "
                          f"files named with one '*' for the timestep (candidates: {groups}); "
                          "give the pattern, e.g. folder/dump.*.gz")


# ------------------------------------------------------------------ frames
def _show(timesteps: np.ndarray) -> str:
    ts = [int(t) for t in timesteps]
    if len(ts) <= 8:
        return ", ".join(map(str, ts))
    head, tail = ", ".join(map(str, ts[:4])), ", ".join(map(str, ts[-3:]))
    return f"{head}, ..., {tail} ({len(ts)} snapshots)"


def select_frames(spec: str | None, timesteps) -> np.ndarray:
    """Positions of the snapshots that a frames specification selects.

    Parameters
    ----------
    spec : str or None
        ``"last"`` (the default of the readers; also None), ``"first"``, ``"all"``;
        ``"START:STOP:STEP"`` by timestep as the file counts them, each part optional:
        the snapshots with START ≤ timestep ≤ STOP (**STOP inclusive**, as a label slice
        in pandas' ``.loc``: ``0:60000`` includes step 60000) and, with STEP, whose
        ``timestep - START`` is a multiple of STEP (START defaults to the first
        timestep); ``"T1,T2,..."`` (or one ``"T"``): exactly these timesteps, in this
        order.
    timesteps : (K,) int array
        The timesteps of the snapshots, in file order (``SnapshotIndex.timestep``).

    Returns
    -------
    (M,) int64 array
        Positions into ``timesteps``, in file order for ranges, in the given order for
        lists.

    Raises
    ------
    ValueError
        An unknown word, a malformed range (STEP ≤ 0), a range that selects nothing, a
        timestep that the file does not have or has twice (a restarted run appended: pick
        by range); the message lists the file's timesteps (first and last few).
    """
    ts = np.asarray(timesteps, dtype=np.int64).ravel()
    if ts.size == 0:
        raise ValueError("frames: the file has no snapshots")
    s = "last" if spec is None else str(spec).strip().lower()
    if s == "all":
        return np.arange(ts.size)
    if s == "last":
        return np.array([ts.size - 1])
    if s == "first":
        return np.array([0])
    if ":" in s:
        return _select_range(spec, s, ts)
    try:
        wanted = [int(t) for t in s.split(",")]
    except ValueError:
        raise ValueError(f"frames: {spec!r} is not 'all', 'last', 'first', "
                         "'START:STOP:STEP' (timesteps) or a list of timesteps 'T1,T2,...'"
                         ) from None
    if len(set(wanted)) != len(wanted):
        raise ValueError(f"frames: {spec!r} names a timestep twice")
    out = []
    for t in wanted:
        where = np.flatnonzero(ts == t)
        if where.size == 0:
            raise ValueError(f"frames: the file has no snapshot at timestep {t}; it has "
                             f"{_show(ts)}")
        if where.size > 1:
            raise ValueError(f"frames: timestep {t} occurs {where.size} times (snapshots "
                             f"{where.tolist()}; a restarted run appended to the file?); "
                             "select them by position or by a range")
        out.append(int(where[0]))
    return np.array(out, dtype=np.int64)


def _select_range(spec: str, s: str, ts: np.ndarray) -> np.ndarray:
    parts = s.split(":")
    try:
        if len(parts) > 3:
            raise ValueError
        start, stop, step = ([int(v) if v.strip() else None for v in parts] + [None])[:3]
    except ValueError:
        raise ValueError(f"frames: {spec!r} is not START:STOP:STEP with integer timesteps "
                         "(each part optional, e.g. 10000:50000:5000, 20000:, ::5000)") from None
    if step is not None and step <= 0:
        raise ValueError(f"frames: the step of {spec!r} must be a positive number of timesteps")
    lo = int(ts.min()) if start is None else start
    keep = (ts >= lo) & (ts <= (ts.max() if stop is None else stop))
    if step is not None:
        keep &= (ts - lo) % step == 0
    if not keep.any():
        raise ValueError(f"frames: {spec!r} selects no snapshot (STOP is inclusive, STEP counts "
                         f"timesteps from START); the file has {_show(ts)}")
    return np.flatnonzero(keep)


@dataclass(frozen=True)
class Pairing:
    """The particle and contact snapshots of a run matched by timestep.

    ``particles[m]`` and ``contacts[m]`` are positions into the two timestep arrays for
    the m-th matched frame, at ``timestep[m]`` (in the particle file's order);
    ``no_contacts`` are the particle timesteps without a contact snapshot,
    ``no_particles`` the contact timesteps without a particle snapshot.
    """

    particles: np.ndarray
    contacts: np.ndarray
    timestep: np.ndarray
    no_contacts: np.ndarray
    no_particles: np.ndarray


def _occurrence(ts: np.ndarray) -> np.ndarray:
    """For each entry, how many equal entries come before it (0 for the first)."""
    order = np.argsort(ts, kind="stable")
    sorted_ts = ts[order]
    starts = np.flatnonzero(np.r_[True, sorted_ts[1:] != sorted_ts[:-1]])
    run_start = np.repeat(starts, np.diff(np.r_[starts, ts.size]))
    out = np.empty(ts.size, dtype=np.int64)
    out[order] = np.arange(ts.size) - run_start
    return out


def pair_by_timestep(particle_timesteps, contact_timesteps) -> Pairing:
    """Match particle snapshots with contact snapshots of the same timestep.

    Parameters
    ----------
    particle_timesteps, contact_timesteps : (K,), (L,) int arrays
        The timesteps of the two dumps in file order. A timestep that occurs more than
        once (a restarted run appended to its dumps) is paired occurrence by occurrence.

    Returns
    -------
    Pairing
        The matched positions and the timesteps missing on either side. Missing
        snapshots are not an error: they are returned, and a logging warning counts them.
    """
    a = np.asarray(particle_timesteps, dtype=np.int64).ravel()
    b = np.asarray(contact_timesteps, dtype=np.int64).ravel()
    key_a = list(zip(a.tolist(), _occurrence(a).tolist()))
    where_b = {key: m for m, key in enumerate(zip(b.tolist(), _occurrence(b).tolist()))}
    pa = [m for m, key in enumerate(key_a) if key in where_b]
    pb = [where_b[key_a[m]] for m in pa]
    set_a = set(key_a)
    no_particles = np.array([t for t, o in where_b if (t, o) not in set_a], dtype=np.int64)
    pa_arr = np.array(pa, dtype=np.int64)
    no_contacts = np.delete(a, pa_arr)
    if no_contacts.size or no_particles.size:
        log.warning("pairing by timestep: %d particle snapshot(s) without contacts (%s), %d "
                    "contact snapshot(s) without particles (%s)", no_contacts.size,
                    _show(no_contacts) if no_contacts.size else "-", no_particles.size,
                    _show(no_particles) if no_particles.size else "-")
    return Pairing(particles=pa_arr, contacts=np.array(pb, dtype=np.int64),
                   timestep=a[pa_arr], no_contacts=no_contacts, no_particles=no_particles)


def select_times(spec, times) -> np.ndarray:
    """Positions of the frames a ``frames=`` specification selects by time (floats):
    as :func:`select_frames`, a time matching within a relative
    :data:`TIME_TOLERANCE`."""
    t = np.asarray(times, dtype=float).ravel()
    s = "last" if spec is None else str(spec).strip().lower()
    if s in ("all", "last", "first"):
        return select_frames(s, np.arange(t.size))
    shown = ", ".join(f"{v:g}" for v in t[:8]) + (", ..." if t.size > 8 else "")
    try:
        parts = [float(v) if v.strip() else None for v in s.split(":" if ":" in s else ",")]
    except ValueError:
        raise ValueError(f"frames: {spec!r} is not 'all', 'last', 'first', 'START:STOP:STEP' "
                         "(times) or a list of times 'T1,T2,...'") from None
    tol = TIME_TOLERANCE * np.maximum(1.0, np.abs(t))
    if ":" in s:
        keep = _time_range(spec, parts, t, tol)
        if not keep.any():
            raise ValueError(f"frames: {spec!r} selects no frame (STOP is inclusive); the "
                             f"run has times {shown}")
        return np.flatnonzero(keep)
    out = []
    for v in parts:
        where = np.flatnonzero(np.abs(t - (np.nan if v is None else v)) <= tol)
        if where.size != 1:
            raise ValueError(f"frames: the run has {where.size} frames at time {v}; it has "
                             f"times {shown}")
        out.append(int(where[0]))
    return np.array(out, dtype=np.int64)


def _time_range(spec, parts, t, tol) -> np.ndarray:
    if len(parts) > 3:
        raise ValueError(f"frames: {spec!r} is not START:STOP:STEP")
    start, stop, step = (parts + [None, None])[:3]
    if step is not None and not step > 0:
        raise ValueError(f"frames: the step of {spec!r} must be a positive time")
    lo = float(t.min()) if start is None else start
    keep = (t >= lo - tol) & (t <= (t.max() if stop is None else stop) + tol)
    if step is not None:
        r = (t - lo) / step
        keep &= np.abs(r - np.round(r)) <= 1e-6
    return keep

"""The tables of ``gnet analyze`` over a run: every frame analysed as one packing.

:func:`run_tables` reads the selected frames of a run (:func:`gnet.io.frames_of`), gives
each to :func:`gnet.analysis.packing.packing_tables` as a packing of its own, and returns
one tidy table per kind over all frames, each with the columns ``frame`` (the frame's
position in the run) and ``timestep`` (LAMMPS) or ``time`` (MercuryDPM, PeGS2), and the
table ``frames``: one row per selected frame
(:func:`gnet.analysis.frames.frame_summary`), a frame that cannot
be analysed (missing on one side, no contacts yet, refused by the reader or the
analysis) a row with its ``status`` and ``reason``.

Frames are tasks of :func:`gnet.ensemble.run`: in this process, in ``workers`` local
processes or on a Dask cluster (``scheduler``), the results in frame order and the same
whatever the number of workers; with ``out`` each frame's tables are saved as a
checksummed record as soon as they are done, so a rerun resumes frame by frame.
"""

from __future__ import annotations

import functools
import json
from pathlib import Path

import numpy as np
import pandas as pd

from gnet import ensemble
from gnet.analysis.frames import frame_summary

#: Integer columns of the frames table.
INT_COLUMNS = ("N", "N_C", "rattlers", "chains")
#: Version of the per-frame records (part of their key).
VERSION = 1

_SOURCES: dict = {}


def source_of(read: dict):
    """The :class:`gnet.io.FrameSource` of ``read`` (``path``, ``contacts``, ``format``,
    ``options``), listed once per process and kept (a worker reads many frames of it)."""
    from gnet.io import frames_of

    key = json.dumps(read, sort_keys=True, default=str)
    source = _SOURCES.get(key)
    if source is None:
        source = frames_of(read["path"], read.get("contacts"), format=read.get("format"),
                           **read.get("options", {}))
        if len(_SOURCES) > 1:  # one run at a time, in its two views at most
            _SOURCES.clear()
        _SOURCES[key] = source
    return source


def has_wall_particles(net) -> bool:
    """Whether ``net`` has walls that its reader can give the mechanics in their true
    geometry (``walls="particles"``): LAMMPS ``--wall-types`` particles or ``fix
    wall/gran`` side walls (which the flat view drops), MercuryDPM fixed particles made
    a wall (``--fixed-as-wall``)."""
    from gnet.io.registry import READERS

    meta = net.meta
    reader = READERS.get(meta.get("format", ""))
    count = meta.get("wall_particles") or {}
    held = (sum(count.values()) if isinstance(count, dict) else count) or (
        meta.get("fixed_as_wall") and meta.get("fixed_particles"))
    sides = meta.get("side_wall_contacts_dropped", 0)
    return bool(reader and "walls" in reader.options and (held or sides))


def particles_view(read: dict) -> dict:
    """The run ``read`` as its reader gives it to the mechanics: walls made of particles
    kept as their particles (``walls="particles"``)."""
    return dict(read, options={**read.get("options", {}), "walls": "particles"})


def fingerprint(read: dict) -> list:
    """Name, size and modification time of every file of the run ``read`` (a file, a
    folder's files or a ``*`` pattern's): part of the records' key, so that a rerun on
    changed files computes again instead of resuming."""
    out = []
    for name in (read["path"], read.get("contacts")):
        if name is None:
            continue
        p = Path(name)
        files = (sorted(p.parent.glob(p.name)) if "*" in p.name else
                 sorted(f for f in p.iterdir() if f.is_file()) if p.is_dir() else [p])
        out += [[str(f), f.stat().st_size, f.stat().st_mtime_ns] for f in files if f.is_file()]
    return out


def _labelled(df: pd.DataFrame, labels: dict) -> pd.DataFrame:
    """``df`` with the frame's label columns in front (a writer puts them where the
    schema says: :func:`gnet.schema.conform`)."""
    out = df.copy()
    for pos, (name, value) in enumerate(labels.items()):
        out.insert(pos, name, [value] * len(out))
    return out


def analyze_frame(source, k: int, *, label: str, analysis: dict, view=None) -> dict:
    """The tables of frame ``k`` of ``source`` and its row of the frames table:
    ``{"row": {...}, "tables": {kind: DataFrame}}``; a frame that cannot be read or
    analysed has no tables and a row with its ``status`` ("missing", "no contacts",
    "refused"; "analysed" otherwise) and ``reason``. With ``analysis["mechanics"]``, a
    frame whose walls are particles gets its mechanics from ``view()`` (the source of the
    same run read with ``walls="particles"``: :func:`particles_view`, made when needed)."""
    from gnet.analysis.packing import packing_tables
    from gnet.io import NoContacts

    frame = source.frames[k]
    labels = {"frame": frame.frame, frame.clock: frame.value}
    row = dict(labels, status="analysed", reason="")
    try:
        net = source.read(frame)
        views = None
        if view is not None and analysis.get("mechanics") and has_wall_particles(net):
            other = view()
            views = [other.read(other.frames[k])]
        tables = packing_tables([net], labels=[label], mechanics_nets=views, **analysis)
    except NoContacts as exc:
        return {"row": dict(row, status="no contacts", reason=str(exc)), "tables": {}}
    except ValueError as exc:
        status = "missing" if frame.missing is not None else "refused"
        return {"row": dict(row, status=status, reason=str(exc)), "tables": {}}
    return {"row": {**row, **frame_summary(net, tables)},
            "tables": {name: _labelled(df, labels) for name, df in tables.items()}}


def frame_task(ss, index: int, *, job: dict) -> dict:
    """The :func:`gnet.ensemble.run` task of the ``index``-th selected frame of ``job``
    (``read``: the run, ``picked``: positions of the selected frames, ``label``,
    ``analysis``: the options of :func:`gnet.analysis.packing.packing_tables`)."""
    read = job["read"]

    def view():
        return source_of(particles_view(read))

    return analyze_frame(source_of(read), job["picked"][index], label=job["label"],
                         analysis=job["analysis"], view=view)


def _tidy(results: list[dict]) -> dict[str, pd.DataFrame]:
    """One table per kind over the frames (frame order) and the frames table."""
    kinds = dict.fromkeys(name for r in results for name in r["tables"])
    out = {name: pd.concat([r["tables"][name] for r in results if name in r["tables"]],
                           ignore_index=True) for name in kinds}
    frames = pd.DataFrame([r["row"] for r in results])
    for c in INT_COLUMNS:  # counts of frames not analysed are empty, not NaN floats
        if c in frames:
            frames[c] = pd.Series([None if pd.isna(v) else int(v) for v in frames[c]],
                                  dtype=object)
    out["frames"] = frames
    return out


def read_spec(path, contacts=None, *, format=None, options=None) -> dict:
    """The run :func:`run_tables` reads, as a dict of plain values (sent to workers,
    part of the records' key): ``path``, ``contacts``, ``format`` and the reader's
    ``options``, as :func:`gnet.io.frames_of` takes them."""
    return {"path": str(path), "contacts": None if contacts is None else str(contacts),
            "format": format, "options": dict(options or {})}


def run_tables(read: dict, *, frames="last", label=None, analysis=None, workers: int = 1,
               scheduler=None, out=None, progress: bool = False) -> dict[str, pd.DataFrame]:
    """Every table of ``gnet analyze`` over the selected frames of a run.

    Parameters
    ----------
    read : dict
        The run (:func:`read_spec`).
    frames : str
        Which frames (:meth:`gnet.io.FrameSource.select`): ``"last"`` (default),
        ``"first"``, ``"all"``, ``"START:STOP:STEP"``, ``"T1,T2,..."``.
    label : str, optional
        The ``packing`` column (default: the run's file or folder name).
    analysis : dict, optional
        Options of :func:`gnet.analysis.packing.packing_tables` (``friction``,
        ``mechanics``, ...; not ``labels`` or ``pressures``).
    workers, scheduler, out, progress
        As :func:`gnet.ensemble.run`: local processes, a Dask scheduler, the folder of
        the per-frame records (resume; used when more than one frame is selected), a
        progress bar counting frames.

    Returns
    -------
    dict of DataFrame
        The tables of :func:`~gnet.analysis.packing.packing_tables`, each over every
        analysed frame with ``frame`` and ``timestep``/``time`` columns, and ``frames``
        (one row per selected frame: ``frame``, ``timestep``/``time``, ``status``,
        ``reason`` and :func:`gnet.analysis.frames.frame_summary`).

    Examples
    --------
    >>> from gnet.runs import read_spec, run_tables
    >>> run = read_spec("data/lammps_real/run_2d", options=dict(
    ...     wall_types=[2], columns="i,j,fn,dx,dy,dist,tx,ty"))
    >>> t = run_tables(run, frames="0:5000")
    >>> t["frames"]["status"].tolist(), t["frames"]["N_C"].tolist()[1:]
    (['no contacts', 'analysed', 'analysed'], [106, 149])
    """
    source = source_of(read)
    picked = [f.frame for f in source.select(frames)]
    job = {"read": read, "picked": picked, "label": label or Path(read["path"]).resolve().name,
           "analysis": dict(analysis or {})}
    if len(picked) < 2:
        out = None
    key = None if out is None else {"command": "analyze-frames", "version": VERSION,
                                    "job": json.loads(json.dumps(job, default=str)),
                                    "files": fingerprint(read),
                                    "values": [_plain(source.frames[k].value) for k in picked]}
    results = ensemble.run(functools.partial(frame_task, job=job), len(picked), seed=0,
                           workers=workers, scheduler=scheduler, out=out, key=key,
                           progress=progress and len(picked) > 1, desc="frames", unit="frame")
    return _tidy(results)


def _plain(v):
    """A number as a Python int or float (keys hold JSON scalars)."""
    return int(v) if isinstance(v, (int, np.integer)) else float(v)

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

:func:`write_run` is what ``gnet analyze RUN`` does: the same frames, each frame's tables
appended to the files of their kinds as soon as it and the frames before it are done
(:func:`gnet.ensemble.stream`, :class:`gnet.io.tables.TableStream`), and its contacts and
chains fed to :class:`gnet.analysis.trajectory.Trajectory` in the same pass, so that
memory holds about one frame's analysis, not the run's, and the files are byte for byte
those of :func:`run_tables` written whole.
"""

from __future__ import annotations

import functools
import json
import logging
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from gnet import ensemble
from gnet.analysis.frames import frame_summary

#: Integer columns of the frames table.
INT_COLUMNS = ("N", "N_C", "rattlers", "chains")
#: Version of the per-frame records (part of their key). 2: a record of
#: :func:`write_run` also holds the frame's contacts for the lifetimes.
VERSION = 2

log = logging.getLogger(__name__)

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


def analyze_frame(source, k: int, *, label: str, analysis: dict, view=None,
                  follow: dict | None = None) -> dict:
    """The tables of frame ``k`` of ``source`` and its row of the frames table:
    ``{"row": {...}, "tables": {kind: DataFrame}}``; a frame that cannot be read or
    analysed has no tables and a row with its ``status`` ("missing", "no contacts",
    "refused"; "analysed" otherwise) and ``reason``. With ``analysis["mechanics"]``, a
    frame whose walls are particles gets its mechanics from ``view()`` (the source of the
    same run read with ``walls="particles"``: :func:`particles_view`, made when needed).
    With ``follow`` (the options of :func:`gnet.analysis.trajectory.frame_contacts`), an
    analysed frame's result also holds ``"contacts"``, what the lifetimes need of it."""
    from gnet.analysis.packing import packing_tables, table_options
    from gnet.analysis.trajectory import frame_contacts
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
        tables = packing_tables([net], labels=[label],
                                **table_options(**analysis, mechanics_nets=views))
    except NoContacts as exc:
        return {"row": dict(row, status="no contacts", reason=str(exc)), "tables": {}}
    except ValueError as exc:
        status = "missing" if frame.missing is not None else "refused"
        return {"row": dict(row, status=status, reason=str(exc)), "tables": {}}
    result = {"row": {**row, **frame_summary(net, tables)},
              "tables": {name: _labelled(df, labels) for name, df in tables.items()}}
    if follow is not None:
        result["contacts"] = frame_contacts(net, **follow)
    return result


def frame_task(ss, index: int, *, job: dict) -> dict:
    """The :func:`gnet.ensemble.run` task of the ``index``-th selected frame of ``job``
    (``read``: the run, ``picked``: positions of the selected frames, ``label``,
    ``analysis``: the options of :func:`gnet.analysis.packing.packing_tables`, flat, as
    :func:`gnet.analysis.packing.table_options` takes them)."""
    read = job["read"]

    def view():
        return source_of(particles_view(read))

    return analyze_frame(source_of(read), job["picked"][index], label=job["label"],
                         analysis=job["analysis"], view=view, follow=job.get("follow"))


def _tidy(results: list[dict]) -> dict[str, pd.DataFrame]:
    """One table per kind over the frames (frame order) and the frames table."""
    kinds = dict.fromkeys(name for r in results for name in r["tables"])
    out = {name: pd.concat([r["tables"][name] for r in results if name in r["tables"]],
                           ignore_index=True) for name in kinds}
    out["frames"] = frames_table([r["row"] for r in results])
    return out


def frames_table(rows: list[dict]) -> pd.DataFrame:
    """The frames table of the frames' rows (:func:`analyze_frame`)."""
    frames = pd.DataFrame(rows)
    for c in INT_COLUMNS:  # counts of frames not analysed are empty, not NaN floats
        if c in frames:
            frames[c] = pd.Series([None if pd.isna(v) else int(v) for v in frames[c]],
                                  dtype=object)
    return frames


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
        Options of :func:`gnet.analysis.packing.packing_tables`, flat, as
        :func:`gnet.analysis.packing.table_options` takes them (``friction``,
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
    job = _job(read, source, frames, label, analysis)
    out, key = _records(source, job, out)
    results = ensemble.run(functools.partial(frame_task, job=job), len(job["picked"]),
                           seed=0, workers=workers, scheduler=scheduler, out=out, key=key,
                           progress=progress and len(job["picked"]) > 1, desc="frames",
                           unit="frame")
    return _tidy(results)


def _job(read: dict, source, frames, label, analysis) -> dict:
    """What every frame task is given: the run, the selected frames, the label and the
    analysis options."""
    picked = [f.frame for f in source.select(frames)]
    return {"read": read, "picked": picked,
            "label": label or Path(read["path"]).resolve().name,
            "analysis": dict(analysis or {})}


def _records(source, job: dict, out):
    """(folder, key) of the per-frame records of ``job`` (None, None for one frame)."""
    picked = job["picked"]
    if out is None or len(picked) < 2:
        return None, None
    return out, {"command": "analyze-frames", "version": VERSION,
                 "job": json.loads(json.dumps(job, default=str)),
                 "files": fingerprint(job["read"]),
                 "values": [_plain(source.frames[k].value) for k in picked]}


@dataclass(frozen=True)
class RunPlan:
    """How :func:`write_run` analyses and writes a run.

    Attributes
    ----------
    frames, label, analysis
        As :func:`run_tables`.
    workers, scheduler, progress
        As :func:`run_tables` (the per-frame records are kept in the output folder).
    table_format : {"csv", "parquet"}
        CSV: one tidy file per kind; Parquet: one dataset per kind partitioned by frame
        (``<kind>.parquet/frame=K/``; the run-level tables ``frames``,
        ``contacts_lifetime`` and ``chain_persistence`` one file each).
    lifetimes : bool
        Follow the contacts (and, with ``analysis["mechanics"]``, the chains) across the
        frames: ``contacts_lifetime``, ``chain_persistence`` and the frames table's
        ``contact_pairs`` and ``survival_next``, when more than one frame is analysed.
    """

    frames: str = "last"
    label: str | None = None
    analysis: dict = field(default_factory=dict)
    workers: int = 1
    scheduler: object = None
    progress: bool = False
    table_format: str = "csv"
    lifetimes: bool = True


def write_run(read: dict, out, plan: RunPlan) -> dict:
    """Analyse the selected frames of a run and write its tables into ``out``, streamed:
    each frame's tables are appended to their files as soon as they are done, and the
    lifetimes are fed in the same pass (module docstring).

    Returns
    -------
    dict
        ``frames`` (the frames table as written), ``last`` (the tables of the last
        analysed frame, for the figures; empty if none), ``source``
        (:class:`gnet.io.FrameSource`) and ``written`` (the table files, by kind).

    Raises
    ------
    ValueError
        No selected frame could be analysed (the first frame's reason); nothing written.
    """
    from gnet._files import folder_lock

    out = Path(out)
    source = source_of(read)
    job = _job(read, source, plan.frames, plan.label, plan.analysis)
    if plan.lifetimes and len(job["picked"]) > 1:
        job["follow"] = {"chains": bool(job["analysis"].get("mechanics"))}
    with folder_lock(out):  # one writer; its temporary files are the streams'
        return _stream_run(job, source, out, plan)


def _stream_run(job: dict, source, out: Path, plan: RunPlan) -> dict:
    """:func:`write_run` under the lock of ``out``."""
    from gnet.io.tables import TableStream

    records_out, key = _records(source, job, out)
    suffix = "." + plan.table_format
    sink = _Sink(lambda name: TableStream(out / f"{name}{suffix}",
                                          partition="frame" if suffix == ".parquet" else None),
                 job.get("follow"))
    bar = FramesBar(source, job["picked"], plan.progress and len(job["picked"]) > 1)
    try:
        ensemble.stream(functools.partial(frame_task, job=job), len(job["picked"]),
                        bar.counting(sink.take), seed=0, workers=plan.workers,
                        scheduler=plan.scheduler, out=records_out, key=key, progress=False)
        frames = frames_table(sink.rows)
        if not sink.last:
            first = frames["reason"].iloc[0]
            raise ValueError(first if len(frames) == 1 else
                             f"no frame of the run could be analysed; the first: {first}")
        written = sink.close(lambda: ensemble.run(functools.partial(frame_task, job=job),
                                                  len(job["picked"]), seed=0,
                                                  out=records_out, key=key, progress=False))
    except BaseException:
        sink.abort()
        raise
    finally:
        bar.close()
    frames, more = sink.lifetimes(frames)
    for name, df in more.items():
        written[name] = _write(df, name, out / f"{name}{suffix}")
    written["frames"] = _write(frames, "frames", out / f"frames{suffix}")
    return {"frames": frames, "last": sink.last, "source": source, "written": written}


def _write(df: pd.DataFrame, name: str, path: Path) -> Path:
    from gnet.io import write_table
    from gnet.schema import conform

    return write_table(conform(f"analyze/{name}.csv", df), path)


class FramesBar:
    """The progress bar of :func:`write_run`: frames written (in frame order), and for a
    run in big indexed files the text read so far (``read 0.4/2.0 GB``)."""

    def __init__(self, source, picked: list[int], show: bool):
        from tqdm.auto import tqdm

        self.source, self.picked = source, picked
        self.bar = tqdm(total=len(picked), desc="frames", unit="frame", disable=not show,
                        leave=False)

    def counting(self, take):
        """``take(index, result)`` that also moves the bar."""
        def counted(index: int, result: dict) -> None:
            take(index, result)
            self.update(index)
        return counted

    def update(self, index: int) -> None:
        self.bar.update(1)
        done = self.source.extent.get(self.picked[index])
        if done is not None and self.source.total_bytes:
            self.bar.set_postfix_str(f"read {_size(done)}/{_size(self.source.total_bytes)}",
                                     refresh=False)

    def close(self) -> None:
        self.bar.close()


def _size(n: int) -> str:
    """Bytes as a short human size: 950 kB, 12.3 MB, 2.0 GB."""
    for unit, scale in (("GB", 1e9), ("MB", 1e6)):
        if n >= scale:
            return f"{n / scale:.1f} {unit}"
    return f"{n / 1e3:.0f} kB"


class _Sink:
    """The consumer of :func:`write_run`'s frames, in frame order: the frames' rows, one
    :class:`~gnet.io.tables.TableStream` per kind, the trajectory, the last analysed
    frame's tables."""

    def __init__(self, stream_of, follow):
        from gnet.analysis.trajectory import Trajectory

        self.stream_of = stream_of
        self.rows: list[dict] = []
        self.streams: dict = {}
        self.last: dict = {}
        self.trajectory = None if follow is None else Trajectory(**follow)
        self.refused = None  # why the lifetimes cannot be followed

    def take(self, index: int, result: dict) -> None:
        from gnet.schema import conform

        self.rows.append(result["row"])
        for name, df in result["tables"].items():
            if name not in self.streams:
                self.streams[name] = self.stream_of(name)
            self.streams[name].add(conform(f"analyze/{name}.csv", df))
        if result["tables"]:
            self.last = result["tables"]
        if self.trajectory is not None and "contacts" in result:
            try:
                self.trajectory.add_frame(result["contacts"])
            except ValueError as exc:
                self.trajectory, self.refused = None, exc

    def close(self, everything) -> dict:
        """Put the tables in place; a kind whose frames did not share columns and dtypes
        is written whole instead, from ``everything()`` (the results, from the records)."""
        written, whole = {}, None
        for name, stream in self.streams.items():
            if stream.uniform:
                written[name] = stream.close()
                continue
            stream.abort()
            log.info("%s: the frames' tables differ in columns or dtypes; written whole", name)
            whole = whole or _tidy(everything())
            written[name] = _write_whole(whole[name], name, stream)
        return written

    def abort(self) -> None:
        for stream in self.streams.values():
            stream.abort()

    def lifetimes(self, frames: pd.DataFrame):
        """The frames table with the survival, and the lifetime tables (none for one
        analysed frame or a run the trajectory refused, with a warning)."""
        if self.refused is not None:
            log.warning("contact lifetimes not written: %s", self.refused)
        run = self.trajectory
        if run is None or run.frames < 2:
            return frames, {}
        traj = run.tables()
        survival = traj["frames"][["frame", "contacts", "survival_next"]].rename(
            columns={"contacts": "contact_pairs"})
        frames = frames.merge(survival, on="frame", how="left")
        frames["contact_pairs"] = pd.Series(  # empty, not NaN, for a frame not analysed
            [None if pd.isna(v) else int(v) for v in frames["contact_pairs"]], dtype=object)
        more = {"contacts_lifetime": traj["contacts_lifetime"]}
        if run.follow_chains:
            more["chain_persistence"] = traj["chain_persistence"]
        return frames, more


def _write_whole(df: pd.DataFrame, name: str, stream) -> Path:
    """A kind written whole (its frames' tables unlike): one CSV file, or the frames'
    partitions of one Parquet dataset."""
    from gnet.io.tables import TableStream
    from gnet.schema import conform

    df = conform(f"analyze/{name}.csv", df)
    if stream.partition is None:
        return _write(df, name, stream.path)
    again = TableStream(stream.path, partition=stream.partition)
    for _, part in df.groupby(stream.partition, sort=False):
        again.add(part)
    return again.close()


def _plain(v):
    """A number as a Python int or float (keys hold JSON scalars)."""
    return int(v) if isinstance(v, (int, np.integer)) else float(v)

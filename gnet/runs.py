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
import re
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


@dataclass(frozen=True)
class FrameExtras:
    """What :func:`analyze_frame` adds to an analysed frame's result.

    Attributes
    ----------
    follow : dict or None
        The options of :func:`gnet.analysis.trajectory.frame_contacts`: the result also
        holds ``"contacts"``, what the lifetimes need of the frame.
    shape : dict or None
        The network's shape (:func:`frame_shape`): ``topology`` (bool),
        ``topology_walls``, ``gammas`` (the resolutions of the communities, maybe empty),
        ``vtk`` (bool).
    """

    follow: dict | None = None
    shape: dict | None = None


def analyze_frame(source, k: int, *, label: str, analysis: dict, view=None,
                  extras: FrameExtras | None = None) -> dict:
    """The tables of frame ``k`` of ``source`` and its row of the frames table:
    ``{"row": {...}, "tables": {kind: DataFrame}}``; a frame that cannot be read or
    analysed has no tables and a row with its ``status`` ("missing", "no contacts",
    "refused"; "analysed" otherwise) and ``reason``. With ``analysis["mechanics"]``, a
    frame whose walls are particles gets its mechanics from ``view()`` (the source of the
    same run read with ``walls="particles"``: :func:`particles_view`, made when needed).
    ``extras`` (:class:`FrameExtras`): what an analysed frame's result also holds, the
    contacts for the lifetimes and the network's shape."""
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
    extras = extras or FrameExtras()
    if extras.shape is not None:
        frame_shape(result, net, {"packing": label, **labels}, extras.shape)
    if extras.follow is not None:
        result["contacts"] = frame_contacts(net, **extras.follow)
    return result


#: The complexes of --topology: the flag (clique) complex and the graph alone.
COMPLEXES = {"flag": True, "graph": False}


def file_stem(label) -> str:
    """``label`` as the stem of a file name (the ``.vtu`` and ``.pvd`` files)."""
    return re.sub(r"[^A-Za-z0-9._-]+", "_", str(label)).strip("._")[-150:] or "packing"


def frame_shape(result: dict, net, labels: dict, shape: dict) -> None:
    """The network's shape of one analysed frame, added to its ``result``
    (:func:`analyze_frame`): with ``shape["topology"]`` the tables ``persistence``,
    ``betti``, ``topology`` and the diagrams (``result["diagrams"]``, for the distances
    to the next frame, :class:`ShapeSink`); with ``shape["gammas"]`` the table
    ``communities`` and the particles' ``community`` (the first γ's); with
    ``shape["vtk"]`` the frame's ``.vtu`` file (``result["files"]``, its bytes by name,
    and ``result["pvd"]``, its time and name). ``labels``: the packing, frame and clock
    of the frame's rows. Memory: this one frame's."""
    tables = result["tables"]
    result["labels"] = dict(labels)
    if shape.get("topology"):
        tables.update(_topology_tables(result, net, labels, shape["topology_walls"]))
    community = None
    if shape.get("gammas"):
        tables["communities"], community = _communities_table(net, labels, shape["gammas"],
                                                              tables["particles"])
    if shape.get("vtk"):
        _vtk_file(result, net, labels, community)
    if community is not None:
        tables["particles"] = tables["particles"].assign(community=community)


def _topology_tables(result: dict, net, labels: dict, walls: str) -> dict:
    from gnet.analysis.persistence import persistence

    rows: dict = {"persistence": [], "betti": [], "topology": []}
    result["diagrams"] = {}
    for name, triangles in COMPLEXES.items():
        p = persistence(net, triangles=triangles, walls=walls)
        head = dict(labels, complex=name, walls=walls)
        rows["persistence"].append(p.diagram.assign(**head))
        betti = p.betti.assign(threshold_fbar=p.betti["threshold"] / p.fbar)
        rows["betti"].append(betti.assign(**head))
        rows["topology"].append(p.summary().assign(fbar=p.fbar, **head))
        result["diagrams"][name] = {"diagram": p.diagram, "fbar": p.fbar}
    return {kind: pd.concat(parts, ignore_index=True) for kind, parts in rows.items()}


def _communities_table(net, labels: dict, gammas, particles: pd.DataFrame):
    """The communities table of the frame at every γ and the particles' community at the
    first."""
    from gnet.analysis.communities import communities

    parts, first = [], None
    for k, gamma in enumerate(gammas):
        c = communities(net, gamma=gamma)
        parts.append(c.table.assign(gamma=c.gamma, modularity=c.modularity, rho=c.rho,
                                    **labels))
        if k == 0:
            first = np.asarray(c.labels[particles["node"].to_numpy(int)]).astype(int)
    return pd.concat(parts, ignore_index=True), first


def _vtk_file(result: dict, net, labels: dict, community) -> None:
    """The frame's ``.vtu`` (:func:`gnet.io.vtk.write_vtu` of its particles rows, as
    written, with ``community``), as bytes: the parent writes it (a Dask worker may not
    see the output folder), and a resumed run has it in the frame's record."""
    import tempfile

    from gnet.io.vtk import contact_arrays, write_vtu
    from gnet.schema import conform

    rows = conform("analyze/particles.csv", result["tables"]["particles"]).copy()
    if community is not None:
        rows["community"] = community
    name = f"vtk/{file_stem(labels['packing'])}_{int(labels['frame']):05d}.vtu"
    with tempfile.TemporaryDirectory() as tmp:
        path = write_vtu(net, Path(tmp) / "frame.vtu", particles=rows,
                         contacts=contact_arrays(net, rows))
        data = path.read_bytes()
    clock = next(c for c in ("timestep", "time", "frame") if c in labels)
    result["files"] = {name: np.frombuffer(data, dtype=np.uint8)}
    result["pvd"] = [float(labels[clock]), name]


class ShapeSink:
    """The network's shape of a streamed run (:func:`write_run`), in frame order: the
    persistence distances of each analysed frame to the one before, the ``.vtu`` files
    written, the ``.pvd`` that plays them, and what the figures need (the first analysed
    frame's diagrams and Betti curves, the counts of community sizes): memory of one
    frame's diagrams, not the run's."""

    def __init__(self, out: Path, label: str, shape: dict):
        self.out, self.label, self.shape = Path(out), label, shape
        self.previous = None  # (frame as str, {complex: Persistence})
        self.pvd: list = []
        self.first: dict = {}  # the first analysed frame's persistence and betti tables
        self.sizes: dict = {}  # (gamma, size) -> number of communities

    def take(self, result: dict, add) -> None:
        """One frame's result; ``add(kind, table)`` streams a table of the run."""
        tables = result["tables"]
        if "diagrams" in result:
            rows = self._distances(result)
            if rows:
                add("persistence_distances", pd.DataFrame(rows))
            if not self.first:
                self.first = {k: tables[k] for k in ("persistence", "betti")}
        if "communities" in tables:
            for key, n in tables["communities"].groupby(["gamma", "size"]).size().items():
                self.sizes[key] = self.sizes.get(key, 0) + int(n)
        for name, data in result.get("files", {}).items():
            self._write(name, data)
        if "pvd" in result:
            self.pvd.append((float(result["pvd"][0]), str(result["pvd"][1])))

    def _distances(self, result: dict) -> list[dict]:
        from gnet.analysis.persistence import Persistence, diagram_distance

        walls, labels = self.shape["topology_walls"], result["labels"]
        done = {name: Persistence(diagram=d["diagram"], betti=pd.DataFrame(),
                                  fbar=float(d["fbar"]), triangles=COMPLEXES[name],
                                  walls=walls)
                for name, d in result["diagrams"].items()}
        rows = []
        if self.previous is not None:
            prev_label, prev = self.previous
            for name, p in done.items():
                for k in range(3 if COMPLEXES[name] else 2):
                    rows.append(dict(
                        labels, previous=prev_label, complex=name, walls=walls, dimension=k,
                        bottleneck=diagram_distance(prev[name], p, k),
                        wasserstein=diagram_distance(prev[name], p, k, metric="wasserstein")))
        self.previous = (str(labels["frame"]), done)
        return rows

    def _write(self, name: str, data: np.ndarray) -> None:
        from gnet._files import atomic_path

        path = self.out / name
        path.parent.mkdir(parents=True, exist_ok=True)
        with atomic_path(path) as tmp:
            Path(tmp).write_bytes(np.asarray(data, dtype=np.uint8).tobytes())

    def close(self) -> dict:
        """The ``.pvd`` written (with ``--vtk``); returns what the figures need:
        ``persistence`` and ``betti`` of the first analysed frame, ``community_sizes``
        (columns gamma, size, count)."""
        if self.pvd:
            from gnet.io.vtk import write_pvd

            write_pvd(self.out / f"{file_stem(self.label)}.pvd", self.pvd)
        sizes = pd.DataFrame([(g, s, n) for (g, s), n in sorted(self.sizes.items())],
                             columns=["gamma", "size", "count"])
        return dict(self.first, **({"community_sizes": sizes} if self.sizes else {}))


def frame_task(ss, index: int, *, job: dict) -> dict:
    """The :func:`gnet.ensemble.run` task of the ``index``-th selected frame of ``job``
    (``read``: the run, ``picked``: positions of the selected frames, ``label``,
    ``analysis``: the options of :func:`gnet.analysis.packing.packing_tables`, flat, as
    :func:`gnet.analysis.packing.table_options` takes them)."""
    read = job["read"]

    def view():
        return source_of(particles_view(read))

    return analyze_frame(source_of(read), job["picked"][index], label=job["label"],
                         analysis=job["analysis"], view=view,
                         extras=FrameExtras(follow=job.get("follow"), shape=job.get("shape")))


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
    shape : dict or None
        The network's shape of every analysed frame, in the same pass
        (:func:`frame_shape`: ``topology``, ``topology_walls``, ``gammas``, ``vtk``):
        the tables ``persistence``, ``betti``, ``topology``, ``persistence_distances``,
        ``communities``, the particles' ``community``, ``vtk/<label>_<frame>.vtu`` and
        ``<label>.pvd``.
    """

    frames: str = "last"
    label: str | None = None
    analysis: dict = field(default_factory=dict)
    workers: int = 1
    scheduler: object = None
    progress: bool = False
    table_format: str = "csv"
    lifetimes: bool = True
    shape: dict | None = None


def write_run(read: dict, out, plan: RunPlan) -> dict:
    """Analyse the selected frames of a run and write its tables into ``out``, streamed:
    each frame's tables are appended to their files as soon as they are done, and the
    lifetimes are fed in the same pass (module docstring).

    Returns
    -------
    dict
        ``frames`` (the frames table as written), ``last`` (the tables of the last
        analysed frame, for the figures; empty if none), ``source``
        (:class:`gnet.io.FrameSource`), ``written`` (the table files, by kind) and, with
        ``plan.shape``, ``shape`` (what its figures need: :meth:`ShapeSink.close`).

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
    if plan.shape is not None:
        job["shape"] = dict(plan.shape, gammas=[float(g) for g in plan.shape.get("gammas", [])])
    with folder_lock(out):  # one writer; its temporary files are the streams'
        return _stream_run(job, source, out, plan)


def _stream_run(job: dict, source, out: Path, plan: RunPlan) -> dict:
    """:func:`write_run` under the lock of ``out``."""
    from gnet.io.tables import TableStream

    records_out, key = _records(source, job, out)
    suffix = "." + plan.table_format
    sink = _Sink(lambda name: TableStream(out / f"{name}{suffix}",
                                          partition="frame" if suffix == ".parquet" else None),
                 job.get("follow"),
                 None if "shape" not in job else ShapeSink(out, job["label"], job["shape"]))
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
    done = {"frames": frames, "last": sink.last, "source": source, "written": written}
    if sink.shape is not None:
        done["shape"] = sink.shape.close()
    return done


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

    def __init__(self, stream_of, follow, shape: ShapeSink | None = None):
        from gnet.analysis.trajectory import Trajectory

        self.stream_of, self.shape = stream_of, shape
        self.rows: list[dict] = []
        self.streams: dict = {}
        self.last: dict = {}
        self.trajectory = None if follow is None else Trajectory(**follow)
        self.refused = None  # why the lifetimes cannot be followed

    def take(self, index: int, result: dict) -> None:
        self.rows.append(result["row"])
        for name, df in result["tables"].items():
            self.add(name, df)
        if self.shape is not None and result["tables"]:
            self.shape.take(result, self.add)
        if result["tables"]:
            self.last = result["tables"]
        if self.trajectory is not None and "contacts" in result:
            try:
                self.trajectory.add_frame(result["contacts"])
            except ValueError as exc:
                self.trajectory, self.refused = None, exc

    def add(self, name: str, df: pd.DataFrame) -> None:
        """Append ``df`` to the table ``name`` (its stream opened on first use)."""
        from gnet.schema import conform

        if name not in self.streams:
            self.streams[name] = self.stream_of(name)
        self.streams[name].add(conform(f"analyze/{name}.csv", df))

    def close(self, everything) -> dict:
        """Put the tables in place; a kind whose frames did not share columns and dtypes
        is written whole instead, from ``everything()`` (the results, from the records)."""
        written, whole = {}, None
        for name, stream in self.streams.items():
            if stream.uniform:
                written[name] = stream.close()
                continue
            whole = whole or _tidy(everything())
            if name not in whole:  # made here from the frames (persistence_distances)
                written[name] = stream.close()
                continue
            stream.abort()
            log.info("%s: the frames' tables differ in columns or dtypes; written whole", name)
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

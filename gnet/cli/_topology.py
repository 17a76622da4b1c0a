"""The network's shape in ``gnet analyze`` (issue 24): ``--topology`` (persistence diagrams,
Betti curves, distances between consecutive packings), ``--communities`` (force-chain
communities) and ``--vtk`` (ParaView files), one packing or frame at a time."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pandas as pd

from gnet.schema import conform

#: The complexes of --topology: the flag (clique) complex and the graph alone.
COMPLEXES = {"flag": True, "graph": False}


def add_arguments(p) -> None:
    """The options of the network's shape, in a group of ``gnet analyze``."""
    g = p.add_argument_group("the network's shape (persistence, communities, ParaView)")
    g.add_argument("--topology", action="store_true",
                   help="persistent homology of the superlevel force filtration (GUDHI), "
                   "flag complex (triangles filled) and graph alone: persistence.csv "
                   "(diagrams), betti.csv (Betti curves), topology.csv (Betti numbers, total "
                   "persistence), persistence_distances.csv (bottleneck and Wasserstein from "
                   "the previous packing or frame, with two or more), topology.png")
    g.add_argument("--topology-walls", choices=("exclude", "nodes"), default="exclude",
                   help="walls in the filtration: exclude (default: the particles' network "
                   "alone) or nodes (each wall one node)")
    g.add_argument("--communities", metavar="GAMMA[,GAMMA...]", nargs="?", const="1",
                   default=None,
                   help="force-chain communities (Leiden, geographical null model P_ij = ρ "
                   "A_ij, seed 0) at each resolution γ (default 1): communities.csv, the "
                   "community of the first γ in particles.csv, communities.png")
    g.add_argument("--vtk", action="store_true",
                   help="ParaView files: network_<packing>.vtu per packing (particles with "
                   "their particles.csv columns, contacts with force, q_c, chain, community, "
                   "walls); a run: vtk/<run>_<frame>.vtu per frame and <run>.pvd to play them")


def parse_gammas(text: str | None) -> list[float]:
    """``--communities 0.5,1,2`` as a list of γ >= 0, or a ValueError naming the fix."""
    if text is None:
        return []
    out = []
    for part in filter(None, (p.strip() for p in str(text).split(","))):
        try:
            g = float(part)
        except ValueError:
            raise ValueError(f"--communities: expected resolutions γ >= 0 separated by commas "
                             f"(e.g. --communities 0.5,1,2), got {text!r}") from None
        if not np.isfinite(g) or g < 0:
            raise ValueError(f"--communities: γ must be a finite number >= 0, got {part!r}")
        out.append(g)
    if not out:
        raise ValueError("--communities: give at least one γ, e.g. --communities 1")
    return out


def wanted(args) -> bool:
    return bool(args.topology or args.communities is not None or args.vtk)


def _stem(label) -> str:
    return re.sub(r"[^A-Za-z0-9._-]+", "_", str(label)).strip("._")[-150:] or "packing"


class _Stems:
    """The file stem of each packing label, unique among the labels of one call: two
    labels whose stems would be equal or differ only in case (``P1`` and ``p1``, which a
    case-insensitive filesystem holds as one file, or ``a/b`` and ``a_b``) get ``-2``,
    ``-3``, … after the later ones' stems, in the order the labels come."""

    def __init__(self):
        self.by_label, self.taken = {}, set()

    def __call__(self, label) -> str:
        if label not in self.by_label:
            base = stem = _stem(label)
            k = 1
            while stem.casefold() in self.taken:
                k += 1
                stem = f"{base}-{k}"
            self.taken.add(stem.casefold())
            self.by_label[label] = stem
        return self.by_label[label]


class _Shape:
    """The rows gathered over the packings, and what the next packing compares with."""

    def __init__(self, args, out: Path, run: bool):
        self.args, self.out, self.run = args, Path(out), run
        self.gammas = parse_gammas(args.communities)
        self.rows = {k: [] for k in ("persistence", "betti", "topology",
                                     "persistence_distances", "communities")}
        self.previous = None  # (label, {complex: Persistence})
        self.labels = {}  # particles.csv index -> community
        self.pvd = []
        self.stems = _Stems()

    def add(self, labels: dict, net, parts: pd.DataFrame) -> None:
        if self.args.topology:
            self._topology(labels, net)
        if self.gammas:
            self._communities(labels, net, parts)
        if self.args.vtk:
            self._vtk(labels, net, parts)

    def _topology(self, labels, net) -> None:
        from gnet.analysis.persistence import diagram_distance, persistence

        walls = self.args.topology_walls
        done = {}
        for name, triangles in COMPLEXES.items():
            p = done[name] = persistence(net, triangles=triangles, walls=walls)
            head = dict(labels, complex=name, walls=walls)
            self.rows["persistence"].append(p.diagram.assign(**head))
            betti = p.betti.assign(threshold_fbar=p.betti["threshold"] / p.fbar)
            self.rows["betti"].append(betti.assign(**head))
            self.rows["topology"].append(p.summary().assign(fbar=p.fbar, **head))
        if self.previous is not None:
            prev_label, prev = self.previous
            for name, p in done.items():
                for k in range(3 if COMPLEXES[name] else 2):
                    self.rows["persistence_distances"].append(dict(
                        labels, previous=prev_label, complex=name, walls=walls, dimension=k,
                        bottleneck=diagram_distance(prev[name], p, k),
                        wasserstein=diagram_distance(prev[name], p, k, metric="wasserstein")))
        here = str(labels["frame"]) if self.run else str(labels["packing"])
        self.previous = (here, done)

    def _communities(self, labels, net, parts) -> None:
        from gnet.analysis.communities import communities

        for k, gamma in enumerate(self.gammas):
            c = communities(net, gamma=gamma)
            t = c.table.assign(gamma=c.gamma, modularity=c.modularity, rho=c.rho, **labels)
            self.rows["communities"].append(t)
            if k == 0:
                self.labels.update(zip(parts.index, c.labels[parts["node"].to_numpy(int)]))

    def _vtk(self, labels, net, parts) -> None:
        from gnet.io.vtk import contact_arrays, write_vtu

        rows = parts.copy()
        if self.gammas:
            rows["community"] = [self.labels[i] for i in rows.index]
        stem = self.stems(labels["packing"])
        if self.run:
            name = f"vtk/{stem}_{int(labels['frame']):05d}.vtu"
            clock = next(c for c in ("timestep", "time", "frame") if c in labels)
            self.pvd.append((float(labels[clock]), name))
        else:
            name = f"network_{stem}.vtu"
        write_vtu(net, self.out / name, particles=rows, contacts=contact_arrays(net, rows))

    def tables(self) -> dict[str, pd.DataFrame]:
        out = {}
        for name, rows in self.rows.items():
            if rows:
                frame = (pd.DataFrame(rows) if isinstance(rows[0], dict)
                         else pd.concat(rows, ignore_index=True))
                out[name] = conform(f"analyze/{name}.csv", frame)
        return out


def analyze_shape(args, tables: dict, items, out: Path, *, run: str | None = None) -> dict:
    """The tables of the network's shape of ``items``, (labels, net) pairs in order (labels:
    the ``packing`` and, for a run, ``frame`` and the clock column of the particles rows),
    with ``community`` added to ``tables["particles"]``; the ``.vtu`` files (and a run's
    ``.pvd``, ``run`` its name) written into ``out``. Returns the new tables."""
    if not wanted(args):
        return tables
    shape = _Shape(args, out, run is not None)
    parts = tables["particles"].reset_index(drop=True)  # one label per row, whatever index
    keys = ["packing"] + (["frame"] if "frame" in parts else [])
    groups = dict(list(parts.groupby(keys, sort=False)))
    for labels, net in items:
        key = tuple(labels[k] for k in keys)
        shape.add(labels, net, groups[key])
    new = dict(tables, **shape.tables())
    if shape.labels:
        new["particles"] = parts.assign(community=pd.Series(shape.labels).reindex(
            parts.index).fillna(-1).astype(int))
    if shape.pvd:
        from gnet.io.vtk import write_pvd

        write_pvd(Path(out) / f"{_stem(run)}.pvd", shape.pvd)
    return new


def figures(tables: dict, out: Path) -> None:
    """topology.png (the first packing's diagrams and Betti curves) and communities.png
    (the community-size distribution over γ), for the tables that were made."""
    from gnet.plots import save_figure
    from gnet.plots.topology import plot_community_sizes, plot_persistence

    if "persistence" in tables:
        d, b = tables["persistence"], tables["betti"]
        first = d["packing"].iloc[0]
        save_figure(plot_persistence(d[d["packing"] == first], b[b["packing"] == first],
                                     title=str(first)), Path(out) / "topology.png")
    if "communities" in tables:
        save_figure(plot_community_sizes(tables["communities"]), Path(out) / "communities.png")


def md_vtk(out: Path) -> list[Path]:
    """``gnet md --vtk``: ``packing.vtu`` in every stage folder of the run in ``out`` (every
    realization of an ensemble), with the particles' F, q, Z, stress and chain of
    ``gnet analyze --mechanics``, and ``stages.pvd`` beside them: the stages in order at the
    MD time reached at the end of each (the running sum of stages.csv's ``time``). Returns
    the .pvd files written."""
    out = Path(out)
    runs = sorted(p for p in out.glob("realization[0-9][0-9][0-9]") if p.is_dir()) or [out]
    return [_md_run_vtk(folder) for folder in runs]


def _md_run_vtk(folder: Path) -> Path:
    from gnet.analysis.packing import MechanicsOptions, packing_tables
    from gnet.io import read_packing
    from gnet.io.vtk import contact_arrays, write_pvd, write_vtu

    stages = sorted(p for p in folder.glob("stage[0-9]*_x*") if (p / "meta.json").is_file())
    if not stages:
        raise ValueError(f"gnet md --vtk: no stage folder in {str(folder)!r}; the run wrote no "
                         "packing")
    table = folder / "stages.csv"
    times = (np.cumsum(pd.read_csv(table)["time"].to_numpy(float))[: len(stages)]
             if table.is_file() else np.arange(len(stages), dtype=float))
    entries = []
    for stage, time in zip(stages, times):
        net = read_packing(stage)
        parts = packing_tables([net], labels=[stage.name],
                               mechanics=MechanicsOptions())["particles"]
        write_vtu(net, stage / "packing.vtu", particles=parts,
                  contacts=contact_arrays(net, parts))
        entries.append((float(time), f"{stage.name}/packing.vtu"))
    return write_pvd(folder / "stages.pvd", entries)

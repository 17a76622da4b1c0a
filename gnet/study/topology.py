"""The network's shape along the crossover: ``gnet study topology`` (issue 24, item 4).

The paper compares the MD packings with the iterated scalar networks through P(F) and
C_k(j) (Sec. V). This study makes the same comparison for the shape of the force
network: persistent homology of the superlevel force filtration
(:func:`gnet.analysis.persistence`) and force-chain communities
(:func:`gnet.analysis.communities`), for

* ``elastic``: elastic lattices with uniform spring constants (``gnet.lattice.elastic``,
  ``dist="uniform-k"``, the paper's Sec. IV.A.2), one per realization, its springs from the
  child 0 of the realization's seed;
* ``iteration``: the iteration elastic → q-model (:func:`gnet.crossover.iterate` with the
  settings of ``gnet paper``, :data:`gnet.paper.presets.CROSSOVER_SETTINGS`) at every n of
  the preset's grid (the paper's n = 0 … 100), from the target q that
  :func:`gnet.crossover.realization` draws from the same seed, so these are the networks
  whose P(F) ``gnet study npi`` matches;
* ``qmodel``: the q-model of the same target q with a uniform top row
  (:func:`qmodel_network`);
* ``md``: the MD packings of the preset's baseline set-up at its pressures, the packings
  of ``gnet study npi``'s baseline (same folder layout, seeds and protocol), each pressure
  placed at the iteration n it matches by npi's matching: the best match of
  :func:`gnet.study.variant_row` (``compare.match_iterations`` of the bottom-layer network
  P(F) against the packings' P(F), ``align=True``), written to ``md_matches.csv``.

Statistics of every network (:data:`STATISTICS`), each in units of the network's own f̄
(the mean force of the contacts in the filtration) where it has a force unit:

* ``total_persistence_1``: Σ (birth − death) of the β1 diagram (flag complex, walls
  excluded: :func:`gnet.analysis.persistence` with its defaults);
* ``beta0_at_fbar``, ``beta1_at_fbar``: β0 and β1 of the complex at threshold f = f̄;
* ``bottleneck_0``, ``bottleneck_1``: bottleneck distance (GUDHI's Hera) of the β0, β1
  diagrams from the q-model's of the same realization; an MD packing k is compared with
  the q-model of network realization k (so the preset needs at least as many network
  realizations as packings per pressure); the q-model's own distance is 0;
* ``communities``, ``community_size``: the number of communities at γ = 1 (the default of
  :func:`gnet.analysis.communities`, seed 0) and their mean size in particles;
* ``nodes``: the particles of the force-bearing network (the community graph), to turn the
  counts into densities.

``topology_study.csv`` is tidy: one row per system (``model``, ``n``, ``Pi``) and
statistic, with the mean over the realizations (lattices) or packings (MD), its standard
error (sample sd / √N, N = ``samples``) and N.

Output folder (beside the parts it shares with ``gnet study npi``)::

    DIR/topology_study.csv   the table (gnet.schema: study/topology_study.csv)
    DIR/topology_study.png, .pdf   the figure (:func:`topology_figure`)
    DIR/md_matches.csv       the best match (Pi, n, bracket) of every MD pressure
    DIR/topology/lattice.npz, md.npz   the per-network statistics, gnet.records records
    DIR/network/, md/, cache/, study.json   as gnet study npi (the matching's networks,
                             the packings, the saved realizations)

Resume: the guarantees of ``gnet study npi`` by the same code (:mod:`gnet.study.common`,
:func:`gnet.study.network_tables`, :func:`gnet.study.ensure_md`): the lock of ``DIR``, a
folder of another study, preset or seed refused, checked records (a record that fails is
reported and recomputed), MD stages checked against their sha256, and realizations saved
by :func:`gnet.ensemble.run`; a rerun writes the same bytes.
"""

from __future__ import annotations

import dataclasses
import functools
import logging
from pathlib import Path

import numpy as np
import pandas as pd

from gnet import __version__, records
from gnet._files import ensure_out_dir, write_frame
from gnet._validate import as_int, as_preset
from gnet.seeds import seed_for
from gnet.study import PRESETS as NPI_PRESETS
from gnet.study import (
    StudyPreset,
    Variant,
    ensure_md,
    network_tables,
    stage_folders,
    variant_row,
)
from gnet.study import md_tables as npi_md_tables
from gnet.study import versions as npi_versions
from gnet.study.common import StudyRun, check_study, json_value, one_writer

log = logging.getLogger(__name__)

__all__ = ["COLUMNS", "MODELS", "PRESETS", "STATISTICS", "VERSION", "lattice_topology",
           "md_statistics", "network_statistics", "qmodel_network", "summarize", "topology",
           "topology_figure", "versions"]

#: Version of this study's records: bump it when a statistic's computation changes (2: a
#: bottleneck distance within GUDHI's error bound of 0 is 0, not a subnormal).
VERSION = 2
#: The resolution of the communities (the default of :func:`gnet.analysis.communities`).
GAMMA = 1.0
#: The statistics of every network, in the order of the table.
STATISTICS = ("total_persistence_1", "beta0_at_fbar", "beta1_at_fbar", "bottleneck_0",
              "bottleneck_1", "communities", "community_size", "nodes")
#: The systems, in the order of the table.
MODELS = ("elastic", "iteration", "qmodel", "md")
#: Columns of ``topology_study.csv``.
COLUMNS = ("model", "n", "n_lower", "n_upper", "Pi", "statistic", "value", "error", "samples")

#: The presets: those of ``gnet study npi`` (the same networks, pressures and baseline MD
#: set-up, so the two studies share their matching), without the npi variants; ``_tiny``
#: (tests) takes 2 packings per pressure, so that every row has a standard error.
PRESETS = {
    "_tiny": dataclasses.replace(NPI_PRESETS["_tiny"], factors={},
                                 baseline={**NPI_PRESETS["_tiny"].baseline, "n_packings": 2}),
    "quick": dataclasses.replace(NPI_PRESETS["quick"], factors={}),
    "full": dataclasses.replace(NPI_PRESETS["full"], factors={}),
}


def versions() -> dict:
    """The code versions of the records: :data:`VERSION` and those of ``gnet study npi``
    (:func:`gnet.study.versions`)."""
    return {"topology": VERSION, **npi_versions()}


# ---------------------------------------------------------------------- one network
def network_statistics(net, reference) -> dict:
    """The :data:`STATISTICS` of the force network ``net`` (module docstring);
    ``reference`` is the :class:`~gnet.analysis.persistence.Persistence` of the q-model
    network the bottleneck distances are measured from."""
    from gnet.analysis.communities import communities
    from gnet.analysis.persistence import diagram_distance, persistence

    p = persistence(net)
    beta0, beta1, _ = p.betti_at(p.fbar)
    c = communities(net, gamma=GAMMA, seed=0)
    return {"total_persistence_1": p.total(1), "beta0_at_fbar": float(beta0),
            "beta1_at_fbar": float(beta1),
            "bottleneck_0": diagram_distance(p, reference, 0),
            "bottleneck_1": diagram_distance(p, reference, 1),
            "communities": float(len(c.table)), "community_size": float(c.table["size"].mean()),
            "nodes": float((c.labels >= 0).sum())}


def qmodel_network(ss, lx: int, ly: int):
    """(target q, the q-model network) of a realization's seed ``ss``: q as
    :func:`gnet.crossover.realization` draws it (``qmodel.draw_q(lx, ly, "uniform",
    seed=ss)``), forces propagated from a uniform top row, F̄ = 1
    (:func:`gnet.qmodel.as_network`)."""
    from gnet import qmodel

    q = qmodel.draw_q(lx, ly, "uniform", seed=ss)
    F = qmodel.propagate_forces(q, np.ones(lx))
    return q, qmodel.as_network(q, F / F.mean())


def lattice_topology(ss, index: int = 0, *, lx: int, ly: int, n_iter: int,
                     hist_n) -> pd.DataFrame:
    """The statistics of the q-model, the iterated networks at ``hist_n`` and an elastic
    lattice of one realization: one row per network (``model``, ``n`` (−1 for the q-model
    and the elastic lattice), ``realization``, :data:`STATISTICS`). The
    :func:`gnet.ensemble.run` task of the study."""
    from gnet import crossover, lattice
    from gnet.analysis.persistence import persistence
    from gnet.paper.presets import CROSSOVER_SETTINGS

    q, qnet = qmodel_network(ss, lx, ly)
    reference = persistence(qnet)
    rows = [{"model": "qmodel", "n": -1, **network_statistics(qnet, reference)}]
    for it in crossover.iterate(lx, ly, n_iter=n_iter, q=q, record=hist_n,
                                **CROSSOVER_SETTINGS):
        rows.append({"model": "iteration", "n": it.n, **network_statistics(it.net, reference)})
    springs = np.random.SeedSequence(ss.entropy, spawn_key=(*ss.spawn_key, 0))
    elastic = lattice.elastic(lx, ly, dist="uniform-k", seed=springs)
    rows.append({"model": "elastic", "n": -1, **network_statistics(elastic, reference)})
    return pd.DataFrame(rows).assign(realization=index)


# ---------------------------------------------------------------------- the two sides
def _lattice_rows(run: StudyRun, ident: dict) -> pd.DataFrame:
    """The per-network statistics of every realization, from ``topology/lattice.npz`` or
    computed (realizations saved under ``cache/``)."""
    from gnet import ensemble

    path = run.out / "topology" / f"lattice{records.SUFFIX}"
    ok, table = records.read_checked(path, ident, what="gnet study topology")
    if ok:
        return table
    p = run.preset
    task = functools.partial(lattice_topology, lx=p.lx, ly=p.ly, n_iter=p.n_iter,
                             hist_n=tuple(p.hist_n))
    key = {"model": "gnet.study.topology.lattice_topology", "lx": p.lx, "ly": p.ly,
           "n_iter": p.n_iter, "hist_n": list(p.hist_n),
           "versions": {k: v for k, v in versions().items() if k in ("topology", "crossover")}}
    parts = ensemble.run(task, p.realizations, seed=seed_for("study_networks", run.seed),
                         workers=run.workers, out=run.out / "cache", key=key,
                         progress=run.progress, desc=f"topology {p.lx}x{p.ly}")
    table = pd.concat(parts, ignore_index=True)
    records.write_record(path, table, ident)
    return table


def md_statistics(folder: Path, rels: list[str], references: list) -> pd.DataFrame:
    """The statistics of the MD packings ``rels`` (stage folders under ``folder``, packing
    k of realization k): one row per packing (``Pi``, ``packing``, :data:`STATISTICS`),
    its bottleneck distances from ``references[k]``, the persistence of the q-model of
    network realization k. A packing the packing analysis cannot take (no load-bearing
    network, see :func:`gnet.study.md_tables`) is left out, as in the matching."""
    from gnet.analysis.packing import packing_particles
    from gnet.md import Packing

    rows = []
    for rel in rels:
        pk = Packing.read(folder / rel)
        net = pk.to_network()
        try:
            packing_particles(net)
        except ValueError:
            continue
        k = int(rel.split("/")[0].removeprefix("realization"))
        rows.append({"Pi": float(pk.meta["pressure_ratio"]), "packing": rel,
                     **network_statistics(net, references[k])})
    return pd.DataFrame(rows, columns=["Pi", "packing", *STATISTICS])


def _md_rows(run: StudyRun, ident: dict, folder: Path, rels: list[str]) -> pd.DataFrame:
    """:func:`md_statistics` of the baseline packings, from ``topology/md.npz`` or
    computed."""
    from gnet import ensemble
    from gnet.analysis.persistence import persistence

    path = run.out / "topology" / f"md{records.SUFFIX}"
    ok, table = records.read_checked(path, ident, what="gnet study topology")
    if ok:
        return table
    p = run.preset
    m = 1 + max(int(r.split("/")[0].removeprefix("realization")) for r in rels)
    children = ensemble.seed_sequence(seed_for("study_networks", run.seed)).spawn(
        p.realizations)
    references = [persistence(qmodel_network(ss, p.lx, p.ly)[1]) for ss in children[:m]]
    table = md_statistics(folder, rels, references)
    records.write_record(path, table, ident)
    return table


# ---------------------------------------------------------------------- the table
def _mean_rows(g: pd.DataFrame, label: dict) -> list[dict]:
    """One row per statistic of the per-network frame ``g`` of one system (``label``):
    mean, standard error (sd / √N, ddof 1; NaN for N = 1) and N."""
    rows = []
    for stat in STATISTICS:
        x = g[stat].to_numpy(float)
        err = float(x.std(ddof=1) / np.sqrt(len(x))) if len(x) > 1 else np.nan
        rows.append({**label, "statistic": stat, "value": float(x.mean()), "error": err,
                     "samples": len(x)})
    return rows


def summarize(lattice: pd.DataFrame, md: pd.DataFrame, best: pd.DataFrame) -> pd.DataFrame:
    """The tidy table (:data:`COLUMNS`) of the per-network statistics ``lattice``
    (:func:`lattice_topology` rows of every realization) and ``md``
    (:func:`md_statistics`), the MD pressures placed at their best match ``best``
    (``Pi``, ``n``, ``n_lower``, ``n_upper``; a pressure without a match is left out)."""
    rows = []
    for model in ("elastic", "iteration", "qmodel"):
        part = lattice[lattice["model"] == model]
        for n, g in part.groupby("n", sort=True):
            at = {"n": int(n), "n_lower": float(n), "n_upper": float(n)} \
                if model == "iteration" else {}
            rows += _mean_rows(g, {"model": model, **at})
    matched = best.set_index("Pi")
    for pi, g in md.groupby("Pi", sort=True):
        if pi in matched.index:
            b = matched.loc[pi]
            rows += _mean_rows(g, {"model": "md", "n": int(b["n"]), "n_lower": float(b["n_lower"]),
                                   "n_upper": float(b["n_upper"]), "Pi": float(pi)})
    table = pd.DataFrame(rows, columns=list(COLUMNS))
    table["n"] = table["n"].astype("Int64")
    table["samples"] = table["samples"].astype(int)
    return table


# ---------------------------------------------------------------------- driver
def _parts_saved(out: Path, args, kwargs) -> tuple[int, int]:
    """(records of the study saved in ``out``, 3: the network tables, the lattice and the
    MD statistics)."""
    saved = [out / "network" / f"network{records.SUFFIX}",
             out / "topology" / f"lattice{records.SUFFIX}",
             out / "topology" / f"md{records.SUFFIX}"]
    return sum(p.is_file() for p in saved), len(saved)


def _checked_run(out, preset, workers, seed, progress) -> StudyRun:
    preset = as_preset(preset, PRESETS, StudyPreset)
    m = Variant("baseline", **preset.baseline).n_packings
    if m > preset.realizations:
        raise ValueError(f"preset: {m} packings per pressure but {preset.realizations} network "
                         "realizations; packing k is compared with the q-model of realization "
                         "k, so give at least as many realizations as packings")
    workers = as_int("workers", workers, minimum=1)
    seed = as_int("seed", seed, minimum=0)
    return StudyRun(out=ensure_out_dir(out), preset=preset, seed=seed, workers=workers,
                    progress=progress)


@one_writer("parts", _parts_saved)
def topology(out, preset: str = "quick", *, workers: int = 1, seed: int = 0,
             progress: bool = True) -> pd.DataFrame:
    """The persistence and community statistics of the elastic networks, the q-model, the
    iteration at the preset's n and the MD packings at their matched n (module docstring).

    Parameters
    ----------
    out : path
        Output folder (created; a rerun resumes).
    preset : {"quick", "full"} or StudyPreset
        :data:`PRESETS` (``"_tiny"`` is for tests): the networks, pressures and baseline
        MD set-up of ``gnet study npi``'s preset of the same name.
    workers : int
        Local worker processes for the networks and the MD packings (>= 1).
    seed : int
        Root seed (>= 0): the streams ``study_networks`` and ``study_packings``.
    progress : bool
        tqdm bars.

    Returns
    -------
    DataFrame
        :data:`COLUMNS`, also written to ``out/topology_study.csv`` with the figure
        ``out/topology_study.png`` / ``.pdf``.
    """
    from gnet.plots import save_figure
    from gnet.schema import conform

    run = _checked_run(out, preset, workers, seed, progress)
    ident = {**run.ident, "versions": versions()}
    check_study(run.out, {"study": "topology", **ident, "gnet": __version__})
    network = network_tables(run)
    base = Variant("baseline", **run.preset.baseline)
    folder = ensure_md(run, base, base.n_packings)
    rels = stage_folders(run.preset.stages, base.n_packings)
    md, note = npi_md_tables(folder, rels)
    row, best = variant_row(base, *network, md)
    for text in (note, row["note"]):
        if text:
            log.warning("gnet study topology: %s", text)
    write_frame(conform("study/md_matches.csv", best), run.out / "md_matches.csv")
    lattice = _lattice_rows(run, ident)
    md_rows = _md_rows(run, ident, folder, rels)
    table = summarize(lattice, md_rows, best)
    write_frame(conform("study/topology_study.csv", table), run.out / "topology_study.csv")
    table.attrs.update({"preset": run.preset.name, "seed": run.seed,
                        "c": json_value(row["c"])})
    fig = topology_figure(table)
    save_figure(fig, run.out / "topology_study.png", close=False)
    save_figure(fig, run.out / "topology_study.pdf")
    return table


# ---------------------------------------------------------------------- figure
#: The panels of the figure: (statistic, per node, y label).
PANELS = (("total_persistence_1", True, "total β1 persistence / node (f̄)"),
          ("beta1_at_fbar", True, "β1 at f = f̄, per node"),
          ("beta0_at_fbar", True, "β0 at f = f̄, per node"),
          ("bottleneck_1", False, "bottleneck β1 distance to the q-model (f̄)"),
          ("communities", True, "communities (γ = 1) per node"),
          ("community_size", False, "mean community size (particles)"))


def _per_node(table: pd.DataFrame, stat: str, norm: bool) -> pd.DataFrame:
    """The rows of ``stat`` with value and error divided by the mean ``nodes`` of the same
    system when ``norm``."""
    rows = table[table["statistic"] == stat].reset_index(drop=True)
    if not norm:
        return rows
    nodes = table[table["statistic"] == "nodes"].reset_index(drop=True)
    return rows.assign(value=rows["value"] / nodes["value"], error=rows["error"] / nodes["value"])


def _lines(ax, rows: pd.DataFrame) -> None:
    """The q-model (dashed) and the elastic lattices (dotted): lines with ±1 standard
    error bands."""
    for model, ls, color in (("qmodel", "--", "C3"), ("elastic", ":", "C2")):
        r = rows[rows["model"] == model]
        if len(r):
            v, e = float(r["value"].iloc[0]), float(np.nan_to_num(r["error"].iloc[0]))
            ax.axhline(v, ls=ls, color=color, label=model)
            ax.axhspan(v - e, v + e, color=color, alpha=0.15, lw=0)


def _md_points(ax, rows: pd.DataFrame) -> None:
    """The MD packings at their matched n: squares, the horizontal bar the match's
    bracket, each labelled by its Π/Π₀."""
    md = rows[rows["model"] == "md"]
    n = md["n"].to_numpy(float)
    xerr = np.vstack([n - md["n_lower"].to_numpy(float), md["n_upper"].to_numpy(float) - n])
    ax.errorbar(n, md["value"], xerr=np.maximum(xerr, 0), yerr=md["error"].fillna(0),
                fmt="s", color="C1", ms=4, capsize=2, label="MD at matched n")
    for x, y, pi in zip(n, md["value"], md["Pi"]):
        ax.annotate(f"{pi:g}", (x, y), fontsize=6, xytext=(3, 3), textcoords="offset points")


def topology_figure(table: pd.DataFrame):
    """Six panels against n (symlog axis): the iteration's statistics with error bars, the
    q-model (dashed) and the elastic lattices (dotted) as lines with ±1 standard error
    bands, the MD packings at their matched n (squares, the horizontal bar the match's
    bracket, labelled by Π/Π₀). Counts are per node of each network. Returns a
    ``matplotlib.figure.Figure``."""
    from matplotlib.figure import Figure

    from gnet._validate import as_frame

    as_frame("table", table, COLUMNS)
    fig = Figure(figsize=(12, 7), layout="constrained")
    for ax, (stat, norm, label) in zip(fig.subplots(2, 3).ravel(), PANELS):
        rows = _per_node(table, stat, norm)
        it = rows[rows["model"] == "iteration"]
        ax.errorbar(it["n"].to_numpy(float), it["value"], yerr=it["error"].fillna(0),
                    fmt="o-", ms=3, capsize=2, label="iteration")
        _lines(ax, rows)
        _md_points(ax, rows)
        ax.set_xscale("symlog", linthresh=1)
        ax.set_xlabel("iteration n (MD: matched n, labels Π/Π₀)")
        ax.set_ylabel(label, fontsize=8)
    handles, labels = fig.axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=len(labels), fontsize=8)
    fig.suptitle(f"force-network shape along the crossover ({table.attrs.get('preset', '')}, "
                 f"seed {table.attrs.get('seed', '')})", fontsize=10)
    return fig

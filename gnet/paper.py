"""The whole paper, end to end: every computation of Nguyen & Coppersmith (2000) into one
folder, the figures, and a report of every quantitative statement against gnet.

:func:`run` computes, for a :class:`Preset` (``tiny``, ``quick``, ``full``), the parts

* ``elastic``: elastic lattices for the four spring-constant distributions
  (:func:`gnet.elastic.elastic_tables`; Sec. IV.A.2, Figs. "scalar_*");
* ``qmodel``: the q-model with q uniform on (0, 1) and with gaussian q whose realized
  standard deviation is 0.25 (uncorrelated, Fig. "qm_no_correlation";
  :data:`GAUSSIAN_Q_WIDTH`), :func:`gnet.analysis.tables.lattice_tables` of
  :func:`gnet.qmodel.propagate` realizations, and the uniform-q q-model solved as an
  elastic network (table ``qmodel_solved``, claim II.2);
* ``crossover``: the iteration elastic → q-model (:func:`gnet.crossover.realization`,
  :func:`gnet.crossover.ensemble_tables`: P(F), P̃(q), correlations, δS_N and its fit
  δS_N ∝ n^α; Sec. IV.A.3-4);
* ``md_linear`` (and ``md_hertz`` when the preset asks): MD packings at staged
  pressures (:func:`gnet.md.compress`) and their analysis
  (:func:`gnet.analysis.packing.packing_tables`: P(F), C_0(j), P̃(q), N_C, Z, the N_C
  fit; Sec. IV.B);
* ``compare``: the n ↔ Π matching, the c/n fit, the δS scale factor and the correlation
  comparison (:mod:`gnet.analysis.compare`; Sec. V);
* ``figures``: every figure of the paper that has data, PNG and PDF
  (:mod:`gnet.plots.lattice`, :mod:`gnet.plots.crossover`, :mod:`gnet.plots.paper`);

then evaluates every claim of :mod:`gnet.claims` and writes ``report.md``. The lattice parts
also keep the histogram counts of every realization (``*_realization_counts``, bulk and
bottom layers, F and q) and the q-model's per-realization moments (``qmodel_moments``):
the claims derive their noise levels and fit errors from them (:mod:`gnet.claims.noise`).

Seeds: ``seed`` (``gnet paper --seed S``, default 0) is the root of every part's seeds
(see :func:`run`) and is recorded in ``run.json``; a folder holds one seed. A preset with
``seed_sets`` = 2 (``full``) runs the lattice parts for a second independent root and
the report evaluates every result on both.

Layout of the output folder::

    DIR/run.json            the preset, the seed and the timings of every part
    DIR/tables/*.csv        every table (also *.parquet when pyarrow is importable)
    DIR/figures/*.png|pdf   the figures, named after the paper's labels
    DIR/claims.csv          one row per quantitative statement, with the verdict
    DIR/report.md           the results table, the inputs and set-up table, the figures
    DIR/parts/<part>.npz    the tables of a finished part (a :mod:`gnet.records` record:
                            data only, checksum, key); <part>.done its marker
    DIR/cache/              saved realizations and MD stages (resume inside a part;
                            keys and MD folders carry code versions)

Resume: a part whose ``parts/<part>.done`` marker exists (with the code versions of
:func:`part_versions`) and whose record ``parts/<part>.npz`` passes its checks (read
without running code, sha256 of the content, the key: the part and the code versions)
is loaded, not recomputed; a record that fails (truncated, edited, a planted file) is
reported as a warning and the part recomputed. The marker is written atomically after
the part's tables, so an interrupted part is redone; inside a part, the ensemble and MD
layers resume from their saved (and verified) realizations and stages. A folder holding
a run of another preset is refused (``run.json``); the run holds the folder's lock
(:func:`gnet._files.folder_lock`), so a second run on it is refused.

Choices where the paper or the brief leaves room
------------------------------------------------
* The ``quick`` preset keeps the paper's lattice height (Ly = 500, so that the layer
  groups 1-100, 201-300, 401-500 are the paper's), its small width 16 with the paper's
  50 elastic realizations but 20 iterated ones (the paper: 50), no Lx = 128, and MD
  packings of 256 discs (the paper: 1024) at the paper's 14 pressures, 6 with the
  linear law and 2 with the Hertz law. ``full`` uses the
  paper's sizes and counts (Lx = 16 and 128, 50 and 25 elastic realizations, 50 and 10
  iterated ones, 100 iterations, N = 1024). The paper does not say how many MD packings
  it averaged; ``full`` uses 4 linear and 2 Hertz packings.
* Correlations along the iteration are those of all rows (the paper's Eq.
  "correlation" sums over every layer); the P(F) matching uses the bottom layers
  401-500, as the paper's Fig. "iter_pFq_16c".
* Rattlers: the packing analysis's default, a disc with fewer than 3 force-bearing
  contacts, found iteratively. (Before the MD stages ended with a quench to the
  equilibrium of the normal forces, creeping packings held by kinetic friction lost
  every disc to that cascade below Π₀; quenched packings give the same rattlers with 2
  or 3.)
* The matching (L1 distance) and the fits are those of :mod:`gnet.analysis.compare`;
  the n = 0 network is placed at 100 Π₀ (the paper's pairing) in the comparison
  tables.
"""

from __future__ import annotations

import dataclasses
import functools
import json
import logging
import re
import time
from pathlib import Path

import numpy as np
import pandas as pd

from gnet import __version__, records
from gnet._files import (
    atomic_path,
    ensure_out_dir,
    folder_lock,
    interrupted,
    mark_progress,
    read_run_json,
    write_frame,
    write_text,
)
from gnet._validate import as_int, as_preset
from gnet.qmodel import GAUSSIAN_Q_WIDTH
from gnet.schema import conform

log = logging.getLogger(__name__)

__all__ = ["GAUSSIAN_Q_WIDTH", "MD_PROTOCOL_VERSION", "PARTS", "PRESETS", "Preset",
           "SEED_SET_STRIDE", "build_report", "counts_text", "load_tables", "md_folder",
           "md_realization", "part_versions", "qmodel_record", "run", "verdict_counts"]


@dataclasses.dataclass(frozen=True)
class Preset:
    """Sizes and counts of a run of the whole paper.

    Attributes
    ----------
    name : str
    ly : int
        Lattice rows (the paper: 500).
    elastic : tuple of (lx, realizations)
        Elastic ensembles per distribution (the paper: (16, 50), (128, 25)).
    qmodel : tuple of (lx, realizations)
        q-model ensembles (uniform and gaussian q).
    crossover : tuple of (lx, realizations)
        Iterated ensembles (the paper: (16, 50), (128, 10)); the first is the main one
        (figures, matching), the others keep only n = 0 and the last n.
    n_iter : int
        Last iteration (the paper: 100).
    hist_n : tuple of int
        Iterations whose P(F), P̃(q) are kept: the grid of the n ↔ Π matching.
    md_n : int
        Discs per packing (the paper: 1024; a perfect square).
    md_stages : tuple of float
        Pressures Π/Π₀.
    md_realizations : int
        Independent linear-law packings per pressure.
    hertz_realizations : int
        Hertz-law packings (0: not run).
    seed_sets : int
        1 or 2: independent seed sets of the lattice parts (elastic, q-model, crossover): set
        s > 0 uses the root seed ``seed + s * SEED_SET_STRIDE`` and stores its tables as
        ``seedset<s>_<name>``; the claims are evaluated on every set
        (:func:`gnet.claims.evaluate`), so that the report shows the seed-to-seed spread.
    """

    name: str
    ly: int
    elastic: tuple
    qmodel: tuple
    crossover: tuple
    n_iter: int
    hist_n: tuple
    md_n: int
    md_stages: tuple
    md_realizations: int
    hertz_realizations: int
    seed_sets: int = 1

    def to_dict(self) -> dict:
        return json.loads(json.dumps(dataclasses.asdict(self)))


_GRID = (0, 1, 2, 3, 5, 7, 10, 15, 20, 30, 50, 70, 100)
_PAPER_STAGES = (0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1, 2, 5, 10, 20, 35, 50, 100)

#: The presets of ``gnet paper``: ``quick`` (default, minutes), ``full`` (the paper's
#: sizes and counts) and ``tiny`` (seconds; for tests, hidden from the CLI help).
PRESETS = {
    "tiny": Preset("tiny", ly=30, elastic=((8, 3),), qmodel=((8, 3),), crossover=((8, 3),),
                   n_iter=10, hist_n=(0, 1, 2, 5, 10), md_n=64, md_stages=(1, 10),
                   md_realizations=1, hertz_realizations=0),
    "quick": Preset("quick", ly=500, elastic=((16, 50),), qmodel=((16, 50),),
                    crossover=((16, 20),), n_iter=100, hist_n=_GRID, md_n=256,
                    md_stages=_PAPER_STAGES, md_realizations=6, hertz_realizations=2),
    "full": Preset("full", ly=500, elastic=((16, 50), (128, 25)), qmodel=((16, 50), (128, 25)),
                   crossover=((16, 50), (128, 10)), n_iter=100, hist_n=_GRID, md_n=1024,
                   md_stages=_PAPER_STAGES, md_realizations=4, hertz_realizations=2,
                   seed_sets=2),
}

#: Offset between the root seeds of the lattice seed sets (see :class:`Preset`).
SEED_SET_STRIDE = 1_000_003

#: Layer groups whose per-realization histograms the lattice parts keep for the claims'
#: noise estimates (:mod:`gnet.claims.noise`).
COUNT_GROUPS = ("bulk", "bottom")

#: The computation parts, in order.
PARTS = ("elastic", "qmodel", "crossover", "md_linear", "md_hertz", "compare", "figures")

#: Version of the MD protocol of :func:`gnet.md.compress` whose stages the ``md_*`` parts
#: keep (gnet.md has no such constant of its own): part of their cache folder and key, so
#: that stages of an older protocol are never reused. 2: every stage ends with a FIRE
#: quench to the equilibrium of the normal forces (commit 389a305). 3: stage folders carry
#: the checksums of their tables in meta.json; realizations are saved as data-only records.
#: 4: the Π₀ stage is the Π₀ search's last rest state (``compress(pi0_stage="search")``).
MD_PROTOCOL_VERSION = 4

#: Version of the tables the parts of :func:`run` produce (part of the ``.done``
#: markers). 2: per-realization histogram counts, q-model moments and solved q-model
#: networks for the claims; the seed in every part's seeds. 3: tidy crossover tables
#: (``crossover_crossover`` without the wide C0_1, ... columns, the correlations in
#: ``crossover_correlation_values``; no ``crossover_groups``) and
#: ``compare_correlations`` without ``name``: finished parts of version 2 are recomputed
#: (from their realization caches, which stay valid), never read in the old layout.
PAPER_TABLES_VERSION = 3


def md_folder(cache, law: str, seed: int = 0) -> Path:
    """The folder under ``cache`` holding the MD stages of ``law`` for the root ``seed``
    (realizationKKK/): two seeds never share stages."""
    return Path(cache) / f"md_{law}_v{MD_PROTOCOL_VERSION}_seed{seed}"


def part_versions() -> dict:
    """The code versions a finished part depends on, written into its ``.done`` marker; a
    marker with other versions is not a finished part (it is recomputed, from the caches
    that are still valid)."""
    from gnet import lattice, qmodel
    from gnet.analysis.tables import RECORD_VERSION
    from gnet.crossover import RECORD_VERSION as CROSSOVER_VERSION

    return {"record": RECORD_VERSION, "lattice": lattice.SOLVE_VERSION, "qmodel": qmodel.VERSION,
            "crossover": CROSSOVER_VERSION, "md_protocol": MD_PROTOCOL_VERSION,
            "paper_tables": PAPER_TABLES_VERSION}


def _is_done(out, part: str) -> bool:
    done = Path(out) / "parts" / f"{part}.done"
    if not done.is_file():
        return False
    try:
        marker = json.loads(done.read_text())
    except json.JSONDecodeError:
        return False
    return marker.get("versions") == part_versions()


def _part_path(out, part: str) -> Path:
    return Path(out) / "parts" / f"{part}{records.SUFFIX}"


def _part_key(part: str) -> dict:
    return {"part": part, "versions": part_versions()}


def _load_part(out, part: str) -> dict | None:
    """The tables of a finished ``part`` (done marker with the current versions and a
    record that passes :func:`gnet.records.read_record`), or None (then it is computed)."""
    if not _is_done(out, part):
        return None
    ok, tables = records.read_checked(_part_path(out, part), _part_key(part), what="gnet paper")
    return tables if ok else None


def _save_part(out, part: str, tables: dict) -> None:
    records.write_record(_part_path(out, part), tables, _part_key(part))


# ---------------------------------------------------------------------- tasks
def qmodel_record(ss, index: int = 0, *, lx: int, ly: int, q_dist: str,
                  q_width: float = 0.25) -> dict:
    """One q-model lattice (:func:`gnet.qmodel.propagate`, q drawn from ``ss``) as a
    :func:`gnet.analysis.tables.lattice_record` (the :func:`gnet.ensemble.run` task)."""
    from gnet import qmodel
    from gnet.analysis.tables import lattice_record

    return lattice_record(qmodel.propagate(lx, ly, dist=q_dist, q_width=q_width, seed=ss))


def md_realization(ss, index: int = 0, *, out: str, n: int, law: str, stages,
                   mu: float | None = None, protocol: str | None = None) -> list[str]:
    """One staged MD run (:func:`gnet.md.compress`, radii from ``ss``) saved under
    ``out/realizationKKK``; returns the stage folders relative to ``out`` (the
    :func:`gnet.ensemble.run` task of ``gnet paper`` and ``gnet study``). Finished stages
    already on disk are read, not simulated again.

    ``mu`` (friction coefficient) and ``protocol`` (``"quench"``: gnet's rest, the
    paper's kinetic criterion then the FIRE quench; ``"kinetic"``: the kinetic criterion
    alone) default to :class:`gnet.md.MDParams` and :class:`gnet.md.RestCriterion`."""
    from gnet.md import MDParams, RestCriterion, compress
    from gnet.md.protocol import stage_name

    rel = f"realization{index:03d}"
    params = None if mu is None else MDParams(law=law, mu=mu)
    criterion = None if protocol is None else RestCriterion(quench=protocol == "quench")
    packs = compress(n, law=law, seed=ss, stages=tuple(stages), params=params,
                     criterion=criterion, out=Path(out) / rel, progress=False)
    return [f"{rel}/{stage_name(p.meta['stage'], p.meta['pressure_ratio'])}" for p in packs]


# ---------------------------------------------------------------------- parts
@dataclasses.dataclass
class _Context:
    out: Path
    preset: Preset
    workers: int
    progress: bool
    tables: dict
    seed: int = 0

    @property
    def cache(self) -> Path:
        return self.out / "cache"


def _with(df: pd.DataFrame, **cols) -> pd.DataFrame:
    df = df.copy()
    for i, (k, v) in enumerate(cols.items()):
        df.insert(i, k, v)
    return df


def _stack(per_key: list[tuple[dict, dict]]) -> dict:
    """{name: concat of the tables of every (columns, tables) pair, with the columns}."""
    out: dict = {}
    for cols, tables in per_key:
        for name, df in tables.items():
            out.setdefault(name, []).append(_with(df, **cols))
    return {name: pd.concat(frames, ignore_index=True) for name, frames in out.items()}


def _counts(fields_by_key: list[tuple[dict, list]], ly: int) -> pd.DataFrame:
    """Per-realization histogram counts (:func:`gnet.claims.noise.realization_counts`) of
    F and q in the :data:`COUNT_GROUPS` of every ensemble: ``fields_by_key`` holds
    (label columns, [(F, q) per realization])."""
    from gnet.analysis.histograms import layer_groups
    from gnet.analysis.statistics import realization_counts

    groups = layer_groups(ly)
    frames = []
    for labels, fields in fields_by_key:
        for g in COUNT_GROUPS:
            for i, quantity in enumerate(("F", "q")):
                frames.append(realization_counts([f[i] for f in fields], quantity, groups[g],
                                                 **labels, group=g))
    return pd.concat(frames, ignore_index=True)


def _lattice_seed(ctx: _Context, seed_set: int) -> int:
    return ctx.seed + seed_set * SEED_SET_STRIDE


def _per_seed_set(ctx: _Context, compute) -> dict:
    """The tables of ``compute(ctx, seed)`` for every seed set of the preset; set s > 0
    under ``seedset<s>_<name>``."""
    out = {}
    for s in range(ctx.preset.seed_sets):
        tables = compute(ctx, _lattice_seed(ctx, s))
        out.update({(f"seedset{s}_{k}" if s else k): v for k, v in tables.items()})
    return out


def _elastic(ctx: _Context, seed: int) -> dict:
    from gnet import ensemble, lattice
    from gnet.analysis.tables import concat_tables, lattice_tables
    from gnet.elastic import elastic_key, elastic_record, elastic_seed

    p = ctx.preset
    per, fields = [], []
    for lx, r in p.elastic:
        by_dist = {}
        for dist in lattice.DISTRIBUTIONS:
            task = functools.partial(elastic_record, lx=lx, ly=p.ly, dist=dist)
            recs = ensemble.run(task, r, seed=elastic_seed(seed, dist), workers=ctx.workers,
                                out=ctx.cache, key=elastic_key(lx, p.ly, dist),
                                progress=ctx.progress, desc=f"elastic {dist} {lx}x{p.ly}")
            by_dist[dist] = lattice_tables(recs)
            fields.append(({"lx": lx, "dist": dist}, [(x["F"], x["q"]) for x in recs]))
        per.append(({"lx": lx}, concat_tables(by_dist)))
    out = {f"elastic_{k}": v for k, v in _stack(per).items()}
    out["elastic_realization_counts"] = _counts(fields, p.ly)
    return out


def _part_elastic(ctx: _Context) -> dict:
    return _per_seed_set(ctx, _elastic)


def _solved_qmodel(recs) -> pd.DataFrame:
    """The q-model as an elastic network: springs k = qF/ΔY, (1 − q)F/ΔY
    (:func:`gnet.qmodel.spring_constants`) solved by :func:`gnet.laplacian.solve` with the
    top row at (Ly − 1)ΔY and the bottom row at 0; δS_N of the solved displacements and
    the largest |solved − q-model| link force, per realization (paper Eq. "q_Rvals")."""
    from gnet import laplacian, qmodel
    from gnet.analysis.summary import strain_deviation

    rows = []
    for r, rec in enumerate(recs):
        F, q = rec["F"], rec["q"][:-1]
        kl, kr = qmodel.spring_constants(q, F)
        net = qmodel.as_network(q, F)
        net = net.replace(stiffness=np.stack([kl, kr], axis=-1).ravel())
        ly = F.shape[0]
        top, bottom = np.flatnonzero(net.row == 0), np.flatnonzero(net.row == ly - 1)
        fixed = (np.concatenate([top, bottom]),
                 np.concatenate([np.full(top.size, ly - 1.0), np.zeros(bottom.size)]))
        solved = laplacian.solve(net, fixed)
        rows.append({"realization": r, "dS_N": strain_deviation(solved),
                     "df_max": float(np.abs(solved.force - qmodel.link_forces(q, F)).max())})
    return pd.DataFrame(rows)


def _moments(fields_by_key, ly: int) -> pd.DataFrame:
    """Mean and variance of F per realization and layer group (exact, unbinned)."""
    from gnet.analysis.histograms import layer_groups

    rows = []
    for labels, fields in fields_by_key:
        for g, (a, b) in layer_groups(ly).items():
            for r, (F, _) in enumerate(fields):
                v = F[a:b].ravel()
                rows.append({**labels, "group": g, "realization": r, "mean_F": float(v.mean()),
                             "var_F": float(v.var())})
    return pd.DataFrame(rows)


def _qmodel(ctx: _Context, seed: int) -> dict:
    from gnet import ensemble, qmodel
    from gnet.analysis.tables import RECORD_VERSION, lattice_tables

    p = ctx.preset
    per, fields = [], []
    for lx, r in p.qmodel:
        for q_dist in ("uniform", "gaussian"):
            task = functools.partial(qmodel_record, lx=lx, ly=p.ly, q_dist=q_dist,
                                     q_width=GAUSSIAN_Q_WIDTH)
            key = {"model": "gnet.qmodel.propagate", "lx": lx, "ly": p.ly, "q_dist": q_dist,
                   "q_width": GAUSSIAN_Q_WIDTH, "qmodel": qmodel.VERSION,
                   "record": RECORD_VERSION}
            recs = ensemble.run(task, r, seed=[seed, 101, qmodel.Q_DISTRIBUTIONS.index(q_dist)],
                                workers=ctx.workers, out=ctx.cache, key=key,
                                progress=ctx.progress, desc=f"q-model {q_dist} {lx}x{p.ly}")
            t = lattice_tables(recs)
            t["compare"] = qmodel.compare_density(t["histogram_F"]) if q_dist == "uniform" \
                else pd.DataFrame()
            t["solved"] = _solved_qmodel(recs[:5]) if q_dist == "uniform" else pd.DataFrame()
            per.append(({"lx": lx, "q_dist": q_dist}, {k: v for k, v in t.items() if not v.empty}))
            fields.append(({"lx": lx, "q_dist": q_dist}, [(x["F"], x["q"]) for x in recs]))
    out = {f"qmodel_{k}": v for k, v in _stack(per).items()}
    out["qmodel_realization_counts"] = _counts(fields, p.ly)
    out["qmodel_moments"] = _moments(fields, p.ly)
    return out


def _part_qmodel(ctx: _Context) -> dict:
    return _per_seed_set(ctx, _qmodel)


def _crossover(ctx: _Context, seed: int) -> dict:
    from gnet import crossover, ensemble
    from gnet.crossover import cache_key

    p = ctx.preset
    per, fields = [], []
    for index, (lx, r) in enumerate(p.crossover):
        hist_n = p.hist_n if index == 0 else (0, p.n_iter)
        # the key of `gnet crossover`, with the part's own root [seed, 103] (the root 0
        # would equal the elastic uniform-kinv root [0, 0] for SeedSequence)
        params = cache_key(lx, p.ly, p.n_iter, top="sent", elastic_n=0, tensile="floor",
                           hist_n=hist_n, method="auto")
        task = functools.partial(crossover.realization, lx=lx, ly=p.ly, n_iter=p.n_iter,
                                 top="sent", elastic_n=0, tensile="floor", hist_n=hist_n,
                                 method="auto", progress=False)
        res = ensemble.run(task, r, seed=[seed, 103], workers=ctx.workers, out=ctx.cache,
                           key=params, progress=ctx.progress, desc=f"crossover {lx}x{p.ly}")
        tabs = crossover.ensemble_tables(res)
        per.append(({"lx": lx}, {k: v for k, v in tabs.items() if not v.empty}))
        for n in hist_n:
            fields.append(({"lx": lx, "n": int(n)},
                           [(x["fields"][n]["F"], x["fields"][n]["q"]) for x in res
                            if n in x["fields"]]))
        del res
    out = {f"crossover_{k}": v for k, v in _stack(per).items()}
    out["crossover_realization_counts"] = _counts(fields, p.ly)
    return out


def _part_crossover(ctx: _Context) -> dict:
    return _per_seed_set(ctx, _crossover)


def _md_part(ctx: _Context, law: str, m: int) -> dict:
    from gnet import ensemble
    from gnet.analysis.packing import packing_tables
    from gnet.md import Packing

    p = ctx.preset
    if m == 0:
        return {}
    from gnet.md import MDParams, RestCriterion

    folder = md_folder(ctx.cache, law, ctx.seed)
    task = functools.partial(md_realization, out=str(folder), n=p.md_n, law=law,
                             stages=p.md_stages)
    key = {"model": "gnet.md.compress", "n": p.md_n, "law": law, "stages": list(p.md_stages),
           "protocol": MD_PROTOCOL_VERSION, "params": MDParams(law=law).to_dict(),
           "criterion": RestCriterion().to_dict()}
    runs = ensemble.run(task, m, seed=[ctx.seed, 102, ("linear", "hertz").index(law)],
                        workers=ctx.workers,
                        out=folder, key=key, progress=ctx.progress, desc=f"MD {law} N={p.md_n}")
    nets, ratios, labels, summaries = [], [], [], []
    for stages in runs:
        for rel in stages:
            pk = Packing.read(folder / rel)
            nets.append(pk.to_network())
            ratios.append(float(pk.meta["pressure_ratio"]))
            labels.append(rel)
            summaries.append({"packing": rel, "Pi": ratios[-1], **pk.summary()})
    tabs = packing_tables(nets, pressures=ratios, labels=labels)
    tabs["stages"] = pd.DataFrame(summaries)
    return {f"md_{law}_{k}": _with(v, law=law) for k, v in tabs.items()}


def _part_md_linear(ctx: _Context) -> dict:
    return _md_part(ctx, "linear", ctx.preset.md_realizations)


def _part_md_hertz(ctx: _Context) -> dict:
    return _md_part(ctx, "hertz", ctx.preset.hertz_realizations)


def _failed(step: str, exc: Exception) -> pd.DataFrame:
    log.warning("compare: %s failed: %s", step, exc)
    return pd.DataFrame({"step": [step], "error": [str(exc)]})


def _part_compare(ctx: _Context) -> dict:
    """The comparison of Sec. V; a step that cannot be made (e.g. too few pressures in a
    tiny run) becomes a one-row table ``compare_<step>_failed`` saying why."""
    from gnet.analysis import compare

    t = ctx.tables
    lx0 = ctx.preset.crossover[0][0]
    hN = t["crossover_histogram_F"]
    hN = compare.pad_histograms(hN[(hN["lx"] == lx0) & (hN["group"] == "bottom")], "n")
    hM = compare.pad_histograms(t["md_linear_histogram_F"], "Pi")
    cx = t["crossover_crossover"]
    cx = cx[cx["lx"] == lx0].drop(columns=["lx"])
    cv = t["crossover_correlation_values"]
    cv = cv[(cv["lx"] == lx0) & (cv["group"] == "all")].drop(columns=["lx"])
    pk = t["md_linear_packings"].drop(columns=["law"])
    mc = pd.concat([t["md_linear_correlation_F"], t["md_linear_correlation_q"]],
                   ignore_index=True).drop(columns=["law"])
    out: dict = {}

    def attempt(step, fn):
        try:
            return fn()
        except ValueError as exc:
            out[f"compare_{step}_failed"] = _failed(step, exc)
            return None

    match = attempt("match", lambda: compare.match_iterations(hN, hM, align=True))
    mapping = None
    if match is not None:
        out["compare_distances"] = match.distances
        out["compare_best"] = match.best
        mapping = attempt("mapping", lambda: compare.fit_pressure_mapping(match.best))
        if mapping is not None:
            out["compare_mapping"] = mapping
        s = attempt("scale", lambda: compare.scale_deviation(cx, pk, match.best))
        if s is not None:
            out["compare_scale"] = s
    paper_pair = pd.DataFrame({"Pi": [10.0], "n": [10]})
    s_paper = attempt("scale_paper", lambda: compare.scale_deviation(cx, pk, paper_pair))
    if s_paper is not None:
        out["compare_scale_paper"] = s_paper
    c_used = mapping if mapping is not None else 100.0
    corr = attempt("correlations", lambda: compare.correlation_comparison(
        cv, mc, c_used, n0_pressure=100.0))
    if corr is not None:
        out["compare_correlations"] = corr
    s_val = None
    if s_paper is not None:
        s_val = float(s_paper.loc[s_paper["scope"] == "all pairs", "s"].iloc[0])
    if s_val is not None:
        dev = attempt("deviation", lambda: compare.deviation_comparison(
            cx, pk, c_used, s_val, n0_pressure=100.0))
        if dev is not None:
            out["compare_deviation"] = dev
    return out


def _md_packings_at(cache: Path, law: str, ratios, seed: int = 0) -> dict:
    """{Π/Π0: Packing} of the first MD realization of ``law`` (run seed ``seed``) at the
    stages ``ratios`` that exist in ``cache`` (for Fig. "md_sample")."""
    from gnet.md import Packing

    folder = md_folder(cache, law, seed) / "realization000"
    found = {}
    for r in ratios:
        hits = sorted(folder.glob(f"stage*_x{r:g}"))
        if hits and (hits[0] / "meta.json").is_file():
            found[r] = Packing.read(hits[0])
    return found


def _part_figures(ctx: _Context) -> dict:
    from gnet.plots import paper as plots

    files = plots.paper_figures(ctx.tables, ctx.preset, ctx.out / "figures",
                                _md_packings_at(ctx.cache, "linear", (0.1, 1, 10, 50),
                                                ctx.seed),
                                progress=ctx.progress)
    return {"figures": pd.DataFrame(files)}


_PART_FUNCTIONS = {"elastic": _part_elastic, "qmodel": _part_qmodel,
                   "crossover": _part_crossover, "md_linear": _part_md_linear,
                   "md_hertz": _part_md_hertz, "compare": _part_compare,
                   "figures": _part_figures}


# ---------------------------------------------------------------------- driver
def _pyarrow() -> bool:
    try:
        import pyarrow  # noqa: F401
    except ImportError:
        return False
    return True


def _write_tables(tables: dict, folder: Path) -> list[str]:
    parquet = _pyarrow()
    written = []
    for name, df in tables.items():
        # a further seed set's tables (seedset<s>_<name>) have the columns of <name>'s
        flat = conform(f"paper/tables/{re.sub(r'^seedset[0-9]+_', '', name)}.csv", df).copy()
        flat.attrs = {}
        write_frame(flat, folder / f"{name}.csv")
        written.append(f"{name}.csv")
        if parquet:
            with atomic_path(folder / f"{name}.parquet") as tmp:
                flat.to_parquet(tmp, index=False)
            written.append(f"{name}.parquet")
    return written


def _check_run(out: Path, preset: Preset, seed: int) -> dict:
    info = read_run_json(out / "run.json")
    if info is not None:
        if info.get("preset") != preset.to_dict():
            raise ValueError(f"out: {str(out)!r} holds a run of the preset "
                             f"{info.get('preset', {}).get('name')!r} with other settings; "
                             f"use another --out folder for --{preset.name}")
        if info.get("seed", 0) != seed:
            raise ValueError(f"out: {str(out)!r} holds a run with --seed {info.get('seed', 0)}; "
                             f"use another --out folder for --seed {seed} (two seeds never "
                             "share a folder or its caches)")
        return info
    return {"preset": preset.to_dict(), "seed": seed, "gnet": __version__, "parts": {}}


def load_tables(out) -> dict[str, pd.DataFrame]:
    """The tables of every finished part of the run in ``out`` (from ``parts/*.npz``; a
    part whose record fails its checks is left out, with a warning)."""
    tables = {}
    for part in PARTS:
        loaded = _load_part(out, part)
        if loaded is not None:
            tables.update(loaded)
    return tables


def _one_writer(run):
    """Run ``run(out, ...)`` holding the lock of ``out`` (one writer per folder); on an
    interruption, note how many of the chosen parts are finished (saved)."""
    @functools.wraps(run)
    def locked(out, *args, **kwargs):
        with folder_lock(out):
            try:
                return run(out, *args, **kwargs)
            except BaseException as exc:
                if interrupted(exc):
                    chosen = [p for p in (kwargs.get("parts") or PARTS) if p in PARTS]
                    mark_progress(exc, sum(_is_done(out, p) for p in chosen), len(chosen),
                                  "parts")
                raise
    return locked


@_one_writer
def run(out, preset: str = "quick", *, seed: int = 0, workers: int = 1,
        progress: bool = True, parts=None) -> dict:
    """Run every computation of the paper for ``preset`` into ``out`` and write the report.

    Parameters
    ----------
    out : path
        Output folder (created; a rerun resumes, see the module docstring).
    preset : {"quick", "full", "tiny"} or Preset
    seed : int
        Root seed (>= 0, default 0). It enters the seeds of every part (elastic:
        ``SeedSequence([seed, i])`` per distribution i; q-model ``[seed, 101, ·]``; MD
        ``[seed, 102, ·]``; crossover ``[seed, 103]``) and so the keys of every saved
        realization; a folder holds the run of one seed only.
    workers : int
        Local worker processes for the ensembles and MD realizations (>= 1).
    progress : bool
        tqdm bars (parts, realizations, MD stages).
    parts : sequence of str, optional
        Only these parts (default :data:`PARTS`; parts they need must be done already).

    Returns
    -------
    dict
        ``tables`` (name -> DataFrame), ``claims`` (the claims table), ``seconds`` (per
        part, 0 for parts loaded from an earlier run), ``report`` (path of report.md),
        ``resumed`` (the parts loaded rather than computed).
    """
    from tqdm.auto import tqdm

    preset = as_preset(preset, PRESETS, Preset)
    if preset.seed_sets not in (1, 2):  # claims.csv has the columns of one further set
        raise ValueError(f"preset: seed_sets must be 1 or 2, got {preset.seed_sets!r}")
    workers = as_int("workers", workers, minimum=1)
    seed = as_int("seed", seed, minimum=0)
    chosen = list(PARTS) if parts is None else list(parts)
    unknown = [p for p in chosen if p not in PARTS]
    if unknown:
        raise ValueError(f"parts: unknown part(s) {unknown}; choose from {list(PARTS)}")
    out = ensure_out_dir(out)
    info = _check_run(out, preset, seed)
    write_text(out / "run.json", json.dumps(info, indent=2))
    loaded = {p: t for p in PARTS if (t := _load_part(out, p)) is not None}
    ctx = _Context(out=out, preset=preset, workers=workers, progress=progress,
                   tables={k: v for t in loaded.values() for k, v in t.items()}, seed=seed)
    seconds, resumed = {}, []
    bar = tqdm(chosen, desc="gnet paper", unit="part", disable=not progress)
    for part in bar:
        bar.set_postfix_str(part)
        done = out / "parts" / f"{part}.done"
        if part in loaded:
            resumed.append(part)
            seconds[part] = 0.0
            continue
        t0 = time.perf_counter()
        tables = _PART_FUNCTIONS[part](ctx)
        seconds[part] = round(time.perf_counter() - t0, 2)
        _save_part(out, part, tables)
        if part != "figures":
            _write_tables(tables, out / "tables")
        ctx.tables.update(tables)
        info["parts"][part] = {"seconds": seconds[part], "tables": sorted(tables)}
        write_text(out / "run.json", json.dumps(info, indent=2))
        write_text(done, json.dumps({"part": part, "seconds": seconds[part],
                                     "versions": part_versions()}))
    bar.close()
    info["total_seconds"] = round(sum(v["seconds"] for v in info["parts"].values()), 2)
    write_text(out / "run.json", json.dumps(info, indent=2))
    claims, report = build_report(out, ctx.tables, preset, info)
    return {"tables": ctx.tables, "claims": claims, "seconds": seconds, "report": report,
            "resumed": resumed}


# ---------------------------------------------------------------------- report
def _md_cell(text) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def verdict_counts(table: pd.DataFrame) -> dict:
    """Counts of the verdicts of the result rows and of the input rows of a claims table
    (:func:`gnet.claims.evaluate`): ``{"results": {verdict: n}, "inputs": {verdict: n}}``."""
    res = table[table["table"] == "result"]["verdict"].value_counts()
    inp = table[table["table"] == "input"]["verdict"].value_counts()
    from gnet.claims import VERDICTS

    return {"results": {v: int(res.get(v, 0)) for v in VERDICTS},
            "inputs": {k: int(v) for k, v in inp.items()}}


def counts_text(counts: dict) -> str:
    """One line: the result verdicts (the headline) and the input rows."""
    r = counts["results"]
    n = sum(r.values())
    inputs = ", ".join(f"{v} {k}" for k, v in counts["inputs"].items())
    return (f"{n} results: {r['agrees']} agree, {r['inconclusive']} inconclusive, "
            f"{r['disagrees']} disagree, {r['not comparable']} not comparable "
            f"(inputs and set-up, not counted: {inputs})")


def build_report(out, tables: dict, preset: Preset, info: dict) -> tuple[pd.DataFrame, Path]:
    """Evaluate every claim of :mod:`gnet.claims`, write ``claims.csv`` and ``report.md``
    into ``out``; returns the claims table and the report's path.

    ``report.md`` holds the headline (verdict counts of the results only), the rule, the
    results table, the table of inputs and set-up (used / reduced in this preset / fixed
    by calibration), then the figures. Every row shows its notes, including what was
    checked."""
    from gnet import claims as claims_mod

    out = Path(out)
    table = claims_mod.evaluate(tables, preset)
    write_frame(conform("paper/claims.csv", table), out / "claims.csv")
    counts = verdict_counts(table)
    set_cols = [c for c in table.columns if c.startswith("verdict_set")]
    seed = info.get("seed", 0)
    lines = [
        f"# gnet paper report: Nguyen & Coppersmith (2000), preset `{preset.name}`, "
        f"seed {seed}",
        "",
        f"gnet {info.get('gnet', __version__)}; computation time "
        f"{info.get('total_seconds', float('nan')):.0f} s "
        "(sum of the parts, as first computed; see run.json).",
        "",
        "Preset: " + ", ".join(f"{k} = {v}" for k, v in preset.to_dict().items()
                               if k != "name"),
        "",
        f"Verdicts: {counts_text(counts)}.",
        "",
        claims_mod.RULE,
        "",
    ]
    if set_cols:
        lines += [f"The lattice parts were run for {len(set_cols) + 1} independent seed sets "
                  f"(root seeds {seed} + s x {SEED_SET_STRIDE}); every result is evaluated on "
                  "each, and a result whose verdict differs between sets is inconclusive. "
                  "MD and Sec. V rows use set 0 (their crossover-based rows are re-evaluated).",
                  ""]
    head = ["id", "where", "statement", "paper", "gnet", "verdict"] + set_cols + \
        ["how gnet measures it / notes"]
    cols = ["id", "where", "statement", "paper", "gnet", "verdict"] + set_cols + ["notes"]
    for title, which, h, cc in (
            ("## Results", "result", head, cols),
            ("## Inputs and set-up (not results: used, reduced in this preset, or fixed by "
             "calibration)", "input", [x for x in head if not x.startswith("verdict_set")],
             [x for x in cols if not x.startswith("verdict_set")])):
        lines += [title, "", "| " + " | ".join(h) + " |", "|" + "---|" * len(h)]
        for _, r in table[table["table"] == which].iterrows():
            lines.append("| " + " | ".join(_md_cell(r[c]) for c in cc) + " |")
        lines.append("")
    figs = tables.get("figures")
    lines += ["## Figures", ""]
    if figs is not None and not figs.empty:
        for _, f in figs.iterrows():
            lines += [f"### {f['label']}: {f['title']}", "",
                      f"![{f['label']}](figures/{f['name']}.png) "
                      f"([PDF](figures/{f['name']}.pdf))", ""]
    lines += ["Fig. \"lattice\" (the diamond network) is a schematic without data; "
              "it is not drawn.", ""]
    path = write_text(out / "report.md", "\n".join(lines))
    return table, path

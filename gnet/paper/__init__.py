"""The whole paper, end to end: every computation of Nguyen & Coppersmith (2000) into one
folder, the figures, and a report of every quantitative statement against gnet.

:func:`run` computes, for a :class:`Preset` (``tiny``, ``quick``, ``full``), the parts

* ``elastic``: elastic lattices for the four spring-constant distributions
  (:func:`gnet.elastic.elastic_realizations`, the ensembles of
  :func:`gnet.elastic.elastic_tables`, and their
  :func:`gnet.analysis.tables.lattice_tables`; Sec. IV.A.2, Figs. "scalar_*");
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
the claims derive their noise levels and fit errors from them (:mod:`gnet.analysis.statistics`).

Seeds: ``seed`` (``gnet paper --seed S``, default 0) is the root of every part's seeds
(the streams ``elastic``, ``qmodel``, ``md`` and ``crossover`` of :mod:`gnet.seeds`) and
is recorded in ``run.json``; a folder holds one seed. A preset with ``seed_sets`` = 2
(``full``) runs the lattice parts for a second independent root
(:func:`gnet.seeds.seed_set_root`) and the report evaluates every result on both.

Modules: :mod:`~gnet.paper.presets` (:class:`Preset`, :data:`PRESETS`),
:mod:`~gnet.paper.parts` (the seven parts, their tasks and keys),
:mod:`~gnet.paper.resume` (versions, part records and markers, ``run.json``),
:mod:`~gnet.paper.report` (``claims.csv``, ``report.md``); this module runs them.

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
  contacts, found iteratively. (Packings still creeping, held by kinetic friction,
  without the quench to the equilibrium of the normal forces, lose every disc to that
  cascade below Π₀; the quenched packings of the MD stages give the same rattlers with
  2 or 3.)
* The matching (L1 distance) and the fits are those of :mod:`gnet.analysis.compare`;
  the n = 0 network is placed at 100 Π₀ (the paper's pairing) in the comparison
  tables.
"""

from __future__ import annotations

import json
import re
import shlex
import time
from pathlib import Path

import pandas as pd

from gnet._files import (
    COMMAND,
    atomic_path,
    ensure_out_dir,
    one_writer,
    write_frame,
    write_text,
)
from gnet._validate import as_int, as_preset
from gnet.ensemble import WorkerDied
from gnet.paper.parts import (
    GAUSSIAN_Q_WIDTH,
    PART_FUNCTIONS,
    PARTS,
    Context,
)
from gnet.paper.presets import PRESETS, Preset
from gnet.paper.report import build_report, counts_text, verdict_counts
from gnet.paper.resume import (
    VERSION,
    check_run,
    done_path,
    is_done,
    load_part,
    md_folder,
    part_versions,
    save_part,
)
from gnet.schema import conform
from gnet.seeds import SEED_SET_STRIDE

__all__ = ["GAUSSIAN_Q_WIDTH", "PARTS", "PART_FUNCTIONS", "PRESETS", "Preset",
           "SEED_SET_STRIDE", "VERSION", "build_report", "counts_text", "load_tables",
           "md_folder", "part_versions", "run", "verdict_counts",
           "write_tables"]


# ---------------------------------------------------------------------- driver
def _pyarrow() -> bool:
    try:
        import pyarrow  # noqa: F401
    except ImportError:
        return False
    return True


def write_tables(tables: dict, folder: Path) -> list[str]:
    """Write every table into ``folder`` as ``<name>.csv`` (in the column schema of
    :mod:`gnet.schema`) and ``<name>.parquet`` when pyarrow is importable; returns the
    file names."""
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


def load_tables(out) -> dict[str, pd.DataFrame]:
    """The tables of every finished part of the run in ``out`` (from ``parts/*.npz``; a
    part whose record fails its checks is left out, with a warning)."""
    tables = {}
    for part in PARTS:
        loaded = load_part(out, part)
        if loaded is not None:
            tables.update(loaded)
    return tables


def _compute(part: str, ctx: Context) -> dict:
    """The tables of ``part``; a worker process that dies in it
    (:class:`gnet.ensemble.WorkerDied`) is reported with the part's name and the command
    that resumes (the parts done and the realizations finished are saved)."""
    try:
        return PART_FUNCTIONS[part](ctx)
    except WorkerDied as exc:
        args = COMMAND.get()
        again = (f"rerun {shlex.join(['gnet', *args])} to resume" if args is not None else
                 "call gnet.paper.run again with the same out to resume")
        raise WorkerDied(f"part {part}: {exc} (the finished parts and realizations are "
                         f"kept: {again})") from None


def _parts_done(out, args, kwargs) -> tuple[int, int]:
    """(finished, chosen) parts of a run into ``out``, for the note of an interruption."""
    chosen = [p for p in (kwargs.get("parts") or PARTS) if p in PARTS]
    return sum(is_done(out, p) for p in chosen), len(chosen)


@one_writer("parts", _parts_done)
def run(out, preset: str = "quick", *, seed: int = 0, workers: int = 1,
        progress: bool = True, parts=None) -> dict:
    """Run every computation of the paper for ``preset`` into ``out`` and write the report.

    Parameters
    ----------
    out : path
        Output folder (created; a rerun resumes, see the module docstring).
    preset : {"quick", "full", "tiny"} or Preset
    seed : int
        Root seed (>= 0, default 0). It enters the seeds of every part (the streams
        ``elastic``, ``qmodel``, ``md`` and ``crossover`` of :mod:`gnet.seeds`) and so the
        keys of every saved realization; a folder holds the run of one seed only.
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
    if not isinstance(preset.seed_sets, int) or preset.seed_sets < 1:
        raise ValueError(f"preset: seed_sets must be an integer >= 1, got {preset.seed_sets!r}")
    workers = as_int("workers", workers, minimum=1)
    seed = as_int("seed", seed, minimum=0)
    chosen = list(PARTS) if parts is None else list(parts)
    unknown = [p for p in chosen if p not in PARTS]
    if unknown:
        raise ValueError(f"parts: unknown part(s) {unknown}; choose from {list(PARTS)}")
    out = ensure_out_dir(out)
    info = check_run(out, preset, seed)
    write_text(out / "run.json", json.dumps(info, indent=2))
    loaded = {p: t for p in PARTS if (t := load_part(out, p)) is not None}
    ctx = Context(out=out, preset=preset, workers=workers, progress=progress,
                  tables={k: v for t in loaded.values() for k, v in t.items()}, seed=seed)
    seconds, resumed = {}, []
    bar = tqdm(chosen, desc="gnet paper", unit="part", disable=not progress)
    for part in bar:
        bar.set_postfix_str(part)
        done = done_path(out, part)
        if part in loaded:
            resumed.append(part)
            seconds[part] = 0.0
            continue
        t0 = time.perf_counter()
        tables = _compute(part, ctx)
        seconds[part] = round(time.perf_counter() - t0, 2)
        save_part(out, part, tables)
        if part != "figures":
            write_tables(tables, out / "tables")
        ctx.tables.update(tables)
        info["parts"][part] = {"seconds": seconds[part], "tables": sorted(tables)}
        write_text(out / "run.json", json.dumps(info, indent=2))
        write_text(done, json.dumps({"part": part, "seconds": seconds[part],
                                     "versions": part_versions(part)}))
    bar.close()
    info["total_seconds"] = round(sum(v["seconds"] for v in info["parts"].values()), 2)
    write_text(out / "run.json", json.dumps(info, indent=2))
    claims, report = build_report(out, ctx.tables, preset, info)
    return {"tables": ctx.tables, "claims": claims, "seconds": seconds, "report": report,
            "resumed": resumed}

"""Robustness studies of the paper's results: ``npi``, what the n ↔ Π result depends on.

The paper's central result (Sec. V) pairs every MD pressure Π with the iteration n of
the scalar network whose P(F) has the same form, and summarizes the pairs by Eq.
"scale", Π_eq(n)/Π₀ = c/n with c = 100, and by the factor s = δS_MD/δS_N = 0.030 at
n = 10 ↔ 10 Π₀. :func:`npi` recomputes c and s for *variants* of the MD packings that
vary one choice at a time from a baseline, against one network ensemble shared by all
variants, so that a change of c or s is the effect of the factor the variant names.

Factors (``Variant`` fields):

* ``n_packings``: independent packings per pressure (the realizations of one MD
  configuration are nested: the variant with 8 packings uses those of the variant
  with 4 plus four more);
* ``N``: discs per packing;
* ``mu``: the kinetic friction coefficient μ (:class:`gnet.md.MDParams`);
* ``protocol``: ``"quench"`` (gnet's rest: the paper's kinetic criterion, then the
  FIRE quench to the equilibrium of the normal forces) or ``"kinetic"`` (the paper's
  kinetic criterion alone, ``RestCriterion(quench=False)``), see :mod:`gnet.md.protocol`;
* ``law``: ``"linear"`` or ``"hertz"``.

Every variant is computed the same way, by the library calls of ``gnet paper``'s
comparison part (:mod:`gnet.analysis.compare`):

1. packings: :func:`gnet.md.compress` at the preset's pressures, radii from the seed
   child ``index`` of ``SeedSequence([seed, 1])`` (the stream ``study_packings`` of
   :mod:`gnet.seeds`) for packing ``index``: every MD
   configuration uses the same radii (common random numbers), so that two variants
   differ by their factor, not by their samples;
2. P(F) and δS_MD of every packing by :func:`gnet.analysis.packing.packing_tables`;
3. ``match_iterations(network P(F) of the bottom layers 401-500, MD P(F), align=True)``
   (the network histograms padded to the packings' bins as in ``gnet paper``);
4. ``c`` and ``c_err``: :func:`~gnet.analysis.compare.fit_pressure_mapping` of the best
   matches (the ``c/n`` row; ``chi2`` its χ²/dof; ``b``, ``b_err`` the free power law
   Π = c·n^b when there are >= 3 pairs);
5. ``s`` and ``s_err``: :func:`~gnet.analysis.compare.scale_deviation` at the paper's
   pair n = 10 ↔ 10 Π₀ (the number the paper quotes); ``s_matched``, ``s_matched_err``:
   the same over the best-match pairs;
6. ``best_n_at_Pi0``: the best-matching n of the packings at Π = Π₀.

A step that cannot be made (e.g. no pair with n >= 1) leaves its columns NaN and says
why in ``note``; it never stops the other variants. A packing that the packing analysis
cannot take (no disc left after the iterative rattler rule, fewer than 3 force-bearing contacts:
no load-bearing network, as in packings that still creep under the kinetic criterion
alone) is left out of its variant, and ``note`` lists the pressures left out.

The network side: :func:`gnet.paper.parts.crossover_ensemble`, the iteration elastic →
q-model (uniform target q) with the settings of ``gnet paper``
(:data:`gnet.paper.presets.CROSSOVER_SETTINGS`: ``top="sent"``, ``elastic_n=0``,
``tensile="floor"``), ``realizations`` lattices of ``lx`` × ``ly`` from
``SeedSequence([seed, 0])`` (the stream ``study_networks``), tables by
:func:`gnet.crossover.ensemble_tables`.

Output folder::

    DIR/study.json            the preset, the seed and the code versions
    DIR/npi.csv               one row per variant (columns :data:`COLUMNS`)
    DIR/npi.png, npi.pdf      c and s per variant, with the paper's values
    DIR/network/*.csv         the shared network tables (P(F), δS_N and correlations)
    DIR/network/network.npz   the same tables, a :mod:`gnet.records` record (what a rerun
                              reads)
    DIR/variants/<name>.npz   a finished variant: its row, a :mod:`gnet.records` record
                              made for its parameters, the preset, the seed and the versions
    DIR/variants/<name>_best.csv   its best matches (Pi, n, bracket)
    DIR/md/<config>/realizationKKK/stageKK_xR/   the packings (gnet.md checkpoints)
    DIR/cache/                the saved network realizations (gnet.ensemble)

Variants are computed cheapest first, by N and then by the number of packings, each
simulating only the packings it uses (``npi.csv`` is rewritten after each, in the order
of :func:`variants`), so that an interrupted run holds every cheaper variant.

Resume, with the promises of ``gnet paper``: the run holds the lock of ``DIR``
(:func:`gnet._files.folder_lock`; a second run on it is refused at once). A variant whose
record passes its checks (read without running code, the sha256 of its content, the key:
the variant, the preset, the seed and the code versions) is not recomputed; the network
tables likewise (``network/network.npz``; the CSV files beside it are for readers, and one
that differs from the record is reported and written again, never read). A record that
fails is reported as a warning and recomputed. An MD stage already on disk is read, not
simulated again, when its tables match the sha256 of its ``meta.json`` (the checkpoints
of :func:`gnet.md.compress`); a stage that fails is reported and simulated again before
the variant's row is computed, so that a damaged stage never becomes a row. Network
realizations are loaded by :func:`gnet.ensemble.run`. A folder holding a study of
another preset or seed is refused (``study.json``).
"""

from __future__ import annotations

import dataclasses
import functools
import json
import logging
import math
from pathlib import Path

import numpy as np
import pandas as pd

from gnet import __version__, records
from gnet._files import ensure_out_dir, write_frame, write_text
from gnet._validate import as_int, as_preset
from gnet.io import FileFormatError
from gnet.paper.presets import GRID, PAPER_STAGES, RecordedPreset
from gnet.paper.resume import code_versions
from gnet.seeds import seed_for
from gnet.study.common import StudyRun, check_study, json_value, one_writer

log = logging.getLogger(__name__)

__all__ = ["COLUMNS", "FACTORS", "PAPER_C", "PAPER_PAIR", "PAPER_S", "PRESETS", "StudyPreset",
           "StudyRun", "VERSION", "Variant", "ensure_md", "md_folder", "md_tables",
           "network_tables", "npi", "npi_figure", "stage_folders", "variant_row", "variants",
           "versions"]

#: The paper's values (Eq. "scale"; Fig. "hist_match"(b)).
PAPER_C = 100.0
PAPER_S = 0.030
#: The pair (Π/Π₀, n) at which the paper quotes s.
PAPER_PAIR = (10.0, 10)

#: The factors a variant can change, in the order of the table.
FACTORS = ("n_packings", "N", "mu", "protocol", "law")
#: Rest protocols: ``"quench"`` (gnet's default) and ``"kinetic"`` (the paper's criterion
#: alone, ``RestCriterion(quench=False)``).
PROTOCOLS = ("quench", "kinetic")
LAWS = ("linear", "hertz")

#: Columns of ``npi.csv``: the documented ones first, then the extra detail.
COLUMNS = ("variant", "law", "n_packings", "N", "mu", "protocol", "c", "c_err", "s", "s_err",
           "best_n_at_Pi0", "chi2", "pairs", "b", "b_err", "s_matched", "s_matched_err",
           "note")

#: Version of the records of this module (variant JSON, network CSV): bump it when the
#: computation of a row changes, so that old records are recomputed.
VERSION = 1


@dataclasses.dataclass(frozen=True)
class Variant:
    """One MD set-up of the study.

    Attributes
    ----------
    name : str
        ``"baseline"`` or ``"<factor>=<value>"`` (the one factor changed).
    law : {"linear", "hertz"}
    n_packings : int
        Packings per pressure (>= 1).
    N : int
        Discs per packing (a perfect square).
    mu : float
        Kinetic friction coefficient (>= 0).
    protocol : {"quench", "kinetic"}
    """

    name: str
    law: str
    n_packings: int
    N: int
    mu: float
    protocol: str

    def __post_init__(self):
        if self.law not in LAWS:
            raise ValueError(f"law: expected one of {LAWS}, got {self.law!r}")
        if self.protocol not in PROTOCOLS:
            raise ValueError(f"protocol: expected one of {PROTOCOLS}, got {self.protocol!r}")
        as_int("n_packings", self.n_packings, minimum=1)
        n = as_int("N", self.N, minimum=4)
        if math.isqrt(n) ** 2 != n:
            raise ValueError(f"N: expected a perfect square number of discs, got {n}")
        if isinstance(self.mu, bool) or not isinstance(self.mu, (int, float)) or not (
                math.isfinite(self.mu) and self.mu >= 0):
            raise ValueError(f"mu: expected a finite number >= 0, got {self.mu!r}")

    @property
    def config(self) -> str:
        """The name of the MD configuration (all but ``n_packings``): its folder."""
        return f"{self.law}_N{self.N}_mu{self.mu:g}_{self.protocol}"

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


@dataclasses.dataclass(frozen=True)
class StudyPreset(RecordedPreset):
    """Sizes of a study and its variants.

    Attributes
    ----------
    name : str
    lx, ly, realizations, n_iter : int
        The network ensemble (lattice width and height, realizations, last iteration).
    hist_n : tuple of int
        Iterations whose P(F) is kept: the grid of the matching (must hold n = 10).
    stages : tuple of float
        MD pressures Π/Π₀ (must hold 10, the paper's pair).
    baseline : dict
        ``law``, ``n_packings``, ``N``, ``mu``, ``protocol`` of the baseline.
    factors : dict
        factor -> values; each value other than the baseline's is one variant.
    """

    name: str
    lx: int
    ly: int
    realizations: int
    n_iter: int
    hist_n: tuple
    stages: tuple
    baseline: dict
    factors: dict


_QUICK_STAGES = (0.1, 0.5, 1, 2, 5, 10, 20, 50, 100)

#: The presets of ``gnet study npi``. ``full``: the paper's network (16 × 500, 50
#: realizations, 100 iterations) and pressures, baseline = gnet's full paper run (linear,
#: N = 1024, μ = 0.2, quench, 4 packings). ``quick``: 20 networks, N = 256, 9 of the 14
#: pressures (0.1-100 Π₀), baseline 4 packings, no N variant. ``_tiny``: tests only.
PRESETS = {
    "_tiny": StudyPreset(
        "_tiny", lx=8, ly=30, realizations=3, n_iter=10, hist_n=(0, 1, 2, 5, 10),
        stages=(1, 10),
        baseline={"law": "linear", "n_packings": 1, "N": 64, "mu": 0.2, "protocol": "quench"},
        factors={"n_packings": (1, 2), "mu": (0.0, 0.2)}),
    "quick": StudyPreset(
        "quick", lx=16, ly=500, realizations=20, n_iter=100, hist_n=GRID,
        stages=_QUICK_STAGES,
        baseline={"law": "linear", "n_packings": 4, "N": 256, "mu": 0.2, "protocol": "quench"},
        factors={"n_packings": (2, 4, 8), "mu": (0.0, 0.2, 0.5),
                 "protocol": ("quench", "kinetic"), "law": ("linear", "hertz")}),
    "full": StudyPreset(
        "full", lx=16, ly=500, realizations=50, n_iter=100, hist_n=GRID,
        stages=PAPER_STAGES,
        baseline={"law": "linear", "n_packings": 4, "N": 1024, "mu": 0.2, "protocol": "quench"},
        factors={"n_packings": (4, 8, 16), "N": (1024, 4096), "mu": (0.0, 0.2, 0.5),
                 "protocol": ("quench", "kinetic"), "law": ("linear", "hertz")}),
}


def variants(preset: StudyPreset) -> list[Variant]:
    """The baseline, then one variant per factor value other than the baseline's (in
    the order of :data:`FACTORS`, values as the preset lists them)."""
    base = Variant("baseline", **preset.baseline)
    out = [base]
    for factor in FACTORS:
        for value in preset.factors.get(factor, ()):
            if value == getattr(base, factor):
                continue
            out.append(dataclasses.replace(base, name=f"{factor}={value:g}"
                                           if isinstance(value, (int, float)) else
                                           f"{factor}={value}", **{factor: value}))
    return out


def versions() -> dict:
    """The code versions of the study's records: :data:`VERSION` and those of the
    iteration and the MD protocol (:func:`gnet.paper.resume.code_versions`)."""
    return {"study": VERSION, **code_versions("crossover", "md_protocol")}


# ---------------------------------------------------------------------- MD side
def stage_folders(stages, m: int) -> list[str]:
    """The stage folders ``realizationKKK/stageKK_xR`` of the first ``m`` packings of a
    configuration run at the pressures ``stages``, relative to its folder."""
    from gnet.md.protocol import stage_name, stage_plan

    names = [stage_name(k, r) for k, (r, _) in enumerate(stage_plan(stages))]
    return [f"realization{i:03d}/{s}" for i in range(m) for s in names]


def md_folder(run: StudyRun, v: Variant) -> Path:
    """The folder of ``v``'s MD configuration in the run's output folder:
    ``md/<config>_v<MD protocol version>`` (shared by every variant and study of that
    configuration)."""
    return run.out / "md" / f"{v.config}_v{versions()['md_protocol']}"


def ensure_md(run: StudyRun, v: Variant, m: int) -> Path:
    """Simulate the stages of the first ``m`` packings of ``v``'s configuration that are
    not in its folder (:func:`md_folder`) yet or fail their checks (:func:`_stage_problem`:
    each is reported and simulated again); returns the folder."""
    from gnet import ensemble
    from gnet.md.protocol import realization

    folder, preset = md_folder(run, v), run.preset
    rels = stage_folders(preset.stages, m)
    missing = 0
    for rel in rels:
        problem = _stage_problem(folder / rel)
        if problem == "missing":
            missing += 1
        elif problem:
            log.warning("gnet study: stage %s not used (%s); simulating it again",
                        folder / rel, problem)
            (folder / rel / "meta.json").unlink()  # the marker of a finished stage
            missing += 1
    if not missing:
        return folder
    task = functools.partial(realization, out=str(folder), n=v.N, law=v.law, mu=float(v.mu),
                             protocol=v.protocol, stages=tuple(preset.stages))
    ensemble.run(task, m, seed=seed_for("study_packings", run.seed), workers=run.workers,
                 progress=run.progress, desc=f"MD {v.config}")
    return folder


def _stage_problem(stage: Path) -> str:
    """``"missing"`` for a stage not on disk, ``""`` for one that passes the checks of
    :meth:`gnet.md.Packing.read` (its tables match the sha256 of its ``meta.json``), or
    what is wrong with it."""
    from gnet.md import Packing

    if not (stage / "meta.json").is_file():
        return "missing"
    try:
        meta = json.loads((stage / "meta.json").read_text())
        if not isinstance(meta, dict) or "checksums" not in meta:
            return "its meta.json has no checksums"
        Packing.read(stage)
    except (ValueError, UnicodeDecodeError) as exc:  # FileFormatError, JSONDecodeError
        return str(exc)
    return ""


def md_tables(folder: Path, rels: list[str]) -> tuple[dict, str]:
    """The :func:`~gnet.analysis.packing.packing_tables` of the packings ``rels`` and a
    note. A packing the analysis cannot take (every disc a rattler: no load-bearing
    network, as in packings that still creep) is left out, and the note says which;
    with none left, a ``ValueError``."""
    from gnet.analysis.packing import packing_particles, packing_tables
    from gnet.md import Packing

    nets, ratios, labels, dropped = [], [], [], {}
    for rel in rels:
        pk = Packing.read(folder / rel)
        net = pk.to_network()
        ratio = float(pk.meta["pressure_ratio"])
        try:
            packing_particles(net)
        except ValueError as exc:
            dropped.setdefault(str(exc), []).append(ratio)
            continue
        nets.append(net)
        ratios.append(ratio)
        labels.append(rel)
    note = "; ".join(
        f"{len(r)} of {len(rels)} packings left out (Pi/Pi0 = "
        f"{', '.join(f'{x:g}' for x in sorted(set(r)))}): {msg}" for msg, r in dropped.items())
    if not nets:
        raise ValueError(f"packings: none can be analysed; {note}")
    return packing_tables(nets, pressures=ratios, labels=labels), note


# ---------------------------------------------------------------------- network side
def network_tables(run: StudyRun) -> tuple[pd.DataFrame, pd.DataFrame]:
    """(P(F) of the bottom layers per n, padded to the packings' bins; the crossover
    table: δS_N and correlations per n), from ``out/network`` or computed: the network side
    of the n ↔ Π matching."""
    from gnet import crossover
    from gnet.analysis import compare
    from gnet.paper.parts import crossover_ensemble

    folder, p = run.out / "network", run.preset
    ident = {**run.ident, "versions": versions()}
    ok, tabs = records.read_checked(folder / f"network{records.SUFFIX}", ident,
                                    what="gnet study")
    if ok:
        _write_network_csv(folder, tabs, check=True)
        return tabs["histogram_F"], tabs["crossover"]
    res = crossover_ensemble(p.lx, p.ly, p.n_iter, p.hist_n, p.realizations,
                             seed=seed_for("study_networks", run.seed), workers=run.workers,
                             out=run.out / "cache", progress=run.progress,
                             desc=f"networks {p.lx}x{p.ly}")
    tabs = crossover.ensemble_tables(res)
    del res
    h = tabs["histogram_F"]
    tabs = {"histogram_F": compare.pad_histograms(h[h["group"] == "bottom"], "n"),
            "crossover": tabs["crossover"]}
    records.write_record(folder / f"network{records.SUFFIX}", tabs, ident)
    _write_network_csv(folder, tabs, check=False)
    return tabs["histogram_F"], tabs["crossover"]


def _write_network_csv(folder: Path, tabs: dict, *, check: bool) -> None:
    """Write the network tables as CSV for readers; with ``check``, a file that differs
    from its table (edited, truncated) is reported, and every file that is not the table
    is written again."""
    for name, df in tabs.items():
        path = folder / f"{name}.csv"
        text = df.to_csv(index=False)
        try:
            same = path.read_text() == text
        except (OSError, UnicodeDecodeError):
            same = False
        if same:
            continue
        if check:
            log.warning("gnet study: %s differs from the record %s (edited or damaged "
                        "after it was written); not used, written again", path,
                        folder / f"network{records.SUFFIX}")
        write_text(path, text)


# ---------------------------------------------------------------------- one variant
def variant_row(v: Variant, hN: pd.DataFrame, cx: pd.DataFrame,
                md: dict | None) -> tuple[dict, pd.DataFrame]:
    """The npi.csv row of a variant and its best-match table (see the module docstring);
    ``md`` None (no packing analysable) gives a row of NaN."""
    from gnet.analysis import compare

    row = {"variant": v.name, "law": v.law, "n_packings": v.n_packings, "N": v.N,
           "mu": float(v.mu), "protocol": v.protocol}
    row.update({c: np.nan for c in COLUMNS if c not in row})
    notes = []
    best = pd.DataFrame()
    if md is None:  # no packing could be analysed (the caller says why)
        row["note"] = ""
        return row, best
    pk = md["packings"]
    try:
        match = compare.match_iterations(hN, compare.pad_histograms(md["histogram_F"], "Pi"),
                                         align=True)
        best = match.best
    except ValueError as exc:
        notes.append(f"match: {exc}")
    if not best.empty:
        at0 = best[np.isclose(best["Pi"], 1.0)]
        if len(at0):
            row["best_n_at_Pi0"] = int(at0["n"].iloc[0])
        try:
            m = compare.fit_pressure_mapping(best).set_index(["model", "parameter"])
            row.update(c=m.loc[("c/n", "c"), "value"], c_err=m.loc[("c/n", "c"), "error"],
                       chi2=m.loc[("c/n", "c"), "chi2_dof"], pairs=m.loc[("c/n", "c"), "pairs"])
            if ("c*n^b", "b") in m.index:
                row.update(b=m.loc[("c*n^b", "b"), "value"], b_err=m.loc[("c*n^b", "b"), "error"])
        except ValueError as exc:
            notes.append(f"mapping: {exc}")
        try:
            s = compare.scale_deviation(cx, pk, best)
            s = s[s["scope"] == "all pairs"].iloc[0]
            row.update(s_matched=s["s"], s_matched_err=s["s_err"])
        except ValueError as exc:
            notes.append(f"scale over matches: {exc}")
    try:
        pair = pd.DataFrame({"Pi": [PAPER_PAIR[0]], "n": [PAPER_PAIR[1]]})
        s = compare.scale_deviation(cx, pk, pair)
        s = s[s["scope"] == "pair"].iloc[0]
        row.update(s=s["s"], s_err=s["s_err"])
    except ValueError as exc:
        notes.append(f"scale at the paper's pair: {exc}")
    row["note"] = "; ".join(notes)
    for k in ("c", "c_err", "s", "s_err", "chi2", "b", "b_err", "s_matched", "s_matched_err"):
        row[k] = float(row[k])
    return row, best


def _variant_path(out: Path, v: Variant) -> Path:
    return out / "variants" / f"{v.name.replace('=', '_')}{records.SUFFIX}"


def _variant_key(v: Variant, ident: dict) -> dict:
    return {"variant": v.to_dict(), "ident": ident}


def _load_variant(out: Path, v: Variant, ident: dict) -> dict | None:
    """The row of a finished variant (its record passes every check), or None."""
    ok, row = records.read_checked(_variant_path(out, v), _variant_key(v, ident),
                                   what="gnet study npi")
    return row if ok else None


# ---------------------------------------------------------------------- driver
def _variants_saved(out: Path, args, kwargs) -> tuple[int, int]:
    """(variants saved in ``out``, variants of the preset of a call of :func:`npi`; 0 for
    a bad preset)."""
    preset = args[0] if args else kwargs.get("preset", "quick")
    try:
        total = len(variants(as_preset(preset, PRESETS, StudyPreset)))
    except (ValueError, TypeError):
        return 0, 0
    return len(list(out.glob(f"variants/*{records.SUFFIX}"))), total


@one_writer("variants", _variants_saved)
def npi(out, preset: str = "quick", *, workers: int = 1, seed: int = 0,
        progress: bool = True) -> pd.DataFrame:
    """What the n ↔ Π result depends on: c and s for every variant of ``preset``.

    Parameters
    ----------
    out : path
        Output folder (created; a rerun resumes, see the module docstring).
    preset : {"quick", "full"} or StudyPreset
        Sizes and variants (:data:`PRESETS`; ``"_tiny"`` is for tests).
    workers : int
        Local worker processes for the network ensemble and the MD packings (>= 1).
    seed : int
        Root seed (>= 0): networks from ``SeedSequence([seed, 0])``, packings from
        ``SeedSequence([seed, 1])``.
    progress : bool
        tqdm bars (variants, realizations).

    Returns
    -------
    DataFrame
        One row per variant (:func:`variants`), columns :data:`COLUMNS`; also written
        to ``out/npi.csv``, with the figure ``out/npi.png`` / ``npi.pdf``
        (:func:`npi_figure`). ``c``: Π_eq = c/n in units of Π₀ (dimensionless); ``s``:
        δS_MD/δS_N (dimensionless).
    """
    from tqdm.auto import tqdm

    from gnet.plots import save_figure

    preset = as_preset(preset, PRESETS, StudyPreset)
    if PAPER_PAIR[0] not in [float(x) for x in preset.stages] or \
            PAPER_PAIR[1] not in preset.hist_n:
        raise ValueError(f"preset: the stages must hold Π/Π₀ = {PAPER_PAIR[0]:g} and hist_n "
                         f"n = {PAPER_PAIR[1]} (the paper's pair of s)")
    workers = as_int("workers", workers, minimum=1)
    seed = as_int("seed", seed, minimum=0)
    run = StudyRun(out=ensure_out_dir(out), preset=preset, seed=seed, workers=workers,
                   progress=progress)
    out = run.out
    ident = {**run.ident, "versions": versions()}
    check_study(out, {**ident, "gnet": __version__})
    todo = variants(preset)
    rows = {}
    # every run reads the network record, so that an edited network CSV is reported
    network = network_tables(run)
    # cheapest first (an interrupted --full run has every cheaper variant); the table
    # keeps the order of variants()
    bar = tqdm(sorted(todo, key=lambda v: (v.N, v.n_packings)), desc="gnet study npi",
               unit="variant", disable=not progress)
    for v in bar:
        bar.set_postfix_str(v.name)
        row = _load_variant(out, v, ident)
        if row is None:
            folder = ensure_md(run, v, v.n_packings)
            mine = stage_folders(preset.stages, v.n_packings)  # the first n_packings
            try:
                md, md_note = md_tables(folder, mine)
            except FileFormatError:  # checked by ensure_md just now: not a row of NaN
                raise
            except ValueError as exc:  # no packing carries a load: a row of NaN says why
                md, md_note = None, str(exc)
            row, best = variant_row(v, *network, md)
            row["note"] = "; ".join(x for x in (md_note, row["note"]) if x)
            row = {k: json_value(x) for k, x in row.items()}
            write_frame(best, out / "variants" / f"{v.name.replace('=', '_')}_best.csv")
            records.write_record(_variant_path(out, v), row, _variant_key(v, ident))
            log.info("study npi: %s: c = %s, s = %s", v.name, row["c"], row["s"])
        rows[v.name] = row
        write_frame(pd.DataFrame([rows[u.name] for u in todo if u.name in rows],
                                 columns=list(COLUMNS)), out / "npi.csv")
    bar.close()
    table = pd.DataFrame([rows[v.name] for v in todo], columns=list(COLUMNS))
    table.attrs.update({"preset": preset.name, "seed": seed})
    fig = npi_figure(table)
    save_figure(fig, out / "npi.png", close=False)
    save_figure(fig, out / "npi.pdf")
    return table


# ---------------------------------------------------------------------- figure
def npi_figure(table: pd.DataFrame):
    """c (left) and s (right) per variant, with error bars, on log axes, and the paper's
    values (c = 100, s = 0.030 at n = 10 ↔ 10 Π₀) as dashed lines; the baseline's value
    as a dotted line. Variants whose value could not be computed are left out of the
    panel. Returns a ``matplotlib.figure.Figure``."""
    from matplotlib.figure import Figure

    from gnet._validate import as_frame

    as_frame("table", table, ("variant", "c", "c_err", "s", "s_err"))
    names = table["variant"].astype(str).tolist()
    x = np.arange(len(names))
    fig = Figure(figsize=(max(6.0, 0.8 * len(names) + 3), 4.2), layout="constrained")
    axes = fig.subplots(1, 2)
    for ax, col, paper, label in ((axes[0], "c", PAPER_C, r"$c$ of $\Pi_{eq}/\Pi_0 = c/n$"),
                                  (axes[1], "s", PAPER_S,
                                   r"$s = \delta S_{MD}/\delta S_N$ at "
                                   r"$n=10 \leftrightarrow 10\Pi_0$")):
        y = table[col].to_numpy(float)
        e = table[f"{col}_err"].to_numpy(float)
        ok = np.isfinite(y) & (y > 0)
        lo = np.where(np.isfinite(e), np.minimum(e, 0.9 * y), 0.0)
        ax.errorbar(x[ok], y[ok], yerr=[lo[ok], np.nan_to_num(e[ok])], fmt="o", capsize=3)
        ax.axhline(paper, ls="--", color="C3", label=f"paper: {paper:g}")
        if ok[0]:
            ax.axhline(y[0], ls=":", color="0.5", label="baseline")
        ax.set_yscale("log")
        ax.set_xticks(x, names, rotation=45, ha="right", fontsize=8)
        ax.set_ylabel(label)
        ax.legend(fontsize=8)
    fig.suptitle(f"n <-> Pi robustness ({table.attrs.get('preset', '')})", fontsize=10)
    return fig

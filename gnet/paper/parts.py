"""The seven parts of ``gnet paper`` (:data:`PARTS`): each a function of a
:class:`Context` returning its tables (:data:`PART_FUNCTIONS`), and the ensemble tasks
and keys they run (see :mod:`gnet.paper` for what each part computes, and
:mod:`gnet.seeds` for their seeds)."""

from __future__ import annotations

import dataclasses
import functools
import logging
from pathlib import Path

import numpy as np
import pandas as pd

from gnet.paper.presets import CROSSOVER_SETTINGS, Preset
from gnet.paper.resume import md_folder
from gnet.qmodel import GAUSSIAN_Q_WIDTH
from gnet.seeds import MD_LAWS, seed_for, seed_set_root

log = logging.getLogger(__name__)

__all__ = ["COUNT_GROUPS", "GAUSSIAN_Q_WIDTH", "PARTS", "PART_FUNCTIONS", "Context",
           "crossover_ensemble", "qmodel_key", "set_view", "solved_qmodel"]

#: Layer groups whose per-realization histograms the lattice parts keep for the claims'
#: noise estimates (:mod:`gnet.analysis.statistics`).
COUNT_GROUPS = ("bulk", "bottom")

#: The computation parts, in order.
PARTS = ("elastic", "qmodel", "crossover", "md_linear", "md_hertz", "compare", "figures")


# ---------------------------------------------------------------------- tasks
def qmodel_key(lx: int, ly: int, q_dist: str, q_width: float) -> dict:
    """The key of the saved :func:`gnet.qmodel.record` realizations (:func:`gnet.ensemble.run`):
    the parameters and the versions of the q-model's numbers and of the record."""
    from gnet import qmodel
    from gnet.analysis.tables import VERSION as RECORD_VERSION

    return {"model": "gnet.qmodel.propagate", "lx": lx, "ly": ly, "q_dist": q_dist,
            "q_width": q_width, "qmodel": qmodel.VERSION, "record": RECORD_VERSION}


def crossover_ensemble(lx: int, ly: int, n_iter: int, hist_n, realizations: int, *, seed,
                       workers: int, out, progress: bool, desc: str) -> list:
    """The :func:`gnet.crossover.realization` results of an ensemble of iterated networks
    with :data:`~gnet.paper.presets.CROSSOVER_SETTINGS`, from the SeedSequence ``seed``,
    saved under ``out`` (key :func:`gnet.crossover.cache_key`)."""
    from gnet import crossover, ensemble

    settings = {**CROSSOVER_SETTINGS, "hist_n": hist_n}
    key = crossover.cache_key(lx, ly, n_iter, **settings)
    task = functools.partial(crossover.realization, lx=lx, ly=ly, n_iter=n_iter,
                             progress=False, **settings)
    return ensemble.run(task, realizations, seed=seed, workers=workers, out=out, key=key,
                        progress=progress, desc=desc)


# ---------------------------------------------------------------------- parts
@dataclasses.dataclass
class Context:
    """What a part reads: the run folder, the preset, the workers, the bars, the tables of
    the parts done so far and the root seed."""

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
    """Per-realization histogram counts (:func:`gnet.analysis.statistics.realization_counts`) of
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


def _per_seed_set(ctx: Context, compute) -> dict:
    """The tables of ``compute(ctx, seed)`` for every seed set of the preset; set s > 0
    under ``seedset<s>_<name>``."""
    out = {}
    for s in range(ctx.preset.seed_sets):
        tables = compute(ctx, seed_set_root(ctx.seed, s))
        out.update({(f"seedset{s}_{k}" if s else k): v for k, v in tables.items()})
    return out


def set_view(tables: dict, s: int) -> dict:
    """The tables of seed set ``s`` under their plain names (set 0: the unprefixed ones)."""
    if not s:
        return {k: v for k, v in tables.items() if not k.startswith("seedset")}
    pre = f"seedset{s}_"
    return {k[len(pre):]: v for k, v in tables.items() if k.startswith(pre)}


def _elastic(ctx: Context, seed: int) -> dict:
    from gnet import lattice
    from gnet.analysis.tables import concat_tables, lattice_tables
    from gnet.elastic import elastic_realizations

    p = ctx.preset
    per, fields = [], []
    for lx, r in p.elastic:
        by_dist = {}
        for dist in lattice.DISTRIBUTIONS:
            recs = elastic_realizations(lx, p.ly, dist, r, seed=seed, workers=ctx.workers,
                                        out=ctx.cache, progress=ctx.progress)
            by_dist[dist] = lattice_tables(recs)
            fields.append(({"lx": lx, "dist": dist}, [(x["F"], x["q"]) for x in recs]))
        per.append(({"lx": lx}, concat_tables(by_dist)))
    out = {f"elastic_{k}": v for k, v in _stack(per).items()}
    out["elastic_realization_counts"] = _counts(fields, p.ly)
    return out


def _part_elastic(ctx: Context) -> dict:
    return _per_seed_set(ctx, _elastic)


def solved_qmodel(recs) -> pd.DataFrame:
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


def _qmodel(ctx: Context, seed: int) -> dict:
    from gnet import ensemble, qmodel
    from gnet.analysis.tables import lattice_tables

    p = ctx.preset
    per, fields = [], []
    for lx, r in p.qmodel:
        for q_dist in ("uniform", "gaussian"):
            task = functools.partial(qmodel.record, lx=lx, ly=p.ly, dist=q_dist,
                                     q_width=GAUSSIAN_Q_WIDTH)
            key = qmodel_key(lx, p.ly, q_dist, GAUSSIAN_Q_WIDTH)
            ss = seed_for("qmodel", seed, qmodel.Q_DISTRIBUTIONS.index(q_dist))
            recs = ensemble.run(task, r, seed=ss, workers=ctx.workers, out=ctx.cache, key=key,
                                progress=ctx.progress, desc=f"q-model {q_dist} {lx}x{p.ly}")
            t = lattice_tables(recs)
            t["compare"] = qmodel.compare_density(t["histogram_F"]) if q_dist == "uniform" \
                else pd.DataFrame()
            t["solved"] = solved_qmodel(recs[:5]) if q_dist == "uniform" else pd.DataFrame()
            per.append(({"lx": lx, "q_dist": q_dist}, {k: v for k, v in t.items() if not v.empty}))
            fields.append(({"lx": lx, "q_dist": q_dist}, [(x["F"], x["q"]) for x in recs]))
    out = {f"qmodel_{k}": v for k, v in _stack(per).items()}
    out["qmodel_realization_counts"] = _counts(fields, p.ly)
    out["qmodel_moments"] = _moments(fields, p.ly)
    return out


def _part_qmodel(ctx: Context) -> dict:
    return _per_seed_set(ctx, _qmodel)


def _crossover(ctx: Context, seed: int) -> dict:
    from gnet import crossover

    p = ctx.preset
    per, fields = [], []
    for index, (lx, r) in enumerate(p.crossover):
        hist_n = p.hist_n if index == 0 else (0, p.n_iter)
        res = crossover_ensemble(lx, p.ly, p.n_iter, hist_n, r,
                                 seed=seed_for("crossover", seed), workers=ctx.workers,
                                 out=ctx.cache, progress=ctx.progress,
                                 desc=f"crossover {lx}x{p.ly}")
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


def _part_crossover(ctx: Context) -> dict:
    return _per_seed_set(ctx, _crossover)


def _md_part(ctx: Context, law: str, m: int, seed: int) -> dict:
    from gnet import ensemble
    from gnet.analysis.packing import packing_tables
    from gnet.md import Packing, protocol

    p = ctx.preset
    if m == 0:
        return {}
    folder = md_folder(ctx.cache, law, seed)
    task = functools.partial(protocol.realization, out=str(folder), n=p.md_n, law=law,
                             stages=p.md_stages)
    runs = ensemble.run(task, m, seed=seed_for("md", seed, MD_LAWS.index(law)),
                        workers=ctx.workers, out=folder,
                        key=protocol.cache_key(p.md_n, law, p.md_stages),
                        progress=ctx.progress, desc=f"MD {law} N={p.md_n}")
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


def _part_md_linear(ctx: Context) -> dict:
    return _per_seed_set(ctx, lambda c, seed: _md_part(c, "linear", c.preset.md_realizations,
                                                       seed))


def _part_md_hertz(ctx: Context) -> dict:
    return _per_seed_set(ctx, lambda c, seed: _md_part(c, "hertz", c.preset.hertz_realizations,
                                                       seed))


def _failed(step: str, exc: Exception) -> pd.DataFrame:
    log.warning("compare: %s failed: %s", step, exc)
    return pd.DataFrame({"step": [step], "error": [str(exc)]})


def _compare_sets(ctx: Context) -> dict:
    """The comparison of Sec. V of every seed set (set s > 0 from and into its
    ``seedset<s>_`` tables); a step that cannot be made (e.g. too few pressures in a tiny
    run) becomes a one-row table ``compare_<step>_failed`` saying why."""
    out = {}
    for s in range(ctx.preset.seed_sets):
        tables = _part_compare(set_view(ctx.tables, s), ctx.preset.crossover[0][0])
        out.update({(f"seedset{s}_{k}" if s else k): v for k, v in tables.items()})
    return out


def _part_compare(t: dict, lx0: int) -> dict:
    """The comparison tables of one seed set's tables ``t`` (:func:`_compare_sets`)."""
    from gnet.analysis import compare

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


def _part_figures(ctx: Context) -> dict:
    from gnet.plots import paper as plots

    files = plots.paper_figures(ctx.tables, ctx.preset, ctx.out / "figures",
                                _md_packings_at(ctx.cache, "linear", (0.1, 1, 10, 50),
                                                ctx.seed),
                                progress=ctx.progress)
    return {"figures": pd.DataFrame(files)}


#: part -> the function computing its tables from a :class:`Context`.
PART_FUNCTIONS = {"elastic": _part_elastic, "qmodel": _part_qmodel,
                  "crossover": _part_crossover, "md_linear": _part_md_linear,
                  "md_hertz": _part_md_hertz, "compare": _compare_sets,
                  "figures": _part_figures}

"""``gnet crossover``: the iterated crossover from elastic networks to the q-model.

Runs :func:`gnet.crossover.realization` for every realization through
:func:`gnet.ensemble.run` (reproducible seeds, resumable under ``--out``), tabulates
with :func:`gnet.crossover.ensemble_tables` and draws the figures of
:mod:`gnet.plots.crossover`.
"""

from __future__ import annotations

import functools
import logging
import sys

from gnet import crossover, ensemble
from gnet._files import ensure_out_dir, write_frame
from gnet.cli import hold_out
from gnet.cli._options import (
    LAYER_GROUPS,
    add_lattice_arguments,
    check_memory,
    int_at_least,
    int_list,
)
from gnet.cli._out import start_run, write_run_json
from gnet.laplacian import METHODS
from gnet.schema import conform

log = logging.getLogger(__name__)


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "crossover", help="iterate elastic networks towards the q-model (paper Sec. IV.A.4)",
        description="Iterate k(n) = F(n-1) q / dY from the elastic network (n = 0) towards "
                    "the q-model and write crossover.csv, correlation_values.csv, "
                    "histogram_F.csv, histogram_q.csv, profile.csv, fits.csv and figures "
                    "into --out.")
    add_lattice_arguments(p, realizations_help="realizations: independent elastic "
                          "networks, each with its own random spring constants drawn from "
                          "--seed, each iterated towards the q-model; the tables average over "
                          "them (default 50)")
    p.add_argument("--iterations", type=int_at_least(1), default=100,
                   help="last iteration label, default 100 (at least 1: iteration 0 alone "
                        "is the elastic network, which gnet elastic gives)")
    p.add_argument("--top", choices=crossover.TOP_READINGS, default="sent",
                   help="how the top row's F enters the next network (default sent)")
    p.add_argument("--elastic-n", type=int, choices=(0, 1), default=0,
                   help="label of the elastic network (default 0)")
    p.add_argument("--tensile", choices=crossover.TENSILE_POLICIES, default="floor",
                   help="a node force F(n-1) <= 0: floor it at 1e-6 (default) or stop")
    p.add_argument("--hist-iterations", type=int_list, default=None,
                   help="comma-separated iterations kept for histograms and profiles, "
                        "each between --elastic-n and --iterations (default those of "
                        f"{','.join(map(str, crossover.DEFAULT_HIST_N))} in that range)")
    p.add_argument("--group", choices=("all", *LAYER_GROUPS), default="all",
                   help="layer group of the correlations figure, correlations.png "
                        "(correlation_values.csv holds every group; default all)")
    p.add_argument("--figure-group", choices=LAYER_GROUPS, default="bottom",
                   help="layer group of the P(F), P(q) figure (paper: bottom)")
    p.add_argument("--method", choices=METHODS, default="auto",
                   help="linear solver (default auto)")
    p.set_defaults(func=main)


def main(args) -> int:
    lx, ly, n_real, hist_n = args.lx, args.ly, args.realizations, args.hist_iterations
    if hist_n is None:
        hist_n = tuple(n for n in crossover.DEFAULT_HIST_N
                       if args.elastic_n <= n <= args.iterations)
    outside = [n for n in hist_n if not args.elastic_n <= n <= args.iterations]
    if outside:
        raise ValueError(f"--hist-iterations: {outside} outside the iterations "
                         f"{args.elastic_n}..{args.iterations}; drop them or raise --iterations")
    cost = crossover.cost(lx, ly, args.iterations, elastic_n=args.elastic_n, hist_n=hist_n)
    check_memory(f"--lx {lx} --ly {ly} --iterations {args.iterations}", cost["peak_bytes"],
                 concurrent=min(args.workers, n_real), kept=cost["kept_bytes"],
                 realizations=n_real,
                 fix="use fewer --iterations, a smaller --lx/--ly or fewer --realizations"
                     + (" or --workers" if args.workers > 1 else ""))
    hold_out(args)  # one writer per --out folder, for the whole run
    out = ensure_out_dir(args.out)
    params = crossover.cache_key(lx, ly, args.iterations, top=args.top, elastic_n=args.elastic_n,
                       tensile=args.tensile, hist_n=hist_n, method=args.method)
    start_run(out, args, **params)
    todo = n_real - len(ensemble.saved(out, params, args.seed, n_real))
    if todo:
        _announce(lx, ly, cost["networks"], todo, n_real, args)
    task = functools.partial(
        crossover.realization, lx=lx, ly=ly, n_iter=args.iterations, top=args.top,
        elastic_n=args.elastic_n, tensile=args.tensile, hist_n=hist_n, method=args.method,
        progress=not args.no_progress and args.workers == 1 and args.scheduler is None)
    results = ensemble.run(task, n_real, seed=args.seed, workers=args.workers,
                           scheduler=args.scheduler, out=out, key=params,
                           progress=not args.no_progress,
                           desc=f"crossover realizations ({cost['networks']} networks each)")
    tables = crossover.ensemble_tables(results)
    for name in ("crossover", "correlation_values", "histogram_F", "histogram_q", "profile",
                 "fits"):
        write_frame(conform(f"crossover/{name}.csv", tables[name]), out / f"{name}.csv")
    write_run_json(out, args, **params, realizations=n_real, seed=args.seed, group=args.group,
              status="done")
    if not args.no_figures:
        write_figures(tables, out, group=args.figure_group, hist_n=hist_n,
                      correlation_group=args.group)
    return 0


def _announce(lx, ly, networks, todo, n_real, args) -> None:
    """One line on stderr before the run: the networks to solve and the time they will
    take, from a short timing on this machine (:func:`gnet.crossover.time_per_network`)."""
    per = crossover.time_per_network(lx, ly, method=args.method, top=args.top,
                                     elastic_n=args.elastic_n)
    parallel = 1 if args.scheduler is not None else min(args.workers, todo)
    seconds = per * networks * todo / parallel
    where = ("on the Dask cluster (timed here, one process)" if args.scheduler is not None
             else f"with {parallel} process(es)")
    print(f"gnet crossover: {todo} of {n_real} realization(s) to run, {networks} networks of "
          f"{lx} x {ly} each ({todo * networks:,} solves at {per * 1e3:.3g} ms): about "
          f"{_duration(seconds)} {where}", file=sys.stderr)


def _duration(seconds: float) -> str:
    for unit, size in (("days", 86400), ("hours", 3600), ("min", 60)):
        if seconds >= 2 * size:
            return f"{seconds / size:.3g} {unit}"
    return f"{seconds:.2g} s"


def write_figures(tables, out, *, group: str, hist_n, correlation_group: str = "all") -> None:
    from gnet.plots import crossover as plots
    from gnet.plots import save_figure

    if not tables["histogram_F"].empty:
        save_figure(plots.distributions(tables["histogram_F"], tables["histogram_q"],
                                        group=group, ns=hist_n), out / "distributions.png")
    save_figure(plots.correlations(tables["correlation_values"], group=correlation_group),
                out / "correlations.png")
    save_figure(plots.strain_deviation(tables["crossover"], tables["fits"]),
                out / "strain_deviation.png")

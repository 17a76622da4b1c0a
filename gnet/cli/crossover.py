"""``gnet crossover``: the iterated crossover from elastic networks to the q-model.

Runs :func:`gnet.crossover.realization` for every realization through
:func:`gnet.ensemble.run` (reproducible seeds, resumable under ``--out``), tabulates
with :func:`gnet.crossover.ensemble_tables` and draws the figures of
:mod:`gnet.plots.crossover`.
"""

from __future__ import annotations

import functools
import json
import logging

from gnet import crossover, ensemble
from gnet._files import ensure_out_dir, write_frame, write_text
from gnet._validate import as_int

log = logging.getLogger(__name__)


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "crossover", help="iterate elastic networks towards the q-model (paper Sec. IV.A.4)",
        description="Iterate k(n) = F(n-1) q / dY from the elastic network (n = 0) towards "
                    "the q-model and write crossover.csv, histogram_F.csv, histogram_q.csv, "
                    "profile.csv, fits.csv and figures into --out.")
    p.add_argument("--lx", type=int, default=16, help="columns (periodic), default 16")
    p.add_argument("--ly", type=int, default=500, help="rows, default 500")
    p.add_argument("--iterations", type=int, default=100, help="last iteration label, default 100")
    p.add_argument("--realizations", type=int, default=50, help="default 50")
    p.add_argument("--seed", type=int, default=0, help="root seed, default 0")
    p.add_argument("--out", required=True, help="output folder (also the resume cache)")
    p.add_argument("--top", choices=crossover.TOP_READINGS, default="sent",
                   help="how the top row's F enters the next network (default sent)")
    p.add_argument("--elastic-n", type=int, choices=(0, 1), default=0,
                   help="label of the elastic network (default 0)")
    p.add_argument("--tensile", choices=crossover.TENSILE_POLICIES, default="floor",
                   help="a node force F(n-1) <= 0: floor it at 1e-6 (default) or stop")
    p.add_argument("--hist-iterations", default=",".join(map(str, crossover.DEFAULT_HIST_N)),
                   help="comma-separated iterations kept for histograms and profiles")
    p.add_argument("--group", default="all",
                   help="layer group of the correlations in crossover.csv: all, top, bulk, bottom")
    p.add_argument("--figure-group", default="bottom",
                   help="layer group of the P(F), P(q) figure (paper: bottom)")
    p.add_argument("--method", default="auto", help="linear solver (auto, cholmod, splu, amg)")
    p.add_argument("--workers", type=int, default=1, help="local processes, default 1")
    p.add_argument("--scheduler", default=None, help="Dask scheduler address")
    p.add_argument("--no-figures", action="store_true", help="write tables only")
    p.add_argument("--no-progress", action="store_true", help="hide the progress bars")
    p.set_defaults(func=main)


def parse_int_list(name: str, text: str) -> tuple[int, ...]:
    try:
        values = tuple(int(v) for v in text.split(",") if v.strip())
    except ValueError:
        raise ValueError(f"{name}: expected comma-separated integers, got {text!r}") from None
    if any(v < 0 for v in values):
        raise ValueError(f"{name}: iteration labels are >= 0, got {text!r}")
    return values


def main(args) -> int:
    lx = as_int("--lx", args.lx, minimum=2)
    ly = as_int("--ly", args.ly, minimum=3)
    if args.iterations < args.elastic_n:
        raise ValueError(f"--iterations: expected an integer >= {args.elastic_n}, got "
                         f"{args.iterations}")
    n_real = as_int("--realizations", args.realizations, minimum=1)
    hist_n = parse_int_list("--hist-iterations", args.hist_iterations)
    if args.group not in ("all", "top", "bulk", "bottom"):
        raise ValueError(f"--group: expected all, top, bulk or bottom, got {args.group!r}")
    out = ensure_out_dir(args.out)
    params = {"command": "crossover", "lx": lx, "ly": ly, "n_iter": args.iterations,
              "top": args.top, "elastic_n": args.elastic_n, "tensile": args.tensile,
              "hist_n": list(hist_n),
              "method": args.method}
    task = functools.partial(
        crossover.realization, lx=lx, ly=ly, n_iter=args.iterations, top=args.top,
        elastic_n=args.elastic_n, tensile=args.tensile, hist_n=hist_n, method=args.method,
        progress=not args.no_progress and args.workers == 1 and args.scheduler is None)
    results = ensemble.run(task, n_real, seed=args.seed, workers=args.workers,
                           scheduler=args.scheduler, out=out, key=params,
                           progress=not args.no_progress, desc="crossover realizations")
    tables = crossover.ensemble_tables(results, group=args.group)
    for name in ("crossover", "crossover_groups", "histogram_F", "histogram_q", "profile",
                 "fits"):
        write_frame(tables[name], out / f"{name}.csv")
    write_text(out / "run.json", json.dumps({**params, "realizations": n_real,
                                             "seed": args.seed, "group": args.group},
                                            indent=2))
    if not args.no_figures:
        write_figures(tables, out, group=args.figure_group, hist_n=hist_n)
    return 0


def write_figures(tables, out, *, group: str, hist_n) -> None:
    from gnet.plots import crossover as plots
    from gnet.plots import save_figure

    if not tables["histogram_F"].empty:
        save_figure(plots.distributions(tables["histogram_F"], tables["histogram_q"],
                                        group=group, ns=hist_n), out / "distributions.png")
    save_figure(plots.correlations(tables["crossover"]), out / "correlations.png")
    save_figure(plots.strain_deviation(tables["crossover"], tables["fits"]),
                out / "strain_deviation.png")

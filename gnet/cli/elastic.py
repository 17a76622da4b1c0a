"""``gnet elastic``: the paper's elastic-regime lattice statistics (Sec. IV.A.2).

An ensemble of solved diamond-lattice spring networks per spring-constant distribution
(:func:`gnet.elastic.elastic_tables`), written into ``--out`` as the tables of
:func:`gnet.analysis.tables.lattice_tables` (``histogram_F.csv``, ``histogram_q.csv``,
``correlation_F.csv``, ``correlation_q.csv``, ``fits.csv``, ``summary.csv``, each with a
``dist`` column), the figures ``P_F.png``, ``C_F.png``, ``P_q.png``, ``C_q.png`` and
``run.json`` (parameters, timings, realizations reused from an earlier run).

The default, ``gnet elastic --out DIR``, is the paper's smaller run and takes seconds:
lx = 16, ly = 500, 50 realizations of each of the four distributions. The paper's wide
run is ``--lx 128 --realizations 25``. Finished realizations are saved under
``DIR/realizations/`` as they finish; running the same command again computes only the
missing ones.
"""

from __future__ import annotations

import time

from gnet import __version__, ensemble, lattice
from gnet._files import ensure_out_dir, write_frame
from gnet.cli import hold_out
from gnet.cli._options import add_lattice_arguments, check_memory, int_at_least
from gnet.cli._out import start_run, write_run_json
from gnet.schema import conform

DIST_CHOICES = (*lattice.DISTRIBUTIONS, "all")


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "elastic", help="elastic spring lattices: P(F), P(q), C_k(j) (paper Sec. IV.A.2)",
        description="Solve ensembles of elastic diamond-lattice spring networks and write "
                    "the paper's statistics (histograms, correlations, fits, summaries) and "
                    "figures into --out. The default is quick: lx=16, ly=500, 50 "
                    "realizations of each of the four spring-constant distributions.")
    add_lattice_arguments(p, realizations_help="realizations per distribution (default 50; "
                                               "the paper: 50 at lx=16, 25 at lx=128)")
    p.add_argument("--dist", choices=DIST_CHOICES, default="all",
                   help="spring-constant distribution, or 'all' for the four overlaid "
                        "(default all)")
    p.add_argument("--k-max", type=int_at_least(0), default=None,
                   help="largest vertical separation k of C_k(j) (default 20)")
    p.set_defaults(func=main)


def main(args) -> int:
    from gnet.analysis.histograms import layer_groups
    from gnet.elastic import cache_key, elastic_seed, elastic_tables

    dists = list(lattice.DISTRIBUTIONS) if args.dist == "all" else [args.dist]
    smallest = min(b - a for a, b in layer_groups(args.ly).values())
    if args.k_max is not None and args.k_max > smallest - 2:
        raise ValueError(f"--k-max: {args.k_max} is too large for --ly {args.ly} (layer groups "
                         f"of {smallest} rows); use --k-max {smallest - 2} (the largest it allows) "
                         "or a larger --ly")
    check_memory(f"--lx {args.lx} --ly {args.ly}", lattice.memory_estimate(args.lx, args.ly),
                 concurrent=min(args.workers, args.realizations),
                 kept=lattice.RECORD_BYTES_PER_NODE * args.lx * args.ly,
                 realizations=args.realizations,
                 fix="use a smaller --lx or --ly, fewer --realizations"
                     + (" or fewer --workers" if args.workers > 1 else ""))
    hold_out(args)  # one writer per --out folder, for the whole run
    out = ensure_out_dir(args.out)
    start_run(out, args)
    reused = {d: len(ensemble.saved(out, cache_key(args.lx, args.ly, d),
                                    elastic_seed(args.seed, d), args.realizations))
              for d in dists}
    t0 = time.perf_counter()
    tables = elastic_tables(args.lx, args.ly, dists, args.realizations, seed=args.seed,
                            workers=args.workers, scheduler=args.scheduler, out=out,
                            k_max=args.k_max, progress=not args.no_progress)
    t_run = time.perf_counter() - t0
    for name, df in tables.items():
        write_frame(conform(f"elastic/{name}.csv", df), out / f"{name}.csv")
    t1 = time.perf_counter()
    figures = [] if args.no_figures else _figures(tables, out)
    t_fig = time.perf_counter() - t1
    run = {"command": "elastic", "gnet": __version__, "lx": args.lx, "ly": args.ly,
           "dists": dists, "realizations": args.realizations, "seed": args.seed,
           "workers": args.workers, "scheduler": args.scheduler,
           "k_max": int(tables["correlation_F"]["k"].max()),
           "groups": {g: list(r) for g, r in tables["histogram_F"].attrs["groups"].items()},
           "reused_realizations": reused,
           "seconds": {"realizations_and_tables": round(t_run, 3), "figures": round(t_fig, 3)},
           "tables": [f"{n}.csv" for n in tables], "figures": figures, "status": "done"}
    write_run_json(out, args, **run)
    print(_report(tables, out))
    return 0


def _figures(tables, out) -> list[str]:
    from gnet.plots import lattice as plots
    from gnet.plots import save_figure

    figs = {
        "P_F.png": plots.plot_P_F(tables["histogram_F"]),
        "C_F.png": plots.plot_correlation(tables["correlation_F"]),
        "P_q.png": plots.plot_P_q(tables["histogram_q"], tables["fits"]),
        "C_q.png": plots.plot_correlation(tables["correlation_q"]),
    }
    for name, fig in figs.items():
        save_figure(fig, out / name)
    return list(figs)


def _report(tables, out) -> str:
    """A few lines per distribution: the numbers the paper quotes, bulk layers, fits
    weighted in linear space."""
    s = tables["summary"].groupby("dist", sort=False)
    c = tables["correlation_F"]
    c01 = c[(c.group == "bulk") & (c.k == 0) & (c.j == 1)].set_index("dist")
    f = tables["fits"]
    bulk = f[(f.group == "bulk") & (f.space == "linear")].set_index(
        ["dist", "quantity", "model", "parameter"])
    lines = [f"gnet elastic: tables and figures in {out}",
             f"{'dist':>14} {'C_0(1)':>8} {'sigma_q':>8} {'S (gauss)':>10} {'A (gamma)':>10} "
             f"{'B (gamma)':>10} {'tensile':>8}"]
    for d, g in s:
        def val(q, m, p, d=d):
            try:
                return f"{bulk.loc[(d, q, m, p), 'value']:.3f}"
            except KeyError:
                return "n/a"
        lines.append(f"{d:>14} {c01.loc[d, 'C']:8.3f} {g['sigma_q'].mean():8.3f} "
                     f"{val('F', 'gaussian', 'S'):>10} {val('F', 'gamma', 'A'):>10} "
                     f"{val('F', 'gamma', 'B'):>10} {g['tensile_fraction'].mean():8.4f}")
    return "\n".join(lines)

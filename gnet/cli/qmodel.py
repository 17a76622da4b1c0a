"""``gnet qmodel``: an ensemble of q-model lattices and its statistics.

Writes the tables of ``gnet elastic`` (:func:`gnet.analysis.tables.lattice_tables`:
histogram_F, histogram_q, correlation_F, correlation_q, fits, summary) and
``compare_qmodel.csv`` (P(F) against 4F e^{−2F}, :func:`gnet.qmodel.compare_density`),
plus a figure of P(F) and P̃(q). Realizations run through :func:`gnet.ensemble.run`
(reproducible seeds, resumable under ``--out``).
"""

from __future__ import annotations

import functools

import pandas as pd

from gnet import ensemble, qmodel
from gnet._files import ensure_out_dir, write_frame
from gnet.cli import hold_out
from gnet.cli._options import add_deprecated_alias, add_lattice_arguments, positive_float
from gnet.cli._out import start_run, write_run_json
from gnet.schema import conform

#: --q-width of --dist gaussian when not given (the paper's sigma_q = 0.25).
GAUSSIAN_WIDTH = 0.25


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "qmodel", help="q-model lattices: P(F), P(q), correlations (paper Sec. IV.A.1)",
        description="Propagate the q-model on lx x ly diamond lattices and write the "
                    "statistics tables and figures into --out.")
    add_lattice_arguments(p, realizations_help="realizations: independent lattices, each "
                          "with its own random q drawn from --seed; the tables average over "
                          "them (default 50)")
    p.add_argument("--dist", choices=qmodel.Q_DISTRIBUTIONS, default="uniform",
                   help="distribution of q (default uniform on (0, 1))")
    add_deprecated_alias(p, "--q-dist", "--dist", choices=qmodel.Q_DISTRIBUTIONS)
    p.add_argument("--q-width", type=positive_float, default=None,
                   help="with --dist gaussian: sigma of the gaussian q before truncation "
                        f"to (0, 1), default {GAUSSIAN_WIDTH}")
    p.set_defaults(func=main)


def cache_key(lx: int, ly: int, dist: str, q_width: float) -> dict:
    """The key of the saved realizations (:func:`gnet.ensemble.run`): the parameters
    (``dist`` under ``q_dist``, the column name of the tables) and the versions of the
    q-model's numbers and of the record format."""
    from gnet.analysis.tables import VERSION as RECORD_VERSION

    return {"command": "qmodel", "lx": lx, "ly": ly, "q_dist": dist, "q_width": q_width,
            "qmodel": qmodel.VERSION, "record": RECORD_VERSION}


def main(args) -> int:
    from gnet.analysis.tables import lattice_tables

    lx, ly, n_real = args.lx, args.ly, args.realizations
    if args.q_width is not None and args.dist != "gaussian":
        raise ValueError(f"--q-width: only meaningful with --dist gaussian (got --dist "
                         f"{args.dist}); drop --q-width or add --dist gaussian")
    q_width = GAUSSIAN_WIDTH if args.q_width is None else args.q_width
    hold_out(args)  # one writer per --out folder, for the whole run
    out = ensure_out_dir(args.out)
    params = cache_key(lx, ly, args.dist, q_width)
    start_run(out, args, **params)
    task = functools.partial(qmodel.record, lx=lx, ly=ly, dist=args.dist, q_width=q_width)
    records = ensemble.run(task, n_real, seed=args.seed, workers=args.workers,
                           scheduler=args.scheduler, out=out, key=params,
                           progress=not args.no_progress, desc="q-model realizations")
    tables = lattice_tables(records)
    for name, df in tables.items():
        write_frame(conform(f"qmodel/{name}.csv", df), out / f"{name}.csv")
    comp = qmodel.compare_density(tables["histogram_F"])
    write_frame(conform("qmodel/compare_qmodel.csv", comp), out / "compare_qmodel.csv")
    chi2 = pd.DataFrame([{"group": g, **v} for g, v in comp.attrs["chi2"].items()])
    write_frame(conform("qmodel/compare_qmodel_summary.csv", chi2),
                out / "compare_qmodel_summary.csv")
    write_run_json(out, args, **params, realizations=n_real, seed=args.seed, status="done")
    if not args.no_figures:
        from gnet.plots import crossover as plots
        from gnet.plots import save_figure

        for g in sorted(set(tables["histogram_F"]["group"])):
            save_figure(plots.distributions(tables["histogram_F"], tables["histogram_q"],
                                            group=g), out / f"distributions_{g}.png")
    return 0

"""``gnet study npi --out DIR [--quick | --full] [--workers W] [--seed S] [--no-progress]``:
what the paper's n ↔ Π result (c of Π_eq = c/n, the δS scale factor s) depends on.

Runs :func:`gnet.study.npi`: one network ensemble shared by every variant, MD packings
for a baseline and for variants that change one factor at a time (packings per
pressure, N, friction μ, rest protocol, contact law), and writes ``npi.csv`` (one row
per variant) and ``npi.png`` / ``npi.pdf``. Rerunning resumes: finished variants and
finished MD stages are not recomputed.

``gnet study topology --out DIR [--quick | --full] [--workers W] [--seed S]
[--no-progress]``: the persistence and community statistics of the elastic lattices, the
q-model, the iteration at n = 0 … 100 and the MD packings at their matched n
(:func:`gnet.study.topology.topology`); writes ``topology_study.csv`` and
``topology_study.png`` / ``.pdf``. Rerunning resumes.
"""

from __future__ import annotations

import argparse
import time

from gnet.cli._options import add_run_options, preset_option

#: The ``--help`` text of ``gnet study npi`` (plain: argparse shows no reST).
NPI_DESCRIPTION = (
    "Test the paper's n <-> Pi result for robustness: the c of Pi_eq = c/n and the dS "
    "scale factor s at n = 10 <-> 10 Pi0, for a baseline MD set-up and for variants that "
    "change one factor at a time (packings per pressure, N, friction mu, rest protocol, "
    "linear/Hertz), all against one network ensemble. Writes npi.csv (one row per "
    "variant) and npi.png/.pdf. --quick (default): N = 256, 9 pressures 0.1-100 Pi0, "
    "20 networks, 44 s on a quiet 2-core machine; --full: N = 1024 (and 4096), the "
    "paper's 14 pressures, 50 networks: 20 min for the N = 1024 variants on the same "
    "machine, hours for N = 4096. Rerunning resumes.")


#: The ``--help`` text of ``gnet study topology``.
TOPOLOGY_DESCRIPTION = (
    "The force network's shape along the crossover: total beta1 persistence, beta0 and "
    "beta1 at f = fbar, the bottleneck distance to the q-model's persistence diagram, and "
    "the number and mean size of force-chain communities (gamma = 1), for elastic "
    "lattices, the q-model, the iteration at every n of the grid and the MD packings at "
    "the n their P(F) matches (the matching of gnet study npi), each with its standard "
    "error over realizations. Writes topology_study.csv and topology_study.png/.pdf. "
    "--quick (default) and --full take the networks, pressures and baseline packings of "
    "gnet study npi's presets. Rerunning resumes.")


def _add_size(q, quick: str, full: str) -> None:
    size = q.add_mutually_exclusive_group()
    size.add_argument("--quick", dest="preset", action="store_const", const="quick", help=quick)
    size.add_argument("--full", dest="preset", action="store_const", const="full", help=full)
    size.add_argument("--preset", dest="preset", help=argparse.SUPPRESS)  # _tiny: tests


def register(subparsers) -> None:
    p = subparsers.add_parser("study", help="robustness studies of the paper's results",
                              description="Robustness studies of the paper's results.")
    sub = p.add_subparsers(dest="study", metavar="STUDY")
    sub.required = True
    for name, func, helps in (
            ("npi", main_npi, ("what c of Pi_eq = c/n and the dS scale factor depend on",
                               NPI_DESCRIPTION,
                               "N = 256, fewer pressures and variants (default; 44 s on a "
                               "quiet 2-core machine)",
                               "the paper's sizes and every variant (20 min for N = 1024 on a "
                               "quiet 2-core machine, hours for N = 4096; resumes)")),
            ("topology", main_topology, ("persistence and communities along the crossover, "
                                         "beside the MD packings at their matched n",
                                         TOPOLOGY_DESCRIPTION,
                                         "16 x 500 networks, 20 realizations, N = 256 packings "
                                         "at 9 pressures (default)",
                                         "50 realizations, N = 1024 packings at the paper's "
                                         "14 pressures (resumes)"))):
        q = sub.add_parser(name, help=helps[0], description=helps[1])
        _add_size(q, helps[2], helps[3])
        add_run_options(q, workers_help="the networks and MD packings",
                        seed_help="root seed, a non-negative integer (default 0)")
        q.set_defaults(func=func, preset="quick")


def _run(args, study, tables: list[str]):
    """Run ``study(out, preset, ...)`` as a command: the lock of ``--out`` for the whole
    run, ``run.json`` before and after; returns (table, seconds)."""
    from gnet._files import ensure_out_dir
    from gnet.cli import hold_out
    from gnet.cli._out import start_run, write_run_json

    hold_out(args)  # one writer per --out folder, for the whole run
    out = ensure_out_dir(args.out)
    start_run(out, args)
    t0 = time.perf_counter()
    table = study(out, args.preset, workers=args.workers, seed=args.seed,
                  progress=not args.no_progress)
    seconds = time.perf_counter() - t0
    write_run_json(out, args, status="done", seconds=round(seconds, 2), tables=tables)
    return table, seconds


def main_npi(args) -> int:
    from gnet import study

    table, seconds = _run(args, study.npi, ["npi.csv"])
    cols = ["variant", "c", "c_err", "s", "s_err", "best_n_at_Pi0", "chi2"]
    print(table[cols].to_string(index=False, float_format=lambda x: f"{x:.4g}"))
    print(f"gnet study npi {preset_option(args.preset)}: {seconds:.0f} s; "
          f"{len(table)} variants; table: {args.out}/npi.csv")
    return 0


def main_topology(args) -> int:
    from gnet.study.topology import topology

    table, seconds = _run(args, topology, ["topology_study.csv", "md_matches.csv"])
    print(_wide(table).to_string(float_format=lambda x: f"{x:.4g}"))
    print(f"gnet study topology {preset_option(args.preset)}: {seconds:.0f} s; "
          f"table: {args.out}/topology_study.csv")
    return 0


def _wide(table):
    """The printed summary: one row per system, a few statistics."""
    system = table["model"].where(table["model"].isin(["elastic", "qmodel"]),
                                  table["model"] + " n=" + table["n"].astype(str))
    system = system.where(table["model"] != "md", "md Pi=" + table["Pi"].map("{:g}".format)
                          + " n=" + table["n"].astype(str))
    wide = table.assign(system=system).pivot(index="system", columns="statistic",
                                              values="value")
    order = list(dict.fromkeys(system))
    return wide.loc[order, ["total_persistence_1", "bottleneck_1", "communities", "nodes"]]

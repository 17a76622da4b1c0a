"""``gnet study npi --out DIR [--quick | --full] [--workers W] [--seed S] [--no-progress]``:
what the paper's n ↔ Π result (c of Π_eq = c/n, the δS scale factor s) depends on.

Runs :func:`gnet.study.npi`: one network ensemble shared by every variant, MD packings
for a baseline and for variants that change one factor at a time (packings per
pressure, N, friction μ, rest protocol, contact law), and writes ``npi.csv`` (one row
per variant) and ``npi.png`` / ``npi.pdf``. Rerunning resumes: finished variants and
finished MD stages are not recomputed.
"""

from __future__ import annotations

import argparse
import time

from gnet.cli._options import add_run_options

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


def register(subparsers) -> None:
    p = subparsers.add_parser("study", help="robustness studies of the paper's results",
                              description="Robustness studies of the paper's results.")
    sub = p.add_subparsers(dest="study", metavar="STUDY")
    sub.required = True
    q = sub.add_parser("npi", help="what c of Pi_eq = c/n and the dS scale factor depend on",
                       description=NPI_DESCRIPTION)
    size = q.add_mutually_exclusive_group()
    size.add_argument("--quick", dest="preset", action="store_const", const="quick",
                      help="N = 256, fewer pressures and variants (default; 44 s on a quiet "
                           "2-core machine)")
    size.add_argument("--full", dest="preset", action="store_const", const="full",
                      help="the paper's sizes and every variant (20 min for N = 1024 on a quiet "
                           "2-core machine, hours for N = 4096; resumes)")
    size.add_argument("--preset", dest="preset", help=argparse.SUPPRESS)  # _tiny: tests
    add_run_options(q, workers_help="the networks and MD packings",
                    seed_help="root seed, a non-negative integer (default 0)")
    q.set_defaults(func=main_npi, preset="quick")


def main_npi(args) -> int:
    from gnet import study
    from gnet._files import ensure_out_dir
    from gnet.cli import hold_out
    from gnet.cli._out import start_run, write_run_json

    hold_out(args)  # one writer per --out folder, for the whole run
    out = ensure_out_dir(args.out)
    start_run(out, args)
    t0 = time.perf_counter()
    table = study.npi(out, args.preset, workers=args.workers, seed=args.seed,
                      progress=not args.no_progress)
    write_run_json(out, args, status="done", seconds=round(time.perf_counter() - t0, 2),
              tables=["npi.csv"])
    cols = ["variant", "c", "c_err", "s", "s_err", "best_n_at_Pi0", "chi2"]
    print(table[cols].to_string(index=False, float_format=lambda x: f"{x:.4g}"))
    print(f"gnet study npi --{args.preset}: {time.perf_counter() - t0:.0f} s; "
          f"{len(table)} variants; table: {out / 'npi.csv'}")
    return 0

"""``gnet paper --out DIR [--quick | --full] [--seed S] [--workers W]``: the whole paper in
one folder.

Runs every computation of Nguyen & Coppersmith (2000) through :func:`gnet.paper.run`
(elastic lattices, q-model, crossover, MD packings and their analysis, the n ↔ Π
comparison), draws every figure that has data (PNG and PDF) and writes ``report.md``:
one row per quantitative statement of the paper with gnet's value and a verdict (results:
agrees / inconclusive / disagrees / not comparable; inputs and set-up in their own table).
``--seed S`` (default 0) is the root of every part's seeds. ``--quick`` (default, four seed
sets) took 275–423 s on a 2-core AMD EPYC at load 3–4 with numba's kernels compiled
(README: a first run compiles them); ``--full`` uses the paper's sizes for two seed sets
(370 s on the same machine). Rerunning resumes: finished parts are loaded, not recomputed.
"""

from __future__ import annotations

import argparse
import time

from gnet import paper
from gnet.cli._options import add_run_options, preset_option

#: The ``--help`` text (plain: argparse shows no reST).
DESCRIPTION = (
    "Run every computation of Nguyen & Coppersmith (2000) (elastic lattices, q-model, "
    "crossover, MD packings and their analysis, the n <-> Pi comparison), draw every "
    "figure that has data (PNG and PDF) and write report.md: one row per quantitative "
    "statement of the paper with gnet's value and a verdict (agrees, inconclusive, "
    "disagrees, not comparable; inputs and set-up in their own table). --seed S (default "
    "0) is the root of every part's seeds; a folder holds one seed. --quick (default, four "
    "seed sets) took 275-423 s on a 2-core machine at load 3-4 with numba's kernels "
    "compiled (the README gives the first run's compile time); --full uses the paper's "
    "sizes for two seed sets (370 s on the same machine). Rerunning resumes: finished "
    "parts are loaded, not recomputed.")


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "paper", help="run the whole paper and write report.md with every figure",
        description=DESCRIPTION)
    size = p.add_mutually_exclusive_group()
    size.add_argument("--quick", dest="preset", action="store_const", const="quick",
                      help="reduced sizes, four seed sets (default; 275-423 s on 2 cores "
                           "at load 3-4, numba's kernels compiled)")
    size.add_argument("--full", dest="preset", action="store_const", const="full",
                      help="the paper's sizes and counts, two seed sets (370 s on the "
                           "same machine)")
    size.add_argument("--preset", dest="preset", help=argparse.SUPPRESS)  # tiny: tests
    add_run_options(p, workers_help="ensembles and MD runs",
                    seed_help="root seed of every part (default 0); two seeds need two folders")
    p.set_defaults(func=main, preset="quick")


def main(args) -> int:
    t0 = time.perf_counter()
    res = paper.run(args.out, args.preset, seed=args.seed, workers=args.workers,
                    progress=not args.no_progress)
    counts = paper.counts_text(paper.verdict_counts(res["claims"]))
    resumed = f" (resumed: {', '.join(res['resumed'])})" if res["resumed"] else ""
    seconds = time.perf_counter() - t0
    print(f"gnet paper {preset_option(args.preset)} --seed {args.seed}: {seconds:.0f} s"
          f"{resumed}; {counts}; report: {res['report']}")
    return 0

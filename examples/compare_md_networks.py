"""The paper's Sec. V in miniature: match P(F) of MD packings to iterated networks.

    python examples/compare_md_networks.py [--realizations R] [--discs N]

Iterates R small networks (16 x 200, n = 0..100) and compresses one packing of N discs
(default 256) at 1, 10 and 100 Π₀, then pairs every pressure with the iteration of most
similar P(F), fits Π_eq/Π₀ = c/n (the paper: c = 100), scales δS_N onto δS_MD at
n = 10 ↔ 10 Π₀ (the paper: 0.030) and tabulates C_0(1), C_2(0) of both systems. Wall time
on 2 cores with numba's kernels compiled: 4.2 s quiet (2026-12-15), 7.9 s at load 2–6, 69 s
at load 17 (2026-12-20); a first run compiles the kernels first (README); ``gnet paper``
does the same at the paper's sizes.
"""

import argparse
import functools

import pandas as pd

from gnet import crossover, ensemble
from gnet.analysis import compare
from gnet.analysis.packing import packing_tables
from gnet.md import compress

parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
parser.add_argument("--realizations", type=int, default=6)
parser.add_argument("--discs", type=int, default=256)
args = parser.parse_args()

grid = (0, 1, 2, 5, 10, 20, 50, 100)  # iterations whose P(F) are kept
task = functools.partial(crossover.realization, lx=16, ly=200, n_iter=100, hist_n=grid)
net = crossover.ensemble_tables(ensemble.run(task, args.realizations, seed=0, progress=False))

packings = compress(args.discs, seed=0, stages=(1, 10, 100), progress=False)
md = packing_tables([p.to_network() for p in packings],
                    pressures=[p.meta["pressure_ratio"] for p in packings])

# P(F) of the bottom layers (paper: 401-500) against the packings' P(F); the lattice bins
# (width 0.05) and the packing bins (0.1 from 0) are put on one grid by align=True
hN = net["histogram_F"].query("group == 'bottom'")
match = compare.match_iterations(hN, md["histogram_F"], align=True)
print(match.best[["Pi", "n", "n_low", "n_high", "distance", "error"]].to_string(index=False))

mapping = compare.fit_pressure_mapping(match.best)
print(mapping[["model", "parameter", "value", "error", "pairs"]].to_string(index=False))

scale = compare.scale_deviation(net["crossover"], md["packings"],
                                pd.DataFrame({"Pi": [10.0], "n": [10]}))
print("s at n = 10 <-> 10 Pi0:", f"{scale['s'].iloc[0]:.3g} ± {scale['s_err'].iloc[0]:.2g}",
      "(paper 0.030)")

md_corr = pd.concat([md["correlation_F"], md["correlation_q"]])
net_corr = net["correlation_values"].query("group == 'all'")
corr = compare.correlation_comparison(net_corr, md_corr, mapping, n0_pressure=100)
corr = corr[(corr["system"] == "MD") | corr["n"].isin(grid)]
corr["value"] = [compare.CORRELATION_VALUES[key]
                 for key in zip(corr["quantity"], corr["k"], corr["j"])]
wide = corr.pivot_table(index=["system", "Pi"], columns="value", values="C")
print(wide.round(3).to_string())

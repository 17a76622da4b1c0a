"""A small MD packing: compress 256 discs at Π₀ and 10 Π₀, draw the contact networks.

    python examples/md_packing.py [out_dir] [--no-progress]   (out_dir: results/md_packing)

Takes a few seconds (3.1 s measured 2026-12-15 on a quiet 2-core machine with a warm
numba cache; Π₀ is searched from δR = 6.25e-4 first). For the paper's
1024 discs and all stages use ``gnet md --n 1024 --out DIR``.
"""

import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from gnet.md import compress
from gnet.plots.network import draw_network

parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
parser.add_argument("out", nargs="?", default="results/md_packing")
parser.add_argument("--no-progress", action="store_true", help="hide the progress bars")
args = parser.parse_args()
out = args.out
packings = compress(256, law="linear", seed=0, stages=[1, 10], out=out,
                    progress=not args.no_progress)
fig, axes = plt.subplots(1, 2, figsize=(11, 5.5))
for pk, ax in zip(packings, axes):
    draw_network(pk.to_network(), ax, title=f"Π = {pk.meta['pressure_ratio']:g} Π₀: "
                                            f"δR = {pk.delta_R:.2e}, Z = {pk.Z:.2f}")
fig.savefig(f"{out}/networks.png", dpi=100, bbox_inches="tight")
for pk in packings:
    s = pk.summary()
    print(f"Π = {s['pressure_ratio']:g} Π₀ = {s['pressure']:.3e} K: δR = {s['delta_R']:.2e}, "
          f"N_C = {s['contacts']}, Z = {s['Z']:.2f}, {s['steps']} MD + {s['quench_steps']} "
          f"quench steps, rest: {s['met']}, quench {s['quench']}")

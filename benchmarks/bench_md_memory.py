"""What a finished MD stage keeps in memory, per disc, measured (tracemalloc).

    python benchmarks/bench_md_memory.py [--n 256,1024] [--stages 1,2,0.5] [--pi0 3.45e-4]

For each N, :func:`gnet.md.compress` runs the stages at the given Π₀ (no Π₀ search) under
``tracemalloc`` (numpy's and numba's arrays are both traced). The packings it returns are
what :func:`gnet.md.compress` holds of every finished stage while the next one runs: the
traced memory with them alive minus that after they are dropped, per disc and per stage,
is the measured counterpart of :data:`gnet.md.protocol.STAGE_BYTES_PER_DISC`. The traced
peak of the run, per disc, is printed beside the size model's
``SIMULATION_BYTES_PER_DISC + STAGE_BYTES_PER_DISC * n_stages``. Prints one markdown row
per N and the load average.
"""

from __future__ import annotations

import argparse
import gc
import os
import time
import tracemalloc

from gnet.md import compress
from gnet.md.protocol import SIMULATION_BYTES_PER_DISC, STAGE_BYTES_PER_DISC


def measure(n: int, stages: list[float], pi0: float) -> dict:
    gc.collect()
    tracemalloc.start()
    base = tracemalloc.get_traced_memory()[0]
    t0 = time.perf_counter()
    packings = compress(n, seed=0, stages=stages, pi0=pi0, progress=False)
    seconds = time.perf_counter() - t0
    gc.collect()
    held, peak = tracemalloc.get_traced_memory()
    contacts = sum(len(p.contacts) for p in packings) / len(packings)
    del packings
    gc.collect()
    after = tracemalloc.get_traced_memory()[0]
    tracemalloc.stop()
    k = len(stages)
    return {"n": n, "stages": k, "stage_bytes_per_disc": (held - after) / k / n,
            "peak_bytes_per_disc": (peak - base) / n,
            "model_peak_bytes_per_disc": SIMULATION_BYTES_PER_DISC + STAGE_BYTES_PER_DISC * k,
            "contacts_per_disc": contacts / n, "seconds": seconds}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--n", default="256,1024")
    p.add_argument("--stages", default="1,2,0.5")
    p.add_argument("--pi0", type=float, default=3.45e-4)
    args = p.parse_args()
    stages = [float(s) for s in args.stages.split(",")]
    compress(16, seed=0, stages=[1], pi0=6e-4, progress=False)  # numba's compilation: untraced
    print("| N | stages | kept per disc and stage (B) | traced peak per disc (B) | "
          "model peak per disc (B) | contacts per disc | s |")
    print("|---|---|---|---|---|---|---|")
    for n in (int(float(x)) for x in args.n.split(",")):
        r = measure(n, stages, args.pi0)
        print(f"| {r['n']} | {r['stages']} | {r['stage_bytes_per_disc']:.0f} | "
              f"{r['peak_bytes_per_disc']:.0f} | {r['model_peak_bytes_per_disc']:.0f} | "
              f"{r['contacts_per_disc']:.2f} | {r['seconds']:.0f} |", flush=True)
    print(f"load average {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()

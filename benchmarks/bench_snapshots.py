"""Speed of reading a run snapshot by snapshot (``python benchmarks/bench_snapshots.py``).

A LAMMPS ``dump custom`` text file of ``frames`` snapshots of ``n`` discs (``id type x y z
radius vx vy``, numbers printed as LAMMPS's ``%g``) is written to a temporary folder,
then read in the same process by:

* gnet: :func:`gnet.io.snapshots.index_lammps_dump` once, then
  :func:`gnet.io.snapshots.read_block` for every snapshot (the path of ``gnet.io.frames``);
* gnet on the same file gzipped (level 6): ``read_block`` for each snapshot (each inflates
  from the checkpoint before it) and :func:`gnet.io.snapshots.iter_blocks` (one pass);
* ``pandas.read_csv`` with ``skiprows``/``nrows`` per snapshot, positions taken from
  the same index (what one writes without a byte index: every call re-scans the file
  from its start);
* ``pandas.read_csv`` of each block's bytes alone (the parse only, the floor of what an
  index can give), ``numpy.loadtxt`` of them and gnet's own parser of them
  (:func:`gnet.io.numeric.parse_numbers`, what ``read_block`` runs on a block);
* with ``--mdanalysis DIR`` (a folder MDAnalysis is installed in, e.g. by ``pip install
  --target DIR --no-deps mdanalysis ...``), MDAnalysis's ``LAMMPSDUMP`` reader in a
  subprocess: the universe (it indexes the frames) and every frame's positions.

Reported: MB/s over the file and frames/s, and each time as a ratio to gnet's; best of a
few repeats (the machine is shared, so absolute times vary; no timed asserts).
"""

from __future__ import annotations

import argparse
import functools
import gzip
import io
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd
from _timing import best  # benchmarks/_timing.py (scripts run from this folder)

from gnet.io.snapshots import index_lammps_dump, iter_blocks, read_block

try:  # gnet's own block parser (absent from trees before it, for before/after runs)
    from gnet.io.numeric import parse_numbers
except ImportError:
    parse_numbers = None

COLUMNS = "id type x y z radius vx vy"


def write_dump(path: Path, n: int, frames: int, seed: int = 0) -> None:
    """A dump custom file of ``frames`` snapshots of ``n`` random discs in a 2D box."""
    rng = np.random.default_rng(seed)
    side = float(np.sqrt(n))
    with open(path, "w") as fh:
        for k in range(frames):
            fh.write(f"ITEM: TIMESTEP\n{1000 * k}\nITEM: NUMBER OF ATOMS\n{n}\n"
                     f"ITEM: BOX BOUNDS pp ff pp\n0 {side:g}\n-1 {side:g}\n-0.5 0.5\n"
                     f"ITEM: ATOMS {COLUMNS}\n")
            xy = rng.random((n, 2)) * side
            v = rng.normal(size=(n, 2))
            table = np.column_stack([np.arange(1, n + 1), np.ones(n), xy, np.zeros(n),
                                     0.4 + 0.2 * rng.random(n), v])
            np.savetxt(fh, table, fmt="%d %d %g %g %g %g %g %g")


def gnet_read(path):
    index = index_lammps_dump(path)
    return [read_block(index, k)[2] for k in range(len(index))]


def gnet_iter(path):
    return [data for _, _, data in iter_blocks(index_lammps_dump(path))]


def pandas_skiprows(path, index):
    out = []
    for k in range(len(index)):
        out.append(pd.read_csv(path, sep=" ", header=None, skiprows=int(index.data_line[k]) - 1,
                               nrows=int(index.rows[k]), engine="c").to_numpy())
    return out


def blocks_of(path, index):
    raw = Path(path).read_bytes()
    return [raw[a:a + b] for a, b in zip(index.data_start, index.data_length)]


MDA_CODE = """
import sys, time, json
import MDAnalysis as mda
t = time.perf_counter()
u = mda.Universe(sys.argv[1], format="LAMMPSDUMP", topology_format="LAMMPSDUMP")
t_open = time.perf_counter() - t
total = 0.0
for ts in u.trajectory:
    total += float(ts.positions[:, 0].sum())
print(json.dumps({"open_s": t_open, "total_s": time.perf_counter() - t,
                  "frames": len(u.trajectory), "version": mda.__version__}))
"""


def mdanalysis(path, folder, repeat=3):
    env = dict(os.environ, PYTHONPATH=str(folder))
    runs = []
    for _ in range(repeat):
        done = subprocess.run([sys.executable, "-c", MDA_CODE, str(path)], env=env,
                              capture_output=True, text=True, check=False)
        if done.returncode:
            return {"error": done.stderr.strip().splitlines()[-1:]}
        runs.append(json.loads(done.stdout))
    return min(runs, key=lambda r: r["total_s"])


def bench(n=20000, frames=20, mda_folder=None, clock=time.perf_counter):
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "run.dump"
        write_dump(path, n, frames)
        mb = path.stat().st_size / 1e6
        gz = Path(tmp) / "run.dump.gz"
        gz.write_bytes(gzip.compress(path.read_bytes(), compresslevel=6, mtime=0))
        index = index_lammps_dump(path)
        blocks = blocks_of(path, index)
        ncols = len(COLUMNS.split())
        timed = functools.partial(best, clock=clock)
        times = {
            "gnet index": timed(lambda: index_lammps_dump(path)),
            "gnet index + read_block": timed(lambda: gnet_read(path)),
            "gnet .gz: index + read_block": timed(lambda: gnet_read(gz)),
            "gnet .gz: index + iter_blocks": timed(lambda: gnet_iter(gz)),
            "pandas.read_csv skiprows/nrows": timed(lambda: pandas_skiprows(path, index), 2),
            "pandas.read_csv of the blocks": timed(lambda: [pd.read_csv(
                io.BytesIO(b), sep=" ", header=None, engine="c").to_numpy() for b in blocks]),
            "numpy.loadtxt of the blocks": timed(lambda: [np.loadtxt(io.BytesIO(b), ndmin=2)
                                                          for b in blocks], 1),
        }
        if parse_numbers is not None:
            times["gnet parse_numbers of the blocks"] = timed(lambda: [
                parse_numbers(b, n, ncols) for b in blocks])
        gz_mb = gz.stat().st_size / 1e6
        check = gnet_read(path)
        assert all(a.shape == (n, ncols) for a in check) and len(check) == frames
        extra = {}
        if mda_folder is not None:
            extra = mdanalysis(path, mda_folder)
            if "total_s" in extra:
                times["MDAnalysis LAMMPSDUMP (subprocess)"] = extra["total_s"]
    ref = times["gnet index + read_block"]
    rows = {name: {"s": t, "MB/s": mb / t, "frames/s": frames / t, "ratio to gnet": t / ref}
            for name, t in times.items()}
    return {"file_MB": mb, "gz_MB": gz_mb, "frames": frames, "discs": n, "rows": rows,
            "mdanalysis": extra}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--discs", type=int, default=20000)
    parser.add_argument("--frames", type=int, default=20)
    parser.add_argument("--mdanalysis", type=Path, default=None,
                        help="a folder that MDAnalysis is installed in (pip --target)")
    parser.add_argument("--cpu", action="store_true",
                        help="time the CPU of this process instead of the wall clock "
                        "(steadier on a loaded machine; MDAnalysis stays wall-clock)")
    args = parser.parse_args(argv)
    t = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    out = bench(args.discs, args.frames, args.mdanalysis,
                time.process_time if args.cpu else time.perf_counter)
    print(f"{t}: {out['frames']} snapshots of {out['discs']} discs, {out['file_MB']:.1f} MB "
          f"({out['gz_MB']:.1f} MB gzipped; MB/s below are of the text)")
    print(f"{'reader':38s} {'s':>8s} {'MB/s':>8s} {'frames/s':>9s} {'x gnet':>7s}")
    for name, r in out["rows"].items():
        print(f"{name:38s} {r['s']:8.3f} {r['MB/s']:8.1f} {r['frames/s']:9.1f} "
              f"{r['ratio to gnet']:7.2f}")
    if out["mdanalysis"]:
        print("MDAnalysis:", json.dumps(out["mdanalysis"]))


if __name__ == "__main__":
    main()

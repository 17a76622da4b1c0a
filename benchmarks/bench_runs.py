"""Speed and memory of ``gnet analyze RUN --frames all`` (``python benchmarks/bench_runs.py``).

A LAMMPS run of ``frames`` snapshots of ``discs`` discs is written to a temporary folder as
one multi-snapshot ``dump custom`` file (particles) and one multi-snapshot ``dump local``
file (contacts ``i j fn dx dy dist``, read with ``--wall-types 2``). The generator of
``bench_snapshots.py`` writes random, non-touching discs without contacts, so the run is
built from a regular packing instead: :func:`gnet.packings.triangular_packing` written by
:func:`gnet.io.write_lammps` once per frame, every contact force multiplied by
``1 + 0.2·N(0, 1)`` (clipped at 0.05; a different draw per frame), the frames concatenated.

Each configuration runs the CLI (``gnet.cli.main(["analyze", RUN, "--frames", "all",
...])``, the tables and ``frames.csv`` written, no figures) in a fresh child Python, which
reports its wall-clock time and its peak RSS (``resource.getrusage(RUSAGE_SELF)``); the
peak RSS of the processes it starts (the forkserver and the workers of ``--workers 2``) is
their ``VmHWM``, sampled by this script every 0.2 s, and that of the Dask workers their
own ``getrusage`` at the end (``Client.run``):

* ``--workers 1`` (serial, the reference of every ratio);
* ``--workers 2`` (two local processes);
* ``--scheduler ADDR`` of a ``distributed.LocalCluster(n_workers=2, threads_per_worker=1)``
  started by this script;
* ``--frames first``: one frame of the same run, for the peak RSS of one frame;
* the library path alone, :func:`gnet.runs.read_spec` + :func:`gnet.runs.run_tables`
  (``workers=1`` and ``2``, no records, nothing written): the frame-parallel part of the
  CLI, without its serial tail (the contact lifetimes, which read every frame again, and
  the writing of the tables).

Every speed-up is over the serial CLI run (``--workers 1``), the library rows' too.

Reported: seconds, frames/s, the speed-up over the serial run and the peak RSS, in a table
and in ``benchmarks/runs.json``. One run of each (the analysis of a run is minutes); the
machine is shared, so absolute times vary: ratios in the same run only, no timed asserts.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # this checkout's gnet, not an installed one

from gnet.io import write_lammps  # noqa: E402
from gnet.packings import triangular_packing  # noqa: E402

COLUMNS = "i,j,fn,dx,dy,dist"

CHILD = """
import json, resource, sys, time
sys.path.insert(0, sys.argv[1])
import gnet
argv = json.loads(sys.argv[2])
t = time.perf_counter()
if argv[0] == "run_tables":  # the library path: gnet.runs, no records, nothing written
    from gnet.runs import read_spec, run_tables
    dump, local, frames, workers, out = argv[1:]
    run = read_spec(dump, local, format="lammps",
                    options=dict(wall_types=[2], columns="%s"))
    tables = run_tables(run, frames=frames, workers=workers, analysis=dict(friction="no"))
    s = time.perf_counter() - t
    code = 0
    import pathlib
    pathlib.Path(out).mkdir()
    tables["frames"].to_csv(pathlib.Path(out) / "frames.csv", index=False)
else:
    from gnet.cli import main
    code = main(argv)
    s = time.perf_counter() - t
self_kb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
print(json.dumps({"s": s, "code": code, "rss_self_MB": self_kb / 1024,
                  "gnet": gnet.__file__}))
""" % COLUMNS


def write_run(folder: Path, frames: int, discs: int, seed: int = 0) -> tuple[Path, Path]:
    """``run.dump`` and ``run.local`` in ``folder``: ``frames`` snapshots of a triangular
    packing of about ``discs`` discs (``nx = 2·ny``), the forces perturbed per frame."""
    ny = max(2, int(round(np.sqrt(discs / 2))))
    nx = max(3, int(round(discs / ny)))
    base = triangular_packing(nx, ny)
    rng = np.random.default_rng(seed)
    dump, local = folder / "run.dump", folder / "run.local"
    part, cont = folder / "frame.dump", folder / "frame.local"
    with open(dump, "wb") as fd, open(local, "wb") as fl:
        for k in range(frames):
            scale = np.clip(1 + 0.2 * rng.standard_normal(base.n_edges), 0.05, None)
            write_lammps(base.with_forces(base.force * scale), part, cont, timestep=1000 * k)
            fd.write(part.read_bytes())
            fl.write(cont.read_bytes())
    part.unlink()
    cont.unlink()
    return dump, local


def _descendants(pid: int) -> list[int]:
    """The processes below ``pid`` (``/proc/PID/task/TID/children``)."""
    out, todo = [], [pid]
    while todo:
        p = todo.pop()
        for task in Path(f"/proc/{p}/task").glob("*"):
            try:
                kids = [int(c) for c in (task / "children").read_text().split()]
            except OSError:
                continue
            out += kids
            todo += kids
    return out


def _hwm_mb(pid: int) -> float | None:
    """VmHWM (peak RSS) of ``pid`` in MB, None once it is gone."""
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024
    except OSError:
        return None
    return None


def analyze(dump: Path, local: Path, out: Path, frames: str, extra: list[str],
            library: bool = False) -> dict:
    """One ``gnet analyze`` (``library``: :func:`gnet.runs.run_tables` alone, ``extra`` =
    ``[workers]``) in a child Python: its time, its peak RSS and that of the processes it
    starts (local workers and their forkserver: VmHWM sampled every 0.2 s)."""
    argv = (["run_tables", str(dump), str(local), frames, *extra, str(out)] if library else
            ["analyze", str(dump), "--contacts", str(local), "--format", "lammps",
             "--wall-types", "2", "--local-columns", COLUMNS, "--frames", frames,
             "--friction", "no",  # a file of normal forces: its friction is not known
             "--no-figures", "--no-progress", "--out", str(out), *extra])
    env = dict(os.environ, PYTHONPATH=str(ROOT), MPLBACKEND="Agg")
    child = subprocess.Popen([sys.executable, "-c", CHILD, str(ROOT), json.dumps(argv)],
                             cwd=ROOT, env=env, stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True)
    peaks: dict[int, float] = {}
    stop = threading.Event()

    def sample():
        while not stop.wait(0.2):
            for pid in _descendants(child.pid):
                hwm = _hwm_mb(pid)
                if hwm is not None:
                    peaks[pid] = max(peaks.get(pid, 0.0), hwm)

    sampler = threading.Thread(target=sample, daemon=True)
    sampler.start()
    stdout, stderr = child.communicate()
    stop.set()
    sampler.join()
    res = json.loads(stdout.strip().splitlines()[-1]) if not child.returncode else {}
    if child.returncode or res.get("code"):
        raise RuntimeError(f"gnet analyze {extra} failed:\n{stderr[-3000:]}")
    if Path(res["gnet"]).resolve().parent.parent != ROOT:
        raise RuntimeError(f"the child imported {res['gnet']}, not this checkout's gnet")
    res.update({"subprocesses": len(peaks),
                "rss_subprocess_max_MB": max(peaks.values(), default=0.0),
                "rss_subprocess_sum_MB": sum(peaks.values()),
                "rss_subprocesses_MB": sorted(peaks.values())})
    frames_csv = pd.read_csv(out / "frames.csv")
    res.update({"analysed": int((frames_csv["status"] == "analysed").sum()),
                "N_mean": float(frames_csv["N"].mean()),
                "N_C_mean": float(frames_csv["N_C"].mean())})
    shutil.rmtree(out)  # the per-frame records too: the next run must not resume
    return res


def dask_cluster():
    """A local Dask cluster of 2 single-threaded worker processes importing this gnet."""
    from distributed import Client, LocalCluster

    os.environ["PYTHONPATH"] = str(ROOT)
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None,
                           processes=True)
    client = Client(cluster)

    def where():
        import gnet

        return gnet.__file__

    paths = set(client.run(where).values())
    if {str(Path(p).resolve().parent.parent) for p in paths} != {str(ROOT)}:
        raise RuntimeError(f"the Dask workers import {paths}, not this checkout's gnet")
    return cluster, client


def worker_rss(client) -> float:
    """The largest peak RSS of the Dask workers (MB, ``ru_maxrss``)."""
    def peak():
        import resource

        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024

    return max(client.run(peak).values())


#: The rows of the table, by the names --only takes.
ROWS = {"one": "one frame (--frames first)", "serial": "serial (--workers 1)",
        "w2": "2 workers (--workers 2)", "lib1": "library: run_tables, workers=1",
        "lib2": "library: run_tables, workers=2", "dask": "Dask LocalCluster 2x1 (--scheduler)"}


def bench(frames: int, discs: int, only=tuple(ROWS)) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        t = time.perf_counter()
        dump, local = write_run(tmp, frames, discs)
        gen_s = time.perf_counter() - t
        sizes = {"dump_MB": dump.stat().st_size / 1e6, "local_MB": local.stat().st_size / 1e6}
        rows = {}
        plain = {"one": ("first", []), "serial": ("all", ["--workers", "1"]),
                 "w2": ("all", ["--workers", "2"]), "lib1": ("all", [1]), "lib2": ("all", [2])}
        for name in [n for n in plain if n in only]:
            spec, extra = plain[name]
            rows[ROWS[name]] = analyze(dump, local, tmp / name, spec, extra,
                                       library=name.startswith("lib"))
            shutil.rmtree(tmp / name, ignore_errors=True)  # a 2 GB run's tables are large
        if "dask" in only:
            cluster, client = dask_cluster()
            try:
                rows[ROWS["dask"]] = analyze(dump, local, tmp / "d", "all",
                                             ["--scheduler", cluster.scheduler_address])
                rows[ROWS["dask"]]["rss_dask_worker_MB"] = worker_rss(client)
            finally:
                client.close()
                cluster.close()
    ref = rows[ROWS["serial"]]["s"]
    for name, r in rows.items():
        n = 1 if name.startswith("one frame") else frames
        r.update({"frames": n, "frames/s": n / r["s"],
                  "speed-up": None if n == 1 else ref / r["s"]})
        del r["gnet"], r["code"]
        if r["analysed"] != n:
            raise RuntimeError(f"{name}: {r['analysed']} of {n} frames analysed")
    one = rows[ROWS["one"]]["rss_self_MB"]
    serial = rows[ROWS["serial"]]["rss_self_MB"]
    return {"frames": frames, "discs": discs, "generate_s": gen_s, **sizes, "rows": rows,
            "rss_serial_over_one_frame": serial / one}


def load() -> str:
    return " ".join(Path("/proc/loadavg").read_text().split()[:3])


def cpu_model() -> str:
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True, check=False).stdout
        return next(line.split(":", 1)[1].strip() for line in out.splitlines()
                    if line.startswith("Model name"))
    except (OSError, StopIteration):
        return platform.processor()


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=200)
    parser.add_argument("--discs", type=int, default=20000)
    parser.add_argument("--quick", action="store_true",
                        help="a small run (10 frames of 2 000 discs) to check the script")
    parser.add_argument("--json", type=Path, default=Path(__file__).with_name("runs.json"))
    parser.add_argument("--only", default=",".join(ROWS),
                        help=f"rows to run, of {','.join(ROWS)} (one and serial always)")
    args = parser.parse_args(argv)
    only = {"one", "serial", *args.only.split(",")}
    if only - set(ROWS):
        parser.error(f"--only: unknown rows {sorted(only - set(ROWS))}; choose of {list(ROWS)}")
    if args.quick:
        args.frames, args.discs = 10, 2000
    started = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    before = load()
    out = bench(args.frames, args.discs, only)
    out.update({"started": started, "load_before": before, "load_after": load(),
                "cpu": cpu_model(), "cpus": os.cpu_count(), "quick": args.quick})
    print(f"{started}, {out['cpu']} ({out['cpus']} CPUs), load {before} -> "
          f"{out['load_after']}")
    print(f"{out['frames']} frames of {out['discs']} discs: run.dump {out['dump_MB']:.0f} MB, "
          f"run.local {out['local_MB']:.0f} MB (written in {out['generate_s']:.0f} s)")
    print(f"{'gnet analyze':38s} {'s':>8s} {'frames/s':>9s} {'speed-up':>9s} "
          f"{'peak RSS MB':>12s} {'procs':>5s} {'proc max MB':>12s}")
    for name, r in out["rows"].items():
        up = "" if r["speed-up"] is None else f"{r['speed-up']:.2f}"
        print(f"{name:38s} {r['s']:8.1f} {r['frames/s']:9.2f} {up:>9s} "
              f"{r['rss_self_MB']:12.0f} {r['subprocesses']:5d} {r['rss_subprocess_max_MB']:12.0f}")
    serial = out["rows"][ROWS["serial"]]
    print(f"every frame analysed: N = {serial['N_mean']:.0f}, N_C = {serial['N_C_mean']:.0f} "
          "on average (frames.csv)")
    if ROWS["dask"] in out["rows"]:
        print(f"peak RSS of a Dask worker: "
              f"{out['rows'][ROWS['dask']]['rss_dask_worker_MB']:.0f} MB")
    print(f"serial run / one frame: {out['rss_serial_over_one_frame']:.1f}x")
    args.json.write_text(json.dumps(out, indent=1) + "\n")
    print(f"written {args.json}")


if __name__ == "__main__":
    main()

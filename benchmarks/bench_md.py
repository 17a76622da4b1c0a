"""MD speed: steps per second for N = 1024, 4096, 16384, the numba force loop against
the numpy reference in the same process, memory at N = 16384, and (optionally) the time
to rest at Π₀ for N = 1024.

    python benchmarks/bench_md.py [--steps 2000] [--rest] [--pi0 3.45e-4]
    python benchmarks/bench_md.py --lammps /path/to/venv/bin/python --packing DIR

``--lammps`` compares against single-core LAMMPS (GRANULAR ``pair gran/hooke``, the same
discs, radii, positions, walls (fixed ``wall/gran``) and time step, started from the gnet
packing in DIR), run through the PyPI ``lammps`` package installed in its own venv, never
as a gnet dependency: ``python3 -m venv V && V/bin/pip install lammps``. (Its wheel needs
``libmpi.so.12``: on Debian ``apt-get install libmpich12`` and a symlink
``libmpi.so.12 -> libmpich.so.12`` in ``V/mpilib`` or on ``LD_LIBRARY_PATH``.)

Steps per second are measured twice per N: while the walls compress the initial
(dilute) configuration, and on a jammed packing (N = 1024 only, from ``--rest``).
The machine has 2 cores shared with other work: figures vary with the load.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from gnet.md import MDParams, Simulation, initial_state, relax
from gnet.md.forces import forces_reference


def steps_per_second(sim: Simulation, steps: int) -> float:
    sim.run(10)  # compile / warm up
    t = time.perf_counter()
    sim.run(steps)
    return steps / (time.perf_counter() - t)


def force_ratio(sim: Simulation, repeat: int = 3) -> tuple[float, float]:
    """Seconds per force evaluation: numba (one step includes it) vs numpy reference."""
    p = sim.params
    kw = dict(law=p.law, k_dd=0.5, k_dw=0.5, mu=p.mu, g_t=p.damping_trans, g_a=p.damping_ang,
              g_f=p.friction_rate, D=p.hertz_D, wall_mass=p.wall_mass)
    t = time.perf_counter()
    for _ in range(repeat):
        forces_reference(sim.pos, sim.vel, sim.omega, sim.radius, sim.wall_y, sim.wall_v,
                         sim.box_x, **kw)
    ref = (time.perf_counter() - t) / repeat
    return ref, 1.0 / steps_per_second(sim, 500)


LAMMPS_SCRIPT = """
import json, sys, time
from lammps import lammps
cfg = json.loads(sys.argv[1])
l = lammps(cmdargs=["-log", "none", "-screen", "none"])
for c in cfg["commands"]:
    l.command(c)
l.command("run 10")
t = time.perf_counter()
l.command(f"run {cfg['steps']}")
el = time.perf_counter() - t
print(json.dumps({"seconds": el, "steps": cfg["steps"], "version": l.version(),
                  "contacts_hint": l.get_thermo("atoms")}))
"""


def lammps_steps_per_second(python: str, packing_dir: str, steps: int) -> dict:
    """Run LAMMPS on the gnet packing in ``packing_dir`` (see the module docstring)."""
    from gnet.md import Packing

    pk = Packing.read(packing_dir)
    tmp = Path(tempfile.mkdtemp())
    rows = [f"{k + 1} 1 {2 * float(a)!r} {float(1 / (math.pi * a * a))!r} {float(x)!r} {float(y)!r} 0.0"
            for k, (a, (x, y)) in enumerate(zip(pk.radius, pk.pos))]
    (tmp / "data.lmp").write_text(
        f"gnet packing\n\n{pk.n} atoms\n1 atom types\n\n0 {pk.box_x!r} xlo xhi\n"
        f"{float(pk.wall_y[0])!r} {float(pk.wall_y[1])!r} ylo yhi\n-0.5 0.5 zlo zhi\n\nAtoms # sphere\n\n"
        + "\n".join(rows) + "\n")
    dt = pk.meta["dt"]
    commands = ["units lj", "dimension 2", "atom_style sphere", "boundary p f p",
                "comm_modify vel yes", f"read_data {tmp / 'data.lmp'}",
                "pair_style gran/hooke 0.5 NULL 1.0 1.0 0.2 1", "pair_coeff * *",
                "neighbor 0.4 bin", "neigh_modify delay 0 every 1 check yes",
                "fix 1 all nve/sphere", "fix 2 all enforce2d",
                f"fix 3 all wall/gran hooke 0.5 NULL 1.0 NULL 0.2 1 yplane "
                f"{float(pk.wall_y[0])!r} {float(pk.wall_y[1])!r}",
                f"timestep {dt!r}", "thermo 0"]
    (tmp / "run.py").write_text(LAMMPS_SCRIPT)
    env_lib = ":".join(filter(None, [str(Path(python).absolute().parent.parent / "mpilib"),
                                     os.environ.get("LD_LIBRARY_PATH")]))
    out = subprocess.run([python, str(tmp / "run.py"), json.dumps({"commands": commands,
                                                                    "steps": steps})],
                         capture_output=True, text=True, check=False,
                         env={"LD_LIBRARY_PATH": env_lib, "OMP_NUM_THREADS": "1",
                              "PATH": "/usr/bin:/bin"})
    if out.returncode != 0:
        raise SystemExit(f"LAMMPS run failed:\n{out.stderr[-2000:]}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--rest", action="store_true", help="also time the rest at Π₀ (N=1024)")
    ap.add_argument("--pi0", type=float, default=3.45e-4)
    ap.add_argument("--law", default="linear")
    ap.add_argument("--lammps", help="python of a venv with the PyPI lammps package")
    ap.add_argument("--packing", help="gnet packing folder for the LAMMPS comparison")
    args = ap.parse_args()
    params = MDParams(law=args.law)
    if args.lammps:
        from gnet.md import Packing

        if not args.packing:
            raise SystemExit("--lammps needs --packing DIR (a jammed gnet packing, e.g. stage00_x1)")
        lmp = lammps_steps_per_second(args.lammps, args.packing, args.steps)
        pk = Packing.read(args.packing)
        sim = Simulation(pk.state, MDParams(law=pk.meta["law"], dt=pk.meta["dt"]), pk.pressure)
        gsps = steps_per_second(sim, args.steps)
        lsps = lmp["steps"] / lmp["seconds"]
        print(f"same jammed packing, N = {pk.n}, {sim.n_contacts} contacts, dt = {sim.dt:.4g}, "
              f"{args.steps} steps")
        print(f"LAMMPS {lmp['version']} (1 core): {lsps:,.0f} steps/s = {lsps * pk.n:,.3g} disc-steps/s")
        print(f"gnet (numba, 1 core):   {gsps:,.0f} steps/s = {gsps * pk.n:,.3g} disc-steps/s")
        print(f"ratio gnet / LAMMPS: {gsps / lsps:.2f}")
        sys.exit(0)
    print(f"law={args.law}  Π={args.pi0:g}  steps={args.steps}")
    print("| N | phase | steps/s | disc-steps/s | dt |")
    print("|---|---|---|---|---|")
    for n in (1024, 4096, 16384):
        sim = Simulation(initial_state(n, seed=0), params, args.pi0)
        sim.run(3000 if n == 1024 else 1000)  # walls moving, first contacts
        sps = steps_per_second(sim, args.steps if n < 16384 else max(args.steps // 4, 200))
        print(f"| {n} | compressing | {sps:,.0f} | {sps * n:,.3g} | {sim.dt:.4g} |", flush=True)
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"\npeak resident memory after N = 16384: {rss:.0f} MiB")
    sim = Simulation(initial_state(1024, seed=0), params, args.pi0)
    sim.run(15000)
    ref, fast = force_ratio(sim)
    print(f"\nN=1024, {sim.n_contacts} contacts: numpy reference forces {ref * 1e3:.1f} ms, "
          f"one numba step (forces + integration + list) {fast * 1e6:.1f} µs: ratio "
          f"{ref / fast:,.0f}")
    if args.rest:
        t = time.perf_counter()
        rsim, rec = relax(initial_state(1024, seed=0), params, args.pi0, progress=False)
        el = time.perf_counter() - t
        print(f"\ntime to rest at Π={args.pi0:g}, N=1024: {el:.1f} s, {rsim.steps} steps "
              f"(t = {rsim.time:.0f}), {rsim.steps / el:,.0f} steps/s, met={rec['met']}, "
              f"contacts={rsim.n_contacts}")
        sps = steps_per_second(rsim, args.steps)
        print(f"| 1024 | jammed (rest) | {sps:,.0f} | {sps * 1024:,.3g} | {rsim.dt:.4g} |")


if __name__ == "__main__":
    main()

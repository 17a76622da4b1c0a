"""MD speed: steps per second for N = 1024, 4096, 16384, the numba force loop against
the numpy reference in the same process, memory at N = 16384, and (optionally) the time
to rest at Π₀ for N = 1024.

    python benchmarks/bench_md.py [--steps 2000] [--rest] [--pi0 3.45e-4]
    python benchmarks/bench_md.py --lammps /path/to/venv/bin/python --packing DIR
    python benchmarks/bench_md.py --protocol OUT [--n 1024] [--law linear]

``--protocol`` runs the default stage list twice in one process, without and with the
final normal-force quench (``RestCriterion(quench=False)`` / the default), into
``OUT/noquench`` and ``OUT/quench``, and prints per stage the steps, δR, N_C, Z, the
normal-force balance (the largest and 95th-percentile residual |Σ𝓕n̂| of a disc
relative to 𝓕̄, and relative to the disc's own Σ𝓕 for the non-rattlers), contact-point
slip speeds, friction forces, and the spread of F/F̄ (:func:`balance_row`). Rerunning
with the same OUT reads the finished runs back (timing then refers to reading).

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

import numpy as np
import pandas as pd

from gnet.md import MDParams, RestCriterion, Simulation, compress, initial_state, relax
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


def slip_and_friction(pk) -> tuple[np.ndarray, np.ndarray]:
    """Contact-point slip speed |s| (gnet.md.forces) and friction magnitude
    min(μ𝓕, γ_f m_ij |s|) of every contact, from the saved velocities."""
    p = MDParams(**{k: v for k, v in pk.meta["params"].items() if k != "law"},
                 law=pk.meta["law"])
    c = pk.contacts
    i, j, fn = c["i"].to_numpy(), c["j"].to_numpy(), c["fn"].to_numpy()
    d = c[["dx", "dy"]].to_numpy()
    n_hat = -d / np.hypot(d[:, 0], d[:, 1])[:, None]
    t = np.column_stack([-n_hat[:, 1], n_hat[:, 0]])
    disc = j >= 0
    jj = np.where(disc, j, 0)
    vj = np.where(disc[:, None], pk.vel[jj], 0.0)
    vj[~disc, 1] = np.where(j[~disc] == -2, pk.wall_v[0], pk.wall_v[1])
    w = pk.radius[i] * pk.omega[i] + np.where(disc, pk.radius[jj] * pk.omega[jj], 0.0)
    s = np.abs(np.einsum("ij,ij->i", pk.vel[i] - vj, t) - w)
    m = np.where(disc, 0.5, p.wall_mass / (1 + p.wall_mass))
    return s, np.minimum(p.mu * fn, p.friction_rate * m * s)


def balance_row(pk) -> dict:
    """Normal-force balance, slip, friction and F statistics of one packing."""
    from gnet import node_forces
    from gnet.analysis.packing import find_rattlers

    b = pk.normal_balance()
    net = pk.to_network()
    ratt = find_rattlers(net)[0][: pk.n]
    mean_fn = pk.contacts["fn"].mean()
    r = b["residual"].to_numpy() / mean_fn
    live = ~ratt & (b["sum_fn"].to_numpy() > 0)
    own = b["residual"].to_numpy()[live] / b["sum_fn"].to_numpy()[live]
    mu = pk.meta["params"]["mu"]
    s, f = slip_and_friction(pk)
    if not live.any():  # the 3-core of a sub-isostatic contact network can be empty
        own = np.full(1, np.nan)
    F = node_forces(net)["F"].to_numpy()[: pk.n][live]
    F = F / F.mean() if F.size else np.full(1, np.nan)
    return {"ratio": pk.meta["pressure_ratio"], "steps": pk.meta["stage_steps"],
            "fire": pk.meta["criterion"].get("quench_steps", 0), "delta_R": pk.delta_R,
            "N_C": pk.n_contacts, "Z": pk.Z, "rattlers": int(ratt.sum()),
            "res_max": r.max(), "res_p95": np.percentile(r, 95),
            "own_max": np.max(own), "own_p95": np.percentile(own, 95),
            "over_mu": int((b["residual"].to_numpy()[live] > mu * b["sum_fn"].to_numpy()[live]).sum()),
            "wall": max(b.attrs["walls"].values()), "slip_max": s.max(),
            "slip_p95": np.percentile(s, 95), "fric_max": f.max() / mean_fn,
            "fric_p95": np.percentile(f, 95) / mean_fn, "F_std": F.std(),
            "F_lt_0.1": float(np.mean(F < 0.1)), "F_gt_2": float(np.mean(F > 2))}


def markdown(table: pd.DataFrame) -> str:
    rows = [list(map(str, table.columns)), ["---"] * table.shape[1]]
    rows += [[str(v) for v in r] for r in table.itertuples(index=False)]
    return "\n".join("| " + " | ".join(r) + " |" for r in rows)


def protocol(out: Path, n: int, law: str) -> None:
    """The default stage list without and with the quench (module docstring)."""
    fmt = {"delta_R": "{:.3g}", "Z": "{:.3f}", "res_max": "{:.2g}", "res_p95": "{:.2g}",
           "own_max": "{:.2g}", "own_p95": "{:.2g}", "wall": "{:.1g}", "slip_max": "{:.1g}",
           "slip_p95": "{:.1g}", "fric_max": "{:.2g}", "fric_p95": "{:.2g}",
           "F_std": "{:.3f}", "F_lt_0.1": "{:.3f}", "F_gt_2": "{:.3f}"}
    for name, crit in (("noquench", RestCriterion(quench=False)), ("quench", RestCriterion())):
        t = time.perf_counter()
        packs = compress(n, law=law, seed=0, criterion=crit, out=out / name, progress=False)
        el = time.perf_counter() - t
        table = pd.DataFrame([balance_row(p) for p in packs]).sort_values("ratio")
        ref = json.loads((out / name / "reference.json").read_text())
        search = sum(r["steps"] for r in ref["iterations"])
        print(f"\n### {name}: N={n} {law}, Π₀ = {ref['pi0']:.4g} ({len(ref['iterations'])} "
              f"search iterations, {search} MD steps), stages: {table['steps'].sum()} MD + "
              f"{table['fire'].sum()} FIRE steps, wall time {el:.0f} s (load "
              f"{os.getloadavg()[0]:.1f})\n")
        for col, f in fmt.items():
            table[col] = table[col].map(f.format)
        print(markdown(table), flush=True)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--rest", action="store_true", help="also time the rest at Π₀ (N=1024)")
    ap.add_argument("--pi0", type=float, default=3.45e-4)
    ap.add_argument("--law", default="linear")
    ap.add_argument("--lammps", help="python of a venv with the PyPI lammps package")
    ap.add_argument("--packing", help="gnet packing folder for the LAMMPS comparison")
    ap.add_argument("--protocol", help="output folder: default stages without/with quench")
    ap.add_argument("--n", type=int, default=1024, help="discs for --protocol")
    args = ap.parse_args()
    if args.protocol:
        protocol(Path(args.protocol), args.n, args.law)
        sys.exit(0)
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

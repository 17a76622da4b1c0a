"""MD speed: steps per second for N = 1024, 4096, 16384, the numba force loop against
the numpy reference in the same process, memory at N = 16384, and (optionally) the time
to rest at Π₀ for N = 1024.

    python benchmarks/bench_md.py [--steps 2000] [--rest] [--pi0 3.45e-4]
    python benchmarks/bench_md.py --lammps [--steps 2000] [--no-before]
    python benchmarks/bench_md.py --protocol OUT [--n 1024] [--law linear]

``--protocol`` runs the default stage list twice in one process, without and with the
final normal-force quench (``RestCriterion(quench=False)`` / the default), into
``OUT/noquench`` and ``OUT/quench``, and prints per stage the steps, δR, N_C, Z, the
normal-force balance (the largest and 95th-percentile residual |Σ𝓕n̂| of a disc
relative to 𝓕̄, and relative to the disc's own Σ𝓕 for the non-rattlers), contact-point
slip speeds, friction forces, and the spread of F/F̄ (:func:`balance_row`). Rerunning
with the same OUT reads the finished runs back (timing then refers to reading).

``--lammps`` (issue 14), in this one process, with the ``lammps`` Python module of the
venv (``pip install "lammps[mpi]"``, the ``lammps`` extra of pyproject.toml, never a
dependency of gnet itself):

1. ``gnet md --n 1024 --stages 1`` as its library call (``compress(1024, stages=(1,))``:
   the Π₀ search and the Π₀ stage, both parts of the rest criterion), timed, with the MD
   and FIRE steps of every phase;
2. LAMMPS (:class:`LammpsWalls`) compressing the same 1024 discs from the same initial
   configuration at the Π₀ gnet found, with the same time step, to part 1 of gnet's rest
   criterion (:func:`lammps_rest`); LAMMPS has no counterpart of part 2 (the FIRE quench);
3. unless ``--no-before``, the same gnet call with ``pi0_stage="initial"`` (gnet before
   issue 14: the Π₀ stage compressed again from the initial configuration);
4. steps per second at N = 16384 for ``--steps`` steps from the initial configuration at
   Π₀ (walls moving), both codes.

Times are given as wall time and as CPU time of this process (``time.process_time``: both
codes run single-threaded in this process, so on the shared machine the CPU-time ratio
is the one that does not depend on what else runs).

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
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

from gnet.md import MDParams, RestCriterion, Simulation, compress, initial_state, relax
from gnet.md.forces import forces_reference


def steps_per_second(sim: Simulation, steps: int, clock=time.perf_counter) -> float:
    sim.run(10)  # compile / warm up
    t = clock()
    sim.run(steps)
    return steps / (clock() - t)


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


def _lammps_module():
    """The ``lammps`` Python module of this venv (``pip install "lammps[mpi]"``); its wheel
    links ``libmpi.so.12``, which the mpich wheel puts in ``<venv>/lib``."""
    import ctypes

    lib = Path(sys.prefix) / "lib" / "libmpi.so.12"
    if lib.is_file():
        ctypes.CDLL(str(lib), mode=ctypes.RTLD_GLOBAL)
    try:
        import lammps
    except ImportError as exc:
        raise SystemExit(f"--lammps needs the lammps Python module: pip install 'lammps[mpi]' "
                         f"({exc})") from None
    return lammps


class LammpsWalls:
    """The gnet system in LAMMPS (one core, in this process): the same discs (radii,
    positions, velocities, mass 1, I = ½ m a² by ``nve/sphere disc``), periodic in x,
    ``pair_style gran/hooke 0.5 NULL 1.0 1.0 0.2 1`` (k_n = K_ij = K/2, normal and
    tangential damping γ m_ij with γ = 1, friction min(μ𝓕, γ m_ij |v_t|) with μ = 0.2, no
    shear history: gnet's contact law, damping and friction cap; LAMMPS has no angular
    contact damping λ_ang and its tangential damping is part of the friction cap), the
    same time step, and gnet's force-controlled walls: each wall is a flat
    ``fix wall/gran/region`` plane (k_n = K/2, damping and friction with γ = 0.5 = γ m_W/(1 +
    m_W), gnet's disc–wall reduced mass) whose position follows a wall atom of mass m_W = 1
    (no pair interactions) that receives −Σ(contact forces), the applied ±F_wall
    (``fix addforce``) and −λ_W v_W (``fix viscous`` 1). The rest residuals are gnet's
    (:func:`gnet.md.protocol.residuals`): v_equiv = √(2 KE/N) with KE translational plus
    rotational, max_i |F_net,i| / 𝓕̄ (𝓕̄ the mean force of the disc–disc contacts,
    ``compute pair/local force``, and disc–wall contacts), and |Σ𝓕 − F_wall| / F_wall on
    each wall; they are read every ``check_every`` steps from thermo output.
    """

    def __init__(self, state, pressure: float, dt: float):
        lammps = _lammps_module()
        n = state.n
        L = float(state.box_x)
        self.n, self.f_wall = n, float(pressure) * L
        y0, y1 = (float(v) for v in state.wall_y)
        self.tmp = tempfile.TemporaryDirectory()
        data = Path(self.tmp.name) / "data.lmp"
        rows = [f"{k + 1} 1 {2 * float(a)!r} {1 / (math.pi * float(a) ** 2)!r} {float(x)!r} "
                f"{float(y)!r} 0.0" for k, (a, (x, y)) in enumerate(zip(state.radius, state.pos))]
        rows += [f"{n + 1} 2 1.0 {4 / math.pi!r} {0.25 * L!r} {y0!r} 0.0",
                 f"{n + 2} 2 1.0 {4 / math.pi!r} {0.75 * L!r} {y1!r} 0.0"]
        data.write_text(f"gnet initial state\n\n{n + 2} atoms\n2 atom types\n\n0 {L!r} xlo xhi\n"
                        f"{y0 - 2.0!r} {y1 + 2.0!r} ylo yhi\n-0.5 0.5 zlo zhi\n\nAtoms # sphere\n\n"
                        + "\n".join(rows) + "\n")
        F = self.f_wall
        wall = "wall/gran/region hooke 0.5 NULL 0.5 0.5 0.2 1"
        commands = f"""
            units lj
            dimension 2
            atom_style sphere
            atom_modify map array
            boundary p f p
            comm_modify vel yes
            read_data {data}
            set type 1 mass 1.0
            set type 2 mass 1.0
            group discs type 1
            group walls type 2
            group gtop id {n + 1}
            group gbot id {n + 2}
            pair_style gran/hooke 0.5 NULL 1.0 1.0 0.2 1
            pair_coeff * *
            neighbor 0.4 bin
            neigh_modify delay 0 every 1 check yes exclude type 1 2 exclude type 2 2
            variable dtop equal y[{n + 1}]-({y0!r})
            variable dbot equal y[{n + 2}]-({y1!r})
            region rtop plane 0 {y0!r} 0 0 1 0 side in move NULL v_dtop NULL units box
            region rbot plane 0 {y1!r} 0 0 -1 0 side in move NULL v_dbot NULL units box
            fix integ discs nve/sphere disc
            fix integw walls nve
            fix wtop discs {wall} region rtop contacts
            fix wbot discs {wall} region rbot contacts
            compute ftop discs reduce sum f_wtop[3]
            compute fbot discs reduce sum f_wbot[3]
            compute ctop discs reduce sum f_wtop[1]
            compute cbot discs reduce sum f_wbot[1]
            variable ptop equal -c_ftop+{F!r}
            variable pbot equal -c_fbot-{F!r}
            fix push gtop addforce 0.0 v_ptop 0.0
            fix pull gbot addforce 0.0 v_pbot 0.0
            fix wdamp walls viscous 1.0
            fix wx walls setforce 0.0 NULL 0.0
            fix e2d all enforce2d
            variable fa atom sqrt(fx*fx+fy*fy)
            compute om discs property/atom omegaz
            variable er atom 0.25*mass*radius*radius*c_om*c_om
            compute fmax discs reduce max v_fa
            compute erot discs reduce sum v_er
            compute ket discs ke
            compute pf all pair/local force cutoff radius
            compute fpair all reduce sum c_pf inputs local
            compute fpave all reduce ave c_pf inputs local
            thermo_style custom step c_ket c_erot c_fmax c_ftop c_fbot c_ctop c_cbot c_fpair c_fpave
            thermo_modify norm no
            timestep {dt!r}
        """
        self.lmp = lammps.lammps(cmdargs=["-log", "none", "-screen", "none"])
        for c in commands.strip().splitlines():
            self.lmp.command(c.strip())
        self.version = self.lmp.version()
        self.steps = 0
        self._thermo = 0

    def run(self, steps: int, thermo: int | None = None) -> None:
        """``steps`` steps; thermo (and so the residual computes) every ``thermo`` steps
        (default: only on the last)."""
        every = thermo or steps
        if every != self._thermo:
            self.lmp.command(f"thermo {every}")
            self._thermo = every
        self.lmp.command(f"run {steps} pre {'yes' if self.steps == 0 else 'no'} post no")
        self.steps += steps

    def residuals(self) -> dict:
        t = self.lmp.last_thermo()
        pairs = t["c_fpair"] / t["c_fpave"] if t["c_fpave"] > 0 else 0.0
        walls = t["c_ctop"] + t["c_cbot"]
        contacts = pairs + walls
        total = t["c_fpair"] + abs(t["c_ftop"]) + abs(t["c_fbot"])
        mean_fn = total / contacts if contacts else 0.0
        # c_ftop, c_fbot: the y force of each wall on the discs; balanced it is ±F_wall
        wall = max(abs(t["c_ftop"] - self.f_wall), abs(t["c_fbot"] + self.f_wall)) / self.f_wall
        return {"v_equiv": math.sqrt(2 * (t["c_ket"] + t["c_erot"]) / self.n),
                "force_residual": t["c_fmax"] / mean_fn if mean_fn > 0 else math.inf,
                "wall_residual": wall, "contacts": int(round(contacts))}

    def close(self) -> None:
        self.lmp.close()
        self.tmp.cleanup()


def lammps_rest(state, pressure: float, dt: float, criterion) -> dict:
    """LAMMPS from ``state`` at ``pressure`` until part 1 of gnet's rest criterion
    (:class:`gnet.md.RestCriterion`: v_equiv <= v_rest, wall balance and max net force
    <= force_tol, at ``hold`` consecutive checks ``check_every`` steps apart; LAMMPS has
    no quench: its ``minimize`` needs pair energies, which the granular styles lack)."""
    sim = LammpsWalls(state, pressure, dt)
    t0, c0 = time.perf_counter(), time.process_time()
    held, met, kinetic_steps = 0, "max_steps", None
    try:
        while sim.steps < criterion.max_steps:
            sim.run(criterion.check_every)
            r = sim.residuals()
            if r["v_equiv"] > criterion.v_rest:
                kinetic_steps = None
            elif kinetic_steps is None:
                kinetic_steps = sim.steps
            ok = (r["v_equiv"] <= criterion.v_rest and r["wall_residual"] <= criterion.force_tol
                  and r["force_residual"] <= criterion.force_tol)
            held = held + 1 if ok else 0
            if held >= criterion.hold:
                met = "kinetic+force"
                break
        seconds, cpu = time.perf_counter() - t0, time.process_time() - c0
        return {"seconds": seconds, "cpu": cpu, "steps": sim.steps, "met": met,
                "kinetic_steps": kinetic_steps, "version": sim.version, **r}
    finally:
        sim.close()


def lammps_steps_per_second(state, pressure: float, dt: float, steps: int,
                            clock=time.perf_counter) -> float:
    """LAMMPS steps per second over ``steps`` steps from ``state`` (no residual checks)."""
    sim = LammpsWalls(state, pressure, dt)
    try:
        sim.run(10)  # setup
        t = clock()
        sim.run(steps)
        return steps / (clock() - t)
    finally:
        sim.close()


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
            "over_mu": int((b["residual"].to_numpy()[live]
                            > mu * b["sum_fn"].to_numpy()[live]).sum()),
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


def _gnet_rest(pi0_stage: str) -> dict:
    """``gnet md --n 1024 --stages 1`` as one library call, timed, with its steps."""
    t, c = time.perf_counter(), time.process_time()
    pk = compress(1024, stages=(1,), pi0_stage=pi0_stage, progress=False)[0]
    seconds, cpu = time.perf_counter() - t, time.process_time() - c
    search = pk.meta["reference_search"]
    crit = pk.meta["criterion"]
    md = sum(r["steps"] for r in search) + (0 if pk.meta["from_search"]
                                            else pk.meta["stage_steps"])
    fire = sum(r["quench_steps"] for r in search) + (0 if pk.meta["from_search"]
                                                        else crit["quench_steps"])
    return {"seconds": seconds, "cpu": cpu, "md": md, "fire": fire,
            "pi0": pk.meta["reference_pressure"],
            "dt": pk.meta["dt"], "search": search, "stage": crit, "Z": pk.Z,
            "delta_R": pk.delta_R, "contacts": pk.n_contacts}


def _n(steps) -> str:
    return "never" if steps is None else f"{steps:,}"


def against_lammps(steps: int, before: bool = True) -> None:
    """The issue-14 comparison, one process (module docstring)."""
    compress(16, stages=(1,), pi0=3.5e-4, progress=False)  # load the numba cache
    load = [os.getloadavg()[0]]
    runs = {"gnet": _gnet_rest("search")}
    pi0, dt = runs["gnet"]["pi0"], runs["gnet"]["dt"]
    load.append(os.getloadavg()[0])
    lmp = lammps_rest(initial_state(1024, seed=0), pi0, dt, RestCriterion())
    load.append(os.getloadavg()[0])
    if before:
        runs["gnet before (pi0_stage='initial')"] = _gnet_rest("initial")
        load.append(os.getloadavg()[0])
    print(f"N = 1024, linear, seed 0, Π₀ = {pi0:.6g} (gnet's search), dt = {dt:.4g}; LAMMPS "
          f"{lmp['version']}; load average {' -> '.join(f'{v:.1f}' for v in load)}\n")
    print("| code | to rest (wall) | CPU | MD steps | FIRE steps | steps/s (MD + FIRE, CPU) | "
          "LAMMPS / this (wall) | LAMMPS / this (CPU) |")
    print("|---|---|---|---|---|---|---|---|")
    for name, r in runs.items():
        print(f"| {name} | {r['seconds']:.1f} s | {r['cpu']:.1f} s | {r['md']:,} | {r['fire']:,} | "
              f"{(r['md'] + r['fire']) / r['cpu']:,.0f} | {lmp['seconds'] / r['seconds']:.2f} | "
              f"{lmp['cpu'] / r['cpu']:.2f} |")
    print(f"| LAMMPS, at gnet's Π₀ | {lmp['seconds']:.1f} s | {lmp['cpu']:.1f} s | "
          f"{lmp['steps']:,} | – | {lmp['steps'] / lmp['cpu']:,.0f} | 1 | 1 |")
    for name, r in runs.items():
        it = "; ".join(f"Π={x['pressure']:.4g}: {x['steps']:,} MD (kinetic criterion held from "
                       f"{_n(x['kinetic_steps'])}) + {x['quench_steps']:,} FIRE, "
                       f"δR={x['delta_R']:.4g}"
                       for x in r["search"])
        st = r["stage"]
        extra = "" if name == "gnet" else (f"; then the Π₀ stage from the initial configuration: "
                                           f"{st['md_steps']:,} MD (kinetic criterion held from "
                                           f"{_n(st['kinetic_steps'])}) + "
                                           f"{st['quench_steps']:,} FIRE")
        print(f"\n{name}: search {it}{extra}; Z = {r['Z']:.3f}, δR = {r['delta_R']:.4g}")
    print(f"\nLAMMPS: met {lmp['met']} after {lmp['steps']:,} steps (kinetic criterion held from "
          f"{_n(lmp['kinetic_steps'])}), v_equiv {lmp['v_equiv']:.2g}, net force "
          f"{lmp['force_residual']:.2g} 𝓕̄, walls {lmp['wall_residual']:.2g} F_wall, "
          f"{lmp['contacts']} contacts")
    n = 16384
    g = steps_per_second(Simulation(initial_state(n, seed=0), MDParams(), pi0), steps,
                         time.process_time)
    l_ = lammps_steps_per_second(initial_state(n, seed=0), pi0, dt, steps, time.process_time)
    print(f"\nN = {n}, {steps} steps from the initial configuration at Π₀ (walls moving), "
          f"CPU time, load {os.getloadavg()[0]:.1f}: gnet {g:,.0f} steps/s ({g * n:,.3g} "
          f"disc-steps/s), LAMMPS {l_:,.0f} steps/s ({l_ * n:,.3g}): gnet / LAMMPS = {g / l_:.2f}")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--rest", action="store_true", help="also time the rest at Π₀ (N=1024)")
    ap.add_argument("--pi0", type=float, default=3.45e-4)
    ap.add_argument("--law", default="linear")
    ap.add_argument("--lammps", action="store_true",
                    help="time to rest at N = 1024 and steps/s at N = 16384 against LAMMPS")
    ap.add_argument("--no-before", action="store_true",
                    help="with --lammps: skip the old protocol (pi0_stage='initial')")
    ap.add_argument("--protocol", help="output folder: default stages without/with quench")
    ap.add_argument("--n", type=int, default=1024, help="discs for --protocol")
    args = ap.parse_args()
    if args.protocol:
        protocol(Path(args.protocol), args.n, args.law)
        sys.exit(0)
    params = MDParams(law=args.law)
    if args.lammps:
        against_lammps(args.steps, before=not args.no_before)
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

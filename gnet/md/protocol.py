"""The compression protocol of the paper (Sec. III.B): Π₀, staged pressures, rest.

* **Π₀** (:func:`reference_pressure`): the pressure at which δR (Eq. "md_deviation") is
  6.25e-4. First guess Π = δR₀ K (the paper's estimate δR ≈ Π/K); the packing is
  brought to rest, δR measured, and Π rescaled by (δR₀/δR)^(1/p) (p = 1 linear, 2/3
  Hertz) from the previous rest state, until δR is within ``tol`` (3 %) of δR₀.
* **Stages** (:func:`stage_plan`, :func:`compress`): the Π₀ packing (the last rest state
  of the Π₀ search, or, with Π₀ given or ``pi0_stage="initial"``, the initial
  configuration compressed at Π₀), then raise the pressure stage by stage (each from the
  previous rest state) up to the largest ratio, and lower it from the Π₀ packing down to
  the smallest one. With ``direct=True`` each pressure is instead compressed directly
  from the initial configuration.
* **Rest** (:class:`RestCriterion`), in two parts.

  1. The paper's dynamics until its kinetic criterion: the kinetic energy per disc
     (translation and rotation) at most that of a motion of ``v_rest`` = 0.01 a_D per
     unit time (``v_rest_high`` = 0.05 from ``high_ratio`` = 20 Π₀ up), together with
     the walls in balance, |Σ contact forces on a wall − F_wall| <= ``force_tol``
     F_wall (without it a stage would end before it began: the discs are at rest when
     a new pressure is applied); and, by default (``force``), a small net force on
     every disc, max_i |F_net,i| <= ``force_tol`` 𝓕̄ with 𝓕̄ the mean normal contact
     force and F_net including friction and damping. ``force_tol`` = 1e-3. These must
     hold at ``hold`` = 3 consecutive checks, ``check_every`` = 1000 steps apart (a
     single check can fall between two collisions of a rattler).
  2. **Normal-force equilibrium** (``quench``, default on): a packing that passes (1)
     still creeps, its normal-force imbalance carried by kinetic friction and contact
     damping (up to 0.25 𝓕̄ on a disc at Π₀, 0.6 𝓕̄ at 0.1 Π₀; the paper's damped
     dynamics takes millions of steps more to remove it, see :mod:`gnet.md.quench`).
     Since friction vanishes at rest, the rest state has the normal forces balanced on
     their own; the packing is brought to the nearest such state by FIRE
     (:meth:`~gnet.md.integrate.Simulation.quench`) until every disc has
     |Σ_c 𝓕_c n̂_c| <= ``normal_tol`` 𝓕̄ and each wall |Σ𝓕 − F_wall| <=
     ``normal_tol`` F_wall, ``normal_tol`` = 1e-6, in at most ``quench_max_steps``
     FIRE steps. The saved packing then has zero velocities: its contact forces are
     the normal forces of an equilibrium (what the F and q analyses assume).

  A stage that reaches ``max_steps`` (MD) or ``quench_max_steps`` (FIRE) is saved
  with ``met`` = "max_steps" or ``quench`` = "max_steps" in its record, and a warning.
  ``quench=False`` gives part (1) alone.

Checkpoints: with ``out``, every finished stage is written as a packing folder
(``stageKK_xR``, :meth:`gnet.md.Packing.write`: its ``meta.json`` carries the sha256 of
``particles.csv`` and ``contacts.csv``) and ``stages.csv`` is rewritten; ``run.json``
records the arguments and ``reference.json`` the Π₀ calibration. Rerunning with the same
arguments skips the finished stages and resumes from the last one; the simulation
restarts from the saved state bit for bit, so the result equals that of an uninterrupted
run (a run stopped between the Π₀ search and the save of its Π₀ stage repeats the
search, which is deterministic). A saved stage is used only if it reads back (every
check of the format), its tables match their checksums and its ``meta.json`` names the
stage, pressure ratio, Π₀, seed and (``from_search``) the start of the Π₀ stage of this
run; otherwise a warning names the folder and what failed, and the stage is computed
again. The run holds the lock of ``out`` (:func:`gnet._files.folder_lock`): a
second run on the folder is refused.

Pipelines: :func:`realization` is the :func:`gnet.ensemble.run` task of one staged run
(``gnet paper``, ``gnet study``), :func:`cache_key` the key of its saved results, and
:data:`VERSION` the protocol's version, in that key and in the pipelines' stage folders.
"""

from __future__ import annotations

import dataclasses
import json
import logging
import math
from pathlib import Path

import numpy as np
import pandas as pd
from tqdm.auto import tqdm

from gnet._files import (
    ensure_out_dir,
    folder_lock,
    interrupted,
    mark_progress,
    read_run_json,
    write_frame,
    write_text,
)
from gnet._validate import as_int
from gnet.md.contact import DELTA_R0, HERTZ
from gnet.md.integrate import Simulation
from gnet.md.packing import Packing
from gnet.md.system import MDParams, State, initial_state

log = logging.getLogger(__name__)

#: The paper's pressures, in units of Π₀.
DEFAULT_STAGES = (0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1, 2, 5, 10, 20, 35, 50, 100)

#: Version of the protocol of :func:`compress` (rest criterion, quench, the Π₀ stage,
#: the checkpoint format of stages and realizations): part of :func:`cache_key` and of
#: the folders the pipelines keep stages in, so that stages of another protocol are
#: never reused. Bump it when a stage's result or its saved form changes.
VERSION = 4


@dataclasses.dataclass(frozen=True)
class RestCriterion:
    """When a stage is at mechanical rest (see the module docstring)."""

    v_rest: float = 0.01
    v_rest_high: float = 0.05
    high_ratio: float = 20.0
    force: bool = True
    force_tol: float = 1e-3
    check_every: int = 1000
    hold: int = 3
    max_steps: int = 2_000_000
    quench: bool = True
    normal_tol: float = 1e-6
    quench_max_steps: int = 5_000_000

    def __post_init__(self):
        for name in ("v_rest", "v_rest_high", "high_ratio", "force_tol", "normal_tol"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not (
                    math.isfinite(v) and v > 0):
                raise ValueError(f"{name}: expected a finite number > 0, got {v!r}")
        for name in ("check_every", "hold", "max_steps", "quench_max_steps"):
            object.__setattr__(self, name, as_int(name, getattr(self, name), minimum=1))
        for name in ("force", "quench"):
            if not isinstance(getattr(self, name), (bool, np.bool_)):
                raise ValueError(f"{name}: expected True or False, got {getattr(self, name)!r}")
            object.__setattr__(self, name, bool(getattr(self, name)))

    def v_limit(self, ratio) -> float:
        return self.v_rest_high if ratio is not None and ratio >= self.high_ratio else self.v_rest

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


def residuals(sim: Simulation) -> dict:
    """Rest residuals of a running simulation: ``v_equiv`` = √(2 KE/N) (the speed whose
    kinetic energy per disc equals the residual one), ``force_residual`` = max_i
    |F_net,i| / 𝓕̄ (net force: normal, friction and damping), ``wall_residual`` = max
    over walls of |Σ contact − F_wall| / F_wall, ``normal_residual`` and
    ``normal_wall_residual``: the same two with the normal contact forces alone
    (:meth:`~gnet.md.integrate.Simulation.normal_residuals`), ``mean_fn`` = 𝓕̄,
    ``max_overlap`` (relative to the smaller radius)."""
    n = sim.radius.size
    mean_fn = sim.total_fn / sim.n_contacts if sim.n_contacts else 0.0
    fmax = float(np.sqrt(np.max(np.sum(sim.force**2, axis=1)))) if n else 0.0
    if sim.f_wall > 0:
        wall = max(abs(sim.wall_force[0] + sim.f_wall), abs(sim.wall_force[1] - sim.f_wall))
        wall /= sim.f_wall
    else:
        wall = float(np.max(np.abs(sim.wall_force)))
    _, normal, normal_wall = sim.normal_residuals()
    return {"v_equiv": math.sqrt(2 * sim.kinetic / n), "force_residual":
            fmax / mean_fn if mean_fn > 0 else (0.0 if fmax == 0 else math.inf),
            "wall_residual": float(wall), "normal_residual": normal,
            "normal_wall_residual": normal_wall, "mean_fn": mean_fn,
            "max_overlap": float(sim.worst)}


def relax(state: State, params: MDParams, pressure: float, *, criterion=None, ratio=None,
          progress=True, desc=None) -> tuple[Simulation, dict]:
    """Run at ``pressure`` from ``state`` until rest (both parts of the module
    docstring). Returns the simulation and the criterion record: the criterion's
    fields, ``v_limit``, ``met`` ("kinetic+force" | "kinetic" | "max_steps": part 1),
    ``quench`` ("converged" | "max_steps" | "off"), the steps of each phase:
    ``md_steps`` (part 1), ``kinetic_steps`` (MD steps to the first check from which
    on the kinetic criterion alone held to the end of part 1, None if it did not hold
    at the end; the rest of part 1 waits for the walls and the net forces) and
    ``quench_steps`` (FIRE steps of part 2, not counted in the simulation's ``steps``
    and ``time``)."""
    criterion = RestCriterion() if criterion is None else criterion
    if not isinstance(criterion, RestCriterion):
        raise ValueError(f"criterion: expected a RestCriterion, got {type(criterion).__name__}")
    if isinstance(pressure, bool) or not isinstance(pressure, (int, float)) or not (
            math.isfinite(pressure) and pressure > 0):
        raise ValueError(f"pressure: expected a finite number > 0, got {pressure!r}")
    sim = Simulation(state, params, pressure)
    v_lim = criterion.v_limit(ratio)
    start = sim.steps
    held = 0
    met = "max_steps"
    kinetic_steps = None
    # the bar shows progress toward rest: how far the worst residual, relative to its
    # limit, has come down (log scale) from the first check to 1 (100 %)
    bar = tqdm(total=100, desc=(desc or f"Π={pressure:.3g}") + " to rest", unit="%",
               disable=not progress, leave=False, dynamic_ncols=True,
               bar_format="{desc}: {percentage:3.0f}%|{bar}| {postfix}")
    first = None
    try:
        while sim.steps - start < criterion.max_steps:
            chunk = min(criterion.check_every, criterion.max_steps - (sim.steps - start))
            sim.run(chunk)
            r = residuals(sim)
            worst = max(r["v_equiv"] / v_lim, r["wall_residual"] / criterion.force_tol,
                        r["force_residual"] / criterion.force_tol if criterion.force else 0.0)
            first = worst if first is None else first
            done = 100.0 if worst <= 1 else (
                0.0 if first <= 1 or worst >= first
                else 100.0 * math.log(first / worst) / math.log(first))
            bar.update(max(0.0, min(100.0, done) - bar.n))
            bar.set_postfix_str(f"steps {sim.steps - start}, residual/limit {worst:.2g}, "
                                f"v {r['v_equiv']:.1e}, F {r['force_residual']:.1e}",
                                refresh=False)
            if r["v_equiv"] > v_lim:
                kinetic_steps = None
            elif kinetic_steps is None:
                kinetic_steps = sim.steps - start
            ok = r["v_equiv"] <= v_lim and r["wall_residual"] <= criterion.force_tol
            if criterion.force:
                ok = ok and r["force_residual"] <= criterion.force_tol
            held = held + 1 if ok else 0
            if held >= criterion.hold:
                met = "kinetic+force" if criterion.force else "kinetic"
                break
    finally:
        bar.close()
    if met == "max_steps":
        log.warning("stage at Π=%.4g stopped at max_steps=%d before rest", pressure,
                    criterion.max_steps)
    quench, quench_steps = "off", 0
    if criterion.quench:
        q = sim.quench(criterion.normal_tol, criterion.quench_max_steps)
        quench, quench_steps = ("converged" if q["converged"] else "max_steps"), q["steps"]
        if not q["converged"]:
            log.warning("stage at Π=%.4g: the normal forces balance only to %.3g (discs) / "
                        "%.3g (walls) after quench_max_steps=%d FIRE steps", pressure,
                        q["normal_residual"], q["wall_residual"], criterion.quench_max_steps)
    record = {**criterion.to_dict(), "v_limit": v_lim, "met": met, "quench": quench,
              "md_steps": sim.steps - start, "kinetic_steps": kinetic_steps,
              "quench_steps": quench_steps}
    log.info("Π=%.4g at rest: %d MD steps (the kinetic criterion held from step %s on), "
             "%d FIRE steps", pressure, sim.steps - start, kinetic_steps, quench_steps)
    return sim, record


def packing_from(sim: Simulation, params: MDParams, criterion_record: dict, *, start_steps=0,
                 start_time=0.0, **meta) -> Packing:
    """The :class:`Packing` of a simulation's current state."""
    c = pd.DataFrame(sim.contacts())[["i", "j", "fn", "overlap", "dx", "dy", "stiffness"]]
    st = sim.state
    return Packing(state=st, contacts=c, pressure=sim.pressure,
                   meta={"law": params.law, "params": params.to_dict(), "dt": sim.dt,
                         "criterion": criterion_record, "residuals": residuals(sim),
                         "time": st.time, "steps": st.steps,
                         "stage_steps": st.steps - start_steps, "stage_time": st.time - start_time,
                         **meta})


def _delta_R(sim: Simulation) -> float:
    c = sim.contacts()
    disc = c["j"] >= 0
    if not disc.any():
        return float("nan")
    return float(np.mean(c["overlap"][disc] / (sim.radius[c["i"][disc]]
                                               + sim.radius[c["j"][disc]])))


def reference_pressure(state: State, params: MDParams, *, criterion=None, target=DELTA_R0,
                       tol=0.03, max_iter=8, progress=True) -> tuple[float, pd.DataFrame]:
    """Π₀ such that δR = ``target`` within ``tol`` (relative); see the module docstring.

    Returns Π₀ and a table of the iterations (pressure, δR, MD steps, met, and the
    steps of each phase: ``kinetic_steps``, ``quench_steps``, see :func:`relax`).
    """
    pressure, table, _ = _search(state, params, criterion, target, tol, max_iter, progress)
    return pressure, table


def _search(state, params, criterion, target=DELTA_R0, tol=0.03, max_iter=8, progress=True):
    """:func:`reference_pressure`, also returning the last iteration's ``(simulation,
    criterion record)``: a rest state at exactly Π₀."""
    p = 1.0 if params.law_code != HERTZ else 2.0 / 3.0
    pressure = target * params.K
    rows = []
    for it in range(max_iter):
        sim, rec = relax(state, params, pressure, criterion=criterion, ratio=1.0,
                         progress=progress, desc=f"Π₀ search {it}: Π={pressure:.4g}")
        dR = _delta_R(sim)
        rows.append({"iteration": it, "pressure": pressure, "delta_R": dR,
                     "steps": sim.steps - state.steps, "met": rec["met"],
                     "kinetic_steps": rec["kinetic_steps"], "quench_steps": rec["quench_steps"]})
        state = sim.state
        if not np.isfinite(dR):
            raise ValueError(f"reference_pressure: no contacts at Π={pressure:g}; the packing "
                             "did not jam (raise criterion.max_steps)")
        if abs(dR / target - 1) <= tol:
            return pressure, pd.DataFrame(rows), (sim, rec)
        pressure *= (target / dR) ** (1.0 / p)
    raise ValueError(f"reference_pressure: δR did not reach {target:g} within {tol:.0%} in "
                     f"{max_iter} iterations (last δR={dR:.4g} at Π={pressure:.4g})")


def stage_plan(stages=DEFAULT_STAGES, *, direct=False) -> list[tuple[float, int | None]]:
    """The order of the stages: ``(ratio, parent index or None)``.

    Staged (default): Π₀ first, then the ratios above 1 ascending, each from the previous
    one, then those below 1 descending, the first from the Π₀ packing. ``direct``: the
    given order, each from the initial configuration (parent None).
    """
    try:
        ratios = [float(r) for r in stages]
    except (TypeError, ValueError):
        raise ValueError(f"stages: expected a list of pressure ratios Π/Π₀, "
                         f"got {stages!r}") from None
    if not ratios:
        raise ValueError("stages: the list of pressure ratios is empty")
    bad = [r for r in ratios if not (math.isfinite(r) and r > 0)]
    if bad:
        raise ValueError(f"stages: pressure ratios must be finite and > 0, got {bad[0]!r}")
    if len(set(ratios)) != len(ratios):
        raise ValueError(f"stages: duplicate pressure ratios in {ratios}")
    if direct:
        return [(r, None) for r in ratios]
    plan = [(1.0, None)]
    for r in sorted(x for x in ratios if x > 1):
        plan.append((r, len(plan) - 1))
    parent = 0
    for r in sorted((x for x in ratios if x < 1), reverse=True):
        plan.append((r, parent))
        parent = len(plan) - 1
    return plan


def stage_name(index: int, ratio: float) -> str:
    return f"stage{index:02d}_x{ratio:g}"


#: Peak bytes per disc of the running simulation (state, forces, neighbour list, contact
#: springs and records of :class:`gnet.md.integrate.Simulation`): 297 B/disc traced
#: (tracemalloc) at N = 4096, 16384 and 65536, rounded up.
SIMULATION_BYTES_PER_DISC = 400
#: Bytes per disc and stage of what :func:`compress` keeps of every finished stage (its
#: Packing: the state, about 2 contacts per disc with their forces and overlaps, the
#: stage's tables), measured with tracemalloc (numpy's and numba's arrays both traced) by
#: ``benchmarks/bench_md_memory.py``: 212 B at N = 256 and 177 B at N = 1024 (3 stages
#: at Π₀ = 3.45e-4, 1.95 contacts per disc; the per-stage constants weigh less at larger
#: N), rounded up to 250. The traced peak of those runs, 1059 and 898 B per disc, lies
#: under the model's 400 + 3 × 250 = 1150.
STAGE_BYTES_PER_DISC = 250
#: Memory of the interpreter with numpy, scipy, pandas and gnet.md loaded (212 MB
#: measured peak RSS) and numba's compilation of the MD kernels on a first run.
BASE_BYTES = 400 * 2**20


def memory_estimate(n: int, n_stages: int = len(DEFAULT_STAGES) + 1) -> int:
    """Estimated peak memory in bytes of :func:`compress` of ``n`` discs through
    ``n_stages`` stages (default: the default stages and the Π₀ one), from the size
    model above, without allocating anything (``gnet md`` checks it against the
    machine's memory before it starts)."""
    n = as_int("n", n, minimum=4)
    n_stages = as_int("n_stages", n_stages, minimum=1)
    return BASE_BYTES + n * (SIMULATION_BYTES_PER_DISC + STAGE_BYTES_PER_DISC * n_stages)


#: Where the Π₀ stage starts when Π₀ is searched (:func:`compress`, ``pi0_stage``).
PI0_STAGES = ("search", "initial")


def compress(n: int = 1024, *, law: str = "linear", seed=0, stages=DEFAULT_STAGES, pi0=None,
             direct=False, params=None, criterion=None, sigma_a=0.1, out=None,
             pi0_stage="search", progress=True) -> list[Packing]:
    """Generate the paper's packings of ``n`` discs at the pressures ``stages`` × Π₀.

    Parameters
    ----------
    n : int
        Number of discs (a perfect square).
    law : {"linear", "hertz"}
        Contact law (ignored when ``params`` is given).
    seed : int, SeedSequence or None
        Seed of the radii (the dynamics is deterministic).
    stages : sequence of float
        Pressure ratios Π/Π₀ (default :data:`DEFAULT_STAGES`).
    pi0 : float or None
        Π₀; None finds it with :func:`reference_pressure`.
    direct : bool
        Compress each pressure directly from the initial configuration.
    params : MDParams, criterion : RestCriterion
    out : path or None
        Checkpoint folder (see the module docstring); resumes a run found there.
    pi0_stage : {"search", "initial"}
        When Π₀ is searched (``pi0`` None, staged): "search" (default) takes the last
        rest state of the search, a packing at rest at exactly Π₀ with δR within the
        search's tolerance, as the Π₀ stage (its ``stage_steps`` count every MD step
        of the search); "initial" compresses the initial configuration at Π₀ once more
        (2–2.7× the steps; ``benchmarks/md.md`` shows that the
        statistics of the two agree). Ignored with ``pi0`` given or ``direct``:
        the Π₀ stage then starts from the initial configuration.
    progress : bool
        tqdm bars per stage.

    Returns
    -------
    list of Packing
        In the order of :func:`stage_plan`.
    """
    params = MDParams(law=law) if params is None else params
    if not isinstance(params, MDParams):
        raise ValueError(f"params: expected an MDParams, got {type(params).__name__}")
    criterion = RestCriterion() if criterion is None else criterion
    plan = stage_plan(stages, direct=direct)
    if pi0 is not None and (isinstance(pi0, bool) or not isinstance(pi0, (int, float))
                            or not (math.isfinite(pi0) and pi0 > 0)):
        raise ValueError(f"pi0: expected a finite number > 0 or None (find it), got {pi0!r}")
    if not isinstance(pi0_stage, str) or pi0_stage not in PI0_STAGES:
        raise ValueError(f"pi0_stage: expected one of {PI0_STAGES}, got {pi0_stage!r}")
    from_search = pi0 is None and not direct and pi0_stage == "search"
    seed_repr = seed if isinstance(seed, (int, type(None))) else repr(seed)
    state0 = initial_state(n, seed=seed, sigma_a=sigma_a)
    run_args = {"n": n, "law": params.law, "seed": seed_repr, "stages": [r for r, _ in plan],
                "direct": bool(direct), "pi0": pi0, "sigma_a": sigma_a,
                "params": params.to_dict(), "criterion": criterion.to_dict(),
                "pi0_stage": pi0_stage}
    args = (state0, plan, params, criterion, pi0, seed_repr, from_search)
    if out is None:
        return _compress(*args, None, progress)
    with folder_lock(out):
        outdir = ensure_out_dir(out)
        _check_run(outdir / "run.json", run_args)
        return _compress(*args, outdir, progress)


def _compress(state0, plan, params, criterion, pi0, seed_repr, from_search, outdir, progress):
    """The stages of :func:`compress`, resuming from (and saving into) ``outdir``.
    ``from_search``: the Π₀ stage (index 0) is the search's last rest state."""
    packings: list[Packing] = []
    rows = []
    bar = tqdm(total=len(plan), desc="stages", unit="stage", disable=not progress)
    try:
        pi0, calib, search = _find_pi0(state0, params, criterion, pi0, outdir, progress)
        for k, (ratio, parent) in enumerate(plan):
            folder = outdir / stage_name(k, ratio) if outdir is not None else None
            pk = _saved_stage(folder, k, ratio, pi0, seed_repr, from_search and k == 0)
            if pk is None:
                start = state0 if parent is None else packings[parent].state
                if from_search and k == 0:
                    if search is None:  # resumed between the search and its stage's save
                        again, _, search = _search(state0, params, criterion,
                                                   progress=progress)
                        if again != pi0:
                            raise ValueError(
                                f"out: reference.json holds Π₀ = {pi0!r}, the search of "
                                f"this run finds {again!r}; delete reference.json")
                    sim, rec = search
                else:
                    sim, rec = relax(start, params, ratio * pi0, criterion=criterion,
                                     ratio=ratio, progress=progress,
                                     desc=f"stage {k}: Π={ratio:g}Π₀")
                pk = packing_from(sim, params, rec, start_steps=start.steps,
                                  start_time=start.time, pressure_ratio=ratio,
                                  reference_pressure=pi0, seed=seed_repr, stage=k,
                                  parent_stage=parent, reference_search=calib,
                                  from_search=bool(from_search and k == 0))
                if folder is not None:
                    pk.write(folder)
            packings.append(pk)
            rows.append(pk.summary())
            if outdir is not None:
                write_frame(pd.DataFrame(rows), outdir / "stages.csv")
            bar.update(1)
    except BaseException as exc:
        if interrupted(exc):
            mark_progress(exc, len(packings), len(plan), "stages")
        raise
    finally:
        bar.close()
    return packings


def _saved_stage(folder, k: int, ratio: float, pi0: float, seed_repr,
                 from_search: bool) -> Packing | None:
    """The saved packing of stage ``k`` in ``folder`` if it passes its checks (see the
    module docstring), else None (a warning says why when a saved stage is refused)."""
    if folder is None or not (folder / "meta.json").is_file():
        return None
    try:
        pk = Packing.read(folder)
    except ValueError as exc:  # FileFormatError: unreadable, or a checksum mismatch
        log.warning("md: stage %s not used (%s); computing it again", folder, exc)
        return None
    want = {"stage": k, "pressure_ratio": ratio, "reference_pressure": pi0,
            "seed": seed_repr, "from_search": from_search}
    got = {name: pk.meta.get(name) for name in want}
    if "checksums" not in json.loads((folder / "meta.json").read_text()):
        problem = "its meta.json has no checksums (written by an older gnet)"
    elif got != want:
        problem = f"it was made for {got}, this run needs {want}"
    else:
        return pk
    log.warning("md: stage %s not used (%s); computing it again", folder, problem)
    return None


def stages_frame(packings) -> pd.DataFrame:
    """The ``stages.csv`` table of a list of packings."""
    return pd.DataFrame([p.summary() for p in packings])


#: Entries of an MD ``run.json`` that say what wrote it, not what was run: a resume
#: ignores them (a newer gnet resumes an older one's stages when the arguments agree).
_RUN_LABELS = ("command", "gnet")


def _check_run(path: Path, run_args: dict) -> None:
    """Refuse a folder whose ``run.json`` holds other arguments; write it when there is
    none (the arguments, and ``command`` "md" and the gnet version that wrote it)."""
    from gnet import __version__

    text = json.dumps(run_args, indent=2, sort_keys=True, default=str)
    old = read_run_json(path)  # a file that is not a JSON object: an error naming it
    if old is not None:
        old = {k: v for k, v in old.items() if k not in _RUN_LABELS}
        if old != json.loads(text):
            raise ValueError(f"out: {str(path.parent)!r} holds a run with other arguments "
                             f"(see {path.name}); use another --out folder or delete it")
    else:
        labelled = {"command": "md", "gnet": __version__, **json.loads(text)}
        write_text(path, json.dumps(labelled, indent=2, sort_keys=True))


def check_reference(path: Path) -> None:
    """A ``reference.json`` (the Π₀ calibration a resumed run reuses) that cannot be read
    as ``{"pi0": number > 0, "iterations": [...]}`` is a ValueError naming the file and
    the fix, instead of a traceback from the resume (:func:`compress` and ``gnet md``
    check it before reading it)."""
    if not path.is_file():
        return
    try:
        info = json.loads(path.read_text())
        pi0 = info["pi0"]
        ok = (not isinstance(pi0, bool) and isinstance(pi0, (int, float)) and math.isfinite(pi0)
              and pi0 > 0 and isinstance(info["iterations"], list))
        why = "" if ok else "'pi0' is not a number > 0 or 'iterations' is not a list"
    except ValueError as exc:  # JSONDecodeError, UnicodeDecodeError
        why = f"not valid JSON: {exc}"
    except (KeyError, TypeError):
        why = "expected a JSON object with the entries 'pi0' and 'iterations'"
    if why:
        raise ValueError(f"{str(path)!r} is broken ({why}); it holds the Π₀ calibration of "
                         "this run: remove the file to recompute Π₀, or use a fresh --out")


def _find_pi0(state0, params, criterion, pi0, outdir, progress):
    """(Π₀, the search table or None, the search's last (simulation, record) or None
    when Π₀ was given or read from ``reference.json``)."""
    if pi0 is not None:
        return float(pi0), None, None
    ref = outdir / "reference.json" if outdir is not None else None
    if ref is not None and ref.is_file():
        check_reference(ref)
        info = json.loads(ref.read_text())
        return float(info["pi0"]), info["iterations"], None
    pi0, table, search = _search(state0, params, criterion, progress=progress)
    calib = table.to_dict(orient="records")
    if ref is not None:
        write_text(ref, json.dumps({"pi0": pi0, "target_delta_R": DELTA_R0,
                                    "iterations": calib}, indent=2))
    return pi0, calib, search


def realization(ss, index: int = 0, *, out: str, n: int, law: str, stages,
                mu: float | None = None, protocol: str | None = None) -> list[str]:
    """One staged MD run (:func:`compress`, radii from ``ss``) saved under
    ``out/realizationKKK``; returns the stage folders relative to ``out`` (the
    :func:`gnet.ensemble.run` task of ``gnet paper`` and ``gnet study``). Finished stages
    already on disk are read, not simulated again.

    ``mu`` (friction coefficient) and ``protocol`` (``"quench"``: gnet's rest, the
    paper's kinetic criterion then the FIRE quench; ``"kinetic"``: the kinetic criterion
    alone) default to :class:`gnet.md.MDParams` and :class:`RestCriterion`."""
    rel = f"realization{index:03d}"
    params = None if mu is None else MDParams(law=law, mu=mu)
    criterion = None if protocol is None else RestCriterion(quench=protocol == "quench")
    packs = compress(n, law=law, seed=ss, stages=tuple(stages), params=params,
                     criterion=criterion, out=Path(out) / rel, progress=False)
    return [f"{rel}/{stage_name(p.meta['stage'], p.meta['pressure_ratio'])}" for p in packs]


def cache_key(n: int, law: str, stages) -> dict:
    """The key of saved :func:`realization` results with the default parameters and rest
    criterion (:func:`gnet.ensemble.run`): the arguments, :data:`VERSION`, and every
    parameter of :class:`gnet.md.MDParams` and :class:`RestCriterion`."""
    return {"model": "gnet.md.compress", "n": n, "law": law, "stages": list(stages),
            "protocol": VERSION, "params": MDParams(law=law).to_dict(),
            "criterion": RestCriterion().to_dict()}

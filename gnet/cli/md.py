"""``gnet md``: molecular-dynamics packings of polydisperse discs under staged pressures.

Writes into ``--out`` one packing folder per stage (``stageKK_xR``: particles.csv,
contacts.csv, meta.json, and network.png, the contact network with line width ∝ force),
``stages.csv`` (pressure, steps, time, δR, contacts, Z, residuals), ``run.json`` and,
when Π₀ is searched, ``reference.json``. A killed run restarted with the same
arguments resumes after the last finished stage. ``--ensemble M`` runs M independent
packings (seeds spawned from ``--seed``) through :func:`gnet.ensemble.run`, each in
``realizationKKK/``, and writes ``ensemble_stages.csv``.
"""

from __future__ import annotations

import functools
from pathlib import Path

import pandas as pd

from gnet._files import ensure_out_dir, write_frame
from gnet._validate import as_positive
from gnet.cli import hold_out
from gnet.cli._options import check_memory, default_workers, int_at_least
from gnet.cli._out import start_run, write_run_json
from gnet.schema import conform


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "md", help="MD packings of discs under staged pressures (paper Sec. III.B)",
        description="Compress N polydisperse discs between two walls at Π0 (found from "
                    "δR = 6.25e-4 unless --pi0 is given), then in stages up and down; one "
                    "packing folder per stage in --out.")
    p.add_argument("--n", type=int_at_least(4), default=1024,
                   help="number of discs, a perfect square (1024)")
    p.add_argument("--law", choices=("linear", "hertz"), default="linear", help="contact law")
    p.add_argument("--seed", type=int_at_least(0), default=0, help="seed of the radii (0)")
    p.add_argument("--stages", default="default",
                   help="'default' (0.01 ... 100) or comma-separated ratios Π/Π0, e.g. 1,10")
    p.add_argument("--pi0", default="auto", help="Π0 in units of K, or 'auto' to find it")
    p.add_argument("--direct", action="store_true",
                   help="compress every pressure directly from the initial configuration")
    p.add_argument("--pi0-stage", choices=("search", "initial"), default=None,
                   help="with --pi0 auto: the Π0 stage is the last rest state of the Π0 search "
                        "(search, default) or the initial configuration compressed again at Π0 "
                        "(initial: 2-2.7x the steps)")
    p.add_argument("--out", required=True, help="output folder (also the checkpoint)")
    p.add_argument("--force-tol", type=float, default=None,
                   help="force-balance tolerance (relative to the mean contact force and F_wall; "
                        f"default {FORCE_TOL:g}; not with --kinetic-only)")
    p.add_argument("--kinetic-only", action="store_true",
                   help="the paper's kinetic rest criterion only (walls still balanced)")
    p.add_argument("--max-steps", type=int_at_least(1), default=2_000_000,
                   help="MD steps per stage (default 2e6 = 2000000)")
    p.add_argument("--dt", type=float, default=None, help="time step (default from contact time)")
    p.add_argument("--mu", type=float, default=0.2, help="kinetic friction coefficient (0.2)")
    p.add_argument("--ensemble", type=int_at_least(1), default=1,
                   help="number of independent packings")
    p.add_argument("--workers", type=int_at_least(1), default=default_workers(),
                   help="processes for --ensemble (default: the cores available)")
    p.add_argument("--no-figures", action="store_true", help="skip the network figures")
    p.add_argument("--no-progress", action="store_true", help="hide the progress bars")
    p.add_argument("--vtk", action="store_true",
                   help="ParaView files: packing.vtu in every stage folder (particles with F, "
                   "q, Z, stress, chain; contacts; walls) and stages.pvd per run to play them")
    p.set_defaults(func=main)


#: ``--force-tol`` when not given.
FORCE_TOL = 1e-3
#: ``--pi0-stage`` when not given.
PI0_STAGE = "search"


def resolve_options(args) -> None:
    """Refuse option pairs of which one would be silently dropped, then fill in the
    defaults of ``--force-tol`` and ``--pi0-stage`` (None: not given)."""
    if args.kinetic_only and args.force_tol is not None:
        raise ValueError(f"--force-tol {args.force_tol:g} has no effect with --kinetic-only (the "
                         "rest criterion is then the kinetic one alone, no force balance of the "
                         "discs): drop one of the two")
    if args.direct and args.pi0_stage is not None:
        raise ValueError(f"--pi0-stage {args.pi0_stage} has no effect with --direct (every "
                         "pressure, Π0's too, is compressed from the initial configuration): "
                         "drop one of the two")
    args.force_tol = FORCE_TOL if args.force_tol is None else args.force_tol
    args.pi0_stage = PI0_STAGE if args.pi0_stage is None else args.pi0_stage


def parse_stages(text: str) -> tuple:
    """'default' or a comma-separated list of positive ratios."""
    from gnet.md import DEFAULT_STAGES

    if text.strip() == "default":
        return DEFAULT_STAGES
    try:
        values = tuple(float(x) for x in text.split(",") if x.strip())
    except ValueError:
        raise ValueError("--stages: expected 'default' or numbers like 1,10,100, "
                         f"got {text!r}") from None
    if not values:
        raise ValueError("--stages: no pressure ratio given")
    return values


def run_packing(seed, index=0, *, out, n, law, stages, pi0, direct, mu, dt, force_tol,
                kinetic_only, max_steps, pi0_stage, figures, progress) -> list:
    """One packing run (also the :func:`gnet.ensemble.run` task): stages into ``out``,
    figures, and the stages table as records."""
    from gnet.md import BlowUpError, compress, stages_frame
    from gnet.md.protocol import check_reference

    params, crit = _settings(law=law, mu=mu, dt=dt, force_tol=force_tol,
                             kinetic_only=kinetic_only, max_steps=max_steps)
    folder = Path(out) if index is None else Path(out) / f"realization{index:03d}"
    check_reference(folder / "reference.json")
    try:
        packings = compress(n, law=law, seed=seed, stages=stages, pi0=pi0, direct=direct,
                            params=params, criterion=crit, out=folder, pi0_stage=pi0_stage,
                            progress=progress)
    except BlowUpError as exc:
        given = f"--pi0 {pi0:g}" if pi0 is not None else "the pressures found from --pi0 auto"
        raise ValueError(
            f"the MD run blew up ({exc}). With {given} and --stages "
            f"{','.join(f'{r:g}' for r in stages)} "
            "the discs overlap too much in one step: lower --pi0 (or use --pi0 auto) or the "
            "largest --stages ratio, or give a smaller --dt; the arguments are recorded in "
            f"{str(folder / 'run.json')!r}, so rerun in a fresh --out folder (or delete it)"
        ) from None
    if figures:
        from gnet.md.protocol import stage_name

        for pk in packings:
            png = folder / stage_name(pk.meta["stage"], pk.meta["pressure_ratio"]) / "network.png"
            if not png.is_file():
                save_network_figure(pk, png)
    frame = stages_frame(packings)
    frame.insert(0, "realization", 0 if index is None else index)
    return frame.to_dict(orient="records")


def _settings(*, law, mu, dt, force_tol, kinetic_only, max_steps):
    """The MD parameters and rest criterion of the options (validated by their classes)."""
    from gnet.md import MDParams, RestCriterion

    return (MDParams(law=law, mu=mu, dt=dt),
            RestCriterion(force=not kinetic_only, force_tol=force_tol, max_steps=max_steps))


def save_network_figure(packing, path) -> None:
    """The contact network of ``packing`` as a PNG (atomic write)."""
    from gnet.plots import save_figure
    from gnet.plots.network import draw_network
    from gnet.plots.style import figure

    fig, axes = figure(1, 1, width=7.0, height=6.0)
    ratio = packing.meta.get("pressure_ratio")
    draw_network(packing.to_network(), axes[0][0],
                 title=f"Π = {ratio:g} Π0 ({packing.meta.get('law')}), N = {packing.n}, "
                       f"Z = {packing.Z:.2f}")
    save_figure(fig, path, dpi=110)


def main(args) -> int:
    from gnet import ensemble

    resolve_options(args)
    n = args.n
    stages = parse_stages(args.stages)
    pi0 = (None if str(args.pi0).strip() == "auto"
           else as_positive("--pi0", _float("--pi0", args.pi0)))
    m, workers = args.ensemble, args.workers
    # validate everything before --out is created: a refused run leaves no folder behind
    _settings(law=args.law, mu=args.mu, dt=args.dt, force_tol=args.force_tol,
              kinetic_only=args.kinetic_only, max_steps=args.max_steps)
    from gnet.md import initial_state, memory_estimate, stage_plan

    plan = stage_plan(stages, direct=args.direct)
    check_memory(f"--n {n}", memory_estimate(n, len(plan) + 1), concurrent=min(workers, m),
                 fix="use a smaller --n" + (" or fewer --workers" if min(workers, m) > 1 else ""))
    initial_state(n, seed=args.seed)
    hold_out(args)  # one writer per --out folder, for the whole run
    out = ensure_out_dir(args.out)
    kw = {"out": out, "n": n, "law": args.law, "stages": stages, "pi0": pi0,
          "direct": args.direct, "mu": args.mu, "dt": args.dt, "force_tol": args.force_tol,
          "kinetic_only": args.kinetic_only, "max_steps": args.max_steps,
          "pi0_stage": args.pi0_stage, "figures": not args.no_figures}
    if m == 1:
        rows = run_packing(args.seed, None, progress=not args.no_progress, **kw)
        print(pd.DataFrame(rows).drop(columns="realization").to_string(index=False))
        return _vtk(args, out)
    task = functools.partial(run_packing, progress=False, **kw)
    key = {"command": "md", **{k: (list(v) if isinstance(v, tuple) else v)
                               for k, v in kw.items() if k not in ("out", "figures")}}
    start_run(out, args)
    results = ensemble.run(task, m, seed=args.seed, workers=workers, out=out, key=key,
                           progress=not args.no_progress, desc="MD packings")
    frame = pd.DataFrame([row for rows in results for row in rows])
    write_frame(conform("md/ensemble_stages.csv", frame), out / "ensemble_stages.csv")
    write_run_json(out, args, status="done", realizations=[f"realization{k:03d}" for k in range(m)])
    summary = frame.groupby("pressure_ratio")[["delta_R", "contacts", "Z"]].agg(["mean", "std"])
    print(summary.to_string())
    return _vtk(args, out)


def _vtk(args, out: Path) -> int:
    """--vtk: the ParaView files of the run (:func:`gnet.cli._topology.md_vtk`)."""
    if args.vtk:
        from gnet.cli._topology import md_vtk

        print("ParaView: " + ", ".join(map(str, md_vtk(out))))
    return 0


def _float(name, text) -> float:
    try:
        return float(text)
    except ValueError:
        raise ValueError(f"{name}: expected a number or 'auto', got {text!r}") from None

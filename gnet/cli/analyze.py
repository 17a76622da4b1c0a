"""``gnet analyze PATH... --out DIR``: the paper's statistics of packings read from files.

One or many packings (an ensemble, or a pressure series with ``--pressure-from``) in any
format :func:`gnet.io.read_packing` reads. Writes (CSV by default, ``--table-format
parquet`` for Parquet) ``particles``, ``packings``, ``histogram_F``, ``histogram_q``,
``correlation_F``, ``correlation_q``, ``histogram_qc``, ``K1``, ``fits`` (and ``*_scalar``
tables with ``--scalar-model``), figures ``P_F.png``, ``C_F.png``, ``network.png`` (3D
packings: a slab seen from the side, :func:`gnet.plots.network.projection`; unless
``--no-figures``), and with ``--graphml`` one ``network_<packing>.graphml`` per packing
(the packing's label made a flat, unique file name: ``g/x/P1`` gives ``network_g_x_P1``).
Everything is computed by :func:`gnet.analysis.packing.packing_tables`. One PATH of a
LAMMPS, MercuryDPM or PeGS2 run is analysed frame by frame (``--frames``, default the
last): every table then has ``frame`` and ``timestep`` (or ``time``) columns, and
``frames.csv`` and ``frames.png`` one row (point) per frame (:func:`gnet.runs.run_tables`).
"""

from __future__ import annotations

import logging
import re
import textwrap
from pathlib import Path

import numpy as np

from gnet.cli import hold_out
from gnet.cli._options import address, int_at_least, plain
from gnet.cli._out import input_records, start_run, write_run_json
from gnet.schema import conform

log = logging.getLogger(__name__)

#: Above this many particles drawn (3D: in the slab the figure shows) the contact-network
#: figure is skipped (drawing millions of segments takes minutes and shows nothing).
NETWORK_FIGURE_MAX = 20000
#: Inputs of at least this many bytes (the files of every PATH) are long: the command then
#: shows its phases on stderr (reading, contacts, tables, mechanics, figures; the logger
#: ``gnet.phases``), unless ``--no-progress``.
LONG_INPUT_BYTES = 10_000_000
_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


def register(subparsers) -> None:
    import argparse

    from gnet.io import lammps, mercury, pegs
    from gnet.io.policies import DOWNS, DOWNS_3D, NEGATIVE_FORCES
    from gnet.io.registry import FORMATS, READERS

    recipes = "\n\n".join(m.RECIPE for m in (lammps, mercury, pegs))
    p = subparsers.add_parser(
        "analyze", help="statistics of packings read from files (gnet, LAMMPS, MercuryDPM, PeGS)",
        description=plain(__doc__.split("\n\n")[1]) if __doc__ else None,
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="recipes per tool:\n\n" + recipes + "\n\nexamples:\n"
        "  gnet analyze data/gnet/P1 --out results/P1\n"
        "  gnet analyze data/gnet/P* --pressure-from meta --out results/series\n"
        "  gnet analyze data/mercury_real/flat --periodic-x --out results/mercury\n"
        "  gnet analyze data/lammps_real/fix_walls --wall-columns f_floor --out results/lammps\n"
        "  gnet analyze data/lammps_real/run_2d --frames all --wall-types 2 \\\n"
        "      --local-columns i,j,fn,dx,dy,dist,tx,ty --out results/run_2d")
    p.add_argument("paths", nargs="+", metavar="PATH", help="packing files or folders")
    p.add_argument("--format", default="auto", choices=FORMATS,
                   help="file format of every PATH; auto tells it from the files ("
                   + "; ".join(f"{r.name}: {' '.join(r.patterns)}" for r in READERS.values())
                   + ")")
    p.add_argument("--out", required=True, help="output folder")
    p.add_argument("--contacts", help="contact file when PATH is a single file ("
                   + "; ".join(r.contacts for r in READERS.values() if r.contacts) + ")")
    p.add_argument("--down", choices=tuple(dict.fromkeys(DOWNS + DOWNS_3D)), default=None,
                   help="direction of 'down' in the files (write --down=-y); default: the "
                   "format's convention (+y gnet/PeGS, -y LAMMPS/MercuryDPM)")
    p.add_argument("--pressure-from", choices=("meta", "name"), default=None,
                   help="group packings by Π/Π0: from meta.json (pressure_ratio) or the last "
                   "number in each PATH's name")
    p.add_argument("--keep-rattlers", action="store_true",
                   help="keep rattlers in the statistics (always excluded from F̄)")
    p.add_argument("--friction", choices=("auto", "yes", "no"), default="auto",
                   help="rattler rule: 'no' = frictionless, a disc needs d+1 = 3 force-bearing "
                   "contacts; 'yes' = frictional, 2; 'auto' (default): from the packing's "
                   "metadata ('friction' or 'mu'), else its tangential forces; a file without "
                   "them leaves friction unknown (never assumed): said at run time, and a rule "
                   "that depends on it needs yes or no. Recorded in packings.csv (friction, "
                   "min_contacts, rattler_rule)")
    p.add_argument("--min-contacts", type=int, default=None,
                   help="set the rattler rule directly: fewer force-bearing contacts make a "
                   "rattler (overrides --friction)")
    p.add_argument("--negative-forces", choices=NEGATIVE_FORCES, default="zero",
                   help="tensile (negative) normal forces, which LAMMPS and MercuryDPM write "
                   "for damped separating contacts and PeGS2 for f·cos α with |α| > π/2: "
                   "'zero' (default) keeps the contact as touching but carrying no "
                   "compressive load; 'drop' removes the row; 'error' refuses the file. "
                   "Counted in packings.csv (negative_contacts, negative_force_share)")
    p.add_argument("--j-max", type=int, default=10, help="largest in-plane lag (units 2a_D)")
    p.add_argument("--k-max", type=int, default=10, help="largest vertical lag (layer spacings)")
    p.add_argument("--scalar-model", action="store_true",
                   help="also solve the scalar model on each contact graph (*_scalar tables)")
    p.add_argument("--mechanics", action="store_true",
                   help="also the Love-Weber stress, fabric and force chains (Peters et al. "
                   "2005) of each packing, on the true wall geometry (wall particles of "
                   "--wall-types or --fixed-as-wall kept as particles, fix wall/gran side walls "
                   "kept): s_* and chain columns in particles.csv, stress_* (with "
                   "stress_volume, stress_volume_from), wall_stress_* (floor, lid, sides), "
                   "fabric_*, chain columns in packings.csv, chains.csv, chains.png")
    p.add_argument("--fields", metavar="w=W,grid=G[,kernel=K]", default=None,
                   help="coarse-grained fields (gnet.analysis.fields) of each packing, of the "
                   "last frame of a run: kernel width w and cell size grid in the file's "
                   "length units, kernel gaussian (default, cut at 3w) or lucy: "
                   "fields.csv (or .parquet: density, volume fraction, contact stress on the "
                   "grid; velocity and kinetic stress where the file has velocities, LAMMPS "
                   "vx vy vz) and fields.png (the stress along the axis and its depth "
                   "profile)")
    p.add_argument("--graphml", action="store_true", help="write each contact network as GraphML")
    p.add_argument("--no-figures", action="store_true",
                   help="write the tables only (no P_F.png, C_F.png, network.png)")
    p.add_argument("--table-format", choices=("csv", "parquet"), default="csv",
                   help="format of the tables (parquet needs pyarrow)")
    r = p.add_argument_group("runs (one PATH of a LAMMPS, MercuryDPM or PeGS2 run)")
    r.add_argument("--frames", metavar="SPEC", default=None,
                   help="frames of the run to analyse, each as one packing: last (default), "
                   "first, all, START:STOP:STEP (timesteps, or times, as the files count "
                   "them; STOP inclusive, each part optional) or T1,T2,...; --timestep, "
                   "--time and --frame are aliases of one value. Every table gets frame and "
                   "timestep (LAMMPS) or time (MercuryDPM; PeGS2: frame number) columns, "
                   "and frames.csv (frames.png) has one row (point) per frame; a frame that "
                   "cannot be analysed is a row with its reason, and the exit code is 0 "
                   "when at least one frame was analysed")
    r.add_argument("--workers", type=int_at_least(1), default=1,
                   help="local processes analysing frames in parallel (default 1; the "
                   "tables do not depend on it)")
    r.add_argument("--scheduler", type=address, default=None, metavar="ADDRESS",
                   help="analyse the frames on a Dask cluster at this address, e.g. "
                   "tcp://127.0.0.1:8786")
    r.add_argument("--no-progress", action="store_true",
                   help="hide the progress bar of frames and the phases of a long input")
    p.add_argument("--gap-tolerance", default="0.25", metavar="X|off",
                   help="largest surface gap of a listed contact, relative to a_i+a_j: a "
                   "number >= 0 (default 0.25), or 'off' for no check")
    g = p.add_argument_group("format options")
    g.add_argument("--wall-types", help="LAMMPS: atom types of wall particles, e.g. 2,3 "
                   "(none: as --no-walls)")
    g.add_argument("--no-walls", action="store_true",
                   help="LAMMPS: no atom type is a wall, = --wall-types none (a dump with an "
                   "atom type that looks like one, fixed or a layer at the boundary, is "
                   "refused without --wall-types, --wall-columns or this)")
    g.add_argument("--wall-columns", metavar="SPEC",
                   help="LAMMPS: wall contacts from fix wall/gran ... contacts columns in the "
                   "particle dump: a fix prefix (f_floor), several (f_floor,f_lid), or "
                   "role=column pairs (flag=f_floor[1],fy=f_floor[3],cy=f_floor[6])")
    g.add_argument("--timestep", type=int,
                   help="LAMMPS: snapshot to read (default: last); alias of --frames T")
    g.add_argument("--local-columns",
                   help="LAMMPS: meaning of the ENTRIES columns, in order (i,j,fn,dx,dy,dist; "
                   "- to skip) or as role=column pairs (i=c_pl[1],j=c_pl[2],fn=c_pf[1])")
    g.add_argument("--time", type=float,
                   help="MercuryDPM: output time (default: last frame); alias of --frames T")
    g.add_argument("--periodic-x", action="store_true", help="MercuryDPM: x is periodic")
    g.add_argument("--periodic-y", action="store_true",
                   help="MercuryDPM 3D (z the axis): y is periodic")
    g.add_argument("--fixed-as-wall", action="store_true",
                   help="MercuryDPM: the fixed particles (a rough base) are the bottom wall")
    g.add_argument("--frame", type=int,
                   help="PeGS: frame of the adjacency list (default: last); alias of --frames F")
    g.add_argument("--scale", type=float, help="PeGS: length units per pixel")
    g.add_argument("--box-x", type=float, help="PeGS: periodic width in pixels")
    from gnet.cli._topology import add_arguments

    add_arguments(p)
    p.set_defaults(func=run)


#: The ``gnet analyze`` option of a reader option whose name differs from it.
_OPTION_FLAGS = {"columns": "local_columns"}


def _reader_options(args) -> dict:
    """The reader options given on the command line (every option of
    :func:`gnet.io.registry.all_options` the CLI has; unset and empty ones left out)."""
    from gnet.io.lammps import parse_columns
    from gnet.io.registry import all_options

    opts = {}
    for name in all_options():
        value = getattr(args, _OPTION_FLAGS.get(name, name), None)
        if value is None or value is False or value == "":
            continue
        if name == "wall_types":
            value = _wall_types(value)
        elif name == "columns":
            value = parse_columns(value, "--local-columns")
        opts[name] = value
    if args.no_walls:
        if opts.get("wall_types") not in (None, "none") or "wall_columns" in opts:
            raise ValueError("--no-walls: says the dump has no walls, but --wall-types or "
                             "--wall-columns names some; give one or the other")
        opts["wall_types"] = "none"
    return opts


def _wall_types(text: str):
    """--wall-types as the reader takes it: a list of integers, or "none"."""
    if text.strip().lower() == "none":
        return "none"
    try:
        return [int(t) for t in text.split(",") if t.strip()]
    except ValueError:
        raise ValueError(f"--wall-types: expected integers separated by commas (or none), got "
                         f"{text!r}") from None


def _pressure(net, path: Path, how: str | None):
    if how is None:
        return None
    if how == "meta":
        for key in ("pressure_ratio", "pressure"):
            v = net.meta.get(key)
            if v is not None:
                try:
                    v = float(v)
                except (TypeError, ValueError):
                    continue
                if np.isfinite(v) and v > 0:
                    return v
        raise ValueError(f"--pressure-from meta: {path} has no positive pressure_ratio or "
                         "pressure in its metadata; use --pressure-from name")
    name = _name(path)
    found = _NUMBER.findall(name)
    if not found or not float(found[-1]) > 0:
        raise ValueError(f"--pressure-from name: no positive number in the name {name!r}")
    return float(found[-1])


def _name(path: Path) -> str:
    """A packing's name: its file's stem or its folder's name, of the resolved path (so
    that ``.`` is named after the folder it is), never empty."""
    full = path.resolve()
    return (full.stem if path.is_file() else full.name) or str(full)


def _unique_paths(paths: list[Path]) -> None:
    """Refuse a packing given twice (it would count as two realizations)."""
    seen = {}
    for p in paths:
        key = p.resolve()
        if key in seen:
            raise ValueError(f"PATH: {str(p)!r} is given twice (also as {str(seen[key])!r}); "
                             "each packing of an ensemble must be listed once")
        seen[key] = p


class _reader_warnings_muted:  # noqa: N801 (a context manager, named as it reads)
    """Within the block, the readers' warnings (logger ``gnet.io`` and below) are not
    shown: for a frame read again after the run (its packing for ``run.json``, the figures
    and the exports), whose warnings the run already printed. Errors still are."""

    def __enter__(self):
        self.logger = logging.getLogger("gnet.io")
        self.level = self.logger.level
        self.logger.setLevel(logging.ERROR)
        return self

    def __exit__(self, *exc):
        self.logger.setLevel(self.level)
        return False


def _labels(paths: list[Path]) -> list[str]:
    names = [_name(p) for p in paths]
    if len(set(names)) == len(names):
        return names
    return [str(p) for p in paths]


def _file_names(labels: list[str]) -> list[str]:
    """Flat, unique file-name stems for packing labels (which may be paths such as
    ``g/x/P1``): runs of characters other than letters, digits, ``.``, ``_``, ``-``
    become ``_``, the stem keeps its last 150 characters (file-name limits); a stem
    already taken (ignoring case) gets ``_2``, ``_3``, ..."""
    out, seen = [], set()
    for lab in labels:
        stem = re.sub(r"[^A-Za-z0-9._-]+", "_", str(lab)).strip("._")[-150:] or "packing"
        name, k = stem, 1
        while name.lower() in seen:
            k += 1
            name = f"{stem}_{k}"
        seen.add(name.lower())
        out.append(name)
    return out


def _graphml(tables, labels, nets, out: Path) -> None:
    """network_<label>.graphml of every packing, with F, q, Z and rattler per node."""
    from gnet.io import write_graphml

    parts = tables["particles"]
    for lab, stem, net in zip(labels, _file_names(labels), nets):
        p = parts[parts["packing"] == lab].set_index("node")
        node = p.reindex(np.arange(net.n_nodes))[["F", "q", "Z", "rattler"]]
        node["rattler"] = node["rattler"].fillna(False).astype(bool)
        write_graphml(net, out / f"network_{stem}.graphml", node.reset_index(drop=True))


def _figures(tables, nets, labels, out: Path) -> None:
    from matplotlib.figure import Figure

    from gnet.plots import save_figure
    from gnet.plots.lattice import plot_P_F
    from gnet.plots.style import legend

    hist = tables["histogram_F"].copy()
    if "Pi" in hist.columns:
        hist["group"] = [f"Π/Π0 = {v:g}" for v in hist["Pi"]]
    save_figure(plot_P_F(hist), out / "P_F.png")
    corr = tables["correlation_F"]
    fig = Figure(figsize=(8.0, 3.6), layout="constrained")
    ax, kx = fig.subplots(1, 2)
    groups = [(None, corr)] if "Pi" not in corr.columns else list(corr.groupby("Pi"))
    for key, d in groups:
        label = (labels[0] if len(labels) == 1 else f"{len(labels)} packings") if key is None \
            else f"Π/Π0 = {key:g}"
        c0, ck = d[d["k"] == 0], d[d["j"] == 0]
        ax.errorbar(c0["j"], c0["C"], yerr=c0["C_err"], marker="o", ms=3, capsize=2, label=label)
        kx.errorbar(ck["k"], ck["C"], yerr=ck["C_err"], marker="o", ms=3, capsize=2, label=label)
    for a in (ax, kx):
        a.axhline(0, color="0.6", lw=0.8)
    ax.set_xlabel(r"j (units of $2a_D$)")
    ax.set_ylabel(r"$C_0(j)$ (same layer)")
    kx.set_xlabel("k (layer spacings)")
    kx.set_ylabel(r"$C_k(0)$ (same column)")
    legend(kx)
    save_figure(fig, out / "C_F.png")
    from gnet.network import WALL_KINDS
    from gnet.plots.network import draw_network, network_figure, projection

    net = nets[0]
    walls = np.isin(net.kind, WALL_KINDS)
    drawn = int(projection(net)["shown"][~walls].sum())
    if drawn > NETWORK_FIGURE_MAX:
        log.warning("network.png not drawn: %d particles to draw, more than %d (too many "
                    "segments to draw legibly); the tables are complete", drawn,
                    NETWORK_FIGURE_MAX)
        return

    def wrap(text):  # a long packing label must not run the title off the canvas
        return textwrap.fill(text, 48)

    parts = tables["particles"]
    first = parts[parts["packing"] == labels[0]]
    fig, ax = network_figure(net)
    draw_network(net, ax, rattlers=first.loc[first["rattler"], "node"].to_numpy(),
                 title=wrap(f"{labels[0]}: contacts (width ∝ force), rattlers in red"))
    save_figure(fig, out / "network.png")
    if "chain" in first.columns:
        from gnet.plots.network import draw_chains

        fig, ax = network_figure(net)
        draw_chains(net, first.set_index("node")["chain"], ax,
                    title=wrap(f"{labels[0]}: force chains (Peters et al. 2005)"))
        save_figure(fig, out / "chains.png")


def _check_options(args) -> None:
    """The options checked before any file is read (``--fields`` parsed in place)."""
    if args.min_contacts is not None and args.min_contacts < 1:
        raise ValueError(f"--min-contacts: expected an integer >= 1, got {args.min_contacts}")
    if args.j_max < 0 or args.k_max < 0:
        raise ValueError("--j-max, --k-max: expected integers >= 0")
    args.fields = None if args.fields is None else parse_fields(args.fields)
    from gnet.cli._topology import parse_gammas

    parse_gammas(args.communities)  # refused before any file is read


def _input_bytes(paths: list[Path]) -> int:
    """The bytes of the files of ``paths`` (a folder: the files in it)."""
    total = 0
    for path in paths:
        files = [p for p in path.iterdir() if p.is_file()] if path.is_dir() else [path]
        total += sum(p.stat().st_size for p in files if p.exists())
    return total


class _Phases:
    """Shows the phases of a long input on stderr, "gnet analyze: <phase> (t = 12 s)":
    the messages of the logger ``gnet.phases`` (the analysis says what it computes) and
    those of the command. A no-op when not ``enabled``."""

    def __init__(self, enabled: bool):
        import sys
        import time

        self.logger = logging.getLogger("gnet.phases")
        self.handler = None
        self.size = 0  # bytes of the input
        if not enabled:
            return
        t0 = time.monotonic()

        def stamp(record):
            record.elapsed = f"{time.monotonic() - t0:.0f}"
            return True

        self.handler = logging.StreamHandler(sys.stderr)
        self.handler.addFilter(stamp)
        self.handler.setFormatter(logging.Formatter("gnet analyze: %(message)s "
                                                    "(t = %(elapsed)s s)"))
        self.logger.addHandler(self.handler)
        self.logger.setLevel(logging.INFO)
        self.logger.propagate = False

    def __call__(self, message: str, *args) -> None:
        if self.handler is not None:
            self.logger.info(message, *args)

    def close(self) -> None:
        if self.handler is not None:
            self.logger.removeHandler(self.handler)
            self.logger.setLevel(logging.NOTSET)
            self.logger.propagate = True


def run(args) -> int:
    from gnet.io.policies import parse_gap_tolerance

    _check_options(args)
    paths = [Path(p) for p in args.paths]
    _unique_paths(paths)
    if args.contacts and len(paths) > 1:
        raise ValueError("--contacts: only with a single PATH (give folders holding both files "
                         "to analyse many packings)")
    opts = _reader_options(args)
    gap = parse_gap_tolerance(args.gap_tolerance)
    fmt = _run_format(args, paths)
    if fmt is not None:
        return _run_frames(args, paths[0], fmt, opts, gap)
    if args.frames is not None:
        raise ValueError("--frames: selects the frames of one run: give one PATH of a LAMMPS, "
                         "MercuryDPM or PeGS2 run (without --pressure-from)")
    size = _input_bytes(paths)
    phase = _Phases(size >= LONG_INPUT_BYTES and not args.no_progress)
    phase.size = size
    try:
        return _analyse(args, paths, opts, gap, phase)
    finally:
        phase.close()


def _analyse(args, paths: list[Path], opts: dict, gap, phase: _Phases) -> int:
    """Read, analyse and write the packings ``paths`` (one packing each), showing the
    phases of a long input (``phase``)."""
    from gnet._files import ensure_out_dir
    from gnet.analysis.packing import packing_tables, table_options
    from gnet.io import read_packing, write_table
    from gnet.runs import has_wall_particles

    nets, views, pressures = [], [], []
    from tqdm import tqdm

    def read(path, **more):
        return read_packing(path, args.format, contacts=args.contacts, down=args.down,
                            gap_tolerance=gap, negative_forces=args.negative_forces,
                            **opts, **more)

    # one writer per --out folder, for the whole run: taken before the input is read, so
    # that a second analysis into the folder is refused at once, not after its reading
    hold_out(args)
    phase("reading %d packing(s), %.0f MB", len(paths), phase.size / 1e6)
    for path in tqdm(paths, desc="reading", unit="packing", disable=len(paths) < 2):
        net = read(path)
        nets.append(net)
        # the mechanics see a wall made of particles as its particles, F and q as flat
        views.append(read(path, walls="particles")
                     if args.mechanics and has_wall_particles(net) else net)
        pressures.append(_pressure(net, path, args.pressure_from))
    labels = _labels(paths)
    tables = packing_tables(nets, pressures=pressures if args.pressure_from else None,
                            labels=labels, **table_options(**_analysis(args), mechanics_nets=views))
    out = ensure_out_dir(args.out)
    run = _start_run(out, args, opts)
    tables = _shape(args, tables, [({"packing": lab, **({"Pi": pi} if args.pressure_from else {})},
                                    net) for lab, pi, net in zip(labels, pressures, nets)], out)
    suffix = "." + args.table_format
    phase("writing the tables")
    for name, df in tables.items():
        write_table(conform(f"analyze/{name}.csv", df), out / f"{name}{suffix}")
    write_run_json(out, args, **run, status="done",
                   packings=_packings_read(nets, labels, tables),
                   tables=[f"{name}{suffix}" for name in tables])
    if args.graphml:
        _graphml(tables, labels, nets, out)
    if args.fields:
        _write_fields(args.fields, nets, labels, out, suffix, figure=not args.no_figures)
    if not args.no_figures:
        phase("figures")
        _figures(tables, nets, labels, out)
    print(_summary(tables["packings"], nets) + f"; tables in {out}")
    return 0


def _start_run(out: Path, args, opts: dict, **more) -> dict:
    """Write ``run.json`` with ``status`` "running" before the tables (so that the folder
    says what it holds even if the run is killed) and return its fields: the inputs
    (``paths`` resolved, the files with sizes and sha256), the reader and analysis
    options."""
    given = [*args.paths, args.contacts]
    run = dict(paths=[str(Path(p).resolve()) for p in given if p is not None],
               inputs=input_records(given), reader_options=opts, analysis=_analysis(args),
               **more)
    return start_run(out, args, **run)


def _packings_read(nets, labels, tables) -> list[dict]:
    """``run.json``'s ``packings``: per packing its label, format, source, snapshot
    (timestep, time or frame when the file has one), discs and the scale factors of
    packings.csv (F_mean in the file's force unit, axis_flip)."""
    pk = tables["packings"].set_index("packing")
    out = []
    for lab, net in zip(labels, nets):
        row = {"packing": lab, "format": net.meta.get("format", "gnet"),
               "source": net.meta.get("source")}
        row.update({k: net.meta[k] for k in ("timestep", "time", "frame") if k in net.meta})
        row.update(N=int(pk.loc[lab, "N"]), F_mean=float(pk.loc[lab, "F_mean"]),
                   axis_flip=str(pk.loc[lab, "axis_flip"]))
        out.append(row)
    return out


def _shape(args, tables, items, out, *, run=None) -> dict:
    """The tables with those of --topology and --communities; the --vtk files written
    (:mod:`gnet.cli._topology`), its figures unless --no-figures."""
    from gnet.cli._topology import analyze_shape, figures, wanted

    if not wanted(args):
        return tables
    tables = analyze_shape(args, tables, items, out, run=run)
    if not args.no_figures:
        figures(tables, out)
    return tables


def _summary(pk, nets) -> str:
    """The summary line of the packings ``pk`` read as ``nets``."""
    kinds = {"discs" if net.dim == 2 else "spheres" for net in nets}
    return (f"gnet analyze: {len(nets)} packing(s), {int(pk['N'].sum())} "
            f"{' and '.join(sorted(kinds))}, "
            f"N_C = {int(pk['N_C'].sum())}, Z = {float(pk['Z'].mean()):.3f} "
            f"({float(pk['Z_nr'].mean()):.3f} without rattlers), rattlers "
            f"{int(pk['rattlers'].sum())} (rule: fewer than {int(pk['min_contacts'].iloc[0])} "
            f"force-bearing contacts); tangential forces: {_tangential_note(nets)}")


def _analysis(args) -> dict:
    """The options of :func:`gnet.analysis.packing.packing_tables` the command gives, flat
    (:func:`gnet.analysis.packing.table_options`; run.json records them so)."""
    return dict(keep_rattlers=args.keep_rattlers, friction=args.friction,
                min_contacts=args.min_contacts, j_max=args.j_max, k_max=args.k_max,
                scalar=args.scalar_model, mechanics=args.mechanics)


def _run_format(args, paths) -> str | None:
    """The run format of the one PATH (LAMMPS, MercuryDPM, PeGS2), analysed frame by
    frame; None for many PATHs, --pressure-from or a gnet packing (one packing each)."""
    from gnet.io.runs import run_format

    if len(paths) != 1 or args.pressure_from:
        return None
    return run_format(paths[0], args.contacts, args.format)


def _frames_spec(args, fmt: str, opts: dict) -> str:
    """--frames, or the format's alias (--timestep, --time, --frame) as one frame."""
    from gnet.io.runs import PICKS

    alias = opts.pop(PICKS[fmt], None)
    if alias is not None and args.frames is not None:
        raise ValueError(f"--frames and --{PICKS[fmt]}: give one of them (--{PICKS[fmt]} T is "
                         "--frames T)")
    if alias is None:
        return args.frames
    return f"{alias:g}" if isinstance(alias, float) else str(alias)


def _run_frames(args, path: Path, fmt: str, opts: dict, gap) -> int:
    """``gnet analyze RUN [--frames SPEC]``: every selected frame as one packing, its
    tables streamed to their files as it is done (:func:`gnet.runs.write_run`)."""
    from gnet._files import ensure_out_dir
    from gnet.cli._topology import run_figures, shape_options
    from gnet.runs import RunPlan, read_spec, write_run

    spec = _frames_spec(args, fmt, opts)
    options = dict(opts, gap_tolerance=gap, negative_forces=args.negative_forces)
    if args.down is not None:
        options["down"] = args.down
    hold_out(args)  # one writer per --out folder, for the whole run, before any reading
    read = read_spec(path, args.contacts, format=None if args.format == "auto" else fmt,
                     options=options)
    label = _labels([path])[0]
    out = ensure_out_dir(args.out)
    run = _start_run(out, args, opts, frames=spec or "last")
    plan = RunPlan(frames=spec, label=label, analysis=_analysis(args), workers=args.workers,
                   scheduler=args.scheduler, progress=not args.no_progress,
                   table_format=args.table_format, shape=shape_options(args))
    done = write_run(read, out, plan)
    frames, tables, source = done["frames"], done["last"], done["source"]
    suffix = "." + args.table_format
    analysed = int((frames["status"] == "analysed").sum())
    last = int(tables["packings"]["frame"].iloc[0])
    if "shape" in done and not args.no_figures:
        run_figures(done["shape"], label, out)
    with _reader_warnings_muted():  # printed when the frame was analysed: not twice
        net = source.read(source.frames[last])
    clock = source.clock
    write_run_json(out, args, **run, status="done", clock=clock,
                   frames_read=[{"frame": int(r["frame"]), clock: r[clock],
                                 "status": r["status"]} for r in frames.to_dict(orient="records")],
                   packings=_packings_read([net], [label], {
                       k: df[df["frame"] == last] for k, df in tables.items() if "frame" in df}),
                   tables=sorted(Path(f).name for f in done["written"].values()))
    if args.graphml:
        _graphml(tables, [label], [net], out)
    if args.fields:
        _write_fields(args.fields, [net], [label], out, suffix, figure=not args.no_figures)
    if not args.no_figures:
        _frames_figure(frames, source.clock, out)
        _figures(tables, [net], [label], out)
    print(_summary(tables["packings"], [net]) + f"; {source.clock} "
          f"{source.frames[last].value:g} (frame {last}); {analysed} of {len(frames)} frame(s) "
          f"analysed (frames{suffix}); tables in {out}")
    return 0


#: The keys of --fields and their defaults (None: required).
FIELDS_KEYS = {"w": None, "grid": None, "kernel": "gaussian"}


def parse_fields(text: str) -> dict:
    """``--fields w=W,grid=G[,kernel=K]`` as the keywords of
    :func:`gnet.analysis.fields.coarse_grain` (w, grid > 0 in the file's length units;
    kernel gaussian or lucy), or a ValueError naming what is wrong."""
    out = dict(FIELDS_KEYS)
    for part in filter(None, (p.strip() for p in str(text).split(","))):
        key, eq, value = part.partition("=")
        key = key.strip()
        if not eq or key not in FIELDS_KEYS:
            raise ValueError(f"--fields: expected w=WIDTH,grid=CELL[,kernel=gaussian|lucy], "
                             f"got {part!r} in {text!r}")
        out[key] = value.strip()
    missing = [k for k, v in out.items() if v is None]
    if missing:
        raise ValueError(f"--fields: give {' and '.join(f'{k}=' for k in missing)} (e.g. "
                         "--fields w=0.5,grid=0.25: kernel width and cell size in the file's "
                         "length units)")
    for key in ("w", "grid"):
        try:
            out[key] = float(out[key])
        except ValueError:
            raise ValueError(f"--fields: {key}= must be a number, got {out[key]!r}") from None
        if not out[key] > 0 or not np.isfinite(out[key]):
            raise ValueError(f"--fields: {key}= must be a finite number > 0, got {out[key]!r}")
    if out["kernel"] not in ("gaussian", "lucy"):
        raise ValueError(f"--fields: kernel= is gaussian or lucy, got {out['kernel']!r}")
    return out


def _write_fields(spec: dict, nets, labels, out: Path, suffix: str, *, figure: bool) -> None:
    """fields.csv (or .parquet): the coarse-grained fields of every packing, one row per
    grid point with the packing's label in front; fields.png of the first packing."""
    import pandas as pd

    from gnet.analysis.fields import coarse_grain
    from gnet.io import write_table

    computed = [coarse_grain(net, **spec) for net in nets]
    frames = []
    for lab, f in zip(labels, computed):
        df = f.to_frame()
        df.insert(0, "packing", lab)
        frames.append(df)
    write_table(conform("analyze/fields.csv", pd.concat(frames, ignore_index=True)),
                out / f"fields{suffix}")
    if figure:
        _fields_figure(computed[0], nets[0], labels[0], out)


def _fields_figure(fields, net, label: str, out: Path) -> None:
    """fields.png: σ along the compression axis on the grid (a 2D map; in 3D averaged over
    y) and its depth profile."""
    from matplotlib.figure import Figure

    from gnet.plots import save_figure

    ax_name = "xyz"[net.axis]
    comp = f"s_{ax_name}{ax_name}"
    df = fields.to_frame()
    depth = fields.profile(net.axis)
    fig = Figure(figsize=(10.0, 4.5), layout="constrained")
    left, right = fig.subplots(1, 2, width_ratios=(2, 1))
    mean = df.groupby(["x", ax_name], as_index=False)[comp].mean()
    grid = mean.pivot(index=ax_name, columns="x", values=comp)
    image = left.pcolormesh(grid.columns, grid.index, grid.to_numpy(), shading="nearest")
    left.invert_yaxis()  # the axis points down
    left.set_aspect("equal")
    left.set_xlabel("x")
    left.set_ylabel(f"{ax_name} (down)")
    fig.colorbar(image, ax=left, label=f"σ_{ax_name}{ax_name}")
    right.plot(depth[comp], depth[ax_name], marker=".")
    right.invert_yaxis()
    right.set_xlabel(f"σ_{ax_name}{ax_name} (mean over the plane)")
    right.set_ylabel(f"{ax_name} (down)")
    fig.suptitle(f"{label}: coarse-grained stress ({df.attrs.get('kernel', '')}, "
                 f"w = {df.attrs.get('w', float('nan')):g})")
    save_figure(fig, out / "fields.png")


def _frames_figure(frames, clock: str, out: Path) -> None:
    """frames.png: Z, the wall forces and the mean normal force against the clock."""
    from matplotlib.figure import Figure

    from gnet.plots import save_figure

    done = frames[frames["status"] == "analysed"]
    t = done[clock].to_numpy(float)
    fig = Figure(figsize=(7.0, 7.0), layout="constrained")
    ax = fig.subplots(3, 1)
    ax[0].plot(t, done["Z"], marker="o", ms=3)
    ax[0].set_ylabel("Z")
    for wall in ("bottom", "top"):
        ax[1].plot(t, done[f"wall_force_{wall}"], marker=".", label=f"{wall} wall")
    ax[1].set_ylabel("wall force")
    ax[1].legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))  # beside the data
    ax[2].plot(t, done["mean_fn"], marker="o", ms=3)
    ax[2].set_ylabel(r"mean $f_n$")
    for a in ax:
        a.set_xlabel(clock)
        for x in frames.loc[frames["status"] != "analysed", clock].to_numpy(float):
            a.axvline(x, color="0.85", lw=0.8, zorder=0)  # frames not analysed
    save_figure(fig, out / "frames.png")


def _tangential_note(nets) -> str:
    """How many packings carry tangential forces (packings.csv ``tangential``) and in how
    many of them those are friction (:func:`gnet.analysis.packing.friction_ratio` above
    ``FRICTION_FT_RATIO``), for the summary line."""
    from gnet.analysis.packing import FRICTION_FT_RATIO, friction_ratio

    ratios = [r for r in map(friction_ratio, nets) if r is not None]
    if not ratios:
        return "none (normal forces only)"
    read = "all" if len(ratios) == len(nets) else f"{len(ratios)} of {len(nets)} packings"
    friction = sum(r > FRICTION_FT_RATIO for r in ratios)
    return (f"{read}, friction in {friction} (sum |ft| > {FRICTION_FT_RATIO:g} sum |f| between "
            "particles; used by the stress, not by F and q)")

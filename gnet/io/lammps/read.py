"""Reading a LAMMPS packing: :func:`read_lammps` (files) and
:func:`read_lammps_snapshot` (one particle snapshot and its contacts), and the input
lines that write what they read (:data:`RECIPE`)."""

from __future__ import annotations

import numpy as np

from gnet.io.assemble import Geometry, ParticleTable, assemble, with_velocities
from gnet.io.lammps.dump import pick_snapshot, snapshots
from gnet.io.lammps.parse import check_radii, parse_contacts, parse_particles
from gnet.io.lammps.walls import (
    particle_wall_contacts,
    particles_view,
    refuse_unnamed_walls,
    wall_positions,
    wall_specs,
    warn_no_walls,
    with_fix_walls,
)
from gnet.io.policies import GAP_TOLERANCE, ReadPolicy, check_down
from gnet.io.text import read_lines
from gnet.network import BOTTOM_WALL_ID, TOP_WALL_ID, ForceNetwork

#: The LAMMPS input lines that write what :func:`read_lammps` reads, and the command that
#: analyses them (shown by ``gnet analyze --help``).
RECIPE = """\
LAMMPS input (2D, atom_style sphere, a granular pair style), before the run that ends at rest:
  compute     pl all property/local patom1 patom2 cutoff radius
  compute     pf all pair/local force dx dy dist cutoff radius
  dump        atoms all custom 1000 particles.dump id type x y radius
  dump        local all local 1000 contacts.local c_pl[1] c_pl[2] c_pf[1] c_pf[2] c_pf[3] c_pf[4]
  dump_modify local colname 1 patom1 colname 2 patom2 colname 3 force &
              colname 4 dx colname 5 dy colname 6 dist
  (versions that refuse 'dx dy': compute pf all pair/local fx fy cutoff radius, and
   colname 3 fx colname 4 fy; versions without colname: --local-columns i,j,fn,dx,dy,dist)
Walls made of particles of their own type (here 2):
  gnet analyze RUNDIR --wall-types 2 --out results
Walls from fix wall/gran (ID floor): add the keyword 'contacts' to the fix and
f_floor[1] f_floor[2] f_floor[3] f_floor[5] f_floor[6] to the atoms dump:
  gnet analyze RUNDIR --wall-columns f_floor --out results
3D (spheres, gravity along -z; walls from particles of their own type):
  compute     pf all pair/local force dx dy dz dist cutoff radius
  dump        atoms all custom 1000 particles.dump id type x y z radius
  dump        local all local 1000 contacts.local c_pl[1] c_pl[2] c_pf[1] c_pf[2] &
              c_pf[3] c_pf[4] c_pf[5]
  gnet analyze RUNDIR --wall-types 2 --local-columns i,j,fn,dx,dy,dz,dist --out results
Friction (gran/* pair styles): the tangential force on patom1 is pair/local p1 p2 p3:
  compute     pt all pair/local p1 p2 p3 cutoff radius
  (append c_pt[1] c_pt[2] c_pt[3] to the dump local, and tx,ty,tz to --local-columns)
"""


def read_lammps(path, contacts=None, *, timestep=None, wall_types=(), wall_columns=None,
                down=None, columns=None, gap_tolerance=GAP_TOLERANCE,
                negative_forces="zero", dimension="auto", walls="flat") -> ForceNetwork:
    """Read a LAMMPS ``dump custom`` of particles and a ``dump local`` of contacts.

    Parameters
    ----------
    path : path-like
        The particle dump (``.gz`` read transparently).
    contacts : path-like
        The contact dump (``compute property/local patom1 patom2`` + ``compute
        pair/local``). Required.
    timestep : int, optional
        Snapshot to read (default: the last one in the particle dump).
    wall_types : iterable of int, or "none"
        Atom types of wall particles (see the module docstring). A type that no atom
        has is an error. ``"none"`` says that no atom type is a wall: without it,
        ``wall_types`` or ``wall_columns``, a dump with an atom type that looks like a
        wall (:func:`~gnet.io.lammps.walls.wall_type_guesses`: its atoms do not move, or
        they form one layer at the bottom or top with every contact on one side, or each
        is touched from one side only) is refused with the option to pass.
    wall_columns : str, list of str or dict, optional
        Wall contacts from ``fix wall/gran ... contacts``, whose per-atom array is dumped
        with the particles: the fix's dump prefix (``"f_floor"``: columns
        ``f_floor[1]`` flag, ``[2]``, ``[3]`` force on the particle, ``[5]``, ``[6]``
        contact point; a list or a comma-separated string for several fixes), or one
        mapping of roles ``flag``, ``fx``, ``fy``, ``cx``, ``cy`` to ATOMS columns
        (``fy`` and ``cy`` required; as a str ``"fy=f_w[3],cy=f_w[6]"``).
    down : {"-y", "+y"} (2D), {"-z", "+z", "-y", "+y"} (3D), optional
        Default "-y" in 2D and "-z" in 3D: the file's y (z) points up, gravity along −y
        (−z); that coordinate is negated. The letter names the compression axis.
    columns : dict, list or str, optional
        Meaning of the ENTRIES columns (module docstring); a str is split on commas as
        on the command line: ``"i,j,fn,dx,dy,dist"`` or ``"i=c_pl[1],j=c_pl[2],fn=c_pf[1]"``.
    gap_tolerance : float or None
        See :func:`gnet.io.read_packing`.
    negative_forces : {"zero", "drop", "error"}
        Tensile normal forces: see :func:`gnet.io.assemble.assemble`.
    dimension : {"auto", 2, 3}
        2D discs or 3D spheres; "auto" (default): 3 when the dump's z column holds more
        than one value (module docstring).
    walls : {"flat", "particles"}
        The view of a wall made of particles (``wall_types``). "flat" (default, for F
        and q, the paper's quantities): the wall particles become the flat top or bottom
        wall node (module docstring). "particles" (for the mechanics: stress, fabric,
        chains): they stay particles, of kind :attr:`~gnet.network.NodeKind.WALL_PARTICLE`,
        with their centres, radii and the whole force of every contact with them; the
        flat wall nodes then carry the ``fix wall/gran`` contacts only.
    Returns
    -------
    ForceNetwork
        ``meta["dimension"]`` records the dimension read; ``meta["box_bounds"]`` the
        box of the dump, ((lo, hi) per direction of the file, 2D: x and y), and
        ``meta["walls"]`` the view of the wall particles;
        ``meta["wall_contacts_source"]`` is "particles" (wall contacts from wall
        particles), "fix" (from ``wall_columns``), "particles+fix" or "none" (no wall
        contact: a warning is logged, naming the options that supply them).
    """
    check_dimension(dimension, down, walls)
    policy = ReadPolicy(gap_tolerance, negative_forces)
    if contacts is None:
        raise ValueError("contacts: the LAMMPS reader needs the dump local file of contacts "
                         "(compute property/local patom1 patom2 + compute pair/local force); "
                         "pass contacts=")
    lines = read_lines(path)
    snap = pick_snapshot(path, snapshots(path, lines, "ATOMS"), timestep)
    return read_lammps_snapshot(path, dict(snap, lines=lines), contacts, None,
                                wall_types=wall_types, wall_columns=wall_columns, down=down,
                                columns=columns, policy=policy, dimension=dimension,
                                walls=walls)


def check_dimension(dimension, down, walls="flat") -> None:
    """``dimension`` is "auto", 2 or 3, ``down`` (None: the default) fits it and
    ``walls`` is "flat" or "particles", or a ValueError naming the option."""
    if dimension not in ("auto", 2, 3):
        raise ValueError(f"dimension: expected 'auto', 2 or 3, got {dimension!r}")
    if walls not in ("flat", "particles"):
        raise ValueError(f"walls: expected 'flat' or 'particles', got {walls!r}")
    if down is not None:
        check_down(down, 2 if dimension == 2 else 3)


def read_lammps_snapshot(path, snap: dict, contacts, csnap: dict | None, *, wall_types=(),
                         wall_columns=None, down=None, columns=None, policy: ReadPolicy,
                         dimension="auto", walls="flat") -> ForceNetwork:
    """The packing of one particle snapshot and its contact snapshot: the stages of
    :func:`read_lammps` after the snapshots are found.

    ``snap`` is a snapshot of :func:`snapshots` with the file's ``lines``, or one whose
    ``data`` holds its parsed block (``gnet.io.frames`` builds them from
    :func:`gnet.io.snapshots.read_block`, so that a run is read one snapshot at a time);
    ``csnap`` likewise for the contacts, or None: the snapshot of the file ``contacts``
    at ``snap``'s timestep. The options are those of :func:`read_lammps`, the policy
    checked."""
    lines = snap.get("lines")
    no_walls = isinstance(wall_types, str) and wall_types.strip().lower() == "none"
    if no_walls:
        wall_types = ()
        if wall_columns is not None:
            raise ValueError("wall_types: 'none' says the dump has no walls, but wall_columns "
                             "names some; give one or the other")
    p = parse_particles(path, lines, snap, dimension=dimension, down=down, wall_types=wall_types)
    specs = (wall_specs(path, p.columns, wall_columns, p.header_line, p.down[1], p.dim)
             if wall_columns is not None else [])
    check_radii(p)
    if csnap is None:
        clines = read_lines(contacts)
        csnap = dict(pick_snapshot(contacts, snapshots(contacts, clines, "ENTRIES"),
                                   snap["timestep"]), lines=clines)
    c = parse_contacts(contacts, csnap.get("lines"), csnap, columns, p)
    if not (no_walls or p.wall_types or specs):
        refuse_unnamed_walls(path, p, c)
    meta = {"format": "lammps", "timestep": snap["timestep"], "contacts": str(contacts),
            "wall_types": list(p.wall_types), "dimension": p.dim, "walls": walls,
            "box_bounds": [[float(v) for v in b] for b in p.bounds[:p.dim]]}
    if walls == "particles":
        return with_dump_velocities(particles_view(p, c, specs, policy, meta), p)
    table, top, n_particle_walls = particle_wall_contacts(p, c, meta)
    fix_y = {TOP_WALL_ID: np.zeros(0), BOTTOM_WALL_ID: np.zeros(0)}
    if specs:
        table, fix_y = with_fix_walls(p, table, specs, meta)
    wall_y = wall_positions(p, top, fix_y, bool(specs))
    sources = [s for s, n in (("particles", n_particle_walls),
                              ("fix", meta.get("wall_fix_contacts", 0))) if n]
    meta["wall_contacts_source"] = "+".join(sources) or "none"
    if not (sources or no_walls):  # wall_types="none": the user said there are none
        warn_no_walls(p, specs)
    disc = ~p.is_wall
    particles = ParticleTable(path=path, ids=p.ids[disc], pos=p.pos[disc], radius=p.radius[disc],
                              lines=p.lines[disc])
    boxes = {f"box_{x}": tuple(p.bounds[k]) if p.periodic[k] else None
             for k, x in enumerate("xyz"[:p.dim])}
    return with_dump_velocities(assemble(particles, table, Geometry(down=p.down, wall_y=wall_y,
                                                               **boxes),
                                    policy=policy, duplicates="error", meta=meta), p)


def with_dump_velocities(net: ForceNetwork, p) -> ForceNetwork:
    """``net`` with the dump's velocities, when it has ``vx vy`` (``vz`` in 3D):
    :func:`gnet.io.assemble.with_velocities` (a wall particle keeps its own)."""
    names = [f"v{x}" for x in "xyz"[:p.dim]]
    if not all(n in p.columns for n in names):
        return net
    v = p.data[:, [p.columns.index(n) for n in names]]
    return with_velocities(net, p.ids, v, ax=p.ax, down=p.down, names=" ".join(names))

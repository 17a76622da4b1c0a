"""LAMMPS text dumps: particles from ``dump custom``, contacts from ``dump local``.

Particles: a ``dump custom`` file (optionally gzipped, possibly many snapshots)::

    ITEM: TIMESTEP
    1000
    ITEM: NUMBER OF ATOMS
    2
    ITEM: BOX BOUNDS pp ff pp
    0.0 20.0
    -1.0 30.0
    -0.5 0.5
    ITEM: ATOMS id type x y z radius
    1 1 2.5 3.0 0.0 1.0
    ...

Columns are found by name: ``id``; ``type`` (needed with ``wall_types``); x from ``x``,
``xu``, ``xs`` or ``xsu`` (scaled ones are multiplied out with the box); y likewise;
``radius`` or ``diameter``. ``BOX BOUNDS`` flags give periodicity: ``pp`` in x makes
the network periodic in x. Triclinic boxes are accepted only with zero tilt.

**2D or 3D** (``dimension``): a dump whose ``z`` column (or ``zu``, ``zs``, ``zsu``)
holds more than one value is a 3D packing of spheres (``dimension="auto"``, the
default); one without a z column, or with every z equal (``fix enforce2d``), is 2D and
z is ignored. In 3D, z is the compression axis by default (``down="-z"``, gravity along
−z: z is negated), every periodic direction of the box other than the axis (``pp`` in x
and/or y) gets the minimum image, ``dx dy dz`` / ``fx fy fz`` replace ``dx dy`` /
``fx fy``, and walls are planes normal to the axis, made of wall particles
(``wall_types``) as in 2D, or ``fix wall/gran`` contacts (``wall_columns``), read in 3D
as in 2D (roles ``fz``, ``cz`` added; the axis force and contact point are required).

Contacts: a ``dump local`` file of ``compute property/local patom1 patom2`` and
``compute pair/local force [dx dy] [dist]`` (or ``fx fy``), both with ``cutoff radius``
(:data:`RECIPE` gives the input lines), e.g.::

    compute pl all property/local patom1 patom2 cutoff radius
    compute pf all pair/local force dx dy dist cutoff radius
    dump 2 all local 1000 contacts.dump c_pl[1] c_pl[2] c_pf[1] c_pf[2] c_pf[3] c_pf[4]

whose ``ITEM: ENTRIES`` header then reads ``c_pl[1] c_pl[2] c_pf[1] ...``: LAMMPS
names these columns after the computes, not after their meaning. Columns named
meaningfully with ``dump_modify colname`` are recognized by themselves:
``patom1``/``id1``/``i``, ``patom2``/``id2``/``j``, ``force``/``fn``, ``fx``/``fy``,
``dx``/``dy``, ``dist``. Otherwise gnet needs to be told which is which, with
``columns=``: a mapping ``{"i": "c_pl[1]", "j": "c_pl[2]", "fn": "c_pf[1]", "dx":
"c_pf[2]", "dy": "c_pf[3]", "dist": "c_pf[4]"}``, a list naming every ENTRIES column in
order (``["i", "j", "fn", "dx", "dy", "dist"]``, ``"-"`` for a column to ignore), or
either as one comma-separated string (``"i,j,fn,dx,dy,dist"``,
``"i=c_pl[1],j=c_pl[2],fn=c_pf[1]"``).

Sign of ``fx fy``: LAMMPS's ``pair/local fx fy`` is the force on ``patom1`` from
``patom2``, F·(x₁ − x₂)/r with F > 0 for repulsion (checked on real output: its length is
``pair/local force`` and it points from atom 2 to atom 1 in loaded contacts). gnet's
normal force is its projection fn = f·(x₁ − x₂)/|x₁ − x₂| (x₁ − x₂ from dx, dy when
present, else the minimum image of the positions): compressive positive; a damped
separating contact gives fn < 0, handled by ``negative_forces``. The rest of ``fx fy fz``
would be the tangential force, but for LAMMPS output it is round-off: every pair
style's ``single()`` returns the central force fpair·(x₁ − x₂). Central ``fx fy (fz)``
(perpendicular part ≤ :data:`CENTRAL_FORCE_RATIO` of Σ|fn|) are read as normal forces
only: ``ft`` None, ``meta["tangential"]`` false, friction unknown to the analysis;
otherwise the perpendicular part is kept as ``ft``.

Tangential (friction) forces: the ``gran/*`` pair styles give them as ``compute
pair/local p1 p2 p3`` (the tangential force on ``patom1``, checked on real output: with
it every grain of a settled packing is in force balance, with the opposite sign it is
not), read with the roles ``tx ty tz`` (``tx ty`` in 2D; or ``colname`` ``tx``/``ftx``
...): ``columns="i,j,fn,dx,dy,dz,dist,tx,ty,tz"``. They are added to the tangential part
of ``fx fy fz`` when both are given. ``meta["tangential"]`` is true when ``tx ty (tz)``
or ``fx fy (fz)`` that are not central were read; a wall-particle contact then carries,
as its normal force, the axis part of the whole force (normal + tangential) on the grain,
and its in-plane
part as the tangential force (:func:`gnet.io.assemble.flat_wall_force`); a ``fix
wall/gran`` contact likewise from the fix's force (fy, and fx as tangential).

Walls from ``fix wall/gran`` never appear in ``pair/local``. With the fix's keyword
``contacts``, its per-atom array (1: contact flag, 2–4: force on the particle from the
wall, 5–7: contact point, 8: radius) can be dumped with the particles (``f_ID[1]
f_ID[2] f_ID[3] f_ID[5] f_ID[6]``) and read with ``wall_columns="f_ID"``.
``meta["wall_contacts_source"]`` says where the wall contacts came from; without any, a
warning names the options that supply them.

Choices
-------
* ``down`` defaults to ``"-y"`` in 2D and ``"-z"`` in 3D: LAMMPS packings usually have
  gravity along −y (2D) or −z (3D), so that coordinate is negated to get gnet's
  axis-down convention.
* Wall particles (``wall_types``) are removed from the discs; every wall particle above
  the median height of the other particles belongs to the top wall, the others to the
  bottom wall; the wall node sits at the mean height of its particles. A contact with a
  wall particle becomes a contact with that wall carrying the *vertical component*
  fn·|n·ẑ| of its force (gnet's wall contacts are along the axis ẑ; with tangential
  forces, the axis part of the whole force); its overlap is computed from the real wall
  particle. Contacts between two wall particles are dropped.
* ``fix wall/gran`` contacts (``wall_columns``): the normal force is the projection of
  the wall's force on the unit vector from the contact point to the centre, and the
  contact carries its vertical component, like a wall particle's; the overlap is the
  radius minus the centre's distance to the contact point; the wall is the bottom one
  when the contact point lies below the centre (after ``down``), and it sits at the mean
  height of its contact points. Contacts more than 60° from the vertical (side walls)
  are dropped from this flat view and counted in ``meta["side_wall_contacts_dropped"]``;
  the mechanics view (``walls="particles"``) keeps every fix contact, side walls
  included, as a contact with a ``WALL_POINT`` node at its contact point.
* Pairs listed at zero force whose surfaces are apart (``cutoff type``) are dropped and
  counted in ``meta["open_pairs_dropped"]``, pairs with a wall particle included
  (``meta["open_wall_pairs_dropped"]``): :func:`gnet.io.assemble.assemble` does it,
  a wall particle's gap given to it as a negative overlap.
* dx/dy, when present, are checked (up to sign: LAMMPS writes x_i − x_j) against the
  minimum image of the positions; overlaps come from ``dist`` when present, otherwise
  from the positions.
* Without ``timestep`` the last snapshot of the particle dump is used; the contact
  dump must have a snapshot at the same timestep.
"""

from __future__ import annotations

import dataclasses
import logging
import re
from dataclasses import dataclass

import numpy as np

from gnet._deprecated import renamed_keywords
from gnet._files import write_text
from gnet.io.assemble import (
    ContactTable,
    Geometry,
    ParticleTable,
    assemble,
    flat_wall_force,
    lookup,
    unique_ids,
)
from gnet.io.policies import GAP_TOLERANCE, ReadPolicy, check_down
from gnet.io.text import FileFormatError, integral, parse_block, read_lines
from gnet.network import BOTTOM_WALL_ID, TOP_WALL_ID, ForceNetwork, NodeKind

log = logging.getLogger(__name__)

ROLES = ("i", "j", "fn", "fx", "fy", "fz", "tx", "ty", "tz", "dx", "dy", "dz", "dist")
_KNOWN = {
    "patom1": "i", "id1": "i", "atom1": "i", "i": "i",
    "patom2": "j", "id2": "j", "atom2": "j", "j": "j",
    "force": "fn", "fn": "fn", "fnorm": "fn",
    "fx": "fx", "fy": "fy", "fz": "fz", "dx": "dx", "dy": "dy", "dz": "dz", "delx": "dx",
    "dely": "dy", "delz": "dz", "dist": "dist", "tx": "tx", "ty": "ty", "tz": "tz",
    "ftx": "tx", "fty": "ty", "ftz": "tz",
}


def snapshots(path, lines: list[str], what: str) -> list[dict]:
    """The snapshots of a LAMMPS dump: a list of dicts with ``timestep``, ``n``,
    ``bounds`` (3×2 array), ``flags`` (3 str), ``columns`` (list of str), ``first`` (index
    of the first data line). ``what`` is ``"ATOMS"`` or ``"ENTRIES"``."""
    count_item = "NUMBER OF ATOMS" if what == "ATOMS" else "NUMBER OF ENTRIES"
    out = []
    k = 0
    cur: dict = {}
    while k < len(lines):
        s = lines[k].strip()
        if not s:
            k += 1
            continue
        if not s.startswith("ITEM:"):
            raise FileFormatError(path, f"expected an 'ITEM: ...' line, got {s[:40]!r}", k + 1)
        item = s[5:].strip()
        if item == "TIMESTEP":
            cur = _timestep_item(path, lines, k)
            k += 2
        elif item == count_item or item.startswith("NUMBER OF"):
            cur["n"] = _count_item(path, lines, k, item, what, count_item)
            k += 2
        elif item.startswith("BOX BOUNDS"):
            cur["bounds"], cur["flags"] = _box_item(path, lines, k, item)
            k += 4
        elif item.startswith(what):
            out.append(_data_item(path, lines, k, item, what, count_item, cur))
            k = out[-1]["first"] + cur["n"]
            cur = {}
        elif item.startswith("ATOMS") or item.startswith("ENTRIES"):
            other = "dump custom of atoms" if item.startswith("ATOMS") else "dump local"
            raise FileFormatError(path, f"'ITEM: {item.split()[0]}': this is a {other} file, "
                                  f"expected 'ITEM: {what}'", k + 1)
        else:  # ITEM: TIME, ITEM: UNITS, ... carry one value line
            k += 2
    if not out:
        raise FileFormatError(path, f"no 'ITEM: {what}' snapshot found; not a LAMMPS "
                              f"{'dump custom' if what == 'ATOMS' else 'dump local'} file")
    return out


def _need(path, lines, k, label):
    """An error unless line index ``k`` exists (the value lines of ``ITEM: label``)."""
    if k >= len(lines):
        raise FileFormatError(path, f"file ends after 'ITEM: {label}' (truncated file?)",
                              len(lines))


def _timestep_item(path, lines, k) -> dict:
    """A new snapshot from ``ITEM: TIMESTEP`` on line index ``k``: its integer timestep."""
    _need(path, lines, k + 1, "TIMESTEP")
    ts = lines[k + 1].split()
    if len(ts) != 1 or not ts[0].lstrip("-").isdigit():
        raise FileFormatError(path, f"timestep {lines[k + 1].strip()[:40]!r} is not an "
                              "integer", k + 2)
    return {"timestep": int(ts[0]), "line": k + 1}


def _count_item(path, lines, k, item, what, count_item) -> int:
    """The row count of ``ITEM: NUMBER OF ...`` on line index ``k`` (the other dump
    kind's count item is an error)."""
    if item != count_item:
        raise FileFormatError(path, f"found 'ITEM: {item}' where a {what.lower()} dump "
                              f"has 'ITEM: {count_item}' (is this the other dump file?)", k + 1)
    _need(path, lines, k + 1, item)
    nv = lines[k + 1].split()
    if len(nv) != 1 or not nv[0].isdigit():
        raise FileFormatError(path, f"count {lines[k + 1].strip()[:40]!r} is not a "
                              "non-negative integer", k + 2)
    return int(nv[0])


def _box_item(path, lines, k, item):
    """``ITEM: BOX BOUNDS [xy xz yz] f f f`` on line index ``k``: the (3, 2) bounds and
    the 3 boundary flags; a triclinic box must have zero tilt."""
    flags = item.split()[2:]
    tilt = len(flags) >= 3 and flags[:3] == ["xy", "xz", "yz"]
    if tilt:
        flags = flags[3:]
    if len(flags) != 3:
        flags = (flags + ["ff"] * 3)[:3]
    rows = []
    for m in range(3):
        _need(path, lines, k + 1 + m, item)
        try:
            vals = [float(v) for v in lines[k + 1 + m].split()]
        except ValueError:
            vals = []
        if len(vals) != (3 if tilt else 2) or not all(np.isfinite(vals)):
            raise FileFormatError(path, "box bounds line must hold "
                                  f"{3 if tilt else 2} finite numbers", k + 2 + m)
        if tilt and vals[2] != 0:
            raise FileFormatError(path, "triclinic box with a non-zero tilt: gnet "
                                  "handles orthogonal boxes only", k + 2 + m)
        rows.append(vals[:2])
    return np.array(rows), flags


def _data_item(path, lines, k, item, what, count_item, cur) -> dict:
    """The snapshot ``cur`` completed by its ``ITEM: ATOMS``/``ENTRIES`` header on line
    index ``k``: its ``columns``, ``first`` data line index and ``header_line``; the
    announced rows must all be there."""
    cols = item.split()[1:]
    if "n" not in cur or "timestep" not in cur:
        raise FileFormatError(path, f"'ITEM: {what}' before the snapshot's TIMESTEP and "
                              f"{count_item}", k + 1)
    if not cols:
        raise FileFormatError(path, f"'ITEM: {what}' names no columns", k + 1)
    first = k + 1
    last = first + cur["n"]
    if last > len(lines):
        raise FileFormatError(path, f"snapshot at timestep {cur['timestep']} announces "
                              f"{cur['n']} rows but the file ends after "
                              f"{len(lines) - first} (truncated file?)", len(lines))
    inner = next((m for m in range(first, last) if lines[m].startswith("ITEM:")), None)
    if inner is not None:
        raise FileFormatError(path, f"snapshot at timestep {cur['timestep']} announces "
                              f"{cur['n']} rows but has {inner - first}", inner + 1)
    snap = dict(cur, columns=cols, first=first, header_line=k + 1)
    snap.setdefault("bounds", None)
    snap.setdefault("flags", ["ff", "ff", "ff"])
    return snap


def _pick(path, snaps, timestep):
    if timestep is None:
        return snaps[-1]
    for s in snaps:
        if s["timestep"] == timestep:
            return s
    have = ", ".join(str(s["timestep"]) for s in snaps[:20])
    raise FileFormatError(path, f"no snapshot at timestep {timestep}; the file has {have}")


def _block(path, lines, snap, what):
    if "data" in snap:  # a block parsed already (gnet.io.snapshots.read_block)
        return snap["data"]
    first = snap["first"]
    rows = lines[first:first + snap["n"]]
    return parse_block(path, rows, first + 1, len(snap["columns"]), what)


def parse_columns(spec: str, name: str = "columns"):
    """A comma-separated ``columns=`` string as the reader takes it: ``"i,j,fn,dx,dy"``
    (roles in ENTRIES order, ``-`` skips one) gives a list, ``"i=c_pl[1],j=c_pl[2],..."``
    a dict. ``name`` is the option named in errors."""
    parts = [t.strip() for t in spec.split(",")]
    if all("=" in t for t in parts):
        pairs = [t.split("=", 1) for t in parts]
        return {r.strip(): c.strip() for r, c in pairs}
    if any("=" in t for t in parts):
        raise ValueError(f"{name}: give either roles in column order (i,j,fn,...) or "
                         f"role=column pairs, not a mix (got {spec!r})")
    return parts


def columns_example(n: int, dim: int = 2) -> str:
    """An ``--local-columns`` value for ``n`` ENTRIES columns written by :data:`RECIPE`'s
    computes (patom1 patom2, then force dx dy (dz) dist, then tangential tx ty (tz)),
    ``-`` for every further column: the example the reader's errors give."""
    axes = "xyz"[:dim]
    roles = ["i", "j", "fn", *(f"d{a}" for a in axes), "dist", *(f"t{a}" for a in axes)]
    if n < 3 + dim + 1:  # fewer columns than the recipe: the ids, force, then what fits
        roles = ["i", "j", "fn", "dist"] if n == 4 else roles[:n]
    return ",".join((roles + ["-"] * n)[:n])


def _local_roles(path, columns, mapping, header_line, dim: int = 2) -> dict:
    """{role: column index} for the ENTRIES columns."""
    roles = {}
    if isinstance(mapping, str):
        mapping = parse_columns(mapping)
    if mapping is None:
        for c, name in enumerate(columns):
            r = _KNOWN.get(name.lower())
            if r is not None and r not in roles:
                roles[r] = c
    elif isinstance(mapping, dict):
        for r, name in mapping.items():
            if r not in ROLES:
                raise ValueError(f"columns: unknown role {r!r}; roles are {ROLES}")
            if name not in columns:
                raise FileFormatError(path, f"columns: {r}={name!r} is not an ENTRIES column "
                                      f"(they are {columns})", header_line)
            roles[r] = columns.index(name)
    else:
        names = list(mapping)
        if len(names) != len(columns):
            raise FileFormatError(path, f"columns: {len(names)} role(s) given for "
                                  f"{len(columns)} ENTRIES column(s) {columns}", header_line)
        for c, r in enumerate(names):
            if r in ("-", "", None):
                continue
            if r not in ROLES:
                raise ValueError(f"columns: unknown role {r!r}; roles are {ROLES} or '-'")
            roles[r] = c
    if "i" not in roles or "j" not in roles or not ("fn" in roles or {"fx", "fy"} <= set(roles)):
        example = columns_example(len(columns), dim)
        raise FileFormatError(
            path, f"cannot tell which ENTRIES columns {columns} are the two particle ids and "
            f"the normal force; pass their roles in file order, one per column ('-' skips "
            f"one): for the columns of the recipe's computes (gnet analyze --help), pass "
            f"columns={example!r} (gnet analyze: pass --local-columns {example}), or name "
            "them with dump_modify "
            "colname (patom1 patom2 force dx dy dist)", header_line)
    return roles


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

#: Roles of the ATOMS columns of a ``fix wall/gran ... contacts`` per-atom array.
WALL_ROLES = ("flag", "fx", "fy", "fz", "cx", "cy", "cz")
# 1-based columns of that array: contact flag, force on the particle from the wall
# (fx fy fz), contact point (x y z), radius
_FIX_CONTACTS = {"flag": 1, "fx": 2, "fy": 3, "fz": 4, "cx": 5, "cy": 6, "cz": 7}
_FIX_COLUMN = re.compile(r"^(f_[A-Za-z0-9_]+)\[(\d+)\]$")


def _wall_specs(path, cols, spec, head, axis: str = "y", dim: int = 2) -> list[dict]:
    """``wall_columns`` as a list of {role: ATOMS column index}, one per wall fix;
    ``axis`` the file's compression axis letter, whose force and contact-point roles are
    required; ``dim`` the dimension (no z roles in 2D)."""
    need = (f"f{axis}", f"c{axis}")
    roles = tuple(r for r in WALL_ROLES if dim == 3 or not r.endswith("z"))
    if isinstance(spec, str):
        parts = [t.strip() for t in spec.split(",") if t.strip()]
        if parts and all("=" in t for t in parts):
            spec = dict(t.split("=", 1) for t in parts)
        elif any("=" in t for t in parts):
            raise ValueError(f"wall_columns: give fix prefixes (f_floor,f_lid) or role=column "
                             f"pairs (fy=f_floor[3],cy=f_floor[6]), not a mix (got {spec!r})")
        else:
            spec = parts
    if isinstance(spec, dict):
        names = [{str(r).strip(): str(c).strip() for r, c in spec.items()}]
    elif not isinstance(spec, (list, tuple)):
        raise ValueError(f"wall_columns: expected a fix prefix such as 'f_floor', a list of "
                         f"them or a role=column mapping, got {spec!r}")
    else:
        names = []
        for prefix in spec:
            if not isinstance(prefix, str) or not prefix:
                raise ValueError(f"wall_columns: expected fix prefixes such as 'f_floor', got "
                                 f"{prefix!r}")
            names.append({r: f"{prefix}[{k}]" for r, k in _FIX_CONTACTS.items()
                          if r in roles and (f"{prefix}[{k}]" in cols or r in need)})
    if not names:
        raise ValueError("wall_columns: empty; give the fix wall/gran prefix, e.g. 'f_floor'")
    fixes = sorted({m.group(1) for c in cols if (m := _FIX_COLUMN.match(c))})
    out = []
    for mapping in names:
        unknown = set(mapping) - set(roles)
        if unknown:
            raise ValueError(f"wall_columns: unknown role(s) {sorted(unknown)}; roles are "
                             f"{roles} ({dim}D)")
        for r in need:
            if r not in mapping:
                raise ValueError(f"wall_columns: role {r!r} is needed (the force on the "
                                 f"particle from the wall along the axis {axis} and the "
                                 f"contact point's {axis})")
        idx = {}
        for r, name in mapping.items():
            if name not in cols:
                raise FileFormatError(
                    path, f"wall_columns: {r}={name!r} is not an ATOMS column (fix outputs in "
                    f"the file: {fixes or 'none'}); dump the per-atom array of 'fix ID all "
                    "wall/gran ... contacts' with the particles (f_ID[1] ... f_ID[7]) and "
                    "pass --wall-columns f_ID", head)
            idx[r] = cols.index(name)
        out.append(idx)
    return out


def _fix_wall_rows(path, data, spec, p: "DumpParticles"):
    """The contacts of one ``fix wall/gran ... contacts`` array (``spec``: role → ATOMS
    column): the touching particles' rows, their contact points and the force on them from
    the wall, (C, d) each, in the file's frame."""
    dim = p.dim
    f = np.column_stack([data[:, spec[f"f{x}"]] if f"f{x}" in spec else np.zeros(p.ids.size)
                         for x in "xyz"[:dim]])
    c = np.column_stack([data[:, spec[f"c{x}"]] if f"c{x}" in spec else p.pos[:, k]
                         for k, x in enumerate("xyz"[:dim])])
    touching = data[:, spec["flag"]] != 0 if "flag" in spec else (f != 0).any(axis=1)
    rows = np.flatnonzero(touching & ~p.is_wall)
    dist = np.hypot.reduce(p.pos[rows] - c[rows], axis=1)
    bad = np.flatnonzero(~(dist > 0))
    if bad.size:
        k = int(rows[bad[0]])
        raise FileFormatError(path, f"wall contact point of particle {int(p.ids[k])} is "
                              "its centre; are --wall-columns the fix's force and "
                              "contact-point columns?", int(p.lines[k]))
    return rows, c[rows], f[rows]


def _fix_wall_contacts(path, data, specs, p: "DumpParticles"):
    """Wall contacts from ``fix wall/gran ... contacts`` columns, in 2D and 3D: (ci, cj,
    fn, overlap, lines, contact-point coordinate along the axis, (C, d) force on the
    particle, dropped side-wall count)."""
    ax = p.ax
    gsign = 1.0 if p.down[0] == "+" else -1.0
    parts = []
    side_dropped = 0
    for spec in specs:
        rows, c, f = _fix_wall_rows(path, data, spec, p)
        n = p.pos[rows] - c  # from the contact point to the centre
        dist = np.hypot.reduce(n, axis=1)
        nhat = n / dist[:, None]
        along = np.abs(nhat[:, ax]) >= 0.5  # |angle from the axis| <= 60°: a floor or lid
        side_dropped += int((~along).sum())
        rows, nhat, dist, c, f = rows[along], nhat[along], dist[along], c[along], f[along]
        fnorm = (f * nhat).sum(axis=1)  # repulsion pushes the disc away from the wall: > 0
        below = gsign * c[:, ax] > gsign * p.pos[rows, ax]  # gnet's axis down: larger is below
        parts.append((p.ids[rows], np.where(below, BOTTOM_WALL_ID, TOP_WALL_ID),
                      fnorm * np.abs(nhat[:, ax]), np.maximum(p.radius[rows] - dist, 0.0),
                      p.lines[rows], c[:, ax], f))
    cat = [np.concatenate(v) for v in zip(*parts)]
    return (*cat, side_dropped)


def read_lammps(path, contacts=None, *, timestep=None, wall_types=(), wall_columns=None,
                down=None, columns=None, gap_tolerance=GAP_TOLERANCE,
                negative_forces="zero", dimension="auto", walls="flat",
                no_walls=False) -> ForceNetwork:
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
    wall_types : iterable of int
        Atom types of wall particles (see the module docstring). A type that no atom
        has is an error.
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
    no_walls : bool
        Say that no atom type is a wall. Without ``wall_types``, ``wall_columns`` or
        ``no_walls``, a dump whose wall contacts would be none and that has an atom type
        that looks like a wall (:func:`wall_type_guesses`: its atoms do not move, or
        they form one layer at the bottom or top with every contact on one side) is
        refused with the option to pass.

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
    snap = _pick(path, snapshots(path, lines, "ATOMS"), timestep)
    return read_lammps_snapshot(path, dict(snap, lines=lines), contacts, None,
                                wall_types=wall_types, wall_columns=wall_columns, down=down,
                                columns=columns, policy=policy, dimension=dimension,
                                walls=walls, no_walls=no_walls)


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
                         dimension="auto", walls="flat", no_walls=False) -> ForceNetwork:
    """The packing of one particle snapshot and its contact snapshot: the stages of
    :func:`read_lammps` after the snapshots are found.

    ``snap`` is a snapshot of :func:`snapshots` with the file's ``lines``, or one whose
    ``data`` holds its parsed block (``gnet.io.frames`` builds them from
    :func:`gnet.io.snapshots.read_block`, so that a run is read one snapshot at a time);
    ``csnap`` likewise for the contacts, or None: the snapshot of the file ``contacts``
    at ``snap``'s timestep. The options are those of :func:`read_lammps`, the policy
    checked."""
    lines = snap.get("lines")
    if no_walls and (wall_types or wall_columns):
        raise ValueError("no_walls: says the dump has no walls, but wall_types or wall_columns "
                         "name some; give one or the other (--no-walls or --wall-types/"
                         "--wall-columns)")
    p = parse_particles(path, lines, snap, dimension=dimension, down=down, wall_types=wall_types)
    specs = (_wall_specs(path, p.columns, wall_columns, p.header_line, p.down[1], p.dim)
             if wall_columns is not None else [])
    _check_radii(p)
    if csnap is None:
        clines = read_lines(contacts)
        csnap = dict(_pick(contacts, snapshots(contacts, clines, "ENTRIES"), snap["timestep"]),
                     lines=clines)
    c = parse_contacts(contacts, csnap.get("lines"), csnap, columns, p)
    if not (no_walls or p.wall_types or specs):
        _refuse_unnamed_walls(path, p, c)
    meta = {"format": "lammps", "timestep": snap["timestep"], "contacts": str(contacts),
            "wall_types": list(p.wall_types), "dimension": p.dim, "walls": walls,
            "box_bounds": [[float(v) for v in b] for b in p.bounds[:p.dim]]}
    if walls == "particles":
        return _particles_view(p, c, specs, policy, meta)
    table, top, n_particle_walls = particle_wall_contacts(p, c, meta)
    fix_y = {TOP_WALL_ID: np.zeros(0), BOTTOM_WALL_ID: np.zeros(0)}
    if specs:
        table, fix_y = _with_fix_walls(p, table, specs, meta)
    wall_y = _wall_positions(p, top, fix_y, bool(specs))
    sources = [s for s, n in (("particles", n_particle_walls),
                              ("fix", meta.get("wall_fix_contacts", 0))) if n]
    meta["wall_contacts_source"] = "+".join(sources) or "none"
    if not sources:
        _warn_no_walls(path, p.columns, p.types, p.wall_types, specs)
    disc = ~p.is_wall
    particles = ParticleTable(path=path, ids=p.ids[disc], pos=p.pos[disc], radius=p.radius[disc],
                              lines=p.lines[disc])
    boxes = {f"box_{x}": tuple(p.bounds[k]) if p.periodic[k] else None
             for k, x in enumerate("xyz"[:p.dim])}
    return assemble(particles, table, Geometry(down=p.down, wall_y=wall_y, **boxes),
                    policy=policy, duplicates="error", meta=meta)


def _particles_view(p: "DumpParticles", c: "DumpContacts", specs, policy, meta: dict):
    """The packing with its wall particles kept as particles (``walls="particles"``): the
    contacts as the file lists them (those between two wall particles dropped), the
    ``fix wall/gran`` contacts of ``specs`` on the flat wall nodes, and the wall particles
    of kind :attr:`~gnet.network.NodeKind.WALL_PARTICLE`."""
    keep = ~(p.is_wall[c.a] & p.is_wall[c.b])
    overlap = p.radius[c.a] + p.radius[c.b] - c.dist
    table = ContactTable(path=c.path, ci=p.ids[c.a][keep], cj=p.ids[c.b][keep],
                         fn=c.fn[keep], lines=c.lines[keep], overlap=overlap[keep],
                         branch=None if c.branch is None else c.branch[keep],
                         ft=None if c.ft is None else c.ft[keep])
    meta.update(wall_particles=int(p.is_wall.sum()),
                wall_wall_contacts_dropped=int((~keep).sum()))
    points = [_fix_wall_rows(p.path, p.data, spec, p) for spec in specs]
    meta["wall_fix_contacts"] = int(sum(r[0].size for r in points))
    meta["wall_contacts_source"] = "+".join(
        s for s, n in (("particles", int(p.is_wall.sum())),
                       ("fix", meta["wall_fix_contacts"])) if n) or "none"
    particles = ParticleTable(path=p.path, ids=p.ids, pos=p.pos, radius=p.radius, lines=p.lines)
    boxes = {f"box_{x}": tuple(p.bounds[k]) if p.periodic[k] else None
             for k, x in enumerate("xyz"[:p.dim])}
    net = assemble(particles, table, Geometry(down=p.down, **boxes),
                   policy=policy, duplicates="error", meta=meta)
    kind = net.kind.copy()
    kind[np.flatnonzero(np.isin(net.id, p.ids[p.is_wall]))] = NodeKind.WALL_PARTICLE
    return _with_wall_points(net.replace(kind=kind), p, points)


def _with_wall_points(net: ForceNetwork, p: "DumpParticles", points) -> ForceNetwork:
    """``net`` with one ``WALL_POINT`` node per ``fix wall/gran`` contact of ``points``
    (:func:`_fix_wall_rows` of every fix) at its contact point, joined to its particle by
    the wall's normal force and the rest of the fix's force as tangential (side walls
    included; the node's id: −3, −4, ...). Positions and forces go to gnet's frame (the
    axis negated with down "-")."""
    rows = np.concatenate([r[0] for r in points]) if points else np.zeros(0, int)
    if not rows.size:
        return net
    c = np.concatenate([r[1] for r in points])
    f = np.concatenate([r[2] for r in points])
    flip = np.ones(p.dim)
    flip[p.ax] = 1.0 if p.down[0] == "+" else -1.0
    grain = lookup(p.path, net.id, p.ids[rows], p.lines[rows])
    u = net.pos[grain] - c * flip  # from the contact point to the centre, gnet's frame
    u = u / np.hypot.reduce(u, axis=1)[:, None]
    fg = f * flip
    fn = (fg * u).sum(axis=1)
    ft = fg - fn[:, None] * u
    n0, k = net.n_nodes, rows.size
    id_ = None if net.id is None else np.concatenate(
        [net.id, np.full(k, int(min(net.id.min(), 0)) - 1) - np.arange(k)])
    return dataclasses.replace(
        net, pos=np.concatenate([net.pos, c * flip]),
        radius=np.concatenate([net.radius, np.full(k, np.inf)]),
        kind=np.concatenate([net.kind, np.full(k, int(NodeKind.WALL_POINT), np.int8)]),
        id=id_, i=np.concatenate([net.i, grain]), j=np.concatenate([net.j, n0 + np.arange(k)]),
        force=np.concatenate([net.force, fn]),
        stiffness=np.concatenate([net.stiffness, np.ones(k)]),
        overlap=None if net.overlap is None else np.concatenate(
            [net.overlap, np.maximum(p.radius[rows] - np.hypot.reduce(
                p.pos[rows] - c, axis=1), 0.0)]),
        ft=None if net.ft is None else np.concatenate([net.ft, ft]))


@dataclass(frozen=True, kw_only=True)
class DumpParticles:
    """One snapshot of a ``dump custom``, parsed (file frame, every atom, walls included).

    Attributes
    ----------
    path : path-like
    ids : (N,) int
        Atom ids (unique).
    pos : (N, dim) float
        Centres, scaled coordinates multiplied out with the box.
    radius : (N,) float
        Radii (``diameter`` halved).
    lines : (N,) int
        1-based line of every atom.
    types : (N,) int or None
        Atom types, when the dump has them.
    wall_types : tuple of int
        The wall particles' types; ``is_wall`` (N,) bool marks their atoms.
    bounds : (3, 2) float
        The box, (lo, hi) per direction; ``periodic`` (dim,) bool says which are ``pp``.
    columns : list of str
        The ATOMS columns; ``data`` (N, m) float their values; ``header_line`` the
        1-based line of ``ITEM: ATOMS``.
    dim : {2, 3}
        The dimension read; ``down`` the direction of the compression axis, checked.
    """

    path: object
    ids: np.ndarray
    pos: np.ndarray
    radius: np.ndarray
    lines: np.ndarray
    types: np.ndarray | None
    wall_types: tuple
    is_wall: np.ndarray
    bounds: np.ndarray
    periodic: list
    columns: list
    data: np.ndarray
    header_line: int
    dim: int
    down: str

    @property
    def ax(self) -> int:
        """Index of the compression axis (0, 1, 2 for x, y, z)."""
        return "xyz".index(self.down[1])


def _column(path, cols, head, *names, required=True):
    """The first of ``names`` that is an ATOMS column; None or an error when none is."""
    for nm in names:
        if nm in cols:
            return nm
    if required:
        raise FileFormatError(path, f"'ITEM: ATOMS' has none of the columns {list(names)}; "
                              f"it has {cols}", head)
    return None


def parse_particles(path, lines: list[str], snap: dict, *, dimension="auto", down=None,
                    wall_types=()) -> DumpParticles:
    """The particle block of one ``dump custom`` snapshot (``snap``, from
    :func:`snapshots`) of the file's ``lines``: ids (unique), positions (2D, or 3D when
    ``dimension`` says so or, "auto", when z varies), radii, types and the wall
    particles of ``wall_types`` (a type no atom has is an error). ``down`` defaults to
    "-y" in 2D and "-z" in 3D."""
    cols, head = snap["columns"], snap["header_line"]
    data = _block(path, lines, snap, "atom")
    plines = np.arange(snap["first"] + 1, snap["first"] + 1 + snap["n"])
    ids = integral(path, data[:, cols.index(_column(path, cols, head, "id"))], "atom id", plines)
    unique_ids(path, ids, plines)
    bounds = snap["bounds"]
    if bounds is None:
        raise FileFormatError(path, "snapshot has no 'ITEM: BOX BOUNDS'", head)
    xy = _coordinates(path, data, cols, head, bounds, dimension)
    if dimension == "auto":
        dimension = 3 if len(xy) == 3 and np.unique(xy[2]).size > 1 else 2
    dim = int(dimension)
    if down is None:
        down = "-y" if dim == 2 else "-z"
    check_down(down, dim)
    rname = _column(path, cols, head, "radius", "diameter")
    radius = data[:, cols.index(rname)] * (0.5 if rname == "diameter" else 1.0)
    wall_types = tuple(int(t) for t in (wall_types or ()))
    types = (integral(path, data[:, cols.index("type")], "atom type", plines)
             if "type" in cols else None)
    if wall_types and types is None:
        _column(path, cols, head, "type")
    return DumpParticles(
        path=path, ids=ids, pos=np.column_stack(xy[:dim]), radius=radius, lines=plines,
        types=types, wall_types=wall_types,
        is_wall=_wall_atoms(path, types, wall_types, head, ids.size),
        bounds=bounds, periodic=[f == "pp" for f in snap["flags"][:dim]], columns=cols,
        data=data, header_line=head, dim=dim, down=down)


def _coordinates(path, data, cols, head, bounds, dimension) -> list:
    """x, y (and z when the dump has it, or must with ``dimension`` 3): (N,) arrays from
    ``x``/``xu``/``xs``/``xsu`` (scaled ones multiplied out with ``bounds``)."""
    xy = []
    for axis, c in enumerate("xyz"):
        name = _column(path, cols, head, c, c + "u", c + "s", c + "su",
                       required=c != "z" or dimension == 3)
        if name is None:
            break
        v = data[:, cols.index(name)]
        if name.startswith(c + "s"):
            v = bounds[axis, 0] + v * (bounds[axis, 1] - bounds[axis, 0])
        xy.append(v)
    return xy


def _wall_atoms(path, types, wall_types, head, n: int) -> np.ndarray:
    """(n,) bool: the atoms whose type is among ``wall_types``; a wall type no atom has,
    or every atom a wall, is an error."""
    if not wall_types:
        return np.zeros(n, bool)
    have = sorted(int(t) for t in np.unique(types))
    missing = [t for t in wall_types if t not in have]
    if missing:
        raise FileFormatError(path, f"wall_types {missing}: no atom has this type (the "
                              f"file's atom types are {have}); give the wall particles' "
                              "type with --wall-types", head)
    is_wall = np.isin(types, wall_types)
    if is_wall.all():
        raise FileFormatError(path, f"every atom has a wall type {list(wall_types)}", head)
    return is_wall


def _check_radii(p: DumpParticles) -> None:
    """Every radius > 0, or an error naming the atom's line."""
    bad = np.flatnonzero(~(p.radius > 0))
    if bad.size:
        raise FileFormatError(p.path, f"atom {int(p.ids[bad[0]])} has radius "
                              f"{float(p.radius[bad[0]])!r}; radii must be > 0",
                              int(p.lines[bad[0]]))


@dataclass(frozen=True, kw_only=True)
class DumpContacts:
    """One snapshot of a ``dump local``, parsed (file frame; walls not yet told apart).

    Attributes
    ----------
    path : path-like
    a, b : (C,) int
        Indices of ``patom1`` and ``patom2`` into the particles.
    fn : (C,) float
        Normal force, compressive positive (``force``, or the projection of ``fx fy
        (fz)`` on x₁ − x₂).
    ft : (C, dim) float or None
        Tangential force on patom1: the rest of ``fx fy (fz)`` plus ``tx ty (tz)``.
    branch : (C, dim) float or None
        ``dx dy (dz)`` (x₁ − x₂, LAMMPS's sign), when the dump has them.
    d : (C, dim) float
        x₂ − x₁ from the positions, the minimum image in every periodic direction.
    u : (C, dim) float
        Unit vector from patom2 to patom1 (from ``branch`` when given, else −``d``).
    dist : (C,) float
        Centre distance (``dist``, else the length of ``d``).
    lines : (C,) int
        1-based line of every row; ``header_line`` that of ``ITEM: ENTRIES``.
    """

    path: object
    a: np.ndarray
    b: np.ndarray
    fn: np.ndarray
    ft: np.ndarray | None
    branch: np.ndarray | None
    d: np.ndarray
    u: np.ndarray
    dist: np.ndarray
    lines: np.ndarray
    header_line: int


def parse_contacts(path, lines: list[str], snap: dict, columns, p: DumpParticles) -> DumpContacts:
    """The contact block of one ``dump local`` snapshot (``snap``, from
    :func:`snapshots`) of the file's ``lines``, its columns' roles from ``columns``
    (module docstring), its ends matched to the particles ``p`` (an unknown id is an
    error naming its line)."""
    roles = _local_roles(path, snap["columns"], columns, snap["header_line"], p.dim)
    cdata = _block(path, lines, snap, "contact")
    clines = np.arange(snap["first"] + 1, snap["first"] + 1 + snap["n"])
    a, b = (lookup(path, p.ids, integral(path, cdata[:, roles[r]], "particle id", clines),
                   clines, particles_path=p.path) for r in ("i", "j"))
    d = p.pos[b] - p.pos[a]
    length = p.bounds[:p.dim, 1] - p.bounds[:p.dim, 0]
    for k in range(p.dim):
        if p.periodic[k] and length[k] > 0:
            d[:, k] -= length[k] * np.round(d[:, k] / length[k])
    comps = "xyz"[:p.dim]
    branch = None
    if all(f"d{c}" in roles for c in comps):
        branch = cdata[:, [roles[f"d{c}"] for c in comps]]
    dist = cdata[:, roles["dist"]] if "dist" in roles else np.hypot.reduce(d, axis=1)
    u = branch if branch is not None else -d  # from patom2 to patom1
    usize = np.hypot.reduce(u, axis=1)
    u = u / np.where(usize > 0, usize, 1.0)[:, None]
    fn, ft = _contact_forces(path, cdata, roles, u, p.dim, snap["header_line"])
    return DumpContacts(path=path, a=a, b=b, fn=fn, ft=ft, branch=branch, d=d, u=u, dist=dist,
                        lines=clines, header_line=snap["header_line"])


def _contact_forces(path, cdata, roles, u, dim, header_line):
    """The normal force (C,) and the tangential force (C, dim) or None of the contact
    rows ``cdata``: ``force``, or ``fx fy (fz)`` (the force on patom1 from patom2)
    projected on ``u`` with the rest tangential, plus ``tx ty (tz)`` when given."""
    comps = "xyz"[:dim]
    have_f = all(f"f{c}" in roles for c in comps)
    ft = None
    if have_f:
        f = cdata[:, [roles[f"f{c}"] for c in comps]]
        along = (f * u).sum(axis=1)
        ft = f - along[:, None] * u
    if "fn" in roles:
        fn = cdata[:, roles["fn"]].copy()
    elif have_f:
        fn = along
    else:
        raise FileFormatError(path, "the contacts have fx fy but no fz, which a 3D "
                              "packing's normal force needs: dump pair/local force (or fx fy "
                              "fz)", header_line)
    tcols = [f"t{c}" for c in comps]
    if any(t in roles for t in tcols):
        missing = [t for t in tcols if t not in roles]
        if missing:
            raise FileFormatError(path, f"the contacts have tangential force column(s) "
                                  f"{[t for t in tcols if t in roles]} but not {missing}: a "
                                  f"{dim}D packing needs {tcols} (gran/* pair/local "
                                  f"{' '.join(f'p{k + 1}' for k in range(dim))})", header_line)
        t = cdata[:, [roles[c] for c in tcols]]
        ft = t if ft is None else ft + t
    elif ft is not None and _central(fn, ft):
        ft = None  # fx fy fz along the normal: normal forces only, friction not given
    return fn, ft


#: ``fx fy (fz)`` are central (normal forces only) when Σ|perpendicular part| is at most
#: this fraction of Σ|fn|: the round-off of printed components (every LAMMPS pair style's
#: single() returns fpair·(x₁ − x₂), so pair/local fx fy fz never hold friction).
CENTRAL_FORCE_RATIO = 1e-3


def _central(fn, ft) -> bool:
    """Whether the perpendicular parts ``ft`` of ``fx fy (fz)`` are round-off."""
    total = float(np.abs(fn).sum())
    return float(np.hypot.reduce(ft, axis=1).sum()) <= CENTRAL_FORCE_RATIO * total


def particle_wall_contacts(p: DumpParticles, c: DumpContacts, meta: dict):
    """The contacts as gnet sees them: a contact with a wall particle becomes one with
    the top or bottom wall (every wall particle above the median height of the others
    is the top wall's), carrying the axis part of its force (:func:`flat_wall_force`
    with tangential forces, else fn·|n·axis|); contacts between two wall particles are
    dropped. The overlap is a_i + a_j − dist, a wall particle's gap kept negative for
    :func:`gnet.io.assemble.assemble`'s open-pair test. Returns the
    :class:`~gnet.io.assemble.ContactTable` (branch vectors NaN for wall contacts) and
    the (N,) bool mask of top-wall atoms and the number of wall-particle contacts kept;
    adds the counts to ``meta``."""
    wa, wb = p.is_wall[c.a], p.is_wall[c.b]
    keep = ~(wa & wb)
    overlap = p.radius[c.a] + p.radius[c.b] - c.dist
    overlap = np.where(wa ^ wb, overlap, np.maximum(overlap, 0.0))
    ci, cj, fn, ft = p.ids[c.a].copy(), p.ids[c.b].copy(), c.fn, c.ft
    yg = (1.0 if p.down[0] == "+" else -1.0) * p.pos[:, p.ax]
    top = np.zeros(p.ids.size, bool)
    if p.is_wall.any():
        top = p.is_wall & (yg < np.median(yg[~p.is_wall]))
        swap = wa & ~wb  # the wall end goes into j
        ci = np.where(swap, p.ids[c.b], ci)
        other = np.where(swap, c.a, c.b)
        cj = np.where(wa | wb, np.where(top[other], TOP_WALL_ID, BOTTOM_WALL_ID), cj)
        fn, ft = _flat_wall_forces(p, c, wa | wb, swap)
        meta.update(wall_particles={"top": int(top.sum()),
                                    "bottom": int((p.is_wall & ~top).sum())},
                    wall_wall_contacts_dropped=int((~keep).sum()))
    bvec = None if c.branch is None else np.where((wa | wb)[:, None], np.nan, c.branch)[keep]
    table = ContactTable(path=c.path, ci=ci[keep], cj=cj[keep], fn=fn[keep], lines=c.lines[keep],
                         overlap=overlap[keep], branch=bvec,
                         ft=None if ft is None else ft[keep])
    return table, top, int((keep & (wa | wb)).sum())


def _flat_wall_forces(p: DumpParticles, c: DumpContacts, on_wall, swap):
    """The contacts' (fn, ft) with every wall-particle contact (``on_wall``; ``swap``
    where patom1 is the wall particle) seen as one with a flat wall normal to the axis:
    its normal force the axis part of the whole force on the grain, the rest in the
    plane (tangential forces given), else fn·|n·axis|."""
    vec = c.branch if c.branch is not None else c.d
    size = np.hypot.reduce(vec, axis=1)
    ny = np.abs(vec[:, p.ax]) / np.where(size > 0, size, 1.0)
    if c.ft is None:
        return np.where(on_wall, c.fn * ny, c.fn), None
    on = np.flatnonzero(on_wall)
    ft = np.where(swap[:, None], -c.ft, c.ft)  # now the force on the grain
    ug = np.where(swap[:, None], -c.u, c.u)  # from the wall particle to the grain
    fn = c.fn.copy()
    fn[on], ft[on] = flat_wall_force(fn[on], ug[on], ft[on], p.ax)
    return fn, ft


def _with_fix_walls(p: DumpParticles, table: ContactTable, specs, meta: dict):
    """``table`` with the ``fix wall/gran`` contacts of ``specs`` appended
    (:func:`_fix_wall_contacts`; with tangential forces the normal force is the axis
    part of the fix's force, as a wall particle's). Returns the table and the contact
    points' y per wall id; adds the counts to ``meta``."""
    fci, fcj, ffn, fov, flines, fcy, fvec, side = _fix_wall_contacts(p.path, p.data, specs, p)
    ft = table.ft
    if ft is not None:
        away = np.where(fcj == BOTTOM_WALL_ID, -1.0, 1.0) * (1.0 if p.down[0] == "+" else -1.0)
        ffn = fvec[:, p.ax] * away
        inplane = fvec.copy()
        inplane[:, p.ax] = 0.0
        ft = np.concatenate([ft, inplane])
    branch = table.branch
    if branch is not None:
        branch = np.concatenate([branch, np.full((fci.size, p.dim), np.nan)])
    table = dataclasses.replace(
        table, ci=np.concatenate([table.ci, fci]), cj=np.concatenate([table.cj, fcj]),
        fn=np.concatenate([table.fn, ffn]), overlap=np.concatenate([table.overlap, fov]),
        lines=np.concatenate([table.lines, flines]), branch=branch, ft=ft)
    meta.update(wall_fix_contacts=int(fci.size), side_wall_contacts_dropped=side)
    fix_y = {w: fcy[fcj == w] for w in (TOP_WALL_ID, BOTTOM_WALL_ID)}
    return table, fix_y


def _wall_positions(p: DumpParticles, top, fix_y, has_fix: bool):
    """The (top, bottom) wall coordinates along the axis (file frame), or None without
    wall particles or fix walls: a wall sits at the mean height of its particles, else
    of the fix's contact points, else (no contact with it) one radius beyond the
    outermost disc centre on its side."""
    if not (p.is_wall.any() or has_fix):
        return None
    sign = 1.0 if p.down[0] == "+" else -1.0
    free = sign * p.pos[~p.is_wall, p.ax]
    reach = float(p.radius[~p.is_wall].max())
    bottom = p.is_wall & ~top
    return (float(p.pos[top, p.ax].mean()) if top.any() else
            float(fix_y[TOP_WALL_ID].mean()) if fix_y[TOP_WALL_ID].size else
            sign * (free.min() - reach),
            float(p.pos[bottom, p.ax].mean()) if bottom.any() else
            float(fix_y[BOTTOM_WALL_ID].mean()) if fix_y[BOTTOM_WALL_ID].size else
            sign * (free.max() + reach))


def wall_type_guesses(p: "DumpParticles", c: "DumpContacts") -> dict[int, list[str]]:
    """The atom types of the dump ``p`` (contacts ``c``) that look like walls, each with
    the reasons, for a dump read without ``wall_types``: a type (of several, with fewer
    atoms than the others together) whose atoms
    all have zero velocity while others move (fixed: not integrated, or frozen), or
    whose two or more atoms sit in one layer (their centres within one diameter along the
    axis) beyond every other atom, below or above, with every contact they have (one at
    least) with another type's atom on the other side (no force from beyond: a floor or
    a lid)."""
    if p.types is None:
        return {}
    have = np.unique(p.types)
    if have.size < 2:
        return {}
    vel = [p.columns.index(v) for v in ("vx", "vy", "vz")[:p.dim] if v in p.columns]
    still = np.all(p.data[:, vel] == 0.0, axis=1) if vel else None
    sign = 1.0 if p.down[0] == "+" else -1.0
    depth = sign * p.pos[:, p.ax]  # gnet's axis: larger is lower
    out = {}
    for t in have:
        mine = p.types == t
        if 2 * mine.sum() >= mine.size:  # walls are the fewer atoms
            continue
        reasons = []
        if still is not None and still[mine].all() and not still[~mine].all():
            reasons.append("have zero velocity while the others move (fixed)")
        side = _boundary_layer(depth, p.radius, mine)
        if side is not None and _contacts_from(c, mine, depth) == side:
            reasons.append(f"form one layer {'below' if side == 'above' else 'above'} every "
                           f"other atom, touched from {side} only")
        elif _one_side_each(c, mine, depth):
            reasons.append("are each touched from one side only, by the other type(s), as "
                           "wall particles are")
        if reasons:
            out[int(t)] = reasons
    return out


def _boundary_layer(depth, radius, mine) -> str | None:
    """"above" when the atoms ``mine`` (two or more) form one layer below every other
    atom (a floor: the others are above it), "below" for one above them (a lid), else
    None."""
    if mine.sum() < 2 or (~mine).sum() == 0:
        return None
    d = depth[mine]
    if d.max() - d.min() > 2.0 * float(radius[mine].max()):
        return None
    if d.min() > depth[~mine].max():
        return "above"
    if d.max() < depth[~mine].min():
        return "below"
    return None


def _contacts_from(c, mine, depth) -> str | None:
    """"above" ("below") when every contact between an atom of ``mine`` and another
    atom has that other atom above (below) it, None otherwise or without such contact."""
    a, b = np.asarray(c.a), np.asarray(c.b)
    cross = mine[a] != mine[b]
    if not cross.any():
        return None
    own = np.where(mine[a], a, b)[cross]
    other = np.where(mine[a], b, a)[cross]
    if np.all(depth[other] < depth[own]):
        return "above"
    if np.all(depth[other] > depth[own]):
        return "below"
    return None


def _one_side_each(c, mine, depth) -> bool:
    """Whether two or more atoms of ``mine`` touch atoms of other types, never one
    another, and each of them has all those contacts on one side along the axis (all
    above it or all below it)."""
    a, b = np.asarray(c.a), np.asarray(c.b)
    if (mine[a] & mine[b]).any():
        return False
    cross = mine[a] != mine[b]
    own = np.where(mine[a], a, b)[cross]
    other = np.where(mine[a], b, a)[cross]
    if np.unique(own).size < 2:
        return False
    below = depth[other] > depth[own]
    n = int(mine.size)
    lo = np.bincount(own, weights=below, minlength=n)
    hits = np.bincount(own, minlength=n)
    touched = hits > 0
    return bool(np.all((lo[touched] == 0) | (lo[touched] == hits[touched])))


def _refuse_unnamed_walls(path, p: "DumpParticles", c: "DumpContacts") -> None:
    """Refuse a dump read without wall options whose atom types look like walls
    (:func:`wall_type_guesses`), naming the option that makes them walls."""
    guesses = wall_type_guesses(p, c)
    if not guesses:
        return
    types = ",".join(map(str, guesses))
    what = "; ".join(f"type {t} ({int((p.types == t).sum())} atoms): its atoms "
                     + " and ".join(r) for t, r in guesses.items())
    raise ValueError(f"{path}: atom type(s) {types} look like walls ({what}), and no "
                     "wall_types=, wall_columns= or no_walls=True says what they are; read as "
                     f"discs they would carry the packing with no wall: pass wall_types=[{types}] "
                     "to make them the walls, or no_walls=True if they are particles")


def _warn_no_walls(path, cols, types, wall_types, specs):
    """Log why a LAMMPS packing has no wall contacts and which option supplies them."""
    hints = []
    if types is not None and not wall_types:
        have = sorted(int(t) for t in np.unique(types))
        if len(have) > 1:
            counts = ", ".join(f"type {t}: {int((types == t).sum())}" for t in have)
            hints.append(f"the dump has several atom types ({counts}): if one is the walls' "
                         "type, pass --wall-types T (wall_types=[T])")
    fixes = sorted({m.group(1) for c in cols if (m := _FIX_COLUMN.match(c))})
    if fixes and not specs:
        hints.append(f"the dump has fix outputs {fixes}: if they are 'fix wall/gran ... "
                     f"contacts' arrays, pass --wall-columns {','.join(fixes)} "
                     f"(wall_columns={','.join(fixes)!r}; name only the walls' fixes)")
    if not hints:
        hints.append("walls from 'fix wall/gran' never appear in compute pair/local: build the "
                     "walls from particles of their own type and pass --wall-types, or add the "
                     "keyword 'contacts' to the fix, dump f_ID[1] f_ID[2] f_ID[3] f_ID[5] "
                     "f_ID[6] with the particles and pass --wall-columns f_ID")
    log.warning("%s: no wall contacts (meta['wall_contacts_source'] = 'none'): the force "
                "on the walls is unknown and discs resting on them look like rattlers; %s",
                path, "; ".join(hints))


@renamed_keywords(particles="path")
def write_lammps(net: ForceNetwork, path, contacts, *, timestep: int = 0) -> tuple:
    """Write a packing as a LAMMPS ``dump custom`` + ``dump local`` pair (y up).

    Discs become atoms of type 1 (ids from 1); every wall contact becomes an atom of
    type 2 right above or below its disc (same radius, at the contact's overlap), so
    that ``read_lammps(..., wall_types=[2])`` restores the wall contacts exactly. The
    local dump has the columns ``c_pl[1] c_pl[2] c_pf[1] c_pf[2] c_pf[3] c_pf[4]`` =
    patom1, patom2, force, dx, dy, dist (dx = x_i − x_j, LAMMPS's sign): read it with
    ``columns=["i", "j", "fn", "dx", "dy", "dist"]``. Files are written atomically;
    a ``.gz`` suffix compresses.
    """
    from gnet.analysis.packing import contact_overlap

    if net.dim != 2:
        raise ValueError(f"write_lammps: writes 2D packings only; this network is {net.dim}D "
                         "(write it in gnet's format, gnet.io.write_gnet, which keeps z)")
    disc = ~np.isin(net.kind, (3, 4))
    nd = int(disc.sum())
    x, y, r = net.pos[:nd, 0], -net.pos[:nd, 1], net.radius[:nd]
    ov = contact_overlap(net)
    wall_e = ~disc[net.i] | ~disc[net.j]
    a = np.where(disc[net.i], net.i, net.j)
    w = np.where(disc[net.i], net.j, net.i)
    we = np.flatnonzero(wall_e)
    below = net.kind[w[we]] == 4  # bottom wall: below the disc, i.e. smaller y when y is up
    dist_w = 2 * r[a[we]] - ov[we]
    wx = x[a[we]]
    wy = y[a[we]] + np.where(below, -dist_w, dist_w)
    ax_, ay_ = np.concatenate([x, wx]), np.concatenate([y, wy])
    ar = np.concatenate([r, r[a[we]]])
    types = np.concatenate([np.ones(nd, int), np.full(we.size, 2)])
    ids = np.arange(1, ax_.size + 1)
    box = net.box_x if net.box_x is not None else float((x + r).max() - (x - r).min())
    x0 = 0.0 if net.box_x is not None else float((x - r).min())
    ylo, yhi = float((ay_ - ar).min()), float((ay_ + ar).max())
    flags = "pp ff pp" if net.box_x is not None else "ff ff pp"
    lines = [f"ITEM: TIMESTEP\n{int(timestep)}\nITEM: NUMBER OF ATOMS\n{ids.size}\n"
             f"ITEM: BOX BOUNDS {flags}\n{x0:.17g} {x0 + box:.17g}\n"
             f"{ylo:.17g} {yhi:.17g}\n-0.5 0.5\n"
             "ITEM: ATOMS id type x y z radius\n"]
    lines += [f"{k} {t} {xx:.17g} {yy:.17g} 0 {rr:.17g}\n" for k, t, xx, yy, rr in
              zip(ids, types, ax_, ay_, ar)]
    ci = np.where(wall_e, a, net.i) + 1
    cj = net.j + 1
    cj = np.where(wall_e, 0, cj)
    cj[we] = nd + 1 + np.arange(we.size)
    dvec = net.branch()
    d_file = np.column_stack([-dvec[:, 0], dvec[:, 1]])  # x_i - x_j with y up
    d_file[we] = np.column_stack([np.zeros(we.size), np.where(below, dist_w, -dist_w)])
    dist = np.hypot(d_file[:, 0], d_file[:, 1])
    dist[we] = dist_w
    loc = [f"ITEM: TIMESTEP\n{int(timestep)}\nITEM: NUMBER OF ENTRIES\n{net.n_edges}\n"
           f"ITEM: BOX BOUNDS {flags}\n{x0:.17g} {x0 + box:.17g}\n{ylo:.17g} {yhi:.17g}\n-0.5 0.5\n"
           "ITEM: ENTRIES c_pl[1] c_pl[2] c_pf[1] c_pf[2] c_pf[3] c_pf[4]\n"]
    loc += [f"{p} {q} {f:.17g} {u:.17g} {v:.17g} {s:.17g}\n" for p, q, f, u, v, s in
            zip(ci, cj, net.force, d_file[:, 0], d_file[:, 1], dist)]
    return write_text(path, "".join(lines)), write_text(contacts, "".join(loc))


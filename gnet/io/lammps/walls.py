"""The walls of a LAMMPS packing: wall particles (``wall_types``) as flat walls or kept
as particles, the contacts arrays of ``fix wall/gran`` (``wall_columns``) as flat-wall
contacts or ``WALL_POINT`` nodes, the wall positions, and the warning when a packing has
no wall contact."""

from __future__ import annotations

import dataclasses
import logging
import re

import numpy as np

from gnet._files import command_with
from gnet.io.assemble import ContactTable, Geometry, ParticleTable, assemble
from gnet.io.lammps.parse import DumpContacts, DumpParticles
from gnet.io.text import FileFormatError
from gnet.io.wall_points import WallPoints, flat_wall_force, with_wall_points
from gnet.network import BOTTOM_WALL_ID, TOP_WALL_ID, ForceNetwork, NodeKind

log = logging.getLogger("gnet.io.lammps")


#: Roles of the ATOMS columns of a ``fix wall/gran ... contacts`` per-atom array.
WALL_ROLES = ("flag", "fx", "fy", "fz", "cx", "cy", "cz")


# 1-based columns of that array: contact flag, force on the particle from the wall
# (fx fy fz), contact point (x y z), radius
_FIX_CONTACTS = {"flag": 1, "fx": 2, "fy": 3, "fz": 4, "cx": 5, "cy": 6, "cz": 7}


_FIX_COLUMN = re.compile(r"^(f_[A-Za-z0-9_]+)\[(\d+)\]$")


def wall_specs(path, cols, spec, head, axis: str = "y", dim: int = 2) -> list[dict]:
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
    particle), and the dropped side-wall contacts ({"ids": particle ids, "fn": the
    wall's normal force on them}, for ``meta["side_wall_contacts"]``)."""
    ax = p.ax
    gsign = 1.0 if p.down[0] == "+" else -1.0
    parts = []
    side = {"ids": [], "fn": []}
    for spec in specs:
        rows, c, f = _fix_wall_rows(path, data, spec, p)
        n = p.pos[rows] - c  # from the contact point to the centre
        dist = np.hypot.reduce(n, axis=1)
        nhat = n / dist[:, None]
        fnorm = (f * nhat).sum(axis=1)  # repulsion pushes the disc away from the wall: > 0
        along = np.abs(nhat[:, ax]) >= 0.5  # |angle from the axis| <= 60°: a floor or lid
        side["ids"] += [int(v) for v in p.ids[rows[~along]]]
        side["fn"] += [float(v) for v in fnorm[~along]]
        rows, nhat, dist, c, f = rows[along], nhat[along], dist[along], c[along], f[along]
        fnorm = fnorm[along]
        below = gsign * c[:, ax] > gsign * p.pos[rows, ax]  # gnet's axis down: larger is below
        parts.append((p.ids[rows], np.where(below, BOTTOM_WALL_ID, TOP_WALL_ID),
                      fnorm * np.abs(nhat[:, ax]), np.maximum(p.radius[rows] - dist, 0.0),
                      p.lines[rows], c[:, ax], f))
    cat = [np.concatenate(v) for v in zip(*parts)]
    return (*cat, side)


def particles_view(p: "DumpParticles", c: "DumpContacts", specs, policy, meta: dict):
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


def _with_wall_points(net: ForceNetwork, p: DumpParticles, points) -> ForceNetwork:
    """``net`` with one ``WALL_POINT`` node per ``fix wall/gran`` contact of ``points``
    (:func:`_fix_wall_rows` of every fix: rows, contact points, the force on the
    particle from the wall), side walls included: :func:`gnet.io.wall_points.with_wall_points`."""
    rows = np.concatenate([r[0] for r in points]) if points else np.zeros(0, int)
    if not rows.size:
        return net
    walls = WallPoints(ids=p.ids[rows], lines=p.lines[rows], centres=p.pos[rows],
                       radius=p.radius[rows], points=np.concatenate([r[1] for r in points]),
                       forces=np.concatenate([r[2] for r in points]))
    return with_wall_points(net, walls, path=p.path, down=p.down)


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


def with_fix_walls(p: DumpParticles, table: ContactTable, specs, meta: dict):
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
    meta.update(wall_fix_contacts=int(fci.size), side_wall_contacts_dropped=len(side["ids"]),
                side_wall_contacts=side)
    fix_y = {w: fcy[fcj == w] for w in (TOP_WALL_ID, BOTTOM_WALL_ID)}
    return table, fix_y


def wall_positions(p: DumpParticles, top, fix_y, has_fix: bool):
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


def refuse_unnamed_walls(path, p: "DumpParticles", c: "DumpContacts") -> None:
    """Refuse a dump read without wall options whose atom types look like walls
    (:func:`wall_type_guesses`), naming the option that makes them walls."""
    guesses = wall_type_guesses(p, c)
    if not guesses:
        return
    types = ",".join(map(str, guesses))
    what = "; ".join(f"type {t} ({int((p.types == t).sum())} atoms): its atoms "
                     + " and ".join(r) for t, r in guesses.items())
    raise ValueError(f"{path}: atom type(s) {types} look like walls ({what}), and no "
                     "wall_types= or wall_columns= says what they are; read as discs they would "
                     f"carry the packing with no wall: pass wall_types=[{types}] to make them the "
                     "walls, or wall_types='none' (gnet analyze --no-walls) if they are "
                     "particles")


def warn_no_walls(p: DumpParticles, specs):
    """Log why a LAMMPS packing has no wall contacts and which option supplies them: the
    command to rerun with it (:func:`gnet._files.command_with`) when one would."""
    path, cols, types = p.path, p.columns, p.types
    hints = []
    if types is not None and not p.wall_types:
        have = sorted(int(t) for t in np.unique(types))
        if len(have) > 1:
            counts = ", ".join(f"type {t}: {int((types == t).sum())}" for t in have)
            most = max(have, key=lambda t: int((types == t).sum()))
            hints.append(f"the dump has several atom types ({counts}); " + "; ".join(
                f"if type {t} is the walls' type, "
                + command_with("--wall-types", str(t), keyword=f"wall_types=[{t}]")
                for t in have if t != most))
    fixes = sorted({m.group(1) for c in cols if (m := _FIX_COLUMN.match(c))})
    walls = [f for f in fixes if all(f"{f}[{_FIX_CONTACTS[r + p.down[1]]}]" in cols
                                     for r in "fc")]
    if walls and not specs:
        names = ",".join(walls)
        hints.append(f"the dump has the fix outputs {fixes}, of which {walls} have a 'fix "
                     "wall/gran ... contacts' array's force and contact point along the axis: "
                     + command_with("--wall-columns", names, keyword=f"wall_columns={names!r}"))
    elif fixes and not specs:
        hints.append(f"the dump has fix outputs {fixes}, none with a 'fix wall/gran ... "
                     f"contacts' array's columns {_FIX_CONTACTS['f' + p.down[1]]} and "
                     f"{_FIX_CONTACTS['c' + p.down[1]]} (force and contact point along the "
                     "axis): dump f_ID[1] ... f_ID[7] of the wall fix with the particles")
    if not hints:
        hints.append("walls from 'fix wall/gran' never appear in compute pair/local: build the "
                     "walls from particles of their own type and pass --wall-types, or add the "
                     "keyword 'contacts' to the fix, dump f_ID[1] f_ID[2] f_ID[3] f_ID[5] "
                     "f_ID[6] with the particles and pass --wall-columns f_ID")
    log.warning("%s: no wall contacts (meta['wall_contacts_source'] = 'none'): the force "
                "on the walls is unknown and discs resting on them look like rattlers; %s",
                path, "; ".join(hints))

"""The particle block of a ``dump custom`` snapshot and the contact block of a ``dump
local`` snapshot, parsed in the file's frame: ids, positions, radii, wall atoms; contact
ends, normal and tangential forces (:mod:`gnet.io.lammps` says what is read and how)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gnet.io.assemble import lookup, unique_ids
from gnet.io.lammps.dump import block
from gnet.io.policies import check_down, check_wall_types
from gnet.io.text import FileFormatError, integral

ROLES = ("i", "j", "fn", "fx", "fy", "fz", "tx", "ty", "tz", "dx", "dy", "dz", "dist")


_KNOWN = {
    "patom1": "i", "id1": "i", "atom1": "i", "i": "i",
    "patom2": "j", "id2": "j", "atom2": "j", "j": "j",
    "force": "fn", "fn": "fn", "fnorm": "fn",
    "fx": "fx", "fy": "fy", "fz": "fz", "dx": "dx", "dy": "dy", "dz": "dz", "delx": "dx",
    "dely": "dy", "delz": "dz", "dist": "dist", "tx": "tx", "ty": "ty", "tz": "tz",
    "ftx": "tx", "fty": "ty", "ftz": "tz",
}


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
    data = block(path, lines, snap, "atom")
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
    wall_types = check_wall_types(wall_types)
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


def check_radii(p: DumpParticles) -> None:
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
    cdata = block(path, lines, snap, "contact")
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

"""The gnet packing format: a folder with ``particles.csv``, ``contacts.csv``, ``meta.json``.

This module owns the format: :func:`read_gnet_tables` / :func:`write_gnet_tables` read and write
its three files with every check, and both :func:`read_gnet` / :func:`write_gnet`
(a :class:`~gnet.ForceNetwork`) and ``gnet.md``'s ``Packing.read`` / ``Packing.write``
(a simulation state, with velocities) are thin layers on them. The format (fixed in
the project's API contract):

* ``particles.csv``: ``id`` (0..N−1 in order), ``x``, ``y``, ``radius`` (y points down,
  units a_D), optional ``theta``, ``vx``, ``vy``, ``omega``; a **3D** packing (spheres)
  adds a ``z`` column (written after ``y``), z being its compression axis, pointing down;
* ``contacts.csv``: ``i``, ``j``, ``fn`` (normal force, compressive positive),
  ``overlap`` (|δr| >= 0), optional ``dx``, ``dy`` (``dz`` in 3D) (branch vector i → j,
  minimum image), optional ``stiffness``, optional ``ft_x``, ``ft_y`` (``ft_z`` in 3D)
  (the tangential force on particle i, perpendicular to the branch vector: all of them
  or none). Walls only in ``j``: −1 bottom, −2 top. Each contact once;
* ``meta.json``: ``{"format": "gnet-packing", "version": 1, "box_x": L, "box_y": L,
  "walls": {"top": y, "bottom": y}, "n_particles": N, "n_contacts": C, "pressure": Π,
  "pressure_ratio": Π/Π0, ...}``. In 2D ``box_x`` is the periodic width (null: not
  periodic) and ``box_y`` is informational (gnet.md writes the wall gap there). A 3D
  packing has ``"dim": 3``; its ``box_x`` and ``box_y`` are the periodic lengths of x and
  y (null where not periodic) and ``walls`` holds the z of the two wall planes. ``dim``,
  when present, must agree with the columns (2 without ``z``, 3 with it).

Writing: each file atomically, floats with 17 significant digits (a folder read back
restores every number bit for bit), ``meta.json`` last; an existing ``meta.json`` is
removed first, so that a folder whose write was interrupted has none (an unfinished
write, as ``gnet.md``'s resume treats it).

Truncation: every CSV line ends with a newline (a file that does not is refused), and
``n_particles`` / ``n_contacts``, when present, must equal the numbers of rows of
``particles.csv`` / ``contacts.csv`` (a dropped last row is otherwise a valid file).
:func:`write_gnet_tables` always records them; folders written without them still read.
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pandas as pd

from gnet._deprecated import renamed_function
from gnet._files import atomic_path, ensure_out_dir, json_default, write_text
from gnet.analysis.packing import contact_overlap
from gnet.io.assemble import ContactTable, Geometry, ParticleTable, assemble
from gnet.io.policies import GAP_TOLERANCE, ReadPolicy, check_down, check_down_option
from gnet.io.text import FileFormatError, integral, read_csv_table, read_text
from gnet.network import BOTTOM_WALL_ID, TOP_WALL_ID, ForceNetwork, NodeKind

FILES = ("particles.csv", "contacts.csv", "meta.json")
FORMAT = "gnet-packing"
VERSION = 1
PARTICLE_COLUMNS = ("id", "x", "y", "radius")
#: Optional particle columns of the format (a reader keeps those it asks for).
PARTICLE_EXTRAS = ("theta", "vx", "vy", "omega")
CONTACT_COLUMNS = ("i", "j", "fn", "overlap")
CONTACT_EXTRAS = ("dx", "dy", "dz", "stiffness", "ft_x", "ft_y", "ft_z")
#: meta.json entries that describe the files themselves, not the packing.
FILE_KEYS = ("format", "version", "n_particles", "n_contacts")
#: meta.json entries that the tables carry as numbers (``packings.csv``): each is a
#: finite number >= 0 or null.
NUMBER_KEYS = ("pressure", "pressure_ratio")


class GnetTables(NamedTuple):
    """A gnet packing folder as read and checked by :func:`read_gnet_tables`.

    Attributes
    ----------
    particles : DataFrame
        ``id`` (int64, 0..N−1), ``x``, ``y``, ``radius`` and the requested optional
        columns the file has, in the file's column order, values exactly as written.
    contacts : DataFrame
        ``i``, ``j`` (int64; walls −1 bottom, −2 top in ``j``), ``fn``, ``overlap`` and
        whichever of ``dx``, ``dy``, ``stiffness`` the file has, in the file's order.
    meta : dict
        ``meta.json`` as written (file keys included).
    network : ForceNetwork
        The checked network (:func:`read_gnet`'s result).
    """

    particles: pd.DataFrame
    contacts: pd.DataFrame
    meta: dict
    network: ForceNetwork


def read_gnet(path, *, down=None, gap_tolerance=GAP_TOLERANCE,
              negative_forces="zero") -> ForceNetwork:
    """Read a packing folder in gnet's format.

    Parameters
    ----------
    path : path-like
        The folder holding ``particles.csv``, ``contacts.csv`` and ``meta.json``.
    down : {"+y", "-y"} (2D), {"+z", "-z"} (3D), optional
        gnet writes the axis pointing down (default "+y" in 2D, "+z" in 3D); "-y" / "-z"
        negates it for folders written by other tools that keep it up.
    gap_tolerance : float or None
        See :func:`gnet.io.read_packing`.
    negative_forces : {"zero", "drop", "error"}
        Tensile normal forces: see :func:`gnet.io.assemble.assemble`.

    Returns
    -------
    ForceNetwork
        Built by :func:`gnet.network.packing_network`; ``meta`` holds the meta.json
        entries plus ``format="gnet"`` and ``source``.
    """
    return read_gnet_tables(path, down=down, gap_tolerance=gap_tolerance,
                            negative_forces=negative_forces).network


def read_gnet_tables(path, *, particle_columns=(), down=None, gap_tolerance=GAP_TOLERANCE,
                negative_forces="zero") -> GnetTables:
    """Read and check a gnet packing folder: its tables, its meta.json and its network.

    Every check of the format is made here (and only here): the three files exist,
    meta.json is a JSON object of format "gnet-packing", version 1; the CSV tables
    are complete (final newline, row counts against ``n_particles`` / ``n_contacts``),
    numeric and finite, ids 0..N−1 in order, contact ends exact integers with walls in
    ``j`` only, positive stiffness; and the network checks of :mod:`gnet.io`
    (radii > 0, forces >= 0, no duplicate or self contacts, branch vectors and gaps
    consistent with the positions). Errors are :class:`FileFormatError` naming the
    file and, where one is to blame, the line.

    Parameters
    ----------
    path : path-like
        The packing folder.
    particle_columns : sequence of str
        Optional particle columns to return besides ``id``, ``x``, ``y``, ``radius``
        (and ``z``, always returned by a 3D folder); kept if the file has them; e.g.
        :data:`PARTICLE_EXTRAS`.
    down, gap_tolerance, negative_forces
        As for :func:`read_gnet`.

    Returns
    -------
    GnetTables
    """
    check_down_option(down)
    policy = ReadPolicy(gap_tolerance, negative_forces)
    extras = tuple(particle_columns)
    bad = [c for c in extras if not isinstance(c, str) or c in PARTICLE_COLUMNS]
    if bad:
        raise ValueError(f"particle_columns: {bad} are not optional particle columns; give "
                         f"names other than {list(PARTICLE_COLUMNS)}")
    d = _packing_folder(path)
    meta = _read_meta(d / "meta.json")
    p, plines = _read_table(d / "particles.csv", PARTICLE_COLUMNS, extras + ("z",))
    dim = _dimension(d, meta, p)
    down = _folder_down(down, dim)
    ids = integral(d / "particles.csv", p["id"], "id", plines)
    if not np.array_equal(ids, np.arange(ids.size)):
        k = int(np.flatnonzero(ids != np.arange(ids.size))[0])
        raise FileFormatError(d / "particles.csv", f"id {int(ids[k])} out of order: ids must be "
                              f"0..N-1 in order (expected {k})", int(plines[k]))
    c, clines = _read_table(d / "contacts.csv", CONTACT_COLUMNS, CONTACT_EXTRAS)
    for key, name, rows in (("n_particles", "particles.csv", plines),
                            ("n_contacts", "contacts.csv", clines)):
        _check_count(d, meta, key, name, rows)
    ci, cj = _contact_ends(d / "contacts.csv", c, clines)
    wall_y, boxes = _meta_walls(d / "meta.json", meta), _meta_boxes(d / "meta.json", meta, dim)
    coords = "xyz"[:dim]
    branch = None
    if all(f"d{k}" in c for k in coords):
        branch = np.column_stack([c[f"d{k}"] for k in coords])
    info = {k: v for k, v in meta.items() if k not in FILE_KEYS + ("walls", "dim") + tuple(boxes)}
    info["format"] = "gnet"
    if dim == 3:
        info["dim"] = 3
    net = assemble(
        ParticleTable(path=d / "particles.csv", ids=ids,
                      pos=np.column_stack([p[k] for k in coords]),
                      radius=p["radius"], lines=plines),
        ContactTable(path=d / "contacts.csv", ci=ci, cj=cj, fn=c["fn"], lines=clines,
                     overlap=c["overlap"], branch=branch, ft=_tangential_columns(d, c, dim),
                     stiffness=c.get("stiffness")),
        Geometry(down=down, **boxes, wall_y=wall_y, walls_path=d / "meta.json"),
        policy=policy, duplicates="error", meta=info)
    particles = pd.DataFrame({**p, "id": ids})
    contacts = pd.DataFrame({**c, "i": ci, "j": cj})
    return GnetTables(particles=particles, contacts=contacts, meta=meta, network=net)


def _packing_folder(path) -> Path:
    """``path`` as a folder holding the three files of the format, or an error."""
    d = Path(path)
    if not d.is_dir():
        raise FileFormatError(d, "is not a folder; a gnet packing is a folder with "
                              + ", ".join(FILES))
    for name in FILES:
        if not (d / name).is_file():
            raise FileFormatError(d, f"{str(d / name)!r} is missing; a gnet packing folder "
                                  "holds " + ", ".join(FILES))
    return d


def _dimension(d: Path, meta: dict, particles: dict) -> int:
    """3 with a z column, else 2; meta.json's ``dim``, when given, must agree."""
    dim = 3 if "z" in particles else 2
    if "dim" in meta and meta["dim"] != dim:
        raise FileFormatError(d / "meta.json", f"dim is {meta['dim']!r}, but particles.csv "
                              f"{'has' if dim == 3 else 'has no'} z column ({dim}D); a 3D "
                              "packing has \"dim\": 3 and a z column, a 2D one neither")
    return dim


def _folder_down(down, dim: int) -> str:
    """``down`` for a ``dim``-dimensional folder: default "+y" (2D) or "+z" (3D), and z
    the axis of every 3D folder."""
    if down is None:
        down = "+z" if dim == 3 else "+y"
    check_down(down, dim)
    if dim == 3 and down not in ("+z", "-z"):
        raise ValueError(f"down: {down!r}; the compression axis of a 3D gnet packing is z "
                         "(down '+z', or '-z' for a folder whose z points up)")
    return down


def _contact_ends(path: Path, c: dict, lines):
    """The contacts' ends ``i``, ``j`` as int64 (walls −1, −2 in ``j`` only), and every
    ``stiffness`` > 0, or an error naming the line."""
    ci = integral(path, c["i"], "contact end i", lines)
    cj = integral(path, c["j"], "contact end j", lines)
    bad = np.flatnonzero(ci < 0)
    if bad.size:
        raise FileFormatError(path, f"i = {int(ci[bad[0]])}: walls (-1 bottom, -2 "
                              "top) go in column j only", int(lines[bad[0]]))
    bad = np.flatnonzero((cj < 0) & (cj != BOTTOM_WALL_ID) & (cj != TOP_WALL_ID))
    if bad.size:
        raise FileFormatError(path, f"j = {int(cj[bad[0]])} is neither a particle "
                              "id nor a wall (-1 bottom, -2 top)", int(lines[bad[0]]))
    if "stiffness" in c:
        bad = np.flatnonzero(~(c["stiffness"] > 0))
        if bad.size:
            raise FileFormatError(path, "stiffness must be > 0", int(lines[bad[0]]))
    return ci, cj


def _meta_walls(path: Path, meta: dict):
    """meta.json's ``walls`` as (top, bottom) floats, or None when either is missing."""
    walls = meta.get("walls")
    if not (isinstance(walls, dict) and walls.get("top") is not None
            and walls.get("bottom") is not None):
        return None
    try:
        wall_y = (float(walls["top"]), float(walls["bottom"]))
    except (TypeError, ValueError):
        raise FileFormatError(path, "walls.top and walls.bottom must be numbers") from None
    if not all(np.isfinite(wall_y)):
        raise FileFormatError(path, "walls.top and walls.bottom must be finite")
    return wall_y


def _meta_boxes(path: Path, meta: dict, dim: int) -> dict:
    """meta.json's periodic lengths as :class:`~gnet.io.assemble.Geometry` boxes
    ``{"box_x": (0, L), ...}`` (``box_y`` in 3D only)."""
    boxes = {}
    for key in ("box_x", "box_y") if dim == 3 else ("box_x",):
        box = meta.get(key)
        if box is not None:
            try:
                box = float(box)
            except (TypeError, ValueError):
                raise FileFormatError(path, f"{key} must be a number, got {box!r}") from None
            boxes[key] = (0.0, box)
    return boxes


def _tangential_columns(d: Path, c: dict, dim: int):
    """The (C, dim) tangential forces ``ft_x``, ``ft_y`` (, ``ft_z``), or None: all of
    the packing's dimension or none, and no ``ft_z`` in 2D."""
    ft_cols = [f"ft_{k}" for k in "xyz"[:dim]]
    if not (any(k in c for k in ft_cols) or (dim == 2 and "ft_z" in c)):
        return None
    if dim == 2 and "ft_z" in c:
        raise FileFormatError(d / "contacts.csv", "column ft_z in a 2D packing (no z column "
                              "in particles.csv): a 2D tangential force has ft_x, ft_y")
    missing = [k for k in ft_cols if k not in c]
    if missing:
        raise FileFormatError(d / "contacts.csv", f"tangential force columns "
                              f"{[k for k in ft_cols if k in c]} without {missing}: a "
                              f"{dim}D packing has all of {ft_cols} or none")
    return np.column_stack([c[k] for k in ft_cols])


def _read_meta(path: Path) -> dict:
    """meta.json as a dict: valid JSON, ``"format": "gnet-packing"``, version 1 if given."""
    try:
        meta = json.loads(read_text(path))
    except json.JSONDecodeError as exc:
        raise FileFormatError(path, f"not valid JSON ({exc.msg})", exc.lineno) from None
    except RecursionError:
        raise FileFormatError(path, "nested deeper than Python's JSON reader can follow: not "
                              "a gnet meta.json (whose values are at most a few levels deep); "
                              "restore it from the run that wrote the folder") from None
    if not isinstance(meta, dict) or meta.get("format") != FORMAT:
        got = meta.get("format") if isinstance(meta, dict) else f"a JSON {type(meta).__name__}"
        raise FileFormatError(path, f"format is {got!r}, expected {FORMAT!r} (a JSON object "
                              f'with "format": "{FORMAT}")')
    if meta.get("version", VERSION) != VERSION:
        raise FileFormatError(path, f"version {meta['version']!r} is not supported (expected "
                              f"{VERSION})")
    for key in NUMBER_KEYS:
        value = meta.get(key)
        if value is not None and not (isinstance(value, (int, float))
                                      and not isinstance(value, bool)
                                      and np.isfinite(value) and value >= 0):
            raise FileFormatError(path, f"{key} is {value!r}; it must be a finite number >= 0 "
                                  f"(Π in the packing's force per length or area) or null "
                                  f"(unknown): it goes into the tables as a number")
    return meta


def _read_table(path: Path, required: tuple, optional: tuple) -> tuple[dict, np.ndarray]:
    """:func:`~gnet.io.text.read_csv_table` for a table of the format, whose messages
    also say what the format requires (a missing column; empty or non-numeric cells or
    a cut row, the marks of a truncated write)."""
    try:
        return read_csv_table(path, required, optional)
    except FileFormatError as exc:
        if exc.line == 1:
            try:
                header = [str(h).strip() for h in pd.read_csv(path, nrows=0).columns]
            except Exception:  # an empty or unreadable header: the message says it
                header = []
            missing = [c for c in required if c not in header]
            note = f"{path.name} lacks column(s) {missing}" if missing and header else None
        else:
            note = (f"{path.name} has empty or non-numeric cells or a cut row (truncated "
                    "file?)")
        if note is None:
            raise
        where = exc.path if exc.line is None else f"{exc.path}: line {exc.line}"
        message = str(exc)[len(where) + 2:]
        raise FileFormatError(exc.path, f"{message}; {note}", exc.line) from None


def _check_count(d: Path, meta: dict, key: str, name: str, rows: np.ndarray) -> None:
    """meta.json's row count ``key`` (if present) against the rows read from ``name``."""
    want = meta.get(key)
    if want is None:
        return
    if isinstance(want, bool) or not isinstance(want, int) or want < 0:
        raise FileFormatError(d / "meta.json",
                              f"{key} must be a non-negative integer, got {want!r}")
    if rows.size != want:
        last = int(rows[-1]) if rows.size else 1
        raise FileFormatError(d / name, f"has {rows.size} row(s) but meta.json says {key} = "
                              f"{want}" + (" (truncated file?)" if rows.size < want else ""), last)


def write_gnet_tables(particles: pd.DataFrame, contacts: pd.DataFrame, path, meta=None) -> Path:
    """Write a gnet packing folder from its tables (each file atomically, meta.json last).

    Parameters
    ----------
    particles : DataFrame
        ``id`` (0..N−1), ``x``, ``y``, ``radius`` first (3D: ``id``, ``x``, ``y``, ``z``,
        ``radius``), then any optional columns (``theta``, ``vx``, ``vy``, ``omega``),
        written in this order.
    contacts : DataFrame
        ``i``, ``j``, ``fn``, ``overlap`` first, then any of ``dx``, ``dy``, ``dz``,
        ``stiffness``, ``ft_x``, ``ft_y``, ``ft_z``.
    path : path-like
        Output folder (created). An existing ``meta.json`` is removed before the
        tables are written, so an interrupted write leaves a folder without one.
    meta : dict, optional
        meta.json entries; ``format``, ``version`` (first) and ``n_particles``,
        ``n_contacts`` (last, the numbers of rows written) are set here.

    Notes
    -----
    Floats are written with 17 significant digits, so :func:`read_gnet_tables` restores
    every value bit for bit.
    """
    three_d = isinstance(particles, pd.DataFrame) and "z" in particles.columns
    first_p = ("id", "x", "y", "z", "radius") if three_d else PARTICLE_COLUMNS
    for what, frame, first, allowed in (("particles", particles, first_p, None),
                                        ("contacts", contacts, CONTACT_COLUMNS, CONTACT_EXTRAS)):
        if not isinstance(frame, pd.DataFrame):
            raise TypeError(f"write_gnet_tables: {what} must be a DataFrame, got "
                            f"{type(frame).__name__}")
        cols = list(frame.columns)
        if tuple(cols[:len(first)]) != first:
            raise ValueError(f"write_gnet_tables: {what} must start with the columns "
                             f"{list(first)}, "
                             f"has {cols}")
        if allowed is not None and any(c not in allowed for c in cols[len(first):]):
            raise ValueError(f"write_gnet_tables: {what} columns after {list(first)} must be among "
                             f"{list(allowed)}, has {cols}")
    if not np.array_equal(particles["id"].to_numpy(), np.arange(len(particles))):
        raise ValueError("write_gnet_tables: particles.id must be 0..N-1 in order")
    out = ensure_out_dir(path)
    (out / "meta.json").unlink(missing_ok=True)
    for name, frame in (("particles.csv", particles), ("contacts.csv", contacts)):
        with atomic_path(out / name) as tmp:
            frame.to_csv(tmp, index=False, float_format="%.17g")
    info = {"format": FORMAT, "version": VERSION}
    info.update({k: v for k, v in (meta or {}).items() if k not in FILE_KEYS})
    if three_d:
        info["dim"] = 3
    info.update(n_particles=int(len(particles)), n_contacts=int(len(contacts)))
    write_text(out / "meta.json", json.dumps(info, indent=2, default=json_default))
    return out


def write_gnet(net: ForceNetwork, path, *, meta=None) -> Path:
    """Write a packing network in gnet's format (each file atomically).

    Parameters
    ----------
    net : ForceNetwork
        A packing network as built by :func:`gnet.network.packing_network` (discs or
        spheres, then the bottom and top wall nodes); 3D networks need axis z.
    path : path-like
        Output folder (created).
    meta : dict, optional
        Extra meta.json entries (override ``net.meta``; ``n_particles`` and
        ``n_contacts`` are always the numbers of rows written).

    Notes
    -----
    Floats are written with 17 significant digits so that :func:`read_gnet` restores
    positions and forces bit for bit (see :func:`write_gnet_tables`).
    """
    if not isinstance(net, ForceNetwork):
        raise TypeError(f"write_gnet: expected a ForceNetwork, got {type(net).__name__}")
    if net.radius is None:
        raise ValueError("write_gnet: the network has no radii; it is not a packing")
    kind = net.kind
    disc = ~np.isin(kind, (int(NodeKind.TOP_WALL), int(NodeKind.BOTTOM_WALL)))
    nd = int(disc.sum())
    if not disc[:nd].all():
        raise ValueError("write_gnet: discs must be nodes 0..N-1 and walls after them "
                         "(build the network with gnet.network.packing_network)")
    code = np.arange(net.n_nodes)
    code[kind == NodeKind.BOTTOM_WALL] = BOTTOM_WALL_ID
    code[kind == NodeKind.TOP_WALL] = TOP_WALL_ID
    i, j = code[net.i], code[net.j]
    d = net.branch()
    swap = i < 0  # walls go in column j
    i, j = np.where(swap, j, i), np.where(swap, i, j)
    d[swap] *= -1
    if (i < 0).any():
        raise ValueError("write_gnet: a contact joins the two walls")
    overlap = contact_overlap(net)
    if net.dim == 3 and net.axis != 2:
        raise ValueError(f"write_gnet: the compression axis is {'xyz'[net.axis]}; gnet's "
                         "3D format has z as its axis (rebuild the network with axis=2, z "
                         "pointing down)")
    coords = "xyz"[: net.dim]
    parts = pd.DataFrame({"id": np.arange(nd), **{c: net.pos[:nd, k] for k, c in enumerate(coords)},
                          "radius": net.radius[:nd]})
    cont = pd.DataFrame({"i": i, "j": j, "fn": net.force, "overlap": overlap,
                         **{f"d{c}": d[:, k] for k, c in enumerate(coords)}})
    if not np.all(net.stiffness == 1.0):
        cont["stiffness"] = net.stiffness
    if net.ft is not None:
        for k, c in enumerate(coords):
            cont[f"ft_{c}"] = np.where(swap, -net.ft[:, k], net.ft[:, k])  # on particle i
    info = {k: v for k, v in net.meta.items() if k not in ("source", "down", "contacts_in_file",
                                                           "negative_forces", "open_pairs_dropped",
                                                           "open_wall_pairs_dropped",
                                                           "tangential")}
    info["box_x"] = net.box_x
    if net.dim == 3:
        info["box_y"] = net.box_y
        info.pop("box_z", None)
    walls = {}
    for name, k in (("top", NodeKind.TOP_WALL), ("bottom", NodeKind.BOTTOM_WALL)):
        w = np.flatnonzero(kind == k)
        if w.size:
            walls[name] = float(net.pos[w[0], net.axis])
    info["walls"] = walls
    info.update(meta or {})
    return write_gnet_tables(parts, cont, path, info)


read_tables = renamed_function(read_gnet_tables, "read_tables")


def write_tables(directory, particles, contacts, meta=None) -> Path:
    """Deprecated: use :func:`write_gnet_tables` (``particles, contacts, path``)."""
    warnings.warn("write_tables is deprecated; use gnet.io.gnet_csv.write_gnet_tables "
                  "(particles, contacts, path, meta)", DeprecationWarning, stacklevel=2)
    return write_gnet_tables(particles, contacts, directory, meta)


write_packing = renamed_function(write_gnet, "write_packing")

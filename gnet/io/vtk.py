"""ParaView files of a packing: a VTK unstructured grid (``.vtu``, written by meshio) per
packing and a ``.pvd`` collection of the frames of a run.

The grid of :func:`write_vtu`
-----------------------------
* **Points**: every node of the network (particles, wall particles, wall contact points,
  the flat wall nodes) at its centre, in 3D coordinates (a 2D packing at z = 0); then, for
  every contact with a flat wall, the contact point (the particle's centre moved along the
  axis onto the wall), for every contact across a periodic boundary the partner's image
  next to the first particle (so the contact is drawn short, not across the box), and the
  corners of every flat wall. Point arrays: ``node`` (the node index, −1 for the added
  points), ``kind`` (:class:`~gnet.network.NodeKind`; an added point has its wall's or
  its particle's kind), ``radius`` (0 where there is none: walls, added
  points), ``id`` (the file's particle id, when the network has ids; −1 for the added
  points) and one array per numeric column of ``particles`` (``F``, ``q``, ``Z``, the
  stress ``s_*``, ``chain``, ``community``, ...) at the node of its row, NaN (floats) or
  −1 (integers) at the points without a row. Booleans are written as 0/1 (uint8).
* **Cells**, one block each: ``vertex`` cells, one per node that is no flat wall; ``line``
  cells, one per contact (a flat wall's end at the contact point); the walls, a ``line``
  (2D) or a ``quad`` (3D) spanning the particles' extent at the wall's level. Cell arrays:
  ``cell_kind`` (0 particle, 1 contact, 2 wall), ``edge`` (the contact's index, −1 for the
  other cells), ``force`` (the normal force, 0 for the other cells) and one array per
  numeric column of ``contacts`` (one row per edge: ``q_c``, ``chain``, ...), NaN or −1 for
  the cells that are no contact.

:func:`contact_arrays` gives the usual ``contacts``: ``q_c`` (the share of the upper end's
downward load, :func:`gnet.analysis.forces.lower_shares`; −1 for a contact that carries no
load down) and ``chain``/``community`` (the label both ends share, −1 otherwise).
"""

from __future__ import annotations

from pathlib import Path
from xml.etree import ElementTree

import numpy as np
import pandas as pd

from gnet._files import atomic_path
from gnet.network import WALL_KINDS, ForceNetwork

__all__ = ["contact_arrays", "write_pvd", "write_vtu"]

#: ``cell_kind`` of the three blocks of cells.
CELL_KINDS = {"particle": 0, "contact": 1, "wall": 2}


def _as_3d(pos: np.ndarray) -> np.ndarray:
    pos = np.asarray(pos, float)
    return pos if pos.shape[1] == 3 else np.column_stack([pos, np.zeros(len(pos))])


def _added_points(net: ForceNetwork):
    """The points beyond the nodes (module docstring) and the cells that use them: (points,
    their kinds, the two point indices of every edge, the wall cells, their wall nodes)."""
    n = net.n_nodes
    flat = np.isin(net.kind, WALL_KINDS)
    ends = np.column_stack([net.i, net.j]).copy()
    extra, kinds = [], []

    def add(point, kind) -> int:
        extra.append(np.asarray(point, float))
        kinds.append(int(kind))
        return n + len(extra) - 1

    for e in np.flatnonzero(flat[net.i] | flat[net.j]).tolist():
        side = 0 if flat[net.i[e]] else 1
        wall, other = ends[e, side], ends[e, 1 - side]
        p = np.array(net.pos[other], float)
        p[net.axis] = net.pos[wall, net.axis]
        ends[e, side] = add(p, net.kind[wall])
    # a contact across a periodic boundary ends at the partner's image next to i
    branch = net.branch()
    wrapped = np.flatnonzero(~(flat[net.i] | flat[net.j]) & np.any(
        np.abs(net.pos[net.j] - net.pos[net.i] - branch) > 0, axis=1))
    for e in wrapped.tolist():
        ends[e, 1] = add(net.pos[net.i[e]] + branch[e], net.kind[net.j[e]])
    cells, walls = _wall_cells(net, flat, add)
    extra = np.asarray(extra, float).reshape(-1, net.dim)
    return extra, np.asarray(kinds, np.int64), ends, cells, walls


def _wall_cells(net: ForceNetwork, flat: np.ndarray, add):
    """A line (2D) or quad (3D) per flat wall over the particles' extent in the plane."""
    cells, walls = [], []
    if flat.all():
        return np.zeros((0, 2), int), np.zeros(0, int)
    plane = list(net.plane_axes)
    r = net.radius[~flat] if net.radius is not None else np.zeros((~flat).sum())
    r = np.where(np.isfinite(r), r, 0.0)
    lo = (net.pos[~flat][:, plane] - r[:, None]).min(axis=0)
    hi = (net.pos[~flat][:, plane] + r[:, None]).max(axis=0)
    corners = ([(lo[0],), (hi[0],)] if len(plane) == 1 else
               [(lo[0], lo[1]), (hi[0], lo[1]), (hi[0], hi[1]), (lo[0], hi[1])])
    for w in np.flatnonzero(flat).tolist():
        ids = []
        for c in corners:
            p = np.zeros(net.dim)
            p[plane] = c
            p[net.axis] = net.pos[w, net.axis]
            ids.append(add(p, net.kind[w]))
        cells.append(ids)
        walls.append(w)
    return np.asarray(cells, int).reshape(len(cells), len(corners)), np.asarray(walls, int)


def _filled(values: pd.Series, at: np.ndarray, size: int) -> np.ndarray:
    """A point or cell array of length ``size`` with ``values`` at the positions ``at``,
    NaN (floats) or −1 (integers) elsewhere, booleans as uint8."""
    v = values.to_numpy()
    if v.dtype == bool:
        out = np.zeros(size, np.uint8)
        out[at] = v
        return out
    if np.issubdtype(v.dtype, np.integer):
        out = np.full(size, -1, np.int64)
    else:
        out = np.full(size, np.nan)
    out[at] = v
    return out


def _numeric(frame: pd.DataFrame | None, skip=()) -> list[str]:
    if frame is None:
        return []
    return [c for c in frame.columns if c not in skip and (
        pd.api.types.is_numeric_dtype(frame[c]) or pd.api.types.is_bool_dtype(frame[c]))]


def _point_data(net, particles, n_points, extra_kind):
    n = net.n_nodes
    radius = np.zeros(n_points)
    if net.radius is not None:
        radius[:n] = np.where(np.isfinite(net.radius), net.radius, 0.0)
    data = {"node": np.r_[np.arange(n), np.full(n_points - n, -1)],
            "kind": np.r_[np.asarray(net.kind, np.int64), extra_kind].astype(np.int64),
            "radius": radius}
    if net.id is not None:
        data["id"] = np.r_[np.asarray(net.id, np.int64), np.full(n_points - n, -1)]
    if particles is not None:
        rows = particles.drop_duplicates("node") if "node" in particles else particles
        at = (rows["node"] if "node" in rows else rows.index).to_numpy(int)
        if len(at) and (at.min() < 0 or at.max() >= n):
            raise ValueError(f"write_vtu: particles has node {at.min()}..{at.max()}, the "
                             f"network has nodes 0..{n - 1}; give the rows of this packing")
        skip = {"node", "x", "y", "z", "radius", "kind", "id", "row", "col"}
        for c in _numeric(rows, skip):
            data[c] = _filled(rows[c], at, n_points)
    return data


def write_vtu(net: ForceNetwork, path, *, particles: pd.DataFrame | None = None,
              contacts: pd.DataFrame | None = None) -> Path:
    """Write ``net`` as a VTK unstructured grid (module docstring) to ``path`` (``.vtu``),
    atomically, and return the path. ``particles``: per-node arrays, one row per node
    (a ``node`` column or the index); ``contacts``: per-contact arrays, one row per edge in
    the network's order (:func:`contact_arrays`)."""
    import meshio

    path = Path(path)
    if path.suffix.lower() != ".vtu":
        raise ValueError(f"write_vtu: {str(path)!r} needs the suffix .vtu (ParaView tells the "
                         "format from it)")
    if contacts is not None and len(contacts) != net.n_edges:
        raise ValueError(f"write_vtu: contacts has {len(contacts)} rows, the network "
                         f"{net.n_edges} edges; give one row per edge")
    extra, extra_kind, ends, wall_cells, walls = _added_points(net)
    points = _as_3d(np.vstack([np.asarray(net.pos, float), extra]))
    flat = np.isin(net.kind, WALL_KINDS)
    vertices = np.flatnonzero(~flat)
    blocks = [("vertex", vertices[:, None], "particle", vertices),
              ("line", ends, "contact", np.arange(net.n_edges))]
    if len(wall_cells):
        blocks.append(("line" if net.dim == 2 else "quad", wall_cells, "wall", walls))
    blocks = [b for b in blocks if len(b[1])]
    cell_data = _cell_data(net, contacts, blocks)
    mesh = meshio.Mesh(points, [(t, c.astype(np.int64)) for t, c, _, _ in blocks],
                       point_data=_point_data(net, particles, len(points), extra_kind),
                       cell_data=cell_data)
    with atomic_path(path) as tmp:
        meshio.write(tmp, mesh, file_format="vtu")
    return path


def _cell_data(net, contacts, blocks) -> dict:
    force = np.asarray(net.force, float)
    data = {"cell_kind": [np.full(len(c), CELL_KINDS[k], np.int64) for _, c, k, _ in blocks],
            "edge": [idx.astype(np.int64) if k == "contact" else np.full(len(c), -1, np.int64)
                     for _, c, k, idx in blocks],
            "force": [force if k == "contact" else np.zeros(len(c)) for _, c, k, _ in blocks]}
    for col in _numeric(contacts, {"edge", "force"}):
        whole = _filled(contacts[col], np.arange(net.n_edges), net.n_edges)
        data[col] = [whole if k == "contact" else _filled(contacts[col].iloc[:0], [], len(c))
                     for _, c, k, _ in blocks]
    return data


def contact_arrays(net: ForceNetwork, particles: pd.DataFrame | None = None) -> pd.DataFrame:
    """One row per edge: ``q_c`` (−1 where the contact carries no load down) and, for the
    label columns ``chain`` and ``community`` of ``particles`` (one row per node, a
    ``node`` column or the index), the label the contact's two ends share (−1 otherwise)."""
    from gnet.analysis.forces import lower_shares

    out = pd.DataFrame(index=pd.RangeIndex(net.n_edges))
    q = np.full(net.n_edges, -1.0)
    if np.any(np.asarray(net.force) != 0):
        shares = lower_shares(net)
        q[shares["edge"].to_numpy(int)] = shares["q_c"].to_numpy(float)
    out["q_c"] = q
    if particles is None:
        return out
    rows = particles.set_index("node") if "node" in particles else particles
    for col in ("chain", "community"):
        if col in rows:
            lab = rows[col].reindex(np.arange(net.n_nodes)).fillna(-1).to_numpy(np.int64)
            a, b = lab[net.i], lab[net.j]
            out[col] = np.where((a == b) & (a >= 0), a, -1)
    return out


def write_pvd(path, frames) -> Path:
    """Write a ParaView collection ``path`` (``.pvd``) of ``frames``, (time, file) pairs in
    the order to play them, atomically; files are written relative to the collection's
    folder. Returns the path."""
    path = Path(path)
    if path.suffix.lower() != ".pvd":
        raise ValueError(f"write_pvd: {str(path)!r} needs the suffix .pvd")
    root = ElementTree.Element("VTKFile", type="Collection", version="0.1")
    coll = ElementTree.SubElement(root, "Collection")
    for time, file in frames:
        if not np.isfinite(float(time)):
            raise ValueError(f"write_pvd: the time of {file} is {time}; give finite times")
        rel = Path(file).resolve().relative_to(path.parent.resolve()) \
            if Path(file).is_absolute() else Path(file)
        ElementTree.SubElement(coll, "DataSet", timestep=repr(float(time)), group="", part="0",
                               file=rel.as_posix())
    ElementTree.indent(root)
    with atomic_path(path) as tmp:
        ElementTree.ElementTree(root).write(tmp, encoding="utf-8", xml_declaration=True)
    return path

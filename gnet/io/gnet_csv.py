"""The gnet packing format: a folder with ``particles.csv``, ``contacts.csv``, ``meta.json``.

The format (fixed in the project's API contract, written by :func:`write_packing` and by
``gnet.md``'s ``Packing.write``):

* ``particles.csv``: ``id`` (0..N−1 in order), ``x``, ``y``, ``radius`` (y points down,
  units a_D), optional ``theta``, ``vx``, ``vy``, ``omega``;
* ``contacts.csv``: ``i``, ``j``, ``fn`` (normal force, compressive positive),
  ``overlap`` (|δr| >= 0), optional ``dx``, ``dy`` (branch vector i → j, minimum
  image), optional ``stiffness``. Walls only in ``j``: −1 bottom, −2 top. Each contact
  once;
* ``meta.json``: ``{"format": "gnet-packing", "version": 1, "box_x": L, "box_y": L,
  "walls": {"top": y, "bottom": y}, "n_particles": N, "n_contacts": C, "pressure": Π,
  "pressure_ratio": Π/Π0, ...}``.

Truncation: every CSV line ends with a newline (a file that does not is refused), and
``n_particles`` / ``n_contacts``, when present, must equal the numbers of rows of
``particles.csv`` / ``contacts.csv`` (a dropped last row is otherwise a valid file).
:func:`write_packing` always records them; folders written without them still read.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from gnet._files import atomic_path, ensure_out_dir, json_default, write_text
from gnet.analysis.packing import contact_overlap
from gnet.io._assemble import GAP_TOLERANCE, assemble, check_down, check_gap_tolerance
from gnet.io._text import FileFormatError, integral, read_csv_table, read_text
from gnet.network import BOTTOM_WALL_ID, TOP_WALL_ID, ForceNetwork, NodeKind

FILES = ("particles.csv", "contacts.csv", "meta.json")


def read_gnet(path, *, down="+y", gap_tolerance=GAP_TOLERANCE) -> ForceNetwork:
    """Read a packing folder in gnet's format.

    Parameters
    ----------
    path : path-like
        The folder holding ``particles.csv``, ``contacts.csv`` and ``meta.json``.
    down : {"+y", "-y"}
        gnet writes y pointing down ("+y"); "-y" negates y for folders written by other
        tools that keep y up.
    gap_tolerance : float or None
        See :func:`gnet.io.read_packing`.

    Returns
    -------
    ForceNetwork
        Built by :func:`gnet.network.packing_network`; ``meta`` holds the meta.json
        entries plus ``format="gnet"`` and ``source``.
    """
    check_down(down)
    gap_tolerance = check_gap_tolerance(gap_tolerance)
    d = Path(path)
    if not d.is_dir():
        raise FileFormatError(d, "not a folder; a gnet packing is a folder with "
                              + ", ".join(FILES))
    for name in FILES:
        if not (d / name).is_file():
            raise FileFormatError(d / name, "missing; a gnet packing folder holds " + ", ".join(FILES))
    try:
        meta = json.loads(read_text(d / "meta.json"))
    except json.JSONDecodeError as exc:
        raise FileFormatError(d / "meta.json", f"not valid JSON ({exc.msg})", exc.lineno) from None
    if not isinstance(meta, dict) or meta.get("format") != "gnet-packing":
        raise FileFormatError(d / "meta.json", 'expected a JSON object with "format": "gnet-packing"')
    p, plines = read_csv_table(d / "particles.csv", ("id", "x", "y", "radius"))
    ids = integral(d / "particles.csv", p["id"], "id", plines)
    if not np.array_equal(ids, np.arange(ids.size)):
        k = int(np.flatnonzero(ids != np.arange(ids.size))[0])
        raise FileFormatError(d / "particles.csv", f"id {int(ids[k])} out of order: ids must be "
                              f"0..N-1 in order (expected {k})", int(plines[k]))
    c, clines = read_csv_table(d / "contacts.csv", ("i", "j", "fn", "overlap"),
                               ("dx", "dy", "stiffness"))
    for key, name, rows in (("n_particles", "particles.csv", plines),
                            ("n_contacts", "contacts.csv", clines)):
        _check_count(d, meta, key, name, rows)
    ci = integral(d / "contacts.csv", c["i"], "contact end i", clines)
    cj = integral(d / "contacts.csv", c["j"], "contact end j", clines)
    bad = np.flatnonzero(ci < 0)
    if bad.size:
        raise FileFormatError(d / "contacts.csv", f"i = {int(ci[bad[0]])}: walls (-1 bottom, -2 "
                              "top) go in column j only", int(clines[bad[0]]))
    bad = np.flatnonzero((cj < 0) & (cj != BOTTOM_WALL_ID) & (cj != TOP_WALL_ID))
    if bad.size:
        raise FileFormatError(d / "contacts.csv", f"j = {int(cj[bad[0]])} is neither a particle "
                              "id nor a wall (-1 bottom, -2 top)", int(clines[bad[0]]))
    walls = meta.get("walls")
    wall_y = None
    if isinstance(walls, dict) and walls.get("top") is not None and walls.get("bottom") is not None:
        try:
            wall_y = (float(walls["top"]), float(walls["bottom"]))
        except (TypeError, ValueError):
            raise FileFormatError(d / "meta.json", "walls.top and walls.bottom must be numbers") from None
        if not all(np.isfinite(wall_y)):
            raise FileFormatError(d / "meta.json", "walls.top and walls.bottom must be finite")
    box = meta.get("box_x")
    box_x = None
    if box is not None:
        try:
            box = float(box)
        except (TypeError, ValueError):
            raise FileFormatError(d / "meta.json", f"box_x must be a number, got {box!r}") from None
        box_x = (0.0, box)
    branch = None
    if "dx" in c and "dy" in c:
        branch = np.column_stack([c["dx"], c["dy"]])
    info = {k: v for k, v in meta.items() if k not in ("format", "version", "walls", "box_x",
                                                       "n_particles", "n_contacts")}
    info["format"] = "gnet"
    net = assemble(path=d / "particles.csv", contacts_path=d / "contacts.csv", ids=ids,
                   pos=np.column_stack([p["x"], p["y"]]), radius=p["radius"],
                   particle_lines=plines, ci=ci, cj=cj, fn=c["fn"], contact_lines=clines,
                   box_x=box_x, wall_y=wall_y, overlap=c["overlap"], branch=branch,
                   duplicates="error", gap_tolerance=gap_tolerance, down=down, meta=info,
                   walls_path=d / "meta.json")
    if "stiffness" in c:
        k = c["stiffness"]
        bad = np.flatnonzero(~(k > 0))
        if bad.size:
            raise FileFormatError(d / "contacts.csv", "stiffness must be > 0", int(clines[bad[0]]))
        net = net.replace(stiffness=k)
    return net


def _check_count(d: Path, meta: dict, key: str, name: str, rows: np.ndarray) -> None:
    """meta.json's row count ``key`` (if present) against the rows read from ``name``."""
    want = meta.get(key)
    if want is None:
        return
    if isinstance(want, bool) or not isinstance(want, int) or want < 0:
        raise FileFormatError(d / "meta.json", f"{key} must be a non-negative integer, got {want!r}")
    if rows.size != want:
        last = int(rows[-1]) if rows.size else 1
        raise FileFormatError(d / name, f"has {rows.size} row(s) but meta.json says {key} = "
                              f"{want}" + (" (truncated file?)" if rows.size < want else ""), last)


def write_packing(net: ForceNetwork, directory, *, meta=None) -> Path:
    """Write a packing network in gnet's format (each file atomically).

    Parameters
    ----------
    net : ForceNetwork
        A packing network as built by :func:`gnet.network.packing_network` (discs,
        then the bottom and top wall nodes).
    directory : path-like
        Output folder (created).
    meta : dict, optional
        Extra meta.json entries (override ``net.meta``; ``n_particles`` and
        ``n_contacts`` are always the numbers of rows written).

    Floats are written with 17 significant digits so that :func:`read_gnet` restores
    positions and forces bit for bit.
    """
    if not isinstance(net, ForceNetwork):
        raise TypeError(f"write_packing: expected a ForceNetwork, got {type(net).__name__}")
    if net.radius is None:
        raise ValueError("write_packing: the network has no radii; it is not a packing")
    kind = net.kind
    disc = ~np.isin(kind, (int(NodeKind.TOP_WALL), int(NodeKind.BOTTOM_WALL)))
    nd = int(disc.sum())
    if not disc[:nd].all():
        raise ValueError("write_packing: discs must be nodes 0..N-1 and walls after them "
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
        raise ValueError("write_packing: a contact joins the two walls")
    overlap = contact_overlap(net)
    out = ensure_out_dir(directory)
    parts = pd.DataFrame({"id": np.arange(nd), "x": net.pos[:nd, 0], "y": net.pos[:nd, 1],
                          "radius": net.radius[:nd]})
    cont = pd.DataFrame({"i": i, "j": j, "fn": net.force, "overlap": overlap,
                         "dx": d[:, 0], "dy": d[:, 1]})
    if not np.all(net.stiffness == 1.0):
        cont["stiffness"] = net.stiffness
    for name, frame in (("particles.csv", parts), ("contacts.csv", cont)):
        with atomic_path(out / name) as tmp:
            frame.to_csv(tmp, index=False, float_format="%.17g")
    info = {"format": "gnet-packing", "version": 1}
    info.update({k: v for k, v in net.meta.items() if k not in ("format", "version", "source",
                                                               "down", "contacts_in_file")})
    info["box_x"] = net.box_x
    walls = {}
    for name, k in (("top", NodeKind.TOP_WALL), ("bottom", NodeKind.BOTTOM_WALL)):
        w = np.flatnonzero(kind == k)
        if w.size:
            walls[name] = float(net.pos[w[0], 1])
    info["walls"] = walls
    info.update(meta or {})
    info.update(n_particles=nd, n_contacts=int(net.n_edges))
    write_text(out / "meta.json", json.dumps(info, indent=2, default=json_default))
    return out

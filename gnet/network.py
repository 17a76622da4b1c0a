"""The central data type: :class:`ForceNetwork`, a graph with edge forces.

Every system in gnet (a diamond-lattice spring network, a q-model, an iterated
crossover network, a disc packing from MD or from a file) is a ``ForceNetwork``: node
arrays, edge arrays and a few flags, all numpy. networkx graphs and CSV files are
exports (:meth:`ForceNetwork.to_networkx`, :meth:`ForceNetwork.write_csv`).

Conventions (fixed once for the whole library)
----------------------------------------------
* The compression axis is y and **y points down**, as in the paper: "above" means
  smaller y.
* Edge forces are **compressive positive**: the magnitude of the normal force along the
  edge, positive when the edge pushes its two ends apart. A tensile (negative) force
  can occur in elastic spring networks.
* ``box_x`` is the periodic width in x (``None`` if x is not periodic); branch vectors
  use the minimum image.
* Walls of an MD packing are nodes of kind :attr:`NodeKind.TOP_WALL` /
  :attr:`NodeKind.BOTTOM_WALL`; a contact with a wall is exactly vertical, whatever the
  wall node's x.
* Networks are immutable in spirit: arrays are read-only and methods return new networks.
"""

from __future__ import annotations

import dataclasses
import json
from enum import IntEnum
from pathlib import Path

import numpy as np
import pandas as pd

from gnet._files import atomic_path, ensure_out_dir, json_default, write_text
from gnet._validate import as_array


class NodeKind(IntEnum):
    """What a node is. Stored as small ints in ``ForceNetwork.kind``."""

    BULK = 0  #: an ordinary node or disc
    TOP = 1  #: a node of a lattice's top boundary row (fixed displacement)
    BOTTOM = 2  #: a node of a lattice's bottom boundary row (fixed displacement)
    TOP_WALL = 3  #: the top wall of a packing (one node, a disc of infinite radius)
    BOTTOM_WALL = 4  #: the bottom wall of a packing


WALL_KINDS = (int(NodeKind.TOP_WALL), int(NodeKind.BOTTOM_WALL))
_NODE_OPTIONAL = ("radius", "row", "col", "displacement", "fixed", "id")
_EDGE_OPTIONAL = ("overlap",)


@dataclasses.dataclass(frozen=True, eq=False, repr=False)
class ForceNetwork:
    """A graph with edge forces.

    Nodes (N of them)
        pos : (N, 2) float
            Positions (x, y), y pointing down. Lattices: x = column (+½ on odd rows),
            y = row index; packings: disc centres in units of the mean radius a_D.
        kind : (N,) int8
            :class:`NodeKind` of every node (default all ``BULK``).
        radius : (N,) float or None
            Disc radii (> 0), walls excluded (their entry is ``inf``).
        row, col : (N,) int or None
            Lattice row i (0 = top) and column j.
        displacement : (N,) float or None
            Vertical displacement y of every node once solved (the paper's Y; a
            potential in the resistor picture).
        fixed : (N,) bool or None
            Nodes whose displacement was imposed in the last solve (Dirichlet nodes).
        id : (N,) int64 or None
            The particle id as the file names it (packings read by :mod:`gnet.io`), so
            that results join back to the user's data; the walls of a packing have
            :data:`BOTTOM_WALL_ID` (−1) and :data:`TOP_WALL_ID` (−2). Unique. None when
            the network has no file behind it (lattices, MD).
    Edges (E of them)
        i, j : (E,) int
            End nodes; lattices store the upper end first.
        stiffness : (E,) float
            Spring constant k > 0 (the conductance of the resistor picture).
        force : (E,) float
            Normal force along the edge, compressive positive. Zeros until solved.
        overlap : (E,) float or None
            Contact overlap |δr| of a disc packing.
    Flags
        box_x : float or None
            Periodic width in x.
        scalar : bool
            True when forces are vertical by construction (lattice, q-model, crossover,
            scalar model on a contact graph): :func:`gnet.node_forces` then uses the edge
            force as the vertical force, without the |n_y| projection of vector contacts.
        meta : dict
            Free-form metadata (parameters, ΔY, seeds, ...), JSON-serializable: string
            keys, values that ``json.dumps`` writes (numpy scalars and arrays allowed),
            checked at construction (a ValueError names the offending key).
    """

    pos: np.ndarray
    i: np.ndarray
    j: np.ndarray
    stiffness: np.ndarray | None = None
    force: np.ndarray | None = None
    kind: np.ndarray | None = None
    radius: np.ndarray | None = None
    row: np.ndarray | None = None
    col: np.ndarray | None = None
    displacement: np.ndarray | None = None
    fixed: np.ndarray | None = None
    overlap: np.ndarray | None = None
    id: np.ndarray | None = None
    box_x: float | None = None
    scalar: bool = False
    meta: dict = dataclasses.field(default_factory=dict)

    def __post_init__(self):
        s = object.__setattr__
        pos = as_array("pos", self.pos, shape=(None, 2))
        n = pos.shape[0]
        s(self, "pos", pos)
        i = as_array("i", self.i, shape=(None,), dtype=np.int64)
        e = i.shape[0]
        j = as_array("j", self.j, shape=(e,), dtype=np.int64)
        for name, ends in (("i", i), ("j", j)):
            if e and (ends.min() < 0 or ends.max() >= n):
                bad = int(np.flatnonzero((ends < 0) | (ends >= n))[0])
                raise ValueError(
                    f"{name}: edge {bad} names node {int(ends[bad])}, but the network has "
                    f"{n} nodes (valid indices 0..{n - 1})"
                )
        if e and np.any(i == j):
            bad = int(np.flatnonzero(i == j)[0])
            raise ValueError(f"i, j: edge {bad} joins node {int(i[bad])} to itself")
        s(self, "i", i)
        s(self, "j", j)
        stiff = np.ones(e) if self.stiffness is None else self.stiffness
        s(self, "stiffness", as_array("stiffness", stiff, shape=(e,), positive=True))
        force = np.zeros(e) if self.force is None else self.force
        s(self, "force", as_array("force", force, shape=(e,)))
        kind = np.zeros(n, np.int8) if self.kind is None else self.kind
        kind = as_array("kind", kind, shape=(n,), dtype=np.int8)
        if n and (kind.min() < 0 or kind.max() > max(NodeKind)):
            raise ValueError(f"kind: values must be NodeKind codes 0..{int(max(NodeKind))}")
        s(self, "kind", kind)
        walls = np.isin(kind, WALL_KINDS)
        if self.radius is not None:
            r = np.asarray(self.radius, dtype=float)
            if r.shape != (n,):
                raise ValueError(f"radius: expected shape ({n},), got {r.shape}")
            bad = ~walls & ~(np.isfinite(r) & (r > 0))
            if np.any(bad):
                k = int(np.flatnonzero(bad)[0])
                raise ValueError(
                    f"radius: {int(bad.sum())} disc(s) with a radius that is not a finite "
                    f"number > 0 (first: node {k}, radius {r[k]!r})"
                )
            r = r.copy()
            r[walls] = np.inf
            r.flags.writeable = False
            s(self, "radius", r)
        for name in ("row", "col"):
            v = getattr(self, name)
            if v is not None:
                s(self, name, as_array(name, v, shape=(n,), dtype=np.int64))
        if self.displacement is not None:
            d = np.asarray(self.displacement, dtype=float)
            if d.shape != (n,):
                raise ValueError(f"displacement: expected shape ({n},), got {d.shape}")
            d = d.copy()
            d.flags.writeable = False  # NaN allowed: nodes excluded from a solve
            s(self, "displacement", d)
        if self.fixed is not None:
            s(self, "fixed", as_array("fixed", self.fixed, shape=(n,), dtype=bool))
        if self.overlap is not None:
            s(self, "overlap", as_array("overlap", self.overlap, shape=(e,)))
        if self.id is not None:
            ids = as_array("id", self.id, shape=(n,), dtype=np.int64)
            order = np.argsort(ids, kind="stable")
            dup = np.flatnonzero(ids[order][1:] == ids[order][:-1])
            if dup.size:
                a, b = sorted(order[dup[0]:dup[0] + 2])
                raise ValueError(f"id: nodes {int(a)} and {int(b)} both have id {int(ids[a])}; "
                                 "node ids must be unique (walls are -1 bottom, -2 top)")
            s(self, "id", ids)
        if self.box_x is not None:
            bx = float(self.box_x)
            if not np.isfinite(bx) or bx <= 0:
                raise ValueError(f"box_x: expected a finite width > 0 or None, got {self.box_x!r}")
            s(self, "box_x", bx)
        s(self, "scalar", bool(self.scalar))
        s(self, "meta", _json_meta(self.meta))

    # ------------------------------------------------------------------ basics
    @property
    def n_nodes(self) -> int:
        return int(self.pos.shape[0])

    @property
    def n_edges(self) -> int:
        return int(self.i.shape[0])

    def __repr__(self) -> str:
        kinds = np.bincount(self.kind, minlength=len(NodeKind))
        parts = ", ".join(f"{k.name.lower()}={kinds[k]}" for k in NodeKind if kinds[k])
        box = "none" if self.box_x is None else f"{self.box_x:g}"
        solved = "solved" if self.displacement is not None else "unsolved"
        return (
            f"ForceNetwork(nodes={self.n_nodes} [{parts}], edges={self.n_edges}, "
            f"box_x={box}, scalar={self.scalar}, {solved})"
        )

    def replace(self, **changes) -> "ForceNetwork":
        """A new network with some fields replaced (validated again)."""
        return dataclasses.replace(self, **changes)

    def with_forces(self, force, displacement=None, **changes) -> "ForceNetwork":
        """A new network with new edge forces (and optionally displacements)."""
        if displacement is None:
            displacement = self.displacement
        return dataclasses.replace(self, force=force, displacement=displacement, **changes)

    # ------------------------------------------------------------------ geometry
    def branch(self) -> np.ndarray:
        """Branch vectors d = pos[j] − pos[i] of every edge, shape (E, 2).

        x uses the minimum image when ``box_x`` is set. A contact with a wall node is
        exactly vertical: d = (0, y_other − y_wall) oriented from i to j.
        """
        d = self.pos[self.j] - self.pos[self.i]
        if self.box_x is not None:
            d[:, 0] -= self.box_x * np.round(d[:, 0] / self.box_x)
        walls = np.isin(self.kind, WALL_KINDS)
        d[walls[self.i] | walls[self.j], 0] = 0.0
        return d

    def oriented_down(self) -> "ForceNetwork":
        """The same network with every edge stored upper end first (i above j).

        Edges with both ends at the same height keep their order. The Laplacian solver's
        force ``stiffness × (y_i − y_j)`` is then compressive-positive on every edge.
        """
        flip = self.branch()[:, 1] < 0
        i = np.where(flip, self.j, self.i)
        j = np.where(flip, self.i, self.j)
        return dataclasses.replace(self, i=i, j=j)

    # ------------------------------------------------------------------ tables
    def nodes_frame(self) -> pd.DataFrame:
        """One row per node: ``node, x, y, kind`` and the optional node arrays."""
        df = pd.DataFrame(
            {"node": np.arange(self.n_nodes), "x": self.pos[:, 0], "y": self.pos[:, 1],
             "kind": self.kind.astype(int)}
        )
        for name in _NODE_OPTIONAL:
            v = getattr(self, name)
            if v is not None:
                df[name] = v
        return df

    def edges_frame(self) -> pd.DataFrame:
        """One row per edge: ``edge, i, j, stiffness, force`` (and ``overlap``)."""
        df = pd.DataFrame(
            {"edge": np.arange(self.n_edges), "i": self.i, "j": self.j,
             "stiffness": self.stiffness, "force": self.force}
        )
        if self.overlap is not None:
            df["overlap"] = self.overlap
        return df

    # ------------------------------------------------------------------ networkx
    def to_networkx(self):
        """A ``networkx.MultiGraph``: node attributes ``pos`` (tuple), ``kind`` and the
        optional node arrays; edge attributes ``stiffness``, ``force`` (and ``overlap``),
        keyed by the edge index so that parallel edges survive. Graph attributes hold
        ``box_x``, ``scalar`` and ``meta``. :meth:`from_networkx` inverts it exactly."""
        import networkx as nx

        g = nx.MultiGraph(box_x=self.box_x, scalar=self.scalar, meta=dict(self.meta))
        for n in range(self.n_nodes):
            attrs = {"pos": (float(self.pos[n, 0]), float(self.pos[n, 1])), "kind": int(self.kind[n])}
            for name in _NODE_OPTIONAL:
                v = getattr(self, name)
                if v is not None:
                    attrs[name] = v[n].item()
            g.add_node(n, **attrs)
        for e in range(self.n_edges):
            attrs = {"stiffness": float(self.stiffness[e]), "force": float(self.force[e]),
                     "i": int(self.i[e])}
            if self.overlap is not None:
                attrs["overlap"] = float(self.overlap[e])
            g.add_edge(int(self.i[e]), int(self.j[e]), key=e, **attrs)
        return g

    @classmethod
    def from_networkx(cls, g) -> "ForceNetwork":
        """Build a network from a networkx graph.

        Nodes must be 0..N−1 with a ``pos`` attribute; other node attributes (``kind``,
        ``radius``, ``row``, ``col``, ``displacement``, ``fixed``, ``id``) are optional but must
        be on every node or on none. Edges take ``stiffness`` (default 1), ``force``
        (default 0) and ``overlap``; with a MultiGraph from :meth:`to_networkx` the edge
        order and orientation are restored from the keys and the ``i`` attribute.
        """
        nodes = sorted(g.nodes)
        n = len(nodes)
        if nodes != list(range(n)):
            raise ValueError("from_networkx: nodes must be the integers 0..N-1; relabel with "
                             "networkx.convert_node_labels_to_integers first")
        data = dict(g.nodes(data=True))
        missing = [k for k in range(n) if "pos" not in data[k]]
        if missing:
            raise ValueError(f"from_networkx: node {missing[0]} has no 'pos' attribute")
        kw = {"pos": np.array([data[k]["pos"] for k in range(n)], dtype=float).reshape(n, 2)}
        for name in ("kind",) + _NODE_OPTIONAL:
            have = [name in data[k] for k in range(n)]
            if any(have) and not all(have):
                raise ValueError(f"from_networkx: attribute {name!r} is on some nodes only")
            if n and all(have):
                kw[name] = np.array([data[k][name] for k in range(n)])
        if g.is_multigraph():
            edges = list(g.edges(keys=True, data=True))
            keyed = all(isinstance(k, int) for _, _, k, _ in edges)
            if keyed:
                edges.sort(key=lambda t: t[2])
            rows = [(d.get("i", u), v if d.get("i", u) == u else u, d) for u, v, _, d in edges]
        else:
            rows = [(u, v, d) for u, v, d in g.edges(data=True)]
        kw["i"] = np.array([r[0] for r in rows], dtype=np.int64)
        kw["j"] = np.array([r[1] for r in rows], dtype=np.int64)
        kw["stiffness"] = np.array([r[2].get("stiffness", 1.0) for r in rows], dtype=float)
        kw["force"] = np.array([r[2].get("force", 0.0) for r in rows], dtype=float)
        if rows and all("overlap" in r[2] for r in rows):
            kw["overlap"] = np.array([r[2]["overlap"] for r in rows], dtype=float)
        return cls(box_x=g.graph.get("box_x"), scalar=g.graph.get("scalar", False),
                   meta=dict(g.graph.get("meta", {})), **kw)

    # ------------------------------------------------------------------ CSV
    def write_csv(self, directory) -> Path:
        """Write ``nodes.csv``, ``edges.csv`` and ``network.json`` (flags, meta) into
        ``directory``, each atomically. Floats are written with 17 significant digits so
        that :meth:`read_csv` restores them bit for bit."""
        out = ensure_out_dir(directory)
        for name, frame in (("nodes.csv", self.nodes_frame()), ("edges.csv", self.edges_frame())):
            with atomic_path(out / name) as tmp:
                frame.to_csv(tmp, index=False, float_format="%.17g")
        info = {"format": "gnet-network", "version": 1, "box_x": self.box_x,
                "scalar": self.scalar, "meta": self.meta}
        write_text(out / "network.json", json.dumps(info, indent=2, default=json_default))
        return out

    @classmethod
    def read_csv(cls, directory) -> "ForceNetwork":
        """Read a network written by :meth:`write_csv`."""
        d = Path(directory)
        for name in ("nodes.csv", "edges.csv", "network.json"):
            if not (d / name).is_file():
                raise ValueError(f"read_csv: {str(d / name)!r} is missing; expected the files "
                                 "written by ForceNetwork.write_csv")
        try:
            info = json.loads((d / "network.json").read_text())
        except json.JSONDecodeError as exc:
            raise ValueError(f"read_csv: network.json is not valid JSON ({exc})") from None
        nodes = _read_table(d / "nodes.csv", ("node", "x", "y", "kind"))
        edges = _read_table(d / "edges.csv", ("edge", "i", "j", "stiffness", "force"))
        if not np.array_equal(nodes["node"].to_numpy(), np.arange(len(nodes))):
            raise ValueError("read_csv: nodes.csv column 'node' must be 0..N-1 in order")
        kw = {"pos": nodes[["x", "y"]].to_numpy(float), "kind": nodes["kind"].to_numpy()}
        for name in _NODE_OPTIONAL:
            if name in nodes:
                kw[name] = nodes[name].to_numpy()
        for name in ("i", "j", "stiffness", "force") + _EDGE_OPTIONAL:
            if name in edges:
                kw[name] = edges[name].to_numpy()
        return cls(box_x=info.get("box_x"), scalar=info.get("scalar", False),
                   meta=info.get("meta", {}), **kw)


def _json_meta(meta) -> dict:
    """A copy of ``meta``, refused (naming the key) unless it serializes as JSON the way
    :meth:`ForceNetwork.write_csv` and the caches write it (numpy scalars and arrays
    allowed, via :func:`gnet._files.json_default`)."""
    if not isinstance(meta, dict):
        raise ValueError(f"meta: expected a dict of JSON-serializable values, got "
                         f"{type(meta).__name__}")
    for key, value in meta.items():
        if not isinstance(key, str):
            raise ValueError(f"meta: key {key!r} is a {type(key).__name__}; keys must be "
                             "strings (JSON object keys)")
        try:
            json.dumps(value, default=json_default, allow_nan=True)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"meta: the value of key {key!r} is not JSON-serializable "
                             f"({exc}); store numbers, strings, lists or dicts of them") from None
    return dict(meta)


def _read_table(path: Path, required: tuple) -> pd.DataFrame:
    try:
        df = pd.read_csv(path)
    except Exception as exc:
        raise ValueError(f"read_csv: could not parse {str(path)!r} ({exc})") from None
    missing = [c for c in required if c not in df.columns]
    if missing:
        raise ValueError(f"read_csv: {path.name} lacks column(s) {missing}; has {list(df.columns)}")
    return df
#: Wall ids in contact tables of packings (``contacts.csv`` column ``j``).
BOTTOM_WALL_ID = -1
TOP_WALL_ID = -2


def packing_network(pos, radius, i, j, fn, *, box_x=None, wall_y=None, overlap=None,
                    stiffness=None, meta=None, ids=None) -> ForceNetwork:
    """A :class:`ForceNetwork` of a disc packing from contact arrays.

    Parameters
    ----------
    pos : (N, 2) float
        Disc centres, y pointing down (units of the mean radius a_D for gnet packings).
    radius : (N,) float
        Disc radii (> 0).
    i, j : (C,) int
        Contacts. Discs are 0..N−1; ``j`` may be :data:`BOTTOM_WALL_ID` (−1) or
        :data:`TOP_WALL_ID` (−2) for a wall contact (a wall must appear in ``j``).
    fn : (C,) float
        Normal force magnitude, compressive positive; >= 0 (the paper's discs only
        repel: a negative force is a ValueError).
    box_x : float, optional
        Periodic width in x.
    wall_y : (float, float), optional
        y of the (top, bottom) wall surfaces; required when any contact names a wall.
        y points down, so ``y_top < y_bottom``, and every disc centre must lie strictly
        between the two walls (ValueError otherwise: swapped walls silently change F).
    overlap, stiffness : (C,) float, optional
        Contact overlap |δr| and contact stiffness (default 1).
    ids : (N,) int, optional
        The discs' ids as their file names them (unique, none equal to a wall id);
        the network's ``id`` is then these followed by :data:`BOTTOM_WALL_ID`,
        :data:`TOP_WALL_ID` for the two wall nodes. Default: no ids.

    Returns
    -------
    ForceNetwork
        Nodes 0..N−1 are the discs, node N the bottom wall (kind ``BOTTOM_WALL``) and
        node N+1 the top wall (``TOP_WALL``), both at x = box_x/2 (or the mean x) and
        at their surface's y; radius ``inf``. ``scalar=False`` (vector contact forces).
    """
    pos = as_array("pos", pos, shape=(None, 2))
    n = pos.shape[0]
    radius = as_array("radius", radius, shape=(n,), positive=True)
    i = as_array("i", i, shape=(None,), dtype=np.int64)
    j = as_array("j", j, shape=i.shape, dtype=np.int64)
    fn = as_array("fn", fn, shape=i.shape)
    neg = np.flatnonzero(fn < 0)
    if neg.size:
        k = int(neg[0])
        raise ValueError(f"fn: contact {k} has normal force {float(fn[k])!r} < 0 ({neg.size} negative "
                         "in all); contact forces between repulsive discs are compressive, "
                         "fn >= 0 (a tensile force means a cohesive contact law or a sign "
                         "convention that is not gnet's)")
    if i.size and (i.min() < 0 or i.max() >= n):
        raise ValueError(f"i: contacts must name discs 0..{n - 1} in column i (walls go in j)")
    ok = ((j >= 0) & (j < n)) | (j == BOTTOM_WALL_ID) | (j == TOP_WALL_ID)
    if not ok.all():
        bad = int(np.flatnonzero(~ok)[0])
        raise ValueError(f"j: contact {bad} names {int(j[bad])}, which is neither a disc "
                         f"0..{n - 1} nor a wall ({BOTTOM_WALL_ID} bottom, {TOP_WALL_ID} top)")
    walls_used = (j < 0).any()
    if walls_used and wall_y is None:
        raise ValueError("wall_y: contacts name a wall, so give wall_y=(y_top, y_bottom)")
    y_top, y_bottom = (0.0, 0.0)
    if wall_y is not None:
        y_top, y_bottom = as_array("wall_y", wall_y, shape=(2,)).tolist()
        if not y_top < y_bottom:
            raise ValueError(f"wall_y: the top wall (y = {y_top:g}) must be above the bottom "
                             f"wall (y = {y_bottom:g}), i.e. y_top < y_bottom since y points "
                             "down; are the two walls swapped?")
        out = np.flatnonzero(~((pos[:, 1] > y_top) & (pos[:, 1] < y_bottom)))
        if out.size:
            k = int(out[0])
            raise ValueError(f"pos: disc {k} has its centre at y = {pos[k, 1]:g}, not between "
                             f"the top wall (y = {y_top:g}) and the bottom wall (y = "
                             f"{y_bottom:g}); {out.size} disc(s) lie outside the walls")
    xw = box_x / 2 if box_x is not None else float(pos[:, 0].mean()) if n else 0.0
    allpos = np.vstack([pos, [[xw, y_bottom], [xw, y_top]]])
    kind = np.zeros(n + 2, np.int8)
    kind[n] = NodeKind.BOTTOM_WALL
    kind[n + 1] = NodeKind.TOP_WALL
    jj = np.where(j == BOTTOM_WALL_ID, n, np.where(j == TOP_WALL_ID, n + 1, j))
    node_id = None
    if ids is not None:
        ids = as_array("ids", ids, shape=(n,), dtype=np.int64)
        node_id = np.concatenate([ids, [BOTTOM_WALL_ID, TOP_WALL_ID]])
    return ForceNetwork(
        pos=allpos, i=i, j=jj, stiffness=stiffness, force=fn, kind=kind,
        radius=np.concatenate([radius, [np.inf, np.inf]]), overlap=overlap, id=node_id,
        box_x=box_x, scalar=False, meta=dict(meta or {}),
    )

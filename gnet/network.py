"""The central data type: :class:`ForceNetwork`, a graph with edge forces.

Every system in gnet (a diamond-lattice spring network, a q-model, an iterated
crossover network, a disc packing from MD or from a file) is a ``ForceNetwork``: node
arrays, edge arrays and a few flags, all numpy. networkx graphs and CSV files are
exports (:meth:`ForceNetwork.to_networkx`, :meth:`ForceNetwork.write_csv`), made by
:mod:`gnet.network_io`.

Conventions (fixed once for the whole library)
----------------------------------------------
* Positions have dimension d = 2 (discs, lattices) or 3 (spheres): ``pos`` is (N, d).
  The compression axis is ``axis``: y (1) in 2D, as in the paper, and z (2) by default
  in 3D, and it **points down**: "above" means a smaller coordinate along the axis
  (smaller y in 2D, smaller z in 3D).
* Edge forces are **compressive positive**: the magnitude of the normal force along the
  edge, positive when the edge pushes its two ends apart. A tensile (negative) force
  can occur in elastic spring networks.
* Tangential (friction) forces, when a packing file gives them, are ``ft`` (E, d): the
  tangential part of the force that node ``j`` exerts **on node** ``i`` (node ``j``
  feels −``ft``), perpendicular to the branch vector. The whole contact force on ``i``
  is then −``force`` n̂ + ``ft``, n̂ the unit branch vector from ``i`` to ``j``
  (:func:`split_force` splits a force vector this way). ``ft`` is None for networks
  with normal forces only (lattices, scalar networks, files without tangential forces).
* ``box_x``, ``box_y``, ``box_z`` are the periodic lengths in x, y, z (``None`` where a
  direction is not periodic; ``box_z`` only in 3D, and never along the compression
  axis, which is bounded by walls or boundary rows); branch vectors use the minimum
  image in every periodic direction. :attr:`ForceNetwork.box` gathers them as (d,).
* Walls of an MD packing are nodes of kind :attr:`NodeKind.TOP_WALL` /
  :attr:`NodeKind.BOTTOM_WALL` (in 3D: planes normal to the axis); a contact with a wall
  is exactly along the axis ("vertical"), whatever the wall node's in-plane position.
* Networks are immutable in spirit: arrays are read-only and methods return new networks.
"""

from __future__ import annotations

import copy
import dataclasses
import json
from enum import IntEnum
from pathlib import Path

import numpy as np
import pandas as pd

from gnet import network_io
from gnet._files import json_default
from gnet._validate import as_array


class NodeKind(IntEnum):
    """What a node is. Stored as small ints in ``ForceNetwork.kind``."""

    BULK = 0  #: an ordinary node or disc
    TOP = 1  #: a node of a lattice's top boundary row (fixed displacement)
    BOTTOM = 2  #: a node of a lattice's bottom boundary row (fixed displacement)
    TOP_WALL = 3  #: the top wall of a packing (one node, a disc of infinite radius)
    BOTTOM_WALL = 4  #: the bottom wall of a packing
    #: a particle of a wall made of particles, kept as a particle in the mechanics view of a
    #: packing (``gnet.io.read_packing(..., walls="particles")``); branch vectors to its
    #: centre are true ones, and it is not one of the packing's particles
    WALL_PARTICLE = 5
    #: the contact point of a geometric wall (LAMMPS ``fix wall/gran``), one node per
    #: contact, in the mechanics view: radius inf, the branch vector from the particle to
    #: it true (a side wall's is horizontal); not one of the packing's particles
    WALL_POINT = 6


WALL_KINDS = (int(NodeKind.TOP_WALL), int(NodeKind.BOTTOM_WALL))
#: The nodes that are no particle of the packing: the flat walls and wall particles.
BOUNDARY_KINDS = (*WALL_KINDS, int(NodeKind.WALL_PARTICLE), int(NodeKind.WALL_POINT))
#: The nodes of radius inf: the flat walls and the contact points of geometric walls.
SURFACE_KINDS = (*WALL_KINDS, int(NodeKind.WALL_POINT))
_BOX_FIELDS = ("box_x", "box_y", "box_z")
#: Largest component of ``ft`` along the branch vector, relative to |force| + |ft|.
TANGENTIAL_TOLERANCE = 1e-6


@dataclasses.dataclass(frozen=True, eq=False, repr=False)
class ForceNetwork:
    """A graph with edge forces.

    Nodes (N of them)
        pos : (N, d) float, d = 2 or 3
            Positions (x, y) or (x, y, z), the compression axis pointing down. Lattices
            (2D): x = column (+½ on odd rows), y = row index; packings: disc or sphere
            centres in units of the mean radius a_D (gnet MD) or the file's units.
        kind : (N,) int8
            :class:`NodeKind` of every node (default all ``BULK``).
        radius : (N,) float or None
            Disc or sphere radii (> 0), walls excluded (their entry is ``inf``).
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
        ft : (E, d) float or None
            Tangential contact force on node ``i`` from node ``j`` (module docstring),
            in the units of ``force``; perpendicular to the branch vector (checked: the
            component along it may be at most 1e-6 of |force| + |ft|), finite. A wall
            contact's ``ft`` lies in the wall plane. Only vector networks
            (``scalar=False``) carry it; None: normal forces only.
    Geometry and flags
        axis : int or None
            The compression axis, 0..d−1, pointing down; None (the default) means y (1)
            in 2D and z (2) in 3D. Stored resolved (an int).
        box_x, box_y, box_z : float or None
            Periodic lengths in x, y, z (> 0), None for a direction that is not periodic.
            The compression axis cannot be periodic; ``box_z`` needs d = 3.
        scalar : bool
            True when forces are vertical by construction (lattice, q-model, crossover,
            scalar model on a contact graph): :func:`gnet.node_forces` then uses the edge
            force as the vertical force, without the |n·ẑ| projection of vector contacts
            (n the unit normal, ẑ the unit vector of the compression axis).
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
    ft: np.ndarray | None = None
    id: np.ndarray | None = None
    box_x: float | None = None
    box_y: float | None = None
    box_z: float | None = None
    axis: int | None = None
    scalar: bool = False
    meta: dict = dataclasses.field(default_factory=dict)

    def __post_init__(self):
        s = object.__setattr__
        pos = as_positions("pos", self.pos)
        n, dim = pos.shape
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
        for name in ("stiffness", "force"):
            s(self, name, _FIELD_CHECKS[name](getattr(self, name), n, e))
        kind = np.zeros(n, np.int8) if self.kind is None else self.kind
        kind = as_array("kind", kind, shape=(n,), dtype=np.int8)
        if n and (kind.min() < 0 or kind.max() > max(NodeKind)):
            raise ValueError(f"kind: values must be NodeKind codes 0..{int(max(NodeKind))}")
        s(self, "kind", kind)
        walls = np.isin(kind, SURFACE_KINDS)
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
        for name in ("row", "col", "displacement", "fixed", "overlap", "id"):
            s(self, name, _FIELD_CHECKS[name](getattr(self, name), n, e))
        s(self, "axis", _check_axis(self.axis, dim))
        for k, name in enumerate(_BOX_FIELDS):
            v = getattr(self, name)
            if v is None:
                continue
            try:
                b = float(v)
            except (TypeError, ValueError):
                b = np.nan
            if not np.isfinite(b) or b <= 0:
                raise ValueError(f"{name}: expected a finite width > 0 or None, got {v!r}")
            if k >= dim:
                raise ValueError(f"{name}: the network is {dim}-dimensional (pos has {dim} "
                                 f"columns), so it has no {'xyz'[k]} direction to be periodic in")
            if k == self.axis:
                raise ValueError(f"{name}: {'xyz'[k]} is the compression axis, which cannot be "
                                 "periodic (it is bounded by walls or boundary rows); give the "
                                 "periodic lengths of the other directions only")
            s(self, name, b)
        s(self, "scalar", bool(self.scalar))
        if self.ft is not None:
            s(self, "ft", self._checked_ft(self.ft))
        s(self, "meta", _json_meta(self.meta))

    @classmethod
    def prechecked(cls, **fields) -> "ForceNetwork":
        """A network from arrays a builder made and knows to be valid (public for builders,
        never for user input), without the constructor's structural checks.

        ``pos``, ``i``, ``j``, ``kind`` and the optional node arrays must already be what
        the constructor stores: read-only, of its dtypes (float64, int64, int8) and
        shapes, indices in range, no self-loop, ``axis`` resolved to an int, the box
        widths floats, no ``radius`` or ``ft`` (those have cross-field checks). Only the
        per-field checks of :data:`_FIELD_CHECKS` run (``stiffness`` and ``force`` are
        checked and defaulted as usual). :func:`gnet.lattice.geometry` uses it for its
        closed-form arrays, which skips ~15 ms of scans per network at 10⁶ nodes;
        ``tests/test_lattice.py`` checks that its networks are, field for field, the
        ones the constructor validates."""
        if fields.get("radius") is not None or fields.get("ft") is not None:
            raise ValueError("prechecked: radius and ft need the constructor's checks")
        net = object.__new__(cls)
        for f in dataclasses.fields(cls):
            default = (f.default_factory() if f.default_factory is not dataclasses.MISSING
                       else f.default)
            object.__setattr__(net, f.name, fields.pop(f.name, default))
        if fields:
            raise TypeError(f"prechecked: unknown field(s) {sorted(fields)}")
        n, e = net.n_nodes, net.n_edges
        for name, check in _FIELD_CHECKS.items():
            object.__setattr__(net, name, check(getattr(net, name), n, e))
        return net

    def _checked_ft(self, ft) -> np.ndarray:
        """``ft`` as a read-only (E, d) float array, finite and perpendicular to the
        branch vectors, or a ValueError naming the first bad edge."""
        e, dim = self.n_edges, self.dim
        if self.scalar:
            raise ValueError("ft: a scalar network (scalar=True) has forces along the axis by "
                             "construction and no tangential forces; pass ft=None")
        ft = as_array("ft", ft, shape=(e, dim))
        if not e:
            return ft
        d = self.branch()
        length = np.linalg.norm(d, axis=1)
        along = np.abs((ft * d).sum(axis=1)) / np.where(length > 0, length, 1.0)
        scale = np.abs(self.force) + np.linalg.norm(ft, axis=1)
        bad = np.flatnonzero(along > TANGENTIAL_TOLERANCE * scale)
        if bad.size:
            k = int(bad[0])
            raise ValueError(
                f"ft: edge {k} has a tangential force with a component {float(along[k]):.3g} "
                f"along its branch vector (|force| + |ft| = {float(scale[k]):.3g}; "
                f"{bad.size} such edge(s)); ft must be perpendicular to the contact normal: "
                "split a force vector with gnet.network.split_force, or remove the normal "
                "part, ft - (ft·n) n")
        return ft

    # ------------------------------------------------------------------ basics
    @property
    def n_nodes(self) -> int:
        return int(self.pos.shape[0])

    @property
    def n_edges(self) -> int:
        return int(self.i.shape[0])

    @property
    def dim(self) -> int:
        """d, the number of columns of ``pos`` (2 or 3)."""
        return int(self.pos.shape[1])

    @property
    def box(self) -> np.ndarray:
        """Periodic lengths per direction, shape (d,): ``box_x``, ``box_y`` (, ``box_z``),
        NaN where a direction is not periodic."""
        return np.array([np.nan if v is None else v
                         for v in (self.box_x, self.box_y, self.box_z)[: self.dim]])

    @property
    def plane_axes(self) -> tuple[int, ...]:
        """The in-plane directions (all but the compression axis), in order: (0,) in 2D,
        (0, 1) in 3D with the default axis z."""
        return tuple(k for k in range(self.dim) if k != self.axis)

    def __repr__(self) -> str:
        kinds = np.bincount(self.kind, minlength=len(NodeKind))
        parts = ", ".join(f"{k.name.lower()}={kinds[k]}" for k in NodeKind if kinds[k])
        box = "none" if self.box_x is None else f"{self.box_x:g}"
        solved = "solved" if self.displacement is not None else "unsolved"
        extra, other = "", ""
        if self.dim != 2 or self.axis != 1:
            extra = f"dim={self.dim}, axis={'xyz'[self.axis]}, "
            other = "".join(f", {n}={getattr(self, n):g}" for n in _BOX_FIELDS[1:]
                            if getattr(self, n) is not None)
        return (
            f"ForceNetwork(nodes={self.n_nodes} [{parts}], edges={self.n_edges}, {extra}"
            f"box_x={box}{other}, scalar={self.scalar}, {solved})"
        )

    def replace(self, **changes) -> "ForceNetwork":
        """A new network with some fields replaced, each validated as the constructor does.

        When only fields whose checks involve nothing but the node and edge counts change
        (:data:`_FIELD_CHECKS`: ``stiffness``, ``force``, ``row``, ``col``,
        ``displacement``, ``fixed``, ``overlap``, ``id``, ``meta``; ``force`` not when
        the network has ``ft``, whose check reads it), only those are checked: the others
        were validated when this network was built and are shared (read-only arrays), as
        is a read-only array passed back unchanged (``stiffness=net.stiffness``). Any
        other change validates the whole network again.
        """
        if not changes.keys() <= _FIELD_CHECKS.keys() or (self.ft is not None
                                                           and "force" in changes):
            return dataclasses.replace(self, **changes)
        new = copy.copy(self)
        n, e = self.n_nodes, self.n_edges
        for name, value in changes.items():
            old = getattr(self, name)
            if value is old and isinstance(old, np.ndarray):
                continue  # already this network's checked, read-only array
            object.__setattr__(new, name, _FIELD_CHECKS[name](value, n, e))
        return new

    def with_forces(self, force, displacement=None, **changes) -> "ForceNetwork":
        """A new network with new edge forces (and optionally displacements), validated as
        :meth:`replace` does."""
        if displacement is None:
            displacement = self.displacement
        return self.replace(force=force, displacement=displacement, **changes)

    # ------------------------------------------------------------------ geometry
    def branch(self) -> np.ndarray:
        """Branch vectors d = pos[j] − pos[i] of every edge, shape (E, d).

        Every periodic direction (``box_x``, ``box_y``, ``box_z``) uses the minimum image,
        d_k − L_k round(d_k / L_k). A contact with a wall node is exactly along the axis:
        its in-plane components are 0 (2D: d = (0, y_other − y_wall), oriented i to j).
        """
        d = self.pos[self.j] - self.pos[self.i]
        for k, length in enumerate((self.box_x, self.box_y, self.box_z)[: self.dim]):
            if length is not None:
                d[:, k] -= length * np.round(d[:, k] / length)
        walls = np.isin(self.kind, WALL_KINDS)
        at_wall = walls[self.i] | walls[self.j]
        for k in self.plane_axes:
            d[at_wall, k] = 0.0
        return d

    def oriented_down(self) -> "ForceNetwork":
        """The same network with every edge stored upper end first (i above j).

        "Above" is a smaller coordinate along ``axis``. Edges with both ends at the same
        height keep their order. The Laplacian solver's force ``stiffness × (u_i − u_j)``
        is then compressive-positive on every edge.
        """
        flip = self.branch()[:, self.axis] < 0
        i = np.where(flip, self.j, self.i)
        j = np.where(flip, self.i, self.j)
        ft = None if self.ft is None else np.where(flip[:, None], -self.ft, self.ft)
        return dataclasses.replace(self, i=i, j=j, ft=ft)

    # ------------------------------------------------------------------ exports
    def nodes_frame(self) -> pd.DataFrame:
        """One row per node: ``node, x, y`` (``, z`` in 3D), ``kind`` and the optional
        node arrays."""
        return network_io.nodes_frame(self)

    def edges_frame(self) -> pd.DataFrame:
        """One row per edge: ``edge, i, j, stiffness, force`` (and ``overlap``, and the
        tangential force on ``i`` as ``ft_x, ft_y`` (``, ft_z``) when the network has it)."""
        return network_io.edges_frame(self)

    def to_networkx(self):
        """A ``networkx.MultiGraph``: node attributes ``pos`` (tuple), ``kind`` and the
        optional node arrays; edge attributes ``stiffness``, ``force`` (and ``overlap``;
        ``ft``, the tangential force on end ``i`` as a tuple, when the network has it),
        keyed by the edge index so that parallel edges survive. Graph attributes hold
        ``box_x``, ``scalar`` and ``meta`` (and, in 3D, ``box_y``, ``box_z``, ``axis``).
        :meth:`from_networkx` inverts it exactly."""
        return network_io.to_networkx(self)

    @classmethod
    def from_networkx(cls, g) -> "ForceNetwork":
        """Build a network from a networkx graph.

        Nodes must be 0..N−1 with a ``pos`` attribute; other node attributes (``kind``,
        ``radius``, ``row``, ``col``, ``displacement``, ``fixed``, ``id``) are optional but must
        be on every node or on none. Edges take ``stiffness`` (default 1), ``force``
        (default 0), ``overlap`` and ``ft`` (the tangential force on the edge's ``i``
        end, on every edge or on none); with a MultiGraph from :meth:`to_networkx` the edge
        order and orientation are restored from the keys and the ``i`` attribute.
        """
        return cls(**network_io.networkx_fields(g))

    def write_csv(self, directory) -> Path:
        """Write ``nodes.csv``, ``edges.csv`` and ``network.json`` (flags, meta) into
        ``directory``, each atomically. Floats are written with 17 significant digits so
        that :meth:`read_csv` restores them bit for bit."""
        return network_io.write_csv(self, directory)

    @classmethod
    def read_csv(cls, directory) -> "ForceNetwork":
        """Read a network written by :meth:`write_csv`."""
        return cls(**network_io.read_csv_fields(directory))


def split_force(branch, force):
    """Split contact force vectors into gnet's normal force and tangential force.

    Parameters
    ----------
    branch : (E, d) float
        Branch vectors from end i to end j (:meth:`ForceNetwork.branch`), nonzero.
    force : (E, d) float
        The whole force that j exerts on i, in any force unit.

    Returns
    -------
    (fn, ft) : (E,) float, (E, d) float
        fn = −force·n̂, compressive positive (a force pushing i away from j, along −n̂,
        gives fn > 0), and ft = force + fn n̂, the part perpendicular to n̂ = branch/|branch|
        (``ForceNetwork.ft``): force = −fn n̂ + ft exactly up to round-off.
    """
    branch = as_array("branch", branch, shape=(None, None))
    force = as_array("force", force, shape=branch.shape)
    length = np.linalg.norm(branch, axis=1)
    if (length <= 0).any():
        k = int(np.flatnonzero(length <= 0)[0])
        raise ValueError(f"branch: vector {k} has length 0; the contact normal is undefined")
    n = branch / length[:, None]
    fn = -(force * n).sum(axis=1)
    ft = force + fn[:, None] * n
    ft -= (ft * n).sum(axis=1)[:, None] * n  # round-off left along n̂
    return fn, ft


def _check_edge_array(name: str, positive: bool = False, default=None):
    """The check of an optional per-edge float array (``default(e)`` when None, else
    None stays None). A default is made read-only and shared, not copied (a geometry's
    unit stiffness and zero forces: one array each, no second one made to copy into)."""
    def check(value, n: int, e: int):
        if value is None:
            if default is None:
                return None
            value = default(e)
            value.flags.writeable = False
        return as_array(name, value, shape=(e,), positive=positive)
    return check


def _check_node_array(name: str, dtype, finite: bool = True):
    """The check of an optional per-node array of ``dtype`` (None stays None)."""
    def check(value, n: int, e: int):
        return None if value is None else as_array(name, value, shape=(n,), dtype=dtype,
                                                   finite=finite)
    return check


def _check_ids(value, n: int, e: int):
    """``id`` as a read-only (N,) int64 array of unique ids, or None."""
    if value is None:
        return None
    ids = as_array("id", value, shape=(n,), dtype=np.int64)
    order = np.argsort(ids, kind="stable")
    dup = np.flatnonzero(ids[order][1:] == ids[order][:-1])
    if dup.size:
        a, b = sorted(order[dup[0]:dup[0] + 2])
        raise ValueError(f"id: nodes {int(a)} and {int(b)} both have id {int(ids[a])}; "
                         "node ids must be unique (walls are -1 bottom, -2 top)")
    return ids


#: The checks of the fields that involve no other field but the node and edge counts
#: (N, E): ``check(value, N, E)`` returns the stored value or raises a ValueError naming
#: the field. :meth:`ForceNetwork.__post_init__` runs them all, :meth:`ForceNetwork.replace`
#: only those of the fields it changes. Read-only arrays of the right dtype and shape are
#: shared, not copied (``as_array``). ``displacement`` may hold NaN (nodes excluded from
#: a solve).
_FIELD_CHECKS = {
    "stiffness": _check_edge_array("stiffness", positive=True, default=np.ones),
    "force": _check_edge_array("force", default=np.zeros),
    "row": _check_node_array("row", np.int64),
    "col": _check_node_array("col", np.int64),
    "displacement": _check_node_array("displacement", np.float64, finite=False),
    "fixed": _check_node_array("fixed", bool),
    "overlap": _check_edge_array("overlap"),
    "id": _check_ids,
    "meta": lambda value, n, e: _json_meta(value),
}


def as_positions(name: str, value) -> np.ndarray:
    """``value`` as a read-only (N, d) float array with d = 2 or 3, checked."""
    shape = np.shape(value) if not isinstance(value, np.ndarray) else value.shape
    if len(shape) == 2 and shape[1] not in (2, 3):
        raise ValueError(f"{name}: expected shape (N, 2) or (N, 3) (discs in 2D, spheres in "
                         f"3D), got {tuple(shape)}: {shape[1]} coordinates per node")
    d = shape[1] if len(shape) == 2 else 2
    return as_array(name, value, shape=(None, d))


def _check_axis(axis, dim: int) -> int:
    """The compression axis as an int in 0..dim−1 (None: y in 2D, z in 3D)."""
    if axis is None:
        return 1 if dim == 2 else 2
    if isinstance(axis, (bool, np.bool_)) or not isinstance(axis, (int, np.integer)):
        raise ValueError(f"axis: expected the index of the compression axis, an int 0..{dim - 1} "
                         f"(0 = x, 1 = y{', 2 = z' if dim == 3 else ''}) or None, got {axis!r}")
    if not 0 <= int(axis) < dim:
        raise ValueError(f"axis: {int(axis)} is out of range for a {dim}-dimensional network; "
                         f"expected 0..{dim - 1} (0 = x, 1 = y{', 2 = z' if dim == 3 else ''}) "
                         "or None (y in 2D, z in 3D)")
    return int(axis)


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


#: Wall ids in contact tables of packings (``contacts.csv`` column ``j``).
BOTTOM_WALL_ID = -1
TOP_WALL_ID = -2


def packing_network(pos, radius, i, j, fn, *, box_x=None, box_y=None, box_z=None, axis=None,
                    wall_y=None, overlap=None, stiffness=None, meta=None,
                    ids=None, ft=None) -> ForceNetwork:
    """A :class:`ForceNetwork` of a disc (2D) or sphere (3D) packing from contact arrays.

    Parameters
    ----------
    pos : (N, d) float, d = 2 or 3
        Particle centres, the compression axis pointing down (units of the mean radius
        a_D for gnet packings).
    radius : (N,) float
        Radii (> 0).
    i, j : (C,) int
        Contacts. Particles are 0..N−1; ``j`` may be :data:`BOTTOM_WALL_ID` (−1) or
        :data:`TOP_WALL_ID` (−2) for a wall contact (a wall must appear in ``j``).
    fn : (C,) float
        Normal force magnitude, compressive positive; >= 0 (the paper's discs only
        repel: a negative force is a ValueError).
    box_x, box_y, box_z : float, optional
        Periodic lengths in x, y, z (not along the compression axis; ``box_z`` in 3D
        only). 2D packings: ``box_x``, the periodic width.
    axis : int, optional
        The compression axis (default y = 1 in 2D, z = 2 in 3D), pointing down.
    wall_y : (float, float), optional
        Coordinate along the compression axis (y in 2D, z in 3D) of the (top, bottom)
        wall surfaces, walls being lines (2D) or planes (3D) normal to the axis;
        required when any contact names a wall. The axis points down, so
        ``top < bottom``, and every centre must lie strictly between the two walls
        (ValueError otherwise: swapped walls silently change F).
    overlap, stiffness : (C,) float, optional
        Contact overlap |δr| and contact stiffness (default 1).
    ids : (N,) int, optional
        The particles' ids as their file names them (unique, none equal to a wall id);
        the network's ``id`` is then these followed by :data:`BOTTOM_WALL_ID`,
        :data:`TOP_WALL_ID` for the two wall nodes. Default: no ids.
    ft : (C, d) float, optional
        Tangential force on particle ``i`` from ``j`` (:attr:`ForceNetwork.ft`; for a
        wall contact, in the wall plane). Default None: normal forces only.

    Returns
    -------
    ForceNetwork
        Nodes 0..N−1 are the particles, node N the bottom wall (kind ``BOTTOM_WALL``) and
        node N+1 the top wall (``TOP_WALL``), both at the middle of every periodic
        direction (L/2; the mean centre coordinate in a direction that is not periodic)
        and at their surface's coordinate along the axis; radius ``inf``.
        ``scalar=False`` (vector contact forces).
    """
    pos = as_positions("pos", pos)
    n, dim = pos.shape
    ax = _check_axis(axis, dim)
    c = "xyz"[ax]
    radius = as_array("radius", radius, shape=(n,), positive=True)
    i = as_array("i", i, shape=(None,), dtype=np.int64)
    j = as_array("j", j, shape=i.shape, dtype=np.int64)
    fn = as_array("fn", fn, shape=i.shape)
    neg = np.flatnonzero(fn < 0)
    if neg.size:
        k = int(neg[0])
        raise ValueError(f"fn: contact {k} has normal force {float(fn[k])!r} < 0 "
                         f"({neg.size} negative "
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
        raise ValueError(f"wall_y: contacts name a wall, so give wall_y=({c}_top, {c}_bottom)")
    y_top, y_bottom = (0.0, 0.0)
    if wall_y is not None:
        y_top, y_bottom = as_array("wall_y", wall_y, shape=(2,)).tolist()
        if not y_top < y_bottom:
            raise ValueError(f"wall_y: the top wall ({c} = {y_top:g}) must be above the bottom "
                             f"wall ({c} = {y_bottom:g}), i.e. {c}_top < {c}_bottom since {c} "
                             "points down; are the two walls swapped?")
        out = np.flatnonzero(~((pos[:, ax] > y_top) & (pos[:, ax] < y_bottom)))
        if out.size:
            k = int(out[0])
            raise ValueError(f"pos: disc {k} has its centre at {c} = {pos[k, ax]:g}, not between "
                             f"the top wall ({c} = {y_top:g}) and the bottom wall ({c} = "
                             f"{y_bottom:g}); {out.size} disc(s) lie outside the walls")
    wall_at = np.empty((2, dim))
    for k, length in enumerate((box_x, box_y, box_z)[:dim]):
        wall_at[:, k] = length / 2 if length is not None else float(pos[:, k].mean()) if n else 0.0
    wall_at[:, ax] = (y_bottom, y_top)
    allpos = np.vstack([pos, wall_at])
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
        radius=np.concatenate([radius, [np.inf, np.inf]]), overlap=overlap, ft=ft, id=node_id,
        box_x=box_x, box_y=box_y, box_z=box_z, axis=ax, scalar=False, meta=dict(meta or {}),
    )

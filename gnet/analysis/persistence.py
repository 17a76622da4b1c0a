"""Persistent homology of a force network (Kramár, Goullet, Kondic & Mischaikow, Phys. Rev. E
87, 042207 (2013); Physica D 283, 37 (2014)), computed by GUDHI's ``SimplexTree``.

The filtration is by force threshold, **superlevel sets**: at threshold f the complex holds
every force-bearing contact (normal force > 0) with force ≥ f, each particle from the
threshold of its strongest contact on, and (``triangles=True``, the flag or clique complex)
every triangle of three such contacts from the threshold of its weakest edge on. Lowering f
from the largest force to 0 adds simplices; a class is *born* at the force where it
appears and *dies* at the (lower) force where it merges (β0) or is filled (β1). GUDHI works
on sublevel sets, so the filtration value of a simplex is −f; gnet turns the intervals back
into forces, birth ≥ death ≥ 0.

Conventions
-----------
* A class that never dies (one per connected component of the force-bearing network, and
  every loop of the graph complex, ``triangles=False``, that no triangle fills) is
  ``essential``: its death is 0, the threshold at which the whole network is in.
* Walls: ``walls="exclude"`` (the default) leaves out every contact with a boundary node
  (flat walls, wall particles, wall contact points): the network of the particles alone.
  ``walls="nodes"`` keeps each wall node of the network as one node (a flat wall is one
  node, so every chain that ends on the floor joins there and the loops through it count).
* Forces are in the file's units (``birth``, ``death``) and in units of f̄, the mean normal
  force of the force-bearing contacts in the filtration (``birth_fbar``, ``death_fbar``):
  the diagram of a packing with all forces scaled by c is its diagram scaled by c in file
  units and the same diagram in units of f̄.
* Intervals of zero length (a loop closed and filled at the same threshold) are dropped.
* Homology over Z/2. With triangles filled, β2 (closed shells of triangles around empty
  tetrahedra, which occur in 3D contact graphs) is computed too; without triangles only
  β0 and β1 exist.

Examples
--------
A square with one diagonal: two triangles, filled, so no loop survives; without triangles,
two independent loops.

>>> import numpy as np
>>> from gnet.network import ForceNetwork
>>> net = ForceNetwork(pos=np.array([[0., 0.], [1., 0.], [1., 1.], [0., 1.]]),
...                    i=np.array([0, 1, 2, 3, 0]), j=np.array([1, 2, 3, 0, 2]),
...                    force=np.array([5., 4., 3., 2., 1.]))
>>> p = persistence(net)
>>> p.betti_at(1.0), p.betti_at(2.5)
((1, 0, 0), (1, 0, 0))
>>> persistence(net, triangles=False).betti_at(1.0)
(1, 2, 0)
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd

from gnet.network import BOUNDARY_KINDS, ForceNetwork

__all__ = ["Persistence", "WALL_MODES", "diagram_distance", "force_graph", "persistence"]

#: How the walls enter the filtration (module docstring).
WALL_MODES = ("exclude", "nodes")
#: The metrics of :func:`diagram_distance`.
METRICS = ("bottleneck", "wasserstein")


def force_graph(net: ForceNetwork, walls: str = "exclude"):
    """The force-bearing contacts of ``net`` the filtration is built on: (i, j, f) arrays,
    f > 0, without self-loops, the contacts with boundary nodes left out for
    ``walls="exclude"``."""
    if walls not in WALL_MODES:
        raise ValueError(f"walls: expected one of {WALL_MODES}, got {walls!r}")
    f = np.asarray(net.force, float)
    keep = (f > 0) & (net.i != net.j)
    if walls == "exclude":
        boundary = np.isin(net.kind, BOUNDARY_KINDS)
        keep &= ~(boundary[net.i] | boundary[net.j])
    return net.i[keep], net.j[keep], f[keep]


@dataclasses.dataclass(frozen=True, eq=False)
class Persistence:
    """The persistence of one force network (:func:`persistence`).

    ``diagram``: one row per interval, columns ``dimension``, ``birth``, ``death`` (file
    force units, birth ≥ death ≥ 0), ``birth_fbar``, ``death_fbar`` (units of ``fbar``),
    ``essential`` (never dies: death 0), sorted by dimension and decreasing persistence.
    ``betti``: one row per distinct threshold f (decreasing), the complex's ``vertices``,
    ``edges``, ``triangles`` at f and ``beta0``, ``beta1``, ``beta2`` (the Betti curves).
    ``fbar``: the mean force of the contacts in the filtration; ``triangles`` and
    ``walls``: how the complex was built.
    """

    diagram: pd.DataFrame
    betti: pd.DataFrame
    fbar: float
    triangles: bool
    walls: str

    def betti_at(self, f: float) -> tuple[int, int, int]:
        """(β0, β1, β2) of the superlevel complex at threshold ``f`` > 0, counted from the
        diagram: the intervals with birth ≥ f > death."""
        d = self.diagram
        alive = (d["birth"] >= f) & (d["death"] < f)
        counts = d.loc[alive, "dimension"].value_counts()
        return tuple(int(counts.get(k, 0)) for k in range(3))

    def total(self, dimension: int, *, normalized: bool = True) -> float:
        """Total persistence Σ (birth − death) of one dimension, in units of f̄
        (``normalized``) or of the file's force."""
        d = self.diagram[self.diagram["dimension"] == dimension]
        b, e = ("birth_fbar", "death_fbar") if normalized else ("birth", "death")
        return float((d[b] - d[e]).sum())

    def points(self, dimension: int, *, normalized: bool = True) -> np.ndarray:
        """The diagram's (birth, death) points of one dimension, shape (n, 2)."""
        d = self.diagram[self.diagram["dimension"] == dimension]
        cols = ["birth_fbar", "death_fbar"] if normalized else ["birth", "death"]
        return d[cols].to_numpy(float).reshape(-1, 2)

    def summary(self) -> pd.DataFrame:
        """One row per dimension: ``betti`` (at the lowest threshold: the essential
        classes), ``pairs`` (intervals), ``total_persistence`` (units of f̄),
        ``max_persistence`` (units of f̄, 0 without an interval)."""
        rows = []
        for k in range(3 if self.triangles else 2):
            pts = self.points(k)
            life = pts[:, 0] - pts[:, 1]
            d = self.diagram[self.diagram["dimension"] == k]
            rows.append({"dimension": k, "betti": int(d["essential"].sum()), "pairs": len(d),
                         "total_persistence": float(life.sum()),
                         "max_persistence": float(life.max()) if len(life) else 0.0})
        return pd.DataFrame(rows)


def persistence(net: ForceNetwork, *, triangles: bool = True,
                walls: str = "exclude") -> Persistence:
    """The persistence diagrams and Betti curves of the force network ``net``
    (module docstring: superlevel filtration by normal force, flag complex with
    ``triangles`` filled or the graph alone, ``walls`` excluded or as nodes).

    The Euler characteristic V − E + T = β0 − β1 + β2 is checked at every threshold (a
    RuntimeError if GUDHI's diagram and the complex disagree). A network without a
    force-bearing contact is a ValueError.
    """
    import gudhi

    i, j, f = force_graph(net, walls)
    if len(f) == 0:
        raise ValueError("persistence: the network has no force-bearing contact (every normal "
                         "force <= 0 after the walls were dropped); use walls='nodes' or check "
                         "the forces")
    st = gudhi.SimplexTree()
    st.insert_batch(np.vstack([i, j]).astype(np.int32), -f)
    if triangles:
        st.expansion(2)  # a triangle enters with its weakest edge (the max of its faces)
    st.compute_persistence(homology_coeff_field=2, persistence_dim_max=True)
    fbar = float(f.mean())
    diagram = _diagram(st, fbar, 3 if triangles else 2)
    betti = _betti(st, diagram)
    return Persistence(diagram=diagram, betti=betti, fbar=fbar, triangles=triangles,
                       walls=walls)


def _diagram(st, fbar: float, dims: int) -> pd.DataFrame:
    parts = []
    for k in range(dims):
        iv = np.asarray(st.persistence_intervals_in_dimension(k), float).reshape(-1, 2)
        birth = -iv[:, 0]
        essential = ~np.isfinite(iv[:, 1])
        death = np.abs(np.where(essential, 0.0, -np.where(essential, 0.0, iv[:, 1])))
        parts.append(pd.DataFrame({"dimension": k, "birth": birth, "death": death,
                                   "essential": essential}))
    d = pd.concat(parts, ignore_index=True)
    d["birth_fbar"] = d["birth"] / fbar
    d["death_fbar"] = d["death"] / fbar
    d["life"] = d["birth"] - d["death"]
    d = d.sort_values(["dimension", "life", "birth"], ascending=[True, False, False],
                      kind="stable").drop(columns="life").reset_index(drop=True)
    return d[["dimension", "birth", "death", "birth_fbar", "death_fbar", "essential"]]


def _betti(st, diagram: pd.DataFrame) -> pd.DataFrame:
    """The Betti curves and simplex counts at every distinct threshold, with the Euler
    check."""
    values = [(len(s) - 1, -v) for s, v in st.get_filtration()]
    dim = np.fromiter((d for d, _ in values), int, len(values))
    level = np.fromiter((v for _, v in values), float, len(values))
    thresholds = np.unique(level)[::-1]  # decreasing forces
    out = {"threshold": thresholds}
    for k, name in enumerate(("vertices", "edges", "triangles")):
        lv = np.sort(level[dim == k])
        out[name] = len(lv) - np.searchsorted(lv, thresholds, side="left")  # count >= f
    for k in range(3):
        d = diagram[diagram["dimension"] == k]
        born = np.sort(d["birth"].to_numpy())
        dead = np.sort(d["death"].to_numpy())
        # alive at f: birth >= f and death < f
        out[f"beta{k}"] = ((len(born) - np.searchsorted(born, thresholds, side="left"))
                           - (len(dead) - np.searchsorted(dead, thresholds, side="left")))
    betti = pd.DataFrame(out)
    euler = betti["vertices"] - betti["edges"] + betti["triangles"]
    betti_sum = betti["beta0"] - betti["beta1"] + betti["beta2"]
    bad = np.flatnonzero(euler.to_numpy() != betti_sum.to_numpy())
    if len(bad):
        k = bad[0]
        raise RuntimeError(f"persistence: Euler characteristic {euler[k]} != β0 − β1 + β2 = "
                           f"{betti_sum[k]} at threshold {thresholds[k]:g}; report this with "
                           "the network (net.write_csv)")
    return betti


def diagram_distance(a: Persistence, b: Persistence, dimension: int, *,
                     metric: str = "bottleneck", order: float = 1.0,
                     normalized: bool = True) -> float:
    """The bottleneck or ``order``-Wasserstein distance between the ``dimension`` diagrams
    of ``a`` and ``b``, in units of each network's own f̄ (``normalized``) or of the file's
    force. Essential classes are the points (birth, 0), matched like any other.

    The bottleneck distance is GUDHI's ``gudhi.bottleneck_distance`` (its CGAL code, with
    its default error bound, the smallest positive double: exact for these diagrams, and a
    distance within that bound of 0 is 0; it equals Hera's exact ``delta=0`` value, and
    takes 0.26 s against Hera's 7 s (its default ``delta=0.01``, 1 % relative error) on the
    β1 diagrams of two 16 × 500 lattices, 7 900 points each); the Wasserstein distance is
    Hera's (``gudhi.hera``)."""
    from gudhi import bottleneck_distance
    from gudhi.hera import wasserstein_distance

    if metric not in METRICS:
        raise ValueError(f"metric: expected one of {METRICS}, got {metric!r}")
    # (death, birth): the usual orientation above the diagonal, an isometry of both
    pa = a.points(dimension, normalized=normalized)[:, ::-1]
    pb = b.points(dimension, normalized=normalized)[:, ::-1]
    if metric == "bottleneck":
        d = float(bottleneck_distance(pa, pb))
        # CGAL's answer is exact up to its error bound, the smallest positive double: equal
        # diagrams give a subnormal like 1e-308, which is 0
        return 0.0 if d <= np.finfo(float).tiny else d
    return float(wasserstein_distance(pa, pb, order=order, internal_p=np.inf))

"""Pair-binned correlations of a packing: C_k(j) from pairs of particles, Mueth's K1(r) on
the bottom wall, and the mean layer spacing that sets the vertical lag (paper Sec. III.B).

Lengths are in units of the packing's mean particle radius a_D; "vertical" is along the
network's compression axis ẑ (y in 2D, z in 3D, pointing down), "in-plane" normal to it.

* **Pair-binned correlations** (:func:`pair_correlation`): the paper's C_k(j) without
  layers or columns. In plane (k = 0): pairs of discs whose heights differ by at most
  ``tol`` = 0.10 a_D, binned by j = round(r / 2a_D), r the in-plane distance (|Δx| in
  2D; in 3D the distance in the plane, minimum image in every periodic direction).
  Vertical (j = 0): pairs with r at most 0.10 a_D, binned by k = round(|Δz| / h) with
  h the **mean layer spacing** h = V/(N · (2a_D)^(d−1)), V the volume between the walls
  (2D: the area, box width × wall gap; the discs' bounding box without walls) — the
  spacing the layers would have if N discs formed rows (3D: square layers) of pitch
  2a_D (√3 a_D for a triangular packing).
  C = ⟨δX_a δX_b⟩_pairs / ⟨δX²⟩, δX = X − mean over the packing's included discs, so
  that C(0, 0) = 1 (self pairs), exactly like the lattice formula whose row sums are
  pair means. The pairs come from a k-d tree (scipy ``cKDTree``) in a stretched
  metric, O(N log N), never O(N²).
* **K1(r)** (Mueth et al.; paper Eq. for K_1): over the N_B discs touching the bottom
  wall, f_i the force disc i exerts on the wall divided by the mean over the N_B discs;
  K1(r) = Σ_{i<j, r_ij in bin} f_i f_j / #pairs in the bin, r_ij the minimum-image
  distance in units of a_D, bins of width ``dr`` = 0.5 a_D. Every bin is a row: a bin
  without a pair has ``pairs`` = 0 and K1 = NaN (over packings: ``realizations`` = 0).
"""

from __future__ import annotations

import logging

import numpy as np
import pandas as pd
from scipy.spatial import cKDTree

from gnet._validate import as_array, as_int, as_positive
from gnet.analysis.packing._base import check_packing
from gnet.network import ForceNetwork, NodeKind

log = logging.getLogger(__name__)

#: In-plane / vertical tolerance of the pair-binned correlations, in units of a_D.
TOLERANCE = 0.10


def layer_spacing(net: ForceNetwork) -> float:
    """Mean layer spacing h = V / (N · (2a_D)^(d−1)) (module docstring), in the network's
    units: V the volume between the walls (2D: an area), the spacing layers would have
    if the N particles formed square layers of pitch 2a_D (rows in 2D)."""
    disc = check_packing(net)
    a = float(net.radius[disc].mean())
    y = net.pos[disc, net.axis]
    top = np.flatnonzero(net.kind == NodeKind.TOP_WALL)
    bot = np.flatnonzero(net.kind == NodeKind.BOTTOM_WALL)
    wall_used = np.zeros(net.n_nodes, bool)
    wall_used[net.i] = True
    wall_used[net.j] = True
    if top.size and bot.size and wall_used[top[0]] and wall_used[bot[0]]:
        height = float(net.pos[bot[0], net.axis] - net.pos[top[0], net.axis])
    else:
        r = net.radius[disc]
        height = float((y + r).max() - (y - r).min())
    width = 1.0
    for k in net.plane_axes:
        if np.isfinite(net.box[k]):
            extent = float(net.box[k])
        else:
            x, r = net.pos[disc, k], net.radius[disc]
            extent = float((x + r).max() - (x - r).min())
        width = extent if net.dim == 2 else width * extent
    h = abs(height) * width / (disc.sum() * (2 * a) ** (net.dim - 1))
    if not (np.isfinite(h) and h > 0):
        raise ValueError("net: cannot estimate the layer spacing (degenerate packing)")
    return h


def _pairs(plane, h, boxes, wx, wy):
    """Unique pairs (a < b) whose in-plane distance (minimum image in every periodic
    in-plane direction) is <= wx and whose |Δh| along the axis is <= wy, with their
    in-plane distances and Δh. ``plane`` is (n, p), p = 1 (2D) or 2 (3D); ``boxes`` the
    p periodic lengths (None where not periodic)."""
    n = h.size
    if n < 2:
        return np.zeros((0, 2), np.int64), np.zeros(0), np.zeros(0)
    u = plane / wx
    v = (h - h.min()) / wy
    data = np.column_stack([u, v])
    if any(b is not None for b in boxes):
        size = []
        for k, b in enumerate(boxes):
            if b is None:  # open direction in a partly periodic tree: shifted to >= 0
                data[:, k] = u[:, k] - u[:, k].min()
                size.append(float(data[:, k].max()) + 3.0)
            else:
                bu = b / wx
                data[:, k] = np.mod(data[:, k], bu)
                data[:, k] = np.where(data[:, k] >= bu, 0.0, data[:, k])
                size.append(bu)
        tree = cKDTree(data, boxsize=size + [float(v.max()) + 3.0])
    else:
        tree = cKDTree(data)
    pairs = tree.query_pairs(1.0, p=np.inf, output_type="ndarray")
    dx = plane[pairs[:, 1]] - plane[pairs[:, 0]]
    for k, b in enumerate(boxes):
        if b is not None:
            dx[:, k] -= b * np.round(dx[:, k] / b)
    r = np.hypot.reduce(np.abs(dx), axis=1)
    dy = h[pairs[:, 1]] - h[pairs[:, 0]]
    keep = (r <= wx) & (np.abs(dy) <= wy)
    return pairs[keep], r[keep], dy[keep]


def pair_correlation(x, y, values, *, z=None, box_x=None, box_y=None, a_D, layer_spacing,
                     j_max: int = 10, k_max: int = 10, tol: float = TOLERANCE):
    """Pair-binned C_0(j) and C_k(0) of one packing (module docstring), 2D or 3D.

    In 2D (``z`` None) x is the in-plane coordinate and y the axis (down); in 3D
    (``z`` given) the plane is (x, y) and z the axis. In-plane pairs: |Δ along the
    axis| <= tol·a_D, lag j = round(r / 2a_D) with r the in-plane distance (minimum
    image in every periodic in-plane direction; |Δx| in 2D), r in units of the mean
    diameter. Vertical pairs: r <= tol·a_D, lag k = round(|Δ along the axis| / h).

    Parameters
    ----------
    x, y : (n,) float
        Positions of the included discs (2D), or their in-plane coordinates (3D).
    z : (n,) float, optional
        The coordinate along the axis of the included spheres (3D packings).
    values : (n,) float, or dict of them
        The quantity (F or q) at those discs; NaN entries are left out (a disc with no
        q). A dict {name: values} computes several quantities from one pair search and
        returns a dict of tables.
    box_x, box_y : float, optional
        Periodic lengths of the in-plane directions (``box_y`` only with ``z``).
    a_D, layer_spacing : float
        Mean radius and mean layer spacing h (same length units as x, y).
    j_max, k_max : int
        Largest in-plane lag (units 2a_D) and vertical lag (units h). j_max is capped so
        that the window stays within half the smallest periodic length.
    tol : float
        Tolerance in units of a_D (0.10).

    Returns
    -------
    DataFrame (or dict of them)
        Rows (k=0, j=0..j_max) then (k=1..k_max, j=0): ``k``, ``j``, ``C``, ``pairs``
        (the (0, 0) row counts the self pairs).
    """
    x = as_array("x", x, shape=(None,))
    y = as_array("y", y, shape=x.shape)
    if z is None:
        if box_y is not None:
            raise ValueError("box_y: y is the axis of a 2D packing and cannot be periodic; "
                             "pass z= (the axis coordinate) for a 3D packing")
        plane, height, boxes = x[:, None], y, (box_x,)
    else:
        z = as_array("z", z, shape=x.shape)
        plane, height, boxes = np.column_stack([x, y]), z, (box_x, box_y)
    single = not isinstance(values, dict)
    fields = {"value": values} if single else values
    fields = {k: as_array(f"values[{k!r}]", v, shape=x.shape, finite=False)
              for k, v in fields.items()}
    for k, v in fields.items():
        if np.isinf(v).any():
            raise ValueError(f"values[{k!r}]: infinite values")
    a_D = as_positive("a_D", a_D)
    h = as_positive("layer_spacing", layer_spacing)
    tol = as_positive("tol", tol)
    j_max = as_int("j_max", j_max, minimum=0)
    k_max = as_int("k_max", k_max, minimum=0)
    periodic = [b for b in boxes if b is not None]
    if periodic:
        j_cap = int(np.floor((min(periodic) / 2) / (2 * a_D) - 0.5))
        if j_cap < j_max:
            log.info("j_max capped from %d to %d by the periodic width", j_max, max(j_cap, 0))
            j_max = max(j_cap, 0)
    searches = []
    for direction in ("in_plane", "vertical"):
        if direction == "in_plane":
            wx, wy, unit, lmax = (j_max + 0.5) * 2 * a_D, tol * a_D, 2 * a_D, j_max
        else:
            wx, wy, unit, lmax = tol * a_D, (k_max + 0.5) * h, h, k_max
        pairs, r, dy = _pairs(plane, height, boxes, wx, wy)
        off = r if direction == "in_plane" else np.abs(dy)
        lag = np.rint(off / unit).astype(np.int64)
        ok = lag <= lmax
        searches.append((direction, pairs[ok], lag[ok], lmax))
    out = {}
    for name, v in fields.items():
        good = np.isfinite(v)
        d = np.where(good, v - (v[good].mean() if good.any() else 0.0), 0.0)
        var = float(np.mean(d[good] ** 2)) if good.any() else np.nan
        rows = []
        for direction, pairs, lag, lmax in searches:
            both = good[pairs[:, 0]] & good[pairs[:, 1]]
            p, lg = pairs[both], lag[both]
            s = np.bincount(lg, weights=d[p[:, 0]] * d[p[:, 1]], minlength=lmax + 1)[: lmax + 1]
            c = np.bincount(lg, minlength=lmax + 1)[: lmax + 1].astype(float)
            s[0] += float(np.sum(d * d))
            c[0] += int(good.sum())
            with np.errstate(invalid="ignore", divide="ignore"):
                C = np.where(c > 0, s / np.where(c > 0, c, 1) / var, np.nan)
            for L in range(lmax + 1):
                if direction == "vertical" and L == 0:
                    continue  # the (0, 0) entry is the in-plane one (same self pairs)
                k, j = (0, L) if direction == "in_plane" else (L, 0)
                rows.append((k, j, C[L], int(c[L])))
        out[name] = pd.DataFrame(rows, columns=["k", "j", "C", "pairs"])
    return out["value"] if single else out


def bottom_K1(x, f, *, y=None, box_x=None, box_y=None, a_D, dr: float = 0.5,
              r_max: float = 20.0) -> pd.DataFrame:
    """Mueth's K1(r) of the discs on the bottom wall (module docstring).

    Parameters
    ----------
    x : (n,) float
        x of the discs touching the bottom wall (their heights are all about the same;
        the distance used is the minimum-image |Δx|).
    y : (n,) float, optional
        Their y, for the spheres on the bottom plane of a 3D packing (axis z): r is
        then the in-plane distance, minimum image in x and y.
    box_x, box_y : float, optional
        Periodic lengths in x (and y, 3D only).
    f : (n,) float
        Force each exerts on the wall (any units; divided by its mean here).
    a_D : float
        Length unit; ``dr`` and ``r_max`` are in units of a_D.

    Returns
    -------
    DataFrame
        One row per bin of width ``dr`` from 0 to ``r_max`` (at most half a periodic
        length), every bin present: ``r_left``, ``r_right``, ``r`` (bin centre, a_D),
        ``K1``, ``pairs``. A bin without a pair (and every bin when fewer than two discs
        touch the wall or their mean force is not positive) is an explicit row with
        ``pairs`` = 0 and ``K1`` = NaN, never a missing row or a 0.
    """
    x = as_array("x", x, shape=(None,))
    f = as_array("f", f, shape=x.shape)
    if y is None:
        if box_y is not None:
            raise ValueError("box_y: needs y= (the spheres' y on the bottom plane)")
        plane, boxes = x[:, None], (box_x,)
    else:
        plane, boxes = np.column_stack([x, as_array("y", y, shape=x.shape)]), (box_x, box_y)
    a_D = as_positive("a_D", a_D)
    dr = as_positive("dr", dr)
    r_max = as_positive("r_max", r_max)
    for b in boxes:
        if b is not None:
            r_max = min(r_max, b / 2 / a_D)
    edges = np.arange(0.0, r_max + 1e-12, dr)
    if edges.size < 2:
        edges = np.array([0.0, r_max])
    nb = edges.size - 1
    s = np.zeros(nb)
    c = np.zeros(nb)
    if x.size >= 2 and f.mean() > 0:
        fn = f / f.mean()
        pairs, dist, _ = _pairs(plane, np.zeros_like(x), boxes, edges[-1] * a_D, 1.0)
        r = dist / a_D
        b = np.searchsorted(edges, r, side="right") - 1
        ok = (b >= 0) & (b < nb)
        s = np.bincount(b[ok], weights=fn[pairs[ok, 0]] * fn[pairs[ok, 1]], minlength=nb)
        c = np.bincount(b[ok], minlength=nb).astype(float)
    with np.errstate(invalid="ignore", divide="ignore"):
        K1 = np.where(c > 0, s / np.where(c > 0, c, 1), np.nan)
    return pd.DataFrame({"r_left": edges[:-1], "r_right": edges[1:],
                         "r": 0.5 * (edges[:-1] + edges[1:]), "K1": K1, "pairs": c.astype(int)})

"""Contact-network statistics of disc and sphere packings (paper Secs. III.B, IV.B and V).

Everything here takes a packing :class:`~gnet.ForceNetwork` as built by
:func:`gnet.network.packing_network` (discs 0..N−1, bottom wall N, top wall N+1;
``scalar=False``), whether it came from ``gnet.md`` or from a file (:mod:`gnet.io`),
in 2D (discs) or 3D (spheres): the dimension d, the compression axis ẑ (y in 2D, z in
3D, pointing down) and the periodic lengths are the network's; "disc" below means a
particle of either kind, "vertical" along the axis and "in-plane" normal to it.
Lengths are reported in units of the packing's mean disc radius a_D (its own mean
radius, whatever the file's units), so that packings from different sources compare.

Definitions and the choices where the paper is silent
-----------------------------------------------------
* **F and q** are :func:`gnet.analysis.forces.node_F_q`: F = Σ f·|n·ẑ| over contacts
  with neighbours above, wall contacts included; q = share of the downward vertical
  force going to neighbours below-left (minimum-image x), a wall contact (vertical)
  counting half left, half right. A disc that sends nothing down has q = NaN and is
  left out of P̃(q). A disc with neighbours below only on its right has q = 0 (the
  paper's "discs with no bottom left neighbours" in its leftmost P̃(q) bin). **q_c**
  (:func:`gnet.analysis.forces.lower_shares`) is the share of each lower contact, in any
  d; ``histogram_qc`` is P̃(q_c) over the lower contacts of the included discs.
* **Force-bearing contact**: fn > ``force_tol`` × the mean positive fn (default
  force_tol = 0, i.e. fn > 0).
* **Rattlers** (:func:`find_rattlers`): found iteratively. A disc with fewer than
  ``min_contacts`` force-bearing contacts cannot be in stable equilibrium; it is a
  rattler, its contacts no longer count for its neighbours, and the search repeats
  until nothing changes. Walls are never rattlers. The rule fits the packing
  (:func:`rattler_rule`): d + 1 contacts for frictionless particles (3 discs, 4
  spheres: normal forces alone must balance), 2 with static friction (two contacts with
  tangential forces can hold a particle), d on a free surface; frictionless unless the packing's metadata (``friction`` or ``mu``) or
  the user says otherwise. gnet's own MD packings are frictionless at rest (their
  friction is kinetic: it vanishes with the sliding velocity), so they use 3. F and q are computed on the network
  *as given* (the file's forces), rattlers are only excluded from the statistics and
  from the normalization (``keep_rattlers=True`` keeps them in the samples).
* **Normalization**: F̄ = 1 per packing, the mean over the load-bearing (non-rattler)
  discs.
* **Contacts**: N_C counts force-bearing contacts, disc–disc plus disc–wall (columns
  ``N_C_discs`` and ``N_C_walls`` split it). Z = (2 N_C_discs + N_C_walls)/N over all
  discs; ``Z_nr`` the same over the non-rattlers with the contacts among them.
* **δR and δS_MD** (paper Eqs. "md_deviation" and δS_MD): means of |δr|/(a_i+a_j) and
  of its square over the force-bearing **disc–disc** contacts (the paper's sums run over
  "pairs of discs"; a wall, a disc of infinite radius, would contribute 0). |δr| is the
  file's overlap, or a_i + a_j − |r_ij| from the geometry when the file has none.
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
* **Ensembles**: a statistic of several packings is the mean of the per-packing values,
  its error the standard error over packings (NaN for one packing).
* **K1(r)** (Mueth et al.; paper Eq. for K_1): over the N_B discs touching the bottom
  wall, f_i the force disc i exerts on the wall divided by the mean over the N_B discs;
  K1(r) = Σ_{i<j, r_ij in bin} f_i f_j / #pairs in the bin, r_ij the minimum-image
  distance in units of a_D, bins of width ``dr`` = 0.5 a_D.
"""

from __future__ import annotations

import logging

import numpy as np
import pandas as pd
from scipy.spatial import cKDTree

from gnet import laplacian
from gnet._validate import as_array, as_int, as_positive
from gnet.analysis.forces import lower_shares, node_F_q
from gnet.network import ForceNetwork, NodeKind, packing_network

log = logging.getLogger(__name__)

__all__ = ["FRICTION", "bottom_K1", "combine", "contact_overlap", "contact_summary",
           "find_rattlers", "fit_contacts", "force_bearing", "layer_spacing", "mean_radius",
           "packing_particles", "packing_tables", "pair_correlation", "rattler_rule",
           "scalar_model", "triangular_packing"]

WALLS = (int(NodeKind.TOP_WALL), int(NodeKind.BOTTOM_WALL))
#: In-plane / vertical tolerance of the pair-binned correlations, in units of a_D.
TOLERANCE = 0.10
#: Accepted values of ``friction`` (:func:`rattler_rule`).
FRICTION = ("auto", "yes", "no")


# ---------------------------------------------------------------------- basics
def _check_packing(net) -> np.ndarray:
    """Validate a packing network; return the bool mask of disc nodes."""
    if not isinstance(net, ForceNetwork):
        raise ValueError(f"net: expected a packing ForceNetwork, got {type(net).__name__}")
    if net.radius is None:
        raise ValueError("net: the network has no radii; build packings with "
                         "gnet.network.packing_network or read them with gnet.io.read_packing")
    if net.scalar:
        raise ValueError("net: this is a scalar network; packing statistics need the vector "
                         "contact network (scalar=False)")
    disc = ~np.isin(net.kind, WALLS)
    if not disc.any():
        raise ValueError("net: the packing has no discs")
    return disc


def mean_radius(net: ForceNetwork) -> float:
    """a_D: the mean radius of the discs of a packing (the length unit of the statistics)."""
    disc = _check_packing(net)
    return float(net.radius[disc].mean())


def contact_overlap(net: ForceNetwork) -> np.ndarray:
    """|δr| of every contact, shape (E,): ``net.overlap`` when the network has it (a
    negative entry is a ValueError, not taken as |δr|: that would inflate δR), else
    a_i + a_j − |r_ij| (minimum image; for a wall contact, a_i − distance to the wall),
    clipped at 0."""
    if net.overlap is not None:
        ov = np.asarray(net.overlap, dtype=float)
        bad = np.flatnonzero(ov < 0)
        if bad.size:
            raise ValueError(f"net.overlap: contact {int(bad[0])} has overlap {float(ov[bad[0]])!r} "
                             f"< 0 ({bad.size} in all); overlaps are >= 0, positive where the "
                             "surfaces interpenetrate (gnet.io readers check the sign against "
                             "the geometry)")
        return ov
    d = net.branch()
    r = net.radius
    ri = np.where(np.isfinite(r[net.i]), r[net.i], 0.0)
    rj = np.where(np.isfinite(r[net.j]), r[net.j], 0.0)
    return np.maximum(ri + rj - np.hypot.reduce(d, axis=1), 0.0)


def force_bearing(net: ForceNetwork, force_tol: float = 0.0) -> np.ndarray:
    """Bool (E,): contacts with fn > force_tol × mean positive fn."""
    if not (np.isfinite(force_tol) and force_tol >= 0):
        raise ValueError(f"force_tol: expected a finite number >= 0, got {force_tol!r}")
    f = net.force
    pos = f[f > 0]
    thr = force_tol * float(pos.mean()) if pos.size else 0.0
    return f > thr


def find_rattlers(net: ForceNetwork, *, min_contacts: int = 3, force_tol: float = 0.0):
    """Rattlers of a packing, found iteratively.

    Returns
    -------
    rattler : (N_nodes,) bool
        True for discs with fewer than ``min_contacts`` force-bearing contacts with
        non-rattlers (walls count, and are never rattlers).
    sweeps : int
        Number of passes until nothing changed.
    """
    removed, sweeps = _removal_pass(net, min_contacts, force_tol)
    return removed > 0, sweeps


def _removal_pass(net, min_contacts, force_tol):
    """``(pass, sweeps)``: for every node the 1-based pass of :func:`find_rattlers` that
    removed it (0: not a rattler), and the number of passes."""
    disc = _check_packing(net)
    min_contacts = as_int("min_contacts", min_contacts, minimum=1)
    fb = force_bearing(net, force_tol)
    i, j = net.i[fb], net.j[fb]
    n = net.n_nodes
    removed = np.zeros(n, np.int64)
    sweeps = 0
    while True:
        sweeps += 1
        alive = removed == 0
        live = alive[i] & alive[j]
        deg = np.bincount(i[live], minlength=n) + np.bincount(j[live], minlength=n)
        new = disc & alive & (deg < min_contacts)
        if not new.any():
            return removed, sweeps
        removed[new] = sweeps


def _free_surface(net: ForceNetwork) -> bool:
    """True when no top wall carries a force: the packing is held by gravity alone."""
    if net.kind is None or net.force is None:
        return False
    top = np.flatnonzero(net.kind == NodeKind.TOP_WALL)
    if top.size == 0:
        return True
    on_top = np.isin(net.i, top) | np.isin(net.j, top)
    return not bool((net.force[on_top] > 0).any())


def rattler_rule(net: ForceNetwork, *, friction: str = "auto",
                 min_contacts: int | None = None) -> tuple[int, str]:
    """The rattler rule that fits a packing: ``(min_contacts, why)``.

    Parameters
    ----------
    net : ForceNetwork
        A packing (its ``meta`` is read when ``friction="auto"``).
    friction : {"auto", "yes", "no"}
        "no": frictionless particles, d + 1 force-bearing contacts (3 for discs, 4 for
        spheres: normal forces alone must balance a particle and its weight, d = net.dim);
        "yes": frictional particles, 2 contacts (tangential forces let two contacts hold
        a particle, in 2D and 3D). "auto": frictional when
        ``net.meta`` says so, with a ``friction`` entry (bool) or a ``mu`` entry (a
        friction coefficient > 0), which a reader sets when the format records it; else
        frictionless (gnet's own MD packings: their ``params.mu`` is kinetic friction,
        which vanishes at rest). A frictionless packing with a free surface (no top wall,
        or one that carries no force: a packing settled under gravity) gets d (2 discs,
        3 spheres), since the weight is one more force on each particle.
    min_contacts : int, optional
        Set the number directly (>= 1); overrides ``friction``.

    Returns
    -------
    (int, str)
        The number and a sentence saying which rule and why (``packings.csv`` column
        ``rattler_rule``).
    """
    if friction not in FRICTION:
        raise ValueError(f"friction: expected one of {FRICTION}, got {friction!r}")
    free = net.dim + 1
    nofric = f"frictionless, d+1 = {free} force-bearing contacts"
    if min_contacts is not None:
        n = as_int("min_contacts", min_contacts, minimum=1)
        return n, f"{n} force-bearing contacts: set by the user (min_contacts)"
    if friction == "yes":
        return 2, "frictional, 2 force-bearing contacts: friction set by the user"
    if friction == "no":
        return free, f"{nofric}: set by the user"
    n, why = _rule_from_meta(net.meta, net.dim)
    if n == free and _free_surface(net):
        what = "disc" if net.dim == 2 else "sphere"
        nth = "third" if net.dim == 2 else "fourth"
        return net.dim, (f"a free surface (no force on a top wall): the weight is a {nth} force "
                         f"on every {what}, so {net.dim} force-bearing contacts can hold one "
                         f"(friction not recorded); --friction no forces d+1 = {free}")
    return n, why


def _rule_from_meta(meta, dim: int) -> tuple[int, str]:
    """The rule stated by a packing's metadata (:func:`rattler_rule`, friction='auto'), for
    a ``dim``-dimensional packing."""
    free = dim + 1
    nofric = f"frictionless, d+1 = {free} force-bearing contacts"
    if "friction" in meta:
        v = meta["friction"]
        if not isinstance(v, (bool, np.bool_)):
            raise ValueError(f"net.meta['friction']: expected True or False, got {v!r}; pass "
                             "friction='yes' or 'no' (CLI --friction) instead of 'auto'")
        if v:
            return 2, "frictional, 2 force-bearing contacts: meta['friction'] is true"
        return free, f"{nofric}: meta['friction'] is false"
    if "mu" in meta:
        v = meta["mu"]
        ok = isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, bool)
        if not ok or not (np.isfinite(v) and v >= 0):
            raise ValueError(f"net.meta['mu']: expected a friction coefficient >= 0, got "
                             f"{v!r}; pass friction='yes' or 'no' (CLI --friction) instead")
        if v > 0:
            return 2, f"frictional, 2 force-bearing contacts: meta['mu'] = {float(v):g} > 0"
        return free, f"{nofric}: meta['mu'] = 0"
    params = meta.get("params")
    if (isinstance(params, dict) and "mu" in params) or meta.get("source") == "gnet.md":
        return free, (f"{nofric}: gnet MD friction "
                      "(params.mu) is kinetic and vanishes at rest")
    return free, (f"{nofric}: assumed, the packing's "
                  "metadata has no friction or mu (use friction='yes' / --friction yes for "
                  "frictional discs)")


def _top_wall_free(net: ForceNetwork, fb: np.ndarray) -> bool:
    """True when the packing has no force-bearing contact with its top wall (a free
    surface on top)."""
    top = np.flatnonzero(net.kind == NodeKind.TOP_WALL)
    if not top.size:
        return True
    return not (fb & ((net.i == top[0]) | (net.j == top[0]))).any()


def _rattler_hint(net, min_contacts, force_tol) -> str:
    """What a user can do when the rattler rule removes (nearly) every disc."""
    hint = ""
    if _top_wall_free(net, force_bearing(net, force_tol)):
        hint += ("; the packing has no force-bearing contact with the top wall (a free "
                 "surface on top)")
        removed, _ = _removal_pass(net, min_contacts, force_tol)
        disc = np.flatnonzero(~np.isin(net.kind, WALLS))
        if removed[disc[np.argmin(net.pos[disc, net.axis])]] == 1 and removed.max() > 1:
            hint += (", where the removal started: the topmost disc went in the first pass, "
                     "and each pass left the discs below it short of contacts in turn")
    if min_contacts > 2:
        hint += "; for frictional packings use --friction yes or --min-contacts 2"
    return hint


def layer_spacing(net: ForceNetwork) -> float:
    """Mean layer spacing h = V / (N · (2a_D)^(d−1)) (module docstring), in the network's
    units: V the volume between the walls (2D: an area), the spacing layers would have
    if the N particles formed square layers of pitch 2a_D (rows in 2D)."""
    disc = _check_packing(net)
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


# ---------------------------------------------------------------------- per disc
def packing_particles(net: ForceNetwork, *, min_contacts: int = 3,
                      force_tol: float = 0.0) -> pd.DataFrame:
    """Per-disc table of a packing: the paper's F and q and the contact state.

    Columns: ``node``, ``x``, ``y`` (``z`` in 3D), ``radius`` (file units), ``F`` (force
    along the axis from above, normalized so that F̄ = 1 over the non-rattler discs),
    ``q`` (the x-split, :mod:`gnet.analysis.forces`), ``Z`` (number
    of force-bearing contacts), ``rattler`` (bool), ``F_wall`` (force the disc exerts
    on the bottom wall, un-normalized; 0 if it does not touch it); with ``id`` after
    ``node`` when the network has ids (the particle id as the file names it).
    ``attrs``: ``a_D``, ``F_scale`` (the mean raw F used to normalize), ``sweeps``.
    """
    disc = _check_packing(net)
    rattler, sweeps = find_rattlers(net, min_contacts=min_contacts, force_tol=force_tol)
    F, q, _ = node_F_q(net)
    load = disc & ~rattler
    if not load.any():
        raise ValueError(f"net: after iteratively removing discs with fewer than {min_contacts} "
                         f"force-bearing contacts, none is left: {int(disc.sum())} discs removed "
                         f"in {sweeps - 1} pass{'es' if sweeps != 2 else ''}"
                         + _rattler_hint(net, min_contacts, force_tol))
    scale = float(F[load].mean())
    if not (np.isfinite(scale) and scale > 0):
        raise ValueError(f"net: the mean vertical force of the load-bearing discs is {scale!r}; "
                         "cannot normalize to F̄ = 1 (are the forces all zero?)")
    fb = force_bearing(net, force_tol)
    n = net.n_nodes
    Z = np.bincount(net.i[fb], minlength=n) + np.bincount(net.j[fb], minlength=n)
    bottom = np.flatnonzero(net.kind == NodeKind.BOTTOM_WALL)
    F_wall = np.zeros(n)
    if bottom.size:
        b = int(bottom[0])
        at_i, at_j = net.j == b, net.i == b
        F_wall += np.bincount(net.i[at_i], weights=net.force[at_i], minlength=n)
        F_wall += np.bincount(net.j[at_j], weights=net.force[at_j], minlength=n)
    idx = np.flatnonzero(disc)
    cols = {"node": idx}
    cols.update({c: net.pos[idx, k] for k, c in enumerate("xyz"[: net.dim])})
    cols.update({"radius": net.radius[idx], "F": F[idx] / scale, "q": q[idx], "Z": Z[idx],
                 "rattler": rattler[idx], "F_wall": F_wall[idx]})
    df = pd.DataFrame(cols)
    if net.id is not None:
        df.insert(1, "id", net.id[idx])
    df.attrs.update(a_D=float(net.radius[idx].mean()), F_scale=scale, sweeps=sweeps)
    return df


# ---------------------------------------------------------------------- per packing
def contact_summary(net: ForceNetwork, *, min_contacts: int = 3,
                    force_tol: float = 0.0) -> dict:
    """Contact numbers and deformations of one packing (module docstring).

    Keys: ``N`` (discs), ``N_C``, ``N_C_discs``, ``N_C_walls``, ``Z``, ``Z_nr``,
    ``rattlers``, ``rattler_fraction``, ``dR``, ``dS_MD``, ``a_D``, ``layer_spacing``
    (in a_D), ``overlap_source`` ("file" or "geometry"), ``wall_contacts`` (listed
    contacts with a wall, force-bearing or not).
    """
    disc = _check_packing(net)
    rattler, _ = find_rattlers(net, min_contacts=min_contacts, force_tol=force_tol)
    fb = force_bearing(net, force_tol)
    wall_e = ~disc[net.i] | ~disc[net.j]
    dd = fb & ~wall_e
    dw = fb & wall_e
    n = int(disc.sum())
    live = ~rattler[net.i] & ~rattler[net.j]
    n_nr = n - int(rattler.sum())
    ov = contact_overlap(net)
    rel = ov[dd] / (net.radius[net.i[dd]] + net.radius[net.j[dd]])
    a = float(net.radius[disc].mean())
    return {
        "N": n, "N_C": int(fb.sum()), "N_C_discs": int(dd.sum()), "N_C_walls": int(dw.sum()),
        "Z": (2 * int(dd.sum()) + int(dw.sum())) / n,
        "Z_nr": ((2 * int((dd & live).sum()) + int((dw & live).sum())) / n_nr) if n_nr else np.nan,
        "rattlers": int(rattler.sum()), "rattler_fraction": float(rattler.sum()) / n,
        "dR": float(rel.mean()) if rel.size else np.nan,
        "dS_MD": float((rel ** 2).mean()) if rel.size else np.nan,
        "a_D": a, "layer_spacing": layer_spacing(net) / a,
        "overlap_source": "file" if net.overlap is not None else "geometry",
        "wall_contacts": int(wall_e.sum()),
    }


# ---------------------------------------------------------------------- correlations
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
        ``r_left``, ``r_right``, ``r`` (bin centre, a_D), ``K1``, ``pairs``.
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


# ---------------------------------------------------------------------- scalar model
def scalar_model(net: ForceNetwork, *, min_contacts: int = 3, force_tol: float = 0.0,
                 method: str = "auto") -> ForceNetwork:
    """The paper's scalar model solved on a packing's contact graph.

    Every force-bearing contact between non-rattlers (walls included) becomes a scalar
    spring of stiffness k·(n·ẑ)², its contact stiffness (``net.stiffness``, 1 when the
    file has none) projected on the compression axis ẑ (y in 2D, z in 3D): a displacement
    difference Δu along the axis stretches the contact by Δu·|n·ẑ| and its force has the
    axial component k·Δu·(n·ẑ)². The same in any dimension. Exactly horizontal contacts
    ((n·ẑ)² < 1e-12) carry nothing and are dropped. The top wall is
    fixed at displacement 1 and the bottom wall at 0 (edges stored upper end first,
    :meth:`ForceNetwork.oriented_down`), then :func:`gnet.laplacian.solve` with
    ``on_floating="exclude"``: discs left without a path to a wall get NaN displacement
    and no force (listed in ``meta["floating"]``).

    Returns
    -------
    ForceNetwork
        ``scalar=True``, same nodes as ``net``, the kept edges with the scalar forces;
        ``meta["scalar_model"]`` records the edge counts.
    """
    _check_packing(net)
    rattler, _ = find_rattlers(net, min_contacts=min_contacts, force_tol=force_tol)
    top = np.flatnonzero(net.kind == NodeKind.TOP_WALL)
    bot = np.flatnonzero(net.kind == NodeKind.BOTTOM_WALL)
    fb = force_bearing(net, force_tol)
    keep = fb & ~rattler[net.i] & ~rattler[net.j]
    if not top.size or not bot.size:
        raise ValueError("net: the scalar model needs a top and a bottom wall to fix")
    touches = np.zeros(net.n_nodes, bool)
    touches[net.i[keep]] = True
    touches[net.j[keep]] = True
    if not (touches[top[0]] and touches[bot[0]]):
        raise ValueError("net: the scalar model needs force-bearing contacts with both walls "
                         "(this packing has none with the top or the bottom wall)")
    d = net.branch()
    length = np.hypot.reduce(d, axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        ny2 = np.where(length > 0, (d[:, net.axis] / length) ** 2, 0.0)
    keep &= ny2 >= 1e-12
    sub = ForceNetwork(pos=net.pos, i=net.i[keep], j=net.j[keep],
                       stiffness=net.stiffness[keep] * ny2[keep], kind=net.kind,
                       radius=net.radius, box_x=net.box_x, box_y=net.box_y, box_z=net.box_z,
                       axis=net.axis, scalar=True,
                       meta=dict(net.meta, scalar_model={"edges": int(keep.sum()),
                                                         "dropped": int((~keep).sum())}))
    sub = sub.oriented_down()
    fixed = {int(top[0]): 1.0, int(bot[0]): 0.0}
    if sub.dim == 2:
        return laplacian.solve(sub, fixed, method=method, on_floating="exclude")
    # the solver's fill-reducing (nested-dissection) ordering reads 2D positions only; the
    # solution does not depend on them: it is solved on the (first in-plane direction,
    # axis) projection of the same graph and given back its 3D geometry
    a0 = sub.plane_axes[0]
    view = sub.replace(pos=sub.pos[:, [a0, sub.axis]], box_x=float(sub.box[a0])
                       if np.isfinite(sub.box[a0]) else None, box_y=None, box_z=None, axis=1)
    solved = laplacian.solve(view, fixed, method=method, on_floating="exclude")
    return solved.replace(pos=sub.pos, box_x=sub.box_x, box_y=sub.box_y, box_z=sub.box_z,
                          axis=sub.axis)


# ---------------------------------------------------------------------- ensemble tables
def _mean_err(values: np.ndarray) -> tuple[float, float]:
    v = values[np.isfinite(values)]
    if v.size == 0:
        return np.nan, np.nan
    if v.size == 1:
        return float(v[0]), np.nan
    return float(v.mean()), float(v.std(ddof=1) / np.sqrt(v.size))


def combine(frames: list[pd.DataFrame], keys: list[str], value: str) -> pd.DataFrame:
    """Mean and standard error over packings of per-packing tables with identical ``keys``
    rows: columns ``keys``, ``value``, ``value_err``, ``pairs`` (summed), ``realizations``."""
    stacked = pd.concat([f.assign(_p=p) for p, f in enumerate(frames)], ignore_index=True)
    rows = []
    for key, g in stacked.groupby(keys, sort=False):
        m, e = _mean_err(g[value].to_numpy(float))
        rows.append((*(key if isinstance(key, tuple) else (key,)), m, e, int(g["pairs"].sum()),
                     int(np.isfinite(g[value].to_numpy(float)).sum())))
    return pd.DataFrame(rows, columns=[*keys, value, f"{value}_err", "pairs", "realizations"])


def fit_contacts(pressure_ratio, n_contacts, n_contacts_err=None) -> pd.DataFrame:
    """Fit N_C = N0 + a (Π/Π0)^b across a pressure series (paper Fig. "md_contacts").

    ``scipy.optimize.curve_fit`` of the three parameters (weights 1/σ when errors are
    given and positive, else unweighted with errors scaled by the residuals), started
    at N0 = min N_C, b = 0.5 and a from the largest pressure. Needs at least 4 distinct
    pressures. Rows ``N0``, ``a``, ``b``: columns ``model``, ``group``, ``quantity``,
    ``parameter``, ``value``, ``error``, ``xmin``, ``xmax``, ``method``.
    """
    from scipy.optimize import curve_fit

    x = as_array("pressure_ratio", pressure_ratio, shape=(None,), positive=True)
    y = as_array("n_contacts", n_contacts, shape=x.shape)
    sigma = None
    if n_contacts_err is not None:
        e = as_array("n_contacts_err", n_contacts_err, shape=x.shape, finite=False)
        if np.all(np.isfinite(e) & (e > 0)):
            sigma = e
    if np.unique(x).size < 4:
        raise ValueError(f"pressure_ratio: the fit N_C = N0 + a (Pi/Pi0)^b needs at least 4 "
                         f"distinct pressures, got {np.unique(x).size}")

    def model(p, n0, a, b):
        return n0 + a * p ** b

    b0 = 0.5
    a0 = (y.max() - y.min()) / max(x.max() ** b0, 1e-12)
    try:
        popt, pcov = curve_fit(model, x, y, p0=(y.min(), a0 if a0 > 0 else 1.0, b0),
                               sigma=sigma, absolute_sigma=sigma is not None, maxfev=20000)
    except (RuntimeError, ValueError) as exc:
        raise ValueError(f"fit_contacts: the fit did not converge ({exc})") from None
    err = np.sqrt(np.diag(pcov)) if np.all(np.isfinite(pcov)) else np.full(3, np.nan)
    method = "curve_fit" + (", weights 1/N_C_err" if sigma is not None else ", unweighted")
    return pd.DataFrame({
        "model": "N_C = N0 + a (Pi/Pi0)^b", "group": "all", "quantity": "N_C",
        "parameter": ["N0", "a", "b"], "value": popt, "error": err,
        "xmin": float(x.min()), "xmax": float(x.max()), "method": method,
    })


def _geometry_kw(net: ForceNetwork, part: pd.DataFrame) -> dict:
    """Coordinates and periodic lengths of the particles of ``part`` in the argument
    layout of :func:`pair_correlation`: 2D (x = in-plane, y = axis, box_x) or 3D
    (x, y = the two in-plane directions, z = the axis, box_x, box_y), whatever the
    network's axis."""
    names = "xyz"
    plane = net.plane_axes
    box = [None if not np.isfinite(net.box[k]) else float(net.box[k]) for k in plane]
    if net.dim == 2:
        return {"x": part[names[plane[0]]], "y": part[names[net.axis]], "box_x": box[0]}
    return {"x": part[names[plane[0]]], "y": part[names[plane[1]]],
            "z": part[names[net.axis]], "box_x": box[0], "box_y": box[1]}


def _shares(net: ForceNetwork, nodes: np.ndarray) -> np.ndarray:
    """q_c of the lower contacts of ``nodes`` (:func:`gnet.analysis.forces.lower_shares`)."""
    sh = lower_shares(net)
    return sh["q_c"].to_numpy()[np.isin(sh["node"].to_numpy(), nodes)]


def _packing_record(net, *, keep_rattlers, min_contacts, force_tol, j_max, k_max, tol, dr,
                    r_max, scalar):
    """Everything the tables need from one packing."""
    part = packing_particles(net, min_contacts=min_contacts, force_tol=force_tol)
    summ = contact_summary(net, min_contacts=min_contacts, force_tol=force_tol)
    a = part.attrs["a_D"]
    h = summ["layer_spacing"] * a
    use = part if keep_rattlers else part[~part["rattler"]]
    rec = {"particles": part, "summary": summ}
    corr = pair_correlation(values={"F": use["F"], "q": use["q"]}, **_geometry_kw(net, use),
                            a_D=a, layer_spacing=h, j_max=j_max, k_max=k_max, tol=tol)
    for qty in ("F", "q"):
        rec[f"corr_{qty}"] = corr[qty]
        v = use[qty].to_numpy()
        rec[qty] = v[np.isfinite(v)]
    rec["qc"] = _shares(net, use["node"].to_numpy())
    wall = part[part["F_wall"] > 0]
    geo = _geometry_kw(net, wall)
    plane = {"box_x": geo["box_x"]} if net.dim == 2 else {
        "y": geo["y"], "box_x": geo["box_x"], "box_y": geo["box_y"]}
    rec["K1"] = bottom_K1(geo["x"], wall["F_wall"], **plane, a_D=a, dr=dr, r_max=r_max)
    if scalar:
        sm = scalar_model(net, min_contacts=min_contacts, force_tol=force_tol)
        F, q, _ = node_F_q(sm)
        idx = use["node"].to_numpy()
        Fs, qs = F[idx], q[idx]
        ok = np.isfinite(sm.displacement[idx])
        scale = float(Fs[ok].mean())
        Fs = Fs / scale
        Fs, qs = np.where(ok, Fs, np.nan), np.where(ok, qs, np.nan)
        corr = pair_correlation(values={"F": Fs, "q": qs}, **_geometry_kw(net, use), a_D=a,
                                layer_spacing=h, j_max=j_max, k_max=k_max, tol=tol)
        rec["scalar"] = {"F": Fs[np.isfinite(Fs)], "q": qs[np.isfinite(qs)],
                         "qc": _shares(sm, idx[ok]), "corr_F": corr["F"], "corr_q": corr["q"]}
        rec["scalar"]["tensile"] = int((sm.force < 0).sum())
    return rec


DEFAULT_BIN_WIDTH = {"F": 0.1, "q": 0.05}


#: Histogram range limits of q: q outside [0, 1] needs tensile forces (scalar model) and
#: can be arbitrarily large where the downward force nearly cancels; such samples are
#: counted in ``attrs["outside"]`` of the histogram.
Q_RANGE = (-1.0, 2.0)


def _bins(samples, width, qty):
    """Bin edges at multiples of ``width`` covering the pooled samples (q: within Q_RANGE)."""
    pooled = np.concatenate([s for s in samples if s.size]) if samples else np.zeros(0)
    if pooled.size == 0:
        raise ValueError(f"no {qty} samples to histogram (every disc excluded?)")
    lo, hi = min(0.0, float(pooled.min())), max(1.0, float(pooled.max()))
    if qty == "q":
        lo, hi = max(lo, Q_RANGE[0]), min(hi, Q_RANGE[1])
    a = np.floor(lo / width) * width
    b = np.ceil(hi / width) * width
    return np.arange(round((b - a) / width) + 1) * width + a


def packing_tables(nets, *, pressures=None, keep_rattlers=False, friction="auto",
                   min_contacts=None, force_tol=0.0, j_max=10, k_max=10, tol=TOLERANCE, dr=0.5, r_max=20.0,
                   bin_width_F=DEFAULT_BIN_WIDTH["F"], bin_width_q=DEFAULT_BIN_WIDTH["q"],
                   scalar=False, mechanics=False, labels=None) -> dict[str, pd.DataFrame]:
    """Every table of ``gnet analyze`` for a list of packings.

    Parameters
    ----------
    nets : ForceNetwork or sequence of them
        Packings (an ensemble, or a pressure series).
    pressures : sequence of float, optional
        Π/Π0 of every packing (or None entries). Packings with the same value form one
        ensemble; the tables then have a ``Pi`` column, and with at least 4 distinct
        pressures ``fits`` gets the N_C = N0 + a(Π/Π0)^b fit. Without pressures all
        packings form one ensemble.
    keep_rattlers : bool
        Keep rattlers in the samples (they are always excluded from F̄).
    friction, min_contacts : the rattler rule of every packing, :func:`rattler_rule`
        (default: from each packing's metadata, frictionless without it).
    force_tol : see :func:`find_rattlers`.
    j_max, k_max, tol : see :func:`pair_correlation`.
    dr, r_max : see :func:`bottom_K1`.
    bin_width_F, bin_width_q : histogram bin widths (bins start at multiples of them).
    scalar : bool
        Also solve :func:`scalar_model` on each packing and add the tables
        ``histogram_F_scalar``, ``histogram_q_scalar``, ``histogram_qc_scalar``,
        ``correlation_F_scalar``, ``correlation_q_scalar``.
    mechanics : bool
        Also the mechanics of :mod:`gnet.analysis.mechanics` on every packing (normal
        forces only): per particle the Love–Weber stress (``s_xx``, ``s_xy``, ``s_yy``, …,
        ``s_pressure``, ``s_shear``, ``s_1``) and its force chain (``chain``, −1 for
        none) in ``particles``; per packing the average stress (``stress_xx`` …,
        ``stress_pressure``, ``stress_deviator``, ``wall_stress``; NaN without a
        periodic width and two walls), the fabric (``fabric_xx`` …,
        ``fabric_anisotropy``) and the chains (``chains``, ``chain_fraction``,
        ``chain_load_fraction``) in ``packings``; and the table ``chains`` (one row per
        chain: ``packing``, ``chain``, ``length``, ``load``, ``load_fraction``).
    labels : sequence of str, optional
        Name of every packing (the ``packing`` column); default 0, 1, ...

    Returns
    -------
    dict of DataFrame
        ``particles`` (per disc, with ``packing``), ``packings`` (one row per packing:
        contact numbers, δR, δS_MD, pressure, the rattler rule ``min_contacts`` and
        ``rattler_rule``, and what the reader did: ``negative_contacts`` and
        ``negative_force_share`` (tensile rows and their share of Σ|fn|,
        ``meta["negative_forces"]``), ``open_pairs_dropped``, ``wall_contacts``,
        ``wall_source`` (``meta["wall_contacts_source"]``, empty when the reader does not
        say); 0 for a network not read from a file), ``tangential`` (whether the network
        carries tangential forces, ``net.ft``), ``histogram_F``, ``histogram_q``
        (:func:`gnet.analysis.histograms.histogram`), ``correlation_F``,
        ``correlation_q`` (``quantity``, ``group``, ``k``, ``j``, ``C``, ``C_err``,
        ``pairs``, ``realizations``), ``histogram_qc`` (P̃(q_c) over the lower contacts of
        the included particles, :func:`gnet.analysis.forces.lower_shares`; quantity
        ``q_c``, bins of ``bin_width_q``), ``K1``, ``fits`` (P(F) gamma and gaussian, P̃(q)
        gaussian per ensemble via :func:`gnet.analysis.tables.lattice_fits`, and the
        N_C fit), and the scalar-model tables when asked.
    """
    from gnet.analysis.histograms import histogram
    from gnet.analysis.tables import lattice_fits

    if isinstance(nets, ForceNetwork):
        nets = [nets]
    nets = list(nets)
    if not nets:
        raise ValueError("nets: no packing given")
    npk = len(nets)
    if labels is None:
        labels = [str(k) for k in range(npk)]
    if len(labels) != npk:
        raise ValueError(f"labels: expected {npk} labels, got {len(labels)}")
    if pressures is None:
        pressures = [None] * npk
    pressures = list(pressures)
    if len(pressures) != npk:
        raise ValueError(f"pressures: expected {npk} values, got {len(pressures)}")
    known = [p for p in pressures if p is not None]
    if known and len(known) != npk:
        raise ValueError("pressures: known for some packings only; give every packing a "
                         "pressure or none")
    for p in known:
        as_positive("pressures", p)
    rules = [rattler_rule(n, friction=friction, min_contacts=min_contacts) for n in nets]
    recs = []
    for lab, n, (mc, why) in zip(labels, nets, rules):
        try:
            recs.append(_packing_record(n, keep_rattlers=keep_rattlers, min_contacts=mc,
                                        force_tol=force_tol, j_max=j_max, k_max=k_max, tol=tol,
                                        dr=dr, r_max=r_max, scalar=scalar))
        except ValueError as exc:
            raise ValueError(f"packing {lab}: {exc}") from None
        summ = recs[-1]["summary"]
        if summ["wall_contacts"] == 0:
            log.warning("packing %s: no contact with a wall (wall source: %s); F and the "
                        "rattlers see no support from the walls: walls the file does not list "
                        "(LAMMPS fix wall/gran, for one) are missing", lab,
                        n.meta.get("wall_contacts_source", "not recorded"))
        if summ["rattler_fraction"] > 0.5:
            log.warning("packing %s: %d of %d discs are rattlers with %d contacts (%s)%s", lab,
                        summ["rattlers"], summ["N"], mc, why,
                        _rattler_hint(n, mc, force_tol))
    by_p = bool(known)
    keys = sorted(set(known)) if by_p else [None]
    parts = []
    for lab, p, r in zip(labels, pressures, recs):
        df = r["particles"].copy()
        df.insert(0, "packing", lab)
        if by_p:
            df.insert(1, "Pi", p)
        parts.append(df)
    rows = []
    for lab, p, r, n, rule in zip(labels, pressures, recs, nets, rules):
        row = {"packing": lab}
        if by_p:
            row["Pi"] = p
        row["pressure"] = n.meta.get("pressure", np.nan)
        row.update(r["summary"])
        row["min_contacts"], row["rattler_rule"] = rule
        neg = n.meta.get("negative_forces") or {}
        row["negative_contacts"] = int(neg.get("count", 0))
        row["negative_force_share"] = float(neg.get("share", 0.0))
        row["open_pairs_dropped"] = int(n.meta.get("open_pairs_dropped", 0))
        row["wall_source"] = str(n.meta.get("wall_contacts_source", ""))
        row["tangential"] = n.ft is not None
        if scalar:
            row["scalar_tensile_edges"] = r["scalar"]["tensile"]
        rows.append(row)
    out = {"particles": pd.concat(parts, ignore_index=True), "packings": pd.DataFrame(rows)}
    if mechanics:
        _add_mechanics(out, nets, labels)
    sources = [("", lambda r: r)] + ([("_scalar", lambda r: r["scalar"])] if scalar else [])
    for suffix, get in sources:
        for qty, width in (("F", bin_width_F), ("q", bin_width_q)):
            bins = _bins([get(r)[qty] for r in recs], width, qty)
            hs, cs = [], []
            for key in keys:
                sel = [get(r) for r, p in zip(recs, pressures) if p == key]
                h = histogram([s[qty] for s in sel], bins, group="all")
                h.insert(0, "quantity", qty)
                c = combine([s[f"corr_{qty}"] for s in sel], ["k", "j"], "C")
                c.insert(0, "group", "all")
                c.insert(0, "quantity", qty)
                if by_p:
                    h.insert(0, "Pi", key)
                    c.insert(0, "Pi", key)
                hs.append(h)
                cs.append(c)
            out[f"histogram_{qty}{suffix}"] = pd.concat(hs, ignore_index=True)
            out[f"correlation_{qty}{suffix}"] = pd.concat(cs, ignore_index=True)
        bins = _bins([get(r)["qc"] for r in recs], bin_width_q, "q")
        hs = []
        for key in keys:
            sel = [get(r) for r, p in zip(recs, pressures) if p == key]
            h = histogram([s["qc"] for s in sel], bins, group="all")
            h.insert(0, "quantity", "q_c")
            if by_p:
                h.insert(0, "Pi", key)
            hs.append(h)
        out[f"histogram_qc{suffix}"] = pd.concat(hs, ignore_index=True)
    k1 = []
    fits = []
    for key in keys:
        sel = [r for r, p in zip(recs, pressures) if p == key]
        k = combine([r["K1"] for r in sel], ["r_left", "r_right", "r"], "K1")
        hF = out["histogram_F"]
        hq = out["histogram_q"]
        if by_p:
            k.insert(0, "Pi", key)
            hF, hq = hF[hF["Pi"] == key], hq[hq["Pi"] == key]
        k1.append(k)
        f = lattice_fits(hF.reset_index(drop=True), hq.reset_index(drop=True))
        if by_p:
            f.insert(0, "Pi", key)
        fits.append(f)
    out["K1"] = pd.concat(k1, ignore_index=True)
    if by_p and len(keys) >= 4:
        pk = out["packings"]
        agg = pk.groupby("Pi")["N_C"].agg(["mean", "std", "count"])
        err = (agg["std"] / np.sqrt(agg["count"])).to_numpy()
        try:
            fits.append(fit_contacts(agg.index.to_numpy(float), agg["mean"].to_numpy(float),
                                     err if np.all(np.isfinite(err) & (err > 0)) else None))
        except ValueError as exc:
            log.warning("N_C fit: %s", exc)
    out["fits"] = pd.concat(fits, ignore_index=True)
    for df in out.values():
        df.attrs.update(realizations=npk, keep_rattlers=bool(keep_rattlers))
    return out


def _add_mechanics(out: dict, nets, labels) -> None:
    """Add the stress, fabric and force-chain columns and the ``chains`` table to the
    tables of :func:`packing_tables` (``mechanics=True``)."""
    from gnet.analysis import mechanics as mech

    per, rows, chain_tables = [], [], []
    for lab, net in zip(labels, nets):
        st = mech.stress(net)
        chain, chains = mech.force_chains(net, particle_stress=st)
        cols = [c for c in st.columns if c.startswith("s_") and c != "s_1"]
        p = st[["node", *cols]].assign(s_pressure=st["pressure"], s_shear=st["shear"],
                                       s_1=st["s_1"])
        p["chain"] = chain.to_numpy()
        p.insert(0, "packing", lab)
        per.append(p)
        row = {}
        try:
            ps = mech.packing_stress(net).iloc[0]
            for k, v in ps.items():
                if k.startswith("s_"):
                    row["stress_" + k[2:]] = v
            row.update(stress_pressure=ps["pressure"], stress_deviator=ps["deviator"],
                       wall_stress=ps.get("wall_stress", np.nan))
        except ValueError as exc:  # no packing volume (free surface, no periodic box)
            log.info("packing %s: no average stress (%s)", lab, exc)
        fb = mech.fabric(net).iloc[0]
        row.update({"fabric_" + k[2:]: v for k, v in fb.items() if k.startswith("R_")})
        row["fabric_anisotropy"] = fb["anisotropy"]
        row.update(chains=len(chains), chain_fraction=chains.attrs["fraction_in_chains"],
                   chain_load_fraction=chains.attrs["load_fraction"])
        rows.append(row)
        chains.insert(0, "packing", lab)
        chain_tables.append(chains)
    parts = out["particles"]
    extra = pd.concat(per, ignore_index=True)
    out["particles"] = parts.merge(extra, on=["packing", "node"], how="left", validate="1:1")
    out["particles"]["chain"] = out["particles"]["chain"].fillna(-1).astype(int)
    mech_rows = pd.DataFrame(rows)
    out["packings"] = pd.concat([out["packings"], mech_rows], axis=1)
    out["chains"] = pd.concat(chain_tables, ignore_index=True)


# ---------------------------------------------------------------------- reference packing
def triangular_packing(nx: int, ny: int, *, load: float = 1.0, radius: float = 1.0,
                       overlap: float = 1e-3, horizontal: float = 0.5) -> ForceNetwork:
    """A perfect triangular packing between two walls under a uniform vertical load:
    the exact reference case of the packing statistics.

    ``ny`` rows of ``nx`` equal discs (radius ``radius``), periodic in x with pitch
    d = 2·radius − ``overlap``, rows ``d·√3/2`` apart (even rows at x = c·d, odd rows at
    c·d + d/2; row 0 on top). Every disc carries the vertical load ``load``: the
    diagonal contacts carry load/√3 (vertical component load/2 each), the horizontal
    ones ``horizontal`` × load/√3, and each top-row (bottom-row) disc presses on the top
    (bottom) wall with ``load``. Every disc is in force balance, F = load everywhere, q =
    ½ everywhere, Z = 6 in the bulk and 5 on the boundary rows, no rattlers.
    """
    nx = as_int("nx", nx, minimum=3)
    ny = as_int("ny", ny, minimum=2)
    load = as_positive("load", load)
    radius = as_positive("radius", radius)
    d = 2 * radius - as_positive("overlap", overlap)
    if d <= 0:
        raise ValueError("overlap: must be smaller than the diameter")
    if not (np.isfinite(horizontal) and horizontal > 0):
        raise ValueError(f"horizontal: expected a number > 0, got {horizontal!r}")
    rows, cols = np.divmod(np.arange(nx * ny), nx)
    x = cols * d + 0.5 * d * (rows % 2)
    y = rows * d * np.sqrt(3) / 2
    idx = rows * nx + cols
    fd = load / np.sqrt(3)
    ii, jj, ff = [], [], []
    up = idx[rows < ny - 1]
    ur, uc = np.divmod(up, nx)
    odd = ur % 2
    for shift in (0, 1):  # down-left, down-right
        ii.append(up)
        jj.append((ur + 1) * nx + (uc - 1 + odd + shift) % nx)
        ff.append(np.full(up.size, fd))
    ii.append(idx)
    jj.append(rows * nx + (cols + 1) % nx)
    ff.append(np.full(idx.size, horizontal * fd))
    top_row, bottom_row = idx[rows == 0], idx[rows == ny - 1]
    ii += [top_row, bottom_row]
    jj += [np.full(nx, -2), np.full(nx, -1)]
    ff += [np.full(nx, load), np.full(nx, load)]
    gap = radius - overlap / 2
    return packing_network(
        np.column_stack([x, y]), np.full(nx * ny, radius), np.concatenate(ii),
        np.concatenate(jj), np.concatenate(ff), box_x=nx * d,
        wall_y=(float(y.min() - gap), float(y.max() + gap)),
        meta={"generator": "triangular_packing", "load": load},
    )

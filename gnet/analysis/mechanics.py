"""Mechanics of a contact network: Love–Weber stress, the fabric tensor, force chains.

Beyond the paper's F/q statistics, the quantities a granular physicist reaches for next,
on the same :class:`~gnet.ForceNetwork` and for any dimension d of ``net.pos`` (the code
has no 2D/3D branches).

Conventions
-----------
* **Compressive stress is positive** (the soil-mechanics sign, matching gnet's
  compressive-positive contact forces). The Love–Weber stress of particle i is

      σ_i = −(1/V_i) Σ_c ℓ_c ⊗ F_c,   (σ_i)_pq = −(1/V_i) Σ_c (ℓ_c)_p (F_c)_q,

  summed over i's contacts c, with F_c the whole contact force on i and ℓ_c = ℓ_c n_c
  the vector from i's centre to the contact point: n_c the unit normal from i towards
  its partner and ℓ_c (|d|² + a_i² − a_j²)/(2|d|) between two discs (the radical line,
  = a_i when they just touch), |d| to a wall (the wall node sits on the wall surface).
  With normal forces only (``net.ft`` None), F_c = −f_c n_c and σ_i = (1/V_i) Σ_c f_c
  ℓ_c n_c ⊗ n_c, symmetric. With tangential forces (``net.ft``, a file that has them),
  F_c = −f_c n_c + ft_c, and σ_i = (1/V_i) Σ_c ℓ_c n_c ⊗ (f_c n_c − ft_c) is not
  symmetric in general: its antisymmetric part is the contacts' torque on i, which
  vanishes for a particle at rest. gnet reports the **symmetric part** (the
  components, pressure, principal stresses and directions) and the size of the
  antisymmetric part, ``s_skew`` = ‖(σ − σᵀ)/2‖_F / √2 (= |Σ_c ℓ_c × F_c| / (2 V_i),
  the contact torque over 2 V_i, in 2D and 3D). Units: force per length^(d−1)
  (2D: force/length, i.e. K in reduced units for gnet's packings; file units for files).
* **Two views of a wall.** F and q see a wall as flat; the mechanics see its true
  geometry: a wall made of particles (kind ``WALL_PARTICLE``, from
  ``gnet.io.read_packing(..., walls="particles")``) keeps its centres, radii and whole
  contact forces, a geometric wall's contact (kind ``WALL_POINT``, or a flat wall node)
  has its contact point on the wall. Wall particles and contact points are no particles
  of the packing: no stress rows, no fabric contacts, no chains.
* **Volumes V_i** (``volume=``): "packing" (default when the packing volume is known):
  the packing volume (:func:`stress_volume`: periodic width × wall gap in 2D, L_x L_y ×
  wall gap in 3D, else the box the file states) shared out in proportion to
  a_i^d, so that Σ V_i σ_i / V is exactly the volume average; "particle": the particle's
  own volume (π a² in 2D, 4π a³/3 in 3D), which overstates the stress by 1/φ (φ the
  packing fraction). Voronoi cells are not implemented.
* The **packing average** σ̄ = (1/V) Σ_c |d_c| n_c ⊗ F_c over every contact, wall
  particles included, does not depend on the V_i; σ̄ V is the contact virial a simulator
  reports (LAMMPS: −Σ ``stress/atom``, pair part). For a packing in static equilibrium
  between two walls it equals the wall force per wall length (area in 3D) along the
  compression axis: σ̄_yy = F_wall / L (3D: σ̄_zz = F_wall / (L_x L_y))
  (:func:`packing_stress` reports both).
* **Fabric** R = (1/N_c) Σ_c n_c ⊗ n_c (trace 1) over disc–disc contacts. Its
  anisotropy is a = d (λ_max − λ_min): 0 for isotropic normals, d for all normals
  parallel; in 2D it is Rothenburg & Bathurst's a of E(θ) = [1 + a cos 2(θ − θ_a)]/2π.
* **Force chains** (Peters, Muthuswamy, Wibowo & Tordesillas, Phys. Rev. E 72, 041307,
  2005): a particle is a chain candidate when its major principal stress σ_1 exceeds the
  mean σ_1 over all particles; two touching candidates are linked when the branch vector
  between them lies within ``angle`` (default 45°) of the major principal direction of
  both; chains are the connected groups of at least ``min_length`` (3) linked particles.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pandas as pd

from gnet.network import BOUNDARY_KINDS, SURFACE_KINDS, WALL_KINDS, ForceNetwork, NodeKind

__all__ = ["Contacts", "contacts", "fabric", "force_chains", "moments", "packing_stress",
           "stress", "stress_volume", "wall_forces"]

_AXES = "xyz"


class Contacts(NamedTuple):
    """The contact geometry of a packing network, computed once by :func:`contacts` and
    shared by :func:`moments`, :func:`fabric` and :func:`force_chains`.

    Attributes
    ----------
    branch : (E, d) float
        Minimum-image branch vector of every edge, from end i to end j (wall contacts
        along the axis), in the network's length units.
    normal : (E, d) float
        ``branch`` over its length: the unit normal from i towards j.
    length : (E,) float
        |branch| (> 0).
    arm : (E,) float
        Distance from i's centre to the contact point along the normal: (|d|² + a_i² −
        a_j²)/(2|d|) between two particles (wall particles included), |d| from a particle
        to a flat wall or a geometric wall's contact point (the node sits on the wall
        surface), 0 from either.
    wall : (N,) bool
        The nodes that are no particle of the packing: the flat wall nodes and the wall
        particles (:data:`~gnet.network.BOUNDARY_KINDS`).
    """

    branch: np.ndarray
    normal: np.ndarray
    length: np.ndarray
    arm: np.ndarray
    wall: np.ndarray


def contacts(net: ForceNetwork) -> Contacts:
    """The :class:`Contacts` geometry of ``net`` (a packing with radii and forces)."""
    if not isinstance(net, ForceNetwork):
        raise TypeError(f"net: expected a ForceNetwork, got {type(net).__name__}")
    if net.radius is None:
        raise ValueError("net: the network has no radii; the stress needs particle sizes "
                         "(a packing network, e.g. from gnet.io.read_packing)")
    if net.force is None:
        raise ValueError("net: the network has no forces")
    d = net.branch()
    length = np.linalg.norm(d, axis=1)
    if (length <= 0).any():
        e = int(np.flatnonzero(length <= 0)[0])
        raise ValueError(f"net: contact {e} joins two particles at the same position; its "
                         "normal is undefined")
    n = d / length[:, None]
    flat = np.isin(net.kind, SURFACE_KINDS)
    a = np.where(np.isfinite(net.radius), net.radius, 0.0)
    ai, aj = a[net.i], a[net.j]
    wi, wj = flat[net.i], flat[net.j]
    s_i = np.where(wj, length, np.where(wi, 0.0, (length ** 2 + ai ** 2 - aj ** 2) / (2 * length)))
    return Contacts(d, n, length, s_i, np.isin(net.kind, BOUNDARY_KINDS))


def _contacts_of(net: ForceNetwork, geometry) -> Contacts:
    """``geometry`` if it is the :class:`Contacts` of a network shaped like ``net``, the
    contacts of ``net`` when None, else a ValueError."""
    if geometry is None:
        return contacts(net)
    if not (isinstance(geometry, Contacts) and geometry.normal.shape == (net.n_edges, net.dim)
            and geometry.wall.shape == (net.n_nodes,)):
        raise ValueError(f"geometry: expected gnet.analysis.mechanics.contacts(net) of this "
                         f"network ({net.n_edges} edges, {net.n_nodes} nodes, d = {net.dim}), "
                         f"got {type(geometry).__name__}")
    return geometry


def _box_lengths(net: ForceNetwork) -> np.ndarray | None:
    """The (d,) lengths of the box the file states (``meta["box_bounds"]``, (lo, hi) per
    direction), or None."""
    bounds = net.meta.get("box_bounds")
    if bounds is None:
        return None
    b = np.asarray(bounds, dtype=float).reshape(-1, 2)[: net.dim]
    length = b[:, 1] - b[:, 0]
    if length.shape != (net.dim,) or not (np.isfinite(length).all() and (length > 0).all()):
        return None
    return length


def _wall_area(net: ForceNetwork) -> tuple[float | None, str]:
    """The area of a wall (2D: a length) and where it came from: the product of the
    periodic lengths of the in-plane directions ("periodic"), else of the in-plane lengths
    of the box the file states ("box"), else (None, "none")."""
    plane = list(net.plane_axes)
    box = net.box[plane]
    if not np.isfinite(box).all():
        stated = _box_lengths(net)
        if stated is None:
            return None, "none"
        box = stated[plane]
        return float(np.prod(box)), "box"
    return float(np.prod(box)), "periodic"


def _wall_nodes(net: ForceNetwork):
    """The (top, bottom) flat wall nodes of a packing network, or None."""
    top = np.flatnonzero(net.kind == NodeKind.TOP_WALL)
    bottom = np.flatnonzero(net.kind == NodeKind.BOTTOM_WALL)
    if top.size != 1 or bottom.size != 1:
        return None
    return int(top[0]), int(bottom[0])


def stress_volume(net: ForceNetwork) -> tuple[float | None, str]:
    """The volume (area in 2D) of a packing for its mean stress, and how it was measured.

    * ``"walls"``: wall area × gap between the two flat walls, when every in-plane
      direction is periodic and the floor carries contacts (``"walls, free surface"``
      when the lid carries none: the reader placed it one radius above the highest
      particle);
    * ``"box"``: else the box the file states (``meta["box_bounds"]``, LAMMPS dumps);
    * ``(None, why)`` when neither is known (pass ``packing_volume=`` to the mechanics).
    """
    area, area_from = _wall_area(net)
    walls = _wall_nodes(net)
    if area_from == "periodic" and walls is not None:
        top, bottom = walls
        touches = [bool(((net.i == w) | (net.j == w)).any()) for w in walls]
        gap = float(net.pos[bottom, net.axis] - net.pos[top, net.axis])
        if touches[1] and gap > 0:
            return area * gap, "walls" if touches[0] else "walls, free surface"
    box = _box_lengths(net)
    if box is not None:
        return float(np.prod(box)), "box"
    return None, ("this network has no periodic width with a floor to measure the volume "
                  "from, and the file states no box")


def moments(net: ForceNetwork, geometry: Contacts | None = None) -> np.ndarray:
    """The contact moments −Σ_c ℓ_c ⊗ F_c of every node, shape (N, d, d), in force ×
    length: Σ_c f ℓ n⊗n with normal forces only; with ``net.ft``, Σ_c ℓ n ⊗ (f n − ft)
    for both ends (module docstring). σ_i is this over V_i (:func:`stress`), σ̄ the sum
    over the particles over V (:func:`packing_stress`); compute it once and pass it to
    both (``moments=``). ``geometry``: :func:`contacts` of ``net``, computed when None."""
    g = _contacts_of(net, geometry)
    n, length, s_i = g.normal, g.length, g.arm
    W = np.zeros((net.n_nodes, n.shape[1], n.shape[1]))
    if net.ft is None:
        nn = n[:, :, None] * n[:, None, :]
        np.add.at(W, net.i, (net.force * s_i)[:, None, None] * nn)
        np.add.at(W, net.j, (net.force * (length - s_i))[:, None, None] * nn)
        return W
    # the force on j is minus that on i, and ℓ_j points along −n: both ends take n ⊗ (f n − ft)
    nf = n[:, :, None] * (net.force[:, None] * n - net.ft)[:, None, :]
    np.add.at(W, net.i, s_i[:, None, None] * nf)
    np.add.at(W, net.j, (length - s_i)[:, None, None] * nf)
    return W


def _moments_of(net: ForceNetwork, W) -> tuple[np.ndarray, np.ndarray]:
    """``(W, wall)``: ``W`` checked as the (N, d, d) :func:`moments` of ``net`` (computed
    when None) and the mask of the nodes that are no particle (flat walls, wall
    particles)."""
    wall = np.isin(net.kind, BOUNDARY_KINDS)
    if W is None:
        return moments(net), wall
    shape = (net.n_nodes, net.dim, net.dim)
    if not (isinstance(W, np.ndarray) and W.shape == shape):
        raise ValueError(f"moments: expected gnet.analysis.mechanics.moments(net), an array of "
                         f"shape {shape} for this network, got "
                         f"{getattr(W, 'shape', type(W).__name__)}")
    return W, wall


def _symmetric(sig: np.ndarray):
    """The symmetric part of (…, d, d) tensors and ‖antisymmetric part‖_F / √2."""
    sym = 0.5 * (sig + np.swapaxes(sig, -1, -2))
    skew = np.linalg.norm(sig - sym, axis=(-2, -1)) / np.sqrt(2.0)
    return sym, skew


def _volumes(net: ForceNetwork, volume, given, wall) -> np.ndarray:
    """The (N,) volumes V_i of ``volume`` (module docstring), 0 for the boundary nodes
    ``wall``; ``given``: the packing volume, measured when None."""
    dim = net.pos.shape[1]
    a = np.where(wall, 0.0, net.radius)
    total = given if given is not None else stress_volume(net)[0]
    if volume == "auto":
        volume = "packing" if total else "particle"
    if volume == "particle":
        unit = np.pi if dim == 2 else 4 * np.pi / 3
        return unit * a ** dim
    if volume == "packing":
        if total is None:
            raise ValueError("volume: 'packing' needs the packing volume; this network has "
                             "no periodic width and walls to take it from and no box: pass "
                             "packing_volume=, or volume='particle'")
        if not (np.isfinite(total) and total > 0):
            raise ValueError(f"packing_volume: expected a finite number > 0, got {total!r}")
        w = a ** dim
        return total * w / w.sum()
    raise ValueError(f"volume: expected 'auto', 'packing' or 'particle', got {volume!r}")


def _principal(sig: np.ndarray):
    """Eigenvalues (descending) and the major principal direction of (M, d, d) tensors."""
    w, v = np.linalg.eigh(sig)
    return w[:, ::-1], v[:, :, -1]


def stress(net: ForceNetwork, *, volume: str = "auto", packing_volume: float | None = None,
           moments: np.ndarray | None = None) -> pd.DataFrame:
    """Love–Weber stress tensor of every particle (walls excluded).

    Parameters
    ----------
    net : ForceNetwork
        A packing network with radii and normal forces (compressive positive).
    volume : {"auto", "packing", "particle"}
        Particle volume V_i (module docstring); "auto" takes "packing" when the network
        has a periodic width and two walls (or ``packing_volume`` is given), else
        "particle".
    packing_volume : float, optional
        Total volume (area in 2D) of the packing, in the file's length units^d.
    moments : (N, d, d) array, optional
        :func:`moments` of ``net``, to share with :func:`packing_stress` (computed when
        not given).

    Returns
    -------
    DataFrame
        One row per particle: ``node``, ``volume``, the tensor components ``s_xx``,
        ``s_xy``, ``s_yy`` (and ``s_xz``, ``s_yz``, ``s_zz`` in 3D; the symmetric part
        when ``net.ft`` is given, and then ``s_skew``, the antisymmetric part's size:
        module docstring), ``pressure``
        (tr σ / d), ``shear`` ((σ_1 − σ_d)/2), ``s_1`` (major principal stress) and the
        major principal direction ``n1_x``, ``n1_y`` (…), sign fixed so that its
        compression-axis component is ≥ 0. A particle without contacts has σ = 0.
    """
    W, wall = _moments_of(net, moments)
    V = _volumes(net, volume, packing_volume, wall)
    keep = np.flatnonzero(~wall)
    sig = W[keep] / V[keep, None, None]
    if net.ft is not None:
        sig, skew = _symmetric(sig)
    dim = sig.shape[1]
    eig, major = _principal(sig)
    ax = net.axis
    major = major * np.where(major[:, ax:ax + 1] < 0, -1.0, 1.0)
    cols = {"node": keep, "volume": V[keep]}
    for p in range(dim):
        for q in range(p, dim):
            cols[f"s_{_AXES[p]}{_AXES[q]}"] = sig[:, p, q]
    if net.ft is not None:
        cols["s_skew"] = skew
    cols["pressure"] = np.trace(sig, axis1=1, axis2=2) / dim
    cols["shear"] = 0.5 * (eig[:, 0] - eig[:, -1])
    cols["s_1"] = eig[:, 0]
    for p in range(dim):
        cols[f"n1_{_AXES[p]}"] = major[:, p]
    return pd.DataFrame(cols)


def packing_stress(net: ForceNetwork, *, packing_volume: float | None = None,
                   moments: np.ndarray | None = None) -> pd.DataFrame:
    """The packing-average stress σ̄ = (1/V) Σ_c |d_c| n_c ⊗ F_c, one row.

    The sum runs over every contact (2D: V an area), wall particles included: a wall made
    of particles (kind :attr:`~gnet.network.NodeKind.WALL_PARTICLE`) keeps its branch
    vectors and whole forces, so that σ̄ V is the simulator's contact virial Σ_c d_c ⊗
    F_c (LAMMPS: −Σ ``stress/atom`` over all atoms, pair part). With normal forces only
    it is (1/V) Σ_c f_c |d_c| n_c ⊗ n_c, symmetric. With tangential forces (``net.ft``),
    F_c = f_c n_c − ft_c, and the components are those of the tensor itself:
    ``s_xy`` = σ̄_xy = (1/V) Σ_c (d_c)_x (F_c)_y (LAMMPS's order of xy, xz, yz) and
    ``s_yx`` (``s_zx``, ``s_zy``) the transposed ones; ``s_skew`` gives the size of the
    antisymmetric part (module docstring): the contact torque on particles that are not
    at rest, or on wall particles that are held.

    Columns: the components ``s_xx``, ``s_xy``, ``s_yy`` (…), ``pressure`` (tr σ̄ / d),
    ``deviator`` (σ̄_1 − σ̄_d of the symmetric part), ``volume`` and ``volume_from`` (how
    V was found: "given", or :func:`stress_volume`), and the walls (:func:`wall_forces`):
    ``wall_stress_floor``, ``wall_stress_lid`` (the force on each along the axis over
    ``wall_area``; NaN for a wall without contacts), ``wall_stress_sides`` (the normal
    force on the side walls over their area, from the box), ``wall_stress`` (the mean of
    floor and lid over the
    walls that carry contacts: the value σ̄ along the axis must equal in static
    equilibrium between two walls) and ``wall_imbalance`` (|F_lid − F_floor| / mean,
    with both walls). ``moments``: :func:`moments` of ``net``, shared with
    :func:`stress` (computed when not given).
    """
    W, _ = _moments_of(net, moments)
    V, how = (packing_volume, "given") if packing_volume is not None else stress_volume(net)
    if V is None:
        raise ValueError(f"packing_volume: {how}; pass packing_volume=")
    if not (np.isfinite(V) and V > 0):
        raise ValueError(f"packing_volume: expected a finite number > 0, got {V!r}")
    sig = W.sum(axis=0) / V
    sym, skew = _symmetric(sig)
    dim = sig.shape[0]
    eig = np.linalg.eigvalsh(sym)[::-1]
    row = {}
    for p in range(dim):
        for q in range(p, dim):
            row[f"s_{_AXES[p]}{_AXES[q]}"] = sig[p, q]
    if net.ft is not None:
        for p in range(dim):
            for q in range(p):
                row[f"s_{_AXES[p]}{_AXES[q]}"] = sig[p, q]
        row["s_skew"] = float(skew)
    row.update(pressure=np.trace(sig) / dim, deviator=eig[0] - eig[-1], volume=V,
               volume_from=how)
    row.update(_wall_stress(net))
    return pd.DataFrame([row])


def _edge_walls(net: ForceNetwork, g: Contacts) -> tuple[np.ndarray, np.ndarray]:
    """Per edge, the wall it touches (0 none, 1 floor, 2 lid, 3 sides) and which end is
    the wall's (True: j). A flat node is its wall; wall particles below the median height
    of the packing's particles are the floor's, the others the lid's; a geometric wall's
    contact point (``WALL_POINT``) is the floor's or the lid's when the branch vector to it
    is within 60° of the axis (down or up), else a side wall's."""
    kind, ax = net.kind, net.axis
    part = ~g.wall
    mid = np.median(net.pos[part, ax]) if part.any() else 0.0
    node = np.zeros(net.n_nodes, np.int8)
    node[kind == NodeKind.BOTTOM_WALL] = 1
    node[kind == NodeKind.TOP_WALL] = 2
    wp = kind == NodeKind.WALL_PARTICLE
    node[wp] = np.where(net.pos[wp, ax] > mid, 1, 2)
    at_j = g.wall[net.j] & ~g.wall[net.i]
    at_i = g.wall[net.i] & ~g.wall[net.j]
    which = np.where(at_j, node[net.j], np.where(at_i, node[net.i], 0))
    point = np.where(at_j, kind[net.j], kind[net.i]) == NodeKind.WALL_POINT
    towards = np.where(at_j, 1.0, -1.0) * g.normal[:, ax]  # from the particle to the point
    which = np.where(point & (at_i | at_j),
                     np.where(towards >= 0.5, 1, np.where(towards <= -0.5, 2, 3)), which)
    return which, at_j


def wall_forces(net: ForceNetwork) -> dict:
    """The walls' loads: ``{"floor" | "lid" | "sides": {"force", "contacts", "vector"}}``.

    ``force`` is the force on the wall along its normal, compressive positive (pushing it
    outwards): along the axis for the floor and the lid, the contacts' normal forces for
    the side walls; ``vector`` the (d,) total force on that wall; ``contacts`` how many
    contacts it has. A wall is its flat node (kind ``BOTTOM_WALL``, ``TOP_WALL``: the
    contact's normal force), its wall particles in the mechanics view of a wall made of
    particles (the axis part of the whole force on them), or the contact points of a
    geometric wall (``WALL_POINT``; :func:`_edge_walls` sorts them)."""
    g = contacts(net)
    F_i = -net.force[:, None] * g.normal
    if net.ft is not None:
        F_i = F_i + net.ft
    which, at_j = _edge_walls(net, g)
    on_wall = np.where(at_j[:, None], -F_i, F_i)
    flat = np.isin(net.kind[np.where(at_j, net.j, net.i)], WALL_KINDS)
    ax = net.axis
    out = {}
    for code, name, sign in ((1, "floor", 1.0), (2, "lid", -1.0), (3, "sides", 0.0)):
        e = which == code
        along = net.force if code == 3 else np.where(flat, net.force, sign * on_wall[:, ax])
        out[name] = {"force": float(along[e].sum()), "contacts": int(e.sum()),
                     "vector": on_wall[e].sum(axis=0)}
    return out


def _side_area(net: ForceNetwork) -> float | None:
    """The area of the side walls (2D: their length): 2 V / L_k summed over the in-plane
    directions k that are not periodic, V and L from the box the file states."""
    box = _box_lengths(net)
    if box is None:
        return None
    closed = [k for k in net.plane_axes if net.box[k] is None or not np.isfinite(net.box[k])]
    return float(sum(2 * np.prod(box) / box[k] for k in closed)) if closed else None


def _wall_stress(net: ForceNetwork) -> dict:
    """The ``wall_*`` columns of :func:`packing_stress`."""
    area, _ = _wall_area(net)
    forces = wall_forces(net)
    row = {"wall_area": np.nan if area is None else area}
    loaded = []
    for name in ("floor", "lid"):
        total, count = forces[name]["force"], forces[name]["contacts"]
        row[f"wall_stress_{name}"] = total / area if (count and area) else np.nan
        if count:
            loaded.append(total)
    sides = _side_area(net)
    count = forces["sides"]["contacts"]
    row["wall_stress_sides"] = forces["sides"]["force"] / sides if (count and sides) else np.nan
    mean = float(np.mean(loaded)) if loaded else np.nan
    row["wall_stress"] = mean / area if (loaded and area) else np.nan
    row["wall_imbalance"] = (abs(loaded[0] - loaded[1]) / mean if len(loaded) == 2 and mean > 0
                             else np.nan)
    return row


def fabric(net: ForceNetwork, *, include_walls: bool = False,
           geometry: Contacts | None = None) -> pd.DataFrame:
    """Fabric tensor R = (1/N_c) Σ_c n_c ⊗ n_c of the contacts, one row.

    Columns: ``R_xx``, ``R_xy``, ``R_yy`` (…), ``anisotropy`` a = d (λ_max − λ_min),
    ``n_contacts`` and the major direction ``m_x``, ``m_y`` (…; compression-axis
    component ≥ 0). Disc–disc contacts only unless ``include_walls``; contacts that
    carry no force count too (the fabric is geometry). ``geometry``: :func:`contacts`
    of ``net``, shared with :func:`moments` and :func:`force_chains` (computed when not
    given).
    """
    g = _contacts_of(net, geometry)
    n, wall = g.normal, g.wall
    use = np.ones(net.n_edges, bool) if include_walls else ~(wall[net.i] | wall[net.j])
    if not use.any():
        raise ValueError("net: no contact to build the fabric from")
    nu = n[use]
    R = nu.T @ nu / nu.shape[0]
    dim = R.shape[0]
    w, v = np.linalg.eigh(R)
    m = v[:, -1] * (-1.0 if v[net.axis, -1] < 0 else 1.0)
    row = {}
    for p in range(dim):
        for q in range(p, dim):
            row[f"R_{_AXES[p]}{_AXES[q]}"] = R[p, q]
    row.update(anisotropy=dim * (w[-1] - w[0]), n_contacts=int(use.sum()))
    for p in range(dim):
        row[f"m_{_AXES[p]}"] = m[p]
    return pd.DataFrame([row])


def force_chains(net: ForceNetwork, *, angle: float = 45.0, min_length: int = 3,
                 particle_stress: pd.DataFrame | None = None,
                 geometry: Contacts | None = None):
    """Force chains by the rule of Peters et al. (2005) (module docstring).

    Parameters
    ----------
    net : ForceNetwork
    angle : float
        Largest angle (degrees, in (0, 90)) between a link's branch vector and the major
        principal direction of each of its two particles.
    min_length : int
        Fewest particles in a chain (>= 2; Peters et al. use 3).
    particle_stress : DataFrame, optional
        :func:`stress` of ``net`` (computed when not given).
    geometry : Contacts, optional
        :func:`contacts` of ``net`` (computed when not given).

    Returns
    -------
    (chain, chains)
        ``chain``: a Series over the particles of ``particle_stress`` (index ``node``),
        the chain id (0, 1, ...; chains sorted by decreasing length) or −1.
        ``chains``: one row per chain, ``chain``, ``length`` (particles), ``load`` (Σ σ_1
        V_i of its particles), ``load_fraction`` (that over Σ σ_1 V_i of all
        particles); ``chains.attrs`` holds ``fraction_in_chains`` (particles) and
        ``load_fraction`` (all chains together).
    """
    import scipy.sparse as sp
    from scipy.sparse.csgraph import connected_components

    if not (isinstance(angle, (int, float)) and 0 < angle < 90):
        raise ValueError(f"angle: expected degrees in (0, 90), got {angle!r}")
    if isinstance(min_length, bool) or not isinstance(min_length, (int, np.integer)) \
            or min_length < 2:
        raise ValueError(f"min_length: expected an integer >= 2, got {min_length!r}")
    g = _contacts_of(net, geometry)
    st = stress(net, moments=moments(net, g)) if particle_stress is None else particle_stress
    dim = net.pos.shape[1]
    nodes = st["node"].to_numpy()
    s1 = st["s_1"].to_numpy()
    major = np.zeros((net.n_nodes, dim))
    major[nodes] = st[[f"n1_{_AXES[p]}" for p in range(dim)]].to_numpy()
    cand = np.zeros(net.n_nodes, bool)
    cand[nodes] = s1 > s1.mean()
    n = g.normal
    cos = np.cos(np.radians(angle))
    link = (cand[net.i] & cand[net.j] & (net.force > 0)
            & (np.abs((n * major[net.i]).sum(axis=1)) >= cos)
            & (np.abs((n * major[net.j]).sum(axis=1)) >= cos))
    i, j = net.i[link], net.j[link]
    g = sp.coo_matrix((np.ones(i.size), (i, j)), shape=(net.n_nodes, net.n_nodes))
    _, label = connected_components(g, directed=False)
    label = np.where(cand, label, -1)
    sizes = np.bincount(label[label >= 0], minlength=1) if (label >= 0).any() else np.zeros(0)
    big = np.flatnonzero(sizes >= min_length)
    big = big[np.argsort(-sizes[big], kind="stable")]
    new_id = np.full(max(label.max() + 1, 1), -1)
    new_id[big] = np.arange(big.size)
    chain_of = np.where(label >= 0, new_id[np.maximum(label, 0)], -1)
    load_i = np.zeros(net.n_nodes)
    load_i[nodes] = s1 * st["volume"].to_numpy()
    total = load_i.sum()
    rows = [{"chain": k, "length": int(sizes[c]),
             "load": float(load_i[chain_of == k].sum())} for k, c in enumerate(big)]
    chains = pd.DataFrame(rows, columns=["chain", "length", "load"])
    chains["load_fraction"] = chains["load"] / total if total > 0 else np.nan
    chain = pd.Series(chain_of[nodes], index=pd.Index(nodes, name="node"), name="chain")
    chains.attrs.update(fraction_in_chains=float((chain >= 0).mean()),
                        load_fraction=float(chains["load"].sum() / total) if total > 0
                        else float("nan"), angle=float(angle), min_length=int(min_length))
    return chain, chains

"""Contacts and rattlers of a packing, per particle and per packing (paper Secs. III.B, IV.B).

Packings, units and words ("disc" for a particle of either kind, "vertical" along the
axis) as in :mod:`gnet.analysis.packing`.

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
  tangential forces can hold a particle), d on a free surface. Frictional or not as the
  user, the packing's metadata (``friction`` or ``mu``) or its data (tangential forces
  ``net.ft``) say; never assumed: a file without tangential forces leaves friction
  unknown, and a rule that depends on it then needs ``friction=`` (:func:`rattler_rule`
  gives the order of the evidence, :func:`friction_state` the verdict). gnet's own MD
  packings are frictionless at rest (their friction is kinetic: it vanishes with the
  sliding velocity), so they use 3. F and q are computed on the network *as given* (the
  file's forces), rattlers are only excluded from the statistics and from the
  normalization (``keep_rattlers=True`` keeps them in the samples).
* **Normalization**: F̄ = 1 per packing, the mean over the load-bearing (non-rattler)
  discs.
* **Contacts**: N_C counts force-bearing contacts, disc–disc plus disc–wall (columns
  ``N_C_discs`` and ``N_C_walls`` split it). Z = (2 N_C_discs + N_C_walls)/N over all
  discs; ``Z_nr`` the same over the non-rattlers with the contacts among them. Side
  walls count as walls, in Z and for the rattler rule, also where the flat view has no
  edge for them (:func:`side_wall_contacts`: LAMMPS ``fix wall/gran`` walls normal to
  x or y); F and q see the flat view only.
* **δR and δS_MD** (paper Eqs. "md_deviation" and δS_MD): means of |δr|/(a_i+a_j) and
  of its square over the force-bearing **disc–disc** contacts (the paper's sums run over
  "pairs of discs"; a wall, a disc of infinite radius, would contribute 0). |δr| is the
  file's overlap, or a_i + a_j − |r_ij| from the geometry when the file has none.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from gnet._files import command_with
from gnet._validate import as_int
from gnet.analysis.forces import node_F_q
from gnet.analysis.packing._base import WALLS, check_packing
from gnet.analysis.packing.pairs import layer_spacing
from gnet.network import ForceNetwork, NodeKind

#: Accepted values of ``friction`` (:func:`rattler_rule`).
FRICTION = ("auto", "yes", "no")
#: Tangential forces are friction (``rattler_rule``, friction "auto") when Σ_c |ft_c| is
#: more than this fraction of Σ_c |f_c|, both over the particle–particle contacts (a wall
#: contact's ft can be the in-plane push of a bumpy wall of particles read as a flat wall:
#: LAMMPS data/lammps_real/walls_3d, frictionless, has 0.0 between spheres but not at the
#: walls). Frictional packings at rest have ratios of order
#: 0.1 (over particle–particle contacts: LAMMPS gran/hooke/history fixtures 0.12 in 2D,
#: 0.18 in 3D; PeGS2 photoelastic discs 0.04–0.06); a frictionless code's printed ft are
#: round-off (MercuryDPM real fixtures: 2e-10), and so are those left by projecting printed
#: whole forces fx fy on printed normals (~1e-6 with 6 digits). The same 1e-3 bounds the
#: round-off gnet.io removes
#: from ft along the normal.
FRICTION_FT_RATIO = 1e-3


def mean_radius(net: ForceNetwork) -> float:
    """a_D: the mean radius of the discs of a packing (the length unit of the statistics)."""
    disc = check_packing(net)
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
            raise ValueError(f"net.overlap: contact {int(bad[0])} has overlap "
                             f"{float(ov[bad[0]])!r} "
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
    return net.force > _force_threshold(net, force_tol)


def _force_threshold(net: ForceNetwork, force_tol: float) -> float:
    """force_tol × the mean positive fn of the network's contacts."""
    if not (np.isfinite(force_tol) and force_tol >= 0):
        raise ValueError(f"force_tol: expected a finite number >= 0, got {force_tol!r}")
    f = net.force
    pos = f[f > 0]
    return force_tol * float(pos.mean()) if pos.size else 0.0


def side_wall_contacts(net: ForceNetwork, force_tol: float = 0.0,
                       *, listed: bool = False) -> np.ndarray:
    """(N_nodes,) int: every particle's contacts with the side walls that the network does
    not hold as edges (a flat view has walls along the axis only): the readers that drop
    them from the flat view record them in ``meta["side_wall_contacts"]`` (``ids``: the
    particle's file id, once per contact; ``fn``: the wall's normal force on it). Counted
    are the force-bearing ones (fn above the threshold of :func:`force_bearing`, taken
    over the network's edges), or every listed one with ``listed``. They count in Z and
    for the rattler rule, not in F and q. A network without the record has none."""
    rec = (net.meta or {}).get("side_wall_contacts")
    n = net.n_nodes
    if not rec or not len(rec.get("ids", ())):
        return np.zeros(n, np.int64)
    if net.id is None:
        raise ValueError("net.meta['side_wall_contacts'] names particles by file id, but the "
                         "network has no ids (net.id); read it with gnet.io.read_packing")
    ids = np.asarray(rec["ids"], np.int64)
    fn = np.asarray(rec["fn"], float)
    if not listed:
        ids = ids[fn > _force_threshold(net, force_tol)]
    where = pd.Series(np.arange(n), index=net.id)
    node = where.reindex(ids).to_numpy()
    if np.isnan(node.astype(float)).any():
        raise ValueError("net.meta['side_wall_contacts']: a particle id is not in the network")
    return np.bincount(node.astype(np.int64), minlength=n)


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
    disc = check_packing(net)
    min_contacts = as_int("min_contacts", min_contacts, minimum=1)
    fb = force_bearing(net, force_tol)
    side = side_wall_contacts(net, force_tol)  # walls are never rattlers
    i, j = net.i[fb], net.j[fb]
    n = net.n_nodes
    removed = np.zeros(n, np.int64)
    sweeps = 0
    while True:
        sweeps += 1
        alive = removed == 0
        live = alive[i] & alive[j]
        deg = np.bincount(i[live], minlength=n) + np.bincount(j[live], minlength=n) + side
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
        A packing (its ``meta`` and ``ft`` are read when ``friction="auto"``).
    friction : {"auto", "yes", "no"}
        "no": frictionless particles, d + 1 force-bearing contacts (3 for discs, 4 for
        spheres: normal forces alone must balance a particle and its weight, d = net.dim);
        "yes": frictional particles, 2 contacts (tangential forces let two contacts hold
        a particle, in 2D and 3D). "auto" weighs the evidence in this order, the first
        that speaks deciding:

        1. ``net.meta["friction"]`` (bool) or ``net.meta["mu"]`` (a friction coefficient,
           frictional when > 0), which a reader sets when the format records it;
        2. gnet's own MD packings (``meta["params"]["mu"]`` or ``source`` "gnet.md"):
           frictionless, their ``mu`` is kinetic friction, which vanishes at rest;
        3. the data: a packing whose tangential forces ``net.ft`` (a file that has them)
           are friction, Σ_c |ft_c| > :data:`FRICTION_FT_RATIO` (1e-3) × Σ_c |f_c| over
           the particle–particle contacts, is
           frictional; tangential forces zero to that round-off (a frictionless code's
           output, e.g. MercuryDPM's ft ≈ 1e-8 |f|) mean frictionless;
        4. nothing recorded (no ``ft``: normal forces only, or central ``fx fy fz``):
           friction is **unknown**. When the rule does not depend on it (a 2D free
           surface: 2 either way) that rule applies; otherwise a ValueError asks for
           ``friction="yes"`` or ``"no"`` (``gnet analyze --friction yes|no``) or
           ``min_contacts``.

        A frictionless packing with a free surface (no top wall, or one that carries no
        force: a packing settled under gravity) gets d (2 discs, 3 spheres), since the
        weight is one more force on each particle.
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
    if n is None:
        n, why = _rule_from_ft(net)
    if n is None:
        return _rule_unknown(net, why)
    if n == free and _free_surface(net):
        what = "disc" if net.dim == 2 else "sphere"
        nth = "third" if net.dim == 2 else "fourth"
        known = f"frictionless: {why.split(': ', 1)[1]}"
        return net.dim, (f"a free surface (no force on a top wall): the weight is a {nth} force "
                         f"on every {what}, so {net.dim} force-bearing contacts can hold one "
                         f"({known}); --friction no forces d+1 = {free}")
    return n, why


#: ``why`` of a packing whose friction is unknown (:func:`friction_state`).
FRICTION_UNKNOWN = ("friction unknown: the packing's metadata has no friction or mu and the "
                    "file no tangential forces (normal forces only, or central fx fy fz)")


def _rule_unknown(net: ForceNetwork, why: str) -> tuple[int, str]:
    """The rattler rule of a packing whose friction is unknown: the one rule when friction
    does not change it (a 2D free surface: d = 2 = frictional), else a ValueError."""
    if net.dim == 2 and _free_surface(net):
        return 2, (f"2 force-bearing contacts either way: frictional, or frictionless on a "
                   f"free surface (the weight is a third force); {why}")
    raise ValueError(f"{why}, and the rattler rule depends on it (frictionless: d+1 = "
                     f"{net.dim + 1} force-bearing contacts, frictional: 2): say which with "
                     "friction='yes' or friction='no', or set min_contacts=N")


def friction_state(net: ForceNetwork) -> tuple[str, str]:
    """Whether a packing is frictional as its metadata and data say: ``("yes" | "no" |
    "unknown", why)`` (the evidence of :func:`rattler_rule`, ``friction="auto"``;
    ``packings.csv`` column ``friction``). Never assumed: without metadata and
    tangential forces it is "unknown"."""
    n, why = _rule_from_meta(net.meta, net.dim)
    if n is None:
        n, why = _rule_from_ft(net)
    if n is None:
        return "unknown", why
    return ("yes" if n == 2 else "no"), why


def friction_ratio(net: ForceNetwork) -> float | None:
    """Σ_c |ft_c| / Σ_c |f_c| over the particle–particle contacts (all contacts if there
    are none): the share of the contact forces that is tangential, which friction makes
    of order 0.1 at rest and a frictionless code leaves at round-off (see
    :data:`FRICTION_FT_RATIO`); ``None`` when the network has no tangential forces."""
    if net.ft is None:
        return None
    grains = ~(np.isin(net.kind[net.i], WALLS) | np.isin(net.kind[net.j], WALLS))
    if not grains.any():
        grains[:] = True
    total = float(np.abs(net.force[grains]).sum())
    return float(np.linalg.norm(net.ft[grains], axis=1).sum()) / total if total > 0 else 0.0


def _rule_from_ft(net: ForceNetwork) -> tuple[int | None, str]:
    """The rule the tangential forces ``net.ft`` imply (:func:`rattler_rule`, evidence
    3 and 4), for a packing whose metadata is silent: ``(None, FRICTION_UNKNOWN)``
    without them."""
    free = net.dim + 1
    nofric = f"frictionless, d+1 = {free} force-bearing contacts"
    ratio = friction_ratio(net)
    if ratio is None:
        return None, FRICTION_UNKNOWN
    if ratio > FRICTION_FT_RATIO:
        return 2, (f"frictional, 2 force-bearing contacts: the file's tangential forces are "
                   f"friction, sum |ft| = {ratio:.2g} sum |f| > {FRICTION_FT_RATIO:g}")
    return free, (f"{nofric}: the file's tangential forces are zero to round-off, sum |ft| = "
                  f"{ratio:.2g} sum |f| <= {FRICTION_FT_RATIO:g}")


def _rule_from_meta(meta, dim: int) -> tuple[int | None, str]:
    """The rule stated by a packing's metadata (:func:`rattler_rule`, friction='auto'), for
    a ``dim``-dimensional packing; ``(None, "")`` when the metadata is silent."""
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
    return None, ""


def _top_wall_free(net: ForceNetwork, fb: np.ndarray) -> bool:
    """True when the packing has no force-bearing contact with its top wall (a free
    surface on top)."""
    top = np.flatnonzero(net.kind == NodeKind.TOP_WALL)
    if not top.size:
        return True
    return not (fb & ((net.i == top[0]) | (net.j == top[0]))).any()


def rattler_hint(net, min_contacts, force_tol, *, command: bool = False,
                 keyword: str = "min_contacts=2") -> str:
    """What a user can do when the rattler rule removes (nearly) every disc; with
    ``command`` (a warning's advice), the command that applies the frictional rule
    (:func:`gnet._files.command_with`; in library use, "pass ``keyword``")."""
    hint = ""
    if _top_wall_free(net, force_bearing(net, force_tol)):
        hint += ("; the packing has no force-bearing contact with the top wall (a free "
                 "surface on top)")
        removed, _ = _removal_pass(net, min_contacts, force_tol)
        disc = np.flatnonzero(~np.isin(net.kind, WALLS))
        if removed[disc[np.argmin(net.pos[disc, net.axis])]] == 1 and removed.max() > 1:
            hint += (", where the removal started: the topmost disc went in the first pass, "
                     "and each pass left the discs below it short of contacts in turn")
    if min_contacts > 2 and command:
        hint += "; for frictional packings (2 contacts): " + command_with(
            "--min-contacts", "2", keyword=keyword)
    elif min_contacts > 2:
        hint += "; for frictional packings use --friction yes or --min-contacts 2"
    return hint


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
    disc = check_packing(net)
    rattler, sweeps = find_rattlers(net, min_contacts=min_contacts, force_tol=force_tol)
    F, q, _ = node_F_q(net)
    load = disc & ~rattler
    if not load.any():
        raise ValueError(f"net: after iteratively removing discs with fewer than {min_contacts} "
                         f"force-bearing contacts, none is left: {int(disc.sum())} discs removed "
                         f"in {sweeps - 1} pass{'es' if sweeps != 2 else ''}"
                         + rattler_hint(net, min_contacts, force_tol))
    scale = float(F[load].mean())
    if not (np.isfinite(scale) and scale > 0):
        raise ValueError(f"net: the mean vertical force of the load-bearing discs is {scale!r}; "
                         "cannot normalize to F̄ = 1 (are the forces all zero?)")
    fb = force_bearing(net, force_tol)
    n = net.n_nodes
    Z = (np.bincount(net.i[fb], minlength=n) + np.bincount(net.j[fb], minlength=n)
         + side_wall_contacts(net, force_tol))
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
    disc = check_packing(net)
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
    side = side_wall_contacts(net, force_tol)
    n_dw = int(dw.sum()) + int(side.sum())
    n_dw_live = int((dw & live).sum()) + int(side[~rattler].sum())
    return {
        "N": n, "N_C": int(dd.sum()) + n_dw, "N_C_discs": int(dd.sum()), "N_C_walls": n_dw,
        "Z": (2 * int(dd.sum()) + n_dw) / n,
        "Z_nr": ((2 * int((dd & live).sum()) + n_dw_live) / n_nr) if n_nr else np.nan,
        "rattlers": int(rattler.sum()), "rattler_fraction": float(rattler.sum()) / n,
        "dR": float(rel.mean()) if rel.size else np.nan,
        "dS_MD": float((rel ** 2).mean()) if rel.size else np.nan,
        "a_D": a, "layer_spacing": layer_spacing(net) / a,
        "overlap_source": "file" if net.overlap is not None else "geometry",
        "wall_contacts": int(wall_e.sum()) + int(side_wall_contacts(net, listed=True).sum()),
    }

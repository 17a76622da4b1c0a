"""The paper's diamond lattice of vertical springs (Sec. II, Fig. 1) and its elastic solve.

Conventions (0-based; the paper counts rows and columns from 1)
---------------------------------------------------------------
* Rows i = 0..Ly−1 from top to bottom, columns j = 0..Lx−1, periodic in x (width Lx).
  Node (i, j) has index ``i*Lx + j``.
* Even rows (the paper's odd rows) sit at x = j, odd rows at x = j + ½; y = i.
* Node (i, j) has a *left* and a *right* spring down to row i+1:
  even i → (i+1, j−1) and (i+1, j); odd i → (i+1, j) and (i+1, j+1) (columns mod Lx).
  Edge ``2*(i*Lx + j)`` is the left spring, ``2*(i*Lx + j) + 1`` the right one; both are
  stored upper end first, so the force k·(y_i − y_j) is compressive-positive. The
  network says so in its data: ``meta["layout"] = "diamond"`` (with ``meta["lx"]``,
  ``meta["ly"]``), which :func:`gnet.node_forces` reads to sum the springs without
  branch vectors.
* Spring-constant arrays ``k_left``, ``k_right`` have shape (Ly−1, Lx): entry [i, j] is
  the spring going down-left / down-right from node (i, j) (the paper's k^l_{i,j},
  k^r_{i,j}).
* Boundary conditions: top row displaced by (Ly−1)ΔY, bottom row by 0. The solution is
  then scaled (ΔY chosen) so that the mean node force F̄ = 1, i.e. every row carries a
  total force Lx (force balance makes all rows carry the same total).
"""

from __future__ import annotations

import numba
import numpy as np

from gnet import laplacian
from gnet._deprecated import renamed_function
from gnet._validate import as_array, as_int, as_rng
from gnet.network import ForceNetwork, NodeKind

#: ``meta["layout"]`` of a network with this module's node and edge numbering.
LAYOUT = "diamond"

#: The paper's four spring-constant distributions (Sec. III.A).
DISTRIBUTIONS = ("uniform-k", "uniform-kinv", "gaussian-k", "gaussian-kinv")


def geometry(lx: int, ly: int) -> ForceNetwork:
    """The unsolved lattice: positions, kinds, rows/cols, edges; unit stiffness.

    Returns a ``scalar`` ForceNetwork with ``box_x = lx`` and ``meta = {"lx": lx, "ly":
    ly, "layout": "diamond"}``; see the module docstring for the numbering, which the
    ``layout`` entry declares.
    """
    return _network(as_int("lx", lx, minimum=2), as_int("ly", ly, minimum=2))


def _network(lx: int, ly: int, stiffness=None, **meta) -> ForceNetwork:
    """The lattice network with these (checked) sizes, spring constants (default 1) and
    extra ``meta`` entries. Its closed-form arrays are valid by construction, so it is
    made by :meth:`ForceNetwork.prechecked` (only the stiffness and the meta are checked);
    ``tests/test_lattice.py`` checks it against the fully validated constructor."""
    pos, kind, rows, cols, i, j = _lattice_arrays(lx, ly, int(NodeKind.BULK),
                                                  int(NodeKind.TOP), int(NodeKind.BOTTOM))
    return ForceNetwork.prechecked(
        pos=_frozen(pos), i=_frozen(i), j=_frozen(j), stiffness=stiffness, kind=_frozen(kind),
        row=_frozen(rows), col=_frozen(cols), box_x=float(lx), axis=1, scalar=True,
        meta={"lx": lx, "ly": ly, "layout": LAYOUT, **meta},
    )


@numba.njit(cache=True)
def _lattice_arrays(lx, ly, bulk, top, bottom):
    """The lattice's arrays in closed form, one pass, no temporaries: positions (N, 2),
    kinds, rows, columns, and the edge ends i, j (see the module docstring)."""
    n = lx * ly
    pos = np.empty((n, 2))
    kind = np.full(n, bulk, np.int8)
    rows = np.empty(n, np.int64)
    cols = np.empty(n, np.int64)
    i = np.empty(2 * lx * (ly - 1), np.int64)
    j = np.empty_like(i)
    for r in range(ly):
        odd = r % 2
        for c in range(lx):
            v = r * lx + c
            pos[v, 0] = c + 0.5 * odd
            pos[v, 1] = r
            rows[v] = r
            cols[v] = c
            if r == 0:
                kind[v] = top
            elif r == ly - 1:
                kind[v] = bottom
            if r < ly - 1:
                i[2 * v] = v
                i[2 * v + 1] = v
                j[2 * v] = (r + 1) * lx + (c - 1 + odd) % lx
                j[2 * v + 1] = (r + 1) * lx + (c + odd) % lx
    return pos, kind, rows, cols, i, j


def _frozen(a: np.ndarray) -> np.ndarray:
    """``a`` made read-only: a new array nothing else holds, which the network's
    validation can then share instead of copying (half the peak memory of a build)."""
    a.flags.writeable = False
    return a


def draw_springs(lx: int, ly: int, dist: str, seed=None) -> tuple[np.ndarray, np.ndarray, int]:
    """Draw ``(k_left, k_right, redrawn)`` of shape (ly−1, lx) from a named distribution.

    ``uniform-k``: k uniform in (0, 1). ``uniform-kinv``: 1/k uniform in (0, 1), so k ≥ 1
    with a heavy tail. ``gaussian-k``: k normal with mean 1, sd 0.5. ``gaussian-kinv``:
    1/k normal with mean 1, sd 0.5.

    Policy for non-positive draws: a gaussian draw of k (or of 1/k) that is ≤ 0 is
    **redrawn** until positive, i.e. the gaussian is truncated to (0, ∞). This happens
    with probability Φ(−2) ≈ 2.28 % per spring; ``redrawn`` counts the springs it acted
    on (also stored in ``meta["redrawn"]`` by :func:`elastic`). Uniform draws use
    1 − U[0, 1) ∈ (0, 1] so that k (or 1/k) is never 0.
    """
    lx = as_int("lx", lx, minimum=2)
    ly = as_int("ly", ly, minimum=2)
    if dist not in DISTRIBUTIONS:
        raise ValueError(f"dist: unknown distribution {dist!r}; choose one of {DISTRIBUTIONS}")
    rng = as_rng(seed)
    shape = (2, ly - 1, lx)
    redrawn = 0
    if dist.startswith("uniform"):
        v = 1.0 - rng.random(shape)
    else:
        v = rng.normal(1.0, 0.5, shape)
        bad = v <= 0
        redrawn = int(bad.sum())
        while bad.any():
            v[bad] = rng.normal(1.0, 0.5, int(bad.sum()))
            bad = v <= 0
    k = 1.0 / v if dist.endswith("kinv") else v
    return k[0], k[1], redrawn


def elastic(lx: int, ly: int, *, dist: str | None = None, k_left=None, k_right=None, seed=None,
            method: str = "auto", solver: laplacian.LaplacianSolver | None = None) -> ForceNetwork:
    """Solve the elastic diamond-lattice spring network, normalized to F̄ = 1.

    Parameters
    ----------
    lx, ly : int
        Columns (periodic width, ≥ 2) and rows (≥ 2).
    dist : str, optional
        One of :data:`DISTRIBUTIONS`; spring constants are drawn with ``seed``.
    k_left, k_right : array (ly−1, lx), optional
        Explicit spring constants (> 0) instead of ``dist``; [i, j] is the spring going
        down-left / down-right from node (i, j).
    seed : int, SeedSequence or Generator, optional
        Source of the spring constants. ``None`` draws fresh entropy from the OS, so the
        result is not reproducible: pass an int to reproduce a run.
    method : str
        Linear solver backend (:class:`gnet.laplacian.LaplacianSolver`).
    solver : LaplacianSolver, optional
        A solver set up for :func:`fixed_nodes` of this size, to reuse its analysis.

    Returns
    -------
    ForceNetwork
        ``scalar=True``; edge forces in units where F̄ = 1 (every row's total force is
        lx), ``displacement`` the node displacements y in the same units (top row at
        (ly−1)ΔY, bottom at 0). ``meta`` holds ``dist``, ``dY`` (the ΔY giving F̄ = 1),
        ``redrawn`` (see :func:`draw_springs`) and the solver's ``residual``.
    """
    lx = as_int("lx", lx, minimum=2)
    ly = as_int("ly", ly, minimum=2)
    redrawn = 0
    if dist is not None:
        if k_left is not None or k_right is not None:
            raise ValueError("give either dist= or k_left=/k_right=, not both")
        k_left, k_right, redrawn = draw_springs(lx, ly, dist, seed)
    elif k_left is None or k_right is None:
        raise ValueError("give dist= (one of %s) or both k_left= and k_right=" % (DISTRIBUTIONS,))
    kl = as_array("k_left", k_left, shape=(ly - 1, lx), positive=True)
    kr = as_array("k_right", k_right, shape=(ly - 1, lx), positive=True)
    k = _frozen(np.column_stack([kl.ravel(), kr.ravel()]).ravel())
    del kl, kr, k_left, k_right  # drawn or checked copies: not kept through the solve
    return solve_lattice(_network(lx, ly, k, dist=dist, redrawn=redrawn), method=method,
                         solver=solver)


#: Peak memory per node of one solved lattice realization (network arrays, the reduced
#: Laplacian, CHOLMOD's factor with its fill, the F and q fields), above the interpreter's
#: ~200 MiB, with the odd rows eliminated and CHOLMOD handed its own order: the measured
#: peak RSS (0.85 KB/node at 256 × 1000, 0.75 at 512 × 2000, 0.68 at 1024 × 4000, 0.74 at
#: 2048 × 5000; benchmarks/README.md), rounded up.
BYTES_PER_NODE = 1000
#: Bytes per node of the record an ensemble keeps of each realization until its tables
#: are written (:func:`gnet.analysis.tables.lattice_record`: F and q as float64).
RECORD_BYTES_PER_NODE = 16


def memory_estimate(lx, ly) -> int:
    """Estimated peak memory in bytes of solving one lx × ly lattice, from the size model
    :data:`BYTES_PER_NODE` × lx × ly, without allocating anything (commands check it
    against the machine's memory before they start)."""
    lx = as_int("lx", lx, minimum=2)
    ly = as_int("ly", ly, minimum=2)
    return BYTES_PER_NODE * lx * ly


#: Nodes from which :func:`solve_lattice` eliminates the odd rows exactly before CHOLMOD
#: factors the rest (``eliminate="independent"`` of :class:`gnet.laplacian.LaplacianSolver`):
#: the same displacements as the full factorization to round-off (~1e-12 relative), in
#: less time and memory on large lattices (benchmarks/README.md). Smaller lattices keep
#: the full factorization.
ELIMINATE_MIN_NODES = 20_000
#: Version of the solve of :func:`solve_lattice`, part of the key of saved elastic
#: realizations (bumped when its results change, even at round-off, so that an ensemble
#: never mixes the two).
VERSION = 2


def fixed_nodes(lx: int, ly: int) -> np.ndarray:
    """Indices of the fixed nodes of an lx × ly lattice: the top row, then the bottom row."""
    return np.concatenate([np.arange(lx), np.arange((ly - 1) * lx, ly * lx)])


def eliminate_for(method: str, n_nodes: int, *, reused: bool = False) -> str:
    """The one rule for the ``eliminate`` of a lattice's :class:`gnet.laplacian.LaplacianSolver`:
    ``"independent"`` (the odd rows eliminated exactly, star-mesh, before CHOLMOD factors the
    rest: the same displacements to round-off, in less time) when CHOLMOD may solve
    (``method`` "auto" or "cholmod") and the lattice has :data:`ELIMINATE_MIN_NODES` nodes
    or more, or its solver is set up once and ``reused`` for many networks (the crossover
    iteration); otherwise ``"none"``."""
    if method not in ("auto", "cholmod"):
        return "none"
    return "independent" if reused or n_nodes >= ELIMINATE_MIN_NODES else "none"


def unit_load(force, y, lx: int, shift: int, what: str):
    """Scale the solve of a lattice with ΔY = 1 and spring constants k·4^−shift
    (:func:`gnet.laplacian.scale_exponent`) to F̄ = 1: every row then carries lx, the
    force the top row sends down (its 2·lx springs, the first edges). Returns the forces
    (E,), the displacements (N,) in the units of the network's own k (inf where they leave
    the float range) and ΔY; a network that carries no compressive load is refused,
    ``what`` naming it."""
    total = force[: 2 * lx].sum()
    if not np.isfinite(total) or total <= 0:
        raise ValueError(f"{what} carries no compressive load (total force {total!r})")
    scale = lx / total
    with np.errstate(over="ignore"):
        y = np.ldexp(y * scale, -shift)
    return force * scale, y, float(np.ldexp(scale, -shift))


def solve_lattice(net: ForceNetwork, *, method="auto", solver=None) -> ForceNetwork:
    """Solve a lattice network (from :func:`geometry`, any stiffness) with the top row at
    (ly−1)ΔY and the bottom row at 0, ΔY chosen so that F̄ = 1."""
    lx, ly = net.meta["lx"], net.meta["ly"]
    fixed = fixed_nodes(lx, ly)
    values = np.concatenate([np.full(lx, ly - 1.0), np.zeros(lx)])  # ΔY = 1 first
    # the F̄ = 1 forces are invariant under k -> c k: solve with k scaled by a power of four
    # (laplacian.scale_exponent: exact, bit for bit the same for ordinary k) that keeps
    # k·ΔY within the float range for k near 1e308 or 1e-308, then give back its own k
    shift = laplacian.scale_exponent(net.stiffness.max()) if net.n_edges else 0
    scaled = net.replace(stiffness=_frozen(np.ldexp(net.stiffness, -shift))) if shift else net
    eliminate = "none" if solver is not None else eliminate_for(method, lx * ly)
    solved = laplacian.solve(scaled, (fixed, values), method=method, eliminate=eliminate,
                             solver=solver)
    del scaled
    force, y, dY = unit_load(solved.force, solved.displacement, lx, shift, "the lattice")
    if not np.all(np.isfinite(y)):
        raise ValueError(f"k_left, k_right: spring constants this small (largest "
                         f"{float(net.stiffness.max())!r}) need displacements beyond the float "
                         "range to carry F̄ = 1; scale them up (the forces at F̄ = 1 do not "
                         "depend on a common factor of k)")
    return solved.with_forces(_frozen(force), _frozen(y), stiffness=net.stiffness,
                              meta=dict(solved.meta, dY=dY))


def springs(net: ForceNetwork) -> tuple[np.ndarray, np.ndarray]:
    """``(k_left, k_right)`` of a lattice network, shape (ly−1, lx) each."""
    lx, ly = net.meta["lx"], net.meta["ly"]
    k = net.stiffness.reshape(ly - 1, lx, 2)
    return k[..., 0], k[..., 1]


def spring_forces(net: ForceNetwork) -> tuple[np.ndarray, np.ndarray]:
    """``(f_left, f_right)`` of a lattice network, shape (ly−1, lx) each: the forces down
    the left and right springs of node (i, j) (the paper's f^l_{i,j}, f^r_{i,j}), as
    :func:`springs` gives their spring constants. :func:`gnet.qmodel.link_forces` is the
    flat (E,) array of the q-model's."""
    lx, ly = net.meta["lx"], net.meta["ly"]
    f = net.force.reshape(ly - 1, lx, 2)
    return f[..., 0], f[..., 1]


link_forces = renamed_function(spring_forces, "link_forces")


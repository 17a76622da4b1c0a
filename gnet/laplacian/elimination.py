"""The star-mesh elimination (``eliminate="independent"`` of
:class:`gnet.laplacian.LaplacianSolver`): a maximal independent set of free nodes is
eliminated exactly before CHOLMOD factors the rest.

Each eliminated node v with springs k_p to its neighbours is replaced by springs
k_p k_q / Σk between every pair of them (Gaussian elimination of v written with positive
terms only); the inner solver factors this Schur complement, and v gets the k-weighted
mean of its neighbours' displacements. The numba kernels find the set and its stars
(:func:`independent_stars`), assemble the reduced system (:func:`star_system`) and fill in
the eliminated nodes (:func:`star_centres`); the residual on the whole system is taken
edge by edge (:func:`gnet.laplacian.pattern.kcl_norms`). :class:`StarMesh` holds what a
solve needs."""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING

import numba
import numpy as np

if TYPE_CHECKING:
    from gnet.laplacian.solver import ReducedSystem


@numba.njit(cache=True)
def independent_stars(i, j, red, fixed_pos, indptr, indices, blocked):
    """The independent set to eliminate and the stars of its nodes.

    First a maximal set of free nodes no two of which share an edge: greedy in index
    order on the lower-triangle CSC pattern of L_FF (``indptr, indices``; column c holds
    its diagonal, then its neighbours of larger index), never taking a node ``blocked``
    (nf,) marks; on the diamond lattice this is exactly the free nodes of the odd rows.
    Returns ``elim`` (nf,) bool, then ``ptr, inc_edge, inc_other, inc_fixed`` (CSR by
    reduced index: the edges of every eliminated node, their other ends and whether
    that end is fixed), ``keep`` (the edges touching no eliminated node), and the end
    nodes ``mesh_i, mesh_j`` of the mesh edges, in the order :func:`star_system` walks
    them: every pair p < q of a star's edges, stars in index order, except pairs that
    end on the same node or both on fixed nodes (they add nothing to the free nodes'
    equations)."""
    elim = np.zeros(blocked.size, np.bool_)
    stop = blocked.copy()
    for c in range(blocked.size):
        if not stop[c]:
            elim[c] = True
            for p in range(indptr[c] + 1, indptr[c + 1]):
                stop[indices[p]] = True
    n_e = i.size
    nf = elim.size
    deg = np.zeros(nf + 1, np.int64)
    n_keep = 0
    for e in range(n_e):
        a, b = red[i[e]], red[j[e]]
        if a >= 0 and elim[a]:
            deg[a + 1] += 1
        elif b >= 0 and elim[b]:
            deg[b + 1] += 1
        else:
            n_keep += 1
    ptr = np.cumsum(deg)
    inc_edge = np.empty(ptr[nf], np.int32)  # int32: edge indices, E < 2**31
    inc_other = np.empty(ptr[nf], np.int32)  # node indices: the caller checks N < 2**31
    keep = np.empty(n_keep, np.int64)
    fill = ptr[:nf].copy()
    t = 0
    for e in range(n_e):
        a, b = red[i[e]], red[j[e]]
        if a >= 0 and elim[a]:
            inc_edge[fill[a]], inc_other[fill[a]] = e, j[e]
            fill[a] += 1
        elif b >= 0 and elim[b]:
            inc_edge[fill[b]], inc_other[fill[b]] = e, i[e]
            fill[b] += 1
        else:
            keep[t] = e
            t += 1
    inc_fixed = np.empty(ptr[nf], np.bool_)
    for p in range(ptr[nf]):
        inc_fixed[p] = fixed_pos[inc_other[p]] >= 0
    n_mesh = 0
    for v in range(nf):
        for p in range(ptr[v], ptr[v + 1]):
            for q in range(p + 1, ptr[v + 1]):
                if _mesh_pair(inc_other, inc_fixed, p, q):
                    n_mesh += 1
    mesh_i = np.empty(n_mesh, np.int64)
    mesh_j = np.empty(n_mesh, np.int64)
    t = 0
    for v in range(nf):
        for p in range(ptr[v], ptr[v + 1]):
            for q in range(p + 1, ptr[v + 1]):
                if _mesh_pair(inc_other, inc_fixed, p, q):
                    mesh_i[t], mesh_j[t] = inc_other[p], inc_other[q]
                    t += 1
    return elim, ptr, inc_edge, inc_other, inc_fixed, keep, mesh_i, mesh_j


@numba.njit(cache=True, inline="always")
def _mesh_pair(inc_other, inc_fixed, p, q):
    """Whether edges p, q of a star make a mesh edge (see :func:`independent_stars`)."""
    return inc_other[p] != inc_other[q] and not (inc_fixed[p] and inc_fixed[q])


@numba.njit(cache=True)
def star_system(k, yd, ptr, inc_edge, inc_code, keep, keep_a, keep_b, keep_off, mesh_off,
                 diag, nnz, rhs_free, rhs_edge, rhs_fixed, n_free):
    """The reduced system of the star-mesh elimination for spring constants ``k``, in one
    pass over the kept edges and one over the stars.

    The reduced network's springs are the kept edges, then one mesh spring
    g = k_p k_q / d_c for every pair p < q of star c's edges (d_c: the sum of its spring
    constants, L_vv of its node; a sum of positive terms, so the transform has no
    cancellation) whose ends differ and are not both fixed, in the order of
    :func:`independent_stars`. ``ptr`` (C+1,) indexes the C stars in ``inc_edge`` (edge) and
    ``inc_code`` (the other end: its inner reduced index, or −1 − its position among the
    fixed nodes). The kept edges' entries come from ``keep_a, keep_b, keep_off`` and
    their right-hand side from the triplets ``rhs_*`` (the inner pattern's, for the kept
    edges); a mesh spring adds g to the diagonals ``diag`` of its free ends, −g at
    ``mesh_off`` (its off-diagonal entry, −1 unless both ends are free) or g·y_fixed to the
    right-hand side. Returns the lower CSC values, the right-hand side, ``d`` (C,) and
    whether every mesh constant is > 0 (False: one underflowed)."""
    low = np.zeros(nnz)
    rhs = np.zeros(n_free)
    for t in range(keep.size):  # the pass order of assemble_lower, per edge
        kk = k[keep[t]]
        if keep_off[t] >= 0:
            low[keep_a[t]] += kk
            low[keep_b[t]] += kk
            low[keep_off[t]] += -kk
        elif keep_a[t] >= 0:
            low[keep_a[t]] += kk
        elif keep_b[t] >= 0:
            low[keep_b[t]] += kk
    for t in range(rhs_free.size):
        rhs[rhs_free[t]] += k[keep[rhs_edge[t]]] * yd[rhs_fixed[t]]
    n_c = ptr.size - 1
    d = np.empty(n_c)
    ok = True
    t = 0
    for c in range(n_c):
        s = 0.0
        for p in range(ptr[c], ptr[c + 1]):
            s += k[inc_edge[p]]
        d[c] = s
        for p in range(ptr[c], ptr[c + 1]):
            a = inc_code[p]
            for q in range(p + 1, ptr[c + 1]):
                b = inc_code[q]
                if a == b or (a < 0 and b < 0):
                    continue
                g = k[inc_edge[p]] * k[inc_edge[q]] / s
                ok = ok and g > 0
                if a >= 0 and b >= 0:
                    low[diag[a]] += g
                    low[diag[b]] += g
                    low[mesh_off[t]] += -g
                elif a >= 0:
                    low[diag[a]] += g
                    rhs[a] += g * yd[-1 - b]
                else:
                    low[diag[b]] += g
                    rhs[b] += g * yd[-1 - a]
                t += 1
    return low, rhs, d, ok


@numba.njit(cache=True)
def star_centres(y, k, d, ptr, inc_edge, inc_code, y_inner, yd, centres):
    """Fill in ``y`` (all nodes) the displacement of the node ``centres[c]`` of every star
    c: the k-weighted mean of its neighbours' (force balance), read from the inner
    solution ``y_inner`` and the fixed values ``yd`` through ``inc_code`` (see
    :func:`star_system`)."""
    for c in range(centres.size):
        s = 0.0
        for p in range(ptr[c], ptr[c + 1]):
            code = inc_code[p]
            s += k[inc_edge[p]] * (y_inner[code] if code >= 0 else yd[-1 - code])
        y[centres[c]] = s / d[c]




@dataclasses.dataclass(frozen=True, eq=False)
class StarMesh:
    """The set-up of the star-mesh elimination for one pattern (built by
    :class:`gnet.laplacian.LaplacianSolver`), in the arguments of :func:`star_system`.

    Attributes
    ----------
    inner : ReducedSystem
        The CHOLMOD system of the reduced network (the kept edges, then the mesh edges;
        the eliminated nodes left out), made from that network's
        :class:`~gnet.laplacian.solver.NodeSplit`, free nodes in CHOLMOD's elimination
        order.
    ptr, inc_edge, inc_code : (C+1,), (P,), (P,) int
        The C stars: their edges and other ends (inner reduced index, or −1 − position
        among the fixed nodes).
    keep : (K,) int
        The edges touching no eliminated node.
    keep_a, keep_b, keep_off : (K,) int32
        The kept edges' slots in the inner pattern (diagonal of i, of j, off-diagonal).
    mesh_off : (M,) int32
        The mesh edges' off-diagonal slots (−1 unless both ends are free).
    diag : (F_inner,) int32
        The diagonal slot of every inner free node.
    rhs_free, rhs_edge, rhs_fixed : int
        The kept edges' right-hand-side triplets (free row, kept edge, fixed position).
    centres : (C,) int
        The eliminated nodes, as node indices (a fallback renumbers the free nodes).
    red : (N,) int32
        The reduced index of every free node of the whole system, −1 otherwise
        (for :func:`gnet.laplacian.pattern.kcl_norms`).
    """

    inner: ReducedSystem
    ptr: np.ndarray
    inc_edge: np.ndarray
    inc_code: np.ndarray
    keep: np.ndarray
    keep_a: np.ndarray
    keep_b: np.ndarray
    keep_off: np.ndarray
    mesh_off: np.ndarray
    diag: np.ndarray
    rhs_free: np.ndarray
    rhs_edge: np.ndarray
    rhs_fixed: np.ndarray
    centres: np.ndarray
    red: np.ndarray

    def solve(self, k, yd, n_nodes, fixed_nodes):
        """All ``n_nodes`` displacements for spring constants ``k`` and the fixed values
        ``yd`` of ``fixed_nodes``, or None when a mesh constant underflows (then the
        caller factors the full system)."""
        inner = self.inner
        low, b, d, ok = star_system(k, yd, self.ptr, self.inc_edge, self.inc_code, self.keep,
                                    self.keep_a, self.keep_b, self.keep_off, self.mesh_off,
                                    self.diag, inner.nnz, self.rhs_free, self.rhs_edge,
                                    self.rhs_fixed, inner.n_free)
        if not ok:
            return None
        y_inner = np.empty(0)
        if inner.n_free:  # the inner solver's own steps, without its validation and scaling
            inner.cholmod_load(low)
            del low  # cvxopt holds its copy: not kept through the factorization
            y_inner = inner.cholmod_factor_solve(b)
        y = np.full(n_nodes, np.nan)
        y[fixed_nodes] = yd
        y[inner.free_nodes] = y_inner
        star_centres(y, k, d, self.ptr, self.inc_edge, self.inc_code, y_inner, yd, self.centres)
        return y

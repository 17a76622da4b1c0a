"""The solver object and the one-call solve: :class:`LaplacianSolver` analyses a sparsity
pattern once and re-solves for new spring constants; :func:`solve` solves a
:class:`~gnet.network.ForceNetwork`; :func:`edge_forces` gives k·(y_i − y_j).

A solver is made in two steps, each an ordinary constructor: :meth:`NodeSplit.checked`
checks the caller's arrays and splits the nodes into fixed, free and floating ones (a
frozen dataclass), and :class:`ReducedSystem` builds the reduced matrix's pattern (and
CHOLMOD's analysis) of a split. :class:`LaplacianSolver` is a :class:`ReducedSystem`
with the checks, the solves and the star-mesh elimination, whose inner system is the
:class:`ReducedSystem` of the reduced network's own split."""

from __future__ import annotations

import dataclasses
import logging

import numba
import numpy as np
import scipy.sparse as sp

from gnet._cvxopt import natural_order, spmatrix_from_csc
from gnet._validate import as_array, as_indices, as_int
from gnet.laplacian import backends
from gnet.laplacian.backends import BACKENDS, HAVE_CHOLMOD, auto_method, have_pyamg
from gnet.laplacian.elimination import StarMesh, independent_stars
from gnet.laplacian.floating import FloatingNodesError, floating_nodes
from gnet.laplacian.matrices import parse_fixed
from gnet.laplacian.ordering import ND_LEAF, ND_MIN_NODES, nested_dissection
from gnet.laplacian.pattern import (
    MAX_ENTRIES,
    assemble_lower,
    kcl_norms,
    moved_slots,
    permute_lower,
    reduced_pattern,
    residual_norms,
    symmetric_full,
)
from gnet.network import ForceNetwork

log = logging.getLogger("gnet.laplacian")

METHODS = ("auto", "cholmod", "splu", "amg")
ORDERINGS = ("auto", "amd", "nd")
ELIMINATIONS = ("none", "independent")
_FLOATING = ("raise", "exclude")


def _check_method(method) -> None:
    if method not in METHODS:
        raise ValueError(f"method: unknown solver {method!r}; choose one of {METHODS}")
    if method == "cholmod" and not HAVE_CHOLMOD:
        raise ValueError("method='cholmod' needs cvxopt (pip install cvxopt); use 'splu'")
    if method == "amg" and not have_pyamg():
        raise ValueError("method='amg' needs pyamg (pip install pyamg)")


def _check_ordering(ordering, pos, eliminate, method) -> None:
    if ordering not in ORDERINGS:
        raise ValueError(f"ordering: expected one of {ORDERINGS}, got {ordering!r}")
    if ordering == "nd" and pos is None:
        raise ValueError("ordering='nd' needs the node positions: pass pos=")
    if eliminate not in ELIMINATIONS:
        raise ValueError(f"eliminate: expected one of {ELIMINATIONS}, got {eliminate!r}")
    if eliminate != "none" and method not in ("auto", "cholmod"):
        raise ValueError(f"eliminate={eliminate!r} needs method='cholmod' (or 'auto'), "
                         f"got method={method!r}")


@dataclasses.dataclass(frozen=True, eq=False)
class NodeSplit:
    """A network's edges and the split of its nodes into fixed, free and excluded
    (floating) ones: what a :class:`ReducedSystem` is made from.

    :meth:`checked` makes one from a caller's arrays, every check done and the floating
    nodes found; :class:`LaplacianSolver` is made from that. The star-mesh elimination
    makes the split of its reduced network directly (the kept edges and the mesh edges,
    the eliminated nodes left out): the transform keeps every free node's path to a fixed
    node, so nothing floats, and the outer split has passed the checks.

    Attributes
    ----------
    n_nodes : int
    i, j : (E,) int64
        Edge end nodes.
    fixed_nodes : (D,) int64
        The nodes whose displacement is imposed, in the order of the fixed values.
    free_nodes : (F,) int64
        The nodes solved for, increasing.
    floating : (M,) int64
        The excluded floating nodes (neither fixed nor free).
    pos : (N, 2) float or None
        Node positions, for the nested-dissection ordering only.
    """

    n_nodes: int
    i: np.ndarray
    j: np.ndarray
    fixed_nodes: np.ndarray
    free_nodes: np.ndarray
    floating: np.ndarray
    pos: np.ndarray | None = None

    @classmethod
    def checked(cls, n_nodes, i, j, fixed_nodes, *, on_floating="raise",
                pos=None) -> NodeSplit:
        """The split of the network ``n_nodes, i, j`` with ``fixed_nodes`` fixed, each
        argument checked as :class:`LaplacianSolver` documents them; the nodes with no path
        to a fixed node raise a :class:`FloatingNodesError` (``on_floating="raise"``) or
        are excluded (``"exclude"``)."""
        if on_floating not in _FLOATING:
            raise ValueError(f"on_floating: expected one of {_FLOATING}, got {on_floating!r}")
        n = as_int("n_nodes", n_nodes, minimum=1)
        i = as_indices("i", i, n, item="edge")
        j = as_indices("j", j, n, item="edge")
        if j.shape != i.shape:
            raise ValueError(f"i, j: {i.size} edge start(s) but {j.size} end(s); "
                             "give one i and one j per edge")
        fixed_nodes = as_indices("fixed_nodes", fixed_nodes, n)
        if fixed_nodes.size == 0:
            raise ValueError("fixed_nodes: no node is fixed; at least one displacement must "
                             "be imposed")
        if np.unique(fixed_nodes).size != fixed_nodes.size:
            raise ValueError("fixed_nodes: a node is listed twice")
        is_fixed = np.zeros(n, bool)
        is_fixed[fixed_nodes] = True
        floating = _floating(n, i, j, is_fixed, on_floating)
        free = ~is_fixed
        free[floating] = False
        free_nodes = np.flatnonzero(free)
        if free_nodes.size + i.size >= MAX_ENTRIES:
            raise ValueError(f"the network is too large for this solver: {free_nodes.size} "
                             f"free nodes and {i.size} edges, while their sum must stay below "
                             f"{MAX_ENTRIES} (int32 entry indices); split the network")
        return cls(n_nodes=n, i=i, j=j, fixed_nodes=fixed_nodes, free_nodes=free_nodes,
                   floating=floating, pos=None if pos is None else as_array("pos", pos,
                                                                             shape=(n, 2)))


def _floating(n_nodes, i, j, is_fixed, on_floating) -> np.ndarray:
    floating, n_clusters = floating_nodes(n_nodes, i, j, is_fixed)
    if floating.size and on_floating == "raise":
        raise FloatingNodesError(floating, n_clusters)
    if floating.size:
        log.info("excluding %d floating node(s) from the solve", floating.size)
    return floating


def _index_of(nodes: np.ndarray, n_nodes: int) -> np.ndarray:
    """(N,) int64: the position of every node in ``nodes``, −1 for the others."""
    index = np.full(n_nodes, -1, np.int64)
    index[nodes] = np.arange(nodes.size)
    return index


class ReducedSystem:
    """The reduced matrix L_FF of one :class:`NodeSplit`: its lower-triangle CSC pattern
    with the scatter map from edges to its entries and the right-hand-side triplets
    (:func:`~gnet.laplacian.pattern.reduced_pattern`) and, for CHOLMOD, the symbolic
    factorization and the matrix handed over in its elimination order.

    What :class:`LaplacianSolver` solves with, and the inner system of the star-mesh
    elimination (:class:`gnet.laplacian.elimination.StarMesh`), which is made from the
    split of the reduced network alone.

    Parameters
    ----------
    split : NodeSplit
    method : {"cholmod", "splu", "amg"}
        The backend (resolved: not ``"auto"``).
    ordering : {"amd", "nd"}
        CHOLMOD's elimination order (resolved; ``"nd"`` needs ``split.pos``).
    analyse : bool
        Do CHOLMOD's symbolic analysis now (``method="cholmod"``); otherwise it is left to
        the caller (:class:`LaplacianSolver` with the star-mesh elimination does it only
        on a fallback).
    keep_edges : bool
        Keep the edge arrays ``i, j`` (needed to rebuild the pattern and by the solve's
        validation); False: after CHOLMOD's analysis cvxopt's copy is the pattern, and the
        system holds no edge list (the star-mesh's inner system: only its loaded values and
        solves are used).

    Attributes
    ----------
    n_nodes, i, j, fixed_nodes, floating
        As in ``split`` (``i, j`` None without ``keep_edges``).
    free_nodes : (F,) int
        The free nodes, in the order of the rows of the matrix: with CHOLMOD, its
        elimination order (:meth:`_analyse`); otherwise increasing.
    n_free : int
    method, ordering : str
    """

    def __init__(self, split: NodeSplit, *, method: str, ordering: str, analyse: bool = True,
                 keep_edges: bool = True):
        if method not in BACKENDS:
            raise ValueError(f"method: expected a backend of {tuple(BACKENDS)}, got {method!r}")
        if ordering not in ("amd", "nd") or (ordering == "nd" and split.pos is None):
            raise ValueError(f"ordering: expected 'amd', or 'nd' with positions, "
                             f"got {ordering!r}")
        self.n_nodes, self.i, self.j = split.n_nodes, split.i, split.j
        self.fixed_nodes, self.floating = split.fixed_nodes, split.floating
        self.free_nodes, self.n_free = split.free_nodes, split.free_nodes.size
        self.method, self.ordering, self._pos = method, ordering, split.pos
        self._symbolic = self._pattern = None
        self._factored = False
        self._build_pattern()
        if not keep_edges:
            self.i = self.j = None
        if analyse and method == "cholmod" and self.n_free:
            self._analyse()

    def _build_pattern(self) -> None:
        """Build the lower-triangle CSC pattern of L_FF with its scatter map and
        right-hand-side triplets (:func:`reduced_pattern`, numba, O(E + nnz))."""
        (self._indptr, self._indices, self._slot_a, self._slot_b, self._slot_off,
         self._rhs_edge, self._rhs_free, self._rhs_fixed) = reduced_pattern(
            self.i, self.j, _index_of(self.free_nodes, self.n_nodes),
            _index_of(self.fixed_nodes, self.n_nodes), self.n_free)
        self._nnz = self._indices.size

    def _drop_pattern(self) -> None:
        """Free the pattern arrays (~56 bytes per free node and edge); :meth:`_pattern_arrays`
        rebuilds them when they are needed again."""
        self._indptr = self._indices = self._slot_a = self._slot_b = self._slot_off = None
        self._rhs_edge = self._rhs_free = self._rhs_fixed = None

    def _pattern_arrays(self) -> None:
        if self._indptr is None:
            self._build_pattern()

    def elimination_order(self) -> np.ndarray:
        """Geometric nested-dissection order of the free nodes (needs ``pos``)."""
        if self._pos is None:
            raise ValueError("elimination_order: the solver was built without pos=")
        self._pattern_arrays()
        return nested_dissection(self._pos[self.free_nodes, 0], self._pos[self.free_nodes, 1],
                                 self._indptr, self._indices, ND_LEAF)

    def matrix(self, stiffness) -> sp.csc_matrix:
        """The reduced matrix L_FF (full symmetric, CSC) for the given stiffnesses (E,),
        rows and columns in the order of :attr:`free_nodes`."""
        if self.i is None:
            raise ValueError("matrix: this system was made with keep_edges=False and holds "
                             "no edge list; make it with keep_edges=True to assemble L_FF")
        self._pattern_arrays()
        return self.full_matrix(self._lower(as_array("stiffness", stiffness, shape=self.i.shape)))

    @property
    def nnz(self) -> int:
        """Entries of the lower triangle of L_FF (its diagonal included)."""
        return self._nnz

    def full_matrix(self, low) -> sp.csc_matrix:
        """The full symmetric L_FF (CSC) from the values ``low`` of its lower triangle in
        the solver's pattern (what the assembly gives), rows and columns in the order of
        :attr:`free_nodes`."""
        ptr, idx, data = symmetric_full(self._indptr, self._indices, low)
        return sp.csc_matrix((data, idx, ptr), shape=(self.n_free, self.n_free))

    def _lower(self, k) -> np.ndarray:
        return assemble_lower(k, self._slot_a, self._slot_b, self._slot_off, self._nnz)

    def _analyse(self) -> None:
        """CHOLMOD's symbolic analysis (ordering: its AMD, or gnet's nested dissection),
        then the hand-over of its elimination order P (:func:`gnet._cvxopt.natural_order`):
        the free nodes are renumbered by P, the pattern, scatter map and right-hand side
        rows with them, and CHOLMOD factors the matrix as it is given, without permuting
        a copy of it on every factorization (the same factor bit for bit)."""
        a = spmatrix_from_csc(self._indptr, self._indices, np.ones(self._nnz), self.n_free)
        symbolic = backends.cholmod_symbolic(a, None if self.ordering == "amd" else
                                             self.elimination_order())
        order = natural_order(symbolic, self.n_free)
        if order is not None:
            del a
            self._renumber(order)
            a = spmatrix_from_csc(self._indptr, self._indices, np.zeros(self._nnz),
                                  self.n_free)
        self._pattern, self._symbolic = a, symbolic
        if self.i is None:  # a star-mesh's reduced network: cvxopt's copy is the pattern
            self._indices = None

    def _renumber(self, order) -> None:
        """Renumber the free nodes: reduced index k becomes the node of index ``order[k]``."""
        pinv = np.empty_like(order)
        pinv[order] = np.arange(order.size)
        self._indptr, self._indices, moved = permute_lower(self._indptr, self._indices, pinv)
        self._slot_a, self._slot_b, self._slot_off = (
            moved_slots(slot, moved) for slot in (self._slot_a, self._slot_b, self._slot_off))
        self._rhs_free = pinv[self._rhs_free]
        self.free_nodes = self.free_nodes[order]

    def cholmod_load(self, low) -> None:
        """Put the lower values ``low`` of L_FF into CHOLMOD's matrix (the ``"cholmod"``
        backend's first step; the star-mesh elimination's inner solve)."""
        backends.cholmod_load(self._pattern, low)

    def cholmod_factor_solve(self, rhs) -> np.ndarray:
        """CHOLMOD's numeric factorization of the loaded values and the solve for ``rhs``.
        The first factorization of a system of :data:`ND_MIN_NODES` free nodes or more
        first gives the C heap's free memory back to the operating system."""
        release = (self._symbolic is not None and not self._factored
                   and self.n_free >= ND_MIN_NODES)
        self._factored = True
        return backends.cholmod_factor_solve(self._pattern, self._symbolic, rhs,
                                             release_heap=release)


class LaplacianSolver(ReducedSystem):
    """Solve L y = 0 with Dirichlet nodes, for one sparsity pattern and many stiffnesses.

    The constructor analyses the pattern once: the free/fixed split and the floating-node
    check (:meth:`NodeSplit.checked`), then, as the :class:`ReducedSystem` of that split,
    the reduced matrix's CSC pattern with a scatter map from edges to its entries, and
    (CHOLMOD) the symbolic factorization. :meth:`solve` then takes new spring constants
    and fixed values and only assembles values and refactors numerically.

    Parameters
    ----------
    n_nodes : int
        Number of nodes N (>= 1).
    i, j : (E,) int
        Edge end nodes, each in 0..N−1. An edge from a node to itself (a self-loop) is
        allowed and adds nothing: its spring is never stretched (its row of the incidence
        matrix B is zero).
    fixed_nodes : (D,) int
        Nodes whose displacement is imposed (at least one, each once, in 0..N−1).
        Node indices are checked by :func:`gnet._validate.as_indices`: booleans,
        fractions and negative indices (no wrap-around) are refused.
    method : {"auto", "cholmod", "splu", "amg"}
        See :mod:`gnet.laplacian` and :mod:`gnet.laplacian.backends`. ``"auto"``: AMG from
        :data:`AMG_MIN_NODES` free nodes when pyamg is installed, else CHOLMOD when available,
        else SuperLU.
    on_floating : {"raise", "exclude"}
        What to do with nodes that have no path to a fixed node.
    pos : (N, 2) float, optional
        Node positions, used only for the fill-reducing ordering.
    ordering : {"auto", "amd", "nd"}
        CHOLMOD elimination order: its own AMD, or gnet's geometric nested dissection
        (needs ``pos``). ``"auto"``: nested dissection from :data:`ND_MIN_NODES` free
        nodes when ``pos`` is given, else AMD. Ignored by the other methods.
    eliminate : {"none", "independent"}
        ``"independent"`` (CHOLMOD only): before factoring, eliminate exactly a maximal
        set of free nodes no two of which share an edge
        (:func:`gnet.laplacian.elimination.independent_stars`; on
        the diamond lattice the free nodes of the odd rows, half of them) by the
        star-mesh transform: each such node v with springs k_p to its neighbours is
        replaced by springs k_p k_q / Σk between every pair of them, which is Gaussian
        elimination of v written with positive terms only. CHOLMOD then factors the
        Schur complement (half the unknowns, ~60 % of the factorization time on a
        128 x 500 lattice) and the eliminated nodes get the k-weighted mean of their
        neighbours' displacements. The same displacements as ``"none"`` to round-off
        (tested to 1e-10 relative), not bit for bit. With ``method="auto"`` resolving to
        another backend it is ignored; a solve whose mesh constants underflow (spring
        constants spanning ~300 decades) falls back to the full factorization.

    Attributes
    ----------
    free_nodes : (F,) int
        The free nodes (neither fixed nor excluded), in the order of the rows of
        :meth:`matrix`: with CHOLMOD, its elimination order (the solver hands the matrix
        over already permuted, :meth:`_analyse`); otherwise increasing.
    floating : (M,) int
        Excluded floating nodes (empty unless ``on_floating="exclude"``).
    residual : float
        Relative residual ‖L_FF y_F − b‖ / ‖b‖ of the last solve. Each solve divides
        the spring constants by their maximum first (the displacements are invariant
        under k → c·k), so stiffnesses near the float limits (1e308, 1e-308) give the
        same displacements and a finite residual; constants whose ratio underflows
        (max/min beyond ~1e308) are refused.
    n_solves : int
    star_mesh : StarMesh or None
        The set-up of ``eliminate="independent"`` (:mod:`gnet.laplacian.elimination`),
        None without the elimination.
    warm_start : (F,) float or None
        The ``"amg"`` backend's previous solution, its next starting point.
    """

    def __init__(self, n_nodes, i, j, fixed_nodes, *, method="auto", on_floating="raise",
                 pos=None, ordering="auto", eliminate="none"):
        _check_method(method)
        _check_ordering(ordering, pos, eliminate, method)
        split = NodeSplit.checked(n_nodes, i, j, fixed_nodes, on_floating=on_floating, pos=pos)
        nf = split.free_nodes.size
        if method == "auto":
            method = auto_method(nf)
        if ordering == "auto":
            ordering = "nd" if pos is not None and nf >= ND_MIN_NODES else "amd"
        star = eliminate == "independent" and method == "cholmod" and nf > 0
        super().__init__(split, method=method, ordering=ordering, analyse=not star)
        self.warm_start = None
        self.residual, self.n_solves = np.nan, 0
        self.star_mesh = self._setup_star() if star else None
        if self.star_mesh is not None:  # the full pattern is needed again only by a fallback
            self._drop_pattern()
        elif star:
            self._analyse()
        self.eliminate = "none" if self.star_mesh is None else eliminate

    def _setup_star(self) -> StarMesh | None:
        """The star-mesh elimination of ``eliminate="independent"``: the eliminated
        nodes' stars and the inner system of the reduced network (the kept edges plus
        the mesh edges; the eliminated nodes are left out of it), made from its
        :class:`NodeSplit`."""
        if self.n_nodes >= MAX_ENTRIES:  # the stars' int32 node indices
            return None
        red = _index_of(self.free_nodes, self.n_nodes)
        loops = np.zeros(self.n_free, bool)
        self_loop = self.i == self.j
        loops[red[self.i[self_loop]][red[self.i[self_loop]] >= 0]] = True
        elim, ptr, inc_edge, inc_other, inc_fixed, keep, mi, mj = independent_stars(
            self.i, self.j, red, _index_of(self.fixed_nodes, self.n_nodes), self._indptr,
            self._indices, loops)
        del loops
        if self.n_free + keep.size + mi.size >= MAX_ENTRIES:  # the inner's int32 slots
            log.info("star-mesh elimination skipped: its mesh has %d edges", mi.size)
            return None
        reduced = NodeSplit(
            n_nodes=self.n_nodes, i=np.concatenate([self.i[keep], mi]),
            j=np.concatenate([self.j[keep], mj]), fixed_nodes=self.fixed_nodes,
            free_nodes=self.free_nodes[~elim], floating=np.empty(0, np.int64), pos=self._pos)
        del mi, mj
        inner = ReducedSystem(reduced, method="cholmod", ordering=self.ordering,
                              keep_edges=False)
        del reduced  # (its edge list: the inner system keeps none)
        centres = np.flatnonzero(elim)
        # only the stars' own rows of ptr (the other nodes have no incidences)
        ptr = np.append(ptr[centres], ptr[-1])
        # the other ends as inner reduced indices (CHOLMOD's numbering) or fixed positions
        code = np.full(self.n_nodes, np.iinfo(np.int32).min, np.int32)
        code[inner.free_nodes] = np.arange(inner.n_free)
        code[self.fixed_nodes] = -1 - np.arange(self.fixed_nodes.size)
        inc_code = code[inc_other]
        del code, inc_other, inc_fixed
        if inc_code.size and inc_code.min() == np.iinfo(np.int32).min:  # cannot happen:
            return None  # a star's neighbour is free (then kept) or fixed
        # of the inner pattern, only the kept edges' slots and right-hand side, and the
        # mesh edges' off-diagonal slots, are needed: star_system walks the stars
        n_keep = keep.size
        rows = inner._rhs_edge < n_keep
        star = StarMesh(
            inner=inner, ptr=ptr, inc_edge=inc_edge, inc_code=inc_code, keep=keep,
            keep_a=inner._slot_a[:n_keep].copy(), keep_b=inner._slot_b[:n_keep].copy(),
            keep_off=inner._slot_off[:n_keep].copy(), mesh_off=inner._slot_off[n_keep:].copy(),
            diag=(inner._indptr[:-1] if inner.n_free else np.empty(0, np.int64)).astype(np.int32),
            rhs_free=inner._rhs_free[rows], rhs_edge=inner._rhs_edge[rows],
            rhs_fixed=inner._rhs_fixed[rows],
            # node indices, not reduced ones: a fallback renumbers the free nodes
            centres=self.free_nodes[centres],
            red=red.astype(np.int32))
        inner._drop_pattern()  # (cvxopt's copy is the pattern now)
        return star

    def __repr__(self) -> str:
        return (
            f"LaplacianSolver(method={self.method!r}, ordering={self.ordering!r}, "
            f"nodes={self.n_nodes}, free={self.n_free}, "
            f"fixed={self.fixed_nodes.size}, floating={self.floating.size}, nnz={self.nnz}, "
            f"solves={self.n_solves}, residual={self.residual:.2e}"
            + (f", eliminate={self.eliminate!r})" if self.eliminate != "none" else ")")
        )

    def solve(self, stiffness, fixed_values) -> np.ndarray:
        """Displacements of all nodes, shape (N,), for spring constants ``stiffness`` (E,)
        and the displacements ``fixed_values`` (D,) of ``fixed_nodes`` (in that order).
        Floating nodes (if excluded) get NaN."""
        k = as_array("stiffness", stiffness, shape=self.i.shape, positive=True)
        yd = as_array("fixed_values", fixed_values, shape=self.fixed_nodes.shape)
        if k.size:
            # y is invariant under k -> c k: solve with k scaled into [1/4, 1) (see
            # scale_exponent) so that neither the right-hand side nor the residual
            # overflows (k = 1e308) or underflows (1e-308)
            k_min, k_max = k.min(), k.max()
            shift = scale_exponent(k_max)
            if shift:  # (a shift of 0 is the identity: no copy)
                k = np.ldexp(k, -shift)
            if not np.all(k > 0):
                raise ValueError(
                    f"stiffness: the spring constants span too many decades (from "
                    f"{float(k_min)!r} to {float(k_max)!r}): their ratio underflows "
                    "double precision, so the system is numerically singular; bring them "
                    "within ~1e300 of each other")
        y = (self.star_mesh.solve(k, yd, self.n_nodes, self.fixed_nodes)
             if self.star_mesh is not None else None)
        if y is not None:  # the eliminated system, its residual taken on the whole one
            self._star_residual(k, y, np.empty(k.size))
            return y
        self._pattern_arrays()
        if self.method == "cholmod" and self._symbolic is None and self.n_free:
            self._analyse()  # a star-mesh solver falling back to the whole system
        rhs = np.bincount(self._rhs_free, weights=k[self._rhs_edge] * yd[self._rhs_fixed],
                          minlength=self.n_free)
        y = np.full(self.n_nodes, np.nan)
        y[self.fixed_nodes] = yd
        if self.n_free:
            low = self._lower(k)
            y_free = BACKENDS[self.method](self, low, rhs)
            res, norm = residual_norms(self._indptr, self._indices, low, y_free, rhs)
            self.residual = float(res / norm) if norm > 0 else float(res)
            y[self.free_nodes] = y_free
        else:
            self.residual = 0.0
        self.n_solves += 1
        return y

    def _star_residual(self, k, y, force):
        """Record the residual of a star-mesh solve (on the whole system) and count it;
        ``force`` (E,) receives the spring forces k (y_i − y_j)."""
        res, norm = kcl_norms(k, self.i, self.j, y, self.star_mesh.red, force)
        self.residual = float(res / norm) if norm > 0 else float(res)
        self.n_solves += 1

    def resolve_forces(self, k, yd) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`solve` for a caller that made and checked its arrays itself, with the
        spring forces: ``(y, force)``, displacements (N,) and k (y_i − y_j) (E,).

        No validation and no scaling: ``k`` must be float64 (E,), every entry > 0 and
        its maximum in [1/4, 1) (the range :func:`scale_exponent` scales into, where
        :meth:`solve` leaves it unchanged), ``yd`` float64 (D,). Then ``y`` is
        :meth:`solve`'s bit for bit, ``force`` numpy's ``k * (y[i] - y[j])``, and the
        residual is recorded the same way; with the star-mesh elimination the forces
        come from the residual's own pass over the edges. For the crossover loop
        (:mod:`gnet.crossover`), which re-solves one pattern a hundred times."""
        y = (self.star_mesh.solve(k, yd, self.n_nodes, self.fixed_nodes)
             if self.star_mesh is not None else None)
        if y is None:
            y = self.solve(k, yd)
            return y, k * (y[self.i] - y[self.j])
        force = np.empty(k.size)
        self._star_residual(k, y, force)
        return y, force


def scale_exponent(k_max: float) -> int:
    """The even integer s with k_max · 2^−s in [1/4, 1).

    Dividing spring constants by 2^s (:func:`numpy.ldexp`) is exact, and an even s is a
    power of four, which also commutes with the square roots of a Cholesky
    factorization: for stiffnesses of ordinary size the direct solvers (``cholmod``,
    ``splu``) give bit for bit the displacements of the unscaled solve (checked on the
    four lattice distributions and a crossover run; ``amg`` agrees within its 1e-12
    tolerance), while k near 1e308 or 1e-308 stays clear of overflow and underflow."""
    e = int(np.frexp(k_max)[1])  # k_max = m 2^e, m in [1/2, 1)
    return e + (e % 2)


def edge_forces(net: ForceNetwork, displacement, stiffness=None) -> np.ndarray:
    """Spring forces k·(y_i − y_j), shape (E,); 0 on edges touching a NaN displacement
    (an excluded floating node). A force beyond the float range is a ValueError, not a
    silent 0."""
    k = net.stiffness if stiffness is None else stiffness
    y = np.asarray(displacement, dtype=float)
    f, n_over, first = _edge_forces(np.asarray(k, dtype=float), y, net.i, net.j)
    if n_over:
        raise ValueError(
            f"edge forces: k·(y_i − y_j) exceeds the float range on {n_over} edge(s) "
            f"(first: edge {first}, k = {float(k[first])!r}); the displacements are invariant "
            "under k → c·k, so divide the stiffness (or the imposed displacements) by a constant")
    return f


@numba.njit(cache=True)
def _edge_forces(k, y, i, j):
    """``(f, n_over, first)``: k·(y_i − y_j) per edge in one pass (0 where an end's
    displacement is not finite), and how many forces overflowed, the first of them."""
    f = np.empty(i.size)
    n_over = 0
    first = -1
    for e in range(i.size):
        yi, yj = y[i[e]], y[j[e]]
        if not (np.isfinite(yi) and np.isfinite(yj)):
            f[e] = 0.0
            continue
        f[e] = k[e] * (yi - yj)
        if not np.isfinite(f[e]):
            n_over += 1
            if first < 0:
                first = e
    return f, n_over, first


def solve(net: ForceNetwork, fixed, *, method="auto", on_floating="raise", ordering="auto",
          eliminate="none", solver: LaplacianSolver | None = None) -> ForceNetwork:
    """Solve the scalar spring network ``net`` with the displacements ``fixed`` imposed.

    Parameters
    ----------
    net : ForceNetwork
        Its ``stiffness`` are the spring constants (> 0).
    fixed : mapping {node: y} or pair (indices, values)
        Imposed displacements (y points down; the lattice fixes the top row at
        (Ly−1)ΔY and the bottom row at 0). A scalar value broadcasts to all indices.
        Nodes are integers 0..N−1, each at most once: booleans, fractions, negative
        indices (no wrap-around) and nodes >= N are a ValueError naming the entry.
    method, on_floating, ordering, eliminate
        See :class:`LaplacianSolver` (the network's positions feed the ordering).
    solver : LaplacianSolver, optional
        A solver already set up for this pattern and these fixed nodes (re-solves reuse
        its symbolic analysis).

    Returns
    -------
    ForceNetwork
        A new network with ``displacement`` (N,), ``force`` = k·(y_i − y_j) (E,), which is
        compressive-positive when edges are stored upper end first
        (:meth:`ForceNetwork.oriented_down`), ``fixed`` (N,) and ``meta`` entries
        ``solver`` (method) and ``residual`` and, if any were excluded, ``floating``.
    """
    if not isinstance(net, ForceNetwork):
        raise TypeError(f"solve: expected a ForceNetwork, got {type(net).__name__}")
    idx, vals = parse_fixed(fixed, net.n_nodes)
    if solver is None:
        solver = LaplacianSolver(net.n_nodes, net.i, net.j, idx, method=method,
                                 on_floating=on_floating, pos=net.pos, ordering=ordering,
                                 eliminate=eliminate)
    elif not np.array_equal(solver.fixed_nodes, idx) or solver.i.shape != net.i.shape:
        raise ValueError("solver: it was set up for other fixed nodes or another edge set")
    y = solver.solve(net.stiffness, vals)
    mask = np.zeros(net.n_nodes, bool)
    mask[idx] = True
    meta = dict(net.meta, solver=solver.method, residual=solver.residual)
    if solver.floating.size:
        meta["floating"] = solver.floating.tolist()
    del solver  # a solver made here frees its factor before the edge forces are computed
    force = edge_forces(net, y)
    for a in (y, force, mask):  # new arrays nothing else holds: the network shares, not copies
        a.flags.writeable = False
    return net.replace(displacement=y, force=force, fixed=mask, meta=meta)



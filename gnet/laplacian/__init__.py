"""One graph-Laplacian solver for any scalar spring (= resistor, Kirchhoff) network.

A scalar spring network is a resistor network: spring constant k = conductance, vertical
displacement y = potential, spring force f = k·(y_i − y_j) = current from i to j. With
the weighted Laplacian L = Bᵀ diag(k) B (B the E×N signed incidence matrix, +1 at i and
−1 at j) force balance at every free node is L y = 0 there (Kirchhoff's current law);
the displacements of the fixed nodes (Dirichlet values, e.g. the top and bottom rows of
a lattice, or the walls of a packing) are imposed. Splitting the nodes into free (F)
and fixed (D) ones, gnet solves the reduced symmetric positive-definite system

    L_FF y_F = −L_FD y_D.

Backends (``method=``), chosen by measurement on this project's lattices
(``benchmarks/README.md``):

* ``"cholmod"``: sparse Cholesky of CHOLMOD (SuiteSparse) through ``cvxopt.cholmod``,
  from pip wheels. The symbolic analysis (fill-reducing ordering, elimination tree) is
  done once per sparsity pattern; a new set of spring constants costs only a numeric
  factorization, of the matrix handed over already in CHOLMOD's elimination order
  (:func:`gnet._cvxopt.natural_order`: no permuted copy per factorization). The default
  whenever cvxopt imports.
* ``"splu"``: SciPy's SuperLU with the ``MMD_AT_PLUS_A`` ordering: always there, the
  fallback. scipy offers no separate symbolic phase, so every solve refactors.
* ``"amg"``: smoothed-aggregation AMG (pyamg, optional) as a preconditioner for conjugate
  gradients, warm-started from the previous solution; for networks too large to factor
  (``"auto"`` picks it from :data:`AMG_MIN_NODES` free nodes). Converges to
  :data:`AMG_RTOL` in the relative residual or refuses the solve.

Nodes with no path through the network to a fixed node (rattlers, floating clusters)
make L_FF singular. They are found with a connected-components pass first and either
reported in a ``ValueError`` (``on_floating="raise"``, the default) or excluded
(``on_floating="exclude"``: their displacement is NaN, the forces on their edges are 0,
and their indices are recorded in ``net.meta["floating"]``).

Modules
-------
* :mod:`~gnet.laplacian.matrices`: the incidence matrix B, the Laplacian L, the imposed
  displacements;
* :mod:`~gnet.laplacian.pattern`: the reduced system's sparse pattern, its values, its
  renumbering and residual (numba);
* :mod:`~gnet.laplacian.ordering`: geometric nested dissection (numba);
* :mod:`~gnet.laplacian.floating`: nodes with no path to a fixed node;
* :mod:`~gnet.laplacian.elimination`: the star-mesh elimination of an independent set;
* :mod:`~gnet.laplacian.backends`: CHOLMOD, SuperLU and AMG, one table by method name;
* :mod:`~gnet.laplacian.solver`: :class:`LaplacianSolver`, :func:`solve`,
  :func:`edge_forces`, and the two steps a solver is made in: the checked node split
  (:class:`~gnet.laplacian.solver.NodeSplit`) and the reduced system of a split
  (:class:`~gnet.laplacian.solver.ReducedSystem`, also the star-mesh's inner system);
* :mod:`~gnet.laplacian.kirchhoff`: KCL and KVL residuals;
* :mod:`~gnet.laplacian.spice`: the SPICE netlist;
* :mod:`~gnet.laplacian.reference`: plain numpy/scipy versions of the numba kernels,
  which the tests compare them with.
"""


from gnet.laplacian.backends import AMG_MAXITER, AMG_MIN_NODES, AMG_RTOL, HAVE_CHOLMOD
from gnet.laplacian.floating import FloatingNodesError
from gnet.laplacian.kirchhoff import kcl_residual, kvl_residual, loop_residual
from gnet.laplacian.matrices import incidence_matrix, laplacian_matrix
from gnet.laplacian.ordering import ND_LEAF, ND_MIN_NODES
from gnet.laplacian.solver import (
    ELIMINATIONS,
    METHODS,
    ORDERINGS,
    LaplacianSolver,
    edge_forces,
    scale_exponent,
    solve,
)
from gnet.laplacian.spice import to_spice

__all__ = [
    "AMG_MAXITER", "AMG_MIN_NODES", "AMG_RTOL", "ELIMINATIONS", "HAVE_CHOLMOD", "METHODS",
    "ND_LEAF", "ND_MIN_NODES", "ORDERINGS", "FloatingNodesError", "LaplacianSolver",
    "edge_forces", "incidence_matrix", "kcl_residual", "kvl_residual", "laplacian_matrix",
    "loop_residual", "scale_exponent", "solve", "to_spice",
]

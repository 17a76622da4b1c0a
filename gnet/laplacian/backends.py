"""The linear-solver backends of :class:`gnet.laplacian.LaplacianSolver` and the one
table, :data:`BACKENDS`, that maps a ``method`` name to its solve.

* ``"cholmod"``: sparse Cholesky of CHOLMOD (SuiteSparse) through ``cvxopt.cholmod``:
  symbolic analysis once per pattern (:func:`cholmod_symbolic`), then per set of spring
  constants the values loaded in place and a numeric factorization
  (:func:`cholmod_factor_solve`).
* ``"splu"``: SciPy's SuperLU with the ``MMD_AT_PLUS_A`` ordering; refactors every solve.
* ``"amg"``: smoothed-aggregation AMG (pyamg) as a preconditioner for conjugate
  gradients, warm-started from the previous solution.

A backend is a function ``(solver, low, rhs) -> y_free`` of the solver, the values
``low`` of the lower triangle of L_FF (CSC, in the solver's pattern) and the right-hand
side; it reads the solver's :meth:`~gnet.laplacian.LaplacianSolver.full_matrix`, its
CHOLMOD steps and its ``warm_start``.
"""

from __future__ import annotations

import ctypes
import functools

import numpy as np
import scipy.sparse.linalg as spla

from gnet._cvxopt import set_values

try:  # CHOLMOD from cvxopt's wheels
    import cvxopt
    from cvxopt import cholmod as _cholmod

    _cholmod.options["print"] = 0
    HAVE_CHOLMOD = True
except ImportError:  # pragma: no cover - exercised only where cvxopt is missing
    HAVE_CHOLMOD = False

#: Free nodes from which ``method="auto"`` uses AMG + CG (when pyamg is installed) instead
#: of CHOLMOD. CHOLMOD's factor grows as n log n, AMG's memory as n, but at 10^7 nodes
#: CHOLMOD is the faster at about the same peak memory (benchmarks/README.md), so AMG is
#: kept for beyond 2 x 10^7 free nodes.
AMG_MIN_NODES = 20_000_000
#: Relative residual ‖L_FF y − b‖ / ‖b‖ at which the AMG-preconditioned CG stops, and its
#: iteration limit (beyond it the solve is refused, never returned half-converged).
AMG_RTOL = 1e-12
AMG_MAXITER = 500


def have_pyamg() -> bool:
    """Whether pyamg (the ``"amg"`` backend) imports."""
    try:
        import pyamg  # noqa: F401
    except ImportError:
        return False
    return True


@functools.cache
def _malloc_trim():
    """glibc's ``malloc_trim(pad)``, which returns the free memory at the top of the C
    heap (and of its free pages) to the operating system, through ctypes; None where
    the C library has no such function (not glibc)."""
    try:
        return ctypes.CDLL(None).malloc_trim  # glibc
    except (OSError, AttributeError):
        return None


def release_free_heap() -> None:
    """Give the memory the C heap holds free back to the operating system (glibc's
    ``malloc_trim``), so that a large factorization's peak does not sit on top of what
    the pattern analysis freed (the peak RSS it saves: benchmarks/README.md). Does
    nothing where there is no ``malloc_trim``."""
    trim = _malloc_trim()
    if trim is not None:
        trim(0)




def auto_method(n_free: int) -> str:
    """The backend ``method="auto"`` resolves to for ``n_free`` free nodes: AMG from
    :data:`AMG_MIN_NODES` when pyamg is installed, else CHOLMOD when available, else
    SuperLU."""
    if n_free >= AMG_MIN_NODES and have_pyamg():
        return "amg"
    return "cholmod" if HAVE_CHOLMOD else "splu"


def cholmod_symbolic(a, order=None):
    """CHOLMOD's symbolic analysis of the cvxopt matrix ``a``: with its own AMD ordering,
    or in the elimination order ``order`` (int array)."""
    if order is None:
        return _cholmod.symbolic(a)
    perm = cvxopt.matrix(order)
    # nmethods=1: use the given order only (CHOLMOD would also try AMD)
    _cholmod.options["nmethods"] = 1
    try:
        return _cholmod.symbolic(a, p=perm)
    finally:
        del _cholmod.options["nmethods"]


def cholmod_load(a, low) -> None:
    """Put the lower values ``low`` into cvxopt's matrix ``a``."""
    set_values(a, low)


def cholmod_factor_solve(a, symbolic, rhs, *, release_heap: bool = False) -> np.ndarray:
    """CHOLMOD's numeric factorization of the values loaded into ``a`` and the solve for
    ``rhs``; ``release_heap``: first give the C heap's free memory back to the operating
    system (:func:`release_free_heap`), before the factor's memory is added to the
    analysis' peak."""
    if release_heap:
        release_free_heap()
    try:
        _cholmod.numeric(a, symbolic)
    except ArithmeticError:
        raise ValueError("the reduced Laplacian is not positive definite; check that "
                         "every stiffness is > 0 and finite") from None
    b = cvxopt.matrix(rhs)
    _cholmod.solve(symbolic, b)
    return np.asarray(b).ravel()  # a view of b's buffer (b is not used elsewhere)


def solve_cholmod(solver, low, rhs) -> np.ndarray:
    """The ``"cholmod"`` backend: load the values, factor numerically, solve."""
    solver.cholmod_load(low)
    return solver.cholmod_factor_solve(rhs)


def solve_splu(solver, low, rhs) -> np.ndarray:
    """The ``"splu"`` backend: SuperLU of the full symmetric matrix."""
    lu = spla.splu(solver.full_matrix(low), permc_spec="MMD_AT_PLUS_A",
                   options={"SymmetricMode": True})
    return lu.solve(rhs)


def solve_amg(solver, low, rhs) -> np.ndarray:
    """The ``"amg"`` backend: CG preconditioned by smoothed-aggregation AMG, started from
    ``solver.warm_start`` (the previous solution), which it then replaces; refuses a
    solve that does not reach :data:`AMG_RTOL` in :data:`AMG_MAXITER` iterations."""
    import pyamg

    # the full symmetric matrix in CSC form is its own transpose: .T is the CSR
    # matrix pyamg wants, without a conversion
    ml = pyamg.smoothed_aggregation_solver(solver.full_matrix(low).T, symmetry="symmetric")
    x, info = ml.solve(rhs, x0=solver.warm_start, tol=AMG_RTOL, accel="cg",
                       maxiter=AMG_MAXITER, return_info=True)
    if info != 0:
        raise ValueError(
            f"method='amg': conjugate gradients did not reach the relative residual "
            f"{AMG_RTOL:g} in {AMG_MAXITER} iterations (the spring constants may span too "
            "many decades for this preconditioner); use method='cholmod'")
    solver.warm_start = x
    return x


#: The solve of every backend by ``method`` name (``"auto"`` resolves first, by
#: :func:`auto_method`).
BACKENDS = {"cholmod": solve_cholmod, "splu": solve_splu, "amg": solve_amg}

"""A cvxopt sparse matrix from CSC arrays, without cvxopt's triplet conversion.

cvxopt has no CSC constructor: ``cvxopt.spmatrix(V, I, J)`` takes triplets (numpy arrays
are read through the buffer protocol, no Python lists) and sorts every column with its
own ``qsort`` call. For the 3.1 million entries of a 512 x 2000 lattice's reduced
Laplacian that took 0.5 s, against 0.07 s for cvxopt's own ``A.trans()`` of the result
and 0.05 s to copy the three arrays (benchmarks/README.md).

:func:`spmatrix_from_csc` instead asks cvxopt's C API (the ``cvxopt.base._C_API``
capsule that cvxopt exports for C extensions, entry ``SpMatrix_New``) for an empty
matrix of the right size and copies the CSC arrays into it. It relies on the layout of
cvxopt's ``spmatrix`` object (``PyObject_HEAD``, then a pointer to a struct whose first
three fields are the value, column-pointer and row-index arrays, declared in cvxopt's
public ``cvxopt.h``); :func:`_fast_path` checks that layout once per process on a small
matrix against the triplet constructor and, if anything differs or fails, every call
falls back to the triplet constructor (same matrix, slower).
"""

from __future__ import annotations

import ctypes
import functools
import logging

import numpy as np

log = logging.getLogger(__name__)

_DOUBLE = 1  # cvxopt's type id of a real matrix (cvxopt.h: INT 0, DOUBLE 1, COMPLEX 2)


def spmatrix_from_csc(indptr, indices, data, n: int):
    """The n x n ``cvxopt.spmatrix`` with CSC arrays ``indptr`` (n+1,), ``indices`` and
    ``data`` (nnz,), which must be valid CSC (row indices in 0..n−1, sorted within each
    column, no duplicates: as :func:`gnet.laplacian.pattern.reduced_pattern` builds them).

    Same matrix as ``cvxopt.spmatrix(data, rows, cols, (n, n))`` with the triplets of
    these arrays, bit for bit (``tests/test_cvxopt.py``)."""
    indptr = np.ascontiguousarray(indptr, dtype=np.int64)
    indices = np.ascontiguousarray(indices, dtype=np.int64)
    data = np.ascontiguousarray(data, dtype=np.float64)
    new = _fast_path()
    if new is None or indices.size == 0:
        return _from_triplets(indptr, indices, data, n)
    a = new(n, n, indices.size, _DOUBLE)
    values, colptr, rowind = _arrays(a)
    ctypes.memmove(colptr, indptr.ctypes.data, indptr.nbytes)
    ctypes.memmove(rowind, indices.ctypes.data, indices.nbytes)
    ctypes.memmove(values, data.ctypes.data, data.nbytes)
    return a


def set_values(a, data) -> None:
    """Replace the values of ``cvxopt.spmatrix`` ``a`` by ``data`` (nnz,) in place (same
    pattern, CSC order): one copy into ``a``'s own value array, where ``a.V =
    cvxopt.matrix(data)`` makes a cvxopt matrix first and copies again (a re-solve's
    assembly, :class:`gnet.laplacian.LaplacianSolver`). Falls back to that assignment
    when the fast path is unavailable."""
    data = np.ascontiguousarray(data, dtype=np.float64)
    if data.size != len(a):  # len: the number of stored entries
        raise ValueError(f"data: expected {len(a)} values (the matrix's entries), got {data.size}")
    if _fast_path() is None or a.typecode != "d":
        import cvxopt

        a.V = cvxopt.matrix(data)
        return
    ctypes.memmove(_arrays(a)[0], data.ctypes.data, data.nbytes)


def _from_triplets(indptr, indices, data, n):
    import cvxopt

    cols = np.repeat(np.arange(n, dtype=np.int64), np.diff(indptr))
    return cvxopt.spmatrix(data, indices, cols, (n, n))


def _arrays(a) -> tuple[int, int, int]:
    """Addresses of the value, column-pointer and row-index arrays of spmatrix ``a``."""
    ccs = ctypes.c_void_p.from_address(id(a) + object.__basicsize__).value
    values, colptr, rowind = (ctypes.c_void_p * 3).from_address(ccs)
    return values, colptr, rowind


@functools.cache
def _fast_path():
    """cvxopt's ``SpMatrix_New(nrows, ncols, nnz, id)`` as a ctypes function, or None
    if cvxopt is missing or the matrix it gives differs from the triplet constructor's."""
    try:
        import cvxopt

        # a prototype of our own (not ctypes.pythonapi's shared function object, whose
        # argtypes other code may set)
        get = ctypes.PYFUNCTYPE(ctypes.c_void_p, ctypes.py_object, ctypes.c_char_p)(
            ("PyCapsule_GetPointer", ctypes.pythonapi))
        api = get(cvxopt.base._C_API, b"base_API")
        addr = ctypes.c_void_p.from_address(api + 4 * ctypes.sizeof(ctypes.c_void_p)).value
        new = ctypes.PYFUNCTYPE(ctypes.py_object, ctypes.c_ssize_t, ctypes.c_ssize_t,
                                ctypes.c_ssize_t, ctypes.c_int)(addr)
        # the check: a 4 x 4 matrix with an empty column, both ways
        indptr = np.array([0, 2, 2, 4, 5], np.int64)
        indices = np.array([0, 3, 2, 3, 3], np.int64)
        data = np.array([1.5, -2.0, 3.0, 4.25, 5.0])
        a = new(4, 4, indices.size, _DOUBLE)
        values, colptr, rowind = _arrays(a)
        ctypes.memmove(colptr, indptr.ctypes.data, indptr.nbytes)
        ctypes.memmove(rowind, indices.ctypes.data, indices.nbytes)
        ctypes.memmove(values, data.ctypes.data, data.nbytes)
        b = _from_triplets(indptr, indices, data, 4)
        same = (a.size == b.size and a.typecode == b.typecode
                and all(list(x) == list(y) for x, y in zip(a.CCS, b.CCS)))
    except Exception as exc:  # any failure means: use the triplets
        log.debug("cvxopt CSC fast path unavailable (%s); using triplets", exc)
        return None
    if not same:
        log.debug("cvxopt CSC fast path gave another matrix; using triplets")
        return None
    return new


# ----------------------------------------------------------- CHOLMOD's own elimination order
#: ``cholmod_factor`` of CHOLMOD 3 / SuiteSparse 4.4-5 (``cholmod_core.h``), up to the
#: fields :func:`natural_order` reads and writes.
class _Factor(ctypes.Structure):
    _fields_ = ([(name, ctypes.c_size_t) for name in ("n", "minor")]
                + [(name, ctypes.c_void_p) for name in ("Perm", "ColCount", "IPerm")]
                + [("nzmax", ctypes.c_size_t)]
                + [(name, ctypes.c_void_p) for name in ("p", "i", "x", "z", "nz", "next", "prev")]
                + [(name, ctypes.c_size_t) for name in ("nsuper", "ssize", "xsize", "maxcsize",
                                                         "maxesize")]
                + [(name, ctypes.c_void_p) for name in ("super", "pi", "px", "s")]
                + [(name, ctypes.c_int) for name in ("ordering", "is_ll", "is_super",
                                                      "is_monotonic", "itype", "xtype", "dtype")])


_NATURAL, _LONG, _PATTERN = 0, 2, 0  # CHOLMOD's codes (cholmod_core.h)
_FACTOR_NAME = b"CHOLMOD FACTOR D L"  # the capsule name of a real factor in cvxopt


def natural_order(symbolic, n: int):
    """Take CHOLMOD's elimination order out of a symbolic factor, so that the matrix can
    be handed over already in that order.

    ``cholmod.numeric`` of a factor with a fill-reducing permutation P first forms
    tril(P A P') from the lower triangle it is given, by two transposes: a copy of A's
    pattern and values (172 MB for the reduced system of a 1024 x 4000 lattice, at the
    peak of the factorization) and two O(nnz) passes on every re-solve. cvxopt offers
    no way to give CHOLMOD the natural ordering. This function reads P (n,) from the
    factor (cvxopt's capsule holds a ``cholmod_factor``; ``_Factor`` is its layout),
    then marks the factor as naturally ordered with the identity permutation. The
    caller must from then on give ``numeric`` the matrix A(P, P) and ``solve`` right-hand
    sides in that order: CHOLMOD then factors the very same matrix, bit for bit, without
    the copy (:class:`gnet.laplacian.LaplacianSolver` renumbers its free nodes by P).

    Returns P, or None, leaving the factor untouched, when anything is not as expected
    (the capsule's name, n, integer type, a factor already numeric, or the check on a
    small matrix in :func:`_natural_order_works`): the caller then keeps CHOLMOD's own
    permuting."""
    if not _natural_order_works():
        return None
    f = _factor(symbolic, n)
    return None if f is None else _take_order(f)


def _factor(symbolic, n: int):
    try:
        get_name = ctypes.PYFUNCTYPE(ctypes.c_char_p, ctypes.py_object)(
            ("PyCapsule_GetName", ctypes.pythonapi))
        get = ctypes.PYFUNCTYPE(ctypes.c_void_p, ctypes.py_object, ctypes.c_char_p)(
            ("PyCapsule_GetPointer", ctypes.pythonapi))
        if get_name(symbolic) != _FACTOR_NAME:
            return None
        f = _Factor.from_address(get(symbolic, _FACTOR_NAME))
    except Exception as exc:  # not a capsule, or no such symbol
        log.debug("CHOLMOD factor not readable (%s)", exc)
        return None
    if (f.n != n or f.itype != _LONG or f.xtype != _PATTERN or f.ordering == _NATURAL
            or not f.Perm or f.IPerm or f.is_super not in (0, 1)):
        return None
    return f


def _take_order(f) -> np.ndarray | None:
    perm = np.ctypeslib.as_array(ctypes.cast(f.Perm, ctypes.POINTER(ctypes.c_int64)),
                                 shape=(f.n,))
    p = perm.copy()
    if not np.array_equal(np.sort(p), np.arange(f.n)):
        return None
    perm[:] = np.arange(f.n)
    f.ordering = _NATURAL
    return p


@functools.cache
def _natural_order_works() -> bool:
    """Whether handing CHOLMOD a pre-permuted matrix with the natural ordering gives the
    same solution, bit for bit, as its own permuting, on a 6 x 6 matrix (once per
    process); False also if cvxopt's CHOLMOD is missing."""
    try:
        import cvxopt
        from cvxopt import cholmod

        n = 6
        dense = np.diag(np.arange(4.0, 4.0 + n))
        for a, b, v in ((0, 3, -1.0), (1, 3, -0.5), (2, 5, -1.25), (3, 4, -1.5), (4, 5, -0.75)):
            dense[a, b] = dense[b, a] = v
        rhs = np.arange(1.0, n + 1)

        def lower(m):
            cols = [np.flatnonzero(m[:, c][c:]) + c for c in range(n)]
            indptr = np.r_[0, np.cumsum([c.size for c in cols])].astype(np.int64)
            rows = np.concatenate(cols).astype(np.int64)
            data = np.concatenate([m[c_rows, c] for c, c_rows in enumerate(cols)])
            return spmatrix_from_csc(indptr, rows, data, n)

        order = cvxopt.matrix(np.array([5, 0, 3, 1, 4, 2], np.int64))
        cholmod.options["nmethods"] = 1
        try:
            ref = cholmod.symbolic(lower(dense), p=order)
            new = cholmod.symbolic(lower(dense), p=order)
        finally:
            del cholmod.options["nmethods"]
        cholmod.numeric(lower(dense), ref)
        want = cvxopt.matrix(rhs)
        cholmod.solve(ref, want)
        f = _factor(new, n)
        p = None if f is None else _take_order(f)
        if p is None:
            return False
        cholmod.numeric(lower(dense[np.ix_(p, p)]), new)
        got = cvxopt.matrix(rhs[p])
        cholmod.solve(new, got)
        x = np.empty(n)
        x[p] = np.asarray(got).ravel()
        same = np.array_equal(x, np.asarray(want).ravel())
    except Exception as exc:
        log.debug("CHOLMOD natural-order hand-over unavailable (%s)", exc)
        return False
    if not same:
        log.debug("CHOLMOD natural-order hand-over gave another solution; not used")
    return same

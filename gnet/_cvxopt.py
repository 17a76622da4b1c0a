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
    column, no duplicates: as :func:`gnet.laplacian._reduced_pattern` builds them).

    Same matrix as ``cvxopt.spmatrix(data, rows, cols, (n, n))`` with the triplets of
    these arrays, bit for bit (``tests/test_fast_paths.py``)."""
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

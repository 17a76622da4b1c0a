"""gnet._cvxopt, the hand-over of arrays to cvxopt's CHOLMOD: a matrix built from CSC
arrays equals cvxopt's triplet constructor, values set in place equal assigning V, and a
lattice solved through that path is bit for bit the triplet path's."""

import numpy as np
import pytest
import scipy.sparse as sp

from gnet import lattice


@pytest.mark.parametrize("seed", range(3))
def test_cvxopt_matrix_from_csc_equals_the_triplet_constructor(seed):
    import sys

    from gnet import _cvxopt

    assert _cvxopt._fast_path() is not None  # the layout check passed on this cvxopt
    rng = np.random.default_rng(seed)
    a = sp.random(50, 50, density=0.1, random_state=rng, format="csc")  # empty columns too
    a.sort_indices()
    got = _cvxopt.spmatrix_from_csc(a.indptr, a.indices, a.data, 50)
    want = _cvxopt._from_triplets(a.indptr.astype(np.int64), a.indices.astype(np.int64),
                                  a.data, 50)
    assert got.size == want.size == (50, 50) and got.typecode == "d"
    for x, y in zip(got.CCS, want.CCS):
        assert np.array_equal(np.array(x), np.array(y))
    assert sys.getrefcount(got) == 2  # no reference leaked by the C call


def test_set_values_in_place_equals_assigning_v(monkeypatch):
    import cvxopt

    from gnet import _cvxopt

    a = sp.random(30, 30, density=0.2, random_state=np.random.default_rng(0), format="csc")
    a.sort_indices()
    new = np.arange(1.0, a.nnz + 1)
    m = _cvxopt.spmatrix_from_csc(a.indptr, a.indices, a.data, 30)
    _cvxopt.set_values(m, new)
    assert np.array_equal(np.array(m.V).ravel(), new)
    monkeypatch.setattr(_cvxopt, "_fast_path", lambda: None)  # the fallback: m.V = ...
    ref = _cvxopt.spmatrix_from_csc(a.indptr, a.indices, a.data, 30)
    _cvxopt.set_values(ref, new)
    assert [list(x) for x in m.CCS] == [list(x) for x in ref.CCS]
    assert isinstance(ref.V, cvxopt.matrix)
    with pytest.raises(ValueError, match=f"data: expected {a.nnz} values"):
        _cvxopt.set_values(m, new[:-1])


def test_lattice_solve_through_the_csc_path_is_bit_for_bit_the_triplet_one(monkeypatch):
    from gnet import _cvxopt

    lx, ly = 16, 30
    kl, kr, _ = lattice.draw_springs(lx, ly, "gaussian-kinv", seed=4)
    fast = lattice.elastic(lx, ly, k_left=kl, k_right=kr, method="cholmod")
    monkeypatch.setattr(_cvxopt, "_fast_path", lambda: None)  # as where the check fails
    plain = lattice.elastic(lx, ly, k_left=kl, k_right=kr, method="cholmod")
    assert np.array_equal(fast.displacement, plain.displacement)
    assert np.array_equal(fast.force, plain.force)

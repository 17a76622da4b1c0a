"""The diamond lattice: a hand-solved network, exact limits, symmetry, normalization."""

import numpy as np
import pytest
import scipy.stats

import gnet
from gnet import lattice
from gnet.analysis import strain_deviation
from gnet.laplacian import kcl_residual, kvl_residual


def _grid(df, ly, lx, col):
    return df[col].to_numpy().reshape(ly, lx)


def test_hand_solved_2x3_lattice():
    # Solved on paper (README "Conventions"): middle row free, ΔY = 1 before scaling.
    # node (1,0): above k_r[0,0] + k_l[0,1] = 3, below k_l[1,0] + k_r[1,0] = 4 -> y = 6/7
    # node (1,1): above k_r[0,1] + k_l[0,0] = 2, below 2 -> y = 1; total force 38/7.
    kl = np.array([[1.0, 2.0], [3.0, 1.0]])
    kr = np.ones((2, 2))
    net = lattice.elastic(2, 3, k_left=kl, k_right=kr)
    s = 7 / 19  # = lx / total
    assert net.meta["dY"] == pytest.approx(s, rel=1e-14)
    np.testing.assert_allclose(net.displacement, np.array([2, 2, 6 / 7, 1, 0, 0]) * s, rtol=1e-13)
    df = gnet.node_forces(net)
    F = _grid(df, 3, 2, "F")
    q = _grid(df, 3, 2, "q")
    np.testing.assert_allclose(F, np.array([[15, 23], [24, 14], [25, 13]]) / 19, rtol=1e-13)
    np.testing.assert_allclose(q[:2], [[7 / 15, 16 / 23], [3 / 4, 1 / 2]], rtol=1e-13)
    assert np.isnan(q[2]).all()
    fl, fr = lattice.spring_forces(net)
    np.testing.assert_allclose(fl, np.array([[1, 16 / 7], [18 / 7, 1]]) * s, rtol=1e-13)
    np.testing.assert_allclose(fr, np.array([[8 / 7, 1], [6 / 7, 1]]) * s, rtol=1e-13)


def test_numbering_and_geometry():
    net = lattice.geometry(4, 3)
    # node (i, j) = i*lx + j; odd rows shifted by 1/2
    assert net.pos[5].tolist() == [1.5, 1.0]
    assert net.row[5] == 1 and net.col[5] == 1
    # even row 0, node (0,0): left -> (1,-1) = (1,3) = node 7, right -> (1,0) = node 4
    assert (net.i[0], net.j[0]) == (0, 7) and (net.i[1], net.j[1]) == (0, 4)
    # odd row 1, node (1,3): left -> (2,3) = 11, right -> (2,4 mod 4) = 8
    e = 2 * (1 * 4 + 3)
    assert (net.j[e], net.j[e + 1]) == (11, 8)
    d = net.branch()
    assert np.all(d[0::2, 0] == -0.5) and np.all(d[1::2, 0] == 0.5) and np.all(d[:, 1] == 1)
    assert ((net.kind[:4] == gnet.NodeKind.TOP).all()
            and (net.kind[-4:] == gnet.NodeKind.BOTTOM).all())


def test_uniform_springs_give_F_one_and_q_half():
    net = lattice.elastic(8, 12, k_left=np.full((11, 8), 2.5), k_right=np.full((11, 8), 2.5))
    df = gnet.node_forces(net)
    np.testing.assert_allclose(df.F, 1.0, rtol=1e-12)
    np.testing.assert_allclose(df.q.dropna(), 0.5, rtol=1e-12)
    assert strain_deviation(net) == pytest.approx(0.0, abs=1e-24)


@pytest.mark.parametrize("dist", lattice.DISTRIBUTIONS)
def test_every_row_carries_lx_and_mean_force_is_one(dist):
    lx, ly = 16, 40
    net = lattice.elastic(lx, ly, dist=dist, seed=3)
    F = _grid(gnet.node_forces(net), ly, lx, "F")
    np.testing.assert_allclose(F.sum(axis=1), lx, rtol=1e-11)
    assert F.mean() == pytest.approx(1.0, rel=1e-12)
    scale = np.abs(net.force).max()
    assert np.abs(kcl_residual(net)).max() <= 1e-10 * scale
    assert np.abs(kvl_residual(net)).max() <= 1e-10 * scale
    # F is also the force sent down (force balance at every free node)
    df = gnet.node_forces(net)
    fl, fr = lattice.spring_forces(net)
    np.testing.assert_allclose(_grid(df, ly, lx, "F")[:-1], fl + fr, rtol=1e-10, atol=1e-12)


def test_mirror_symmetry_maps_q_to_one_minus_q():
    lx, ly = 8, 10
    kl, kr, _ = lattice.draw_springs(lx, ly, "uniform-k", seed=5)
    rows = np.arange(ly - 1)[:, None]
    cols = np.arange(lx)[None, :]
    jm = np.where(rows % 2 == 0, -cols, -cols - 1) % lx  # mirror image column of (i, j)
    kl_m = np.empty_like(kl)
    kr_m = np.empty_like(kr)
    kl_m[rows, jm] = kr  # a left spring becomes a right spring
    kr_m[rows, jm] = kl
    a = gnet.node_forces(lattice.elastic(lx, ly, k_left=kl, k_right=kr))
    b = gnet.node_forces(lattice.elastic(lx, ly, k_left=kl_m, k_right=kr_m))
    Fa, qa = _grid(a, ly, lx, "F"), _grid(a, ly, lx, "q")
    Fb, qb = _grid(b, ly, lx, "F"), _grid(b, ly, lx, "q")
    allrows = np.arange(ly)[:, None]
    jm_all = np.where(allrows % 2 == 0, -cols, -cols - 1) % lx
    np.testing.assert_allclose(Fb[allrows, jm_all], Fa, rtol=1e-10)
    np.testing.assert_allclose(qb[allrows[:-1], jm_all[:-1]], 1 - qa[:-1], rtol=1e-10, atol=1e-12)


def test_seed_reproducibility_and_scaling_invariance():
    a = lattice.elastic(8, 10, dist="gaussian-kinv", seed=11)
    b = lattice.elastic(8, 10, dist="gaussian-kinv", seed=11)
    c = lattice.elastic(8, 10, dist="gaussian-kinv", seed=12)
    assert np.array_equal(a.force, b.force)
    assert not np.array_equal(a.force, c.force)
    # multiplying every spring by a constant changes nothing after normalization
    kl, kr = lattice.springs(a)
    d = lattice.elastic(8, 10, k_left=7 * kl, k_right=7 * kr)
    np.testing.assert_allclose(d.force, a.force, rtol=1e-11)


def test_gaussian_policy_redraws_non_positive():
    kl, kr, redrawn = lattice.draw_springs(64, 201, "gaussian-k", seed=0)
    assert (kl > 0).all() and (kr > 0).all()
    n = 2 * 64 * 200
    # Φ(−2) = 0.02275: the count is binomial; 5 standard deviations of tolerance
    p = 0.022750131948179195
    assert abs(redrawn - n * p) < 5 * np.sqrt(n * p * (1 - p))
    _, _, none = lattice.draw_springs(8, 9, "uniform-kinv", seed=0)
    assert none == 0
    net = lattice.elastic(8, 9, dist="gaussian-kinv", seed=1)
    assert net.meta["redrawn"] >= 0 and net.meta["dist"] == "gaussian-kinv"


def test_distribution_ranges():
    kl, kr, _ = lattice.draw_springs(32, 33, "uniform-k", seed=0)
    assert kl.min() > 0 and kl.max() <= 1
    kl, kr, _ = lattice.draw_springs(32, 33, "uniform-kinv", seed=0)
    assert kl.min() >= 1
    kl, kr, _ = lattice.draw_springs(100, 101, "gaussian-k", seed=0)
    k = np.r_[kl.ravel(), kr.ravel()]
    # the mean of N(1, 0.5) truncated to (0, inf), within 5 standard errors
    truncated = scipy.stats.truncnorm(-2.0, np.inf, loc=1.0, scale=0.5)
    assert abs(k.mean() - truncated.mean()) < 5 * truncated.std() / np.sqrt(k.size)


def test_bad_input():
    with pytest.raises(ValueError, match="dist: unknown distribution 'gauss'"):
        lattice.elastic(4, 4, dist="gauss")
    with pytest.raises(ValueError, match="k_left: expected shape \\(3, 4\\)"):
        lattice.elastic(4, 4, k_left=np.ones((4, 4)), k_right=np.ones((3, 4)))
    with pytest.raises(ValueError, match="k_right: 1 value\\(s\\) are not positive"):
        kr = np.ones((3, 4))
        kr[1, 2] = 0
        lattice.elastic(4, 4, k_left=np.ones((3, 4)), k_right=kr)
    with pytest.raises(ValueError, match="k_left: 1 NaN"):
        kl = np.ones((3, 4))
        kl[0, 0] = np.nan
        lattice.elastic(4, 4, k_left=kl, k_right=np.ones((3, 4)))
    with pytest.raises(ValueError, match="lx: expected an integer >= 2"):
        lattice.elastic(1, 4, dist="uniform-k")
    with pytest.raises(ValueError, match="ly: expected an integer"):
        lattice.elastic(4, 2.5, dist="uniform-k")
    with pytest.raises(ValueError, match="give dist="):
        lattice.elastic(4, 4)
    with pytest.raises(ValueError, match="not both"):
        lattice.elastic(4, 4, dist="uniform-k", k_left=np.ones((3, 4)), k_right=np.ones((3, 4)))
    with pytest.raises(ValueError, match="seed: expected None, a non-negative integer"):
        lattice.elastic(4, 4, dist="uniform-k", seed=-1)


@pytest.mark.parametrize("with_k", [False, True])
def test_lattice_network_is_the_validated_one(with_k):
    # the lattice skips the constructor's structural checks (ForceNetwork.prechecked): its
    # network must be, field for field, what the validating constructor makes of the
    # same arrays, read-only throughout
    import dataclasses

    from gnet.network import ForceNetwork

    lx, ly = 5, 4
    k = lattice._frozen(np.linspace(0.5, 2.0, 2 * lx * (ly - 1))) if with_k else None
    fast = lattice._network(lx, ly, k, dist="x")
    slow = ForceNetwork(**{f.name: getattr(fast, f.name) for f in dataclasses.fields(fast)})
    for f in dataclasses.fields(fast):
        a, b = getattr(fast, f.name), getattr(slow, f.name)
        if isinstance(b, np.ndarray):
            assert a.dtype == b.dtype and a.shape == b.shape and not a.flags.writeable, f.name
            np.testing.assert_array_equal(a, b, err_msg=f.name)
        else:
            assert a == b and type(a) is type(b), f.name
    with pytest.raises(ValueError, match="stiffness: 1 value"):  # still checked
        lattice._network(lx, ly, np.r_[-1.0, np.ones(2 * lx * (ly - 1) - 1)])
    with pytest.raises(ValueError, match="radius and ft need the constructor"):
        ForceNetwork.prechecked(pos=fast.pos, i=fast.i, j=fast.j, radius=np.ones(lx * ly))


def test_link_forces_is_a_deprecated_name_of_spring_forces():
    net = lattice.elastic(6, 8, dist="uniform-k", seed=4)
    with pytest.warns(DeprecationWarning, match=r"gnet.lattice.link_forces is deprecated; "
                                                r"use gnet.lattice.spring_forces"):
        old = lattice.link_forces(net)
    for a, b in zip(old, lattice.spring_forces(net)):
        np.testing.assert_array_equal(a, b)


def reference_geometry(lx, ly):
    """The lattice arrays by plain numpy: positions, kinds, rows, columns and edge ends."""
    rows, cols = np.divmod(np.arange(lx * ly), lx)
    x = cols + 0.5 * (rows % 2)
    kind = np.zeros(lx * ly, np.int8)
    kind[rows == 0] = 1
    kind[rows == ly - 1] = 2
    up = np.arange(lx * (ly - 1))
    ui, uj = np.divmod(up, lx)
    odd = ui % 2
    left = (ui + 1) * lx + (uj - 1 + odd) % lx
    right = (ui + 1) * lx + (uj + odd) % lx
    return (np.column_stack([x, rows.astype(float)]), kind, rows, cols, np.repeat(up, 2),
            np.column_stack([left, right]).ravel())


@pytest.mark.parametrize("lx, ly", [(2, 2), (5, 3), (8, 7), (13, 10)])
def test_closed_form_lattice_matches_the_numpy_reference(lx, ly):
    from gnet.network import NodeKind

    assert (int(NodeKind.BULK), int(NodeKind.TOP), int(NodeKind.BOTTOM)) == (0, 1, 2)
    net = lattice.geometry(lx, ly)
    pos, kind, rows, cols, i, j = reference_geometry(lx, ly)
    for got, want in ((net.pos, pos), (net.kind, kind), (net.row, rows), (net.col, cols),
                      (net.i, i), (net.j, j)):
        assert got.dtype == want.dtype
        np.testing.assert_array_equal(got, want)

"""Floating nodes (no path to a fixed node): reported or excluded by the solver, and the
union-find kernel against scipy's connected components (the reference)."""

import numpy as np
import pytest

import gnet
from gnet import laplacian
from gnet.laplacian import FloatingNodesError, reference
from gnet.laplacian.floating import floating_nodes


def test_floating_nodes_reported_and_excluded():
    # a chain 0-1-2 anchored at 0 and 2, a floating pair 3-4 and an isolated rattler 5
    net = gnet.ForceNetwork(pos=np.zeros((6, 2)), i=[0, 1, 3], j=[1, 2, 4], stiffness=[1, 2, 1])
    with pytest.raises(FloatingNodesError,
                       match=r"3 node\(s\) in 2 cluster\(s\).*nodes 3, 4, 5") as err:
        laplacian.solve(net, {0: 1.0, 2: 0.0})
    assert err.value.nodes.tolist() == [3, 4, 5]
    sol = laplacian.solve(net, {0: 1.0, 2: 0.0}, on_floating="exclude")
    assert sol.meta["floating"] == [3, 4, 5]
    assert np.isnan(sol.displacement[3:]).all()
    assert sol.force[2] == 0.0
    # series springs 1 and 2: y1 = (1*1 + 2*0)/3, force 2/3 through both
    np.testing.assert_allclose(sol.force[:2], [2 / 3, 2 / 3], rtol=1e-14)
    assert np.all(np.isfinite(laplacian.kcl_residual(sol)))


@pytest.mark.parametrize("seed", range(6))
def test_union_find_floating_nodes_match_scipy_components(seed):
    rng = np.random.default_rng(seed)
    n = 200
    # sparse random multigraph: many small clusters, isolated nodes, self-loops, edges
    # listed from the larger index first
    m = rng.integers(50, 250)
    i = rng.integers(0, n, m)
    j = rng.integers(0, n, m)
    fixed = rng.choice(n, rng.integers(1, 8), replace=False)
    is_fixed = np.zeros(n, bool)
    is_fixed[fixed] = True
    nodes, n_clusters = floating_nodes(n, i, j, is_fixed)
    ref_nodes, ref_clusters = reference.floating_nodes(n, i, j, fixed)
    np.testing.assert_array_equal(nodes, ref_nodes)
    assert n_clusters == ref_clusters
    assert ref_nodes.size > 0  # the case is not trivial


def test_union_find_on_a_long_chain_listed_backwards():
    # a chain 0-1-...-n-1 given from its far end, anchored at 0: nothing floats; cut it and
    # the far part floats as one cluster
    n = 5000
    i = np.arange(n - 1, 0, -1)
    j = i - 1
    fixed = np.zeros(n, bool)
    fixed[0] = True
    nodes, n_clusters = floating_nodes(n, i, j, fixed)
    assert nodes.size == 0 and n_clusters == 0
    keep = i != 3000
    nodes, n_clusters = floating_nodes(n, i[keep], j[keep], fixed)
    np.testing.assert_array_equal(nodes, np.arange(3000, n))
    assert n_clusters == 1


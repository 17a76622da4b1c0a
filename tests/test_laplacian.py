"""The Laplacian solver: Kirchhoff's laws, independent assemblies, backends, floating nodes."""

import re

import networkx as nx
import numpy as np
import pytest

import gnet
from gnet import laplacian, lattice
from gnet.laplacian import FloatingNodesError, LaplacianSolver


def random_network(seed, n=60, extra=90):
    """A connected random graph: a random spanning tree plus random extra edges."""
    rng = np.random.default_rng(seed)
    parent = [int(rng.integers(0, v)) for v in range(1, n)]
    i = np.r_[np.arange(1, n), rng.integers(0, n, extra)]
    j = np.r_[parent, rng.integers(0, n, extra)]
    keep = i != j
    return gnet.ForceNetwork(pos=rng.random((n, 2)), i=i[keep], j=j[keep],
                             stiffness=rng.uniform(0.1, 3.0, keep.sum()))


@pytest.mark.parametrize("method", ["cholmod", "splu", "amg"])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_kirchhoff_laws_to_round_off(method, seed):
    net = random_network(seed)
    fixed = {0: 1.0, 7: -0.5, 13: 2.0}
    sol = laplacian.solve(net, fixed, method=method)
    scale = np.abs(sol.force).max()
    tol = 1e-10 if method != "amg" else 1e-9
    assert np.abs(laplacian.kcl_residual(sol)).max() <= tol * scale
    assert np.abs(laplacian.kvl_residual(sol)).max() <= 1e-14 * scale
    assert np.abs(laplacian.loop_residual(sol)).max() <= tol * 10
    assert sol.meta["residual"] < tol
    for node, y in fixed.items():
        assert sol.displacement[node] == y
    assert sol.fixed.sum() == 3


def test_backends_agree():
    net = random_network(4, n=200, extra=400)
    fixed = (np.array([3, 50, 120]), np.array([0.0, 1.0, -1.0]))
    ys = [laplacian.solve(net, fixed, method=m).displacement for m in ("cholmod", "splu", "amg")]
    np.testing.assert_allclose(ys[0], ys[1], rtol=1e-11, atol=1e-12)
    np.testing.assert_allclose(ys[0], ys[2], rtol=1e-8, atol=1e-9)


def test_networkx_laplacian_and_dense_solve_agree():
    net = lattice.geometry(6, 7).replace(stiffness=np.random.default_rng(2).uniform(0.2, 2, 72))
    g = nx.Graph()
    g.add_nodes_from(range(net.n_nodes))
    for a, b, k in zip(net.i, net.j, net.stiffness):
        g.add_edge(int(a), int(b), weight=float(k))
    lnx = nx.laplacian_matrix(g, nodelist=range(net.n_nodes), weight="weight").toarray()
    np.testing.assert_allclose(laplacian.laplacian_matrix(net).toarray(), lnx, rtol=1e-14)
    # dense solve of the reduced system from networkx's matrix
    fixed = lattice.fixed_nodes(6, 7)
    yd = np.r_[np.full(6, 6.0), np.zeros(6)]
    free = np.setdiff1d(np.arange(net.n_nodes), fixed)
    y_free = np.linalg.solve(lnx[np.ix_(free, free)], -lnx[np.ix_(free, fixed)] @ yd)
    sol = laplacian.solve(net, (fixed, yd))
    np.testing.assert_allclose(sol.displacement[free], y_free, rtol=1e-12)
    solver = LaplacianSolver(net.n_nodes, net.i, net.j, fixed)
    assert np.array_equal(np.sort(solver.free_nodes), free)  # in CHOLMOD's elimination order
    order = solver.free_nodes
    np.testing.assert_allclose(solver.matrix(net.stiffness).toarray(), lnx[np.ix_(order, order)])


def test_solver_reuse_matches_cold_solves():
    lx, ly = 16, 20
    base = lattice.geometry(lx, ly)
    fixed = lattice.fixed_nodes(lx, ly)
    yd = np.r_[np.full(lx, ly - 1.0), np.zeros(lx)]
    solver = LaplacianSolver(base.n_nodes, base.i, base.j, fixed)
    rng = np.random.default_rng(0)
    for _ in range(5):
        k = rng.uniform(0.1, 1, base.n_edges)
        warm = solver.solve(k, yd)
        cold = laplacian.solve(base.replace(stiffness=k), (fixed, yd), method="splu").displacement
        np.testing.assert_allclose(warm, cold, rtol=1e-11)
    assert solver.n_solves == 5
    assert re.search(r"LaplacianSolver\(method='cholmod', ordering='amd', nodes=320, free=288", repr(solver))
    # the same solver through lattice.elastic
    a = lattice.elastic(lx, ly, dist="uniform-k", seed=1, solver=solver)
    b = lattice.elastic(lx, ly, dist="uniform-k", seed=1)
    np.testing.assert_allclose(a.force, b.force, rtol=1e-11)


def test_floating_nodes_reported_and_excluded():
    # a chain 0-1-2 anchored at 0 and 2, a floating pair 3-4 and an isolated rattler 5
    net = gnet.ForceNetwork(pos=np.zeros((6, 2)), i=[0, 1, 3], j=[1, 2, 4], stiffness=[1, 2, 1])
    with pytest.raises(FloatingNodesError, match=r"3 node\(s\) in 2 cluster\(s\).*nodes 3, 4, 5") as err:
        laplacian.solve(net, {0: 1.0, 2: 0.0})
    assert err.value.nodes.tolist() == [3, 4, 5]
    sol = laplacian.solve(net, {0: 1.0, 2: 0.0}, on_floating="exclude")
    assert sol.meta["floating"] == [3, 4, 5]
    assert np.isnan(sol.displacement[3:]).all()
    assert sol.force[2] == 0.0
    # series springs 1 and 2: y1 = (1*1 + 2*0)/3, force 2/3 through both
    np.testing.assert_allclose(sol.force[:2], [2 / 3, 2 / 3], rtol=1e-14)
    assert np.all(np.isfinite(laplacian.kcl_residual(sol)))


def test_spice_netlist_reproduces_solution(tmp_path):
    net = random_network(7, n=15, extra=15)
    fixed = {0: 1.0, 5: 0.0}
    text = laplacian.to_spice(net, fixed, tmp_path / "net.cir")
    assert (tmp_path / "net.cir").read_text() == text
    # an independent nodal analysis of the netlist text alone
    res = re.findall(r"^R\d+ n(\d+) n(\d+) (\S+)$", text, flags=re.M)
    src = re.findall(r"^V\d+ n(\d+) 0 DC (\S+)$", text, flags=re.M)
    assert len(res) == net.n_edges and len(src) == 2 and text.rstrip().endswith(".end")
    g = np.zeros((15, 15))
    for a, b, r in res:
        a, b, c = int(a), int(b), 1 / float(r)
        g[a, a] += c
        g[b, b] += c
        g[a, b] -= c
        g[b, a] -= c
    fixed_idx = np.array([int(n) for n, _ in src])
    fixed_v = np.array([float(v) for _, v in src])
    free = np.setdiff1d(np.arange(15), fixed_idx)
    v = np.linalg.solve(g[np.ix_(free, free)], -g[np.ix_(free, fixed_idx)] @ fixed_v)
    sol = laplacian.solve(net, fixed)
    np.testing.assert_allclose(sol.displacement[free], v, rtol=1e-12)


def test_bad_input():
    net = random_network(0, n=5, extra=3)
    with pytest.raises(ValueError, match="fixed: no node is fixed"):
        laplacian.solve(net, {})
    with pytest.raises(ValueError, match="fixed: key 0 names node 9, but there are only 5 "
                                         "nodes \\(valid indices 0..4"):
        laplacian.solve(net, {9: 1.0})
    with pytest.raises(ValueError, match="fixed values: 1 NaN"):
        laplacian.solve(net, {0: np.nan, 1: 0.0})
    with pytest.raises(ValueError, match="fixed: expected a mapping"):
        laplacian.solve(net, [0, 1])
    with pytest.raises(ValueError, match="method: unknown solver 'lu'"):
        laplacian.solve(net, {0: 1.0}, method="lu")
    with pytest.raises(ValueError, match="on_floating: expected one of"):
        laplacian.solve(net, {0: 1.0}, on_floating="ignore")
    solver = LaplacianSolver(net.n_nodes, net.i, net.j, [0, 1])
    with pytest.raises(ValueError, match="stiffness: 1 value\\(s\\) are not positive"):
        solver.solve(np.r_[-1.0, np.ones(net.n_edges - 1)], [1.0, 0.0])
    with pytest.raises(ValueError, match="stiffness: 1 NaN"):
        solver.solve(np.r_[np.nan, np.ones(net.n_edges - 1)], [1.0, 0.0])
    with pytest.raises(ValueError, match="solver: it was set up for other fixed nodes"):
        laplacian.solve(net, {0: 1.0}, solver=solver)
    with pytest.raises(ValueError, match="kcl_residual: the network has no displacements"):
        laplacian.kcl_residual(net)
    with pytest.raises(TypeError, match="solve: expected a ForceNetwork"):
        laplacian.solve("net", {0: 1.0})


CHAIN = gnet.ForceNetwork(pos=[[0, 0], [0, 1], [0, 2], [0, 3]], i=[0, 1, 2], j=[1, 2, 3])


@pytest.mark.parametrize("method", ["cholmod", "splu", "amg"])
@pytest.mark.parametrize("k", [1e308, 1e-308, 1.0])
def test_extreme_stiffness_is_rescaled(method, k):
    """A chain of three equal springs pinned at 1 and 0 divides evenly, whatever the
    spring constant: y is invariant under k -> c k (1e308 used to give [1, 0, 0, 0] and
    a NaN residual)."""
    sol = laplacian.solve(CHAIN.replace(stiffness=[k] * 3), {0: 1.0, 3: 0.0}, method=method)
    np.testing.assert_allclose(sol.displacement, [1, 2 / 3, 1 / 3, 0], rtol=1e-12, atol=1e-15)
    assert np.isfinite(sol.meta["residual"]) and sol.meta["residual"] < 1e-12
    np.testing.assert_allclose(sol.force, [k / 3] * 3, rtol=1e-12)  # k Δy, not the scaled k
    assert np.abs(laplacian.kcl_residual(sol)).max() <= 1e-12 * k


def test_stiffness_ratio_beyond_double_precision_is_refused():
    with pytest.raises(ValueError, match="span too many decades .*from 1e-300 to 1e\\+300"):
        laplacian.solve(CHAIN.replace(stiffness=[1e300, 1e-300, 1.0]), {0: 1.0, 3: 0.0})


@pytest.mark.parametrize("fixed, match", [
    ({0: 1.0, 2.7: 0.0}, "fixed: key 1 is 2.7, not a node index"),
    ({True: 1.0, 3: 0.0}, "fixed: key 0 is True, not a node index"),
    ({"a": 1.0, 3: 0.0}, "fixed: key 0 is 'a', not a node index; expected integers 0..3"),
    ({0: 1.0, -1: 0.0}, "fixed: key 1 names node -1, but node indices count from 0 and "
                        "never wrap around"),
    ({0: 1.0, 7: 0.0}, "fixed: key 1 names node 7, but there are only 4 nodes"),
    ({0: 1.0, 3: "x"}, "fixed values: expected numbers"),
    (([0, 3], [1.0, 0.0, 2.0]), "fixed values: expected one value or 2"),
    ((np.array([True, False, False, True]), 0.0), "fixed indices: got booleans"),
])
def test_solve_refuses_bad_fixed_nodes(fixed, match):
    with pytest.raises(ValueError, match=match):
        laplacian.solve(CHAIN, fixed)


@pytest.mark.parametrize("args, match", [
    ((4, [0, 1, 2], [1, 2, 3], [0, -1]), "fixed_nodes: entry 1 names node -1, but node "
                                         "indices count from 0 and never wrap around"),
    ((4, [0, 1, 2], [1, 2, 3], [0, 7]), "fixed_nodes: entry 1 names node 7, but there are "
                                        "only 4 nodes \\(valid indices 0..3"),
    ((4, [0, 1, 2], [1, 2, 3], [0, 2.7]), "fixed_nodes: entry 1 is 2.7, not a node index"),
    ((4, [0, 1, 2], [1, 2, 3], [0, True]), "fixed_nodes: entry 1 is True, not a node index"),
    ((4, [0, 1, 2], [1, 2, 9], [0, 3]), "j: edge 2 names node 9, but there are only 4 nodes"),
    ((4, [0, 1, -2], [1, 2, 3], [0, 3]), "i: edge 2 names node -2"),
    ((4, [0, 1, 2], [1, 2], [0, 3]), "i, j: 3 edge start\\(s\\) but 2 end\\(s\\)"),
    ((4, [0, 1, 2], [1, 2, 3], []), "fixed_nodes: no node is fixed"),
    ((4, [0, 1, 2], [1, 2, 3], [0, 0]), "fixed_nodes: a node is listed twice"),
    ((-3, [0, 1, 2], [1, 2, 3], [0, 3]), "n_nodes: expected an integer >= 1, got -3"),
    (("4", [0, 1, 2], [1, 2, 3], [0, 3]), "n_nodes: expected an integer, got '4'"),
])
def test_solver_refuses_bad_nodes_at_the_door(args, match):
    with pytest.raises(ValueError, match=match):
        LaplacianSolver(*args)


def test_integral_float_nodes_are_accepted():
    a = LaplacianSolver(4, [0, 1, 2], [1, 2, 3], [0.0, 3.0]).solve([1, 1, 1], [1.0, 0.0])
    b = laplacian.solve(CHAIN, {0.0: 1.0, np.int32(3): 0.0}).displacement
    np.testing.assert_allclose(a, [1, 2 / 3, 1 / 3, 0], rtol=1e-14)
    np.testing.assert_array_equal(a, b)


def test_nested_dissection_is_a_permutation_and_gives_the_same_solution():
    lx, ly = 32, 40
    net = lattice.geometry(lx, ly).replace(stiffness=np.random.default_rng(3).uniform(0.1, 1, 2 * lx * (ly - 1)))
    fixed = lattice.fixed_nodes(lx, ly)
    yd = np.r_[np.full(lx, ly - 1.0), np.zeros(lx)]
    nd = LaplacianSolver(net.n_nodes, net.i, net.j, fixed, pos=net.pos, ordering="nd")
    order = nd.elimination_order()
    assert np.array_equal(np.sort(order), np.arange(nd.n_free))
    amd = LaplacianSolver(net.n_nodes, net.i, net.j, fixed, ordering="amd")
    np.testing.assert_allclose(nd.solve(net.stiffness, yd), amd.solve(net.stiffness, yd), rtol=1e-12)
    with pytest.raises(ValueError, match="ordering='nd' needs the node positions"):
        LaplacianSolver(net.n_nodes, net.i, net.j, fixed, ordering="nd")
    with pytest.raises(ValueError, match="ordering: expected one of"):
        LaplacianSolver(net.n_nodes, net.i, net.j, fixed, ordering="metis")


def test_kirchhoff_checks_detect_violations():
    # KVL holds by construction for a displacement-based solve (f = k Δy); the checks
    # must still catch forces that no single displacement field produces.
    sol = laplacian.solve(random_network(5), {0: 1.0, 9: 0.0})
    assert np.abs(laplacian.kvl_residual(sol)).max() < 1e-14
    assert np.abs(laplacian.loop_residual(sol)).max() < 1e-12
    force = sol.force.copy()
    force[3] += 0.01  # one spring carries a force its strain does not give
    bad = sol.with_forces(force)
    assert laplacian.kvl_residual(bad)[3] == pytest.approx(0.01)
    assert np.abs(laplacian.loop_residual(bad)).max() == pytest.approx(0.01 / sol.stiffness[3])
    kcl = laplacian.kcl_residual(bad)
    assert np.abs(kcl).max() == pytest.approx(0.01)  # and force balance fails at its ends


def test_kcl_on_forces_from_an_independent_dense_solve():
    net = random_network(6, n=40, extra=60)
    fixed_idx, fixed_v = np.array([0, 11, 23]), np.array([1.0, 0.0, -0.5])
    lap = laplacian.laplacian_matrix(net).toarray()
    free = np.setdiff1d(np.arange(net.n_nodes), fixed_idx)
    y = np.empty(net.n_nodes)
    y[fixed_idx] = fixed_v
    y[free] = np.linalg.solve(lap[np.ix_(free, free)], -lap[np.ix_(free, fixed_idx)] @ fixed_v)
    dense = net.with_forces(net.stiffness * (y[net.i] - y[net.j]), y,
                            fixed=np.isin(np.arange(net.n_nodes), fixed_idx))
    sol = laplacian.solve(net, (fixed_idx, fixed_v))
    np.testing.assert_allclose(sol.force, dense.force, rtol=1e-10, atol=1e-12)
    assert np.abs(laplacian.kcl_residual(dense)).max() < 1e-12


@pytest.mark.parametrize("method, eliminate", [("cholmod", "none"), ("splu", "none"),
                                               ("cholmod", "independent")])
def test_a_self_loop_adds_nothing(method, eliminate):
    # a spring from a node to itself is never stretched: the solution is that of the
    # network without it, as B^T diag(k) B says (B's row of the loop is zero)
    i, j = np.array([0, 1, 2, 1, 3]), np.array([1, 2, 3, 3, 4])
    k = np.array([1.0, 2.0, 0.5, 1.5, 1.0])
    args = dict(method=method, eliminate=eliminate)
    plain = LaplacianSolver(5, i, j, [0, 4], **args).solve(k, [1.0, 0.0])
    looped = LaplacianSolver(5, np.r_[i, 2, 1], np.r_[j, 2, 1], [0, 4], **args).solve(
        np.r_[k, 5.0, 7.0], [1.0, 0.0])
    np.testing.assert_allclose(looped, plain, rtol=1e-14)
    # the hand-solved chain 0-1-2-3-4 with 1-3 in parallel to 1-2-3 (series 2 and 0.5:
    # 0.4), then 1.5: 1.9 between 1 and 3; 1, 1.9, 1 in series from y=1 to y=0
    g = 1 / (1 / 1.0 + 1 / 1.9 + 1 / 1.0)
    np.testing.assert_allclose(plain[1], 1 - g / 1.0, rtol=1e-13)
    np.testing.assert_allclose(plain[3], g / 1.0, rtol=1e-13)

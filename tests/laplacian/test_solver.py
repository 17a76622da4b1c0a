"""LaplacianSolver and solve: re-solves against cold solves, plain spsolve, input checks
at the door, extreme stiffnesses rescaled, self-loops, resolve_forces bit for bit, and the
two construction steps (NodeSplit, ReducedSystem) on their own."""

import dataclasses
import re

import numpy as np
import pytest
import scipy.sparse.linalg as spla

import gnet
from gnet import laplacian, lattice
from gnet.laplacian import LaplacianSolver, laplacian_matrix
from gnet.laplacian.solver import NodeSplit, ReducedSystem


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
    assert re.search(r"LaplacianSolver\(method='cholmod', ordering='amd', nodes=320, free=288",
                     repr(solver))
    # the same solver through lattice.elastic
    a = lattice.elastic(lx, ly, dist="uniform-k", seed=1, solver=solver)
    b = lattice.elastic(lx, ly, dist="uniform-k", seed=1)
    np.testing.assert_allclose(a.force, b.force, rtol=1e-11)


@pytest.mark.parametrize("ordering", ["amd", "nd"])
def test_lattice_solve_matches_plain_spsolve(ordering):
    lx, ly = 24, 60
    kl, kr, _ = lattice.draw_springs(lx, ly, "uniform-k", seed=5)
    net = lattice.geometry(lx, ly)
    k = np.column_stack([kl.ravel(), kr.ravel()]).ravel()
    fixed = lattice.fixed_nodes(lx, ly)
    values = np.concatenate([np.full(lx, ly - 1.0), np.zeros(lx)])
    solver = LaplacianSolver(net.n_nodes, net.i, net.j, fixed, pos=net.pos, ordering=ordering)
    y = solver.solve(k, values)
    # plain: the full Laplacian from the incidence matrix, sliced, spsolve
    L = laplacian_matrix(net.replace(stiffness=k)).tocsr()
    free = np.setdiff1d(np.arange(net.n_nodes), fixed)
    y_ref = spla.spsolve(L[free][:, free].tocsc(), -(L[free][:, fixed] @ values))
    np.testing.assert_allclose(y[free], y_ref, rtol=1e-10, atol=0)


def test_bad_input(random_network):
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
    spring constant: y is invariant under k -> c k, and near the float limits (1e308,
    1e-308) the displacements, the residual and the forces k Δy stay finite."""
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


@pytest.mark.parametrize("eliminate", ["none", "independent"])
def test_resolve_forces_is_solve_bit_for_bit(eliminate):
    lx, ly = 16, 30
    geo = lattice.geometry(lx, ly)
    fixed = lattice.fixed_nodes(lx, ly)
    a = LaplacianSolver(geo.n_nodes, geo.i, geo.j, fixed, pos=geo.pos, method="cholmod",
                        eliminate=eliminate)
    b = LaplacianSolver(geo.n_nodes, geo.i, geo.j, fixed, pos=geo.pos, method="cholmod",
                        eliminate=eliminate)
    yd = np.r_[np.full(lx, ly - 1.0), np.zeros(lx)]
    rng = np.random.default_rng(2)
    for _ in range(3):  # re-solves too: the values copied in place into CHOLMOD's matrix
        k = rng.uniform(1e-3, 1, geo.n_edges)
        k /= 2 * k.max()  # max 1/2: in [1/4, 1), what solve() leaves unscaled
        y0 = a.solve(k, yd)
        y1, force = b.resolve_forces(k, yd)
        np.testing.assert_array_equal(y1, y0)
        np.testing.assert_array_equal(force, k * (y0[geo.i] - y0[geo.j]))
        assert b.residual == a.residual < 1e-12 and b.n_solves == a.n_solves



# ------------------------------------------------ the two construction steps
def _with_a_floating_pair(random_network):
    """A connected random graph plus nodes 60, 61 joined only to each other (a floating
    pair) and node 62 on no edge at all (a rattler)."""
    net = random_network(4)
    return (63, np.r_[net.i, 60], np.r_[net.j, 61], np.r_[net.stiffness, 2.0],
            np.array([0, 5, 9]), np.r_[net.pos, [[0.1, 0.2], [0.3, 0.4], [0.5, 0.6]]])


def test_node_split_partitions_the_nodes(random_network):
    n, i, j, _, fixed, pos = _with_a_floating_pair(random_network)
    split = NodeSplit.checked(n, i, j, fixed, on_floating="exclude", pos=pos)
    assert np.array_equal(split.floating, [60, 61, 62])
    assert np.array_equal(split.free_nodes, np.setdiff1d(np.arange(60), fixed))  # increasing
    assert np.array_equal(split.fixed_nodes, fixed) and split.n_nodes == n
    every = np.concatenate([split.fixed_nodes, split.free_nodes, split.floating])
    assert np.array_equal(np.sort(every), np.arange(n))  # each node in exactly one part
    with pytest.raises(dataclasses.FrozenInstanceError):
        split.free_nodes = split.free_nodes[:3]
    with pytest.raises(laplacian.FloatingNodesError):
        NodeSplit.checked(n, i, j, fixed)
    with pytest.raises(ValueError, match="fixed_nodes: a node is listed twice"):
        NodeSplit.checked(n, i, j, [0, 0])
    with pytest.raises(ValueError, match="on_floating: expected one of"):
        NodeSplit.checked(n, i, j, fixed, on_floating="ignore")
    # the solver made from the same arguments has this split
    solver = LaplacianSolver(n, i, j, fixed, on_floating="exclude", pos=pos)
    assert np.array_equal(solver.floating, split.floating)
    assert np.array_equal(np.sort(solver.free_nodes), split.free_nodes)


@pytest.mark.parametrize("method, ordering", [("cholmod", "amd"), ("cholmod", "nd"),
                                              ("splu", "amd")])
def test_reduced_system_of_a_split_is_the_reduced_laplacian(random_network, method,
                                                            ordering):
    """The system of a split, made by its own constructor, is L_FF of the Laplacian
    built from the incidence matrix (rows in its free_nodes order: CHOLMOD's elimination
    order or increasing), and it solves like the solver of the same arguments."""
    n, i, j, k, fixed, pos = _with_a_floating_pair(random_network)
    split = NodeSplit.checked(n, i, j, fixed, on_floating="exclude", pos=pos)
    system = ReducedSystem(split, method=method, ordering=ordering)
    free = system.free_nodes
    assert np.array_equal(np.sort(free), split.free_nodes)
    assert np.array_equal(free, split.free_nodes) == (method == "splu")  # CHOLMOD renumbers
    net = gnet.ForceNetwork(pos=pos, i=i, j=j, stiffness=k)
    L = laplacian_matrix(net).toarray()
    np.testing.assert_allclose(system.matrix(k).toarray(), L[np.ix_(free, free)], rtol=1e-15)
    assert system.nnz == np.count_nonzero(np.tril(L[np.ix_(free, free)]))
    solver = LaplacianSolver(n, i, j, fixed, method=method, ordering=ordering,
                             on_floating="exclude", pos=pos)
    assert np.array_equal(solver.free_nodes, free)  # the same analysis, the same order


def test_reduced_system_takes_resolved_options_only(random_network):
    n, i, j, _, fixed, _ = _with_a_floating_pair(random_network)
    split = NodeSplit.checked(n, i, j, fixed, on_floating="exclude")
    with pytest.raises(ValueError, match="method: expected a backend of .*got 'auto'"):
        ReducedSystem(split, method="auto", ordering="amd")
    with pytest.raises(ValueError, match="ordering: expected 'amd', or 'nd' with positions, "
                                         "got 'nd'"):
        ReducedSystem(split, method="cholmod", ordering="nd")  # no positions in the split
    with pytest.raises(ValueError, match="got 'auto'"):
        ReducedSystem(split, method="cholmod", ordering="auto")
    bare = ReducedSystem(split, method="cholmod", ordering="amd", keep_edges=False)
    assert bare.i is None and bare.j is None
    with pytest.raises(ValueError, match="keep_edges=False .* make it with keep_edges=True"):
        bare.matrix(np.ones(i.size))
    # without its edge list, the same system: CHOLMOD's order and the entries
    full = ReducedSystem(split, method="cholmod", ordering="amd")
    assert np.array_equal(bare.free_nodes, full.free_nodes) and bare.nnz == full.nnz

"""The Kirchhoff view: KCL and KVL hold to round-off on solved networks, on forces from
an independent dense solve, and the checks catch forces no displacement field gives."""

import numpy as np
import pytest

from gnet import laplacian


@pytest.mark.parametrize("method", ["cholmod", "splu", "amg"])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_kirchhoff_laws_to_round_off(method, seed, random_network):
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


def test_kirchhoff_checks_detect_violations(random_network):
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


def test_kcl_on_forces_from_an_independent_dense_solve(random_network):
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


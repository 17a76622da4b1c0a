"""The matrices: the weighted Laplacian against networkx's, and a dense solve of it."""

import networkx as nx
import numpy as np

from gnet import laplacian, lattice
from gnet.laplacian import LaplacianSolver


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


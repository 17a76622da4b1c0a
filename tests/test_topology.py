"""The force network's shape (issue 24): persistence diagrams of the force filtration and
force-chain communities, checked against hand-drawn networks with known homology, the Euler
characteristic counted independently at every threshold, connected components, exact
scalings and relabellings, and the modularity recomputed from its definition."""

from pathlib import Path

import networkx as nx
import numpy as np
import pytest
from scipy import sparse
from scipy.sparse import csgraph

from gnet.analysis.communities import communities, community_sizes
from gnet.analysis.persistence import diagram_distance, force_graph, persistence
from gnet.io import read_packing
from gnet.network import ForceNetwork

DATA = Path(__file__).resolve().parents[1] / "data"
FIXTURES = {
    "P1": (DATA / "gnet" / "P1", {}),
    "spheres_3d": (DATA / "mercury_real" / "spheres_3d", {"periodic_x": True,
                                                          "periodic_y": True}),
}


@pytest.fixture(scope="module", params=list(FIXTURES))
def packing(request):
    path, opts = FIXTURES[request.param]
    return read_packing(path, **opts)


def wheel() -> ForceNetwork:
    """A hexagon rim of force 10 around a hub (node 6) joined by spokes of forces 5, 4, 3,
    2, 1, 0.5 in order round the rim."""
    ang = np.arange(6) * np.pi / 3
    pos = np.vstack([np.column_stack([np.cos(ang), np.sin(ang)]), [[0.0, 0.0]]])
    rim_i, rim_j = np.arange(6), (np.arange(6) + 1) % 6
    i = np.concatenate([rim_i, np.full(6, 6)])
    j = np.concatenate([rim_j, np.arange(6)])
    f = np.concatenate([np.full(6, 10.0), [5, 4, 3, 2, 1, 0.5]])
    return ForceNetwork(pos=pos, i=i, j=j, force=f)


def random_network(seed: int, n: int = 40, dim: int = 2) -> ForceNetwork:
    """A random geometric graph with random forces (some zero: not force-bearing)."""
    rng = np.random.default_rng(seed)
    pos = rng.uniform(0, 4, (n, dim))
    d = np.linalg.norm(pos[:, None] - pos[None], axis=-1)
    i, j = np.nonzero(np.triu(d < 1.1, 1))
    f = rng.exponential(1.0, len(i)) * (rng.uniform(size=len(i)) > 0.15)
    return ForceNetwork(pos=pos, i=i, j=j, force=f)


def diagram_set(p, dim, normalized=False):
    return sorted(map(tuple, np.round(p.points(dim, normalized=normalized), 12)))


# ------------------------------------------------------------------ persistence
def test_wheel_has_the_hand_computed_diagrams():
    p = persistence(wheel())
    assert diagram_set(p, 0) == [(10.0, 0.0)]  # one component, from the rim on
    assert diagram_set(p, 1) == [(10.0, 0.5)]  # the rim's loop, filled by the last spoke
    assert diagram_set(p, 2) == []
    g = persistence(wheel(), triangles=False)  # no triangle fills anything
    assert diagram_set(g, 1) == [(0.5, 0.0), (1.0, 0.0), (2.0, 0.0), (3.0, 0.0), (4.0, 0.0),
                                 (10.0, 0.0)]
    assert g.diagram.loc[g.diagram["dimension"] == 1, "essential"].all()
    assert p.betti_at(0.7) == (1, 1, 0) and p.betti_at(0.5) == (1, 0, 0)
    assert g.betti_at(0.5) == (1, 6, 0)  # E - V + 1 = 12 - 7 + 1
    assert p.total(1, normalized=False) == pytest.approx(9.5)
    assert p.fbar == pytest.approx((60 + 15.5) / 12)


def test_hollow_tetrahedron_is_a_void():
    """K4 in 3D: four triangles and no solid, so beta2 = 1 from the weakest contact on."""
    pos = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
    i, j = np.array([0, 0, 0, 1, 1, 2]), np.array([1, 2, 3, 2, 3, 3])
    p = persistence(ForceNetwork(pos=pos, i=i, j=j, force=np.arange(6.0, 0, -1)))
    assert diagram_set(p, 2) == [(1.0, 0.0)]
    assert p.betti_at(1.0) == (1, 0, 1)


def test_two_separate_triangles_are_two_components_with_their_births():
    pos = np.array([[0, 0], [1, 0], [0, 1], [5, 0], [6, 0], [5, 1]], float)
    i, j = np.array([0, 1, 2, 3, 4, 5]), np.array([1, 2, 0, 4, 5, 3])
    f = np.array([3.0, 2.0, 1.0, 7.0, 0.5, 0.25])
    p = persistence(ForceNetwork(pos=pos, i=i, j=j, force=f))
    # the second triangle's first contact (7) is born first; the first triangle's (3) is a
    # second component; vertex 5 joins at 0.5 (zero length, dropped)
    assert diagram_set(p, 0) == [(3.0, 0.0), (7.0, 0.0)]
    assert diagram_set(p, 1) == []  # both loops are filled at once


def independent_counts(net, f):
    """(V, E, T) of the superlevel complex at threshold f, counted with networkx."""
    i, j, force = force_graph(net)
    g = nx.Graph()
    g.add_edges_from((a, b) for a, b, x in zip(i, j, force) if x >= f)
    return g.number_of_nodes(), g.number_of_edges(), sum(nx.triangles(g).values()) // 3


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("dim", [2, 3])
def test_euler_characteristic_at_every_threshold(seed, dim):
    net = random_network(seed, dim=dim)
    p = persistence(net)
    forces = np.unique(force_graph(net)[2])
    assert len(p.betti) == len(forces)
    for f in forces:
        v, e, t = independent_counts(net, f)
        b0, b1, b2 = p.betti_at(f)
        assert v - e + t == b0 - b1 + b2, f
    g = persistence(net, triangles=False)
    for f in forces:
        v, e, _ = independent_counts(net, f)
        b0, b1, b2 = g.betti_at(f)
        assert b2 == 0 and v - e == b0 - b1, f


def components(net, walls="exclude"):
    i, j, _ = force_graph(net, walls)
    nodes = np.unique(np.concatenate([i, j]))
    adj = sparse.coo_matrix((np.ones(len(i)), (i, j)), shape=(net.n_nodes,) * 2)
    _, lab = csgraph.connected_components(adj, directed=False)
    return len(np.unique(lab[nodes]))


def test_beta0_at_the_lowest_threshold_counts_the_components(packing):
    for walls in ("exclude", "nodes"):
        p = persistence(packing, walls=walls)
        lowest = p.betti["threshold"].min()
        assert p.betti_at(lowest)[0] == components(packing, walls)
        assert p.summary()["betti"].iloc[0] == components(packing, walls)
        assert p.betti["beta0"].iloc[-1] == components(packing, walls)


def test_real_packings_obey_euler_at_every_threshold(packing):
    p = persistence(packing)
    b = p.betti
    assert (b["vertices"] - b["edges"] + b["triangles"]
            == b["beta0"] - b["beta1"] + b["beta2"]).all()
    sampled = b["threshold"].to_numpy()[:: max(1, len(b) // 25)]
    for f in sampled:  # the complex counted independently, not from the library
        v, e, t = independent_counts(packing, f)
        b0, b1, b2 = p.betti_at(f)
        assert v - e + t == b0 - b1 + b2


@pytest.mark.parametrize("c", [1e-3, 2.5, 1e4])
def test_scaled_forces_scale_the_diagram(packing, c):
    p = persistence(packing)
    q = persistence(packing.with_forces(np.asarray(packing.force) * c))
    for k in range(3):
        np.testing.assert_allclose(q.points(k, normalized=False),
                                   c * p.points(k, normalized=False), rtol=1e-12)
        np.testing.assert_allclose(q.points(k), p.points(k), rtol=1e-12, atol=1e-12)
        assert diagram_distance(p, q, k) == pytest.approx(0.0, abs=1e-9)
    assert q.fbar == pytest.approx(c * p.fbar, rel=1e-12)


def test_node_order_does_not_change_the_diagram():
    net = random_network(7, n=60)
    perm = np.random.default_rng(1).permutation(net.n_nodes)
    inv = np.argsort(perm)
    shuffled = ForceNetwork(pos=net.pos[perm], i=inv[net.j][::-1], j=inv[net.i][::-1],
                            force=net.force[::-1])
    a, b = persistence(net), persistence(shuffled)
    for k in range(3):
        assert diagram_set(a, k) == diagram_set(b, k)


def test_walls_as_nodes_join_the_chains_that_end_on_them():
    p1 = read_packing(DATA / "gnet" / "P1")
    i, j, _ = force_graph(p1, "nodes")
    walls = np.flatnonzero(np.isin(p1.kind, (3, 4)))
    assert np.isin(walls, np.concatenate([i, j])).all()
    i, j, _ = force_graph(p1, "exclude")
    assert not np.isin(walls, np.concatenate([i, j])).any()


def test_distances_between_hand_diagrams():
    p = persistence(wheel())
    empty = persistence(ForceNetwork(pos=np.zeros((2, 2)) + [[0, 0], [1, 0]],
                                     i=np.array([0]), j=np.array([1]), force=np.array([1.0])))
    # the wheel's one loop (10, 0.5) against no loop: matched to the diagonal, half its life
    assert diagram_distance(p, empty, 1, normalized=False) == pytest.approx(4.75)
    assert diagram_distance(p, empty, 1, metric="wasserstein",
                            normalized=False) == pytest.approx(4.75)
    assert diagram_distance(p, p, 1, metric="wasserstein") == 0.0


def test_persistence_refuses_bad_input():
    net = wheel()
    with pytest.raises(ValueError, match="walls: expected one of"):
        persistence(net, walls="ignore")
    with pytest.raises(ValueError, match="no force-bearing contact"):
        persistence(net.with_forces(np.zeros(net.n_edges)))
    unsolved = ForceNetwork(pos=net.pos, i=net.i, j=net.j)  # forces 0 until solved
    with pytest.raises(ValueError, match="no force-bearing contact"):
        persistence(unsolved)
    with pytest.raises(ValueError, match="metric: expected"):
        diagram_distance(persistence(net), persistence(net), 0, metric="l2")


# ------------------------------------------------------------------ communities
def two_chains(offset=0.0):
    pos = np.array([[0, 0], [0, 1], [0, 2], [0, 3], [4, 0], [4, 1], [4, 2]], float)
    pos[:, 0] += offset
    i, j = np.array([0, 1, 2, 4, 5]), np.array([1, 2, 3, 5, 6])
    return ForceNetwork(pos=pos, i=i, j=j, force=np.array([1.0, 1.5, 1.2, 0.9, 1.4]))


@pytest.mark.parametrize("gamma", [0.0, 0.3, 0.7])
def test_two_disconnected_chains_are_two_communities(gamma):
    c = communities(two_chains(), gamma=gamma)
    assert c.labels.tolist() == [0, 0, 0, 0, 1, 1, 1]
    t = c.table
    assert t["size"].tolist() == [4, 3] and t["contacts"].tolist() == [3, 2]
    np.testing.assert_allclose(t["mean_force"], [3.7 / 3, 2.3 / 2])
    # straight chains: R_g of 4 and 3 equally spaced points, anisotropy 1
    np.testing.assert_allclose(t["gyration_radius"], [np.sqrt(5 / 4), np.sqrt(2 / 3)])
    np.testing.assert_allclose(t["anisotropy"], [1.0, 1.0])


def test_a_weak_link_splits_a_chain_and_single_particles_have_no_shape():
    net = two_chains()
    f = np.array([1.0, 0.01, 1.2, 0.9, 1.4])  # the chain's middle contact is weak
    c = communities(net.with_forces(f), gamma=1.0)
    assert len(set(c.labels[:4].tolist())) == 2
    square = ForceNetwork(pos=np.array([[0, 0], [1, 0], [1, 1], [0, 1], [9, 9]], float),
                          i=np.array([0, 1, 2, 3, 3]), j=np.array([1, 2, 3, 0, 4]),
                          force=np.array([2.0, 2.0, 2.0, 2.0, 0.01]))
    s = communities(square, gamma=1.0)
    t = s.table.set_index("community")
    big, lone = s.labels[0], s.labels[4]
    assert t.loc[big, "size"] == 4 and t.loc[lone, "size"] == 1
    assert t.loc[big, "anisotropy"] == pytest.approx(0.0, abs=1e-12)  # a square is round
    assert t.loc[big, "gyration_radius"] == pytest.approx(np.sqrt(0.5))
    assert t.loc[lone, "gyration_radius"] == 0.0 and t.loc[lone, "anisotropy"] == 0.0
    assert t.loc[lone, "mean_force"] == pytest.approx(0.01)  # its particle's one contact


def modularity(net, labels, gamma):
    """Q from its definition, a dense double sum over the particle pairs."""
    i, j, f = force_graph(net)
    n = net.n_nodes
    w = np.zeros((n, n))
    a = np.zeros((n, n))
    np.add.at(w, (i, j), f)
    np.add.at(w, (j, i), f)
    np.add.at(a, (i, j), 1.0)
    np.add.at(a, (j, i), 1.0)
    same = (labels[:, None] == labels[None, :]) & (labels[:, None] >= 0)
    return ((w - gamma * f.mean() * a) * same).sum() / w.sum()


def test_modularity_is_the_geographical_null_model(packing):
    for gamma in (0.5, 1.0, 1.5):
        c = communities(packing, gamma=gamma)
        assert c.modularity == pytest.approx(modularity(packing, c.labels, gamma), rel=1e-12)
        # better than the trivial partitions: singletons (Q = 0), whole components (1 − γ)
        assert c.modularity > max(0.0, 1.0 - gamma)
        assert c.table["size"].sum() == (c.labels >= 0).sum()


def test_labels_do_not_depend_on_the_node_order(packing):
    c = communities(packing)
    perm = np.random.default_rng(3).permutation(packing.n_nodes)
    inv = np.argsort(perm)
    order = np.random.default_rng(4).permutation(packing.n_edges)
    shuffled = packing.replace(pos=packing.pos[perm], kind=packing.kind[perm],
                               radius=None if packing.radius is None else packing.radius[perm],
                               id=None if packing.id is None else packing.id[perm],
                               i=inv[packing.i][order], j=inv[packing.j][order],
                               force=packing.force[order], overlap=None, ft=None,
                               stiffness=None)
    s = communities(shuffled)
    np.testing.assert_array_equal(s.labels[inv], c.labels)
    assert s.modularity == pytest.approx(c.modularity, rel=1e-12)


def test_a_community_across_the_periodic_boundary_is_measured_whole():
    plain = communities(two_chains(offset=1.0).replace(box_x=8.0))
    # the first chain laid along x across the boundary (x = 7, 0, 1, 2 with L = 8)
    pos = np.array([[7.0, 0], [0.0, 0], [1.0, 0], [2.0, 0], [4, 3], [4, 4], [4, 5]])
    row = two_chains().replace(pos=pos, box_x=8.0)
    across = communities(row)
    np.testing.assert_allclose(across.table["gyration_radius"], plain.table["gyration_radius"])
    np.testing.assert_allclose(across.table["anisotropy"], plain.table["anisotropy"])


def test_community_sizes_over_gamma():
    net = read_packing(DATA / "gnet" / "P1")
    sizes = community_sizes(net, [0.25, 1.0, 4.0])
    per = sizes.groupby("gamma")["count"].sum()
    assert per.is_monotonic_increasing  # a larger resolution, more and smaller ones
    for _, d in sizes.groupby("gamma"):
        assert (d["size"] * d["count"]).sum() == len(np.unique(force_graph(net)[:2]))
        assert (d["communities"] == d["count"].sum()).all()


def test_communities_refuse_bad_input():
    net = two_chains()
    with pytest.raises(ValueError, match="gamma: expected a finite number >= 0"):
        communities(net, gamma=-1.0)
    with pytest.raises(ValueError, match="no force-bearing contact"):
        communities(net.with_forces(np.zeros(net.n_edges)))


# ------------------------------------------------------------------ gnet analyze
def test_analyze_writes_what_the_library_computes(tmp_path):
    import pandas as pd

    from gnet.cli import main

    paths = [DATA / "gnet" / "P1", DATA / "gnet" / "P10"]
    out = tmp_path / "shape"
    assert main(["analyze", *map(str, paths), "--topology", "--communities", "0.5,1",
                 "--no-figures", "--out", str(out)]) == 0
    parts = pd.read_csv(out / "particles.csv")
    comm = pd.read_csv(out / "communities.csv")
    topo = pd.read_csv(out / "topology.csv")
    dist = pd.read_csv(out / "persistence_distances.csv")
    diag = pd.read_csv(out / "persistence.csv")
    nets = {p.name: read_packing(p) for p in paths}
    for label, net in nets.items():
        rows = parts[parts["packing"] == label]
        first = communities(net, gamma=0.5)
        np.testing.assert_array_equal(rows["community"], first.labels[rows["node"]])
        got = comm[(comm["packing"] == label) & (comm["gamma"] == 1.0)]
        want = communities(net, gamma=1.0).table
        np.testing.assert_allclose(got[want.columns].to_numpy(float),
                                   want.to_numpy(float), rtol=1e-13)
        for name, triangles in (("flag", True), ("graph", False)):
            p = persistence(net, triangles=triangles)
            t = topo[(topo["packing"] == label) & (topo["complex"] == name)]
            np.testing.assert_array_equal(t["betti"], p.summary()["betti"])
            d = diag[(diag["packing"] == label) & (diag["complex"] == name)]
            np.testing.assert_allclose(d[["birth", "death"]].to_numpy(),
                                       p.diagram[["birth", "death"]].to_numpy(), rtol=1e-15)
    a, b = persistence(nets["P1"]), persistence(nets["P10"])
    row = dist[(dist["complex"] == "flag") & (dist["dimension"] == 1)]
    assert row["packing"].tolist() == ["P10"] and row["previous"].tolist() == ["P1"]
    assert row["bottleneck"].iloc[0] == pytest.approx(diagram_distance(a, b, 1), rel=1e-12)


def test_bottleneck_is_exact_and_symmetric():
    """diagram_distance's bottleneck equals Hera's exact value (delta = 0, an independent
    implementation) on two real packings, in both orders, for β0 and β1."""
    from gudhi.hera import bottleneck_distance

    a = persistence(read_packing(DATA / "gnet" / "P1"))
    b = persistence(read_packing(DATA / "gnet" / "P100"))
    for k in (0, 1):
        exact = bottleneck_distance(a.points(k)[:, ::-1], b.points(k)[:, ::-1], delta=0)
        assert diagram_distance(a, b, k) == pytest.approx(exact, rel=1e-12)
        assert diagram_distance(b, a, k) == pytest.approx(exact, rel=1e-12)


def test_bottleneck_of_a_diagram_with_itself_is_zero():
    """GUDHI's CGAL bottleneck gives a subnormal (~1e-308, its error bound) for two equal
    diagrams of a lattice; gnet gives 0."""
    from gnet import qmodel

    q = qmodel.draw_q(8, 30, "uniform", seed=0)
    F = qmodel.propagate_forces(q, np.ones(8))
    p = persistence(qmodel.as_network(q, F / F.mean()))
    assert diagram_distance(p, p, 0) == 0.0 and diagram_distance(p, p, 1) == 0.0

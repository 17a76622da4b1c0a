"""ForceNetwork: validation, round trips, geometry, and node_forces on vector contacts."""

import dataclasses

import numpy as np
import pytest

import gnet
from gnet import lattice
from gnet.network import BOTTOM_WALL_ID, TOP_WALL_ID, ForceNetwork, NodeKind, packing_network


def _assert_same(a: ForceNetwork, b: ForceNetwork):
    for name in ("pos", "i", "j", "stiffness", "force", "kind", "row", "col", "displacement",
                 "fixed", "radius", "overlap", "id"):
        va, vb = getattr(a, name), getattr(b, name)
        assert (va is None) == (vb is None), name
        if va is not None:
            np.testing.assert_array_equal(va, vb, err_msg=name)
    assert a.box_x == b.box_x and a.scalar == b.scalar and a.meta == b.meta


@pytest.fixture
def solved():
    return lattice.elastic(6, 5, dist="uniform-kinv", seed=2)


def test_networkx_round_trip_is_lossless(solved):
    g = solved.to_networkx()
    assert g.number_of_nodes() == 30 and g.number_of_edges() == 48
    assert g.nodes[7]["pos"] == (1.5, 1.0) and g.nodes[7]["row"] == 1
    _assert_same(ForceNetwork.from_networkx(g), solved)


def test_networkx_round_trip_with_parallel_edges_and_packing():
    net = packing_network([[0, 1], [1, 2]], [0.5, 0.6], [0, 0, 1, 0], [1, 1, -1, -2],
                          [1.0, 0.5, 2.0, 3.0], box_x=5.0, wall_y=(0.5, 2.6),
                          overlap=[0.1, 0.0, 0.2, 0.3])
    _assert_same(ForceNetwork.from_networkx(net.to_networkx()), net)


def test_csv_round_trip_is_bit_exact(solved, tmp_path):
    solved.write_csv(tmp_path / "net")
    assert sorted(p.name for p in (tmp_path / "net").iterdir()) == [
        "edges.csv", "network.json", "nodes.csv"]
    _assert_same(ForceNetwork.read_csv(tmp_path / "net"), solved)


def test_frames(solved):
    nodes, edges = solved.nodes_frame(), solved.edges_frame()
    assert list(nodes.columns) == ["node", "x", "y", "kind", "row", "col", "displacement", "fixed"]
    assert list(edges.columns) == ["edge", "i", "j", "stiffness", "force"]
    assert len(nodes) == 30 and len(edges) == 48
    df = gnet.node_forces(solved)
    assert list(df.columns) == ["node", "row", "col", "x", "y", "kind", "F", "q"]
    np.testing.assert_array_equal(df.row, solved.row)


def test_branch_minimum_image_and_orientation():
    net = ForceNetwork(pos=[[0.2, 0.0], [9.9, 1.0], [5.0, 3.0]], i=[0, 2], j=[1, 1], box_x=10.0)
    np.testing.assert_allclose(net.branch(), [[-0.3, 1.0], [4.9, -2.0]])
    down = net.oriented_down()
    assert down.i.tolist() == [0, 1] and down.j.tolist() == [1, 2]
    assert (down.branch()[:, 1] > 0).all()


def test_node_forces_on_vector_contacts_and_walls():
    #        top wall (y = 0)
    #   disc 0 at (1, 1) ----- disc 1 at (3, 1)  (horizontal contact: no vertical force)
    #         \ 45°          /
    #          disc 2 at (2, 2)
    #        bottom wall (y = 3)
    r = np.sqrt(2) / 2
    net = packing_network(
        [[1, 1], [3, 1], [2, 2]], [r, r, r],
        i=[0, 1, 0, 0, 1, 2], j=[2, 2, 1, TOP_WALL_ID, TOP_WALL_ID, BOTTOM_WALL_ID],
        fn=[np.sqrt(2), np.sqrt(2), 5.0, 1.0, 1.0, 2.0], box_x=10.0, wall_y=(0.0, 3.0))
    assert net.kind[3] == NodeKind.BOTTOM_WALL and net.kind[4] == NodeKind.TOP_WALL
    df = gnet.node_forces(net)
    # discs 0 and 1 receive 1 from the top wall; disc 2 receives sqrt2 * |n_y| = 1 from each
    np.testing.assert_allclose(df.F[:3], [1.0, 1.0, 2.0])
    # disc 0 sends its load down-right (q = 0), disc 1 down-left (q = 1)
    np.testing.assert_allclose(df.q[:3], [0.0, 1.0, 0.5])  # wall contact: half and half
    assert df.F[3] == 2.0 and np.isnan(df.q[3])  # bottom wall receives the load
    assert df.F[4] == 2.0 and df.q[4] == 0.5  # top wall: F is what it sends down


def test_validation_errors():
    with pytest.raises(ValueError, match=r"pos: expected shape \(N, 2\), got \(3,\)"):
        ForceNetwork(pos=[1, 2, 3], i=[], j=[])
    with pytest.raises(ValueError, match="j: edge 0 names node 5, but the network has 2 nodes"):
        ForceNetwork(pos=np.zeros((2, 2)), i=[0], j=[5])
    with pytest.raises(ValueError, match="edge 0 joins node 1 to itself"):
        ForceNetwork(pos=np.zeros((2, 2)), i=[1], j=[1])
    with pytest.raises(ValueError, match="stiffness: 1 value\\(s\\) are not positive"):
        ForceNetwork(pos=np.zeros((2, 2)), i=[0], j=[1], stiffness=[0.0])
    with pytest.raises(ValueError, match="force: 1 NaN"):
        ForceNetwork(pos=np.zeros((2, 2)), i=[0], j=[1], force=[np.nan])
    with pytest.raises(ValueError, match="radius: 1 disc\\(s\\) with a radius that is not"):
        ForceNetwork(pos=np.zeros((2, 2)), i=[0], j=[1], radius=[1.0, -0.5])
    with pytest.raises(ValueError, match="i: contains non-integer values"):
        ForceNetwork(pos=np.zeros((2, 2)), i=[0.5], j=[1])
    with pytest.raises(ValueError, match="box_x: expected a finite width"):
        ForceNetwork(pos=np.zeros((2, 2)), i=[0], j=[1], box_x=-1)
    with pytest.raises(ValueError, match="wall_y: contacts name a wall"):
        packing_network([[0, 0]], [1.0], [0], [BOTTOM_WALL_ID], [1.0])
    with pytest.raises(ValueError, match="j: contact 0 names -3"):
        packing_network([[0, 0]], [1.0], [0], [-3], [1.0], wall_y=(0, 1))
    with pytest.raises(TypeError, match="node_forces: expected a ForceNetwork"):
        gnet.node_forces({"pos": []})


def test_read_csv_errors(tmp_path, solved):
    with pytest.raises(ValueError, match="nodes.csv' is missing"):
        ForceNetwork.read_csv(tmp_path)
    solved.write_csv(tmp_path)
    (tmp_path / "edges.csv").write_text("edge,i,j\n0,0,1\n")
    with pytest.raises(ValueError, match=r"edges.csv lacks column\(s\) \['stiffness', 'force'\]"):
        ForceNetwork.read_csv(tmp_path)
    (tmp_path / "network.json").write_text("{")
    with pytest.raises(ValueError, match="network.json is not valid JSON"):
        ForceNetwork.read_csv(tmp_path)


def test_arrays_are_read_only(solved):
    with pytest.raises(ValueError, match="read-only"):
        solved.force[0] = 1.0


def test_packing_network_walls_must_be_ordered_and_enclose_the_discs():
    pos, r = [[0.0, 1.0], [2.0, 1.5]], [1.0, 1.0]
    args = ([0, 1], [BOTTOM_WALL_ID, TOP_WALL_ID], [1.0, 1.0])
    net = packing_network(pos, r, *args, wall_y=(0.0, 2.5))
    assert net.pos[2, 1] == 2.5 and net.pos[3, 1] == 0.0  # bottom node N, top node N+1
    with pytest.raises(ValueError, match=r"wall_y: the top wall \(y = 2.5\) must be above the "
                       r"bottom wall \(y = 0\).*swapped"):
        packing_network(pos, r, *args, wall_y=(2.5, 0.0))
    with pytest.raises(ValueError, match="must be above"):
        packing_network(pos, r, *args, wall_y=(1.0, 1.0))
    with pytest.raises(ValueError, match=r"pos: disc 1 has its centre at y = 1.5, not between "
                       r"the top wall \(y = 0\) and the bottom wall \(y = 1.2\)"):
        packing_network(pos, r, *args, wall_y=(0.0, 1.2))
    with pytest.raises(ValueError, match="wall_y: 1 NaN"):
        packing_network(pos, r, *args, wall_y=(np.nan, 1.0))


def test_packing_network_refuses_tensile_contact_forces():
    pos, r = [[0.0, 1.0], [2.0, 1.0]], [1.0, 1.0]
    assert packing_network(pos, r, [0], [1], [0.0]).force[0] == 0.0  # zero is allowed
    with pytest.raises(ValueError, match=r"fn: contact 1 has normal force -0.5 < 0 \(1 negative "
                       r"in all\); contact forces between repulsive discs are compressive"):
        packing_network(pos, r, [0, 0], [1, BOTTOM_WALL_ID], [1.0, -0.5], wall_y=(0.0, 2.0))


def _with_ids():
    """A small packing with file ids that are not the row order (as LAMMPS or PeGS give)."""
    return packing_network([[0, 1], [1, 2], [3, 1]], [0.5, 0.6, 0.5], [0, 0, 1, 0, 2],
                           [1, 1, -1, -2, 0], [1.0, 0.5, 2.0, 3.0, 0.1], box_x=5.0,
                           wall_y=(0.5, 2.6), overlap=[0.1, 0.0, 0.2, 0.3, 0.0],
                           ids=[907, 12, 5])


def test_ids_survive_every_conversion(tmp_path):
    net = _with_ids()
    np.testing.assert_array_equal(net.id, [907, 12, 5, BOTTOM_WALL_ID, TOP_WALL_ID])
    assert net.id.dtype == np.int64 and not net.id.flags.writeable
    assert net.nodes_frame()["id"].tolist() == [907, 12, 5, -1, -2]
    g = net.to_networkx()
    assert [g.nodes[k]["id"] for k in range(5)] == [907, 12, 5, -1, -2]
    _assert_same(ForceNetwork.from_networkx(g), net)
    net.write_csv(tmp_path / "n")
    _assert_same(ForceNetwork.read_csv(tmp_path / "n"), net)
    for other in (net.replace(force=net.force * 2), net.with_forces(net.force * 3),
                  net.oriented_down()):
        np.testing.assert_array_equal(other.id, net.id)


def test_networks_without_ids_are_unchanged(solved):
    assert solved.id is None and "id" not in solved.nodes_frame()
    assert all("id" not in d for _, d in solved.to_networkx().nodes(data=True))
    assert packing_network([[0, 1]], [1.0], [], [], []).id is None


def test_ids_are_validated():
    net = _with_ids()
    with pytest.raises(ValueError, match=r"id: expected shape \(5,\), got \(4,\)"):
        net.replace(id=[1, 2, 3, 4])
    with pytest.raises(ValueError, match="id: nodes 0 and 2 both have id 7; node ids must be "
                       "unique"):
        net.replace(id=[7, 1, 7, -1, -2])
    with pytest.raises(ValueError, match=r"id: nodes 1 and 2 both have id -1; .*walls are -1"):
        packing_network([[0, 1], [1, 2]], [0.5, 0.6], [0], [1], [1.0], wall_y=(0.0, 3.0),
                        ids=[4, -1])
    with pytest.raises(ValueError, match="id"):
        net.replace(id=[0.5, 1, 2, 3, 4])


def test_replace_checks_what_it_changes_and_shares_the_rest(solved):
    y = np.arange(30.0)
    y.flags.writeable = False
    new = solved.replace(displacement=y, meta={"a": 1})
    assert new.displacement is y  # a read-only array is shared, not copied
    assert new.pos is solved.pos and new.i is solved.i and new.stiffness is solved.stiffness
    assert new.meta == {"a": 1} and solved.meta["dist"] == "uniform-kinv"
    w = np.arange(30.0)
    copied = solved.replace(displacement=w)
    w[0] = 99.0  # a writeable one is copied: the caller's later writes do not reach it
    assert copied.displacement[0] == 0.0 and not copied.displacement.flags.writeable
    # the same checks as the constructor's, on the changed fields
    bad_k = np.array(solved.stiffness)
    bad_k[3] = -1.0
    with pytest.raises(ValueError, match="stiffness: 1 value.s. are not positive"):
        solved.replace(stiffness=bad_k)
    with pytest.raises(ValueError, match=r"force: expected shape \(48,\), got \(3,\)"):
        solved.with_forces(np.ones(3))
    with pytest.raises(ValueError, match="force: 1 NaN or infinite"):
        solved.with_forces(np.r_[np.nan, np.ones(47)])
    with pytest.raises(ValueError, match=r"displacement: expected shape \(30,\)"):
        solved.replace(displacement=np.ones(4))
    with pytest.raises(ValueError, match="meta: key 3 is a int"):
        solved.replace(meta={3: "x"})
    with pytest.raises(ValueError, match="id: nodes 0 and 1 both have id 7"):
        solved.replace(id=np.r_[7, 7, np.arange(28)])
    # a change that constrains other fields validates the whole network again
    with pytest.raises(ValueError, match="i: edge 0 names node 0, but the network has 0 nodes"):
        solved.replace(pos=np.zeros((0, 2)))
    # every way gives the same network as the constructor
    _assert_same(solved.replace(displacement=y), dataclasses.replace(solved, displacement=y))


def test_replace_of_a_force_rechecks_the_tangential_forces():
    # ft's check reads force (its tolerance is relative to |force| + |ft|): changing the
    # force of a network with ft validates it all again
    # ft's part along the branch (1, 1)/√2 is 7.1e-7: within 1e-6 of |force| + |ft| for a
    # force of 1, far beyond it for a force of 0
    net = packing_network([[0, 1], [1, 2]], [0.5, 0.6], [0], [1], [1.0], wall_y=(0.0, 5.0),
                          ft=[[1e-7, -1e-7 + 1e-6]])
    assert net.replace(force=np.array([2.0])).force[0] == 2.0
    with pytest.raises(ValueError, match="ft: edge 0 has a tangential force"):
        net.replace(force=np.array([0.0]))


def test_geometry_forces_are_shared_zeros():
    geo = lattice.geometry(8, 6)
    assert not geo.force.any() and not geo.force.flags.writeable
    assert not geo.stiffness.flags.writeable and np.all(geo.stiffness == 1.0)


def test_a_network_archive_is_refused_as_a_packing_with_the_command_that_reads_it(tmp_path):
    import subprocess
    import sys

    from gnet import lattice
    from gnet.io import FileFormatError, read_packing

    folder = lattice.elastic(4, 6, dist="uniform-k", seed=0).write_csv(tmp_path / "net")
    with pytest.raises(FileFormatError, match="network archive") as err:
        read_packing(folder)
    hint = str(err.value).split("read it with ", 1)[1]
    assert hint.startswith('python -c "') and hint.endswith('"')
    code = hint[len('python -c "'):-1].replace('\\\\', '\\')
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert run.returncode == 0 and "ForceNetwork" in run.stdout, run.stderr

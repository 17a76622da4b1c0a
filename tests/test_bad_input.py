"""Bad input answered by a gnet message or a documented policy (issue 12, section 4)."""

import numpy as np
import pytest

import gnet
from gnet import laplacian, lattice
from gnet.network import packing_network


# ---------------------------------------------------------------- ForceNetwork.meta
@pytest.mark.parametrize("meta, match", [
    ({"f": object()}, "meta: the value of key 'f' is not JSON-serializable"),
    ({"ok": 1, "nested": {"g": {1, 2}}}, "meta: the value of key 'nested'"),
    ({3: "x"}, "meta: key 3 is a int; keys must be strings"),
    ([("a", 1)], "meta: expected a dict"),
])
def test_meta_must_be_json(meta, match):
    with pytest.raises(ValueError, match=match):
        gnet.ForceNetwork(pos=[[0, 0], [0, 1]], i=[0], j=[1], meta=meta)


def test_meta_with_numpy_values_round_trips(tmp_path):
    net = gnet.ForceNetwork(pos=[[0, 0], [0, 1]], i=[0], j=[1],
                            meta={"n": np.int64(3), "a": np.arange(2), "x": float("nan")})
    back = gnet.ForceNetwork.read_csv(net.write_csv(tmp_path / "net"))
    assert back.meta["n"] == 3 and back.meta["a"] == [0, 1] and np.isnan(back.meta["x"])


# ---------------------------------------------------------------- node_forces
def test_node_forces_refuses_an_unsolved_lattice():
    net = lattice.geometry(4, 5)
    with pytest.raises(ValueError, match="node_forces: the network was never solved.*"
                                         "gnet.laplacian.solve"):
        gnet.node_forces(net)
    solved = lattice.solve_lattice(net)
    assert gnet.node_forces(solved).F.mean() == pytest.approx(1.0, rel=1e-12)


def test_node_forces_accepts_a_solved_network_with_zero_forces():
    """Both ends held at the same height: solved, and every force is genuinely 0."""
    net = gnet.ForceNetwork(pos=[[0, 0], [0, 1], [0, 2]], i=[0, 1], j=[1, 2], scalar=True)
    sol = laplacian.solve(net, {0: 0.0, 2: 0.0})
    assert not np.any(sol.force)
    np.testing.assert_array_equal(gnet.node_forces(sol).F, 0.0)


def test_node_forces_accepts_an_unloaded_packing_read_from_a_file(tmp_path):
    net = packing_network([[1.0, 1.0], [3.0, 1.0]], [1.0, 1.0], [0, 0, 1], [1, -1, -1],
                          [0.0, 0.0, 0.0], box_x=8.0, wall_y=(-1.0, 2.0))
    back = gnet.ForceNetwork.read_csv(net.write_csv(tmp_path / "packing"))
    assert back.displacement is None and not back.scalar
    np.testing.assert_array_equal(gnet.node_forces(back).F, 0.0)

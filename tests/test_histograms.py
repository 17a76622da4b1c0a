"""Histograms of ensembles: normalization, errors over realizations, layer groups, bad input."""

import numpy as np
import pandas as pd
import pytest

import gnet
import gnet.qmodel
from gnet.analysis import histogram, lattice_histogram, layer_groups
from gnet.analysis.forces import _is_lattice_layout, _node_F_q_contacts, node_F_q
from gnet.analysis.histograms import lattice_field


def test_density_integrates_to_one_and_counts_add_up():
    rng = np.random.default_rng(0)
    samples = [rng.gamma(3.0, 0.5, size=n) for n in (500, 800, 650)]
    df = histogram(samples, np.linspace(0, 12, 61))
    width = df.bin_right - df.bin_left
    assert (df.P * width).sum() == pytest.approx(1.0, abs=1e-12)
    assert df["count"].sum() == sum(s.size for s in samples) - df.attrs["outside"]
    assert df.attrs["realizations"] == 3
    assert list(df.columns) == ["group", "bin_left", "bin_right", "center", "P", "P_err", "count"]


def test_pooled_density_matches_numpy_and_nan_is_dropped():
    a = np.array([0.1, 0.2, np.nan, 0.7])
    b = np.array([0.3, 0.9, 0.95])
    edges = np.array([0.0, 0.5, 1.0])
    df = histogram([a, b], edges, group="g")
    ref, _ = np.histogram(np.r_[a[~np.isnan(a)], b], edges, density=True)
    np.testing.assert_allclose(df.P, ref)
    assert df.attrs["samples"] == 6 and (df.group == "g").all()


def test_samples_outside_the_bins_are_excluded_from_the_normalization():
    df = histogram([np.array([0.25, 0.75, 5.0])], [0.0, 0.5, 1.0])
    assert df.attrs["outside"] == 1 and df.attrs["samples"] == 2
    np.testing.assert_allclose(df.P, [1.0, 1.0])


def test_error_is_the_standard_error_over_realizations():
    edges = np.array([0.0, 1.0, 2.0])
    r1 = np.array([0.5, 0.5, 0.5, 1.5])  # P_r = [0.75, 0.25]
    r2 = np.array([0.5, 1.5, 1.5, 1.5])  # P_r = [0.25, 0.75]
    df = histogram([r1, r2], edges)
    np.testing.assert_allclose(df.P, [0.5, 0.5])
    np.testing.assert_allclose(df.P_err, np.std([0.75, 0.25], ddof=1) / np.sqrt(2))
    assert df.attrs["P_err_method"] == "sem over realizations"


def test_single_realization_uses_poisson_errors():
    df = histogram([np.array([0.5, 0.5, 0.5, 0.5, 1.5])], [0.0, 1.0, 2.0])
    np.testing.assert_allclose(df.P_err, np.sqrt([4, 1]) / 5)
    assert "poisson" in df.attrs["P_err_method"]


def test_integer_bins_span_the_pooled_range():
    df = histogram([np.array([1.0, 2.0]), np.array([3.0])], 4)
    assert df.bin_left.iloc[0] == 1.0 and df.bin_right.iloc[-1] == 3.0 and len(df) == 4


def test_paper_layer_groups_and_their_scaling():
    assert layer_groups(500) == {"top": (0, 100), "bulk": (200, 300), "bottom": (400, 500)}
    assert layer_groups(50) == {"top": (0, 10), "bulk": (20, 30), "bottom": (40, 50)}
    g = layer_groups(3)
    assert all(b > a for a, b in g.values()) and max(b for _, b in g.values()) <= 3
    assert layer_groups(10, [(0, 5), (5, 10)]) == {"rows 0-5": (0, 5), "rows 5-10": (5, 10)}
    assert layer_groups(10, {"all": (0, 10)}) == {"all": (0, 10)}


def test_lattice_histogram_of_networks_and_records_agree():
    nets = [gnet.lattice.elastic(8, 40, dist="uniform-k", seed=s) for s in range(3)]
    records = [{"F": lattice_field(n, "F"), "q": lattice_field(n, "q")} for n in nets]
    a = lattice_histogram(nets, "F")
    b = lattice_histogram(records, "F")
    pd.testing.assert_frame_equal(a, b)
    assert set(a.group) == {"top", "bulk", "bottom"}
    for _, g in a.groupby("group"):
        assert ((g.bin_right - g.bin_left) * g.P).sum() == pytest.approx(1.0)
    # each group holds its rows' values: 8 rows x 8 columns x 3 realizations
    assert a.attrs["samples"] == {"top": 192, "bulk": 192, "bottom": 192}
    q = lattice_histogram(nets, "q")
    assert q.attrs["samples"]["bottom"] == 7 * 8 * 3  # q is undefined on the bottom row


@pytest.mark.parametrize("make", [
    lambda: gnet.lattice.elastic(16, 40, dist="uniform-k", seed=3),
    lambda: gnet.lattice.elastic(8, 12, dist="gaussian-kinv", seed=4),
    lambda: gnet.qmodel.propagate(8, 30, seed=5),
])
def test_lattice_fast_path_is_node_F_q_bit_for_bit(make):
    net = make()
    assert _is_lattice_layout(net)
    F, q, down = node_F_q(net)
    F_ref, q_ref, down_ref = _node_F_q_contacts(net)
    np.testing.assert_array_equal(down, down_ref)
    np.testing.assert_array_equal(F, F_ref)
    np.testing.assert_array_equal(q, q_ref)  # NaN on the bottom row in both


def test_lattice_fast_path_falls_back_for_other_networks():
    net = gnet.lattice.elastic(6, 8, dist="uniform-k", seed=1)
    shuffled = net.replace(i=net.i[::-1], j=net.j[::-1], stiffness=net.stiffness[::-1],
                           force=net.force[::-1])
    assert shuffled.meta["layout"] == "diamond"  # the stale declaration is not trusted
    assert not _is_lattice_layout(shuffled)
    F, q, _ = node_F_q(shuffled)
    F_ref, q_ref, _ = node_F_q(net)
    np.testing.assert_allclose(F, F_ref, atol=1e-12)
    np.testing.assert_allclose(q, q_ref, atol=1e-12)


def test_lattice_fast_path_is_taken_on_the_declaration_only():
    """The layout is data the lattice network carries (meta["layout"], kept by
    to_networkx/from_networkx); without it the same edges take the general path, with
    the same result bit for bit."""
    net = gnet.lattice.elastic(6, 8, dist="uniform-k", seed=1)
    back = gnet.ForceNetwork.from_networkx(net.to_networkx())
    assert _is_lattice_layout(back)
    undeclared = net.replace(meta={k: v for k, v in net.meta.items() if k != "layout"})
    assert not _is_lattice_layout(undeclared)
    for other in (back, undeclared):
        for got, ref in zip(node_F_q(other), node_F_q(net)):
            np.testing.assert_array_equal(got, ref)


def test_lattice_field_is_row_major_from_the_top():
    net = gnet.lattice.elastic(4, 6, dist="gaussian-k", seed=1)
    F = lattice_field(net, "F")
    np.testing.assert_allclose(F.sum(axis=1), 4.0, atol=1e-12)
    np.testing.assert_array_equal(F.ravel(), gnet.node_forces(net).F.to_numpy())
    assert np.isnan(lattice_field(net, "q")[-1]).all()


@pytest.mark.parametrize("samples, bins, match", [
    (np.ones(4), 3, "sequence of 1-D arrays"),
    ([], 3, "non-empty"),
    ([np.array([1.0, np.inf])], 3, "infinite"),
    ([np.ones((2, 2))], 3, "expected shape"),
    ([np.ones(3)], [1.0, 0.5], "strictly increasing"),
    ([np.ones(3)], 0, "bins: expected an integer >= 1"),
    ([np.ones(3)], [5.0, 6.0], "none of the 3 samples"),
])
def test_histogram_bad_input(samples, bins, match):
    with pytest.raises(ValueError, match=match):
        histogram(samples, bins)


@pytest.mark.parametrize("groups, match", [
    ([(0, 11)], "0 <= start < stop <= ly = 10"),
    ({"a": (5, 5)}, "0 <= start < stop"),
    ("top", "expected None, a mapping"),
    ([(1, 2, 3)], r"\(start, stop\) pairs"),
    ({}, "no group"),
])
def test_layer_groups_bad_input(groups, match):
    with pytest.raises(ValueError, match=match):
        layer_groups(10, groups)


def test_lattice_histogram_bad_input():
    nets = [gnet.lattice.elastic(4, 10, dist="uniform-k", seed=0),
            gnet.lattice.elastic(6, 10, dist="uniform-k", seed=0)]
    with pytest.raises(ValueError, match="different sizes"):
        lattice_histogram(nets)
    with pytest.raises(ValueError, match="quantity: expected one of"):
        lattice_histogram(nets[:1], "Q")
    with pytest.raises(ValueError, match="no 'q' array"):
        lattice_histogram([{"F": np.ones((3, 3))}], "q")
    with pytest.raises(ValueError, match="expected ForceNetworks or records"):
        lattice_histogram([np.ones((3, 3))])

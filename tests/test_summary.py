"""Per-network summaries: exact values on hand-made networks, the paper's elastic claims."""

import numpy as np
import pytest

import gnet
from gnet.analysis import lattice_record, network_summary, summarize


def test_uniform_springs_give_trivial_summaries():
    ones = np.ones((4, 6))
    net = gnet.lattice.elastic(6, 5, k_left=ones, k_right=ones)
    s = network_summary(net)
    assert s["mean_F"] == pytest.approx(1.0) and s["var_F"] == pytest.approx(0.0, abs=1e-24)
    assert s["sigma_q"] == pytest.approx(0.0, abs=1e-12) and s["mean_q"] == pytest.approx(0.5)
    assert s["tensile_fraction"] == 0.0 and s["negative_F_nodes"] == 0
    assert s["delta_S_N"] == pytest.approx(0.0, abs=1e-20)
    assert s["row_total_spread"] == pytest.approx(0.0, abs=1e-14)
    assert s["n_nodes"] == 30 and s["n_edges"] == 48


def test_elastic_network_summary_matches_direct_computation():
    net = gnet.lattice.elastic(16, 80, dist="uniform-k", seed=7)
    s = network_summary(net)
    df = gnet.node_forces(net)
    assert s["var_F"] == pytest.approx(df.F.var(ddof=0))
    assert s["sigma_q"] == pytest.approx(df.q.std(ddof=0))
    iqr = df.q.quantile(0.75) - df.q.quantile(0.25)
    assert s["sigma_q_iqr"] == pytest.approx(iqr / 1.3489795, rel=1e-6)
    assert s["tensile_fraction"] == pytest.approx(np.mean(net.force < 0))
    assert s["delta_S_N"] == pytest.approx(gnet.analysis.strain_deviation(net))
    assert s["row_total_spread"] < 1e-12
    assert 0 < s["tensile_fraction"] < 0.05  # the paper: "less than 1% of the branches"


def test_summarize_accepts_networks_and_records():
    nets = [gnet.lattice.elastic(8, 20, dist="gaussian-kinv", seed=s) for s in range(3)]
    a = summarize(nets)
    b = summarize([lattice_record(n) for n in nets])
    assert a.equals(b)
    assert list(a.realization) == [0, 1, 2] and a.attrs["realizations"] == 3


def _fork_network(q):
    """Scalar network of len(q) separate forks: a node at (3m, 0) sending q[m] down-left
    and 1 - q[m] down-right, so that its q is exactly q[m]."""
    m = len(q)
    top = np.column_stack([3.0 * np.arange(m), np.zeros(m)])
    left = top + [-0.5, 1.0]
    right = top + [0.5, 1.0]
    pos = np.vstack([top, left, right])
    idx = np.arange(m)
    return gnet.ForceNetwork(pos=pos, i=np.r_[idx, idx], j=np.r_[idx + m, idx + 2 * m],
                             force=np.r_[q, 1.0 - q], scalar=True)


def test_iqr_width_is_the_gaussian_sigma_and_ignores_outliers():
    q = np.random.default_rng(0).normal(0.5, 0.2, 20000)
    q[:40] = 60.0  # rare wild values, as next to tensile links
    s = network_summary(_fork_network(q))
    assert s["mean_q"] == pytest.approx(q.mean())
    assert s["sigma_q"] > 1.0  # the plain std is ruined by 0.2 % outliers
    assert s["sigma_q_iqr"] == pytest.approx(0.2, rel=0.03)


def test_non_scalar_network_has_no_strain_deviation():
    net = gnet.ForceNetwork(pos=[[0, 0], [0, 1], [1, 2]], i=[0, 1], j=[1, 2], force=[1.0, -1.0])
    s = network_summary(net)
    assert np.isnan(s["delta_S_N"]) and np.isnan(s["row_total_spread"])
    assert s["tensile_fraction"] == 0.5


def test_strain_deviation_exact_and_scale_free():
    from gnet.analysis import strain_deviation

    net = gnet.ForceNetwork(pos=[[0, 0], [0, 1], [0, 2]], i=[0, 1], j=[1, 2], scalar=True)
    # strains 2 and 1 about their mean 1.5: variance 0.25, / 1.5^2 = 1/9
    assert strain_deviation(net.replace(displacement=np.array([3.0, 1.0, 0.0]))) == \
        pytest.approx(1 / 9, rel=1e-15)
    assert strain_deviation(net.replace(displacement=np.array([30.0, 10.0, 0.0]))) == \
        pytest.approx(1 / 9, rel=1e-15)
    assert strain_deviation(net.replace(displacement=np.array([2.0, 1.0, 0.0]))) == 0.0
    with pytest.raises(ValueError, match="no displacements; solve it first"):
        strain_deviation(net)
    with pytest.raises(ValueError, match="mean link strain is 0"):
        strain_deviation(net.replace(displacement=np.array([1.0, 0.0, 1.0])))
    with pytest.raises(ValueError, match="NaN or inf"):
        strain_deviation(net.replace(displacement=np.array([1.0, np.nan, 0.0])))
    with pytest.raises(ValueError, match="expected a ForceNetwork"):
        strain_deviation(np.zeros(3))


def test_bad_input():
    with pytest.raises(ValueError, match="expected a ForceNetwork"):
        network_summary({"F": 1})
    with pytest.raises(ValueError, match="'summary' dict"):
        summarize([{"F": np.ones((2, 2))}])
    with pytest.raises(ValueError, match="non-empty"):
        summarize([])

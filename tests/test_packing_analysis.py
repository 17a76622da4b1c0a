"""Packing statistics: exact reference packings, rattlers, force balance, pair-binned
correlations and K1 against direct pair sums, the N_C fit, the scalar model."""

from pathlib import Path

import numpy as np
import pytest

from gnet import laplacian
from gnet.analysis import packing as pk
from gnet.analysis.forces import node_F_q
from gnet.io import read_packing
from gnet.network import packing_network
from gnet.packings import triangular_packing

DATA = Path(__file__).resolve().parents[1] / "data"


@pytest.fixture(scope="module")
def tri():
    return triangular_packing(8, 6)


@pytest.fixture(scope="module")
def md():
    return read_packing(DATA / "gnet" / "P1")


def test_triangular_packing_exact(tri):
    df = pk.packing_particles(tri)
    np.testing.assert_allclose(df["F"], 1.0, atol=1e-12)
    np.testing.assert_allclose(df["q"], 0.5, atol=1e-12)
    assert not df["rattler"].any()
    rows = np.rint(df["y"] / df["y"].diff().abs().max()).astype(int)
    bulk = (rows > 0) & (rows < rows.max())
    assert (df.loc[bulk, "Z"] == 6).all() and (df.loc[~bulk, "Z"] == 5).all()
    s = pk.contact_summary(tri)
    assert s["N_C_discs"] == 8 * 6 * 3 - 2 * 8 and s["N_C_walls"] == 16 and s["rattlers"] == 0
    assert s["dR"] == pytest.approx(1e-3 / 2, rel=1e-9)  # overlap 1e-3 over a_i + a_j = 2
    assert s["dS_MD"] == pytest.approx((1e-3 / 2) ** 2, rel=1e-6)


def test_triangular_packing_is_in_force_balance(tri):
    assert np.abs(_net_force(tri)[:48]).max() < 1e-12


def _net_force(net):
    d = net.branch()
    n = d / np.hypot(d[:, 0], d[:, 1])[:, None]
    f = net.force[:, None] * n  # contact pushes j along +n, i along -n
    out = np.zeros((net.n_nodes, 2))
    np.add.at(out, net.j, f)
    np.add.at(out, net.i, -f)
    return out


def test_md_packing_force_balance_of_load_bearing_discs(md):
    """gnet's MD packings: the normal forces of contacts.csv balance up to the kinetic
    friction (|Σ t| <= μ Σ fn, μ = 0.2) that the table does not hold, plus a small
    remainder (contact damping, not at rest to the last digit): measured up to 0.7 % of
    the mean contact force on this packing, bounded here at 2 %."""
    part = pk.packing_particles(md)
    resid = np.hypot(*_net_force(md)[part["node"]].T)
    total = np.bincount(md.i, md.force, md.n_nodes) + np.bincount(md.j, md.force, md.n_nodes)
    bound = 0.2 * total[part["node"]] + 0.02 * md.force.mean()
    load = ~part["rattler"].to_numpy()
    assert (resid[load] <= bound[load]).all()
    assert part.loc[load, "F"].mean() == pytest.approx(1.0)


def test_rattlers_found_iteratively():
    # A square of 4 discs between walls (y down: top wall y = 0, bottom wall y = 4): 0,1
    # on the bottom wall, 2,3 on top of them; disc 4 leans on 3 only with 2 contacts (a
    # rattler), disc 5 has 3 contacts, one of which is to 4: once 4 is gone it has 2 and
    # is a rattler too.
    pos = [[0, 3], [2, 3], [0, 1], [2, 1], [4, 1], [4, 3]]
    i = [0, 1, 0, 2, 0, 1, 2, 3, 4, 4, 5, 5]
    j = [-1, -1, 1, 3, 2, 3, -2, -2, 3, 5, -1, 1]
    fn = np.ones(len(i))
    net = packing_network(pos, np.ones(6), i, j, fn, wall_y=(0.0, 4.0))
    rattler, sweeps = pk.find_rattlers(net)
    assert rattler[:6].tolist() == [False, False, False, False, True, True] and sweeps == 3
    s = pk.contact_summary(net)
    assert s["rattlers"] == 2 and s["N_C"] == 12
    assert s["Z_nr"] == pytest.approx((2 * 4 + 4) / 4)  # contacts among discs 0-3 and walls
    zero = packing_network(pos, np.ones(6), i, j, np.where(np.arange(12) == 2, 0.0, 1.0),
                           wall_y=(0.0, 4.0))
    assert pk.find_rattlers(zero)[0][0]  # a zero-force contact does not bear load


def test_normalization_over_load_bearing_discs(md):
    raw, _, _ = node_F_q(md)
    part = pk.packing_particles(md)
    load = ~part["rattler"].to_numpy()
    np.testing.assert_allclose(part["F"], raw[part["node"]] / raw[part["node"]][load].mean())


def _brute_correlation(x, y, v, box, a, h, j_max, k_max, tol=0.1):
    d = v - v.mean()
    var = np.mean(d * d)
    dx = x[None, :] - x[:, None]
    dx -= box * np.round(dx / box)
    dy = y[None, :] - y[:, None]
    iu = np.triu_indices(x.size, 1)
    dx, dy, prod = np.abs(dx[iu]), np.abs(dy[iu]), (d[:, None] * d[None, :])[iu]
    out = {}
    for L in range(1, j_max + 1):
        m = (dy <= tol * a) & (np.rint(dx / (2 * a)) == L)
        out[(0, L)] = prod[m].mean() / var if m.any() else np.nan
    for L in range(1, k_max + 1):
        m = (dx <= tol * a) & (np.rint(dy / h) == L)
        out[(L, 0)] = prod[m].mean() / var if m.any() else np.nan
    return out


def test_pair_correlation_matches_brute_force(md):
    rng = np.random.default_rng(1)
    part = pk.packing_particles(md)
    x, y = part["x"].to_numpy(), part["y"].to_numpy()
    v = rng.normal(size=x.size)
    y = np.round(y / 0.3) * 0.3  # many coplanar pairs
    x = np.round(x / 0.05) * 0.05  # and many vertically aligned ones
    a, h = 1.0, 1.9
    c = pk.pair_correlation(x, y, v, box_x=md.box_x, a_D=a, layer_spacing=h, j_max=6, k_max=5)
    ref = _brute_correlation(x, y, v, md.box_x, a, h, 6, 5)
    got = {(int(k), int(j)): C for k, j, C in c[["k", "j", "C"]].itertuples(index=False)}
    assert got[(0, 0)] == pytest.approx(1.0)
    for key, val in ref.items():
        np.testing.assert_allclose(got[key], val, rtol=1e-10, atol=1e-12, err_msg=str(key))
    assert c[(c.k == 0) & (c.j == 0)].shape[0] == 1


def test_K1_matches_direct_pair_sum():
    rng = np.random.default_rng(2)
    x = rng.uniform(0, 30, 40)
    f = rng.exponential(size=40)
    k1 = pk.bottom_K1(x, f, box_x=30.0, a_D=1.0, dr=0.5, r_max=10.0)
    fn = f / f.mean()
    for _, row in k1.iterrows():
        num = den = 0.0
        for a in range(40):
            for b in range(a + 1, 40):
                d = abs(x[a] - x[b])
                d = min(d, 30 - d)
                if row.r_left <= d < row.r_right:
                    num += fn[a] * fn[b]
                    den += 1
        assert row.pairs == den
        if den:
            assert row.K1 == pytest.approx(num / den)


def test_K1_empty_bins_are_explicit_rows():
    # pairs at distances 1.2 and 4.1 (packing a) and 1.3 (packing b): every other bin of
    # [0, 5) is a row with no pair, K1 NaN, never left out or 0
    a = pk.bottom_K1([0.0, 1.2, 5.3], [1.0, 2.0, 3.0], a_D=1.0, dr=0.5, r_max=5.0)
    b = pk.bottom_K1([0.0, 1.3], [1.0, 3.0], a_D=1.0, dr=0.5, r_max=5.0)
    assert len(a) == len(b) == 10 and list(a.r_left) == list(0.5 * np.arange(10))
    assert list(a.pairs) == [0, 0, 1, 0, 0, 0, 0, 0, 1, 0]
    assert np.isnan(a.K1[a.pairs == 0]).all() and np.isfinite(a.K1[a.pairs > 0]).all()
    assert a.K1[2] == pytest.approx(1 * 2 / 4)  # f normalized by its mean 2
    k = pk.combine([a, b], ["r_left", "r_right", "r"], "K1")
    assert len(k) == 10
    assert list(k.pairs) == [0, 0, 2, 0, 0, 0, 0, 0, 1, 0]
    assert list(k.realizations) == [0, 0, 2, 0, 0, 0, 0, 0, 1, 0]
    empty = k[k.pairs == 0]
    assert empty.K1.isna().all() and empty.K1_err.isna().all()
    assert np.isnan(k.K1_err[8]) and k.K1[8] == pytest.approx(a.K1[8])
    # one disc on the wall: no pair anywhere, still every bin
    one = pk.bottom_K1([0.0], [1.0], a_D=1.0, dr=0.5, r_max=5.0)
    assert len(one) == 10 and (one.pairs == 0).all() and one.K1.isna().all()


def test_fit_contacts_recovers_parameters():
    p = np.array([0.01, 0.1, 1, 10, 50, 100])
    nc = 1900 + 120 * p ** 0.45
    fit = pk.fit_contacts(p, nc).set_index("parameter")["value"]
    assert fit["N0"] == pytest.approx(1900, rel=1e-6)
    assert fit["a"] == pytest.approx(120, rel=1e-6)
    assert fit["b"] == pytest.approx(0.45, rel=1e-6)
    with pytest.raises(ValueError, match="at least 4 distinct pressures"):
        pk.fit_contacts([1, 2, 3], [1, 2, 3])


def test_scalar_model_on_triangular_packing(tri):
    sm = pk.scalar_model(tri)
    assert sm.scalar and sm.n_edges == tri.n_edges - 48  # horizontal contacts dropped
    F, q, _ = node_F_q(sm)
    np.testing.assert_allclose(F[:48], F[0], rtol=1e-10)
    np.testing.assert_allclose(q[:48], 0.5, atol=1e-10)
    assert np.abs(laplacian.kcl_residual(sm)).max() < 1e-12 * np.abs(sm.force).max()


def test_scalar_model_on_md_packing_excludes_rattlers(md):
    sm = pk.scalar_model(md)
    rattler, _ = pk.find_rattlers(md)
    assert set(np.flatnonzero(rattler)) <= set(sm.meta["floating"])
    assert np.abs(laplacian.kcl_residual(sm)).max() < 1e-9 * np.abs(sm.force).max()


def test_packing_tables_series(md):
    nets = [read_packing(DATA / "gnet" / f"P{p}") for p in ("0.1", "1", "10", "100")]
    t = pk.packing_tables(nets, pressures=[0.1, 1, 10, 100], labels=["a", "b", "c", "d"])
    assert set(t["packings"]["Pi"]) == {0.1, 1, 10, 100}
    assert (t["packings"]["N_C"].diff().dropna() > 0).all()  # more contacts at higher Π
    for _, h in t["histogram_F"].groupby("Pi"):
        assert (h["P"] * (h["bin_right"] - h["bin_left"])).sum() == pytest.approx(1.0)
    assert "N_C = N0 + a (Pi/Pi0)^b" in set(t["fits"]["model"])
    c = t["correlation_F"]
    assert (c[(c.k == 0) & (c.j == 0)]["C"] == 1).all()
    assert len(t["particles"]) == 4 * 256


def test_ensemble_errors(md):
    t = pk.packing_tables([md, md])
    c = t["correlation_F"]
    assert (c["realizations"] == 2).all()
    np.testing.assert_allclose(c["C_err"].dropna(), 0.0, atol=1e-12)  # identical packings


def test_bad_input(tri):
    with pytest.raises(ValueError, match="expected a packing ForceNetwork"):
        pk.packing_particles("net")
    with pytest.raises(ValueError, match="scalar network"):
        pk.contact_summary(pk.scalar_model(tri))
    with pytest.raises(ValueError, match="pressures: known for some packings only"):
        pk.packing_tables([tri, tri], pressures=[1.0, None])
    with pytest.raises(ValueError, match="min_contacts: expected an integer >= 1"):
        pk.find_rattlers(tri, min_contacts=0)
    flat = packing_network([[0, 0], [2, 0]], [1, 1], [0], [1], [1.0])
    with pytest.raises(ValueError, match="needs a top and a bottom wall|both walls"):
        pk.scalar_model(flat)
    df = pk.packing_particles(tri)  # the checks above leave a valid network's table whole
    assert df.columns.tolist() == ["node", "x", "y", "radius", "F", "q", "Z", "rattler", "F_wall"]
    np.testing.assert_array_equal(df["node"], np.arange(48))
    np.testing.assert_array_equal(df[["x", "y"]], tri.pos[:48])
    np.testing.assert_array_equal(df["radius"], tri.radius[:48])
    bottom = np.arange(48) >= 40  # the last row of 8 rests on the bottom wall with load 1
    np.testing.assert_array_equal(df["F_wall"], np.where(bottom, tri.meta["load"], 0.0))


def test_packings_table_copies_what_the_reader_recorded(tri, caplog):
    meta = dict(tri.meta, wall_contacts_source="fix", open_pairs_dropped=4,
                negative_forces={"policy": "zero", "count": 3, "share": 0.01, "min": -0.2})
    # a frictionless lattice; no ft: friction unknown
    t = pk.packing_tables([tri, tri.replace(meta=meta)], labels=["plain", "read"],
                          rattlers=pk.RattlerOptions(friction="no"))
    assert (t["packings"]["friction"] == "no").all()
    rows = t["packings"].set_index("packing")
    assert rows.loc["plain", "wall_source"] == "" and rows.loc["read", "wall_source"] == "fix"
    assert rows.loc["read", ["negative_contacts", "open_pairs_dropped"]].tolist() == [3, 4]
    assert rows.loc["read", "negative_force_share"] == 0.01
    assert (rows["wall_contacts"] == 16).all()  # 8 discs on each wall
    assert (rows["min_contacts"] == 3).all() and "no wall" not in caplog.text


def test_most_discs_rattlers_is_warned(caplog):
    # a column of 3 discs between the walls (2 contacts each) and 4 loose discs beside it
    pos = [[0.0, 1.0], [0.0, 3.0], [0.0, 5.0]] + [[4.0 + 3 * k, 3.0] for k in range(4)]
    net = packing_network(pos, np.ones(7), [0, 1, 0, 2], [1, 2, -2, -1], np.ones(4),
                          wall_y=(0.0, 6.0), box_x=20.0)
    t = pk.packing_tables([net], rattlers=pk.RattlerOptions(friction="yes"), labels=["loose"])
    row = t["packings"].iloc[0]
    assert row["rattlers"] == 4 and row["min_contacts"] == 2
    assert ("packing loose: 4 of 7 discs are rattlers with 2 contacts (frictional, 2 "
            "force-bearing contacts: friction set by the user)") in caplog.text


def test_ids_reach_the_particle_table(tri):
    ids = np.arange(48) * 10 + 7
    net = tri.replace(id=np.concatenate([ids, [-1, -2]]))
    df = pk.packing_particles(net)
    assert df.columns[:2].tolist() == ["node", "id"]
    np.testing.assert_array_equal(df["id"], ids)
    assert "id" not in pk.packing_particles(tri)


def test_negative_overlap_in_a_network_is_refused(tri):
    ov = np.full(tri.n_edges, 1e-3)
    ov[5] = -1e-3
    with pytest.raises(ValueError, match=r"net.overlap: contact 5 has overlap -0.001 < 0 "
                       r"\(1 in all\); overlaps are >= 0"):
        pk.contact_summary(tri.replace(overlap=ov))

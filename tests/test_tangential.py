"""Tangential contact forces (ForceNetwork.ft): the data type and its checks, the readers
on files the real tools wrote (LAMMPS 3D with friction, MercuryDPM frictionless, PeGS2),
gnet's CSV and networkx round trips, and the stress with the whole contact force.

Physics checked: on LAMMPS's frictional 3D packing at rest every grain's contact forces
(normal + tangential, as gnet reads them) balance its weight, every grain off the floor
feels no contact torque, and the floor's vertical force equals the weight that LAMMPS
sums; without the tangential forces it is 4.4 % short."""

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from gnet import ForceNetwork
from gnet.analysis import mechanics
from gnet.analysis.forces import node_F_q
from gnet.analysis.packing import MechanicsOptions, RattlerOptions, packing_tables
from gnet.cli import main
from gnet.io import (
    FileFormatError,
    read_lammps,
    read_packing,
    read_pegs,
    write_gnet,
    write_mercury,
)
from gnet.network import split_force

DATA = Path(__file__).resolve().parents[1] / "data"
S3 = DATA / "lammps_real" / "spheres_3d"
FT_COLUMNS = "i,j,fn,dx,dy,dz,dist,fx,fy,fz,tx,ty,tz,-"


@pytest.fixture(scope="module")
def spheres():
    """The LAMMPS 3D packing read twice: with the tangential forces (variants/
    contacts_ft.local: pair/local fx fy fz and gran/hooke/history's p1 p2 p3) and from the
    normal-force dump contacts.local of the same run."""
    with_ft = read_lammps(S3 / "particles.dump", S3 / "variants" / "contacts_ft.local",
                          wall_types=[2], columns=FT_COLUMNS)
    normal = read_lammps(S3 / "particles.dump", S3 / "contacts.local", wall_types=[2],
                         columns="i,j,fn,dx,dy,dz,dist")
    return with_ft, normal


def _whole_force_balance(net):
    """Σ over contacts of the whole force on every node, (N, d), from net.force and
    net.ft (force on i: −f n̂ + ft; on j the reaction)."""
    d = net.branch()
    n = d / np.linalg.norm(d, axis=1)[:, None]
    on_i = -net.force[:, None] * n + (0.0 if net.ft is None else net.ft)
    total = np.zeros((net.n_nodes, net.dim))
    np.add.at(total, net.i, on_i)
    np.add.at(total, net.j, -on_i)
    return total


# ---------------------------------------------------------------------- the data type
def _pair(ft, pos=((0.0, 0.0), (0.0, 2.0)), **kw):
    return ForceNetwork(pos=np.asarray(pos, float), i=[0], j=[1], force=[2.0],
                        radius=[1.0, 1.0], ft=ft, **kw)


def test_ft_is_checked_at_the_door():
    net = _pair([[0.5, 0.0]])
    assert net.ft.shape == (1, 2) and not net.ft.flags.writeable
    assert _pair(None).ft is None
    with pytest.raises(ValueError, match=r"ft: expected shape \(1, 2\)"):
        _pair([[0.5, 0.0, 0.0]])
    with pytest.raises(ValueError, match="ft: .*NaN"):
        _pair([[np.nan, 0.0]])
    with pytest.raises(ValueError, match="ft: .*inf"):
        _pair([[np.inf, 0.0]])
    with pytest.raises(ValueError, match=r"ft: edge 0 has a tangential force with a component "
                       r"0\.01 along its branch vector .*split_force"):
        _pair([[0.5, 0.01]])
    _pair([[0.5, 1e-7]])  # within 1e-6 of |force| + |ft|: round-off
    with pytest.raises(ValueError, match="ft: a scalar network"):
        _pair([[0.5, 0.0]], scalar=True)


def test_split_force_and_orientation():
    rng = np.random.default_rng(5)
    branch = rng.normal(size=(20, 3))
    force = rng.normal(size=(20, 3))
    fn, ft = split_force(branch, force)
    n = branch / np.linalg.norm(branch, axis=1)[:, None]
    np.testing.assert_allclose(-fn[:, None] * n + ft, force, atol=1e-14)
    np.testing.assert_allclose((ft * n).sum(axis=1), 0, atol=1e-15)
    # a force pushing i away from j (along −n̂) is compressive: fn > 0
    fn, ft = split_force([[0.0, 1.0]], [[0.3, -2.0]])
    assert fn[0] == 2.0 and ft.tolist() == [[0.3, 0.0]]
    with pytest.raises(ValueError, match="branch: vector 0 has length 0"):
        split_force([[0.0, 0.0]], [[1.0, 0.0]])
    # oriented_down swaps an edge's ends, so ft (the force on i) changes sign
    net = _pair([[0.5, 0.0]], pos=((0.0, 2.0), (0.0, 0.0)))
    down = net.oriented_down()
    assert (down.i[0], down.j[0]) == (1, 0) and down.ft.tolist() == [[-0.5, 0.0]]


def test_csv_and_networkx_round_trips(tmp_path, spheres):
    net, _ = spheres
    back = ForceNetwork.read_csv(net.write_csv(tmp_path / "net"))
    np.testing.assert_array_equal(back.ft, net.ft)
    edges = pd.read_csv(tmp_path / "net" / "edges.csv")
    assert list(edges.columns[-3:]) == ["ft_x", "ft_y", "ft_z"]
    g = net.to_networkx()
    again = ForceNetwork.from_networkx(g)
    np.testing.assert_array_equal(again.ft, net.ft)
    np.testing.assert_array_equal(again.force, net.force)
    first = next(iter(g.edges(keys=True)))
    del g.edges[first]["ft"]
    with pytest.raises(ValueError, match="from_networkx: edge attribute 'ft' is on some edges"):
        ForceNetwork.from_networkx(g)
    # gnet's packing format: contacts.csv ft_x ft_y ft_z on particle i, bit for bit
    folder = write_gnet(net, tmp_path / "pk")
    c = pd.read_csv(folder / "contacts.csv")
    assert {"ft_x", "ft_y", "ft_z"} <= set(c.columns)
    again = read_packing(folder)
    assert again.meta["tangential"] is True
    np.testing.assert_array_equal(again.ft, net.ft)
    np.testing.assert_array_equal(again.force, net.force)
    c.drop(columns="ft_z").to_csv(folder / "contacts.csv", index=False)
    with pytest.raises(FileFormatError, match=r"tangential force columns \['ft_x', 'ft_y'\] "
                       r"without \['ft_z'\]"):
        read_packing(folder)
    c.loc[3, "ft_z"] = np.inf
    c.to_csv(folder / "contacts.csv", index=False)
    with pytest.raises(FileFormatError, match="line 5: column 'ft_z': field 'inf' is not a "
                       "finite number"):
        read_packing(folder)


# ---------------------------------------------------------------------- LAMMPS 3D, friction
def test_lammps_floor_carries_the_weight_with_the_tangential_forces(spheres):
    """The wall check: LAMMPS's Σ fz over the floor particles is the weight; gnet's floor
    force (the axis part of the whole force of every grain–floor contact) matches it to
    the 6 printed digits, where the normal forces alone give 263.45 (−4.4 %)."""
    net, normal = spheres
    info = json.loads((S3 / "lammps.json").read_text())
    assert net.meta["tangential"] is True and normal.meta["tangential"] is False
    assert normal.ft is None and net.ft.shape == (1274, 3)
    bottom = int(np.flatnonzero(net.kind == 4)[0])
    floor = {k: n.force[(n.i == bottom) | (n.j == bottom)].sum() for k, n in
             (("ft", net), ("normal", normal))}
    assert floor["ft"] == pytest.approx(-info["floor_fz_sum"], rel=2e-6)
    assert floor["ft"] == pytest.approx(info["weight"], rel=2e-6)
    assert floor["normal"] == pytest.approx(263.45, abs=0.01)
    F, _, _ = node_F_q(net)
    assert F[bottom] == pytest.approx(floor["ft"], rel=1e-12)
    # F of the grains uses normal forces only: the same numbers as from the normal dump
    np.testing.assert_array_equal(F[:504], node_F_q(normal)[0][:504])
    # grain–floor contacts have their tangential part in the floor plane
    on_floor = net.j == bottom
    assert np.all(net.ft[on_floor, 2] == 0) and np.abs(net.ft[on_floor, :2]).max() > 0.1
    # Coulomb: |ft| <= μ fn (μ = 0.5) on every grain–grain contact (0.469 at most); on the
    # floor the ratio is that of the in-plane to the vertical force of an inclined
    # contact, which may exceed μ
    ratio = np.linalg.norm(net.ft, axis=1) / np.where(net.force > 0, net.force, np.inf)
    assert 0.4 < ratio[~on_floor].max() <= 0.5


def test_lammps_2d_floor_with_friction():
    """The same check in 2D (data/lammps_real/particle_walls, μ = 0.5, discs on a floor of
    frozen discs): pair/local p1 p2 give the tangential forces, and the floor force is
    LAMMPS's Σ fy on the floor particles (224.5683), where the normal forces alone give
    223.50 (−0.5 %)."""
    pw = DATA / "lammps_real" / "particle_walls"
    info = json.loads((pw / "lammps.json").read_text())
    net = read_lammps(pw / "particles.dump", pw / "variants" / "contacts_ft.local",
                      wall_types=[2], columns="i,j,fn,dx,dy,dist,tx,ty,-")
    bottom = int(np.flatnonzero(net.kind == 4)[0])
    floor = net.force[(net.i == bottom) | (net.j == bottom)].sum()
    assert floor == pytest.approx(-info["floor_fy_sum"], rel=1e-6)
    assert net.dim == 2 and net.ft.shape == (net.n_edges, 2)


def test_lammps_grains_are_in_force_and_torque_balance(spheres):
    """At rest every grain's contact forces balance its weight m g (m = ρ 4π a³/3, ρ = 1,
    g = 1 along +z, gnet's down) to the dump's 6 digits; with the tangential forces'
    sign flipped (force on patom2 instead of patom1) they do not. Grains off the floor
    feel no contact torque: the stress is symmetric there (s_skew ≤ 1e-3 σ_1)."""
    net, normal = spheres
    weight = 4 * np.pi / 3 * net.radius[:504] ** 3
    total = _whole_force_balance(net)[:504]
    total[:, 2] += weight
    assert np.abs(total).max() < 1e-3 * weight.mean()
    flipped = net.replace(ft=-net.ft)
    bad = _whole_force_balance(flipped)[:504]
    bad[:, 2] += weight
    assert np.abs(bad).max() > 1.0
    # normal forces alone do not balance the grains: friction carries the rest
    alone = _whole_force_balance(normal)[:504]
    alone[:, 2] += weight
    assert np.abs(alone).max() > 1.0
    st = mechanics.stress(net)
    off_floor = ~np.isin(st.node, net.i[net.j == 504])
    rel = (st.s_skew / st.s_1.abs()).to_numpy()
    assert rel[off_floor].max() < 1e-3
    # on the floor the contact point moves to the plane under the grain: a lever arm
    # gnet does not keep, hence a torque there
    assert rel[~off_floor].max() > 0.1


def test_lammps_fx_fy_fz_are_central(spheres):
    """pair/local fx fy fz (any pair style's single(): fpair·(x1 − x2)) hold no
    tangential part: read alone, they are recognised as normal forces only (no ft,
    friction unknown), the same normal forces as the force column's."""
    from gnet.analysis.packing import friction_state

    net, normal = spheres
    central = read_lammps(S3 / "particles.dump", S3 / "variants" / "contacts_ft.local",
                          wall_types=[2], columns="i,j,fn,dx,dy,dz,dist,fx,fy,fz,-,-,-,-")
    assert central.meta["tangential"] is False and central.ft is None
    np.testing.assert_allclose(central.force, normal.force, rtol=1e-5)
    assert friction_state(central)[0] == "unknown"
    with pytest.raises(FileFormatError, match=r"tangential force column\(s\) \['tx', 'ty'\] "
                       r"but not \['tz'\]"):
        read_lammps(S3 / "particles.dump", S3 / "variants" / "contacts_ft.local",
                    wall_types=[2], columns="i,j,fn,dx,dy,dz,dist,-,-,-,tx,ty,-,-")


def test_stress_with_friction_is_rotation_covariant_and_exact(spheres):
    """Two discs by hand: j pushes i with normal force f along −n and tangential t:
    σ_i = (ℓ/V) n ⊗ (f n − ft), reported as its symmetric part with s_skew = |ℓ t| /(2V)
    (2D: |σ_xy − σ_yx|/2). A rotated copy of the LAMMPS packing gives R σ̄ Rᵀ."""
    f, t = 2.0, 0.5
    net = _pair([[t, 0.0]])  # i at the origin, j above (larger y), ft on i along +x
    st = mechanics.stress(net, volume="particle")
    V = np.pi
    # n = (0, 1), ℓ = 1: σ = n ⊗ (f n − ft) / V = [[0, 0], [−t, f]] / V
    np.testing.assert_allclose(st[["s_xx", "s_xy", "s_yy"]].iloc[0], [0, -t / 2 / V, f / V],
                               atol=1e-15)
    assert st.s_skew.iloc[0] == pytest.approx(t / 2 / V, rel=1e-14)
    np.testing.assert_allclose(st.s_skew, st.s_skew.iloc[0], rtol=1e-14)  # j: the same
    assert "s_skew" not in mechanics.stress(_pair(None), volume="particle")
    # rotation about the axis (x, y → y, −x) of the 3D packing: σ̄ transforms as a tensor
    full, _ = spheres
    R = np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    rot = full.replace(pos=full.pos @ R.T, ft=full.ft @ R.T, box_x=full.box_y, box_y=full.box_x)
    s0, s1 = (mechanics.packing_stress(x).iloc[0] for x in (full, rot))

    def tensor(s):  # σ̄ itself, not symmetric: the floor particles take contact torques
        return np.array([[s.s_xx, s.s_xy, s.s_xz], [s.s_yx, s.s_yy, s.s_yz],
                         [s.s_zx, s.s_zy, s.s_zz]])

    np.testing.assert_allclose(tensor(s1), R @ tensor(s0) @ R.T, atol=1e-12)
    assert s1.s_skew == pytest.approx(s0.s_skew, rel=1e-10)


# ---------------------------------------------------------------------- MercuryDPM, PeGS2
def test_mercury_real_is_frictionless(caplog):
    """The real MercuryDPM fixture (LinearViscoelasticSpecies, no friction): every .fstat
    row has ft = 0 (round-off of printed digits at most), and the reader says it read
    tangential forces."""
    for case, kw in (("flat", {"periodic_x": True}), ("rough", {}), ("multi", {})):
        data = sorted((DATA / "mercury_real" / case).glob("packing.data*"))[-1]
        net = read_packing(data, **kw)
        assert net.meta["tangential"] is True
        assert np.abs(net.ft).max() <= 1e-6 * net.force.max()


def _mercury_friction(tmp_path):
    """A hand-written 2D MercuryDPM pair with friction, as writeToFStat writes it: disc 1
    on disc 0 (contact normal inclined), disc 0 on the floor (wall 0). The tangential
    force on disc 1 is +0.3 along t = (n_y, −n_x) rotated from the normal from 0 to 1;
    the row from 0 negates normal and tangent; the wall row's tangent is negated."""
    n = np.array([0.6, 0.8])  # from disc 0 to disc 1 (y up)
    t = np.array([n[1], -n[0]])
    p0, p1 = np.array([5.0, 0.5]), np.array([5.0, 0.5]) + 0.999 * n
    data = f"2 1 0 0 10 10\n{p0[0]} {p0[1]} 0 0 0.5 0 0 1\n{p1[0]} {p1[1]} 0 0 0.5 0 0 1\n"
    rows = [f"1 1 0 {p1[0] - 0.5 * n[0]} {p1[1] - 0.5 * n[1]} 0 0.001 0 2 0.3 "
            f"{n[0]} {n[1]} 0 {t[0]} {t[1]} 0",
            f"1 0 1 {p1[0] - 0.5 * n[0]} {p1[1] - 0.5 * n[1]} 0 0.001 0 2 0.3 "
            f"{-n[0]} {-n[1]} 0 {-t[0]} {-t[1]} 0",
            "1 0 -1 5 0 0 0.001 0 3 0.1 0 -1 0 -1 0 0"]
    head = "# 1 1\n# 0 0 0 10 10 0\n# 0.5 0.5 0 0 0 0\n"
    (tmp_path / "f.data").write_text(data)
    (tmp_path / "f.fstat").write_text(head + "\n".join(rows) + "\n")
    return tmp_path / "f.data", t


def test_mercury_tangential_force_acts_on_the_first_particle(tmp_path):
    data, t = _mercury_friction(tmp_path)
    net = read_packing(data)
    assert net.meta["tangential"] is True
    e = int(np.flatnonzero((net.i == 1) & (net.j == 0) | (net.i == 0) & (net.j == 1))[0])
    on_1 = 0.3 * np.array([t[0], -t[1]])  # gnet's y points down
    np.testing.assert_allclose(net.ft[e], on_1 if net.i[e] == 1 else -on_1, atol=1e-12)
    # the floor row's tangent is written negated: the force on disc 0 is +0.1 x
    w = int(np.flatnonzero(net.kind[net.j] == 4)[0])
    np.testing.assert_allclose(net.ft[w], [0.1, 0.0], atol=1e-15)
    assert net.force[w] == pytest.approx(3.0)


def test_mercury_writer_round_trip_keeps_ft(tmp_path):
    net = read_packing(_mercury_friction(tmp_path)[0])
    write_mercury(net, tmp_path / "w.data")
    back = read_packing(tmp_path / "w.data")

    def by_pair(n):
        return {(min(a, b), max(a, b)): (s * ft) for a, b, ft in zip(n.i, n.j, n.ft)
                for s in [1.0 if a < b else -1.0]}

    a, b = by_pair(net), by_pair(back)
    assert a.keys() == b.keys()
    for k in a:
        np.testing.assert_allclose(b[k], a[k], atol=1e-15)


def test_pegs_real_tangential_forces():
    """PeGS2's own output: f·sin α becomes ft, perpendicular to the contact (checked by
    ForceNetwork), horizontal on wall contacts; pairs fitted from both discs average
    the two fits' forces on the lower-id disc."""
    step = DATA / "pegs_real" / "step09"
    net = read_packing(step, frame=1)
    assert net.meta["tangential"] is True
    walls = np.isin(net.kind[net.j], (3, 4))
    assert np.all(net.ft[walls, 1] == 0) and np.abs(net.ft).max() > 0
    adj = np.loadtxt(step / "Adjacency_list.txt", delimiter=",")
    adj = adj[adj[:, 0] == 1]
    pos = {int(r[1]): r[2:4] for r in np.loadtxt(step / "particle_positions.txt",
                                                  delimiter=",") if r[0] == 1}
    rows = {(int(r[1]), int(r[2])): r[3] for r in adj}
    ids = net.id
    for e in np.flatnonzero(~walls):
        a, b = int(ids[net.i[e]]), int(ids[net.j[e]])
        u = (pos[b] - pos[a]) / np.linalg.norm(pos[b] - pos[a])
        t = np.array([-u[1], u[0]])  # u turned by +90° in image coordinates
        fits = [rows[(a, b)]] + ([rows[(b, a)]] if (b, a) in rows else [])
        # the fit from b is the force on b: along t_b = −t, its reaction on a is +ft_b·t
        np.testing.assert_allclose(net.ft[e], np.mean(fits) * t, atol=1e-12)


def test_pegs_one_contact_from_both_discs(tmp_path):
    (tmp_path / "c.txt").write_text("10,10,5,0\n20,10,5,0\n")
    (tmp_path / "a.txt").write_text("1,1,2,0.2,1.0\n1,2,1,0.4,1.2\n")
    net = read_pegs(tmp_path / "c.txt", tmp_path / "a.txt")
    np.testing.assert_allclose(net.force, [1.1])
    # u from disc 1 to disc 2 = +x; t = (0, 1) (y down); the mean of the two fits
    np.testing.assert_allclose(net.ft, [[0.0, 0.3]], atol=1e-15)


# ---------------------------------------------------------------------- gnet analyze
def test_analyze_reports_tangential(tmp_path, capsys, spheres):
    net, normal = spheres
    # the normal-force dump leaves friction unknown; the run's mu = 0.5 is given
    t = packing_tables([net, normal], labels=["ft", "normal"],
                       mechanics=MechanicsOptions(), rattlers=RattlerOptions(friction="yes"))
    assert t["packings"]["tangential"].tolist() == [True, False]
    assert "s_skew" in t["particles"] and "stress_skew" in t["packings"]
    assert t["particles"].loc[t["particles"].packing == "normal", "s_skew"].isna().all()
    assert main(["analyze", str(S3), "--contacts", str(S3 / "variants" / "contacts_ft.local"),
                 "--wall-types", "2", "--local-columns", FT_COLUMNS, "--no-figures",
                 "--out", str(tmp_path / "out")]) == 0
    assert "tangential forces: all, friction in 1 (sum |ft| > 0.001 sum |f| between particles" \
        in capsys.readouterr().out
    assert pd.read_csv(tmp_path / "out" / "packings.csv")["tangential"].tolist() == [True]
    # central force vectors (LAMMPS walls_3d: fx fy fz) are normal forces only: friction
    # is unknown from the file, refused until given, and the line says none were read
    walls = ["analyze", str(DATA / "lammps_real" / "walls_3d"), "--wall-types", "2,3",
             "--no-figures", "--out", str(tmp_path / "w")]
    assert main(walls) == 2
    assert "friction unknown" in capsys.readouterr().err
    assert main([*walls, "--friction", "no"]) == 0
    assert "tangential forces: none (normal forces only)" in capsys.readouterr().out
    assert pd.read_csv(tmp_path / "w" / "packings.csv")["friction"].tolist() == ["no"]


def test_friction_auto_reads_the_tangential_forces(spheres):
    """friction='auto' with a silent meta asks the data: LAMMPS gran/hooke/history's
    tangential forces (contacts_ft.local, 2D and 3D) are friction, 2 contacts;
    MercuryDPM's real ft (~1e-8 |f|, no friction in its species) are round-off, d+1 (or
    d on its free surface); no ft at all leaves friction unknown: refused where the
    rule depends on it."""
    from gnet.analysis.packing.contacts import FRICTION_FT_RATIO, rattler_rule

    pw = DATA / "lammps_real" / "particle_walls"
    for net in (spheres[0], read_lammps(pw / "particles.dump", pw / "variants" /
                                        "contacts_ft.local", wall_types=[2],
                                        columns="i,j,fn,dx,dy,dist,tx,ty,-")):
        n, why = rattler_rule(net)
        assert n == 2 and why.startswith("frictional, 2 force-bearing contacts: the file's "
                                         "tangential forces are friction, sum |ft| = 0.")
    with pytest.raises(ValueError, match="friction unknown"):  # the normal-force dump
        rattler_rule(spheres[1])
    for case, kw in (("flat", {"periodic_x": True}), ("rough", {}), ("multi", {})):
        data = sorted((DATA / "mercury_real" / case).glob("packing.data*"))[-1]
        net = read_packing(data, **kw)
        n, why = rattler_rule(net)
        assert n in (2, 3) and "tangential forces are zero to round-off" in why, case
        assert n == 3 or why.startswith("a free surface")
        # the ratio is far from the threshold on both sides
        ratio = np.linalg.norm(net.ft, axis=1).sum() / np.abs(net.force).sum()
        assert ratio < 1e-6 * FRICTION_FT_RATIO
    # the threshold itself, on one packing: ft of 1e-4 |f| is round-off, 1e-2 friction
    net = spheres[0]
    t = net.ft / np.maximum(np.linalg.norm(net.ft, axis=1), 1e-300)[:, None]
    small = net.replace(ft=1e-4 * net.force[:, None] * t)
    assert rattler_rule(small)[0] == 3  # d on its free surface: frictionless
    assert rattler_rule(net.replace(ft=1e-2 * net.force[:, None] * t))[0] == 2


def test_friction_auto_puts_meta_and_the_user_before_the_data(spheres):
    """The order of evidence: the user, then meta (friction, mu, gnet MD's kinetic mu),
    then the data."""
    from gnet.analysis.packing.contacts import rattler_rule

    net = spheres[0]  # frictional by its ft
    for meta, n in (({"friction": False}, 4), ({"mu": 0.0}, 4), ({"mu": 0.5}, 2),
                    ({"params": {"mu": 0.3}}, 4)):
        got = rattler_rule(net.replace(meta={**net.meta, **meta}))
        assert got[0] in (n, n - 1) and "tangential" not in got[1], meta  # n - 1: free surface
        assert ("meta" in got[1] or "gnet MD" in got[1]), got[1]
    assert rattler_rule(net, friction="no")[0] == 4
    assert rattler_rule(net, min_contacts=5)[0] == 5

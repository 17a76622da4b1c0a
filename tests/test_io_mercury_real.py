"""The MercuryDPM reader on files MercuryDPM wrote (data/mercury_real, see data/README.md):
150 discs settled under gravity (g = 1 along -y) on a flat wall (x periodic), on a base of
15 fixed particles (side walls), and with one file per output time; 300 frictionless
spheres settled under gravity (g = 1 along -z) on a flat wall, periodic in x and y (3D).
Counts are checked against the raw files parsed here with numpy, the floor force against
the weight MercuryDPM computed (packing.weight)."""

from pathlib import Path

import numpy as np
import pytest

from gnet.analysis.packing import contact_summary, rattler_rule
from gnet.cli import main
from gnet.io import FileFormatError, detect_format, read_mercury, read_packing, write_mercury
from gnet.io.mercury import fstat_for, mercury_frames
from gnet.network import BOTTOM_WALL_ID

REAL = Path(__file__).resolve().parents[1] / "data" / "mercury_real"


def raw(data, fstat=None, dim=2):
    """Last .data frame and the .fstat rows at its time, parsed without gnet (frame
    headers: 6 numbers in 2D, 8 in 3D)."""
    lines = Path(data).read_text().splitlines()
    heads = [k for k, s in enumerate(lines) if len(s.split()) == (6 if dim == 2 else 8)]
    k = heads[-1]
    n, t = int(lines[k].split()[0]), float(lines[k].split()[1])
    parts = np.loadtxt(lines[k + 1:k + 1 + n])
    rows = np.loadtxt([s for s in Path(fstat or fstat_for(data)).read_text().splitlines()
                       if not s.startswith("#")], ndmin=2)
    return t, parts, rows[np.isclose(rows[:, 0], t, rtol=1e-12, atol=0)]


def weight(case):
    return float(np.loadtxt(REAL / case / "packing.weight")[1])


def floor_force(net):
    wall = np.flatnonzero(net.kind == 4)[0]
    return float(net.force[(net.i == wall) | (net.j == wall)].sum())


def test_fstat_rows_are_16_columns_and_gnet_writes_the_same_layout(tmp_path):
    real = [s.split() for s in (REAL / "flat" / "packing.fstat").read_text().splitlines()]
    head = [r for r in real if r[0] == "#"][:3]
    body = [r for r in real if r[0] != "#"]
    assert {len(r) for r in body} == {16}
    net = read_mercury(REAL / "flat" / "packing.data", periodic_x=True)
    write_mercury(net, tmp_path / "g.data", time=60.0)
    mine = [s.split() for s in (tmp_path / "g.fstat").read_text().splitlines()]
    assert [len(r) for r in mine if r[0] == "#"][:3] == [len(r) for r in head] == [3, 7, 7]
    assert {len(r) for r in mine if r[0] != "#"} == {16}
    data_real = (REAL / "flat" / "packing.data").read_text().splitlines()
    data_mine = (tmp_path / "g.data").read_text().splitlines()
    assert len(data_mine[0].split()) == len(data_real[0].split()) == 6
    assert len(data_mine[1].split()) == len(data_real[1].split()) == 8
    back = read_mercury(tmp_path / "g.data", periodic_x=True)
    np.testing.assert_allclose(np.sort(back.force), np.sort(net.force), rtol=1e-12)


def test_flat_wall_counts_and_floor_force_equals_the_weight():
    t, parts, rows = raw(REAL / "flat" / "packing.data")
    net = read_mercury(REAL / "flat" / "packing.data", periodic_x=True)
    assert net.meta["time"] == t  # the last frame by default
    pairs = {tuple(sorted(r)) for r in rows[:, 1:3].astype(int) if r[1] >= 0}
    walls = int((rows[:, 2] < 0).sum())
    s = contact_summary(net)
    assert s["N"] == parts.shape[0] == 150
    assert s["N_C_discs"] == len(pairs) and 2 * len(pairs) == int((rows[:, 2] >= 0).sum())
    assert s["N_C_walls"] == walls
    assert s["Z"] == pytest.approx((2 * len(pairs) + walls) / 150)
    assert net.meta["side_wall_contacts_dropped"] == 0
    assert floor_force(net) == pytest.approx(weight("flat"), rel=0.01)
    assert floor_force(net) == pytest.approx(rows[rows[:, 2] < 0, 8].sum(), rel=1e-12)


def test_without_periodic_x_the_error_asks_for_it():
    with pytest.raises(FileFormatError, match=r"packing.fstat: line \d+: particles \d+ and \d+ .* "
                       r"about the box width 15 .*periodic in x\? pass periodic_x=True "
                       r"\(CLI --periodic-x\)"):
        read_mercury(REAL / "flat" / "packing.data")


def test_rough_base_contacts_are_listed_once_and_can_be_the_floor():
    t, parts, rows = raw(REAL / "rough" / "packing.data")
    fixed = np.flatnonzero((parts[:, 2] == 0) & (parts[:, 3] == 0) & (parts[:, 6] == 0))
    assert fixed.size == 15
    first = set(rows[:, 1].astype(int))
    assert not first & set(fixed)  # MercuryDPM never writes a fixed particle first
    on_base = np.isin(rows[:, 2], fixed)
    assert on_base.sum() > 0
    plain = read_mercury(REAL / "rough" / "packing.data")
    assert plain.meta["fixed_particles"] == 15
    assert contact_summary(plain)["N"] == 165
    floor = read_mercury(REAL / "rough" / "packing.data", fixed_as_wall=True)
    s = contact_summary(floor)
    # wall contacts: the base's and the side InfiniteWalls' (counted in Z, no flat edge)
    sides = int((rows[:, 2] < 0).sum())
    assert s["N"] == 150 and s["N_C_walls"] == int(on_base.sum()) + sides
    assert floor.meta["side_wall_contacts_dropped"] == sides
    # the floor carries the vertical components fn |n_y| of the base contacts: the weight
    ny = np.abs(rows[on_base, 11])
    assert floor_force(floor) == pytest.approx((rows[on_base, 8] * ny).sum(), rel=1e-6)
    assert floor_force(floor) == pytest.approx(weight("rough"), rel=0.01)


def test_a_lost_copy_of_a_mobile_pair_is_still_an_error(tmp_path):
    lines = (REAL / "rough" / "packing.fstat").read_text().splitlines()
    t = raw(REAL / "rough" / "packing.data")[0]
    k = next(n for n, s in enumerate(lines) if not s.startswith("#") and float(s.split()[0]) == t
             and int(s.split()[2]) >= 15)  # a mobile-mobile row of the last frame
    (tmp_path / "r.data").write_bytes((REAL / "rough" / "packing.data").read_bytes())
    (tmp_path / "r.fstat").write_text("\n".join(lines[:k] + lines[k + 1:]) + "\n")
    with pytest.raises(FileFormatError, match=r"is listed once, but particle \d+ is mobile"):
        read_mercury(tmp_path / "r.data")


def test_multiple_files_series():
    frames = mercury_frames(REAL / "multi" / "packing.data.0002")
    assert [f.name for f in frames] == [f"packing.data.{k:04d}" for k in range(5)]
    assert mercury_frames(REAL / "multi") == frames
    assert fstat_for(frames[3]).name == "packing.fstat.0003"
    assert detect_format(frames[3]) == detect_format(REAL / "multi") == "mercury"
    last = read_packing(REAL / "multi")
    assert last.meta["source"] == str(frames[-1])
    t, parts, rows = raw(frames[-1])
    assert contact_summary(last)["N_C_discs"] == int((rows[:, 2] >= 0).sum()) // 2
    assert floor_force(last) == pytest.approx(weight("multi"), rel=0.01)
    assert last.meta["side_wall_contacts_dropped"] > 0
    t1 = float((frames[1]).read_text().split()[1])
    assert read_packing(REAL / "multi", time=t1).meta["source"] == str(frames[1])
    with pytest.raises(FileFormatError, match="no file of the series is at time 7"):
        read_packing(REAL / "multi", time=7.0)


def test_one_analyze_call_per_real_run(tmp_path):
    import pandas as pd

    # free surface on top and frictional discs: the iterative 3-contact rattler rule would
    # remove every disc, so these runs use --min-contacts 2
    frames = [str(f) for f in mercury_frames(REAL / "multi")[-2:]]
    assert main(["analyze", *frames, "--min-contacts", "2", "--out", str(tmp_path / "m"),
                 "--no-figures"]) == 0
    assert len(pd.read_csv(tmp_path / "m" / "packings.csv")) == 2
    assert main(["analyze", str(REAL / "flat" / "packing.data"), "--periodic-x",
                 "--min-contacts", "2", "--out", str(tmp_path / "f"), "--no-figures"]) == 0
    pk = pd.read_csv(tmp_path / "f" / "packings.csv")
    assert pk["N"].tolist() == [150]


def test_wall_contact_side_uses_the_contact_point():
    net = read_mercury(REAL / "multi" / "packing.data.0004")
    t, parts, rows = raw(REAL / "multi" / "packing.data.0004")
    wall = rows[:, 2] < 0
    below = rows[wall, 4] < parts[rows[wall, 1].astype(int), 1] - 0.25
    assert int((net.j == np.flatnonzero(net.kind == 4)[0]).sum()) == int(below.sum())
    assert net.meta["side_wall_contacts_dropped"] == int((~below).sum())
    assert BOTTOM_WALL_ID == -1


def net_side(data):
    return read_mercury(data).meta["side_wall_contacts_dropped"]


def test_damped_contacts_that_separate_go_through_the_negative_forces_policy():
    # impact/: stopped at t = 3 while discs still land; MercuryDPM's fn includes damping
    t, parts, rows = raw(REAL / "impact" / "packing.data")
    once = rows[(rows[:, 2] < 0) | (rows[:, 1] < rows[:, 2])]  # one row per contact
    i = once[:, 1].astype(int)
    side = (once[:, 2] < 0) & (np.abs(once[:, 4] - parts[i, 1]) <= 0.5 * parts[i, 4])
    assert side.sum() == net_side(REAL / "impact" / "packing.data")
    once = once[~side]  # side-wall contacts are dropped (one of them is tensile)
    neg = once[:, 8] < 0
    assert neg.sum() == 5
    net = read_mercury(REAL / "impact" / "packing.data")
    nf = net.meta["negative_forces"]
    assert nf["count"] == 5 and nf["min"] == once[neg, 8].min()
    assert nf["share"] == pytest.approx(np.abs(once[neg, 8]).sum() / np.abs(once[:, 8]).sum())
    assert (net.force >= 0).all() and net.n_edges == len(once)
    dropped = read_mercury(REAL / "impact" / "packing.data", negative_forces="drop")
    assert dropped.n_edges == net.n_edges - 5
    with pytest.raises(FileFormatError, match=r"normal force -\d.* < 0 \(5 negative in all\)"):
        read_mercury(REAL / "impact" / "packing.data", negative_forces="error")


def test_unpadded_multiple_files_names_sort_by_counter(tmp_path):
    # FileType::MULTIPLE_FILES names files name.data.6 (no padding): 10 comes after 9
    src = REAL / "multi"
    for new, old in ((9, 3), (10, 4)):
        for kind in ("data", "fstat"):
            data = (src / f"packing.{kind}.{old:04d}").read_bytes()
            (tmp_path / f"run.{kind}.{new}").write_bytes(data)
    frames = mercury_frames(tmp_path / "run.data.9")
    assert [f.name for f in frames] == ["run.data.9", "run.data.10"]
    assert detect_format(tmp_path) == "mercury"
    assert read_packing(tmp_path).meta["fstat"] == str(tmp_path / "run.fstat.10")
    with pytest.raises(FileFormatError, match="not a MercuryDPM .data file name"):
        mercury_frames(tmp_path / "run.fstat.9")


# ---------------------------------------------------------------------- 3D spheres
S3 = REAL / "spheres_3d" / "packing.data"


def test_3d_spheres_counts_rattlers_and_floor_force_equals_the_weight():
    """GnetFixtures3D.cpp: 300 frictionless spheres at rest on a flat floor, periodic in x
    and y. The floor is flat and the spheres frictionless, so the normal forces on it
    carry the whole weight Σ m g (MercuryDPM's masses, packing.weight)."""
    t, parts, rows = raw(S3, dim=3)
    assert parts.shape == (300, 14)  # x y z v(3) radius θ(3) ω(3) species
    assert len(np.unique(rows[:, 0])) == 1  # the driver writes one frame
    net = read_packing(S3, periodic_x=True, periodic_y=True)
    assert net.dim == 3 and net.axis == 2 and (net.box_x, net.box_y) == (6.0, 6.0)
    assert net.meta["time"] == t and net.meta["down"] == "-z"
    pairs = {tuple(sorted(r)) for r in rows[:, 1:3].astype(int) if r[1] >= 0}
    floor_rows = rows[rows[:, 2] < 0]
    assert 2 * len(pairs) == int((rows[:, 2] >= 0).sum())  # mobile pairs written twice
    assert np.all(floor_rows[:, 2] == -1) and np.allclose(np.abs(floor_rows[:, 12]), 1.0)
    s = contact_summary(net)
    assert (s["N"], s["N_C_discs"], s["N_C_walls"]) == (300, len(pairs), len(floor_rows)) \
        == (300, 882, 35)
    assert s["Z"] == pytest.approx((2 * 882 + 35) / 300, abs=1e-12)
    # frictionless spheres under a free surface: fewer than d = 3 force-bearing contacts
    # (the weight is the fourth force) make a rattler, removed iteratively; recounted here
    # from the raw rows
    assert rattler_rule(net)[0] == 3
    bearing = rows[rows[:, 8] > 0][:, 1:3].astype(int)
    alive = np.ones(300, bool)
    while True:
        ok = bearing[alive[bearing[:, 0]] & ((bearing[:, 1] < 0) | alive[bearing[:, 1]])]
        low = alive & (np.bincount(ok[:, 0], minlength=300) < 3)  # each row from its side
        if not low.any():
            break
        alive &= ~low
    assert s["rattlers"] == int((~alive).sum()) == 2
    assert net.meta["negative_forces"]["count"] == 0
    w, kinetic = np.loadtxt(S3.with_suffix(".weight"))[1:]
    assert kinetic < 1e-6 * w  # at rest
    floor = floor_force(net)
    assert floor == pytest.approx(floor_rows[:, 8].sum(), rel=1e-12)
    assert floor == pytest.approx(w, rel=1e-5)  # measured: -1.3e-6
    with pytest.raises(FileFormatError, match=r"apart in x, about the box width 6 .*"
                       r"periodic_x=True"):
        read_packing(S3, periodic_y=True)


def test_3d_spheres_one_analyze_call(tmp_path, capsys):
    out = tmp_path / "s3"
    assert main(["analyze", str(S3), "--periodic-x", "--periodic-y", "--mechanics",
                 "--out", str(out)]) == 0
    assert "gnet analyze: 1 packing(s), 300 spheres, N_C = 917" in capsys.readouterr().out
    import pandas as pd

    pk = pd.read_csv(out / "packings.csv").iloc[0]
    assert (pk["N"], pk["N_C"], pk["rattlers"]) == (300, 917, 2)
    assert (out / "network.png").is_file() and (out / "chains.png").is_file()


def test_side_walls_in_z_and_wall_forces_equal_mercurydpms_own():
    """Bottom and side InfiniteWalls (walls/: the multi/ run in one file, with
    packing.walls, MercuryDPM's own getForce() of every wall after the last step and its
    contact count): the side-wall contacts count in Z (N_C_walls is the walls' contact
    count), and in the mechanics view every side-wall contact is a WALL_POINT node on
    the wall (the .fstat point, mid-overlap, moved δ/2 to it), so each wall's force (the
    floor's and every side wall's, summed over its contacts) equals MercuryDPM's (y up
    there, down in gnet)."""
    from gnet.analysis.mechanics import packing_stress, wall_forces
    from gnet.network import NodeKind

    walls = np.loadtxt(REAL / "walls" / "packing.walls", ndmin=2)  # time index fx fy fz n
    data = REAL / "walls" / "packing.data"
    flat = read_packing(data)
    view = read_packing(data, walls="particles")
    assert flat.meta["time"] == pytest.approx(walls[0, 0], rel=1e-9)  # .data: 6 digits
    assert contact_summary(flat, min_contacts=2)["N_C_walls"] == int(walls[:, 5].sum())
    assert len(flat.meta["side_wall_contacts"]["ids"]) == int(walls[1:, 5].sum())
    flip = np.array([1.0, -1.0])
    scale = 1e-9 * np.abs(walls[:, 2:4]).max()  # the .fstat's 10 digits, the .data's centres
    floor = wall_forces(view)["floor"]
    np.testing.assert_allclose(floor["vector"], flip * walls[0, 2:4], rtol=1e-9, atol=scale)
    assert floor["contacts"] == walls[0, 5]
    point = np.flatnonzero(view.kind[view.j] == NodeKind.WALL_POINT)
    grain, at = view.i[point], view.j[point]
    u = view.pos[grain] - view.pos[at]
    u /= np.linalg.norm(u, axis=1)[:, None]
    on_wall = -(view.force[point, None] * u + view.ft[point])  # the force on the wall
    left = view.pos[at, 0] < 7.5
    for rows, w in ((left, 1), (~left, 2)):
        assert rows.sum() == walls[w, 5]
        np.testing.assert_allclose(on_wall[rows].sum(axis=0), flip * walls[w, 2:4],
                                   rtol=1e-9, atol=scale)
    np.testing.assert_allclose(view.pos[at[left], 0], 0.0, atol=1e-8)  # on the wall
    np.testing.assert_allclose(view.pos[at[~left], 0], 15.0, rtol=1e-9)
    ps = packing_stress(view).iloc[0]
    assert abs(ps["s_xy"] - ps["s_yx"]) < 1e-6 * ps["s_xx"]  # balanced torques, sides kept

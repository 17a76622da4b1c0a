"""The LAMMPS reader on files LAMMPS itself wrote (data/lammps_real, LAMMPS 22 Jul 2025):
counts checked against the raw dumps read with numpy, the floor force against the weight
and against LAMMPS's own sum, and a run of real LAMMPS analysed by ``gnet analyze``."""

import ctypes
import gzip
import json
import logging
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from gnet.analysis.packing import contact_summary, rattler_rule
from gnet.io import FileFormatError, read_lammps, read_packing
from gnet.io.lammps import RECIPE

ROOT = Path(__file__).resolve().parents[1]
REAL = ROOT / "data" / "lammps_real"
PW = REAL / "particle_walls"
FW = REAL / "fix_walls"
W3 = REAL / "walls_3d"
COLS = "i,j,fn,dx,dy,dist"


def _snapshot(path, timestep):
    """The rows of one snapshot of a LAMMPS dump as a DataFrame, by plain text parsing
    (independent of gnet's reader; a .gz file is decompressed)."""
    if path.suffix == ".gz":
        with gzip.open(path, "rt") as fh:
            lines = fh.read().splitlines()
    else:
        lines = path.read_text().splitlines()
    k = 0
    while k < len(lines):
        assert lines[k] == "ITEM: TIMESTEP"
        ts, n = int(lines[k + 1]), int(lines[k + 3])
        cols = lines[k + 8].split()[2:]
        if ts == timestep:
            rows = [r.split() for r in lines[k + 9:k + 9 + n]]
            return pd.DataFrame(np.array(rows, float), columns=cols)
        k += 9 + n
    raise AssertionError(f"no timestep {timestep}")


def _floor_force(net):
    bottom = net.n_nodes - 2
    return float(net.force[(net.i == bottom) | (net.j == bottom)].sum())


def _lammps(name):
    return json.loads((REAL / name / "lammps.json").read_text())


@pytest.fixture(scope="module")
def pw():
    return read_packing(PW, wall_types=[2], columns=COLS)


def test_particle_walls_counts_match_the_raw_dump(pw):
    atoms = _snapshot(PW / "particles.dump", 80000)
    local = _snapshot(PW / "contacts.local", 80000)
    kind = dict(zip(atoms["id"].astype(int), atoms["type"].astype(int)))
    t1 = local["c_pl[1]"].astype(int).map(kind)
    t2 = local["c_pl[2]"].astype(int).map(kind)
    bearing = local["c_pf[1]"] > 0
    n = int((atoms["type"] == 1).sum())
    n_dd = int((bearing & (t1 == 1) & (t2 == 1)).sum())
    n_dw = int((bearing & ((t1 == 2) ^ (t2 == 2))).sum())
    s = contact_summary(pw)
    assert (s["N"], s["N_C_discs"], s["N_C_walls"]) == (n, n_dd, n_dw) == (285, 486, 29)
    assert s["N_C"] == n_dd + n_dw
    assert s["Z"] == pytest.approx((2 * n_dd + n_dw) / n, abs=1e-12)
    assert pw.meta["wall_contacts_source"] == "particles"
    assert pw.meta["timestep"] == 80000  # the last snapshot by default
    assert pw.meta["negative_forces"]["count"] == 0


def test_particle_walls_floor_force_is_the_weight(pw):
    meta = _lammps("particle_walls")
    local = _snapshot(PW / "contacts.local", 80000)
    atoms = _snapshot(PW / "particles.dump", 80000)
    kind = dict(zip(atoms["id"].astype(int), atoms["type"].astype(int)))
    wall = (local["c_pl[1]"].astype(int).map(kind) == 2) ^ (
        local["c_pl[2]"].astype(int).map(kind) == 2)
    # independent: Σ fn |dy| / |(dx, dy)| over grain-floor rows of the raw dump
    ny = local["c_pf[3]"].abs() / np.hypot(local["c_pf[2]"], local["c_pf[3]"])
    raw = float((local["c_pf[1]"] * ny)[wall].sum())
    floor = _floor_force(pw)
    assert floor == pytest.approx(raw, rel=1e-9)
    # at rest the floor carries the weight; LAMMPS's own Σ fy on the floor particles also
    # holds the vertical part of the friction forces, which pair/local force leaves out
    assert floor == pytest.approx(meta["weight"], rel=0.01)
    assert floor == pytest.approx(-meta["floor_fy_sum"], rel=0.01)
    assert -meta["floor_fy_sum"] == pytest.approx(meta["weight"], rel=1e-4)  # LAMMPS at rest


def test_fx_fy_recipe_reads_like_force_dx_dy_dist(pw):
    """pair/local fx fy is the force on patom1: its projection on x_1 - x_2 is the
    compressive-positive normal force, equal to pair/local force to the printed precision
    (6 digits; wall contacts take their direction from the 6-digit positions)."""
    fxfy = read_lammps(PW / "particles.dump", PW / "variants" / "contacts_fxfy.local",
                       wall_types=[2], columns="i,j,fx,fy")
    for name in ("i", "j"):
        np.testing.assert_array_equal(getattr(fxfy, name), getattr(pw, name))
    np.testing.assert_allclose(fxfy.force, pw.force, rtol=1e-4, atol=1e-5)
    assert (fxfy.force > 0).all()
    a, b = contact_summary(fxfy), contact_summary(pw)
    assert [a[k] for k in ("N", "N_C", "N_C_walls", "rattlers")] == [
        b[k] for k in ("N", "N_C", "N_C_walls", "rattlers")]


def test_cutoff_type_open_pairs_are_dropped_and_counted(pw):
    path = PW / "variants" / "contacts_cutoff_type.local"
    net = read_lammps(PW / "particles.dump", path, wall_types=[2], columns=COLS)
    local = _snapshot(path, 80000)
    atoms = _snapshot(PW / "particles.dump", 80000)
    r = dict(zip(atoms["id"].astype(int), atoms["radius"]))
    radii = local["c_plt[1]"].astype(int).map(r) + local["c_plt[2]"].astype(int).map(r)
    open_rows = int(((local["c_pft[4]"] > radii) & (local["c_pft[1]"] == 0)).sum())
    assert open_rows == len(local) - len(_snapshot(PW / "contacts.local", 80000)) > 100
    assert net.meta["open_pairs_dropped"] == open_rows
    assert net.meta["open_wall_pairs_dropped"] > 0  # grain-floor pairs listed at force 0
    for name in ("i", "j", "force"):
        np.testing.assert_array_equal(getattr(net, name), getattr(pw, name))


def test_snapshot_in_motion_counts_tensile_rows():
    local = _snapshot(PW / "contacts.local", 6000)
    negative = local["c_pf[1]"] < 0
    assert negative.sum() > 0
    net = read_packing(PW, wall_types=[2], columns=COLS, timestep=6000)
    neg = net.meta["negative_forces"]
    assert neg["count"] == int(negative.sum())
    assert neg["min"] == pytest.approx(local["c_pf[1]"].min())
    assert (net.force >= 0).all()
    dropped = read_packing(PW, wall_types=[2], columns=COLS, timestep=6000, negative_forces="drop")
    assert dropped.n_edges == net.n_edges - neg["count"]
    with pytest.raises(FileFormatError, match="negative_forces"):
        read_packing(PW, wall_types=[2], columns=COLS, timestep=6000, negative_forces="error")


def test_wall_types_must_match_an_atom():
    with pytest.raises(FileFormatError, match=r"wall_types \[3\]: no atom has this type.*\[1, 2\]"):
        read_packing(PW, wall_types=[3], columns=COLS)


#: The real fixtures whose walls are atoms of their own type, the ENTRIES roles they need
#: and the types LAMMPS's input script made walls (in.<case>: "group floor type 2").
WALL_TYPE_CASES = [("particle_walls", COLS, [2]), ("granular_floor_2d", None, [2]),
                   ("spheres_3d", "i,j,fn,dx,dy,dz,dist", [2]),
                   ("granular_pile_3d", None, [2]), ("walls_3d", None, [2, 3])]


@pytest.mark.parametrize("case,columns,walls", WALL_TYPE_CASES,
                         ids=[c[0] for c in WALL_TYPE_CASES])
def test_wall_type_without_wall_types_is_refused_with_the_option(case, columns, walls):
    # the floor (and lid) particles of every real fixture, read without wall_types, are
    # refused; the option the message names reads them as LAMMPS's own script made them
    with pytest.raises(ValueError, match="look like walls") as err:
        read_packing(REAL / case, columns=columns)
    named = re.search(r"pass wall_types=\[([\d,]+)\]", str(err.value))
    assert named and [int(t) for t in named.group(1).split(",")] == walls
    assert "wall_types='none' (gnet analyze --no-walls)" in str(err.value)
    net = read_packing(REAL / case, columns=columns, wall_types=walls)
    meta = _lammps(case)
    assert net.meta["wall_contacts_source"] == "particles"
    assert int((net.kind == 0).sum()) == meta["grains"]


def test_no_walls_reads_every_atom_as_a_disc_without_wall_advice(caplog):
    with caplog.at_level(logging.WARNING, logger="gnet.io.lammps"):
        net = read_packing(PW, columns=COLS, wall_types="none")
    assert net.meta["wall_contacts_source"] == "none"
    assert int((net.kind == 0).sum()) == 285 + 24  # grains and floor, as said
    assert "wall_types=" not in caplog.text  # said to have none: no advice to name one
    with pytest.raises(ValueError, match="wall_types: 'none' says"):
        read_packing(FW, wall_types="none", wall_columns="f_floor")


def test_a_second_type_of_grains_is_not_taken_for_a_wall(tmp_path, caplog):
    # the floor made type 1 and every other grain type 3: two types of moving grains,
    # touched from all sides, neither a layer at a boundary: read with the warning only
    lines = (PW / "particles.dump").read_text().splitlines()
    out, k = [], 0
    while k < len(lines):
        n = int(lines[k + 3])
        cols = lines[k + 8].split()[2:]
        out += lines[k:k + 9]
        for r, row in enumerate(lines[k + 9:k + 9 + n]):
            v = row.split()
            t = cols.index("type")
            v[t] = "1" if v[t] == "2" else ("3" if r % 2 else "1")
            out.append(" ".join(v))
        k += 9 + n
    (tmp_path / "particles.dump").write_text("\n".join(out) + "\n")
    (tmp_path / "contacts.local").write_text((PW / "contacts.local").read_text())
    with caplog.at_level(logging.WARNING, logger="gnet.io.lammps"):
        net = read_packing(tmp_path, columns=COLS)
    assert int((net.kind == 0).sum()) == 309
    assert "type 1: " in caplog.text and "type 3: " in caplog.text


def test_fix_wall_gran_without_wall_columns_warns(caplog):
    with caplog.at_level(logging.WARNING, logger="gnet.io.lammps"):
        net = read_packing(FW)  # columns named by dump_modify colname: no --local-columns
    assert net.meta["wall_contacts_source"] == "none"
    assert "no wall contacts" in caplog.text and "pass wall_columns='f_floor'" in caplog.text
    assert "f_floor" in caplog.text


def test_fix_wall_gran_contacts_give_the_floor_force():
    meta = _lammps("fix_walls")
    atoms = _snapshot(FW / "particles.dump", 80000)
    local = _snapshot(FW / "contacts.local", 80000)
    on_floor = atoms["f_floor[1]"] == 1
    net = read_packing(FW, wall_columns="f_floor")
    s = contact_summary(net)
    assert net.meta["wall_contacts_source"] == "fix"
    assert s["N"] == len(atoms) == meta["grains"]
    assert s["N_C_walls"] == int(on_floor.sum()) > 0
    assert s["N_C_discs"] == int((local["force"] > 0).sum())
    floor = _floor_force(net)
    assert floor == pytest.approx(float(atoms["f_floor[3]"][on_floor].sum()), rel=1e-12)
    assert floor == pytest.approx(meta["floor_fy_sum"], rel=1e-5)
    assert floor == pytest.approx(meta["weight"], rel=0.01)
    assert net.meta["walls"]["bottom"] == 0.0  # the yplane at y = 0
    # the same columns named one by one
    explicit = read_packing(FW, wall_columns="flag=f_floor[1],fy=f_floor[3],cy=f_floor[6]")
    np.testing.assert_array_equal(explicit.force, net.force)


def test_bad_wall_columns_are_named():
    with pytest.raises(FileFormatError, match=r"f_wall\[3\].*not an ATOMS column.*f_floor"):
        read_packing(FW, wall_columns="f_wall")
    with pytest.raises(ValueError, match="role 'cy' is needed"):
        read_packing(FW, wall_columns="fy=f_floor[3]")
    with pytest.raises(ValueError, match="wall_columns: expected a fix prefix"):
        read_packing(FW, wall_columns=3)
    with pytest.raises(ValueError, match="wall_columns: empty"):
        read_packing(FW, wall_columns="")
    with pytest.raises(ValueError, match="unknown role"):
        read_packing(FW, wall_columns="fy=f_floor[3],cy=f_floor[6],fz=f_floor[4]")


def test_recipe_names_what_the_reader_needs():
    for needle in ("cutoff radius", "pair/local force dx dy dist", "pair/local fx fy",
                   "colname", "--wall-types", "--wall-columns", "contacts", "gnet analyze"):
        assert needle in RECIPE


# ---------------------------------------------------------------------- 3D, two walls
#: How far from static equilibrium the walls_3d packing is (relative): LAMMPS stopped it
#: at a kinetic energy of 3.6e-8 per sphere, with the two wall forces 6.8e-5 apart and
#: σ̄_zz within 6e-5 of each; 1e-3 leaves a margin without hiding a real error (one
#: missed wall contact shifts a wall force by 1/190 on average, the largest by 2 %; a
#: wrong wall area or gap by far more).
WALLS_3D_TOLERANCE = 1e-3


def test_walls_3d_packing_stress_equals_the_wall_forces():
    """2500 frictionless spheres compressed by LAMMPS between a floor of frozen type-2
    spheres and a lid of type-3 spheres pushed down by a set force, periodic in x and y,
    no gravity, at rest (data/README.md). Frictionless, so the normal forces that gnet
    reads carry the whole wall forces; in static equilibrium the Love–Weber average
    σ̄_zz equals the force on each wall per wall area L_x L_y."""
    from gnet.analysis.mechanics import packing_stress

    meta = _lammps("walls_3d")
    net = read_packing(W3, wall_types=[2, 3])  # ENTRIES named by dump_modify colname
    assert net.dim == 3 and net.axis == 2 and (net.box_x, net.box_y) == (12.0, 12.0)
    assert net.meta["wall_particles"] == {"top": 144, "bottom": 144}
    atoms = _snapshot(W3 / "particles.dump.gz", meta["steps"])
    local = _snapshot(W3 / "contacts.local.gz", meta["steps"])
    kind = dict(zip(atoms["id"].astype(int), atoms["type"].astype(int)))
    t1, t2 = (local[c].astype(int).map(kind) for c in ("patom1", "patom2"))
    bearing = local["force"] > 0
    n_gg = int((bearing & (t1 == 1) & (t2 == 1)).sum())
    s = contact_summary(net)
    assert (s["N"], s["N_C_discs"]) == (meta["grains"], n_gg) == (2500, 7260)
    assert s["N_C_walls"] == int((bearing & ((t1 == 1) ^ (t2 == 1))).sum()) == 384
    # two walls, frictionless, no gravity: rattlers have fewer than d + 1 = 4
    # force-bearing contacts, removed iteratively; recounted here from the raw rows (the
    # dump has normal forces only, so friction is unknown to gnet and given here)
    assert rattler_rule(net, friction="no")[0] == 4
    ends = np.column_stack([local["patom1"], local["patom2"]]).astype(int)[bearing.to_numpy()]
    grain = np.isin(ends, atoms["id"][atoms["type"] == 1].astype(int).to_numpy())
    alive = set(atoms["id"][atoms["type"] == 1].astype(int))
    while True:
        ok = [(a, b) for (a, b), (ga, gb) in zip(ends, grain)
              if (not ga or a in alive) and (not gb or b in alive)]
        count = pd.Series([a for a, b in ok] + [b for a, b in ok]).value_counts()
        low = {g for g in alive if count.get(g, 0) < 4}
        if not low:
            break
        alive -= low
    assert s["rattlers"] == 2500 - len(alive) == 61
    # the wall forces, independently: Σ fn |dz| / dist over the raw grain–wall rows
    nz = local["dz"].abs() / np.hypot.reduce(local[["dx", "dy", "dz"]].to_numpy(), axis=1)
    top, bottom = (float((local["force"] * nz)[(t1 == w) ^ (t2 == w)].sum()) for w in (3, 2))
    on = {int(k): net.force[(net.i == w) | (net.j == w)].sum()
          for k, w in zip(net.kind[-2:], np.arange(net.n_nodes)[-2:])}
    assert on[3] == pytest.approx(top, rel=1e-9) and on[4] == pytest.approx(bottom, rel=1e-9)
    # frictionless: LAMMPS's own Σ fz on the wall spheres is the same normal-force sum
    assert top == pytest.approx(meta["top_fz_sum"], rel=1e-6)
    assert bottom == pytest.approx(-meta["bottom_fz_sum"], rel=1e-6)
    # fx fy fz of pair/local are the force on patom1: here (frictionless) the normal force
    f = local[["fx", "fy", "fz"]].to_numpy()
    np.testing.assert_allclose(np.linalg.norm(f, axis=1), local["force"].abs(), rtol=1e-6,
                               atol=1e-9)
    ps = packing_stress(net).iloc[0]
    area = 12.0 * 12.0
    assert ps["wall_stress"] == pytest.approx((top + bottom) / 2 / area, rel=1e-9)
    assert ps["wall_imbalance"] < WALLS_3D_TOLERANCE
    assert ps["s_zz"] == pytest.approx(top / area, rel=WALLS_3D_TOLERANCE)
    assert ps["s_zz"] == pytest.approx(bottom / area, rel=WALLS_3D_TOLERANCE)
    assert ps["s_zz"] == pytest.approx(meta["set_force"] / area, rel=WALLS_3D_TOLERANCE)


# ---------------------------------------------------------------------- real LAMMPS run
IN_SMALL = """\
units lj
dimension 2
atom_style sphere
boundary p f p
comm_modify vel yes
region box block 0 12 -1 20 -0.5 0.5
create_box 2 box
lattice sq 1.0 origin 0.5 0.0 0.0
region floor block 0 12 -0.01 0.01 -0.5 0.5 units box
create_atoms 2 region floor
lattice sq 0.64 origin 0.5 0.5 0.0
region fill block 0 12 1.5 9 -0.5 0.5 units box
create_atoms 1 region fill
variable d atom 0.8+0.4*random(0,1,4242)
set type 1 diameter v_d
set type 2 diameter 1.0
set group all density/disc 1.0
group grains type 1
group floor type 2
velocity grains create 1.0 4242 loop geom
velocity grains set NULL NULL 0.0
velocity floor set 0 0 0
pair_style gran/hooke/history 2000.0 NULL 50.0 NULL 0.0 1
pair_coeff * *
neighbor 0.3 bin
neigh_modify delay 0 exclude type 2 2
timestep 0.001
fix 1 grains nve/sphere disc
fix 2 grains gravity 1.0 vector 0 -1 0
fix 3 all enforce2d
run 30000
compute fwall floor reduce sum fy
compute pl all property/local patom1 patom2 cutoff radius
compute pf all pair/local force dx dy dist cutoff radius
dump atoms all custom 1 particles.dump id type x y radius
dump local all local 1 contacts.local c_pl[1] c_pl[2] c_pf[1] c_pf[2] c_pf[3] c_pf[4]
dump_modify local colname 1 patom1 colname 2 patom2 colname 3 force &
  colname 4 dx colname 5 dy colname 6 dist
run 0
undump atoms
undump local
"""


def _import_lammps():
    # the lammps[mpi] wheel links libmpi.so.12, which the mpich wheel puts in <prefix>/lib
    lib = Path(sys.prefix) / "lib" / "libmpi.so.12"
    if lib.is_file():
        ctypes.CDLL(str(lib), mode=ctypes.RTLD_GLOBAL)
    try:
        import lammps
    except ImportError:
        if os.environ.get("GNET_REQUIRE_LAMMPS"):
            raise  # CI installs the lammps extra: a missing module is a failure there
        pytest.skip("the lammps module is not installed (pip install '.[lammps]')")
    return lammps


def test_real_lammps_run_is_analysed(tmp_path):
    lammps = _import_lammps()
    (tmp_path / "in.small").write_text(IN_SMALL)
    run = tmp_path / "run"
    run.mkdir()
    cwd = os.getcwd()
    lmp = lammps.lammps(cmdargs=["-log", "none", "-screen", "none", "-echo", "none"])
    try:
        os.chdir(run)
        lmp.file(str(tmp_path / "in.small"))
        floor_lammps = -lmp.extract_compute("fwall", 0, 0)
    finally:
        lmp.close()
        os.chdir(cwd)
    atoms = _snapshot(run / "particles.dump", 30000)
    grains = atoms[atoms["type"] == 1]
    weight = float((np.pi * grains["radius"] ** 2).sum())  # density/disc 1, g = 1
    net = read_packing(run, wall_types=[2])
    # frictionless (xmu = 0): the normal forces gnet reads carry the whole weight (with
    # friction on a floor of particles, the tangential forces that pair/local force leaves
    # out carry part of it: 6 % in this small packing with xmu = 0.5)
    assert _floor_force(net) == pytest.approx(weight, rel=1e-3)
    assert _floor_force(net) == pytest.approx(floor_lammps, rel=1e-3)
    out = tmp_path / "out"
    res = subprocess.run([sys.executable, "-m", "gnet", "analyze", str(run), "--wall-types", "2",
                          "--min-contacts", "2", "--out", str(out)],
                         capture_output=True, text=True,
                         env={**os.environ, "PYTHONPATH": str(ROOT)})
    assert res.returncode == 0, res.stderr
    table = pd.read_csv(out / "packings.csv")
    assert table["N"].iloc[0] == len(grains)
    assert table["N_C_walls"].iloc[0] == contact_summary(net)["N_C_walls"] > 0


# ------------------------------------------------- fix wall/gran in 3D, several walls
FW3 = REAL / "fix_walls_3d"
FW3_WALLS = "f_floor,f_sidex,f_sidey"


def test_3d_fix_walls_follow_the_warnings_advice(caplog):
    """A 3D pile in a box of fix wall/gran walls: without --wall-columns the warning names
    the fixes and the keyword that reads them; following its advice works in 3D as in 2D,
    several walls at once; every wall's contacts are LAMMPS's (its contact flags), the
    side walls' listed beside the flat view and counted in Z."""
    info = json.loads((FW3 / "lammps.json").read_text())
    with caplog.at_level(logging.WARNING, logger="gnet.io.lammps"):
        bare = read_packing(FW3)
    assert bare.meta["wall_contacts_source"] == "none"
    assert "['f_floor', 'f_sidex', 'f_sidey']" in caplog.text
    assert f"pass wall_columns='{FW3_WALLS}'" in caplog.text
    net = read_packing(FW3, wall_columns=FW3_WALLS)
    assert net.dim == 3 and net.meta["wall_contacts_source"] == "fix"
    assert contact_summary(net)["N_C_walls"] == sum(info["contacts"].values())
    sides = info["contacts"]["sidex"] + info["contacts"]["sidey"]
    assert net.meta["side_wall_contacts_dropped"] == len(
        net.meta["side_wall_contacts"]["ids"]) == sides


def _lammps_contacts_per_atom(folder, fixes):
    """{atom id: LAMMPS's number of contacts}: compute contact/atom (pair contacts) plus
    every wall fix's contact flag, read from the dump with plain text parsing."""
    lines = (folder / "particles.dump").read_text().splitlines()
    head = lines.index(next(t for t in lines if t.startswith("ITEM: ATOMS")))
    cols = lines[head].split()[2:]
    rows = np.array([[float(v) for v in t.split()] for t in lines[head + 1:]])
    got = rows[:, cols.index("c_ca")] + sum(rows[:, cols.index(f"{f}[1]")] for f in fixes)
    return dict(zip(rows[:, cols.index("id")].astype(int), got.astype(int)))


def test_3d_side_walls_count_in_z_as_lammps_counts_them(tmp_path):
    """Z with the side walls: the contacts of every sphere (gnet's per-particle Z, from
    the flat view with the side walls listed beside it) equal LAMMPS's own count, compute
    contact/atom plus the fixes' contact flags, sphere by sphere; Z = (Σ c_ca + Σ flags)/N
    (LAMMPS's sums in lammps.json); no sphere leaning on a side wall is a rattler."""
    from gnet.analysis.packing import packing_particles

    info = json.loads((FW3 / "lammps.json").read_text())
    want = _lammps_contacts_per_atom(FW3, FW3_WALLS.split(","))
    net = read_packing(FW3, wall_columns=FW3_WALLS)
    part = packing_particles(net, min_contacts=2)
    assert dict(zip(part["id"], part["Z"])) == want
    summ = contact_summary(net, min_contacts=2)
    total = info["contact_atom_sum"] + sum(info["contacts"].values())
    assert summ["Z"] == total / info["grains"]
    assert summ["N_C"] == info["contact_atom_sum"] // 2 + sum(info["contacts"].values())
    assert summ["rattlers"] == 0 == part["rattler"].sum()
    # without the side walls' record the spheres held by them only are rattlers
    meta = {k: v for k, v in net.meta.items() if k != "side_wall_contacts"}
    assert contact_summary(net.replace(meta=meta), min_contacts=2)["rattlers"] > 0


def _hint_command(stderr: str, option: str) -> list[str]:
    """The command of a warning's 'rerun as: gnet ...' advice that adds ``option``."""
    import shlex

    line = next(t for t in stderr.splitlines() if "rerun as: gnet " in t and option in t)
    command = line.split("rerun as: ", 1)[1]
    return shlex.split(command.split(";")[0])


def _gnet(args):
    return subprocess.run([sys.executable, "-m", "gnet", *args], capture_output=True,
                          text=True, cwd=ROOT, env={**os.environ, "PYTHONPATH": str(ROOT)})


# particle_walls without --wall-types is refused now (its floor type looks like a wall:
# test_wall_type_without_wall_types_is_refused_with_the_option, and tests/test_hints.py
# follows the refusal's --wall-types 2 as printed)
@pytest.mark.parametrize("case, given, option", [
    ("fix_walls_3d", [], "--wall-columns"),
])
def test_the_warnings_advice_is_a_command_that_works(tmp_path, case, given, option):
    """The no-wall warning of gnet analyze prints the same command with the option that
    supplies the walls; run as printed, it finds them and no longer warns."""
    folder = f"data/lammps_real/{case}"
    out = tmp_path / "results"
    first = _gnet(["analyze", folder, *given, "--out", str(out)])
    assert first.returncode == 0, first.stderr
    assert first.stderr.count("no wall contacts") == 1  # once: not again when the last
    assert pd.read_csv(out / "packings.csv").iloc[0]["wall_contacts"] == 0  # frame is re-read
    command = _hint_command(first.stderr, option)
    assert command[:2] == ["gnet", "analyze"] and command[-2] == option
    second = _gnet(command[1:])
    assert second.returncode == 0, second.stderr
    assert "no wall contacts" not in second.stderr
    row = pd.read_csv(out / "packings.csv").iloc[0]
    assert row["wall_contacts"] > 0 and row["wall_source"] in ("fix", "particles")


def test_3d_fix_walls_forces_equal_lammps_wall_sums():
    """Every wall's total force equals LAMMPS's compute reduce sum of the fix's force
    columns (the force on the particles from the wall; gnet gives the force on the wall,
    z pointing down): the floor in both views, the side walls in the mechanics view,
    which keeps them (one WALL_POINT node per contact, counted)."""
    from gnet.analysis.mechanics import packing_stress, wall_forces
    from gnet.network import NodeKind

    info = json.loads((FW3 / "lammps.json").read_text())
    flip = np.array([-1.0, -1.0, 1.0])  # minus the force on the particles, z negated
    floor = flip * np.asarray(info["floor_force_sum"])
    sides = flip * (np.asarray(info["sidex_force_sum"]) + np.asarray(info["sidey_force_sum"]))
    flat = read_packing(FW3, wall_columns=FW3_WALLS)
    view = read_packing(FW3, wall_columns=FW3_WALLS, walls="particles")
    np.testing.assert_allclose(wall_forces(flat)["floor"]["vector"], floor, rtol=1e-9)
    wf = wall_forces(view)
    np.testing.assert_allclose(wf["floor"]["vector"], floor, rtol=1e-9)
    np.testing.assert_allclose(wf["sides"]["vector"], sides, rtol=1e-9, atol=1e-12)
    count = info["contacts"]
    assert wf["sides"]["contacts"] == count["sidex"] + count["sidey"]
    assert (view.kind == NodeKind.WALL_POINT).sum() == sum(count.values())
    ps = packing_stress(view).iloc[0]
    assert ps["volume_from"] == "box" and ps["volume"] == 4 * 4 * 14
    assert ps["wall_stress_floor"] * ps["wall_area"] == pytest.approx(floor[2], rel=1e-9)
    assert ps["wall_stress_sides"] > 0 and np.isnan(ps["wall_stress_lid"])
    # every grain at rest: the contact torques balance once the side walls are kept
    assert ps["s_skew"] < 1e-4 * abs(ps["s_zz"])


def test_wall_columns_that_do_not_exist_name_the_files_fixes():
    with pytest.raises(FileFormatError, match=r"--wall-columns|wall_columns: fz='f_lid\[4\]' is "
                       r"not an ATOMS column \(fix outputs in the file: \['f_floor', 'f_sidex', "
                       r"'f_sidey'\]\)"):
        read_packing(FW3, wall_columns="f_floor,f_lid")


def test_force_only_frictional_file_leaves_friction_unknown(caplog):
    """The frictional granular pile (mu = 0.5) read from its normal forces only (force,
    or the central fx fy fz): friction unknown, recorded and said; the 3D rattler rule
    depends on it, so it is refused until given, and with it follows it; the file with
    the tangential forces says frictional itself."""
    from gnet.analysis.packing import RattlerOptions, friction_state, packing_tables

    pile = REAL / "granular_pile_3d"
    normal = read_packing(pile, wall_types=[2], columns="i,j,fn,dx,dy,dz,dist,-,-,-,-,-,-")
    central = read_packing(pile, wall_types=[2], columns="i,j,-,dx,dy,dz,dist,fx,fy,fz,-,-,-")
    full = read_packing(pile, wall_types=[2])
    assert central.ft is None and not central.meta["tangential"]
    np.testing.assert_allclose(central.force, normal.force, rtol=1e-9)
    for net in (normal, central):
        assert friction_state(net)[0] == "unknown"
        with pytest.raises(ValueError, match="friction unknown"):
            packing_tables(net)
        for friction, rule in (("yes", 2), ("no", 4)):
            with caplog.at_level(logging.WARNING):
                rattlers = RattlerOptions(friction=friction)
                row = packing_tables(net, rattlers=rattlers)["packings"].iloc[0]
            assert (row["friction"], row["min_contacts"]) == (friction, rule)
    row = packing_tables(full)["packings"].iloc[0]
    assert (row["friction"], row["min_contacts"]) == ("yes", 2)
    caplog.clear()
    with caplog.at_level(logging.WARNING):
        row = packing_tables(normal, rattlers=RattlerOptions(min_contacts=3))["packings"].iloc[0]
    assert row["friction"] == "unknown" and "friction unknown" in caplog.text



def test_the_friction_advice_is_a_command_that_works(tmp_path):
    """A normal-force file leaves friction unknown: the warning prints the command with
    --friction yes (and one with --friction no); run as printed, the packing records the
    friction given and the warning is gone."""
    out = tmp_path / "results"
    first = _gnet(["analyze", "data/lammps_real/particle_walls", "--wall-types", "2",
                   "--local-columns", COLS, "--out", str(out)])
    assert first.returncode == 0, first.stderr
    assert "friction unknown" in first.stderr
    assert pd.read_csv(out / "packings.csv").iloc[0]["friction"] == "unknown"
    for answer in ("yes", "no"):
        command = _hint_command(first.stderr.replace("; a frictionless one: ", "\n"),
                                f"--friction {answer}")
        assert command[-2:] == ["--friction", answer]
        again = _gnet(command[1:])
        assert again.returncode == 0, again.stderr
        assert "friction unknown" not in again.stderr
        assert pd.read_csv(out / "packings.csv").iloc[0]["friction"] == answer


# ------------------------------------------------- fix wall/gran/region: the same layout
FR3 = REAL / "fix_region_3d"


def test_region_wall_array_reads_as_fix_wall_gran_and_keeps_one_contact_per_sphere():
    """fix wall/gran/region's contacts array has fix wall/gran's layout and is read with
    --wall-columns f_cup; but it holds one contact per sphere: a sphere on two faces of
    the block (LAMMPS's own count: 16) keeps one of them. So gnet's wall contacts are
    LAMMPS's flags (51 = 67 faces reached - 16), every single-face sphere's wall force is
    the array's, and the array's force sum is not the wall's true force (the weight: the
    spheres' total forces sum to ~1e-9 at rest), which only a contact per face gives."""
    from gnet.analysis.mechanics import wall_forces

    info = json.loads((FR3 / "lammps.json").read_text())
    atoms = _snapshot(FR3 / "particles.dump", 100000)
    net = read_packing(FR3, wall_columns="f_cup")
    view = read_packing(FR3, wall_columns="f_cup", walls="particles")
    assert net.meta["wall_fix_contacts"] + net.meta["side_wall_contacts_dropped"] == \
        info["array_contacts"] == info["faces_reached_sum"] - info["spheres_on_several_faces"]
    summ = contact_summary(net, min_contacts=2)
    assert summ["N_C_walls"] == info["array_contacts"]
    assert summ["N_C"] == info["contact_atom_sum"] // 2 + info["array_contacts"]
    wf = wall_forces(view)
    got = sum(np.asarray(w["vector"]) for w in wf.values())
    flip = np.array([-1.0, -1.0, 1.0])  # minus the force on the spheres, z negated
    np.testing.assert_allclose(got, flip * np.asarray(info["array_force_sum"]), rtol=1e-9)
    true = flip * (np.asarray(info["total_force_sum"]) - [0.0, 0.0, -info["weight"]])
    assert np.abs(got - true).max() > 1.0  # the lost second contacts
    assert np.abs(true - [0.0, 0.0, info["weight"]]).max() < 1e-8
    single = atoms[atoms["v_faces"] == 1]
    assert int((atoms["v_faces"] > 1).sum()) == info["spheres_on_several_faces"] == 16
    # per single-face sphere: gnet's wall contact force is the array's
    points = view.kind == 6  # NodeKind.WALL_POINT
    k = np.flatnonzero(points[view.j])
    grain_ids = view.id[view.i[k]]
    fn = dict(zip(grain_ids, view.force[k]))
    for _, row in single.iterrows():
        f = np.array([row["f_cup[2]"], row["f_cup[3]"], row["f_cup[4]"]])
        c = np.array([row["f_cup[5]"], row["f_cup[6]"], row["f_cup[7]"]])
        n = np.array([row["x"], row["y"], row["z"]]) - c
        assert fn[int(row["id"])] == pytest.approx(f @ n / np.linalg.norm(n), rel=1e-9)

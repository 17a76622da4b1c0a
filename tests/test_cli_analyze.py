"""``gnet analyze`` end to end: every table and figure, formats, pressure series, errors."""

import os
import re
import subprocess
import sys
from pathlib import Path

import networkx as nx
import numpy as np
import pandas as pd
import pytest

from gnet.cli import main
from gnet.network import NodeKind

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "data"
TABLES = ("particles", "packings", "histogram_F", "histogram_q", "correlation_F",
          "correlation_q", "K1", "fits")


def test_pressure_series_writes_everything(tmp_path):
    series = [str(DATA / "gnet" / f"P{p}") for p in ("0.1", "1", "10", "100")]
    assert main(["analyze", *series, "--pressure-from", "name", "--out", str(tmp_path),
                 "--graphml", "--scalar-model"]) == 0
    for name in TABLES:
        assert (tmp_path / f"{name}.csv").is_file(), name
    for name in ("P_F.png", "C_F.png", "network.png", "network_P1.graphml",
                 "histogram_F_scalar.csv", "correlation_q_scalar.csv"):
        assert (tmp_path / name).is_file(), name
    pk = pd.read_csv(tmp_path / "packings.csv")
    assert sorted(pk["Pi"]) == [0.1, 1, 10, 100]
    assert {"N_C", "Z", "Z_nr", "rattlers", "dR", "dS_MD", "pressure"} <= set(pk.columns)
    fits = pd.read_csv(tmp_path / "fits.csv")
    assert (fits["model"] == "N_C = N0 + a (Pi/Pi0)^b").sum() == 3
    parts = pd.read_csv(tmp_path / "particles.csv")
    assert {"F", "q", "Z", "rattler"} <= set(parts.columns) and len(parts) == 4 * 256
    g = nx.read_graphml(tmp_path / "network_P1.graphml")
    assert g.number_of_nodes() == 258


# the LAMMPS dumps of data/lammps hold normal forces only: friction is unknown there and
# never assumed, so the frictionless rule of the gnet packing they were written from is given
@pytest.mark.parametrize("args", [
    [str(DATA / "lammps"), "--wall-types", "2", "--local-columns", "i,j,fn,dx,dy,dist",
     "--friction", "no"],
    [str(DATA / "lammps" / "particles.dump"), "--contacts", str(DATA / "lammps" / "contacts.local"),
     "--wall-types", "2", "--local-columns", "i=c_pl[1],j=c_pl[2],fn=c_pf[1]", "--friction", "no"],
    [str(DATA / "mercury"), "--periodic-x"],
    [str(DATA / "pegs"), "--scale", "0.05", "--box-x", "727.36"],
])
def test_external_formats_match_gnet(tmp_path, args):
    assert main(["analyze", str(DATA / "gnet" / "P1"), "--out", str(tmp_path / "ref"),
                 "--no-figures"]) == 0
    assert main(["analyze", *args, "--out", str(tmp_path / "x"), "--no-figures"]) == 0
    a = pd.read_csv(tmp_path / "ref" / "packings.csv")
    b = pd.read_csv(tmp_path / "x" / "packings.csv")
    for col in ("N_C", "Z", "rattlers"):
        assert a[col].iloc[0] == b[col].iloc[0], col
    ha = pd.read_csv(tmp_path / "ref" / "histogram_F.csv")
    hb = pd.read_csv(tmp_path / "x" / "histogram_F.csv")
    assert (ha["count"].to_numpy() == hb["count"].to_numpy()).all()


def test_errors_are_clean(tmp_path, capsys):
    bad = tmp_path / "bad"
    bad.mkdir()
    for f in ("particles.csv", "contacts.csv", "meta.json"):
        (bad / f).write_bytes((DATA / "gnet" / "P1" / f).read_bytes())
    lines = (bad / "particles.csv").read_text().splitlines()
    lines[3] = lines[3].replace(lines[3].split(",")[3], "-1", 1)
    (bad / "particles.csv").write_text("\n".join(lines) + "\n")
    assert main(["analyze", str(bad), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "gnet analyze: error:" in err and "particles.csv: line 4" in err
    assert main(["analyze", str(DATA / "gnet" / "P1"), "--out", str(tmp_path / "o"),
                 "--pressure-from", "meta", "--min-contacts", "0"]) == 2
    assert "--min-contacts" in capsys.readouterr().err
    assert main(["analyze", str(DATA / "lammps"), "--out", str(tmp_path / "o")]) == 2
    assert "pass --local-columns i,j,fn,dx,dy,dist)" in capsys.readouterr().err
    assert not (tmp_path / "o" / "packings.csv").exists()


def test_gap_tolerance_option(tmp_path, capsys):
    base = ["analyze", str(DATA / "gnet" / "P1"), "--out", str(tmp_path / "o"), "--no-figures"]
    assert main(base + ["--gap-tolerance", "off"]) == 0
    assert main(base + ["--gap-tolerance", "0.5"]) == 0
    for bad in ("-1", "nan", "inf", "x"):
        assert main(base + [f"--gap-tolerance={bad}"]) == 2
        err = capsys.readouterr().err
        assert "gnet analyze: error: --gap-tolerance: expected a finite number >= 0 or 'off'" in err


def test_graphml_names_are_flat_and_unique(tmp_path):
    from gnet.cli.analyze import _file_names

    assert _file_names(["g/x/P1", "g/y/P1", "g_x_P1", "../a b", "..", "P1", "p1"]) == [
        "g_x_P1", "g_y_P1", "g_x_P1_2", "a_b", "packing", "P1", "p1_2"]
    for sub in ("x", "y"):
        d = tmp_path / "g" / sub / "P1"
        d.mkdir(parents=True)
        for f in ("particles.csv", "contacts.csv", "meta.json"):
            (d / f).write_bytes((DATA / "gnet" / "P1" / f).read_bytes())
    out = tmp_path / "o"
    assert main(["analyze", str(tmp_path / "g/x/P1"), str(tmp_path / "g/y/P1"), "--graphml",
                 "--no-figures", "--out", str(out)]) == 0
    made = sorted(f.name for f in out.glob("network_*.graphml"))
    assert len(made) == 2 and all(f.is_file() for f in out.iterdir() if f.suffix == ".graphml")
    assert not [f for f in out.iterdir() if f.is_dir()]  # nothing nested
    assert made[0].endswith("_x_P1.graphml") and made[1].endswith("_y_P1.graphml")
    assert nx.read_graphml(out / made[0]).number_of_nodes() == 258


def _copy_p1(dest: Path, edit=None) -> Path:
    """A copy of data/gnet/P1 in ``dest``; ``edit(contacts DataFrame)`` changes contacts.csv
    (written with 17 digits, as gnet writes it)."""
    dest.mkdir(parents=True)
    for f in ("particles.csv", "contacts.csv", "meta.json"):
        (dest / f).write_bytes((DATA / "gnet" / "P1" / f).read_bytes())
    if edit is not None:
        c = pd.read_csv(dest / "contacts.csv")
        edit(c)
        c.to_csv(dest / "contacts.csv", index=False, float_format="%.17g")
    return dest


def _tensile(c):
    """Make the 7 smallest disc-disc forces tensile (damped separating contacts)."""
    rows = c[c["j"] >= 0].nsmallest(7, "fn").index
    c.loc[rows, "fn"] *= -1


def test_negative_forces_end_to_end(tmp_path, capsys, caplog):
    src = _copy_p1(tmp_path / "tensile", _tensile)
    c = pd.read_csv(src / "contacts.csv")
    neg = c["fn"] < 0
    share = c.loc[neg, "fn"].abs().sum() / c["fn"].abs().sum()
    ref = tmp_path / "ref"
    assert main(["analyze", str(DATA / "gnet" / "P1"), "--out", str(ref), "--no-figures"]) == 0
    capsys.readouterr()
    outs = {}
    for policy in ("zero", "drop"):
        outs[policy] = tmp_path / policy
        assert main(["analyze", str(src), "--out", str(outs[policy]), "--no-figures",
                     "--negative-forces", policy]) == 0
        said = [r.getMessage() for r in caplog.records if "tensile normal force" in r.getMessage()]
        assert len(said) == 1 and "7 contact(s)" in said[0], said  # one line per packing
        caplog.clear()
        pk = pd.read_csv(outs[policy] / "packings.csv")
        assert pk["negative_contacts"].iloc[0] == 7
        assert pk["negative_force_share"].iloc[0] == pytest.approx(share, rel=1e-12)
        assert pk["open_pairs_dropped"].iloc[0] == 0
        parts = pd.read_csv(outs[policy] / "particles.csv")
        assert (parts["F"] >= 0).all()
        q = parts["q"].dropna()
        assert len(q) > 200 and ((q >= 0) & (q <= 1)).all()
    a = pd.read_csv(ref / "packings.csv")
    z, d = (pd.read_csv(outs[p] / "packings.csv") for p in ("zero", "drop"))
    # a tensile row carries no compressive load: 7 fewer force-bearing contacts either way
    assert z["N_C"].iloc[0] == d["N_C"].iloc[0] == a["N_C"].iloc[0] - 7
    for name in ("particles", "histogram_F", "histogram_q", "correlation_F"):
        pd.testing.assert_frame_equal(pd.read_csv(outs["zero"] / f"{name}.csv"),
                                      pd.read_csv(outs["drop"] / f"{name}.csv"))
    assert main(["analyze", str(src), "--out", str(tmp_path / "e"), "--negative-forces",
                 "error"]) == 2
    err = capsys.readouterr().err
    line = int(np.flatnonzero(neg)[0]) + 2
    assert f"contacts.csv: line {line}: normal force" in err and "7 negative in all" in err
    # the real command line: the warning reaches stderr, once
    run = subprocess.run([sys.executable, "-m", "gnet", "analyze", str(src), "--no-figures",
                          "--out", str(tmp_path / "sub")], capture_output=True, text=True,
                         env=dict(os.environ, PYTHONPATH=str(ROOT)), timeout=120)
    assert run.returncode == 0, run.stderr
    said = [line for line in run.stderr.splitlines() if "tensile normal force" in line]
    assert len(said) == 1 and said[0].startswith("WARNING") and "set to 0" in said[0]


def test_packings_csv_records_what_the_reader_did(tmp_path):
    assert main(["analyze", str(DATA / "gnet" / "P1"), "--out", str(tmp_path), "--no-figures"]) == 0
    pk = pd.read_csv(tmp_path / "packings.csv", keep_default_na=False)
    c = pd.read_csv(DATA / "gnet" / "P1" / "contacts.csv")
    row = pk.iloc[0]
    assert row["wall_contacts"] == (c["j"] < 0).sum() > 0
    assert row["wall_source"] == ""  # gnet's reader does not say: left empty
    assert row["negative_contacts"] == 0 and row["negative_force_share"] == 0
    assert row["min_contacts"] == 3 and "kinetic" in row["rattler_rule"]


def test_no_wall_contacts_is_warned(tmp_path, caplog):
    from gnet.io import write_gnet
    from gnet.packings import triangular_packing

    tri = triangular_packing(8, 6)
    disc = tri.j < 48
    write_gnet(tri.replace(i=tri.i[disc], j=tri.j[disc], force=tri.force[disc],
                              stiffness=tri.stiffness[disc]),
                  tmp_path / "nowalls")
    assert main(["analyze", str(tmp_path / "nowalls"), "--out", str(tmp_path / "o"),
                 "--no-figures"]) == 0
    assert "packing nowalls: no contact with a wall" in caplog.text
    assert pd.read_csv(tmp_path / "o" / "packings.csv")["wall_contacts"].iloc[0] == 0


def _column(top_wall: bool, n=4):
    """n discs stacked in one column on the bottom wall (and under the top wall): every
    disc has 2 force-bearing contacts, as frictional discs can."""
    from gnet.network import packing_network

    pos = [[0.0, 2.0 * k + 1] for k in range(n)]
    i = list(range(n - 1)) + [n - 1] + ([0] if top_wall else [])
    j = list(range(1, n)) + [-1] + ([-2] if top_wall else [])
    return packing_network(pos, np.ones(n), i, j, np.ones(len(i)), wall_y=(0.0, 2.0 * n))


def test_rattler_rule_fits_the_packing(tmp_path, capsys):
    from gnet.analysis import packing as pk
    from gnet.io import write_gnet

    col = _column(top_wall=True)
    # no metadata, no tangential forces: friction unknown, and the rule depends on it
    with pytest.raises(ValueError, match=r"^packing 0: friction unknown: .*the rattler rule "
                       r"depends on it \(frictionless: d\+1 = 3 force-bearing contacts, "
                       r"frictional: 2\): say which with friction='yes' or friction='no', or set "
                       r"min_contacts=N$"):
        pk.packing_tables([col])
    with pytest.raises(ValueError, match=r"^packing 0: net: after iteratively removing discs "
                       r"with fewer than 3 force-bearing contacts, none is left: 4 discs removed "
                       r"in 1 pass; for frictional packings use --friction yes or "
                       r"--min-contacts 2$"):
        pk.packing_tables([col], rattlers=pk.RattlerOptions(friction="no"))
    t = pk.packing_tables([col], rattlers=pk.RattlerOptions(friction="yes"))
    row = t["packings"].iloc[0]
    assert row["rattlers"] == 0 and row["min_contacts"] == 2
    assert row["rattler_rule"] == "frictional, 2 force-bearing contacts: friction set by the user"
    np.testing.assert_allclose(t["particles"]["F"], 1.0)
    assert pk.rattler_rule(col.replace(meta={"mu": 0.4}))[0] == 2
    assert pk.rattler_rule(col.replace(meta={"friction": True}))[0] == 2
    assert pk.rattler_rule(col.replace(meta={"mu": 0}))[0] == 3
    assert pk.rattler_rule(col, friction="yes", min_contacts=1)[0] == 1
    with pytest.raises(ValueError, match="friction unknown"):
        pk.rattler_rule(col)
    assert pk.friction_state(col)[0] == "unknown"
    assert pk.friction_state(col.replace(meta={"mu": 0.4}))[0] == "yes"
    n, why = pk.rattler_rule(col.replace(meta={"source": "gnet.md"}))  # Packing.to_network()
    assert n == 3 and "kinetic and vanishes at rest" in why
    with pytest.raises(ValueError, match=r"net.meta\['mu'\]: expected a friction coefficient"):
        pk.rattler_rule(col.replace(meta={"mu": "high"}))
    with pytest.raises(ValueError, match="friction: expected one of"):
        pk.rattler_rule(col, friction="maybe")
    # a free surface on top empties the column pass by pass, whatever the rule: said so
    free = _column(top_wall=False)
    with pytest.raises(ValueError, match=r"4 discs removed in 4 passes; the packing has no "
                       r"force-bearing contact with the top wall \(a free surface on top\), "
                       r"where the removal started: the topmost disc went in the first pass"):
        pk.packing_tables([free], rattlers=pk.RattlerOptions(min_contacts=2))
    with pytest.raises(ValueError, match=r"in 1 pass; the packing has no force-bearing contact "
                       r"with the top wall \(a free surface on top\); for frictional"):
        # all at once: not where it started
        pk.packing_tables([free], rattlers=pk.RattlerOptions(friction="no"))
    n, why = pk.rattler_rule(free)  # 2D free surface: 2 contacts with or without friction
    assert n == 2 and "free surface" in why and "friction unknown" in why
    write_gnet(col, tmp_path / "column")
    base = ["analyze", str(tmp_path / "column"), "--no-figures"]
    assert main(base + ["--out", str(tmp_path / "o3")]) == 2
    assert "say which with --friction yes or --friction no, or set --min-contacts" in \
        capsys.readouterr().err
    assert main(base + ["--out", str(tmp_path / "o3"), "--friction", "no"]) == 2
    assert "for frictional packings use --friction yes" in capsys.readouterr().err
    for opt in (["--friction", "yes"], ["--min-contacts", "2"]):
        assert main(base + ["--out", str(tmp_path / "o2"), *opt]) == 0
        assert pd.read_csv(tmp_path / "o2" / "packings.csv")["min_contacts"].iloc[0] == 2


def _set(column, value):
    """An edit of contacts.csv that sets row 3 (file line 5) of ``column`` to ``value(old)``."""
    def edit(c):
        c.loc[3, column] = value(c.loc[3, column])
    return edit


@pytest.mark.parametrize("edit, message", [
    (_set("overlap", lambda v: -v), r"contacts.csv: line 5: overlap -0.00\d+ < 0 disagrees in "
     r"sign with the geometry \(a_i \+ a_j - \|r_ij\| = 0.00\d+ > 0: the discs do overlap"),
    (_set("overlap", lambda v: 1e300), r"contacts.csv: line 5: overlap 1e\+300 is larger than "
     r"a_i \+ a_j = [\d.]+: the discs would be inside each other"),
    (_set("fn", lambda v: 1e308), r"contacts.csv: line 5: normal force 1e\+308 is more than "
     r"1e\+12 times the median positive force 0.000622923; gnet refuses such force ratios"),
])
def test_bad_contact_values_are_refused(tmp_path, capsys, edit, message):
    src = _copy_p1(tmp_path / "bad", edit)
    assert main(["analyze", str(src), "--out", str(tmp_path / "o"), "--no-figures"]) == 2
    err = capsys.readouterr().err
    assert re.search(message, err), err
    assert not (tmp_path / "o" / "packings.csv").exists()


def test_same_packing_twice_is_refused(tmp_path, capsys, monkeypatch):
    p1 = DATA / "gnet" / "P1"
    monkeypatch.chdir(p1.parent)
    assert main(["analyze", str(p1), "P1", "--out", str(tmp_path / "o"), "--no-figures"]) == 2
    err = capsys.readouterr().err
    assert "gnet analyze: error: PATH: 'P1' is given twice (also as" in err
    assert "each packing of an ensemble must be listed once" in err


def test_dot_is_named_after_its_folder_and_ids_survive(tmp_path, monkeypatch):
    src = _copy_p1(tmp_path / "my_run")
    monkeypatch.chdir(src)
    assert main(["analyze", ".", "--out", str(tmp_path / "o"), "--graphml"]) == 0
    parts = pd.read_csv(tmp_path / "o" / "particles.csv")
    assert (parts["packing"] == "my_run").all()
    assert (tmp_path / "o" / "network_my_run.graphml").is_file()
    assert (tmp_path / "o" / "network.png").is_file()
    np.testing.assert_array_equal(parts["id"], np.arange(256))
    g = nx.read_graphml(tmp_path / "o" / "network_my_run.graphml")
    assert [g.nodes[k]["id"] for k in ("0", "255", "256", "257")] == [0, 255, -1, -2]


def test_lammps_ids_join_back_to_the_dump(tmp_path):
    assert main(["analyze", str(DATA / "lammps"), "--wall-types", "2", "--local-columns",
                 "i,j,fn,dx,dy,dist", "--friction", "no", "--out", str(tmp_path),
                 "--no-figures", "--graphml"]) == 0
    parts = pd.read_csv(tmp_path / "particles.csv")
    lines = (DATA / "lammps" / "particles.dump").read_text().splitlines()
    start = lines.index("ITEM: ATOMS id type x y z radius") + 1
    dump = pd.DataFrame([map(float, t.split()) for t in lines[start:start + 283]],
                        columns=["id", "type", "x", "y", "z", "radius"]).astype({"id": int})
    dump = dump.set_index("id").loc[parts["id"]]
    assert (dump["type"] == 1).all()  # wall particles (type 2) are the wall nodes
    np.testing.assert_array_equal(parts["radius"], dump["radius"])
    np.testing.assert_array_equal(parts["y"], -dump["y"])  # LAMMPS y up: negated


def test_parquet_tables_equal_the_csv_ones(tmp_path):
    pytest.importorskip("pyarrow")
    args = ["analyze", str(DATA / "gnet" / "P1"), str(DATA / "gnet" / "P10"), "--scalar-model",
            "--no-figures", "--pressure-from", "meta"]
    assert main(args + ["--out", str(tmp_path / "csv")]) == 0
    assert main(args + ["--out", str(tmp_path / "pq"), "--table-format", "parquet"]) == 0
    csv = sorted(p.stem for p in (tmp_path / "csv").glob("*.csv"))
    pq = sorted(p.stem for p in (tmp_path / "pq").glob("*.parquet"))
    assert csv == pq and set(TABLES) <= set(csv) and "histogram_F_scalar" in csv
    for name in csv:
        a = pd.read_csv(tmp_path / "csv" / f"{name}.csv", keep_default_na=False,
                        na_values=[""])
        b = pd.read_parquet(tmp_path / "pq" / f"{name}.parquet")
        for col in b.columns:  # CSV has no empty string, but an empty field
            if b[col].dtype.kind not in "biuf":
                b[col] = b[col].replace("", np.nan)
        pd.testing.assert_frame_equal(a, b, check_dtype=False, check_exact=True, obj=name)


def test_network_figure_says_what_it_draws():
    from matplotlib.figure import Figure

    from gnet.io import read_packing
    from gnet.plots.network import draw_network

    cases = [
        (read_packing(DATA / "lammps", wall_types=[2], columns="i,j,fn,dx,dy,dist"),
         "LAMMPS length units"),
        (read_packing(DATA / "gnet" / "P1"), "a_D"),
        (read_packing(DATA / "pegs", scale=0.05, box_x=727.36), "pixels × 0.05"),
        (read_packing(DATA / "pegs", box_x=727.36), "pixels"),
    ]
    for net, unit in cases:
        ax = draw_network(net, Figure().subplots(), max_width=4.0)
        # a LAMMPS file's y points up (meta down = "-y"): drawn as in the file, y up
        up = net.meta["down"] == "-y"
        assert up == (unit == "LAMMPS length units") and ax.yaxis_inverted() != up
        assert ax.get_xlabel() == f"x ({unit})"
        assert ax.get_ylabel() == (f"y ({unit})" if up else f"y ({unit}, down)")
        fb = net.force[net.force > 0]
        (line,) = ax.get_legend().get_lines()  # the line-width scale: the mean force
        assert line.get_linewidth() == pytest.approx(4.0 * fb.mean() / fb.max())
        assert ax.get_legend().get_texts()[0].get_text() == (
            f"mean force {fb.mean():.3g} (max {fb.max():.3g})")
    ax = draw_network(cases[0][0], Figure().subplots(), unit="mm")
    assert ax.get_xlabel() == "x (mm)"


def test_3d_network_figure_is_a_slab_seen_from_the_side():
    """A 3D packing is drawn as the slab |y − y_mid| < one mean diameter (minimum image in
    the periodic y) on the x–z plane: exactly the slab's spheres, their contacts with each
    other and with the walls, z down; the legend says what is shown."""
    from matplotlib.collections import EllipseCollection, LineCollection
    from matplotlib.figure import Figure

    from gnet.io import read_packing
    from gnet.plots.network import draw_network, projection

    net = read_packing(DATA / "lammps_real" / "spheres_3d", wall_types=[2],
                       columns="i,j,fn,dx,dy,dz,dist")
    grains = np.flatnonzero(net.kind == 0)
    y = net.pos[grains, 1]
    mid = 0.5 * (y.min() + y.max())
    off = (y - mid) - net.box_y * np.round((y - mid) / net.box_y)
    slab = 2 * net.radius[grains].mean()
    inside = grains[np.abs(off) < slab]
    view = projection(net)
    assert view["axes"] == (0, 2) and view["depth"] == 1 and view["slab"] == pytest.approx(slab)
    np.testing.assert_array_equal(np.flatnonzero(view["shown"][grains]), np.flatnonzero(
        np.isin(grains, inside)))
    assert 0 < inside.size < grains.size
    ax = draw_network(net, Figure().subplots())
    assert ax.get_xlabel() == "x (LAMMPS length units)"
    # the file's z points up (meta down = "-z"): drawn as in the file, z up
    assert net.meta["down"] == "-z" and view["sign"] == -1.0
    assert ax.get_ylabel() == "z (LAMMPS length units)" and not ax.yaxis_inverted()
    (discs,) = [c for c in ax.collections if isinstance(c, EllipseCollection)]
    file_xz = net.pos[:, [0, 2]] * [1.0, -1.0]
    np.testing.assert_array_equal(discs.get_offsets(), file_xz[inside])
    (lines,) = [c for c in ax.collections if isinstance(c, LineCollection)]
    shown = np.zeros(net.n_nodes, bool)
    shown[inside] = True
    shown[net.kind != 0] = True
    edges = np.flatnonzero(shown[net.i] & shown[net.j])
    segs = lines.get_segments()
    assert len(segs) >= edges.size  # and a copy of each contact across the x boundary
    ends = {tuple(np.round(p, 9)) for seg in segs for p in seg}
    for n in inside:  # every sphere drawn with a contact is an end of a segment
        if np.isin(n, np.concatenate([net.i[edges], net.j[edges]])):
            assert tuple(np.round(file_xz[n], 9)) in ends
    title = ax.get_legend().get_title().get_text()
    assert f"{inside.size} of {grains.size} spheres" in title and "slab |y − " in title
    wide = projection(net, slab=100.0)
    touched = np.isin(np.arange(net.n_nodes), np.concatenate([net.i, net.j]))
    lid = (net.kind == NodeKind.TOP_WALL) & ~touched  # a free surface: no lid drawn
    assert lid.sum() == 1 and (wide["shown"] == ~lid).all() and wide["edges"].all()
    with pytest.raises(ValueError, match="slab: expected a half-width > 0"):
        projection(net, slab=-1.0)
    with pytest.raises(ValueError, match="slab: a 2D packing is drawn whole"):
        projection(read_packing(DATA / "gnet" / "P1"), slab=1.0)


def test_mechanics_record_the_stress_volume_and_use_the_true_walls(tmp_path):
    """--mechanics on a LAMMPS floor of particles: the volume and how it was found are in
    packings.csv, σ̄ × V is LAMMPS's −Σ stress/atom (xx, and yy with the axis down), the
    floor's stress its force over the width, no lid stress on a free surface."""
    import json

    case = DATA / "lammps_real" / "granular_floor_2d"
    ref = json.loads((case / "lammps.json").read_text())
    assert main(["analyze", str(case), "--wall-types", "2", "--mechanics", "--no-figures",
                 "--out", str(tmp_path)]) == 0
    row = pd.read_csv(tmp_path / "packings.csv").iloc[0]
    assert row["stress_volume_from"] == "walls, free surface" and row["stress_volume"] > 0
    V = row["stress_volume"]
    assert row["stress_xx"] * V == pytest.approx(-ref["stress_atom_sum"][0], rel=1e-6)
    assert row["stress_yy"] * V == pytest.approx(-ref["stress_atom_sum"][1], rel=1e-6)
    assert row["stress_xy"] * V == pytest.approx(ref["stress_atom_sum"][3], rel=1e-6)
    assert row["wall_stress_floor"] * row["wall_area"] == pytest.approx(-ref["floor_fy_sum"],
                                                                        rel=1e-8)
    assert np.isnan(row["wall_stress_lid"]) and row["wall_stress"] == row["wall_stress_floor"]
    assert row["friction"] == "yes"
    parts = pd.read_csv(tmp_path / "particles.csv")
    assert len(parts) == ref["grains"] and parts["s_xx"].notna().all()


def test_mechanics_without_a_volume_are_refused():
    """No periodic width and no box stated: the mean stress has no volume, said so."""
    from gnet.analysis import packing as pk

    col = _column(top_wall=True)
    with pytest.raises(ValueError, match=r"^packing 0: the mechanics need the packing's "
                       r"volume: this network has no periodic width"):
        pk.packing_tables([col], rattlers=pk.RattlerOptions(friction="yes"),
                          mechanics=pk.MechanicsOptions())
    boxed = col.replace(meta={"box_bounds": [[-1.0, 1.0], [0.0, 8.0]]})
    row = pk.packing_tables([boxed], rattlers=pk.RattlerOptions(friction="yes"),
                            mechanics=pk.MechanicsOptions())["packings"].iloc[0]
    assert (row["stress_volume"], row["stress_volume_from"]) == (16.0, "box")


def test_fields_are_the_library_fields_of_the_packing(tmp_path, capsys):
    """--fields writes gnet.analysis.fields.coarse_grain of the packing as read, one row per
    grid point, and its figure; bad specs are refused before anything is read."""
    from gnet.analysis.fields import coarse_grain
    from gnet.io import read_packing

    out = tmp_path / "f"
    assert main(["analyze", str(DATA / "gnet" / "P1"), "--fields", "w=2,grid=1,kernel=lucy",
                 "--out", str(out)]) == 0
    got = pd.read_csv(out / "fields.csv")
    ref = coarse_grain(read_packing(DATA / "gnet" / "P1"), w=2.0, grid=1.0,
                       kernel="lucy").to_frame()
    assert (got["packing"] == "P1").all() and len(got) == len(ref)
    for col in ref.columns:
        np.testing.assert_allclose(got[col], ref[col], rtol=1e-12, atol=1e-15)
    assert (out / "fields.png").is_file()
    for spec, message in [("w=2", r"give grid="), ("w=-1,grid=1", r"w= must be a finite"),
                          ("w=2,grid=1,kernel=box", "kernel= is gaussian or lucy"),
                          ("w=2,grid=1,width=3", r"expected w=WIDTH,grid=CELL"),
                          ("w=x,grid=1", "w= must be a number")]:
        assert main(["analyze", str(DATA / "gnet" / "P1"), "--fields", spec,
                     "--out", str(tmp_path / "bad")]) == 2
        assert re.search(message, capsys.readouterr().err), spec
        assert not (tmp_path / "bad").exists()


def test_long_input_shows_its_phases(tmp_path, monkeypatch, capsys, caplog):
    """An input of LONG_INPUT_BYTES or more shows the phases (reading, contacts, mechanics,
    tables, figures) on stderr, in order; --no-progress and a short input show none. A
    network figure too large to draw is said at WARNING level (shown by default)."""
    from gnet.cli import analyze

    args = ["analyze", str(DATA / "gnet" / "P1"), "--mechanics", "--friction", "no"]
    assert main(args + ["--out", str(tmp_path / "short")]) == 0
    assert "gnet analyze: reading" not in capsys.readouterr().err
    monkeypatch.setattr(analyze, "LONG_INPUT_BYTES", 1)
    monkeypatch.setattr(analyze, "NETWORK_FIGURE_MAX", 10)
    assert main(args + ["--out", str(tmp_path / "long")]) == 0
    err = capsys.readouterr().err.splitlines()
    phases = [x.split(": ", 1)[1].rsplit(" (t = ", 1)[0] for x in err
              if x.startswith("gnet analyze: ") and x.endswith(" s)")]
    n = len(pd.read_csv(tmp_path / "long" / "particles.csv"))
    assert [p.split(" (")[0] for p in phases] == [
        "reading 1 packing(s), 0 MB", "contacts, rattlers and correlations of packing P1",
        "mechanics", "histograms and fits", "writing the tables", "figures"], err
    assert int(re.search(r"\((\d+) nodes with the walls, ", phases[1]).group(1)) >= n
    warned = [r for r in caplog.records if "network.png not drawn" in r.getMessage()]
    assert [r.levelname for r in warned] == ["WARNING"]
    assert f"{n} particles to draw, more than 10" in warned[0].getMessage()
    assert not (tmp_path / "long" / "network.png").exists()
    assert main(args + ["--out", str(tmp_path / "quiet"), "--no-progress"]) == 0
    assert "gnet analyze: reading" not in capsys.readouterr().err

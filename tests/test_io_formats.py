"""Readers and writers of packings: round trips, the LAMMPS, MercuryDPM and PeGS specifics,
bad files with line numbers."""

import gzip
import json
from pathlib import Path

import networkx as nx
import numpy as np
import pandas as pd
import pytest

from gnet.analysis.packing import packing_particles
from gnet.io import (
    FileFormatError,
    detect_format,
    read_gnet,
    read_lammps,
    read_mercury,
    read_packing,
    read_pegs,
    write_gnet,
    write_graphml,
    write_lammps,
    write_mercury,
    write_pegs,
    write_table,
)
from gnet.packings import triangular_packing

DATA = Path(__file__).resolve().parents[1] / "data"
COLS = ["i", "j", "fn", "dx", "dy", "dist"]


@pytest.fixture(scope="module")
def md():
    return read_packing(DATA / "gnet" / "P1")


def same_packing(a, b, atol=1e-12):
    pa, pb = packing_particles(a), packing_particles(b)
    assert len(pa) == len(pb)
    np.testing.assert_allclose(pa[["x", "y", "radius"]], pb[["x", "y", "radius"]], atol=atol)
    np.testing.assert_allclose(pa["F"], pb["F"], atol=1e-10)
    np.testing.assert_allclose(pa["q"], pb["q"], atol=1e-10)
    assert (pa["rattler"] == pb["rattler"]).all()


# ---------------------------------------------------------------------- round trips
def test_gnet_round_trip_bit_for_bit(md, tmp_path):
    write_gnet(md, tmp_path / "p")
    back = read_gnet(tmp_path / "p")
    np.testing.assert_array_equal(back.pos, md.pos)
    np.testing.assert_array_equal(back.force, md.force)
    np.testing.assert_array_equal(back.overlap, md.overlap)
    assert back.box_x == md.box_x
    assert back.meta["pressure_ratio"] == 1.0


def test_lammps_round_trip_with_wall_particles(md, tmp_path):
    write_lammps(md, tmp_path / "a.dump", tmp_path / "c.local.gz")
    back = read_lammps(tmp_path / "a.dump", tmp_path / "c.local.gz", wall_types=[2], columns=COLS)
    same_packing(md, back)
    assert back.meta["wall_particles"]["bottom"] == int((md.kind[md.j] == 4).sum())


def test_mercury_round_trip_and_duplicates_merged(md, tmp_path):
    write_mercury(md, tmp_path / "m.data")
    rows = [s for s in (tmp_path / "m.fstat").read_text().splitlines() if not s.startswith("#")]
    disc_rows = sum(1 for s in rows if int(s.split()[2]) >= 0)
    assert disc_rows == 2 * int((md.kind[md.j] == 0).sum())  # written twice
    back = read_mercury(tmp_path / "m.data", periodic_x=True)
    assert back.n_edges == md.n_edges
    same_packing(md, back)


def test_mercury_inconsistent_duplicate_is_an_error(md, tmp_path):
    write_mercury(md, tmp_path / "m.data")
    lines = (tmp_path / "m.fstat").read_text().splitlines()
    k = next(n for n, s in enumerate(lines) if not s.startswith("#") and int(s.split()[2]) >= 0)
    f = lines[k].split()
    f[8] = repr(float(f[8]) * 2)  # fn: column 9 of MercuryDPM's 16
    lines[k] = " ".join(f)
    (tmp_path / "m.fstat").write_text("\n".join(lines) + "\n")
    with pytest.raises(FileFormatError, match=rf"line {k + 2}: .*written twice with different "
                       rf"normal forces .* \(other copy on line {k + 1}\)"):
        read_mercury(tmp_path / "m.data", periodic_x=True)


def test_pegs_round_trip_with_scale(md, tmp_path):
    write_pegs(md, tmp_path / "centres.txt", tmp_path / "adj.txt", scale=0.05)
    back = read_pegs(tmp_path / "centres.txt", tmp_path / "adj.txt", scale=0.05,
                     box_x=md.box_x / 0.05)
    same_packing(md, back, atol=1e-9)
    assert back.overlap is None


def test_pegs_duplicates_are_averaged(tmp_path):
    (tmp_path / "c.txt").write_text("10 10 5\n20 10 5\n")
    (tmp_path / "a.txt").write_text("1 1 2 0 1.0\n1 2 1 0 3.0\n")
    net = read_pegs(tmp_path / "c.txt", tmp_path / "a.txt")
    assert net.n_edges == 1 and net.force[0] == 2.0


def test_sample_data_agree_across_formats(md):
    for path, kw in [(DATA / "lammps", {"wall_types": [2], "columns": COLS}),
                     (DATA / "mercury", {"periodic_x": True}),
                     (DATA / "pegs", {"scale": 0.05, "box_x": md.box_x / 0.05})]:
        same_packing(md, read_packing(path, **kw), atol=1e-9)


def test_detect_format():
    assert detect_format(DATA / "gnet" / "P1") == "gnet"
    assert detect_format(DATA / "lammps") == "lammps"
    assert detect_format(DATA / "mercury") == "mercury"
    assert detect_format(DATA / "pegs") == "pegs"
    assert detect_format(DATA / "mercury" / "packing.data") == "mercury"


def test_table_and_graphml_writers(md, tmp_path):
    df = pd.DataFrame({"a": [0.1, 1 / 3], "b": [1, 2]})
    write_table(df, tmp_path / "t.csv")
    pd.testing.assert_frame_equal(pd.read_csv(tmp_path / "t.csv"), df)
    with pytest.raises(ValueError, match="unknown table format"):
        write_table(df, tmp_path / "t.xlsx")
    parts = packing_particles(md).set_index("node").reindex(np.arange(md.n_nodes))
    write_graphml(md, tmp_path / "n.graphml", parts[["F", "q"]].reset_index(drop=True))
    g = nx.read_graphml(tmp_path / "n.graphml")
    assert g.number_of_nodes() == md.n_nodes and g.number_of_edges() == md.n_edges
    forces = sorted(d["force"] for _, _, d in g.edges(data=True))
    np.testing.assert_allclose(forces, np.sort(md.force))
    assert g.nodes["0"]["F"] == pytest.approx(parts.loc[0, "F"])


# ---------------------------------------------------------------------- LAMMPS specifics
def _dump(tmp_path, atoms_header="id type x y z radius", rows=None, box="pp ff pp",
          timesteps=(0,), name="p.dump", bounds="0 10\n0 10\n-1 1"):
    rows = rows or ["1 1 2.0 5.0 0 1.0", "2 1 4.0 5.0 0 1.0", "3 1 3.0 6.7 0 1.0"]
    text = "".join(f"ITEM: TIMESTEP\n{t}\nITEM: NUMBER OF ATOMS\n{len(rows)}\nITEM: BOX BOUNDS "
                   f"{box}\n{bounds}\nITEM: ATOMS {atoms_header}\n" + "\n".join(rows) + "\n"
                   for t in timesteps)
    (tmp_path / name).write_text(text)
    return tmp_path / name


def _local(tmp_path, rows=None, header="c_pl[1] c_pl[2] c_pf[1]", timesteps=(0,), name="c.local"):
    rows = rows or ["1 2 0.5", "1 3 0.25", "2 3 0.25"]
    text = "".join(f"ITEM: TIMESTEP\n{t}\nITEM: NUMBER OF ENTRIES\n{len(rows)}\nITEM: BOX BOUNDS "
                   f"pp ff pp\n0 10\n0 10\n-1 1\nITEM: ENTRIES {header}\n" + "\n".join(rows) + "\n"
                   for t in timesteps)
    (tmp_path / name).write_text(text)
    return tmp_path / name


def test_lammps_float_ids_scaled_coordinates_and_y_up(tmp_path):
    p = _dump(tmp_path, "id type xs ys z diameter",
              ["1.0 1 0.2 0.5 0 2.0", "2e0 1 0.4 0.5 0 2.0", "3 1 0.3 0.67 0 2.0"])
    c = _local(tmp_path, ["1.0 2.0 0.5", "1 3 0.25", "2 3 0.25"])
    net = read_lammps(p, c, columns=["i", "j", "fn"])
    np.testing.assert_allclose(net.pos[:3], [[2, -5], [4, -5], [3, -6.7]])
    np.testing.assert_allclose(net.radius[:3], 1.0)
    assert net.box_x == 10.0


def test_lammps_non_integral_id_is_reported(tmp_path):
    p = _dump(tmp_path, rows=["1 1 2.0 5.0 0 1.0", "2.5 1 4.0 5.0 0 1.0", "3 1 3.0 6.7 0 1.0"])
    with pytest.raises(FileFormatError,
                       match=r"p.dump: line 11: atom id 2.5 is not an exact integer"):
        read_lammps(p, _local(tmp_path), columns=["i", "j", "fn"])


def test_lammps_multi_snapshot_selects_timestep(tmp_path):
    p = _dump(tmp_path, timesteps=(0, 100))
    c = _local(tmp_path, timesteps=(0, 100))
    assert read_lammps(p, c, columns=["i", "j", "fn"]).meta["timestep"] == 100
    assert read_lammps(p, c, timestep=0, columns=["i", "j", "fn"]).meta["timestep"] == 0
    with pytest.raises(FileFormatError, match="no snapshot at timestep 7; the file has 0, 100"):
        read_lammps(p, c, timestep=7, columns=["i", "j", "fn"])


def test_lammps_truncated_file(tmp_path):
    p = _dump(tmp_path)
    text = p.read_text().splitlines()
    p.write_text("\n".join(text[:-1]) + "\n")
    with pytest.raises(FileFormatError, match="announces 3 rows but the file ends after 2"):
        read_lammps(p, _local(tmp_path), columns=["i", "j", "fn"])
    p.write_text("\n".join(text[:-1]) + "\n3 1 3.0\n")
    with pytest.raises(FileFormatError, match=r"line 12: atom row has 3 field\(s\), expected 6"):
        read_lammps(p, _local(tmp_path), columns=["i", "j", "fn"])


def test_lammps_gzip_and_named_columns(tmp_path):
    p = _dump(tmp_path)
    c = _local(tmp_path, header="patom1 patom2 force")
    gz = tmp_path / "c.local.gz"
    gz.write_bytes(gzip.compress(c.read_bytes()))
    assert read_lammps(p, gz).n_edges == 3  # recognized names, gzip content


def test_lammps_unnamed_columns_need_a_mapping(tmp_path):
    with pytest.raises(FileFormatError, match="pass columns="):
        read_lammps(_dump(tmp_path), _local(tmp_path))
    net = read_lammps(_dump(tmp_path), _local(tmp_path),
                      columns={"i": "c_pl[1]", "j": "c_pl[2]", "fn": "c_pf[1]"})
    np.testing.assert_allclose(np.sort(net.force), [0.25, 0.25, 0.5])
    for spec in ("i,j,fn", " i , j ,fn", "i=c_pl[1], j=c_pl[2],fn=c_pf[1]"):  # as on the CLI
        same = read_packing(_dump(tmp_path), contacts=_local(tmp_path), columns=spec)
        np.testing.assert_array_equal(same.force, net.force)
    with pytest.raises(ValueError, match="columns: give either roles in column order"):
        read_lammps(_dump(tmp_path), _local(tmp_path), columns="i,j=c_pl[2],fn")
    with pytest.raises(FileFormatError, match=r"columns: 2 role\(s\) given for 3 ENTRIES"):
        read_lammps(_dump(tmp_path), _local(tmp_path), columns="i,j")


def test_lammps_bad_contacts(tmp_path):
    p = _dump(tmp_path)
    cols = ["i", "j", "fn"]
    with pytest.raises(FileFormatError, match=r"c.local: line 10: contact names particle 9"):
        read_lammps(p, _local(tmp_path, ["1 9 0.5", "1 3 0.25", "2 3 0.25"]), columns=cols)
    with pytest.raises(FileFormatError, match=r"line 11: .*listed twice \(also on line 10\)"):
        read_lammps(p, _local(tmp_path, ["1 2 0.5", "2 1 0.5", "2 3 0.25"]), columns=cols)
    with pytest.raises(FileFormatError, match=r"line 10: contact joins particle 1 to itself"):
        read_lammps(p, _local(tmp_path, ["1 1 0.5", "1 3 0.25", "2 3 0.25"]), columns=cols)
    with pytest.raises(FileFormatError, match=r"line 11: contact field 'nan' is not a finite"):
        read_lammps(p, _local(tmp_path, ["1 2 0.5", "1 3 nan", "2 3 0.25"]), columns=cols)
    with pytest.raises(FileFormatError, match=r"c.local: line 12: normal force -0.25 < 0 \(1 "
                       r"negative in all\): gnet reads packings of repulsive discs"):
        read_lammps(p, _local(tmp_path, ["1 2 0.5", "1 3 0.25", "2 3 -0.25"]), columns=cols,
                    negative_forces="error")
    far = _dump(tmp_path, rows=["1 1 2.0 5.0 0 1.0", "2 1 4.0 5.0 0 1.0", "3 1 8.0 5.0 0 1.0"])
    with pytest.raises(FileFormatError,
                       match=r"line 11: particles 1 and 3 are listed in contact but their "
                       r"surfaces are 2 apart"):
        read_lammps(far, _local(tmp_path), columns=cols)
    dup = _dump(tmp_path, rows=["1 1 2.0 5.0 0 1.0", "1 1 4.0 5.0 0 1.0", "3 1 3.0 6.7 0 1.0"])
    with pytest.raises(FileFormatError, match=r"line 11: particle id 1 appears twice"):
        read_lammps(dup, _local(tmp_path), columns=cols)
    neg = _dump(tmp_path, rows=["1 1 2.0 5.0 0 1.0", "2 1 4.0 5.0 0 -1.0", "3 1 3.0 6.7 0 1.0"])
    with pytest.raises(FileFormatError, match=r"line 11: atom 2 has radius -1.0"):
        read_lammps(neg, _local(tmp_path), columns=cols)


def test_lammps_y_periodic_crossing_contact_is_refused(tmp_path):
    p = _dump(tmp_path, rows=["1 1 2.0 0.5 0 1.0", "2 1 2.0 9.6 0 1.0", "3 1 5.0 5.0 0 1.0"],
              box="pp pp pp")
    with pytest.raises(FileFormatError, match="crosses the periodic boundary in y"):
        read_lammps(p, _local(tmp_path, ["1 2 0.5", "1 3 0.25", "2 3 0.25"]),
                    columns=["i", "j", "fn"], gap_tolerance=None)


# ---------------------------------------------------------------------- gnet format errors
def test_gnet_bad_files(md, tmp_path):
    d = write_gnet(md, tmp_path / "p")
    lines = (d / "contacts.csv").read_text().splitlines()
    bad = "3,x" + ",0" * (lines[0].count(",") - 1)
    (d / "contacts.csv").write_text("\n".join(lines[:5] + [bad] + lines[6:]) + "\n")
    with pytest.raises(FileFormatError, match=r"contacts.csv: line 6: column 'j': field 'x'"):
        read_gnet(d)
    (d / "contacts.csv").write_text("\n".join(lines[:-1] + [lines[-1][:5]]) + "\n")
    with pytest.raises(FileFormatError,
                       match=rf"line {len(lines)}: row has .* \(truncated file\?\)"):
        read_gnet(d)
    fields = lines[3].split(",")
    fields[2] = "-" + fields[2]
    (d / "contacts.csv").write_text("\n".join(lines[:3] + [",".join(fields)] + lines[4:]) + "\n")
    with pytest.raises(FileFormatError, match=r"contacts.csv: line 4: normal force -[\d.e-]+ < 0"):
        read_gnet(d, negative_forces="error")
    (d / "contacts.csv").write_text("i,j,fn\n0,1,1\n")
    with pytest.raises(FileFormatError, match=r"line 1: missing column\(s\) \['overlap'\]"):
        read_gnet(d)
    (d / "meta.json").write_text("{bad")
    with pytest.raises(FileFormatError, match="not valid JSON"):
        read_gnet(d)
    (d / "meta.json").write_text(json.dumps({"format": "other"}))
    with pytest.raises(FileFormatError, match='"format": "gnet-packing"'):
        read_gnet(d)


def _copy(src: Path, dst: Path) -> Path:
    dst.mkdir()
    for f in src.iterdir():
        (dst / f.name).write_bytes(f.read_bytes())
    return dst


def test_truncated_gnet_files_are_refused(md, tmp_path):
    d = _copy(DATA / "gnet" / "P1", tmp_path / "p")
    raw = (d / "particles.csv").read_bytes()
    n = raw.count(b"\n")
    # last row cut inside a column the reader does not use (theta, vx, ...), newline kept
    (d / "particles.csv").write_bytes(raw[:raw.rfind(b",")] + b"\n")
    with pytest.raises(FileFormatError, match=rf"particles.csv: line {n}: row has 7 field\(s\), "
                       r"expected 8 \(the header's\) \(truncated file\?\)"):
        read_gnet(d)
    # a number cut short and no final newline: the mark of a truncated write
    (d / "particles.csv").write_bytes(raw[:-3])
    with pytest.raises(FileFormatError, match=rf"particles.csv: line {n}: the file does not end "
                       r"with a newline.*truncated write"):
        read_gnet(d)
    (d / "particles.csv").write_bytes(raw)
    craw = (d / "contacts.csv").read_bytes()
    # a dropped last row is a valid CSV: only the counts in meta.json tell
    dropped = craw[:craw[:-1].rfind(b"\n") + 1]
    (d / "contacts.csv").write_bytes(dropped)
    with pytest.raises(FileFormatError, match="but meta.json says n_contacts"):
        read_gnet(d)
    meta = json.loads((d / "meta.json").read_text())
    del meta["n_particles"], meta["n_contacts"]  # an older folder: no counts
    (d / "meta.json").write_text(json.dumps(meta))
    assert read_gnet(d).n_edges == md.n_edges - 1  # still read
    (d / "contacts.csv").write_bytes(craw[:-2])
    with pytest.raises(FileFormatError, match="contacts.csv: line .*does not end with a newline"):
        read_gnet(d)
    w = write_gnet(md, tmp_path / "w")
    meta = json.loads((w / "meta.json").read_text())
    assert meta["n_particles"] == 256 and meta["n_contacts"] == md.n_edges
    wraw = (w / "contacts.csv").read_bytes()
    (w / "contacts.csv").write_bytes(wraw[:wraw[:-1].rfind(b"\n") + 1])
    with pytest.raises(FileFormatError, match=rf"contacts.csv: line {md.n_edges}: has "
                       rf"{md.n_edges - 1} row\(s\) but meta.json says n_contacts = "
                       rf"{md.n_edges} \(truncated file\?\)"):
        read_gnet(w)
    (w / "contacts.csv").write_bytes(wraw)
    meta["n_particles"] = 255.5
    (w / "meta.json").write_text(json.dumps(meta))
    with pytest.raises(FileFormatError, match="n_particles must be a non-negative integer"):
        read_gnet(w)
    assert "n_contacts" not in read_gnet(write_gnet(md, tmp_path / "x")).meta


def test_truncated_mercury_and_lammps_files_are_refused(md, tmp_path):
    write_mercury(md, tmp_path / "m.data")
    lines = (tmp_path / "m.fstat").read_text().splitlines()
    first = next(k for k, t in enumerate(lines) if not t.startswith("#") and " -" not in
                 " ".join(t.split()[1:3]))  # the first disc-disc row
    (tmp_path / "m.fstat").write_text("\n".join(lines[:first] + lines[first + 1:]) + "\n")
    with pytest.raises(FileFormatError, match=r"m.fstat: line \d+: contact .* is listed "
                       r"once, but particle \d+ is mobile .* a copy is missing"):
        read_mercury(tmp_path / "m.data", periodic_x=True)
    write_lammps(md, tmp_path / "a.dump", tmp_path / "c.local")
    raw = (tmp_path / "c.local").read_bytes()
    (tmp_path / "c.local").write_bytes(raw[:-3])  # the last dist cut short
    with pytest.raises(FileFormatError, match="c.local: line .*does not end with a newline"):
        read_lammps(tmp_path / "a.dump", tmp_path / "c.local", wall_types=[2], columns=COLS)


def test_gnet_swapped_walls_are_refused(md, tmp_path):
    d = write_gnet(md, tmp_path / "p")
    meta = json.loads((d / "meta.json").read_text())
    top, bottom = meta["walls"]["top"], meta["walls"]["bottom"]
    meta["walls"] = {"top": bottom, "bottom": top}
    (d / "meta.json").write_text(json.dumps(meta))
    with pytest.raises(FileFormatError, match=r"meta.json: the top wall \(y = [\d.]+\) is not "
                       r"above the bottom wall .*swapped"):
        read_gnet(d)
    ys = md.pos[:-2, 1]
    low = np.sort(ys)[-2:]
    meta["walls"] = {"top": top, "bottom": float(low.mean())}  # the lowest disc outside
    (d / "meta.json").write_text(json.dumps(meta))
    k = int(np.argmax(ys))
    with pytest.raises(FileFormatError, match=rf"particles.csv: line {k + 2}: particle {k} has its "
                       r"centre at y = .* not between the top wall.*; 1 particle"):
        read_gnet(d)


def test_lammps_missing_wall_is_placed_beyond_the_discs(md, tmp_path):
    write_lammps(md, tmp_path / "a.dump", tmp_path / "c.local")
    lines = (tmp_path / "a.dump").read_text().splitlines()
    head = lines.index("ITEM: ATOMS id type x y z radius")
    y_up = {k: float(r.split()[3]) for k, r in enumerate(lines[head + 1:], head + 1)}
    disc = [k for k in y_up if lines[k].split()[1] == "1"]
    mid = np.median([y_up[k] for k in disc])
    for k in y_up:  # the top wall's particles become discs: no top wall particle left
        if lines[k].split()[1] == "2" and y_up[k] > mid:
            lines[k] = " ".join(lines[k].split()[:1] + ["1"] + lines[k].split()[2:])
    (tmp_path / "a.dump").write_text("\n".join(lines) + "\n")
    net = read_lammps(tmp_path / "a.dump", tmp_path / "c.local", wall_types=[2], columns=COLS,
                      gap_tolerance=None)
    ys = net.pos[:-2, 1]
    assert net.pos[-1, 1] == pytest.approx(ys.min() - net.radius[:-2].max())  # top wall node
    assert net.pos[-1, 1] < net.pos[-2, 1]


def test_gap_tolerance_is_none_or_finite_nonnegative(tmp_path):
    p = _dump(tmp_path, rows=["1 1 2.0 5.0 0 1.0", "2 1 4.1 5.0 0 1.0", "3 1 3.0 6.7 0 1.0"])
    c = _local(tmp_path)
    cols = ["i", "j", "fn"]
    assert read_lammps(p, c, columns=cols).n_edges == 3  # gap 0.1 / 2 = 5 % < 25 %
    assert read_lammps(p, c, columns=cols, gap_tolerance=None).n_edges == 3
    assert read_lammps(p, c, columns=cols, gap_tolerance=0.06).n_edges == 3
    with pytest.raises(FileFormatError, match="particles 1 and 2 are listed in contact"):
        read_lammps(p, c, columns=cols, gap_tolerance=0)  # 0: no gap at all
    for bad in (np.nan, np.inf, -1, -0.5, "0.25", True):
        for read in (lambda g: read_lammps(p, c, columns=cols, gap_tolerance=g),
                     lambda g: read_packing(p, contacts=c, columns=cols, gap_tolerance=g),
                     lambda g: read_gnet(DATA / "gnet" / "P1", gap_tolerance=g)):
            with pytest.raises(ValueError, match=r"gap_tolerance: expected None \(no gap check\) "
                               "or a finite number >= 0"):
                read(bad)


def test_read_packing_options_are_checked(md, tmp_path):
    with pytest.raises(ValueError, match="unknown packing format"):
        read_packing(DATA / "gnet" / "P1", format="xyz")
    with pytest.raises(ValueError, match=r"timestep=: not an option of the gnet reader"):
        read_packing(DATA / "gnet" / "P1", timestep=3)
    with pytest.raises(ValueError, match="down: expected"):
        read_packing(DATA / "gnet" / "P1", down="up")
    with pytest.raises(FileFormatError, match="no such file or folder"):
        read_packing(tmp_path / "missing")


def test_gnet_triangular_round_trip_keeps_walls(tmp_path):
    net = triangular_packing(6, 4)
    back = read_gnet(write_gnet(net, tmp_path / "t"))
    same_packing(net, back)
    np.testing.assert_allclose(back.pos[-2:], net.pos[-2:])


def test_tables_round_trip_extra_columns_and_refuse_bad_tables(tmp_path):
    from gnet.io.gnet_csv import read_gnet_tables, write_gnet_tables

    md = read_packing(DATA / "gnet" / "P1")
    t = read_gnet_tables(DATA / "gnet" / "P1", particle_columns=("theta", "vx", "vy", "omega"))
    assert list(t.particles.columns) == ["id", "x", "y", "radius", "theta", "vx", "vy", "omega"]
    assert t.particles["id"].dtype == np.int64 and t.contacts["j"].dtype == np.int64
    np.testing.assert_array_equal(t.network.force, md.force)
    columns = read_gnet_tables(DATA / "gnet" / "P1").particles.columns
    assert list(columns) == ["id", "x", "y", "radius"]
    parts = t.particles.assign(vx=np.linspace(-1, 1, len(t.particles)) / 3)
    d = write_gnet_tables(parts, t.contacts, tmp_path / "t",
                          {**t.meta, "format": "x", "n_contacts": 1})
    back = read_gnet_tables(d, particle_columns=("vx", "omega"))
    pd.testing.assert_frame_equal(back.particles, parts[["id", "x", "y", "radius", "vx", "omega"]])
    pd.testing.assert_frame_equal(back.contacts, t.contacts)
    assert back.meta["format"] == "gnet-packing" and back.meta["n_contacts"] == len(t.contacts)
    with pytest.raises(ValueError, match=r"particles must start with the columns \['id', 'x'"):
        write_gnet_tables(parts[["x", "id", "y", "radius"]], t.contacts, tmp_path / "u")
    with pytest.raises(ValueError, match=r"contacts columns after .* must be among"):
        write_gnet_tables(parts, t.contacts.assign(colour=1.0), tmp_path / "u")
    with pytest.raises(ValueError, match="particle_columns: .*'x'"):
        read_gnet_tables(d, particle_columns=("x",))


def test_an_interrupted_rewrite_leaves_no_meta_json(tmp_path, monkeypatch):
    from gnet.io.gnet_csv import read_gnet_tables, write_gnet_tables

    t = read_gnet_tables(DATA / "gnet" / "P1")
    d = write_gnet_tables(t.particles, t.contacts, tmp_path / "p", t.meta)

    def fail(*args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr(pd.DataFrame, "to_csv", fail)
    with pytest.raises(OSError, match="disk full"):
        write_gnet_tables(t.particles, t.contacts, d, t.meta)
    assert not (d / "meta.json").exists()  # an unfinished write, not a stale folder
    assert sorted(p.name for p in d.iterdir()) == ["contacts.csv", "particles.csv"]


def test_negative_force_policies(tmp_path):
    """Tensile rows: 'zero' keeps the contact with force 0, 'drop' removes it, both count
    them (and their share of the total |fn|) in meta; no negative force reaches F or q."""
    from gnet import node_forces
    p = _dump(tmp_path)
    rows = ["1 2 0.5", "1 3 0.25", "2 3 -0.25"]
    cols = ["i", "j", "fn"]
    z = read_lammps(p, _local(tmp_path, rows), columns=cols)
    assert z.meta["negative_forces"] == {"policy": "zero", "count": 1, "share": 0.25,
                                         "min": -0.25}
    assert z.n_edges == 3 and (z.force >= 0).all() and sorted(z.force) == [0.0, 0.25, 0.5]
    d = read_lammps(p, _local(tmp_path, rows), columns=cols, negative_forces="drop")
    assert d.n_edges == 2 and d.meta["negative_forces"]["count"] == 1
    assert (node_forces(z)["F"].dropna() >= 0).all()
    with pytest.raises(ValueError, match="negative_forces: expected one of"):
        read_lammps(p, _local(tmp_path, rows), columns=cols, negative_forces="keep")


def test_open_wall_pairs_are_dropped_by_assemble_itself():
    """The open-pair rule of assemble holds for wall contacts as for disc pairs: a
    zero-force wall contact whose surfaces are apart (a negative overlap from the
    reader, or without overlaps a centre further than its radius from the wall plane)
    is dropped and counted; one that touches, or that carries a force, is kept."""
    from gnet.io.assemble import ContactTable, Geometry, ParticleTable, assemble
    from gnet.network import BOTTOM_WALL_ID, TOP_WALL_ID

    # three discs of radius 1 in a row at y = 1; the bottom wall plane at y = 2.5, the
    # top one at y = -0.5 (y down): the discs are 1.5 from both, a gap of 0.5
    particles = ParticleTable(path="mem", ids=[1, 2, 3], pos=[[0.0, 1.0], [2.0, 1.0], [4.0, 1.0]],
                              radius=[1.0, 1.0, 1.0], lines=[1, 2, 3])
    walls = Geometry(wall_y=(-0.5, 2.5))
    ci, cj = [1, 1, 2, 3, 1], [2, BOTTOM_WALL_ID, BOTTOM_WALL_ID, TOP_WALL_ID, TOP_WALL_ID]
    fn = [0.5, 0.0, 0.2, 0.0, 0.0]
    rows = dict(path="mem", ci=ci, cj=cj, fn=fn, lines=[1, 2, 3, 4, 5])
    flat = assemble(particles, ContactTable(**rows), walls)
    # the three force-free wall contacts 1.5 from a plane are open; the loaded one stays
    assert flat.n_edges == 2 and flat.meta["open_pairs_dropped"] == 3
    assert flat.meta["open_wall_pairs_dropped"] == 3 and sorted(flat.force) == [0.2, 0.5]
    # with the reader's overlaps (its own wall shape), only a negative one is a gap
    given = assemble(particles, ContactTable(**rows, overlap=[0.01, -0.1, 0.0, 0.0, -1e-9]),
                     walls)
    assert given.n_edges == 3 and given.meta["open_wall_pairs_dropped"] == 2
    assert sorted(given.force) == [0.0, 0.2, 0.5]  # disc 3's touching top contact is kept
    assert (given.overlap >= 0).all()


def test_zero_force_open_pairs_are_dropped(tmp_path):
    """LAMMPS pair/local with 'cutoff type' lists pairs whose surfaces are apart with force
    0: they are not contacts, they are dropped and counted, whatever the gap tolerance."""
    far = _dump(tmp_path, rows=["1 1 2.0 5.0 0 1.0", "2 1 4.0 5.0 0 1.0", "3 1 8.0 5.0 0 1.0"])
    cols = ["i", "j", "fn"]
    net = read_lammps(far, _local(tmp_path, ["1 2 0.5", "1 3 0.0", "2 3 0.0"]), columns=cols,
                      gap_tolerance=0.0)
    assert net.n_edges == 1 and net.meta["open_pairs_dropped"] == 2
    assert net.meta["contacts_in_file"] == 3
    # a zero-force pair that touches is a contact (kept); a loaded far pair is still an error
    with pytest.raises(FileFormatError, match="surfaces are 2 apart"):
        read_lammps(far, _local(tmp_path, ["1 2 0.5", "1 3 0.1", "2 3 0.0"]), columns=cols)


def test_lammps_fx_fy_is_projected_with_its_sign(tmp_path):
    """pair/local fx fy is the force on patom1 from patom2; its projection on x_1 - x_2 is
    the normal force: repulsion (pushing 1 away from 2) is compressive positive, attraction
    (a damped separating contact) negative and goes to the negative-force policy."""
    p = _dump(tmp_path)  # 1 (2, 5), 2 (4, 5), 3 (3, 6.7), radius 1
    x = {1: np.array([2.0, 5.0]), 2: np.array([4.0, 5.0]), 3: np.array([3.0, 6.7])}

    def on_first(a, b, fn):
        u = (x[a] - x[b]) / np.linalg.norm(x[a] - x[b])
        return f"{a} {b} {fn * u[0]:.17g} {fn * u[1]:.17g}"

    rows = [on_first(1, 2, 0.5), on_first(3, 1, 0.25), on_first(2, 3, -0.125)]
    c = _local(tmp_path, rows, header="patom1 patom2 fx fy")
    net = read_lammps(p, c)  # fx fy recognized by name
    np.testing.assert_allclose(sorted(net.force), [0.0, 0.25, 0.5], atol=1e-12)
    assert net.meta["negative_forces"]["count"] == 1
    assert net.meta["negative_forces"]["min"] == pytest.approx(-0.125)
    # with dx dy in the file the projection uses them: same result
    rows_d = [f"{r} {x[int(r.split()[0])][0] - x[int(r.split()[1])][0]:.17g} "
              f"{x[int(r.split()[0])][1] - x[int(r.split()[1])][1]:.17g}" for r in rows]
    c2 = _local(tmp_path, rows_d, header="patom1 patom2 fx fy dx dy", name="d.local")
    np.testing.assert_allclose(read_lammps(p, c2).force, net.force, atol=1e-12)


def test_lammps_wall_types_and_no_wall_warnings(tmp_path, caplog):
    import logging
    rows = ["1 1 2.0 5.0 0 1.0", "2 1 4.0 5.0 0 1.0", "3 2 3.0 6.7 0 1.0"]
    p = _dump(tmp_path, rows=rows)
    with pytest.raises(FileFormatError, match=r"wall_types \[4\]: no atom has this type"):
        read_lammps(p, _local(tmp_path), columns=["i", "j", "fn"], wall_types=[2, 4])
    with caplog.at_level(logging.WARNING, logger="gnet.io.lammps"):
        net = read_lammps(p, _local(tmp_path), columns=["i", "j", "fn"])
    assert net.meta["wall_contacts_source"] == "none"
    assert "no wall contacts" in caplog.text and "pass wall_types=[2]" in caplog.text
    caplog.clear()
    with caplog.at_level(logging.WARNING, logger="gnet.io.lammps"):
        net = read_lammps(p, _local(tmp_path), columns=["i", "j", "fn"], wall_types=[2])
    assert net.meta["wall_contacts_source"] == "particles" and not caplog.text


def test_lammps_fix_wall_contacts_with_wall_particles(tmp_path):
    """fix wall/gran contacts (a lid above disc 3, a side wall beside disc 2) next to a
    floor particle (type 2 under disc 1): the lid becomes the top wall at its contact
    point, the side-wall contact is dropped and counted, the floor particle is the bottom
    wall; the wall force is the normal force along contact point -> centre."""
    header = "id type x y z radius f_w[1] f_w[2] f_w[3] f_w[5] f_w[6]"
    rows = ["1 1 2.0 5.0 0 1.0 0 0 0 0 0", "2 1 4.0 5.0 0 1.0 1 -0.2 0 4.95 5.0",
            "3 1 3.0 6.7 0 1.0 1 0 -0.5 3.0 7.65", "4 2 2.0 3.05 0 1.0 0 0 0 0 0"]
    p = _dump(tmp_path, header, rows)
    c = _local(tmp_path, ["1 2 0.5", "1 3 0.25", "2 3 0.25", "4 1 0.3"])
    net = read_lammps(p, c, columns=["i", "j", "fn"], wall_types=[2], wall_columns="f_w")
    assert net.meta["wall_contacts_source"] == "particles+fix"
    assert net.meta["side_wall_contacts_dropped"] == 1 and net.meta["wall_fix_contacts"] == 1
    assert net.meta["walls"] == {"top": -7.65, "bottom": -3.05}
    n = 3
    wall_force = {(int(min(i, j)), int(max(i, j))): f for i, j, f in zip(net.i, net.j, net.force)
                  if max(i, j) >= n}
    assert wall_force == pytest.approx({(0, n): 0.3, (2, n + 1): 0.5})
    lid = ((net.i == 2) & (net.j == n + 1)) | ((net.j == 2) & (net.i == n + 1))
    np.testing.assert_allclose(net.overlap[lid], [0.05])  # radius 1 - |centre - contact point|


def test_csv_tables_are_written_in_pieces_with_the_same_bytes(tmp_path, monkeypatch):
    """write_table formats a large table a piece at a time (bounded memory) and the file
    is byte for byte the one-piece text; every value reads back exactly."""
    import tracemalloc

    from gnet.io import tables

    rng = np.random.default_rng(0)
    n = 200_000
    df = pd.DataFrame({"x": rng.random(n), "n": rng.integers(-5, 5, n), "b": rng.random(n) > .5,
                       "s": np.where(rng.random(n) > 0.9, 'a,"b"', "c"),
                       "f": np.where(rng.random(n) > 0.5, np.nan, 0.1)})
    tracemalloc.start()
    whole = "".join(tables.csv_chunks(df, rows=n))  # the whole text in one piece
    one_piece = tracemalloc.get_traced_memory()[1]
    tracemalloc.reset_peak()
    tables.write_table(df, tmp_path / "t.csv")       # pieces of CSV_CHUNK_ROWS = n / 4 rows
    pieces = tracemalloc.get_traced_memory()[1] - len(whole)
    tracemalloc.stop()
    assert tables.CSV_CHUNK_ROWS * 4 == n
    assert (tmp_path / "t.csv").read_text() == whole
    assert pieces < one_piece / 2, (pieces, one_piece)
    back = pd.read_csv(tmp_path / "t.csv", keep_default_na=False, na_values=[""])
    np.testing.assert_array_equal(back["x"], df["x"])
    assert back["s"].tolist() == df["s"].tolist() and back["n"].tolist() == df["n"].tolist()

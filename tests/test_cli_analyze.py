"""``gnet analyze`` end to end: every table and figure, formats, pressure series, errors."""

from pathlib import Path

import networkx as nx
import pandas as pd
import pytest

from gnet.cli import main

DATA = Path(__file__).resolve().parents[1] / "data"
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


@pytest.mark.parametrize("args", [
    [str(DATA / "lammps"), "--wall-types", "2", "--local-columns", "i,j,fn,dx,dy,dist"],
    [str(DATA / "lammps" / "particles.dump"), "--contacts", str(DATA / "lammps" / "contacts.local"),
     "--wall-types", "2", "--local-columns", "i=c_pl[1],j=c_pl[2],fn=c_pf[1]"],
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
    assert "pass columns=" in capsys.readouterr().err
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

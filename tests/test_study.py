"""``gnet study npi`` on the test-only ``_tiny`` preset (seconds): the table and figure,
one factor per variant, common radii and nested packings, s against an independent
computation from the files, resume without recomputing, and the refused options."""

import dataclasses
import json

import numpy as np
import pandas as pd
import pytest

from gnet import study
from gnet.cli import main
from gnet.md import Packing

FACTOR_COLUMNS = ("law", "n_packings", "N", "mu", "protocol")


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    out = tmp_path_factory.mktemp("study") / "tiny"
    assert main(["study", "npi", "--preset", "_tiny", "--out", str(out), "--no-progress"]) == 0
    return out


def _md(out, v: study.Variant):
    return out / "md" / f"{v.config}_v{study.versions()['md_protocol']}"


def test_table_and_figure(tiny):
    t = pd.read_csv(tiny / "npi.csv", keep_default_na=False, na_values=[""])
    assert tuple(t.columns) == study.COLUMNS
    assert study.COLUMNS[:12] == ("variant", "law", "n_packings", "N", "mu", "protocol", "c",
                                  "c_err", "s", "s_err", "best_n_at_Pi0", "chi2")
    assert t["variant"].tolist() == ["baseline", "n_packings=2", "mu=0"]
    # the tiny networks and packings are enough for every step of every variant
    assert t["note"].isna().all(), t["note"].tolist()
    for col in ("c", "c_err", "s", "s_err", "chi2", "s_matched"):
        assert np.all(np.isfinite(t[col])) and np.all(t[col] >= 0), col
    assert set(t["best_n_at_Pi0"]) <= set(study.PRESETS["_tiny"].hist_n)
    for ext in ("png", "pdf"):
        assert (tiny / f"npi.{ext}").stat().st_size > 1000
    best = pd.read_csv(tiny / "variants" / "baseline_best.csv")
    assert sorted(best["Pi"]) == [1.0, 10.0]


@pytest.mark.parametrize("name", ["quick", "full", "_tiny"])
def test_variants_change_one_factor(name):
    vs = study.variants(study.PRESETS[name])
    base = vs[0]
    assert base.name == "baseline"
    assert len({v.name for v in vs}) == len(vs)
    for v in vs[1:]:
        factor, value = v.name.split("=")
        changed = [f for f in FACTOR_COLUMNS if getattr(v, f) != getattr(base, f)]
        assert changed == [factor], v
        assert str(value) == f"{getattr(v, factor):g}" if factor in ("n_packings", "N", "mu") \
            else getattr(v, factor) == value
    if name == "full":
        got = {f: sorted({getattr(v, f) for v in vs}) for f in FACTOR_COLUMNS}
        assert got == {"law": ["hertz", "linear"], "n_packings": [4, 8, 16], "N": [1024, 4096],
                       "mu": [0.0, 0.2, 0.5], "protocol": ["kinetic", "quench"]}


def test_rows_record_the_simulated_parameters(tiny):
    """Each row's factors are those of its packings' own records (gnet.md run.json and
    packing meta), and the rows differ from the baseline in the named factor only."""
    t = pd.read_csv(tiny / "npi.csv").set_index("variant")
    for v in study.variants(study.PRESETS["_tiny"]):
        row = t.loc[v.name]
        assert tuple(row[f] for f in FACTOR_COLUMNS) == tuple(getattr(v, f)
                                                              for f in FACTOR_COLUMNS)
        run = json.loads((_md(tiny, v) / "realization000" / "run.json").read_text())
        assert run["n"] == v.N and run["law"] == v.law
        assert run["params"]["mu"] == v.mu and run["params"]["law"] == v.law
        assert run["criterion"]["quench"] is (v.protocol == "quench")
        rec = json.loads((tiny / "variants" / f"{v.name.replace('=', '_')}.json").read_text())
        assert rec["variant"] == v.to_dict()
        if v.name != "baseline":
            factor = v.name.split("=")[0]
            diff = [f for f in FACTOR_COLUMNS if row[f] != t.loc["baseline", f]]
            assert diff == [factor]


def test_common_radii_and_nested_packings(tiny):
    """Packing k of every configuration has the same radii (seed child k); the variant
    with 2 packings uses the baseline's packing 0 plus an independent one."""
    base, two, mu0 = study.variants(study.PRESETS["_tiny"])
    a = Packing.read(_md(tiny, base) / "realization000" / "stage00_x1")
    b = Packing.read(_md(tiny, mu0) / "realization000" / "stage00_x1")
    c = Packing.read(_md(tiny, two) / "realization001" / "stage00_x1")
    np.testing.assert_array_equal(a.radius, b.radius)
    assert not np.allclose(a.radius, c.radius)
    assert b.meta["params"]["mu"] == 0.0 and a.meta["params"]["mu"] == 0.2
    assert not np.allclose(a.pos, b.pos)  # friction changed the packing


def test_s_against_the_files(tiny):
    """s at n = 10 ↔ 10 Π₀ equals δS_MD/δS_N computed here from the packing's contacts
    and the network table: mean (overlap/(a_i+a_j))² over disc-disc contacts with
    f > 0, over the variant's packings, divided by δS_N(10)."""
    t = pd.read_csv(tiny / "npi.csv").set_index("variant")
    cx = pd.read_csv(tiny / "network" / "crossover.csv").set_index("n")
    for v in study.variants(study.PRESETS["_tiny"]):
        vals = []
        for k in range(v.n_packings):
            pk = Packing.read(_md(tiny, v) / f"realization{k:03d}" / "stage01_x10")
            c = pk.contacts
            dd = c[(c["j"] >= 0) & (c["fn"] > 0)]
            rel = dd["overlap"].to_numpy() / (pk.radius[dd["i"]] + pk.radius[dd["j"]])
            vals.append(np.mean(rel**2))
        assert t.loc[v.name, "s"] == pytest.approx(np.mean(vals) / cx.loc[10, "dS_N"],
                                                   rel=1e-9)


def test_rerun_recomputes_nothing(tiny, monkeypatch):
    before = pd.read_csv(tiny / "npi.csv")
    stamps = {p: p.stat().st_mtime_ns for p in (tiny / "md").rglob("meta.json")}

    def boom(*a, **k):
        raise AssertionError("recomputed")

    for name in ("_network_tables", "_ensure_md", "md_tables", "variant_row"):
        monkeypatch.setattr(study, name, boom)
    monkeypatch.setattr("gnet.md.protocol.realization", boom)
    table = study.npi(tiny, "_tiny", progress=False)
    pd.testing.assert_frame_equal(pd.read_csv(tiny / "npi.csv"), before)
    assert table["variant"].tolist() == before["variant"].tolist()
    assert {p: p.stat().st_mtime_ns for p in (tiny / "md").rglob("meta.json")} == stamps


def test_lost_variant_is_redone_from_saved_packings(tiny, monkeypatch):
    """A variant record that is gone is recomputed, bit for bit, from the packings and
    network tables on disk: no MD stage is simulated again."""
    before = pd.read_csv(tiny / "npi.csv")
    (tiny / "variants" / "mu_0.json").unlink()

    def boom(*a, **k):
        raise AssertionError("simulated again")

    monkeypatch.setattr("gnet.md.protocol.realization", boom)
    monkeypatch.setattr("gnet.md.compress", boom)
    study.npi(tiny, "_tiny", progress=False)
    pd.testing.assert_frame_equal(pd.read_csv(tiny / "npi.csv"), before)


def test_failed_step_is_a_note_not_a_crash(tiny):
    """A variant whose matching cannot be made keeps NaN in c, s_matched and says why."""
    hN = pd.read_csv(tiny / "network" / "histogram_F.csv")
    cx = pd.read_csv(tiny / "network" / "crossover.csv")
    v = study.variants(study.PRESETS["_tiny"])[0]
    md, note = study.md_tables(_md(tiny, v), study.stage_folders((1, 10), 1))
    assert note == ""
    row, best = study.variant_row(v, hN[hN["n"].isin([0, 10])], cx, md)
    assert np.isnan(row["c"]) and np.isnan(row["s_matched"]) and best.empty
    assert "match: network_hists: iterations [0, 10] hold fewer than two n >= 1" in row["note"]
    assert np.isfinite(row["s"])  # the paper's pair needs no matching


def test_bad_options(tiny, tmp_path, capsys):
    with pytest.raises(SystemExit):
        main(["study", "npi", "--out", str(tmp_path / "x"), "--workers", "0"])
    assert "argument --workers: expected an integer >= 1, got 0" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["study", "npi", "--out", str(tmp_path / "x"), "--seed", "-1"])
    assert "argument --seed: expected an integer >= 0, got -1" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["study", "npi", "--out", str(tmp_path / "x"), "--quick", "--full"])
    assert "not allowed with argument" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["study"])
    assert "required" in capsys.readouterr().err
    assert main(["study", "npi", "--out", str(tmp_path / "x"), "--preset", "nope"]) == 2
    assert "--preset: unknown preset 'nope'" in capsys.readouterr().err
    (tmp_path / "file").write_text("")
    assert main(["study", "npi", "--out", str(tmp_path / "file")]) == 2
    assert "exists and is not a folder" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()
    with pytest.raises(ValueError, match="unknown preset 'nope'; choose one of"):
        study.npi(tmp_path / "y", "nope")
    with pytest.raises(ValueError, match="holds a study of the preset '_tiny' with seed 0"):
        study.npi(tiny, "_tiny", seed=1, progress=False)
    with pytest.raises(ValueError, match="workers: expected an integer >= 1"):
        study.npi(tmp_path / "y", "_tiny", workers=0)
    bad = dataclasses.replace(study.PRESETS["_tiny"], stages=(1, 5))
    with pytest.raises(ValueError, match="must hold Π/Π₀ = 10"):
        study.npi(tmp_path / "y", bad)
    with pytest.raises(ValueError, match="N: expected a perfect square number of discs, got 50"):
        study.Variant("v", "linear", 1, 50, 0.2, "quench")
    with pytest.raises(ValueError, match="mu: expected a finite number >= 0, got -0.1"):
        study.Variant("v", "linear", 1, 64, -0.1, "quench")
    with pytest.raises(ValueError, match="protocol: expected one of"):
        study.Variant("v", "linear", 1, 64, 0.2, "slow")


def test_packing_without_load_is_left_out_with_a_note(tiny, tmp_path):
    """A packing that carries no load (every disc a rattler) is left out of the analysis
    and named in the note; with none left the variant is a row of NaN saying why."""
    v = study.variants(study.PRESETS["_tiny"])[1]  # 2 packings
    rels = study.stage_folders((1, 10), 2)
    for rel in rels:
        pk = Packing.read(_md(tiny, v) / rel)
        if rel == "realization001/stage01_x10":
            pk = dataclasses.replace(pk, contacts=pk.contacts.assign(fn=0.0))
        pk.write(tmp_path / rel)
    md, note = study.md_tables(tmp_path, rels)
    assert note.startswith("1 of 4 packings left out (Pi/Pi0 = 10): net: after iteratively "
                           "removing discs with fewer than 3 force-bearing contacts, none is "
                           "left")
    assert sorted(md["packings"]["Pi"]) == [1.0, 1.0, 10.0]
    with pytest.raises(ValueError, match="packings: none can be analysed; 1 of 1 packings "
                                         "left out"):
        study.md_tables(tmp_path, ["realization001/stage01_x10"])
    row, best = study.variant_row(v, pd.DataFrame(), pd.DataFrame(), None)
    assert np.isnan(row["c"]) and np.isnan(row["s"]) and best.empty

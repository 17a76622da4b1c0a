"""``gnet study npi`` on the test-only ``_tiny`` preset (seconds): the table and figure,
one factor per variant, common radii and nested packings, s against an independent
computation from the files, resume without recomputing, and the refused options."""

import dataclasses
import json
import logging
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from gnet import records, study
from gnet._files import OutsideOutError
from gnet.cli import main
from gnet.md import Packing

FACTOR_COLUMNS = ("law", "n_packings", "N", "mu", "protocol")
ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    out = tmp_path_factory.mktemp("study") / "tiny"
    assert main(["study", "npi", "--preset", "_tiny", "--out", str(out), "--no-progress"]) == 0
    return out


def _ident(seed=0):
    return {"preset": study.PRESETS["_tiny"].to_dict(), "seed": seed,
            "versions": study.versions()}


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
        rec = records.read_record(tiny / "variants" / f"{v.name.replace('=', '_')}.npz",
                                  {"variant": v.to_dict(), "ident": _ident()})
        assert rec["variant"] == v.name and rec["N"] == v.N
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

    for name in ("ensure_md", "md_tables", "variant_row"):
        monkeypatch.setattr(study, name, boom)
    monkeypatch.setattr("gnet.paper.parts.crossover_ensemble", boom)
    monkeypatch.setattr("gnet.md.protocol.realization", boom)
    table = study.npi(tiny, "_tiny", progress=False)
    pd.testing.assert_frame_equal(pd.read_csv(tiny / "npi.csv"), before)
    assert table["variant"].tolist() == before["variant"].tolist()
    assert {p: p.stat().st_mtime_ns for p in (tiny / "md").rglob("meta.json")} == stamps


def test_lost_variant_is_redone_from_saved_packings(tiny, monkeypatch):
    """A variant record that is gone is recomputed, bit for bit, from the packings and
    network tables on disk: no MD stage is simulated again."""
    before = pd.read_csv(tiny / "npi.csv")
    (tiny / "variants" / "mu_0.npz").unlink()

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
    with pytest.raises(ValueError, match="holds a study 'npi' of the preset '_tiny' with seed 0"):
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


# ---------------------------------------------------------------------- resume promises
def _warnings(caplog):
    return [r.getMessage() for r in caplog.records if r.levelno >= logging.WARNING]


def _edit_record(path, **changes):
    """Change values of a record's row in its manifest, leaving its checksum as it was
    (what an edit of the file would do)."""
    with np.load(path, allow_pickle=False) as z:
        manifest = json.loads(bytes(z[records.MANIFEST]).decode())
        arrays = {n: z[n] for n in z.files if n != records.MANIFEST}
    for item in manifest["structure"]["items"]:
        if item[0] in changes:
            item[1] = changes[item[0]]
    blob = np.frombuffer(json.dumps(manifest).encode(), dtype=np.uint8)
    np.savez(path, **arrays, **{records.MANIFEST: blob})


def test_tampered_records_and_tables_are_reported_and_recomputed(tiny, caplog):
    """An edited variant record, an edited or truncated network CSV, an edited network
    record and a stage whose contacts.csv fails its sha256 are each named in a warning
    and recomputed; npi.csv stays what the untouched run wrote, byte for byte."""
    before = (tiny / "npi.csv").read_bytes()
    variant = tiny / "variants" / "mu_0.npz"
    _edit_record(variant, c=123456.0)
    cx = tiny / "network" / "crossover.csv"
    hist = tiny / "network" / "histogram_F.csv"
    good_cx, good_hist = cx.read_bytes(), hist.read_bytes()
    t = pd.read_csv(cx)
    t["dS_N"] *= 10
    t.to_csv(cx, index=False)
    hist.write_bytes(good_hist[: len(good_hist) // 2])
    with caplog.at_level(logging.WARNING):
        study.npi(tiny, "_tiny", progress=False)
    got = _warnings(caplog)
    assert any("mu_0.npz" in w and "checksum mismatch" in w for w in got), got
    assert any("crossover.csv differs from the record" in w for w in got), got
    assert any("histogram_F.csv differs from the record" in w for w in got), got
    assert (tiny / "npi.csv").read_bytes() == before
    assert cx.read_bytes() == good_cx and hist.read_bytes() == good_hist
    # the network record itself, and a stage of a variant that is recomputed
    net = tiny / "network" / "network.npz"
    net.write_bytes(net.read_bytes()[:-100])
    v = study.variants(study.PRESETS["_tiny"])[2]  # mu=0
    contacts = _md(tiny, v) / "realization000" / "stage01_x10" / "contacts.csv"
    good = contacts.read_bytes()
    lines = contacts.read_text().splitlines(keepends=True)
    cells = lines[1].split(",")
    cells[2] = repr(float(cells[2]) * 1.5)  # a larger force, still a valid table
    contacts.write_text(lines[0] + ",".join(cells) + "".join(lines[2:]))
    variant.unlink()
    caplog.clear()
    with caplog.at_level(logging.WARNING):
        table = study.npi(tiny, "_tiny", progress=False)
    got = _warnings(caplog)
    assert any("network.npz" in w for w in got), got
    assert any("stage01_x10" in w and "contacts.csv" in w and "sha256" in w for w in got), got
    assert contacts.read_bytes() == good  # simulated again, bit for bit
    assert table["note"].isna().all() or (table["note"] == "").all()  # no NaN row cached
    assert (tiny / "npi.csv").read_bytes() == before


def test_second_study_on_one_folder_is_refused(tiny, tmp_path, capsys):
    holder = subprocess.Popen(
        [sys.executable, "-c", "import sys, time\nfrom gnet._files import folder_lock\n"
         "with folder_lock(sys.argv[1]):\n    print('held', flush=True)\n    time.sleep(60)",
         str(tiny)], stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "held"
        t0 = time.monotonic()
        assert main(["study", "npi", "--preset", "_tiny", "--out", str(tiny),
                     "--no-progress"]) == 2
        assert time.monotonic() - t0 < 5  # at once, before any work
        assert "another gnet run is writing to" in capsys.readouterr().err
    finally:
        holder.kill()
        holder.wait()


def test_ctrl_c_says_how_many_variants_are_saved(tiny, monkeypatch, capsys):
    before = (tiny / "npi.csv").read_bytes()
    for name in ("mu_0", "n_packings_2"):
        (tiny / "variants" / f"{name}.npz").unlink()
    real, calls = study.variant_row, []

    def second_interrupted(*args, **kwargs):
        calls.append(1)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return real(*args, **kwargs)

    monkeypatch.setattr(study, "variant_row", second_interrupted)
    assert main(["study", "npi", "--preset", "_tiny", "--out", str(tiny), "--no-progress"]) == 130
    assert capsys.readouterr().err.strip().splitlines() == [
        "gnet study: interrupted; 2 of 3 variants done, rerun the same command to resume"]
    monkeypatch.setattr(study, "variant_row", real)
    assert main(["study", "npi", "--preset", "_tiny", "--out", str(tiny), "--no-progress"]) == 0
    assert (tiny / "npi.csv").read_bytes() == before


def test_planted_directory_link_is_not_written_through(tiny, tmp_path):
    """``variants/`` made a link to a folder outside ``--out``: the variant to redo is
    refused before its first write, nothing lands in the other folder."""
    variants, moved = tiny / "variants", tmp_path / "elsewhere"
    before = (tiny / "npi.csv").read_bytes()
    variants.rename(moved)
    variants.symlink_to(moved, target_is_directory=True)
    (moved / "mu_0.npz").unlink()
    stamps = {p.name: p.stat().st_mtime_ns for p in moved.iterdir()}
    try:
        with pytest.raises(OutsideOutError, match=f"out: {variants} is a symbolic link to "
                                                  f"{moved}, outside the output folder"):
            study.npi(tiny, "_tiny", progress=False)
        assert {p.name: p.stat().st_mtime_ns for p in moved.iterdir()} == stamps
    finally:
        variants.unlink()
        moved.rename(variants)
    study.npi(tiny, "_tiny", progress=False)
    assert (tiny / "npi.csv").read_bytes() == before


def test_sigkill_with_two_workers_leaves_no_process_and_resumes(tiny, tmp_path, processes):
    """A SIGKILLed ``--workers 2`` study leaves no process of its tree behind (workers,
    forkserver, resource tracker) after a second, and the rerun ends with the npi.csv of
    an uninterrupted run, byte for byte."""
    out = tmp_path / "killed"
    proc = subprocess.Popen([sys.executable, "-m", "gnet", "study", "npi", "--preset", "_tiny",
                             "--workers", "2", "--no-progress", "--out", str(out)],
                            env=dict(os.environ, MPLBACKEND="Agg", PYTHONPATH=str(ROOT)),
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    seen = set()
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline and proc.poll() is None:
        seen |= processes.tree(proc.pid)
        if len(seen) >= 3 and list((out / "cache").rglob("*.npz")):  # workers at work
            break
        time.sleep(0.02)
    assert proc.poll() is None, proc.communicate()[1]
    seen |= processes.tree(proc.pid)
    proc.kill()
    proc.wait()
    time.sleep(1.0)
    alive = processes.living(seen)
    for pid in alive:  # do not leave them to the next test
        os.kill(pid, signal.SIGKILL)
    assert not alive, f"{len(alive)} of the {len(seen)} processes of the run survived it"
    assert main(["study", "npi", "--preset", "_tiny", "--out", str(out), "--no-progress"]) == 0
    assert (out / "npi.csv").read_bytes() == (tiny / "npi.csv").read_bytes()


def test_rerun_prints_the_preset_as_typed(tiny, capsys):
    """The last line names the option that chose the preset (there is no --_tiny)."""
    assert main(["study", "npi", "--preset", "_tiny", "--out", str(tiny), "--no-progress"]) == 0
    assert "\ngnet study npi --preset _tiny: " in capsys.readouterr().out

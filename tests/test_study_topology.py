"""``gnet study topology`` on the test-only ``_tiny`` preset (seconds): the table and the
figure; the MD rows at the pressures and n of the n ↔ Π matching, recomputed here from the
files; the q-model, iteration and elastic rows equal to gnet.analysis.persistence and
communities run directly on networks rebuilt from the seeds; resume byte for byte, records
checked, one writer, and the refused options."""

import dataclasses
import json
import logging
import subprocess
import sys
import time

import numpy as np
import pandas as pd
import pytest

from gnet import crossover, ensemble, lattice, qmodel, schema
from gnet.analysis import compare
from gnet.analysis.communities import communities
from gnet.analysis.packing import packing_tables
from gnet.analysis.persistence import diagram_distance, persistence
from gnet.cli import main
from gnet.md import Packing
from gnet.paper.presets import CROSSOVER_SETTINGS
from gnet.seeds import seed_for
from gnet.study import topology as topo

PRESET = topo.PRESETS["_tiny"]
ARGS = ["study", "topology", "--preset", "_tiny", "--workers", "1", "--no-progress"]


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    out = tmp_path_factory.mktemp("topology") / "tiny"
    assert main([*ARGS, "--out", str(out)]) == 0
    return out


def _table(out) -> pd.DataFrame:
    return pd.read_csv(out / "topology_study.csv")


def _md_folder(out):
    return out / "md" / f"linear_N64_mu0.2_quench_v{topo.versions()['md_protocol']}"


def _children():
    return ensemble.seed_sequence(seed_for("study_networks", 0)).spawn(PRESET.realizations)


def _row(t, model, stat, n=None, pi=None):
    sel = (t["model"] == model) & (t["statistic"] == stat)
    if n is not None:
        sel &= t["n"] == n
    if pi is not None:
        sel &= np.isclose(t["Pi"], pi)
    (k,) = np.flatnonzero(sel)
    return t.iloc[k]


def _mean_err(x):
    x = np.asarray(x, float)
    return x.mean(), x.std(ddof=1) / np.sqrt(len(x))


def test_table_and_figure(tiny):
    t = pd.read_csv(tiny / "topology_study.csv", keep_default_na=False, na_values=[""])
    schema.check_columns("study/topology_study.csv", t.columns)
    assert tuple(t.columns) == topo.COLUMNS
    assert list(dict.fromkeys(t["model"])) == ["elastic", "iteration", "qmodel", "md"]
    for model, g in t.groupby("model"):
        assert g.groupby(["n", "Pi"], dropna=False)["statistic"].apply(tuple).map(
            lambda s: s == topo.STATISTICS).all(), model
    it = t[t["model"] == "iteration"]
    assert sorted(set(it["n"])) == list(PRESET.hist_n)  # the preset's grid of n
    assert (it["n_lower"] == it["n"]).all() and (it["n_upper"] == it["n"]).all()
    lat = t[t["model"] != "md"]
    assert (lat["samples"] == PRESET.realizations).all()
    assert (t.loc[t["model"] == "md", "samples"] == 2).all()  # 2 packings per pressure
    assert t["value"].notna().all() and t["error"].notna().all() and (t["error"] >= 0).all()
    assert lat.loc[lat["model"] != "iteration", ["n", "Pi"]].isna().all().all()
    # the q-model is at distance 0 from itself; every other lattice is not
    q = t[(t["model"] == "qmodel") & t["statistic"].str.startswith("bottleneck")]
    assert (q["value"] == 0).all() and (q["error"] == 0).all()
    raw = (tiny / "topology_study.csv").read_text().splitlines()
    assert [line.split(",")[6] for line in raw if line.startswith("qmodel,,,,,bottleneck")] \
        == ["0.0", "0.0"]  # written as 0, not a subnormal that the CSV reader rounds to 0
    other = t[(t["model"] != "qmodel") & (t["statistic"] == "bottleneck_1")]
    assert (other["value"] > 0).all()
    # the iteration moves towards the q-model: its β1 distance shrinks with n
    b1 = it[it["statistic"] == "bottleneck_1"].sort_values("n")["value"].to_numpy()
    assert b1[-1] < b1[0]
    for ext in ("png", "pdf"):
        assert (tiny / f"topology_study.{ext}").stat().st_size > 1000
    assert json.loads((tiny / "study.json").read_text())["study"] == "topology"


def test_md_rows_are_the_packings_at_their_matched_n(tiny):
    """The MD rows are the packings at every pressure of the preset, each at the best n of
    the n ↔ Π matching of gnet study npi, recomputed here from the files (the network
    P(F) table and the packings' P(F)); their values are the statistics of those
    packings, computed here from the packings read back."""
    t = _table(tiny)
    md = t[t["model"] == "md"]
    assert sorted(set(md["Pi"])) == sorted(float(x) for x in PRESET.stages)
    folder = _md_folder(tiny)
    rels = [f"realization{k:03d}/{s.name}" for k in range(2)
            for s in sorted((folder / f"realization{k:03d}").glob("stage[0-9]*_x*"))]
    packs = [Packing.read(folder / r) for r in rels]
    ratios = [float(p.meta["pressure_ratio"]) for p in packs]
    tabs = packing_tables([p.to_network() for p in packs], pressures=ratios, labels=rels)
    hN = pd.read_csv(tiny / "network" / "histogram_F.csv")
    best = compare.match_iterations(hN, compare.pad_histograms(tabs["histogram_F"], "Pi"),
                                    align=True).best
    written = pd.read_csv(tiny / "md_matches.csv")
    pd.testing.assert_frame_equal(written, best.reset_index(drop=True), check_dtype=False)
    for _, b in best.iterrows():
        rows = md[np.isclose(md["Pi"], b["Pi"])]
        assert (rows["n"] == b["n"]).all()
        assert np.allclose(rows["n_lower"], b["n_lower"]) and np.allclose(rows["n_upper"],
                                                                         b["n_upper"])
    children = _children()
    for pi in sorted(set(ratios)):
        nets = [(int(r[11:14]), p.to_network()) for r, p, x in zip(rels, packs, ratios)
                if x == pi]
        tot = [persistence(n).total(1) for _, n in nets]
        ref = [persistence(qmodel_net(children[k])) for k, _ in nets]
        dist = [diagram_distance(persistence(n), r, 1) for (_, n), r in zip(nets, ref)]
        for stat, x in (("total_persistence_1", tot), ("bottleneck_1", dist),
                        ("communities", [len(communities(n).table) for _, n in nets])):
            row = _row(t, "md", stat, pi=pi)
            assert (row["value"], row["error"]) == pytest.approx(_mean_err(x), rel=1e-12), stat


def test_matches_are_those_of_gnet_study_npi(tiny, tmp_path):
    """gnet study npi on its own _tiny preset, in another folder: its variant with the same
    MD set-up (linear, N = 64, μ = 0.2, quench, 2 packings: ``n_packings=2``) has the
    best matches of md_matches.csv, byte for byte."""
    from gnet import study

    study.npi(tmp_path / "npi", "_tiny", workers=1, progress=False)
    assert (tmp_path / "npi" / "variants" / "n_packings_2_best.csv").read_bytes() == \
        (tiny / "md_matches.csv").read_bytes()


def qmodel_net(ss):
    """The q-model network of a realization, built here: q drawn as gnet.crossover draws
    it, forces propagated from a uniform top row, F̄ = 1."""
    q = qmodel.draw_q(PRESET.lx, PRESET.ly, "uniform", seed=ss)
    F = qmodel.propagate_forces(q, np.ones(PRESET.lx))
    return qmodel.as_network(q, F / F.mean())


def test_lattice_rows_equal_the_analysis_run_directly(tiny):
    """The q-model row is gnet.analysis.persistence / communities of the q-model networks
    rebuilt here from the seeds; the iteration at n = 10 and the elastic row likewise (the
    iteration from the same target q, the elastic springs from the realization's child
    0)."""
    t = _table(tiny)
    p = PRESET
    stats = {"qmodel": [], "iteration": [], "elastic": []}
    for ss in _children():
        qnet = qmodel_net(ss)
        ref = persistence(qnet)
        q = qmodel.draw_q(p.lx, p.ly, "uniform", seed=ss)
        (it,) = crossover.iterate(p.lx, p.ly, n_iter=10, q=q, record=[10], **CROSSOVER_SETTINGS)
        springs = np.random.SeedSequence(ss.entropy, spawn_key=(*ss.spawn_key, 0))
        el = lattice.elastic(p.lx, p.ly, dist="uniform-k", seed=springs)
        for model, net in (("qmodel", qnet), ("iteration", it.net), ("elastic", el)):
            d = persistence(net)
            c = communities(net, gamma=1.0)
            stats[model].append({"total_persistence_1": d.total(1),
                                 "beta1_at_fbar": d.betti_at(d.fbar)[1],
                                 "beta0_at_fbar": d.betti_at(d.fbar)[0],
                                 "bottleneck_0": diagram_distance(d, ref, 0),
                                 "communities": len(c.table),
                                 "community_size": c.table["size"].mean()})
    for model, rows in stats.items():
        for stat in rows[0]:
            row = _row(t, model, stat, n=10 if model == "iteration" else None)
            want = _mean_err([r[stat] for r in rows])
            assert (row["value"], row["error"]) == pytest.approx(want, rel=1e-12, abs=1e-15), \
                (model, stat)


# ---------------------------------------------------------------------- resume promises
def _warnings(caplog):
    return [r.getMessage() for r in caplog.records if r.levelno >= logging.WARNING]


def test_rerun_recomputes_nothing_and_writes_the_same_bytes(tiny, monkeypatch):
    before = {n: (tiny / n).read_bytes() for n in ("topology_study.csv", "md_matches.csv")}
    stamps = {p: p.stat().st_mtime_ns for p in (tiny / "md").rglob("meta.json")}

    def boom(*a, **k):
        raise AssertionError("recomputed")

    for name in ("lattice_topology", "md_statistics", "network_statistics"):
        monkeypatch.setattr(topo, name, boom)
    monkeypatch.setattr("gnet.paper.parts.crossover_ensemble", boom)
    monkeypatch.setattr("gnet.md.protocol.realization", boom)
    table = topo.topology(tiny, "_tiny", progress=False)
    assert {n: (tiny / n).read_bytes() for n in before} == before
    assert list(table.columns) == list(topo.COLUMNS)
    assert {p: p.stat().st_mtime_ns for p in (tiny / "md").rglob("meta.json")} == stamps


def test_lost_and_tampered_records_are_recomputed_to_the_same_bytes(tiny, caplog):
    """A lost MD record, a lost lattice record with its saved realizations, and a
    truncated lattice record are each recomputed (the damaged one named in a warning),
    and the table comes out byte for byte as before; no MD stage is simulated again."""
    before = (tiny / "topology_study.csv").read_bytes()
    stamps = {p: p.stat().st_mtime_ns for p in (tiny / "md").rglob("meta.json")}
    (tiny / "topology" / "md.npz").unlink()
    (tiny / "topology" / "lattice.npz").unlink()
    for key in (tiny / "cache" / "realizations").glob("*/key.json"):
        if "lattice_topology" in key.read_text():
            for f in key.parent.glob("*.npz"):
                f.unlink()
    topo.topology(tiny, "_tiny", progress=False)
    assert (tiny / "topology_study.csv").read_bytes() == before
    lat = tiny / "topology" / "lattice.npz"
    lat.write_bytes(lat.read_bytes()[:-100])
    with caplog.at_level(logging.WARNING):
        topo.topology(tiny, "_tiny", progress=False)
    got = _warnings(caplog)
    assert any("gnet study topology" in w and "lattice.npz" in w for w in got), got
    assert (tiny / "topology_study.csv").read_bytes() == before
    assert {p: p.stat().st_mtime_ns for p in (tiny / "md").rglob("meta.json")} == stamps


def test_ctrl_c_says_how_many_parts_are_saved(tiny, monkeypatch, capsys):
    before = (tiny / "topology_study.csv").read_bytes()
    (tiny / "topology" / "md.npz").unlink()

    def interrupted(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(topo, "md_statistics", interrupted)
    assert main([*ARGS, "--out", str(tiny)]) == 130
    assert capsys.readouterr().err.strip().splitlines() == [
        "gnet study: interrupted; 2 of 3 parts done, rerun the same command to resume"]
    monkeypatch.undo()
    assert main([*ARGS, "--out", str(tiny)]) == 0
    assert (tiny / "topology_study.csv").read_bytes() == before


def test_second_run_on_one_folder_is_refused(tiny, capsys):
    holder = subprocess.Popen(
        [sys.executable, "-c", "import sys, time\nfrom gnet._files import folder_lock\n"
         "with folder_lock(sys.argv[1]):\n    print('held', flush=True)\n    time.sleep(60)",
         str(tiny)], stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "held"
        t0 = time.monotonic()
        assert main([*ARGS, "--out", str(tiny)]) == 2
        assert time.monotonic() - t0 < 5  # at once, before any work
        assert "another gnet run is writing to" in capsys.readouterr().err
    finally:
        holder.kill()
        holder.wait()


def test_bad_options_and_folders(tiny, tmp_path, capsys):
    x = str(tmp_path / "x")
    for bad, says in ((["--workers", "0"], "argument --workers: expected an integer >= 1, got 0"),
                      (["--seed", "-1"], "argument --seed: expected an integer >= 0, got -1"),
                      (["--quick", "--full"], "not allowed with argument")):
        with pytest.raises(SystemExit):
            main(["study", "topology", "--out", x, *bad])
        assert says in capsys.readouterr().err
    assert main(["study", "topology", "--out", x, "--preset", "nope"]) == 2
    assert "--preset: unknown preset 'nope'" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()
    # a folder of another seed, or of the other study, is refused before any work
    with pytest.raises(ValueError, match="holds a study 'topology' of the preset '_tiny' with "
                                         "seed 0; use another --out folder"):
        topo.topology(tiny, "_tiny", seed=1, progress=False)
    from gnet import study

    with pytest.raises(ValueError, match="holds a study 'topology' of the preset '_tiny'"):
        study.npi(tiny, "_tiny", progress=False)
    (tmp_path / "npi").mkdir()
    (tmp_path / "npi" / "study.json").write_text(json.dumps(
        {"preset": study.PRESETS["_tiny"].to_dict(), "seed": 0}))  # npi's, before "study"
    with pytest.raises(ValueError, match="holds a study 'npi' of the preset '_tiny'"):
        topo.topology(tmp_path / "npi", "_tiny", progress=False)
    few = dataclasses.replace(PRESET, realizations=1)
    with pytest.raises(ValueError, match="2 packings per pressure but 1 network realizations"):
        topo.topology(tmp_path / "few", few, progress=False)
    with pytest.raises(ValueError, match="workers: expected an integer >= 1"):
        topo.topology(tmp_path / "few", "_tiny", workers=0)

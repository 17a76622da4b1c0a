"""``gnet paper`` end to end on the hidden ``tiny`` preset (seconds): every promised file,
a complete claims table, resume without recomputing, the verdict rule, the histogram
padding of the comparison, and validation of the options."""

import json

import numpy as np
import pandas as pd
import pytest

from gnet import claims, paper
from gnet.analysis import compare
from gnet.cli import main
from gnet.md import protocol
from gnet.seeds import seed_for, seed_set_root

FIGURES = ("md_sample", "scalar_pF", "scalar_cF", "scalar_pq", "scalar_cq",
           "qm_no_correlation", "iter_pFq", "iter_cFq", "iter_dS", "iter_profile", "md_pcF",
           "md_pq", "md_contacts", "hist_match", "correlation_comp")
TABLES = ("elastic_histogram_F", "elastic_correlation_F", "elastic_fits", "elastic_summary",
          "qmodel_histogram_F", "qmodel_compare", "qmodel_summary", "crossover_crossover",
          "crossover_correlation_values", "crossover_histogram_F", "crossover_histogram_q",
          "crossover_profile",
          "crossover_fits", "md_linear_packings", "md_linear_histogram_F",
          "md_linear_correlation_F", "md_linear_correlation_q", "md_linear_K1",
          "md_linear_stages", "compare_distances", "compare_best", "compare_mapping",
          "compare_scale_paper", "compare_correlations", "compare_deviation")


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper") / "tiny"
    assert main(["paper", "--preset", "tiny", "--out", str(out), "--no-progress"]) == 0
    return out


def test_every_promised_file(tiny):
    for name in ("report.md", "claims.csv", "run.json"):
        assert (tiny / name).stat().st_size > 100, name
    for name in TABLES:
        df = pd.read_csv(tiny / "tables" / f"{name}.csv")
        assert not df.empty, name
    for name in FIGURES:
        for ext in ("png", "pdf"):
            assert (tiny / "figures" / f"{name}.{ext}").stat().st_size > 1000, (name, ext)
    report = (tiny / "report.md").read_text()
    for name in FIGURES:
        assert f"figures/{name}.png" in report
    info = json.loads((tiny / "run.json").read_text())
    assert set(info["parts"]) == set(paper.PARTS)
    assert info["preset"]["name"] == "tiny"


def test_claims_table_complete(tiny):
    c = pd.read_csv(tiny / "claims.csv")
    assert sorted(c["id"]) == sorted(x.id for x in claims.CLAIMS)
    assert c["id"].is_unique
    res, inp = c[c["table"] == "result"], c[c["table"] == "input"]
    assert set(res["verdict"]) <= set(claims.VERDICTS)
    assert set(inp["verdict"]) <= {"used", "not used", "reduced in this preset",
                                   "fixed by calibration", "not comparable"}
    assert c["verdict"].notna().all() and c["paper"].notna().all() and c["notes"].notna().all()
    report = (tiny / "report.md").read_text()
    rows = [line for line in report.splitlines() if line.startswith("| ") and "---" not in line]
    assert len(rows) == len(c) + 3  # three headers (results, checks, inputs) + a row per claim
    assert "## Checks (identities" in report
    assert set(c.loc[c["table"] == "check", "kind"]) == {"identity"}
    # the headline counts the results only
    n = sum(paper.verdict_counts(c)["results"].values())
    assert f"Verdicts: {n} results:" in report and n == len(res)
    # the tiny run computes the matching, the c/n fit and the paper's scale pair
    v = c.set_index("id")
    assert v.loc["V.2", "verdict"] != "not comparable"
    assert np.isfinite(v.loc["V.3", "gnet_value"])
    # the q-model is an exact fixed point: delta S_N = 0, normalization C_0(0) = 1
    assert v.loc["II.2", "verdict"] == "agrees" and v.loc["III.6", "verdict"] == "used"


def test_rerun_resumes_without_recomputing(tiny):
    pkl = {p: (tiny / "parts" / f"{p}.npz").stat().st_mtime_ns for p in paper.PARTS}
    before = pd.read_csv(tiny / "claims.csv")
    res = paper.run(tiny, "tiny", progress=False)
    assert res["resumed"] == list(paper.PARTS)
    assert all(s == 0 for s in res["seconds"].values())
    assert {p: (tiny / "parts" / f"{p}.npz").stat().st_mtime_ns for p in paper.PARTS} == pkl
    cols = ["id", "verdict", "gnet"]
    assert (res["claims"][cols].astype(str).values.tolist()
            == before[cols].astype(str).values.tolist())


def test_interrupted_part_is_redone(tiny, tmp_path):
    """A part without its done marker is computed again (from the ensemble caches)."""
    import shutil

    out = tmp_path / "copy"
    shutil.copytree(tiny, out)
    (out / "parts" / "compare.done").unlink()
    res = paper.run(out, "tiny", progress=False, parts=["compare"])
    assert res["resumed"] == [] and res["seconds"]["compare"] > 0
    assert (out / "parts" / "compare.done").is_file()


def test_stale_versions_are_not_reused(tiny, tmp_path, monkeypatch):
    """A part finished by older code (other versions in its marker) is recomputed, and
    MD stages of another protocol live in another folder, so they are never reused."""
    import shutil

    out = tmp_path / "stale"
    shutil.copytree(tiny, out)
    marker = out / "parts" / "md_linear.done"
    assert json.loads(marker.read_text())["versions"] == paper.part_versions()
    assert (paper.md_folder(out / "cache", "linear") / "realization000").is_dir()
    assert paper.md_folder(out / "cache", "linear").name == \
        f"md_linear_v{protocol.VERSION}_seed0"
    # a marker of gnet before the versions (no "versions" entry) is not a finished part
    marker.write_text(json.dumps({"part": "md_linear", "seconds": 1.0}))
    assert "md_linear_stages" not in paper.load_tables(out)
    # a new MD protocol: the part recomputes its stages in a folder of its own
    monkeypatch.setattr(protocol, "VERSION", protocol.VERSION + 1)
    res = paper.run(out, "tiny", progress=False, parts=["md_linear"])
    assert res["resumed"] == [] and res["seconds"]["md_linear"] > 0
    new = paper.md_folder(out / "cache", "linear")
    assert new.name == f"md_linear_v{protocol.VERSION}_seed0"
    assert (new / "realization000" / "stages.csv").is_file()
    assert json.loads(marker.read_text())["versions"]["md_protocol"] == protocol.VERSION


def test_a_crossover_part_of_the_wide_layout_is_not_read(tiny, tmp_path):
    """Parts finished before the tidy crossover tables (paper tables version 2: wide
    C0_1, ... columns) are not finished parts: they are recomputed, never misread."""
    import shutil

    out = tmp_path / "wide"
    shutil.copytree(tiny, out)
    assert paper.VERSION >= 3
    marker = out / "parts" / "crossover.done"
    old = json.loads(marker.read_text())
    assert "crossover_crossover" in paper.load_tables(out)
    old["versions"]["paper_tables"] = 2
    marker.write_text(json.dumps(old))
    assert "crossover_crossover" not in paper.load_tables(out)


def test_cache_keys_carry_code_versions():
    from gnet import crossover, qmodel
    from gnet.analysis.tables import VERSION as RECORD_VERSION
    from gnet.cli import qmodel as qm_cli

    q = qm_cli.cache_key(8, 30, "uniform", 0.25)
    assert q["qmodel"] == qmodel.VERSION and q["record"] == RECORD_VERSION
    c = crossover.cache_key(8, 30, 10, top="sent", elastic_n=0, tensile="floor", hist_n=(0, 1),
                            method="auto")
    assert c["record"] == crossover.VERSION and c["hist_n"] == [0, 1]


def test_other_preset_in_same_folder_refused(tiny):
    with pytest.raises(ValueError, match="holds a run of the preset 'tiny'"):
        paper.run(tiny, "quick", progress=False)


def test_other_seed_in_same_folder_refused(tiny, capsys):
    """Two seeds never share a folder (and so its caches); the seed is in run.json."""
    assert json.loads((tiny / "run.json").read_text())["seed"] == 0
    with pytest.raises(ValueError, match="holds a run with --seed 0; use another --out folder "
                                         "for --seed 1"):
        paper.run(tiny, "tiny", seed=1, progress=False)
    with pytest.raises(SystemExit):
        main(["paper", "--preset", "tiny", "--seed", "-1", "--out", str(tiny)])
    assert "argument --seed: expected an integer >= 0, got -1" in capsys.readouterr().err
    with pytest.raises(ValueError, match="seed"):
        paper.run(tiny, "tiny", seed=-3, progress=False)


def test_seed_enters_every_part():
    """Different root seeds give different seeds for every part, and the seed sets of the
    full preset are independent roots; MD stages of two seeds live in two folders."""
    assert seed_set_root(0, 1) == paper.SEED_SET_STRIDE == 1_000_003
    assert seed_set_root(7, 2) == 7 + 2 * 1_000_003
    for stream, index, entropy in (("elastic", (3,), [5, 3]), ("qmodel", (1,), [5, 101, 1]),
                                   ("md", (1,), [5, 102, 1]), ("crossover", (), [5, 103]),
                                   ("study_networks", (), [5, 0]),
                                   ("study_packings", (), [5, 1])):
        assert seed_for(stream, 5, *index).entropy == entropy
    assert paper.PRESETS["full"].seed_sets >= 2 and paper.PRESETS["quick"].seed_sets >= 4
    assert paper.md_folder("c", "linear", 0) != paper.md_folder("c", "linear", 1)


def test_cli_validation(tmp_path, capsys):
    assert main(["paper", "--out", str(tmp_path / "x"), "--preset", "huge"]) == 2
    assert "unknown preset 'huge'" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        main(["paper", "--out", str(tmp_path / "x"), "--workers", "0"])
    assert exc.value.code == 2
    assert "argument --workers: expected an integer >= 1, got 0" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()


def test_cli_out_is_a_file(tmp_path, capsys):
    f = tmp_path / "file.txt"
    f.write_text("x")
    assert main(["paper", "--out", str(f)]) == 2
    assert "exists and is not a folder" in capsys.readouterr().err


def test_help_is_plain_text(capsys):
    with pytest.raises(SystemExit):
        main(["paper", "--help"])
    text = capsys.readouterr().out
    assert "report.md" in text and "--quick" in text
    assert "``" not in text and ":func:" not in text and "`" not in text


def test_quick_and_full_are_exclusive(tmp_path, capsys):
    with pytest.raises(SystemExit):
        main(["paper", "--quick", "--full", "--out", str(tmp_path / "x")])
    assert "not allowed with" in capsys.readouterr().err


def test_library_validation(tmp_path):
    with pytest.raises(ValueError, match="preset: unknown preset"):
        paper.run(tmp_path / "a", "medium")
    with pytest.raises(ValueError, match="workers"):
        paper.run(tmp_path / "a", "tiny", workers=0)
    with pytest.raises(ValueError, match="parts: unknown part"):
        paper.run(tmp_path / "a", "tiny", parts=["plots"])


def test_presets_full_uses_the_papers_sizes():
    full = paper.PRESETS["full"]
    assert full.ly == 500 and full.n_iter == 100 and full.md_n == 1024
    assert tuple(full.elastic) == ((16, 50), (128, 25))
    assert tuple(full.crossover) == ((16, 50), (128, 10))
    quick = paper.PRESETS["quick"]
    assert {0.1, 1, 10, 50} <= set(quick.md_stages) | {1}
    assert {0, 10, 100} <= set(quick.hist_n)


def test_verdict_rule():
    c = claims.Claim("x", "w", "s", "1.0", "value", "h", lambda d: None, value=1.0, tol=0.05)
    assert claims.verdict(c, claims.Measure(1.2, 0.08), 1.0)[0] == "agrees"
    assert claims.verdict(c, claims.Measure(1.2, 0.07), 1.0)[0] == "inconclusive"
    assert claims.verdict(c, claims.Measure(1.4, 0.07), 1.0)[0] == "disagrees"
    chk = claims.Claim("y", "w", "s", "p", "check", "h", lambda d: None)
    assert claims.verdict(chk, claims.Measure(holds=True), None)[0] == "agrees"
    assert claims.verdict(chk, claims.Measure(holds=False), None)[0] == "disagrees"
    assert claims.verdict(chk, claims.Measure(verdict="inconclusive"), None)[0] == "inconclusive"
    assert claims.verdict(chk, claims.Measure(holds=None), None)[0] == "not comparable"


def test_missing_tables_give_not_comparable():
    table = claims.evaluate({}, paper.PRESETS["tiny"])
    data_rows = table[~table["kind"].isin(["input", "setup"])]
    assert (data_rows["verdict"] == "not comparable").all()


def test_padded_histograms_match_the_packing_grid():
    """Lattice bins (0.05 from 0.35) padded with empty bins to multiples of 0.1 keep
    their normalization and align with a packing histogram on 0.1 bins from 0."""
    rng = np.random.default_rng(0)
    edges = np.round(np.arange(0.35, 2.0001, 0.05), 10)
    x = rng.uniform(0.36, 1.99, 4000)
    P, _ = np.histogram(x, edges, density=True)
    net = pd.DataFrame({"n": 3, "bin_left": edges[:-1], "bin_right": edges[1:], "P": P,
                        "P_err": 0.01})
    padded = compare.pad_histograms(net, "n")
    w = padded["bin_right"] - padded["bin_left"]
    assert np.isclose((padded["P"] * w).sum(), 1.0)
    assert np.isclose(padded["bin_left"].min(), 0.3) and np.isclose(padded["bin_right"].max(), 2.0)
    md_edges = np.round(np.arange(0.0, 2.2001, 0.1), 10)
    Q, _ = np.histogram(x, md_edges, density=True)
    md = pd.DataFrame({"Pi": 1.0, "bin_left": md_edges[:-1], "bin_right": md_edges[1:], "P": Q,
                       "P_err": 0.01})
    d = compare.histogram_distance(padded.drop(columns="n"), md.drop(columns="Pi"), align=True)
    assert d.loc[d.metric == "L1", "distance"].iloc[0] < 1e-12  # the same samples


def test_a_second_seed_set_writes_its_tables_and_claims(tmp_path):
    # a second seed set (seedset1_<name> tables with the columns of <name>, claims.csv with
    # seed_sets, seed_spread and verdicts_by_set), on tiny sizes
    import dataclasses

    from gnet import schema

    preset = dataclasses.replace(paper.PRESETS["tiny"], name="tiny2", seed_sets=2)
    paper.run(tmp_path / "p", preset, parts=["elastic", "qmodel"], progress=False)
    tables = tmp_path / "p" / "tables"
    for name in ("elastic_histogram_F", "elastic_summary", "qmodel_summary"):
        a = pd.read_csv(tables / f"{name}.csv")
        b = pd.read_csv(tables / f"seedset1_{name}.csv")
        schema.check_columns(f"paper/tables/{name}.csv", b.columns)
        assert list(a.columns) == list(b.columns)
        assert not a.equals(b)  # an independent set, not a copy
    c = pd.read_csv(tmp_path / "p" / "claims.csv")
    schema.check_columns("paper/claims.csv", c.columns)
    res = c[c["table"] == "result"]
    assert (c["seed_sets"] == 2).all()
    per = res["verdicts_by_set"].str.split(", ")
    assert (per.str.len() == 2).all()
    assert all(set(p) <= set(claims.VERDICTS) for p in per)
    differ = per.map(lambda p: len(set(p)) > 1)
    assert (res.loc[differ, "verdict"] == "inconclusive").all()
    # a value row quotes the larger of its within-run sigma and the spread over the sets
    v = res[(res["kind"] == "value") & res["seed_spread"].notna()]
    assert not v.empty and (v["gnet_err"] >= v["seed_spread"] - 1e-15).all()


def test_a_seed_set_count_below_one_is_refused(tmp_path):
    import dataclasses

    preset = dataclasses.replace(paper.PRESETS["tiny"], seed_sets=0)
    with pytest.raises(ValueError, match="seed_sets must be an integer >= 1"):
        paper.run(tmp_path / "p", preset, progress=False)
    assert not (tmp_path / "p").exists()


def test_verdicts_survive_seeds(tmp_path):
    """The rule of issue 22 on a reduced preset: the lattice parts of tiny with the quick
    preset's 4 seed sets, for 4 root seeds no other test uses; no row agrees for one root
    and disagrees for another."""
    import dataclasses

    preset = dataclasses.replace(paper.PRESETS["tiny"], name="tiny4",
                                 seed_sets=2)
    by_seed = {}
    for seed in (9001, 9002, 9003, 9004):
        r = paper.run(tmp_path / f"s{seed}", preset, seed=seed,
                      parts=["elastic", "qmodel", "crossover"], progress=False)
        c = r["claims"]
        by_seed[seed] = c[c["table"] != "input"].set_index("id")["verdict"]
    v = pd.DataFrame(by_seed)
    flips = v[(v == "agrees").any(axis=1) & (v == "disagrees").any(axis=1)]
    assert flips.empty, flips.to_string()
    assert (v != "not comparable").any(axis=1).sum() >= 20  # the test has rows to judge


def test_a_dead_worker_names_the_part_and_the_command_that_resumes(tmp_path, monkeypatch,
                                                                   capsys):
    """A worker that dies inside a part (gnet.ensemble.WorkerDied, tested with a real
    SIGKILL in tests/test_ensemble.py) ends the command with one error line naming the
    part, the run, the realization, and the same command to resume; in library use it
    names the call."""
    from gnet.ensemble import WorkerDied

    def dies(ctx):
        raise WorkerDied("elastic uniform-k 8x40: a worker process died and the run of 4 "
                         "realizations stopped: worker 1, computing realization 2, was "
                         "killed by SIGKILL")

    monkeypatch.setitem(paper.PART_FUNCTIONS, "elastic", dies)
    out = tmp_path / "run"
    args = ["paper", "--preset", "tiny", "--out", str(out), "--no-progress"]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.startswith("gnet paper: error: part elastic: elastic uniform-k 8x40: a worker "
                          "process died")
    assert "computing realization 2, was killed by SIGKILL" in err
    assert err.rstrip().endswith(f"rerun gnet {' '.join(args)} to resume)")
    with pytest.raises(WorkerDied, match="part elastic: .* call gnet.paper.run again"):
        paper.run(out, "tiny", progress=False)


@pytest.mark.parametrize("size, shown", [(["--quick"], "--quick"), (["--full"], "--full"),
                                         (["--preset", "tiny"], "--preset tiny")])
def test_final_line_names_the_preset_as_typed(tmp_path, capsys, monkeypatch, size, shown):
    def fake_run(out, preset, **kw):
        return {"claims": [], "resumed": [], "report": f"{out}/report.md"}

    monkeypatch.setattr(paper, "run", fake_run)
    monkeypatch.setattr(paper, "verdict_counts", lambda claims: {})
    monkeypatch.setattr(paper, "counts_text", lambda counts: "0 results")
    assert main(["paper", *size, "--seed", "2", "--out", str(tmp_path / "o")]) == 0
    assert capsys.readouterr().out.startswith(f"gnet paper {shown} --seed 2: ")

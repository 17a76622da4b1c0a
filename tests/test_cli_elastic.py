"""``gnet elastic`` end to end: tables and figures, --dist all, identical tables with 1 and
2 workers, resume, validation of every option."""

import json

import numpy as np
import pandas as pd
import pytest

from gnet import ensemble
from gnet.analysis.tables import TABLES
from gnet.cli import main
from gnet.elastic import cache_key, elastic_seed

SMALL = ["--lx", "8", "--ly", "30", "--realizations", "3", "--no-progress"]


def _run(tmp_path, name, *extra):
    out = tmp_path / name
    assert main(["elastic", *SMALL, "--out", str(out), *extra]) == 0
    return out


def _tables(out):
    return {n: pd.read_csv(out / f"{n}.csv") for n in TABLES}


def test_all_distributions_tables_and_figures(tmp_path, capsys):
    out = _run(tmp_path, "all")
    for name in TABLES:
        assert (out / f"{name}.csv").is_file()
    for fig in ("P_F.png", "C_F.png", "P_q.png", "C_q.png"):
        assert (out / fig).stat().st_size > 1000
    t = _tables(out)
    dists = ["uniform-k", "uniform-kinv", "gaussian-k", "gaussian-kinv"]
    for name in TABLES:
        assert list(pd.unique(t[name]["dist"])) == dists, name
    h = t["histogram_F"]
    norm = ((h.bin_right - h.bin_left) * h.P).groupby([h.dist, h.group]).sum()
    np.testing.assert_allclose(norm, 1.0, rtol=1e-12)
    c = t["correlation_F"]
    np.testing.assert_allclose(c[(c.k == 0) & (c.j == 0)].C, 1.0)
    np.testing.assert_allclose(c.groupby(["dist", "group", "k"]).C.sum(), 0.0, atol=1e-12)
    assert len(t["summary"]) == 4 * 3
    run = json.loads((out / "run.json").read_text())
    assert run["lx"] == 8 and run["ly"] == 30 and run["dists"] == dists
    assert run["reused_realizations"] == dict.fromkeys(dists, 0)
    assert "C_0(1)" in capsys.readouterr().out


def test_one_distribution_is_its_part_of_all(tmp_path):
    both = _tables(_run(tmp_path, "all", "--no-figures"))
    one = _tables(_run(tmp_path, "one", "--no-figures", "--dist", "gaussian-kinv"))
    for name in ("histogram_q", "correlation_F", "summary"):
        part = both[name][both[name].dist == "gaussian-kinv"].reset_index(drop=True)
        pd.testing.assert_frame_equal(part, one[name])


def test_same_seed_same_tables_with_one_and_two_workers(tmp_path):
    a = _run(tmp_path, "w1", "--no-figures", "--dist", "uniform-k", "--realizations", "4")
    b = _run(tmp_path, "w2", "--no-figures", "--dist", "uniform-k", "--realizations", "4",
             "--workers", "2")
    for name in TABLES:
        assert (a / f"{name}.csv").read_bytes() == (b / f"{name}.csv").read_bytes(), name
    c = _run(tmp_path, "s1", "--no-figures", "--dist", "uniform-k", "--realizations", "4",
             "--seed", "1")
    assert (a / "summary.csv").read_bytes() != (c / "summary.csv").read_bytes()


def test_rerun_resumes_from_saved_realizations(tmp_path):
    out = _run(tmp_path, "r", "--no-figures", "--dist", "uniform-kinv")
    first = (out / "correlation_q.csv").read_bytes()
    key, seed = cache_key(8, 30, "uniform-kinv"), elastic_seed(0, "uniform-kinv")
    assert ensemble.saved(out, key, seed, 3) == [0, 1, 2]
    (ensemble.cache_dir(out, key, seed) / "000001.npz").unlink()  # as if killed before it
    _run(tmp_path, "r", "--no-figures", "--dist", "uniform-kinv")
    run = json.loads((out / "run.json").read_text())
    assert run["reused_realizations"] == {"uniform-kinv": 2}
    assert (out / "correlation_q.csv").read_bytes() == first
    _run(tmp_path, "r", "--no-figures", "--dist", "uniform-kinv", "--realizations", "5")
    run = json.loads((out / "run.json").read_text())
    assert run["reused_realizations"] == {"uniform-kinv": 3}
    assert pd.read_csv(out / "summary.csv").shape[0] == 5


@pytest.mark.parametrize("argv, message", [
    (["--lx", "0"], "argument --lx: expected an integer >= 4, got 0"),
    (["--lx", "abc"], "argument --lx: expected an integer, got 'abc'"),
    (["--ly", "-5"], "argument --ly: expected an integer >= 10, got -5"),
    (["--realizations", "0"], "argument --realizations: expected an integer >= 1"),
    (["--dist", "uniform"], "argument --dist: invalid choice: 'uniform'"),
    (["--seed", "-1"], "argument --seed: expected an integer >= 0, got -1"),
    (["--workers", "0"], "argument --workers: expected an integer >= 1"),
    (["--bogus"], "unrecognized arguments: --bogus"),
    (["--scheduler", " "], "argument --scheduler: empty address"),
    (["--lx", "2.5e0"], "argument --lx: expected an integer, got '2.5e0'"),
])
def test_bad_options_exit_with_a_clear_message(tmp_path, capsys, argv, message):
    with pytest.raises(SystemExit) as exc:
        main(["elastic", "--out", str(tmp_path / "x"), *argv])
    assert exc.value.code == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "x").exists()


def test_errors_found_after_parsing_are_clean(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("not a folder")
    assert main(["elastic", *SMALL, "--out", str(f)]) == 2
    assert "exists and is not a folder" in capsys.readouterr().err
    assert main(["elastic", *SMALL, "--k-max", "7", "--out", str(tmp_path / "k")]) == 2
    assert "--k-max: 7 is too large for --ly 30" in capsys.readouterr().err
    assert not (tmp_path / "k").exists()  # refused before anything was computed


def test_help_explains_every_option(capsys):
    with pytest.raises(SystemExit):
        main(["elastic", "--help"])
    text = capsys.readouterr().out
    for opt in ("--lx", "--ly", "--dist", "--realizations", "--seed", "--workers",
                "--scheduler", "--k-max", "--no-figures", "--no-progress", "--out"):
        assert opt in text
    assert "uniform-kinv" in text and "default 16" in text


def test_figure_functions_validate_their_tables():
    from gnet import qmodel
    from gnet.plots import lattice as plots

    with pytest.raises(ValueError, match="missing column"):
        plots.plot_P_F(pd.DataFrame({"group": ["bulk"], "center": [1.0]}))
    corr = pd.DataFrame({"group": "top", "k": [0, 0], "j": [0, 1], "C": [1.0, -1.0],
                         "C_err": [0.0, 0.1]})
    with pytest.raises(ValueError, match="group: 'bulk' is not in the table"):
        plots.plot_correlation(corr, group="bulk")
    fig = plots.plot_correlation(corr)  # the only group is used
    assert fig.axes[0].get_title() == "layers top: along a row"
    with pytest.raises(ValueError, match="expected a DataFrame"):
        plots.plot_P_q([1, 2])
    np.testing.assert_allclose(qmodel.density([0.0, 0.5]), [0.0, 2 * np.exp(-1.0)])

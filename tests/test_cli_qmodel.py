"""The ``gnet qmodel`` and ``gnet crossover`` commands: tables, figures, resume, bad options."""

import json

import numpy as np
import pandas as pd
import pytest

from gnet.cli import main


def _pkls(out):
    return sorted(p.name for p in out.glob("realizations/*/*.npz"))


def test_qmodel_command_writes_tables_and_resumes(tmp_path):
    out = tmp_path / "qm"
    argv = ["qmodel", "--lx", "8", "--ly", "50", "--realizations", "3", "--seed", "1",
            "--out", str(out), "--no-progress"]
    assert main(argv) == 0
    for name in ("histogram_F", "histogram_q", "correlation_F", "correlation_q", "fits",
                 "summary", "compare_qmodel", "compare_qmodel_summary"):
        assert (out / f"{name}.csv").is_file(), name
    assert (out / "distributions_bottom.png").stat().st_size > 0
    comp = pd.read_csv(out / "compare_qmodel.csv")
    assert {"P_qmodel", "z"} <= set(comp.columns)
    # the exact bin average of 4F e^{-2F} integrates to ~1 over the bins
    g = comp[comp.group == "bulk"]
    assert (g.P_qmodel * (g.bin_right - g.bin_left)).sum() == pytest.approx(1.0, abs=0.02)
    summary = pd.read_csv(out / "summary.csv")
    np.testing.assert_allclose(summary.mean_F, 1.0)
    np.testing.assert_allclose(summary.delta_S_N, 0.0, atol=1e-28)
    first = pd.read_csv(out / "histogram_F.csv")
    assert len(_pkls(out)) == 3
    # a rerun with one more realization computes only the new one and keeps the rest
    assert main(argv[:6] + ["4"] + argv[7:]) == 0
    assert len(_pkls(out)) == 4
    assert main(argv) == 0
    pd.testing.assert_frame_equal(pd.read_csv(out / "histogram_F.csv"), first)


def test_qmodel_huge_gaussian_width_finishes(tmp_path):
    # a normal proposal would accept ~4e-7 of its draws here: the sampler must switch
    out = tmp_path / "wide"
    argv = ["qmodel", "--lx", "8", "--ly", "20", "--realizations", "2", "--dist",
            "gaussian", "--q-width", "1e6", "--out", str(out), "--no-progress", "--no-figures"]
    assert main(argv) == 0
    assert len(_pkls(out)) == 2
    h = pd.read_csv(out / "histogram_q.csv")
    assert h.bin_left.min() >= 0 and h.bin_right.max() <= 1


def test_crossover_command(tmp_path):
    out = tmp_path / "cx"
    argv = ["crossover", "--lx", "8", "--ly", "40", "--iterations", "12", "--realizations", "3",
            "--hist-iterations", "0,1,10", "--out", str(out), "--no-progress"]
    assert main(argv) == 0
    cx = pd.read_csv(out / "crossover.csv")
    assert list(cx.n) == list(range(13))
    assert list(cx.columns) == ["n", "dS_N", "dS_N_err", "df_max", "df_rms", "q_dev_max",
                                "clipped"]
    cv = pd.read_csv(out / "correlation_values.csv")
    assert not cv.duplicated(["n", "quantity", "group", "k", "j"]).any()
    assert len(cv) == 13 * 2 * 4 * 2  # n x (F, q) x (all, top, bulk, bottom) x (k, j)
    assert cx.dS_N.iloc[-1] < cx.dS_N.iloc[0] / 10
    h = pd.read_csv(out / "histogram_F.csv")
    assert sorted(set(h.n)) == [0, 1, 10]
    fits = pd.read_csv(out / "fits.csv")
    assert {"n_min", "n_max", "parameter", "value", "error"} <= set(fits.columns)
    assert (fits.parameter == "b").sum() >= 2
    for fig in ("distributions.png", "correlations.png", "strain_deviation.png"):
        assert (out / fig).stat().st_size > 0
    # another reading is another run: it does not reuse the cached realizations
    assert main(argv + ["--top", "unit"]) == 0
    assert len(_pkls(out)) == 6


@pytest.mark.parametrize(("argv", "match"), [
    (["crossover", "--iterations", "-1"], "argument --iterations: expected an integer >= 1"),
    (["crossover", "--hist-iterations", "0,a"],
     "argument --hist-iterations: expected comma-separated integers, got '0,a'"),
    (["crossover", "--hist-iterations", "0,-2"],
     "argument --hist-iterations: expected integers >= 0"),
    (["crossover", "--group", "middle"], "argument --group: invalid choice: 'middle'"),
    (["crossover", "--figure-group", "middle"],
     "argument --figure-group: invalid choice: 'middle'"),
    (["crossover", "--method", "lu"], "argument --method: invalid choice: 'lu'"),
    (["crossover", "--lx", "1"], "argument --lx: expected an integer >= 4, got 1"),
    (["crossover", "--ly", "4"], "argument --ly: expected an integer >= 10, got 4"),
    (["crossover", "--realizations", "0"], "argument --realizations: expected an integer >= 1"),
    (["crossover", "--scheduler", ""], "argument --scheduler: empty address"),
    (["qmodel", "--q-width", "-1"], "argument --q-width: expected a finite number > 0"),
    (["qmodel", "--dist", "gaussian", "--q-width", "inf"], "argument --q-width: expected a finite"),
    (["qmodel", "--dist", "gaussian", "--q-width", "nan"], "argument --q-width: expected a finite"),
    (["qmodel", "--ly", "1"], "argument --ly: expected an integer >= 10, got 1"),
    (["qmodel", "--ly", "6"], "argument --ly: expected an integer >= 10, got 6"),
    (["qmodel", "--realizations", "2.5e0"],
     "argument --realizations: expected an integer, got '2.5e0'"),
])
def test_bad_options_exit_before_computing(tmp_path, capsys, argv, match):
    with pytest.raises(SystemExit) as exc:
        main(argv + ["--out", str(tmp_path / "o"), "--no-progress"])
    assert exc.value.code == 2
    assert match in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize(("argv", "match"), [
    (["crossover", "--iterations", "3", "--hist-iterations", "0,50"],
     "--hist-iterations: [50] outside the iterations 0..3"),
    (["crossover", "--iterations", "3", "--elastic-n", "1", "--hist-iterations", "0,1"],
     "--hist-iterations: [0] outside the iterations 1..3"),
    (["qmodel", "--q-width", "0.2"], "--q-width: only meaningful with --dist gaussian"),
])
def test_inconsistent_options_fail_before_computing(tmp_path, capsys, argv, match):
    assert main(argv + ["--out", str(tmp_path / "o"), "--no-progress"]) == 2
    assert match in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_integral_floats_are_integers(tmp_path):
    from gnet.cli import build_parser

    args = build_parser().parse_args(["qmodel", "--realizations", "2e0", "--ly", "1e1",
                                      "--out", str(tmp_path)])
    assert (args.realizations, args.ly) == (2, 10)
    assert isinstance(args.realizations, int)


def test_crossover_default_hist_iterations_follow_iterations(tmp_path):
    out = tmp_path / "cx"
    assert main(["crossover", "--lx", "4", "--ly", "10", "--iterations", "10",
                 "--realizations", "1", "--out", str(out), "--no-progress",
                 "--no-figures"]) == 0
    assert sorted(set(pd.read_csv(out / "histogram_F.csv").n)) == [0, 1, 10]


def test_out_is_a_file(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("x")
    assert main(["qmodel", "--out", str(f), "--no-progress"]) == 2
    assert "exists and is not a folder" in capsys.readouterr().err


def test_save_figure_is_atomic_and_closes(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.figure import Figure

    from gnet.plots import save_figure

    fig, ax = plt.subplots()
    ax.plot([0, 1], [1, 0])
    assert save_figure(fig, tmp_path / "a.png", close=False) == tmp_path / "a.png"
    assert plt.fignum_exists(fig.number)
    save_figure(fig, tmp_path / "a.pdf")
    assert not plt.fignum_exists(fig.number)
    assert (tmp_path / "a.pdf").read_bytes().startswith(b"%PDF")
    # a failing write leaves neither the file nor a temporary behind
    with pytest.raises(ValueError, match="Format 'nope' is not supported"):
        save_figure(Figure(), tmp_path / "b.nope")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.pdf", "a.png"]


def test_q_dist_option_is_a_deprecated_name_of_dist(tmp_path):
    common = ["--lx", "8", "--ly", "20", "--realizations", "2", "--q-width", "0.3",
              "--no-progress", "--no-figures", "--workers", "1"]
    assert main(["qmodel", "--dist", "gaussian", *common, "--out", str(tmp_path / "a")]) == 0
    with pytest.warns(DeprecationWarning, match="--q-dist is deprecated; use --dist"):
        assert main(["qmodel", "--q-dist", "gaussian", *common,
                     "--out", str(tmp_path / "b")]) == 0
    for name in ("histogram_F.csv", "summary.csv"):
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes()
    a, b = (json.loads((tmp_path / k / "run.json").read_text()) for k in "ab")
    for run in (a, b):  # the command line and --out differ, nothing else
        del run["argv"], run["options"]["out"]
    assert a == b

"""``gnet md`` end to end on a tiny system."""

import pandas as pd
import pytest

from gnet.cli import main


def test_gnet_md_writes_stages_packings_and_figures(tmp_path, capsys):
    out = tmp_path / "run"
    args = ["md", "--n", "16", "--stages", "1,2", "--pi0", "6e-4", "--out", str(out),
            "--no-progress"]
    assert main(args) == 0
    table = pd.read_csv(out / "stages.csv")
    assert list(table["pressure_ratio"]) == [1.0, 2.0]
    for col in ("pressure", "steps", "time", "delta_R", "contacts", "Z", "force_residual",
                "wall_residual", "met"):
        assert col in table
    for stage in ("stage00_x1", "stage01_x2"):
        assert (out / stage / "network.png").stat().st_size > 1000
        assert (out / stage / "meta.json").is_file()
    assert "delta_R" in capsys.readouterr().out
    assert main(args) == 0  # resumes: everything already there


def test_gnet_md_ensemble_runs_independent_packings(tmp_path):
    out = tmp_path / "ens"
    assert main(["md", "--n", "16", "--stages", "1", "--pi0", "6e-4", "--out", str(out),
                 "--ensemble", "2", "--no-progress", "--no-figures"]) == 0
    table = pd.read_csv(out / "ensemble_stages.csv")
    assert sorted(table["realization"]) == [0, 1]
    assert (out / "realization001" / "stage00_x1" / "particles.csv").is_file()


def test_gnet_md_bad_options_give_clean_errors(tmp_path, capsys):
    assert main(["md", "--n", "15", "--out", str(tmp_path)]) == 2
    assert "perfect square" in capsys.readouterr().err
    assert main(["md", "--n", "16", "--stages", "1,x", "--out", str(tmp_path)]) == 2
    assert "--stages: expected 'default' or numbers" in capsys.readouterr().err
    assert main(["md", "--n", "16", "--pi0", "-3", "--out", str(tmp_path)]) == 2
    assert "--pi0" in capsys.readouterr().err
    assert main(["md", "--n", "16", "--mu", "-1", "--pi0", "1e-3", "--out", str(tmp_path)]) == 2
    assert "mu: expected a finite number >= 0" in capsys.readouterr().err


def test_integer_options_accept_integral_floats(tmp_path, capsys):
    # the help writes 2e6; the parser takes it (and rejects a fraction)
    from gnet.cli import build_parser

    parser = build_parser()
    args = parser.parse_args(["md", "--max-steps", "2e6", "--n", "1.024e3", "--out", str(tmp_path)])
    assert (args.max_steps, args.n) == (2_000_000, 1024)
    assert isinstance(args.max_steps, int)
    for opt in ("--max-steps", "--n", "--seed", "--ensemble", "--workers"):
        with pytest.raises(SystemExit) as exc:
            parser.parse_args(["md", opt, "2.5e0", "--out", str(tmp_path)])
        assert exc.value.code == 2
        assert f"argument {opt}: expected an integer, got '2.5e0'" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        parser.parse_args(["md", "--max-steps", "0", "--out", str(tmp_path)])
    assert "argument --max-steps: expected an integer >= 1, got 0" in capsys.readouterr().err



def test_gnet_md_pi0_stage_reaches_compress_and_is_recorded(tmp_path, capsys):
    import json

    out = tmp_path / "old"
    assert main(["md", "--n", "16", "--stages", "1", "--pi0", "6e-4", "--pi0-stage", "initial",
                 "--out", str(out), "--no-progress", "--no-figures"]) == 0
    assert json.loads((out / "run.json").read_text())["pi0_stage"] == "initial"
    assert json.loads((out / "stage00_x1" / "meta.json").read_text())["from_search"] is False
    with pytest.raises(SystemExit) as exc:
        main(["md", "--n", "16", "--pi0-stage", "first", "--out", str(tmp_path / "x")])
    assert exc.value.code == 2
    assert "--pi0-stage: invalid choice: 'first'" in capsys.readouterr().err

"""No write leaves ``--out``: a directory symlink planted inside an output folder
(``tables/``, ``realizations/<id>/``, ``stageKK_xR/``, ``variants/``) is not written
through; the run is refused with a message naming the link and the command that removes
it, and that command works as printed. One test per kind of writer: the shared guard
(:func:`gnet._files.check_inside`), the ensembles (``gnet elastic``), the MD stages
(:func:`gnet.md.compress`), ``gnet paper``; ``gnet study`` in tests/test_study.py."""

import shlex
import subprocess

import numpy as np
import pandas as pd
import pytest

from gnet import ensemble, paper
from gnet._files import OutsideOutError, folder_lock, write_text
from gnet.cli import main


def _plant(link, target):
    target.mkdir(parents=True, exist_ok=True)
    link.parent.mkdir(parents=True, exist_ok=True)
    link.symlink_to(target, target_is_directory=True)


def _hint(message: str) -> str:
    return message.split("remove the link (")[1].split(") and rerun")[0]


def test_guard_refuses_a_link_out_and_allows_one_inside(tmp_path):
    out, elsewhere = tmp_path / "out", tmp_path / "elsewhere"
    _plant(out / "tables", elsewhere)
    _plant(out / "alias", out / "real")  # a link that stays inside the folder is fine
    (elsewhere / "kept.csv").write_text("theirs")
    (out / "file.csv").symlink_to(elsewhere / "kept.csv")  # a file link: replaced
    with folder_lock(out):
        with pytest.raises(OutsideOutError) as err:
            write_text(out / "tables" / "P_F.csv", "x")
        with pytest.raises(OutsideOutError):  # nor a folder made through it
            write_text(out / "tables" / "sub" / "P_F.csv", "x")
        write_text(out / "alias" / "a.csv", "inside")
        write_text(out / "file.csv", "ours")
    msg = str(err.value)
    assert msg.startswith(f"out: {out / 'tables'} is a symbolic link to {elsewhere}, "
                          f"outside the output folder {out}")
    assert sorted(p.name for p in elsewhere.iterdir()) == ["kept.csv"]
    assert (elsewhere / "kept.csv").read_text() == "theirs"
    assert (out / "real" / "a.csv").read_text() == "inside"
    assert not (out / "file.csv").is_symlink() and (out / "file.csv").read_text() == "ours"
    # the printed command removes the link; then the write lands inside
    subprocess.run(_hint(msg), shell=True, check=True)
    with folder_lock(out):
        write_text(out / "tables" / "P_F.csv", "x")
    assert (out / "tables" / "P_F.csv").is_file() and not (out / "tables").is_symlink()
    # a library call with no output folder held is not checked
    write_text(out / "alias" / "b.csv", "free")


def test_ensemble_realizations_link_is_not_written_through(tmp_path, capsys):
    from gnet.elastic import cache_key, elastic_seed

    out, elsewhere = tmp_path / "out", tmp_path / "elsewhere"
    folder = ensemble.cache_dir(out, cache_key(8, 30, "uniform-k"),
                                elastic_seed(0, "uniform-k"))
    _plant(folder, elsewhere)
    args = ["elastic", "--lx", "8", "--ly", "30", "--realizations", "2", "--dist",
            "uniform-k", "--no-figures", "--no-progress", "--out", str(out)]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert f"{folder} is a symbolic link to {elsewhere}" in err and "rm " in err
    assert not list(elsewhere.iterdir())
    assert main(args) == 2  # refused every time, never written through
    assert not list(elsewhere.iterdir())


def test_md_stage_link_is_not_written_through(tmp_path):
    from gnet.md import compress

    out, elsewhere = tmp_path / "md", tmp_path / "elsewhere"
    _plant(out / "stage00_x1", elsewhere)
    with pytest.raises(OutsideOutError, match="stage00_x1 is a symbolic link to"):
        compress(16, seed=3, stages=[1], pi0=6e-4, progress=False, out=out)
    assert not list(elsewhere.iterdir())
    subprocess.run(["rm", str(out / "stage00_x1")], check=True)
    compress(16, seed=3, stages=[1], pi0=6e-4, progress=False, out=out)
    assert (out / "stage00_x1" / "meta.json").is_file()


def test_paper_tables_link_is_not_written_through(tmp_path, monkeypatch):
    def small_part(ctx):
        from gnet.schema import TABLES

        cols = TABLES["paper/tables/elastic_histogram_F.csv"].columns
        return {"elastic_histogram_F": pd.DataFrame(
            {c.name: ["a"] * 5 if c.dtype == "str" else np.linspace(0, 1, 5) for c in cols})}

    monkeypatch.setitem(paper.PART_FUNCTIONS, "elastic", small_part)
    out, elsewhere = tmp_path / "p", tmp_path / "elsewhere"
    _plant(out / "tables", elsewhere)
    with pytest.raises(OutsideOutError, match=r"tables is a symbolic link to .*"
                                              + shlex.quote(str(out / "tables"))):
        paper.run(out, "tiny", progress=False, parts=["elastic"])
    assert not list(elsewhere.iterdir())

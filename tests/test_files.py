"""Atomic writes: whole files or none, the usual file mode, clear errors for bad paths."""

import os
import stat

import pandas as pd
import pytest

from gnet import _files
from gnet.cli import main


def test_atomic_write_leaves_nothing_on_failure(tmp_path):
    target = tmp_path / "table.csv"
    target.write_text("old")
    with pytest.raises(RuntimeError), _files.atomic_path(target) as tmp:
        tmp.write_text("half")
        raise RuntimeError("interrupted")
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["table.csv"]


def test_files_get_the_mode_of_a_plain_open(tmp_path):
    _files.write_frame(pd.DataFrame({"a": [1]}), tmp_path / "a.csv")
    plain = tmp_path / "plain"
    plain.write_text("")
    mode = stat.S_IMODE(os.stat(tmp_path / "a.csv").st_mode)
    assert mode == stat.S_IMODE(os.stat(plain).st_mode)


def test_bad_paths_are_clear_errors(tmp_path):
    afile = tmp_path / "afile"
    afile.write_text("x")
    with pytest.raises(ValueError, match="cannot create the folder .*afile/sub"):
        _files.ensure_out_dir(afile / "sub")
    with pytest.raises(ValueError, match="is a folder; give a file path"):
        _files.write_text(tmp_path, "x")


def test_cli_reports_an_out_under_a_file(tmp_path, capsys):
    afile = tmp_path / "afile"
    afile.write_text("x")
    code = main(["elastic", "--lx", "4", "--ly", "20", "--realizations", "1", "--no-progress",
                 "--out", str(afile / "sub")])
    assert code == 2
    assert "gnet elastic: error: --out: cannot create the folder" in capsys.readouterr().err


def test_read_run_json(tmp_path):
    """A run record is a JSON object: none → None; broken or not an object → a message."""
    from gnet._files import read_run_json

    assert read_run_json(tmp_path / "run.json") is None
    (tmp_path / "run.json").write_text('{"preset": {"name": "quick"}}')
    assert read_run_json(tmp_path / "run.json") == {"preset": {"name": "quick"}}
    for bad in ("{not json", "[1, 2]"):
        (tmp_path / "run.json").write_text(bad)
        with pytest.raises(ValueError, match=r"run.json' is not valid JSON; delete it or use "
                                             r"another --out folder"):
            read_run_json(tmp_path / "run.json")


def test_folder_lock_removes_only_an_empty_folder_it_created(tmp_path):
    from gnet._files import LOCK_NAME, folder_lock

    with pytest.raises(ValueError, match="refused"), folder_lock(tmp_path / "new"):
        raise ValueError("refused on its arguments")
    assert not (tmp_path / "new").exists()
    with folder_lock(tmp_path / "kept") as out:
        (out / "table.csv").write_text("a\n1\n")
    assert sorted(p.name for p in (tmp_path / "kept").iterdir()) == [LOCK_NAME, "table.csv"]
    (tmp_path / "mine").mkdir()
    with folder_lock(tmp_path / "mine"):
        pass
    assert (tmp_path / "mine").is_dir()  # the user's folder stays, even when empty

"""``--out`` of every command (gnet.cli._out): a folder of another command's or another
input's results, an input folder and an empty name are refused before anything is
written; every command leaves a ``run.json`` saying what it ran on; packings.csv gives
the scale factors back to the file's units (F_mean, axis_flip)."""

import hashlib
import json
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from gnet.cli import main

DATA = Path(__file__).resolve().parents[1] / "data"
P1 = DATA / "gnet" / "P1"
RUN_2D = DATA / "lammps_real" / "run_2d"
RUN_2D_OPTS = ["--wall-types", "2", "--local-columns", "i,j,fn,dx,dy,dist,tx,ty"]

#: The smallest command line of every command before --out (the check of --out comes
#: first, so none of them computes anything when it is refused).
COMMANDS = {
    "elastic": ["elastic", "--lx", "4", "--ly", "10", "--realizations", "1", "--no-progress",
                "--no-figures", "--dist", "uniform-k"],
    "qmodel": ["qmodel", "--lx", "4", "--ly", "10", "--realizations", "2", "--no-progress",
               "--no-figures"],
    "crossover": ["crossover", "--lx", "4", "--ly", "10", "--realizations", "1",
                  "--iterations", "1", "--no-progress", "--no-figures"],
    "md": ["md", "--n", "16", "--stages", "1", "--pi0", "6e-4", "--no-progress", "--no-figures"],
    "analyze": ["analyze", str(P1), "--no-figures"],
    "paper": ["paper", "--preset", "tiny", "--no-progress"],
    "study npi": ["study", "npi", "--preset", "_tiny", "--no-progress"],
}
#: A file only this command writes at the top of its --out.
OWN = {"elastic": None, "qmodel": "compare_qmodel.csv", "crossover": "crossover.csv",
       "md": "stages.csv", "analyze": "packings.csv", "paper": "report.md",
       "study npi": "npi.csv"}


def _snapshot(folder: Path) -> dict:
    return {p.relative_to(folder): p.read_bytes() for p in sorted(folder.rglob("*"))
            if p.is_file()}


def _sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


@pytest.mark.parametrize("writer,held", [(w, h) for h in ("elastic", "analyze", "paper")
                                         for w in COMMANDS if w != h])
def test_every_command_refuses_another_commands_folder(tmp_path, capsys, writer, held):
    # a folder whose run.json names another command: refused, nothing written, and the
    # message names the folder, what holds it and a folder that works
    out = tmp_path / "res"
    out.mkdir()
    (out / "run.json").write_text(json.dumps({"command": held}))
    (out / "summary.csv").write_text("x\n1\n")
    before = _snapshot(out)
    code = main([*COMMANDS[writer], "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2
    assert f"holds the results of gnet {held}" in err and str(out) in err
    assert f"--out {out}_{writer.replace(' ', '_')}" in err
    assert _snapshot(out) == before


@pytest.mark.parametrize("held", [h for h, f in OWN.items() if f])
def test_a_folder_without_run_json_is_known_by_its_tables(tmp_path, capsys, held):
    out = tmp_path / "old"
    out.mkdir()
    (out / OWN[held]).write_text("x\n1\n")
    writer = "analyze" if held != "analyze" else "qmodel"
    assert main([*COMMANDS[writer], "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert f"holds the results of gnet {held} ({OWN[held]} is one of its tables)" in err


def test_analyze_into_an_elastic_run_is_refused_and_leaves_it_whole(tmp_path, capsys):
    # the case, with a real gnet elastic run
    out = tmp_path / "el"
    assert main([*COMMANDS["elastic"], "--out", str(out)]) == 0
    before = _snapshot(out)
    assert main(["analyze", str(P1), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "holds the results of gnet elastic" in err
    assert _snapshot(out) == before
    # the folder the message suggests works as printed
    suggested = err.split("e.g. --out ")[1].split(",")[0]
    assert main(["analyze", str(P1), "--no-figures", "--out", suggested]) == 0


def test_analyze_refuses_the_folder_of_other_inputs_and_reruns_its_own(tmp_path, capsys):
    out = tmp_path / "a"
    assert main(["analyze", str(P1), "--no-figures", "--out", str(out)]) == 0
    assert main(["analyze", str(DATA / "gnet" / "P10"), "--no-figures", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "holds the analysis of other input(s)" in err and str(P1) in err
    assert main(["analyze", str(P1), "--no-figures", "--out", str(out)]) == 0  # a rerun


@pytest.mark.parametrize("where", ["same", "parent"])
def test_an_out_holding_an_input_is_refused(tmp_path, capsys, where):
    data = tmp_path / "data" / "P1"
    shutil.copytree(P1, data)
    before = _snapshot(tmp_path / "data")
    out = data if where == "same" else data.parent
    assert main(["analyze", str(data), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert f"holds the input {str(data)!r}" in err
    assert _snapshot(tmp_path / "data") == before  # particles.csv (theta, vx, ...) intact


def test_an_empty_out_is_refused(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    for name, argv in COMMANDS.items():
        assert main([*argv, "--out", ""]) == 2, name
        err = capsys.readouterr().err
        assert "--out: the folder name is empty" in err and "--out results/" in err
    assert list(tmp_path.iterdir()) == []


def test_analyze_run_json_records_inputs_options_and_snapshots(tmp_path):
    out = tmp_path / "run"
    assert main(["analyze", str(RUN_2D), "--frames", "0:5000", *RUN_2D_OPTS, "--no-figures",
                 "--no-progress", "--out", str(out)]) == 0
    run = json.loads((out / "run.json").read_text())
    assert run["command"] == "analyze" and run["status"] == "done"
    from gnet import __version__

    assert run["gnet"] == __version__
    files = {Path(f["path"]).name: f for f in run["inputs"]}
    for name in ("particles.dump", "contacts.local"):
        assert files[name]["sha256"] == _sha(RUN_2D / name)
        assert files[name]["bytes"] == (RUN_2D / name).stat().st_size
    assert run["options"]["wall_types"] == "2" and run["reader_options"]["wall_types"] == [2]
    assert run["analysis"]["friction"] == "auto"
    assert [(f["timestep"], f["status"]) for f in run["frames_read"]] == [
        (0, "no contacts"), (2500, "analysed"), (5000, "analysed")]
    (last,) = run["packings"]
    pk = pd.read_csv(out / "packings.csv")
    assert last["timestep"] == 5000 and last["F_mean"] == pk["F_mean"].iloc[-1]
    assert run["argv"][:3] == ["gnet", "analyze", str(RUN_2D)]


@pytest.mark.parametrize("name", ["elastic", "qmodel", "md"])
def test_every_command_writes_run_json(tmp_path, name):
    from gnet import __version__

    out = tmp_path / name
    assert main([*COMMANDS[name], "--out", str(out)]) == 0
    run = json.loads((out / "run.json").read_text())
    assert run["command"] == name and run["gnet"] == __version__
    if name != "md":  # gnet md's run.json is its stages' resume record (its arguments)
        assert run["options"]["out"] == str(out) and run["status"] == "done"
    else:
        assert run["n"] == 16


def _scaled_copy(dest: Path, factor: float) -> Path:
    shutil.copytree(P1, dest)
    c = pd.read_csv(dest / "contacts.csv")
    c["fn"] *= factor
    c.to_csv(dest / "contacts.csv", index=False)
    return dest


def test_F_mean_is_the_force_unit_and_F_does_not_depend_on_it(tmp_path):
    # forces written in another unit (x 1000): F is the same, F_mean carries the unit
    outs = []
    for k, factor in enumerate((1.0, 1000.0)):
        src = _scaled_copy(tmp_path / f"P{k}", factor)
        outs.append(tmp_path / f"out{k}")
        assert main(["analyze", str(src), "--no-figures", "--out", str(outs[-1])]) == 0
    one, big = (pd.read_csv(o / "packings.csv") for o in outs)
    np.testing.assert_allclose(big["F_mean"], 1000.0 * one["F_mean"], rtol=1e-12)
    a, b = (pd.read_csv(o / "particles.csv") for o in outs)
    np.testing.assert_allclose(a["F"], b["F"], rtol=1e-12)
    # F × F_mean is the force from above in the file's units: its mean over the
    # load-bearing discs is F_mean itself
    load = a[~a["rattler"]]
    assert float((load["F"] * one["F_mean"].iloc[0]).mean()) == pytest.approx(
        one["F_mean"].iloc[0], rel=1e-12)
    assert one["axis_flip"].iloc[0] == "none"  # gnet's own format: y already points down


def test_axis_flip_says_how_y_relates_to_the_file(tmp_path):
    out = tmp_path / "lmp"
    assert main(["analyze", str(RUN_2D), *RUN_2D_OPTS, "--no-figures", "--out", str(out)]) == 0
    assert pd.read_csv(out / "packings.csv")["axis_flip"].iloc[0] == "y = -y_file"
    parts = pd.read_csv(out / "particles.csv").set_index("id")
    lines = (RUN_2D / "particles.dump").read_text().splitlines()
    head = max(k for k, line in enumerate(lines) if line.startswith("ITEM: ATOMS"))
    cols = lines[head].split()[2:]
    rows = pd.DataFrame([r.split() for r in lines[head + 1:]], columns=cols).astype(float)
    dump = rows.set_index(rows["id"].astype(int))
    np.testing.assert_allclose(parts["y"], -dump.loc[parts.index, "y"], rtol=0, atol=1e-9)
    np.testing.assert_allclose(parts["x"], dump.loc[parts.index, "x"] % 15.0, atol=1e-9)


def test_a_refused_input_leaves_no_folder_claiming_it(tmp_path, capsys):
    # the reader refuses the file after the lock is taken: no run.json (and no folder)
    # stays behind to refuse the next, correct, input
    out = tmp_path / "o"
    argv = ["analyze", str(DATA / "lammps_real" / "particle_walls"), "--no-figures"]
    assert main([*argv, "--out", str(out)]) == 2
    assert "--local-columns" in capsys.readouterr().err and not out.exists()
    assert main(["analyze", str(P1), "--no-figures", "--out", str(out)]) == 0


#: The first analysis of the lock test: ``gnet analyze`` whose reader is a slow input (it
#: says it started, then waits for the file ``release`` before reading): ``target`` is
#: the reader replaced (module:function), the rest of argv the input and its options.
SLOW_ANALYZE = """
import importlib, sys, time
from pathlib import Path
from gnet.cli import main

out, started, release, target, *given = sys.argv[1:]
module, name = target.split(":")
module = importlib.import_module(module)
real = getattr(module, name)

def slow(*args, **kwargs):
    Path(started).write_text("reading")
    while not Path(release).exists():
        time.sleep(0.05)
    return real(*args, **kwargs)

setattr(module, name, slow)
sys.exit(main(["analyze", *given, "--no-figures", "--no-progress", "--out", out]))
"""

RUN_2D_FRAMES = [str(RUN_2D), "--frames", "0:10000", *RUN_2D_OPTS]


@pytest.mark.parametrize("target, given", [
    ("gnet.io:read_packing", [str(P1)]),          # one packing
    ("gnet.runs:read_spec", RUN_2D_FRAMES),       # a run of frames
], ids=["packing", "run"])
def test_analyze_takes_the_lock_before_it_reads_its_input(tmp_path, target, given):
    """Two analyses into one folder: the second is refused at once while the first is still
    reading its (slow) input, and the first then writes its tables. Before, the lock was
    taken after the reading: the second read, analysed and wrote the folder (exit 0)."""
    import os
    import subprocess
    import sys
    import time

    from gnet._files import LOCK_NAME

    env = {**os.environ, "PYTHONPATH": str(DATA.parent)}
    out, started, release = tmp_path / "out", tmp_path / "started", tmp_path / "release"
    script = tmp_path / "slow.py"
    script.write_text(SLOW_ANALYZE)
    first = subprocess.Popen([sys.executable, str(script), str(out), str(started),
                              str(release), target, *given], env=env, stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 300
        while not started.exists() and first.poll() is None and time.monotonic() < deadline:
            time.sleep(0.05)
        assert started.exists(), first.communicate()
        t0 = time.monotonic()
        second = subprocess.run([sys.executable, "-m", "gnet", "analyze", *given,
                                 "--no-figures", "--no-progress", "--out", str(out)],
                                env=env, capture_output=True, text=True, timeout=300)
        took = time.monotonic() - t0
        assert first.poll() is None and not release.exists()  # the first is still reading
        assert second.returncode == 2, second.stderr
        assert (f"another gnet run is writing to {out} (lock file "
                f"{out.resolve() / LOCK_NAME}); wait for it or choose another --out"
                in second.stderr), second.stderr
        assert not (out / "packings.csv").exists()  # the refused run wrote nothing
        print(f"second analysis refused in {took:.2f} s")
        release.write_text("go")
        _, err = first.communicate(timeout=300)
    finally:
        if first.poll() is None:
            first.kill()
    assert first.returncode == 0, err
    assert (out / "packings.csv").is_file()
    # the same tables as an analysis alone
    alone = tmp_path / "alone"
    assert main(["analyze", *given, "--no-figures", "--no-progress", "--out", str(alone)]) == 0
    assert (out / "packings.csv").read_bytes() == (alone / "packings.csv").read_bytes()

"""Safe resume: no code from a results folder, every saved record verified on
load (checksum and key), one writer per output folder, leftovers of killed writes
removed, and Ctrl-C answered with one line and exit code 130."""

import json
import logging
import os
import pickle
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from gnet import ensemble, paper, records
from gnet._files import LOCK_NAME, FolderBusyError, folder_lock

CALLS = []
ROOT = Path(__file__).resolve().parents[1]
ENV = {**os.environ, "PYTHONPATH": str(ROOT)}
# the tests send Ctrl-C to commands: they must start with SIGINT not ignored
pytestmark = pytest.mark.usefixtures("ctrl_c_raises")


def draw(ss, index):
    """A small task whose result has every kind of record leaf."""
    CALLS.append(index)
    rng = np.random.default_rng(ss)
    frame = pd.DataFrame({"n": [0, 1], "group": ["top", "all"], "x": rng.random(2)})
    return {"F": rng.random((3, 2)), "summary": {"mean": np.float64(rng.random()), "i": index},
            "scalars": frame, "fields": {0: (rng.random(2), None)}}


def _same(a, b):
    np.testing.assert_array_equal(a["F"], b["F"])
    assert a["summary"] == b["summary"] and type(a["summary"]["mean"]) is np.float64
    pd.testing.assert_frame_equal(a["scalars"], b["scalars"])
    np.testing.assert_array_equal(a["fields"][0][0], b["fields"][0][0])


class Payload:
    """A real (harmless) pickle payload: unpickling it writes a marker file."""

    def __init__(self, marker):
        self.marker = str(marker)

    def __reduce__(self):
        return (Path.write_text, (Path(self.marker), "code ran"))


KEY = {"what": "draw"}


def _run(out, n=3, **kw):
    CALLS.clear()
    return ensemble.run(draw, n, seed=4, out=out, key=KEY, progress=False, **kw)


def _warnings(caplog):
    return [r.getMessage() for r in caplog.records if r.levelno >= logging.WARNING]


def _ended_by_ctrl_c(proc, seconds=300):
    """stderr of ``proc`` once it ends after a Ctrl-C; a generous wait for a loaded
    machine, but a command still running then has lost the signal, and is killed."""
    try:
        return proc.communicate(timeout=seconds)[1]
    except subprocess.TimeoutExpired:
        proc.kill()
        err = proc.communicate()[1]
        pytest.fail(f"the Ctrl-C was lost: the command still ran {seconds} s after it\n{err}")


def test_record_round_trip_keeps_types_and_dtypes(tmp_path):
    value = draw(np.random.SeedSequence(1), 0)
    value["scalars"].attrs = {"groups": {"top": (0, 10)}}
    value["nullable"] = pd.DataFrame({"n": pd.array([1, None], dtype="Int64")}, index=[5, 7])
    records.write_record(tmp_path / "r.npz", value, {"a": 1})
    back = records.read_record(tmp_path / "r.npz", {"a": 1})
    _same(value, back)
    assert back["scalars"].attrs == {"groups": {"top": (0, 10)}}
    pd.testing.assert_frame_equal(back["nullable"], value["nullable"])
    assert back["fields"][0][1] is None and isinstance(back["fields"][0], tuple)
    with pytest.raises(ValueError, match=r"record\['x'\] is a object"):
        records.write_record(tmp_path / "bad.npz", {"x": object()}, {})
    with pytest.raises(ValueError, match="array of Python objects"):
        records.write_record(tmp_path / "bad.npz", np.array([{}], dtype=object), {})
    assert not (tmp_path / "bad.npz").exists()


def test_planted_pickle_is_not_executed_reported_and_recomputed(tmp_path, caplog):
    fresh = _run(tmp_path / "ref")
    # the payload is real: unpickling it does write its marker
    control = tmp_path / "control"
    pickle.loads(pickle.dumps(Payload(control)))
    assert control.read_text() == "code ran"
    out = tmp_path / "out"
    _run(out)
    folder = ensemble.cache_dir(out, KEY, 4)
    marker = tmp_path / "marker"
    blob = pickle.dumps(Payload(marker))
    (folder / "000001.npz").write_bytes(blob)  # where a record is read
    (folder / "000002.pkl").write_bytes(blob)  # where the old caches were
    with caplog.at_level(logging.WARNING):
        got = _run(out)
    assert not marker.exists()
    assert CALLS == [1]
    assert any("000001.npz" in w and "not a readable gnet record" in w for w in _warnings(caplog))
    for a, b in zip(got, fresh):
        _same(a, b)
    # an .npy holding an object array is refused too, unread
    np.save(folder / "x.npy", np.array([Payload(marker)], dtype=object), allow_pickle=True)
    os.replace(folder / "x.npy", folder / "000000.npz")
    with caplog.at_level(logging.WARNING):
        _run(out)
    assert CALLS == [0] and not marker.exists()


def test_changed_bytes_that_still_parse_are_detected(tmp_path, caplog):
    fresh = _run(tmp_path / "ref")
    out = tmp_path / "out"
    _run(out)
    path = ensemble.cache_dir(out, KEY, 4) / "000001.npz"
    with np.load(path) as z:
        members = {name: z[name].copy() for name in z.files}
    members["a0"][1, 1] = -12.1  # a valid npz with a valid manifest, other numbers
    with open(path, "wb") as fh:
        np.savez(fh, **members)
    with np.load(path) as z:  # the file still parses
        assert z["a0"][1, 1] == -12.1
    with caplog.at_level(logging.WARNING):
        got = _run(out)
    assert CALLS == [1]
    assert any("000001.npz" in w and "checksum mismatch" in w for w in _warnings(caplog))
    for a, b in zip(got, fresh):
        _same(a, b)
    # raw bytes flipped in the middle of a record: detected as well
    raw = bytearray(path.read_bytes())
    mid = len(raw) // 2
    raw[mid:mid + 64] = bytes(b ^ 0xFF for b in raw[mid:mid + 64])
    path.write_bytes(bytes(raw))
    _run(out)
    assert CALLS == [1]


def test_record_copied_over_another_is_detected(tmp_path, caplog):
    fresh = _run(tmp_path / "ref")
    out = tmp_path / "out"
    _run(out)
    folder = ensemble.cache_dir(out, KEY, 4)
    (folder / "000000.npz").write_bytes((folder / "000001.npz").read_bytes())
    with caplog.at_level(logging.WARNING):
        got = _run(out)
    assert CALLS == [0]
    assert any("000000.npz" in w and "made for another key" in w for w in _warnings(caplog))
    _same(got[0], fresh[0])
    # a record of another run (other seed) in this run's folder: also another key
    other = ensemble.cache_dir(out, KEY, 5)
    ensemble.run(draw, 1, seed=5, out=out, key=KEY, progress=False)
    (folder / "000002.npz").write_bytes((other / "000000.npz").read_bytes())
    _run(out)
    assert CALLS == [2]


def test_truncated_part_of_gnet_paper_is_recomputed(tmp_path, monkeypatch, caplog):
    calls = []

    def small_part(ctx):
        calls.append(1)
        from gnet.schema import TABLES  # the columns gnet paper may write under this name

        cols = TABLES["paper/tables/elastic_histogram_F.csv"].columns
        t = pd.DataFrame({c.name: ["a"] * 5 if c.dtype == "str" else np.linspace(0, 1, 5)
                          for c in cols})
        t.attrs = {"realizations": 3, "groups": {"bottom": (20, 30)}}
        return {"elastic_histogram_F": t}

    monkeypatch.setitem(paper.PART_FUNCTIONS, "elastic", small_part)
    out = tmp_path / "p"
    first = paper.run(out, "tiny", progress=False, parts=["elastic"])
    part = out / "parts" / "elastic.npz"
    assert calls == [1] and part.is_file() and not list(out.rglob("*.pkl"))
    again = paper.run(out, "tiny", progress=False, parts=["elastic"])
    assert calls == [1] and again["resumed"] == ["elastic"]
    pd.testing.assert_frame_equal(again["tables"]["elastic_histogram_F"],
                                  first["tables"]["elastic_histogram_F"])
    assert again["tables"]["elastic_histogram_F"].attrs["groups"] == {"bottom": (20, 30)}
    part.write_bytes(part.read_bytes()[: part.stat().st_size // 2])
    with caplog.at_level(logging.WARNING):
        redone = paper.run(out, "tiny", progress=False, parts=["elastic"])
    assert calls == [1, 1] and redone["resumed"] == []
    assert any("elastic.npz" in w for w in _warnings(caplog))
    part.write_bytes(pickle.dumps(Payload(tmp_path / "marker")))
    assert "elastic_histogram_F" not in paper.load_tables(out)
    assert not (tmp_path / "marker").exists()


def test_edited_md_contacts_are_detected_and_the_stage_recomputed(tmp_path, caplog):
    from gnet.md import compress

    out = tmp_path / "md"
    ref = compress(16, seed=3, stages=[1], pi0=6e-4, progress=False, out=out)[0]
    stage = out / "stage00_x1"
    meta = json.loads((stage / "meta.json").read_text())
    assert set(meta["checksums"]) == {"particles.csv", "contacts.csv"}
    contacts = stage / "contacts.csv"
    good = contacts.read_bytes()
    lines = contacts.read_text().splitlines(keepends=True)
    cells = lines[1].split(",")
    cells[2] = repr(float(cells[2]) * 1.5)  # a larger force, still a valid file
    contacts.write_text(lines[0] + ",".join(cells) + "".join(lines[2:]))
    with caplog.at_level(logging.WARNING):
        again = compress(16, seed=3, stages=[1], pi0=6e-4, progress=False, out=out)[0]
    assert any("stage00_x1" in w and "contacts.csv" in w and "sha256" in w
               for w in _warnings(caplog))
    assert contacts.read_bytes() == good  # recomputed bit for bit
    pd.testing.assert_frame_equal(again.contacts, ref.contacts)
    # a stage of another seed copied in is not taken for this run's stage
    other = tmp_path / "other"
    compress(16, seed=4, stages=[1], pi0=6e-4, progress=False, out=other)
    for name in ("particles.csv", "contacts.csv", "meta.json"):
        (stage / name).write_bytes((other / "stage00_x1" / name).read_bytes())
    caplog.clear()
    with caplog.at_level(logging.WARNING):
        compress(16, seed=3, stages=[1], pi0=6e-4, progress=False, out=out)
    assert any("made for" in w for w in _warnings(caplog))
    assert contacts.read_bytes() == good


SLOW = """
import sys, time
from pathlib import Path
import numpy as np
from gnet import ensemble

def slow(ss, index):  # realization 0 at once, the others when the test says so
    while index > 0 and not Path(sys.argv[2]).exists():
        time.sleep(0.02)
    return float(np.random.default_rng(ss).random())

if __name__ == "__main__":
    print(repr(ensemble.run(slow, 10, seed=9, out=sys.argv[1], key={"t": "slow"},
                            progress=False)))
"""


def _wait_for(predicate, proc, seconds=300):
    """Wait for ``predicate`` while ``proc`` runs (long enough for a loaded machine); a
    process that never gets there is killed, not waited for to its end."""
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline and proc.poll() is None and not predicate():
        time.sleep(0.02)
    if not predicate():
        if proc.poll() is None:
            proc.kill()
        pytest.fail(f"not reached in {seconds} s (exit code {proc.wait()}): "
                    f"{proc.communicate()}")


def test_second_writer_is_refused_while_the_first_finishes(tmp_path):
    script = tmp_path / "slow.py"
    script.write_text(SLOW)
    out = tmp_path / "out"
    folder = ensemble.cache_dir(out, {"t": "slow"}, 9)
    release = tmp_path / "release"
    first = subprocess.Popen([sys.executable, str(script), str(out), str(release)], env=ENV,
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    _wait_for(lambda: any(folder.glob("*.npz")), first)
    second = subprocess.run([sys.executable, "-m", "gnet", "elastic", "--lx", "8", "--ly", "30",
                             "--realizations", "2", "--out", str(out), "--no-figures",
                             "--no-progress"], env=ENV, capture_output=True, text=True,
                            timeout=120)
    assert second.returncode == 2
    assert (f"another gnet run is writing to {out} (lock file {out.resolve() / LOCK_NAME}); "
            "wait for it or choose another --out") in second.stderr
    assert "Traceback" not in second.stderr
    assert first.poll() is None  # the first is still running, holding the lock
    release.write_text("go")
    stdout, _ = first.communicate(timeout=120)
    assert first.returncode == 0
    ref = [float(np.random.default_rng(c).random()) for c in np.random.SeedSequence(9).spawn(10)]
    assert eval(stdout) == ref
    assert not list(out.glob("*.csv"))  # the refused run wrote nothing
    # in one process the lock is re-entrant; another holder in this process is not
    with folder_lock(out), folder_lock(out):
        pass
    # and once the first is gone, the folder is free (the kernel released its lock)
    with folder_lock(out):
        ensemble.run(draw, 1, seed=0, out=out, key=KEY, progress=False)


def test_lock_refusal_in_process_api(tmp_path):
    out = tmp_path / "busy"
    holder = subprocess.Popen(
        [sys.executable, "-c", "import sys, time\nfrom gnet._files import folder_lock\n"
         "with folder_lock(sys.argv[1]):\n    print('held', flush=True)\n    time.sleep(60)",
         str(out)], env=ENV, stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "held"
        with pytest.raises(FolderBusyError, match="another gnet run is writing to"):
            ensemble.run(draw, 1, out=out, key=KEY, progress=False)
        with pytest.raises(FolderBusyError, match="choose another --out"):
            paper.run(out, "tiny", progress=False, parts=["elastic"])
    finally:
        holder.kill()
        holder.wait()
    ensemble.run(draw, 1, out=out, key=KEY, progress=False)  # a killed holder: no stale lock


def test_leftover_temporary_files_are_removed(tmp_path):
    out = tmp_path / "out"
    (out / "tables").mkdir(parents=True)
    left = [out / ".P_F.png.k3j_9x2q.tmp", out / "tables" / ".fits.csv.abcdefgh.tmp"]
    keep = [out / "notes.tmp", out / ".hidden", out / "tables" / "fits.csv"]
    for p in left + keep:
        p.write_text("partial")
    ensemble.run(draw, 1, out=out, key=KEY, progress=False)
    assert not any(p.exists() for p in left)
    assert all(p.exists() for p in keep)


def test_ctrl_c_prints_one_line_and_exits_130(tmp_path):
    from gnet.elastic import cache_key, elastic_seed

    args = [sys.executable, "-m", "gnet", "elastic", "--lx", "8", "--ly", "30",
            "--realizations", "1500", "--dist", "uniform-k", "--no-figures", "--no-progress"]
    out = tmp_path / "out"
    folder = ensemble.cache_dir(out, cache_key(8, 30, "uniform-k"),
                                elastic_seed(0, "uniform-k"))
    proc = subprocess.Popen(args + ["--out", str(out)], env=ENV, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    _wait_for(lambda: len(list(folder.glob("*.npz"))) >= 3, proc)
    proc.send_signal(signal.SIGINT)
    err = _ended_by_ctrl_c(proc)
    assert proc.returncode == 130, err
    lines = [x for x in err.splitlines() if x.strip()]
    assert len(lines) == 1 and "Traceback" not in err, err
    assert lines[0].startswith("gnet elastic: interrupted; ")
    assert lines[0].endswith("realizations (elastic uniform-k 8x30) done, rerun the same "
                             "command to resume")
    done = int(lines[0].split("interrupted; ")[1].split(" of ")[0])
    saved = sorted(folder.glob("*.npz"))
    assert 3 <= done < 1500 and len(saved) == done  # what it says is what is saved
    assert not list(out.rglob("*.tmp"))


def _console_script(tmp_path) -> list[str]:
    """The ``gnet`` console script as pip writes it from pyproject's ``[project.scripts]``
    (its template: the entry point imported, then called), to be run with this Python."""
    import tomllib

    entry = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["scripts"]["gnet"]
    module, func = entry.split(":")
    script = tmp_path / "gnet"
    script.write_text(f"import re\nimport sys\nfrom {module} import {func}\n"
                      "if __name__ == '__main__':\n"
                      "    sys.argv[0] = re.sub(r'(-script\\.pyw|\\.exe)?$', '', sys.argv[0])\n"
                      f"    sys.exit({func}())\n")
    return [str(script)]


#: Modules that load while a command starts, in this order: gnet._files (with tempfile)
#: as gnet.cli.main begins, argparse in gnet.cli's own import, numpy with the commands.
STARTING = ["tempfile", "gnet._files", "argparse", "gnet.cli", "numpy"]


@pytest.mark.parametrize("entry", ["-m", "script"])
@pytest.mark.parametrize("module", STARTING)
def test_ctrl_c_while_gnet_starts_prints_one_line_and_exits_130(tmp_path, module, entry):
    """A Ctrl-C in the first second (gnet.cli, numpy, scipy, numba loading) gets gnet's one
    line, not a traceback, through ``python -m gnet`` and through the ``gnet`` console
    script: ``import gnet`` loads nothing but a few lines of its own
    (:mod:`gnet._numba_cache`), :func:`gnet.__main__.main`, the console script's entry
    point, catches a Ctrl-C around the import of ``gnet.cli``, which loads the standard
    library only, and the heavy imports run inside main's handling. The signal is sent as
    soon as the module has loaded (``-X importtime`` reports each import as it ends).
    Before, ``import gnet`` loaded gnet._files (and tempfile, logging, ...) outside any
    handling, and the console script imported ``gnet.cli`` itself: both printed a
    traceback. (A Ctrl-C inside the interpreter's own start, its ``site`` module and
    import machinery, is Python's: no gnet code runs yet.)"""
    start = ["-m", "gnet"] if entry == "-m" else _console_script(tmp_path)
    args = [sys.executable, "-X", "importtime", *start, "paper", "--quick",
            "--no-progress", "--out", str(tmp_path / "out")]
    proc = subprocess.Popen(args, env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    seen = []
    for line in proc.stderr:
        seen.append(line)
        if line.startswith("import time:") and line.rsplit("|", 1)[-1].strip() == module:
            proc.send_signal(signal.SIGINT)
            break
    rest = _ended_by_ctrl_c(proc)
    err = [x for x in seen + rest.splitlines(keepends=True)
           if x.strip() and not x.startswith("import time:")]
    assert any(x.rsplit("|", 1)[-1].strip() == module for x in seen), \
        f"{module} was never imported"
    assert proc.returncode == 130, "".join(err)
    assert err == ["gnet: interrupted; rerun the same command to resume\n"], "".join(err)


def test_import_gnet_loads_no_heavy_module():
    code = ("import sys, gnet, gnet.cli; heavy = {'numpy', 'scipy', 'numba', 'pandas', "
            "'gnet.lattice', 'gnet.network'}; print(sorted(heavy & set(sys.modules)))")
    out = subprocess.run([sys.executable, "-c", code], env=ENV, capture_output=True,
                         text=True, check=True).stdout
    assert out.strip() == "[]"
    # ``import gnet`` itself, before any Ctrl-C handling can be in place, runs nothing of
    # gnet's but gnet._numba_cache, and no slow standard module (the console script and
    # ``python -m gnet`` import it first)
    code = ("import sys; before = set(sys.modules); import gnet; "
            "print(sorted(set(sys.modules) - before))")
    out = subprocess.run([sys.executable, "-c", code], env=ENV, capture_output=True,
                         text=True, check=True).stdout
    loaded = eval(out)
    assert [m for m in loaded if m.startswith("gnet")] == ["gnet", "gnet._numba_cache"]
    assert not {"logging", "tempfile", "shutil", "pathlib", "json"} & set(loaded), loaded
    # the names still resolve, on first use
    code = ("import gnet; from gnet import node_forces, NodeKind; print(gnet.lattice.__name__, "
            "gnet.ForceNetwork.__name__, node_forces.__module__, gnet.packings.__name__)")
    out = subprocess.run([sys.executable, "-c", code], env=ENV, capture_output=True,
                         text=True, check=True).stdout
    assert out.split() == ["gnet.lattice", "ForceNetwork", "gnet.analysis.forces",
                           "gnet.packings"]


def _interrupt_at(at):
    def task(ss, index):
        if index == at:
            raise KeyboardInterrupt
        return draw(ss, index)
    return task


def test_interruptions_say_how_far_they_got(tmp_path, monkeypatch, capsys):
    with pytest.raises(KeyboardInterrupt) as info:
        ensemble.run(_interrupt_at(2), 5, out=tmp_path / "e", key=KEY, progress=False,
                     desc="demo")
    assert info.value.gnet_progress == "2 of 5 realizations (demo) done"
    from gnet.md import compress, protocol

    real_relax, calls = protocol.relax, []

    def relax_once(*args, **kwargs):
        calls.append(1)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return real_relax(*args, **kwargs)

    monkeypatch.setattr(protocol, "relax", relax_once)
    with pytest.raises(KeyboardInterrupt) as info:
        compress(16, seed=3, stages=[1, 2], pi0=6e-4, progress=False, out=tmp_path / "md")
    assert info.value.gnet_progress == "1 of 2 stages done"
    # gnet paper: the parts done, then how far the interrupted part got
    from gnet.cli import main

    monkeypatch.setitem(paper.PART_FUNCTIONS, "elastic", lambda ctx: {})
    monkeypatch.setitem(paper.PART_FUNCTIONS, "qmodel", lambda ctx: ensemble.run(
        _interrupt_at(1), 3, out=ctx.cache, key=KEY, progress=False, desc="q"))
    assert main(["paper", "--preset", "tiny", "--out", str(tmp_path / "p"),
                 "--no-progress"]) == 130
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["gnet paper: interrupted; 1 of 7 parts done (1 of 3 realizations (q) done), "
                   "rerun the same command to resume"]

    def numba_interrupted(ctx):  # numba re-raises a Ctrl-C inside compiled code like this
        try:
            raise KeyboardInterrupt
        except KeyboardInterrupt as exc:
            raise SystemError("CPUDispatcher(fire) returned a result with an exception set") \
                from exc

    monkeypatch.setitem(paper.PART_FUNCTIONS, "qmodel", numba_interrupted)
    assert main(["paper", "--preset", "tiny", "--out", str(tmp_path / "p"),
                 "--no-progress"]) == 130
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["gnet paper: interrupted; 1 of 7 parts done, rerun the same command to "
                   "resume"]


def test_ctrl_c_that_a_library_swallows_still_ends_the_run(tmp_path, monkeypatch, capsys):
    """matplotlib's first import catches a KeyboardInterrupt and only warns; the gnet
    command still stops at its next checkpoint (a figure, a saved realization) and ends
    with its one line and 130, not with exit 0."""
    import warnings

    from gnet.cli import main

    after = []

    def swallowing(ctx):
        try:
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(1)
        except KeyboardInterrupt:
            warnings.warn("caught and ignored, as matplotlib's font cache does", stacklevel=1)
        return ensemble.run(lambda_free_draw, 3, out=ctx.cache, key=KEY, progress=False)

    def later(ctx):
        after.append(1)
        return {}

    def own_handler(signum, frame):  # the handler main() finds is the one it leaves
        raise KeyboardInterrupt

    monkeypatch.setitem(paper.PART_FUNCTIONS, "elastic", swallowing)
    monkeypatch.setitem(paper.PART_FUNCTIONS, "qmodel", later)
    signal.signal(signal.SIGINT, own_handler)
    with pytest.warns(UserWarning, match="caught and ignored"):
        code = main(["paper", "--preset", "tiny", "--out", str(tmp_path / "p"), "--no-progress"])
    assert code == 130
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["gnet paper: interrupted; 0 of 7 parts done (1 of 3 realizations done), "
                   "rerun the same command to resume"]
    assert after == []  # stopped at the first saved realization, nothing after it ran
    # the handler is gnet's only while the command runs
    assert signal.getsignal(signal.SIGINT) is own_handler


def test_a_command_started_with_ctrl_c_ignored_ignores_it_throughout(tmp_path, monkeypatch):
    """SIGINT ignored when gnet starts (``SIG_IGN``: a background job of a shell script)
    stays ignored for the whole run, as Python itself keeps it, and is left so. Before
    the change gnet ignored a Ctrl-C while ``gnet.cli`` loaded and then put its own
    handler in: the same Ctrl-C was lost in the first tenth of a second (the run went on
    to its end) and stopped the run a moment later."""
    from gnet.cli import main

    def ignored(ctx):
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(0.2)  # a handler would have run by now
        done.extend(ensemble.run(lambda_free_draw, 3, out=ctx.cache, key=KEY, progress=False))
        return {}

    done = []

    for part in paper.PART_FUNCTIONS:
        monkeypatch.setitem(paper.PART_FUNCTIONS, part, lambda ctx: {})
    monkeypatch.setitem(paper.PART_FUNCTIONS, "elastic", ignored)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    assert main(["paper", "--preset", "tiny", "--out", str(tmp_path / "p"),
                 "--no-progress"]) == 0
    assert len(done) == 3 and signal.getsignal(signal.SIGINT) is signal.SIG_IGN
    # a real command started so, sent the Ctrl-C while it loads and once numpy is loaded
    ignore = ("import os, signal, sys; signal.signal(signal.SIGINT, signal.SIG_IGN); "
              "os.execv(sys.executable, [sys.executable, *sys.argv[1:]])")
    script = _console_script(tmp_path)
    for start, module in ((["-m", "gnet"], "gnet._files"), (["-m", "gnet"], "numpy"),
                          (script, "argparse")):
        out = tmp_path / module
        proc = subprocess.Popen(
            [sys.executable, "-c", ignore, "-X", "importtime", *start, "elastic", "--lx",
             "8", "--ly", "30", "--realizations", "2", "--dist", "uniform-k", "--no-figures",
             "--no-progress", "--out",
             str(out)], env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        for line in proc.stderr:
            if line.startswith("import time:") and line.rsplit("|", 1)[-1].strip() == module:
                proc.send_signal(signal.SIGINT)
                break
        err = "".join(x for x in proc.communicate(timeout=300)[1].splitlines(keepends=True)
                      if not x.startswith("import time:"))
        assert proc.returncode == 0, err
        assert err == "" and (out / "summary.csv").is_file(), err


def lambda_free_draw(ss, index):
    return float(np.random.default_rng(ss).random())


@pytest.mark.parametrize("when", ["start", "saved"])
def test_ctrl_c_with_two_workers_prints_one_line(tmp_path, when):
    """With ``--workers 2`` a Ctrl-C while the pool starts its processes (the forkserver
    importing, workers unpickling) or while they compute prints gnet's line only."""
    from gnet.elastic import cache_key, elastic_seed

    out = tmp_path / "out"
    folder = ensemble.cache_dir(out, cache_key(8, 30, "uniform-k"),
                                elastic_seed(0, "uniform-k"))
    proc = subprocess.Popen([sys.executable, "-m", "gnet", "elastic", "--lx", "8", "--ly", "30",
                             "--realizations", "1500", "--dist", "uniform-k", "--no-figures",
                             "--no-progress", "--workers", "2", "--out", str(out)],
                            env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if when == "start":  # key.json is written just before the pool starts
        _wait_for(lambda: (folder / "key.json").is_file(), proc)
    else:
        _wait_for(lambda: len(list(folder.glob("*.npz"))) >= 3, proc)
    proc.send_signal(signal.SIGINT)
    err = _ended_by_ctrl_c(proc)
    assert proc.returncode == 130, err
    lines = [x for x in err.splitlines() if x.strip()]
    assert len(lines) == 1 and lines[0].startswith("gnet elastic: interrupted; "), err
    assert not list(out.rglob("*.tmp"))


def test_a_worker_whose_run_is_gone_writes_nothing(tmp_path):
    """A worker renames a file into place only while the run's process lives
    (:func:`gnet._files.set_parent`): with its run gone it kills itself instead, leaving
    neither the file nor a temporary one."""
    gone = subprocess.Popen([sys.executable, "-c", "pass"])
    gone.wait()  # a process that has ended (and been reaped)
    code = ("import sys\nfrom gnet._files import set_parent, write_text\n"
            "write_text(sys.argv[1] + '/before.txt', 'x')\n"
            "set_parent(int(sys.argv[2]))\nwrite_text(sys.argv[1] + '/after.txt', 'x')\n"
            "print('not reached')")
    proc = subprocess.run([sys.executable, "-c", code, str(tmp_path), str(gone.pid)], env=ENV,
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == -signal.SIGKILL, proc.stderr
    assert "not reached" not in proc.stdout
    assert sorted(p.name for p in tmp_path.iterdir()) == ["before.txt"]
    # with a living parent the write goes through
    code_alive = code.replace("int(sys.argv[2])", "__import__('os').getppid()")
    proc = subprocess.run([sys.executable, "-c", code_alive, str(tmp_path), "0"], env=ENV,
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0 and (tmp_path / "after.txt").is_file(), proc.stderr


def test_sigkill_of_md_ensemble_with_two_workers_leaves_no_writer(tmp_path, processes):
    """The workers of ``gnet md --ensemble`` write the stage folders themselves: after a
    SIGKILL of the run none survives it (a real process tree, counted from /proc) and no
    file under --out changes after the kill (before the change, 4 of 4 processes lived on
    and kept writing stages)."""
    out = tmp_path / "md"
    proc = subprocess.Popen([sys.executable, "-m", "gnet", "md", "--n", "64", "--ensemble", "4",
                             "--workers", "2", "--no-progress", "--out", str(out)], env=ENV,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    seen = set()
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline and proc.poll() is None:
        seen |= processes.tree(proc.pid)
        if len(seen) >= 4 and list(out.rglob("reference.json")):  # workers at work
            break
        time.sleep(0.02)
    assert proc.poll() is None, proc.communicate()[1]
    seen |= processes.tree(proc.pid)
    proc.kill()
    proc.wait()
    killed = time.time()
    time.sleep(1.5)
    alive = processes.living(seen)
    for pid in alive:
        os.kill(pid, signal.SIGKILL)
    assert not alive, f"{len(alive)} of the {len(seen)} processes of the run survived it"
    late = [p for p in out.rglob("*") if p.is_file() and p.stat().st_mtime > killed + 0.1]
    assert late == []


def test_ctrl_c_as_a_write_begins_leaves_no_temporary_file(tmp_path, monkeypatch):
    """A Ctrl-C that arrives while the temporary file of an atomic write is being made
    (a real SIGINT, sent from inside ``mkstemp``) is raised once its name is known, so
    the file is removed; before the change it landed before the removal was armed and
    left ``.NAME.xxxxxxxx.tmp`` behind (seen after a Ctrl-C with ``--workers 2``)."""
    import tempfile

    from gnet._files import write_text

    real = tempfile.mkstemp

    def interrupted_mkstemp(*args, **kwargs):
        made = real(*args, **kwargs)
        os.kill(os.getpid(), signal.SIGINT)
        return made

    monkeypatch.setattr(tempfile, "mkstemp", interrupted_mkstemp)
    with pytest.raises(KeyboardInterrupt):
        write_text(tmp_path / "a.txt", "x")
    assert list(tmp_path.iterdir()) == []
    # the same with another thread running (a progress bar's monitor): the kernel gives
    # the signal, blocked in this thread, to that one, and Python ran the handler here at
    # once, inside mkstemp (2 of 3 runs left the .tmp before the handler was held too)
    import threading

    stop = threading.Event()
    other = threading.Thread(target=stop.wait, daemon=True)
    other.start()
    try:
        for _ in range(3):
            with pytest.raises(KeyboardInterrupt):
                write_text(tmp_path / "a.txt", "x")
            assert list(tmp_path.iterdir()) == []
    finally:
        stop.set()
    monkeypatch.setattr(tempfile, "mkstemp", real)
    write_text(tmp_path / "a.txt", "x")  # and writes go on as before
    assert [p.name for p in tmp_path.iterdir()] == ["a.txt"]

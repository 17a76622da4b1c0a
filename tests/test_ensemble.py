"""Ensembles: seeds from SeedSequence.spawn, identical results with 1 or 2 workers and on a
Dask cluster, resume after an interruption (also a real SIGKILL), bad input."""

import functools
import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

import gnet
from gnet import ensemble
from gnet.analysis import lattice_record, lattice_tables

CALLS = []


def draw(ss, index):
    """A tiny task: a few numbers from the realization's own seed."""
    CALLS.append(index)
    return index, np.random.default_rng(ss).random(3)


def failing(ss, index, fail_at):
    if index == fail_at:
        raise RuntimeError("simulated interruption")
    return draw(ss, index)


def lattice_task(ss, index):
    return lattice_record(gnet.lattice.elastic(8, 30, dist="uniform-kinv", seed=ss))


def test_seeds_are_spawned_children_in_index_order():
    out = ensemble.run(draw, 5, seed=42, progress=False)
    children = np.random.SeedSequence(42).spawn(5)
    for i, (index, x) in enumerate(out):
        assert index == i
        np.testing.assert_array_equal(x, np.random.default_rng(children[i]).random(3))
    # a longer run keeps the first realizations
    more = ensemble.run(draw, 8, seed=42, progress=False)
    for a, b in zip(out, more):
        np.testing.assert_array_equal(a[1], b[1])
    assert not np.array_equal(ensemble.run(draw, 1, seed=43, progress=False)[0][1], out[0][1])


def _assert_same_tables(a, b):
    for name in a:
        assert a[name].equals(b[name]), name


# One and two local worker processes: see tests/test_cli_elastic.py (byte-identical CSVs).


def test_dask_local_cluster_gives_identical_tables():
    distributed = pytest.importorskip("distributed")
    serial = ensemble.run(lattice_task, 4, seed=5, progress=False)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        by_address = ensemble.run(lattice_task, 4, seed=5, scheduler=cluster.scheduler_address,
                                  progress=False)
        with distributed.Client(cluster) as client:
            by_client = ensemble.run(lattice_task, 4, seed=5, scheduler=client, progress=False)
    _assert_same_tables(lattice_tables(serial), lattice_tables(by_address))
    _assert_same_tables(lattice_tables(serial), lattice_tables(by_client))


def test_interrupted_run_resumes_without_recomputing(tmp_path):
    key = {"what": "draw"}
    with pytest.raises(RuntimeError, match="simulated"):
        ensemble.run(functools.partial(failing, fail_at=3), 6, seed=1, out=tmp_path, key=key,
                     progress=False)
    folder = ensemble.cache_dir(tmp_path, key, 1)
    assert sorted(p.name for p in folder.glob("*.npz")) == [f"{i:06d}.npz" for i in range(3)]
    CALLS.clear()
    resumed = ensemble.run(draw, 6, seed=1, out=tmp_path, key=key, progress=False)
    assert CALLS == [3, 4, 5]
    fresh = ensemble.run(draw, 6, seed=1, progress=False)
    for a, b in zip(resumed, fresh):
        np.testing.assert_array_equal(a[1], b[1])
    CALLS.clear()
    ensemble.run(draw, 6, seed=1, out=tmp_path, key=key, progress=False)
    assert CALLS == []
    # another key or seed is another run
    ensemble.run(draw, 2, seed=2, out=tmp_path, key=key, progress=False)
    ensemble.run(draw, 2, seed=1, out=tmp_path, key={"what": "other"}, progress=False)
    assert CALLS == [0, 1, 0, 1]


def test_damaged_result_file_is_recomputed(tmp_path):
    key = {"what": "draw"}
    ensemble.run(draw, 3, seed=0, out=tmp_path, key=key, progress=False)
    (ensemble.cache_dir(tmp_path, key, 0) / "000001.npz").write_bytes(b"garbage")
    CALLS.clear()
    ensemble.run(draw, 3, seed=0, out=tmp_path, key=key, progress=False)
    assert CALLS == [1]


SCRIPT = textwrap.dedent("""
    import sys, time
    import numpy as np
    from gnet import ensemble

    def slow(ss, index):
        time.sleep(0.1)
        return float(np.random.default_rng(ss).random())

    if __name__ == "__main__":
        out = ensemble.run(slow, 12, seed=9, out=sys.argv[1], key={"t": "slow"}, progress=False)
        print(repr(out))
""")


def test_killed_process_resumes(tmp_path):
    script = tmp_path / "slow_run.py"
    script.write_text(SCRIPT)
    folder = ensemble.cache_dir(tmp_path / "out", {"t": "slow"}, 9)
    proc = subprocess.Popen([sys.executable, str(script), str(tmp_path / "out")],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline and len(list(folder.glob("*.npz"))) < 3:
        time.sleep(0.05)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    saved = len(list(folder.glob("*.npz")))
    assert 3 <= saved < 12
    before = {p.name: p.stat().st_mtime_ns for p in folder.glob("*.npz")}
    rerun = subprocess.run([sys.executable, str(script), str(tmp_path / "out")],
                           capture_output=True, text=True, check=True)
    values = eval(rerun.stdout)
    ref = [float(np.random.default_rng(c).random()) for c in np.random.SeedSequence(9).spawn(12)]
    assert values == ref  # the saved results were whole and are the right ones
    after = {p.name: p.stat().st_mtime_ns for p in folder.glob("*.npz")}
    assert len(after) == 12
    assert all(after[name] == t for name, t in before.items())  # not computed again


def dies_once(ss, index, *, at, marker):
    """draw, but the worker computing realization ``at`` kills itself with SIGKILL (as the
    kernel's out-of-memory killer would) the first time (``marker`` absent)."""
    from pathlib import Path

    if index == at and not Path(marker).exists():
        Path(marker).write_text("killed")
        os.kill(os.getpid(), signal.SIGKILL)
    time.sleep(0.05)
    return draw(ss, index)


def test_a_worker_killed_names_the_run_and_realization_and_a_rerun_resumes(tmp_path):
    """A worker SIGKILLed while it computes realization 5 of 8 (--workers 2): a WorkerDied
    (a ChildProcessError: the command prints it as an error) that names the run, the
    realization, the signal and the folder where the finished ones are saved; the same
    call again computes only the missing ones and gives the serial run's results."""
    key = {"what": "dies"}
    task = functools.partial(dies_once, at=5, marker=str(tmp_path / "killed"))
    with pytest.raises(ensemble.WorkerDied) as err:
        ensemble.run(task, 8, seed=3, workers=2, out=tmp_path / "out", key=key,
                     progress=False, desc="test ensemble")
    text = str(err.value)
    assert isinstance(err.value, ChildProcessError)
    assert text.startswith("test ensemble: a worker process died and the run of 8 "
                           "realizations stopped: worker ")
    assert "computing realization 5, was killed by SIGKILL (sent by the kernel's " in text
    folder = ensemble.cache_dir(tmp_path / "out", key, 3)
    assert f"saved in {folder}: run it again to resume" in text
    kept = {p.name for p in folder.glob("*.npz")}
    assert f"{5:06d}.npz" not in kept
    again = ensemble.run(task, 8, seed=3, workers=2, out=tmp_path / "out", key=key,
                         progress=False)
    serial = ensemble.run(draw, 8, seed=3, progress=False)
    for a, b in zip(again, serial):
        assert a[0] == b[0]
        np.testing.assert_array_equal(a[1], b[1])
    assert all(folder.joinpath(n).stat().st_size > 0 for n in kept)


@pytest.mark.parametrize("kwargs, match", [
    ({"n": 0}, "n: expected an integer >= 1"),
    ({"workers": 0}, "workers: expected an integer >= 1"),
    ({"seed": -1}, "seed: expected a non-negative integer"),
    ({"seed": 1.5}, "seed: expected a non-negative integer"),
    ({"key": {"a": 1}}, "only meaningful together with out"),
    ({"scheduler": 3}, "scheduler: expected an address"),
])
def test_bad_input(kwargs, match):
    args = {"n": 2, **kwargs}
    with pytest.raises(ValueError, match=match):
        ensemble.run(draw, args.pop("n"), progress=False, **args)


def test_bad_output_options(tmp_path):
    with pytest.raises(ValueError, match="needs key="):
        ensemble.run(draw, 2, out=tmp_path, progress=False)
    with pytest.raises(ValueError, match="JSON-serializable"):
        ensemble.run(draw, 2, out=tmp_path, key={"a": object()}, progress=False)
    f = tmp_path / "file"
    f.write_text("x")
    with pytest.raises(ValueError, match="exists and is not a folder"):
        ensemble.run(draw, 2, out=f, key={}, progress=False)
    with pytest.raises(ValueError, match="task: expected a callable"):
        ensemble.run(None, 2, progress=False)

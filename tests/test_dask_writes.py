"""What a task on a Dask worker writes is guarded as a local worker's writes are
(:func:`gnet._files.task_guard`, set by :mod:`gnet.ensemble` around every Dask task): no
write leaves ``out`` through a directory symlink, and none is renamed into place once the
run's process has ended. The worker itself is not made to die with the run: the
scheduler owns it. Tested with a real ``distributed.LocalCluster`` whose worker is a
separate process."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from gnet import ensemble
from gnet._files import OutsideOutError, write_text

distributed = pytest.importorskip("distributed")

ROOT = Path(__file__).resolve().parents[1]
ENV = {**os.environ, "PYTHONPATH": str(ROOT)}


@pytest.fixture(scope="module")
def cluster():
    """One worker process with one thread (not the test's process: what it writes is
    guarded only by what the task carries with it)."""
    import cloudpickle

    cloudpickle.register_pickle_by_value(sys.modules[__name__])  # the tasks below
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                  dashboard_address=":0") as cluster:
        yield cluster
    cloudpickle.unregister_pickle_by_value(sys.modules[__name__])


def _write_into(folder, ss, index):
    write_text(Path(folder) / f"{index}.txt", f"{os.getpid()}\n")
    return os.getpid()


def test_a_dask_task_writes_nothing_through_a_planted_directory_link(tmp_path, cluster):
    import functools

    out, elsewhere = tmp_path / "out", tmp_path / "elsewhere"
    elsewhere.mkdir()
    (out / "inside").mkdir(parents=True)
    key = {"t": "dask writes"}
    # a task writes where it is told, inside out: allowed, from the worker's process
    pids = ensemble.run(functools.partial(_write_into, out / "inside"), 2, out=out, key=key,
                        scheduler=cluster.scheduler_address, progress=False)
    assert sorted(p.name for p in (out / "inside").iterdir()) == ["0.txt", "1.txt"]
    assert os.getpid() not in pids  # it ran in the worker, not here
    # a directory symlink planted inside out, leading outside: refused, nothing written
    (out / "tables").symlink_to(elsewhere, target_is_directory=True)
    with pytest.raises(OutsideOutError, match=r"tables is a symbolic link to .*elsewhere, "
                       r"outside the output folder .*: remove the link \(rm "):
        ensemble.run(functools.partial(_write_into, out / "tables"), 2, out=out,
                     key={"t": "through a link"}, scheduler=cluster.scheduler_address,
                     progress=False)
    assert list(elsewhere.iterdir()) == []
    assert not list(out.rglob("*.tmp"))


#: A run whose Dask task waits for ``go`` before it writes ``late.txt`` into out; it
#: notes the outcome of that write in ``outcome`` (outside out).
CLIENT = """
import sys, time
from pathlib import Path
from gnet import ensemble

address, out, started, go, outcome = sys.argv[1:]

def task(ss, index):
    from gnet._files import write_text
    Path(started).write_text("started")
    while not Path(go).exists():
        time.sleep(0.05)
    try:
        write_text(Path(out) / "late.txt", "written after the run ended\\n")
        Path(outcome).write_text("written")
    except BaseException as exc:
        Path(outcome).write_text(type(exc).__name__ + ": " + str(exc))
    return 0

ensemble.run(task, 1, out=out, key={"t": "late"}, scheduler=address, progress=False)
"""


def test_a_dask_task_whose_run_is_gone_writes_nothing(tmp_path, cluster):
    """The run's process is killed while its task runs on the Dask worker (same machine):
    the task's write is refused (RunGoneError, the temporary file removed), and the
    worker lives on."""
    script = tmp_path / "client.py"
    script.write_text(CLIENT)
    out = tmp_path / "out"
    started, go, outcome = tmp_path / "started", tmp_path / "go", tmp_path / "outcome"
    client = subprocess.Popen([sys.executable, str(script), cluster.scheduler_address,
                               str(out), str(started), str(go), str(outcome)], env=ENV,
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 300
    while not started.exists() and client.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    assert started.exists(), client.communicate()
    workers = set(cluster.scheduler_info["workers"])
    os.kill(client.pid, signal.SIGKILL)  # the run's process, holding out's lock
    client.wait(timeout=60)
    go.write_text("go")
    deadline = time.monotonic() + 120
    while not outcome.exists() and time.monotonic() < deadline:
        time.sleep(0.05)
    assert outcome.read_text().startswith("RunGoneError: "), outcome.read_text()
    assert "the gnet run that started this task has ended" in outcome.read_text()
    assert not (out / "late.txt").exists() and not list(out.rglob("*.tmp"))
    assert set(cluster.scheduler_info["workers"]) == workers  # the worker is not killed

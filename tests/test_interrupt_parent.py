"""Ctrl-C sent to the parent process alone (``kill -INT PID``, not the terminal's whole
process group) while two workers compute: the workers ignore SIGINT, so the parent stops
them itself. The pool's manager thread must not then print a ``concurrent.futures``
InvalidStateError traceback after gnet's one-line message (it did when pending futures
were cancelled before the workers were terminated)."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
ENV = {**os.environ, "PYTHONPATH": str(ROOT), "GNET_WORKERS": "2"}
# the command must start with SIGINT not ignored, whatever the runner's: started with it
# ignored, gnet ignores the Ctrl-C throughout (POSIX) and this test would wait for nothing
pytestmark = pytest.mark.usefixtures("ctrl_c_raises")


def _wait_for(predicate, proc, seconds=120):
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline and proc.poll() is None and not predicate():
        time.sleep(0.02)
    assert predicate(), proc.communicate()


def test_sigint_to_the_parent_alone_prints_no_thread_traceback(tmp_path):
    out = tmp_path / "out"
    args = [sys.executable, "-m", "gnet", "qmodel", "--lx", "64", "--ly", "2000",
            "--realizations", "400", "--workers", "2", "--no-figures", "--no-progress",
            "--out", str(out)]
    proc = subprocess.Popen(args, env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, start_new_session=True)  # its own group: cleaned up
    try:
        # realizations done and pending ones queued: the state the traceback came from
        _wait_for(lambda: len(list(out.glob("realizations/*/*.npz"))) >= 2, proc)
        proc.send_signal(signal.SIGINT)  # the parent alone
        proc.wait(timeout=60)
    finally:
        try:  # anything of the run still there (a worker that outlives its parent is
            os.killpg(proc.pid, signal.SIGKILL)  # tested in tests/test_resume_safety.py)
        except ProcessLookupError:
            pass
    err = proc.stderr.read()
    assert proc.returncode == 130, err
    assert "InvalidStateError" not in err and "Exception in thread" not in err, err
    assert "gnet qmodel: interrupted; " in err


#: A run whose first realization's worker stops in the middle of sending its result, as
#: one does when it is terminated there: it writes the header of a 10 MB message and
#: 1000 bytes of it into the pool's result pipe (holding the pipe's write lock, as a
#: sending worker does), says so in the file ``sent``, and sleeps.
HALF_SENT = """
import os, struct, sys, time
from pathlib import Path
from gnet import ensemble

def task(ss, index):
    if index == 0:
        frame = sys._getframe(1)  # up to the pool's worker loop (gnet's wrappers between)
        while "result_queue" not in frame.f_locals:
            frame = frame.f_back
        results = frame.f_locals["result_queue"]
        results._wlock.acquire()
        os.write(results._writer.fileno(), struct.pack("!i", 10_000_000) + b"x" * 1000)
        Path(sys.argv[1]).write_text("sent")
    time.sleep(600)

if __name__ == "__main__":
    try:
        ensemble.run(task, 4, workers=2, progress=False)
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        sys.exit(130)
"""


def test_ctrl_c_while_a_worker_sends_its_result_does_not_hang(tmp_path):
    """The hang of the first re-land of branch ``ctrlc``: a worker terminated by the
    Ctrl-C while it sent its result (a realization's fields, megabytes through the pipe)
    left the pool's manager thread waiting for the rest of the message, and Python joins
    that thread at exit, so the run never ended after its line (3 of 3 runs with 160 MB
    results). The run now closes its own end of the pipe once its workers are gone: the
    thread sees the end of the pipe and the run exits."""
    script, sent = tmp_path / "half_sent.py", tmp_path / "sent"
    script.write_text(HALF_SENT)
    proc = subprocess.Popen([sys.executable, str(script), str(sent)], env=ENV,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    try:
        _wait_for(sent.exists, proc, seconds=300)
        time.sleep(0.5)  # the manager thread reads the header, then waits for the rest
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=60)
    finally:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    err = proc.stderr.read()
    assert proc.returncode == 130 and err == "interrupted\n", err


#: A run interrupted in the state a Ctrl-C inside ``concurrent.futures.wait`` can leave:
#: the main thread holds the lock of a pending future (wait takes them all, one by one).
LOCK_LEFT = """
import gc, sys, time
from concurrent.futures import Future
from gnet import ensemble

def task(ss, index):
    time.sleep(0.2 if index == 0 else 600)
    return index

def consume(index, result):
    left = [f for f in gc.get_objects() if isinstance(f, Future) and not f.done()]
    left[0]._condition.acquire()  # as an interrupted wait() leaves it
    raise KeyboardInterrupt

if __name__ == "__main__":
    try:
        ensemble.stream(task, 6, consume, workers=2, progress=False)
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        sys.exit(130)
"""


def test_ctrl_c_that_leaves_a_future_locked_does_not_hang(tmp_path):
    """The pool's manager thread must complete or cancel every pending future; one whose
    lock the interrupted main thread still holds kept it waiting, and the run hung at
    exit (its workers alive and idle). The run now releases such locks before it stops
    the pool."""
    script = tmp_path / "lock_left.py"
    script.write_text(LOCK_LEFT)
    proc = subprocess.Popen([sys.executable, str(script)], env=ENV, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        proc.wait(timeout=120)
    finally:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    err = proc.stderr.read()
    assert proc.returncode == 130 and err == "interrupted\n", err

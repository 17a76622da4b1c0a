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

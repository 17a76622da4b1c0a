"""Fixtures shared by test files."""

import os
from pathlib import Path

import numpy as np
import pytest

# The commands default --workers to the cores available; the tests run them in-process
# (results never depend on the number of workers, which tests/test_ensemble.py checks).
os.environ.setdefault("GNET_WORKERS", "1")


@pytest.fixture(scope="session")
def paper_tiny(tmp_path_factory):
    """One finished ``gnet paper`` run of the hidden tiny preset (a folder), made once per
    session for the tests that read its files (tests/test_docs.py, tests/test_schema.py)."""
    from gnet.cli import main

    out = tmp_path_factory.mktemp("paper") / "tiny"
    assert main(["paper", "--preset", "tiny", "--no-progress", "--out", str(out)]) == 0
    return out


#: Where pinned results live: ``tests/reference/<test module>/<name>.csv``, written by
#: pytest-regressions (``python -m pytest <test file> --force-regen`` rewrites them after a
#: deliberate change; a missing file is written and its test fails, so a new pin is never
#: silently passed). tests/reference/README.md says what each folder holds.
REFERENCE = os.path.join(os.path.dirname(__file__), "reference")

#: Floating results are pinned to a tolerance, not bit for bit: the sparse factorization's
#: last bits depend on the CPU and the BLAS kernels it picks, so a digest of float bytes
#: differs between machines. A float value v of column c passes when
#: |v - v_ref| <= PIN_RTOL * (|v_ref| + scale_c), scale_c the largest finite |value| of
#: the column: a relative tolerance in the column's own unit (F in units of F̄, C_k(j),
#: positions in the file's length unit, ...). Integers, booleans and strings are exact.
PIN_RTOL = 1e-10


@pytest.fixture
def pinned_reference() -> str:
    """The folder of pinned results (a test module may override it)."""
    return REFERENCE


@pytest.fixture
def pinned(dataframe_regression, request, pinned_reference):
    """``pinned(name, frame)``: compare ``frame`` (a DataFrame, or an array: one column
    ``value``) with its pinned copy ``<pinned_reference>/<test module>/<name>.csv``: the
    same columns in the same order, the same index, values as :data:`PIN_RTOL` says."""
    def check(name: str, frame) -> None:
        _check_pinned(dataframe_regression, request, pinned_reference, name, frame)
    return check


def _check_pinned(dataframe_regression, request, reference: str, name: str, frame) -> None:
    import numpy as np
    import pandas as pd

    if not isinstance(frame, pd.DataFrame):
        frame = pd.DataFrame({"value": np.ravel(np.asarray(frame, dtype=float))})
    frame = frame.copy()
    frame.columns = [str(c) for c in frame.columns]
    tolerances = {}
    for col in frame.columns:
        values = frame[col].to_numpy()
        if np.issubdtype(values.dtype, np.inexact):
            finite = np.abs(values[np.isfinite(values)])
            scale = float(finite.max()) if finite.size else 0.0
            tolerances[col] = dict(rtol=PIN_RTOL, atol=PIN_RTOL * scale)
    module = request.node.module.__name__.rpartition(".")[2]
    path = os.path.join(reference, module, f"{name}.csv")
    regen = request.config.getoption("force_regen") or request.config.getoption("regen_all")
    if os.path.exists(path) and not regen:  # --force-regen rewrites it, as the message says
        header = pd.read_csv(path, nrows=0).columns.tolist()[1:]  # the first is the index
        assert header == list(frame.columns), (
            f"{name}: columns {list(frame.columns)}, pinned {header}; if the change is "
            f"deliberate: python -m pytest {request.node.fspath} --force-regen")
    dataframe_regression.check(frame, fullpath=path, tolerances=tolerances)


@pytest.fixture(scope="session")
def run_2d_reference():
    """LAMMPS's fix ave/time rows of data/lammps_real/run_2d/reference.txt, by column: step,
    time, atoms, contact rows, Σ force of the rows, Σ fx and Σ fy on the floor particles,
    kinetic energy."""
    names = ["step", "time", "atoms", "rows", "fsum", "fwx", "fwy", "ke"]
    run = Path(__file__).resolve().parents[1] / "data" / "lammps_real" / "run_2d"
    table = np.loadtxt(run / "reference.txt", comments="#")
    return {n: table[:, c] for c, n in enumerate(names)}


class Processes:
    """The process table from /proc (Linux): a real process tree for the tests of
    orphans (tests/test_study.py, tests/test_ensemble.py)."""

    @staticmethod
    def table() -> dict[int, tuple[int, str]]:
        """pid -> (parent pid, state letter) of every process."""
        out = {}
        for name in os.listdir("/proc"):
            if not name.isdigit():
                continue
            try:
                stat = Path(f"/proc/{name}/stat").read_text()
            except OSError:  # ended meanwhile
                continue
            fields = stat[stat.rindex(")") + 2:].split()
            out[int(name)] = (int(fields[1]), fields[0])
        return out

    def tree(self, pid: int) -> set[int]:
        """The descendants of ``pid`` (children, their children, ...), not ``pid``."""
        table = self.table()
        found, grew = {pid}, True
        while grew:
            grew = False
            for child, (parent, _) in table.items():
                if parent in found and child not in found:
                    found.add(child)
                    grew = True
        return found - {pid}

    def living(self, pids) -> set[int]:
        """Those of ``pids`` still running (zombies, which run nothing, left out)."""
        table = self.table()
        return {p for p in pids if p in table and table[p][1] not in "ZX"}


@pytest.fixture
def processes():
    if not Path("/proc/self/stat").is_file():
        pytest.skip("needs /proc (Linux) to see the process tree")
    return Processes()


@pytest.fixture
def ctrl_c_raises():
    """Python's own SIGINT handler in this process while a test runs, whatever the runner
    started it with, and so SIG_DFL in the commands the test starts: a runner started as a
    background job of a script (``pytest &``, a CI step) has SIGINT ignored, which its
    children inherit and keep (a command started so rightly ignores the test's Ctrl-C, and
    the test waits for an end that never comes). Modules that send Ctrl-C to a command use
    it for every test (``pytestmark = pytest.mark.usefixtures("ctrl_c_raises")``)."""
    import signal

    found = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, found)

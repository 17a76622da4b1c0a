"""Ensembles of realizations: independent reproducible seeds, parallel executors, resume.

:func:`run` calls ``task(seed_sequence, index)`` for index = 0..n−1, where the seed
sequences are ``numpy.random.SeedSequence(seed).spawn(n)``. Child ``index`` of a
SeedSequence does not depend on n, on the order in which tasks finish or on where they
run, so the results, returned in index order, are the same bit for bit whatever the
number of workers, and a run extended to more realizations keeps its first ones.

Executors: in this process (``workers=1``), in ``workers`` local processes
(``concurrent.futures.ProcessPoolExecutor`` with the ``forkserver`` start method: a
server process that imports gnet once and forks the workers from it, which is safe with
the threads that numba, BLAS and tqdm start in this process and spares every worker the
import; ``spawn`` where forkserver is not available), or on a Dask distributed cluster
(``scheduler="tcp://host:port"`` or a ``distributed.Client``; needs the ``distributed``
package, ``pip install gnet[dask]``). ``task`` must be a top-level function (it is sent
to the worker processes by reference) and its result a :mod:`gnet.records` tree.

Resume: with ``out``, every finished result is saved as soon as it finishes, as a
:mod:`gnet.records` record (data only: an ``.npz`` file whose loading cannot run code)
``out/realizations/<id>/<index>.npz``, where ``<id>``
is a hash of ``key`` (a JSON-serializable dict of the run's parameters, with the code
versions of what it computes) and of the seed, and ``key.json`` beside the results records
both. Each record carries the sha256 of its content and the key it was made for: the
run's key, the seed's entropy and spawn key, and the realization's index. A later run
with the same ``key`` and ``seed`` loads the finished results and computes only the
missing ones; a record that fails (unreadable, not a record, checksum or key mismatch,
e.g. realization 1 copied over realization 0) is reported as a warning and computed
again, never used. The run holds the lock of ``out`` (:func:`gnet._files.folder_lock`):
a second run on the same folder is refused.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import logging
import multiprocessing
import numbers
import signal
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from pathlib import Path

import numpy as np
from tqdm.auto import tqdm

from gnet import records
from gnet._files import (
    add_root,
    check_interrupt,
    ensure_out_dir,
    folder_lock,
    held_roots,
    interrupted,
    mark_progress,
    note_sigint,
    parent_alive,
    run_identity,
    set_parent,
    task_guard,
    task_roots,
    write_text,
)
from gnet._validate import as_int

log = logging.getLogger(__name__)


def seed_sequence(seed) -> np.random.SeedSequence:
    """``seed`` (a non-negative int, a sequence of them, or a SeedSequence) as a
    ``numpy.random.SeedSequence``."""
    if isinstance(seed, np.random.SeedSequence):
        return seed
    values = list(seed) if isinstance(seed, list | tuple) else [seed]
    for v in values:
        if isinstance(v, bool) or not isinstance(v, numbers.Integral) or v < 0:
            raise ValueError(f"seed: expected a non-negative integer (or a SeedSequence), "
                             f"got {seed!r}")
    return np.random.SeedSequence([int(v) for v in values] if len(values) > 1 else int(values[0]))


def cache_dir(out, key: dict, seed) -> Path:
    """The folder under ``out`` where the results of the run (``key``, ``seed``) live."""
    ss = seed_sequence(seed)
    ident = _identity(key, ss)
    digest = hashlib.sha256(json.dumps(ident, sort_keys=True).encode()).hexdigest()[:16]
    return Path(out) / "realizations" / digest


def saved(out, key: dict, seed, n: int) -> list[int]:
    """Indices among 0..n−1 whose results of the run (``key``, ``seed``) are saved under
    ``out`` (files present; their content is checked when :func:`run` loads them)."""
    folder = cache_dir(out, key, seed)
    return [i for i in range(n) if _path(folder, i).is_file()]


def _identity(key, ss: np.random.SeedSequence) -> dict:
    if key is None:
        raise ValueError("key: a run saved under out= needs key=, a dict of its parameters")
    if not isinstance(key, dict):
        raise ValueError(f"key: expected a dict of the run's parameters, got {type(key).__name__}")
    try:
        json.dumps(key, sort_keys=True)
    except TypeError as exc:
        raise ValueError(f"key: must be JSON-serializable ({exc})") from None
    entropy = ss.entropy if isinstance(ss.entropy, int) else [int(e) for e in ss.entropy]
    return {"key": key, "seed_entropy": entropy, "spawn_key": [int(s) for s in ss.spawn_key]}


def _path(folder: Path, index: int) -> Path:
    return folder / f"{index:06d}{records.SUFFIX}"


def _record_key(identity: dict, index: int) -> dict:
    """The key of realization ``index``'s record: the run's identity and the index."""
    return {"run": identity, "index": index}


def run(task, n: int, *, seed=0, workers: int = 1, scheduler=None, out=None, key=None,
        progress: bool = True, desc: str | None = None, unit: str = "real") -> list:
    """Run ``task(seed_sequence, index)`` for n realizations; results in index order.

    Parameters
    ----------
    task : callable
        A top-level function ``task(ss, index)`` returning a :mod:`gnet.records` tree
        (dicts, lists, arrays, DataFrames, JSON scalars); it must draw its randomness from
        ``ss`` only (e.g. ``np.random.default_rng(ss)``).
    n : int
        Number of realizations (>= 1).
    seed : int, sequence of int or SeedSequence
        Root of the seeds: realization i gets ``SeedSequence(seed).spawn(n)[i]``.
    workers : int
        Local processes (1 = in this process). Ignored with ``scheduler``.
    scheduler : str or distributed.Client, optional
        A Dask scheduler address (``"tcp://host:port"``) or client to run on.
    out : path, optional
        Folder for the per-realization results (see the module docstring); needs ``key``.
    key : dict, optional
        The run's parameters, identifying its saved results.
    progress : bool
        Show a tqdm bar of realizations done and the time left.
    desc : str, optional
        The bar's label.
    unit : str
        What the bar counts (default "real": realizations; "frame" for the frames of a run).

    Returns
    -------
    list
        The n results, result i from seed child i. The logger ``gnet.ensemble`` reports
        how many were loaded from ``out`` and how many computed.
    """
    return _execute(task, n, None, dict(seed=seed, workers=workers, scheduler=scheduler,
                                        out=out, key=key, progress=progress, desc=desc,
                                        unit=unit))


#: The options of :func:`run` and :func:`stream`, with their defaults.
RUN_OPTIONS = {"seed": 0, "workers": 1, "scheduler": None, "out": None, "key": None,
               "progress": True, "desc": None, "unit": "real"}


def stream(task, n: int, consume, **options) -> None:
    """:func:`run`, the results handed to ``consume(index, result)`` in index order instead
    of returned: each as soon as it and those before it are done (a result saved under
    ``out`` by an earlier run is read when its turn comes), then forgotten, so memory
    holds the results that finished ahead of an unfinished one, not all n. ``options``
    are those of :func:`run`; the results and the order are the same whatever the
    number of workers."""
    unknown = sorted(set(options) - set(RUN_OPTIONS))
    if unknown:
        raise ValueError(f"{', '.join(unknown)}: not an option of gnet.ensemble.stream "
                         f"(it takes {', '.join(RUN_OPTIONS)})")
    if not callable(consume):
        raise ValueError(f"consume: expected a callable consume(index, result), got {consume!r}")
    _execute(task, n, consume, {**RUN_OPTIONS, **options})


def _execute(task, n, consume, options: dict) -> list:
    """The body of :func:`run` (``consume`` None) and :func:`stream`."""
    seed, workers, scheduler, out, key = (options[k] for k in
                                          ("seed", "workers", "scheduler", "out", "key"))
    if not callable(task):
        raise ValueError(f"task: expected a callable task(seed_sequence, index), got {task!r}")
    n = as_int("n", n, minimum=1)
    workers = as_int("workers", workers, minimum=1)
    ss = seed_sequence(seed)
    children = ss.spawn(n)
    results: list = [None] * n
    done = [False] * n
    folder = identity = None
    if out is None and key is not None:
        raise ValueError("key: only meaningful together with out=")
    with contextlib.ExitStack() as stack:
        if out is not None:
            stack.enter_context(folder_lock(out))
            folder = cache_dir(out, key, ss)
            ensure_out_dir(folder)
            identity = _identity(key, ss)
            write_text(folder / "key.json", json.dumps(identity, indent=1, sort_keys=True))
            for i in range(n):
                done[i], results[i] = records.read_checked(
                    _path(folder, i), _record_key(identity, i), what="ensemble")
                if consume is not None:
                    results[i] = None  # loaded again when its turn comes
        feed = None if consume is None else _InOrder(consume, results, folder, identity)
        try:
            _run(task, children, results, done, (folder, identity), workers, scheduler,
                 (options["progress"], options["desc"], options["unit"]), feed)
        except BaseException as exc:
            if interrupted(exc):
                # what is saved, counted on disk: an interrupt can land between a record's
                # atomic write and its done flag
                kept = (sum(done) if folder is None else
                        sum(_path(folder, i).is_file() for i in range(n)))
                desc = options["desc"]
                mark_progress(exc, kept, n, "realizations" + (f" ({desc})" if desc else ""))
            raise
    return results


class _InOrder:
    """Hands the results to ``consume`` in index order and forgets them: a result that
    finished ahead waits in ``results``; one saved before this run is read from
    ``folder`` when its turn comes."""

    def __init__(self, consume, results, folder, identity):
        self.consume, self.results = consume, results
        self.folder, self.identity = folder, identity
        self.next = 0

    def drain(self, done) -> None:
        while self.next < len(done) and done[self.next]:
            i = self.next
            result = self.results[i]
            if result is None:  # saved by an earlier run: read it now
                ok, result = records.read_checked(_path(self.folder, i),
                                                  _record_key(self.identity, i),
                                                  what="ensemble")
                if not ok:
                    raise RuntimeError(f"ensemble: the record of realization {i} changed on "
                                       f"disk during the run ({self.folder}); run again")
            self.results[i] = None
            self.next += 1
            self.consume(i, result)


def _run(task, children, results, done, store, workers, scheduler, bar_spec,
         feed=None) -> None:
    """Compute the realizations not ``done``, saving each as it finishes (``store`` is
    (folder, identity) of the records; folder None: not saved);
    ``bar_spec`` is (progress, desc, unit) of the bar; ``feed`` (an :class:`_InOrder`)
    takes the results in index order as they become available."""
    n = len(children)
    folder, identity = store
    todo = [i for i in range(n) if not done[i]]
    log.info("ensemble: %d of %d realizations loaded from %s, %d to compute",
             n - len(todo), n, folder, len(todo))
    progress, desc, unit = bar_spec
    bar = tqdm(total=n, initial=n - len(todo), desc=desc, disable=not progress, unit=unit,
               leave=False)

    def finish(i, result):
        results[i] = result
        if folder is not None:
            records.write_record(_path(folder, i), result, _record_key(identity, i))
        done[i] = True
        bar.update(1)
        if feed is not None:
            feed.drain(done)
        check_interrupt()  # a Ctrl-C that a library caught and ignored

    try:
        if feed is not None:
            feed.drain(done)
        if todo and scheduler is not None:
            _run_dask(task, children, todo, scheduler, finish)
        elif todo and workers > 1 and len(todo) > 1:
            _run_processes(task, children, todo, workers, finish, (desc, n, folder))
        else:
            for i in todo:
                finish(i, task(children[i], i))
    finally:
        bar.close()


def _context(task):
    """The forkserver context, its server preloading gnet and the task's module (only
    the first call in a process sets the preload: the server is started once); its
    first preload, :mod:`gnet._forkserver`, makes the server die with this process."""
    if "forkserver" not in multiprocessing.get_all_start_methods():
        return multiprocessing.get_context("spawn")
    ctx = multiprocessing.get_context("forkserver")
    module = getattr(getattr(task, "func", task), "__module__", None)
    preload = ["gnet._forkserver", "gnet.analysis.tables"]
    if module and module != "__main__" and module not in preload:
        preload.append(module)
    ctx.set_forkserver_preload(preload)
    return ctx


class WorkerDied(ChildProcessError):
    """A worker process of :func:`run` ended without a result (killed by a signal, such
    as the kernel's out-of-memory killer's SIGKILL, or crashed): the message names the
    run (``desc``), the realizations it was computing and how it ended; the finished
    realizations are saved (with ``out``), so that running again resumes."""


#: In a worker process: the queue on which it announces (pid, index) of each realization
#: it starts (:func:`_worker_start`), so that the parent can name the realization of a
#: worker that dies.
_started: list = []


def _announced(task, ss, index):
    """Run ``task(ss, index)`` in a worker, first telling the parent which realization this
    process computes."""
    import os

    if _started:
        _started[0].put((os.getpid(), index))
    return task(ss, index)


def _worker_start(parent: int, roots: list, started=None) -> None:
    """Worker initializer. Ctrl-C (SIGINT to the whole process group) is for the parent,
    which stops the workers itself; the worker dies with the parent (:func:`_die_with`);
    it guards the parent's output folders (``roots``, :func:`gnet._files.add_root`) and
    writes a file only while the parent lives (:func:`gnet._files.set_parent`); it
    announces each realization it starts on ``started`` (:func:`_announced`)."""
    if started is not None:
        _started[:] = [started]
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    for lexical, resolved in roots:
        add_root(lexical, resolved)
    set_parent(parent)
    _die_with(parent)


def _die_with(parent: int) -> None:
    """Kill this process (SIGKILL) when the process ``parent`` ends, however it ends: the
    kernel's parent-death signal (``prctl(PR_SET_PDEATHSIG)``, Linux) covers the death of
    the forkserver that forked this worker, and a watchdog thread waiting on ``parent``
    (a pidfd, or polling its pid every 0.2 s) the death of the run's process."""
    import ctypes
    import os
    import select
    import threading
    import time

    with contextlib.suppress(OSError, AttributeError):
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, int(signal.SIGKILL), 0, 0, 0)  # 1 = PR_SET_PDEATHSIG
    try:
        pidfd = os.pidfd_open(parent)
    except (AttributeError, OSError):
        pidfd = None
    if not parent_alive():  # it died before we could watch it
        os.kill(os.getpid(), signal.SIGKILL)

    def watch():
        if pidfd is not None:
            select.select([pidfd], [], [])
        else:
            while parent_alive():
                time.sleep(0.2)
        os.kill(os.getpid(), signal.SIGKILL)

    threading.Thread(target=watch, name="gnet-parent-watchdog", daemon=True).start()


@contextlib.contextmanager
def _no_sigint_in_children():
    """Hold a Ctrl-C back while the pool starts its processes, and raise it after: SIGINT
    is blocked in this thread, so that the forkserver and the workers inherit the blocked
    mask (a Ctrl-C never lands in their start-up, imports or unpickling, as a traceback of
    their own), and the handler only notes it, so that the KeyboardInterrupt comes once
    every started process is known to the pool, which then stops them all."""
    import threading

    found = signal.getsignal(signal.SIGINT)
    if threading.current_thread() is not threading.main_thread() or not hasattr(
            signal, "pthread_sigmask") or found is signal.SIG_IGN:
        yield  # started with SIGINT ignored: it stays ignored, and the children inherit it
        return
    caught = []

    def hold(*_):
        caught.append(True)
        note_sigint()

    if found is not None:  # not Python's handler (a C library's): left in place
        signal.signal(signal.SIGINT, hold)  # a Ctrl-C pending here goes to `found`
    old_mask = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old_mask)  # a held Ctrl-C: `hold`
        if found is not None:
            signal.signal(signal.SIGINT, found)  # `hold` never raises: always restored
    if caught:
        raise KeyboardInterrupt


@contextlib.contextmanager
def _forkserver_parent():
    """Name this process in the environment while the pool starts (and with it, the first
    time, the forkserver): :mod:`gnet._forkserver` then makes the server die with it.
    Processes started later (a ``gnet`` command run by this one) do not inherit it."""
    import os

    from gnet._forkserver import PARENT

    old = os.environ.get(PARENT)
    os.environ[PARENT] = str(os.getpid())
    try:
        yield
    finally:
        if old is None:
            os.environ.pop(PARENT, None)
        else:
            os.environ[PARENT] = old


def _run_processes(task, children, todo, workers, finish, about=None) -> None:
    import functools
    import os
    from concurrent.futures.process import BrokenProcessPool

    ctx = _context(task)
    seen = _Announcements(ctx.SimpleQueue())
    init = (os.getpid(), held_roots(), seen.queue)
    pool, pending = None, {}
    try:
        with _no_sigint_in_children(), _forkserver_parent():
            pool = ProcessPoolExecutor(max_workers=min(workers, len(todo)), mp_context=ctx,
                                       initializer=_worker_start, initargs=init)
            call = functools.partial(_announced, task)
            pending = {pool.submit(call, children[i], i): i for i in todo}
        while pending:
            finished, _ = wait(pending, return_when=FIRST_COMPLETED)
            seen.drain()  # never let the announcements fill the pipe
            for fut in finished:
                i = pending.pop(fut)
                finish(i, fut.result())
    except BrokenProcessPool:  # from a result, or from submit when a worker died at once
        error = _worker_died(pool, seen, about)
        _stop(pool, now=False)
        raise error from None
    except BaseException as exc:
        if interrupted(exc):
            _release_conditions(pending)
        if pool is not None:
            _stop(pool, now=interrupted(exc))
        raise
    pool.shutdown(wait=True)


def _release_conditions(futures) -> None:
    """Release the futures' locks that this thread still holds: a Ctrl-C that lands in
    ``concurrent.futures.wait`` while it takes the lock of every pending future (or just
    after a ``with`` statement took one, before its block began) leaves them taken, and
    the pool's manager thread then waits forever to complete or cancel that future, which
    Python joins at exit: the run hung after its line, its workers alive and idle."""
    for fut in futures:
        cond = getattr(fut, "_condition", None)
        with contextlib.suppress(Exception):
            while cond._is_owned():
                cond.release()


class _Announcements:
    """The parent's side of the workers' (pid, index) announcements (:func:`_announced`):
    the last realization each worker process started."""

    def __init__(self, queue):
        self.queue, self.last = queue, {}

    def drain(self) -> None:
        with contextlib.suppress(OSError, EOFError):
            while not self.queue.empty():
                pid, index = self.queue.get()
                self.last[pid] = index


def _signal_name(code) -> str:
    """How a process with exit code ``code`` ended, in words."""
    if code is None:
        return "did not end"
    if code >= 0:
        return f"ended with exit status {code}"
    try:
        name = signal.Signals(-code).name
    except ValueError:
        return f"was killed by signal {-code}"
    why = {"SIGKILL": " (sent by the kernel's out-of-memory killer, see dmesg, or a kill -9)",
           "SIGSEGV": " (a crash in compiled code)",
           "SIGBUS": " (a crash in compiled code, or a memory-mapped file that changed)",
           "SIGABRT": " (an abort in compiled code)"}.get(name, "")
    return f"was killed by {name}{why}"


def _worker_died(pool, seen: _Announcements, about) -> WorkerDied:
    """The error of a broken pool: which worker ended, how, and the realization it was
    computing; ``about`` is (desc, n, folder) of the run."""
    procs = dict(getattr(pool, "_processes", None) or {})
    pool.shutdown(wait=True)  # the pool stops its other workers (SIGTERM): let them end
    for proc in procs.values():
        with contextlib.suppress(Exception):
            proc.join(5)
    seen.drain()
    codes = {pid: proc.exitcode for pid, proc in procs.items()}
    dead = {pid: c for pid, c in codes.items() if c != -signal.SIGTERM} or codes
    desc, n, folder = about or (None, None, None)
    what = [f"worker {pid}, computing "
            + (f"realization {seen.last[pid]}" if pid in seen.last else "no realization yet")
            + f", {_signal_name(code)}" for pid, code in sorted(dead.items())]
    where = (f"the finished realizations are saved in {folder}: run it again to resume"
             if folder is not None else "nothing was saved (no out=): run it again")
    return WorkerDied(f"{desc or 'ensemble'}: a worker process died and the run"
                      + (f" of {n} realizations" if n else "") + " stopped: "
                      + "; ".join(what) + f"; {where}")


def _stop(pool, *, now: bool) -> None:
    """Cancel what has not started; on an interruption, end the running workers now
    (not after their realization) and wait for them, so none outlives the folder lock."""
    # the processes first: shutdown() drops the pool's own list of them (pool._processes =
    # None), after which none was terminated and the run hung at exit, its line printed,
    # waiting for its workers (seen with --workers 2 under load); terminated before the
    # futures are cancelled (the other order printed an InvalidStateError traceback)
    procs = list((getattr(pool, "_processes", None) or {}).values())
    results = getattr(pool, "_result_queue", None)  # dropped by shutdown() too
    if now:
        for proc in procs:
            with contextlib.suppress(Exception):
                proc.terminate()
    pool.shutdown(wait=False, cancel_futures=True)
    for proc in procs:
        with contextlib.suppress(Exception):
            proc.join()
    if now and results is not None:
        # a worker terminated while it sent its result (a realization's fields: megabytes
        # through a 64 kB pipe) leaves the pool's manager thread waiting for the rest of
        # the message, and the interpreter joins that thread at exit: the run hung after
        # its line. The workers are gone; the pipe's one writer left is this process's
        # own end, so closing it ends the wait (EOF: the pool ends as broken, silently)
        with contextlib.suppress(Exception):
            results._writer.close()


def _dask_task(task, guard, ss, index):
    """``task(ss, index)`` on a Dask worker, its writes guarded as a local worker's are
    (:func:`gnet._files.task_guard`): none leaves the run's output folders, and none is
    renamed into place once the run's process has ended (checked when the worker runs on
    the run's machine). The worker itself is not made to die with the run: the scheduler
    owns its lifetime (it serves other clients), and forgets the tasks of a client that
    is gone; a task already running runs to its end, writing nothing."""
    roots, identity = guard
    with task_guard(roots, identity):
        return task(ss, index)


def _run_dask(task, children, todo, scheduler, finish) -> None:
    try:
        from distributed import Client, as_completed
    except ImportError:  # pragma: no cover - distributed is a test dependency
        raise ValueError("scheduler: running on a Dask cluster needs the 'distributed' "
                         "package (pip install gnet[dask])") from None
    own = not isinstance(scheduler, Client)
    if own and not isinstance(scheduler, str):
        raise ValueError(f"scheduler: expected an address such as 'tcp://127.0.0.1:8786' or a "
                         f"distributed.Client, got {scheduler!r}")
    try:
        client = Client(scheduler, timeout=10) if own else scheduler
    except OSError as exc:
        raise ValueError(f"scheduler: cannot connect to {scheduler!r} ({exc})") from None
    guard = (task_roots(), run_identity())  # what a task writes: as a local worker's
    try:
        futures = {client.submit(_dask_task, task, guard, children[i], i, pure=False): i
                   for i in todo}
        for fut in as_completed(futures):
            finish(futures[fut], fut.result())
    finally:
        if own:
            client.close()

"""Output folders: atomic file writes, one writer per folder, interruptions.

* Atomic writes (:func:`atomic_path`): a writer writes into a temporary file
  ``.NAME.XXXXXXXX.tmp`` in the destination folder and renames it over the destination
  when it is complete (``os.replace`` is atomic on POSIX and Windows), so an interrupted
  run never leaves a half-written table behind.
* One writer per folder (:func:`folder_lock`): a run holds an exclusive OS-level lock on
  its output folder (the file ``DIR/.gnet.lock``, locked with the ``filelock`` package:
  ``flock`` on POSIX, ``msvcrt.locking`` on Windows; the kernel releases it when the
  process ends, however it ends, so a killed run leaves no stale lock). A second run on
  the folder is refused at once. Taking the lock removes the temporary files a killed
  run left behind.
* No write leaves the output folder (:func:`check_inside`): while a run holds the lock of
  its folder (or, in a worker process, was given it, :func:`add_root`), every path
  :func:`atomic_path` and :func:`ensure_out_dir` write is resolved, and one that a
  directory symlink inside the folder leads outside it is refused
  (:class:`OutsideOutError`, naming the link and the command that removes it); a file
  symlink at an output path is replaced by the new file, never written through.
* Interruptions (:func:`interrupted`, :func:`mark_progress`): a long loop that is
  interrupted (Ctrl-C) notes on the exception how far it got, for the one-line message
  of the ``gnet`` command.
* Hints that are commands (:func:`command_with`): the ``gnet`` command records its
  arguments (:data:`COMMAND`), so that a warning's advice is the same command with the
  missing option added, which works as printed.
"""

from __future__ import annotations

import contextlib
import contextvars
import functools
import gzip
import json
import logging
import os
import re
import shlex
import shutil
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path

log = logging.getLogger(__name__)

#: Name of the lock file :func:`folder_lock` keeps in an output folder.
LOCK_NAME = ".gnet.lock"
# the names mkstemp gives in atomic_path: "." + NAME + "." + 8 characters + ".tmp"
_TEMPORARY = re.compile(r"^\..+\.[a-z0-9_]{8}\.tmp$")
_held: dict[Path, list] = {}  # folder -> [FileLock, depth, created, lexical] of held locks
_roots: list[tuple[str, str]] = []  # (lexical, resolved) folders given by add_root (workers)
_parent: list = []  # [pid, pidfd or None] of the run's process, in a worker (set_parent)

_UMASK = os.umask(0)
os.umask(_UMASK)


@contextlib.contextmanager
def atomic_path(path):
    """Yield a temporary path next to ``path``; rename it onto ``path`` on success.

    On an exception the temporary file is removed and ``path`` is left untouched; an
    OSError of the write that names no file (a full disk: "No space left on device") is
    raised again with the same errno, naming ``path``.
    """
    path = Path(path)
    if path.is_dir():
        raise ValueError(f"{str(path)!r} is a folder; give a file path to write to")
    check_inside(path.parent)
    ensure_out_dir(path.parent)
    tmp = None
    try:  # from here on an interruption (Ctrl-C) removes the temporary file
        with sigint_held():  # the file made and its name known are one step for a Ctrl-C
            fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
        os.close(fd)
        os.chmod(tmp, 0o666 & ~_UMASK)  # mkstemp makes 0600; give the mode a plain open would
        yield Path(tmp)
        if not parent_alive():  # a worker whose run is gone: the folder is not its to write
            os.unlink(tmp)
            if _task.get() is not None:  # a Dask task: its worker is the scheduler's
                raise RunGoneError(f"{path}: the gnet run that started this task has ended "
                                   "(its process is gone, and with it the folder's lock); "
                                   "nothing was written")
            os.kill(os.getpid(), 9)  # SIGKILL
        os.replace(tmp, path)
    except BaseException as exc:
        with sigint_held(), contextlib.suppress(FileNotFoundError, TypeError):
            os.unlink(tmp)  # a second Ctrl-C lands after it (TypeError: no file made yet)
        if _names_no_output(exc, tmp):  # a failed write (ENOSPC, EIO, EDQUOT)
            raise OSError(exc.errno, f"{exc.strerror or exc}: could not write {str(path)!r} "
                          "(nothing was replaced); free space on that disk or choose another "
                          "output folder") from exc
        raise


def temporary_beside(path, *, folder: bool = False) -> Path:
    """A new temporary file (or, with ``folder``, folder) ``.NAME.XXXXXXXX.tmp`` beside
    ``path``, with the mode a plain open (mkdir) would give, for a writer that fills it
    over time and then calls :func:`replace_path` (:func:`atomic_path` for one go);
    :func:`folder_lock` removes those an interrupted run left behind."""
    path = Path(path)
    if path.is_dir() and not folder:
        raise ValueError(f"{str(path)!r} is a folder; give a file path to write to")
    ensure_out_dir(path.parent)
    if folder:
        tmp = tempfile.mkdtemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
        os.chmod(tmp, 0o777 & ~_UMASK)
    else:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
        os.close(fd)
        os.chmod(tmp, 0o666 & ~_UMASK)
    return Path(tmp)


def replace_path(tmp, path) -> Path:
    """Put the finished temporary ``tmp`` (:func:`temporary_beside`) in place of ``path``:
    ``os.replace`` for a file; a folder replaces a folder (the old one removed first)."""
    tmp, path = Path(tmp), Path(path)
    if tmp.is_dir() and path.exists():
        old = temporary_beside(path, folder=True)
        os.rmdir(old)
        os.replace(path, old)  # out of the way first, then removed: no half-state
        os.replace(tmp, path)
        shutil.rmtree(old, ignore_errors=True)
        return path
    os.replace(tmp, path)
    return path


@contextlib.contextmanager
def sigint_held():
    """Hold SIGINT back for the block: a Ctrl-C meanwhile raises its KeyboardInterrupt
    just after the block, not inside it. SIGINT is blocked in this thread and, in the main
    thread, Python's handler is replaced by one that only notes the Ctrl-C: blocking alone
    does not hold it back once another thread exists (a progress bar's monitor): the
    kernel gives the signal to that thread, and Python still runs the handler in the main
    thread at once. The Ctrl-C noted is handed to the handler found, after the block. A
    no-op where the platform has no ``pthread_sigmask``."""
    import signal
    import threading

    if not hasattr(signal, "pthread_sigmask"):
        yield
        return
    found = signal.getsignal(signal.SIGINT)
    swap = callable(found) and threading.current_thread() is threading.main_thread()
    held = []
    if swap:
        signal.signal(signal.SIGINT, lambda *_: held.append(True))
    old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)  # one blocked meanwhile: noted
        if swap:
            _restore_sigint(found)
            if held:  # raised here, after the block (sigint_watch's handler notes it)
                found(signal.SIGINT, None)


def _names_no_output(exc: BaseException, tmp: str) -> bool:
    """Whether ``exc`` is an OSError with an errno that names no file, or only the
    temporary one ``tmp`` (what the OS gives for a full disk)."""
    return (isinstance(exc, OSError) and exc.errno is not None
            and (exc.filename is None or str(exc.filename) == tmp))


def write_text(path, text: str) -> Path:
    """Write ``text`` to ``path`` atomically and return the path; a ``.gz`` suffix
    compresses it with gzip."""
    path = Path(path)
    with atomic_path(path) as tmp:
        if path.suffix == ".gz":
            with gzip.open(tmp, "wt") as fh:
                fh.write(text)
        else:
            Path(tmp).write_text(text)
    return path


def write_frame(frame, path, **to_csv_kwargs) -> Path:
    """Write a pandas DataFrame as CSV atomically (no index unless asked)."""
    to_csv_kwargs.setdefault("index", False)
    with atomic_path(path) as tmp:
        frame.to_csv(tmp, **to_csv_kwargs)
    return Path(path)


def ensure_out_dir(out) -> Path:
    """Create the output folder ``out``; a clear error if it exists as a file."""
    out = Path(out)
    check_inside(out)
    if out.exists() and not out.is_dir():
        raise ValueError(f"out: {str(out)!r} exists and is not a folder; give a folder path")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:  # a parent that is a file, no permission, read-only disk
        raise ValueError(f"out: cannot create the folder {str(out)!r} ({exc.strerror}); "
                         "give a folder path that can be created") from None
    return out


def read_run_json(path) -> dict | None:
    """The JSON object a run wrote at ``path`` (e.g. ``run.json``) to say what the folder
    holds, or None when there is none; a file that is not a JSON object is a ValueError
    saying how to get past it."""
    import json

    path = Path(path)
    if not path.is_file():
        return None
    try:
        info = json.loads(path.read_text())
    except (ValueError, RecursionError):  # JSONDecodeError, UnicodeDecodeError
        info = None
    if not isinstance(info, dict):
        raise ValueError(f"out: {str(path)!r} is not valid JSON; delete it or use another "
                         "--out folder")
    return info


def json_default(obj):
    """``json.dumps(default=...)`` for numpy scalars and arrays in metadata."""
    import numpy as np

    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    raise TypeError(f"meta: {type(obj).__name__} is not JSON-serializable")


class OutsideOutError(ValueError):
    """An output path that a directory symlink inside the output folder leads outside it
    (see :func:`check_inside`)."""


def _under(path: str, folder: str) -> bool:
    return path == folder or path.startswith(folder.rstrip(os.sep) + os.sep)


def add_root(lexical: str, resolved: str) -> None:
    """Guard the output folder (``lexical``: its absolute path as given, ``resolved``: its
    real path) in this process as if it held its lock: a worker process of a run calls it
    with its parent's folders, so that its writes are checked like the parent's."""
    _roots.append((lexical, resolved))


def set_parent(pid: int) -> None:
    """In a worker process: the pid of the run's process, which holds the folder lock;
    :func:`atomic_path` renames a file into place only while it lives (:func:`parent_alive`),
    so that a worker of a killed run never writes beside the next run."""
    try:
        fd = os.pidfd_open(pid)
    except (AttributeError, OSError):
        fd = None
    _parent[:] = [pid, fd]


def parent_alive() -> bool:
    """False in a worker whose run's process (:func:`set_parent`) has ended, or in a Dask
    task (:func:`task_guard`) whose run's process on this machine has ended; else True."""
    guard = _task.get()
    if guard is not None and guard[1] is not None:
        return run_alive(guard[1]) is not False
    if not _parent:
        return True
    import select

    pid, fd = _parent
    if fd is not None:
        return not select.select([fd], [], [], 0)[0]
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        pass
    return True


def held_roots() -> list[tuple[str, str]]:
    """The (lexical, resolved) output folders this process guards: those whose lock it
    holds, those given by :func:`add_root` (the arguments of a worker's initializer) and,
    in a Dask task, its run's (:func:`task_guard`)."""
    guard = _task.get()
    return ([(entry[3], str(folder)) for folder, entry in _held.items()] + list(_roots)
            + (list(guard[0]) if guard is not None else []))


class RunGoneError(RuntimeError):
    """A Dask task's write refused: the run's process that started the task has ended
    (see :func:`task_guard`)."""


# (roots, run identity or None) of the Dask task this thread runs (task_guard), else None
_task: contextvars.ContextVar = contextvars.ContextVar("gnet_dask_task", default=None)


def _proc_text(path: str) -> str | None:
    try:
        with open(path) as fh:
            return fh.read()
    except OSError:
        return None


def _start_time(pid: int) -> str | None:
    """The start time of process ``pid`` (``/proc/PID/stat`` field 22, clock ticks since
    boot), which tells it from a later process given the same pid; None if it is gone."""
    stat = _proc_text(f"/proc/{pid}/stat")
    return None if stat is None else stat.rsplit(")", 1)[-1].split()[19]


def _machine() -> tuple | None:
    """This kernel's boot id and pid namespace: two processes with the same see the same
    pids (None where there is no ``/proc``)."""
    boot = _proc_text("/proc/sys/kernel/random/boot_id")
    try:
        namespace = os.stat("/proc/self/ns/pid").st_ino
    except OSError:
        return None
    return None if boot is None else (boot.strip(), namespace)


def run_identity() -> dict | None:
    """This process as a Dask task can recognise it (:func:`run_alive`): the machine
    (boot id, pid namespace), the pid and its start time; None without ``/proc``."""
    machine, start = _machine(), _start_time(os.getpid())
    if machine is None or start is None:
        return None
    return {"machine": list(machine), "pid": os.getpid(), "start": start}


def run_alive(identity: dict) -> bool | None:
    """Whether the process ``identity`` (:func:`run_identity`) still runs: True or False
    on its machine, None elsewhere (another host or container: its pids mean nothing
    here, so nothing can be said)."""
    machine = _machine()
    if machine is None or list(machine) != list(identity["machine"]):
        return None
    return _start_time(identity["pid"]) == identity["start"]


def task_roots() -> list[str]:
    """The output folders (absolute, as given) that a Dask task of this run guards
    (:func:`task_guard`): those this process holds, and those it was given."""
    return [lexical for lexical, _ in held_roots()]


@contextlib.contextmanager
def task_guard(roots, identity):
    """For the ``with`` block, in this thread (a Dask task's): the run's output folders
    ``roots`` (absolute paths; each resolved here, on the worker's machine) are guarded as
    the run guards them (:func:`check_inside`: no write leaves them through a directory
    symlink), and a file is renamed into place only while the run's process ``identity``
    (:func:`run_identity`, or None: not checked) lives, when it runs on this machine;
    once it has ended, the write raises :class:`RunGoneError` (the worker is the Dask
    scheduler's, so it is not killed as a local worker is)."""
    token = _task.set((tuple((r, os.path.realpath(r)) for r in roots), identity))
    try:
        yield
    finally:
        _task.reset(token)


def check_inside(path) -> None:
    """Refuse (:class:`OutsideOutError`) a path to be written that lies, as written, in a
    guarded output folder (:func:`held_roots`) but whose real path is outside it: a
    directory symlink inside the folder (``tables/``, ``realizations/<id>/``,
    ``stageKK_xR/``, ...) points elsewhere. The message names the link and the command that
    removes it; gnet then recreates the folder in its place. Paths outside every guarded
    folder are not checked (a library call without an output folder)."""
    import shlex

    lexical = os.path.abspath(path)
    for root, real_root in held_roots():
        if not _under(lexical, root):
            continue
        real = os.path.realpath(lexical)
        if _under(real, real_root):
            return
        link, parts = root, Path(lexical).relative_to(root).parts
        for part in parts:  # the first component whose real path leaves the folder
            link = os.path.join(link, part)
            if not _under(os.path.realpath(link), real_root):
                break
        target = os.path.realpath(link)
        kind = "a symbolic link" if os.path.islink(link) else "a path"
        raise OutsideOutError(
            f"out: {link} is {kind} to {target}, outside the output folder {root}; gnet "
            f"writes nothing outside it: remove the link (rm {shlex.quote(link)}) and rerun, "
            "or choose another --out")


class FolderBusyError(ValueError):
    """Another process holds the lock of an output folder (see :func:`folder_lock`)."""


@contextlib.contextmanager
def folder_lock(out):
    """Hold the exclusive lock of the output folder ``out`` (created) for a ``with`` block.

    The lock is ``out/.gnet.lock``, an OS-level lock (``filelock``) that the kernel
    releases when the process dies. Nested use in one process (``gnet paper`` calling
    :func:`gnet.ensemble.run` on the same folder) is re-entrant. When the lock is taken
    (outermost level), the temporary files of interrupted atomic writes
    (``.NAME.XXXXXXXX.tmp``) anywhere under ``out`` are removed: only a writer holding the
    lock makes them. A folder the lock created is removed again if the block leaves nothing
    in it (a run refused on its arguments leaves no empty ``--out`` behind).

    Yields
    ------
    Path
        The folder.

    Raises
    ------
    FolderBusyError
        Another process holds the lock (a ValueError: the ``gnet`` command prints it).
    """
    import filelock

    created = not Path(out).exists()
    folder = ensure_out_dir(out).resolve()
    entry = _held.get(folder)
    if entry is None:
        lock = filelock.FileLock(folder / LOCK_NAME, timeout=0, thread_local=False)
        try:
            lock.acquire()
        except filelock.Timeout:
            raise FolderBusyError(
                f"another gnet run is writing to {str(out)} (lock file "
                f"{folder / LOCK_NAME}); wait for it or choose another --out") from None
        entry = _held[folder] = [lock, 0, created, os.path.abspath(out)]
        try:
            remove_temporaries(folder)
        except BaseException:
            del _held[folder]
            lock.release()
            raise
    entry[1] += 1
    try:
        yield Path(out)
    finally:
        entry[1] -= 1
        if entry[1] == 0:
            del _held[folder]
            empty = entry[2] and [p.name for p in folder.iterdir()] == [LOCK_NAME]
            if empty:
                (folder / LOCK_NAME).unlink()
            entry[0].release()
            if empty:
                with contextlib.suppress(OSError):  # someone wrote into it meanwhile
                    folder.rmdir()


def remove_temporaries(folder) -> int:
    """Remove the temporary files of interrupted atomic writes under ``folder`` (call it
    only while holding the folder's lock); returns how many were removed."""
    removed = 0
    for root, dirs, files in os.walk(folder):
        for name in [d for d in dirs if _TEMPORARY.match(d)]:  # a partitioned table's
            shutil.rmtree(os.path.join(root, name), ignore_errors=True)
            dirs.remove(name)
            removed += 1
        for name in files:
            if _TEMPORARY.match(name):
                with contextlib.suppress(FileNotFoundError):
                    os.unlink(os.path.join(root, name))
                    removed += 1
    if removed:
        log.info("removed %d temporary file(s) of an interrupted run under %s", removed, folder)
    return removed


_sigints: list = []  # [Ctrl-Cs seen] while the gnet command watches (sigint_watch), else []
_watching: list = []


@contextlib.contextmanager
def sigint_watch():
    """For the ``with`` block (the ``gnet`` command), a SIGINT handler (main thread only)
    that notes each Ctrl-C and raises KeyboardInterrupt as Python's does. A library that
    catches the KeyboardInterrupt and carries on (matplotlib's first import warns and goes
    on) cannot swallow it: :func:`check_interrupt` raises it again at the next
    checkpoint, and the command ends with "interrupted" and 130 however the run ends. A
    KeyboardInterrupt raised inside a finalizer (``__del__``), which Python can only print
    as "Exception ignored in ...", is dropped silently instead: it is noted, and the next
    checkpoint raises it.

    The handler found is restored on the way out, whatever happened (a Ctrl-C during the
    restore included). A process started with SIGINT ignored (``SIG_IGN``: a background
    job of a shell script, ``cmd &``, as POSIX shells start them) keeps ignoring it, as
    Python itself does, for the whole run; so does a process whose SIGINT handler is not
    Python's (a C library's): the block then changes nothing."""
    import signal
    import threading

    found = signal.getsignal(signal.SIGINT)
    if threading.current_thread() is not threading.main_thread() or found in (
            signal.SIG_IGN, None):
        yield
        return

    def handler(signum, frame):
        note_sigint()
        raise KeyboardInterrupt

    def unraisable(info):
        if not (isinstance(info.exc_value, KeyboardInterrupt) and _sigints):
            previous(info)

    previous = sys.unraisablehook
    _sigints.clear()
    try:
        _watching.append(True)
        signal.signal(signal.SIGINT, handler)  # a Ctrl-C pending here goes to `found`
        sys.unraisablehook = unraisable
        yield
    finally:
        _restore_sigint(found)
        sys.unraisablehook = previous
        if _watching:
            _watching.pop()
        if not _watching:
            _sigints.clear()


def _restore_sigint(handler) -> None:
    """Set ``handler`` for SIGINT even if a Ctrl-C arrives meanwhile: ``signal.signal``
    first runs the current handler for a pending signal, which raises (it is noted, and
    the command is ending anyway)."""
    import signal

    while True:
        try:
            signal.signal(signal.SIGINT, handler)
            return
        except KeyboardInterrupt:
            continue


def note_sigint() -> None:
    """Note a Ctrl-C while :func:`sigint_watch` is on (for a handler that holds one
    back); a no-op otherwise."""
    if _watching:
        _sigints.append(True)


def sigint_seen() -> bool:
    """Whether a Ctrl-C reached the ``gnet`` command's handler (:func:`sigint_watch`)."""
    return bool(_sigints)


def check_interrupt() -> None:
    """Raise KeyboardInterrupt if a Ctrl-C was seen (:func:`sigint_watch`): called where
    a run saves a result or a figure, so that a Ctrl-C another library caught stops it."""
    if _sigints:
        raise KeyboardInterrupt


def interrupted(exc: BaseException) -> bool:
    """Whether ``exc`` is a Ctrl-C (KeyboardInterrupt) or was caused by one: numba's
    compiled code re-raises a KeyboardInterrupt that arrives inside it as a SystemError."""
    seen = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, KeyboardInterrupt):
            return True
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return False


def mark_progress(exc: BaseException, done: int, total: int, what: str) -> None:
    """Note on an interruption ``exc`` that ``done`` of ``total`` ``what`` (e.g.
    "realizations") are finished and saved; an outer loop's note comes first, the inner
    one follows in parentheses. The ``gnet`` command prints it as "interrupted; N of M
    what done, rerun the same command to resume"."""
    inner = getattr(exc, "gnet_progress", None)
    exc.gnet_progress = f"{done} of {total} {what} done" + (f" ({inner})" if inner else "")


def one_writer(what: str, progress: Callable[[Path, tuple, dict], tuple[int, int]]):
    """Decorate a pipeline ``run(out, ...)`` (``gnet paper``, the studies) so that it runs
    holding the lock of ``out`` (:func:`folder_lock`: a second run on the folder is refused
    at once); on an interruption, the error says how many of its pieces (``what``) are
    saved (:func:`mark_progress`): ``progress(out, args, kwargs)`` gives (done, total),
    total 0 for a call whose options are bad (then nothing is said)."""
    def wrap(study):
        @functools.wraps(study)
        def locked(out, *args, **kwargs):
            with folder_lock(out):
                try:
                    return study(out, *args, **kwargs)
                except BaseException as exc:
                    if interrupted(exc):
                        done, total = progress(Path(out), args, kwargs)
                        if total:
                            mark_progress(exc, done, total, what)
                    raise
        return locked
    return wrap


#: The arguments of the running ``gnet`` command (after ``gnet``), set by
#: :func:`gnet.cli.main`; None in library use.
COMMAND: contextvars.ContextVar = contextvars.ContextVar("gnet_command", default=None)
#: The same arguments as JSON in the environment, for the command's worker processes.
COMMAND_ENV = "GNET_COMMAND"


def command_with(*option: str, keyword: str) -> str:
    """The advice to add ``option`` (e.g. ``"--wall-types", "2"``): within a ``gnet``
    command, that command with the option appended, quoted for a POSIX shell ("rerun as:
    gnet analyze RUN --wall-types 2"); in library use, the reader's ``keyword`` ("pass
    wall_types=[2]")."""
    args = COMMAND.get()
    if args is None and os.environ.get(COMMAND_ENV):  # a worker process of the command
        try:
            args = [str(a) for a in json.loads(os.environ[COMMAND_ENV])]
        except (ValueError, TypeError):
            args = None
    if args is None:
        return f"pass {keyword}"
    return "rerun as: " + shlex.join(["gnet", *args, *option])

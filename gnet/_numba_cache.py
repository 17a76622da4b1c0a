"""numba's on-disk cache of compiled code (``cache=True``), made safe for processes that
save at the same time.

numba (0.68) saves a compiled signature of a function by reading the function's index
file, choosing a data file name not yet in it, writing the index, then writing the data
(``numba.core.caching.IndexDataCacheFile.save``); loading reads the index, then the data
file it names, without checking that the data is that signature's. Each file is written
atomically, but the sequence is not: two processes that compile two signatures of one
function at once (gnet's worker processes do, e.g. a read-only array in one and a
writable one in the other) can both read the same index, both choose ``.1.nbc``, and
leave the index of one beside the data of the other. Every later process then runs the
machine code of another signature: wrong numbers, or a crash (SIGSEGV) when the
argument types differ in layout, and a worker killed that way breaks its process pool.
It stays so until the source file changes.

:func:`install` wraps ``save`` in an exclusive and ``load`` in a shared ``flock`` on a
file beside the index (``<index>.lock``), so that a save is whole before another process
reads or saves that function's cache. ``gnet/__init__`` installs it (through
:func:`install_on_import` when numba is not imported yet), so every gnet process, the
forkserver and its workers included, takes the lock. Where ``fcntl`` or numba's class is
missing it does nothing.

It also sets numba's cache folder when there would be none (:func:`numba_cache_fallback`).
This module loads only small standard modules (no logging, tempfile or shutil), so that
``import gnet`` runs few statements of gnet's own: the ``gnet`` command is inside its
Ctrl-C handling (:mod:`gnet.__main__`) right after it.
"""

from __future__ import annotations

import contextlib
import functools
import os
import sys

try:
    import fcntl
except ImportError:  # pragma: no cover - not POSIX
    fcntl = None

#: The module whose class :func:`install` wraps.
CACHING = "numba.core.caching"


@contextlib.contextmanager
def _locked(cache_file, exclusive: bool):
    """Hold the lock beside ``cache_file``'s index (none if it cannot be opened: a cache
    folder not made yet, or read-only, where nothing is saved)."""
    path = getattr(cache_file, "_index_path", None)
    fd = None
    if fcntl is not None and path is not None:
        with contextlib.suppress(OSError):
            fd = os.open(f"{path}.lock", os.O_RDWR | os.O_CREAT, 0o666)
    try:
        if fd is not None:
            fcntl.flock(fd, fcntl.LOCK_EX if exclusive else fcntl.LOCK_SH)
        yield
    finally:
        if fd is not None:
            os.close(fd)  # releases the lock


def install(caching=None) -> bool:
    """Wrap ``IndexDataCacheFile.save`` and ``load`` of ``caching`` (default the imported
    :data:`CACHING` module) in the lock; True when they are (now or before)."""
    caching = sys.modules.get(CACHING) if caching is None else caching
    cls = getattr(caching, "IndexDataCacheFile", None)
    if cls is None or fcntl is None or not (hasattr(cls, "save") and hasattr(cls, "load")):
        return False
    if getattr(cls, "_gnet_locked", False):
        return True
    save, load = cls.save, cls.load

    @functools.wraps(save)
    def locked_save(self, key, data):
        with _locked(self, exclusive=True):
            return save(self, key, data)

    @functools.wraps(load)
    def locked_load(self, key):
        with _locked(self, exclusive=False):
            return load(self, key)

    cls.save, cls.load, cls._gnet_locked = locked_save, locked_load, True
    return True


class _OnImport:  # a meta path finder (importlib.abc would load tempfile, shutil, ...)
    """Finds nothing itself: when :data:`CACHING` is about to be imported, it lets the
    other finders find it and makes its loader call :func:`install` once it has run."""

    def find_spec(self, fullname, path, target=None):
        if fullname != CACHING:
            return None
        sys.meta_path.remove(self)
        for finder in sys.meta_path:
            spec = getattr(finder, "find_spec", lambda *a: None)(fullname, path, target)
            if spec is not None and spec.loader is not None:
                spec.loader.exec_module = functools.partial(_run_then_install,
                                                            spec.loader.exec_module)
                return spec
        return None


def _run_then_install(exec_module, module) -> None:
    exec_module(module)
    install(module)


def install_on_import() -> None:
    """:func:`install` now if numba's cache module is imported, else as soon as it is."""
    if CACHING in sys.modules:
        install()
    elif not any(isinstance(f, _OnImport) for f in sys.meta_path):
        sys.meta_path.insert(0, _OnImport())


def writable_folder(folder) -> bool:
    """Whether files can be created in ``folder`` (made if missing): a real try (a file
    created and removed), since permission bits do not tell (read-only mounts, root)."""
    folder = os.fspath(folder)
    try:
        os.makedirs(folder, exist_ok=True)
        probe = os.path.join(folder, f".gnet-probe-{os.getpid()}-{os.urandom(6).hex()}")
        os.close(os.open(probe, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o600))
        os.unlink(probe)
        return True
    except OSError:
        return False


def numba_cache_fallback(environ=None, package=None) -> str | None:
    """Give numba a writable cache folder when it would have none.

    numba caches gnet's compiled functions (``cache=True``) in ``__pycache__`` beside the
    sources, else in the user's cache folder (``$XDG_CACHE_HOME`` or ``~/.cache``); with a
    read-only install and an unwritable or missing HOME, decorating the first function
    fails with "cannot cache function" (a RuntimeError, at import). When neither is
    writable and ``NUMBA_CACHE_DIR`` is unset, it is set (in ``environ``, default
    ``os.environ``, before numba is imported) to ``<tmp>/gnet-numba-cache-<uid>`` and
    an INFO line says so; returns the folder set, or None. If even that folder is not
    writable, a warning says to set ``NUMBA_CACHE_DIR``. ``package`` is gnet's folder."""
    environ = os.environ if environ is None else environ
    if environ.get("NUMBA_CACHE_DIR"):
        return None
    package = os.path.dirname(os.path.abspath(__file__)) if package is None else \
        os.fspath(package)
    if os.access(package, os.W_OK) and writable_folder(os.path.join(package, "__pycache__")):
        return None
    xdg = environ.get("XDG_CACHE_HOME") or (os.path.join(environ["HOME"], ".cache")
                                            if environ.get("HOME") else None)
    if xdg and writable_folder(os.path.join(xdg, "numba")):
        return None
    import logging  # the rare case only: logging and tempfile take milliseconds to load
    import tempfile

    log = logging.getLogger("gnet._files")
    uid = os.getuid() if hasattr(os, "getuid") else "user"
    fallback = os.path.join(tempfile.gettempdir(), f"gnet-numba-cache-{uid}")
    if not writable_folder(fallback):
        log.warning("no writable folder for numba's cache of compiled code (%s, %s, %s): set "
                    "NUMBA_CACHE_DIR to a writable folder", package, xdg, fallback)
        return None
    environ["NUMBA_CACHE_DIR"] = fallback
    log.info("numba's cache: %s (gnet's folder and the user cache are not writable)", fallback)
    return fallback

"""numba's cache folder, set when ``import gnet`` runs (:func:`numba_cache_fallback`).

This module imports nothing but :mod:`os` (loaded with the interpreter), so that
``import gnet`` takes well under a millisecond of gnet's own code: the ``gnet`` command is
inside its Ctrl-C handling (:mod:`gnet.__main__`) right after it, and a Ctrl-C before that
point can only land in these few statements or in Python's own start."""

from __future__ import annotations

import os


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

"""The first module the forkserver of :mod:`gnet.ensemble` imports (its preload): the
server dies with the run's process that started it (``prctl(PR_SET_PDEATHSIG,
SIGKILL)``, Linux), so that a killed run leaves no forkserver behind, and with it no
worker (each worker dies with the forkserver and with the run, see
:func:`gnet.ensemble._die_with`). Elsewhere, importing it does nothing: the run's process
names itself in the environment variable :data:`PARENT` before it starts the server."""

from __future__ import annotations

import contextlib
import os
import signal

#: Environment variable holding the pid of the process that starts the forkserver.
PARENT = "GNET_FORKSERVER_PARENT"


def _die_with_parent() -> None:
    import ctypes

    with contextlib.suppress(OSError, AttributeError):
        ctypes.CDLL(None, use_errno=True).prctl(1, int(signal.SIGKILL), 0, 0, 0)
    if os.getppid() == 1:  # the parent died before the signal was set
        os.kill(os.getpid(), signal.SIGKILL)


if os.environ.get(PARENT) == str(os.getppid()):
    _die_with_parent()

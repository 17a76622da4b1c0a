"""``python -m gnet ...`` runs the ``gnet`` command; :func:`main` is also the ``gnet``
console script (``[project.scripts]``).

A Ctrl-C at any moment of the command ends it with one line and exit code 130: from here
on :func:`main` handles it around the import of :mod:`gnet.cli` (the standard library
modules it loads) and :func:`gnet.cli.main` handles it from there. What runs before this
module is Python's own start and ``import gnet``, which executes a few statements of its
own (:mod:`gnet._numba_cache`, under a millisecond) and loads nothing else. A command
started with SIGINT ignored (a background job of a shell script) ignores it throughout,
as POSIX asks: gnet never installs a handler then."""

import sys

INTERRUPTED = "gnet: interrupted; rerun the same command to resume"


def main() -> int:
    """The ``gnet`` command with ``sys.argv``; its exit code."""
    try:  # a Ctrl-C in the first milliseconds gets the command's line too, not a traceback
        from gnet.cli import main as command

        return command()
    except KeyboardInterrupt:
        print(INTERRUPTED, file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())

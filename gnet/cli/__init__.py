"""The ``gnet`` command: ``gnet <command> [options]``.

Each command lives in its own module ``gnet/cli/<command>.py`` that defines
``register(subparsers)``, adding a subparser whose ``func`` default takes the parsed
arguments and returns an exit code. Commands are thin: they validate options, call
library functions, write tables and figures and show progress.

Every command that writes an output folder holds its lock for the whole run
(:func:`hold_out`, :func:`gnet._files.folder_lock`): a second run on the same ``--out`` is
refused at once. Ctrl-C prints one line, "interrupted; N of M ... done, rerun the same
command to resume", and exits with 130 (the shell's code for SIGINT); the saved
realizations, stages and parts are kept.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import logging
import pkgutil
import sys


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="gnet",
        description="Force networks in granular and elastic media (Nguyen & Coppersmith 2000).",
    )
    parser.add_argument("-v", "--verbose", action="store_true", help="log diagnostics to stderr")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for info in sorted(pkgutil.iter_modules(__path__), key=lambda m: m.name):
        if info.name.startswith("_"):
            continue
        module = importlib.import_module(f"{__name__}.{info.name}")
        module.register(sub)
    return parser


def hold_out(args):
    """Take the lock of ``args.out`` (created) until the command returns; returns the
    folder. A second writer gets :class:`gnet._files.FolderBusyError` at once."""
    from gnet._files import folder_lock

    return args.exit_stack.enter_context(folder_lock(args.out))


def main(argv=None) -> int:
    try:
        args = build_parser().parse_args(argv)
    except KeyboardInterrupt:
        print("gnet: interrupted; rerun the same command to resume", file=sys.stderr)
        return 130
    logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING,
                        format="%(levelname)s %(name)s: %(message)s")
    from gnet._files import interrupted

    try:
        with contextlib.ExitStack() as args.exit_stack:
            return int(args.func(args) or 0)
    except BaseException as exc:
        if interrupted(exc):  # Ctrl-C: what is saved stays saved; say how to resume
            done = getattr(exc, "gnet_progress", None)
            print(f"gnet {args.command}: interrupted; " + (f"{done}, " if done else "")
                  + "rerun the same command to resume", file=sys.stderr)
            return 130
        if isinstance(exc, ValueError | OSError):  # gnet's errors; unreadable/unwritable files
            print(f"gnet {args.command}: error: {exc}", file=sys.stderr)
            return 2
        raise


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

"""The ``gnet`` command: ``gnet <command> [options]``.

Each command lives in its own module ``gnet/cli/<command>.py`` that defines
``register(subparsers)``, adding a subparser whose ``func`` default takes the parsed
arguments and returns an exit code. Commands are thin: they validate options, call
library functions, write tables and figures and show progress.

Every command that writes an output folder holds its lock for the whole run
(:func:`hold_out`, :func:`gnet._files.folder_lock`): a second run on the same ``--out`` is
refused at once. Ctrl-C prints one line, "interrupted; N of M ... done, rerun the same
command to resume", and exits with 130 (the shell's code for SIGINT); the saved
realizations, stages and parts are kept. That holds from the first moment: ``import
gnet`` and this module load only the standard library (:mod:`gnet` loads its names on
first use), and the command modules, which import numpy, scipy and numba, are imported
inside :func:`main`'s handling.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import logging
import pkgutil
import re
import sys


class HelpFormatter(argparse.RawDescriptionHelpFormatter):
    """Help with the descriptions and example epilogs as written, and every option's
    default shown (unless the help text already states it, or there is none to show)."""

    def _get_help_string(self, action):
        text = action.help or ""
        default = action.default
        if (default is None or default is False or default is argparse.SUPPRESS
                or not action.option_strings or "default" in text):
            return text
        shown = ",".join(map(str, default)) if isinstance(default, (list, tuple)) else default
        if f"({shown})" in text:  # the help already gives the value
            return text.replace(f"({shown})", f"(default: {shown})")
        return f"{text} (default: {shown})" if text else f"default: {shown}"


#: Two or three example commands per command, shown at the end of its ``--help``.
EXAMPLES = {
    "elastic": ("gnet elastic --out results/elastic                  # the paper's Lx = 16 run",
                "gnet elastic --lx 128 --realizations 25 --dist all --out results/el128",
                "gnet elastic --lx 16 --ly 100 --realizations 4 --out results/small"),
    "qmodel": ("gnet qmodel --out results/qmodel",
               "gnet qmodel --dist gaussian --q-width 0.25 --out results/qm_gauss"),
    "crossover": ("gnet crossover --out results/crossover",
                  "gnet crossover --lx 16 --ly 100 --realizations 4 --iterations 20 "
                  "--out results/cx_small"),
    "md": ("gnet md --n 256 --out results/md                   # staged pressures",
           "gnet md --n 1024 --law hertz --out results/md_hertz",
           "gnet md --n 256 --ensemble 4 --workers 2 --out results/md_ens"),
    "analyze": (),  # gnet analyze has its own recipes and examples
    "paper": ("gnet paper --out results/paper                     # --quick, 38 s on 2 quiet cores",
              "gnet paper --full --workers 2 --out results/paper_full"),
    "study": ("gnet study npi --out results/npi                   # --quick, 44 s on 2 quiet cores",
              "gnet study npi --full --out results/npi_full       # 20 min to hours; resumes"),
}


def build_parser() -> argparse.ArgumentParser:
    from gnet import __version__

    parser = argparse.ArgumentParser(
        prog="gnet", formatter_class=HelpFormatter,
        description="Force networks in granular and elastic media (Nguyen & Coppersmith 2000).",
        epilog="examples:\n  gnet paper --out results/paper\n  gnet elastic --help")
    parser.add_argument("--version", action="version", version=f"gnet {__version__}")
    parser.add_argument("-v", "--verbose", action="store_true", help="log diagnostics to stderr")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for info in sorted(pkgutil.iter_modules(__path__), key=lambda m: m.name):
        if info.name.startswith("_"):
            continue
        module = importlib.import_module(f"{__name__}.{info.name}")
        module.register(sub)
    _mark_commands(parser)
    for name, p in sub.choices.items():
        p.formatter_class = HelpFormatter
        lines = EXAMPLES.get(name, ())
        if lines:
            p.epilog = ((p.epilog + "\n\n") if p.epilog else "") + "examples:\n" + "".join(
                f"  {line}\n" for line in lines)
    return parser


def _mark_commands(parser: argparse.ArgumentParser) -> None:
    """Record in each (sub)command's defaults the parser that reads its options, so that
    :func:`main` can put a library error in that command's flag names."""
    for action in parser._subparsers._group_actions if parser._subparsers else ():
        for p in action.choices.values():
            p.set_defaults(command_parser=p)
            _mark_commands(p)


def hold_out(args):
    """Take the lock of ``args.out`` (created) until the command returns; returns the
    folder. A second writer gets :class:`gnet._files.FolderBusyError` at once."""
    from gnet._files import folder_lock

    return args.exit_stack.enter_context(folder_lock(args.out))


def flag_names(message: str, command: argparse.ArgumentParser) -> str:
    """``message`` (a library error) in the words of ``command``'s options: a library
    parameter that is also an option of the command, written ``name=`` (``name=value``) or
    ``name:`` at the start of a clause, becomes its flag (``--name``, ``--name value``).
    Other words are left as they are, so ``key=`` of a library-only parameter stays."""
    flags = {a.dest: a.option_strings[-1] for a in command._actions
             if a.option_strings and a.option_strings[-1].startswith("--")}
    if not flags:
        return message
    names = "|".join(sorted(map(re.escape, flags), key=len, reverse=True))

    def assigned(m):
        return flags[m.group(1)] + (" " if m.group(2) else "") + m.group(2)

    message = re.sub(rf"(?<![\w.-])({names})=([\w.+-]*)", assigned, message)
    return re.sub(rf"(^|; |: )({names}):", lambda m: m.group(1) + flags[m.group(2)] + ":",
                  message)


def main(argv=None) -> int:
    import json
    import os

    from gnet._files import COMMAND, COMMAND_ENV, sigint_watch  # the standard library only

    args = [str(a) for a in (sys.argv[1:] if argv is None else argv)]
    token = COMMAND.set(args)  # for the hints, and for worker processes:
    before = os.environ.get(COMMAND_ENV)
    os.environ[COMMAND_ENV] = json.dumps(args)
    try:
        with sigint_watch():  # a Ctrl-C that a library catches and ignores still ends the run
            return _main(argv)
    finally:  # a library call after main() in the same process gets none
        COMMAND.reset(token)
        if before is None:
            os.environ.pop(COMMAND_ENV, None)
        else:
            os.environ[COMMAND_ENV] = before


def _main(argv) -> int:
    from gnet._files import interrupted, sigint_seen

    try:  # the command modules import numpy, scipy, numba: a Ctrl-C often lands here
        args = build_parser().parse_args(argv)
    except BaseException as exc:
        if interrupted(exc):
            print("gnet: interrupted; rerun the same command to resume", file=sys.stderr)
            return 130
        raise
    logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING,
                        format="%(levelname)s %(name)s: %(message)s")
    try:
        with contextlib.ExitStack() as args.exit_stack:
            code = int(args.func(args) or 0)
            if sigint_seen():  # caught and ignored on the way (matplotlib's first import)
                raise KeyboardInterrupt
            return code
    except BaseException as exc:
        if interrupted(exc):  # Ctrl-C: what is saved stays saved; say how to resume
            done = getattr(exc, "gnet_progress", None)
            print(f"gnet {args.command}: interrupted; " + (f"{done}, " if done else "")
                  + "rerun the same command to resume", file=sys.stderr)
            return 130
        if isinstance(exc, ValueError | OSError):  # gnet's errors; unreadable/unwritable files
            print(f"gnet {args.command}: error: {flag_names(str(exc), args.command_parser)}",
                  file=sys.stderr)
            return 2
        raise


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

"""The ``gnet`` command: ``gnet <command> [options]``.

Each command lives in its own module ``gnet/cli/<command>.py`` that defines
``register(subparsers)``, adding a subparser whose ``func`` default takes the parsed
arguments and returns an exit code. Commands are thin: they validate options, call
library functions, write tables and figures and show progress.

Every command that writes an output folder holds its lock for the whole run
(:func:`hold_out`, :func:`gnet._files.folder_lock`): a second run on the same ``--out`` is
refused at once. Ctrl-C prints one line, "interrupted; N of M ... done, rerun the same
command to resume", and exits with 130 (the shell's code for SIGINT); the saved
realizations, stages and parts are kept. That holds from the first moment:
:func:`gnet.__main__.main` (``python -m gnet`` and the ``gnet`` console script) handles a
Ctrl-C around the import of this module, which loads the standard library only
(:mod:`gnet` loads its names on first use), and the command modules, which import numpy,
scipy and numba, are imported inside :func:`main`'s handling. A command started with
SIGINT ignored ignores it throughout (:func:`gnet._files.sigint_watch`).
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
                or not action.option_strings or "default" in text
                or isinstance(action, argparse._StoreConstAction)):  # --quick, --full
            return text
        shown = ",".join(map(str, default)) if isinstance(default, (list, tuple)) else default
        if f"({shown})" in text:  # the help already gives the value
            return text.replace(f"({shown})", f"(default: {shown})")
        return f"{text} (default: {shown})" if text else f"default: {shown}"


class Parser(argparse.ArgumentParser):
    """The parser of ``gnet`` and its commands: an error caused by an option name it does
    not know says the nearest option of the command typed ("--realisations: did you
    mean --realizations?", :mod:`difflib`; argparse's own suggestion exists on Python
    3.14 only), in that command's usage."""

    #: The command line being parsed (set by :func:`main`), where the errors look for
    #: misspelt options.
    argv: list = []

    def error(self, message):
        command = _command_parser(self, Parser.argv)
        hints = _did_you_mean(command, Parser.argv)
        if hints and message.startswith("unrecognized arguments"):
            message = "unrecognized arguments: " + "; ".join(hints)
        elif hints:
            message += "; " + "; ".join(hints)
        if command is not self:
            command.error_here(message)
        self.error_here(message)

    def error_here(self, message):
        super().error(message)


def _command_parser(parser: argparse.ArgumentParser, argv) -> argparse.ArgumentParser:
    """The (sub)command parser that ``argv`` names under ``parser`` (``gnet study npi``:
    that of npi), ``parser`` itself when it names none."""
    for k, token in enumerate(argv):
        for action in parser._subparsers._group_actions if parser._subparsers else ():
            if token in action.choices:
                return _command_parser(action.choices[token], argv[k + 1:])
    return parser


def _did_you_mean(parser: argparse.ArgumentParser, argv) -> list[str]:
    """"--x: did you mean --y?" for every option of ``argv`` that ``parser`` does not
    know (nor as an abbreviation), with its nearest option name."""
    import difflib

    known = [s for a in parser._actions for s in a.option_strings if s.startswith("--")]
    hints = []
    for token in argv:
        name = token.split("=", 1)[0]
        if not name.startswith("--") or name == "--" or any(k.startswith(name) for k in known):
            continue
        close = difflib.get_close_matches(name, known, n=1, cutoff=0.6)
        hints.append(f"{name}: did you mean {close[0]}?" if close else
                     f"{name}: no such option (gnet {parser.prog.split(' ', 1)[-1]} --help "
                     "lists them)")
    return hints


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
    "paper": ("gnet paper --out results/paper                     # --quick, ~6 min on 2 cores",
              "gnet paper --full --workers 2 --out results/paper_full"),
    "study": ("gnet study npi --out results/npi                   # --quick, 44 s on 2 quiet cores",
              "gnet study npi --full --out results/npi_full       # 20 min to hours; resumes",
              "gnet study topology --out results/topology         # --quick; resumes"),
}


def build_parser() -> argparse.ArgumentParser:
    from gnet import __version__

    parser = Parser(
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
    ``name:`` at the start of a clause, becomes its flag (``--name``, ``--name value``;
    a list value ``[2, 3]`` becomes ``2,3``, a quoted one loses its quotes, ``True`` of
    an on/off flag the flag alone), and a parenthesis that then repeats the words before
    it is dropped ("pass --wall-types 2 (--wall-types 2)"). Other words are left as they
    are, so ``key=`` of a library-only parameter stays."""
    actions = {a.dest: a for a in command._actions
               if a.option_strings and a.option_strings[-1].startswith("--")}
    if not actions:
        return message
    names = "|".join(sorted(map(re.escape, actions), key=len, reverse=True))

    def assigned(m):
        action, value = actions[m.group(1)], m.group(2)
        flag = action.option_strings[-1]
        if action.nargs == 0:  # an on/off flag takes no value
            return flag
        if value.startswith("["):
            value = ",".join(re.findall(r"[^\s,'\"\[\]]+", value))
        elif value[:1] in "'\"":
            value = value[1:-1]
            if not re.fullmatch(r"[\w.,:+=/-]*", value):
                import shlex

                value = shlex.quote(value)
        return flag + (" " if value else "") + value

    value = r"(\[[^\]]*\]|'[^']*'|\"[^\"]*\"|[\w.+-]*)"
    message = re.sub(rf"(?<![\w.-])({names})={value}", assigned, message)
    message = re.sub(rf"(^|; |: )({names}):",
                     lambda m: m.group(1) + actions[m.group(2)].option_strings[-1] + ":", message)
    return re.sub(r"(--[\w-]+(?: [^\s()]+)?) \((?:CLI )?\1\)", r"\1", message)


def _check_out(args) -> None:
    """The one check of ``--out`` of every command (:func:`gnet.cli._out.check_out`), its
    inputs the PATHs and ``--contacts`` of ``gnet analyze``."""
    if not hasattr(args, "out"):
        return
    from gnet.cli._out import check_out, command_name

    inputs = [*getattr(args, "paths", ()), getattr(args, "contacts", None)]
    check_out(args.out, command_name(args), inputs=inputs)


def main(argv=None) -> int:
    import json
    import os

    from gnet._files import COMMAND, COMMAND_ENV, sigint_watch  # the standard library only

    args = [str(a) for a in (sys.argv[1:] if argv is None else argv)]
    token = COMMAND.set(args)  # for the hints, and for worker processes:
    before = os.environ.get(COMMAND_ENV)
    os.environ[COMMAND_ENV] = json.dumps(args)
    code = None
    try:
        with sigint_watch():  # a Ctrl-C that a library catches and ignores still ends the run
            code = _main(argv)
    except KeyboardInterrupt:  # before _main's handling (as the handler was installed)
        if code is None:
            print("gnet: interrupted; rerun the same command to resume", file=sys.stderr)
            code = 130
    finally:  # a library call after main() in the same process gets none
        COMMAND.reset(token)
        if before is None:
            os.environ.pop(COMMAND_ENV, None)
        else:
            os.environ[COMMAND_ENV] = before
    return code


def _main(argv) -> int:
    from gnet._files import interrupted, sigint_seen

    Parser.argv = list(sys.argv[1:] if argv is None else argv)
    try:  # the command modules import numpy, scipy, numba: a Ctrl-C often lands here
        args = build_parser().parse_args(argv)
        args.argv = Parser.argv  # for run.json
    except BaseException as exc:
        if interrupted(exc):
            print("gnet: interrupted; rerun the same command to resume", file=sys.stderr)
            return 130
        raise
    logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING,
                        format="%(levelname)s %(name)s: %(message)s")
    try:
        with contextlib.ExitStack() as args.exit_stack:
            _check_out(args)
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

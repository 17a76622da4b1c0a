"""``--out`` of every command: one check of the folder before a command writes, and the
``run.json`` every command leaves in it (a ``_`` module: not a command itself).

:func:`check_out` (called by :func:`gnet.cli.main` for every command that has ``--out``)
refuses, before anything is read or written:

* an empty ``--out`` (``--out ""`` would write into the current folder);
* an ``--out`` that is, or holds, an input file of the command (``gnet analyze DIR --out
  DIR`` would overwrite the input's ``particles.csv``);
* a folder holding another command's results (:func:`folder_command`: its ``run.json``,
  or files only that command writes), and for ``gnet analyze`` a folder holding the
  analysis of other inputs: its tables would be overwritten and the other command's left
  beside them, a folder that contradicts itself.

Each message names the folder, what it holds and a folder that would work.
:func:`write_run_json` writes ``run.json``: the command, the gnet version, the options and
what the command adds (inputs with their sha256 checksums, frames read, timings).
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

#: The commands whose tables gnet.schema declares under their name.
COMMANDS = ("elastic", "qmodel", "crossover", "md", "analyze", "paper", "study")
#: Names a packing folder (an input, gnet's own format) has as well as results.
PACKING_FILES = ("particles.csv", "particles.parquet", "contacts.csv", "meta.json")

#: Files a command writes at the top of its ``--out`` that no other command writes there,
#: besides its schema tables (:func:`_signatures`): they tell a folder made before
#: ``run.json`` named its command.
OWN_FILES = {"report.md": "paper", "claims.csv": "paper", "study.json": "study npi",
             "npi.csv": "study npi", "reference.json": "md", "ensemble_stages.csv": "md"}


def command_name(args) -> str:
    """The command of parsed arguments as the user types it (``study npi``)."""
    sub = getattr(args, "study", None)
    return f"{args.command} {sub}" if sub else str(args.command)


def _signatures() -> dict[str, str]:
    """{file name: command} of the tables only one command writes (gnet.schema's keys
    ``command/name.csv``; the Parquet twin of an analyze table too)."""
    from gnet.schema import TABLES

    owners: dict[str, set] = {}
    for key in TABLES:
        command, _, name = key.partition("/")
        if command not in COMMANDS or not name or "/" in name:
            continue
        owners.setdefault(name, set()).add(command)
        if command == "analyze":
            owners.setdefault(name.replace(".csv", ".parquet"), set()).add(command)
    found = {name: next(iter(c)) for name, c in owners.items()
             if len(c) == 1 and name not in PACKING_FILES}
    found.update(OWN_FILES)
    return {name: ("study npi" if c == "study" else c) for name, c in found.items()}


def folder_command(out) -> tuple[str, str] | None:
    """(command, evidence) of the results the folder ``out`` holds, or None (no folder,
    an empty one, or nothing gnet can name): its ``run.json`` (``command``, or the keys
    of a ``gnet paper`` or ``gnet md`` run written before run.json named it), else the
    first file only one command writes."""
    from gnet._files import read_run_json

    out = Path(out)
    if not out.is_dir():
        return None
    info = read_run_json(out / "run.json")
    if info is not None:
        command = info.get("command")
        if command is None and {"preset", "parts"} <= set(info):
            command = "paper"
        elif command is None and {"criterion", "params"} <= set(info):
            command = "md"
        if isinstance(command, str) and command:
            return command, f"{out / 'run.json'} names it"
    owners = _signatures()
    for f in sorted(out.iterdir()):
        if f.is_file() and f.name in owners:
            return owners[f.name], f"{f.name} is one of its tables"
    return None


def _free_folder(out: Path, command: str) -> str:
    """A folder beside ``out`` that does not exist yet, named after ``command``."""
    stem = f"{out.name or 'results'}_{command.replace(' ', '_')}"
    k = 1
    while True:
        candidate = out.parent / (stem if k == 1 else f"{stem}{k}")
        if not candidate.exists():
            return str(candidate)
        k += 1


def input_files(paths) -> list[Path]:
    """The files of the inputs ``paths``: a file itself, a folder's files (not its
    subfolders), a ``*`` pattern's matches; sorted, each once."""
    files: dict[Path, None] = {}
    for name in paths:
        if name is None:
            continue
        p = Path(name)
        if "*" in p.name:
            found = sorted(f for f in p.parent.glob(p.name) if f.is_file())
        elif p.is_dir():
            found = sorted(f for f in p.iterdir() if f.is_file())
        else:
            found = [p] if p.is_file() else []
        files.update(dict.fromkeys(found))
    return list(files)


def check_out(out, command: str, *, inputs=()) -> None:
    """Refuse (ValueError) an ``--out`` that ``command`` must not write into: empty, an
    input or a folder holding one (``inputs``: paths, folders or ``*`` patterns), or a
    folder holding another command's results, or (``gnet analyze``) another input's."""
    if out is None:
        return
    if not str(out).strip():
        raise ValueError(f"--out: the folder name is empty; gnet {command} would write into "
                         f"the current folder: give a folder, e.g. --out results/"
                         f"{command.replace(' ', '_')}")
    out = Path(out)
    where = out.resolve()
    given = [p for p in inputs if p is not None]
    for f in [Path(p) for p in given if Path(p).is_dir()] + input_files(given):
        full = f.resolve()
        if full == where or where in full.parents:
            free = _free_folder(Path("results") / (where.name or "out"), command)
            raise ValueError(f"--out: {str(out)!r} holds the input {str(f)!r}; gnet {command} "
                             "would write its tables beside (and over) the files it reads: "
                             f"use another --out folder, e.g. --out {free}")
    held = folder_command(out)
    if held is None:
        return
    other, evidence = held
    if other != command:
        raise ValueError(f"--out: {str(out)!r} holds the results of gnet {other} ({evidence}); "
                         f"gnet {command} would mix its tables with them: use another --out "
                         f"folder, e.g. --out {_free_folder(out, command)}, or delete "
                         f"{str(out)!r} first")
    if command == "analyze":
        _check_same_inputs(out, given)


def _check_same_inputs(out: Path, given) -> None:
    """A folder of ``gnet analyze`` results takes a rerun of the same inputs only."""
    from gnet._files import read_run_json

    info = read_run_json(out / "run.json") or {}
    before = info.get("paths")
    if before is None:
        return
    now = [str(Path(p).resolve()) for p in given]
    if sorted(before) != sorted(now):
        shown = ", ".join(before[:3]) + (", ..." if len(before) > 3 else "")
        raise ValueError(f"--out: {str(out)!r} holds the analysis of other input(s) ({shown}; "
                         f"{out / 'run.json'}); use another --out folder, e.g. --out "
                         f"{_free_folder(out, 'analyze')}, or delete {str(out)!r} first")


def sha256(path) -> str:
    """The sha256 checksum of the file ``path`` (hex), read in 1 MiB blocks."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def input_records(paths) -> list[dict]:
    """``run.json``'s ``inputs``: path, size in bytes and sha256 of every input file."""
    return [{"path": str(f), "bytes": f.stat().st_size, "sha256": sha256(f)}
            for f in input_files(paths)]


def _plain(value):
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    return str(value)


#: Parsed-argument entries that are machinery, not options.
_NOT_OPTIONS = ("func", "command_parser", "exit_stack", "command", "study", "argv")


def options_of(args) -> dict:
    """The options of parsed arguments as JSON values (``--out`` included)."""
    return {k: _plain(v) for k, v in sorted(vars(args).items()) if k not in _NOT_OPTIONS}


def run_record(args, **fields) -> dict:
    """``run.json`` of a command: ``command``, ``gnet`` (the version), ``argv`` (the
    command line), ``options`` and ``fields`` (a field named like one of those wins)."""
    from gnet import __version__

    argv = getattr(args, "argv", None)
    base = {"command": command_name(args), "gnet": __version__,
            "argv": None if argv is None else ["gnet", *argv], "options": options_of(args)}
    return {**base, **{k: _plain(v) for k, v in fields.items()}}


def write_run_json(out, args, **fields) -> dict:
    """Write ``out/run.json`` (:func:`run_record`, atomically); returns what it wrote."""
    from gnet._files import write_text

    record = run_record(args, **fields)
    write_text(Path(out) / "run.json", json.dumps(record, indent=2))
    return record


def start_run(out, args, **fields) -> dict:
    """Write ``out/run.json`` with ``status`` "running" when a command starts writing
    (so that the folder says what it holds if the run is killed) and return ``fields``.
    A run that then fails before writing anything else takes its ``run.json`` back, so
    that a refused input leaves no folder claiming it (the lock then removes a folder it
    created)."""
    from gnet._files import LOCK_NAME

    write_run_json(out, args, **fields, status="running")
    path = Path(out) / "run.json"

    def undo(exc_type, exc, tb):
        if exc_type is None:
            return False
        others = [p for p in Path(out).iterdir() if p.name not in (LOCK_NAME, "run.json")]
        if not others:
            path.unlink(missing_ok=True)
        return False

    args.exit_stack.push(undo)
    return fields

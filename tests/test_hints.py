"""Every hint gnet prints is a command that works as printed: each case below runs a
command that gets advice (an error, or a warning on a run that goes on), applies the
option the message names exactly as it is printed, and runs again, until the command
succeeds without that advice. A hint that names a value that does not fit (the
``--local-columns`` example of a 6-column file) or an on/off flag written with a value
("--periodic-x True") fails here."""

import json
import logging
import re
import shutil
from pathlib import Path

import pytest

from gnet.cli import _command_parser, build_parser, main

DATA = Path(__file__).resolve().parents[1] / "data"
LAMMPS = DATA / "lammps_real"
QUIET = ["--no-figures"]
LATTICE = ["--lx", "4", "--ly", "10", "--realizations", "2", "--no-progress", "--no-figures"]

#: The option a message tells the user to give: "pass --x V", "use --x V", "add --x V",
#: "did you mean --x", "e.g. --out DIR"; V (when the option takes a value) is the rest up
#: to a space, ';', ')' or '?' (commas stay: lists such as i,j,fn,dx,dy,dist).
HINT = re.compile(r"(?:pass|use|add|did you mean|e\.g\.|with) (--[a-z][\w-]*)(?: ([^\s;()?]+))?")


#: A whole command printed to rerun (gnet._files.command_with): "rerun as: gnet ...".
RERUN = re.compile(r"rerun as: (gnet [^;\n]+)")


def _parser_of(argv):
    return _command_parser(build_parser(), argv)


def _follow(argv, message: str, expected: str | None = None) -> list[str]:
    """``argv`` with the hint of ``message`` that overlaps the text ``expected`` (default:
    the first hint) applied as printed."""
    at = 0 if expected is None else message.index(expected)
    end = at + (0 if expected is None else len(expected))
    for m in RERUN.finditer(message):  # a whole command to rerun: run it as printed
        if m.start() <= at < m.end() or expected is None:
            import shlex

            return shlex.split(m.group(1))[1:]
    m = next((m for m in HINT.finditer(message) if m.end() > at and m.start() <= end), None)
    assert m, f"no command-line hint in: {message}"
    flag, value = m.group(1), m.group(2)
    parser = _parser_of(argv)
    actions = {s: a for a in parser._actions for s in a.option_strings}
    assert flag in actions, f"the hint names {flag}, which gnet {parser.prog} does not have"
    typo = re.search(r"(--[\w-]+): did you mean", message)
    if typo:  # replace the misspelt option by the one suggested
        return [flag if a == typo.group(1) else a for a in argv]
    takes_value = actions[flag].nargs != 0
    assert takes_value or value not in ("True", "False"), f"{flag} takes no value: {message}"
    if takes_value:
        assert value, f"{flag} needs a value and the hint gives none: {message}"
        value = value.rstrip(",.")
    if flag in argv:  # a new value of an option already given
        k = argv.index(flag)
        return argv[:k + 1] + [value] + argv[k + 2:]
    return argv + ([flag, value] if takes_value else [flag])


def _pressure_free(tmp_path):
    for name in ("P1", "P10"):
        shutil.copytree(DATA / "gnet" / name, tmp_path / name)
        meta = json.loads((tmp_path / name / "meta.json").read_text())
        meta.pop("pressure_ratio")
        meta.pop("pressure", None)
        (tmp_path / name / "meta.json").write_text(json.dumps(meta))
    return [str(tmp_path / "P1"), str(tmp_path / "P10")]


def _elastic_folder(tmp_path):
    out = tmp_path / "el"
    assert main(["elastic", *LATTICE, "--dist", "uniform-k", "--out", str(out)]) == 0
    return str(out)


#: (case, argv before --out, hints it must get and follow, in order; the text each
#: message must contain). "{out}" is the folder of the run.
CASES = [
    ("mercury periodic x", ["analyze", str(DATA / "mercury_real" / "flat"), *QUIET],
     ["periodic in x? pass --periodic-x"]),
    ("lammps columns, then walls, then friction",
     ["analyze", str(LAMMPS / "particle_walls"), *QUIET],
     ["--local-columns i,j,fn,dx,dy,dist", "pass --wall-types 2", "--friction yes"]),
    ("lammps fix walls", ["analyze", str(LAMMPS / "fix_walls"), *QUIET],
     ["--wall-columns f_floor"]),
    ("misspelt option", ["qmodel", "--realisations", "2", *LATTICE[:4], *LATTICE[6:]],
     ["did you mean --realizations?"]),
    ("q-width without gaussian", ["qmodel", "--q-width", "0.3", *LATTICE],
     ["add --dist gaussian"]),
    ("k-max too large", ["elastic", *LATTICE, "--dist", "uniform-k", "--k-max", "50"],
     ["use --k-max"]),
]


def _run(argv, capsys, caplog) -> tuple[int, str]:
    caplog.clear()
    with caplog.at_level(logging.WARNING):
        try:
            code = main(argv)
        except SystemExit as exc:  # argparse's errors
            code = exc.code
    captured = capsys.readouterr()
    return code, captured.out + captured.err + "\n" + caplog.text


@pytest.mark.parametrize("argv,hints", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_each_hint_works_as_printed(tmp_path, capsys, caplog, argv, hints):
    argv = [*argv, "--out", str(tmp_path / "out")]
    for expected in hints:
        code, said = _run(argv, capsys, caplog)
        assert expected in said, said
        argv = _follow(argv, said, expected)
    code, said = _run(argv, capsys, caplog)
    assert code == 0, said
    advice = RERUN.sub("", said)  # commands printed whole repeat the options given
    for expected in hints:  # the advice followed is not given again
        assert expected not in advice


def test_pressure_from_name_hint(tmp_path, capsys, caplog):
    argv = ["analyze", *_pressure_free(tmp_path), "--pressure-from", "meta", *QUIET,
            "--out", str(tmp_path / "series")]
    code, said = _run(argv, capsys, caplog)
    assert code == 2 and "use --pressure-from name" in said
    argv = _follow(argv, said, "use --pressure-from name")
    assert argv[argv.index("--pressure-from") + 1] == "name"
    assert _run(argv, capsys, caplog)[0] == 0


def test_another_commands_folder_hint(tmp_path, capsys, caplog):
    folder = _elastic_folder(tmp_path)
    argv = ["analyze", str(DATA / "gnet" / "P1"), *QUIET, "--out", folder]
    code, said = _run(argv, capsys, caplog)
    assert code == 2 and "e.g. --out" in said
    argv = _follow(argv, said, "e.g. --out")
    assert argv[-1] == folder + "_analyze"
    assert _run(argv, capsys, caplog)[0] == 0


def test_on_off_flags_are_never_advised_with_a_value():
    # a library message "pass periodic_x=True" reaches the user as the flag alone
    from gnet.cli import flag_names

    analyze = _parser_of(["analyze"])
    assert flag_names("periodic in x? pass periodic_x=True (CLI --periodic-x)", analyze) == (
        "periodic in x? pass --periodic-x")
    assert flag_names("pass wall_types=[2, 3] to make them walls, or no_walls=True",
                      analyze) == "pass --wall-types 2,3 to make them walls, or --no-walls"
    assert flag_names("use frames='0:5000' here", analyze) == "use --frames 0:5000 here"


@pytest.mark.parametrize("alternative", [["--no-walls"], ["--wall-types", "none"]])
def test_the_no_walls_alternative_works_as_printed(tmp_path, capsys, caplog, alternative):
    argv = ["analyze", str(LAMMPS / "particle_walls"), "--local-columns", "i,j,fn,dx,dy,dist",
            "--friction", "yes", *QUIET, "--out", str(tmp_path / "o")]
    code, said = _run(argv, capsys, caplog)
    assert code == 2 and "or --wall-types none (gnet analyze --no-walls) if they are" in said
    code, said = _run(argv + alternative, capsys, caplog)
    assert code == 0 and "309 discs" in said, said
    assert "--wall-types 2" not in said  # said to have no walls: not advised to name one
    import pandas as pd

    assert int(pd.read_csv(tmp_path / "o" / "packings.csv")["N"].iloc[0]) == 285 + 24
    if alternative == ["--no-walls"]:  # and walls named as well: which is it?
        code, said = _run(argv + alternative + ["--wall-types", "2"], capsys, caplog)
        assert code == 2 and "give one or the other" in said

"""The documentation runs: README.md and the pages of docs/ are checked against the code.

* README.md: the CI contract (its first code block is the install + run and the
  install + test commands), its length, its links, and every ```python block, each on
  its own, as a newcomer would paste it;
* every page of docs/ (sections, formats, ...): its ```python blocks and its shell
  commands in page order, in one working folder per page;
* every shell command in README.md and docs/: each ``gnet ...`` invocation in a plain
  or shell code block (```text holds synopses and printed output, ```{...} are
  directives) is run through ``gnet.cli.main`` at a tiny size (size options appended,
  so that argparse takes them over the documented ones; ``gnet paper`` runs the hidden
  ``tiny`` preset, resuming from one shared tiny run).
  ``python -m pip install`` and ``python -m pytest`` are not run here: .ci/run runs them;
* every docstring example of every gnet module (doctest).
"""

import doctest
import glob
import importlib
import pkgutil
import re
import shlex
from pathlib import Path

import pytest

import gnet

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
PAGES = sorted(p for p in (ROOT / "docs").rglob("*.md")
               if not {"_build", "_generated", "_autosummary"} & set(p.relative_to(ROOT).parts))
FENCE = re.compile(r"^```(\S*)[^\n]*\n(.*?)^```", flags=re.S | re.M)
#: Options appended to each command so that it runs in seconds.
TINY = {
    "elastic": ["--lx", "4", "--ly", "10", "--realizations", "2", "--workers", "1",
                "--no-figures", "--no-progress"],
    "qmodel": ["--lx", "4", "--ly", "10", "--realizations", "2", "--workers", "1",
               "--no-figures", "--no-progress"],
    "crossover": ["--lx", "4", "--ly", "10", "--realizations", "2", "--iterations", "3",
                  "--workers", "1", "--no-figures", "--no-progress"],
    "md": ["--n", "16", "--stages", "1", "--pi0", "6e-4", "--workers", "1", "--no-figures",
           "--no-progress"],
    "analyze": ["--no-figures"],
    "paper": ["--workers", "1", "--no-progress"],
    "study": ["--workers", "1", "--no-progress"],
}


def blocks(path: Path) -> list[tuple[str, str]]:
    """(language, body) of every fenced code block of a Markdown file, in order."""
    return FENCE.findall(path.read_text())


def commands(body: str) -> list[str]:
    """The gnet invocations of a shell block: comments dropped, continuations joined,
    ``&&`` chains split, pip and pytest left to CI."""
    out = []
    for line in body.replace("\\\n", " ").splitlines():
        for part in line.split("&&"):
            words = shlex.split(part, comments=True)
            if words[:3] == ["python", "-m", "gnet"]:
                words = ["gnet", *words[3:]]
            if words and words[0] == "gnet":
                out.append(shlex.join(words))
    return out


SHELL = ("", "sh", "bash", "shell", "console")


def shell_blocks(path: Path) -> list[str]:
    return [b for lang, b in blocks(path) if lang in SHELL]


@pytest.fixture
def run_command(monkeypatch, request):
    def run(command: str) -> None:
        import shutil

        from gnet import paper
        from gnet.cli import main

        words = shlex.split(command)[1:]
        args = [m for w in words for m in (sorted(glob.glob(w)) or [w])]   # shell globbing
        assert args and args[0] in TINY, f"{command!r}: no tiny size known for this command"
        if args[0] == "study":   # the study's test preset stands in for quick and full
            from gnet import study
            from gnet.study import topology

            for presets in (study.PRESETS, topology.PRESETS):
                monkeypatch.setitem(presets, "quick", presets["_tiny"])
                monkeypatch.setitem(presets, "full", presets["_tiny"])
        if args[0] == "paper":   # resume from the shared tiny run (tests/conftest.py)
            monkeypatch.setitem(paper.PRESETS, "quick", paper.PRESETS["tiny"])
            monkeypatch.setitem(paper.PRESETS, "full", paper.PRESETS["tiny"])
            out = Path(args[args.index("--out") + 1])
            seed = args[args.index("--seed") + 1] if "--seed" in args else "0"
            if not out.exists() and seed == "0":   # the shared run is of seed 0
                shutil.copytree(request.getfixturevalue("paper_tiny"), out)
        assert main([*args, *TINY[args[0]]]) == 0, command
    return run


@pytest.fixture
def sandbox(tmp_path, monkeypatch):
    """A working folder with data/ (the samples) and run/ (a pressure series named P*)."""
    (tmp_path / "data").symlink_to(ROOT / "data")
    (tmp_path / "run").symlink_to(ROOT / "data" / "gnet")
    monkeypatch.chdir(tmp_path)
    return tmp_path


# ---------------------------------------------------------------------- README
def test_readme_first_block_is_the_ci_contract():
    lang, first = blocks(README)[0]
    assert first.splitlines() == [
        "python -m pip install . && gnet paper --out results/paper",
        'python -m pip install ".[test]" && python -m pytest',
    ]


def test_readme_is_short_and_its_links_exist():
    text = README.read_text()
    assert len(text.splitlines()) < 250
    links = re.findall(r"\]\(([^)#]+)\)", text)
    assert links
    for link in links:
        if not link.startswith("http"):
            assert (ROOT / link).exists(), f"README links to a missing file: {link}"


README_PYTHON = [b for lang, b in blocks(README) if lang == "python"]


@pytest.mark.parametrize("index", range(len(README_PYTHON)))
def test_readme_python_block_runs(index, sandbox):
    exec(compile(README_PYTHON[index], f"README block {index}", "exec"), {})


README_COMMANDS = [c for b in shell_blocks(README) for c in commands(b)]


def test_readme_has_commands():
    assert "gnet paper --out results/paper" in README_COMMANDS
    assert commands("python -m gnet md --n 16 && python -m pytest  # x") == ["gnet md --n 16"]


@pytest.mark.parametrize("command", README_COMMANDS)
def test_readme_command_runs(command, sandbox, run_command):
    run_command(command)


# ---------------------------------------------------------------------- docs pages
@pytest.mark.parametrize("page", [p.relative_to(ROOT).as_posix() for p in PAGES])
def test_docs_page_runs(page, sandbox, run_command):
    """The page's python blocks and shell commands, in page order, in one folder."""
    for k, (lang, body) in enumerate(blocks(ROOT / page)):
        if lang == "python":
            exec(compile(body, f"{page} block {k}", "exec"), {})
        elif lang in SHELL:
            for command in commands(body):
                run_command(command)


def test_pegs_needs_its_period():
    """data/pegs is periodic in x: without --box-x the contacts across the boundary are
    refused by the gap check (the command the old README gave); the docs give it."""
    from gnet.io import read_packing

    with pytest.raises(ValueError, match="apart"):
        read_packing(ROOT / "data" / "pegs", scale=0.05)
    net = read_packing(ROOT / "data" / "pegs", scale=0.05, box_x=727.36)
    ref = read_packing(ROOT / "data" / "gnet" / "P1")
    assert net.n_edges == ref.n_edges


# ---------------------------------------------------------------------- docstrings
MODULES = sorted(m.name for m in pkgutil.walk_packages(gnet.__path__, "gnet.")
                 if not m.name.endswith("__main__"))


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    result = doctest.testmod(importlib.import_module(name),
                             optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0

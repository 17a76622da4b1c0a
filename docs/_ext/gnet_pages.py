"""Sphinx extension: the pages generated from code, written into ``docs/_generated/``.

* ``_generated/gallery/<example>.md``: one page per script in ``examples/``, with its
  docstring, its code, what it printed and the figures it wrote. Each script is run once
  per build, in a fresh process, with the small arguments of :data:`GALLERY_ARGS` (the
  whole gallery takes about a minute and a half on 2 cores). Set ``GNET_DOCS_RUN=0``
  to skip running them (pages then show the code only).

A script that fails stops the build with its error output: the gallery shows only
examples that run.
"""

from __future__ import annotations

import ast
import os
import shutil
import subprocess
import sys
from pathlib import Path

from sphinx.errors import ExtensionError

DOCS = Path(__file__).resolve().parents[1]
ROOT = DOCS.parent
EXAMPLES = ROOT / "examples"
OUT = DOCS / "_generated"
#: Arguments each example runs with in the gallery ({out}: its output folder). Scripts
#: not listed run without arguments.
GALLERY_ARGS = {
    "analyze_external.py": ["data/lammps", "{out}"],
    "compare_md_networks.py": ["--realizations", "3"],
    "elastic_regime.py": ["{out}", "--quick"],
    "md_packing.py": ["{out}"],
}
TIMEOUT = 300


def _write(path: Path, text: str) -> None:
    """Write only when the text changed (Sphinx then rebuilds only what changed)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    if not path.is_file() or path.read_text() != text:
        path.write_text(text)


def _run(script: Path, work: Path) -> tuple[str, list[Path]]:
    out = work / "out"
    args = [a.format(out=out) for a in GALLERY_ARGS.get(script.name, [])]
    env = {**os.environ, "MPLBACKEND": "Agg", "PYTHONPATH": str(ROOT)}
    proc = subprocess.run([sys.executable, str(script), *args], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=TIMEOUT)
    if proc.returncode != 0:
        raise ExtensionError(f"gallery: examples/{script.name} failed:\n{proc.stderr[-3000:]}")
    return proc.stdout, sorted(out.rglob("*.png")) if out.is_dir() else []


def gallery_page(script: Path, run: bool) -> str:
    """The Markdown page of one example."""
    doc = ast.get_docstring(ast.parse(script.read_text())) or script.stem
    title, _, body = doc.partition("\n")
    args = " ".join(GALLERY_ARGS.get(script.name, [])).replace("{out}", "OUT")
    lines = [f"# {script.stem}: {title.rstrip('.')}", "", "```text", body.strip(), "```", "",
             f"Run here as `{f'python examples/{script.name} {args}'.strip()}`.", "",
             f"```{{literalinclude}} ../../../examples/{script.name}", ":language: python",
             "```", ""]
    if not run:
        return "\n".join(lines + ["(Not run in this build: GNET_DOCS_RUN=0.)", ""])
    work = OUT / "gallery" / f"_{script.stem}"
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir(parents=True)
    stdout, figures = _run(script, work)
    lines += ["## Output", "", "```text", stdout.rstrip() or "(nothing printed)", "```", ""]
    for fig in figures:
        rel = fig.relative_to(work / "out").as_posix()
        lines += [f"```{{figure}} _{script.stem}/out/{rel}", f":alt: {rel}", "", f"`{rel}`",
                  "```", ""]
    return "\n".join(lines)


def generate(app) -> None:
    run = os.environ.get("GNET_DOCS_RUN", "1") != "0"
    scripts = sorted(EXAMPLES.glob("*.py"))
    index = ["# Gallery", "",
             "Every script in `examples/`, run when these pages were built: its code, what "
             "it printed and the figures it wrote.", "", "```{toctree}", ":maxdepth: 1", ""]
    index += [s.stem for s in scripts] + ["```", ""]
    _write(OUT / "gallery" / "index.md", "\n".join(index))
    for script in scripts:
        _write(OUT / "gallery" / f"{script.stem}.md", gallery_page(script, run))


def setup(app):
    app.connect("builder-inited", generate)
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True}

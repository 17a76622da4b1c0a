"""Small functions, kept so: ruff's complexity (C901, mccabe) and argument-count (PLR0913)
rules over gnet/, against a baseline that only shrinks (tests/complexity_baseline.json).

A function above the limits of pyproject.toml ([tool.ruff.lint.mccabe] max-complexity,
[tool.ruff.lint.pylint] max-args) must be in the baseline with exactly its measure: a new
one fails, one that grew fails, and one that shrank or left fails until the baseline is
rewritten to say so (``python tests/test_complexity.py`` rewrites it), so the file can only
get shorter or smaller."""

import ast
import json
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BASELINE = ROOT / "tests" / "complexity_baseline.json"
MEASURE = {"C901": re.compile(r"too complex \((\d+) > \d+\)"),
           "PLR0913": re.compile(r"Too many (?:arguments|parameters) in function definition "
                                 r"\((\d+) > \d+\)")}


def _function_at(path: Path, line: int) -> str:
    """The qualified name (Class.method, outer.inner) of the function defined at ``line``."""
    found = []

    def visit(node, prefix):
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
                name = f"{prefix}{child.name}"
                if child.lineno == line and not isinstance(child, ast.ClassDef):
                    found.append(name)
                visit(child, name + ".")
    visit(ast.parse(path.read_text()), "")
    assert found, f"{path}:{line}: no function defined there"
    return found[0]


def measured() -> dict[str, int]:
    """``{"C901 gnet/x.py::f": 14, "PLR0913 gnet/x.py::g": 7, …}`` of every function above
    the limits."""
    proc = subprocess.run([sys.executable, "-m", "ruff", "check", "--select", "C901,PLR0913",
                           "--output-format", "json", "--no-cache", "--exit-zero", "gnet"],
                          cwd=ROOT, capture_output=True, text=True, check=True)
    out = {}
    for v in json.loads(proc.stdout):
        path = Path(v["filename"])
        rel = path.relative_to(ROOT).as_posix()
        value = int(MEASURE[v["code"]].search(v["message"]).group(1))
        out[f"{v['code']} {rel}::{_function_at(path, v['location']['row'])}"] = value
    return dict(sorted(out.items()))


def test_no_function_above_its_baseline():
    got = measured()
    base = json.loads(BASELINE.read_text())
    new = {k: v for k, v in got.items() if k not in base}
    grew = {k: (base[k], v) for k, v in got.items() if k in base and v > base[k]}
    shrank = {k: (v, got.get(k)) for k, v in base.items() if got.get(k, 0) < v}
    assert not new, f"new functions above the limits (cut them into stages): {new}"
    assert not grew, f"functions grew past their baseline (baseline, now): {grew}"
    assert not shrank, ("functions got smaller or left (baseline, now; None: within the "
                        f"limits): {shrank}; record it: python tests/test_complexity.py")


def test_the_measure_sees_a_complex_function(tmp_path):
    """The ruff call measures what it must (so the baseline test can fail)."""
    src = "def f(a, b, c, d, e, g, h):\n" + "".join(
        f"    if a == {k}:\n        return {k}\n" for k in range(12)) + "    return b\n"
    (tmp_path / "m.py").write_text(src)
    proc = subprocess.run([sys.executable, "-m", "ruff", "check", "--select", "C901,PLR0913",
                           "--config", str(ROOT / "pyproject.toml"), "--output-format", "json",
                           "--no-cache", "--exit-zero", str(tmp_path / "m.py")],
                          capture_output=True, text=True, check=True)
    codes = sorted(v["code"] for v in json.loads(proc.stdout))
    assert codes == ["C901", "PLR0913"]


if __name__ == "__main__":
    BASELINE.write_text(json.dumps(measured(), indent=1) + "\n")
    print(f"wrote {BASELINE}")

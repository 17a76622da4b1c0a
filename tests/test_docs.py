"""The documentation runs: README code blocks and docstring examples."""

import doctest
import importlib
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCTEST_MODULES = ["gnet.analysis.forces", "gnet.lattice", "gnet.laplacian", "gnet.network"]


def readme_python_blocks():
    text = (ROOT / "README.md").read_text()
    return re.findall(r"```python\n(.*?)```", text, flags=re.S)


@pytest.mark.parametrize("index", range(len(readme_python_blocks())))
def test_readme_python_block_runs(index, tmp_path, monkeypatch):
    (tmp_path / "data").symlink_to(ROOT / "data")  # blocks read the sample packings
    monkeypatch.chdir(tmp_path)
    exec(compile(readme_python_blocks()[index], f"README block {index}", "exec"), {})


@pytest.mark.parametrize("name", DOCTEST_MODULES)
def test_docstring_examples(name):
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert result.failed == 0


def test_readme_is_built_from_the_sections():
    import subprocess
    import sys

    out = subprocess.run([sys.executable, str(ROOT / "docs" / "build_readme.py"), "--check"],
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stderr

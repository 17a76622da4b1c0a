"""Every script in examples/ runs as it is (each in a fresh process, in a temporary
working folder, with small arguments where the script takes them) and exits 0.

A new example is picked up automatically; give it arguments in ``ARGS`` if its defaults
are slow. Each must finish within ``TIMEOUT`` seconds (twice the one-minute budget of an idle
machine, because the 2-core test machine is shared)."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
TIMEOUT = 120  # the brief: < 60 s each on an idle machine; margin for a shared, loaded one
#: Arguments per script ({out} is replaced by a folder in the temporary directory).
ARGS = {
    "analyze_external.py": ["{data}/lammps", "{out}"],
    "compare_md_networks.py": ["--realizations", "3"],
    "elastic_regime.py": ["{out}", "--quick"],
    "md_packing.py": ["{out}", "--no-progress"],
    "topology_crossover.py": ["--lx", "8", "--ly", "30", "--realizations", "2"],
}
#: Text the output must contain (a sign that the script did its work).
EXPECT = {
    "analyze_external.py": "C_0(1) =",
    "compare_md_networks.py": "s at n = 10",
    "crossover.py": "n = 100",
    "elastic_regime.py": "",
    "md_packing.py": "δR = ",
    "topology_crossover.py": "q-model",
    "qmodel.py": "spring network",
}
SCRIPTS = sorted(p.name for p in EXAMPLES.glob("*.py"))


def test_every_example_is_exercised():
    assert SCRIPTS, "no example found"
    assert set(EXPECT) >= set(SCRIPTS), \
        f"add the new example(s) to EXPECT: {set(SCRIPTS) - set(EXPECT)}"


@pytest.mark.parametrize("script", SCRIPTS)
def test_example_runs(script, tmp_path):
    out = tmp_path / "out"
    args = [a.format(out=out, data=EXAMPLES.parent / "data") for a in ARGS.get(script, [])]
    env = {**os.environ, "MPLBACKEND": "Agg"}
    proc = subprocess.run([sys.executable, str(EXAMPLES / script), *args], cwd=tmp_path,
                          capture_output=True, text=True, timeout=TIMEOUT, env=env)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert EXPECT.get(script, "") in proc.stdout


def test_default_outputs_go_under_results():
    """An example run without arguments writes under results/ (ignored by git), never a
    folder of its own at the top of the checkout."""
    import re

    for script in SCRIPTS:
        source = (EXAMPLES / script).read_text()
        for default in re.findall(r'add_argument\("out".*?default="([^"]*)"', source):
            assert default.startswith("results/"), (script, default)
        for default in re.findall(r'Path\("([^"]*)"\) / ', source):
            assert default == "results", (script, default)

"""The layering of DESIGN.md: the analysis layer takes networks and tables, it never makes
them, so no module of gnet/analysis imports a builder, an orchestrator or an output layer."""

import ast
from pathlib import Path

import pytest

ANALYSIS = Path(__file__).resolve().parents[1] / "gnet" / "analysis"
#: What gnet.analysis may not import: builders (lattice, q-model, crossover, MD, reference
#: packings, readers), orchestration (ensembles, elastic, paper, study, claims) and outputs.
ABOVE = ("gnet.lattice", "gnet.qmodel", "gnet.crossover", "gnet.md", "gnet.packings",
         "gnet.io", "gnet.ensemble", "gnet.elastic", "gnet.paper", "gnet.study",
         "gnet.claims", "gnet.plots", "gnet.cli")


def imported(source: str) -> set[str]:
    """Every module a source imports (``from gnet import lattice`` gives gnet.lattice)."""
    out = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            out.add(node.module)
            out.update(f"{node.module}.{a.name}" for a in node.names)
    return out


def above(source: str) -> list[str]:
    return sorted(m for m in imported(source)
                  if any(m == a or m.startswith(a + ".") for a in ABOVE))


def test_the_check_finds_a_builder_import():
    assert above("from gnet import lattice, laplacian\n") == ["gnet.lattice"]
    assert above("def f():\n    from gnet.md.protocol import stage_name\n") == [
        "gnet.md.protocol", "gnet.md.protocol.stage_name"]
    assert above("from gnet.analysis.forces import node_F_q\nimport numpy\n") == []


@pytest.mark.parametrize("path", sorted(ANALYSIS.rglob("*.py")), ids=lambda p: p.name)
def test_analysis_imports_no_builder(path):
    assert above(path.read_text()) == [], path

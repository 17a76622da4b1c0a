"""The layers of gnet: one table of which package may import which, checked on every
import of every module (function-local imports included), and the rule that no private
name crosses a module.

A module may import its own package and the packages of the layers below its own, never a
package of its own layer or one above: so the import graph has no circle and no arrow
back up. docs/developer.md draws the same table."""

import ast
from pathlib import Path

import pytest

GNET = Path(__file__).resolve().parents[1] / "gnet"

#: The layers, bottom first. A unit is a top-level module or subpackage of gnet.
LAYERS = (
    ("shared helpers", ("gnet._validate", "gnet._files", "gnet._cvxopt", "gnet._deprecated",
                        "gnet._forkserver", "gnet._numba_cache")),
    ("seeds", ("gnet.seeds",)),
    ("the network's exports (tables, networkx, CSV archive)", ("gnet.network_io",)),
    ("the data type, schemas, records", ("gnet.network", "gnet.schema", "gnet.records")),
    ("the solver", ("gnet.laplacian",)),
    ("the analysis", ("gnet.analysis",)),
    ("the models", ("gnet.lattice", "gnet.packings")),
    ("the q-model", ("gnet.qmodel",)),
    ("the crossover iteration", ("gnet.crossover",)),
    ("readers and writers", ("gnet.io",)),
    ("MD packings", ("gnet.md",)),
    ("ensembles", ("gnet.ensemble",)),
    ("claims and figures", ("gnet.claims", "gnet.plots")),
    ("pipelines", ("gnet.elastic", "gnet.runs")),
    ("the paper and the study", ("gnet.paper",)),
    ("the study", ("gnet.study",)),
    ("the command line", ("gnet.cli",)),
    ("python -m gnet", ("gnet.__main__",)),
)
LAYER = {unit: k for k, (_, units) in enumerate(LAYERS) for unit in units}
#: Names every module may take from the package itself (``from gnet import __version__``).
ROOT_NAMES = {"gnet.__version__"}


def unit_of(module: str) -> str:
    """The layer unit of a dotted module name: ``gnet.io.lammps`` -> ``gnet.io``."""
    return ".".join(module.split(".")[:2])


def module_name(path: Path) -> str:
    parts = list(path.relative_to(GNET.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imports(path: Path):
    """(line, module, name) of every gnet import of a file: ``from a.b import c`` gives
    ("a.b", "c"), ``import a.b`` gives ("a.b", None); relative imports resolved."""
    here = module_name(path).split(".")
    package = here if path.name == "__init__.py" else here[:-1]
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            for a in node.names:
                yield node.lineno, a.name, None
        elif isinstance(node, ast.ImportFrom):
            base = package[: len(package) - node.level + 1] if node.level else []
            module = ".".join(base + ([node.module] if node.module else []))
            for a in node.names:
                yield node.lineno, module, a.name


def targets(module: str, name: str | None) -> str:
    """The unit an import reaches: ``from gnet import lattice`` reaches gnet.lattice."""
    if module == "gnet" and name is not None:
        return f"gnet.{name}"
    return unit_of(module)


SOURCES = sorted(GNET.rglob("*.py"))


def test_every_unit_has_a_layer():
    units = {unit_of(module_name(p)) for p in SOURCES} - {"gnet"}
    assert units - set(LAYER) == set(), "add the new package to LAYERS (and docs/developer.md)"
    assert set(LAYER) - units == set(), "a unit of LAYERS no longer exists"


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: str(p.relative_to(GNET)))
def test_imports_run_down_the_layers(path):
    me = unit_of(module_name(path))
    if me == "gnet":
        return  # the package root: lazy attributes of every unit
    wrong = []
    for line, module, name in imports(path):
        if not module.startswith("gnet"):
            continue
        to = targets(module, name)
        if to == me or to in ROOT_NAMES:
            continue
        if to == "gnet" or LAYER.get(to, len(LAYERS)) >= LAYER[me]:
            wrong.append(f"line {line}: {module}{'.' + name if name else ''} ({to})")
    assert wrong == [], f"{me} (layer {LAYER[me]}) imports its own layer or above: {wrong}"


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: str(p.relative_to(GNET)))
def test_no_private_name_crosses_a_module(path):
    """``from m import _x`` of another module, or a private module ``gnet.a._b`` imported
    from outside the package ``gnet.a``. The shared helper modules at the root of gnet
    (``gnet._files``, ``gnet._validate``, ``gnet._cvxopt``) are imported for their public
    names."""
    me = module_name(path)
    package = me if path.name == "__init__.py" else me.rpartition(".")[0]
    wrong = []
    for line, module, name in imports(path):
        if not module.startswith("gnet"):
            continue
        if name and name.startswith("_") and not name.startswith("__") and module != me:
            wrong.append(f"line {line}: {name} from {module}")
        parts = module.split(".")
        for k, part in enumerate(parts[2:], start=2):
            owner = ".".join(parts[:k])
            if part.startswith("_") and not part.startswith("__") and \
                    not (package == owner or package.startswith(owner + ".")):
                wrong.append(f"line {line}: private module {module}")
                break
    assert wrong == [], wrong


def test_the_checks_find_what_they_must(tmp_path, monkeypatch):
    """A layer violation, a circle and a private crossing are each found."""
    pkg = tmp_path / "gnet"
    (pkg / "io").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "io" / "__init__.py").write_text("from gnet.io._assemble import x\n")
    (pkg / "network.py").write_text("def f():\n    from gnet.io import read_packing\n")
    (pkg / "lattice.py").write_text("from gnet.laplacian.solver import _private\n")
    monkeypatch.setattr(__import__(__name__), "GNET", pkg)
    with pytest.raises(AssertionError, match="line 2: gnet.io.read_packing"):
        test_imports_run_down_the_layers(pkg / "network.py")
    test_no_private_name_crosses_a_module(pkg / "io" / "__init__.py")  # inside its package
    with pytest.raises(AssertionError, match="_private from gnet.laplacian.solver"):
        test_no_private_name_crosses_a_module(pkg / "lattice.py")
    (pkg / "md.py").write_text("from gnet.io._assemble import y\n")
    with pytest.raises(AssertionError, match="private module gnet.io._assemble"):
        test_no_private_name_crosses_a_module(pkg / "md.py")

"""The table schema (gnet.schema) is what the commands write: every CSV of every command,
run at a tiny size, has exactly the schema's columns, with values of the schema's dtypes,
and every table of the schema is written by some run here."""

import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from gnet import schema
from gnet.cli import main

ROOT = Path(__file__).resolve().parents[1]
TINY = ["--lx", "4", "--ly", "10", "--realizations", "2", "--no-progress", "--no-figures"]
RUNS = {
    "elastic": ["elastic", *TINY],
    "qmodel": ["qmodel", *TINY],
    "crossover": ["crossover", *TINY, "--iterations", "3"],
    "crossover-unfitted": ["crossover", *TINY, "--iterations", "1"],  # every fit fails
    "md": ["md", "--n", "16", "--stages", "1", "--pi0", "6e-4", "--no-progress",
           "--no-figures"],
    "md-ensemble": ["md", "--n", "16", "--stages", "1", "--pi0", "6e-4", "--ensemble", "2",
                    "--no-progress", "--no-figures"],
    "analyze": ["analyze", str(ROOT / "data" / "gnet" / "P1"), "--no-figures"],
    "analyze-scalar": ["analyze", str(ROOT / "data" / "gnet" / "P1"), "--scalar-model",
                       "--no-figures"],
    "analyze-mechanics": ["analyze", str(ROOT / "data" / "gnet" / "P1"), "--mechanics",
                          "--fields", "w=2,grid=2", "--no-figures"],
    "analyze-series": ["analyze", str(ROOT / "data" / "gnet" / "P1"),
                       str(ROOT / "data" / "gnet" / "P10"), "--pressure-from", "meta",
                       "--scalar-model", "--mechanics", "--no-figures", "--topology",
                       "--communities", "0.5,1"],
    "analyze-3d": ["analyze", str(ROOT / "data" / "lammps_real" / "spheres_3d"), "--wall-types",
                   "2", "--local-columns", "i,j,fn,dx,dy,dz,dist", "--mechanics", "--no-figures",
                   "--friction", "yes"],  # normal forces only: the run's mu = 0.5 is given
    "analyze-3d-mechanics": ["analyze", str(ROOT / "data" / "mercury_real" / "spheres_3d"),
                             "--periodic-x", "--periodic-y", "--mechanics", "--fields",
                             "w=0.5,grid=1", "--no-figures", "--topology", "--communities"],
    "analyze-fields-velocity": ["analyze", str(ROOT / "data" / "lammps_real" /
                                            "granular_floor_2d"), "--wall-types", "2",
                                "--fields", "w=1,grid=1", "--no-figures"],  # vx vy: u_*, sk_*
    "analyze-run": ["analyze", str(ROOT / "data" / "lammps_real" / "run_2d"), "--frames",
                    "0:10000", "--wall-types", "2", "--local-columns", "i,j,fn,dx,dy,dist,tx,ty",
                    "--mechanics", "--no-figures", "--no-progress", "--topology",
                    "--communities"],
    "study-topology": ["study", "topology", "--preset", "_tiny", "--workers", "1",
                       "--no-progress"],
    "study-npi": ["study", "npi", "--preset", "_tiny", "--workers", "1", "--no-progress"],
}


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    """{run name: {schema key: csv path}} of every CSV the runs wrote."""
    out = {}
    for name, args in RUNS.items():
        folder = tmp_path_factory.mktemp(name)
        assert main([*args, "--out", str(folder)]) == 0, name
        files = {}
        for path in sorted(folder.rglob("*.csv")):
            command, rel = args[0], path.relative_to(folder).as_posix()
            if command == "study" and rel.startswith("md/"):  # gnet md's checkpoints
                command, rel = "md", re.sub(r"^md/[^/]+/", "", rel)
            rel = re.sub(r"^realization\d+/", "", rel)    # --ensemble: one folder each
            rel = re.sub(r"^variants/[^/]+_best\.csv$", "variants/<variant>_best.csv", rel)
            rel = re.sub(r"^stage\d+_x[^/]+/", "<stage>/", rel)
            files.setdefault(f"{command}/{rel}", path)
        out[name] = files
    return out


def _check_dtype(column: schema.Column, values: pd.Series, where: str):
    v = values.dropna()
    if column.dtype in ("int", "float"):
        num = pd.to_numeric(v, errors="coerce")
        assert num.notna().all(), \
            f"{where}: {column.name} has non-numbers {list(v[num.isna()])[:3]}"
        if column.dtype == "int":
            assert np.all(num == np.round(num)), f"{where}: {column.name} is not integral"
    elif column.dtype == "bool":
        assert set(v.astype(str)) <= {"True", "False"}, f"{where}: {column.name} is not bool"


@pytest.mark.parametrize("run", list(RUNS))
def test_every_csv_has_the_schema_columns_and_dtypes(written, run):
    assert written[run], f"{run} wrote no CSV"
    for key, path in written[run].items():
        assert key in schema.TABLES, f"{key} ({path.name}) is written but not in gnet.schema"
        frame = pd.read_csv(path, dtype=str, keep_default_na=False, na_values=[""])
        schema.check_columns(key, frame.columns)
        table = schema.TABLES[key]
        for col in table.columns + table.optional + tuple(c for _, c in table.placed):
            if col.name in frame:
                _check_dtype(col, frame[col.name], key)
    if run == "analyze-series":  # every table but chains.csv is labelled by Pi
        labelled = {k for k, p in written[run].items() if "Pi" in pd.read_csv(p, nrows=0)}
        assert labelled == set(written[run]) - {"analyze/chains.csv"}


def test_writers_put_columns_in_the_schema_order_and_refuse_others():
    frame = pd.DataFrame({"r": [1.0], "K1": [0.5], "pairs": [3], "r_left": [0.5],
                          "r_right": [1.5], "K1_err": [0.1], "realizations": [1], "Pi": [10.0]})
    assert list(schema.conform("analyze/K1.csv", frame).columns) == [
        "Pi", "r_left", "r_right", "r", "K1", "K1_err", "pairs", "realizations"]
    with pytest.raises(ValueError, match=r"analyze/K1.csv: .*extra \['nope'\]"):
        schema.conform("analyze/K1.csv", frame.assign(nope=1))
    with pytest.raises(ValueError, match=r"missing \['pairs'\]"):
        schema.conform("analyze/K1.csv", frame.drop(columns="pairs"))


@pytest.fixture(scope="module")
def networks(tmp_path_factory):
    """ForceNetwork.write_csv of a lattice and of a packing: {name: folder}."""
    from gnet import lattice
    from gnet.io import read_packing

    out = {}
    for name, net in (("lattice", lattice.elastic(4, 10, dist="uniform-k", seed=0)),
                      ("packing", read_packing(ROOT / "data" / "gnet" / "P1"))):
        out[name] = net.write_csv(tmp_path_factory.mktemp(name))
    return out


@pytest.mark.parametrize("name", ["lattice", "packing"])
def test_network_csv_has_the_schema_columns(networks, name):
    for file in ("nodes.csv", "edges.csv"):
        frame = pd.read_csv(networks[name] / file, dtype=str)
        schema.check_columns(f"network/{file}", frame.columns)
        table = schema.TABLES[f"network/{file}"]
        for col in table.columns + table.optional:
            if col.name in frame:
                _check_dtype(col, frame[col.name], file)


def test_every_schema_table_is_written(written, networks):
    seen = {key for files in written.values() for key in files}
    seen |= {k for k in schema.TABLES if k.startswith("paper/")}   # tested above
    seen |= {"network/nodes.csv", "network/edges.csv"}
    assert sorted(set(schema.TABLES) - seen) == []


def test_paper_tables_have_the_schema_columns(paper_tiny):
    """gnet paper's tables and claims.csv, in the schema's order (the writer puts them in
    it with :func:`gnet.schema.conform`)."""
    files = sorted(paper_tiny.glob("tables/*.csv")) + [paper_tiny / "claims.csv"]
    keys = set()
    for path in files:
        key = f"paper/{path.relative_to(paper_tiny).as_posix()}"
        keys.add(key)
        frame = pd.read_csv(path, dtype=str, keep_default_na=False, na_values=[""])
        schema.check_columns(key, frame.columns)
        table = schema.TABLES[key]
        for col in table.columns + table.optional:
            if col.name in frame:
                _check_dtype(col, frame[col.name], key)
    # the tiny preset has no Hertz packings; md_hertz_* follow the rule of md_linear_*
    # and a compare_<step>_failed table is written only when its step fails
    expected = {k for k in schema.TABLES if k.startswith("paper/") and "md_hertz" not in k
                and not k.endswith("_failed.csv")}
    assert sorted(expected - keys) == []


def test_check_columns_names_what_differs():
    names = schema.TABLES["analyze/K1.csv"].names
    schema.check_columns("analyze/K1.csv", names)
    with pytest.raises(ValueError, match=r"missing \['K1_err'\]"):
        schema.check_columns("analyze/K1.csv", [n for n in names if n != "K1_err"])
    with pytest.raises(ValueError, match=r"extra \['bogus'\]"):
        schema.check_columns("analyze/K1.csv", names + ["bogus"])
    with pytest.raises(ValueError, match="order"):
        schema.check_columns("analyze/K1.csv", names[::-1])
    schema.check_columns("analyze/K1.csv", names[::-1], ordered=False)
    with pytest.raises(ValueError, match=r"missing \['r'\]"):
        schema.check_columns("analyze/K1.csv", [n for n in names if n != "r"], ordered=False)
    with pytest.raises(ValueError, match="unknown table 'analyze/nope.csv'"):
        schema.check_columns("analyze/nope.csv", names)
    packings = schema.TABLES["analyze/packings.csv"].names
    schema.check_columns("analyze/packings.csv", packings + ["scalar_tensile_edges"])
    nodes = schema.TABLES["network/nodes.csv"].names
    schema.check_columns("network/nodes.csv", nodes + ["row", "fixed"])   # a subset, in order
    with pytest.raises(ValueError, match="order"):
        schema.check_columns("network/nodes.csv", nodes + ["fixed", "row"])


def test_schema_page_lists_every_column_once_per_table():
    page = schema.markdown()
    for key, table in schema.TABLES.items():
        command, file = key.split("/", 1)
        part = page.split(f"## `{schema.WRITERS[command]}`\n")[1].split("\n## ")[0]
        section = part.split(f"### `{file}`\n")[1].split("###")[0]
        rows = [line for line in section.splitlines() if line.startswith("| `")]
        assert [r.split("`")[1] for r in rows] == table.names + [
            c.name for c in tuple(c for _, c in table.placed) + table.optional]
    with pytest.raises(ValueError, match="dtype 'float32'"):
        schema.Column("x", "float32", "a_D", "bad dtype")


def test_the_committed_schema_page_is_current():
    """docs/schemas.md is committed (readable on a clone and the repository page), so it
    must be what gnet.schema says now."""
    page = (ROOT / "docs" / "schemas.md").read_text()
    assert page == schema.markdown(), (
        "docs/schemas.md is out of date; from the repository root run: python -c \"import "
        "gnet.schema as s; open('docs/schemas.md', 'w').write(s.markdown())\"")

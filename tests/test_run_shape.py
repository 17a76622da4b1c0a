"""The network's shape of a run (--topology, --communities, --vtk) computed frame by frame
in the streamed pass of gnet.runs.write_run: the files are byte for byte those of the
whole-run path (gnet.cli._topology.analyze_shape over every frame's network and the
whole particles table), the .vtu files come back from the records on a resume, Parquet
gets the same tables, and memory holds one frame's shape, not the run's."""

import argparse
import logging
import shutil
import tracemalloc
from pathlib import Path

import pandas as pd
import pytest

from gnet.cli import main
from gnet.cli._topology import analyze_shape
from gnet.io import write_table
from gnet.runs import RunPlan, read_spec, run_tables, source_of, write_run
from gnet.schema import conform

ROOT = Path(__file__).resolve().parents[1]
RUN = ROOT / "data" / "lammps_real" / "run_2d"
LAMMPS = dict(wall_types=[2], columns="i,j,fn,dx,dy,dist,tx,ty")
SHAPE = {"topology": True, "topology_walls": "exclude", "gammas": [0.5, 1.0], "vtk": True}
SHAPE_TABLES = {"persistence", "betti", "topology", "persistence_distances", "communities"}


def _files(folder: Path) -> dict[str, bytes]:
    return {p.relative_to(folder).as_posix(): p.read_bytes()
            for p in sorted(folder.rglob("*")) if p.is_file()
            and "realizations" not in p.parts and p.suffix in (".csv", ".vtu", ".pvd")}


def _whole(read: dict, spec: str, mechanics: bool, folder: Path) -> dict[str, bytes]:
    """The shape's files as the run path wrote them before streaming: every frame's
    tables whole (run_tables), then every analysed frame read again and given with the
    whole particles table to analyze_shape."""
    tables = run_tables(read, frames=spec, analysis={"mechanics": mechanics})
    source = source_of(read)
    frames = tables["frames"]
    ks = frames.loc[frames["status"] == "analysed", "frame"]
    items = [({"packing": RUN.name, "frame": int(k), source.clock: source.frames[int(k)].value},
              source.read(source.frames[int(k)])) for k in ks]
    args = argparse.Namespace(topology=True, topology_walls="exclude", communities="0.5,1",
                              vtk=True)
    parts = {"particles": conform("analyze/particles.csv", tables["particles"])}
    shaped = analyze_shape(args, parts, items, folder, run=RUN.name)
    for name, df in shaped.items():
        write_table(conform(f"analyze/{name}.csv", df), folder / f"{name}.csv")
    return {k: v for k, v in _files(folder).items()
            if k.startswith("vtk/") or k.endswith(".pvd") or k[:-4] in shaped}


@pytest.mark.parametrize("spec, mechanics", [("0:12500", True), ("50000:", False)])
def test_streamed_shape_is_the_whole_run_path_byte_for_byte(spec, mechanics, tmp_path,
                                                             caplog):
    caplog.set_level(logging.ERROR)
    read = read_spec(RUN, options=LAMMPS)
    out = tmp_path / "streamed"
    done = write_run(read, out, RunPlan(frames=spec, analysis={"mechanics": mechanics},
                                        shape=SHAPE))
    want = _whole(read, spec, mechanics, tmp_path / "whole")
    got = {k: v for k, v in _files(out).items() if k in want}
    assert sorted(got) == sorted(want) and got == want
    analysed = int((done["frames"]["status"] == "analysed").sum())
    assert len([k for k in want if k.startswith("vtk/")]) == analysed >= 4
    assert SHAPE_TABLES <= {k[:-4] for k in want} and "particles.csv" in want
    assert "community" in pd.read_csv(out / "particles.csv")
    dist = pd.read_csv(out / "persistence_distances.csv")
    assert len(dist) == (analysed - 1) * 5  # flag β0 β1 β2, graph β0 β1, per later frame
    first = done["shape"]["persistence"]
    assert first["frame"].nunique() == 1 and set(first["complex"]) == {"flag", "graph"}
    sizes = done["shape"]["community_sizes"]
    communities = pd.read_csv(out / "communities.csv")
    assert sizes["count"].sum() == len(communities)
    assert set(sizes["gamma"]) == {0.5, 1.0}


def test_a_resumed_run_writes_the_vtu_files_from_its_records(tmp_path, caplog):
    caplog.set_level(logging.ERROR)
    read = read_spec(RUN, options=LAMMPS)
    out = tmp_path / "run"
    plan = RunPlan(frames="50000:", shape=SHAPE)
    write_run(read, out, plan)
    first = _files(out)
    shutil.rmtree(out / "vtk")
    for f in out.glob("*.csv"):
        f.unlink()
    import gnet.runs

    calls = []
    real = gnet.runs.frame_shape

    def counted(*a, **k):
        calls.append(1)
        return real(*a, **k)

    gnet.runs.frame_shape = counted
    try:
        write_run(read, out, plan)
    finally:
        gnet.runs.frame_shape = real
    assert not calls  # every frame came from its record
    assert _files(out) == first


def test_parquet_run_gets_the_shape_tables_and_the_particles_community(tmp_path, caplog):
    """Before streaming, --table-format parquet with --communities on a run failed
    ("particles.parquet is a folder") after writing the .vtu files."""
    pytest.importorskip("pyarrow")
    caplog.set_level(logging.ERROR)
    args = ["analyze", str(RUN), "--frames", "55000:", "--wall-types", "2", "--local-columns",
            LAMMPS["columns"], "--topology", "--communities", "--no-figures", "--no-progress"]
    assert main([*args, "--out", str(tmp_path / "csv")]) == 0
    assert main([*args, "--table-format", "parquet", "--out", str(tmp_path / "pq")]) == 0
    for name in sorted(SHAPE_TABLES | {"particles"}):
        want = pd.read_csv(tmp_path / "csv" / f"{name}.csv")
        if "previous" in want:  # a frame label, text in the table (CSV reads it as int)
            want["previous"] = want["previous"].astype(str)
        got = pd.read_parquet(tmp_path / "pq" / f"{name}.parquet")
        if got["frame"].dtype.name == "category":
            got["frame"] = got["frame"].astype(int)
            got = got[want.columns].sort_values("frame", kind="stable").reset_index(drop=True)
        pd.testing.assert_frame_equal(got[want.columns], want, check_dtype=False)


def test_the_cli_figures_of_a_run_shape(tmp_path, caplog):
    caplog.set_level(logging.ERROR)
    out = tmp_path / "fig"
    assert main(["analyze", str(RUN), "--frames", "55000:", "--wall-types", "2",
                 "--local-columns", LAMMPS["columns"], "--topology", "--communities",
                 "--no-progress", "--out", str(out)]) == 0
    assert (out / "topology.png").stat().st_size > 0 and (out / "communities.png").is_file()


def test_a_run_shape_is_computed_in_about_one_frames_memory(tmp_path, caplog):
    """tracemalloc peak of the streamed run with --topology, --communities and --vtk
    against the same of its last frame (a generated lattice run, 24 frames of 400 discs,
    2.8 MB of tables and .vtu files; a first run untraced, for the imports): the frames'
    diagrams, communities and meshes are not held. Measured: 0.85 MB over the last
    frame's peak; the whole-run path (run_tables, then analyze_shape over every frame
    read again) 8.1 MB over it."""
    from test_frames import _lattice_dump

    caplog.set_level(logging.ERROR)
    parts, conts = _lattice_dump(tmp_path, snapshots=24, side=20)
    read = read_spec(parts, conts, options=dict(columns="i,j,fn", gap_tolerance=None))
    peaks = {}
    write_run(read, tmp_path / "warm", RunPlan(frames="last", lifetimes=False, shape=SHAPE))
    for spec in ("last", "all"):
        tracemalloc.start()
        try:
            write_run(read, tmp_path / spec, RunPlan(frames=spec, lifetimes=False, shape=SHAPE))
            peaks[spec] = tracemalloc.get_traced_memory()[1]
        finally:
            tracemalloc.stop()
    files = [p for p in (tmp_path / "all").rglob("*") if p.is_file()
             and "realizations" not in p.parts]
    size = sum(p.stat().st_size for p in files)
    assert len(list((tmp_path / "all" / "vtk").glob("*.vtu"))) == 24 and size > 1 << 20
    assert peaks["all"] - peaks["last"] < 0.5 * size

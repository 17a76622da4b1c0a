"""A run's tables streamed to disk as its frames finish (gnet.runs.write_run): the files
are byte for byte those of the tables built whole (run_tables, trajectory, write_table),
the lifetimes come from the same pass, memory holds one frame's analysis; the pieces
under it: gnet.ensemble.stream (results in index order, not kept) and
gnet.io.tables.TableStream (CSV appended, Parquet partitioned by frame)."""

import functools
import logging
import tracemalloc
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from gnet import ensemble
from gnet.analysis.trajectory import Trajectory, frame_contacts, trajectory
from gnet.io import frames
from gnet.io.tables import TableStream, write_table
from gnet.runs import RunPlan, read_spec, run_tables, write_run
from gnet.schema import conform

ROOT = Path(__file__).resolve().parents[1]
RUN = ROOT / "data" / "lammps_real" / "run_2d"
COLS = "i,j,fn,dx,dy,dist,tx,ty"
LAMMPS = dict(wall_types=[2], columns=COLS)


def _csv_bytes(df: pd.DataFrame, tmp_path: Path, name: str) -> bytes:
    return write_table(df, tmp_path / f"{name}.csv").read_bytes()


# ------------------------------------------------------------------ TableStream
def _part(k: int, n: int) -> pd.DataFrame:
    return pd.DataFrame({"frame": [k] * n, "x": np.arange(n) / 3.0 + k, "n": np.arange(n),
                         "s": [f"a,{i}" if i % 2 else "b" for i in range(n)]})


def test_csv_stream_is_the_concatenated_table_byte_for_byte(tmp_path):
    parts = [_part(0, 5), _part(1, 3).iloc[:0], _part(2, 7)]  # an empty part of like dtypes
    stream = TableStream(tmp_path / "t.csv")
    for p in parts:
        stream.add(p)
        assert not (tmp_path / "t.csv").exists()  # in place only when closed
    assert stream.uniform and stream.close() == tmp_path / "t.csv"
    whole = _csv_bytes(pd.concat(parts, ignore_index=True), tmp_path, "whole")
    assert (tmp_path / "t.csv").read_bytes() == whole
    pd.testing.assert_frame_equal(pd.read_csv(tmp_path / "t.csv"),
                                  pd.read_csv(tmp_path / "whole.csv"))


def test_unlike_parts_are_flagged_and_abort_leaves_nothing(tmp_path):
    stream = TableStream(tmp_path / "t.csv")
    stream.add(_part(0, 3))
    stream.add(_part(1, 3).astype({"n": float}))  # pandas.concat would make n float
    assert not stream.uniform
    stream.abort()
    assert list(tmp_path.iterdir()) == []
    other = TableStream(tmp_path / "u.csv")
    other.add(_part(0, 3))
    other.add(_part(1, 3)[["frame", "x", "n"]])
    assert not other.uniform
    assert TableStream(tmp_path / "v.csv").close() is None


def test_parquet_stream_is_partitioned_by_frame(tmp_path):
    pytest.importorskip("pyarrow")
    parts = [_part(0, 5), _part(3, 3).iloc[:0], _part(4, 2)]
    stream = TableStream(tmp_path / "t.parquet", partition="frame")
    for p in parts:
        stream.add(p)
    stream.close()
    assert sorted(p.name for p in (tmp_path / "t.parquet").iterdir()) == ["frame=0", "frame=4"]
    back = pd.read_parquet(tmp_path / "t.parquet")
    back["frame"] = back["frame"].astype(int)
    want = pd.concat(parts, ignore_index=True)
    pd.testing.assert_frame_equal(back.sort_values(["frame", "n"]).reset_index(drop=True),
                                  want[back.columns], check_dtype=False)
    with pytest.raises(ValueError, match="holds 2 values of frame; add one at a time"):
        again = TableStream(tmp_path / "u.parquet", partition="frame")
        again.add(pd.concat(parts, ignore_index=True))
    again.abort()
    # a second run replaces the dataset whole
    stream = TableStream(tmp_path / "t.parquet", partition="frame")
    stream.add(_part(7, 1))
    stream.close()
    assert [p.name for p in (tmp_path / "t.parquet").iterdir()] == ["frame=7"]


# ------------------------------------------------------------------ ensemble.stream
def _square(ss, index):
    return {"index": index, "value": np.arange(index + 1) ** 2}


@pytest.mark.parametrize("workers", [1, 2])
def test_stream_hands_the_results_over_in_index_order(workers, tmp_path):
    seen = []
    ensemble.stream(_square, 6, lambda i, r: seen.append((i, r)), workers=workers,
                    progress=False)
    assert [i for i, _ in seen] == list(range(6))
    whole = ensemble.run(_square, 6, progress=False)
    for (_, r), w in zip(seen, whole):
        assert r["index"] == w["index"] and np.array_equal(r["value"], w["value"])
    with pytest.raises(ValueError, match="sed: not an option of gnet.ensemble.stream"):
        ensemble.stream(_square, 2, print, sed=1)


def test_stream_reads_saved_results_when_their_turn_comes(tmp_path):
    key = {"test": "stream"}
    ensemble.run(_square, 4, out=tmp_path, key=key, progress=False)
    saved = sorted((tmp_path / "realizations").rglob("*.npz"))
    saved[1].unlink()
    seen = []
    ensemble.stream(_square, 4, lambda i, r: seen.append((i, int(r["value"][-1]))),
                    out=tmp_path, key=key, progress=False)
    assert seen == [(0, 0), (1, 1), (2, 4), (3, 9)]


# ------------------------------------------------------------------ write_run
def test_frame_contacts_give_the_trajectory_of_the_networks():
    nets = list(frames(RUN, frames="50000:", **LAMMPS))
    direct = trajectory(nets, chains=True)
    run = Trajectory(chains=True)
    for net in nets:
        run.add_frame(frame_contacts(net, chains=True))
    for name, df in run.tables().items():
        pd.testing.assert_frame_equal(df, direct[name], check_exact=True)


def _whole(read, spec, mechanics, tmp_path) -> dict[str, bytes]:
    """The files as run_tables + trajectory + write_table give them, tables built whole."""
    tables = run_tables(read, frames=spec, analysis={"mechanics": mechanics})
    frames_ = tables.pop("frames")
    done = frames_[frames_["status"] == "analysed"]["frame"].tolist()
    traj = trajectory((n for n in frames(RUN, frames="all", **LAMMPS)
                       if n.meta["frame"] in done), chains=mechanics)
    survival = traj["frames"][["frame", "contacts", "survival_next"]].rename(
        columns={"contacts": "contact_pairs"})
    frames_ = frames_.merge(survival, on="frame", how="left")
    frames_["contact_pairs"] = pd.Series(
        [None if pd.isna(v) else int(v) for v in frames_["contact_pairs"]], dtype=object)
    tables.update(frames=frames_, contacts_lifetime=traj["contacts_lifetime"])
    if mechanics:
        tables["chain_persistence"] = traj["chain_persistence"]
    folder = tmp_path / "whole"
    return {f"{name}.csv": write_table(conform(f"analyze/{name}.csv", df),
                                       folder / f"{name}.csv").read_bytes()
            for name, df in tables.items()}


@pytest.mark.parametrize("spec, mechanics", [("0:15000", True), ("45000:", False)])
def test_streamed_files_are_the_whole_tables_byte_for_byte(spec, mechanics, tmp_path, caplog):
    caplog.set_level(logging.ERROR)
    read = read_spec(RUN, options=LAMMPS)
    out = tmp_path / "streamed"
    done = write_run(read, out, RunPlan(frames=spec, analysis={"mechanics": mechanics}))
    got = {p.name: p.read_bytes() for p in sorted(out.glob("*.csv"))}
    want = _whole(read, spec, mechanics, tmp_path)
    assert sorted(got) == sorted(want) and got == want
    assert ("chain_persistence.csv" in got) == mechanics
    last = done["frames"]["frame"].iloc[-1]
    assert set(done["last"]) == {p[:-4] for p in want} - {
        "frames", "contacts_lifetime", "chain_persistence"}
    assert (done["last"]["packings"]["frame"] == last).all()


def _float_n_c(task, ss, index, *, job):
    """A frame task whose frame 1 has a float N_C in its packings table."""
    result = task(ss, index, job=job)
    if index == 1 and result["tables"]:
        result["tables"]["packings"] = result["tables"]["packings"].astype({"N_C": float})
    return result


def test_frames_whose_tables_differ_in_dtype_are_written_whole(tmp_path, monkeypatch, caplog):
    import gnet.runs

    caplog.set_level(logging.ERROR)
    monkeypatch.setattr(gnet.runs, "frame_task",
                        functools.partial(_float_n_c, gnet.runs.frame_task))
    read = read_spec(RUN, options=LAMMPS)
    out = tmp_path / "streamed"
    write_run(read, out, RunPlan(frames="50000:", lifetimes=False))
    text = (out / "packings.csv").read_text().splitlines()
    whole = run_tables(read, frames="50000:")["packings"]
    assert whole["N_C"].dtype == float  # pandas.concat of int and float frames
    assert (out / "packings.csv").read_bytes() == _csv_bytes(
        conform("analyze/packings.csv", whole), tmp_path, "packings")
    assert len(text) == 1 + 5 and not (out / "contacts_lifetime.csv").exists()


def test_nothing_is_written_when_no_frame_can_be_analysed(tmp_path):
    read = read_spec(RUN, options=LAMMPS)
    with pytest.raises(ValueError, match="no contacts yet"):
        write_run(read, tmp_path / "out", RunPlan(frames="0"))
    assert not list((tmp_path / "out").glob("*.csv"))


def test_a_run_is_written_in_about_one_frames_memory(tmp_path, caplog):
    """tracemalloc peak of the whole streamed run against the run of its last frame: the
    tables of 24 frames are not held (a generated lattice run, 400 discs a frame). Held, as
    run_tables holds them, they cost more than their CSV text: 8.6 MB over one frame's
    peak for 40 frames of 900 discs, 3.1 MB of CSV (2.8x); streamed, 0.07 MB alone and
    0.30 MB over 0.92 MB of CSV in a session of other tests (module caches)."""
    from test_frames import _lattice_dump

    caplog.set_level(logging.ERROR)
    parts, conts = _lattice_dump(tmp_path, snapshots=24, side=20)
    read = read_spec(parts, conts, options=dict(columns="i,j,fn", gap_tolerance=None))
    peaks = {}
    for spec in ("last", "all"):
        tracemalloc.start()
        try:
            write_run(read, tmp_path / spec, RunPlan(frames=spec, lifetimes=spec == "all"))
            peaks[spec] = tracemalloc.get_traced_memory()[1]
        finally:
            tracemalloc.stop()
    size = sum(p.stat().st_size for p in (tmp_path / "all").glob("*.csv"))
    assert size > 1 << 19
    assert peaks["all"] - peaks["last"] < 0.5 * size


def test_the_bar_counts_frames_and_the_text_read_of_a_big_file():
    from gnet.io import frames_of
    from gnet.runs import FramesBar

    source = frames_of(RUN, **LAMMPS)
    sizes = sum((RUN / f).stat().st_size for f in ("particles.dump", "contacts.local"))
    assert source.total_bytes == sizes and source.extent[24] == sizes
    assert list(source.extent.values()) == sorted(source.extent.values())
    bar = FramesBar(source, [20, 24], show=True)
    bar.update(0)
    assert bar.bar.n == 1 and bar.bar.postfix == f"read {source.extent[20] / 1e3:.0f} kB/743 kB"
    bar.update(1)
    assert bar.bar.n == 2 and bar.bar.postfix == "read 743 kB/743 kB"
    bar.close()
    per_file = frames_of(RUN / "particles", RUN / "contacts", **LAMMPS)
    assert per_file.extent == {} and per_file.total_bytes == 0  # one file per snapshot


def test_parquet_tables_are_one_dataset_per_kind_partitioned_by_frame(tmp_path, caplog):
    pytest.importorskip("pyarrow")
    from gnet.cli import main

    caplog.set_level(logging.ERROR)
    args = ["analyze", str(RUN), "--frames", "50000:", "--wall-types", "2", "--local-columns",
            COLS, "--no-figures", "--no-progress"]
    assert main([*args, "--out", str(tmp_path / "csv")]) == 0
    assert main([*args, "--table-format", "parquet", "--out", str(tmp_path / "pq")]) == 0
    parts = tmp_path / "pq" / "particles.parquet"
    assert parts.is_dir() and sorted(p.name for p in parts.iterdir()) == [
        f"frame={k}" for k in range(20, 25)]
    for csv in sorted((tmp_path / "csv").glob("*.csv")):
        want = pd.read_csv(csv)
        got = pd.read_parquet(tmp_path / "pq" / f"{csv.stem}.parquet")
        if "frame" in got and got["frame"].dtype.name == "category":  # the partition key
            assert (tmp_path / "pq" / f"{csv.stem}.parquet").is_dir()
            got["frame"] = got["frame"].astype(int)
            got = got[want.columns].sort_values("frame", kind="stable").reset_index(drop=True)
        else:
            assert csv.stem in ("frames", "contacts_lifetime")
        for c in want.columns:  # text: CSV reads an empty cell back as NaN
            if not pd.api.types.is_numeric_dtype(got[c]):
                want[c], got[c] = (v[c].astype(object).fillna("").astype(str)
                                   for v in (want, got))
        pd.testing.assert_frame_equal(got, want, check_dtype=False, atol=1e-12)

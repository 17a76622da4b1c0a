"""A gzipped MercuryDPM run (.data and .fstat gzipped, told by their first bytes) read frame
by frame through the byte-offset indexes of gnet.io.mercury_index: the same indexes as
the plain files', every frame the network the whole-file reader gives, frames in order
read in one forward pass over each file, and the run's tables those of the plain run.
The gzipped copies of data/mercury_real/run are made here."""

import gzip
import logging
import shutil
from pathlib import Path

import numpy as np
import pytest

import gnet.io.runs
from gnet.io import frames_of, read_mercury
from gnet.io.gzipped import ByteReader
from gnet.io.mercury_index import index_data, index_fstat, read_frame
from gnet.runs import RunPlan, read_spec, write_run

ROOT = Path(__file__).resolve().parents[1]
RUN = ROOT / "data" / "mercury_real" / "run"


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """(plain, gzipped) folders ``run`` of the same two files."""
    top = tmp_path_factory.mktemp("mercury")
    plain, gz = top / "plain" / "run", top / "gz" / "run"
    plain.mkdir(parents=True)
    gz.mkdir(parents=True)
    for name in ("packing.data", "packing.fstat"):
        shutil.copy(RUN / name, plain / name)
        (gz / name).write_bytes(gzip.compress((RUN / name).read_bytes(), mtime=0))
    return plain, gz


def test_the_gzip_indexes_are_the_plain_ones(runs):
    plain, gz = runs
    assert (gz / "packing.data").read_bytes()[:2] == b"\x1f\x8b"
    for index, fields in ((index_data, ("time", "n", "box", "first", "start", "length")),
                          (index_fstat, ("time", "rows", "line", "start", "length"))):
        a, b = (index(f / ("packing.data" if index is index_data else "packing.fstat"))
                for f in (plain, gz))
        assert not a.gzip and b.gzip and a.size == b.size > 0
        for name in fields:
            assert np.array_equal(getattr(a, name), getattr(b, name)), name
    assert index_data(gz / "packing.data").size == (RUN / "packing.data").stat().st_size


def _same(net, whole) -> None:
    for f in ("pos", "radius", "i", "j", "force", "ft", "kind", "id", "vel"):
        a, b = getattr(net, f, None), getattr(whole, f, None)
        assert (a is None and b is None) or np.array_equal(a, b), f
    assert net.meta.keys() == whole.meta.keys()
    for key, value in whole.meta.items():
        assert repr(net.meta[key]) == repr(value), key


def test_every_gzipped_frame_is_what_the_whole_file_reader_reads(runs, caplog):
    caplog.set_level(logging.ERROR)
    _, gz = runs
    data, fstat = index_data(gz / "packing.data"), index_fstat(gz / "packing.fstat")
    assert len(data) == 32
    for k in range(len(data)):  # every frame is read (those landing are refused later)
        whole = read_mercury(gz / "packing.data", time=float(data.time[k]))
        _same(read_frame(data, k, fstat), whole)


def test_frames_in_order_are_one_pass_over_each_gzipped_file(runs, monkeypatch, caplog):
    caplog.set_level(logging.ERROR)
    _, gz = runs
    starts = []
    real = ByteReader._restart

    def counted(self, start):
        starts.append((self.index.path.name, start))
        return real(self, start)

    def whole(*args, **kwargs):
        raise AssertionError("the whole-file reader was called")

    monkeypatch.setattr(ByteReader, "_restart", counted)
    monkeypatch.setattr(gnet.io.runs, "read_mercury", whole)
    run = frames_of(gz / "packing.data")
    assert len(run) == 32 and run.total_bytes == sum(
        (RUN / f).stat().st_size for f in ("packing.data", "packing.fstat"))
    nets = [run.read(frame) for frame in run.frames[12:]]
    assert sorted(name for name, _ in starts) == ["packing.data", "packing.fstat"]
    assert all(n.meta["time"] == f.value for n, f in zip(nets, run.frames[12:]))
    _same(run.read(run.frames[12]), nets[0])  # back in the file: the same frame again


def test_the_gzipped_run_writes_the_plain_runs_tables(runs, tmp_path, caplog):
    caplog.set_level(logging.ERROR)
    plain, gz = runs
    for folder, name in ((plain, "plain"), (gz, "gz")):
        write_run(read_spec(folder / "packing.data"), tmp_path / name,
                  RunPlan(frames="2:"))
    files = sorted(p.name for p in (tmp_path / "plain").glob("*.csv"))
    assert "contacts_lifetime.csv" in files and "particles.csv" in files
    for name in files:
        assert (tmp_path / "gz" / name).read_bytes() == (tmp_path / "plain" / name).read_bytes()

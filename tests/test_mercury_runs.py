"""A MercuryDPM run of many output times in one .data/.fstat pair, read frame by frame
through byte-offset indexes (gnet.io.mercury_index): data/mercury_real/run, written by
MercuryDPM (GnetFixtures run: 150 discs landing, 32 output times t = 0, 0.1, ..., 3,
3.0004). Every count checked against the raw files, parsed here with numpy alone."""

import logging
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from gnet.cli import main
from gnet.io import FileFormatError, frames_of, read_mercury
from gnet.io.mercury_index import contacts_at, index_data, index_fstat, read_frame

ROOT = Path(__file__).resolve().parents[1]
RUN = ROOT / "data" / "mercury_real" / "run"
DATA, FSTAT = RUN / "packing.data", RUN / "packing.fstat"


@pytest.fixture(scope="module")
def raw():
    """Per frame from the raw files: time, N (the header's count) and the .fstat rows."""
    lines = DATA.read_text().splitlines()
    heads, k = [], 0
    while k < len(lines):
        n, t = lines[k].split()[:2]
        heads.append((float(t), int(n)))
        k += 1 + int(n)
    rows = np.loadtxt(FSTAT, comments="#")
    return heads, rows


def test_the_indexes_list_every_output_time(raw):
    heads, rows = raw
    data, fstat = index_data(DATA), index_fstat(FSTAT)
    assert len(data) == 32 and data.dim == 2
    assert data.time.tolist() == [t for t, _ in heads] and data.n.tolist() == [n for _, n in heads]
    assert np.allclose(data.time[:31], np.arange(31) / 10) and data.time[-1] == 3.0004
    assert fstat.time.tolist() == data.time.tolist()
    counts = [int((np.abs(rows[:, 0] - t) <= 1e-9).sum()) for t in fstat.time]
    assert fstat.rows.tolist() == counts and sum(counts) == len(rows)
    values, lines = contacts_at(fstat, 2.5)
    want = rows[np.abs(rows[:, 0] - 2.5) <= 1e-9]
    np.testing.assert_array_equal(values, want)
    text = FSTAT.read_text().splitlines()
    assert [float(text[k - 1].split()[0]) for k in lines] == [2.5] * len(lines)


@pytest.mark.parametrize("case, options", [("run", {}), ("flat", {"periodic_x": True}),
                                           ("rough", {"fixed_as_wall": True})])
def test_an_indexed_frame_is_what_read_mercury_reads(case, options, caplog):
    caplog.set_level(logging.ERROR)
    path = ROOT / "data" / "mercury_real" / case / "packing.data"
    data, fstat = index_data(path), index_fstat(path.with_suffix(".fstat"))
    for k in (0, len(data) // 2, -1):
        try:
            whole = read_mercury(path, time=float(data.time[k]), **options)
        except ValueError as exc:
            with pytest.raises(type(exc), match="^" + str(exc)[:40]):
                read_frame(data, k, fstat, **options)
            continue
        net = read_frame(data, k, fstat, **options)
        for f in ("pos", "radius", "i", "j", "force", "ft", "kind", "id"):
            a, b = getattr(net, f, None), getattr(whole, f, None)
            assert (a is None and b is None) or np.array_equal(a, b), f
        assert net.meta.keys() == whole.meta.keys()
        for key, value in whole.meta.items():  # some values are arrays
            assert repr(net.meta[key]) == repr(value), key


def test_a_run_over_all_frames_agrees_with_the_raw_files(raw, tmp_path, caplog):
    caplog.set_level(logging.ERROR)
    heads, rows = raw
    out = tmp_path / "out"
    assert main(["analyze", str(DATA), "--frames", "all", "--no-figures", "--no-progress",
                 "--out", str(out)]) == 0
    frames = pd.read_csv(out / "frames.csv")
    assert frames["time"].tolist() == [t for t, _ in heads]
    done = frames[frames["status"] == "analysed"]
    refused = frames.loc[frames["status"] != "analysed", "frame"].tolist()
    assert len(done) == 21 and refused == [*range(10), 11]  # too few contacts while landing
    for _, f in done.iterrows():
        at = rows[np.abs(rows[:, 0] - f["time"]) <= 1e-9]
        i, j, fn, ny = at[:, 1], at[:, 2], at[:, 8], at[:, 11]
        bottom = (j == -1) & (fn > 0)  # the floor is wall 0; walls 1, 2 are the sides
        assert f["N"] == heads[int(f["frame"])][1]
        # N_C: disc pairs (each row written twice) and every wall contact, the side
        # walls' included (no edge of the flat view, but counted by Z and the rattlers)
        assert f["N_C"] == ((i >= 0) & (j >= 0) & (i < j) & (fn > 0)).sum() + (
            (j < 0) & (fn > 0)).sum()
        assert f["wall_force_bottom"] == pytest.approx((fn[bottom] * np.abs(ny[bottom])).sum(),
                                                       rel=1e-9)
    packings = pd.read_csv(out / "packings.csv")
    assert packings["frame"].tolist() == done["frame"].tolist()
    life = pd.read_csv(out / "contacts_lifetime.csv")
    assert life["frames_alive"].max() <= 21 and (life["first_frame"] >= 10).all()


def test_a_truncated_data_file_is_refused_as_the_reader_refuses_it(tmp_path):
    text = DATA.read_bytes()
    cut = tmp_path / "cut.data"
    cut.write_bytes(text[:text.rfind(b"\n", 0, len(text) - 2000) + 1])
    with pytest.raises(FileFormatError) as whole:
        read_mercury(cut, FSTAT)
    with pytest.raises(FileFormatError) as indexed:
        index_data(cut)
    assert str(indexed.value) == str(whole.value)
    assert "announces 150 particles but the file ends after" in str(indexed.value)
    cut.write_bytes(text[:-1])
    with pytest.raises(FileFormatError, match="does not end with a newline"):
        index_data(cut)
    bad = tmp_path / "bad.fstat"
    bad.write_text("0 1 2\n" + FSTAT.read_text())
    with pytest.raises(FileFormatError, match=r"bad.fstat: line 1: a contact row before the "
                       "first '# time' line"):
        index_fstat(bad)


def test_frames_of_a_one_file_run_reads_by_index():
    run = frames_of(DATA)
    assert len(run) == 32 and run.frames[-1].value == 3.0004
    assert [int(f.value * 10 + 1e-9) for f in run.select("1:2:0.5")] == [10, 15, 20]
    net = run.read(run.frames[20])
    assert net.meta["frame"] == 20 and net.meta["time"] == 2.0

"""gnet.io.snapshots on a real LAMMPS run (data/lammps_real/run_2d, LAMMPS 22 Jul 2025):
the byte-offset index of a many-snapshot dump, one block at a time, per-snapshot gzipped
files, frame selection and pairing; every reference number from LAMMPS's reference.txt."""

import gzip
import logging
import tracemalloc
from pathlib import Path

import numpy as np
import pytest

from gnet.io import FileFormatError
from gnet.io.selection import files_of_run, pair_by_timestep, select_frames
from gnet.io.snapshots import index_lammps_dump, iter_blocks, read_block

RUN = Path(__file__).resolve().parents[1] / "data" / "lammps_real" / "run_2d"
PARTICLES, CONTACTS = RUN / "particles.dump", RUN / "contacts.local"


@pytest.fixture(scope="module")
def reference(run_2d_reference):
    """LAMMPS's own numbers of every snapshot of run_2d (tests/conftest.py)."""
    return run_2d_reference


@pytest.fixture(scope="module")
def particles():
    return index_lammps_dump(PARTICLES)


@pytest.fixture(scope="module")
def contacts():
    return index_lammps_dump(CONTACTS)


# ------------------------------------------------------------------ the real run
def test_index_finds_every_snapshot_of_the_run(particles, contacts, reference):
    assert len(particles) == len(contacts) == 25
    assert particles.kind == "ATOMS" and contacts.kind == "ENTRIES"
    assert not particles.gzip and particles.dropped is None
    np.testing.assert_array_equal(particles.timestep, reference["step"])
    np.testing.assert_array_equal(contacts.timestep, np.arange(0, 60001, 2500))
    np.testing.assert_array_equal(particles.rows, reference["atoms"])
    np.testing.assert_array_equal(contacts.rows, reference["rows"])
    assert contacts.rows[0] == 0  # step 0: the grains have not met yet
    np.testing.assert_array_equal(particles.time, reference["time"])  # dump_modify time yes
    assert np.isnan(contacts.time).all()
    np.testing.assert_array_equal(particles.bounds[-1], [[0, 15], [-1, 30], [-0.5, 0.5]])
    assert particles.flags[0] == ("pp", "ff", "pp")
    assert particles.columns[0] == ("id", "type", "x", "y", "z", "radius", "vx", "vy")
    assert "25 snapshots" in repr(particles)


def test_blocks_match_lammps_reference(particles, contacts, reference):
    for k in range(len(particles)):
        cols, header, atoms = read_block(particles, k)
        assert atoms.shape == (reference["atoms"][k], 8) and atoms.dtype == np.float64
        assert header["timestep"] == reference["step"][k] and header["time"] == reference["time"][k]
        np.testing.assert_array_equal(np.sort(atoms[:, 0]), np.arange(1, 196))
        assert (atoms[atoms[:, 1] == 2, 0] <= 15).all()  # the 15 floor discs come first
        cols, header, rows = read_block(contacts, k)
        assert cols == ["c_pl[1]", "c_pl[2]", "c_pf[1]", "c_pf[2]", "c_pf[3]", "c_pf[4]",
                        "c_pt[1]", "c_pt[2]"]
        assert rows.shape == (reference["rows"][k], 8)
        # LAMMPS sums the rows' force exactly; the dump prints 6 digits of each
        assert rows[:, 2].sum() == pytest.approx(reference["fsum"][k], rel=1e-5, abs=1e-9)
        if rows.size:
            assert (rows[:, 5] > 0).all() and np.isin(rows[:, :2], atoms[:, 0]).all()


def test_contact_rows_give_lammps_floor_force(contacts, reference):
    """Σ over the floor discs (ids 1-15) of the whole contact force, normal fn·(dx, dy)/dist
    plus tangential (tx, ty), all on patom1 (dx = x1 - x2): LAMMPS's Σ fx, Σ fy on them."""
    for k in range(1, len(contacts)):
        i, j, fn, dx, dy, dist, tx, ty = read_block(contacts, k)[2].T
        on_1 = np.column_stack([fn * dx / dist + tx, fn * dy / dist + ty])
        side = (i <= 15).astype(float) - (j <= 15)   # + on patom1, - on patom2
        floor = (on_1 * side[:, None]).sum(axis=0)
        lammps = [reference["fwx"][k], reference["fwy"][k]]
        # 6 printed digits a row; in motion (step 2500) 1.4e-3 of the force apart
        np.testing.assert_allclose(floor, lammps, rtol=0, atol=2e-3 * abs(lammps[1]))


def test_per_snapshot_gz_files_are_the_one_file_dump(particles, contacts):
    for one_file, folder, pattern in ((particles, RUN / "particles", "dump.*.gz"),
                                      (contacts, RUN / "contacts", "local.*.gz")):
        files = files_of_run(folder)
        assert files == files_of_run(folder / pattern)
        assert [int(f.name.split(".")[1]) for f in files] == one_file.timestep.tolist()
        text = PARTICLES.read_bytes() if one_file is particles else CONTACTS.read_bytes()
        ends = list(one_file.start[1:]) + [len(text)]
        for k, f in enumerate(files):
            each = index_lammps_dump(f)
            assert each.gzip and len(each) == 1 and each.timestep[0] == one_file.timestep[k]
            # byte for byte: the gz file's text is the one-file dump's snapshot
            assert gzip.decompress(f.read_bytes()) == text[one_file.start[k]:ends[k]]
            a, b = read_block(each, 0), read_block(one_file, k)
            assert a[0] == b[0]
            np.testing.assert_array_equal(a[2], b[2])


def test_gzip_checkpoints_read_any_block(particles, tmp_path):
    """A many-snapshot .gz indexed with small chunks and checkpoints: every block is the
    plain file's; two gzip members (a .gz appended to) read on."""
    raw = PARTICLES.read_bytes()
    half = int(particles.start[12])
    gz = tmp_path / "particles.dump.gz"
    gz.write_bytes(gzip.compress(raw[:half], mtime=0) + gzip.compress(raw[half:], mtime=0))
    index = index_lammps_dump(gz, chunk_bytes=4096, checkpoint_bytes=20000)
    assert index.gzip and len(index.checkpoints) > 5
    np.testing.assert_array_equal(index.data_start, particles.data_start)
    for k in (0, 11, 12, 13, 24, 5):
        np.testing.assert_array_equal(read_block(index, k)[2], read_block(particles, k)[2])
    # in file order one pass; out of order each block restarts from its checkpoint
    for order in (None, [3, 4, 20, 24], [24, 0, 12, -1]):
        ks = range(25) if order is None else order
        for (_, header, data), k in zip(iter_blocks(index, order), ks, strict=True):
            assert header["timestep"] == particles.timestep[k]
            np.testing.assert_array_equal(data, read_block(particles, k)[2])
    with pytest.raises(IndexError, match="snapshot 25 of a file of 25"):
        next(iter_blocks(index, [0, 25]))


# ------------------------------------------------------------------ a hand-made file
HAND = b"""ITEM: TIME
0.5
ITEM: TIMESTEP
100
ITEM: NUMBER OF ENTRIES
2
ITEM: BOX BOUNDS pp ff pp
0 10
-1 20
-0.5 0.5
ITEM: ENTRIES patom1 patom2 force
1 2 0.25~
2 3 1.5e-3~
ITEM: TIMESTEP
200
ITEM: NUMBER OF ENTRIES
0
ITEM: BOX BOUNDS xy xz yz pp ff pp
0 10 0
-1 20 0
-0.5 0.5 0
ITEM: ENTRIES patom1 patom2 force
ITEM: TIMESTEP
300
ITEM: NUMBER OF ENTRIES
1
ITEM: BOX BOUNDS pp ff ff
0 12
-2 22
-1 1
ITEM: ENTRIES patom1 patom2 force
4 5 -2~
""".replace(b"~", b" ")  # LAMMPS ends dump local rows with a space


def test_hand_made_three_snapshots(tmp_path):
    path = tmp_path / "hand.local"
    path.write_bytes(HAND)
    index = index_lammps_dump(path, chunk_bytes=16)  # chunks cut every line
    assert index.timestep.tolist() == [100, 200, 300] and index.rows.tolist() == [2, 0, 1]
    assert index.start.tolist() == [0, HAND.index(b"ITEM: TIMESTEP\n200"),
                                    HAND.index(b"ITEM: TIMESTEP\n300")]
    first = HAND.index(b"1 2 0.25")
    assert index.data_start[0] == first and index.data_length[0] == len(b"1 2 0.25 \n2 3 1.5e-3 \n")
    assert index.data_line.tolist() == [12, 23, 32]
    assert index.time[0] == 0.5 and np.isnan(index.time[1:]).all()
    cols, header, data = read_block(index, 0)
    assert cols == ["patom1", "patom2", "force"] and header["line"] == 12
    np.testing.assert_array_equal(data, [[1, 2, 0.25], [2, 3, 1.5e-3]])
    assert read_block(index, 1)[2].shape == (0, 3)
    np.testing.assert_array_equal(read_block(index, -1)[2], [[4, 5, -2]])
    assert read_block(index, 1)[1]["bounds"].tolist() == [[0, 10], [-1, 20], [-0.5, 0.5]]
    assert read_block(index, 2)[1]["bounds"].tolist() == [[0, 12], [-2, 22], [-1, 1]]
    assert index.flags == [("pp", "ff", "pp")] * 2 + [("pp", "ff", "ff")]
    with pytest.raises(IndexError, match="snapshot 3 of a file of 3"):
        read_block(index, 3)
    assert index_lammps_dump(path).data_start.tolist() == index.data_start.tolist()


@pytest.mark.parametrize("change, message", [
    ((b"ENTRIES\n1\n", b"ENTRIES\n0\n"),   # the last snapshot: more rows than announced
     r"line 26: snapshot at timestep 300: 'ITEM: NUMBER OF ENTRIES' announces 0 rows but "
     r"the block has 1"),
    ((b"TIME\n0.5\n", b"TIME\nhalf\n"), r"line 2: snapshot 1 \(the first snapshot\): "
     r"'ITEM: TIME' is not followed by one number"),
    ((b"TIMESTEP\n200\n", b"TIMESTEP\n200\nITEM: TIMESTEP\n201\n"),
     r"line 16: snapshot at timestep 200: a second 'ITEM: TIMESTEP' before its data block"),
])
def test_hand_made_file_refused_when_garbled(tmp_path, change, message):
    path = tmp_path / "hand.local"
    path.write_bytes(HAND.replace(*change))
    with pytest.raises(FileFormatError, match="hand.local: " + message):
        index_lammps_dump(path)


# ------------------------------------------------------------------ bad files
def write(tmp_path, data: bytes, name="bad.dump") -> Path:
    path = tmp_path / name
    path.write_bytes(data)
    return path


def test_truncated_last_snapshot_is_left_out_with_a_warning(tmp_path, caplog, particles):
    raw = PARTICLES.read_bytes()
    cut = int(particles.data_start[-1]) + 1000  # 1000 bytes into the last block, mid-row
    path = write(tmp_path, raw[:cut])
    with caplog.at_level(logging.WARNING, logger="gnet.io.snapshots"):
        index = index_lammps_dump(path)
    assert len(index) == 24 and index.timestep[-1] == 57500
    rows = raw[int(particles.data_start[-1]):cut].count(b"\n")
    assert (f"snapshot at timestep 60000: the file ends after {rows} of 195 rows of the "
            "atoms block, inside the next row (a file still being written, or cut short)"
            ) == index.dropped
    assert "left out" in caplog.text and "timestep 60000" in caplog.text
    with pytest.raises(FileFormatError, match=r"bad.dump: snapshot at timestep 60000: the file "
                       rf"ends after {rows} of 195 rows .*incomplete='drop' leaves it out"):
        index_lammps_dump(path, incomplete="raise")
    # cut exactly at a line end, or inside the header: the same policy
    assert len(index_lammps_dump(write(tmp_path, raw[:raw.rfind(b"\n", 0, cut) + 1]))) == 24
    header_cut = index_lammps_dump(write(tmp_path, raw[:int(particles.start[-1]) + 40]))
    assert len(header_cut) == 24 and "ends inside the snapshot's header" in header_cut.dropped
    assert "timestep 60000" in header_cut.dropped
    # the last row without its newline: maybe cut short, so left out
    assert len(index_lammps_dump(write(tmp_path, raw[:-1]))) == 24
    with pytest.raises(ValueError, match="incomplete must be 'drop' or 'raise'"):
        index_lammps_dump(path, incomplete="keep")


def test_truncated_gz_keeps_its_complete_snapshots(tmp_path, caplog):
    data = gzip.compress(PARTICLES.read_bytes(), mtime=0)
    path = write(tmp_path, data[:len(data) // 2], "cut.dump.gz")
    with caplog.at_level(logging.WARNING, logger="gnet.io.snapshots"):
        index = index_lammps_dump(path, chunk_bytes=8192)
    assert 5 < len(index) < 25 and index.dropped is not None
    assert "truncated .gz" in caplog.text
    np.testing.assert_array_equal(read_block(index, -1)[2],
                                  read_block(index_lammps_dump(PARTICLES), len(index) - 1)[2])
    corrupt = bytearray(data)
    corrupt[len(data) // 2: len(data) // 2 + 64] = b"\xff" * 64
    with pytest.raises(FileFormatError, match=r"corrupt.dump.gz: corrupt gzip data .*gzip -t"):
        index_lammps_dump(write(tmp_path, bytes(corrupt), "corrupt.dump.gz"))


def replace_once(raw: bytes, old: bytes, new: bytes, after: int = 0) -> bytes:
    at = raw.index(old, after)
    return raw[:at] + new + raw[at + len(old):]


@pytest.mark.parametrize("change, message", [
    ((b"ITEM: TIMESTEP\n5000\n", b"ITEM: TIMESTEP\n5000.5\n"),
     r"line 416: snapshot 3 \(after the snapshot at timestep 2500\): the timestep '5000.5' is "
     r"not an integer .*repair or cut the file here"),
    ((b"ITEM: NUMBER OF ATOMS\n195\n", b"ITEM: NUMBER OF ATOMS\n196\n"),
     r"line 6: snapshot at timestep 0: 'ITEM: NUMBER OF ATOMS' announces 196 rows but the "
     r"block has 195 .*cut the file at this snapshot or re-write it"),
    ((b"ITEM: NUMBER OF ATOMS\n195\n", b"ITEM: NUMBER OF ATOMS\nmany\n"),
     r"line 6: snapshot at timestep 0: the count 'many' .* not a non-negative integer"),
    ((b"ITEM: ATOMS id", b"ITEM: ENTRIES id"),
     r"line 11: snapshot at timestep 0: 'ITEM: NUMBER OF ATOMS' announces ATOMS but the block is "
     r"'ITEM: ENTRIES'"),
    ((b"-1.0000000000000000e+00 3.0", b"-1.0000000000000000e+00 x3.0"),
     r"line 8: snapshot at timestep 0: 'ITEM: BOX BOUNDS' must be followed by 3 lines of 2 "
     r"finite numbers"),
])
def test_garbled_files_are_refused(tmp_path, change, message):
    path = write(tmp_path, replace_once(PARTICLES.read_bytes(), *change))
    with pytest.raises(FileFormatError, match="bad.dump: " + message):
        index_lammps_dump(path)


def test_not_a_dump_is_refused(tmp_path):
    with pytest.raises(FileFormatError, match=r"no such file"):
        index_lammps_dump(tmp_path / "missing.dump")
    with pytest.raises(FileFormatError, match=r"not a LAMMPS text dump: it starts with "
                       r"'id,type,x,y', a LAMMPS dump starts with 'ITEM: TIMESTEP'"):
        index_lammps_dump(write(tmp_path, b"id,type,x,y\n1,1,0,0\n", "p.csv"))
    with pytest.raises(FileFormatError, match="contains NUL bytes: not a LAMMPS text dump"):
        index_lammps_dump(write(tmp_path, b"ITEM: TIMESTEP\n\x00\x01\x02\n"))
    with pytest.raises(FileFormatError, match="no complete LAMMPS snapshot"):
        index_lammps_dump(write(tmp_path, b""))
    with pytest.raises(FileFormatError, match=r"line 1: snapshot 1 \(the first snapshot\): "
                       r"'ITEM: ATOMS' without a snapshot header"):
        index_lammps_dump(write(tmp_path, b"ITEM: ATOMS id x\n1 0\n"))
    mixed = PARTICLES.read_bytes()[:int(index_lammps_dump(PARTICLES).start[1])] + \
        CONTACTS.read_bytes()
    with pytest.raises(FileFormatError, match=r"snapshot at timestep 0: an 'ENTRIES' block in "
                       r"a file of 'ATOMS' snapshots .*give each dump its own file"):
        index_lammps_dump(write(tmp_path, mixed))


def test_garbled_rows_are_located_by_read_block(tmp_path, particles):
    raw = PARTICLES.read_bytes()
    at = int(particles.data_start[3])
    path = write(tmp_path, replace_once(raw, b"\n3 2 2.5 0 0 0.5 0 0\n",
                                        b"\n3 2 2.5 0 zero 0.5 0 0\n", after=at - 1))
    index = index_lammps_dump(path)
    np.testing.assert_array_equal(read_block(index, 2)[2], read_block(particles, 2)[2])
    line = int(particles.data_line[3]) + 2
    with pytest.raises(FileFormatError, match=rf"bad.dump: line {line}: snapshot at timestep "
                       r"7500: atom field 'zero' is not a number; repair the row"):
        read_block(index, 3)
    short = write(tmp_path, replace_once(raw, b"\n3 2 2.5 0 0 0.5 0 0\n", b"\n3 2 2.5 0 0 0.5 0\n",
                                         after=at - 1), "short.dump")
    with pytest.raises(FileFormatError, match=rf"line {line}: snapshot at timestep 7500: atom "
                       r"row has 7 field\(s\), expected 8"):
        read_block(index_lammps_dump(short), 3)
    nan = write(tmp_path, replace_once(raw, b"\n3 2 2.5 0 0 0.5 0 0\n", b"\n3 2 nan 0 0 0.5 0 0\n",
                                       after=at - 1), "nan.dump")
    with pytest.raises(FileFormatError, match="atom field 'nan' is not a finite number"):
        read_block(index_lammps_dump(nan), 3)
    path.write_bytes(raw[:at + 100])
    with pytest.raises(FileFormatError, match="shorter than when it was indexed"):
        read_block(index, 5)


# ------------------------------------------------------------------ per-snapshot files
def test_files_of_run_orders_by_timestep(tmp_path):
    for step in (10000, 2500, 0, 500):
        (tmp_path / f"dump.{step}.gz").write_bytes(b"")
    names = [f.name for f in files_of_run(tmp_path / "dump.*.gz")]
    assert names == ["dump.0.gz", "dump.500.gz", "dump.2500.gz", "dump.10000.gz"]
    assert [f.name for f in files_of_run(tmp_path)] == names
    assert [f.name for f in files_of_run(str(tmp_path) + "/dump.*.gz")] == names
    (tmp_path / "local.0.gz").write_bytes(b"")
    with pytest.raises(FileFormatError, match=r"its 5 files are not one run .*dump\.\*\.gz "
                       r"\(4 files\).*give the pattern"):
        files_of_run(tmp_path)
    assert len(files_of_run(tmp_path / "dump.*.gz")) == 4
    (tmp_path / "dump.0500.gz").write_bytes(b"")  # padded and unpadded: one step twice
    with pytest.raises(FileFormatError, match="stands for timestep 500 like dump.*: two files"):
        files_of_run(tmp_path / "dump.*.gz")
    with pytest.raises(FileFormatError, match=r"no file matches this pattern"):
        files_of_run(tmp_path / "atoms.*.txt")
    with pytest.raises(ValueError, match="one '\\*' where the timestep goes"):
        files_of_run(tmp_path / "dump.gz")
    padded = tmp_path / "padded"
    padded.mkdir()
    for step in (0, 2500, 10000):
        (padded / f"run2d_{step:06d}.dump").write_bytes(b"")
    assert [f.name for f in files_of_run(padded)] == [
        "run2d_000000.dump", "run2d_002500.dump", "run2d_010000.dump"]


# ------------------------------------------------------------------ frames
TS = np.arange(0, 60001, 2500)


@pytest.mark.parametrize("spec, expected", [
    ("last", [24]), (None, [24]), ("first", [0]), ("all", list(range(25))),
    (" ALL ", list(range(25))),
    ("10000:20000", [4, 5, 6, 7, 8]),                 # STOP inclusive
    ("10000:20000:5000", [4, 6, 8]), ("55000:", [22, 23, 24]), (":5000", [0, 1, 2]),
    ("::20000", [0, 8, 16, 24]), ("1:2499", None), ("60000,0,2500", [24, 0, 1]), ("5000", [2]),
])
def test_select_frames(spec, expected):
    if expected is None:
        with pytest.raises(ValueError, match=r"'1:2499' selects no snapshot \(STOP is "
                           r"inclusive.*the file has 0, 2500, 5000, 7500, \.\.\., 55000, "
                           r"57500, 60000 \(25 snapshots\)"):
            select_frames(spec, TS)
    else:
        got = select_frames(spec, TS)
        assert got.tolist() == expected and got.dtype == np.int64


@pytest.mark.parametrize("spec, message", [
    ("1234", r"the file has no snapshot at timestep 1234; it has 0, 2500, 5000, 7500, "
             r"\.\.\., 55000, 57500, 60000 \(25 snapshots\)"),
    ("0,1234", r"the file has no snapshot at timestep 1234"),
    ("every", r"'every' is not 'all', 'last', 'first', 'START:STOP:STEP'"),
    ("1:2:3:4", r"'1:2:3:4' is not START:STOP:STEP"), ("a:b", r"'a:b' is not START:STOP:STEP"),
    ("0:100:0", r"the step of '0:100:0' must be a positive"),
    ("0,0", "'0,0' names a timestep twice"),
])
def test_select_frames_refuses_bad_specs(spec, message):
    with pytest.raises(ValueError, match="frames: " + message):
        select_frames(spec, TS)


def test_select_frames_with_a_repeated_timestep():
    ts = np.array([0, 1000, 1000, 2000])  # a restarted run appended to its dump
    assert select_frames("all", ts).tolist() == [0, 1, 2, 3]
    assert select_frames("1000:1000", ts).tolist() == [1, 2]
    with pytest.raises(ValueError, match=r"timestep 1000 occurs 2 times \(snapshots \[1, 2\]"):
        select_frames("1000", ts)
    with pytest.raises(ValueError, match="the file has no snapshots"):
        select_frames("all", [])


def test_pair_by_timestep_reports_missing_frames(caplog):
    with caplog.at_level(logging.WARNING, logger="gnet.io.selection"):
        p = pair_by_timestep([0, 2500, 5000, 7500, 7500], [2500, 0, 7500, 7500, 10000])
    assert p.particles.tolist() == [0, 1, 3, 4] and p.contacts.tolist() == [1, 0, 2, 3]
    assert p.timestep.tolist() == [0, 2500, 7500, 7500]
    assert p.no_contacts.tolist() == [5000] and p.no_particles.tolist() == [10000]
    assert "1 particle snapshot(s) without contacts (5000)" in caplog.text
    same = pair_by_timestep(TS, TS)
    assert same.particles.tolist() == same.contacts.tolist() == list(range(25))
    assert same.no_contacts.size == same.no_particles.size == 0


def test_pairing_the_real_run_with_a_missing_contact_file(particles):
    files = files_of_run(RUN / "contacts")
    kept = [index_lammps_dump(f).timestep[0] for f in files if f.name != "local.5000.gz"]
    p = pair_by_timestep(particles.timestep, kept)
    assert len(p.particles) == 24 and p.no_contacts.tolist() == [5000]


# ------------------------------------------------------------------ memory
def test_index_and_one_block_stay_small_on_a_50_mb_file(tmp_path, particles):
    """A ~50 MB dump (the rows of the run's last snapshot, 40 times over, as the block of
    every snapshot, under new timesteps) is indexed in the memory of a few read chunks,
    and one block is read in a small multiple of its own size."""
    cols, _, last = read_block(particles, -1)
    raw = PARTICLES.read_bytes()
    rows = raw[int(particles.data_start[-1]):] * 40
    head = raw[int(particles.start[-1]):int(particles.data_start[-1])]
    head = head[head.index(b"ITEM: NUMBER OF ATOMS"):].replace(b"\n195\n", b"\n7800\n")
    path = tmp_path / "big.dump"
    copies = 50_000_000 // (len(rows) + len(head)) + 1
    with open(path, "wb") as fh:
        for k in range(copies):
            fh.write(b"ITEM: TIMESTEP\n%d\n" % (1000 * k) + head + rows)
    assert path.stat().st_size > 50_000_000
    chunk = 1 << 20
    tracemalloc.start()
    try:
        index = index_lammps_dump(path, chunk_bytes=chunk)
        _, peak_index = tracemalloc.get_traced_memory()
        tracemalloc.reset_peak()
        cols, header, data = read_block(index, copies // 2)
        _, peak_block = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert len(index) == copies and header["timestep"] == 1000 * (copies // 2)
    np.testing.assert_array_equal(data, np.tile(last, (40, 1)))
    block = int(index.data_length[0])   # 0.4 MB of text, 0.5 MB as float64
    assert peak_index < 4 * chunk, peak_index                   # the file is 50 MB
    assert peak_block < 4 * block + data.nbytes, (peak_block, block)

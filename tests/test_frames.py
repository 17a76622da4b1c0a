"""Whole runs, frame by frame: gnet.io.frames / frames_of and ``gnet analyze --frames``.

On the real LAMMPS run data/lammps_real/run_2d (25 snapshots, one file per dump and one
.gz per snapshot; LAMMPS's own per-snapshot numbers in reference.txt), the MercuryDPM run
data/mercury_real/multi (5 output times) and PeGS2's step09 (4 frames)."""

import gzip
import logging
import shutil
import tracemalloc
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from gnet.analysis.packing import RattlerOptions, packing_tables
from gnet.cli import main
from gnet.io import FileFormatError, frames, frames_of, read_packing

ROOT = Path(__file__).resolve().parents[1]
RUN = ROOT / "data" / "lammps_real" / "run_2d"
MULTI = ROOT / "data" / "mercury_real" / "multi"
STEP09 = ROOT / "data" / "pegs_real" / "step09"
COLS = "i,j,fn,dx,dy,dist,tx,ty"
LAMMPS = dict(wall_types=[2], columns=COLS)
LAMMPS_ARGS = ["--wall-types", "2", "--local-columns", COLS, "--no-figures", "--no-progress"]


@pytest.fixture(scope="module")
def reference(run_2d_reference):
    """LAMMPS's own numbers of every snapshot of run_2d (tests/conftest.py)."""
    return run_2d_reference


def _analyze(tmp_path, name, *args):
    out = tmp_path / name
    assert main(["analyze", *map(str, args), "--out", str(out)]) == 0
    return out


def _tables(out: Path) -> dict[str, pd.DataFrame]:
    return {p.stem: pd.read_csv(p) for p in sorted(out.glob("*.csv"))}


# ------------------------------------------------------------------ the library
def test_frames_of_lists_the_run_without_reading_it(reference):
    run = frames_of(RUN, **LAMMPS)
    assert len(run) == 25 and run.clock == "timestep" and run.format == "lammps"
    np.testing.assert_array_equal(run.values, reference["step"])
    assert all(f.missing is None for f in run)
    assert [f.frame for f in run] == list(range(25))
    assert "25 frames, timestep 0 … 60000, 0 missing" in repr(run)


def test_every_frame_matches_lammps_own_numbers(reference, caplog):
    """Per frame: the atoms (discs + floor particles), the contact rows and the force on
    the floor equal what LAMMPS computed in the same run (reference.txt)."""
    with caplog.at_level(logging.WARNING):
        nets = list(frames(RUN, frames="all", **LAMMPS))
    assert [n.meta["frame"] for n in nets] == list(range(1, 25))    # step 0: no contacts
    assert any("timestep 0: skipped" in r.getMessage() for r in caplog.records)
    for net in nets:
        k = net.meta["frame"]
        assert net.meta["timestep"] == reference["step"][k]
        assert net.meta["time"] == pytest.approx(reference["time"][k])
        walls = net.meta["wall_particles"]
        assert net.n_nodes - 2 + walls["top"] + walls["bottom"] == reference["atoms"][k] == 195
        assert net.meta["contacts_in_file"] == reference["rows"][k]
        bottom = net.force[(net.i == net.n_nodes - 2) | (net.j == net.n_nodes - 2)].sum()
        # whole contact force on the floor discs (normal + tangential), 6 printed digits
        assert bottom == pytest.approx(-reference["fwy"][k], rel=2e-3 if k < 6 else 5e-4)


def test_one_file_pattern_and_folder_of_gz_files_read_alike():
    one = list(frames(RUN, frames="50000:60000", **LAMMPS))
    pattern = list(frames(RUN / "particles" / "dump.*.gz", RUN / "contacts" / "local.*.gz",
                          frames="50000:60000", **LAMMPS))
    folder = list(frames(RUN / "particles", RUN / "contacts", frames="50000:60000", **LAMMPS))
    assert [n.meta["timestep"] for n in one] == [50000, 52500, 55000, 57500, 60000]
    for a, b, c in zip(one, pattern, folder):
        for other in (b, c):
            assert other.meta["timestep"] == a.meta["timestep"]
            np.testing.assert_array_equal(other.force, a.force)
            np.testing.assert_array_equal(other.pos, a.pos)
            np.testing.assert_array_equal(other.id, a.id)


def test_the_last_frame_is_what_read_packing_reads():
    (last,) = frames(RUN, **LAMMPS)
    old = read_packing(RUN, **LAMMPS)
    assert last.meta["frame"] == 24 and last.meta["timestep"] == old.meta["timestep"] == 60000
    np.testing.assert_array_equal(last.force, old.force)
    np.testing.assert_array_equal(last.pos, old.pos)


@pytest.mark.parametrize("spec, steps", [
    ("last", [60000]), (None, [60000]), ("first", [0]), ("all", list(range(0, 60001, 2500))),
    ("0:10000:5000", [0, 5000, 10000]), ("55000:", [55000, 57500, 60000]),
    ("60000,2500", [60000, 2500]), ("7500", [7500]),
])
def test_frames_specs_select_by_timestep(spec, steps):
    run = frames_of(RUN, **LAMMPS)
    assert [f.value for f in run.select(spec)] == steps


@pytest.mark.parametrize("spec, message", [
    ("1234", "no snapshot at timestep 1234"), ("0:100:0", "must be a positive"),
    ("70000:80000", "selects no snapshot"), ("most", "is not 'all', 'last'"),
])
def test_bad_frames_specs_are_refused(spec, message):
    with pytest.raises(ValueError, match=message):
        frames_of(RUN, **LAMMPS).select(spec)


def test_a_snapshot_option_is_refused_in_favour_of_frames():
    with pytest.raises(ValueError, match=r"timestep=: pick the frames of a run with frames="):
        frames_of(RUN, timestep=2500, **LAMMPS)
    with pytest.raises(ValueError, match=r"scale=: not an option of the lammps reader"):
        frames_of(RUN, scale=2.0, **LAMMPS)


def test_mercury_and_pegs_runs_list_their_times():
    m = frames_of(MULTI)
    assert m.clock == "time" and m.values.tolist() == [0.0, 20.0, 40.0, 60.0, 60.0004]
    assert [f.value for f in m.select("40:60")] == [40.0, 60.0]
    assert [f.value for f in m.select("60.0004,0")] == [60.0004, 0.0]
    p = frames_of(STEP09)
    assert p.clock == "time" and p.values.tolist() == [1, 2, 3, 4]
    nets = list(frames(STEP09, frames="all"))
    assert [(n.meta["frame"], n.meta["time"]) for n in nets] == [(0, 1), (1, 2), (2, 3), (3, 4)]


# ------------------------------------------------------------------ missing frames
def _run_copy(tmp_path) -> tuple[Path, Path]:
    parts, conts = tmp_path / "particles", tmp_path / "contacts"
    shutil.copytree(RUN / "particles", parts)
    shutil.copytree(RUN / "contacts", conts)
    return parts, conts


def test_a_frame_missing_on_one_side_is_reported_not_fatal(tmp_path, caplog):
    parts, conts = _run_copy(tmp_path)
    (conts / "local.5000.gz").unlink()
    (parts / "dump.10000.gz").unlink()
    run = frames_of(parts, conts, **LAMMPS)
    missing = {f.value: f.missing for f in run if f.missing}
    assert set(missing) == {5000, 10000} and len(run) == 25
    assert "no contact snapshot" in missing[5000] and "no particle snapshot" in missing[10000]
    with pytest.raises(FileFormatError, match="timestep 5000: no contact snapshot"):
        run.read(run.select("5000")[0])
    with caplog.at_level(logging.WARNING):
        out = _analyze(tmp_path, "o", parts, "--contacts", conts, "--frames", "2500:12500",
                       *LAMMPS_ARGS)
    assert "timestep 5000: skipped" not in caplog.text  # the CLI reports it in frames.csv
    table = pd.read_csv(out / "frames.csv", keep_default_na=False)
    assert table["timestep"].tolist() == [2500, 5000, 7500, 10000, 12500]
    assert table["status"].tolist() == ["analysed", "missing", "analysed", "missing",
                                        "analysed"]
    assert "timestep 5000: no contact snapshot" in table["reason"][1]
    assert sorted(set(pd.read_csv(out / "packings.csv")["timestep"])) == [2500, 7500, 12500]


def test_a_per_snapshot_file_must_hold_the_timestep_of_its_name(tmp_path):
    parts, conts = _run_copy(tmp_path)
    shutil.copy(parts / "dump.2500.gz", parts / "dump.2400.gz")
    assert frames_of(parts, conts, **LAMMPS).frames[1].missing.startswith("no contact")
    (conts / "local.2500.gz").rename(conts / "local.2400.gz")
    run = frames_of(parts, conts, **LAMMPS)
    with pytest.raises(FileFormatError, match="stands for timestep 2400 but it holds"):
        run.read(run.select("2400")[0])


# ------------------------------------------------------------------ gnet analyze
def test_frame_zero_is_a_row_with_its_reason_and_no_wall_warning(tmp_path, caplog):
    with caplog.at_level(logging.WARNING):
        out = _analyze(tmp_path, "o", RUN, "--frames", "0:5000", *LAMMPS_ARGS)
    assert "no wall contacts" not in caplog.text and "--wall-types" not in caplog.text
    table = pd.read_csv(out / "frames.csv", keep_default_na=False)
    assert table["status"].tolist() == ["no contacts", "analysed", "analysed"]
    assert "timestep 0" in table["reason"][0] and "no rows" in table["reason"][0]
    assert table["N_C"].tolist() == ["", "106", "149"]          # counts stay integers


def test_a_run_without_any_analysable_frame_fails_with_the_reason(tmp_path, capsys):
    assert main(["analyze", str(RUN), "--frames", "first", *LAMMPS_ARGS,
                 "--out", str(tmp_path / "o")]) == 2
    assert "timestep 0: the contact snapshot" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_frames_csv_over_the_run_agrees_with_lammps(tmp_path, reference):
    out = _analyze(tmp_path, "o", RUN, "--frames", "all", "--mechanics", "--wall-types", "2",
                   "--local-columns", COLS, "--no-progress")
    table = pd.read_csv(out / "frames.csv")
    assert table["frame"].tolist() == list(range(25))
    np.testing.assert_array_equal(table["timestep"], reference["step"])
    done = table[table["status"] == "analysed"]
    assert len(done) == 24 and (done["N"] == 180).all()
    np.testing.assert_allclose(done["wall_force_bottom"], -reference["fwy"][1:], rtol=2e-3)
    assert (done["wall_force_top"] == 0).all()                  # a free surface on top
    assert done["chains"].notna().all() and done["stress_yy"].notna().all()
    assert ((done["tensile_fraction"] >= 0) & (done["tensile_fraction"] < 0.05)).all()
    assert (out / "frames.png").is_file() and (out / "network.png").is_file()
    tables = _tables(out)
    for name, df in tables.items():
        if name != "contacts_lifetime":  # one row per contact: first_/last_timestep
            assert {"frame", "timestep"} <= set(df.columns), name
    pk = pd.read_csv(out / "packings.csv")
    assert pk["timestep"].tolist() == reference["step"][1:].astype(int).tolist()
    assert pk["N_C"].tolist() == done["N_C"].tolist()
    # the lifetimes of the run, joined by particle ids over the analysed frames
    life, chains = tables["contacts_lifetime"], tables["chain_persistence"]
    assert life["frames_alive"].sum() == done["contact_pairs"].sum()
    assert (done["contact_pairs"] <= done["N_C"]).all()  # several wall edges: one pair
    assert life["frames_alive"].max() <= 24 and (life["spells"] >= 1).all()
    assert life["first_frame"].min() == 1 and life["last_frame"].max() == 24
    assert table["survival_next"].iloc[-1] != table["survival_next"].iloc[-1]  # NaN: last
    assert done["survival_next"].iloc[:-1].between(0, 1).all()
    assert set(chains["frame"]) <= set(done["frame"]) and chains["jaccard"].max() <= 1


def test_a_single_frame_run_says_which_frame_it_is(tmp_path):
    out = _analyze(tmp_path, "o", RUN, *LAMMPS_ARGS)
    for name, df in _tables(out).items():
        assert set(df["frame"]) == {24} and set(df["timestep"]) == {60000}, name
    assert len(pd.read_csv(out / "frames.csv")) == 1
    assert not (out / "realizations").exists()  # one frame: nothing to resume


def test_one_file_and_per_snapshot_gz_files_give_identical_tables(tmp_path):
    a = _tables(_analyze(tmp_path, "one", RUN, "--frames", "52500:", *LAMMPS_ARGS))
    b = _tables(_analyze(tmp_path, "gz", RUN / "particles", "--contacts", RUN / "contacts",
                         "--frames", "52500:", *LAMMPS_ARGS))
    assert sorted(a) == sorted(b)
    for name in a:
        pd.testing.assert_frame_equal(a[name].drop(columns=["packing", "reason"],
                                                   errors="ignore"),
                                      b[name].drop(columns=["packing", "reason"],
                                                   errors="ignore"), check_exact=True)


def test_the_old_single_snapshot_options_are_aliases(tmp_path, capsys):
    a = _tables(_analyze(tmp_path, "ts", RUN, "--timestep", "57500", *LAMMPS_ARGS))
    b = _tables(_analyze(tmp_path, "fr", RUN, "--frames", "57500", *LAMMPS_ARGS))
    for name in a:
        pd.testing.assert_frame_equal(a[name], b[name], check_exact=True)
    assert set(a["packings"]["timestep"]) == {57500}
    assert main(["analyze", str(RUN), "--timestep", "57500", "--frames", "all", *LAMMPS_ARGS,
                 "--out", str(tmp_path / "x")]) == 2
    assert "--frames and --timestep: give one of them" in capsys.readouterr().err
    m = _tables(_analyze(tmp_path, "m", MULTI, "--time", "20", "--no-figures"))
    assert m["frames"]["time"].tolist() == [20.0] and m["frames"]["frame"].tolist() == [1]
    p = _tables(_analyze(tmp_path, "p", STEP09, "--frame", "2", "--no-figures"))
    assert p["frames"]["time"].tolist() == [2] and p["frames"]["frame"].tolist() == [1]


def test_mercury_run_over_all_frames_equals_each_frame_read_alone(tmp_path):
    out = _analyze(tmp_path, "m", MULTI, "--frames", "all", "--no-figures", "--no-progress")
    table = pd.read_csv(out / "frames.csv")
    assert table["time"].tolist() == [0.0, 20.0, 40.0, 60.0, 60.0004]
    pk = pd.read_csv(out / "packings.csv")
    for _, row in pk.iterrows():
        alone = packing_tables([read_packing(MULTI, time=row["time"])])["packings"].iloc[0]
        assert (row["N"], row["N_C"], row["rattlers"]) == (alone["N"], alone["N_C"],
                                                           alone["rattlers"])
    assert set(table["status"]) <= {"analysed", "refused"}
    assert (table["status"] == "analysed").sum() == len(pk) >= 4


def test_pegs_run_over_all_frames(tmp_path):
    out = _analyze(tmp_path, "p", STEP09, "--frames", "all", "--min-contacts", "2",
                   "--no-figures", "--no-progress")
    table = pd.read_csv(out / "frames.csv")
    assert table["time"].tolist() == [1, 2, 3, 4] and (table["status"] == "analysed").all()
    pk = pd.read_csv(out / "packings.csv")
    for _, row in pk.iterrows():
        net = read_packing(STEP09, frame=int(row["time"]))
        alone = packing_tables([net], rattlers=RattlerOptions(min_contacts=2))["packings"].iloc[0]
        assert (row["N"], row["N_C"], row["Z"]) == (alone["N"], alone["N_C"], alone["Z"])


def test_frames_is_for_one_run(tmp_path, capsys):
    assert main(["analyze", str(ROOT / "data" / "gnet" / "P1"), "--frames", "all",
                 "--out", str(tmp_path / "o")]) == 2
    assert "--frames: selects the frames of one run" in capsys.readouterr().err


# ------------------------------------------------------------------ parallel, resume
def _bytes(out: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(out.glob("*.csv"))}


def test_workers_and_resume_give_byte_identical_tables(tmp_path):
    args = [RUN, "--frames", "50000:", *LAMMPS_ARGS]
    serial = _analyze(tmp_path, "serial", *args, "--workers", "1")
    two = _analyze(tmp_path, "two", *args, "--workers", "2")
    assert _bytes(serial) == _bytes(two) and len(_bytes(serial)) == 11  # + contacts_lifetime
    records = sorted((serial / "realizations").rglob("*.npz"))
    assert len(records) == 5
    records[2].unlink()                      # as if killed before frame 2 was saved
    again = _analyze(tmp_path, "serial", *args)
    assert _bytes(again) == _bytes(two)


def test_a_dask_cluster_gives_the_serial_tables(tmp_path):
    distributed = pytest.importorskip("distributed")
    from gnet.runs import read_spec, run_tables

    run = read_spec(RUN, options=LAMMPS)
    serial = run_tables(run, frames="55000:")
    args = [RUN, "--frames", "55000:", *LAMMPS_ARGS]
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        dask = run_tables(run, frames="55000:", scheduler=cluster.scheduler_address)
        on_cluster = _analyze(tmp_path, "dask", *args, "--scheduler", cluster.scheduler_address)
    assert sorted(serial) == sorted(dask)
    for name in serial:
        pd.testing.assert_frame_equal(serial[name], dask[name], check_exact=True)
    assert _bytes(on_cluster) == _bytes(_analyze(tmp_path, "serial", *args))


# ------------------------------------------------------------------ bounded memory
def _lattice_dump(folder: Path, snapshots: int, side: int) -> tuple[Path, Path]:
    """A generated run: ``snapshots`` frames of a square lattice of side × side touching
    discs (radius 0.5, spacing 1) and their nearest-neighbour contacts, gzipped."""
    n = side * side
    ids = np.arange(1, n + 1)
    x, y = (ids - 1) % side + 0.5, (ids - 1) // side + 0.5
    right = ids[(ids - 1) % side < side - 1]
    up = ids[ids <= n - side]
    pairs = np.concatenate([np.column_stack([right, right + 1]), np.column_stack([up, up + side])])
    parts, conts = folder / "run.dump.gz", folder / "run.local.gz"
    with gzip.open(parts, "wt") as fp, gzip.open(conts, "wt") as fc:
        for s in range(snapshots):
            fp.write(f"ITEM: TIMESTEP\n{1000 * s}\nITEM: NUMBER OF ATOMS\n{n}\n"
                     f"ITEM: BOX BOUNDS pp ff pp\n0 {side}\n0 {side}\n-0.5 0.5\n"
                     "ITEM: ATOMS id type x y z radius\n")
            fp.write("".join(f"{i} 1 {a:.6f} {b:.6f} 0 0.5\n" for i, a, b in zip(ids, x, y)))
            fc.write(f"ITEM: TIMESTEP\n{1000 * s}\nITEM: NUMBER OF ENTRIES\n{len(pairs)}\n"
                     f"ITEM: BOX BOUNDS pp ff pp\n0 {side}\n0 {side}\n-0.5 0.5\n"
                     "ITEM: ENTRIES c_pl[1] c_pl[2] c_pf[1]\n")
            fc.write("".join(f"{a} {b} {1 + s * 1e-3:.6f} \n" for a, b in pairs))
    return parts, conts


def test_a_multi_snapshot_dump_is_read_in_bounded_memory(tmp_path, caplog):
    parts, conts = _lattice_dump(tmp_path, snapshots=60, side=60)
    caplog.set_level(logging.ERROR)
    opts = dict(columns="i,j,fn", gap_tolerance=None)
    run = frames_of(parts, conts, **opts)
    assert len(run) == 60
    tracemalloc.start()
    try:
        run.read(run.frames[0])
        one = tracemalloc.get_traced_memory()[1]
        tracemalloc.reset_peak()
        count = 0
        for net in frames(parts, conts, frames="all", **opts):
            count += 1
            assert net.meta["timestep"] == 1000 * (count - 1)
        whole = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    text = sum(len(gzip.open(f).read()) for f in (parts, conts))
    assert count == 60
    assert whole < 1.5 * one + (1 << 20)       # one frame at a time, not the run
    assert whole < text / 2                    # 16 MB of text

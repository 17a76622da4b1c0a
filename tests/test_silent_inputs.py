"""Issue 26 item 4: the last silent inputs, tracebacks and unclear errors. Every case
gets a gnet message naming the file or option and the fix, or a documented policy that
is checked here (one small test per case)."""

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from gnet.analysis.packing import StatisticsOptions
from gnet.cli import main
from gnet.io import FileFormatError, read_packing
from gnet.network import ForceNetwork
from gnet.packings import triangular_packing

DATA = Path(__file__).resolve().parents[1] / "data"
PEGS = {"scale": 0.05, "box_x": 727.36}  # data/README.md: the sample's pixel scale and period
LAMMPS = {"wall_types": [2], "columns": "i,j,fn,dx,dy,dist"}


def pegs(centres=DATA / "pegs" / "centres.txt", adjacency=DATA / "pegs" / "adjacency.txt",
         **kw):
    return read_packing(centres, contacts=adjacency, **{**PEGS, **kw})


def same(a, b):
    np.testing.assert_array_equal(a.pos, b.pos)
    np.testing.assert_array_equal(a.radius, b.radius)
    np.testing.assert_array_equal(a.i, b.i)
    np.testing.assert_array_equal(a.j, b.j)
    np.testing.assert_array_equal(a.force, b.force)


# ---------------------------------------------------------------- text: BOM and tabs
@pytest.mark.parametrize("name", ["centres.txt", "adjacency.txt"])
def test_a_byte_order_mark_drops_no_pegs_row(tmp_path, name):
    src = DATA / "pegs" / name
    (tmp_path / name).write_bytes(b"\xef\xbb\xbf" + src.read_bytes())
    files = {"centres": DATA / "pegs" / "centres.txt", "adjacency": DATA / "pegs" / "adjacency.txt"}
    files["centres" if name.startswith("c") else "adjacency"] = tmp_path / name
    same(pegs(**files), pegs())


@pytest.mark.parametrize("change", ["bom", "tabs"])
def test_lammps_dumps_with_a_bom_or_tabs_read_like_the_original(tmp_path, change):
    for f in ("particles.dump", "contacts.local"):
        raw = (DATA / "lammps" / f).read_bytes()
        (tmp_path / f).write_bytes(b"\xef\xbb\xbf" + raw if change == "bom"
                                   else raw.replace(b" ", b"\t"))
    same(read_packing(tmp_path, **LAMMPS), read_packing(DATA / "lammps", **LAMMPS))


@pytest.mark.parametrize("change", ["bom", "tabs"])
def test_gnet_analyze_reads_lammps_dumps_with_a_bom_or_tabs(tmp_path, change):
    """The CLI indexes dumps at byte level (gnet.io.snapshots): the same policy there."""
    import pandas as pd

    tables = {}
    for name, edit in (("plain", lambda raw: raw), ("edited", lambda raw: (
            b"\xef\xbb\xbf" + raw if change == "bom" else raw.replace(b" ", b"\t")))):
        (tmp_path / name).mkdir()
        for f in ("particles.dump", "contacts.local"):
            (tmp_path / name / f).write_bytes(edit((DATA / "lammps" / f).read_bytes()))
        assert main(["analyze", str(tmp_path / name), "--wall-types", "2", "--local-columns",
                     LAMMPS["columns"], "--friction", "no", "--no-figures", "--no-progress",
                     "--out", str(tmp_path / f"out_{name}")]) == 0
        tables[name] = pd.read_csv(tmp_path / f"out_{name}" / "particles.csv").drop(
            columns="packing")
    pd.testing.assert_frame_equal(tables["plain"], tables["edited"])


# ---------------------------------------------------------------- sizes, every format
def _set_field(path, line, field, value, sep=None):
    """Replace field ``field`` (0-based) of line ``line`` (1-based) of ``path``."""
    lines = path.read_text().splitlines()
    parts = lines[line - 1].split(sep)
    parts[field] = value
    lines[line - 1] = (sep or " ").join(parts)
    path.write_text("\n".join(lines) + "\n")


@pytest.mark.parametrize("fmt", ["gnet", "lammps", "mercury", "pegs"])
def test_a_radius_containing_the_whole_packing_is_refused_in_every_format(tmp_path, fmt):
    """1e6 among radii of order 1 used to be accepted (δR changed): the radius is larger
    than the distance to the farthest other centre, which no packing allows."""
    src = {"gnet": DATA / "gnet" / "P1", "lammps": DATA / "lammps", "mercury": DATA / "mercury",
           "pegs": DATA / "pegs"}[fmt]
    shutil.copytree(src, tmp_path / fmt)
    d = tmp_path / fmt
    edit = {"gnet": (d / "particles.csv", 7, 3, ","), "lammps": (d / "particles.dump", 15, 5, None),
            "mercury": (d / "packing.data", 7, 4, None), "pegs": (d / "centres.txt", 6, 2, ",")}
    path, line, field, sep = edit[fmt]
    _set_field(path, line, field, "1e6", sep)
    kw = {"lammps": LAMMPS, "mercury": {"periodic_x": True}, "pegs": PEGS}.get(fmt, {})
    # (PeGS: 1e6 px at 0.05 length units per pixel is a radius of 50000)
    with pytest.raises(FileFormatError, match=rf"{path.name}: line {line}: particle \d+ has radius "
                       r"(1e\+06|50000), more than the distance .* it would contain every other"):
        read_packing(d, gap_tolerance=None, **kw)


def test_a_large_intruder_is_not_refused():
    """The bound is the packing's extent: a disc 5 times the others' size reads."""
    from gnet.io.assemble import check_sizes

    pos = np.array([[0.0, 0.0], [6.0, 0.0], [0.0, 6.0], [-6.0, 0.0]])
    check_sizes("f", np.arange(4), pos, np.array([5.0, 1.0, 1.0, 1.0]), np.arange(1, 5))
    with pytest.raises(FileFormatError, match="line 1: particle 0 has radius 6.5"):
        check_sizes("f", np.arange(4), pos, np.array([6.5, 1.0, 1.0, 1.0]), np.arange(1, 5))


def test_pegs_identical_disc_under_a_new_id_is_refused(tmp_path):
    lines = (DATA / "pegs" / "centres.txt").read_text().splitlines()
    (tmp_path / "c.txt").write_text("\n".join(lines + [lines[99]]) + "\n")
    with pytest.raises(FileFormatError, match=r"c.txt: line 257: particles 100 and 257 have the "
                       r"same centre .*100 on line 100.*a copy of that one under a new id"):
        pegs(centres=tmp_path / "c.txt")


# ---------------------------------------------------------------- PeGS2 adjacency counts
def test_pegs_duplicated_contact_row_is_refused_not_averaged(tmp_path):
    rows = (DATA / "pegs" / "adjacency.txt").read_text().splitlines()
    (tmp_path / "a.txt").write_text("\n".join(rows + [rows[10]]) + "\n")
    a, b = rows[10].split(",")[1:3]
    with pytest.raises(FileFormatError, match=rf"a.txt: line {len(rows) + 1}: contact {a}-{b} is "
                       rf"listed twice from particle {a} \(also on line 11\)"):
        pegs(adjacency=tmp_path / "a.txt")


def test_pegs_adjacency_with_rows_missing_is_reported(tmp_path, caplog):
    rows = (DATA / "pegs" / "adjacency.txt").read_text().splitlines()
    (tmp_path / "a.txt").write_text("\n".join(rows[::2]) + "\n")
    net = pegs(adjacency=tmp_path / "a.txt")
    assert "are listed from one disc only" in caplog.text and "rows are missing" in caplog.text
    assert net.meta["contacts_listed_once"] > 100
    assert pegs().meta["contacts_listed_once"] == 0


def test_pegs_box_x_narrower_than_the_image_is_refused():
    with pytest.raises(FileFormatError, match=r"centres.txt: box_x=1 px is not wider than the "
                       r"centres' spread in x, 723.257 px"):
        pegs(box_x=1)


# ---------------------------------------------------------------- MercuryDPM .fstat
def test_mercury_empty_fstat_is_named(tmp_path):
    shutil.copytree(DATA / "mercury", tmp_path / "m")
    fstat = tmp_path / "m" / "packing.fstat"
    for text, what in (("", "empty file"), ("# 0 1\n# 0 0 0 1 1 0\n# 1 1 0 0 0 0\n",
                                             "no contact rows, only '#' header lines")):
        fstat.write_text(text)
        with pytest.raises(FileFormatError, match=f"packing.fstat: {what}: a MercuryDPM .fstat"):
            read_packing(tmp_path / "m", periodic_x=True)


def test_mercury_last_output_time_cut_at_a_line_boundary_is_reported(tmp_path, caplog):
    """Two output times, the last (the .data frame's) cut after 3/4 of its pairs: the
    rows left are complete pairs, so only the count against the time before tells."""
    shutil.copytree(DATA / "mercury", tmp_path / "m")
    fstat = tmp_path / "m" / "packing.fstat"
    lines = fstat.read_text().splitlines()
    head, rows = lines[:3], lines[3:]
    earlier = ["-1 " + r.split(" ", 1)[1] for r in rows]
    was = ["# -1 1"] + head[1:]  # the earlier time's header ("# time 1" first)
    keep = rows[:len(rows) * 3 // 8 * 2]  # whole pairs (each written twice, one after the other)
    fstat.write_text("\n".join(was + earlier + head + keep) + "\n")
    net = read_packing(tmp_path / "m", periodic_x=True)
    assert net.n_edges < read_packing(DATA / "mercury", periodic_x=True).n_edges
    assert f"the last output time 0 has {len(keep)} contact rows, the time before (-1) " \
           f"{len(rows)}" in caplog.text
    # a run's frames, read through the byte-offset index, get the same warning
    from gnet.io.mercury_index import index_data, index_fstat, read_frame

    caplog.clear()
    data = index_data(tmp_path / "m" / "packing.data")
    indexed = read_frame(data, -1, index_fstat(fstat), periodic_x=True)
    assert indexed.n_edges == net.n_edges
    assert f"the last output time 0 has {len(keep)} contact rows" in caplog.text
    caplog.clear()
    fstat.write_text("\n".join(was + earlier + head + rows) + "\n")
    read_packing(tmp_path / "m", periodic_x=True)
    read_frame(index_data(tmp_path / "m" / "packing.data"), -1, index_fstat(fstat),
               periodic_x=True)
    assert "cut at a line boundary" not in caplog.text


# ---------------------------------------------------------------- gnet folders, options
def test_meta_json_pressure_must_be_a_number(tmp_path):
    shutil.copytree(DATA / "gnet" / "P1", tmp_path / "p")
    meta = tmp_path / "p" / "meta.json"
    info = json.loads(meta.read_text())
    meta.write_text(json.dumps({**info, "pressure": "high"}))
    with pytest.raises(FileFormatError, match=r"meta.json: pressure is 'high'; it must be a "
                       r"finite number >= 0 .* or null"):
        read_packing(tmp_path / "p")
    meta.write_text(json.dumps({**info, "pressure": None}))
    assert read_packing(tmp_path / "p").meta["pressure"] is None


def test_deeply_nested_meta_json_is_named_not_a_recursion_error(tmp_path):
    shutil.copytree(DATA / "gnet" / "P1", tmp_path / "p")
    (tmp_path / "p" / "meta.json").write_text("[" * 100_000 + "]" * 100_000 + "\n")
    with pytest.raises(FileFormatError, match="meta.json: nested deeper than Python's JSON"):
        read_packing(tmp_path / "p")


def test_contacts_for_the_gnet_format_is_refused_not_ignored(capsys):
    with pytest.raises(ValueError, match="contacts: the gnet format has no separate contact "
                       "file .* '/nonexistent' would be ignored; drop contacts="):
        read_packing(DATA / "gnet" / "P1", contacts="/nonexistent")
    assert main(["analyze", str(DATA / "gnet" / "P1"), "--contacts", "/nonexistent",
                 "--out", "/nonexistent/out"]) == 2
    assert "drop --contacts" in capsys.readouterr().err


@pytest.mark.parametrize("value", ["abc", "2,3", [2, "x"], [0], [True], 2.5])
def test_wall_types_must_be_atom_types(value):
    with pytest.raises(ValueError, match=r"wall_types: expected LAMMPS atom types, integers >= "
                       r"1, as a list \(wall_types=\[2\]"):
        read_packing(DATA / "lammps", wall_types=value, columns=LAMMPS["columns"])


def test_wall_types_forms_that_read():
    from gnet.io.policies import check_wall_types

    assert check_wall_types(None) == check_wall_types([]) == ()
    assert check_wall_types(2) == check_wall_types([2.0]) == check_wall_types(np.array([2])) == (2,)


def test_from_networkx_none_names_what_to_pass():
    with pytest.raises(TypeError, match="from_networkx: expected a networkx graph .* got "
                       "NoneType"):
        ForceNetwork.from_networkx(None)


@pytest.mark.parametrize("kw, match", [
    ({"nets": [None]}, r"nets\[0\]: expected a ForceNetwork .* got NoneType"),
    ({"statistics": StatisticsOptions(bin_width_F=0)},
     "bin_width_F: expected a finite number > 0, got 0"),
    ({"statistics": StatisticsOptions(bin_width_F=float("nan"))},
     "bin_width_F: expected a finite number > 0, got nan"),
    ({"statistics": StatisticsOptions(bin_width_q=-0.1)},
     r"bin_width_q: expected a finite number > 0, got -0.1"),
])
def test_packing_tables_checks_its_inputs_first(kw, match):
    from gnet.analysis.packing import RattlerOptions, packing_tables

    net = triangular_packing(4, 4)
    with pytest.raises((TypeError, ValueError), match=match):
        packing_tables(**{"nets": [net], "rattlers": RattlerOptions(friction="no"), **kw})


# ---------------------------------------------------------------- gnet md options
@pytest.mark.parametrize("pair, dropped", [
    (["--kinetic-only", "--force-tol", "1e-9"], "--force-tol 1e-09 has no effect with "
                                                "--kinetic-only"),
    (["--direct", "--pi0-stage", "initial"], "--pi0-stage initial has no effect with --direct"),
])
def test_md_option_pairs_that_would_drop_one_are_refused(tmp_path, capsys, pair, dropped):
    out = tmp_path / "run"
    assert main(["md", "--n", "16", "--stages", "1", "--pi0", "6e-4", *pair, "--out", str(out),
                 "--no-progress", "--no-figures"]) == 2
    err = capsys.readouterr().err
    assert dropped in err and "drop one of the two" in err
    assert not out.exists()


def test_md_n_beyond_the_memory_is_refused_before_anything_is_allocated(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["md", "--n", "1e12", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "--n 1000000000000: the run needs about" in err and "use a smaller --n" in err
    assert not out.exists()


def test_md_memory_estimate_grows_with_n():
    from gnet.md import memory_estimate
    from gnet.md.protocol import BASE_BYTES

    small, large = memory_estimate(1024) - BASE_BYTES, memory_estimate(4096) - BASE_BYTES
    assert large == 4 * small > 0
    assert memory_estimate(1024, 2) < memory_estimate(1024, 3)
    with pytest.raises(ValueError, match="n: expected an integer >= 4"):
        memory_estimate(2)


# ---------------------------------------------------------------- records, caches, disks
def test_md_run_json_that_is_not_utf8_names_the_file(tmp_path, capsys):
    out = tmp_path / "run"
    out.mkdir()
    (out / "run.json").write_bytes(b"\x80{}\n")
    assert main(["md", "--n", "16", "--stages", "1", "--pi0", "6e-4", "--out", str(out),
                 "--no-progress", "--no-figures"]) == 2
    err = capsys.readouterr().err
    assert f"{str(out / 'run.json')!r} is not valid JSON; delete it" in err
    assert "codec" not in err


@pytest.mark.parametrize("raw", [b"\x80\x81", b"{", b"[" * 100_000])
def test_a_damaged_resume_marker_is_reported_and_recomputed(tmp_path, caplog, raw):
    """paper parts/*.done and study variants/*.json are read by read_marker."""
    from gnet.paper.resume import read_marker

    marker = tmp_path / "parts" / "x.done"
    marker.parent.mkdir()
    marker.write_bytes(raw)
    assert read_marker(marker) is None
    assert f"{marker}: damaged resume marker" in caplog.text


def test_a_full_disk_names_the_file(tmp_path):
    import errno
    import os

    from gnet._files import write_frame

    class Full:
        def to_csv(self, path, **kw):  # what a write to a full disk raises: no file name
            Path(path).write_text("half")
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    (tmp_path / "t.csv").write_text("old\n")
    with pytest.raises(OSError, match=r"No space left on device: could not write .*t.csv' "
                       r"\(nothing was replaced\); free space") as exc:
        write_frame(Full(), tmp_path / "t.csv")
    assert exc.value.errno == errno.ENOSPC
    assert (tmp_path / "t.csv").read_text() == "old\n" and len(list(tmp_path.iterdir())) == 1


def test_numba_gets_a_writable_cache_when_neither_default_is(tmp_path):
    """A read-only install and an unwritable HOME (files stand in for both: nothing can
    be created below a file, even by root)."""
    from gnet._numba_cache import numba_cache_fallback

    blocked = tmp_path / "file"
    blocked.write_text("")
    env = {"HOME": str(blocked)}
    folder = numba_cache_fallback(env, package=blocked)
    assert folder is not None and env["NUMBA_CACHE_DIR"] == folder and Path(folder).is_dir()
    assert numba_cache_fallback({"HOME": str(tmp_path)}, package=blocked) is None
    assert numba_cache_fallback({"NUMBA_CACHE_DIR": "x"}, package=blocked) is None

"""Issue 26 item 4: the last silent inputs, tracebacks and unclear errors. Every case
gets a gnet message naming the file or option and the fix, or a documented policy that
is checked here (one small test per case)."""

import shutil
from pathlib import Path

import numpy as np
import pytest

from gnet.io import FileFormatError, read_packing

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

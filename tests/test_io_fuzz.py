"""Fuzzed packing files: every reader either reads them or raises gnet's own ValueError.
Besides files from gnet's writers, the real-tool layouts: a MercuryDPM rough base (fixed
contacts once, 16 columns), a MercuryDPM multiple-files series, PeGS2 tracked output."""

import shutil
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from gnet.io import read_packing, write_gnet, write_lammps, write_mercury, write_pegs
from gnet.network import ForceNetwork
from gnet.packings import triangular_packing

SETTINGS = settings(max_examples=30, deadline=None,
                    suppress_health_check=[HealthCheck.function_scoped_fixture])


@pytest.fixture(scope="module")
def samples(tmp_path_factory):
    root = tmp_path_factory.mktemp("fuzz")
    net = triangular_packing(4, 3)
    write_gnet(net, root / "gnet")
    (root / "lammps").mkdir()
    write_lammps(net, root / "lammps" / "p.dump", root / "lammps" / "c.local")
    (root / "mercury").mkdir()
    write_mercury(net, root / "mercury" / "m.data")
    (root / "pegs").mkdir()
    write_pegs(net, root / "pegs" / "centres.txt", root / "pegs" / "adj.txt")
    for folder, files in REAL.items():
        (root / folder).mkdir()
        for f in files:
            shutil.copy(DATA / f, root / folder / Path(f).name)
    return root


DATA = Path(__file__).resolve().parents[1] / "data"
REAL = {"mercury_rough": ["mercury_real/rough/packing.data", "mercury_real/rough/packing.fstat"],
        "mercury_multi": [f"mercury_real/multi/packing.{k}.{n:04d}" for k in ("data", "fstat")
                          for n in (3, 4)],
        "pegs_tracked": ["pegs_real/step09/particle_positions.txt",
                         "pegs_real/step09/Adjacency_list.txt"],
        # real LAMMPS layouts: fix wall/gran contacts columns with a colname-named local
        # dump, and the pair/local fx fy recipe
        "lammps_fix": ["lammps_real/fix_walls/particles.dump",
                       "lammps_real/fix_walls/contacts.local"],
        "lammps_fxfy": ["lammps_real/particle_walls/particles.dump",
                        "lammps_real/particle_walls/variants/contacts_fxfy.local"]}
OPTIONS = {"gnet": ("gnet", {}),
           "lammps": ("lammps", {"wall_types": [2],
                                 "columns": ["i", "j", "fn", "dx", "dy", "dist"]}),
           "mercury": ("mercury", {"periodic_x": True}), "pegs": ("pegs", {}),
           "mercury_rough": ("mercury", {"fixed_as_wall": True}),
           "mercury_multi": ("mercury", {}), "pegs_tracked": ("pegs", {"frame": 2}),
           "lammps_fix": ("lammps", {"wall_columns": "f_floor"}),
           "lammps_fxfy": ("lammps", {"wall_types": [2], "columns": "i,j,fx,fy"})}
TARGETS = [("gnet", "particles.csv"), ("gnet", "contacts.csv"), ("gnet", "meta.json"),
           ("lammps", "p.dump"), ("lammps", "c.local"), ("mercury", "m.data"),
           ("mercury", "m.fstat"), ("pegs", "centres.txt"), ("pegs", "adj.txt"),
           ("mercury_rough", "packing.fstat"), ("mercury_multi", "packing.data.0004"),
           ("mercury_multi", "packing.fstat.0004"), ("pegs_tracked", "particle_positions.txt"),
           ("pegs_tracked", "Adjacency_list.txt"), ("lammps_fix", "particles.dump"),
           ("lammps_fix", "contacts.local"), ("lammps_fxfy", "particles.dump"),
           ("lammps_fxfy", "contacts_fxfy.local")]

mutation = st.one_of(
    st.tuples(st.just("truncate"), st.floats(0, 1)),
    st.tuples(st.just("replace"), st.floats(0, 1), st.text(max_size=8)),
    st.tuples(st.just("bytes"), st.floats(0, 1), st.binary(min_size=1, max_size=4)),
    st.tuples(st.just("dropline"), st.floats(0, 1)),
    st.tuples(st.just("dupline"), st.floats(0, 1)),
)


def _mutate(raw: bytes, ops) -> bytes:
    for op in ops:
        at = int(op[1] * len(raw))
        if op[0] == "truncate":
            raw = raw[:at]
        elif op[0] == "replace":
            raw = raw[:at] + op[2].encode() + raw[at + len(op[2]):]
        elif op[0] == "bytes":
            raw = raw[:at] + op[2] + raw[at + 1:]
        else:
            lines = raw.split(b"\n")
            k = min(int(op[1] * len(lines)), len(lines) - 1)
            lines = lines[:k] + lines[k + 1:] if op[0] == "dropline" else lines[:k + 1] + lines[k:]
            raw = b"\n".join(lines)
    return raw


@pytest.mark.parametrize("fmt, name", TARGETS)
@SETTINGS
@given(ops=st.lists(mutation, min_size=1, max_size=3))
def test_mutated_files_give_gnet_errors_only(samples, tmp_path, fmt, name, ops):
    src = samples / fmt
    dst = tmp_path / fmt
    dst.mkdir(exist_ok=True)
    for f in src.iterdir():
        data = f.read_bytes()
        (dst / f.name).write_bytes(_mutate(data, ops) if f.name == name else data)
    reader, options = OPTIONS[fmt]
    try:
        net = read_packing(dst, reader, **options)
    except ValueError:
        return  # gnet's FileFormatError or a validation ValueError: fine
    assert isinstance(net, ForceNetwork)


@SETTINGS
@given(text=st.text(max_size=300))
def test_random_text_as_lammps_dump(tmp_path, text):
    p = Path(tmp_path) / "p.dump"
    p.write_text(text)
    c = Path(tmp_path) / "c.local"
    c.write_text(text)
    with pytest.raises(ValueError):
        read_packing(p, "lammps", contacts=c)

"""The old names of gnet.io still work for one release, each with a DeprecationWarning
that names the new one; the registry's options are the readers' own parameters."""

import inspect
from pathlib import Path

import numpy as np
import pytest

from gnet.io import READERS, read_gnet, read_mercury, read_pegs, write_gnet
from gnet.io.policies import ReadPolicy

DATA = Path(__file__).resolve().parents[1] / "data"


def test_write_packing_is_write_gnet(tmp_path):
    from gnet.io import write_packing

    net = read_gnet(DATA / "gnet" / "P1")
    with pytest.warns(DeprecationWarning,
                      match="write_packing is deprecated; use gnet.io.gnet_csv.write_gnet"):
        old = write_packing(net, tmp_path / "old")
    new = write_gnet(net, tmp_path / "new")
    for name in ("particles.csv", "contacts.csv", "meta.json"):
        assert (old / name).read_bytes() == (new / name).read_bytes()


def test_read_and_write_tables_are_the_gnet_tables_pair(tmp_path):
    from gnet.io.gnet_csv import read_gnet_tables, read_tables, write_tables

    with pytest.warns(DeprecationWarning,
                      match="read_tables is deprecated; use gnet.io.gnet_csv.read_gnet_tables"):
        t = read_tables(DATA / "gnet" / "P1")
    with pytest.warns(DeprecationWarning, match="write_tables is deprecated; use "
                                                "gnet.io.gnet_csv.write_gnet_tables"):
        d = write_tables(tmp_path / "p", t.particles, t.contacts, t.meta)
    back = read_gnet_tables(d)
    assert back.particles.equals(t.particles) and back.contacts.equals(t.contacts)


@pytest.mark.parametrize("reader, old, files", [
    (read_mercury, {"fstat": "packing.fstat"}, ("mercury", "packing.data")),
    (read_pegs, {"centres": "centres.txt", "adjacency": "adjacency.txt"}, ("pegs", None)),
])
def test_old_contact_keywords_warn_and_read_the_same(reader, old, files):
    folder = DATA / files[0]
    kw = {k: folder / v for k, v in old.items()}
    args = () if files[1] is None else (folder / files[1],)
    options = {"scale": 0.05, "box_x": 727.36} if reader is read_pegs else {"periodic_x": True}
    new = {"fstat": "contacts", "centres": "path", "adjacency": "contacts"}
    pattern = rf"{reader.__name__}\(\): the keyword ({'|'.join(old)})= is deprecated; use"
    with pytest.warns(DeprecationWarning, match=pattern):
        a = reader(*args, **kw, **options)
    b = reader(*args, **{new[k]: v for k, v in kw.items()}, **options)
    assert np.array_equal(a.force, b.force) and np.array_equal(a.pos, b.pos)
    with pytest.raises(TypeError, match="give contacts= only"):
        reader(*args, **{list(old)[-1]: 1, "contacts": 2})


def test_old_writer_keywords_warn(tmp_path):
    from gnet.io import write_lammps, write_mercury, write_pegs

    net = read_gnet(DATA / "gnet" / "P1")
    with pytest.warns(DeprecationWarning,
                      match=r"write_lammps\(\): the keyword particles= is deprecated"):
        write_lammps(net, particles=tmp_path / "a.dump", contacts=tmp_path / "a.local")
    with pytest.warns(DeprecationWarning,
                      match=r"write_mercury\(\): the keyword data= is deprecated"):
        write_mercury(net, data=tmp_path / "m.data")
    with pytest.warns(DeprecationWarning,
                      match=r"write_pegs\(\): the keyword centres= is deprecated"):
        write_pegs(net, centres=tmp_path / "c.txt", contacts=tmp_path / "adj.txt")
    assert (tmp_path / "m.fstat").is_file() and (tmp_path / "adj.txt").is_file()


def test_registry_options_are_the_readers_keyword_only_parameters():
    for reader in READERS.values():
        params = inspect.signature(reader.read).parameters
        own = [n for n, p in params.items() if p.kind is p.KEYWORD_ONLY
               and n not in ("down", "gap_tolerance", "negative_forces")]
        assert list(reader.options) == own
        assert (reader.contacts is None) == ("contacts" not in params)
    assert READERS["mercury"].options == ("time", "periodic_x", "periodic_y", "fixed_as_wall",
                                          "walls")  # walls: the mechanics view of a wall


def test_read_policy_validates_once_with_the_readers_messages():
    assert ReadPolicy(0, "drop") == ReadPolicy(0.0, "drop")
    with pytest.raises(ValueError, match="gap_tolerance: expected None"):
        ReadPolicy(float("nan"))
    with pytest.raises(ValueError, match="negative_forces: expected one of"):
        ReadPolicy(negative_forces="keep")

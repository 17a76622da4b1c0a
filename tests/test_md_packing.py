"""Packing: the folder format round trip, the ForceNetwork, bad files; the figure."""

import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pandas as pd
import pytest

from gnet.md import Packing, compress
from gnet.network import NodeKind


@pytest.fixture(scope="module")
def packing():
    return compress(16, seed=1, stages=[1], pi0=6e-4, progress=False)[0]


def test_write_read_round_trip_is_exact(packing, tmp_path):
    packing.write(tmp_path / "p")
    back = Packing.read(tmp_path / "p")
    for name in ("pos", "vel", "theta", "omega", "radius", "wall_y", "wall_v"):
        np.testing.assert_array_equal(getattr(back, name), getattr(packing, name))
    pd.testing.assert_frame_equal(back.contacts, packing.contacts)
    assert back.pressure == packing.pressure and back.box_x == packing.box_x
    assert back.meta["criterion"]["met"] == "kinetic+force"
    meta = json.loads((tmp_path / "p" / "meta.json").read_text())
    assert meta["format"] == "gnet-packing" and meta["version"] == 1
    assert meta["walls"]["top"] < meta["walls"]["bottom"]
    assert meta["box_y"] == pytest.approx(meta["walls"]["bottom"] - meta["walls"]["top"])
    for key in ("pressure", "pressure_ratio", "law", "units", "criterion", "residuals", "seed",
                "stage"):
        assert key in meta
    parts = pd.read_csv(tmp_path / "p" / "particles.csv")
    assert list(parts.columns[:4]) == ["id", "x", "y", "radius"]
    contacts = pd.read_csv(tmp_path / "p" / "contacts.csv")
    assert set(contacts["j"][contacts["j"] < 0]) <= {-1, -2}


def test_to_network_has_discs_walls_and_contact_forces(packing):
    net = packing.to_network()
    n = packing.n
    assert net.n_nodes == n + 2
    assert net.kind[n] == NodeKind.BOTTOM_WALL and net.kind[n + 1] == NodeKind.TOP_WALL
    assert net.n_edges == len(packing.contacts) and not net.scalar
    np.testing.assert_array_equal(net.force, packing.contacts["fn"])
    np.testing.assert_array_equal(net.overlap, packing.contacts["overlap"])
    # the bottom wall carries F_wall = Π L (rest criterion tolerance 1e-3)
    bottom = net.j == n
    assert net.force[bottom].sum() == pytest.approx(packing.pressure * packing.box_x, rel=1e-3)
    assert packing.Z == pytest.approx((2 * packing.n_contacts + packing.n_wall_contacts) / n)
    assert 0 < packing.delta_R < 1e-2


def test_reading_bad_folders_gives_clear_errors(packing, tmp_path):
    d = tmp_path / "p"
    packing.write(d)
    with pytest.raises(ValueError, match="is not a folder"):
        Packing.read(tmp_path / "nothing")
    meta = json.loads((d / "meta.json").read_text())
    (d / "meta.json").write_text(json.dumps({**meta, "format": "other"}))
    with pytest.raises(ValueError, match="format is 'other', expected 'gnet-packing'"):
        Packing.read(d)
    (d / "meta.json").write_text("{not json")
    with pytest.raises(ValueError, match="not valid JSON"):
        Packing.read(d)
    packing.write(d)
    text = (d / "contacts.csv").read_text().splitlines()
    (d / "contacts.csv").write_text("\n".join(text[:3] + [text[3].split(",")[0] + ","]))
    with pytest.raises(ValueError, match="empty or non-numeric cells"):
        Packing.read(d)
    pd.read_csv(d / "particles.csv").drop(columns="radius").to_csv(d / "particles.csv", index=False)
    with pytest.raises(ValueError, match=r"particles.csv lacks column\(s\) \['radius'\]"):
        Packing.read(d)
    (d / "meta.json").unlink()
    with pytest.raises(ValueError, match="meta.json' is missing"):
        Packing.read(d)


def test_draw_network_widths_are_proportional_to_force(packing):
    from matplotlib.collections import LineCollection

    from gnet.plots.network import draw_network

    net = packing.to_network()
    ax = draw_network(net, rattlers=[0])
    lines = [c for c in ax.collections if isinstance(c, LineCollection)][0]
    widths = np.asarray(lines.get_linewidths())[: net.n_edges]
    np.testing.assert_allclose(widths, 4.0 * net.force / net.force.max())
    assert ax.yaxis_inverted()
    with pytest.raises(ValueError, match="rattlers: indices must be nodes"):
        draw_network(net, rattlers=[net.n_nodes + 5])


def test_written_packing_records_row_counts_and_a_truncated_copy_is_refused(tmp_path):
    from gnet.io import read_packing

    src = Path(__file__).resolve().parents[1] / "data" / "gnet" / "P1"
    p = Packing.read(src)
    p.write(tmp_path / "p")
    meta = json.loads((tmp_path / "p" / "meta.json").read_text())
    assert meta["n_particles"] == p.n and meta["n_contacts"] == len(p.contacts)
    lines = (tmp_path / "p" / "contacts.csv").read_text().splitlines(keepends=True)
    (tmp_path / "p" / "contacts.csv").write_text("".join(lines[:-1]))  # drop the last row
    with pytest.raises(ValueError, match="n_contacts"):
        Packing.read(tmp_path / "p")
    with pytest.raises(ValueError, match="n_contacts"):
        read_packing(tmp_path / "p")


def test_round_trip_is_bit_exact_with_velocities_and_writes_the_same_files(packing, tmp_path):
    import dataclasses

    rng = np.random.default_rng(3)
    n = packing.n
    state = dataclasses.replace(
        packing.state, vel=rng.normal(size=(n, 2)) / 3, theta=rng.normal(size=n) * np.pi,
        omega=rng.normal(size=n) * 1e-7, wall_v=np.array([1 / 3, -2e-9]),
        wall_y=packing.wall_y + np.array([1e-13, -np.pi * 1e-14]))
    moving = dataclasses.replace(
        packing, state=state, meta={**packing.meta, "note": "résumé", "nested": {"a": [1, 2.5]}})
    back = Packing.read(moving.write(tmp_path / "a"))
    for name in ("pos", "vel", "theta", "omega", "radius", "wall_y", "wall_v"):
        np.testing.assert_array_equal(getattr(back, name), getattr(moving, name))
    pd.testing.assert_frame_equal(back.contacts, moving.contacts)
    assert back.meta == moving.meta and back.pressure == moving.pressure
    back.write(tmp_path / "b")
    for name in ("particles.csv", "contacts.csv", "meta.json"):
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes()


def test_packing_read_and_read_gnet_are_one_reader(packing, tmp_path):
    from gnet.io import FileFormatError, read_gnet

    d = packing.write(tmp_path / "p")
    net, ref = read_gnet(d), packing.to_network()
    np.testing.assert_array_equal(net.pos, ref.pos)
    np.testing.assert_array_equal(net.force, ref.force)
    np.testing.assert_array_equal(net.stiffness, ref.stiffness)
    good = (d / "contacts.csv").read_text()
    rows = good.splitlines(keepends=True)
    bad_rows = {  # corruptions the old Packing reader let through
        "stiffness must be > 0": rows[1].rsplit(",", 1)[0] + ",-1\n",
        "is neither a particle id nor a wall": "0,-3," + rows[1].split(",", 2)[2],
        r"normal force -[\d.e-]+ < 0": ",".join(rows[1].split(",")[:2] + ["-0.5"]
                                                 + rows[1].split(",")[3:]),
    }
    for message, row in bad_rows.items():
        (d / "contacts.csv").write_text(rows[0] + row + "".join(rows[2:]))
        # gnet's own MD packings never hold a tensile force: Packing.read refuses one, as
        # read_gnet does with negative_forces="error" (its default "zero" is for other tools)
        for read in (Packing.read, lambda p: read_gnet(p, negative_forces="error")):
            with pytest.raises(FileFormatError, match=rf"contacts.csv: line 2: .*{message}"):
                read(d)
    (d / "contacts.csv").write_text(good)
    parts = (d / "particles.csv").read_text().splitlines(keepends=True)
    (d / "particles.csv").write_text(parts[0] + parts[2] + parts[1] + "".join(parts[3:]))
    for read in (Packing.read, read_gnet):
        with pytest.raises(FileFormatError, match=r"particles.csv: line 2: id 1 out of order"):
            read(d)
    packing.write(d)
    meta = json.loads((d / "meta.json").read_text())
    (d / "meta.json").write_text(json.dumps({**meta, "version": 2}))
    for read in (Packing.read, read_gnet):
        with pytest.raises(FileFormatError, match="version 2 is not supported"):
            read(d)
    (d / "meta.json").write_text(json.dumps({k: v for k, v in meta.items() if k != "pressure"}))
    with pytest.raises(FileFormatError, match="meta.json: lacks 'pressure'"):
        Packing.read(d)


def test_a_packing_is_a_state_and_its_contacts(packing):
    import dataclasses

    assert packing.pos is packing.state.pos and packing.box_x == packing.state.box_x
    assert packing.state.time == packing.meta["time"]
    with pytest.raises(ValueError, match="disagrees with the state's steps"):
        dataclasses.replace(packing, meta={**packing.meta, "steps": packing.state.steps + 1})
    with pytest.raises(TypeError, match="state: expected a gnet.md.system.State"):
        dataclasses.replace(packing, state=packing.pos)

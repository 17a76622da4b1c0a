"""ParaView files (gnet.io.vtk, gnet analyze --vtk): the .vtu read back with meshio and with
VTK's own XML reader, every array checked against what was written; contacts drawn as their
branch vectors (periodic images, wall contact points); the .pvd of a run read by pyvista
with the frames' timesteps."""

from pathlib import Path

import meshio
import numpy as np
import pandas as pd
import pytest

from gnet.analysis.communities import communities
from gnet.analysis.forces import lower_shares
from gnet.analysis.packing import MechanicsOptions, RattlerOptions, packing_tables
from gnet.cli import main
from gnet.io import read_packing
from gnet.io.vtk import contact_arrays, write_pvd, write_vtu
from gnet.network import WALL_KINDS

DATA = Path(__file__).resolve().parents[1] / "data"
FIXTURES = {
    "P1": (DATA / "gnet" / "P1", {}, RattlerOptions()),
    "spheres_3d": (DATA / "mercury_real" / "spheres_3d",
                   {"periodic_x": True, "periodic_y": True}, RattlerOptions()),
    "lammps_3d": (DATA / "lammps_real" / "spheres_3d",
                  {"wall_types": [2], "columns": "i,j,fn,dx,dy,dz,dist"},
                  RattlerOptions(friction="yes")),
}


@pytest.fixture(scope="module", params=list(FIXTURES))
def written(request, tmp_path_factory):
    path, opts, rattlers = FIXTURES[request.param]
    if "columns" in opts:
        from gnet.io.lammps import parse_columns

        opts = dict(opts, columns=parse_columns(opts["columns"], "--local-columns"))
    net = read_packing(path, **opts)
    parts = packing_tables([net], mechanics=MechanicsOptions(), rattlers=rattlers)["particles"]
    parts = parts.assign(community=communities(net).labels[parts["node"].to_numpy()])
    contacts = contact_arrays(net, parts)
    out = write_vtu(net, tmp_path_factory.mktemp("vtk") / "p.vtu", particles=parts,
                    contacts=contacts)
    return net, parts, contacts, out


def block_arrays(mesh, name):
    """{cell type: array} of a cell array, blocks of one type joined."""
    out = {}
    for block, values in zip(mesh.cells, mesh.cell_data[name]):
        out.setdefault(block.type, []).append(values)
    return {k: np.concatenate(v) for k, v in out.items()}


def test_points_and_every_point_array_read_back(written):
    net, parts, _, path = written
    mesh = meshio.read(path)
    n = net.n_nodes
    pos3 = np.zeros((n, 3))
    pos3[:, : net.dim] = net.pos
    np.testing.assert_array_equal(mesh.points[:n], pos3)
    pd_ = mesh.point_data
    np.testing.assert_array_equal(pd_["node"][:n], np.arange(n))
    assert (pd_["node"][n:] == -1).all()
    np.testing.assert_array_equal(pd_["kind"][:n], net.kind)
    np.testing.assert_array_equal(pd_["radius"][:n], np.where(np.isfinite(net.radius),
                                                              net.radius, 0))
    if net.id is not None:
        np.testing.assert_array_equal(pd_["id"][:n], net.id)
    nodes = parts["node"].to_numpy()
    others = np.setdiff1d(np.arange(len(mesh.points)), nodes)
    columns = [c for c in parts.columns if c not in {"packing", "node", "x", "y", "z", "radius",
                                                     "id"}]
    assert set(columns) <= set(pd_)
    for c in columns:
        np.testing.assert_array_equal(pd_[c][nodes], parts[c].to_numpy(), err_msg=c)
        if parts[c].dtype == bool or pd.api.types.is_integer_dtype(parts[c]):
            fill = 0 if parts[c].dtype == bool else -1
            assert (pd_[c][others] == fill).all(), c
        else:
            assert np.isnan(pd_[c][others]).all(), c
    assert {"s_xx", "chain", "community", "F", "q", "Z"} <= set(pd_)


def test_cells_are_particles_contacts_and_walls(written):
    net, _, contacts, path = written
    mesh = meshio.read(path)
    kinds = block_arrays(mesh, "cell_kind")
    flat = np.isin(net.kind, WALL_KINDS)
    vertex = np.concatenate([b.data for b in mesh.cells if b.type == "vertex"]).ravel()
    np.testing.assert_array_equal(vertex, np.flatnonzero(~flat))
    assert (kinds["vertex"] == 0).all()
    lines = np.concatenate([b.data for b in mesh.cells if b.type == "line"])
    line_kind = kinds["line"]
    edge = block_arrays(mesh, "edge")["line"]
    contact = line_kind == 1
    np.testing.assert_array_equal(edge[contact], np.arange(net.n_edges))
    assert (edge[~contact] == -1).all()
    force = block_arrays(mesh, "force")["line"]
    np.testing.assert_array_equal(force[contact], net.force)
    for c in ("q_c", "chain", "community"):
        np.testing.assert_array_equal(block_arrays(mesh, c)["line"][contact], contacts[c])
    # every contact is drawn as its branch vector: periodic images next to i, and a wall
    # contact ends on the wall's level straight along the axis
    seg = (mesh.points[lines[contact, 1]] - mesh.points[lines[contact, 0]])[:, : net.dim]
    np.testing.assert_allclose(seg, net.branch(), atol=1e-12)
    walls = np.flatnonzero(flat)
    wall_cells = [b for b in mesh.cells if b.type == ("line" if net.dim == 2 else "quad")]
    n_wall = (line_kind == 2).sum() if net.dim == 2 else sum(len(b.data) for b in wall_cells)
    assert n_wall == len(walls)
    if net.dim == 3:
        assert (block_arrays(mesh, "cell_kind")["quad"] == 2).all()


def test_q_c_and_shared_labels_of_the_contacts(written):
    net, parts, contacts, _ = written
    shares = lower_shares(net)
    np.testing.assert_array_equal(contacts["q_c"].to_numpy()[shares["edge"]], shares["q_c"])
    others = np.setdiff1d(np.arange(net.n_edges), shares["edge"])
    assert (contacts["q_c"].to_numpy()[others] == -1).all()
    lab = pd.Series(-1, index=range(net.n_nodes))
    lab[parts["node"].to_numpy()] = parts["community"].to_numpy()
    a, b = lab.to_numpy()[net.i], lab.to_numpy()[net.j]
    shared = contacts["community"].to_numpy()
    assert (shared[(a == b) & (a >= 0)] == a[(a == b) & (a >= 0)]).all()
    assert (shared[(a != b) | (a < 0)] == -1).all()


def test_vtk_reads_the_file_with_its_own_reader(written):
    vtk = pytest.importorskip("vtkmodules.vtkIOXML")
    from vtkmodules.util.numpy_support import vtk_to_numpy

    net, _, _, path = written
    reader = vtk.vtkXMLUnstructuredGridReader()
    reader.SetFileName(str(path))
    reader.Update()
    grid = reader.GetOutput()
    mesh = meshio.read(path)
    assert grid.GetNumberOfPoints() == len(mesh.points)
    assert grid.GetNumberOfCells() == sum(len(b.data) for b in mesh.cells)
    pdata = grid.GetPointData()
    for name, values in mesh.point_data.items():
        np.testing.assert_array_equal(vtk_to_numpy(pdata.GetArray(name)), values, err_msg=name)
    force = vtk_to_numpy(grid.GetCellData().GetArray("force"))
    np.testing.assert_array_equal(np.sort(force)[-net.n_edges:], np.sort(net.force))


def test_writers_refuse_bad_paths_and_tables(tmp_path):
    net = read_packing(DATA / "gnet" / "P1")
    with pytest.raises(ValueError, match="needs the suffix .vtu"):
        write_vtu(net, tmp_path / "p.vtk")
    with pytest.raises(ValueError, match="one row per edge"):
        write_vtu(net, tmp_path / "p.vtu", contacts=pd.DataFrame({"q_c": [0.5]}))
    with pytest.raises(ValueError, match="give the rows of this packing"):
        write_vtu(net, tmp_path / "p.vtu", particles=pd.DataFrame({"node": [10**6], "F": [1.0]}))
    with pytest.raises(ValueError, match="needs the suffix .pvd"):
        write_pvd(tmp_path / "run.xml", [(0.0, "a.vtu")])
    assert not list(tmp_path.iterdir())  # nothing half-written


def test_analyze_run_writes_a_pvd_that_plays_the_frames(tmp_path):
    pv = pytest.importorskip("pyvista")
    out = tmp_path / "run"
    args = ["analyze", str(DATA / "lammps_real" / "run_2d"), "--frames", "0:10000",
            "--wall-types", "2", "--local-columns", "i,j,fn,dx,dy,dist,tx,ty", "--mechanics",
            "--communities", "--vtk", "--no-figures", "--no-progress", "--out", str(out)]
    assert main(args) == 0
    frames = pd.read_csv(out / "frames.csv")
    done = frames[frames["status"] == "analysed"]
    reader = pv.get_reader(str(out / "run_2d.pvd"))
    assert reader.time_values == [float(t) for t in done["timestep"]]
    parts = pd.read_csv(out / "particles.csv")
    for t, k in zip(done["timestep"], done["frame"]):
        reader.set_active_time_value(float(t))
        grid = reader.read()[0]
        rows = parts[parts["frame"] == k].sort_values("node")
        node = np.asarray(grid.point_data["node"])
        at = np.searchsorted(node[node >= 0], rows["node"])
        np.testing.assert_array_equal(np.asarray(grid.point_data["community"])[at],
                                      rows["community"])
        np.testing.assert_allclose(np.asarray(grid.point_data["F"])[at], rows["F"],
                                   rtol=1e-15)


def test_analyze_vtk_of_packings_and_bad_gammas(tmp_path, capsys):
    out = tmp_path / "p"
    assert main(["analyze", str(DATA / "gnet" / "P1"), "--vtk", "--no-figures",
                 "--out", str(out)]) == 0
    mesh = meshio.read(out / "network_P1.vtu")
    assert "community" not in mesh.point_data  # only with --communities
    for bad, says in (("-1", "finite number >= 0"), ("a,b", "separated by commas")):
        code = main(["analyze", str(DATA / "gnet" / "P1"), "--communities", bad,
                     "--out", str(tmp_path / "bad")])
        assert code != 0 and says in capsys.readouterr().err
    assert not (tmp_path / "bad").exists()  # refused before anything was read or written


def test_md_vtk_writes_every_stage_and_plays_them_at_the_md_time(tmp_path):
    pv = pytest.importorskip("pyvista")
    out = tmp_path / "md"
    assert main(["md", "--n", "16", "--stages", "1,2", "--pi0", "6e-4", "--no-progress",
                 "--no-figures", "--vtk", "--out", str(out)]) == 0
    stages = pd.read_csv(out / "stages.csv")
    reader = pv.get_reader(str(out / "stages.pvd"))
    np.testing.assert_allclose(reader.time_values, np.cumsum(stages["time"]), rtol=1e-15)
    for k, folder in enumerate(sorted(out.glob("stage*_x*"))):
        net = read_packing(folder)
        reader.set_active_time_value(reader.time_values[k])
        grid = reader.read()[0]
        cell = np.asarray(grid.cell_data["cell_kind"])
        assert (cell == 0).sum() == 16 and (cell == 1).sum() == net.n_edges
        np.testing.assert_array_equal(np.asarray(grid.cell_data["force"])[cell == 1], net.force)
        assert {"F", "q", "Z", "s_xx", "chain"} <= set(grid.point_data)


def test_labels_that_differ_only_in_case_get_their_own_files(tmp_path):
    """Two packings labelled ``Pk`` and ``pK`` would be one ``network_pk.vtu`` on a
    case-insensitive filesystem: the second gets ``-2``, and each file holds its own
    packing's particles."""
    import shutil

    sources = {"Pk": DATA / "gnet" / "P1", "pK": DATA / "gnet" / "P10"}
    shutil.copytree(sources["Pk"], tmp_path / "Pk")
    if (tmp_path / "pK").exists():
        pytest.skip("this filesystem ignores case: the two inputs cannot both exist")
    shutil.copytree(sources["pK"], tmp_path / "pK")
    out = tmp_path / "out"
    assert main(["analyze", str(tmp_path / "Pk"), str(tmp_path / "pK"), "--vtk",
                 "--no-figures", "--out", str(out)]) == 0
    names = sorted(p.name for p in out.glob("*.vtu"))
    assert names == ["network_Pk.vtu", "network_pK-2.vtu"]
    assert len({n.casefold() for n in names}) == 2
    for name, src in (("network_Pk.vtu", "Pk"), ("network_pK-2.vtu", "pK")):
        alone = tmp_path / f"alone_{src}"  # the packing analysed by itself
        assert main(["analyze", str(tmp_path / src), "--vtk", "--no-figures",
                     "--out", str(alone)]) == 0
        got, want = meshio.read(out / name), meshio.read(alone / f"network_{src}.vtu")
        np.testing.assert_array_equal(got.points, want.points)
        np.testing.assert_array_equal(got.point_data["F"], want.point_data["F"])

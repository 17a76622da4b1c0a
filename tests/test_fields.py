"""Coarse-grained fields (gnet.analysis.fields): kernel normalisation, the numba kernels
against the numpy reference, the domain integral against the Love–Weber total, a
hydrostatic stack, a uniform lattice, bad input, and MercuryCG's own ``.stat`` output
on the real MercuryDPM fixtures."""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from gnet.analysis import fields, fields_reference, mechanics
from gnet.io import read_packing
from gnet.network import packing_network

DATA = Path(__file__).resolve().parents[1] / "data"
SPHERES = DATA / "mercury_real" / "spheres_3d" / "packing.data"
_AXES = "xyz"


def _lattice(dim: int, layers: int, *, columns: int = 4, gravity: float = 0.0):
    """A square (cubic) lattice of unit-diameter particles at unit spacing, periodic in
    the plane, ``layers`` deep between a lid at 0 and a floor at ``layers``: vertical
    contacts carry 1 + the weight above (m g per particle, m = π/4 or π/6), in-plane ones
    1; the lid presses with 1."""
    plane = [np.arange(columns) + 0.5] * (dim - 1)
    cells = np.stack(np.meshgrid(*plane, np.arange(layers) + 0.5, indexing="ij"), -1)
    pos = cells.reshape(-1, dim)
    index = np.arange(pos.shape[0]).reshape(cells.shape[:-1])
    mass = np.pi / 4 if dim == 2 else np.pi / 6
    i, j, f = [], [], []
    for axis in range(dim - 1):  # in-plane neighbours, periodic
        i.append(index.ravel())
        j.append(np.roll(index, -1, axis=axis).ravel())
        f.append(np.ones(index.size))
    depth = np.broadcast_to(np.arange(layers), index.shape)
    i.append(index[..., :-1].ravel())
    j.append(index[..., 1:].ravel())
    f.append((1 + mass * gravity * (depth[..., :-1] + 1)).ravel())
    i += [index[..., -1].ravel(), index[..., 0].ravel()]
    j += [np.full(index[..., 0].size, -1), np.full(index[..., 0].size, -2)]
    f += [1 + mass * gravity * layers * np.ones(index[..., 0].size),
          np.ones(index[..., 0].size)]
    boxes = {f"box_{'xy'[k]}": float(columns) for k in range(dim - 1)}
    return packing_network(pos, np.full(len(pos), 0.5), np.concatenate(i), np.concatenate(j),
                           np.concatenate(f), wall_y=(0.0, float(layers)), **boxes), mass


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("name", ["gaussian", "lucy"])
def test_kernel_integrates_to_one(dim, name):
    """∫φ = 1 (2D and 3D) by a radial quadrature of the point kernel."""
    kern = fields.cg_kernel(name, w=0.7, dim=dim)
    r = np.linspace(0, kern.cutoff, 200001)
    shell = 2 * np.pi * r if dim == 2 else 4 * np.pi * r ** 2
    total = np.trapezoid(fields_reference.point_kernel(kern, r ** 2) * shell, r)
    assert total == pytest.approx(1.0, rel=1e-9)


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("name", ["gaussian", "lucy"])
@pytest.mark.parametrize("w", [0.6, 2.5])
def test_numba_matches_reference(dim, name, w):
    """The numba spreading equals the all-pairs numpy reference, points and segments,
    with periodic wrapping (w = 2.5: kernels wider than the period 4) and walls."""
    net, _ = _lattice(dim, 3, columns=4)
    rng = np.random.default_rng(1)
    net = net.replace(pos=net.pos + np.where(np.isfinite(net.radius)[:, None],
                                             rng.uniform(-0.05, 0.05, net.pos.shape), 0))
    geometry = mechanics.contacts(net)
    kern = fields.cg_kernel(name, w=w, dim=dim)
    grid = fields.grid_for(net, 0.37 if dim == 2 else 0.61, [[0, 4]] * (dim - 1) + [[-1.0, 4.0]])
    segs = fields.contact_items(net, geometry, None)
    fast = fields.spread(segs, grid, kern, segment=True)
    slow = fields_reference.spread_reference(segs, grid, kern, segment=True)
    np.testing.assert_allclose(fast, slow, rtol=1e-11, atol=1e-12 * np.abs(slow).max())
    pts = fields.particle_items(net, ~geometry.wall, np.ones(int((~geometry.wall).sum())), None)
    fast = fields.spread(pts, grid, kern, segment=False)
    slow = fields_reference.spread_reference(pts, grid, kern, segment=False)
    np.testing.assert_allclose(fast, slow, rtol=1e-11, atol=1e-12 * np.abs(slow).max())


def test_domain_integral_equals_love_weber_total():
    """Σ σ^c ΔV over a domain that holds every kernel (periodic in x, beyond the walls in
    y) equals mechanics' Σ moments = σ̄ V to round-off, for a wide Gaussian (cutoff 8w,
    cell w/2, so the grid sum of a Gaussian is its integral to e^(−2π²·4))."""
    net = read_packing(DATA / "gnet" / "P1")
    geometry = mechanics.contacts(net)
    total = mechanics.moments(net, geometry)[~geometry.wall].sum(axis=0)
    y = net.pos[geometry.wall, 1]
    w = 0.5
    box = [[0.0, net.box_x], [y.min() - 9 * w, y.max() + 9 * w]]
    f = fields.coarse_grain(net, w=w, grid=w / 2, cutoff=8 * w, domain=box)
    integral = f.contact_stress.sum(axis=(2, 3)) * f.grid.cell_volume
    np.testing.assert_allclose(integral, total, rtol=1e-12, atol=1e-12 * np.abs(total).max())
    sigma = mechanics.packing_stress(net, moments=mechanics.moments(net, geometry))
    assert integral[1, 1] / sigma.volume[0] == pytest.approx(sigma.s_yy[0], rel=1e-12)
    assert f.density.sum() * f.grid.cell_volume == pytest.approx(
        np.pi * (net.radius[~geometry.wall] ** 2).sum(), rel=1e-12)


@pytest.mark.parametrize("dim", [2, 3])
def test_hydrostatic_stack(dim):
    """A stack under gravity g = 1 (plus 1 from the lid): away from the lid and the floor
    σ along the axis equals 1 + the weight above per unit area, ρ_b g y (ρ_b = m per unit
    cell), and the in-plane stress is the in-plane contacts' 1."""
    net, mass = _lattice(dim, 16, gravity=1.0)
    box = [[0, 4]] * (dim - 1) + [[0, 16]]
    f = fields.coarse_grain(net, w=1.0, grid=0.5, cutoff=6.0, domain=box)
    y = f.grid.coords[-1]
    away = (y > 6.5) & (y < 9.5)
    s = f.contact_stress[dim - 1, dim - 1][..., away]
    np.testing.assert_allclose(s, np.broadcast_to(1 + mass * y[away], s.shape), rtol=1e-7)
    np.testing.assert_allclose(f.contact_stress[0, 0][..., away], 1.0, rtol=1e-7)
    np.testing.assert_allclose(f.contact_stress[0, dim - 1][..., away], 0.0, atol=1e-9)
    depth = f.profile(dim - 1)
    inside = depth[(depth[_AXES[dim - 1]] > 6.5) & (depth[_AXES[dim - 1]] < 9.5)]
    np.testing.assert_allclose(inside[f"s_{_AXES[dim - 1] * 2}"],
                               1 + mass * inside[_AXES[dim - 1]], rtol=1e-7)


def test_hydrostatic_mercurydpm_packing():
    """MercuryDPM's 300 spheres at rest under gravity 1 (spheres_3d): the plane average of
    σ_zz equals the weight above per unit area, ∫ρ̄ g dz from the free surface, between
    1.5 above the floor and the surface (Lucy w = 1: its line integral is exact, so the
    fields obey ∂σ_zz/∂z = ρ g for a packing in equilibrium); the whole weight is the
    driver's Σ m g (packing.weight) per area 36."""
    net = read_packing(SPHERES, periodic_x=True, periodic_y=True)
    dz = 0.05
    f = fields.coarse_grain(net, w=1.0, kernel="lucy", grid=[0.2, 0.2, dz],
                            domain=[[0, 6], [0, 6], [-9.5, 1.5]])
    depth = f.profile(2)
    z, rho = depth.z.to_numpy(), depth.density.to_numpy()
    weight = np.concatenate([[0.0], np.cumsum(0.5 * (rho[1:] + rho[:-1]) * dz)])
    total = float(np.loadtxt(SPHERES.with_name("packing.weight"))[1]) / 36.0
    assert weight[-1] == pytest.approx(total, rel=1e-5)
    away = (z > -6.5) & (z < -1.5)
    np.testing.assert_allclose(depth.s_zz[away], weight[away], rtol=0, atol=2e-5 * total)


@pytest.mark.parametrize("dim", [2, 3])
def test_uniform_lattice_gives_uniform_field(dim):
    """Every contact of a unit lattice carries 1: σ = identity, ρ = m, away from walls."""
    net, mass = _lattice(dim, 12, gravity=0.0)
    f = fields.coarse_grain(net, w=1.0, grid=0.5, cutoff=6.0,
                            domain=[[0, 4]] * (dim - 1) + [[0, 12]])
    away = (f.grid.coords[-1] > 6.0 - 0.1) & (f.grid.coords[-1] < 6.1)
    sig = f.contact_stress[..., away]
    np.testing.assert_allclose(sig, np.eye(dim).reshape(dim, dim, *[1] * dim) + 0 * sig,
                               atol=1e-7)
    np.testing.assert_allclose(f.density[..., away], mass, rtol=1e-7)
    np.testing.assert_allclose(f.volume_fraction[..., away], mass, rtol=1e-7)


def test_velocities_give_kinetic_stress():
    """A uniform velocity is a momentum and no kinetic stress; the frame has both."""
    net, mass = _lattice(2, 8)
    n = int(np.isfinite(net.radius).sum())
    f = fields.coarse_grain(net, w=1.0, grid=0.5, cutoff=6.0, domain=[[0, 4], [0, 8]],
                            velocity=np.tile([0.3, -0.1], (n, 1)))
    mid = f.grid.coords[1] == 4.25
    u = f.velocity[:, :, mid]
    np.testing.assert_allclose(u, np.broadcast_to(np.array([0.3, -0.1])[:, None, None], u.shape))
    np.testing.assert_allclose(f.kinetic_stress[..., mid], 0.0, atol=1e-12)
    df = f.to_frame()
    assert {"x", "y", "density", "u_x", "s_yy", "sc_yy", "sk_yy"} <= set(df.columns)
    assert len(df) == np.prod(f.grid.shape)


@pytest.mark.parametrize("kwargs, match", [
    (dict(w=0.0, grid=0.5), "w: expected a finite number > 0"),
    (dict(w=-1.0, grid=0.5), "w: expected a finite number > 0"),
    (dict(w=np.nan, grid=0.5), "w: expected a finite number > 0"),
    (dict(w=0.5, grid=0.0), "grid: expected a cell size > 0"),
    (dict(w=0.5, grid=np.nan), "grid: expected a cell size > 0"),
    (dict(w=0.5, grid=[0.5, 0.5, 0.5]), "grid: expected a cell size > 0"),
    (dict(w=0.5, grid="fine"), "grid: expected a cell size > 0"),
    (dict(w=0.5, grid=0.5, mass=np.zeros(32)), "mass: "),
    (dict(w=0.5, grid=0.5, density=np.nan), "density: expected a finite number > 0"),
    (dict(w=0.5, grid=0.5, kernel="box"), "kernel: expected one of"),
    (dict(w=0.5, grid=0.5, kernel="lucy", cutoff=1.0), "cutoff: Lucy's kernel is cut"),
    (dict(w=0.5, grid=0.5, cutoff=-1), "cutoff: expected a finite number > 0"),
    (dict(w=0.5, grid=0.5, domain=[[0, 4], [3, 1]]), "domain: every row"),
    (dict(w=0.5, grid=0.5, domain=[[0, 3], [0, 8]]), "must span it whole"),
    (dict(w=0.5, grid=0.5, velocity=np.full((32, 2), np.nan)), "velocity: expected finite"),
])
def test_bad_input(kwargs, match):
    net, _ = _lattice(2, 8)
    with pytest.raises(ValueError, match=match):
        fields.coarse_grain(net, **kwargs)


def test_write_fields(tmp_path):
    net, _ = _lattice(2, 4)
    f = fields.coarse_grain(net, w=0.5, grid=0.5)
    back = pd.read_csv(fields.write_fields(f, tmp_path / "f.csv"))
    np.testing.assert_allclose(back.s_yy, f.to_frame().s_yy)
    pytest.importorskip("pyarrow")
    back = pd.read_parquet(fields.write_fields(f, tmp_path / "f.parquet"))
    np.testing.assert_array_equal(back.sc_xy, f.to_frame().sc_xy)
    with pytest.raises(ValueError, match="expected a .parquet, .csv or .nc"):
        fields.write_fields(f, tmp_path / "f.txt")


MERCURY_CG = DATA / "mercury_real" / "cg"
#: MercuryCG's .stat columns (after time x y z): the symmetric MomentumFlux's order.
_FLUX = [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)]


def _mercury_pairs(kernel: str, w: float) -> dict:
    """gnet's fields of spheres_3d beside MercuryCG's ``.stat`` at its grid points, in
    MercuryDPM's frame (z up): {column group: (gnet, MercuryCG)} arrays (points, k)."""
    net = read_packing(SPHERES, periodic_x=True, periodic_y=True)
    # the reader's velocities (the default velocity="file") are the .data columns, z negated
    velocity = np.loadtxt(SPHERES, skiprows=1)[:, 3:6] * [1, 1, -1]
    disc = np.isfinite(net.radius)
    assert net.meta["velocity_from"] == "vx vy vz"
    np.testing.assert_array_equal(net.meta["velocity"][disc], velocity[net.id[disc]])
    wall = ~np.isfinite(net.radius)
    particle = np.where(wall[net.i], net.j, net.i)
    at_wall = wall[net.i] | wall[net.j]
    # MercuryDPM's wall contact point: the centre minus (a − δ/2) along the normal
    points = np.full((net.n_edges, 3), np.nan)
    points[at_wall] = net.pos[particle[at_wall]]
    points[at_wall, 2] += net.radius[particle[at_wall]] - 0.5 * net.overlap[at_wall]
    f = fields.coarse_grain(net, w=w, grid=[0.25, 0.25, 1.0], kernel=kernel,
                            domain=[[0, 6], [0, 6], [-7.5, 0.5]], contact_points=points)
    short = {"gaussian": "gauss", "lucy": "lucy"}[kernel]
    stat = np.loadtxt(MERCURY_CG / f"spheres_3d_{short}.stat.gz", skiprows=2)
    index = [np.rint((sign * stat[:, 1 + k] - f.grid.coords[k][0]) / f.grid.spacing[k])
             .astype(int) for k, sign in enumerate((1, 1, -1))]
    for k, sign in enumerate((1, 1, -1)):
        np.testing.assert_allclose(f.grid.coords[k][index[k]], sign * stat[:, 1 + k], atol=1e-12)
    flip = np.array([1.0, 1.0, -1.0])  # z up in MercuryDPM, down in gnet

    def at(a):
        return a[..., index[0], index[1], index[2]]

    return {
        "VolumeFraction": (at(f.volume_fraction)[:, None], stat[:, 4:5]),
        "Density": (at(f.density)[:, None], stat[:, 5:6]),
        "Momentum": (at(f.momentum).T * flip, stat[:, 6:9]),
        "MomentumFlux": (np.stack([at(f.momentum_flux[p, q]) * flip[p] * flip[q]
                                   for p, q in _FLUX], 1), stat[:, 9:15]),
        # MercuryCG's ContactStressPQ is force_P branch_Q: gnet's σ_QP
        "ContactStress": (np.stack([at(f.contact_stress[q, p]) * flip[p] * flip[q]
                                    for p in range(3) for q in range(3)], 1), stat[:, 15:24]),
    }


@pytest.mark.parametrize("kernel, w", [("gaussian", 0.25), ("lucy", 0.5)])
def test_fields_equal_mercurycg(kernel, w):
    """MercuryCG (built from the fixture's MercuryDPM source, 15-digit output) on
    spheres_3d: gnet's density, momentum, momentum flux and contact stress equal its
    .stat values to 1e-6 relative at every grid point away from the periodic sides
    (MercuryCG reads no periodic boundary from .data/.fstat, so its grid stays 1.75
    from them); the largest differences, ~1e-9, come from the .fstat's 10 digits."""
    for name, (ours, theirs) in _mercury_pairs(kernel, w).items():
        scale = np.abs(theirs).max(axis=0)
        big = np.abs(theirs) > 1e-3 * scale
        np.testing.assert_array_less(np.abs(ours - theirs)[big], 1e-6 * np.abs(theirs)[big],
                                     err_msg=name)
        np.testing.assert_allclose(ours, theirs, rtol=0, atol=1e-9 * scale.max(), err_msg=name)


def _dump_rows(path, timestep):
    """{column: array} of one snapshot of a LAMMPS dump custom, by plain text parsing."""
    lines = path.read_text().splitlines()
    k = next(m for m in range(len(lines) - 1)
             if lines[m] == "ITEM: TIMESTEP" and lines[m + 1].strip() == str(timestep))
    n = int(lines[k + 3])
    while not lines[k].startswith("ITEM: ATOMS"):
        k += 1
    cols = lines[k].split()[2:]
    rows = np.array([[float(v) for v in t.split()] for t in lines[k + 1:k + 1 + n]])
    return {c: rows[:, m] for m, c in enumerate(cols)}


def test_velocities_from_the_file():
    """A LAMMPS dump with vx vy (particle_walls at step 6000, grains still landing): the
    fields take the file's velocities by default (the same fields as the velocities parsed
    from the text, y negated, passed by hand), the momentum integrates to Σ m v over a
    domain that holds every kernel, and velocity=None gives the fields without them."""
    from gnet.io import read_lammps

    pw = DATA / "lammps_real" / "particle_walls"
    net = read_lammps(pw / "particles.dump", pw / "contacts.local", timestep=6000,
                      wall_types=[2], columns="i,j,fn,dx,dy,dist")
    assert net.meta["velocity_from"] == "vx vy"
    rows = _dump_rows(pw / "particles.dump", 6000)
    by_id = {int(i): (vx, -vy) for i, vx, vy in zip(rows["id"], rows["vx"], rows["vy"])}
    disc = np.isfinite(net.radius)
    hand = np.array([by_id[int(i)] for i in net.id[disc]])
    assert np.abs(hand).max() > 0.1  # moving grains
    w = 0.5
    y = net.pos[disc, 1]
    box = [[0.0, net.box_x], [y.min() - 9 * w, y.max() + 9 * w]]
    kw = dict(w=w, grid=w / 2, cutoff=8 * w, domain=box)
    auto = fields.coarse_grain(net, **kw)
    given = fields.coarse_grain(net, **kw, velocity=hand)
    for name in ("momentum", "velocity", "momentum_flux", "kinetic_stress", "contact_stress"):
        np.testing.assert_array_equal(getattr(auto, name), getattr(given, name))
    mass = np.pi * net.radius[disc] ** 2
    total = auto.momentum.sum(axis=(1, 2)) * auto.grid.cell_volume
    np.testing.assert_allclose(total, (mass[:, None] * hand).sum(axis=0), rtol=1e-12)
    still = fields.coarse_grain(net, **kw, velocity=None)
    assert still.velocity is None and "u_x" not in still.to_frame()
    assert {"u_x", "u_y", "sk_xy"} <= set(auto.to_frame())
    with pytest.raises(ValueError, match="velocity: expected an array, 'file' or None"):
        fields.coarse_grain(net, **kw, velocity="files")

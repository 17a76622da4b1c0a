"""Dimension as data: 3D sphere packings on the one ForceNetwork, node_forces and tables.

Physics checks: a simple cubic stack under a vertical load (F constant, q_c = 1); a
body-centred stack whose forces are built from chosen q_c (the q-model in 3D), so that
every layer total and every q_c is known; the 2D reduction of q_c to the paper's q; the
minimum image in x and y by brute force; the pair correlations against an O(N²) count;
2D results bit for bit as on main before the change.
"""

import itertools

import numpy as np
import pandas as pd
import pytest
import scipy.sparse as sp

import gnet
from gnet.analysis.forces import lower_shares, node_F_q
from gnet.analysis.packing import (
    RattlerOptions,
    ScalarOptions,
    layer_spacing,
    packing_particles,
    packing_tables,
    pair_correlation,
    rattler_rule,
    scalar_model,
)
from gnet.io import read_packing
from gnet.io.gnet_csv import read_gnet, write_gnet
from gnet.network import BOTTOM_WALL_ID, TOP_WALL_ID, ForceNetwork, packing_network
from gnet.packings import triangular_packing

OVERLAP = 1e-3


def cubic_stack(nx=3, ny=3, nz=4, load=2.0, side=0.3):
    """Spheres (a = 1) on a simple cubic lattice, periodic in x and y, between wall planes
    normal to z (z down). Vertical contacts carry ``load`` (weightless spheres), in-plane
    contacts ``side`` (exactly horizontal: no vertical load)."""
    pitch = 2 - OVERLAP
    idx = {}
    pos = []
    for k, i, j in itertools.product(range(nz), range(nx), range(ny)):
        idx[k, i, j] = len(pos)
        pos.append((2.0 * i + 1, 2.0 * j + 1, 1.0 + k * pitch))
    ci, cj, fn = [], [], []
    for (k, i, j), a in idx.items():
        if k + 1 < nz:
            ci.append(a), cj.append(idx[k + 1, i, j]), fn.append(load)
        ci.append(a), cj.append(idx[k, (i + 1) % nx, j]), fn.append(side)
        ci.append(a), cj.append(idx[k, i, (j + 1) % ny]), fn.append(side)
        if k == 0:
            ci.append(a), cj.append(TOP_WALL_ID), fn.append(load)
        if k == nz - 1:
            ci.append(a), cj.append(BOTTOM_WALL_ID), fn.append(load)
    z_bottom = 1.0 + (nz - 1) * pitch + 1 - OVERLAP
    return packing_network(np.array(pos), np.ones(len(pos)), ci, cj, fn, box_x=2.0 * nx,
                           box_y=2.0 * ny, wall_y=(OVERLAP, z_bottom))


def bcc_stack(nx=4, ny=3, nz=5, load=1.0, weight=0.1, seed=0):
    """A body-centred stack (a = 1): layer k at in-plane offset (k mod 2)·(1, 1), spacing
    h = √2 − 0.01, every sphere touching the 4 below it (across the periodic x and y
    boundaries at the edges). Forces are the q-model's in 3D: the top wall pushes each top
    sphere with ``load``, every sphere adds its ``weight`` and splits F + weight over its
    lower contacts by fractions q_c drawn from a Dirichlet(1, 1, 1, 1) law (the bottom
    layer has one lower contact, the wall). Returns the network, the sphere's layer, F
    and the chosen q_c per (upper, lower) pair."""
    rng = np.random.default_rng(seed)
    h = np.sqrt(2.0) - 0.01
    Lx, Ly = 2.0 * nx, 2.0 * ny
    idx, pos, layer = {}, [], []
    for k, i, j in itertools.product(range(nz), range(nx), range(ny)):
        idx[k, i, j] = len(pos)
        off = 1.0 if k % 2 else 0.0
        pos.append((2.0 * i + off, 2.0 * j + off, 1.0 + k * h))
        layer.append(k)
    n = len(pos)
    F = np.zeros(n)
    ci, cj, fn, chosen = [], [], [], {}
    dist = np.sqrt(2.0 + h * h)
    nz_unit = h / dist  # |n·ẑ| of every sphere–sphere contact
    for (k, i, j), a in idx.items():
        if k == 0:
            F[a] = load
            ci.append(a), cj.append(TOP_WALL_ID), fn.append(load)
        down = F[a] + weight
        if k == nz - 1:
            ci.append(a), cj.append(BOTTOM_WALL_ID), fn.append(down)
            chosen[a, n] = 1.0
            continue
        s = 1 if k % 2 else -1  # odd layers sit at +1: their lower partners at i, i+1
        lows = [idx[k + 1, (i + di) % nx, (j + dj) % ny]
                for di in ((0, 1) if s > 0 else (-1, 0)) for dj in ((0, 1) if s > 0 else (-1, 0))]
        q = rng.dirichlet(np.ones(4))
        for b, qc in zip(lows, q):
            ci.append(a), cj.append(b), fn.append(qc * down / nz_unit)
            F[b] += qc * down
            chosen[a, b] = qc
    z_bottom = 1.0 + (nz - 1) * h + 1 - OVERLAP
    net = packing_network(np.array(pos), np.ones(n), ci, cj, fn, box_x=Lx, box_y=Ly,
                          wall_y=(OVERLAP, z_bottom), meta={"mu": 0.0})
    return net, np.array(layer), F, chosen


# ---------------------------------------------------------------------- the data type
def test_dimension_axis_and_box_are_data():
    net = cubic_stack()
    assert net.dim == 3 and net.axis == 2 and net.plane_axes == (0, 1)
    np.testing.assert_array_equal(net.box, [6.0, 6.0, np.nan])
    two = triangular_packing(4, 3)
    assert two.dim == 2 and two.axis == 1 and two.plane_axes == (0,)
    assert two.box_y is None and two.box_z is None
    assert "dim=3, axis=z, box_x=6, box_y=6," in repr(net) and "dim=" not in repr(two)
    # the wall nodes sit mid-box in x and y, on their planes
    np.testing.assert_allclose(net.pos[-2:], [[3.0, 3.0, net.pos[-2, 2]], [3.0, 3.0, OVERLAP]])


def test_minimum_image_in_x_and_y_by_brute_force():
    rng = np.random.default_rng(5)
    L = np.array([3.0, 5.0])
    pos = np.column_stack([rng.uniform(0, L[0], 40), rng.uniform(0, L[1], 40),
                           rng.uniform(0, 4, 40)])
    i = rng.integers(0, 40, 200)
    j = (i + rng.integers(1, 40, 200)) % 40
    net = ForceNetwork(pos=pos, i=i, j=j, box_x=L[0], box_y=L[1])
    d = net.branch()
    raw = pos[j] - pos[i]
    for e in range(i.size):
        images = [raw[e] + np.array([a * L[0], b * L[1], 0.0])
                  for a in (-1, 0, 1) for b in (-1, 0, 1)]
        best = min(images, key=lambda v: np.linalg.norm(v))
        np.testing.assert_allclose(d[e], best, atol=1e-12)
    assert np.all(np.abs(d[:, :2]) <= L / 2 + 1e-12)
    # only x periodic: y is not wrapped
    dx_only = ForceNetwork(pos=pos, i=i, j=j, box_x=L[0]).branch()
    np.testing.assert_array_equal(dx_only[:, 1:], raw[:, 1:])


def test_csv_networkx_round_trips_keep_3d(tmp_path):
    net, *_ = bcc_stack(nx=2, ny=2, nz=3)
    back = ForceNetwork.read_csv(net.write_csv(tmp_path / "n"))
    for other in (back, ForceNetwork.from_networkx(net.to_networkx())):
        np.testing.assert_array_equal(other.pos, net.pos)
        assert (other.axis, other.box_x, other.box_y) == (2, 4.0, 4.0)
        np.testing.assert_array_equal(other.force, net.force)
    read = read_gnet(write_gnet(net, tmp_path / "p"))
    assert read.dim == 3 and read.axis == 2 and (read.box_x, read.box_y) == (4.0, 4.0)
    np.testing.assert_array_equal(read.pos, net.pos)
    pd.testing.assert_frame_equal(gnet.node_forces(read), gnet.node_forces(net))
    assert set(pd.read_csv(tmp_path / "p" / "particles.csv").columns) >= {"x", "y", "z"}


# ---------------------------------------------------------------------- F and q_c
def test_simple_cubic_stack_F_constant_and_one_lower_contact():
    load = 2.0
    net = cubic_stack(load=load)
    df = gnet.node_forces(net)
    spheres = df[df.kind == 0]
    np.testing.assert_allclose(spheres.F, load, rtol=1e-14)
    np.testing.assert_allclose(spheres.q, 0.5)  # the one lower contact is vertical
    sh = lower_shares(net)
    sh = sh[sh.node < 36]
    assert (sh.groupby("node").size() == 1).all() and len(sh) == 36
    np.testing.assert_array_equal(sh.q_c, 1.0)
    assert {"x", "y", "z"} <= set(df.columns)
    # the scalar model on this contact graph: columns in series, the same force everywhere
    sm = scalar_model(net, min_contacts=1)
    Fs, _, _ = node_F_q(sm)
    np.testing.assert_allclose(Fs[:36], Fs[0], rtol=1e-12)


def test_bcc_layer_totals_and_chosen_shares_are_recovered():
    nx, ny, nz, load, w = 4, 3, 5, 1.0, 0.1
    net, layer, F_true, chosen = bcc_stack(nx, ny, nz, load, w)
    F, q, down = node_F_q(net)
    n = layer.size
    np.testing.assert_allclose(F[:n], F_true, rtol=1e-12)
    np.testing.assert_allclose(down[:n], F_true + w, rtol=1e-12)
    m = nx * ny
    totals = np.bincount(layer, weights=F[:n])
    np.testing.assert_allclose(totals, m * load + m * w * np.arange(nz), rtol=1e-12)
    assert F[n] == pytest.approx(m * load + m * w * nz, rel=1e-12)  # the bottom wall
    sh = lower_shares(net)
    sh = sh[sh.node < n]
    got = {(int(a), int(b)): v for a, b, v in zip(sh.node, sh.partner, sh.q_c)}
    assert got.keys() == chosen.keys()
    np.testing.assert_allclose([got[k] for k in chosen], list(chosen.values()), rtol=1e-12)
    np.testing.assert_allclose(sh.groupby("node").q_c.sum(), 1.0, rtol=1e-14)
    assert set(sh.groupby("node").n_lower.first()) == {1, 4}
    # x-split q of the paper is Σ_left q_c (+ ½ vertical): here the two partners at −x
    dx = net.branch()[sh.edge.to_numpy(), 0] * np.where(net.i[sh.edge] == sh.node, 1, -1)
    left = np.bincount(sh.node, weights=sh.q_c * np.where(dx < 0, 1.0, np.where(dx == 0, .5, 0)),
                       minlength=n)
    np.testing.assert_allclose(q[:n], left[:n], rtol=1e-12)


def test_q_c_reduces_to_the_paper_q_in_2d():
    """In 2D q = Σ_left q_c + ½ Σ_vertical q_c; with one left and one right lower contact
    their q_c are q and 1 − q (lattice and a real gnet MD packing)."""
    for net in (gnet.lattice.elastic(6, 8, dist="uniform-k", seed=2),
                read_packing("data/gnet/P1")):
        F, q, _ = node_F_q(net)
        sh = lower_shares(net)
        e = sh.edge.to_numpy()
        d = net.branch()[e, 0] * np.where(net.i[e] == sh.node.to_numpy(), 1, -1)
        w = np.where(d < 0, 1.0, np.where(d == 0, 0.5, 0.0))
        left = np.bincount(sh.node, weights=sh.q_c * w, minlength=net.n_nodes)
        has = np.isfinite(q)
        np.testing.assert_allclose(left[has], q[has], rtol=1e-12, atol=1e-15)
        two = sh[sh.n_lower == 2].assign(w=w[sh.n_lower.to_numpy() == 2])
        pairs = two.groupby("node").filter(lambda g: sorted(g.w) == [0.0, 1.0])
        assert len(pairs) > 10
        lq = pairs[pairs.w == 1.0].set_index("node").q_c
        rq = pairs[pairs.w == 0.0].set_index("node").q_c
        np.testing.assert_allclose(lq, q[lq.index], rtol=1e-12)
        np.testing.assert_allclose(rq, 1 - q[rq.index], rtol=1e-12, atol=1e-15)


# ---------------------------------------------------------------------- contacts, tables
def test_rattler_rule_uses_the_dimension():
    net, *_ = bcc_stack(nx=2, ny=2, nz=3)  # meta mu = 0
    assert rattler_rule(net)[0] == 4 and "d+1 = 4" in rattler_rule(net)[1]
    with pytest.raises(ValueError, match=r"frictionless: d\+1 = 4 force-bearing contacts, "
                       "frictional: 2"):  # no meta, no ft: friction unknown
        rattler_rule(net.replace(meta={}))
    assert rattler_rule(triangular_packing(3, 3), friction="no")[0] == 3
    assert rattler_rule(net, friction="yes")[0] == 2


def test_layer_spacing_in_3d_is_volume_over_square_layers():
    nx, ny, nz = 4, 3, 5
    net, *_ = bcc_stack(nx, ny, nz)
    gap = net.pos[-2, 2] - net.pos[-1, 2]
    assert layer_spacing(net) == pytest.approx(gap * 2 * nx * 2 * ny / (nx * ny * nz * 4))


def test_pair_correlation_3d_matches_brute_force():
    rng = np.random.default_rng(1)
    n, L = 300, np.array([12.0, 10.0])
    x, y = rng.uniform(0, L[0], n), rng.uniform(0, L[1], n)
    z = rng.choice(np.arange(6) * 1.7, n) + rng.uniform(-0.05, 0.05, n)
    v = rng.normal(size=n)
    tol, a, h, jmax = 0.10, 1.0, 1.7, 2
    got = pair_correlation(x, y, v, z=z, box_x=L[0], box_y=L[1], a_D=a, layer_spacing=h,
                           j_max=jmax, k_max=3, tol=tol)
    d = v - v.mean()
    s, c = np.zeros(jmax + 1), np.zeros(jmax + 1)
    for p in range(n):
        for r in range(p + 1, n):
            dx = (x[r] - x[p]) - L[0] * np.round((x[r] - x[p]) / L[0])
            dy = (y[r] - y[p]) - L[1] * np.round((y[r] - y[p]) / L[1])
            if abs(z[r] - z[p]) <= tol * a:
                lag = int(np.rint(np.hypot(dx, dy) / (2 * a)))
                if lag <= jmax:
                    s[lag] += d[p] * d[r]
                    c[lag] += 1
    s[0] += (d * d).sum()
    c[0] += n
    plane = got[got.k == 0].sort_values("j")
    np.testing.assert_array_equal(plane.pairs, c)
    np.testing.assert_allclose(plane.C, s / c / np.mean(d * d), rtol=1e-10)


def test_packing_tables_on_a_3d_packing():
    net, layer, F_true, _ = bcc_stack()
    t = packing_tables(net, scalar=ScalarOptions())
    part = t["particles"]
    assert {"x", "y", "z"} <= set(part.columns) and not part.rattler.any()
    np.testing.assert_allclose(part.F, F_true / F_true.mean(), rtol=1e-12)
    pk = t["packings"].iloc[0]
    assert pk.min_contacts == 4 and pk.N == layer.size
    # Z: 4 contacts below, 4 above (the top layer: the wall), bottom layer: the wall
    assert pk.Z == pytest.approx((2 * pk.N_C_discs + pk.N_C_walls) / pk.N)
    hq = t["histogram_qc"]
    assert hq["count"].sum() == len(lower_shares(net).query(f"node < {layer.size}"))
    assert {"histogram_qc_scalar", "correlation_F", "K1"} <= set(t)
    part_df = packing_particles(net, min_contacts=4)
    assert len(part_df) == layer.size


# ---------------------------------------------------------------------- 2D unchanged
#: Pinned in tests/reference/test_three_d/ (tests/conftest.py says the tolerance): node_forces
#: of data/gnet/P1, a lattice and the triangular reference packing, and the numeric tables of
#: packing_tables([P1, P10], scalar=ScalarOptions()), all as they were before d-dimensional
#: networks.
PINNED_2D_TABLES = ("K1", "correlation_F", "correlation_F_scalar", "correlation_q",
                    "correlation_q_scalar", "fits", "histogram_F", "histogram_F_scalar",
                    "histogram_q", "histogram_q_scalar", "packings", "particles")


def test_2d_results_as_before(pinned):
    p1 = read_packing("data/gnet/P1")
    for name, net in (("P1", p1), ("lat", gnet.lattice.elastic(8, 10, dist="uniform-k", seed=3)),
                      ("tri", triangular_packing(6, 5))):
        df = gnet.node_forces(net)
        assert list(df.columns[-5:]) == ["x", "y", "kind", "F", "q"]
        pinned(f"{name}_F_q", df[["F", "q"]])
    tables = packing_tables([p1, read_packing("data/gnet/P10")], scalar=ScalarOptions())
    assert set(PINNED_2D_TABLES) <= set(tables)
    for name in PINNED_2D_TABLES:
        pinned(name, tables[name].select_dtypes("number"))
    assert tables["packings"].rattler_rule.str.contains("d\\+1 = 3").all()


def test_pinned_lattice_forces_equal_a_dense_solve():
    """The pinned lattice F is the network's own, not one machine's rounding: the same 8 x 10
    lattice solved by a dense numpy solve of the Laplacian (top row at ly - 1, bottom at 0,
    no sparse factorization, no gnet solver) gives it to 1e-12 of F̄."""
    lx, ly = 8, 10
    net = gnet.lattice.elastic(lx, ly, dist="uniform-k", seed=3)
    L = (gnet.laplacian.incidence_matrix(net).T @ sp.diags(net.stiffness)
         @ gnet.laplacian.incidence_matrix(net)).toarray()
    fixed = gnet.lattice.fixed_nodes(lx, ly)
    free = np.setdiff1d(np.arange(net.n_nodes), fixed)
    y = np.zeros(net.n_nodes)
    y[fixed] = np.concatenate([np.full(lx, ly - 1.0), np.zeros(lx)])
    y[free] = np.linalg.solve(L[np.ix_(free, free)], -L[np.ix_(free, fixed)] @ y[fixed])
    f = net.stiffness * (y[net.i] - y[net.j])
    f *= lx / f[: 2 * lx].sum()  # F̄ = 1: the top row sends lx down
    np.testing.assert_allclose(f, net.force, rtol=0, atol=1e-12)
    ref = pd.read_csv("tests/reference/test_three_d/lat_F_q.csv", index_col=0)
    np.testing.assert_allclose(gnet.node_forces(net).F.to_numpy(), ref.F, rtol=0, atol=1e-12)


# ---------------------------------------------------------------------- bad input
def test_bad_dimension_and_axis_are_refused_with_the_fix():
    with pytest.raises(ValueError, match=r"pos: expected shape \(N, 2\) or \(N, 3\) \(discs in "
                       r"2D, spheres in 3D\), got \(5, 4\)"):
        ForceNetwork(pos=np.zeros((5, 4)), i=[0], j=[1])
    with pytest.raises(ValueError, match="pos: expected shape"):
        packing_network(np.zeros((3, 4)), np.ones(3), [0], [1], [1.0])
    with pytest.raises(ValueError, match=r"axis: 3 is out of range for a 3-dimensional "
                       r"network; expected 0..2"):
        ForceNetwork(pos=np.zeros((2, 3)), i=[0], j=[1], axis=3)
    with pytest.raises(ValueError, match=r"axis: 2 is out of range for a 2-dimensional"):
        ForceNetwork(pos=np.zeros((2, 2)), i=[0], j=[1], axis=2)
    with pytest.raises(ValueError, match="axis: expected the index of the compression axis"):
        ForceNetwork(pos=np.zeros((2, 3)), i=[0], j=[1], axis="z")
    with pytest.raises(ValueError, match="box_z: the network is 2-dimensional"):
        ForceNetwork(pos=np.zeros((2, 2)), i=[0], j=[1], box_z=3.0)
    with pytest.raises(ValueError, match="box_z: z is the compression axis, which cannot be "
                       "periodic"):
        ForceNetwork(pos=np.zeros((2, 3)), i=[0], j=[1], box_z=3.0)
    with pytest.raises(ValueError, match="box_y: y is the axis of a 2D packing"):
        pair_correlation([0.0, 1.0], [0.0, 0.0], [1.0, 2.0], box_y=3.0, a_D=1, layer_spacing=1)


def test_bad_3d_files_are_refused(tmp_path):
    net, *_ = bcc_stack(nx=2, ny=2, nz=3)
    folder = write_gnet(net, tmp_path / "p")
    with pytest.raises(ValueError, match="the compression axis of a 3D gnet packing is z"):
        read_gnet(folder, down="+y")
    meta = (folder / "meta.json").read_text().replace('"dim": 3', '"dim": 2')
    (folder / "meta.json").write_text(meta)
    with pytest.raises(gnet.io.FileFormatError, match=r"dim is 2, but particles.csv has z"):
        read_gnet(folder)
    two = write_gnet(read_packing("data/gnet/P1"), tmp_path / "two")
    with pytest.raises(ValueError, match="'\\+z'/'-z' name the axis of a 3D packing"):
        read_gnet(two, down="+z")


# ---------------------------------------------------------------------- real LAMMPS 3D
def test_real_lammps_3d_packing():
    """504 spheres settled by LAMMPS on a floor of 64 frozen type-2 spheres (data/README.md):
    read as 3D, z down, periodic in x and y, the floor a plane; the tables of the paper."""
    import json

    folder = "data/lammps_real/spheres_3d"
    info = json.loads(open(f"{folder}/lammps.json").read())
    net = read_packing(folder, "lammps", wall_types=[2], columns="i,j,fn,dx,dy,dz,dist")
    assert net.dim == 3 and net.axis == 2 and (net.box_x, net.box_y) == (8.0, 8.0)
    assert net.meta["dimension"] == 3 and net.n_nodes - 2 == info["grains"] == 504
    bottom = int(np.flatnonzero(net.kind == 4)[0])
    floor = net.force[(net.i == bottom) | (net.j == bottom)].sum()
    # the vertical part of the normal forces on the floor: LAMMPS's Σ fz over the floor
    # also has the friction of the inclined grain–floor contacts, which pair/local force
    # (the normal force) leaves out: 263.45 of 275.72 (-4.4 %)
    assert -info["floor_fz_sum"] == pytest.approx(info["weight"], rel=1e-5)
    assert 0.93 * info["weight"] < floor < info["weight"]
    F, _, down = node_F_q(net)
    assert F[bottom] == pytest.approx(floor, rel=1e-12)
    sh = lower_shares(net)
    np.testing.assert_allclose(sh.groupby("node").q_c.sum(), 1.0, rtol=1e-12)
    # normal forces only: friction unknown; the free-surface frictionless rule (d = 3)
    # given, as the mechanics and the counts below were checked with it
    t = packing_tables(net, rattlers=RattlerOptions(min_contacts=3))
    pk = t["packings"].iloc[0]
    assert pk.min_contacts == 3 and pk.friction == "unknown"
    assert pk.N_C == 1274 and pk.N_C_walls == 105 and pk.rattlers == 0
    assert t["histogram_qc"]["count"].sum() == len(sh[sh.node < 504])
    # fix wall/gran columns are read in 3D too; this dump has none, and the error says so
    with pytest.raises(ValueError, match=r"wall_columns: fz='f_floor\[4\]' is not an ATOMS "
                       r"column \(fix outputs in the file: none\)"):
        read_packing(folder, "lammps", wall_columns="f_floor", columns="i,j,fn,dx,dy,dz,dist")


# ---------------------------------------------------------------------- MercuryDPM 3D
def _mercury_3d(tmp_path):
    """Two two-sphere columns on a floor (MercuryDPM wall 0, index −1), z up, box 2.4 ×
    2.4 periodic in x and y; the upper sphere of one column sits across the x boundary
    (offset 0.1), of the other across the y boundary (offset −0.2). Weight 1 per sphere:
    each inclined contact carries vertical load 1, each floor contact 2. Written in
    MercuryDPM's 3D layout (XBalls format 14 .data, 16-column .fstat)."""
    L, r, gap = 2.4, 0.5, 0.999
    z0 = r - 0.0005
    up = {1: (0.1, 0.0), 3: (0.0, -0.2)}
    low = {0: (0.05, 1.2), 2: (1.2, 0.1)}
    pos = {0: (*low[0], z0), 2: (*low[2], z0)}
    for u, b in ((1, 0), (3, 2)):
        dx, dy = up[u]
        x, y = (low[b][0] + dx) % L, (low[b][1] + dy) % L
        pos[u] = (x, y, z0 + float(np.sqrt(gap ** 2 - dx ** 2 - dy ** 2)))
    data = [f"4 0.5 0 0 0 {L} {L} 5\n"] + [
        f"{pos[k][0]!r} {pos[k][1]!r} {pos[k][2]!r} 0 0 0 {r} 0 0 0 0 0 0 0\n" for k in range(4)]
    rows = []
    for u, b in ((1, 0), (3, 2)):
        dx, dy = up[u]
        dz = pos[u][2] - pos[b][2]
        fn = 1.0 / (dz / gap)  # vertical component 1
        for p, q in ((u, b), (b, u)):
            rows.append(f"0.5 {p} {q} 0 0 0 {1 - gap:.6g} 0 {fn!r} 0 0 0 1 0 0 0\n")
    for b in (0, 2):
        rows.append(f"0.5 {b} -1 {pos[b][0]!r} {pos[b][1]!r} 0 {r - z0:.6g} 0 2 0 0 0 1 0 0 0\n")
    (tmp_path / "run.data").write_text("".join(data))
    (tmp_path / "run.fstat").write_text(f"# 0.5 1\n# 0 0 0 {L} {L} 5\n# 0.5 0.5 0 0 0 0\n"
                                        + "".join(rows))
    return tmp_path / "run.data"


def test_mercury_3d_files(tmp_path):
    path = _mercury_3d(tmp_path)
    net = read_packing(path, "mercury", periodic_x=True, periodic_y=True)
    assert net.dim == 3 and net.axis == 2 and (net.box_x, net.box_y) == (2.4, 2.4)
    assert net.meta["dimension"] == 3 and net.meta["down"] == "-z"
    F, q, down = node_F_q(net)
    np.testing.assert_allclose(F[:4], [1, 0, 1, 0], atol=1e-12)  # ids 0..3: lower, upper
    np.testing.assert_allclose(down[:4], [2, 1, 2, 1], rtol=1e-12)
    assert F[4] == pytest.approx(4.0)  # the floor
    sh = lower_shares(net)
    np.testing.assert_array_equal(sh[sh.node < 4].q_c, 1.0)
    d = net.branch()
    e = int(np.flatnonzero((net.i == 1) | (net.j == 1))[0])
    np.testing.assert_allclose(np.abs(d[e, :2]), [0.1, 0.0], atol=1e-12)  # across x
    e = int(np.flatnonzero((net.i == 3) | (net.j == 3))[0])
    np.testing.assert_allclose(np.abs(d[e, :2]), [0.0, 0.2], atol=1e-12)  # across y
    with pytest.raises(gnet.io.FileFormatError, match="apart in y, about the box width 2.4.*"
                       "periodic_y=True"):
        read_packing(path, "mercury", periodic_x=True)
    with pytest.raises(ValueError, match="periodic_y: y is the compression axis"):
        read_packing(path, "mercury", periodic_x=True, periodic_y=True, down="-y")


def test_love_weber_stress_of_the_cubic_stack_is_the_wall_force_over_the_wall_area():
    """mechanics in 3D: the packing volume is L_x L_y × wall gap and the wall stress the
    wall force over L_x L_y, so a balanced stack gives σ_zz = F_wall / (L_x L_y)."""
    from gnet.analysis.mechanics import packing_stress

    net = cubic_stack(nx=3, ny=3, nz=4, load=2.0)
    row = packing_stress(net).iloc[0]
    assert row.volume == pytest.approx(36.0 * (net.pos[-2, 2] - net.pos[-1, 2]), rel=1e-15)
    assert row.wall_stress == pytest.approx(9 * 2.0 / 36.0, rel=1e-14)
    assert row.s_zz == pytest.approx(row.wall_stress, rel=1e-12)

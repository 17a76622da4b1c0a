"""Love–Weber stress, fabric and force chains (gnet.analysis.mechanics): exact values on
hand-built networks, the static-equilibrium identity σ̄_yy = F_wall / L on a balanced MD
packing, invariance under rotation, and bad input."""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from gnet import ForceNetwork
from gnet.analysis import mechanics
from gnet.io import read_packing

DATA = Path(__file__).resolve().parents[1] / "data"


def _net(pos, edges, force, radius):
    e = np.asarray(edges)
    return ForceNetwork(pos=np.asarray(pos, float), i=e[:, 0], j=e[:, 1],
                        stiffness=np.ones(len(e)), force=np.asarray(force, float),
                        radius=np.asarray(radius, float))


def test_two_discs_by_hand():
    """Two unit discs touching along y with force f: each carries σ = f·1·n⊗n / V, with
    n = (0, 1) and V = π (particle volume); the contact point is on the radical line."""
    f = 2.5
    net = _net([[0, 0], [0, 2]], [[0, 1]], [f], [1, 1])
    st = mechanics.stress(net, volume="particle")
    np.testing.assert_allclose(st["s_yy"], [f / np.pi] * 2, rtol=1e-14)
    np.testing.assert_allclose(st[["s_xx", "s_xy"]], 0, atol=1e-15)
    np.testing.assert_allclose(st["pressure"], f / (2 * np.pi), rtol=1e-14)
    np.testing.assert_allclose(st["n1_y"], 1.0)
    # overlapping unequal discs: ℓ_i = (d² + a_i² − a_j²)/(2d), ℓ_j = d − ℓ_i
    net = _net([[0, 0], [0, 2.5]], [[0, 1]], [f], [1.0, 2.0])
    st = mechanics.stress(net, volume="particle")
    li = (2.5 ** 2 + 1 - 4) / 5
    np.testing.assert_allclose(st["s_yy"], [f * li / np.pi, f * (2.5 - li) / (4 * np.pi)])


@pytest.fixture(scope="module")
def packing():
    return read_packing(DATA / "gnet" / "P1")


def test_average_stress_equals_the_wall_stress_in_equilibrium(packing):
    """A quenched gnet packing (every disc and wall balanced to 1e-6 of the mean contact
    force): σ̄_yy = F_wall / L, and Σ V_i σ_i / V = σ̄ for either choice of V_i."""
    ps = mechanics.packing_stress(packing).iloc[0]
    assert ps["wall_imbalance"] < 1e-4
    assert abs(ps["s_yy"] - ps["wall_stress"]) < 1e-4 * ps["wall_stress"]
    # the MD run imposed the wall force Π L: the average stress along y is that Π
    assert ps["s_yy"] == pytest.approx(packing.meta["pressure"], rel=1e-6)
    assert ps["s_xx"] > 0 and ps["pressure"] > 0  # compressive positive
    for volume in ("packing", "particle"):
        st = mechanics.stress(packing, volume=volume)
        avg = (st["s_yy"] * st["volume"]).sum() / ps["volume"]
        assert avg == pytest.approx(ps["s_yy"], rel=1e-12)
    # "particle" volumes overstate the stress by 1/φ
    sp, sv = (mechanics.stress(packing, volume=v) for v in ("packing", "particle"))
    phi = sv["volume"].sum() / ps["volume"]
    np.testing.assert_allclose(sv["s_yy"] * phi, sp["s_yy"], rtol=1e-12)


def test_fabric_of_isotropic_and_aligned_normals():
    rng = np.random.default_rng(0)
    m = 20000
    theta = rng.uniform(0, 2 * np.pi, m)
    pos = np.zeros((2 * m, 2))
    pos[1::2] = np.column_stack([np.cos(theta), np.sin(theta)]) * 2
    pos[1::2] += np.arange(m)[:, None] * 10.0  # pairs far apart
    pos[0::2] = np.arange(m)[:, None] * 10.0
    edges = np.column_stack([np.arange(0, 2 * m, 2), np.arange(1, 2 * m, 2)])
    net = _net(pos, edges, np.ones(m), np.ones(2 * m))
    fb = mechanics.fabric(net).iloc[0]
    assert fb["R_xx"] + fb["R_yy"] == pytest.approx(1.0, abs=1e-12)
    assert fb["anisotropy"] < 5 / np.sqrt(m)  # sampling noise only
    vertical = _net([[0, 0], [0, 2], [5, 0], [5, 2]], [[0, 1], [2, 3]], [1, 1], [1, 1, 1, 1])
    fv = mechanics.fabric(vertical).iloc[0]
    assert fv["anisotropy"] == pytest.approx(2.0) and fv["m_y"] == pytest.approx(1.0)


def _chain_network(rotate=0.0):
    """A square grid of unit discs (spacing 2) with weak contacts (force 1) and one
    vertical column carrying 10: the column is the only chain."""
    nx, ny = 7, 7
    X, Y = np.meshgrid(np.arange(nx) * 2.0, np.arange(ny) * 2.0, indexing="ij")
    pos = np.column_stack([X.ravel(), Y.ravel()])
    idx = np.arange(nx * ny).reshape(nx, ny)
    edges = [(idx[a, b], idx[a + 1, b]) for a in range(nx - 1) for b in range(ny)]
    edges += [(idx[a, b], idx[a, b + 1]) for a in range(nx) for b in range(ny - 1)]
    force = np.array([10.0 if (i in idx[3] and j in idx[3]) else 1.0 for i, j in edges])
    c, s = np.cos(rotate), np.sin(rotate)
    pos = pos @ np.array([[c, s], [-s, c]])
    return _net(pos, edges, force, np.ones(len(pos))), set(idx[3].tolist())


def test_force_chains_find_a_hand_drawn_chain_and_are_rotation_invariant():
    net, column = _chain_network()
    chain, chains = mechanics.force_chains(net)
    assert len(chains) == 1 and chains["length"].iloc[0] == len(column)
    assert set(chain.index[chain == 0]) == column
    assert 0 < chains.attrs["load_fraction"] < 1
    rot, _ = _chain_network(rotate=0.7)
    chain_r, chains_r = mechanics.force_chains(rot)
    assert chain_r.equals(chain)
    np.testing.assert_allclose(chains_r["load"], chains["load"], rtol=1e-10)


def test_bad_input():
    net = _net([[0, 0], [0, 2]], [[0, 1]], [1.0], [1, 1])
    with pytest.raises(ValueError, match="volume: 'packing' needs the packing volume"):
        mechanics.stress(net, volume="packing")
    with pytest.raises(ValueError, match="packing_volume: this network has no periodic"):
        mechanics.packing_stress(net)
    with pytest.raises(ValueError, match=r"angle: expected degrees in \(0, 90\)"):
        mechanics.force_chains(net, angle=95)
    with pytest.raises(ValueError, match="min_length: expected an integer >= 2"):
        mechanics.force_chains(net, min_length=1)
    with pytest.raises(ValueError, match="volume: expected 'auto'"):
        mechanics.stress(net, volume="voronoi")
    bare = ForceNetwork(pos=np.array([[0.0, 0], [0, 2]]), i=np.array([0]), j=np.array([1]))
    with pytest.raises(ValueError, match="no radii"):
        mechanics.stress(bare)


def test_packing_tables_with_mechanics(packing):
    """packing_tables(mechanics=MechanicsOptions()): the columns agree with the mechanics
    functions, the chains table with the per-particle chain ids, and σ̄_yy with the wall
    stress."""
    from gnet.analysis.packing import MechanicsOptions, packing_tables

    t = packing_tables([packing], mechanics=MechanicsOptions(), labels=["P1"])
    row = t["packings"].iloc[0]
    assert abs(row["stress_yy"] - row["wall_stress"]) < 1e-4 * row["wall_stress"]
    assert 0 < row["fabric_anisotropy"] < 1 and row["chains"] == len(t["chains"])
    parts = t["particles"]
    st = mechanics.stress(packing).set_index("node")
    np.testing.assert_array_equal(parts.set_index("node")["s_yy"], st.loc[parts["node"], "s_yy"])
    in_chain = parts[parts["chain"] >= 0]
    assert (t["chains"]["length"] >= 3).all()
    assert in_chain.groupby("chain").size().to_dict() == dict(zip(t["chains"]["chain"],
                                                                 t["chains"]["length"]))
    assert row["chain_fraction"] * len(parts) == pytest.approx(len(in_chain))


@pytest.mark.parametrize("ft", [False, True])
def test_shared_geometry_and_moments_give_the_same_results_bit_for_bit(packing, ft):
    """packing_tables computes the contacts and the moments once and passes them to the
    four functions: each result is then exactly what the function computes alone."""
    net = packing
    if ft:  # a tangential force on every contact, perpendicular to its normal
        n = mechanics.contacts(net).normal
        net = net.replace(ft=0.1 * net.force[:, None] * np.column_stack([-n[:, 1], n[:, 0]]))
    geo = mechanics.contacts(net)
    W = mechanics.moments(net, geo)
    np.testing.assert_array_equal(W, mechanics.moments(net))
    st = mechanics.stress(net, moments=W)
    pd.testing.assert_frame_equal(st, mechanics.stress(net), check_exact=True)
    pd.testing.assert_frame_equal(mechanics.packing_stress(net, moments=W),
                                  mechanics.packing_stress(net), check_exact=True)
    pd.testing.assert_frame_equal(mechanics.fabric(net, geometry=geo), mechanics.fabric(net),
                                  check_exact=True)
    shared = mechanics.force_chains(net, particle_stress=st, geometry=geo)
    alone = mechanics.force_chains(net)
    pd.testing.assert_series_equal(shared[0], alone[0])
    pd.testing.assert_frame_equal(shared[1], alone[1], check_exact=True)
    # the sum of the particles' moments over V is the packing average
    V = mechanics.packing_stress(net)["volume"].iloc[0]
    sig = W[~geo.wall].sum(axis=0) / V
    assert mechanics.packing_stress(net)["s_xx"].iloc[0] == sig[0, 0]


def test_moments_or_geometry_of_another_network_are_refused(packing):
    other = _net([[0, 0], [0, 2]], [[0, 1]], [1.0], [1, 1])
    with pytest.raises(ValueError, match=r"moments: expected gnet.analysis.mechanics.moments"
                       r"\(net\), an array of shape \(258, 2, 2\) for this network, got "
                       r"\(2, 2, 2\)"):
        mechanics.stress(packing, moments=mechanics.moments(other))
    with pytest.raises(ValueError, match=r"moments: expected .* got list"):
        mechanics.packing_stress(packing, moments=[[0.0]])
    with pytest.raises(ValueError, match=r"geometry: expected gnet.analysis.mechanics"
                       r".contacts\(net\) of this network \(\d+ edges, 258 nodes, d = 2\)"):
        mechanics.fabric(packing, geometry=mechanics.contacts(other))
    with pytest.raises(ValueError, match="geometry: expected"):
        mechanics.force_chains(packing, geometry="contacts")


# ---------------------------------------------------------------- against LAMMPS's virial
GRANULAR = {"granular_floor_2d": 2, "granular_pile_3d": 3}


def _lammps_case(case):
    """The packing's flat and particle views and LAMMPS's own numbers (lammps.json)."""
    import json

    folder = DATA / "lammps_real" / case
    ref = json.loads((folder / "lammps.json").read_text())
    flat = read_packing(folder, wall_types=[2])
    view = read_packing(folder, wall_types=[2], walls="particles")
    return flat, view, ref


@pytest.mark.parametrize("case", sorted(GRANULAR))
def test_mean_stress_times_volume_is_lammps_virial_in_every_component(case):
    """pair_style granular with friction on a floor of particles: σ̄ V of the particle
    view equals −Σ stress/atom over all atoms (LAMMPS's compute reduce, printed with 15
    digits) in every component; gnet's axis points down, so a component with one axis
    index changes sign."""
    _, view, ref = _lammps_case(case)
    assert view.dim == GRANULAR[case] and view.ft is not None
    ps = mechanics.packing_stress(view).iloc[0]
    axis = "xyz"[view.axis]
    for value, comp in zip(ref["stress_atom_sum"], ref["stress_atom_sum_order"].split()):
        if view.dim == 2 and "z" in comp:
            assert value == 0.0
            continue
        sign = -1.0 if comp.count(axis) == 1 else 1.0
        assert sign * ps[f"s_{comp}"] * ps["volume"] == pytest.approx(-value, rel=1e-6), comp
    assert ps["volume_from"] == "box"
    box = np.asarray(ref["box"], float).reshape(-1, 2)[: view.dim]
    assert ps["volume"] == pytest.approx(np.prod(box[:, 1] - box[:, 0]), rel=1e-15)


@pytest.mark.parametrize("case", sorted(GRANULAR))
def test_floor_force_is_lammps_floor_sum_in_both_views(case):
    """The force on the floor (floor particles: the axis part of the whole force on them)
    equals LAMMPS's compute reduce sum over the floor particles, in the particle view and
    in the flat view that F and q use; a free surface has no lid stress."""
    flat, view, ref = _lammps_case(case)
    floor = -ref["floor_fy_sum" if view.dim == 2 else "floor_fz_sum"]
    for net in (flat, view):
        ps = mechanics.packing_stress(net).iloc[0]
        assert ps["wall_stress_floor"] * ps["wall_area"] == pytest.approx(floor, rel=1e-8)
        assert np.isnan(ps["wall_stress_lid"])
        assert ps["wall_stress"] == ps["wall_stress_floor"]


def test_flat_view_loses_the_floor_contacts_horizontal_parts():
    """What the particle view fixes: seen as a flat wall, the floor contacts keep only
    the vertical part of their branch vectors and forces, and σ̄_xx is several % low
    while σ̄ along the axis is unchanged."""
    flat, view, _ = _lammps_case("granular_floor_2d")
    V = 252.0
    f, v = (mechanics.packing_stress(n, packing_volume=V).iloc[0] for n in (flat, view))
    assert f["s_yy"] == pytest.approx(v["s_yy"], rel=1e-9)
    assert f["s_xx"] < 0.97 * v["s_xx"]


def test_wall_particles_are_no_particles_of_the_stress_tables():
    """Per-particle stress rows, fabric and chains cover the grains only; the wall
    particles are nodes of kind WALL_PARTICLE with their own radii."""
    from gnet.network import NodeKind

    flat, view, ref = _lammps_case("granular_floor_2d")
    wp = np.flatnonzero(view.kind == NodeKind.WALL_PARTICLE)
    assert wp.size == ref["floor_particles"]
    assert np.allclose(view.radius[wp], 0.5)
    st = mechanics.stress(view)
    assert len(st) == ref["grains"] and not np.isin(st["node"], wp).any()
    fb = mechanics.fabric(view).iloc[0]
    touching = np.isin(view.i, wp) | np.isin(view.j, wp)
    assert fb["n_contacts"] == int((~touching).sum())


def test_mercury_fixed_particles_are_kept_by_the_mechanics_view():
    """MercuryDPM's rough base (fixed particles, --fixed-as-wall): the flat view collapses
    it into the floor, the mechanics view keeps its particles (WALL_PARTICLE); the axis
    stress and the floor force are the same in both, the floor force is the weight, and
    the particles of the stress tables are the same."""
    from gnet.network import NodeKind

    rough = DATA / "mercury_real" / "rough"
    flat = read_packing(rough, fixed_as_wall=True)
    view = read_packing(rough, fixed_as_wall=True, walls="particles")
    held = view.kind == NodeKind.WALL_PARTICLE
    assert held.sum() == flat.meta["fixed_particles"] > 0
    V = mechanics.stress_volume(flat)[0]
    f, v = (mechanics.packing_stress(n, packing_volume=V).iloc[0] for n in (flat, view))
    assert f["s_yy"] == pytest.approx(v["s_yy"], rel=1e-6)
    assert f["wall_stress_floor"] == pytest.approx(v["wall_stress_floor"], rel=1e-9)
    assert set(view.id[mechanics.stress(view)["node"]]) == set(flat.id[mechanics.stress(flat)
                                                                      ["node"]])
    with pytest.raises(ValueError, match="walls: expected 'flat' or 'particles'"):
        read_packing(rough, walls="curved")

"""The numba force and neighbour kernels against their numpy references."""

import numpy as np
import pytest

from gnet.md import MDParams, Simulation, State
from gnet.md.forces import compute_forces, forces_reference
from gnet.md.neighbors import build_pairs, pairs_reference


def random_state(n, box, rng):
    """n discs on a jittered grid of spacing ~1.9 (overlaps up to ~0.3 a_D), touching
    both walls, with random velocities and spins."""
    cols = max(2, int(box / 1.9))
    rows = -(-n // cols)
    k = np.arange(n)
    pos = np.column_stack([(k % cols + 0.5 * (k // cols % 2)) * box / cols,
                           0.95 + 1.9 * (k // cols)]) + rng.uniform(-0.1, 0.1, (n, 2))
    return State(pos=pos, vel=rng.normal(0, 0.05, (n, 2)), theta=np.zeros(n),
                 omega=rng.normal(0, 0.05, n), radius=rng.normal(1, 0.1, n),
                 wall_y=[0.1, 1.9 * (rows - 1) + 1.8], wall_v=rng.normal(0, 0.02, 2), box_x=box)


@pytest.mark.parametrize("n, box", [(40, 11.0), (12, 4.5), (60, 30.0)])
def test_cell_list_finds_exactly_the_brute_force_pairs(n, box):
    st = random_state(n, box, np.random.default_rng(n))
    for skin in (0.0, 0.4):
        pi, pj = build_pairs(st.pos, st.radius, st.box_x, skin)
        ri, rj = pairs_reference(st.pos, st.radius, st.box_x, skin)
        assert sorted(zip(pi, pj)) == sorted(zip(ri, rj))
        assert np.all(pi < pj)


@pytest.mark.parametrize("law", ["linear", "hertz"])
@pytest.mark.parametrize("box", [10.0, 3.9])
def test_numba_forces_equal_the_numpy_reference(law, box):
    st = random_state(45 if box > 5 else 12, box, np.random.default_rng(7))
    p = MDParams(law=law, mu=0.3, friction_rate=50.0)  # both friction regimes occur
    sim = Simulation(st, p, pressure=1e-3)
    assert sim.n_contacts > 5
    kw = dict(law=law, k_dd=0.5, k_dw=0.5, mu=p.mu, g_t=p.damping_trans, g_a=p.damping_ang,
              g_f=p.friction_rate, D=p.hertz_D, wall_mass=p.wall_mass)
    f, t, w = forces_reference(st.pos, st.vel, st.omega, st.radius, st.wall_y, st.wall_v,
                               st.box_x, **kw)
    np.testing.assert_allclose(sim.force, f, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(sim.torque, t, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(sim.wall_force, w, rtol=1e-12, atol=1e-15)
    assert np.any(w != 0)  # walls touched
    # Newton's third law in y (walls included); x is taken by the walls' guides
    scale = np.abs(sim.force).sum()
    assert sim.force[:, 1].sum() + sim.wall_force.sum() == pytest.approx(0.0, abs=1e-13 * scale)


def test_recorded_contacts_match_the_forces():
    st = random_state(30, 9.0, np.random.default_rng(3))
    sim = Simulation(st, MDParams(), pressure=1e-3)
    c = sim.contacts()
    assert len(c["i"]) == sim.n_contacts
    assert c["fn"].sum() == pytest.approx(sim.total_fn)
    np.testing.assert_allclose(c["fn"], 0.5 * c["overlap"])  # linear K_ij = K/2
    assert set(np.unique(c["j"][c["j"] < 0])) <= {-1, -2}
    # branch vectors: discs at distance a_i + a_j − overlap; walls vertical
    disc = c["j"] >= 0
    dist = np.hypot(c["dx"][disc], c["dy"][disc])
    np.testing.assert_allclose(dist, st.radius[c["i"][disc]] + st.radius[c["j"][disc]]
                               - c["overlap"][disc])
    assert np.all(c["dx"][~disc] == 0)


def test_numba_forces_reject_nothing_silently_with_record_sizes():
    st = random_state(10, 6.0, np.random.default_rng(1))
    pi, pj = build_pairs(st.pos, st.radius, st.box_x, 0.4)
    f, t, w = np.zeros((10, 2)), np.zeros(10), np.zeros(2)
    e = np.zeros(0, np.int64)
    nc, worst, total = compute_forces(st.pos, st.vel, st.omega, st.radius, st.wall_y,
                                      st.wall_v, st.box_x, pi, pj, 0, 0.5, 0.5, 0.2, 1.0, 4.1,
                                      1.0, 0.05, 1.0, f, t, w, False, e, e, np.zeros(0),
                                      np.zeros(0), np.zeros(0))
    # brute force: every overlapping disc pair (minimum image) and disc-wall overlap
    i, j = np.triu_indices(10, k=1)
    d = st.pos[i] - st.pos[j]
    d[:, 0] -= st.box_x * np.round(d[:, 0] / st.box_x)
    ov = st.radius[i] + st.radius[j] - np.hypot(d[:, 0], d[:, 1])
    ov_top = st.radius - (st.pos[:, 1] - st.wall_y[0])
    ov_bottom = st.radius - (st.wall_y[1] - st.pos[:, 1])
    assert nc == (ov > 0).sum() + (ov_top > 0).sum() + (ov_bottom > 0).sum()
    # linear law: Σ𝓕 = K_dd Σ δ (discs) + K_dw Σ δ (walls), K = 0.5 for both here
    expected = 0.5 * (ov[ov > 0].sum() + ov_top[ov_top > 0].sum() + ov_bottom[ov_bottom > 0].sum())
    assert total == pytest.approx(expected, rel=1e-12)
    rel = np.r_[ov[ov > 0] / np.minimum(st.radius[i], st.radius[j])[ov > 0],
                ov_top[ov_top > 0] / st.radius[ov_top > 0],
                ov_bottom[ov_bottom > 0] / st.radius[ov_bottom > 0]]
    assert worst == pytest.approx(rel.max(), rel=1e-12)

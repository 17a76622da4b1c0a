"""Physics of the MD contact model: collisions, damping, friction, force laws."""

import math

import numpy as np
import pytest

from gnet.md import MDParams, Simulation, State, hertz_D
from gnet.md.contact import DELTA_R0
from gnet.md.integrate import kinetic_energy

FREE = dict(damping_trans=0.0, damping_ang=0.0, mu=0.0, wall_damping=0.0)


def two_discs(x, v, radius=(1.0, 1.0), y=(0.0, 0.0), omega=(0.0, 0.0), box=200.0):
    pos = np.column_stack([x, y])
    return State(pos=pos, vel=np.asarray(v, float), theta=np.zeros(2), omega=omega,
                 radius=radius, wall_y=[-50.0, 50.0], wall_v=[0.0, 0.0], box_x=box)


def energy(sim):
    """Kinetic + elastic energy of the discs of a Simulation (walls far away)."""
    c = sim.contacts()
    disc = c["j"] >= 0
    if sim.params.law == "hertz":
        a = sim.radius
        el = 0.4 * c["overlap"][disc] ** 2.5 / (
            sim.params.hertz_D * np.sqrt(1 / a[c["i"][disc]] + 1 / a[c["j"][disc]]))
    else:
        el = 0.5 * 0.5 * c["overlap"][disc] ** 2
    return kinetic_energy(sim.vel, sim.omega, sim.radius) + el.sum()


@pytest.mark.parametrize("law", ["linear", "hertz"])
def test_head_on_collision_without_damping_conserves_momentum_and_energy(law):
    v0 = 0.05 if law == "linear" else 0.2
    st = two_discs([10.0, 13.0], [[v0, 0.0], [-v0, 0.0]], radius=(1.0, 1.0))
    sim = Simulation(st, MDParams(law=law, **FREE), pressure=0.0)
    e0 = energy(sim)
    peak = 0.0
    for _ in range(100):
        sim.run(10)
        peak = max(peak, sim.worst)
        np.testing.assert_allclose(sim.vel.sum(axis=0), [0.0, 0.0], atol=1e-15)
    assert peak > 0  # they did collide
    assert sim.n_contacts == 0  # and separated
    # elastic: equal masses exchange velocities; energy back to its start value
    np.testing.assert_allclose(sim.vel, [[-v0, 0.0], [v0, 0.0]], rtol=2e-3)
    assert energy(sim) == pytest.approx(e0, rel=1e-3)


def test_energy_is_conserved_during_contact_too():
    st = two_discs([10.0, 12.0], [[0.05, 0.0], [-0.05, 0.0]])
    sim = Simulation(st, MDParams(**FREE), pressure=0.0)
    e0 = energy(sim)
    drift = []
    for _ in range(40):
        sim.run(2)
        drift.append(energy(sim) / e0 - 1)
    assert max(abs(d) for d in drift) < 1e-3


def test_damped_oblique_collision_conserves_momentum_and_dissipates():
    st = two_discs([10.0, 12.5], [[0.1, 0.02], [-0.05, -0.03]], radius=(1.1, 0.9),
                   y=(0.0, 0.6), omega=(0.3, -0.1))
    sim = Simulation(st, MDParams(), pressure=0.0)  # paper damping + friction
    p0 = st.vel.sum(axis=0)
    e0 = energy(sim)
    for _ in range(60):
        sim.run(10)
        np.testing.assert_allclose(sim.vel.sum(axis=0), p0, rtol=0, atol=1e-14)
    assert energy(sim) < 0.9 * e0


def test_angular_damping_conserves_pair_spin():
    """Discs spinning in contact (no slip term: mu=0): I1 w1 + I2 w2 is conserved."""
    st = two_discs([10.0, 11.99], [[0, 0], [0, 0]], omega=(0.2, -0.1), radius=(1.0, 1.0))
    sim = Simulation(st, MDParams(mu=0.0, damping_trans=0.0), pressure=0.0)
    sim.run(20)
    I = 0.5 * sim.radius**2
    assert (I * sim.omega).sum() == pytest.approx((I * st.omega).sum(), abs=1e-15)
    assert abs(sim.omega[0] - sim.omega[1]) < 0.3 * 0.3


def disc_on_bottom_wall(vx=0.0, omega=0.0, overlap=1e-3):
    return State(pos=[[5.0, 10.0 - 1.0 + overlap]], vel=[[vx, 0.0]], theta=[0.0],
                 omega=[omega], radius=[1.0], wall_y=[0.0, 10.0], wall_v=[0.0, 0.0],
                 box_x=10.0)


def test_friction_vanishes_at_rest():
    sim = Simulation(disc_on_bottom_wall(), MDParams(), pressure=0.0)
    assert sim.force[0, 0] == 0.0 and sim.torque[0] == 0.0
    assert sim.force[0, 1] == pytest.approx(-0.5 * 1e-3)  # pushed up (−y) by K/2 |δr|


def test_rolling_without_slipping_feels_no_friction_and_sliding_does():
    # bottom wall: slip s = v_x − a ω; rolling means v_x = a ω
    p = MDParams(damping_trans=0.0, damping_ang=0.0)
    roll = Simulation(disc_on_bottom_wall(vx=0.01, omega=0.01), p, pressure=0.0)
    assert roll.force[0, 0] == 0.0 and roll.torque[0] == 0.0
    slide = Simulation(disc_on_bottom_wall(vx=0.01, omega=0.0), p, pressure=0.0)
    fn = 0.5e-3
    assert slide.force[0, 0] == pytest.approx(-0.2 * fn)  # μ𝓕 against the slip
    assert slide.torque[0] == pytest.approx(-0.2 * fn * 1.0 * -1)  # spins it up to roll


def test_slow_slip_friction_is_capped_viscously():
    p = MDParams(damping_trans=0.0, damping_ang=0.0, friction_rate=1.0)
    sim = Simulation(disc_on_bottom_wall(vx=1e-6), p, pressure=0.0)
    m = p.wall_mass / (1 + p.wall_mass)
    assert sim.force[0, 0] == pytest.approx(-1.0 * m * 1e-6)


def test_linear_and_hertz_give_the_paper_force_at_a_known_overlap():
    ov = 2 * DELTA_R0  # two mean discs at the reference deformation
    st = two_discs([10.0, 12.0 - ov], [[0, 0], [0, 0]])
    lin = Simulation(st, MDParams(law="linear", K=1.0), pressure=0.0)
    assert lin.force[0, 0] == pytest.approx(-0.5 * ov, rel=1e-9)  # K_ij = (1/K+1/K)^-1
    lin2 = Simulation(st, MDParams(law="linear", K=3.0), pressure=0.0)
    assert lin2.force[0, 0] == pytest.approx(-1.5 * ov, rel=1e-9)
    hz = Simulation(st, MDParams(law="hertz"), pressure=0.0)
    D = hertz_D()
    assert D == pytest.approx(0.05)
    expected = ov**1.5 / (D * math.sqrt(1 / 1.0 + 1 / 1.0))  # Eq. hertzian_contact
    assert hz.force[0, 0] == pytest.approx(-expected, rel=1e-9)
    assert expected == pytest.approx(0.5 * ov, rel=1e-9)  # D matches the linear law here
    # unequal radii and a wall (radius ∞)
    st2 = two_discs([10.0, 12.1 - 0.01], [[0, 0], [0, 0]], radius=(1.2, 0.9))
    hz2 = Simulation(st2, MDParams(law="hertz", hertz_D=0.1), pressure=0.0)
    assert hz2.force[1, 0] == pytest.approx(0.01**1.5 / (0.1 * math.sqrt(1 / 1.2 + 1 / 0.9)))
    wall = Simulation(disc_on_bottom_wall(overlap=0.01), MDParams(law="hertz", hertz_D=0.1), 0.0)
    assert wall.force[0, 1] == pytest.approx(-(0.01**1.5) / (0.1 * math.sqrt(1.0)))


@pytest.mark.parametrize("law", ["linear", "hertz"])
def test_contact_force_is_minus_the_derivative_of_the_contact_energy(law):
    from gnet.md.contact import elastic_energy, law_code, normal_force

    code, D = law_code(law), hertz_D()
    a_i, a_j, k = 0.9, 1.2, 0.5
    for delta in (1e-4, 3e-3, 0.05):
        h = delta * 1e-5
        dE = (elastic_energy(code, delta + h, k, a_i, a_j, D)
              - elastic_energy(code, delta - h, k, a_i, a_j, D)) / (2 * h)
        force, _stiffness = normal_force(code, delta, k, a_i, a_j, D)
        assert force == pytest.approx(dE, rel=1e-6)

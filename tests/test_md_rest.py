"""Mechanical rest: the normal contact forces of a finished gnet packing balance on
every disc and on the walls (paper Sec. III.B: no static friction, so the friction
force vanishes at equilibrium)."""

import logging

import numpy as np
import pytest

from gnet.analysis.packing import find_rattlers
from gnet.md import MDParams, RestCriterion, Simulation, compress, initial_state, relax
from gnet.md.forces import forces_reference

PI = 6e-4
TOL = RestCriterion().normal_tol


@pytest.fixture(scope="module")
def packings():
    """64 discs at Π and 0.1 Π, with and without the final quench (same MD)."""
    kw = dict(seed=1, stages=[1, 0.1], pi0=PI, progress=False)
    return (compress(64, **kw), compress(64, criterion=RestCriterion(quench=False), **kw))


def test_normal_forces_balance_on_every_disc_and_wall(packings):
    for pk in packings[0]:
        b = pk.normal_balance()
        mean_fn = pk.contacts["fn"].mean()
        # every disc, rattlers included, to the stated tolerance (relative to mean 𝓕)
        assert b["residual"].max() <= TOL * mean_fn * (1 + 1e-6)
        assert max(b.attrs["walls"].values()) <= TOL * (1 + 1e-6)
        # relative to its own load, on the load-bearing discs
        ratt = find_rattlers(pk.to_network())[0][: pk.n]
        live = ~ratt
        assert live.sum() > pk.n // 2
        assert (b["residual"][live] / b["sum_fn"][live]).max() < 1e3 * TOL
        assert pk.meta["criterion"]["quench"] == "converged"
        assert pk.meta["residuals"]["normal_residual"] <= TOL


def test_without_the_quench_kinetic_friction_holds_a_normal_imbalance(packings):
    """The measurement behind the quench: at the paper's kinetic criterion (plus a
    small net force) discs still creep, and friction and damping carry an imbalance
    of the normal forces of several percent of the mean contact force."""
    for pk in packings[1]:
        b = pk.normal_balance()
        assert b["residual"].max() > 0.03 * pk.contacts["fn"].mean()
        assert pk.meta["residuals"]["force_residual"] <= RestCriterion().force_tol
        assert pk.meta["criterion"]["quench"] == "off"
        assert np.abs(pk.vel).max() > 0


def test_quench_is_an_equilibrium_of_the_reference_forces(packings):
    """Independent check with the brute-force numpy forces: at zero velocity (the
    quenched state) the total force on each disc is its normal resultant."""
    pk = packings[0][0]
    assert not pk.vel.any() and not pk.omega.any() and not pk.wall_v.any()
    p = MDParams()
    force, torque, wall = forces_reference(
        pk.pos, pk.vel, pk.omega, pk.radius, pk.wall_y, pk.wall_v, pk.box_x, law="linear",
        k_dd=0.5, k_dw=0.5, mu=p.mu, g_t=p.damping_trans, g_a=p.damping_ang,
        g_f=p.friction_rate, D=p.hertz_D, wall_mass=p.wall_mass)
    mean_fn = pk.contacts["fn"].mean()
    assert np.hypot(*force.T).max() <= TOL * mean_fn * (1 + 1e-6)
    assert not torque.any()
    f_wall = pk.pressure * pk.box_x
    np.testing.assert_allclose(wall, [-f_wall, f_wall], rtol=TOL)


def test_quench_keeps_the_md_clock_and_the_md_part_unchanged(packings):
    with_q, without = packings
    for a, b in zip(with_q, without):
        assert a.meta["stage"] == b.meta["stage"]
    # the first stage (from the same initial state) runs the same MD before the quench
    assert with_q[0].meta["stage_steps"] == without[0].meta["stage_steps"]
    assert with_q[0].meta["time"] == without[0].meta["time"]
    assert with_q[0].meta["criterion"]["quench_steps"] > 0
    assert with_q[0].summary()["quench_steps"] == with_q[0].meta["criterion"]["quench_steps"]


def test_normal_residuals_of_a_simulation_match_the_packing_table(packings):
    pk = packings[1][1]  # creeping, velocities non-zero
    sim = Simulation(pk.state, MDParams(), pk.pressure)
    res, disc, wall = sim.normal_residuals()
    b = pk.normal_balance()
    np.testing.assert_allclose(res, b["residual"], rtol=1e-6, atol=1e-12 * pk.contacts.fn.mean())
    assert disc == pytest.approx(b["residual"].max() / pk.contacts["fn"].mean(), rel=1e-6)
    assert wall == pytest.approx(max(b.attrs["walls"].values()), rel=1e-6)


def test_a_quench_that_runs_out_of_steps_is_recorded(caplog):
    crit = RestCriterion(quench_max_steps=3)
    with caplog.at_level(logging.WARNING, logger="gnet.md.protocol"):
        sim, rec = relax(initial_state(16, seed=1), MDParams(), PI, criterion=crit,
                         progress=False)
    assert rec["quench"] == "max_steps" and rec["quench_steps"] == 3
    assert "normal forces balance only to" in caplog.text


def test_rest_criterion_validates_the_new_fields():
    with pytest.raises(ValueError, match="normal_tol: expected a finite number > 0"):
        RestCriterion(normal_tol=0)
    with pytest.raises(ValueError, match="quench: expected True or False"):
        RestCriterion(quench="yes")
    with pytest.raises(ValueError, match="quench_max_steps"):
        RestCriterion(quench_max_steps=0)

"""The compression protocol: rest, force balance, δR scaling, determinism, resume,
bad parameters."""

import json
import shutil

import numpy as np
import pytest

from gnet.md import (
    BlowUpError,
    MDParams,
    RestCriterion,
    Simulation,
    State,
    compress,
    initial_state,
    relax,
    stage_plan,
    time_step,
)
from gnet.md.protocol import residuals

PI = 6e-4


@pytest.fixture(scope="module")
def rested():
    sim, rec = relax(initial_state(16, seed=1), MDParams(), PI, progress=False)
    return sim, rec


def test_at_rest_walls_carry_F_wall_and_every_disc_is_balanced(rested):
    sim, rec = rested
    tol = RestCriterion().force_tol
    assert rec["met"] == "kinetic+force"
    f_wall = PI * sim.box_x
    assert -sim.wall_force[0] == pytest.approx(f_wall, rel=tol)  # top wall pushed up
    assert sim.wall_force[1] == pytest.approx(f_wall, rel=tol)
    mean_fn = sim.total_fn / sim.n_contacts
    assert np.max(np.hypot(*sim.force.T)) <= tol * mean_fn
    r = residuals(sim)
    assert r["v_equiv"] <= 0.01 and r["force_residual"] <= tol


def test_delta_R_scales_like_pressure_over_K():
    st = initial_state(16, seed=1)
    pk = compress(16, seed=1, stages=[0.5, 1, 2], pi0=PI, progress=False)
    by = {p.meta["pressure_ratio"]: p.delta_R for p in pk}
    assert by[2.0] / by[1.0] == pytest.approx(2.0, rel=0.1)
    assert by[0.5] / by[1.0] == pytest.approx(0.5, rel=0.1)
    # same Π/K at a doubled K: the same δR
    stiff, _ = relax(st, MDParams(K=2.0), 2 * PI, progress=False)
    c = stiff.contacts()
    d = c["j"] >= 0
    dR = np.mean(c["overlap"][d] / (stiff.radius[c["i"][d]] + stiff.radius[c["j"][d]]))
    assert dR == pytest.approx(by[1.0], rel=0.1)


def test_delta_R_of_hertz_contacts_scales_like_pressure_to_two_thirds():
    pk = compress(16, law="hertz", seed=1, stages=[0.5, 1, 2], pi0=PI, progress=False)
    by = {p.meta["pressure_ratio"]: p.delta_R for p in pk}
    assert by[2.0] / by[1.0] == pytest.approx(2 ** (2 / 3), rel=0.1)  # not 2: not linear
    assert by[0.5] / by[1.0] == pytest.approx(0.5 ** (2 / 3), rel=0.1)


def test_same_seed_same_packing_and_other_seed_differs():
    a = compress(16, seed=3, stages=[1], pi0=PI, progress=False)[0]
    b = compress(16, seed=3, stages=[1], pi0=PI, progress=False)[0]
    c = compress(16, seed=4, stages=[1], pi0=PI, progress=False)[0]
    np.testing.assert_array_equal(a.pos, b.pos)
    assert a.contacts.equals(b.contacts)
    assert not np.array_equal(a.radius, c.radius)


def test_stage_plan_goes_up_from_pi0_then_down_from_pi0():
    plan = stage_plan([0.1, 0.5, 1, 2, 10])
    assert plan == [(1.0, None), (2.0, 0), (10.0, 1), (0.5, 0), (0.1, 3)]
    assert stage_plan([10, 0.1], direct=True) == [(10.0, None), (0.1, None)]
    assert stage_plan([3])[0] == (1.0, None)  # Π₀ always first when staged


def test_resume_after_an_interrupted_run_equals_the_uninterrupted_run(tmp_path):
    full = compress(16, seed=2, stages=[0.5, 1, 2], pi0=PI, out=tmp_path / "a", progress=False)
    assert sorted(p.name for p in (tmp_path / "a").iterdir() if p.is_dir()) == [
        "stage00_x1", "stage01_x2", "stage02_x0.5"]
    # "kill" the run after stage 0: the later stages never finished writing meta.json
    shutil.copytree(tmp_path / "a", tmp_path / "b")
    shutil.rmtree(tmp_path / "b" / "stage01_x2")
    (tmp_path / "b" / "stage02_x0.5" / "meta.json").unlink()
    again = compress(16, seed=2, stages=[0.5, 1, 2], pi0=PI, out=tmp_path / "b", progress=False)
    for p, q in zip(full, again):
        np.testing.assert_array_equal(p.pos, q.pos)
        np.testing.assert_array_equal(p.vel, q.vel)
        assert p.meta["steps"] == q.meta["steps"]
    stages = (tmp_path / "b" / "stages.csv").read_text().splitlines()
    assert len(stages) == 4 and stages[0].startswith("stage,pressure,pressure_ratio,steps")
    with pytest.raises(ValueError, match="holds a run with other arguments"):
        compress(16, seed=5, stages=[0.5, 1, 2], pi0=PI, out=tmp_path / "b", progress=False)


def test_pi0_is_found_from_delta_R(tmp_path):
    crit = RestCriterion(force_tol=1e-2)
    pk = compress(16, seed=1, stages=[1], criterion=crit, out=tmp_path, progress=False)[0]
    ref = json.loads((tmp_path / "reference.json").read_text())
    assert abs(ref["iterations"][-1]["delta_R"] / 6.25e-4 - 1) <= 0.03
    assert pk.meta["reference_pressure"] == ref["pi0"]
    assert ref["iterations"][0]["pressure"] == 6.25e-4  # the paper's δR ≈ Π/K guess


def test_max_steps_is_recorded_when_rest_is_not_reached():
    sim, rec = relax(initial_state(16, seed=1), MDParams(), PI, progress=False,
                     criterion=RestCriterion(max_steps=500, check_every=100))
    assert rec["met"] == "max_steps" and sim.steps == 500


def two_overlapping(gap):
    return State(pos=[[5.0, 5.0], [5.0 + gap, 5.0]], vel=np.zeros((2, 2)), theta=[0, 0],
                 omega=[0, 0], radius=[1.0, 1.0], wall_y=[0.0, 10.0], wall_v=[0, 0], box_x=20.0)


def test_blow_up_stops_with_a_clear_message():
    with pytest.raises(BlowUpError, match="the starting state has an overlap of 0.5 times the "
                                          "smaller radius, above blowup_overlap = 0.25"):
        Simulation(two_overlapping(1.5), MDParams(blowup_overlap=0.25), 0.0)
    sim = Simulation(two_overlapping(2.1).replace(vel=[[3.0, 0.0], [-3.0, 0.0]]), MDParams(), 0.0)
    with pytest.raises(BlowUpError, match=r"blow-up at step [2-5] \(t = .*\): an overlap of "):
        sim.run(20)  # a violent collision
    sim = Simulation(two_overlapping(2.5), MDParams(), 0.0)
    sim.vel[0, 0] = np.nan  # a corrupted state
    with pytest.raises(BlowUpError, match="a velocity became NaN or infinite"):
        sim.run(3)


def test_bad_parameters_give_clear_errors():
    with pytest.raises(ValueError, match="n: expected a perfect square"):
        initial_state(15)
    with pytest.raises(ValueError, match="pressure: expected a finite number > 0"):
        relax(initial_state(4), MDParams(), -1.0, progress=False)
    with pytest.raises(ValueError, match="pressure: expected a finite number > 0"):
        relax(initial_state(4), MDParams(), 0.0, progress=False)
    with pytest.raises(ValueError, match="stages: pressure ratios must be finite and > 0"):
        compress(4, stages=[1, 0], pi0=PI, progress=False)
    with pytest.raises(ValueError, match="pi0: expected a finite number > 0"):
        compress(4, stages=[1], pi0=-1.0, progress=False)
    with pytest.raises(ValueError, match="mu: expected a finite number >= 0"):
        MDParams(mu=-0.1)
    with pytest.raises(ValueError, match="law: expected one of"):
        MDParams(law="hooke")
    with pytest.raises(ValueError, match="K: expected a finite number > 0"):
        MDParams(K=0)
    with pytest.raises(ValueError, match="dt: 5 is above the stability limit"):
        time_step(MDParams(dt=5.0), PI)
    with pytest.raises(ValueError, match="dt: 1.5 is above the stability limit"):
        Simulation(initial_state(4), MDParams(dt=1.5), PI)
    assert time_step(MDParams(dt=0.05), PI) == 0.05
    with pytest.raises(ValueError, match="wall_y: the top wall"):
        initial_state(4).replace(wall_y=[5.0, 1.0])
    with pytest.raises(ValueError, match="radius: 1 value"):
        initial_state(4).replace(radius=[1.0, -1.0, 1.0, 1.0])


def test_time_step_follows_the_contact_time():
    lin = time_step(MDParams(), PI)
    assert lin == pytest.approx(min(np.pi / 50, 0.25 / 4.1))
    hz_low, hz_high = (time_step(MDParams(law="hertz"), PI),
                       time_step(MDParams(law="hertz"), 100 * PI))
    assert hz_high < hz_low  # Hertz contacts stiffen with the load


SEARCH = RestCriterion(force_tol=1e-2)


@pytest.fixture(scope="module")
def searched(tmp_path_factory):
    out = tmp_path_factory.mktemp("searched")
    pk = compress(16, seed=1, stages=[0.5, 1], criterion=SEARCH, out=out, progress=False)
    return out, pk


def test_pi0_stage_is_the_last_rest_state_of_the_search(searched):
    out, (pk, _) = searched
    ref = json.loads((out / "reference.json").read_text())
    assert len(ref["iterations"]) >= 2  # otherwise both protocols coincide
    # the search again, iteration by iteration with the public relax: bit for bit
    state = initial_state(16, seed=1)
    for it in ref["iterations"]:
        sim, rec = relax(state, MDParams(), it["pressure"], criterion=SEARCH, ratio=1.0,
                         progress=False)
        assert sim.steps - state.steps == it["steps"]
        assert rec["quench_steps"] == it["quench_steps"]
        state = sim.state
    np.testing.assert_array_equal(pk.pos, state.pos)
    np.testing.assert_array_equal(pk.wall_y, state.wall_y)
    assert pk.meta["from_search"] is True and pk.pressure == ref["pi0"]
    assert pk.meta["stage_steps"] == sum(it["steps"] for it in ref["iterations"])
    assert abs(pk.delta_R / 6.25e-4 - 1) <= 0.03  # calibrated by construction


def test_pi0_stage_initial_compresses_the_initial_configuration_again(searched):
    out, (pk, _) = searched
    pi0 = json.loads((out / "reference.json").read_text())["pi0"]
    old = compress(16, seed=1, stages=[1], criterion=SEARCH, pi0_stage="initial",
                   progress=False)[0]
    sim, _ = relax(initial_state(16, seed=1), MDParams(), pi0, criterion=SEARCH, ratio=1.0,
                   progress=False)
    np.testing.assert_array_equal(old.pos, sim.pos)
    assert old.meta["from_search"] is False and old.pressure == pi0
    assert not np.array_equal(old.pos, pk.pos)


def test_resume_between_the_search_and_the_pi0_stage_equals_the_uninterrupted_run(
        searched, tmp_path):
    out, full = searched
    shutil.copytree(out, tmp_path / "b")
    shutil.rmtree(tmp_path / "b" / "stage00_x1")  # killed after reference.json was written
    shutil.rmtree(tmp_path / "b" / "stage01_x0.5")
    again = compress(16, seed=1, stages=[0.5, 1], criterion=SEARCH, out=tmp_path / "b",
                     progress=False)
    for p, q in zip(full, again):
        np.testing.assert_array_equal(p.pos, q.pos)
        assert p.meta["steps"] == q.meta["steps"]
    with pytest.raises(ValueError, match="holds a run with other arguments"):
        compress(16, seed=1, stages=[0.5, 1], criterion=SEARCH, out=tmp_path / "b",
                 pi0_stage="initial", progress=False)


def test_steps_per_phase_are_recorded(searched):
    _, (pk0, pk) = searched
    rec = pk.meta["criterion"]
    assert rec["md_steps"] == pk.meta["stage_steps"]
    # the kinetic criterion held (at least) over the last `hold` checks
    assert rec["kinetic_steps"] <= rec["md_steps"] - (SEARCH.hold - 1) * SEARCH.check_every
    assert rec["quench_steps"] > 0
    assert all(it["kinetic_steps"] <= it["steps"] for it in pk0.meta["reference_search"])


def test_bad_pi0_stage_is_refused():
    with pytest.raises(ValueError, match=r"pi0_stage: expected one of \('search', 'initial'\)"):
        compress(16, stages=[1], pi0_stage="first", progress=False)

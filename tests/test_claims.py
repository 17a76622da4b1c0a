"""The claims table's rules: three verdicts, inputs apart from results, the explicit
registry, the peak test that a flat P~(q) fails, and the q-model solved as an elastic
network (II.2)."""

import dataclasses
import functools

import numpy as np
import pandas as pd
import pytest

from gnet import claims, paper, qmodel
from gnet.claims import comparison, core, iteration, lattice, md
from gnet.claims.core import effect, state

TINY = paper.PRESETS["tiny"]


def test_three_verdicts_for_values():
    c = claims.Claim("x", "w", "s", "1.0", "value", "h", lambda d: None, value=1.0, tol=0.05)
    v = lambda m: claims.verdict(c, m, 1.0)[0]  # noqa: E731
    assert v(claims.Measure(1.04, 0.0)) == "agrees"
    assert v(claims.Measure(1.14, 0.05)) == "agrees"  # 2 sigma + tol
    assert v(claims.Measure(1.16, 0.05)) == "inconclusive"
    assert v(claims.Measure(1.25, 0.05)) == "inconclusive"  # exactly 4 sigma + tol
    assert v(claims.Measure(1.26, 0.05)) == "disagrees"
    assert v(claims.Measure(0.8, np.nan)) == "disagrees"  # no error: two-way
    assert v(claims.Measure(np.nan)) == "not comparable"


def test_claimed_effects_must_be_resolved():
    assert effect(0.5, 0.1) == "agrees"
    assert effect(0.3, 0.1) == "inconclusive"
    assert effect(0.1, 0.1) == "disagrees"
    assert effect(-0.5, 0.1, sign=1) == "disagrees"  # wrong sign
    assert effect(-0.5, 0.1, sign=-1) == "agrees"
    with pytest.raises(core.NotComparable, match="no error"):
        effect(0.5, 0.0)
    assert state(-1.0, 0.1) == "agrees"  # an inequality that holds


def test_inputs_are_never_agreements():
    table = claims.evaluate({}, TINY)
    inputs = table[table["table"] == "input"]
    assert set(inputs["kind"]) == {"input", "setup", "calibrated"}
    assert not (inputs["verdict"] == "agrees").any()
    assert set(inputs["verdict"]) <= {"used", "not used", "reduced in this preset",
                                      "fixed by calibration", "not comparable"}
    results = table[table["table"] == "result"]
    assert set(results["verdict"]) <= set(claims.VERDICTS)
    for cid in ("III.13", "III.16"):  # delta R at Pi0: fixed by the calibration of Pi0
        assert table.loc[table["id"] == cid, "kind"].iloc[0] == "calibrated"
    counts = paper.verdict_counts(table)
    assert sum(counts["results"].values()) == len(results)


def test_rows_in_section_order_with_every_caveat():
    table = claims.evaluate({}, TINY)
    assert list(table["id"]) == sorted(table["id"], key=core.order_key)
    for c in claims.CLAIMS:
        if c.checked:
            assert c.checked in table.loc[table["id"] == c.id, "notes"].iloc[0], c.id
        assert "full preset only" not in c.how, c.id


def test_registry_is_explicit_and_complete():
    """Every claim a module defines is in its CLAIMS tuple once, under a name that starts
    with its row (IV.13uniform-k: iv_13_...); the package joins the tuples; ids are
    unique."""
    import re

    for mod in (lattice, iteration, md, comparison):
        defined = {k: v for k, v in vars(mod).items() if isinstance(v, claims.Claim)}
        assert sorted(map(id, defined.values())) == sorted(map(id, mod.CLAIMS)), mod.__name__
        assert len(set(map(id, mod.CLAIMS))) == len(mod.CLAIMS)
        for name, c in defined.items():
            sec, num = re.match(r"([IV]+)\.(\d+)", c.id).groups()
            assert re.match(rf"{sec.lower()}_{num}(?!\d)", name), (name, c.id)
    assert claims.CLAIMS == lattice.CLAIMS + md.CLAIMS + comparison.CLAIMS
    assert lattice.CLAIMS[-len(iteration.CLAIMS):] == iteration.CLAIMS  # moved, still listed
    assert lattice.iv_32_delta_s_n_exponent is iteration.iv_32_delta_s_n_exponent
    ids = [c.id for c in claims.CLAIMS]
    assert len(ids) == len(set(ids)) == 84


def test_claim_kind_is_checked():
    with pytest.raises(ValueError, match="kind: unknown kind 'guess'"):
        claims.Claim("x", "w", "s", "1", "guess", "h", lambda d: None)


def _q_counts(draw, R=20, n=2000, seed=1):
    """elastic_realization_counts of the bulk q of R realizations drawn by ``draw`` for
    every distribution (at the tiny preset's elastic width)."""
    from gnet.analysis import statistics

    rng = np.random.default_rng(seed)
    lx = max(x for x, _ in TINY.elastic)
    return pd.concat([statistics.realization_counts(
        [draw(rng, n)[:, None] for _ in range(R)], "q", (0, n), lx=lx, dist=k, group="bulk")
        for k in claims.lattice.DISTS], ignore_index=True)


@pytest.mark.parametrize(("shape", "expected"), [("flat", "disagrees"), ("peaked", "agrees"),
                                                 ("displaced", "disagrees")])
def test_peak_of_P_q(shape, expected):
    """IV.12: a flat P~(q) on (0, 1) fails 'peaked at q = 0.5' (no contrast), a gaussian at
    0.5 of the paper's width 0.16 passes, one peaked at 0.38 (beyond the 0.05 of the
    printed 0.5) fails on its position."""
    draw = {"flat": lambda r, n: r.uniform(0, 1, n),
            "peaked": lambda r, n: r.normal(0.5, 0.16, n),
            "displaced": lambda r, n: r.normal(0.38, 0.16, n)}[shape]
    lx = max(x for x, _ in TINY.elastic)
    summary = pd.DataFrame({"lx": lx, "dist": list(claims.lattice.DISTS), "mean_q": 0.5})
    d = claims.Data({"elastic_realization_counts": _q_counts(draw),
                     "elastic_summary": summary}, TINY)
    c = next(c for c in claims.CLAIMS if c.id == "IV.12")
    assert claims.verdict(c, c.measure(d), None)[0] == expected


def test_peak_test_takes_its_numbers_from_the_tolerance_and_the_support():
    """The window spans the band 2 tol (5 bins of 0.02 at tol 0.05); the contrast of a
    density flat on the support is 0, and that of a step (2 on 0.44..0.56, 1 elsewhere on
    (0, 1), band edges inside bins) is exact: 2 - (0.88 + 2 * 0.02) / 0.9."""
    from gnet.analysis import statistics

    edges = np.round(np.arange(-0.1, 1.1001, 0.02), 10)
    x = 0.5 * (edges[:-1] + edges[1:])
    inside = (x > 0) & (x < 1)
    h = pd.DataFrame({"bin_left": edges[:-1], "bin_right": edges[1:], "P_err": 0.01,
                      "P": np.where(inside, 1.0, 0.0)})
    flat = statistics.peak_test(h, at=0.5, tol=0.05)
    assert flat["window"] == 5 and flat["contrast"] == pytest.approx(0, abs=1e-12)
    step = statistics.peak_test(h.assign(P=np.where(np.abs(x - 0.5) < 0.06, 2.0, h["P"])))
    assert step["contrast"] == pytest.approx(2 - (0.88 + 2 * 0.02) / 0.9, rel=1e-12)
    assert abs(step["peak"] - 0.5) <= 0.05
    assert statistics.peak_test(h, tol=0.1)["window"] == 11


def test_solved_qmodel_has_equal_strains_and_can_fail():
    """II.2 solves the springs k = qF/dY: equal strains (dS_N at round-off) and the
    q-model's forces; springs built from another realization's q do not."""
    from gnet.analysis.tables import lattice_record

    recs = [lattice_record(qmodel.propagate(8, 30, seed=s)) for s in range(2)]
    s = paper.parts.solved_qmodel(recs)
    assert (s["dS_N"] < 1e-20).all() and (s["df_max"] < 1e-10).all()
    mixed = [{"F": recs[0]["F"], "q": recs[1]["q"]}]
    assert paper.parts.solved_qmodel(mixed)["dS_N"].iloc[0] > 1e-3


def test_seed_sets_read_their_own_lattice_tables():
    t = {"elastic_summary": pd.DataFrame({"a": [0]}),
         "seedset1_elastic_summary": pd.DataFrame({"a": [1]}),
         "md_linear_packings": pd.DataFrame({"a": [2]})}
    t["seedset1_md_linear_packings"] = pd.DataFrame({"a": [3]})
    d = claims.Data(t, TINY, seed_set=1)
    assert d.table("elastic_summary")["a"].iloc[0] == 1
    assert d.table("md_linear_packings")["a"].iloc[0] == 3  # every part has its sets
    assert claims.Data(t, TINY).table("md_linear_packings")["a"].iloc[0] == 2


# ---------------------------------------------------------------------- recipes
#: The one declared recipe of every computed row (gnet.claims.recipes.RECIPES), written
#: out: changing a row's recipe means changing the declared table and this list.
DECLARED = {
    'II.1': ('every-distribution', 'mean dS_N over the elastic networks of each distribution'),
    'II.2': ('identity', 'dS_N of the uniform-q q-model solved as a spring network'),
    'IV.1': ('identity', 'L1 of the q-model P(F) to the exact law Beta(2, 2Lx-2)'),
    'IV.1inf': ('distance', 'L1 of the q-model P(F) to 4F e^{-2F}'),
    'IV.1var': ('identity', 'var F of the q-model against (Lx-1)/(2Lx+1)'),
    'IV.2': ('identity', 'C_0(1) of the uniform-q q-model against -1/(Lx-1)'),
    'IV.3': ('identity', 'C_0(1) of the gaussian-q q-model against -1/(Lx-1)'),
    'IV.4': ('identity', 'largest var F of the elastic networks against the bound 1/2'),
    'IV.5uA': ('fit-space', 'log-space gamma fit'),
    'IV.5uB': ('fit-space', 'log-space gamma fit'),
    'IV.5gA': ('fit-space', 'log-space gamma fit'),
    'IV.5gB': ('fit-space', 'log-space gamma fit'),
    'IV.6u': ('fit-space', 'log-space gaussian fit'),
    'IV.6g': ('fit-space', 'log-space gaussian fit'),
    'IV.7': ('resolved', 'chi^2/dof of the gaussian minus that of the gamma fit, bootstrap'),
    'IV.8': ('resolved', 'var F uniform minus gaussian, k and k^-1'),
    'IV.9': ('text', "mean C_0(1) over distributions ('of magnitude ~0.30')"),
    'IV.10': ('text',
              "largest |C_0(j)|, 8 <= j <= Lx/2 ('decays within j <= 8'), "
              "against the sum-rule offset 1/(Lx-1)"),
    'IV.11': ('resolved', 'spread of C_0(1) over distributions'),
    'IV.12': ('resolved', 'peak of P~(q) at 0.5 ± 0.05 (half a unit of the printed 0.5); '
                          'density in that band above the rest of (0, 1)'),
    'IV.13gaussian-k': ('text', "plain sd of q ('standard deviation sigma_q')"),
    'IV.13gaussian-kinv': ('text', "plain sd of q ('standard deviation sigma_q')"),
    'IV.13uniform-k': ('text', "plain sd of q ('standard deviation sigma_q')"),
    'IV.13uniform-kinv': ('text', "plain sd of q ('standard deviation sigma_q')"),
    'IV.14': ('resolved', 'C~_0(1) of every distribution against 0'),
    'IV.16': ('distance', 'L1 of P~(q), uniform-k elastic vs gaussian-q q-model'),
    'IV.17': ('distance', 'L1 of P(F), uniform-k elastic vs gaussian-q q-model, resolved'),
    'IV.18': ('resolved', 'C_0(1) edge minus bulk'),
    'IV.19': ('resolved', 'C_0(1) Lx = 128 minus Lx = 16'),
    'IV.20': ('text', "largest tensile link fraction ('< 1 %')"),
    'IV.21': ('text', "count of nodes with F < 0 ('no node')"),
    'IV.22': ('text', "largest |f - f_qmodel| at the last iteration ('within 1e-4')"),
    'IV.23': ('resolved', 'band C_0(1) against -1/(Lx-1): rows 200-300 vs the edges'),
    'IV.24': ('resolved', 'band C_0(1) against -1/(Lx-1), rows 200-300'),
    'IV.25': ('distance', 'L1 of P(F), n = 0 vs uniform-k elastic'),
    'IV.26': ('resolved', 'signs of C~_0(1) and C~_2(0) at n = 0'),
    'IV.27': ('first-n', 'first n with P(F < 0.5) at the exact q-model law'),
    'IV.28': ('first-n', 'first n with P~(q) at the uniform density'),
    'IV.29': ('first-n', 'first n with C~_0(1) and C~_2(0) within 2 sigma of 0'),
    'IV.30': ('resolved', 'C_0(1) last n below 0 and below |C_0(1)(0)|/2'),
    'IV.31': ('resolved', 'C_2(0) last n minus n = 0'),
    'IV.32': ('fit-space', 'unweighted fit of ln mean dS_N on ln n, n = 1..100'),
    'III.14': ('text', 'mean dR at 100 Pi0'),
    'III.15': ('text', 'mean dR at 0.01 Pi0'),
    'III.18': ('resolved', 'N_C and var F, highest minus lowest Pi'),
    'IV.33': ('resolved', 'var F lowest minus highest Pi'),
    'IV.34': ('resolved', 'L1 of P(F) to 4F e^{-2F}: highest Pi minus Pi0'),
    'IV.36': ('resolved', 'C_0(1) of every Pi against 0'),
    'IV.37': ('resolved', 'staged vs direct compression (not run)'),
    'IV.38': ('resolved', 'IQR width of q, lowest minus highest Pi'),
    'IV.39': ('resolved', 'P~(q < 0.05), lowest minus highest Pi'),
    'IV.40': ('text', 'N0/N of the fit N_C = N0 + a Pi^b between the isostatic 1.5 and 2'),
    'IV.41': ('identity', 'Z at the lowest Pi against 4, rattlers present'),
    'IV.42': ('resolved', 'var F Hertz minus linear, Pi < 35 Pi0'),
    'IV.43': ('resolved', 'var F Hertz minus linear, Pi >= 35 Pi0'),
    'V.1-100': ('resolved', 'L1(n_paper) minus L1(best n)'),
    'V.1-10': ('resolved', 'L1(n_paper) minus L1(best n)'),
    'V.1-1': ('resolved', 'L1(n_paper) minus L1(best n)'),
    'V.2': ('text', 'c of Pi_eq = c/n, in log space with its asymmetric interval'),
    'V.3': ('text', 'dS_MD(10 Pi0)/dS_N(10)'),
    'V.4': ('resolved', '|ln(s dS_N / dS_MD)| at every MD pressure in range'),
    'V.5': ('resolved', 'MD C_0(1) at the lowest Pi below 0; network |C_0(1)| falls'),
    'V.6': ('resolved', 'network C_2(0) at the last n minus the largest MD |C_2(0)|'),
    'V.7': ('resolved', 'sign test of C~_2(0) over the MD pressures'),
    'V.8': ('resolved', 'C~_2(0) at n = 0 below 0, within 2 sigma of 0 at the last n'),
}


def test_every_computed_row_has_one_declared_recipe():
    from gnet.claims import recipes

    assert recipes.RECIPES == DECLARED
    computed = [c.id for c in claims.CLAIMS if c.kind in ("value", "check", "identity")]
    assert sorted(computed) == sorted(recipes.RECIPES)
    assert {rule for rule, _ in recipes.RECIPES.values()} <= set(recipes.RULES)
    for cid, alts in recipes.ALTERNATIVES.items():  # the declared one first, once
        assert alts[0] == recipes.declared(cid) and alts.count(alts[0]) == 1, cid
    table = claims.evaluate({}, TINY)
    for cid in computed:
        assert recipes.rule_text(cid) in table.loc[table["id"] == cid, "notes"].iloc[0], cid


def test_three_tables_and_the_headline_counts_results_only():
    table = claims.evaluate({}, TINY)
    kinds = table.groupby("table")["kind"].agg(set).to_dict()
    assert kinds == {"result": {"value", "check", "external"}, "check": {"identity"},
                     "input": {"input", "setup", "calibrated"}}
    assert set(table.loc[table["table"] == "check", "id"]) == {
        "II.2", "IV.1", "IV.1var", "IV.2", "IV.3", "IV.4", "IV.41"}
    counts = paper.verdict_counts(table)
    assert sum(counts["results"].values()) == (table["table"] == "result").sum()
    assert sum(counts["checks"].values()) == (table["table"] == "check").sum()
    assert "checks of gnet's models" in paper.counts_text(counts)


# ---------------------------------------------------------------------- every row a sigma
def test_sign_test_maps_p_values_onto_three_verdicts():
    from gnet.claims.core import sign_p, sign_test

    assert sign_p(14, 14) == pytest.approx(0.5 ** 14)
    assert sign_test(17, 17) == "agrees"  # p = 7.6e-6, z = 4.3
    assert sign_test(14, 14) == "inconclusive"  # p = 6.1e-5, z = 3.8
    assert sign_test(10, 14) == "disagrees"  # p = 0.09
    assert sign_test(0, 14) == "disagrees"
    with pytest.raises(core.NotComparable):
        sign_test(0, 0)


def test_too_few_samples_are_not_enough():
    from gnet.claims.core import MIN_SAMPLES, enough

    enough(MIN_SAMPLES, "packings")
    with pytest.raises(core.NotComparable, match="not enough hertz packings: 2"):
        enough(2, "hertz packings")


def _row(cid):
    return next(c for c in claims.CLAIMS if c.id == cid)


def _verdict(cid, tables, preset=TINY):
    c = _row(cid)
    d = claims.Data(tables, preset)
    return claims.verdict(c, c.measure(d), c.value)[0]


def _cc(system, quantity, k, j, C, C_err):
    n = len(C)
    return pd.DataFrame({"system": system, "n": np.arange(n), "Pi": np.logspace(-2, 2, n),
                         "quantity": quantity, "k": k, "j": j, "C": C, "C_err": C_err})


@pytest.mark.parametrize(("signs", "expected"), [(17, "agrees"), (10, "disagrees")])
def test_v7_is_a_sign_test_that_can_fail(signs, expected):
    C = np.where(np.arange(17) < signs, -0.05, 0.05)
    t = {"compare_correlations": _cc("MD", "q", 2, 0, C, np.nan)}
    assert _verdict("V.7", t) == expected


@pytest.mark.parametrize(("n_paper_distance", "expected"),
                         [(0.11, "agrees"), (0.15, "inconclusive"), (0.30, "disagrees")])
def test_v1_uses_the_two_and_four_sigma_rule(n_paper_distance, expected):
    best = pd.DataFrame({"Pi": [1.0], "metric": "L1", "n": 15, "distance": 0.1,
                         "error": 0.01, "n_low": 10, "n_high": 20})
    dist = pd.DataFrame({"Pi": 1.0, "metric": "L1", "n": [15, 100],
                         "distance": [0.1, n_paper_distance], "error": 0.01})
    t = {"compare_best": best, "compare_distances": dist}
    assert _verdict("V.1-1", t) == expected  # sigma = 0.014: 2 sigma 0.028, 4 sigma 0.057


@pytest.mark.parametrize(("c", "low", "high", "expected"),
                         [(52.0, 34.0, 80.0, "agrees"), (52.0, 45.0, 60.0, "disagrees")])
def test_v2_reads_its_asymmetric_interval(c, low, high, expected):
    m = pd.DataFrame({"model": "c/n", "parameter": ["c"], "value": [c], "error": [c * 0.4],
                      "low": [low], "high": [high], "pairs": [5]})
    assert _verdict("V.2", {"compare_mapping": m}) == expected


@pytest.mark.parametrize(("c8", "expected"), [(-0.06, "agrees"), (-0.3, "disagrees")])
def test_iv10_tolerance_is_the_sum_rule_offset(c8, expected):
    """IV.10 at Lx = 16: |C_0(8)| within 1/(Lx - 1) = 0.067 (+ 2 sigma) agrees."""
    pre = dataclasses.replace(TINY, elastic=((16, 3),))
    c = pd.DataFrame({"lx": 16, "dist": "uniform-k", "group": "bulk", "k": 0, "j": [8],
                      "C": [c8], "C_err": [0.005]})
    assert _verdict("IV.10", {"elastic_correlation_F": c}, pre) == expected


def test_iv42_says_not_enough_packings():
    p = pd.DataFrame({"Pi": [1.0, 1.0], "packing": [0, 1]})
    t = {"md_linear_packings": pd.concat([p] * 3, ignore_index=True),
         "md_hertz_packings": p}
    c = _row("IV.42")
    with pytest.raises(core.NotComparable, match="not enough hertz packings per pressure: 2"):
        c.measure(claims.Data(t, TINY))


@pytest.mark.parametrize(("c01", "expected"), [(-1 / 7, "agrees"), (-0.30, "disagrees")])
def test_a_check_fed_a_wrong_value_disagrees(c01, expected):
    """IV.2 (checks table): the q-model's C_0(1) against the exact -1/(Lx-1) at Lx = 8."""
    c = pd.DataFrame({"lx": 8, "q_dist": "uniform", "group": "bottom", "k": 0, "j": [1],
                      "C": [c01], "C_err": [0.01]})
    row = _row("IV.2")
    d = claims.Data({"qmodel_correlation_F": c}, TINY)
    m = row.measure(d)
    assert row.kind == "identity"
    assert claims.verdict(row, m, row.exact(d))[0] == expected


@pytest.mark.parametrize(("var", "expected"), [(0.1, "agrees"), (0.7, "disagrees")])
def test_the_bound_check_can_fail(var, expected):
    """IV.4: var F of the elastic networks against the bound 1/2."""
    s = pd.DataFrame({"lx": 8, "dist": np.repeat(claims.lattice.DISTS, 5),
                      "var_F": np.r_[np.full(15, 0.1), np.full(5, var)] + 0.001 * np.arange(20)})
    assert _verdict("IV.4", {"elastic_summary": s}) == expected


def _runs(c, measures, pv):
    return [(m, pv, core.verdict(c, m, pv)[0], "") for m in measures]


def test_one_outlier_set_does_not_set_the_sigma_of_every_set():
    """IV.13gaussian-k of the lead's quick run with seed 4: set 0 held one realization with
    sd(q) = 0.53, so its se was 0.0072 against 0.0003 in the others; judged at set 0's
    sigma every set 'agreed' with 0.16 while the 8 sets of seeds 0 and 3 disagreed. The
    within-run sigma over the sets is their median, so the row is not 'agrees'."""
    c = claims.Claim("X", "w", "s", "0.16", "value", "h", lambda d: None, value=0.16, tol=0.005)
    ms = [claims.Measure(v, e) for v, e in ((0.1785, 0.0072), (0.1717, 0.0003),
                                            (0.1713, 0.0003), (0.1719, 0.0004))]
    v, sigma, spread, per = core._over_sets(c, _runs(c, ms, 0.16))
    assert sigma == pytest.approx(spread) and spread == pytest.approx(0.00344, abs=1e-5)
    assert per == ["inconclusive", "agrees", "agrees", "inconclusive"] and v == "inconclusive"


def test_a_check_with_a_judge_is_rejudged_at_the_spread_over_sets():
    """IV.29's first n of the lead's seed-0 run: 92, 22, 45 and 'not reached' on the grid
    sigma 0.29 were all 'disagrees'; at the spread of the first n over the sets (35.5) 22
    and 45 agree (|n - 10| <= 2 sigma + 5), 92 is inconclusive and the set that never
    reached keeps its verdict: the row is inconclusive. V.5 and the L1 rows carry a judge too."""
    c = next(c for c in claims.CLAIMS if c.id == "IV.29")
    judge = functools.partial(iteration._first_n_at, paper=10.0, one_sided=False)
    ms = [claims.Measure(n, 0.29, verdict=judge(n, 0.29), judge=judge) for n in (92, 22, 45)]
    ms.append(claims.Measure(verdict="disagrees", shown="not reached by the last n"))
    v, sigma, spread, per = core._over_sets(c, _runs(c, ms, None))
    assert [m.verdict for m in ms] == ["disagrees"] * 4
    assert sigma == pytest.approx(np.std([92, 22, 45], ddof=1))
    assert per == ["inconclusive", "agrees", "agrees", "disagrees"] and v == "inconclusive"
    r = {"distance": 0.054, "noise": 0.024, "noise_sd": 0.004, "distance_sd": 0.009,
         "excess": 0.030}
    m = core.l1_measure(r)
    assert (m.value, m.err, m.verdict) == (0.054, 0.009, "inconclusive")
    assert m.judge(0.054, 0.004) == "disagrees" and m.judge(0.054, 0.02) == "agrees"


@pytest.mark.parametrize(("last", "expected"), [(10, "inconclusive"), (14, "inconclusive"),
                                                (100, "disagrees")])
def test_first_n_never_reached_disagrees_only_beyond_the_papers_n(last, expected):
    """'after about 10 iterations' never reached by the run's last n: a run that stops at
    n = 10 or 14 (the tiny preset's 10) cannot tell; one that went to 100 disagrees."""
    m = iteration._first_n(None, float("nan"), 10.0, False, grid=list(range(last + 1)))
    assert m.verdict == expected and m.shown == f"not reached by the last n = {last}"

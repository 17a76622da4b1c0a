"""The claims table's rules: three verdicts, inputs apart from results, the explicit
registry, the peak test that a flat P~(q) fails, and the q-model solved as an elastic
network (II.2)."""

import numpy as np
import pandas as pd
import pytest

from gnet import claims, paper, qmodel
from gnet.claims import comparison, core, lattice, md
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

    for mod in (lattice, md, comparison):
        defined = {k: v for k, v in vars(mod).items() if isinstance(v, claims.Claim)}
        assert sorted(map(id, defined.values())) == sorted(map(id, mod.CLAIMS)), mod.__name__
        assert len(set(map(id, mod.CLAIMS))) == len(mod.CLAIMS)
        for name, c in defined.items():
            sec, num = re.match(r"([IV]+)\.(\d+)", c.id).groups()
            assert re.match(rf"{sec.lower()}_{num}(?!\d)", name), (name, c.id)
    assert claims.CLAIMS == lattice.CLAIMS + md.CLAIMS + comparison.CLAIMS
    ids = [c.id for c in claims.CLAIMS]
    assert len(ids) == len(set(ids)) == 84


def test_claim_kind_is_checked():
    with pytest.raises(ValueError, match="kind: unknown kind 'guess'"):
        claims.Claim("x", "w", "s", "1", "guess", "h", lambda d: None)


def _flat_and_peaked():
    edges = np.round(np.arange(-0.1, 1.1001, 0.02), 10)
    x = 0.5 * (edges[:-1] + edges[1:])
    inside = (x > 0) & (x < 1)
    flat = np.where(inside, 1.0, 0.0)
    peaked = np.exp(-((x - 0.5) / 0.16) ** 2 / 2) / (0.16 * np.sqrt(2 * np.pi))
    return edges, flat, peaked


def _hist_q(P, edges, dist, err=0.02):
    return pd.DataFrame({"lx": 8, "dist": dist, "group": "bulk", "bin_left": edges[:-1],
                         "bin_right": edges[1:], "P": P, "P_err": err})


@pytest.mark.parametrize(("shape", "expected"), [("flat", "disagrees"), ("peaked", "agrees")])
def test_peak_of_P_q(shape, expected):
    """IV.12: a flat P~(q) must fail 'peaked at q = 0.5', a gaussian pass."""
    edges, flat, peaked = _flat_and_peaked()
    P = {"flat": flat, "peaked": peaked}[shape]
    rng = np.random.default_rng(1)
    hist = pd.concat([_hist_q(P + rng.normal(0, 0.02, P.size), edges, k)
                      for k in claims.lattice.DISTS])
    summary = pd.DataFrame({"lx": 8, "dist": list(claims.lattice.DISTS), "mean_q": 0.5})
    d = claims.Data({"elastic_histogram_q": hist, "elastic_summary": summary}, TINY)
    c = next(c for c in claims.CLAIMS if c.id == "IV.12")
    assert claims.verdict(c, c.measure(d), None)[0] == expected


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
    d = claims.Data(t, TINY, seed_set=1)
    assert d.table("elastic_summary")["a"].iloc[0] == 1
    assert d.table("md_linear_packings")["a"].iloc[0] == 2  # MD: set 0 only

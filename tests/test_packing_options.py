"""The option groups of packing_tables (gnet.analysis.packing.options): every former flat
keyword still works for one release, with a DeprecationWarning naming its new spelling,
and gives exactly the tables of the new spelling; the new spelling warns of nothing."""

import re
import warnings
from pathlib import Path

import pandas as pd
import pytest

from gnet.analysis.packing import (
    MechanicsOptions,
    RattlerOptions,
    ScalarOptions,
    StatisticsOptions,
    packing_tables,
    table_options,
)
from gnet.analysis.packing.options import FLAT_OPTIONS
from gnet.io import read_packing

P1 = Path(__file__).resolve().parents[1] / "data" / "gnet" / "P1"


@pytest.fixture(scope="module")
def net():
    return read_packing(P1)


def _view(net):
    """A mechanics view of ``net`` whose forces are twice as large (its stress too)."""
    return net.replace(force=2 * net.force)


def new_tables(net, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the new spelling warns of nothing
        return packing_tables([net], **kw)


def assert_same(a: dict, b: dict):
    assert sorted(a) == sorted(b)
    for name in a:
        pd.testing.assert_frame_equal(a[name], b[name])


def differs(a: dict, b: dict) -> bool:
    try:
        assert_same(a, b)
    except AssertionError:
        return True
    return False


#: Each former keyword: (old keywords, the new keywords that mean the same, the spelling
#: the warning must name). Every value changes the tables (checked against the defaults),
#: so a keyword dropped on the way would fail.
OLD = {
    "keep_rattlers": ({"keep_rattlers": True}, {"rattlers": RattlerOptions(keep=True)},
                      "rattlers=RattlerOptions(keep=...)"),
    "friction": ({"friction": "yes"}, {"rattlers": RattlerOptions(friction="yes")},
                 "rattlers=RattlerOptions(friction=...)"),
    "min_contacts": ({"min_contacts": 2}, {"rattlers": RattlerOptions(min_contacts=2)},
                     "rattlers=RattlerOptions(min_contacts=...)"),
    "force_tol": ({"force_tol": 0.05}, {"rattlers": RattlerOptions(force_tol=0.05)},
                  "rattlers=RattlerOptions(force_tol=...)"),
    **{name: ({name: value}, {"statistics": StatisticsOptions(**{name: value})},
              f"statistics=StatisticsOptions({name}=...)")
       for name, value in (("j_max", 4), ("k_max", 3), ("tol", 0.05), ("dr", 1.0),
                           ("r_max", 5.0), ("bin_width_F", 0.2), ("bin_width_q", 0.1))},
    "scalar": ({"scalar": True}, {"scalar": ScalarOptions()},
               "scalar=ScalarOptions() (None for none)"),
    "mechanics": ({"mechanics": True}, {"mechanics": MechanicsOptions()},
                  "mechanics=MechanicsOptions() (None for none)"),
    "mechanics_nets": ({"mechanics_nets": "view"},
                       {"mechanics": MechanicsOptions(nets="view")},
                       "mechanics=MechanicsOptions(nets=...)"),
}


def test_every_former_keyword_has_a_case():
    assert sorted(OLD) == sorted(FLAT_OPTIONS)


@pytest.mark.parametrize("name", sorted(OLD))
def test_a_former_keyword_warns_and_means_its_new_spelling(net, name):
    old, new, spelling = OLD[name]
    views = {"nets": [_view(net)]}
    if name == "mechanics_nets":  # the views only count with the mechanics asked for
        old = {"mechanics": MechanicsOptions(), "mechanics_nets": views["nets"]}
        new = {"mechanics": MechanicsOptions(nets=views["nets"])}
    with pytest.warns(DeprecationWarning) as caught:
        got = packing_tables([net], **old)
    messages = [str(w.message) for w in caught if w.category is DeprecationWarning]
    value = "True" if name in ("scalar", "mechanics") else "..."
    assert messages == [f"packing_tables({name}={value}) is deprecated; pass {spelling}"]
    want = new_tables(net, **new)
    assert_same(got, want)
    default = new_tables(net, mechanics=MechanicsOptions()) if name == "mechanics_nets" \
        else new_tables(net)
    assert differs(want, default)


@pytest.mark.parametrize("flag, group", [("scalar", ScalarOptions),
                                         ("mechanics", MechanicsOptions)])
def test_a_false_flag_warns_and_means_none(net, flag, group):
    with pytest.warns(DeprecationWarning,
                      match=re.escape(f"packing_tables({flag}=False) is deprecated; pass "
                                      f"{flag}={group.__name__}() (None for none)")):
        got = packing_tables([net], **{flag: False})
    assert_same(got, new_tables(net, **{flag: None}))


def test_a_flat_keyword_updates_the_group_beside_it(net):
    with pytest.warns(DeprecationWarning) as caught:
        got = packing_tables([net], rattlers=RattlerOptions(min_contacts=2), friction="yes",
                             keep_rattlers=True)
    assert sorted(str(w.message).split(")")[0] for w in caught) == [
        "packing_tables(friction=...", "packing_tables(keep_rattlers=..."]
    want = new_tables(net, rattlers=RattlerOptions(min_contacts=2, friction="yes", keep=True))
    assert_same(got, want)
    assert differs(want, new_tables(net, rattlers=RattlerOptions(min_contacts=2)))


def test_table_options_reads_the_flat_record_without_a_warning(net):
    """gnet analyze records its options flat (run.json "analysis"); table_options turns
    them into the groups, with no warning, as the old keywords did."""
    flat = dict(keep_rattlers=True, friction="yes", min_contacts=None, j_max=6, k_max=7,
                scalar=True, mechanics=False)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        grouped = table_options(**flat)
    assert grouped == {"rattlers": RattlerOptions(keep=True, friction="yes"),
                       "statistics": StatisticsOptions(j_max=6, k_max=7),
                       "scalar": ScalarOptions()}
    with pytest.warns(DeprecationWarning):
        old = packing_tables([net], **flat)
    assert_same(new_tables(net, **grouped), old)
    assert table_options(mechanics=True, mechanics_nets=["v"])["mechanics"] == \
        MechanicsOptions(nets=["v"])
    assert "mechanics" not in table_options(mechanics=False, mechanics_nets=["v"])


def test_wrong_options_name_the_fix(net):
    with pytest.raises(TypeError, match=r"unexpected keyword argument\(s\) \['frictoin'\]; its "
                                        "options are nets, pressures, labels, rattlers"):
        packing_tables([net], frictoin="yes")
    with pytest.raises(TypeError, match=re.escape(
            "packing_tables(rattlers=...): expected a RattlerOptions or None, got dict; e.g. "
            "rattlers=RattlerOptions()")):
        packing_tables([net], rattlers={"friction": "yes"})
    with pytest.raises(TypeError, match=re.escape("expected a MechanicsOptions or None, got str")):
        packing_tables([net], mechanics="yes")


def test_the_options_are_frozen_and_keyword_only():
    with pytest.raises(TypeError):
        RattlerOptions("yes")
    opts = StatisticsOptions(j_max=4)
    with pytest.raises(AttributeError):
        opts.j_max = 5


def _with_columns(tri, columns: int):
    """The triangular packing ``tri`` with ``columns`` columns of 3 discs beside it, each
    from the top wall to the bottom one: every column disc has 2 contacts, a rattler
    under the frictionless rule (3) and held under the frictional one (2)."""
    import numpy as np

    from gnet.network import BOTTOM_WALL_ID, TOP_WALL_ID, NodeKind, packing_network

    disc = np.flatnonzero(tri.kind == int(NodeKind.BULK))
    wall = {int(np.flatnonzero(tri.kind == int(k))[0]): w
            for k, w in ((NodeKind.BOTTOM_WALL, BOTTOM_WALL_ID), (NodeKind.TOP_WALL, TOP_WALL_ID))}
    i, j = tri.i.copy(), tri.j.copy()
    swap = np.isin(i, list(wall))
    i[swap], j[swap] = j[swap], i[swap]
    j = np.array([wall.get(int(v), int(v)) for v in j])
    at = {w: float(tri.pos[k, tri.axis]) for k, w in wall.items()}
    top, bottom = at[TOP_WALL_ID], at[BOTTOM_WALL_ID]
    r = (bottom - top) / 6  # three discs fill the height
    n = disc.size
    pos, ci, cj = [tri.pos[disc]], [i], [j]
    for c in range(columns):
        pos.append([[100.0 + 3 * r * c, top + (2 * k + 1) * r] for k in range(3)])
        a = n + 3 * c
        ci.append([a, a, a + 1, a + 2])
        cj.append([TOP_WALL_ID, a + 1, a + 2, BOTTOM_WALL_ID])
    radius = np.concatenate([tri.radius[disc], np.full(3 * columns, r)])
    return packing_network(np.vstack(pos), radius, np.concatenate(ci), np.concatenate(cj),
                           np.concatenate([tri.force, np.ones(4 * columns)]),
                           wall_y=(top, bottom), box_x=200.0)


def _hints(text: str) -> list[str]:
    return re.findall(r"pass (rattlers=RattlerOptions\([^)]*\))", text)


def _applied(hint: str) -> dict:
    """The keywords a printed hint names, as printed."""
    return eval(f"dict({hint})", {"RattlerOptions": RattlerOptions})


def test_the_library_hints_of_packing_tables_work_as_printed(caplog):
    """In library use, the friction-unknown and many-rattlers warnings name the new
    spelling; each hint, passed as printed, is taken without a deprecation and the
    warning is not given again."""
    from gnet.packings import triangular_packing

    tri = triangular_packing(4, 4)  # no friction recorded, no ft: friction unknown
    with pytest.raises(ValueError, match="friction unknown"):
        packing_tables([tri])
    hints = _hints(caplog.text)
    assert hints == ["rattlers=RattlerOptions(friction='yes')",
                     "rattlers=RattlerOptions(friction='no')"]
    caplog.clear()
    t = new_tables(tri, **_applied(hints[1]))
    assert t["packings"]["friction"].iloc[0] == "no" and "friction unknown" not in caplog.text
    loose = _with_columns(tri, 8)
    t = new_tables(loose, rattlers=RattlerOptions(friction="no"))
    assert t["packings"]["rattlers"].iloc[0] == 24
    (hint,) = _hints(caplog.text)
    assert hint == "rattlers=RattlerOptions(min_contacts=2)"
    caplog.clear()
    kw = _applied(hint)
    kw["rattlers"] = RattlerOptions(friction="no", min_contacts=kw["rattlers"].min_contacts)
    t = new_tables(loose, **kw)
    row = t["packings"].iloc[0]
    assert (row["min_contacts"], row["rattlers"]) == (2, 0) and "rattlers with" not in caplog.text

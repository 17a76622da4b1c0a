"""The pinned-table check of tests/conftest.py fails where it must: a float beyond the
tolerance in its column's unit, a changed string or integer, a missing or reordered column,
a reference not yet written; and passes a float moved by round-off (what another CPU's
BLAS gives)."""

import numpy as np
import pandas as pd
import pytest

PIN_RTOL = 1e-10  # tests/conftest.py


@pytest.fixture
def pinned_reference(tmp_path):
    ref = pd.DataFrame({"F": [0.5, 1.0, 1.5], "kind": ["disc", "disc", "wall"], "n": [1, 2, 3]})
    (tmp_path / "test_pinned").mkdir()
    ref.to_csv(tmp_path / "test_pinned" / "t.csv", float_format="%.17g")
    return str(tmp_path)


@pytest.fixture
def ref(pinned_reference):
    return pd.read_csv(f"{pinned_reference}/test_pinned/t.csv", index_col=0)


def test_round_off_passes(pinned, ref):
    got = ref.copy()
    got["F"] = got.F * (1 + 1e-14)  # far inside the tolerance
    pinned("t", got)


@pytest.mark.parametrize("change", ["float", "string", "integer", "column", "order"])
def test_real_changes_fail(pinned, ref, change):
    got = ref.copy()
    if change == "float":
        got.loc[1, "F"] = 1.0 + 10 * PIN_RTOL * 1.5  # 10x the tolerance at the column's scale
    elif change == "string":
        got.loc[2, "kind"] = "disc"
    elif change == "integer":
        got.loc[0, "n"] = 7
    elif change == "column":
        got = got.drop(columns="n")
    else:
        got = got[["kind", "F", "n"]]
    with pytest.raises((AssertionError, pytest.fail.Exception)):
        pinned("t", got)


def test_a_missing_reference_is_written_and_fails(pinned, pinned_reference):
    with pytest.raises(pytest.fail.Exception, match="File not found"):
        pinned("new", np.arange(3.0))
    assert (pd.read_csv(f"{pinned_reference}/test_pinned/new.csv", index_col=0).value
            == [0.0, 1.0, 2.0]).all()

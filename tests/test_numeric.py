"""gnet.io.numeric: the byte parser of numeric rows gives Python's float() of every field,
bit for bit, and refuses (None) whatever is not plain rows of decimal numbers, so that
the LAMMPS block reader's slow path still names the problem."""

from __future__ import annotations

import math
import struct
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gnet.io.gzipped import ByteReader
from gnet.io.numeric import HARD_START, parse_numbers
from gnet.io.snapshots import index_lammps_dump
from gnet.io.text import FileFormatError, parse_block

DATA = Path(__file__).resolve().parents[1] / "data"

EDGE = [
    "0", "-0", "+0", "0.0", "-0.0", "00012", "1", "-1", "+1", "1.", "-1.", ".5", "-.5", "+.5",
    "1e5", "1E5", "1e+5", "1e-5", "-1.5E-05", "1e0", "1e-0", "1e22", "1e23", "1e-22", "1e-23",
    "0.1", "0.2", "0.3", "0.30000000000000004", "123456789012345678", "1234567890123456789",
    "123456789012345678901234567890", "9007199254740992", "9007199254740993",
    "9007199254740995", "18014398509481985", "4.9e-324", "2.4703282292062327e-324",
    "2.4703282292062328e-324", "2.2250738585072011e-308", "2.2250738585072014e-308",
    "1.7976931348623157e308", "1.7976931348623158e308", "8.98846567431158e307",
    "1.00000000000000011102230246251565404236316680908203125",
    "1.00000000000000011102230246251565404236316680908203124",
    "1.00000000000000011102230246251565404236316680908203126",
    "3.14159265358979323846264338327950288", "0.000000000000000000000000000001",
    "1e-400", "-1e-400", "0e999999", "0.000e-12", "1000000000000000000000000e-10",
    "7.038531e-26", "4.35679104e+9", "2.5e-1", "6.02214076e23", "-6.62607015e-34",
    "99999999999999999999999999999999999999999999999e-30", "1.0000000000000002",
    "0.9999999999999999", "5e-324", "123.456e7", "-98765.4321e-12",
]


def _bits(values) -> list[bytes]:
    return [struct.pack("<d", v) for v in values]


@pytest.mark.parametrize("text", EDGE)
def test_edge_cases_are_python_float(text):
    got = parse_numbers(f"{text} 1\n".encode(), 1, 2)
    assert got is not None, f"{text!r}: the fast parser refused a plain numeric row"
    assert _bits([got[0, 0]]) == _bits([float(text)]), text
    assert math.copysign(1, got[0, 0]) == math.copysign(1, float(text))  # -0 keeps its sign


def test_edge_cases_in_one_block():
    """All of them at once, in rows of three, with the odd-digit ones handed to float()."""
    texts = EDGE + ["1"] * (-len(EDGE) % 3)
    raw = "".join(" ".join(texts[i:i + 3]) + "\n" for i in range(0, len(texts), 3)).encode()
    got = parse_numbers(raw, len(texts) // 3, 3)
    assert _bits(got.ravel()) == _bits([float(t) for t in texts])


def test_more_hard_fields_than_the_first_list():
    """More fields outside the fast path than the kernel's first list holds."""
    texts = [f"{0.1 + k * 1e-9:.17g}" for k in range(HARD_START * 2 + 7)]
    raw = "".join(f"{t}\n" for t in texts).encode()
    got = parse_numbers(raw, len(texts), 1)
    assert _bits(got.ravel()) == _bits([float(t) for t in texts])


FORMATS = ["{!r}", "{:g}", "{:.17g}", "{:.6e}", "{:.20e}", "{:.3f}", "{:.12g}", "{:.25g}"]


@settings(max_examples=300, deadline=None)
@given(st.lists(st.floats(allow_nan=False, allow_infinity=False, width=64), min_size=1,
                max_size=40), st.sampled_from(FORMATS))
def test_random_doubles_as_printed(values, fmt):
    texts = [fmt.format(v) for v in values]
    texts = [t for t in texts if not math.isinf(float(t))]  # %.3f of 1e308 is finite text
    if not texts:
        return
    raw = "".join(f"  {t}\t{k} \r\n" for k, t in enumerate(texts)).encode()
    got = parse_numbers(raw, len(texts), 2)
    assert got is not None, "the fast parser refused plain numeric rows (tabs, CR LF)"
    assert _bits(got[:, 0]) == _bits([float(t) for t in texts])
    assert got[:, 1].tolist() == list(range(len(texts)))


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 10**18), st.integers(-340, 320),
                          st.integers(0, 25)), min_size=1, max_size=30))
def test_random_decimal_strings(parts):
    """Mantissas of up to 19 digits with a decimal point anywhere and any exponent."""
    texts = []
    for m, e, point in parts:
        digits = str(m)
        point = min(point, len(digits))
        body = digits[:len(digits) - point] + "." + digits[len(digits) - point:]
        texts.append(f"{body}e{e}")
    texts = [t for t in texts if not math.isinf(float(t))]
    if not texts:
        return
    raw = "".join(f"{t}\n" for t in texts).encode()
    got = parse_numbers(raw, len(texts), 1)
    assert _bits(got.ravel()) == _bits([float(t) for t in texts])


@pytest.mark.parametrize("raw, rows, ncols", [
    (b"1 inf\n", 1, 2), (b"1 -inf\n", 1, 2), (b"nan 1\n", 1, 2), (b"1 NaN\n", 1, 2),
    (b"1 Infinity\n", 1, 2), (b"1 1e400\n", 1, 2), (b"1 -1e999\n", 1, 2),
    (b"1 1d5\n", 1, 2), (b"1 1_0\n", 1, 2), (b"1 0x10\n", 1, 2), (b"1 1e\n", 1, 2),
    (b"1 .\n", 1, 2), (b"1 -\n", 1, 2), (b"1 1..2\n", 1, 2), (b"1,2\n", 1, 2),
    (b"1 2e+\n", 1, 2), (b"1 +-2\n", 1, 2), (b"1 2 3\n", 1, 2), (b"1\n", 1, 2),
    (b"1 2\n\n3 4\n", 2, 2), (b"1 2\n3 4\n5 6\n", 2, 2), (b"1 2\n", 2, 2),
    (b"1 2\n  \n", 1, 2), (b"1 2e", 1, 2), (b"1 2\n3", 2, 2), (b"1 -", 1, 2), (b"1 .", 1, 2),
    (b"1 2\n", 3, 2), (b"", 1, 1),
    (b"1 2\nITEM: TIMESTEP\n", 1, 2), (b"1 \xc2\xa02\n", 1, 2), (b"1 2\x0b\n", 1, 2),
])
def test_not_plain_rows_is_none(raw, rows, ncols):
    assert parse_numbers(raw, rows, ncols) is None


def test_row_layout():
    """Blanks, tabs and \\r around the fields, a last row without its newline, LAMMPS's
    trailing blank of dump local rows."""
    want = [[1.0, 2.5], [-3.0, 4e-3]]
    for raw in (b"1 2.5\n-3 4e-3\n", b"1 2.5 \n-3 4e-3 \n", b"\t1\t2.5\r\n -3  4e-3\r\n",
                b"1 2.5\n-3 4e-3"):
        assert parse_numbers(raw, 2, 2).tolist() == want, raw


def _blocks():
    """(file, snapshot, bytes, rows, columns) of every non-empty block of every LAMMPS
    dump under data/ (plain and gzipped)."""
    out = []
    for f in sorted(p for p in DATA.rglob("*") if p.is_file()):
        try:
            index = index_lammps_dump(f)
        except FileFormatError:
            continue
        with open(f, "rb") as fh:
            reader = ByteReader(index, fh)
            for k in range(len(index)):
                if index.rows[k]:
                    raw = reader.take(int(index.data_start[k]), int(index.data_length[k]))
                    out.append((f, k, raw, int(index.rows[k]), len(index.columns[k])))
    return out


def test_every_lammps_fixture_block_as_float_parses_it():
    """Every block of the LAMMPS fixtures (real runs, real 3D files, gnet's samples)
    equals, bit for bit, Python's float() of its fields and the row parser of
    gnet.io.text."""
    blocks = _blocks()
    files = {b[0].relative_to(DATA).parts[0] for b in blocks}
    assert {"lammps", "lammps_real"} <= files and len(blocks) > 100
    for f, k, raw, rows, ncols in blocks:
        got = parse_numbers(raw, rows, ncols)
        assert got is not None, (f, k)
        ref = np.array([float(t) for t in raw.split()]).reshape(-1, ncols)
        assert got.shape == ref.shape == (rows, ncols), (f, k)
        assert got.tobytes() == ref.tobytes(), (f, k)
        slow = parse_block(f, raw.decode().splitlines(), 1, ncols, "row")
        assert got.tobytes() == slow.tobytes(), (f, k)

"""Whitespace-separated numeric rows parsed straight from their bytes (a numba kernel).

:func:`parse_numbers` turns the data block of a LAMMPS snapshot (or any block of rows of
the same number of decimal numbers) into a float64 array, one pass over the bytes with
no Python object per field: it is the fast path of :func:`gnet.io.snapshots.read_block`.

Every field gets the value Python's ``float()`` gives it, bit for bit (correctly
rounded): a field of at most 18 digits whose integer mantissa (its digits without the
point) is at most 2**53 and whose decimal exponent is within ±22 (every ``%g`` LAMMPS
prints, every integer id) is one exact multiplication or division of two exactly
representable doubles (Clinger's fast path, hence correctly rounded); any other field
(17 significant digits, huge exponents, more than 18 digits) is handed to ``float()``
itself. A block the kernel does not
accept as plain rows of ``ncols`` decimal numbers gives None: letters (``inf``,
``nan``, ``1d5``), underscores, a field count that differs, a blank line, more or fewer
lines than announced, a value ``float()`` makes infinite. The caller's slow path then
says what and where (:func:`gnet.io.text.parse_block`).

Whitespace between fields is blanks, tabs and carriage returns (``\\r\\n`` line ends);
a row ends at ``\\n`` (the last one may end at the end of the block). The kernel reads
a copy of the block with a newline after its end (a sentinel), so that its inner loops
need no bounds checks.
"""

from __future__ import annotations

import numba
import numpy as np

#: Exact powers of ten, 10**0 .. 10**22 (every one is a double exactly).
_POW10 = np.array([10.0 ** k for k in range(23)])
_MAX_EXACT = 1 << 53
#: Start size of the list of fields handed to float() (grown when a block has more).
HARD_START = 1024


@numba.njit(cache=True, inline="always")
def _blank(b) -> bool:
    return b == 32 or b == 9 or b == 13


@numba.njit(cache=True, inline="always")
def _digits(buf, pos, mant):
    """The digits from ``pos`` appended to ``mant``: (pos after them, mant, how many)."""
    start = pos
    d = np.uint64(buf[pos]) - np.uint64(48)
    while d < 10:
        mant = mant * 10 + d
        pos += 1
        d = np.uint64(buf[pos]) - np.uint64(48)
    return pos, mant, pos - start


@numba.njit(cache=True, inline="always")
def _exponent(buf, pos):
    """``e``/``E`` [sign] digits at ``pos`` (``pos`` at an ``e``): (pos after it, the
    exponent, capped, whether there were digits)."""
    pos += 1
    sign = 1
    if buf[pos] == 45 or buf[pos] == 43:
        sign = -1 if buf[pos] == 45 else 1
        pos += 1
    e = 0
    start = pos
    while 48 <= buf[pos] <= 57:
        e = min(e * 10 + (buf[pos] - 48), 100000)
        pos += 1
    return pos, sign * e, pos > start


@numba.njit(cache=True, inline="always")
def _value(mant, exp10):
    """The double of mant·10**exp10 when it is exact (Clinger's fast path), and whether
    it was (else float() must do it)."""
    if mant > np.uint64(_MAX_EXACT) or exp10 < -22 or exp10 > 22:
        return 0.0, mant == np.uint64(0)
    if exp10 >= 0:
        return float(mant) * _POW10[exp10], True
    return float(mant) / _POW10[-exp10], True


@numba.njit(cache=True, inline="always")
def _field(buf, pos):
    """The number starting at ``pos``: (pos after it, value, 1 exact / 0 for float() /
    -1 not a decimal number)."""
    neg = buf[pos] == 45
    if neg or buf[pos] == 43:
        pos += 1
    pos, mant, seen = _digits(buf, pos, np.uint64(0))
    frac = 0
    if buf[pos] == 46:
        pos, mant, frac = _digits(buf, pos + 1, mant)
    exp10 = -frac
    if buf[pos] == 101 or buf[pos] == 69:
        pos, e, ok = _exponent(buf, pos)
        exp10 += e
        frac *= ok
        seen *= ok
    if seen + frac == 0 or not (_blank(buf[pos]) or buf[pos] == 10):
        return pos, 0.0, -1
    if seen + frac > 18:  # the mantissa may have overflowed: float() parses it
        return pos, 0.0, 0
    v, exact = _value(mant, exp10)
    return pos, -v if neg else v, 1 if exact else 0


@numba.njit(cache=True, inline="always")
def _skip(buf, pos):
    """``pos`` after the blanks at ``pos``."""
    while _blank(buf[pos]):
        pos += 1
    return pos


@numba.njit(cache=True)
def _kernel(buf, rows, ncols, out, hard):
    """Parse ``rows`` rows of ``ncols`` fields of ``buf`` (uint8) into ``out`` (rows,
    ncols). Fields outside the fast path are listed in ``hard`` (row, column, start,
    end). Returns the number of such fields, or -1 if the block is not plain rows."""
    pos, nhard = 0, 0
    for r in range(rows):
        if pos >= buf.size:
            return -1  # fewer lines than announced
        for c in range(ncols + 1):
            pos = _skip(buf, pos)
            if buf[pos] == 10:
                break
            start = pos
            pos, v, kind = _field(buf, pos)
            if kind < 0 or c == ncols:
                return -1
            if kind == 0:
                if nhard < hard.shape[0]:
                    hard[nhard] = (r, c, start, pos)
                nhard += 1
            out[r, c] = v
        if c != ncols:
            return -1
        pos += 1  # the row's newline (the sentinel's at the end)
    if pos < buf.size:
        pos = _skip(buf, pos)
    return nhard if pos >= buf.size - 1 else -1  # or more lines than announced


def parse_numbers(raw: bytes, rows: int, ncols: int) -> np.ndarray | None:
    """The (rows, ncols) float64 array of the block ``raw`` (module docstring), every
    value finite and equal to Python's ``float()`` of its field; None when the block is
    not plain rows of ``ncols`` decimal numbers or a value is not finite."""
    buf = np.empty(len(raw) + 1, dtype=np.uint8)  # a newline after the end: the sentinel
    buf[:-1] = np.frombuffer(raw, dtype=np.uint8)
    buf[-1] = 10
    out = np.empty((rows, ncols))
    hard = np.empty((min(HARD_START, rows * ncols), 4), dtype=np.int64)
    nhard = _kernel(buf, rows, ncols, out, hard)
    if nhard < 0:
        return None
    if nhard > hard.shape[0]:
        hard = np.empty((nhard, 4), dtype=np.int64)
        _kernel(buf, rows, ncols, out, hard)
    for r, c, a, b in hard[:nhard].tolist():
        v = float(raw[a:b])
        if v != v or v in (float("inf"), float("-inf")):
            return None
        out[r, c] = v
    return out

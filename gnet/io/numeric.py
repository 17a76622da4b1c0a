"""Whitespace-separated numeric rows parsed straight from their bytes (a numba kernel).

:func:`parse_numbers` turns the data block of a LAMMPS snapshot (or any block of rows of
the same number of decimal numbers) into a float64 array, one pass over the bytes with
no Python object per field: it is the fast path of :func:`gnet.io.snapshots.read_block`.

Every field gets the value Python's ``float()`` gives it, bit for bit (correctly
rounded): a field of at most 18 significant digits whose integer mantissa is at most
2**53 and whose decimal exponent is within ±22 (every ``%g`` LAMMPS prints, every
integer id) is one exact multiplication or division of two exactly representable
doubles (Clinger's fast path, hence correctly rounded); any other field (17 significant
digits, huge exponents) is handed to ``float()`` itself. A block the kernel does not
accept as plain rows of ``ncols`` decimal numbers gives None: letters (``inf``,
``nan``, ``1d5``), underscores, a field count that differs, a blank line, more or fewer
lines than announced, a value ``float()`` makes infinite. The caller's slow path then
says what and where (:func:`gnet.io.text.parse_block`).

Whitespace between fields is blanks, tabs and carriage returns (``\\r\\n`` line ends);
a row ends at ``\\n`` (the last one may end at the end of the block).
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
def _digits(buf, pos, state, fraction):
    """The digits from ``pos`` added to ``state``: (mantissa, its significant digits, at
    most 18, the decimal exponent, whether a non-zero digit beyond them was dropped);
    ``fraction`` 1 after the decimal point. Returns ``pos`` after the digits, the state
    and how many digits there were."""
    mant, sig, exp10, dropped = state
    count = 0
    while pos < buf.size and 48 <= buf[pos] <= 57:
        d = buf[pos] - 48
        count += 1
        pos += 1
        if sig < 18:
            if mant > 0 or d > 0:
                mant = mant * 10 + d
                sig += 1
            exp10 -= fraction
        else:
            exp10 += 1 - fraction
            dropped = dropped or d > 0
    return pos, (mant, sig, exp10, dropped), count


@numba.njit(cache=True, inline="always")
def _exponent(buf, pos):
    """``e``/``E`` [sign] digits at ``pos`` (``pos`` at an ``e``): (pos after it, the
    exponent, capped, whether there were digits)."""
    pos += 1
    sign = 1
    if pos < buf.size and (buf[pos] == 45 or buf[pos] == 43):
        sign = -1 if buf[pos] == 45 else 1
        pos += 1
    e = 0
    start = pos
    while pos < buf.size and 48 <= buf[pos] <= 57:
        e = min(e * 10 + (buf[pos] - 48), 100000)
        pos += 1
    return pos, sign * e, pos > start


@numba.njit(cache=True, inline="always")
def _value(mant, exp10, dropped):
    """The double of mant·10**exp10 when it is exact (Clinger's fast path), and whether
    it was (else float() must do it)."""
    if mant == 0 and not dropped:
        return 0.0, True
    if dropped or mant > _MAX_EXACT or exp10 < -22 or exp10 > 22:
        return 0.0, False
    if exp10 >= 0:
        return float(mant) * _POW10[exp10], True
    return float(mant) / _POW10[-exp10], True


@numba.njit(cache=True)
def _field(buf, pos):
    """The number starting at ``pos``: (pos after it, value, 1 exact / 0 for float() /
    -1 not a decimal number)."""
    neg = buf[pos] == 45
    if neg or buf[pos] == 43:
        pos += 1
    pos, state, seen = _digits(buf, pos, (0, 0, 0, False), 0)
    if pos < buf.size and buf[pos] == 46:
        pos, state, more = _digits(buf, pos + 1, state, 1)
        seen += more
    mant, _, exp10, dropped = state
    if pos < buf.size and (buf[pos] == 101 or buf[pos] == 69):
        pos, e, ok = _exponent(buf, pos)
        exp10 += e
        seen *= ok
    if seen == 0 or (pos < buf.size and not (_blank(buf[pos]) or buf[pos] == 10)):
        return pos, 0.0, -1
    v, exact = _value(mant, exp10, dropped)
    return pos, -v if neg else v, 1 if exact else 0


@numba.njit(cache=True, inline="always")
def _skip(buf, pos):
    """``pos`` after the blanks at ``pos``."""
    while pos < buf.size and _blank(buf[pos]):
        pos += 1
    return pos


@numba.njit(cache=True)
def _kernel(buf, rows, ncols, out, hard):
    """Parse ``rows`` rows of ``ncols`` fields of ``buf`` (uint8) into ``out`` (rows,
    ncols). Fields outside the fast path are listed in ``hard`` (row, column, start,
    end). Returns the number of such fields, or -1 if the block is not plain rows."""
    pos, nhard = 0, 0
    for r in range(rows):
        for c in range(ncols + 1):
            pos = _skip(buf, pos)
            if pos >= buf.size or buf[pos] == 10:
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
        pos += 1  # the row's newline (or the end)
    return nhard if _skip(buf, pos) >= buf.size else -1  # or more lines than announced


def parse_numbers(raw: bytes, rows: int, ncols: int) -> np.ndarray | None:
    """The (rows, ncols) float64 array of the block ``raw`` (module docstring), every
    value finite and equal to Python's ``float()`` of its field; None when the block is
    not plain rows of ``ncols`` decimal numbers or a value is not finite."""
    buf = np.frombuffer(raw, dtype=np.uint8)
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

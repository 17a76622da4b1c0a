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


@numba.njit(cache=True)
def _kernel(buf, rows, ncols, out, hard):  # noqa: C901 - one byte loop, kept flat for speed
    """Parse ``rows`` rows of ``ncols`` fields of ``buf`` (uint8) into ``out`` (rows,
    ncols). Fields outside the fast path are listed in ``hard`` (row, column, start,
    end). Returns the number of such fields, or -1 if the block is not plain rows."""
    n = buf.size
    pos = 0
    nhard = 0
    for r in range(rows):
        c = 0
        while True:
            while pos < n and (buf[pos] == 32 or buf[pos] == 9 or buf[pos] == 13):
                pos += 1
            if pos >= n or buf[pos] == 10:
                break
            if c == ncols:
                return -1
            start = pos
            neg = False
            if buf[pos] == 45 or buf[pos] == 43:
                neg = buf[pos] == 45
                pos += 1
            mant = 0
            sig = 0          # significant digits kept in mant
            dropped = False  # a non-zero digit beyond 18 significant ones
            exp10 = 0
            seen = 0         # digits of the mantissa, leading zeros included
            while pos < n and 48 <= buf[pos] <= 57:
                d = buf[pos] - 48
                seen += 1
                if sig < 18:
                    if mant > 0 or d > 0:
                        mant = mant * 10 + d
                        sig += 1
                else:
                    exp10 += 1
                    if d > 0:
                        dropped = True
                pos += 1
            if pos < n and buf[pos] == 46:
                pos += 1
                while pos < n and 48 <= buf[pos] <= 57:
                    d = buf[pos] - 48
                    seen += 1
                    if sig < 18:
                        if mant > 0 or d > 0:
                            mant = mant * 10 + d
                            sig += 1
                        exp10 -= 1
                    elif d > 0:
                        dropped = True
                    pos += 1
            if seen == 0:
                return -1
            if pos < n and (buf[pos] == 101 or buf[pos] == 69):
                pos += 1
                eneg = False
                if pos < n and (buf[pos] == 45 or buf[pos] == 43):
                    eneg = buf[pos] == 45
                    pos += 1
                edigits = 0
                e = 0
                while pos < n and 48 <= buf[pos] <= 57:
                    if e < 100000:
                        e = e * 10 + (buf[pos] - 48)
                    edigits += 1
                    pos += 1
                if edigits == 0:
                    return -1
                exp10 += -e if eneg else e
            if pos < n and not (buf[pos] == 32 or buf[pos] == 9 or buf[pos] == 13
                                or buf[pos] == 10):
                return -1
            if mant == 0 and not dropped:
                v = 0.0
            elif not dropped and mant <= _MAX_EXACT and -22 <= exp10 <= 22:
                v = float(mant)
                if exp10 >= 0:
                    v = v * _POW10[exp10]
                else:
                    v = v / _POW10[-exp10]
            else:
                if nhard < hard.shape[0]:
                    hard[nhard, 0] = r
                    hard[nhard, 1] = c
                    hard[nhard, 2] = start
                    hard[nhard, 3] = pos
                nhard += 1
                v = 0.0
            out[r, c] = -v if neg else v
            c += 1
        if c != ncols:
            return -1
        if pos < n:
            pos += 1  # the row's newline
    while pos < n:
        if not (buf[pos] == 32 or buf[pos] == 9 or buf[pos] == 13):
            return -1  # more lines than announced
        pos += 1
    return nhard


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

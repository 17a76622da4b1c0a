"""Text-file plumbing shared by the packing readers: opening (gzip transparent),
numeric blocks parsed fast with exact line numbers on failure, and the reader error.

Every reader reports a malformed input as :class:`FileFormatError`, a ``ValueError``
whose message starts with ``<path>: line <n>:`` whenever a line is to blame, so that
a user can open the file at the right place.

Two text-level policies hold for every text format (:func:`clean_text`): a UTF-8
byte-order mark at the start of a file (Windows editors, MATLAB ``writematrix`` with
``Encoding="UTF-8"`` on some systems) is dropped, and a tab counts as a blank, as it
does for the tools' own readers (LAMMPS ``read_dump``, MercuryDPM's, MATLAB's).
"""

from __future__ import annotations

import gzip
import io
import re
from pathlib import Path

import numpy as np


class FileFormatError(ValueError):
    """A packing file is malformed. ``.path`` and ``.line`` (1-based, or None) say where."""

    def __init__(self, path, message: str, line: int | None = None):
        self.path = str(path)
        self.line = None if line is None else int(line)
        where = self.path if line is None else f"{self.path}: line {int(line)}"
        super().__init__(f"{where}: {message}")


def read_lines(path) -> list[str]:
    """All lines of a text file (``.gz`` or gzip magic: decompressed), without newlines.

    Raises :class:`FileFormatError` for a missing file, unreadable gzip data, text that
    is not UTF-8, or a non-empty file whose last line does not end with a newline: every
    writer of the supported formats ends its lines with one, so a missing final newline
    is the mark of a truncated write (a last number cut short would otherwise read as
    valid).
    """
    text = _decode(path)
    lines = text.splitlines()
    if text and not text.endswith(("\n", "\r")):
        raise FileFormatError(path, "the file does not end with a newline, so its last line "
                              "may be cut short (truncated write?); if the file is complete, "
                              "add a newline at its end", len(lines))
    return lines


#: The UTF-8 byte-order mark, as decoded text.
BOM = "\ufeff"


def clean_text(text: str) -> str:
    """``text`` without a leading byte-order mark and with tabs as blanks (the policy of
    the module docstring): a mark would otherwise glue itself to the first field (a
    first row misread as a header, an ``ITEM:`` line not recognized)."""
    if text.startswith(BOM):
        text = text[1:]
    return text.replace("\t", " ") if "\t" in text else text


def read_text(path) -> str:
    """The whole decoded text of ``path`` (gzip transparent; no final-newline check, for
    JSON whose parser detects truncation itself)."""
    return _decode(path)


def _decode(path) -> str:
    p = Path(path)
    if not p.is_file():
        raise FileFormatError(p, "no such file")
    raw = p.read_bytes()
    if raw[:2] == b"\x1f\x8b":
        try:
            raw = gzip.decompress(raw)
        except (OSError, EOFError, gzip.BadGzipFile) as exc:
            raise FileFormatError(p, f"corrupt or truncated gzip data ({exc})") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise FileFormatError(p, f"not UTF-8 text (byte {exc.start})") from None
    if "\x00" in text:
        raise FileFormatError(p, "contains NUL bytes: not a text file")
    return clean_text(text)


_FLOAT_OK = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$")


def _bad_token(tok: str) -> bool:
    return _FLOAT_OK.match(tok) is None


def parse_block(path, lines: list[str], first_line: int, ncols, names) -> np.ndarray:
    """Parse whitespace-separated numeric rows into a float array of shape (len(lines), m).

    Parameters
    ----------
    path : path-like
        For error messages.
    lines : list of str
        The rows, in file order, without blank or comment lines in between.
    first_line : int
        1-based line number of ``lines[0]`` in the file.
    ncols : int or tuple of int
        Accepted numbers of fields per row (all rows must have the same number).
    names : str
        What a row is, for messages ("atom", "contact").

    Returns
    -------
    (len(lines), m) float array, every entry finite.
    """
    accepted = (ncols,) if isinstance(ncols, int) else tuple(ncols)
    counts = np.fromiter((len(s.split()) for s in lines), dtype=np.int64, count=len(lines))
    if counts.size:
        m = int(counts[0])
        if m not in accepted:
            raise FileFormatError(path, f"{names} row has {m} field(s), expected "
                                  f"{' or '.join(map(str, accepted))}", first_line)
        bad = np.flatnonzero(counts != m)
        if bad.size:
            k = int(bad[0])
            raise FileFormatError(path, f"{names} row has {int(counts[k])} field(s), expected {m}"
                                  + (" (truncated file?)" if k == len(lines) - 1 else ""),
                                  first_line + k)
    else:
        m = accepted[0]
    tokens = " ".join(lines).split()
    try:
        values = np.array(tokens, dtype=float).reshape(len(lines), m)
    except ValueError:
        values = None
    if values is None or not np.all(np.isfinite(values)):
        for k, s in enumerate(lines):
            for tok in s.split():
                if _bad_token(tok):
                    kind = "not a finite number" if tok.lower().lstrip("+-") in (
                        "nan", "inf", "infinity") else "not a number"
                    raise FileFormatError(path, f"{names} field {tok!r} is {kind}", first_line + k)
        raise FileFormatError(path, f"{names} rows: could not parse numbers", first_line)
    return values


def parse_rows(path, numbered: list[tuple[int, str]], ncols,
               names) -> tuple[np.ndarray, np.ndarray]:
    """:func:`parse_block` for rows that are not consecutive in the file (comment lines in
    between): ``numbered`` holds (1-based line number, text) pairs. Returns the values
    and the line numbers. Every row must have the same number of fields."""
    if not numbered:
        m = ncols if isinstance(ncols, int) else tuple(ncols)[0]
        return np.zeros((0, m)), np.zeros(0, np.int64)
    lnum = np.fromiter((n for n, _ in numbered), dtype=np.int64, count=len(numbered))
    text = [t for _, t in numbered]
    breaks = np.flatnonzero(np.diff(lnum) != 1) + 1
    parts = []
    for a, b in zip(np.concatenate([[0], breaks]), np.concatenate([breaks, [len(text)]])):
        block = parse_block(path, text[a:b], int(lnum[a]), ncols, names)
        if parts and block.shape[1] != parts[0].shape[1]:
            raise FileFormatError(path, f"{names} row has {block.shape[1]} field(s), expected "
                                  f"{parts[0].shape[1]} like the rows before", int(lnum[a]))
        parts.append(block)
    return np.vstack(parts), lnum


def integral(path, values: np.ndarray, what: str, line_numbers: np.ndarray) -> np.ndarray:
    """``values`` (float) as int64, each exactly an integer, or an error naming the line.

    Ids printed as floats (``12.0``, ``1.2e1``) are accepted when they round exactly."""
    v = np.asarray(values, dtype=float)
    ok = np.isfinite(v) & (v == np.round(v)) & (np.abs(v) < 2**53)
    if not ok.all():
        k = int(np.flatnonzero(~ok)[0])
        raise FileFormatError(path, f"{what} {float(v[k])!r} is not an exact integer (ids "
                              "printed as "
                              "floats must round to integers exactly)", int(line_numbers[k]))
    return v.astype(np.int64)


def _fast_csv(path, required, optional):
    """pandas' C parser straight on the file; None whenever anything is off (gzip, no
    final newline, a row whose number of fields differs from the header's, a blank line,
    a non-number), so that the line-by-line path below can say exactly what and where."""
    import pandas as pd

    p = Path(path)
    try:
        raw = p.read_bytes()
        if raw[:2] == b"\x1f\x8b" or not raw.endswith(b"\n"):
            return None
        b = np.frombuffer(raw, np.uint8)
        ends = np.flatnonzero(b == 10)
        commas = np.searchsorted(np.flatnonzero(b == 44), ends)
        per_line = np.diff(commas, prepend=0)  # commas of every line, header first
        if (per_line != per_line[0]).any():  # includes the unused columns pandas skips
            return None
        header = pd.read_csv(io.BytesIO(raw), nrows=0, encoding="utf-8").columns
        names = [str(c).strip() for c in header]
        if any(c not in names for c in required) or len(set(names)) != len(names):
            return None
        keep = [c for c in names if c in required or c in optional]
        df = pd.read_csv(io.BytesIO(raw), usecols=keep, dtype=float, skip_blank_lines=False,
                         engine="c", encoding="utf-8", quoting=3)
    except Exception:  # any complaint: the slow path locates it
        return None
    if len(df) != ends.size - 1:
        return None
    values = df.to_numpy()
    if not np.isfinite(values).all():
        return None
    return {c: df[c].to_numpy() for c in keep}, np.arange(2, len(df) + 2)


def read_csv_table(path, required: tuple, optional: tuple = ()) -> tuple[dict, np.ndarray]:
    """Read a comma-separated table with a header line into ``{column: float array}``.

    Only ``required`` and ``optional`` columns are kept; a missing required column,
    a non-numeric or empty field, NaN/inf, a row with the wrong number of fields (in any
    column, used or not) or a missing final newline (a truncated write) is a
    :class:`FileFormatError` with its line number. Returns the columns and the 1-based
    line number of every row.
    """
    fast = _fast_csv(path, required, optional)
    if fast is not None:
        return fast
    lines = read_lines(path)
    if not lines or not lines[0].strip():
        raise FileFormatError(path, "empty file: expected a header line naming the columns "
                              f"{list(required)}", 1)
    header = [h.strip() for h in lines[0].split(",")]
    missing = [c for c in required if c not in header]
    if missing:
        raise FileFormatError(path, f"missing column(s) {missing}; the header has {header}", 1)
    dup = sorted({h for h in header if header.count(h) > 1})
    if dup:
        raise FileFormatError(path, f"column(s) {dup} appear twice in the header", 1)
    body = lines[1:]
    while body and not body[-1].strip():  # trailing blank lines are harmless
        body.pop()
    nfields = len(header)
    counts = np.fromiter((s.count(",") + 1 for s in body), dtype=np.int64, count=len(body))
    bad = np.flatnonzero(counts != nfields)
    if bad.size:
        k = int(bad[0])
        what = "is empty" if not body[k].strip() else f"has {int(counts[k])} field(s)"
        raise FileFormatError(path, f"row {what}, expected {nfields} (the header's)"
                              + (" (truncated file?)" if k == len(body) - 1 else ""), k + 2)
    keep = [c for c in header if c in required or c in optional]
    cols = {c: np.zeros(0) for c in keep}
    if body:
        frame = None
        try:
            import pandas as pd

            frame = pd.read_csv(io.StringIO("\n".join(body)), header=None, names=header,
                                usecols=keep, dtype=float, skip_blank_lines=False,
                                engine="c", quoting=3)
            if len(frame) != len(body) or not np.isfinite(frame.to_numpy()).all():
                frame = None
        except Exception:  # any parser complaint: locate it exactly below
            frame = None
        if frame is not None:
            cols = {c: frame[c].to_numpy() for c in keep}
        else:
            fields = [s.split(",") for s in body]
            for c in keep:
                j = header.index(c)
                for k, f in enumerate(fields):
                    t = f[j].strip()
                    if _bad_token(t):
                        what = "is empty" if not t else f"{t!r} is not a finite number"
                        raise FileFormatError(path, f"column {c!r}: field {what}", k + 2)
            raise FileFormatError(path, "could not parse the numbers of this table", 2)
    return cols, np.arange(2, len(body) + 2)
